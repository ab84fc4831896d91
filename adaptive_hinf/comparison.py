"""The comparison of Theorems 1 and 2 against the baselines, with its registries.

Every run of the comparison is :func:`comparison_scenario`: one plant of
:data:`PLANTS`, one controller (the plant's theorem, the theorem with its
adaptation frozen, or a baseline of :data:`BASELINES`), one disturbance of
:data:`DISTURBANCES` and one variation of the plant's parameters, built from
plain values (so it pickles and the runs go through
:func:`adaptive_hinf.sweep.grid` and its executors).  :func:`compare` runs a
grid of them; :func:`tune` chooses the baselines' gains, on the paper's case,
within the theorem's control effort.

The comparison has two extension points, each a registry:

* the plants, :data:`PLANTS` (:class:`ComparisonPlant`,
  :func:`register_plant`): what a run needs from its plant (the theorem's
  scenario, the disturbances, the random variation of the parameters, the
  initial state, and what the baselines need: a regressor, bounds for a
  sliding mode, a nominal model);
* the baselines, :data:`BASELINES` (:class:`ComparisonBaseline`,
  :func:`register_baseline`): how a baseline is built from a plant entry,
  the plant entry's fields it needs, its one tuned gain and the gains the
  tuning chose on each plant.

:data:`CONTROLLERS`, :data:`TUNING_KNOBS`, :data:`TUNED_GAINS`,
:data:`TUNED_LIMITS` and :data:`TUNED_GAINS_LAGGED` are read-only views of
the two registries.  An entry registered by a module of its own is known to
the processes of a run on workers only if that module is imported there
(the toolbox's own entries are registered when this module is imported).
"""

from __future__ import annotations

import concurrent.futures
import math
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import control as ct
import numpy as np

from ._checks import add_entry, check_positive, remove_entry
from ._errors import SimulationError
from .actuators import saturation
from .baselines import (
    Regressor,
    cart_pendulum_regressor,
    certainty_equivalence_controller,
    feedback_linearizing_controller,
    frozen_adaptation,
    genesio_tesi_regressor,
    linear_hinf_controller,
    sliding_mode_controller,
)
from .closed_loop import closed_loop
from .closed_loop import initial_state as initial_state_of
from .config import get_default
from .models import TimeLaw
from .paper import (
    cart_masses,
    cart_pendulum_scenario,
    genesio_tesi_scenario,
    theorem_theta,
)
from .plants import CART_PENDULUM, ControlAffinePlant, cart_pendulum, genesio_tesi
from .scenario import Scenario, scenario_factory
from .signals import check_seed, chirp_disturbance, multisine_frequencies, random_disturbance
from .sweep import METRICS, SweepResult, Uniform, grid, register_family

if TYPE_CHECKING:
    import pandas

__all__ = ["ComparisonPlant", "ComparisonBaseline", "PLANTS", "BASELINES", "register_plant",
           "register_baseline", "unregister_plant", "unregister_baseline",
           "comparison_scenario", "compare", "ComparisonResult", "tune", "CONTROLLERS",
           "DISTURBANCES", "VARIATIONS", "TUNING_KNOBS", "TUNING_GRID", "TUNED_GAINS",
           "TUNED_LIMITS", "ACTUATOR_LAG", "TUNED_GAINS_LAGGED", "TUNING_MAX_EVALUATIONS",
           "DEFAULT_OMEGA", "COMPARE_MAX_EVALUATIONS"]

#: The disturbances of the comparison: the paper's sinusoid, a filtered random
#: signal (:func:`adaptive_hinf.random_disturbance`) and a chirp
#: (:func:`adaptive_hinf.chirp_disturbance`); every plant entry gives each.
DISTURBANCES = ("periodic", "random", "chirp")
#: How a plant's parameters vary in a run: the plant's own sinusoids, or a
#: bounded non-periodic signal (``random_variation`` of :class:`ComparisonPlant`).
VARIATIONS = ("sinusoid", "random")
_FACTORY = f"{__name__}:comparison_scenario"


# --- the registries -------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class ComparisonPlant:
    """A plant of the comparison: what :func:`comparison_scenario` needs from it.

    Register it with :func:`register_plant`; each parameter is kept as the
    attribute of the same name.  The fields after ``initial_state`` are what
    the baselines need (a baseline is compared on every plant entry that has
    the fields it requires, ``requires`` of :class:`ComparisonBaseline`); None: the
    plant has none.

    Parameters
    ----------
    name : str
        The plant's name in the comparison (``plant=`` of
        :func:`comparison_scenario`), a valid identifier.
    title : str
        The plant's name in messages, e.g. ``'Genesio-Tesi'``.
    theorem : str
        The name of the theorem's controller on this plant (e.g.
        ``'theorem1'``); ``theorem + '_frozen'`` names it with the adaptation
        frozen (:func:`adaptive_hinf.baselines.frozen_adaptation`).
    scenario : callable
        ``scenario(omega, amplitude, pole_mass_scale) -> Scenario``: the
        theorem's run on the plant with its parameters varying at ``omega``
        (rad/s) with the ``amplitude`` of the entry's variation; its blocks
        ``'plant'``, ``'reference'``, ``'disturbance'``, ``'controller'``,
        ``'adaptation'``, its ``design`` (``'K'``, ``'P'``, ``'bounds'``: the
        designs every controller shares), ``T`` and ``error_components``
        are the comparison's.
    omega : float
        The default ``omega`` (rad/s), >= 0.
    amplitude : float
        The default ``amplitude``, >= 0.
    disturbances : dict
        ``{name: disturbance(base, seed)}`` for every name of
        :data:`DISTURBANCES`: the disturbance block of a run, from the
        theorem's scenario ``base`` and the run's ``seed``.
    initial_state : dict
        ``{block: state}``, the run's initial state
        (:func:`adaptive_hinf.initial_state`; a baseline's own states are
        added by its entry).
    random_variation : callable, optional
        ``random_variation(seed, omega, amplitude, pole_mass_scale) ->
        ControlAffinePlant``: the plant of ``variation='random'`` (the
        parameters a bounded non-periodic signal of corner ``omega``).
        Default None: the plant has only ``variation='sinusoid'``.
    check_amplitude : callable, optional
        ``check_amplitude(amplitude)``: raises ``ValueError`` for an
        amplitude the plant cannot take (after the check ``>= 0``).
    pole_mass : bool, optional
        The plant takes ``pole_mass_scale`` (other values than 1); default False.
    regressor : callable, optional
        ``regressor() -> Regressor`` of the certainty-equivalence baseline.
    estimates : sequence of float, optional
        The certainty-equivalence estimates' initial values.
    adaptation_gain : float, optional
        The certainty-equivalence adaptation gain gamma, > 0.
    alpha : float, optional
        The sliding mode's bound on ``||theta(t)||``.
    disturbance_bound : float, optional
        The sliding mode's bound D on ``|d|``.
    nominal : callable, optional
        ``nominal() -> ControlAffinePlant``: the nominal model of the
        feedback-linearising baselines.
    design_set : callable, optional
        ``design_set(kwargs, T) -> str``: why a run (the keywords of
        :func:`comparison_scenario`) takes the plant outside the set its
        bounds assume on [0, T], '' if it does not; applied to the theorems
        and to the baselines that use the bounds.  Default: no such set.
    theta : callable, optional
        ``theta(scenario, t) -> array (len(t), p)``: theta(t) of the run's
        plant, for the sliding mode's check ``||theta(t)|| <= alpha``.
        Default None: no such check (the plant's ``design_set`` covers it).

    See Also
    --------
    register_plant : adds an entry to :data:`PLANTS`.
    ComparisonBaseline : the other registry's entry.

    Examples
    --------
    >>> from adaptive_hinf import comparison
    >>> cart = comparison.PLANTS["cart_pendulum"]
    >>> cart.theorem, cart.omega, cart.amplitude, cart.pole_mass
    ('theorem1', 2.0, 0.1, True)
    """

    name: str
    title: str
    theorem: str
    scenario: Callable[[float, float, float], Scenario]
    omega: float
    amplitude: float
    disturbances: Mapping[str, Callable[[Scenario, int], ct.InputOutputSystem]]
    initial_state: Mapping[str, Sequence[float]]
    random_variation: Callable[[int, float, float, float], ControlAffinePlant] | None = None
    check_amplitude: Callable[[float], None] | None = None
    pole_mass: bool = False
    regressor: Callable[[], Regressor] | None = None
    estimates: Sequence[float] | None = None
    adaptation_gain: float | None = None
    alpha: float | None = None
    disturbance_bound: float | None = None
    nominal: Callable[[], ControlAffinePlant] | None = None
    design_set: Callable[[dict, float], str] | None = None
    theta: Callable[[Scenario, np.ndarray], np.ndarray] | None = None


