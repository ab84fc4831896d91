"""The paper's scenarios (Section 4), fully configured.

* :func:`cart_pendulum_scenario`: Theorem 1 on the cart-pendulum (Sect. 4.1,
  Figs. 1-2), Case 1 ``d = 2 sin 5t`` or Case 2 ``d = 2 e^{-0.5t} sin 5t``,
  attenuation ``rho = 1`` or ``0.3`` with ``r = rho^2``.
* :func:`genesio_tesi_scenario`: Theorem 2 synchronising two Genesio-Tesi
  systems (Sect. 4.2, Figs. 3-5).

Choices the paper leaves open, made here: the cart gain ``K = [2, 2]`` (printed
"[22]"), ``m_max = 1.1`` kg (the largest cart mass), ``alpha_hat(0) = 0``, a
20 s horizon for the cart and 60 s for Genesio-Tesi; the Genesio-Tesi P is
designed from ``A^T P + P A = -I`` because the printed one is not symmetric.
"""

from __future__ import annotations

import dataclasses
import functools
import warnings
from collections.abc import Callable, Iterator, MutableMapping
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._naming import DesignHintWarning, as_real_array, check_finite, check_positive
from .adaptation import adaptation_law
from .bounds import cart_pendulum_bounds, genesio_tesi_bounds
from .closed_loop import closed_loop
from .closed_loop import initial_state as initial_state_of
from .config import get_default
from .controllers import (
    DEFAULT_SMOOTHING_FLOOR,
    TrackingController,
    adaptive_controller,
    hinf_controller,
)
from .design import (
    check_lyapunov_inequality,
    check_riccati_inequality,
    closed_loop_matrix,
    companion,
    hurwitz_gain,
    solve_lyapunov,
    solve_riccati_inequality,
)
from .models import TimeLaw, sinusoid_law
from .plants import (
    PAPER_CART_MASS,
    PAPER_POLE_MASS,
    ControlAffinePlant,
    cart_pendulum,
    genesio_tesi,
)
from .references import genesio_tesi_drive, sinusoid_reference
from .signals import sinusoid_disturbance
from .simulate import simulate, tracking_metrics

__all__ = ["Scenario", "cart_pendulum_scenario", "genesio_tesi_scenario",
           "SCENARIOS", "scenario", "theorem_theta", "cart_masses", "CART_P",
           "GENESIO_TESI_PRINTED_P", "SMALL_S_RATIO", "initial_sliding_variable",
           "initial_reference"]

#: ``|s(0)|`` below ``SMALL_S_RATIO * delta1`` (with a nonzero initial error) is
#: a design hint: the robust terms act on ``s`` in their smoothed, linear
#: regime.  Measured on the paper's and the gallery's loops: the
#: mass-spring-damper with Q = I has ``|s(0)|/delta1 = 0.038`` and a late error
#: of 86 % of the amplitude (with the tuned Q = 10 I, 0.38 and 1.3 %); every
#: other loop is above 0.13 (the chaotic gyro, 0.13, tracks to 1e-5).  A
#: :class:`~adaptive_hinf.DesignHintWarning` when a scenario is built, a note
#: of ``design.design_report`` when its late error is large.
SMALL_S_RATIO = 0.1

