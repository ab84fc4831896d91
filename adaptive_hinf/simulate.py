"""Simulation of the toolbox's closed loops, and tracking metrics.

:func:`~adaptive_hinf.simulate` reads its defaults from
:data:`adaptive_hinf.config.defaults` at each call.  It runs in steps: the
arguments are checked, with those defaults filled in, into one frozen record
(``_check_arguments``); the integration loop is chosen, the loop compiled for
``'numba'`` and ``'compiled'`` (``_choose_integrator``); and one runner per
loop integrates (``_run_odeint`` for ``'odeint'``, and for ``'numba'`` on the
compiled right-hand side; ``_run_solve_ivp``; ``_run_compiled``).  An
``odeint`` run that stops early is run again on ``solve_ivp``, whose stop
names the state, in one place (``_retry_with_solve_ivp``).
"""

from __future__ import annotations

import time as _time
import warnings
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import ODEintWarning, odeint, solve_ivp

from ._checks import as_real_array, check_integer, check_params, check_positive
from ._errors import (
    K_COUNT,
    K_ERROR,
    EvaluationCounter,
    budget_error,
    nonfinite_error,
    solver_stop_error,
)
from ._fused import fuse
from .config import INTEGRATORS, get_default

__all__ = ["simulate", "tracking_error", "tracking_metrics"]