@dataclass(frozen=True, eq=False)
class ComparisonBaseline:
    """A baseline of the comparison: how it is built on a plant of :data:`PLANTS`.

    Register it with :func:`register_baseline`; each parameter is kept as the
    attribute of the same name.

    Parameters
    ----------
    name : str
        The controller's name in the comparison (``controller=`` of
        :func:`comparison_scenario`), a valid identifier.
    build : callable
        ``build(plant, base, gain) -> (controller, state)``: the controller
        block on the plant entry ``plant``
        (:class:`ComparisonPlant`), with the shared designs of the theorem's
        scenario ``base`` (``base.design['K']``, ``['P']``, ``['bounds']``)
        and the tuned ``gain`` (NaN for a baseline without ``knob``); ``state``
        the controller's initial state, or None for its zeros.  The loop runs
        it with :func:`adaptive_hinf.baselines.frozen_adaptation`.
    requires : sequence of str, optional
        The fields of :class:`ComparisonPlant` the baseline needs: it is
        compared on every plant entry where none of them is None.  Default
        none: every plant.
    knob : str, optional
        The name of the one gain the tuning sets (:func:`tune`); default None:
        no tuned gain.
    tuned_gains : dict, optional
        ``{plant: gain}`` chosen by :func:`tune` with an ideal actuator (the
        default gains, :data:`TUNED_GAINS`).
    tuned_gains_lagged : dict, optional
        ``{plant: gain}`` chosen behind the actuator :data:`ACTUATOR_LAG`
        (:data:`TUNED_GAINS_LAGGED`).
    tuned_limits : dict, optional
        ``{plant: u_max}``: the saturation of a run by default
        (:data:`TUNED_LIMITS`).
    uses_bounds : bool, optional
        The design rests on the plant's bounds, so the plant's
        ``design_set`` of :class:`ComparisonPlant` applies; default False.
    design_set : callable, optional
        ``design_set(scenario, plant, T, response) -> str``: why a run leaves
        the set the baseline's own design assumes ('' if not; ``response``
        None when the run failed); default none.

    See Also
    --------
    register_baseline : adds an entry to :data:`BASELINES`.
    ComparisonPlant : the other registry's entry.

    Examples
    --------
    >>> from adaptive_hinf import comparison
    >>> smc = comparison.BASELINES["sliding_mode"]
    >>> smc.knob, smc.requires, smc.tuned_limits
    ('boundary_layer', ('alpha', 'disturbance_bound'), {'cart_pendulum': 3.753})
    """

    name: str
    build: Callable[[ComparisonPlant, Scenario, float],
                    tuple[ct.InputOutputSystem, Sequence[float] | None]]
    requires: tuple[str, ...] = ()
    knob: str | None = None
    tuned_gains: Mapping[str, float] = field(default_factory=dict)
    tuned_gains_lagged: Mapping[str, float] = field(default_factory=dict)
    tuned_limits: Mapping[str, float] = field(default_factory=dict)
    uses_bounds: bool = False
    design_set: Callable[[Scenario, ComparisonPlant, float, Any], str] | None = None


#: The plants of the comparison, by name (:func:`register_plant`).
PLANTS: dict[str, ComparisonPlant] = {}
#: The baselines of the comparison, by name, in the order they are compared
#: (:func:`register_baseline`).
BASELINES: dict[str, ComparisonBaseline] = {}

_PLANT_FIELDS = ("regressor", "estimates", "adaptation_gain", "alpha", "disturbance_bound",
                 "nominal", "design_set", "theta", "random_variation", "check_amplitude")


def _gains(values, what: str) -> dict[str, float]:
    if not isinstance(values, Mapping) or not all(isinstance(k, str) for k in values):
        raise ValueError(f"{what} must be a dict {{plant: value}}, got {values!r}")
    return {k: check_positive(v, f"{what}[{k!r}]") for k, v in values.items()}


def _controller_names() -> set[str]:
    return {n for e in PLANTS.values() for n in (e.theorem, e.theorem + "_frozen")}


def register_plant(entry: ComparisonPlant, *, replace: bool = False) -> ComparisonPlant:
    """Add a plant to the comparison (:data:`PLANTS`, by its name) and return it.

    An entry equal to the one registered under its name (every field
    ``==``) leaves that one there, so that running a definition twice
    registers it once; a different entry of a name already registered is
    refused unless ``replace``.  The plant is then a ``plant=`` of
    :func:`comparison_scenario`, :func:`compare` and :func:`tune`, with its
    theorem, the theorem frozen and every baseline of :data:`BASELINES`
    whose required fields it has (:data:`CONTROLLERS`).

    Parameters
    ----------
    entry : ComparisonPlant
        The plant.
    replace : bool, optional
        Replace a different entry registered under the same name; default
        False.

    Returns
    -------
    ComparisonPlant
        The entry registered under its name: ``entry``, or the equal one
        registered already.

    Raises
    ------
    ValueError
        If ``entry`` is not a :class:`ComparisonPlant`, its name or its
        theorem's name is not a valid identifier or is a baseline's name,
        ``scenario`` or a field meant to be callable is not, ``disturbances``
        lacks one of :data:`DISTURBANCES`, ``omega``, ``amplitude`` is < 0,
        or a different plant of its name is registered already (without
        ``replace``).

    See Also
    --------
    unregister_plant : removes it.
    ComparisonPlant : what it holds.

    Examples
    --------
    A plant from outside the toolbox: the gallery's mass-spring-damper
    (Theorem 1; its parameters do not vary with ``omega`` here), compared
    with every baseline that needs nothing of it (none of the toolbox's
    baselines: they need a regressor, sliding-mode bounds or a nominal model).

    >>> import adaptive_hinf as ah
    >>> from adaptive_hinf import comparison
    >>> msd = comparison.register_plant(comparison.ComparisonPlant(
    ...     "msd", "mass-spring-damper", "theorem1_msd",
    ...     scenario=lambda omega, amplitude, pole_mass_scale:
    ...         ah.gallery.mass_spring_damper_task(T=5.0),
    ...     omega=0.0, amplitude=0.0,
    ...     disturbances={"periodic": lambda base, seed: base.blocks["disturbance"],
    ...                   "random": lambda base, seed: ah.random_disturbance(0.3, 3.0,
    ...                                                                      seed=seed),
    ...                   "chirp": lambda base, seed: ah.chirp_disturbance(0.5, 0.5, 5.0,
    ...                                                                    5.0)},
    ...     initial_state={"plant": [0.05, 0.0]}))
    >>> comparison.CONTROLLERS["msd"]
    ('theorem1_msd', 'theorem1_msd_frozen')
    >>> s = comparison.comparison_scenario("msd", "theorem1_msd_frozen", disturbance="chirp")
    >>> s.name, s.T, s.recipe[0]
    ('msd_theorem1_msd_frozen', 5.0, 'adaptive_hinf.comparison:comparison_scenario')
    >>> comparison.unregister_plant("msd") is msd
    True
    """
    if not isinstance(entry, ComparisonPlant):
        raise ValueError(f"entry must be a ComparisonPlant, got {type(entry).__name__}")
    for what in ("name", "theorem"):
        value = getattr(entry, what)
        if not (isinstance(value, str) and value.isidentifier()):
            raise ValueError(f"{what} must be an identifier, got {value!r}")
        if value in BASELINES or value + ("_frozen" if what == "theorem" else "") in BASELINES:
            raise ValueError(f"{what}: {value!r} is the name of a baseline")
    if not isinstance(entry.title, str):
        raise ValueError(f"title must be a str, got {entry.title!r}")
    if not callable(entry.scenario):
        raise ValueError(f"scenario must be a function (omega, amplitude, pole_mass_scale) "
                         f"-> Scenario, got {entry.scenario!r}")
    for name in ("random_variation", "check_amplitude", "regressor", "nominal",
                 "design_set", "theta"):
        value = getattr(entry, name)
        if value is not None and not callable(value):
            raise ValueError(f"{name} must be callable or None, got {value!r}")
    if not isinstance(entry.disturbances, Mapping) or not all(
            d in entry.disturbances and callable(entry.disturbances[d]) for d in DISTURBANCES):
        raise ValueError(f"disturbances must be a dict {{name: disturbance(base, seed)}} for "
                         f"every name of {list(DISTURBANCES)}, got {entry.disturbances!r}")
    if not isinstance(entry.initial_state, Mapping):
        raise ValueError(f"initial_state must be a dict {{block: state}}, got "
                         f"{entry.initial_state!r}")
    check_positive(entry.omega, "omega", allow_zero=True)
    check_positive(entry.amplitude, "amplitude", allow_zero=True)
    return add_entry(PLANTS, entry.name, entry, "comparison plant", replace)


