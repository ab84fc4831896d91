"""The scenario: a fully configured closed-loop experiment, the layer below the
experiments.

A :class:`Scenario` holds a loop wired by :func:`adaptive_hinf.closed_loop`,
its initial state, horizon and blocks by role, its design values and the
recipe that rebuilds it.  The paper's reproduction
(:mod:`adaptive_hinf.paper`), the gallery (:mod:`adaptive_hinf.gallery`), the
comparison, the sweeps and the design assistant all build and study
scenarios; none of them is needed to make one from blocks.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import warnings
from collections.abc import Callable, Iterator, MutableMapping
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._checks import as_real_array, check_finite
from ._errors import DesignHintWarning
from .config import get_default
from .controllers import TrackingController
from .simulate import simulate, tracking_metrics

__all__ = ["Scenario", "ScenarioTable", "SMALL_S_RATIO", "initial_reference",
           "initial_sliding_variable", "scenario_factory", "factory_keywords",
           "keyword_value", "loop_keywords"]

#: ``|s(0)|`` below ``SMALL_S_RATIO * delta1`` (with a nonzero initial error) is
#: a design hint: the robust terms act on ``s`` in their smoothed, linear
#: regime.  Measured on the paper's and the gallery's loops: the
#: mass-spring-damper with Q = I has ``|s(0)|/delta1 = 0.038`` and a late error
#: of 86 % of the amplitude (with the tuned Q = 10 I, 0.38 and 1.3 %); every
#: other loop is above 0.13 (the chaotic gyro, 0.13, tracks to 1e-5).  A
#: :class:`~adaptive_hinf.DesignHintWarning` when a scenario is built, a note
#: of ``design.design_report`` when its late error is large.
SMALL_S_RATIO = 0.1



@dataclass
class Scenario:
    """A fully configured closed-loop experiment.

    Built by the factories (:func:`~adaptive_hinf.paper.cart_pendulum_scenario`,
    :func:`~adaptive_hinf.paper.genesio_tesi_scenario`, the tasks of :mod:`adaptive_hinf.gallery`),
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
            :func:`~adaptive_hinf.paper.cart_pendulum_scenario`), replacing those of the recipe;
            a field of one of its records by name (``delta1``, or
            ``'smoothing.delta1'``) changes that field of the recipe's record
            (:func:`scenario_factory`).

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
    scenario : adaptive_hinf.scenario.Scenario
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
    adaptive_hinf.scenario.initial_sliding_variable : ``s(0)`` from these outputs.
    adaptive_hinf.initial_state : how the full initial state is assembled.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> xr0, yr0 = ah.scenario.initial_reference(ah.paper.scenario("genesio_tesi"))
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
    scenario : adaptive_hinf.scenario.Scenario
        Any scenario; only a loop whose controller is a
        :class:`adaptive_hinf.TrackingController` has a sliding variable.

    Returns
    -------
    tuple of (float, numpy.ndarray, float) or None
        ``s(0)``, ``E(0)`` (n values, in the plant's state units) and
        ``delta1``; None for a loop with another controller or no reference.

    See Also
    --------
    adaptive_hinf.scenario.initial_reference : the reference outputs used here.
    adaptive_hinf.scenario.SMALL_S_RATIO : the design hint built on ``s(0)``.
    adaptive_hinf.design.design_report : reports the same quantities.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s0, E0, delta1 = ah.scenario.initial_sliding_variable(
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




class ScenarioTable(MutableMapping):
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
    >>> t = ah.scenario.ScenarioTable({"mine": ah.gallery.van_der_pol_task})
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


def _plain(value: Any) -> Any:
    """A recipe's value as plain Python data: lists for arrays, Python numbers for
    numpy's, containers element by element (what pickles small and reads back)."""
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return type(value)(_plain(v) for v in value)
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _records(signature: inspect.Signature) -> dict[str, Any]:
    """The parameters of a factory that take a record (a dataclass instance as
    default), with their defaults."""
    return {name: p.default for name, p in signature.parameters.items()
            if dataclasses.is_dataclass(p.default) and not isinstance(p.default, type)}


def _aliases(signature: inspect.Signature, records: dict) -> dict[str, tuple[str, str]]:
    """Every keyword naming a record's field: ``'param.field'``, and ``field``
    alone where no parameter and no other record has that name."""
    count: dict[str, int] = {}
    for record in records.values():
        for f in dataclasses.fields(record):
            count[f.name] = count.get(f.name, 0) + 1
    out = {}
    for param, record in records.items():
        for f in dataclasses.fields(record):
            out[f"{param}.{f.name}"] = (param, f.name)
            if count[f.name] == 1 and f.name not in signature.parameters:
                out[f.name] = (param, f.name)
    return out


def _as_record(value: Any, default: Any, param: str) -> Any:
    if isinstance(value, type(default)):
        return value
    if isinstance(value, dict):
        names = [f.name for f in dataclasses.fields(default)]
        unknown = [k for k in value if k not in names]
        if unknown:
            raise TypeError(f"{param}: {type(default).__name__} has no field "
                            f"{', '.join(map(repr, unknown))}; its fields are {names}")
        return dataclasses.replace(default, **value)
    raise ValueError(f"{param} must be a {type(default).__name__} (or a dict of its "
                     f"fields), got {type(value).__name__}")


def factory_keywords(factory: Callable[..., Scenario]) -> dict[str, Any]:
    """Every keyword a scenario factory takes, with its default value.

    The factory's parameters, and for a factory made with
    :func:`scenario_factory` whose parameters take records (such as
    :class:`~adaptive_hinf.Smoothing`), each record's fields: by name alone
    (``'delta1'``) where that is unambiguous, and as ``'smoothing.delta1'``.
    The sweeps check the names they vary against these.

    Parameters
    ----------
    factory : callable
        A scenario factory.

    Returns
    -------
    dict
        ``{keyword: default}`` (``inspect.Parameter.empty`` for a parameter
        without one).

    See Also
    --------
    scenario_factory : makes a factory whose records' fields are keywords.
    keyword_value : the value a keyword has in a call.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> kw = ah.scenario.factory_keywords(ah.gallery.van_der_pol_task)
    >>> kw["design"].Q, kw["Q"], kw["smoothing.delta1"]
    (100.0, 100.0, 0.5)
    """
    signature = inspect.signature(factory)
    out = {name: p.default for name, p in signature.parameters.items()}
    for alias, (param, name) in getattr(factory, "record_keywords", {}).items():
        out[alias] = getattr(out[param], name)
    return out


def keyword_value(factory: Callable[..., Scenario], kwargs: dict, name: str) -> Any:
    """The value keyword ``name`` has in the call ``factory(**kwargs)``.

    Parameters
    ----------
    factory : callable
        A scenario factory.
    kwargs : dict
        The call's keywords (a recipe's, for one).
    name : str
        One of :func:`factory_keywords`.

    Returns
    -------
    object
        The value given, the field of the record given, or the default
        (None for a name the factory does not take).

    See Also
    --------
    factory_keywords : the keywords a factory takes.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.gallery.van_der_pol_task(rho=0.3)
    >>> ah.scenario.keyword_value(ah.gallery.van_der_pol_task, s.recipe[1], "rho")
    0.3
    """
    if name in kwargs:
        return kwargs[name]
    aliases = getattr(factory, "record_keywords", {})
    if name in aliases:
        param, field_name = aliases[name]
        if param in kwargs:
            return getattr(_as_record(kwargs[param], factory_keywords(factory)[param], param),
                           field_name)
    value = factory_keywords(factory).get(name)
    return None if value is inspect.Parameter.empty else value


def scenario_factory(factory: Callable[..., Scenario] | None = None, /, *,
                     loop_constants: Callable[..., dict] | None = None) -> Any:
    """Make a function a scenario factory: its scenarios' recipe is the call.

    The returned function calls ``factory`` and sets the scenario's
    ``recipe`` (:class:`Scenario`) to ``('module:name', arguments)``, the arguments
    the call bound to ``factory``'s parameters with the defaults filled in
    (arrays as lists, numpy numbers as Python's), so that
    :meth:`Scenario.rebuild`, the sweeps and a worker process build the same
    scenario again.  The factory must be a module-level function (the recipe
    names it), and its arguments plain values or records.

    A keyword-only parameter whose default is a record (a frozen dataclass
    such as :class:`~adaptive_hinf.Smoothing`) takes the record, a dict of
    some of its fields (the others from the default), or its fields one by
    one as keywords: ``'smoothing.delta1'``, or ``'delta1'`` alone where no
    other parameter or record has that name.  A field given so changes the
    record given, or the default; the record checks it.  Studies vary the
    fields by these names.

    Parameters
    ----------
    factory : callable
        A module-level function of plain arguments returning a
        :class:`Scenario`.  Used as ``@scenario_factory`` or, with
        ``loop_constants``, as ``@scenario_factory(loop_constants=...)``.
    loop_constants : callable, optional
        ``loop_constants(**values) -> dict``: the check of the factory's
        keywords that reach the loop only as numbers, its blocks' constants
        (a law's coefficients, a disturbance's amplitude) or its initial
        state, never through a design computed from them.  Its parameters
        are those keywords; it raises the factory's own error for a bad
        value (and gives the warnings the factory would give for a value)
        and returns ``{keyword: checked value}``, and the factory
        calls it and passes the values it returns to the blocks unchanged.
        Studies varying only these keywords (``engine='ensemble'`` of
        :mod:`adaptive_hinf.sweep`) then write each run's values into one
        compiled loop instead of calling the factory for every run (the
        places found by building the loop at two values of each keyword,
        and checked against a build of a whole run; a value for which the
        factory writes a law in a simpler form runs in the form of the
        others).

    Returns
    -------
    callable
        The factory, with the same name, signature and docstring; its
        attribute ``record_keywords`` maps each field keyword to
        ``(parameter, field)``, ``loop_constants`` is the check given (or
        None).

    Raises
    ------
    ValueError
        If a record parameter is not keyword-only, or ``loop_constants`` is
        not callable or names a parameter that is not a plain keyword of
        ``factory``.

    See Also
    --------
    Scenario.rebuild : builds the scenario again from its recipe.
    factory_keywords : every keyword such a factory takes.
    adaptive_hinf.sweep.grid : studies that rebuild a scenario with changes.

    Examples
    --------
    The toolbox's factories are made with it:

    >>> import adaptive_hinf as ah
    >>> s = ah.gallery.van_der_pol_task(rho=0.3, delta1=0.2)
    >>> s.recipe[0]
    'adaptive_hinf.gallery:van_der_pol_task'
    >>> s.recipe[1]["design"].rho, s.recipe[1]["smoothing"].delta1
    (0.3, 0.2)
    >>> s.rebuild(**{"smoothing.delta1": 0.4}).design["delta"]
    (0.4, 0.5)
    >>> sorted(ah.scenario.loop_keywords(ah.paper.cart_pendulum_scenario))[:2]
    ['cart_mass_amplitude', 'cart_mass_frequency']
    """
    if factory is None:
        return functools.partial(_make_factory, loop_constants=loop_constants)
    return _make_factory(factory, loop_constants=loop_constants)


def _make_factory(factory: Callable[..., Scenario], *,
                  loop_constants: Callable[..., dict] | None) -> Callable[..., Scenario]:
    signature = inspect.signature(factory)
    path = f"{factory.__module__}:{factory.__qualname__}"
    records = _records(signature)
    for param in records:
        if signature.parameters[param].kind is not inspect.Parameter.KEYWORD_ONLY:
            raise ValueError(f"{path}: the record parameter {param!r} must be keyword-only")
    aliases = _aliases(signature, records)
    if loop_constants is not None:
        if not callable(loop_constants):
            raise ValueError(f"{path}: loop_constants must be a function of keywords "
                             f"returning a dict, got {loop_constants!r}")
        plain_keywords = set(signature.parameters) - set(records)
        wrong = [p for p in inspect.signature(loop_constants).parameters
                 if p not in plain_keywords]
        if wrong:
            raise ValueError(f"{path}: loop_constants takes {wrong}, which are not plain "
                             "keywords of the factory")

    def resolve(kwargs: dict) -> dict:
        out = {k: v for k, v in kwargs.items() if k not in aliases}
        changes: dict[str, dict] = {}
        for key, value in kwargs.items():
            if key in aliases:
                param, name = aliases[key]
                changes.setdefault(param, {})[name] = value
        for param, default in records.items():
            if param in out or param in changes:
                record = _as_record(out.get(param, default), default, param)
                out[param] = dataclasses.replace(record, **changes.get(param, {}))
        return out

    @functools.wraps(factory)
    def build(*args: Any, **kwargs: Any) -> Scenario:
        kwargs = resolve(kwargs)
        scenario = factory(*args, **kwargs)
        bound = signature.bind(*args, **kwargs)
        bound.apply_defaults()
        scenario.recipe = (path, _plain(dict(bound.arguments)))
        return scenario

    build.record_keywords = aliases    # type: ignore[attr-defined]
    build.loop_constants = loop_constants    # type: ignore[attr-defined]
    return build


def loop_keywords(factory: Callable) -> tuple[str, ...]:
    """The keywords of a scenario factory that reach its loop only as numbers.

    Those its ``loop_constants`` check takes (:func:`scenario_factory`);
    none for a factory without one.

    Parameters
    ----------
    factory : callable
        A function made by :func:`scenario_factory`.

    Returns
    -------
    tuple of str
        The keywords, in the check's order.

    Raises
    ------
    ValueError
        If ``factory`` is not callable.

    See Also
    --------
    scenario_factory : declares them (``loop_constants=``).
    factory_keywords : every keyword a factory takes.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.scenario.loop_keywords(ah.paper.genesio_tesi_scenario)[-1]
    'drive_initial_state'
    """
    if not callable(factory):
        raise ValueError(f"factory must be a scenario factory (a function), got {factory!r}")
    check = getattr(factory, "loop_constants", None)
    return () if check is None else tuple(inspect.signature(check).parameters)