def simulate(system: ct.NonlinearIOSystem, timepts: ArrayLike, initial_state: ArrayLike, *,
             params: dict | None = None, method: str | None = None,
             rtol: float | str = "auto", atol: float | str = "auto",
             integrator: str | None = None, fast: bool = True,
             max_evaluations: int | None = None,
             **solve_ivp_options: Any) -> ct.TimeResponseData:
    """Simulate a closed loop with no external inputs.

    An interconnection is fused into one generated right-hand side that
    evaluates each block once per call in dependency order, with the blocks'
    constants hoisted (see the private module ``adaptive_hinf._fused``), and
    integrated by LSODA.  Two integration loops are offered:

    * ``integrator='odeint'`` (the default through ``'auto'``): scipy's
      :func:`scipy.integrate.odeint`, the same LSODA with its stepping loop in
      Fortran, at its own, tighter default tolerances
      (``config.defaults['simulate.odeint_rtol']`` and ``['simulate.odeint_atol']``,
      see :data:`adaptive_hinf.config.defaults`); two to three times faster
      (``benchmarks/bench_simulate.py``) and as accurate as ``solve_ivp``;
    * ``integrator='solve_ivp'``: :func:`scipy.integrate.solve_ivp`, which
      gives the same experiment as ``control.input_output_response(system,
      timepts, 0, initial_state, params=params, solve_ivp_method=method,
      solve_ivp_kwargs=dict(rtol=rtol, atol=atol))`` to the last bit;
    * ``integrator='numba'`` (the ``fast`` extra): ``odeint`` on the fused
      right-hand side compiled by numba, called by LSODA with no Python in
      between; compiled once per loop structure and cached on disk across
      processes (``$ADAPTIVE_HINF_CACHE``, default ``~/.cache/adaptive_hinf``),
      the one-time cost in ``compile_time_s``.  Every block of the toolbox
      compiles (its arithmetic is a template), and so do a user's plain
      Python ``f``, ``g``, ``L``, ``phi``, ``b`` and the functions of
      :func:`~adaptive_hinf.function_reference` and
      :func:`~adaptive_hinf.function_disturbance` where numba can compile
      them (with the functions they call; such a loop is compiled in each
      process, numba's disk cache does not hold it); where it cannot, or for
      a foreign python-control block, ``odeint`` runs on the Python
      right-hand side with a one-line warning naming the block, the function
      and numba's reason (also in ``response.note``).  Compiled arithmetic may
      round differently in the last bits (math library, no fused
      operations), so its trajectory is the Python one's to the solver's
      accuracy, not to the bit.

    * ``integrator='compiled'`` (the ``fast`` extra): the whole integration
      compiled, no Python between two steps: the same compiled right-hand
      side stepped by a variable-order BDF written in numba (the method of
      scipy's ``BDF`` and MATLAB's ``ode15s``, the private module ``adaptive_hinf._stiff``),
      the samples from its interpolating polynomial, at its own default
      tolerances (``config.defaults['simulate.compiled_rtol']`` and
      ``['simulate.compiled_atol']``), where its largest state
      error against Radau (rtol 1e-10) is no larger than ``odeint``'s at its
      defaults on every paper scenario and gallery task; several times
      faster than ``'numba'`` (``python benchmarks/bench_compiled.py``; a run
      of it is on the docs page "Speed", docs/speed.md).  The
      integrator is compiled once per machine; the loop's ``deriv`` once per
      loop structure, as for ``'numba'``.  Where the loop cannot be compiled
      it falls back to ``odeint`` on the Python right-hand side with the same
      warning.

    With ``'numba'`` and ``'compiled'`` a loop is fused and compiled once per
    system and values of its blocks' parameters (``params`` included), and
    reused by later calls (a block changed in place afterwards is not seen:
    build a new loop instead).
    ``'auto'`` takes ``'odeint'`` unless a ``method`` other than LSODA or
    ``solve_ivp_options`` are given (never ``'numba'``: a result does not
    depend on whether an extra is installed).  Beside the toolbox's blocks the fuser
    takes python-control's linear blocks (``ct.ss``, ``ct.tf``,
    ``ct.summing_junction``) from their matrices and calls any other
    ``control.NonlinearIOSystem`` through its own functions.  A system it
    cannot fuse (an algebraic loop) is simulated through python-control's own
    evaluation, with a warning that says why; a discrete-time system is
    stepped with the fused update, or by :func:`control.input_output_response`.
    The response plots with ``resp.plot()`` as python-control's do.

    The defaults of ``method``, ``rtol``, ``atol``, ``integrator``,
    ``max_evaluations`` and of the samples of a horizon are read from
    :data:`adaptive_hinf.config.defaults` at each call (the keys
    ``'simulate.*'``, whose values and meanings are listed there).

    Parameters
    ----------
    system : control.NonlinearIOSystem
        A system with no inputs, e.g. from :func:`closed_loop`.
    timepts : float or array_like
        Either the horizon T (then ``config.defaults['simulate.npoints']``
        uniform samples on [0, T], or every sample time for a discrete-time
        system) or the increasing sample times.
    initial_state : array_like
        Full state at ``timepts[0]`` (see :func:`initial_state`).
    params : dict, optional
        Parameter values to override (keys ``'<block>.<parameter>'``).
    method : str, optional
        :func:`scipy.integrate.solve_ivp` method (default:
        ``config.defaults['simulate.method']``, chosen by measurement).
        ``odeint`` is LSODA only.
    rtol, atol : float or 'auto', optional
        Tolerances; ``'auto'`` (the default) gives the integrator's defaults:
        ``config.defaults['simulate.rtol']`` and ``['simulate.atol']`` with
        ``solve_ivp``, ``['simulate.odeint_rtol']`` and
        ``['simulate.odeint_atol']`` with ``odeint`` and ``numba``,
        ``['simulate.compiled_rtol']`` and ``['simulate.compiled_atol']`` with
        ``compiled``.
    integrator : {'auto', 'odeint', 'solve_ivp', 'numba', 'compiled'}, optional
        The integration loop (see above; default:
        ``config.defaults['simulate.integrator']``, ``'auto'``).
    fast : bool, optional
        Use the fused right-hand side when possible (default); ``False``
        always uses python-control's evaluation.
    max_evaluations : int, optional
        Budget of right-hand-side evaluations (default:
        ``config.defaults['simulate.max_evaluations']``): a solver grinding
        through a nearly discontinuous law is stopped with a
        :class:`SimulationError` naming the time, the cause and the remedy
        instead of running for hours.
    **solve_ivp_options
        Passed to :func:`scipy.integrate.solve_ivp` (e.g. ``max_step``); they
        select ``solve_ivp`` under ``'auto'``.

    Returns
    -------
    control.TimeResponseData
        Outputs, states and times, with extra attributes ``rhs_evaluations``
        (calls of the right-hand side), ``wall_time_s`` (the integration
        alone), ``solver`` (the method: ``'BDF'`` for ``'compiled'``),
        ``integrator`` (``'odeint'``, ``'solve_ivp'``, ``'numba'``,
        ``'compiled'`` or ``'discrete-time'``: the one that ran),
        ``compile_time_s`` (numba's compilation or cache load in this call, 0
        otherwise), and ``state_units`` (tuple of str) and ``input_unit``
        (str), the units of the loop's plant from its family (None for a plant
        given as plain ``f``, ``g``), which :mod:`adaptive_hinf.plotting`
        puts on its axes.

    Raises
    ------
    SimulationError
        If the solver stops early or the state becomes non-finite; the message
        names the time and the state.  ``odeint`` stopping early is run again
        with ``solve_ivp``, whose stop gives the message.  Also when the budget
        ``max_evaluations`` is spent, or a block stops the run (e.g. a
        baseline's law dividing by zero).
    ValueError
        If ``system`` is not a ``control.NonlinearIOSystem`` or has inputs;
        ``integrator`` is unknown, or ``'odeint'``, ``'numba'`` or
        ``'compiled'`` is given with another ``method`` or
        ``solve_ivp_options``; ``timepts`` is not a horizon > 0 nor finite,
        strictly increasing times (for a discrete-time system: not spaced by
        its ``dt``); ``initial_state`` has the wrong size or is not finite;
        ``rtol``, ``atol`` are not positive; ``max_evaluations`` is not an
        integer >= 1; ``params`` names a parameter the system does not have;
        or a default this call uses is not valid (the message names its key
        in :data:`adaptive_hinf.config.defaults`).

    Warns
    -----
    UserWarning
        When the loop cannot be fused (python-control's evaluation is used),
        or compiled (``'numba'``, ``'compiled'``: ``odeint`` is used), and
        when ``odeint`` stopped and the result is ``solve_ivp``'s.

    See Also
    --------
    adaptive_hinf.closed_loop : builds the loops this function runs.
    adaptive_hinf.initial_state : the full initial state from the blocks' own.
    adaptive_hinf.tracking_metrics : summary numbers of the response.
    adaptive_hinf.scenario.Scenario.simulate : the same for a configured scenario.
    adaptive_hinf.config.defaults : the default settings this function reads.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(case=2, rho=0.3)
    >>> resp = ah.simulate(s.system, 5.0, s.initial_state)
    >>> resp.outputs.shape, resp.integrator
    ((10, 2001), 'odeint')
    >>> exact = ah.simulate(s.system, 5.0, s.initial_state, integrator="solve_ivp")
    >>> float(abs(exact.states - resp.states).max()) < 1e-5
    True
    """
    args = _check_arguments(system, timepts, initial_state, params, method, rtol, atol,
                            integrator, fast, max_evaluations, solve_ivp_options)
    if not args.system.isctime():
        return _discrete(args.system, args.times, args.x0, args.params)
    integrator, loop, fused, compile_time, note = _choose_integrator(args)
    rtol, atol = _tolerances(args, integrator)
    try:
        if integrator == "compiled":
            return _run_compiled(args, loop, fused, compile_time, rtol, atol)
        if integrator == "numba":
            return _run_odeint(args, _compiled_path(args, loop, fused), rtol, atol,
                               "numba", compile_time, note)
        path = _python_path(args)
        if integrator == "odeint":
            return _run_odeint(args, path, rtol, atol, "odeint", compile_time, note)
        return _run_solve_ivp(args, path, rtol, atol, compile_time, note)
    except _OdeintStopped as stop:
        message = stop.message
    # solve_ivp's stop names the state (odeint does not give it)
    return _retry_with_solve_ivp(message, args)