def register_baseline(entry: ComparisonBaseline, *, replace: bool = False
                      ) -> ComparisonBaseline:
    """Add a baseline to the comparison (:data:`BASELINES`, by its name) and return it.

    An entry equal to the one registered under its name (every field
    ``==``) leaves that one there, so that running a definition twice
    registers it once; a different entry of a name already registered is
    refused unless ``replace`` (and then keeps its place in the order).  A
    new one is compared after the others.

    Parameters
    ----------
    entry : ComparisonBaseline
        The baseline.
    replace : bool, optional
        Replace a different entry registered under the same name; default
        False.

    Returns
    -------
    ComparisonBaseline
        The entry registered under its name: ``entry``, or the equal one
        registered already.

    Raises
    ------
    ValueError
        If ``entry`` is not a :class:`ComparisonBaseline`, its name is not a
        valid identifier or names a plant's theorem, ``build`` or
        ``design_set`` is not callable, ``requires`` names no field of
        :class:`ComparisonPlant` the baselines use, ``knob`` is not None or a
        str, the tuned gains or limits are not dicts ``{plant: value > 0}``,
        there are tuned gains without a ``knob``, or a different baseline of
        its name is registered already (without ``replace``).

    See Also
    --------
    unregister_baseline : removes it.
    ComparisonBaseline : what it holds.

    Examples
    --------
    A baseline from outside the toolbox: feedback linearisation on the
    nominal model with the faster gain ``K = [k, k]``, ``k`` tuned:

    >>> import adaptive_hinf as ah
    >>> from adaptive_hinf import comparison
    >>> def fast_fl(plant, base, gain):
    ...     return ah.baselines.feedback_linearizing_controller(
    ...         plant.nominal(), [gain, gain]), None
    >>> fl = comparison.register_baseline(comparison.ComparisonBaseline(
    ...     "fast_feedback_linearizing", fast_fl, requires=("nominal",), knob="k",
    ...     tuned_gains={"cart_pendulum": 4.0}))
    >>> comparison.CONTROLLERS["cart_pendulum"][-2:]
    ('linear_hinf', 'fast_feedback_linearizing')
    >>> "fast_feedback_linearizing" in comparison.CONTROLLERS["genesio_tesi"]
    False
    >>> s = comparison.comparison_scenario("cart_pendulum", "fast_feedback_linearizing")
    >>> s.design["gain"], s.blocks["controller"].design["K"]
    (4.0, array([4., 4.]))
    >>> comparison.TUNED_GAINS[("cart_pendulum", "fast_feedback_linearizing")]
    4.0
    >>> comparison.unregister_baseline("fast_feedback_linearizing") is fl
    True
    """
    if not isinstance(entry, ComparisonBaseline):
        raise ValueError(f"entry must be a ComparisonBaseline, got {type(entry).__name__}")
    if not (isinstance(entry.name, str) and entry.name.isidentifier()):
        raise ValueError(f"name must be an identifier, got {entry.name!r}")
    if entry.name in _controller_names():
        raise ValueError(f"name: {entry.name!r} is the name of a plant's theorem")
    if not callable(entry.build):
        raise ValueError(f"build must be a function (plant, base, gain) -> (controller, "
                         f"state), got {entry.build!r}")
    if entry.design_set is not None and not callable(entry.design_set):
        raise ValueError(f"design_set must be callable or None, got {entry.design_set!r}")
    if isinstance(entry.requires, str) or not all(
            r in _PLANT_FIELDS for r in entry.requires):
        raise ValueError(f"requires must be a tuple of fields among {list(_PLANT_FIELDS)}, "
                         f"got {entry.requires!r}")
    if entry.knob is not None and not isinstance(entry.knob, str):
        raise ValueError(f"knob must be a str or None, got {entry.knob!r}")
    tuned = {what: _gains(getattr(entry, what), what)
             for what in ("tuned_gains", "tuned_gains_lagged", "tuned_limits")}
    if entry.knob is None and (tuned["tuned_gains"] or tuned["tuned_gains_lagged"]):
        raise ValueError(f"tuned_gains: the baseline {entry.name!r} has no knob")
    return add_entry(BASELINES, entry.name, entry, "comparison baseline", replace)


def unregister_plant(name: str) -> ComparisonPlant:
    """Remove a plant from the comparison (:data:`PLANTS`) and return it.

    Parameters
    ----------
    name : str
        The plant's name.

    Returns
    -------
    ComparisonPlant
        The entry removed.

    Raises
    ------
    ValueError
        If no plant of that name is registered (the message lists those
        that are).

    See Also
    --------
    register_plant : adds one.

    Examples
    --------
    >>> from adaptive_hinf import comparison
    >>> comparison.unregister_plant("no_such_plant")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    ValueError: no comparison plant 'no_such_plant' is registered (registered: 'cart_pendulum', ...
    """
    return remove_entry(PLANTS, name, "comparison plant")


def unregister_baseline(name: str) -> ComparisonBaseline:
    """Remove a baseline from the comparison (:data:`BASELINES`) and return it.

    Parameters
    ----------
    name : str
        The baseline's name.

    Returns
    -------
    ComparisonBaseline
        The entry removed.

    Raises
    ------
    ValueError
        If no baseline of that name is registered (the message lists those
        that are).

    See Also
    --------
    register_baseline : adds one.

    Examples
    --------
    >>> from adaptive_hinf import comparison
    >>> comparison.unregister_baseline("theorem1")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    ValueError: no comparison baseline 'theorem1' is registered (registered: ...
    """
    return remove_entry(BASELINES, name, "comparison baseline")


def _applies(baseline: ComparisonBaseline, plant: ComparisonPlant) -> bool:
    return all(getattr(plant, r) is not None for r in baseline.requires)


class _View(Mapping):
    """A read-only dict computed from the registries at every use."""

    def __init__(self, make: Callable[[], dict]) -> None:
        self._make = make

    def __getitem__(self, key):
        return self._make()[key]

    def __iter__(self) -> Iterator:
        return iter(self._make())

    def __len__(self) -> int:
        return len(self._make())

    def __repr__(self) -> str:
        return repr(self._make())


def _controllers() -> dict[str, tuple[str, ...]]:
    return {p: (e.theorem, e.theorem + "_frozen",
                *(b for b, be in BASELINES.items() if _applies(be, e)))
            for p, e in PLANTS.items()}


def _tuned(what: str) -> Callable[[], dict]:
    def make() -> dict[tuple[str, str], float]:
        return {(p, b): float(getattr(be, what)[p]) for p, e in PLANTS.items()
                for b, be in BASELINES.items() if _applies(be, e) and p in getattr(be, what)}
    return make


#: The controllers of the comparison, by plant (a view of :data:`PLANTS` and
#: :data:`BASELINES`): the plant's theorem, the theorem with ``alpha_hat``
#: frozen at ``alpha_hat(0) = 0``
#: (:func:`adaptive_hinf.baselines.frozen_adaptation`; e.g.
#: ``'theorem1_frozen'``), and every baseline the plant has the fields for.
CONTROLLERS: Mapping[str, tuple[str, ...]] = _View(_controllers)
#: The one gain of each baseline that the tuning sets (:func:`tune`), a view
#: of :data:`BASELINES`: the certainty-equivalence ``kd``, the sliding-mode
#: ``boundary_layer``, the linear H-infinity ``rho``.  The others have none.
TUNING_KNOBS: Mapping[str, str] = _View(
    lambda: {b: e.knob for b, e in BASELINES.items() if e.knob is not None})


# --- the toolbox's plants ------------------------------------------------------------

_CART_NOMINAL = (1.0, 0.3)     # m_c, m_p of the nominal model
_CART_M_MAX = 1.1              # the bounds (27)' m_max
_GT_MEAN = (0.0, 2.0, 1.2)
_GT_AMPLITUDE = (6.0, 2.0, 1.0)
_GT_ALPHA = 6.75      # max ||theta(t)|| of the paper's theta(t), 6.731, rounded up


def _multisine_law(seed: int, corner: float, mean: float, amplitude: float,
                   components: int = 8) -> TimeLaw:
    """``mean + amplitude r(t)`` as a law, r a non-periodic function of t with
    values in [-1, 1]: the mean of ``components`` sinusoids with the
    frequencies and phases of :func:`adaptive_hinf.random_disturbance`."""
    w, ph = multisine_frequencies(seed, corner, components, 10.0 * corner)
    terms = " + ".join(f"sin(w{k} * t + p{k})" for k in range(components))
    coeffs = {**{f"w{k}": float(v) for k, v in enumerate(w)},
              **{f"p{k}": float(v) for k, v in enumerate(ph)}}
    return TimeLaw(f"mean + amplitude * (({terms}) / {float(components)!r})",
                   "a bounded multisine", mean=mean, amplitude=amplitude, **coeffs)