#: P printed in Sect. 4.1 for both attenuation levels.
CART_P = np.array([[20.0, 2.0], [2.0, 6.0]])
#: P printed in Sect. 4.2, exactly as printed (it is not symmetric).
GENESIO_TESI_PRINTED_P = np.array([[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [10.0, 0.0, 5.0]])


@dataclass
class Scenario:
    """A fully configured closed-loop experiment.

    Built by the factories (:func:`cart_pendulum_scenario`,
    :func:`genesio_tesi_scenario`, the tasks of :mod:`adaptive_hinf.gallery`),
    or directly from blocks wired with :func:`adaptive_hinf.closed_loop`.
    Each parameter is kept as the attribute of the same name.

    Parameters
    ----------
    name : str
        Identifier, e.g. ``'cart_pendulum_case1_rho0.3'``.
    system : control.InterconnectedSystem
        The closed loop (no inputs).
    initial_state : numpy.ndarray
        Its full state vector at t = 0 (the plant's states first, in the
        plant's units).
    T : float
        Default horizon (s).
    error_components : tuple of int
        Components of E the metrics are computed on.
    blocks : dict
        The five blocks by role (``'plant'``, ``'reference'``,
        ``'disturbance'``, ``'controller'``, ``'adaptation'``; an
        ``'actuator'`` if any).
    design : dict, optional
        The design values (K, P, Q, rho, r, gamma, ...), for the record;
        default empty.
    description : str, optional
        One line saying what the scenario is; default ``''``.
    recipe : tuple of (str, dict), optional
        What rebuilds the scenario: the factory as ``'module:function'`` and
        its keyword arguments, plain picklable values (see :meth:`Scenario.rebuild`).
        Studies send the recipe, not the blocks, to worker processes.  A
        scenario built from blocks has none (the default ``('', {})``):
        studies then send the scenario itself (it pickles) and vary its
        blocks' parameters and its plant's initial state (:meth:`Scenario.varied`).
    params : dict, optional
        python-control parameter values (``'<block>.<name>'``) that override
        the blocks' own in :meth:`Scenario.simulate` (default empty: the
        blocks' own).

    Warns
    -----
    adaptive_hinf.DesignHintWarning
        When the loop is one of Theorem 1 or 2 with a nonzero initial error
        and ``|s(0)|`` below :data:`SMALL_S_RATIO` times ``delta1``.

    See Also
    --------
    adaptive_hinf.paper.scenario : builds one of the paper's scenarios by name.
    adaptive_hinf.gallery.scenario : builds one of the gallery's tasks by name.
    adaptive_hinf.closed_loop : wires the blocks into ``system``.
    adaptive_hinf.sweep.monte_carlo : studies of a scenario.

    Examples
    --------
    The same experiment with python-control alone:

    >>> import control as ct, numpy as np
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
    >>> r = ct.input_output_response(s.system, np.linspace(0, 1, 11), 0,
    ...                              s.initial_state, solve_ivp_method="LSODA")
    >>> r.states.shape
    (3, 11)
    """

    name: str
    system: ct.InterconnectedSystem
    initial_state: np.ndarray
    T: float
    error_components: tuple
    blocks: dict
    design: dict = field(default_factory=dict)
    description: str = ""
    recipe: tuple = ("", {})
    params: dict = field(default_factory=dict)

    def __post_init__(self):
        found = initial_sliding_variable(self)
        if found is None:
            return
        s0, E0, delta1 = found
        if E0.any() and abs(s0) < SMALL_S_RATIO * delta1:
            warnings.warn(f"scenario {self.name!r}: |s(0)| = {abs(s0):.3g} is below "
                          f"{SMALL_S_RATIO:g} x delta1 = {delta1:g}: the robust terms act "
                          "on this error only through their smoothing; a larger Q (a larger "
                          "P) or a smaller delta1 strengthens them (design.design_report "
                          "says more)", DesignHintWarning, stacklevel=3)

    def parameter_names(self) -> list[str]:
        """The names :meth:`varied` can change.

        Also those a study of a scenario without a recipe can draw or grid
        (:func:`adaptive_hinf.sweep.monte_carlo`).

        Returns
        -------
        list of str
            The loop's python-control parameters (``'<block>.<name>'``), then
            ``'initial_state'``.

        See Also
        --------
        Scenario.varied : The same loop with other values of these.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> names = ah.paper.scenario("genesio_tesi").parameter_names()
        >>> "adaptation.gamma" in names, names[-1]
        (True, 'initial_state')
        """
        return list(self.system.params) + ["initial_state"]

    def varied(self, **values: Any) -> Scenario:
        """The same loop with other parameter values and plant initial state.

        Parameters
        ----------
        **values
            python-control parameters of the loop by their names (e.g.
            ``**{'adaptation.gamma': 2.0}``: see :meth:`parameter_names`), and
            ``initial_state``, the plant's initial state.

        Returns
        -------
        Scenario
            Sharing the blocks; its ``params`` hold the new values.

        Raises
        ------
        ValueError
            If a name is not one of :meth:`parameter_names`, a value is not
            finite, or ``initial_state`` does not hold the plant's n finite
            states.

        See Also
        --------
        Scenario.parameter_names : The names it takes.
        Scenario.rebuild : A new scenario from the recipe (the design
            recomputed).

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("cart_pendulum_case1_rho1")
        >>> v = s.varied(**{"adaptation.gamma": 2.0}, initial_state=[0.1, 0.0])
        >>> v.params, v.initial_state[:2]
        ({'adaptation.gamma': 2.0}, array([0.1, 0. ]))
        """
        known = set(self.system.params)
        unknown = [k for k in values if k not in known and k != "initial_state"]
        if unknown:
            raise ValueError(f"scenario {self.name!r} has no parameter(s) {unknown}; "
                             f"it has {self.parameter_names()}")
        params = {**self.params}
        for key, value in values.items():
            if key != "initial_state":
                params[key] = check_finite(value, key)
        x0 = self.initial_state.copy()
        if "initial_state" in values:
            n = self.blocks["plant"].nstates
            X0 = as_real_array(values["initial_state"], "initial_state").reshape(-1)
            if X0.shape != (n,) or not np.all(np.isfinite(X0)):
                raise ValueError(f"initial_state must be the plant's {n} finite states, "
                                 f"got {values['initial_state']!r}")
            x0[:n] = X0
        return dataclasses.replace(self, initial_state=x0, params=params)

    def rebuild(self, **changes: Any) -> Scenario:
        """A new scenario from ``recipe``, with changes to its keyword arguments.

        Parameters
        ----------
        **changes
            Keyword arguments of the recipe's factory (e.g. ``rho``,
            ``gamma``, ``initial_state`` for
            :func:`cart_pendulum_scenario`), replacing those of the recipe.

        Returns
        -------
        Scenario
            Built afresh by the factory (its design recomputed).

        Raises
        ------
        ValueError
            If the scenario has no recipe (it was built from blocks; use
            :meth:`varied`), and as the factory raises.

        See Also
        --------
        Scenario.varied : The same loop with other parameter values, no
            rebuild.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
        >>> s.rebuild(rho=0.3).name
        'cart_pendulum_case1_rho0.3'
        """
        factory, kwargs = self.recipe
        if not factory:
            raise ValueError(f"scenario {self.name!r} has no recipe to rebuild it from")
        import importlib

        module, _, func = factory.partition(":")
        return getattr(importlib.import_module(module), func)(**{**kwargs, **changes})

    def simulate(self, T: float | None = None, X0: ArrayLike | None = None,
                 **solver_options: Any) -> ct.TimeResponseData:
        """Simulate on [0, T] (default ``self.T``) at 2001 uniform samples.

        Parameters
        ----------
        T : float, optional
            Horizon (s); default ``self.T``.
        X0 : array_like, optional
            Replaces the plant's initial state (the rest of the loop starts as in
            ``initial_state``).
        **solver_options
            Passed to :func:`adaptive_hinf.simulate` (``method``, ``rtol``,
            ``atol``, ``integrator``, ``max_evaluations``, ...); ``params``
            defaults to ``self.params``.

        Returns
        -------
        control.TimeResponseData
            As :func:`adaptive_hinf.simulate` returns it.

        Raises
        ------
        ValueError
            If ``X0`` does not hold the plant's n states (and as
            :func:`adaptive_hinf.simulate`).

        See Also
        --------
        Scenario.metrics : The summary numbers of the response.
        adaptive_hinf.simulate : The simulation it runs.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> r = ah.paper.scenario("cart_pendulum_case1_rho1").simulate(T=0.5, X0=[0.1, 0.0])
        >>> float(r.time[-1]), float(r.states[0, 0])
        (0.5, 0.1)
        """
        T = self.T if T is None else T
        x0 = self.initial_state.copy()
        if X0 is not None:
            n = self.blocks["plant"].nstates
            X0 = np.atleast_1d(np.asarray(X0, dtype=float))
            if X0.shape != (n,):
                raise ValueError(f"X0 must hold the plant's {n} states, got {X0.size}")
            x0[:n] = X0
        if self.params:
            solver_options = {"params": dict(self.params), **solver_options}
        return simulate(self.system, np.linspace(0.0, T, get_default("simulate.npoints")), x0,
                        **solver_options)

    def metrics(self, response: ct.TimeResponseData) -> dict:
        """Metrics of a response on the scenario's ``error_components``.

        Parameters
        ----------
        response : control.TimeResponseData
            A response of this scenario's loop (:meth:`simulate`).

        Returns
        -------
        dict
            ``{name: float}``: see :func:`adaptive_hinf.tracking_metrics`.

        See Also
        --------
        Scenario.simulate : The response these are computed from.
        adaptive_hinf.tracking_metrics : The metrics, on any components.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("cart_pendulum_case1_rho1")
        >>> m = s.metrics(s.simulate(T=0.5))
        >>> m["T"], m["max_abs_u"] > 0
        (0.5, True)
        """
        return tracking_metrics(response, self.error_components)



def initial_reference(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """The reference block's initial state and its outputs at t = 0.

    Parameters
    ----------
    scenario : adaptive_hinf.paper.Scenario
        A scenario whose ``blocks`` hold a ``'reference'`` block.

    Returns
    -------
    xr0 : numpy.ndarray
        The reference block's state in ``scenario.initial_state`` (empty for
        a reference without states).
    yr0 : numpy.ndarray
        Its outputs there, ``[yr, yr', ..., yr^(n)]`` at t = 0 (n + 1 values,
        in the plant's state units).

    See Also
    --------
    adaptive_hinf.paper.initial_sliding_variable : ``s(0)`` from these outputs.
    adaptive_hinf.initial_state : how the full initial state is assembled.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> xr0, yr0 = ah.paper.initial_reference(ah.paper.scenario("genesio_tesi"))
    >>> xr0.tolist(), yr0.round(3).tolist()
    ([0.0, -1.0, 1.0], [0.0, -1.0, 1.0, 1.72])
    """
    ref = scenario.blocks["reference"]
    labels = list(scenario.system.state_labels)
    xr0 = np.array([scenario.initial_state[labels.index(f"{ref.name}_{lab}")]
                    for lab in ref.state_labels]) if ref.nstates else np.zeros(0)
    return xr0, np.asarray(ref.output(0.0, xr0, []), dtype=float)


def initial_sliding_variable(scenario: Scenario) -> tuple[float, np.ndarray, float] | None:
    """``(s(0), E(0), delta1)`` of a loop of Theorem 1 or 2.

    The sliding variable ``B^T P E`` and the tracking error at t = 0 (the
    plant's state against the reference's outputs at its initial state), and
    the smoothing ``delta1`` (the scenario's parameters applied).

    Parameters
    ----------
    scenario : adaptive_hinf.paper.Scenario
        Any scenario; only a loop whose controller is a
        :class:`adaptive_hinf.TrackingController` has a sliding variable.

    Returns
    -------
    tuple of (float, numpy.ndarray, float) or None
        ``s(0)``, ``E(0)`` (n values, in the plant's state units) and
        ``delta1``; None for a loop with another controller or no reference.

    See Also
    --------
    adaptive_hinf.paper.initial_reference : the reference outputs used here.
    adaptive_hinf.paper.SMALL_S_RATIO : the design hint built on ``s(0)``.
    adaptive_hinf.design.design_report : reports the same quantities.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s0, E0, delta1 = ah.paper.initial_sliding_variable(
    ...     ah.paper.scenario("cart_pendulum_case1_rho1"))
    >>> round(s0, 4), E0.round(4).tolist(), delta1    # 2 e1 + 6 e2 with P of Sect. 4.1
    (-0.654, [0.05, -0.1257], 0.5)
    """
    ctrl, ref = scenario.blocks.get("controller"), scenario.blocks.get("reference")
    if not isinstance(ctrl, TrackingController) or ref is None:
        return None
    n = ctrl.order
    _, yr0 = initial_reference(scenario)
    E0 = np.asarray(scenario.initial_state[:n], dtype=float) - yr0[:n]
    key = ctrl._keys["delta1"]
    delta1 = float(scenario.params.get(key, ctrl.params[key]))
    return float(ctrl.P[-1] @ E0), E0, delta1


def _check_rho(rho, what: str = "rho") -> float:
    rho = check_positive(rho, what)
    r = rho * rho
    if not (0 < r < np.inf and 0 < 1.0 / r < np.inf):
        raise ValueError(f"{what} = {rho!r} is out of range: r = {what}^2 = {r!r} under- or "
                         "overflows")
    return rho


def _plain_vector(value, n: int, what: str) -> tuple:
    """``value`` as a tuple of n finite floats (plain data for the recipe)."""
    if isinstance(value, (str, bytes, dict)) or value is None:
        raise ValueError(f"{what} must be {n} finite numbers, got {value!r}")
    arr = as_real_array(value, what)
    if arr.shape != (n,):
        raise ValueError(f"{what} must hold {n} values, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite, got {arr}")
    return tuple(float(v) for v in arr)


def _gain(n: int, poles, K, default: np.ndarray) -> tuple[np.ndarray, object, object]:
    """K from ``poles`` or ``K`` (at most one), Hurwitz-tested; and both as plain data."""
    if poles is not None and K is not None:
        raise ValueError("give poles or K, not both")
    if poles is not None:
        if isinstance(poles, (str, bytes)) or not hasattr(poles, "__len__"):
            raise ValueError(f"poles must be {n} numbers, got {poles!r}")
        Kv = hurwitz_gain(n, poles)
        plain = tuple(complex(p) if complex(p).imag else float(complex(p).real)
                      for p in poles)
        return Kv, plain, None
    if K is not None:
        Kv = np.asarray(_plain_vector(K, n, "K"))
        eig = np.linalg.eigvals(closed_loop_matrix(Kv))
        if np.max(eig.real) >= 0:
            raise ValueError(f"K = {Kv} fails the Hurwitz test: A = Lambda - B K^T has "
                             f"eigenvalues {np.round(eig, 6)}")
        return Kv, None, tuple(float(v) for v in Kv)
    return default.copy(), None, None


def cart_masses(mean: float = 1.0, amplitude: float = 0.1, frequency: float = 2.0,
                pole_mass_scale: float = 1.0) -> tuple[TimeLaw, TimeLaw]:
    """The cart-pendulum's masses as laws of time.

    ``m_c(t) = mean + amplitude sin(frequency t)`` and ``m_p(t)`` =
    ``pole_mass_scale`` times the profile of Sect. 4.1 (kg); the defaults are
    the paper's (:data:`adaptive_hinf.plants.PAPER_CART_MASS`,
    :data:`adaptive_hinf.plants.PAPER_POLE_MASS`).  The values are not
    checked here (:func:`cart_pendulum_scenario` checks them).

    Parameters
    ----------
    mean : float, optional
        Mean cart mass (kg), default 1.
    amplitude : float, optional
        Amplitude of the cart mass's variation (kg), default 0.1.
    frequency : float, optional
        Its angular frequency (rad/s), default 2.
    pole_mass_scale : float, optional
        Factor on the paper's pole-mass profile, default 1.

    Returns
    -------
    cart_mass, pole_mass : adaptive_hinf.TimeLaw
        ``m_c(t)`` and ``m_p(t)`` (kg), callables of t (s).

    See Also
    --------
    adaptive_hinf.cart_pendulum : the plant that takes these laws.
    adaptive_hinf.paper.cart_pendulum_scenario : the scenario built with them.
    adaptive_hinf.paper.theorem_theta : ``eta(t)`` made from them.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> mc, mp = ah.paper.cart_masses(amplitude=0.2)
    >>> round(mc(3.141592653589793 / 4), 6), round(mp(0.0), 6)
    (1.2, 0.25)
    """
    cart = TimeLaw(PAPER_CART_MASS.expression, PAPER_CART_MASS.description,
                   mean=mean, amplitude=amplitude, frequency=frequency)
    pole = TimeLaw(PAPER_POLE_MASS.expression, PAPER_POLE_MASS.description,
                   scale=pole_mass_scale)
    return cart, pole


def theorem_theta(plant: ControlAffinePlant) -> Callable[[float], np.ndarray] | None:
    """theta(t) of the theorems for a plant of the toolbox.

    The plant's ``theta`` attribute, which its family
    (:class:`adaptive_hinf.PlantFamily`) makes from its parameter values (the
    cart's ``eta(t) = m_p(t)/(m_c(t) + m_p(t))``, Sect. 4.1; Genesio-Tesi's
    ``[a(t), b(t), c(t)]``, Sect. 4.2).  Scenarios keep it as
    ``design['theta']``, where :func:`adaptive_hinf.certificates.check` finds
    the true alpha of the plant they were built with.

    Parameters
    ----------
    plant : adaptive_hinf.ControlAffinePlant
        A plant block, e.g. from :func:`adaptive_hinf.cart_pendulum`.

    Returns
    -------
    callable or None
        ``theta(t) -> numpy.ndarray`` (t in s); None for a plant given as
        plain ``f``, ``g``.

    See Also
    --------
    adaptive_hinf.certificates.check : uses it for the true alpha.
    adaptive_hinf.paper.cart_masses : the laws the cart's theta is made from.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> theta = ah.paper.theorem_theta(ah.cart_pendulum(cart_mass=1.0, pole_mass=0.25))
    >>> theta(3.0)
    array([0.2])
    """
    return getattr(plant, "theta", None)


def _design_keywords(gamma, delta1, sigma1, delta2, sigma2, smoothing_floor, strict):
    """The controller's and adaptation law's design values, checked, as floats."""
    gamma = check_positive(gamma, "gamma")
    d1 = check_positive(delta1, "delta1")
    s1 = check_positive(sigma1, "sigma1", allow_zero=True)
    d2 = check_positive(delta2, "delta2")
    s2 = check_positive(sigma2, "sigma2", allow_zero=True)
    fl = check_positive(smoothing_floor, "smoothing_floor", allow_zero=True)
    if fl > 1:
        raise ValueError(f"smoothing_floor must be in [0, 1], got {smoothing_floor!r}")
    if not isinstance(strict, (bool, np.bool_)):
        raise ValueError(f"strict must be True or False, got {strict!r}")
    return gamma, d1, s1, d2, s2, fl, bool(strict)


def cart_pendulum_scenario(case: int = 1, rho: float = 1.0, *, r: float | None = None,
                           gamma: float = 0.5, delta1: float = 0.5, sigma1: float = 0.1,
                           delta2: float = 0.5, sigma2: float = 0.1,
                           smoothing_floor: float = DEFAULT_SMOOTHING_FLOOR,
                           strict: bool = False, poles: ArrayLike | None = None,
                           K: ArrayLike | None = None,
                           P: str | np.ndarray = "paper", m_max: float = 1.1,
                           cart_mass_mean: float = 1.0, cart_mass_amplitude: float = 0.1,
                           cart_mass_frequency: float = 2.0, pole_mass_scale: float = 1.0,
                           disturbance_amplitude: float = 2.0,
                           disturbance_frequency: float = 5.0,
                           initial_state: ArrayLike = (0.05, 0.0)) -> Scenario:
    """Theorem 1 on the cart-pendulum of Section 4.1.

    Plant (26) with ``l = 0.3`` m, ``g = 9.8`` m/s^2 and the time-varying
    masses of Sect. 4.1; reference ``yr = 0.12 sin(pi t/3)``; ``K = [2, 2]``,
    ``Q = 2 I``, ``P = [[20, 2], [2, 6]]``, ``r = rho^2``, ``gamma = 0.5``,
    ``delta_i = 0.5``, ``sigma_i = 0.1``; ``X(0) = [0.05, 0]``,
    ``alpha_hat(0) = 0``; T = 20 s.  Every keyword after ``rho`` changes one
    design value or one physical quantity from the paper's (the defaults);
    studies (:mod:`adaptive_hinf.sweep`) vary them by name.

    Parameters
    ----------
    case : {1, 2}
        1: ``d = 2 sin 5t`` (bounded); 2: ``d = 2 e^{-0.5t} sin 5t`` (bounded
        and square integrable).
    rho : float
        Attenuation level (the paper shows 1 and 0.3).
    r : float, optional
        H-infinity gain of (8); default ``rho^2`` (the paper's choice).
    gamma : float, optional
        Adaptation gain of (10), default 0.5.
    delta1, sigma1, delta2, sigma2 : float, optional
        Smoothing terms ``delta_i e^{-sigma_i t}``, default 0.5 and 0.1.
    smoothing_floor : float, optional
        Floor under ``e^{-sigma_i t}`` (see :func:`adaptive_hinf.hinf_controller`;
        the default 1e-3 acts only after 69 s, beyond the paper's horizon).
    strict : bool, optional
        The paper's control law exactly: no floor under the smoothing terms.
    poles, K : optional
        The eigenvalues of ``A = Lambda - B K^T`` (K by pole placement) or K
        itself; default ``K = [2, 2]`` (poles ``-1 +- 1j``).  A K for which A is
        not Hurwitz is refused.
    P : {'paper', 'riccati'} or array_like, optional
        ``'paper'`` (default): the printed ``[[20, 2], [2, 6]]``;
        ``'riccati'``: the smallest P solving (6)
        (:func:`adaptive_hinf.design.solve_riccati_inequality`); or a 2 x 2
        matrix.  A P for which (6) fails is refused with the reason.
    m_max : float, optional
        The bound on the cart mass in ``b(X)`` (kg), default 1.1.
    cart_mass_mean, cart_mass_amplitude, cart_mass_frequency : float, optional
        ``m_c(t) = mean + amplitude sin(frequency t)`` (kg, kg, rad/s);
        default the paper's ``1 + 0.1 sin 2t``.
    pole_mass_scale : float, optional
        ``m_p(t)`` is this factor times the paper's profile
        (:func:`adaptive_hinf.paper_pole_mass`); default 1.
    disturbance_amplitude, disturbance_frequency : float, optional
        ``d = amplitude sin(frequency t)`` (times ``e^{-0.5t}`` in case 2);
        default 2 and 5 rad/s.
    initial_state : sequence of 2 floats, optional
        ``X(0) = [x1(0), x2(0)]`` (rad, rad/s), ``|x1(0)| < pi/2``; default
        ``[0.05, 0]``.

    Returns
    -------
    Scenario
        Named ``'cart_pendulum_case<case>_rho<rho>'``, T = 20 s, error
        component 0; its ``recipe`` rebuilds it (:meth:`Scenario.rebuild`).

    Raises
    ------
    ValueError
        Naming the quantity: ``case`` not 1 or 2; ``rho``, ``r``, ``gamma``,
        ``delta_i``, ``m_max``, ``cart_mass_mean`` or
        ``disturbance_frequency`` not > 0 (``sigma_i``,
        ``cart_mass_frequency``, ``pole_mass_scale`` not >= 0,
        ``smoothing_floor`` not in [0, 1]); both ``poles`` and ``K``, or a K
        for which A is not Hurwitz; ``|cart_mass_amplitude| >=
        cart_mass_mean``; ``|x1(0)| >= pi/2``; a P that is not 2 x 2 or for
        which (6) fails.

    See Also
    --------
    adaptive_hinf.paper.scenario : the paper's four cart-pendulum cases by name.
    adaptive_hinf.paper.genesio_tesi_scenario : Theorem 2, Sect. 4.2.
    adaptive_hinf.hinf_controller : the controller of Theorem 1.
    adaptive_hinf.sweep.grid : studies over these keywords.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(case=1, rho=0.3)
    >>> s.name, s.design["r"]
    ('cart_pendulum_case1_rho0.3', 0.09)
    >>> ah.paper.cart_pendulum_scenario(gamma=2.0, cart_mass_amplitude=0.2).design["gamma"]
    2.0
    """
    if case not in (1, 2) or isinstance(case, bool):
        raise ValueError(f"case must be 1 or 2, got {case!r}")
    case = int(case)
    rho = _check_rho(rho)
    r_given = r
    r = rho * rho if r is None else check_positive(r, "r")
    if not 0 < 1.0 / r < np.inf:
        raise ValueError(f"r = {r_given!r} is out of range: 1/r overflows")
    gamma, d1, s1, d2, s2, fl, strict = _design_keywords(
        gamma, delta1, sigma1, delta2, sigma2, smoothing_floor, strict)
    K, poles_plain, K_plain = _gain(2, poles, K, np.array([2.0, 2.0]))
    m_max = check_positive(m_max, "m_max")
    mc0 = check_positive(cart_mass_mean, "cart_mass_mean")
    mca = check_finite(cart_mass_amplitude, "cart_mass_amplitude")
    mcw = check_positive(cart_mass_frequency, "cart_mass_frequency", allow_zero=True)
    if abs(mca) >= mc0:
        raise ValueError(f"cart_mass_amplitude = {mca!r} must be smaller than "
                         f"cart_mass_mean = {mc0!r}: the cart mass "
                         "m_c(t) = mean + amplitude sin(frequency t) would reach 0")
    mps = check_positive(pole_mass_scale, "pole_mass_scale", allow_zero=True)
    dA = check_finite(disturbance_amplitude, "disturbance_amplitude")
    dw = check_positive(disturbance_frequency, "disturbance_frequency")
    x0 = _plain_vector(initial_state, 2, "initial_state")
    if not abs(x0[0]) < np.pi / 2:
        raise ValueError(f"initial_state: the angle x1(0) = {x0[0]!r} must satisfy "
                         "|x1(0)| < pi/2 (the model (26) and b(X) need cos x1 > 0)")
    Q = 2.0 * np.eye(2)
    A = closed_loop_matrix(K)
    _, B = companion(2)
    if isinstance(P, str) and P == "paper":
        Pm, P_plain = CART_P, "paper"
    elif isinstance(P, str) and P == "riccati":
        Pm, P_plain = solve_riccati_inequality(A, B, Q, rho, r), "riccati"
    elif isinstance(P, str):
        raise ValueError(f"P must be 'paper', 'riccati' or a 2 x 2 matrix, got {P!r}")
    else:
        Pm = as_real_array(P, "P")
        if Pm.shape != (2, 2) or not np.all(np.isfinite(Pm)):
            raise ValueError(f"P must be a finite 2 x 2 matrix, got shape {Pm.shape}")
        P_plain = Pm.tolist()
    check = check_riccati_inequality(Pm, A, B, Q, rho, r)
    if not check.holds:
        which = "the paper's P" if P_plain == "paper" else "P"
        raise ValueError(f"{which} does not satisfy (6) for rho = {rho:g}, "
                         f"r = {r:g}, K = {K}: {check.reason}")
    cart_mass, pole_mass = cart_masses(mc0, mca, mcw, mps)
    bounds = cart_pendulum_bounds(length=0.3, gravity=9.8, m_max=m_max)
    blocks = {
        "plant": cart_pendulum(length=0.3, gravity=9.8, cart_mass=cart_mass,
                               pole_mass=pole_mass),
        "reference": sinusoid_reference(0.12, np.pi / 3.0, 2),
        "disturbance": sinusoid_disturbance(dA, dw, decay=0.0 if case == 1 else 0.5),
        "controller": hinf_controller(bounds, K, Pm, r=r, delta1=d1, sigma1=s1,
                                      delta2=d2, sigma2=s2, smoothing_floor=fl,
                                      strict=strict),
        "adaptation": adaptation_law(gamma),
    }
    system = closed_loop(**blocks)
    x0_full = initial_state_of(system, {"plant": list(x0), "adaptation": 0.0})
    dist = (f"{dA:g} sin {dw:g}t" if case == 1 else f"{dA:g} exp(-0.5 t) sin {dw:g}t")
    return Scenario(
        name=f"cart_pendulum_case{case}_rho{rho:g}", system=system, initial_state=x0_full,
        T=20.0, error_components=(0,), blocks=blocks,
        design={"K": K, "P": Pm, "Q": Q, "rho": rho, "r": r, "gamma": gamma,
                "delta": (d1, d2), "sigma": (s1, s2), "smoothing_floor": fl,
                "bounds": bounds, "check": check, "theta": theorem_theta(blocks["plant"])},
        description=f"cart-pendulum, Theorem 1, case {case} (d = {dist}), rho = {rho:g}",
        recipe=(f"{__name__}:cart_pendulum_scenario",
                {"case": case, "rho": rho, "r": None if r_given is None else r,
                 "gamma": gamma, "delta1": d1, "sigma1": s1, "delta2": d2, "sigma2": s2,
                 "smoothing_floor": fl, "strict": strict, "poles": poles_plain,
                 "K": K_plain, "P": P_plain, "m_max": m_max, "cart_mass_mean": mc0,
                 "cart_mass_amplitude": mca, "cart_mass_frequency": mcw,
                 "pole_mass_scale": mps, "disturbance_amplitude": dA,
                 "disturbance_frequency": dw, "initial_state": x0}))


#: theta(t) = mean + amplitude sin(frequency t + phase) of Sect. 4.2, by component.
_GT_THETA = {"theta_mean": (0.0, 2.0, 1.2), "theta_amplitude": (6.0, 2.0, 1.0),
             "theta_frequency": (1.0, 1.0, 1.0), "theta_phase": (0.0, np.pi / 2, np.pi)}


def genesio_tesi_scenario(P: str | np.ndarray = "lyapunov", validate: bool = True, *,
                          strict: bool = False, gamma: float = 0.2, delta1: float = 2.0,
                          sigma1: float = 0.1, delta2: float = 2.0, sigma2: float = 0.1,
                          smoothing_floor: float = DEFAULT_SMOOTHING_FLOOR,
                          poles: ArrayLike | None = None, K: ArrayLike | None = None,
                          W: ArrayLike | None = None,
                          theta_mean: ArrayLike = (0.0, 2.0, 1.2),
                          theta_amplitude: ArrayLike = (6.0, 2.0, 1.0),
                          theta_frequency: ArrayLike = (1.0, 1.0, 1.0),
                          theta_phase: ArrayLike = (0.0, np.pi / 2, np.pi),
                          disturbance_amplitude: float = 0.5,
                          disturbance_frequency: float = 2.0,
                          initial_state: ArrayLike = (-2.0, 2.0, -2.0),
                          drive_initial_state: ArrayLike = (0.0, -1.0, 1.0)) -> Scenario:
    """Theorem 2 synchronising Genesio-Tesi systems, Section 4.2.

    Drive (28) with ``a = 6, b = 2.92, c = 1.2`` from ``[0, -1, 1]``; response
    (29) with ``theta(t) = [6 sin t, 2(1 + cos t), 1.2 - sin t]`` and
    ``d = 0.5 sin 2t`` from ``[-2, 2, -2]``; ``K = [2, 2, 2]``,
    ``delta_i = 2``, ``sigma_i = 0.1``, ``gamma_a = 0.2``,
    ``alpha_hat_a(0) = 0``; T = 60 s.  The keywords after ``strict`` change
    one design value or one physical quantity from the paper's (the
    defaults); studies (:mod:`adaptive_hinf.sweep`) vary them by name.

    Parameters
    ----------
    P : {'lyapunov', 'paper'} or array_like
        ``'lyapunov'`` (default): P solves ``A^T P + P A = -W``.
        ``'paper'``: the matrix printed in Sect. 4.2, which is not symmetric.
        Or any 3 x 3 matrix.
    validate : bool, optional
        Default True: refuse (``ValueError`` naming the failed check) a P for which
        ``P = P^T > 0, A^T P + P A < 0`` fails.  With ``False`` the scenario
        is built anyway, with a warning, so that its behaviour can be shown.
    strict : bool, optional
        The paper's control law exactly, without the smoothing floor (see
        :func:`cart_pendulum_scenario`).
    gamma : float, optional
        Adaptation gain ``gamma_a`` of (20), default 0.2.
    delta1, sigma1, delta2, sigma2, smoothing_floor : float, optional
        Smoothing terms, default ``delta_i = 2``, ``sigma_i = 0.1``.
    poles, K : optional
        Eigenvalues of ``A = Lambda - B K^T`` or K itself; default
        ``K = [2, 2, 2]``.  A K for which A is not Hurwitz is refused.
    W : array_like, optional
        Weight of ``A^T P + P A = -W`` for ``P = 'lyapunov'``; default I.
    theta_mean, theta_amplitude, theta_frequency, theta_phase : sequences of 3 floats
        ``theta_i(t) = mean_i + amplitude_i sin(frequency_i t + phase_i)``
        for ``theta = [a, b, c]``; the defaults ``(0, 2, 1.2)``,
        ``(6, 2, 1)``, ``(1, 1, 1)`` rad/s, ``(0, pi/2, pi)`` are the paper's
        ``[6 sin t, 2(1 + cos t), 1.2 - sin t]``.
    disturbance_amplitude, disturbance_frequency : float, optional
        ``d = amplitude sin(frequency t)``, default 0.5 and 2 rad/s.
    initial_state, drive_initial_state : sequences of 3 floats, optional
        The response's ``y(0)`` (default ``[-2, 2, -2]``) and the drive's
        ``x(0)`` (default ``[0, -1, 1]``).

    Returns
    -------
    Scenario
        Named ``'genesio_tesi'`` (``P = 'lyapunov'``), ``'genesio_tesi_paper_P'``
        or ``'genesio_tesi_given_P'``; T = 60 s, error components (0, 1, 2).

    Raises
    ------
    ValueError
        Naming the quantity: a design value out of range (as
        :func:`cart_pendulum_scenario`); ``theta_*`` not 3 finite values or a
        negative ``theta_frequency``; a P or W that is not 3 x 3, or W with a
        P other than ``'lyapunov'``; a P failing the Theorem 2 check while
        ``validate`` is True.

    Warns
    -----
    UserWarning
        With ``validate=False``, when P fails the Theorem 2 check.

    See Also
    --------
    adaptive_hinf.paper.scenario : the paper's two Genesio-Tesi scenarios by name.
    adaptive_hinf.paper.cart_pendulum_scenario : Theorem 1, Sect. 4.1.
    adaptive_hinf.adaptive_controller : the controller of Theorem 2.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.paper.genesio_tesi_scenario().design["check"].holds
    True
    >>> ah.paper.genesio_tesi_scenario(theta_amplitude=(9, 2, 1)).name
    'genesio_tesi'
    """
    gamma, d1, s1, d2, s2, fl, strict = _design_keywords(
        gamma, delta1, sigma1, delta2, sigma2, smoothing_floor, strict)
    if not isinstance(validate, (bool, np.bool_)):
        raise ValueError(f"validate must be True or False, got {validate!r}")
    K, poles_plain, K_plain = _gain(3, poles, K, np.array([2.0, 2.0, 2.0]))
    theta = {nm: _plain_vector(v, 3, nm) for nm, v in (
        ("theta_mean", theta_mean), ("theta_amplitude", theta_amplitude),
        ("theta_frequency", theta_frequency), ("theta_phase", theta_phase))}
    if any(w < 0 for w in theta["theta_frequency"]):
        raise ValueError(f"theta_frequency must be >= 0, got {theta['theta_frequency']}")
    dA = check_finite(disturbance_amplitude, "disturbance_amplitude")
    dw = check_positive(disturbance_frequency, "disturbance_frequency")
    y0 = _plain_vector(initial_state, 3, "initial_state")
    xd0 = _plain_vector(drive_initial_state, 3, "drive_initial_state")
    A = closed_loop_matrix(K)
    W_plain = None
    if isinstance(P, str):
        if P == "lyapunov":
            if W is None:
                Wm = np.eye(3)
            else:
                Wm = as_real_array(W, "W")
                if Wm.shape != (3, 3) or not np.all(np.isfinite(Wm)):
                    raise ValueError(f"W must be a finite 3 x 3 matrix, got shape {Wm.shape}")
                W_plain = Wm.tolist()
            Pm, label = solve_lyapunov(A, Wm), "lyapunov"
        elif P == "paper":
            Pm, label = GENESIO_TESI_PRINTED_P.copy(), "paper"
        else:
            raise ValueError(f"P must be 'lyapunov', 'paper' or a 3 x 3 matrix, got {P!r}")
    else:
        Pm, label = as_real_array(P, "P"), "given"
        if Pm.shape != (3, 3) or not np.all(np.isfinite(Pm)):
            raise ValueError(f"P must be a finite 3 x 3 matrix, got shape {Pm.shape}")
    if W is not None and label != "lyapunov":
        raise ValueError("W is the weight of P = 'lyapunov'; give W only with it")
    check = check_lyapunov_inequality(Pm, A)
    if not check.holds:
        msg = f"P ({label}) fails the Theorem 2 check {check.inequality}: {check.reason}"
        if validate:
            raise ValueError(msg + "; pass validate=False to build the scenario anyway")
        warnings.warn(msg + "; Theorem 2 gives no guarantee for this loop",
                      stacklevel=2)
    # theta_i(t) = mean_i + amplitude_i sin(frequency_i t + phase_i), written as laws
    # (the paper's 6 sin t, 2 (1 + cos t), 1.2 - sin t in their closed forms)
    laws = [sinusoid_law(*v) for v in zip(theta["theta_mean"], theta["theta_amplitude"],
                                          theta["theta_frequency"], theta["theta_phase"],
                                          strict=True)]
    plant = genesio_tesi(a=laws[0], b=laws[1], c=laws[2])
    bounds = genesio_tesi_bounds()
    blocks = {
        "plant": plant,
        "reference": genesio_tesi_drive(a=6.0, b=2.92, c=1.2),
        "disturbance": sinusoid_disturbance(dA, dw),
        "controller": adaptive_controller(bounds, K, Pm, delta1=d1, sigma1=s1,
                                          delta2=d2, sigma2=s2, smoothing_floor=fl,
                                          strict=strict, validate=False),
        "adaptation": adaptation_law(gamma),
    }
    system = closed_loop(**blocks)
    x0 = initial_state_of(system, {"plant": list(y0), "reference": list(xd0),
                                   "adaptation": 0.0})
    name = {"lyapunov": "genesio_tesi", "paper": "genesio_tesi_paper_P"}.get(
        label, "genesio_tesi_given_P")
    return Scenario(
        name=name, system=system, initial_state=x0, T=60.0,
        error_components=(0, 1, 2), blocks=blocks,
        design={"K": K, "P": Pm,
                "W": (np.eye(3) if W is None else np.asarray(W_plain))
                if label == "lyapunov" else None,
                "gamma": gamma, "delta": (d1, d2), "sigma": (s1, s2),
                "smoothing_floor": fl, "bounds": bounds, "check": check,
                "theta": theorem_theta(blocks["plant"])},
        description=f"Genesio-Tesi synchronisation, Theorem 2, P = {label}",
        recipe=(f"{__name__}:genesio_tesi_scenario",
                {"P": P if isinstance(P, str) else Pm.tolist(), "validate": bool(validate),
                 "strict": strict, "gamma": gamma, "delta1": d1, "sigma1": s1,
                 "delta2": d2, "sigma2": s2, "smoothing_floor": fl,
                 "poles": poles_plain, "K": K_plain, "W": W_plain, **theta,
                 "disturbance_amplitude": dA, "disturbance_frequency": dw,
                 "initial_state": y0, "drive_initial_state": xd0}))


def _gt_paper() -> Scenario:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return genesio_tesi_scenario(P="paper", validate=False)


class _ScenarioTable(MutableMapping):
    """A table ``{name: factory}`` of scenarios, whose repr says what each builds.

    A mapping as a dict is (``table[name]()`` builds the scenario; iteration,
    ``in``, ``len``, assignment), whose one-line repr reads as a dict of the
    calls each entry makes, e.g. ``{'genesio_tesi':
    genesio_tesi_scenario('lyapunov'), ...}``, instead of the factories' own
    reprs (``functools.partial(<function ...>)``); the API pages show it.  It pickles when its
    factories do (module-level functions and ``functools.partial`` of them).

    Parameters
    ----------
    factories : dict, optional
        ``{name: factory}``, each factory a callable returning a
        :class:`Scenario`.
    calls : dict, optional
        ``{name: text}``: what the repr shows for an entry (default: the
        factory's name, with a partial's arguments).

    See Also
    --------
    adaptive_hinf.paper.SCENARIOS : the paper's table.
    adaptive_hinf.gallery.SCENARIOS : the gallery's table.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> t = ah.paper._ScenarioTable({"mine": ah.gallery.van_der_pol_task})
    >>> t
    {'mine': van_der_pol_task(...)}
    >>> t["mine"](rho=1.0).name, list(t), "mine" in t
    ('van_der_pol', ['mine'], True)
    """

    def __init__(self, factories: dict | None = None, calls: dict | None = None) -> None:
        self._factories: dict[str, Callable[..., Scenario]] = {}
        self._calls: dict[str, str] = {}
        for name, factory in (factories or {}).items():
            self[name] = factory
        self._calls.update({k: v for k, v in (calls or {}).items() if k in self._factories})

    def __getitem__(self, name: str) -> Callable[..., Scenario]:
        return self._factories[name]

    def __setitem__(self, name: str, factory: Callable[..., Scenario]) -> None:
        self._factories[name] = factory
        self._calls[name] = _call_text(factory)

    def __delitem__(self, name: str) -> None:
        del self._factories[name]
        del self._calls[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._factories)

    def __len__(self) -> int:
        return len(self._factories)

    def __repr__(self) -> str:
        body = ", ".join(f"{name!r}: {self._calls[name]}" for name in self._factories)
        return f"{{{body}}}"


def _call_text(factory) -> str:
    """``name(args)`` for a partial, ``name(...)`` for a function of keywords."""
    if isinstance(factory, functools.partial):
        args = [repr(a) for a in factory.args]
        args += [f"{k}={v!r}" for k, v in factory.keywords.items()]
        return f"{getattr(factory.func, '__name__', 'factory')}({', '.join(args)})"
    return f"{getattr(factory, '__name__', type(factory).__name__)}(...)"


#: The six scenarios of the reproduction, by name: ``SCENARIOS[name]()``
#: builds one (as :func:`scenario` does).
SCENARIOS = _ScenarioTable({
    "cart_pendulum_case1_rho1": functools.partial(cart_pendulum_scenario, 1, 1.0),
    "cart_pendulum_case1_rho0.3": functools.partial(cart_pendulum_scenario, 1, 0.3),
    "cart_pendulum_case2_rho1": functools.partial(cart_pendulum_scenario, 2, 1.0),
    "cart_pendulum_case2_rho0.3": functools.partial(cart_pendulum_scenario, 2, 0.3),
    "genesio_tesi": functools.partial(genesio_tesi_scenario, "lyapunov"),
    "genesio_tesi_paper_P": _gt_paper,
}, calls={"genesio_tesi_paper_P": "genesio_tesi_scenario('paper', validate=False)"})


def scenario(name: str) -> Scenario:
    """Build one of :data:`SCENARIOS` by name.

    The paper-P Genesio-Tesi scenario is built without its warning (its P
    fails the Theorem 2 check, as the paper prints it).

    Parameters
    ----------
    name : str
        One of ``list(SCENARIOS)``: ``'cart_pendulum_case1_rho1'``,
        ``'cart_pendulum_case1_rho0.3'``, ``'cart_pendulum_case2_rho1'``,
        ``'cart_pendulum_case2_rho0.3'``, ``'genesio_tesi'``,
        ``'genesio_tesi_paper_P'``.

    Returns
    -------
    Scenario
        A new scenario, with the paper's values.

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`SCENARIOS`.

    See Also
    --------
    adaptive_hinf.paper.cart_pendulum_scenario : the cart-pendulum's factory.
    adaptive_hinf.paper.genesio_tesi_scenario : the Genesio-Tesi factory.
    adaptive_hinf.gallery.scenario : the same for the gallery's tasks.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.paper.scenario("genesio_tesi").T
    60.0
    """
    if not isinstance(name, str) or name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose from {list(SCENARIOS)}")
    return SCENARIOS[name]()