@dataclass(frozen=True)
class _Arguments:
    """The checked arguments of :func:`simulate`, defaults filled in."""

    system: ct.NonlinearIOSystem
    #: the sample times (a horizon turned into them)
    times: np.ndarray
    x0: np.ndarray
    params: dict
    method: str
    #: the tolerances as given: a float, or 'auto' for the integrator's default
    rtol: float | str
    atol: float | str
    #: the integrator asked for, 'auto' resolved
    integrator: str
    fast: bool
    max_evaluations: int
    solve_ivp_options: dict


def _check_arguments(system, timepts, initial_state, params, method, rtol, atol, integrator,
                     fast, max_evaluations, solve_ivp_options) -> _Arguments:
    """The arguments of :func:`simulate` checked, with the defaults it reads."""
    if not isinstance(system, ct.NonlinearIOSystem):
        raise ValueError(f"system must be a control.NonlinearIOSystem (e.g. from "
                         f"closed_loop), got {type(system).__name__}")
    if system.ninputs:
        raise ValueError(f"{system.name} has {system.ninputs} inputs; simulate runs "
                         "closed loops without external inputs")
    if method is None:
        method = get_default("simulate.method")
    if integrator is None:
        integrator = get_default("simulate.integrator")
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    if integrator in ("odeint", "numba", "compiled") \
            and (method != "LSODA" or solve_ivp_options):
        what = "the compiled BDF" if integrator == "compiled" else "LSODA"
        raise ValueError(f"integrator {integrator!r} is {what} without options, got method "
                         f"{method!r} and options {sorted(solve_ivp_options)}; use "
                         "integrator='solve_ivp'")
    if integrator == "auto":
        integrator = "odeint" if method == "LSODA" and not solve_ivp_options else "solve_ivp"
    times = np.atleast_1d(as_real_array(timepts, "timepts"))
    initial_state = as_real_array(initial_state, "initial_state")
    if max_evaluations is None:
        max_evaluations = get_default("simulate.max_evaluations")
    check_integer(max_evaluations, "max_evaluations", 1)
    for value, what in ((rtol, "rtol"), (atol, "atol")):
        if not (isinstance(value, str) and value == "auto"):
            check_positive(value, what)
    params = check_params(params, system.params)
    if times.size == 1:
        T = float(times[0])
        if not (np.isfinite(T) and T > 0):
            raise ValueError(f"horizon T must be finite and > 0, got {T}")
        if system.isdtime(strict=True):
            times = system.dt * np.arange(round(T / system.dt) + 1)
        else:
            times = np.linspace(0.0, T, get_default("simulate.npoints"))
    if times.ndim != 1 or times.size < 2 or np.any(np.diff(times) <= 0) \
            or not np.all(np.isfinite(times)):
        raise ValueError("timepts must be finite and strictly increasing")
    x0 = np.asarray(initial_state, dtype=float).reshape(-1)
    if x0.size != system.nstates:
        raise ValueError(f"initial_state must have {system.nstates} values "
                         f"({system.state_labels}), got {x0.size}")
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"initial_state must be finite, got {x0}")
    return _Arguments(system, times, x0, params, method, rtol, atol, integrator, fast,
                      int(max_evaluations), dict(solve_ivp_options))