def _cart_mass_laws(variation: str, seed: int, omega: float, amplitude: float,
                    pole_mass_scale: float) -> tuple[TimeLaw, TimeLaw]:
    """The cart's masses of a comparison run: ``m_c`` about the nominal 1 kg,
    sinusoidal or a bounded multisine, ``m_p`` the paper's profile scaled."""
    mc, mp = cart_masses(_CART_NOMINAL[0], amplitude, omega, pole_mass_scale)
    if variation == "random":
        mc = _multisine_law(seed, omega, _CART_NOMINAL[0], amplitude)
    return mc, mp


def _cart_scenario(omega: float, amplitude: float, pole_mass_scale: float) -> Scenario:
    return cart_pendulum_scenario(1, 0.3, cart_mass_amplitude=amplitude,
                                  cart_mass_frequency=omega, pole_mass_scale=pole_mass_scale)


def _cart_random(seed: int, omega: float, amplitude: float,
                 pole_mass_scale: float) -> ControlAffinePlant:
    mc, mp = _cart_mass_laws("random", seed, omega, amplitude, pole_mass_scale)
    return cart_pendulum(cart_mass=mc, pole_mass=mp)


def _cart_amplitude(amplitude: float) -> None:
    if not amplitude < _CART_NOMINAL[0]:
        raise ValueError(f"amplitude (the cart_mass_amplitude a) must be < "
                         f"{_CART_NOMINAL[0]:g} kg for the cart-pendulum (m_c(t) = 1 + a "
                         f"sin(omega t) stays positive), got {amplitude!r}")


def _cart_nominal() -> ControlAffinePlant:
    return cart_pendulum(cart_mass=_CART_NOMINAL[0], pole_mass=_CART_NOMINAL[1])


def _cart_design_set(kw: dict, T: float) -> str:
    """The cart family's own check of ``m_p <= m_c <= m_max``, on the run's laws."""
    mc, mp = _cart_mass_laws(kw["variation"], kw["seed"], kw["omega"], kw["amplitude"],
                             kw["pole_mass_scale"])
    return CART_PENDULUM.check_design_set({"cart_mass": mc, "pole_mass": mp}, T,
                                          m_max=_CART_M_MAX,
                                          samples=get_default("simulate.npoints"))


def _base_disturbance(base: Scenario, seed: int) -> ct.InputOutputSystem:
    return base.blocks["disturbance"]


def _cart_random_disturbance(base: Scenario, seed: int) -> ct.InputOutputSystem:
    return random_disturbance(math.sqrt(2.0), 5.0, seed=seed)


def _cart_chirp(base: Scenario, seed: int) -> ct.InputOutputSystem:
    return chirp_disturbance(2.0, 0.5, 20.0, 20.0)


def _gt_scenario(omega: float, amplitude: float, pole_mass_scale: float) -> Scenario:
    amps = tuple(amplitude * a for a in _GT_AMPLITUDE)
    return genesio_tesi_scenario(theta_amplitude=amps, theta_frequency=(omega,) * 3)


def _gt_random(seed: int, omega: float, amplitude: float,
               pole_mass_scale: float) -> ControlAffinePlant:
    amps = tuple(amplitude * a for a in _GT_AMPLITUDE)
    a, b, c = (_multisine_law(seed + i, omega, _GT_MEAN[i], amps[i]) for i in range(3))
    return genesio_tesi(a=a, b=b, c=c)


def _gt_random_disturbance(base: Scenario, seed: int) -> ct.InputOutputSystem:
    return random_disturbance(0.5 / math.sqrt(2.0), 2.0, seed=seed)


def _gt_chirp(base: Scenario, seed: int) -> ct.InputOutputSystem:
    return chirp_disturbance(0.5, 0.2, 10.0, 60.0)


def _gt_theta(s: Scenario, t: np.ndarray) -> np.ndarray:
    """theta(t) read through ``f(X, t) = -a x1 - b x2 - c x3 + x1^2`` at unit vectors."""
    f = s.blocks["plant"].f
    return np.array([[-(f(np.array(e), tk) - e[0]) for e in
                      ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))] for tk in t])


register_plant(ComparisonPlant(
    "cart_pendulum", "the cart-pendulum", "theorem1", _cart_scenario, omega=2.0,
    amplitude=0.1,
    disturbances={"periodic": _base_disturbance, "random": _cart_random_disturbance,
                  "chirp": _cart_chirp},
    initial_state={"plant": [0.05, 0.0]}, random_variation=_cart_random,
    check_amplitude=_cart_amplitude, pole_mass=True, regressor=cart_pendulum_regressor,
    estimates=(1.3, 0.3), adaptation_gain=0.5, alpha=0.5, disturbance_bound=2.0,
    nominal=_cart_nominal, design_set=_cart_design_set))
register_plant(ComparisonPlant(
    "genesio_tesi", "Genesio-Tesi", "theorem2", _gt_scenario, omega=1.0, amplitude=1.0,
    disturbances={"periodic": _base_disturbance, "random": _gt_random_disturbance,
                  "chirp": _gt_chirp},
    initial_state={"plant": [-2.0, 2.0, -2.0], "reference": [0.0, -1.0, 1.0]},
    random_variation=_gt_random, regressor=genesio_tesi_regressor, estimates=_GT_MEAN,
    adaptation_gain=0.2, alpha=_GT_ALPHA, disturbance_bound=0.5, theta=_gt_theta))


# --- the toolbox's baselines ---------------------------------------------------------

#: The values :func:`tune` chooses from: 36 values from 1e-4 to 1e3, five a decade.
TUNING_GRID = tuple(float(v) for v in np.logspace(-4.0, 3.0, 36))

#: The corner frequency (rad/s) of the first-order actuator behind which
#: :data:`TUNED_GAINS_LAGGED` were tuned.
ACTUATOR_LAG = 20.0


def _ce_build(plant: ComparisonPlant, base: Scenario, gain: float):
    assert plant.regressor is not None and plant.estimates is not None \
        and plant.adaptation_gain is not None      # its requires
    ctrl = certainty_equivalence_controller(plant.regressor(), base.design["P"], kd=gain,
                                            gamma=plant.adaptation_gain)
    return ctrl, list(plant.estimates)


def _smc_build(plant: ComparisonPlant, base: Scenario, gain: float):
    assert plant.alpha is not None and plant.disturbance_bound is not None   # its requires
    return sliding_mode_controller(base.design["bounds"], base.design["P"], alpha=plant.alpha,
                                   disturbance_bound=plant.disturbance_bound,
                                   boundary_layer=gain), None


def _fl_build(plant: ComparisonPlant, base: Scenario, gain: float):
    assert plant.nominal is not None
    return feedback_linearizing_controller(plant.nominal(), base.design["K"]), None


def _lh_build(plant: ComparisonPlant, base: Scenario, gain: float):
    assert plant.nominal is not None
    return linear_hinf_controller(plant.nominal(), base.design["K"], rho=gain), None


def _smc_design_set(s: Scenario, plant: ComparisonPlant, T: float, response) -> str:
    """The sliding mode's own assumptions: ``|d| <= D`` and, where the plant
    gives theta(t), ``||theta(t)|| <= alpha``."""
    t = np.linspace(0.0, T, get_default("simulate.npoints"))
    why = []
    if response is not None:
        d = np.asarray(response.outputs[list(response.output_labels).index("d")])
        td = np.asarray(response.time)
    else:
        blk = s.blocks["disturbance"]
        d = np.array([float(np.asarray(blk.output(tk, np.zeros(blk.nstates),
                                                  np.zeros(0))).ravel()[0]) for tk in t])
        td = t
    D = s.blocks["controller"].design["disturbance_bound"]
    if np.abs(d).max() > D:
        k = int(np.argmax(np.abs(d)))
        why.append(f"|d(t)| reaches {abs(d[k]):.4g} > D = {D:g} (t = {td[k]:.3g} s)")
    if plant.theta is not None:
        th = plant.theta(s, t)
        nrm = np.sqrt((th * th).sum(axis=1))
        alpha = s.blocks["controller"].design["alpha"]
        if nrm.max() > alpha:
            k = int(np.argmax(nrm))
            why.append(f"||theta(t)|| reaches {nrm[k]:.4g} > alpha = {alpha:g} "
                       f"(t = {t[k]:.3g} s)")
    return "; ".join(why)


# The tuned gains and limits: see TUNED_GAINS, TUNED_LIMITS and TUNED_GAINS_LAGGED.
register_baseline(ComparisonBaseline(
    "certainty_equivalence", _ce_build, requires=("regressor", "estimates", "adaptation_gain"),
    knob="kd",
    tuned_gains={"cart_pendulum": TUNING_GRID[28],      # kd = 10^1.6
                 "genesio_tesi": TUNING_GRID[29]},      # kd = 10^1.8
    tuned_gains_lagged={"cart_pendulum": TUNING_GRID[31],   # kd = 10^2.2
                        "genesio_tesi": TUNING_GRID[34]}))  # kd = 10^2.8
register_baseline(ComparisonBaseline(
    "sliding_mode", _smc_build, requires=("alpha", "disturbance_bound"),
    knob="boundary_layer",
    tuned_gains={"cart_pendulum": TUNING_GRID[0],       # boundary layer 1e-4
                 "genesio_tesi": TUNING_GRID[0]},       # boundary layer 1e-4
    tuned_gains_lagged={"cart_pendulum": TUNING_GRID[3],    # boundary layer 10^-3.4
                        "genesio_tesi": TUNING_GRID[8]},    # boundary layer 10^-2.4
    tuned_limits={"cart_pendulum": 3.753}, uses_bounds=True, design_set=_smc_design_set))
register_baseline(ComparisonBaseline(
    "feedback_linearizing", _fl_build, requires=("nominal",)))
register_baseline(ComparisonBaseline(
    "linear_hinf", _lh_build, requires=("nominal",), knob="rho",
    tuned_gains={"cart_pendulum": TUNING_GRID[14]},         # rho = 10^-1.2
    tuned_gains_lagged={"cart_pendulum": TUNING_GRID[13]}))  # rho = 10^-1.4

#: The gains :func:`tune` chose (``TUNING_GRID[k]``), the defaults of
#: :func:`comparison_scenario`, by ``(plant, baseline)``: a view of the
#: ``tuned_gains`` of the entries of :data:`BASELINES`.  Both sliding modes
#: sit at the grid's lower edge: in these models (no sampling, no unmodelled
#: dynamics) a thinner boundary layer lowers the late error about in
#: proportion and costs no peak ``|u|``.
TUNED_GAINS: Mapping[tuple[str, str], float] = _View(_tuned("tuned_gains"))
#: The saturation :func:`tune` gave a baseline that no gain keeps within the
#: budget (``u_max`` of :func:`comparison_scenario`), a view of the
#: ``tuned_limits`` of the entries of :data:`BASELINES`: the cart-pendulum's
#: sliding mode demands ``k(X(0))/b(X(0)) = 4.58 N`` at t = 0 whatever its
#: boundary layer (below 0.65), against Theorem 1's peak of 3.7534 N; the
#: limit is that budget rounded down.
TUNED_LIMITS: Mapping[tuple[str, str], float] = _View(_tuned("tuned_limits"))
#: The gains ``tune(plant, controller, actuator_lag=ACTUATOR_LAG)`` chose
#: (``TUNING_GRID[k]``), a view of the ``tuned_gains_lagged`` of the
#: entries of :data:`BASELINES`: behind the actuator every
#: baseline keeps within the budget unsaturated and no gain sits at the
#: grid's edge.  With an ideal actuator the sliding modes' thinnest layer
#: wins; behind this one it chatters, and a thinner layer needs more
#: evaluations: on Genesio-Tesi 153,000 at 10^-2.4, 210,000 at 10^-2.6 and
#: 346,000 at 10^-3.  10^-2.6 sits at the tuning's budget
#: (:data:`TUNING_MAX_EVALUATIONS`), so it finishes within it on some
#: processors and not on others; the stored layer is the thinnest that
#: finishes with a margin, 10^-2.4.
TUNED_GAINS_LAGGED: Mapping[tuple[str, str], float] = _View(_tuned("tuned_gains_lagged"))


# --- one run -------------------------------------------------------------------------

def _choice(value, allowed, what):
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{what} must be one of {list(allowed)}, got {value!r}")
    return value