def _choose_integrator(args: _Arguments):
    """The integrator that runs: ``(integrator, compiled loop or None, fused
    system or None, compile seconds, note)``; ``'numba'`` and ``'compiled'``
    fall back to ``'odeint'``, with a warning, where the loop cannot be
    compiled (``note`` says why)."""
    if args.integrator not in ("numba", "compiled"):
        return args.integrator, None, None, 0.0, None
    loop, fused, compile_time, note = compiled_loop(args.system, args.params, args.fast)
    if loop is None:
        warnings.warn(f"simulate: right-hand side not compiled ({note}); odeint on "
                      "the Python one", stacklevel=3)
        return "odeint", None, None, 0.0, note
    return args.integrator, loop, fused, compile_time, None


def _tolerances(args: _Arguments, integrator: str) -> tuple[float, float]:
    """``(rtol, atol)``: those given, or the defaults of ``integrator``."""
    keys = {"compiled": ("simulate.compiled_rtol", "simulate.compiled_atol"),
            "solve_ivp": ("simulate.rtol", "simulate.atol")}.get(
        integrator, ("simulate.odeint_rtol", "simulate.odeint_atol"))
    rtol = get_default(keys[0]) if isinstance(args.rtol, str) else float(args.rtol)
    atol = get_default(keys[1]) if isinstance(args.atol, str) else float(args.atol)
    return rtol, atol


@dataclass
class _Path:
    """A right-hand side ready to integrate: ``rhs(t, x, *extra)``, the
    record it keeps (``counter``, a :class:`~adaptive_hinf._errors.EvaluationCounter`,
    or a compiled loop's constants ``k``), the fused system and the compiled
    loop (or None), and ``outputs(tout, states)``, the outputs at the samples
    (after the run's own checks)."""

    rhs: Callable
    extra: tuple
    counter: Any
    fused: Any
    loop: Any
    outputs: Callable[[np.ndarray, np.ndarray], np.ndarray]