@scenario_factory
def comparison_scenario(plant: str = "cart_pendulum", controller: str = "theorem1", *,
                        omega: float | None = None, amplitude: float | None = None,
                        disturbance: str = "periodic", variation: str = "sinusoid",
                        seed: int = 0, gain: float | None = None,
                        pole_mass_scale: float = 1.0, u_max: float | None = None,
                        actuator_lag: float | None = None,
                        gains: dict[str, float] | None = None) -> Scenario:
    """One run of the comparison, built from plain values (so it pickles).

    The run is built from the plant's entry (:data:`PLANTS`) and, for a
    baseline, the baseline's (:data:`BASELINES`); the toolbox's two plants:

    Cart-pendulum (Sect. 4.1, T = 20 s): ``m_c(t) = 1 + amplitude sin(omega t)``
    (``variation='sinusoid'``; default 0.1 kg, 2 rad/s: the paper's) or
    ``1 + amplitude r(t)`` (``'random'``: r a non-periodic signal in [-1, 1],
    the mean of 8 sinusoids drawn as for :func:`adaptive_hinf.random_disturbance`
    with corner omega and ``seed``), ``m_p(t)`` the paper's times
    ``pole_mass_scale``, the
    reference ``0.12 sin(pi t/3)``, ``X(0) = [0.05, 0]``; every design uses
    ``K = [2, 2]``, ``P = [[20, 2], [2, 6]]`` and the bounds (27) with
    ``m_max = 1.1`` (the largest cart mass the bounds allow is ``1 + 0.1``).
    Theorem 1 with ``rho = 0.3``, ``r = rho^2``, ``gamma = 0.5``; the nominal
    model of the feedback-linearising baselines ``m_c = 1``, ``m_p = 0.3``
    (the mean of ``m_p(t)`` over 20 s); the certainty-equivalence estimates
    start there, ``theta_hat(0) = [1.3, 0.3]``, with ``gamma = 0.5``; the
    sliding mode has ``alpha = 0.5`` (``eta = m_p/(m_c + m_p) <= 1/2`` where
    ``m_p <= m_c``), ``D = 2``, ``eta = 0.1``.  Disturbances: ``'periodic'``
    ``2 sin 5t`` (Case 1), ``'random'`` :func:`adaptive_hinf.random_disturbance`
    with rms ``sqrt 2`` (the sinusoid's), corner 5 rad/s and ``seed``,
    ``'chirp'`` amplitude 2 from 0.5 to 20 rad/s over 20 s.  The designs
    never change with ``amplitude``, ``omega`` or ``pole_mass_scale``: those
    move the plant, not what the controllers were told.

    Genesio-Tesi (Sect. 4.2, T = 60 s): ``theta_i(t) = mean_i + amplitude
    amp_i sin(omega t + phase_i)`` (``variation='sinusoid'``; amplitude 1
    and omega = 1 rad/s are the paper's) or ``mean_i + amplitude amp_i r_i(t)``
    (``'random'``: r_i a non-periodic signal in [-1, 1], the mean of 8
    sinusoids drawn as for :func:`adaptive_hinf.random_disturbance` with
    corner omega and seed ``seed + i``); Theorem 2 as in the paper; the
    certainty-equivalence estimates start at the mean ``(0, 2, 1.2)`` with
    ``gamma = 0.2``; the sliding mode has ``alpha = 6.75`` (the largest
    ``||theta(t)||`` of the paper's theta), ``D = 0.5``.  Disturbances
    ``0.5 sin 2t``, a random signal of rms ``0.5/sqrt 2`` and corner 2 rad/s,
    a chirp of amplitude 0.5 from 0.2 to 10 rad/s over 60 s.

    Parameters
    ----------
    plant : str, optional
        A plant of :data:`PLANTS` (the toolbox's: ``'cart_pendulum'``,
        ``'genesio_tesi'``); default ``'cart_pendulum'``.
    controller : str, optional
        One of :data:`CONTROLLERS` for the plant; default ``'theorem1'``.
    omega : float, optional
        The parameters' variation frequency (rad/s), >= 0.
    amplitude : float, optional
        Cart: the cart-mass amplitude a (kg), ``0 <= a < 1``; Genesio-Tesi: the
        factor on the paper's amplitudes of theta, >= 0.
    disturbance : {'periodic', 'random', 'chirp'}, optional
        The disturbance (see above); default ``'periodic'``.
    variation : {'sinusoid', 'random'}, optional
        How the cart mass or theta varies; default ``'sinusoid'``.
    seed : int, optional
        Seed (>= 0) of the random disturbance and of a random cart mass or
        theta; default 0.
    gain : float, optional
        The baseline's tuned gain (:data:`TUNING_KNOBS`); default
        :data:`TUNED_GAINS`.
    pole_mass_scale : float, optional
        Cart: the factor on the paper's pole mass ``m_p(t)``
        (:func:`adaptive_hinf.paper_pole_mass`), > 0; default 1.  Beyond about
        1.6 the pole outweighs the cart somewhere on [0, 20 s], outside the set
        ``m_p <= m_c <= m_max`` the bounds (27) assume.  Genesio-Tesi: 1 only.
    u_max : float, optional
        A saturation of the control at ``+-u_max``
        (:func:`adaptive_hinf.saturation` as the loop's actuator), > 0;
        ``math.inf`` for none.  Default :data:`TUNED_LIMITS` (the effort
        budget of a baseline the tuning could not keep within it), else none.
    actuator_lag : float, optional
        The corner frequency w_a (rad/s) of a first-order actuator
        ``w_a/(s + w_a)`` between the controller (after the saturation, if
        any) and the plant, > 0; default none (an ideal actuator).
    gains : dict, optional
        ``{controller: gain}``: the gain of this run's controller when ``gain``
        is not given (e.g. the gains :func:`tune` chose behind an actuator);
        other controllers' entries are ignored.  Default :data:`TUNED_GAINS`.

    Returns
    -------
    adaptive_hinf.scenario.Scenario
        With ``recipe`` naming this function, for :mod:`adaptive_hinf.sweep`.

    Raises
    ------
    ValueError
        Naming the argument: an unknown ``plant``, ``controller``,
        ``disturbance`` or ``variation``; ``omega`` or ``amplitude`` < 0, a
        cart amplitude >= 1 kg (an amplitude the plant's
        ``check_amplitude`` of :class:`ComparisonPlant` refuses), ``omega = 0`` with
        ``variation='random'`` or that variation for a plant without one;
        ``pole_mass_scale``, ``u_max``, ``actuator_lag`` or a gain not > 0, or
        ``pole_mass_scale`` other than 1 for Genesio-Tesi; ``gain`` for a
        controller without a tuned gain, or ``gains`` not a dict of tuned
        controllers; ``seed`` not an integer >= 0.

    See Also
    --------
    adaptive_hinf.comparison.compare : runs these scenarios over a grid.
    adaptive_hinf.comparison.tune : chooses the baselines' gains.
    adaptive_hinf.paper.cart_pendulum_scenario : the paper's Case 1 it starts from.

    Examples
    --------
    >>> from adaptive_hinf import comparison
    >>> s = comparison.comparison_scenario("cart_pendulum", "sliding_mode", omega=10.0)
    >>> s.name, s.blocks["controller"].kind
    ('cart_pendulum_sliding_mode', 'sliding_mode')
    """
    plant = _choice(plant, PLANTS, "plant")
    entry = PLANTS[plant]
    controller = _choice(controller, CONTROLLERS[plant], "controller")
    disturbance = _choice(disturbance, DISTURBANCES, "disturbance")
    variation = _choice(variation, VARIATIONS, "variation")
    seed = check_seed(seed)
    omega = entry.omega if omega is None else check_positive(omega, "omega", allow_zero=True)
    amplitude = entry.amplitude if amplitude is None else check_positive(
        amplitude, "amplitude", allow_zero=True)
    if entry.check_amplitude is not None:
        entry.check_amplitude(amplitude)
    if variation == "random" and entry.random_variation is None:
        raise ValueError(f"variation: {entry.title} has only 'sinusoid', got 'random'")
    if variation == "random" and not omega > 0:
        raise ValueError("omega must be > 0 for variation='random' (the corner frequency "
                         f"of the random parameters), got {omega!r}")
    mps = check_positive(pole_mass_scale, "pole_mass_scale")
    if not entry.pole_mass and mps != 1.0:
        raise ValueError(f"pole_mass_scale: {entry.title} has no pole mass, got {mps!r}")
    lag_corner = None if actuator_lag is None else check_positive(actuator_lag, "actuator_lag")
    if u_max is None:
        u_max = TUNED_LIMITS.get((plant, controller))
    elif not (isinstance(u_max, (int, float)) and not isinstance(u_max, bool)
              and u_max == math.inf):
        u_max = check_positive(u_max, "u_max")
    knobs = dict(TUNING_KNOBS)
    knob = knobs.get(controller)
    gain_given = gain
    if gains is not None:
        if not isinstance(gains, dict) or not all(
                isinstance(k, str) and k in knobs for k in gains):
            raise ValueError(f"gains must be a dict {{controller: gain}} with controllers "
                             f"among {list(knobs)}, got {gains!r}")
        gains = {k: check_positive(v, f"gains[{k!r}]") for k, v in gains.items()}
        if gain is None and controller in gains:
            gain = gains[controller]
    if gain_given is not None and knob is None:
        raise ValueError(f"gain: the controller {controller!r} has no tuned gain")
    if knob is not None:
        gain = TUNED_GAINS.get((plant, controller), math.nan) if gain is None else \
            check_positive(gain, "gain")
        if not math.isfinite(gain):
            raise ValueError(f"gain: no tuned value for {(plant, controller)}; run tune()")
    base = entry.scenario(omega, amplitude, mps)
    dist = entry.disturbances[disturbance](base, seed)
    K, P, bounds = base.design["K"], base.design["P"], base.design["bounds"]
    x0: dict[str, Sequence[float]] = {k: list(v) for k, v in entry.initial_state.items()}
    plant_block = base.blocks["plant"]
    if variation == "random":
        assert entry.random_variation is not None
        plant_block = entry.random_variation(seed, omega, amplitude, mps)
    adapt = base.blocks["adaptation"]
    theorem = controller in (entry.theorem, entry.theorem + "_frozen")
    if theorem:
        ctrl = base.blocks["controller"]
        if controller != entry.theorem:
            adapt = frozen_adaptation()
    else:
        adapt = frozen_adaptation()
        ctrl, state = BASELINES[controller].build(
            entry, base, math.nan if gain is None else float(gain))
        if state is not None:
            x0["controller"] = state
    blocks = {"plant": plant_block, "reference": base.blocks["reference"],
              "disturbance": dist, "controller": ctrl, "adaptation": adapt}
    limit = None if u_max is None or u_max == math.inf else float(u_max)
    chain: list = []
    if limit is not None:
        chain.append(saturation(limit))
    if lag_corner is not None:
        chain.append(ct.tf([lag_corner], [1.0, lag_corner], name="lag"))
    if chain:
        blocks["actuator"] = chain[0] if len(chain) == 1 else chain
    system = closed_loop(**blocks)
    return Scenario(
        name=f"{plant}_{controller}", system=system,
        initial_state=initial_state_of(system, x0), T=base.T,
        error_components=base.error_components, blocks=blocks,
        design={**(base.design if theorem else {}),
                "K": K, "P": P, "bounds": bounds, "gain": gain, "knob": knob,
                "u_max": limit, "actuator_lag": lag_corner,
                "theta": theorem_theta(plant_block)},
        description=f"{plant}, {controller}, omega = {omega:g} rad/s, amplitude = "
                    f"{amplitude:g}, disturbance {disturbance}, variation {variation}"
                    + (f", pole mass x {mps:g}" if mps != 1.0 else "")
                    + (f", |u| <= {limit:g}" if limit is not None else "")
                    + (f", actuator lag {lag_corner:g} rad/s" if lag_corner else ""))


#: The evaluation budget of each tuning run: a run that needs more (a boundary
#: layer too thin for the actuator, which chatters) does not succeed.
TUNING_MAX_EVALUATIONS = 200_000


def _tuning_runs(plant, controller, values, u_max, lag):
    tried = []
    for g in values:
        s = comparison_scenario(plant, controller, gain=g,
                                u_max=math.inf if u_max is None else u_max, actuator_lag=lag)
        try:
            with warnings.catch_warnings():   # a diverging run overflows: it is recorded
                warnings.simplefilter("ignore", RuntimeWarning)
                m = s.metrics(s.simulate(max_evaluations=TUNING_MAX_EVALUATIONS))
            tried.append((g, m["max_abs_u"], m["max_abs_error_last_5s"]))
        except SimulationError:
            tried.append((g, math.nan, math.nan))
    return tried


def tune(plant: str, controller: str, *, target: float | None = None,
         grid: Sequence[float] = TUNING_GRID, actuator_lag: float | None = None) -> dict:
    """The tuning rule: the baseline's one gain (:data:`TUNING_KNOBS`), chosen
    once, on the paper's case, within the theorem's control effort.

    The paper's case is :func:`comparison_scenario` with its defaults (the
    cart-pendulum's Case 1; Genesio-Tesi as in Sect. 4.2).  Every value of
    ``grid`` is run there, without a saturation; among the runs that succeed
    (within :data:`TUNING_MAX_EVALUATIONS` evaluations) with a peak ``|u|`` at
    most ``target`` (default: the peak ``|u|`` of Theorem 1, ``rho = 0.3``, or
    of Theorem 2 on the same case), the one with
    the smallest late error (``max_abs_error_last_5s``) is chosen: the best
    the baseline does within the same effort.  When no value keeps within the
    budget, the budget is imposed: every value is run again with the control
    saturated at ``+-target`` (``u_max``), and the one with the smallest late
    error among the runs that succeed is chosen.  The peak ``|u|`` is not
    monotone in the gains (a weak gain lets the pendulum fall, which costs
    effort too), hence a grid, not a bisection.

    Parameters
    ----------
    plant : str
        A plant of :data:`PLANTS`.
    controller : str
        A baseline with a knob (:data:`TUNING_KNOBS`; the toolbox's:
        ``'certainty_equivalence'``, ``'sliding_mode'``, ``'linear_hinf'``),
        compared on ``plant`` (:data:`CONTROLLERS`).
    target : float, optional
        The budget on the peak ``|u|`` (the plant's input unit, N for the
        cart), > 0; default the theorem's.
    grid : sequence of float, optional
        The values tried, each > 0; default :data:`TUNING_GRID`.
    actuator_lag : float, optional
        Tune behind a first-order actuator of this corner frequency (rad/s;
        :func:`comparison_scenario`); the default budget is then the theorem's
        peak ``|u|`` behind the same actuator.  Default: an ideal actuator (how
        :data:`TUNED_GAINS` were chosen).

    Returns
    -------
    dict
        ``'gain'``, ``'within_budget'`` (bool: a value kept within it
        unsaturated), ``'u_max'`` (the saturation imposed, or None),
        ``'at_edge'`` (bool: the gain is the grid's smallest or largest
        value), ``'target'``, ``'max_abs_u'`` and ``'max_abs_error_last_5s'``
        of the chosen run, and ``'tried'``: ``(gain, max_abs_u,
        max_abs_error_last_5s)`` for every value, unsaturated (NaN for a run
        that failed), and ``'tried_saturated'`` the same with the
        saturation (empty when none was needed).

    Raises
    ------
    ValueError
        If ``plant`` or ``controller`` is unknown or not compared on that
        plant, ``grid`` is not a non-empty sequence of gains > 0, ``target``
        or ``actuator_lag`` is not > 0, or no value of the grid gives a run
        that succeeds within the budget, saturated or not.

    See Also
    --------
    adaptive_hinf.comparison.TUNED_GAINS : what this rule chose.
    adaptive_hinf.comparison.comparison_scenario : the runs it makes.
    adaptive_hinf.comparison.compare : uses the tuned gains.

    Examples
    --------
    >>> from adaptive_hinf import comparison
    >>> res = comparison.tune("cart_pendulum", "linear_hinf", grid=[0.1, 0.3, 1.0])
    >>> res["gain"], res["within_budget"], res["u_max"], res["at_edge"]
    (0.1, True, None, True)
    """
    plant = _choice(plant, PLANTS, "plant")
    controller = _choice(controller, TUNING_KNOBS, "controller")
    if controller not in CONTROLLERS[plant]:
        raise ValueError(f"controller {controller!r} is not compared on {plant!r}")
    if isinstance(grid, (str, bytes)) or not hasattr(grid, "__iter__"):
        raise ValueError(f"grid must be a sequence of gains > 0, got {grid!r}")
    values = [check_positive(g, "grid") for g in grid]
    if not values:
        raise ValueError("grid must hold at least one gain")
    lag = None if actuator_lag is None else check_positive(actuator_lag, "actuator_lag")
    if target is None:
        s = comparison_scenario(plant, PLANTS[plant].theorem, actuator_lag=lag)
        target = s.metrics(s.simulate())["max_abs_u"]
    target = check_positive(target, "target")
    tried = _tuning_runs(plant, controller, values, None, lag)
    within = [t for t in tried if math.isfinite(t[1]) and t[1] <= target]
    saturated: list = []
    if not within:
        saturated = _tuning_runs(plant, controller, values, target, lag)
        within = [t for t in saturated if math.isfinite(t[1])]
    if not within:
        raise ValueError(f"grid: no value of {TUNING_KNOBS[controller]} gives a run of "
                         f"{controller} on {plant} that succeeds within the budget "
                         f"{target:g}, saturated or not")
    best = min(within, key=lambda t: t[2])
    return {"gain": best[0], "within_budget": not saturated,
            "u_max": target if saturated else None,
            "at_edge": best[0] in (min(values), max(values)), "target": target,
            "max_abs_u": best[1], "max_abs_error_last_5s": best[2], "tried": tried,
            "tried_saturated": saturated}


#: Default frequencies of the parameters' variation (rad/s) of :func:`compare`.
DEFAULT_OMEGA = (0.01, 0.1, 1.0, 10.0, 100.0)


@dataclass
class ComparisonResult:
    """The runs of :func:`compare`.

    Made by :func:`compare`; each parameter is kept as the attribute of the
    same name.

    Parameters
    ----------
    plant : str
        ``'cart_pendulum'`` or ``'genesio_tesi'``.
    sweep : adaptive_hinf.sweep.SweepResult
        The runs, as the sweep made them (records, errors on a common grid).
    u_max : float or None, optional
        The saturation :func:`compare` was given (N for the cart; None, the
        default: each controller's :data:`TUNED_LIMITS`).
    actuator_lag : float or None, optional
        The corner frequency (rad/s) of the actuator :func:`compare` was
        given (None, the default: ideal).

    See Also
    --------
    adaptive_hinf.comparison.compare : makes it.
    adaptive_hinf.sweep.SweepResult : the runs it holds.

    Examples
    --------
    >>> from adaptive_hinf import comparison
    >>> res = comparison.compare("cart_pendulum", controllers=["theorem1"], omega=[2.0],
    ...                         disturbance=["periodic"], T=0.5)
    >>> [[r["controller"], r["omega"], r["success"]] for r in res.rows()]
    [['theorem1', 2.0, True]]
    """

    plant: str
    sweep: SweepResult
    u_max: float | None = None
    actuator_lag: float | None = None

    def __len__(self) -> int:
        return len(self.sweep.records)

    def rows(self) -> list[dict]:
        """The runs as a table: one row per run, in run order.

        Returns
        -------
        list of dict
            Per run: ``controller``, ``omega``, ``disturbance``,
            ``amplitude``, ``variation``, ``pole_mass_scale``, ``seed``, the
            metrics of ``metrics.json`` (:data:`adaptive_hinf.sweep.METRICS`),
            ``success``, ``reason`` (why a run failed, '' if it did not),
            ``u_max`` (the saturation of the control, ``inf`` for none),
            ``actuator_lag`` (the actuator's corner frequency in rad/s,
            ``inf`` for an ideal one), ``outside_design_set`` and
            ``design_set_violation`` (how the run's plant or disturbance
            leaves the set the designs assume, '' if not).

        See Also
        --------
        ComparisonResult.to_pandas : These rows as a data frame.
        adaptive_hinf.sweep.SweepResult.rows : The sweep's own records, flattened.

        Examples
        --------
        >>> from adaptive_hinf import comparison
        >>> res = comparison.compare("cart_pendulum", controllers=["linear_hinf"],
        ...                         omega=[2.0], disturbance=["chirp"], T=0.5)
        >>> row = res.rows()[0]
        >>> row["controller"], row["u_max"], row["outside_design_set"]
        ('linear_hinf', inf, False)
        """
        out = []
        for r in self.sweep.records:
            row = {k: r.get(k) for k in ("controller", "omega", "disturbance", "amplitude",
                                         "variation", "pole_mass_scale", "seed")}
            row.update({m: r[m] for m in METRICS})
            row["success"] = bool(r["success"])
            row["reason"] = r["message"]
            lim = TUNED_LIMITS.get((self.plant, row["controller"]), math.inf) \
                if self.u_max is None else self.u_max
            row["u_max"] = float(lim)
            row["actuator_lag"] = math.inf if self.actuator_lag is None \
                else float(self.actuator_lag)
            row["outside_design_set"] = bool(r.get("outside_design_set", False))
            row["design_set_violation"] = r.get("design_set_violation", "")
            out.append(row)
        return out

    def to_pandas(self) -> pandas.DataFrame:
        """The runs as a :class:`pandas.DataFrame` (the ``sweep`` extra).

        Returns
        -------
        pandas.DataFrame
            One row per run, the columns of :meth:`rows`, indexed from 0.

        Raises
        ------
        ImportError
            If pandas is not installed.

        See Also
        --------
        ComparisonResult.rows : The same rows as a list of dicts.
        adaptive_hinf.sweep.SweepResult.to_pandas : The sweep's records as a data frame.

        Examples
        --------
        >>> from adaptive_hinf import comparison
        >>> res = comparison.compare("genesio_tesi", controllers=["sliding_mode"],
        ...                         omega=[1.0], disturbance=["periodic"], T=0.5)
        >>> list(res.to_pandas().columns)[:3]
        ['controller', 'omega', 'disturbance']
        """
        try:
            import pandas as pd
        except ImportError:   # pragma: no cover - pandas is in the test extra
            raise ImportError("ComparisonResult.to_pandas needs pandas: install the 'sweep' "
                              'extra, pip install "adaptive-hinf[sweep]"') from None
        return pd.DataFrame(self.rows())