def _python_path(args: _Arguments) -> _Path:
    """The Python right-hand side: the fused one, or python-control's
    evaluation (with a warning where the loop cannot be fused)."""
    system = args.system
    fused, reason = fuse(system, args.params) if args.fast else (None, "fast=False")
    if fused is None:
        if args.fast:
            warnings.warn(f"simulate: {reason}; using python-control's evaluation of "
                          f"{system.name} (slower, same result)", stacklevel=3)
        rhs, out, counter = _python_control_path(system, args.params)
    else:
        rhs, out, counter = fused.rhs, fused.outputs, fused.counter
    counter.start(args.times[0], args.x0, args.max_evaluations)

    def outputs(tout, states):
        if fused is not None and fused.outputs_all is not None:
            return fused.outputs_all(tout, states.T)
        y = np.empty((system.noutputs, tout.size))
        for i, t in enumerate(tout):
            y[:, i] = out(t, states[:, i])
        return y

    return _Path(rhs, (), counter, fused, None, outputs)


def _compiled_path(args: _Arguments, loop, fused) -> _Path:
    """The compiled right-hand side of ``loop`` (for ``'numba'``), with fresh
    constants ``k``."""
    k = loop.fresh_constants(args.max_evaluations)

    def outputs(tout, states):
        k[K_ERROR] = 0.0
        y = loop.outputs_all(tout, np.ascontiguousarray(states.T), k)
        _raise_compiled_error(loop, k, args.system, args.params, fused)
        return y

    return _Path(loop.rhs, (k,), k, fused, loop, outputs)


class _OdeintStopped(Exception):
    """``odeint`` stopped before the horizon (its ``message``)."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


def _run_odeint(args: _Arguments, path: _Path, rtol: float, atol: float, integrator: str,
                compile_time: float, note) -> ct.TimeResponseData:
    """A run of scipy's ``odeint`` on ``path``; :class:`_OdeintStopped` if it
    stops early."""
    start = _time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ODEintWarning)
        xs, info = odeint(path.rhs, args.x0, args.times, args=path.extra, tfirst=True,
                          rtol=rtol, atol=atol, full_output=True, mxstep=_MXSTEP)
    wall = _time.perf_counter() - start
    if path.loop is not None:
        _raise_compiled_error(path.loop, path.counter, args.system, args.params, path.fused)
        count = int(path.counter[K_COUNT])
    else:
        # odeint hands the right-hand side a view of its own work array: forget it
        path.counter.x = None
        count = path.counter.count
    if info["message"] != "Integration successful.":
        raise _OdeintStopped(info["message"])
    states = xs.T
    y = path.outputs(args.times, states)
    return _response(args.system, args.params, args.times, y, states, count, wall,
                     args.method, integrator, compile_time, note)


def _run_solve_ivp(args: _Arguments, path: _Path, rtol: float, atol: float,
                   compile_time: float, note) -> ct.TimeResponseData:
    """A run of :func:`scipy.integrate.solve_ivp` on ``path``."""
    times, counter = args.times, path.counter
    start = _time.perf_counter()
    soln = solve_ivp(path.rhs, (times[0], times[-1]), args.x0, method=args.method,
                     t_eval=times, rtol=rtol, atol=atol, **args.solve_ivp_options)
    wall = _time.perf_counter() - start
    if not soln.success:
        raise solver_stop_error(args.system, args.method, counter.t, times[-1], soln.message,
                                counter.x)
    y = path.outputs(soln.t, soln.y)
    return _response(args.system, args.params, soln.t, y, soln.y, counter.count, wall,
                     args.method, "solve_ivp", compile_time, note)


def _run_compiled(args: _Arguments, loop, fused, compile_time: float, rtol: float,
                  atol: float) -> ct.TimeResponseData:
    """A run of the compiled BDF on ``loop``."""
    k = loop.fresh_constants(args.max_evaluations)
    compile_time += loop.prepare_integrator()
    start = _time.perf_counter()
    xs, info, y_end = loop.integrate(args.times, args.x0, k, rtol, atol)
    wall = _time.perf_counter() - start
    return compiled_response(args.system, args.params, loop, fused, args.times, xs, k, info,
                             y_end, wall, compile_time)


def _response(system, params, tout, y, states, count, wall, method, integrator,
              compile_time, note=None) -> ct.TimeResponseData:
    response = ct.TimeResponseData(
        tout, y, states, np.zeros((0, tout.size)), params=params, issiso=False,
        output_labels=system.output_labels, state_labels=system.state_labels,
        input_labels=[], sysname=system.name, plot_inputs=False,
        title=f"Closed-loop response of {system.name}", success=True)
    response.rhs_evaluations = count
    response.wall_time_s = wall
    response.solver = method
    response.integrator = integrator
    response.compile_time_s = compile_time
    response.state_units, response.input_unit = plant_units(system)
    if note:
        response.note = note
    return response


def compiled_response(system, params, compiled, fused, times, xs, k, info, y_end, wall,
                      compile_time) -> ct.TimeResponseData:
    """The response of a run of the compiled BDF (``xs``, ``k``, ``info`` and
    the state reached ``y_end`` from :meth:`CompiledLoop.integrate
    <adaptive_hinf._compiled.CompiledLoop.integrate>`, or one row of
    :meth:`~adaptive_hinf._compiled.CompiledLoop.integrate_many`): the
    outputs at the samples, or the error the Python path raises for a stop
    (the same message), or a :class:`SimulationError` for a failed step."""
    _raise_compiled_error(compiled, k, system, params, fused)
    if info[0] != 0.0:
        raise solver_stop_error(system, "BDF (compiled)", float(info[5]), times[-1],
                                _STIFF_FAILURES.get(int(info[0]), "failed"), y_end)
    count = int(k[K_COUNT])
    y = compiled.outputs_all(times, np.ascontiguousarray(xs), k)
    _raise_compiled_error(compiled, k, system, params, fused)
    return _response(system, params, times, y, np.ascontiguousarray(xs.T), count, wall, "BDF",
                     "compiled", compile_time)


#: odeint's limit of steps between two output times (ours is the budget of evaluations).
_MXSTEP = 2 ** 31 - 1
#: why the compiled BDF stopped, by its status (:mod:`adaptive_hinf._stiff`)
_STIFF_FAILURES = {
    2: "the step size fell below the spacing of floating-point numbers at this time (the "
       "loop is nearly discontinuous there, or diverges)",
    3: "the Newton matrix I - c J stayed singular as the step shrank",
}


#: compiled loops by system, then by the values of its blocks' parameters
_LOOPS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _frozen(value):
    """A hashable stand-in for a parameter value (numbers and arrays by value)."""
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, (list, tuple)):
        return (type(value).__name__, tuple(_frozen(v) for v in value))
    try:
        hash(value)
    except TypeError:
        return ("id", id(value))
    return value


def compiled_loop(system, params, fast):
    """The compiled loop of ``system`` with ``params``: ``(loop, fused or None,
    compile seconds, note)``; ``loop`` is None when it cannot be compiled,
    ``note`` says why.  Fusing and writing the module cost milliseconds per
    call, so loops are kept per system and values of its blocks' parameters,
    and per structure (:func:`~adaptive_hinf._compiled.structure`): a loop of
    the same structure (the same system at other parameter values, or
    another build of the same scenario) takes the compiled module with its
    own constants."""
    if not fast:
        return None, None, 0.0, "fast=False"
    from ._compiled import compile_loop, structure

    if not isinstance(system, ct.InterconnectedSystem):
        return None, None, 0.0, fuse(system, params)[1] or "not an interconnection"
    system._update_params(params)
    # the blocks' parameter dictionaries, in their own (fixed) order; numbers as they are
    key = tuple(tuple((name, v if type(v) is float else _frozen(v))
                      for name, v in b._current_params.items()) for b in system.syslist)
    per_system = _LOOPS.setdefault(system, {})
    if key in per_system:
        return per_system[key], None, 0.0, None
    shape, constants = structure(system)
    known = _STRUCTURES.get(shape)
    if known is not None:
        again = known.with_constants(constants)
        if again is not None:
            per_system[key] = again
            return again, None, 0.0, None
    fused, reason = fuse(system, params)
    if fused is None:
        return None, None, 0.0, reason
    compiled, note = compile_loop(fused)
    if compiled is None:
        return None, fused, 0.0, note
    compiled.structure = shape
    per_system[key] = compiled
    _STRUCTURES[shape] = compiled
    return compiled, fused, compiled.compile_time_s, None


#: a compiled loop of each structure met (the module and the order of its constants)
_STRUCTURES: dict = {}


def _raise_compiled_error(compiled, k, system, params, fused) -> None:
    """The Python path's error for a stop recorded in ``k`` (none: no-op)."""
    if k[K_ERROR] != 0.0:
        compiled.raise_error(k, system, fused if fused is not None else fuse(system, params)[0])