def _values(value, default, what, check):
    vals = default if value is None else value
    if isinstance(vals, (str, bytes)) or not hasattr(vals, "__iter__"):
        raise ValueError(f"{what} must be a sequence, got {value!r}")
    vals = [check(v) for v in vals]
    if not vals:
        raise ValueError(f"{what} must not be empty")
    return vals


#: Default budget of right-hand-side evaluations per run of :func:`compare`:
#: enough for every run of the stated experiments that does not diverge.
COMPARE_MAX_EVALUATIONS = 500_000


def compare(plant: str, *, controllers: Sequence[str] | None = None,
            omega: Sequence[float] | None = None,
            disturbance: Sequence[str] | None = None,
            amplitude: Sequence[float] | None = None,
            variation: Sequence[str] | None = None,
            pole_mass_scale: Sequence[float] | None = None, seed: int = 0,
            T: float | None = None, workers: int | None = None,
            executor: concurrent.futures.Executor | None = None,
            progress: bool = False, u_max: float | None = None,
            actuator_lag: float | None = None, gains: dict[str, float] | None = None,
            max_evaluations: int = COMPARE_MAX_EVALUATIONS) -> ComparisonResult:
    """Theorem 1 or 2 against the baselines, on the same plant, disturbances and effort.

    One run of :func:`comparison_scenario` for every combination of the
    controllers, ``omega``, the disturbances, ``amplitude``, ``variation``
    and ``pole_mass_scale``,
    through :func:`adaptive_hinf.sweep.grid` (so ``workers=N`` runs them in
    N processes and ``executor=`` on any :class:`concurrent.futures.Executor`);
    each baseline with its tuned gain (:data:`TUNED_GAINS`, :func:`tune`).

    Parameters
    ----------
    plant : str
        A plant of :data:`PLANTS`.
    controllers : sequence of str, optional
        Default all of :data:`CONTROLLERS` for the plant.
    omega : sequence of float, optional
        The parameters' variation frequencies (rad/s); default
        :data:`DEFAULT_OMEGA`, 0.01 to 100 rad/s.
    disturbance : sequence of str, optional
        Default :data:`DISTURBANCES` (periodic, random, chirp).
    amplitude : sequence of float, optional
        Default the paper's (cart: a = 0.1 kg, the largest the bounds allow;
        Genesio-Tesi: the factor 1).
    variation : sequence of str, optional
        ``'sinusoid'`` and/or ``'random'`` (the cart mass or theta); default
        ``['sinusoid']``.
    pole_mass_scale : sequence of float, optional
        Cart: factors on the paper's pole mass, each > 0; default ``[1]``.
    seed : int, optional
        Seed of the random signals, default 0.
    T : float, optional
        Horizon (s); default the scenario's (20 s, 60 s).
    workers : int, optional
        Run in the toolbox's own pool of this many processes
        (:func:`adaptive_hinf.sweep.grid`); default in this process.
    executor : concurrent.futures.Executor, optional
        Run on this executor instead (not with ``workers``).
    progress : bool, optional
        A progress bar; default False.
    u_max : float, optional
        Saturate every controller's output at ``+-u_max`` (the same actuator
        for all; ``math.inf``: no saturation for any).  Default: each
        controller's :data:`TUNED_LIMITS` entry, if it has one.
    actuator_lag : float, optional
        Put every controller behind the same first-order actuator of this
        corner frequency (rad/s; :func:`comparison_scenario`).
    gains : dict, optional
        ``{controller: gain}`` instead of :data:`TUNED_GAINS` (e.g. what
        ``tune(..., actuator_lag=...)`` chose).
    max_evaluations : int, optional
        Budget of right-hand-side evaluations per run, default
        :data:`COMPARE_MAX_EVALUATIONS` (the sweeps' default, 200,000, stops
        Theorem 2 on Genesio-Tesi at omega = 100 rad/s near t = 51 s of 60 s:
        that run needs about 243,000; a run that diverges stops earlier).

    Returns
    -------
    ComparisonResult
        Every row says whether the run's plant left the set the designs were
        made for (``outside_design_set``, ``design_set_violation``): the cart's
        ``m_p <= m_c <= m_max = 1.1 kg`` and the sliding modes' ``|d| <= D``,
        Genesio-Tesi's ``||theta(t)|| <= 6.75`` and ``|d| <= D`` (what only
        the sliding mode assumes; the bounds of Theorem 2 hold for every theta).

    Raises
    ------
    ValueError
        Naming the argument: an unknown ``plant``, controller, disturbance or
        variation; an empty sequence; ``omega`` or ``amplitude`` < 0,
        ``pole_mass_scale`` not > 0 (or other than 1 for Genesio-Tesi); and as
        :func:`comparison_scenario` and :func:`adaptive_hinf.sweep.grid`.
    adaptive_hinf.sweep.SweepInterrupted
        If ``executor`` breaks; the finished records are kept.

    See Also
    --------
    adaptive_hinf.comparison.comparison_scenario : one run of the comparison.
    adaptive_hinf.comparison.tune : how the baselines' gains were chosen.
    adaptive_hinf.sweep.grid : what runs the combinations.

    Examples
    --------
    >>> from adaptive_hinf import comparison
    >>> res = comparison.compare("cart_pendulum", controllers=["theorem1", "sliding_mode"],
    ...                         omega=[2.0], disturbance=["random"], T=0.5)
    >>> len(res)
    2
    """
    plant = _choice(plant, PLANTS, "plant")
    entry = PLANTS[plant]
    ctrls = _values(controllers, CONTROLLERS[plant], "controllers",
                    lambda c: _choice(c, CONTROLLERS[plant], "controllers"))
    omegas = _values(omega, DEFAULT_OMEGA, "omega",
                     lambda w: check_positive(w, "omega", allow_zero=True))
    dists = _values(disturbance, DISTURBANCES, "disturbance",
                    lambda d: _choice(d, DISTURBANCES, "disturbance"))
    amps = _values(amplitude, [entry.amplitude], "amplitude",
                   lambda a: check_positive(a, "amplitude", allow_zero=True))
    vars_ = _values(variation, ["sinusoid"], "variation",
                    lambda v: _choice(v, VARIATIONS, "variation"))
    scales = _values(pole_mass_scale, [1.0], "pole_mass_scale",
                     lambda m: check_positive(m, "pole_mass_scale"))
    if not entry.pole_mass and scales != [1.0]:
        raise ValueError(f"pole_mass_scale: {entry.title} has no pole mass, got {scales!r}")
    base = comparison_scenario(plant, ctrls[0], seed=check_seed(seed), u_max=u_max,
                               actuator_lag=actuator_lag, gains=gains)
    if u_max is not None:
        u_max = float(base.recipe[1]["u_max"])
    actuator_lag = base.design["actuator_lag"]
    res = grid(base, {"controller": ctrls, "omega": omegas, "disturbance": dists,
                      "amplitude": amps, "variation": vars_, "pole_mass_scale": scales},
               T=T, workers=workers, executor=executor, progress=progress,
               max_evaluations=max_evaluations)
    for r in res.records:
        r["seed"] = seed
    return ComparisonResult(plant, res, u_max, actuator_lag)


# --- the set the designs assume ----------------------------------------------------

def _comparison_design_set(kw: dict, T: float, response=None) -> str:
    """Why a run of :func:`comparison_scenario` leaves the set its controller's
    bounds assume (for :func:`adaptive_hinf.sweep.register_family`), or ''.

    Only the designs that rest on bounds have such a set: the theorems
    (frozen or not) and the baselines with ``uses_bounds`` take the plant's
    own check (``design_set`` of :class:`ComparisonPlant`: the cart's ``m_p <= m_c
    <= m_max`` of the bounds (27); Theorem 2's bounds hold for every theta);
    a baseline adds its own (``design_set`` of :class:`ComparisonBaseline`: the
    sliding modes' ``|d| <= D`` and ``||theta(t)|| <= alpha``).  The
    certainty-equivalence, feedback-linearising and linear H-infinity designs
    use no bounds."""
    entry, ctrl = PLANTS[kw["plant"]], kw["controller"]
    baseline = BASELINES.get(ctrl) if ctrl not in (entry.theorem,
                                                   entry.theorem + "_frozen") else None
    plant_check = baseline is None or baseline.uses_bounds
    own = baseline is not None and baseline.design_set is not None
    if not ((plant_check and entry.design_set is not None) or own):
        return ""
    why = []
    if plant_check and entry.design_set is not None:
        masses = entry.design_set(kw, T)
        if masses:
            why.append(masses)
    if own:
        assert baseline is not None and baseline.design_set is not None
        s = comparison_scenario(**kw)     # the baseline's design, the plant, d(t)
        extra = baseline.design_set(s, entry, T, response)
        if extra:
            why.append(extra)
    return "; ".join(why)


register_family(_FACTORY, {"omega": Uniform(0.01, 10.0)}, design_set=_comparison_design_set)