def _retry_with_solve_ivp(message: str, args: _Arguments) -> ct.TimeResponseData:
    """An odeint run that stopped, repeated on the solve_ivp path, whose stop
    (if it stops too) names the time, the state and the cause; a warning says
    whose result is returned."""
    retry = simulate(args.system, args.times, args.x0, integrator="solve_ivp",
                     params=args.params, method=args.method, rtol=args.rtol, atol=args.atol,
                     fast=args.fast, max_evaluations=args.max_evaluations)
    warnings.warn(f"simulate: odeint stopped ({message}); the result is solve_ivp's",
                  stacklevel=3)
    return retry


def _discrete(system, timepts, x0, params):
    """A discrete-time system (e.g. :func:`sampled_closed_loop`): stepped with
    the fused update when possible, else by :func:`control.input_output_response`;
    ``rhs_evaluations`` counts the update calls."""
    if system.dt is not True and not np.allclose(np.diff(timepts), system.dt,
                                                 rtol=1e-9, atol=0.0):
        raise ValueError(f"timepts must be spaced by the sample period dt = {system.dt}")
    fused, _ = fuse(system, params)
    start = _time.perf_counter()
    if fused is None:
        original = system._rhs
        count = 0

        def counted(t, x, u):
            nonlocal count
            count += 1
            return original(t, x, u)

        system._rhs = counted
        try:
            response = ct.input_output_response(system, timepts, 0, x0, params=params)
        finally:
            del system._rhs
        wall = _time.perf_counter() - start
    else:
        nt = timepts.size
        xs = np.empty((system.nstates, nt))
        ys = np.empty((system.noutputs, nt))
        x = x0
        step, out = fused.rhs, fused.outputs
        for k in range(nt):
            t = timepts[k]
            xs[:, k] = x
            ys[:, k] = out(t, x)
            x = step(t, x)
        count = fused.counter.count
        wall = _time.perf_counter() - start
        response = ct.TimeResponseData(
            timepts, ys, xs, np.zeros((0, nt)), params=params, issiso=False,
            output_labels=system.output_labels, state_labels=system.state_labels,
            input_labels=[], sysname=system.name, plot_inputs=False,
            title=f"Sampled-data response of {system.name}", success=True)
    response.rhs_evaluations = count
    response.wall_time_s = wall
    response.solver = "discrete-time"
    response.integrator = "discrete-time"
    response.state_units, response.input_unit = plant_units(system)
    return response


def plant_units(system) -> tuple[tuple[str, ...] | None, str | None]:
    """The units of the plant of a closed loop: ``(state_units, input_unit)``
    of the family of its plant block (the block named ``'plant'``, else the
    first with a family), or ``(None, None)`` when no block has one (a plant
    given as plain ``f``, ``g``, or a foreign system).  For the axis labels of
    :mod:`adaptive_hinf.plotting`."""
    blocks = list(getattr(system, "syslist", None) or [system])
    blocks.sort(key=lambda b: getattr(b, "name", None) != "plant")
    for block in blocks:
        family = getattr(block, "family", None)
        units = getattr(family, "state_units", None)
        if units:
            return tuple(str(u) for u in units), str(getattr(family, "input_unit", "") or "")
    return None, None


def _python_control_path(system, params):
    """Right-hand side and outputs through python-control's own evaluation."""
    system._update_params(params)
    u0 = np.zeros(0)
    rhs_sys, out_sys = system._rhs, system._out
    labels = system.state_labels
    counter = EvaluationCounter()

    def rhs(t, x):
        counter.count += 1
        if counter.count > counter.budget:
            raise budget_error(system, counter.budget, t, x)
        counter.t, counter.x = t, x
        dx = rhs_sys(t, x, u0)
        if not np.isfinite(dx).all():
            raise nonfinite_error(labels, t, x, dx)
        return dx

    def out(t, x):
        return out_sys(t, x, u0)

    return rhs, out, counter


def output_signal(response, label: str) -> np.ndarray:
    """The output ``label`` of ``response``, or a ValueError listing its outputs."""
    try:
        i = list(response.output_labels).index(label)
    except ValueError:
        raise ValueError(f"response has no output {label!r}; outputs are "
                         f"{list(response.output_labels)}") from None
    return np.asarray(response.outputs)[i]


def tracking_error(response: ct.TimeResponseData,
                   components: Sequence[int] | None = None) -> np.ndarray:
    """Tracking error ``E = X - [yr, ..., yr^(n-1)]`` from a closed-loop response.

    Parameters
    ----------
    response : control.TimeResponseData
        From :func:`simulate` or :func:`control.input_output_response` on a
        :func:`closed_loop` system.
    components : sequence of int, optional
        Which components of E (default all n).

    Returns
    -------
    numpy.ndarray
        The error components (in the plant's state units), one row each:
        shape (len(components), number of samples).

    Raises
    ------
    ValueError
        If ``response`` is not a ``control.TimeResponseData`` of a closed loop
        of this toolbox (no outputs ``yr[0..n]``), or ``components`` is not a
        sequence of indices in 0..n-1.

    See Also
    --------
    adaptive_hinf.tracking_metrics : summary numbers computed from this error.
    adaptive_hinf.simulate : the response this function reads.
    adaptive_hinf.plotting.plot_tracking : draws the error with output and input.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
    >>> e = ah.tracking_error(s.simulate(T=0.5))
    >>> e.shape, e[:, 0].round(4).tolist()       # E(0) = X(0) - [yr(0), yr'(0)]
    ((2, 2001), [0.05, -0.1257])
    """
    if not isinstance(response, ct.TimeResponseData):
        raise ValueError(f"response must be a control.TimeResponseData, got "
                         f"{type(response).__name__}")
    labels = list(response.output_labels)
    n = sum(1 for lab in labels if lab.startswith("yr[")) - 1
    if n < 1:
        raise ValueError("response has no reference outputs yr[0..n]: not a closed loop "
                         "of this toolbox")
    if components is None:
        comps = list(range(n))
    else:
        if isinstance(components, (str, bytes)) or not hasattr(components, "__iter__"):
            raise ValueError(f"components must be a sequence of indices in 0..{n - 1}, "
                             f"got {components!r}")
        comps = list(components)
        for k in comps:
            check_integer(k, f"components (the {n} components of E): each", 0, n - 1)
    return np.array([np.asarray(response.outputs)[i] - output_signal(response, f"yr[{i}]")
                     for i in comps])


def tracking_metrics(response: ct.TimeResponseData,
                     components: Sequence[int] | None = None) -> dict:
    """Summary numbers of a closed-loop response.

    Over the response's samples (2001 uniform ones on [0, T] by default):

    * ``T``: the final time;
    * ``max_abs_error_last_5s``: the largest absolute error component over
      the samples with t in [T - 5, T];
    * ``rms_error``: the square root of the mean of ``||e||^2``;
    * ``alpha_hat_final``: the final adaptive estimate;
    * ``max_abs_u``: the largest ``|u|``;
    * ``rhs_evaluations`` and ``wall_time_s`` when the response has them.

    Parameters
    ----------
    response : control.TimeResponseData
        A closed-loop response, from :func:`adaptive_hinf.simulate` or
        :meth:`adaptive_hinf.scenario.Scenario.simulate`; it must have the
        outputs ``u`` and ``alpha_hat``.
    components : sequence of int, optional
        Which components of E the error metrics use (default all n); a
        scenario's ``error_components``.

    Returns
    -------
    dict
        ``{name: float}`` as listed above; the errors in the plant's state
        units, ``max_abs_u`` in its input unit, ``T`` and ``wall_time_s`` in s.

    Raises
    ------
    ValueError
        As :func:`adaptive_hinf.tracking_error` (not a closed-loop response,
        bad ``components``), or if the response has no output ``u`` or
        ``alpha_hat``.

    See Also
    --------
    adaptive_hinf.tracking_error : the error these metrics summarise.
    adaptive_hinf.scenario.Scenario.metrics : the same on a scenario's components.
    adaptive_hinf.sweep.monte_carlo : these metrics over many runs.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
    >>> m = ah.tracking_metrics(s.simulate(T=0.5), s.error_components)
    >>> m["T"], sorted(m)[:3]
    (0.5, ['T', 'alpha_hat_final', 'max_abs_error_last_5s'])
    """
    e = tracking_error(response, components)
    t = np.asarray(response.time)
    T = float(t[-1])
    late = t >= T - 5.0
    out = {
        "T": T,
        "max_abs_error_last_5s": float(np.abs(e[:, late]).max()),
        "rms_error": float(np.sqrt(np.mean(np.sum(e * e, axis=0)))),
        "alpha_hat_final": float(output_signal(response, "alpha_hat")[-1]),
        "max_abs_u": float(np.abs(output_signal(response, "u")).max()),
    }
    for key in ("rhs_evaluations", "wall_time_s"):
        if hasattr(response, key):
            out[key] = getattr(response, key)
    return out
