"""Robustness studies: Monte-Carlo over the uncertain quantities, grids of design values.

* :func:`monte_carlo`: ``n`` runs of a scenario, each with the uncertain
  quantities (masses, parameter trajectories, disturbance, initial states)
  drawn afresh from a table of distributions;
* :func:`grid`: one run for every combination of design values (``rho``,
  ``gamma``, ``delta1``, ..., ``poles``, ``smoothing_floor``);

both returning a :class:`SweepResult`: one record per run (the drawn or
gridded values, the metrics of :func:`adaptive_hinf.tracking_metrics`,
whether it succeeded and why not) and the tracking error of every run on a
common time grid.

A run is described by what rebuilds it, the scenario's
``Scenario.recipe`` (its factory as
``'module:function'`` and plain keyword values) with the drawn or gridded
values merged in, so it pickles with the standard :mod:`pickle` and runs the
same in this process, in a :class:`concurrent.futures.ProcessPoolExecutor`
or on a dask cluster (``dask.distributed.Client(...).get_executor()``).
Each Monte-Carlo run draws from its own seed, spawned from
``numpy.random.SeedSequence(seed)``; each quantity from its own stream of
that seed, so the same seed gives the same records whatever executes them,
and replacing one distribution leaves the draws of the others unchanged.
The factory must be importable where the runs execute (a function of a module
on the workers' path, not one defined in a notebook cell, for worker processes
that are spawned rather than forked and for dask).

A scenario built from blocks, with no recipe (a plant of one's own wired with
:func:`adaptive_hinf.closed_loop` into a ``Scenario``), needs no factory: the
scenario itself is pickled to the workers and each run varies it
(:meth:`adaptive_hinf.paper.Scenario.varied`): the loop's python-control
parameters by name (``'adaptation.gamma'``, ``'controller.delta1'``, ...) and
the plant's ``initial_state``.  Its functions must pickle (defined with ``def``
at module level, or given as expressions); with worker processes that are
spawned, or with dask, the module that defines them must be importable there.

With ``out=PATH`` every record is appended to a JSON-lines file as its run
finishes; ``resume=True`` runs only the missing ones.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import importlib
import inspect
import itertools
import json
import math
import multiprocessing
import os
import signal
import time
import warnings
import zlib
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import control as ct
import numpy as np

from ._naming import DesignHintWarning
from .config import INTEGRATORS, get_default
from .simulate import (
    compiled_loop,
    compiled_response,
    plant_units,
    tracking_error,
)

if TYPE_CHECKING:
    import pandas

    from .paper import Scenario

__all__ = ["monte_carlo", "grid", "SweepResult", "SweepInterrupted", "Uniform", "Normal",
           "register_family", "DEFAULT_PERTURBATIONS", "ERROR_SAMPLES", "METRICS", "ENGINES",
           "ENSEMBLE_CHUNK"]

#: Samples of the common time grid of ``SweepResult.errors`` (every 10th of
#: the 2001 samples the metrics are computed on).
ERROR_SAMPLES = 201
#: The metrics of every record (those of ``metrics.json``).
METRICS = ("max_abs_error_last_5s", "rms_error", "alpha_hat_final", "max_abs_u",
           "rhs_evaluations", "wall_time_s")
#: Default budget of right-hand-side evaluations of each run of a sweep.
DEFAULT_MAX_EVALUATIONS = 200_000
_STEP = (get_default("simulate.npoints") - 1) // (ERROR_SAMPLES - 1)
_FORMAT = "adaptive_hinf.sweep/1"


# --- distributions -------------------------------------------------------------------

def _bounds_array(value, what: str) -> np.ndarray:
    if isinstance(value, (str, bytes, bool)) or value is None:
        raise ValueError(f"{what} must be a number or a sequence of numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number or a sequence of numbers, "
                         f"got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return arr


@dataclass(frozen=True)
class Uniform:
    """Uniform distribution on ``[low, high]``, element by element.

    Called with a :class:`numpy.random.Generator`, returns a float (scalar
    bounds) or an array of the bounds' shape.  The bounds are stored as plain
    floats or lists, so the distribution pickles and prints readably.

    Parameters
    ----------
    low, high : float or sequence of float
        Finite bounds of the same shape, ``high >= low``, in the units of the
        quantity drawn.

    Raises
    ------
    ValueError
        If a bound is not a finite number or sequence of numbers, the shapes
        differ, or ``high < low`` somewhere.

    See Also
    --------
    adaptive_hinf.sweep.Normal : a normal distribution, optionally clipped.
    adaptive_hinf.sweep.monte_carlo : draws the quantities from such tables.
    adaptive_hinf.sweep.DEFAULT_PERTURBATIONS : the default tables.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> d = ah.sweep.Uniform([-0.5, -1.0], [0.5, 1.0])
    >>> d(np.random.default_rng(0)).shape
    (2,)
    """

    low: float | list | tuple
    high: float | list | tuple

    def __post_init__(self):
        lo = _bounds_array(self.low, "Uniform low")
        hi = _bounds_array(self.high, "Uniform high")
        if lo.shape != hi.shape:
            raise ValueError(f"Uniform low and high must have the same shape, got "
                             f"{lo.shape} and {hi.shape}")
        if np.any(hi < lo):
            raise ValueError(f"Uniform high must be >= low, got low = {self.low!r}, "
                             f"high = {self.high!r}")
        object.__setattr__(self, "low", lo.tolist())
        object.__setattr__(self, "high", hi.tolist())

    def __call__(self, rng: np.random.Generator):
        lo, hi = np.asarray(self.low), np.asarray(self.high)
        v = rng.uniform(lo, hi, size=lo.shape)
        return float(v) if v.ndim == 0 else v


@dataclass(frozen=True)
class Normal:
    """Normal distribution with ``mean`` and standard deviation ``std``,
    element by element, optionally clipped to ``[low, high]``.

    Called with a :class:`numpy.random.Generator`, returns a float or an array
    of the broadcast shape of ``mean`` and ``std``.

    Parameters
    ----------
    mean : float or sequence of float
        Mean, in the units of the quantity drawn.
    std : float or sequence of float
        Standard deviation, >= 0, broadcasting with ``mean``.
    low, high : float or sequence of float, optional
        Bounds the draws are clipped to; default none.

    Raises
    ------
    ValueError
        If a value is not finite, ``std < 0``, or ``mean`` and ``std`` do not
        broadcast.

    See Also
    --------
    adaptive_hinf.sweep.Uniform : a uniform distribution.
    adaptive_hinf.sweep.monte_carlo : draws the quantities from such tables.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> d = ah.sweep.Normal(1.0, 0.1, low=0.5)
    >>> 0.5 <= d(np.random.default_rng(0))
    True
    """

    mean: float | list | tuple
    std: float | list | tuple
    low: float | list | tuple | None = None
    high: float | list | tuple | None = None

    def __post_init__(self):
        m = _bounds_array(self.mean, "Normal mean")
        s = _bounds_array(self.std, "Normal std")
        if np.any(s < 0):
            raise ValueError(f"Normal std must be >= 0, got {self.std!r}")
        try:
            np.broadcast_shapes(m.shape, s.shape)
        except ValueError:
            raise ValueError(f"Normal mean and std have shapes {m.shape} and {s.shape} "
                             "that do not broadcast") from None
        for nm in ("low", "high"):
            v = getattr(self, nm)
            if v is not None:
                object.__setattr__(self, nm, _bounds_array(v, f"Normal {nm}").tolist())
        object.__setattr__(self, "mean", m.tolist())
        object.__setattr__(self, "std", s.tolist())

    def __call__(self, rng: np.random.Generator):
        m, s = np.asarray(self.mean), np.asarray(self.std)
        v = rng.normal(m, s, size=np.broadcast_shapes(m.shape, s.shape))
        if self.low is not None or self.high is not None:
            v = np.clip(v, -np.inf if self.low is None else self.low,
                        np.inf if self.high is None else self.high)
        return float(v) if np.ndim(v) == 0 else v


_CART = "adaptive_hinf.paper:cart_pendulum_scenario"
_GT = "adaptive_hinf.paper:genesio_tesi_scenario"

#: Default perturbation tables, by scenario factory.  Cart-pendulum (paper
#: value in brackets): ``cart_mass_amplitude`` U(0, 0.25) kg [0.1],
#: ``cart_mass_frequency`` U(0.5, 10) rad/s [2], ``pole_mass_scale`` U(0.5, 2)
#: [1], ``disturbance_amplitude`` U(0, 5) [2], ``disturbance_frequency``
#: U(1, 20) rad/s [5], ``initial_state`` U([-0.5, -1], [0.5, 1]) [(0.05, 0)].
#: Genesio-Tesi: ``theta_mean`` U([-2, 0, 0], [2, 4, 2.4]) [(0, 2, 1.2)],
#: ``theta_amplitude`` U(0, [9, 3, 1.5]) [(6, 2, 1)], ``theta_frequency``
#: U(0.5, 2) rad/s [1], ``theta_phase`` U(0, 2 pi) [(0, pi/2, pi)],
#: ``drive_initial_state`` U([-1, -2, 0], [1, 0, 2]) [(0, -1, 1)].
DEFAULT_PERTURBATIONS = {
    _CART: {
        "cart_mass_amplitude": Uniform(0.0, 0.25),
        "cart_mass_frequency": Uniform(0.5, 10.0),
        "pole_mass_scale": Uniform(0.5, 2.0),
        "disturbance_amplitude": Uniform(0.0, 5.0),
        "disturbance_frequency": Uniform(1.0, 20.0),
        "initial_state": Uniform([-0.5, -1.0], [0.5, 1.0]),
    },
    _GT: {
        "theta_mean": Uniform([-2.0, 0.0, 0.0], [2.0, 4.0, 2.4]),
        "theta_amplitude": Uniform([0.0, 0.0, 0.0], [9.0, 3.0, 1.5]),
        "theta_frequency": Uniform([0.5, 0.5, 0.5], [2.0, 2.0, 2.0]),
        "theta_phase": Uniform([0.0, 0.0, 0.0], [2 * np.pi] * 3),
        "drive_initial_state": Uniform([-1.0, -2.0, 0.0], [1.0, 0.0, 2.0]),
    },
}


# --- the set the bounds were designed for --------------------------------------------

def _cart_design_set(kw: dict, T: float, response=None) -> str:
    """Why the masses leave ``m_p(t) <= m_c(t) <= m_max`` on [0, T] (the
    assumption behind ``b(X)``, Sect. 4.1), or '': the cart-pendulum family's
    own check (:data:`adaptive_hinf.plants.CART_PENDULUM`) on the scenario's laws."""
    from .paper import cart_masses
    from .plants import CART_PENDULUM

    mc, mp = cart_masses(kw["cart_mass_mean"], kw["cart_mass_amplitude"],
                         kw["cart_mass_frequency"], kw["pole_mass_scale"])
    return CART_PENDULUM.check_design_set({"cart_mass": mc, "pole_mass": mp}, T,
                                          m_max=kw["m_max"],
                                          samples=get_default("simulate.npoints"))


def _gt_design_set(kw: dict, T: float, response=None) -> str:
    """Why the drive (28) from the drawn state leaves every bounded set on
    [0, T] (the theorems assume a bounded reference), or ''.  The bounds
    ``L = x1^2, phi = -X`` describe the response exactly for every theta(t).
    A run that succeeded shows its drive (the reference outputs); otherwise
    the drive is integrated alone."""
    from scipy.integrate import solve_ivp

    if response is not None:
        yr = np.asarray([response.outputs[list(response.output_labels).index(f"yr[{i}]")]
                         for i in range(3)])
        if np.abs(yr[0]).max() <= 1e3:
            return ""

    def rhs(t, x):
        return [x[1], x[2], -6.0 * x[0] - 2.92 * x[1] - 1.2 * x[2] + x[0] * x[0]]

    def escape(t, x):
        return 1e3 - abs(x[0])
    escape.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads it

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sol = solve_ivp(rhs, (0.0, T), kw["drive_initial_state"], method="LSODA",
                        rtol=1e-6, atol=1e-9, events=escape)
    if sol.status == 1 or not sol.success:
        t_esc = sol.t[-1]
        return (f"the drive (28) from x(0) = {list(kw['drive_initial_state'])} diverges "
                f"(|x1| > 1000 at t = {t_esc:.3g} s): the reference is unbounded")
    return ""


_DESIGN_SETS = {_CART: _cart_design_set, _GT: _gt_design_set}


def register_family(factory: str, perturbations: dict, design_set: Callable | None = None
                    ) -> None:
    """Give a scenario family its default perturbations and design-set check.

    Parameters
    ----------
    factory : str
        The family's factory as in its scenarios' recipes, ``'module:function'``.
    perturbations : dict
        ``{keyword: distribution}``, the default table of :func:`monte_carlo`;
        every name must be a keyword of the factory.
    design_set : callable, optional
        ``design_set(kwargs, T, response) -> str``: why a run's keyword values
        leave the set the bounds were designed for ('' if they do not); called
        in the worker with the factory's keyword values, the horizon and the
        response (None when the run failed).  A module-level function, so that
        it pickles.  Default: keep the family's check, if it has one.

    Raises
    ------
    ValueError
        If ``factory`` is not ``'module:function'`` naming an importable
        callable, ``perturbations`` is not a dict of its keywords, or
        ``design_set`` is not callable.

    See Also
    --------
    adaptive_hinf.sweep.monte_carlo : uses the registered table by default.
    adaptive_hinf.sweep.DEFAULT_PERTURBATIONS : the tables, by factory.
    adaptive_hinf.register_family : registers a plant family (not a scenario family).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> cart = "adaptive_hinf.paper:cart_pendulum_scenario"
    >>> saved = ah.sweep.DEFAULT_PERTURBATIONS[cart]
    >>> ah.sweep.register_family(cart, {"initial_state": ah.sweep.Uniform([-1, -1], [1, 1])})
    >>> ah.sweep.monte_carlo("cart_pendulum_case1_rho1", 1, seed=0, T=0.5,
    ...                      progress=False).parameters
    ('initial_state',)
    >>> ah.sweep.register_family(cart, saved)   # back to the defaults
    """
    if not isinstance(factory, str) or ":" not in factory:
        raise ValueError(f"factory must be 'module:function', got {factory!r}")
    try:
        fn = _factory(factory)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ValueError(f"factory {factory!r} cannot be imported: {exc}") from None
    if not callable(fn):
        raise ValueError(f"factory {factory!r} is not callable")
    if not isinstance(perturbations, Mapping):
        raise ValueError(f"perturbations must be a dict {{keyword: distribution}}, got "
                         f"{type(perturbations).__name__}")
    _check_names(list(perturbations), factory, "perturbations")
    if design_set is not None and not callable(design_set):
        raise ValueError(f"design_set must be a function (kwargs, T, response) -> str, got "
                         f"{design_set!r}")
    DEFAULT_PERTURBATIONS[factory] = dict(perturbations)
    if design_set is not None:
        _DESIGN_SETS[factory] = design_set


# --- one run -------------------------------------------------------------------------

@dataclass(frozen=True)
class _Task:
    """What a worker needs to repeat one run: plain, picklable data."""

    index: int
    factory: str
    kwargs: dict
    T: float | None
    check: Callable | None = None
    max_evaluations: int = DEFAULT_MAX_EVALUATIONS
    scenario: Any = None          # a scenario without a recipe: varied, not rebuilt
    integrator: str | None = None  # simulate's integrator (None: its default)


def _factory(name: str) -> Callable:
    module, _, func = name.partition(":")
    return getattr(importlib.import_module(module), func)


_SLOTS = None      # in a worker of the toolbox's own pool: (pid, run) per worker
_SLOT = -1


def _worker_init(slots, counter) -> None:
    global _SLOTS, _SLOT
    with counter.get_lock():
        k = counter.value
        counter.value += 1
    if 2 * k + 1 < len(slots):
        _SLOTS, _SLOT = slots, k
        slots[2 * k] = os.getpid()
        slots[2 * k + 1] = -1
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _terminated)


def _terminated(signum, frame):   # the pool ends this worker: not its run's fault
    if _SLOTS is not None:
        _SLOTS[2 * _SLOT + 1] = -1
    os._exit(128 + signum)


def _run(task: _Task) -> dict:
    """One run, in whatever process: a record, never an exception."""
    if _SLOTS is not None:
        _SLOTS[2 * _SLOT + 1] = task.index
    try:
        return _run_inner(task)
    finally:
        if _SLOTS is not None:
            _SLOTS[2 * _SLOT + 1] = -1


def _run_inner(task: _Task) -> dict:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rec, scenario = _begin(task)
        if scenario is not None:
            T = scenario.T if task.T is None else task.T
            response, failure = None, None
            try:
                options = {} if task.integrator is None else {"integrator": task.integrator}
                response = scenario.simulate(T, max_evaluations=task.max_evaluations,
                                             **options)
            except Exception as exc:   # noqa: BLE001 - a failed run is recorded
                failure = exc
            _conclude(task, rec, scenario, T, response, failure)
    rec["warnings"] = "; ".join(dict.fromkeys(str(w.message) for w in caught))
    return rec


def _begin(task: _Task) -> tuple[dict, Any]:
    """A run's record before its simulation, and its scenario (None when the
    factory refuses the values: the record says why)."""
    rec = {"feasible": True, "success": False, "message": "", "outside_design_set": False,
           "design_set_violation": "", "warnings": ""}
    rec.update({m: math.nan for m in METRICS})
    rec["error"] = None
    try:
        with warnings.catch_warnings():    # the design's hints: said of the base scenario
            warnings.simplefilter("ignore", DesignHintWarning)
            scenario = (task.scenario.varied(**task.kwargs) if task.scenario is not None
                        else _factory(task.factory)(**task.kwargs))
    except Exception as exc:   # noqa: BLE001 - an infeasible design, recorded
        rec.update(feasible=False, message=f"{type(exc).__name__}: {exc}")
        return rec, None
    return rec, scenario


def _conclude(task: _Task, rec: dict, scenario, T: float, response, failure) -> None:
    """Fill in a run's record from its response (or the exception that ended it)."""
    ncomp = len(scenario.error_components)
    if failure is None:
        try:
            m = scenario.metrics(response)
            e = tracking_error(response, scenario.error_components)
            rec.update({k: m[k] for k in METRICS})
            rec["rhs_evaluations"] = int(m["rhs_evaluations"])
            rec["success"] = True
            rec["error"] = e[:, ::_STEP].tolist()
        except Exception as exc:   # noqa: BLE001 - a failed run is recorded
            failure = exc
    if failure is not None:
        rec["message"] = f"{type(failure).__name__}: {failure}"
        rec["error"] = [[math.nan] * ERROR_SAMPLES for _ in range(ncomp)]
    if task.check is not None:
        try:
            why = task.check(scenario.recipe[1], T, response)
        except Exception as exc:   # noqa: BLE001
            why = f"could not be checked ({type(exc).__name__}: {exc})"
        rec.update(outside_design_set=bool(why), design_set_violation=why)


# --- the ensemble: runs of one structure in one compiled call ----------------------

#: runs integrated per compiled call of ``engine='ensemble'`` (their records are
#: written when the chunk is done)
ENSEMBLE_CHUNK = 128


def _ensemble(tasks: list[_Task], emit: Callable[[_Task, dict], None],
              chunk: int | None = None) -> None:
    """Run ``tasks`` in chunks: each run's scenario built here, the runs whose
    loops compile and share a structure integrated together by the compiled
    BDF over all cores (``simulate(..., integrator='compiled')`` run by run,
    to the bit), the others one by one as :func:`_run` does; each chunk's
    records emitted in run order."""
    chunk = ENSEMBLE_CHUNK if chunk is None else chunk
    for start in range(0, len(tasks), chunk):
        batch = tasks[start:start + chunk]
        records: dict[int, dict] = {}
        groups: dict[tuple, list] = {}
        for task in batch:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                rec, scenario = _begin(task)
                loop = None
                if scenario is not None:
                    T = scenario.T if task.T is None else task.T
                    loop, _, _, _ = compiled_loop(scenario.system,
                                                          scenario.params or None, True)
            if scenario is None or loop is None:
                records[task.index] = (_run(task) if scenario is not None else
                                       {**rec, "warnings": "; ".join(
                                           dict.fromkeys(str(w.message) for w in caught))})
                continue
            groups.setdefault((id(loop.module), T), []).append(
                (task, rec, scenario, T, loop, list(caught)))
        for runs in groups.values():
            T = runs[0][3]
            times = np.linspace(0.0, T, get_default("simulate.npoints"))
            first = runs[0][4]
            first.prepare_integrator()
            ks = np.array([r[4].fresh_constants(r[0].max_evaluations) for r in runs])
            x0s = np.array([np.asarray(r[2].initial_state, dtype=float) for r in runs])
            began = time.perf_counter()
            xs, infos, ends = first.integrate_many(
                times, x0s, ks, get_default("simulate.compiled_rtol"),
                get_default("simulate.compiled_atol"))
            wall = (time.perf_counter() - began) / len(runs)
            for i, (task, rec, scenario, T, loop, caught) in enumerate(runs):
                with warnings.catch_warnings(record=True) as later:
                    warnings.simplefilter("always")
                    response, failure = None, None
                    try:
                        params = scenario.params or None
                        response = compiled_response(
                            scenario.system, params, loop, None, times, xs[i], ks[i],
                            infos[i], ends[i], wall, 0.0)
                    except Exception as exc:   # noqa: BLE001 - a failed run is recorded
                        failure = exc
                    _conclude(task, rec, scenario, T, response, failure)
                rec["warnings"] = "; ".join(dict.fromkeys(
                    str(w.message) for w in caught + list(later)))
                records[task.index] = rec
        for task in batch:
            emit(task, records[task.index])


# --- plain data: JSON round trip, comparison -----------------------------------------

def _encode(value):
    if isinstance(value, complex):
        return {"__complex__": [value.real, value.imag]}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    if isinstance(value, dict):
        return {k: _encode(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _encode(value.tolist())
    if isinstance(value, np.generic):
        return _encode(value.item())
    return value


def _decode(value):
    if isinstance(value, dict):
        if set(value) == {"__complex__"}:
            return complex(*value["__complex__"])
        return {k: _decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_decode(v) for v in value]
    return value


def _plain(value):
    """The JSON form of a value (lists for tuples), for comparisons."""
    return _decode(json.loads(json.dumps(_encode(value))))


# --- the result ----------------------------------------------------------------------

@dataclass
class SweepResult:
    """The records of a :func:`monte_carlo` or :func:`grid` sweep.

    Made by the sweeps (not meant to be built by hand); each parameter is kept
    as the attribute of the same name.

    Parameters
    ----------
    kind : {'monte_carlo', 'grid'}
        Which sweep made it.
    scenario : str
        The scenario's name.
    factory : str
        Its factory, ``'module:function'``.
    parameters : tuple of str
        The drawn or gridded quantities (keywords of the factory).
    records : list of dict
        One per run, in run order: ``'run'``, the values of ``parameters``,
        ``'feasible'`` (False: the scenario could not be built with these
        values, e.g. (6) or the Hurwitz test fails; ``'message'`` says why),
        ``'success'``, ``'message'`` (why a run failed), ``'outside_design_set'``
        and ``'design_set_violation'`` (a draw leaving the set the bounds
        were designed for), the metrics :data:`METRICS` (NaN when the run
        failed) and ``'warnings'``.
    time : numpy.ndarray
        The common time grid, :data:`ERROR_SAMPLES` uniform samples on [0, T].
    errors : numpy.ndarray
        Tracking error ``E`` of every run on ``time``, shape (runs,
        components, samples); NaN for failed runs.
    seed : int or None, optional
        The Monte-Carlo seed (None for a grid, the default).
    T : float, optional
        The horizon (s); default NaN.
    integrator : str or None, optional
        The runs' integrator (``simulate``'s ``integrator``; None, the
        default: its default).
    error_units : tuple of str or None, optional
        The unit of each component of ``errors`` (the plant's state units,
        from its family); None, the default, when unknown.
    input_unit : str or None, optional
        The unit of the control input (of ``max_abs_u``); None, the default,
        when unknown.

    See Also
    --------
    adaptive_hinf.sweep.monte_carlo : the Monte-Carlo sweep.
    adaptive_hinf.sweep.grid : the grid sweep.
    adaptive_hinf.plotting.plot_error_envelope : the errors over the runs.
    adaptive_hinf.plotting.plot_metric_histograms : the metrics over the runs.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5, 2.0]}, T=0.5,
    ...                     progress=False)
    >>> [r["gamma"] for r in res.records], res.errors.shape
    ([0.5, 2.0], (2, 1, 201))
    """

    kind: str
    scenario: str
    factory: str
    parameters: tuple
    records: list
    time: np.ndarray
    errors: np.ndarray
    seed: int | None = None
    T: float = math.nan
    integrator: str | None = None
    error_units: tuple | None = None
    input_unit: str | None = None
    _columns: list = field(default_factory=list, repr=False, init=False)

    def __len__(self) -> int:
        return len(self.records)

    def __repr__(self) -> str:
        c = self.counts()
        return (f"SweepResult({self.kind}, {self.scenario!r}, {c['runs']} runs: "
                f"{c['succeeded']} succeeded, {c['failed']} failed, "
                f"{c['infeasible']} infeasible, {c['outside_design_set']} outside the "
                "design set)")

    def counts(self) -> dict:
        """How many runs succeeded, failed, were infeasible or left the design set.

        Returns
        -------
        dict
            ``{'runs', 'succeeded', 'failed', 'infeasible',
            'outside_design_set'}``, each an int: all runs; those that
            succeeded; those feasible whose run failed; those whose scenario
            could not be built (``'feasible'`` False); those whose draw left
            the design set.

        See Also
        --------
        SweepResult.summary : The quantiles of the metrics, with these counts.
        SweepResult.column : One field of every record.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("genesio_tesi", {"poles": [[-1, -2, -3], [1, -2, -3]]},
        ...                     T=0.5, progress=False)
        >>> res.counts()["infeasible"]
        1
        """
        recs = self.records
        return {"runs": len(recs),
                "succeeded": sum(bool(r["success"]) for r in recs),
                "failed": sum(bool(r["feasible"]) and not r["success"] for r in recs),
                "infeasible": sum(not r["feasible"] for r in recs),
                "outside_design_set": sum(bool(r["outside_design_set"]) for r in recs)}

    def column(self, name: str) -> np.ndarray:
        """One field of every record as an array (floats; NaN where missing).

        Parameters
        ----------
        name : str
            A key of the records: ``'run'``, one of ``parameters``, a metric
            of :data:`METRICS`, ``'success'``, ...

        Returns
        -------
        numpy.ndarray
            One value per run, in run order: floats (None becomes NaN), or
            objects when the values are not numbers (e.g. vectors, text).

        Raises
        ------
        ValueError
            If `name` is not a field of the records (or there are none).

        See Also
        --------
        SweepResult.rows : Every field of every record, vectors flattened.
        SweepResult.summary : The quantiles of the metric columns.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5, 2.0]},
        ...                     T=0.5, progress=False)
        >>> res.column("gamma")
        array([0.5, 2. ])
        """
        if not isinstance(name, str) or not self.records or name not in self.records[0]:
            known = list(self.records[0]) if self.records else []
            raise ValueError(f"no field {name!r} in the records; fields are {known}")
        vals = [r[name] for r in self.records]
        try:
            return np.asarray([math.nan if v is None else v for v in vals], dtype=float)
        except (TypeError, ValueError):
            return np.asarray(vals, dtype=object)

    def rows(self) -> list[dict]:
        """The records as flat rows, one column per number.

        A vector value ``x`` becomes the columns ``x[0]``, ``x[1]``, ...; a
        non-real one (e.g. complex poles) stays one column, as text.

        Returns
        -------
        list of dict
            One row per run, in run order: ``{column: value}``.

        See Also
        --------
        SweepResult.to_pandas : These rows as a data frame.
        SweepResult.to_csv : These rows written to a CSV file.
        SweepResult.column : One field of every record, as an array.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.monte_carlo("cart_pendulum_case1_rho1", 1, seed=0, T=0.5,
        ...                            progress=False)
        >>> [k for k in res.rows()[0] if k.startswith("initial_state")]
        ['initial_state[0]', 'initial_state[1]']
        """
        rows = []
        for r in self.records:
            row = {}
            for k, v in r.items():
                if isinstance(v, (list, tuple)) and all(
                        isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
                    row.update({f"{k}[{i}]": x for i, x in enumerate(v)})
                elif isinstance(v, (list, tuple)):
                    row[k] = str(_encode(v)) if any(isinstance(x, complex) for x in v) \
                        else str(v)
                else:
                    row[k] = v
            rows.append(row)
        return rows

    def to_pandas(self) -> pandas.DataFrame:
        """The records as a :class:`pandas.DataFrame`, one row per run.

        Needs pandas (the ``sweep`` extra: ``pip install "adaptive-hinf[sweep]"``).

        Returns
        -------
        pandas.DataFrame
            The rows of :meth:`rows`, indexed by ``'run'``.

        Raises
        ------
        ImportError
            If pandas is not installed.

        See Also
        --------
        SweepResult.rows : The same rows as a list of dicts.
        SweepResult.to_csv : The rows written to a CSV file, without pandas.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5, 2.0]},
        ...                     T=0.5, progress=False)
        >>> res.to_pandas()["gamma"].tolist()
        [0.5, 2.0]
        """
        try:
            import pandas as pd
        except ImportError:   # pragma: no cover - pandas is in the test extra
            raise ImportError("SweepResult.to_pandas needs pandas: install the 'sweep' "
                              'extra, pip install "adaptive-hinf[sweep]"') from None
        return pd.DataFrame(self.rows()).set_index("run")

    def to_csv(self, path: str | os.PathLike) -> Path:
        """Write :meth:`rows` to a CSV file (no pandas needed).

        Parameters
        ----------
        path : str or os.PathLike
            The file to write (replaced if it exists); one column per field
            of :meth:`rows`, a header line first.

        Returns
        -------
        pathlib.Path
            `path`.

        Raises
        ------
        ValueError
            If `path` is not a file path.

        See Also
        --------
        SweepResult.rows : The rows written.
        SweepResult.to_pandas : The rows as a data frame.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5]}, T=0.5,
        ...                     progress=False)
        >>> p = res.to_csv(pathlib.Path(tempfile.mkdtemp()) / "sweep.csv")
        >>> p.read_text().splitlines()[0].split(",")[:2]
        ['run', 'gamma']
        """
        import csv

        if not isinstance(path, (str, os.PathLike)):
            raise ValueError(f"path must be a file path, got {path!r}")
        path = Path(path)
        rows = self.rows()
        names = list(dict.fromkeys(k for row in rows for k in row))
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=names)
            w.writeheader()
            w.writerows(rows)
        return path

    def summary(self, quantiles: Iterable[float] = (0.05, 0.25, 0.5, 0.75, 0.95)) -> dict:
        """Quantiles of each metric over the runs that succeeded.

        Parameters
        ----------
        quantiles : sequence of float, optional
            In [0, 1]; default 5 %, 25 %, 50 %, 75 %, 95 %.

        Returns
        -------
        dict
            ``{metric: {quantile: value}}`` for the :data:`METRICS`, and
            ``'counts'``: :meth:`counts`.

        Raises
        ------
        ValueError
            If `quantiles` is not a non-empty sequence of numbers in [0, 1].

        See Also
        --------
        SweepResult.counts : The counts of runs by outcome.
        SweepResult.column : One metric of every run, as an array.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5, 2.0]},
        ...                     T=0.5, progress=False)
        >>> sorted(res.summary((0.5,))["max_abs_u"])
        [0.5]
        """
        if isinstance(quantiles, (str, bytes)) or not hasattr(quantiles, "__iter__"):
            raise ValueError(f"quantiles must be a sequence of numbers in [0, 1], "
                             f"got {quantiles!r}")
        qs = _bounds_array(list(quantiles), "quantiles")
        if qs.ndim != 1 or qs.size == 0 or np.any((qs < 0) | (qs > 1)):
            raise ValueError(f"quantiles must be numbers in [0, 1], got {quantiles!r}")
        ok = self.column("success").astype(bool) if self.records else np.zeros(0, bool)
        out = {}
        for m in METRICS:
            v = self.column(m)[ok] if self.records else np.zeros(0)
            out[m] = {float(q): (float(np.quantile(v, q)) if v.size else math.nan)
                      for q in qs}
        out["counts"] = self.counts()
        return out


class SweepInterrupted(RuntimeError):
    """A user's executor broke during a sweep.

    The finished runs are kept: in the file given as ``out`` and in
    ``result``; the message says how to run the rest.

    Parameters
    ----------
    message : str
        What broke, and how to run the rest (``resume=True``).
    result : SweepResult
        The runs finished before the executor broke; kept as ``result``.

    See Also
    --------
    adaptive_hinf.sweep.monte_carlo : the sweeps that raise it (``executor=``).
    adaptive_hinf.sweep.grid : the same for grids.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> issubclass(ah.sweep.SweepInterrupted, RuntimeError)
    True
    """

    def __init__(self, message: str, result: SweepResult):
        super().__init__(message)
        self.result = result


# --- argument checks -----------------------------------------------------------------

def _as_scenario(scenario: Scenario | str) -> Scenario:
    from . import paper

    if isinstance(scenario, str):
        return paper.scenario(scenario)
    if not isinstance(scenario, paper.Scenario):
        raise ValueError(f"scenario must be a paper.Scenario or the name of one of "
                         f"paper.SCENARIOS, got {type(scenario).__name__}")
    if not scenario.recipe[0] and not isinstance(scenario.system, ct.InterconnectedSystem):
        raise ValueError(f"scenario {scenario.name!r} has neither a recipe (factory and "
                         "keyword values) to rebuild it from in a worker nor a loop (an "
                         "InterconnectedSystem) to vary; sweeps need one of them")
    return scenario


#: The factory of a scenario without a recipe (built from blocks): its runs
#: are the scenario itself, pickled to the workers and varied there.
OWN_LOOP = ""


def _signature(factory: str) -> inspect.Signature:
    return inspect.signature(_factory(factory))


def _check_names(names, factory: str, what: str, scenario: Scenario | None = None) -> None:
    if factory == OWN_LOOP and scenario is not None:
        known = scenario.parameter_names()
        for name in names:
            if name not in known:
                raise ValueError(f"unknown name {name!r} in {what}: scenario "
                                 f"{scenario.name!r} (built from blocks) varies {known}")
        return
    params = _signature(factory).parameters
    var_kw = any(p.kind is p.VAR_KEYWORD for p in params.values())
    for name in names:
        if not isinstance(name, str):
            raise ValueError(f"{what} keys must be keyword names of {factory}, got {name!r}")
        if var_kw:
            continue
        if name not in params or params[name].kind in (params[name].POSITIONAL_ONLY,
                                                       params[name].VAR_POSITIONAL):
            known = [p for p, v in params.items() if v.kind in (
                v.POSITIONAL_OR_KEYWORD, v.KEYWORD_ONLY)]
            raise ValueError(f"unknown name {name!r} in {what}: {factory} takes {known}")


def _check_T(T, scenario) -> float | None:
    if T is None:
        return None
    if isinstance(T, bool) or not isinstance(T, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(T) and T > 0):
        raise ValueError(f"T must be a finite horizon > 0 (s), got {T!r}")
    return float(T)


def _check_budget(value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"max_evaluations must be an integer >= 1, got {value!r}")
    return int(value)


#: The engines of :func:`monte_carlo` and :func:`grid`.
ENGINES = ("auto", "ensemble", "pool")


def _check_engine(integrator, engine, executor, workers) -> tuple[str | None, str]:
    """The sweep's integrator and the engine that runs it (see :func:`monte_carlo`)."""
    from ._compiled import numba_available

    if not isinstance(engine, str) or engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    if integrator is not None and (not isinstance(integrator, str)
                                   or integrator not in INTEGRATORS):
        raise ValueError(f"integrator must be None or one of {INTEGRATORS}, got "
                         f"{integrator!r}")
    parallel = executor is not None or workers is not None
    if engine == "ensemble":
        if parallel:
            raise ValueError("engine='ensemble' runs in this process over all cores; "
                             "executor and workers are for engine='pool'")
        if integrator not in (None, "compiled"):
            raise ValueError(f"engine='ensemble' integrates with the compiled BDF "
                             f"(integrator='compiled'), got integrator={integrator!r}")
        integrator = "compiled"
    if integrator != "compiled" or parallel or engine == "pool":
        return integrator, "pool"
    if numba_available():
        return integrator, "ensemble"
    if engine == "ensemble":
        warnings.warn("sweep: numba is not installed (pip install 'adaptive_hinf[fast]'); "
                      "engine='ensemble' runs the simulations one by one (engine='pool')",
                      stacklevel=3)
    return integrator, "pool"


def _check_flag(value, what: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{what} must be True or False, got {value!r}")
    return bool(value)


def _check_executor(executor, workers):
    if executor is not None and workers is not None:
        raise ValueError("give executor or workers, not both")
    if executor is not None and not isinstance(executor, cf.Executor):
        raise ValueError(f"executor must be a concurrent.futures.Executor (e.g. a "
                         f"ProcessPoolExecutor, or dask.distributed.Client(...)"
                         f".get_executor()), got {type(executor).__name__}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(
            workers, (int, np.integer)) or workers < 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")


def _nominal(factory: str, base: dict, name: str, scenario: Scenario | None = None):
    if name in base:
        return base[name]
    if factory == OWN_LOOP and scenario is not None:
        if name == "initial_state":
            return scenario.initial_state[:scenario.blocks["plant"].nstates].tolist()
        return scenario.params.get(name, scenario.system.params.get(name))
    p = _signature(factory).parameters.get(name)
    return None if p is None or p.default is p.empty else p.default


def _perturbation_table(factory: str, base: dict, perturb,
                        scenario: Scenario | None = None) -> dict:
    if perturb is not None and not isinstance(perturb, Mapping):
        raise ValueError(f"perturb must be a dict {{name: distribution}}, got "
                         f"{type(perturb).__name__}")
    default = DEFAULT_PERTURBATIONS.get(factory)
    if default is None and not perturb:
        raise ValueError(f"no default perturbations for scenarios of {factory}: pass "
                         "perturb={name: distribution} naming its keywords")
    table = dict(default or {})
    _check_names(list(perturb or {}), factory, "perturb", scenario)
    for name, dist in (perturb or {}).items():
        if dist is None:
            table.pop(name, None)
        else:
            table[name] = dist
    return table


def _draw(dist, name: str, rng, nominal):
    try:
        value = dist(rng) if callable(dist) else dist
    except Exception as exc:   # noqa: BLE001 - a user's distribution
        raise ValueError(f"the distribution of perturb[{name!r}] raised "
                         f"{type(exc).__name__}: {exc}") from exc
    if isinstance(value, (str, bytes, bool)) or value is None:
        raise ValueError(f"perturb[{name!r}] gave {value!r}, not a number or array")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"perturb[{name!r}] gave {value!r}, not a number or array") from None
    if nominal is not None and not isinstance(nominal, str):
        shape = np.shape(nominal)
        if arr.shape != shape:
            raise ValueError(f"perturb[{name!r}] gave a value of shape {arr.shape}; "
                             f"{name} has shape {shape} (nominal {nominal!r})")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"perturb[{name!r}] gave a non-finite value {value!r}")
    return float(arr) if arr.ndim == 0 else arr.tolist()


def _stream(run_seed: np.random.SeedSequence, name: str) -> np.random.Generator:
    key = zlib.crc32(name.encode())
    return np.random.default_rng(np.random.SeedSequence(
        run_seed.entropy, spawn_key=tuple(run_seed.spawn_key) + (key,)))


# --- the sweeps ----------------------------------------------------------------------

def monte_carlo(scenario: Scenario | str, n: int, seed: int, *, perturb: dict | None = None,
                executor: cf.Executor | None = None, workers: int | None = None,
                progress: bool = True, T: float | None = None,
                out: str | os.PathLike | None = None, resume: bool = False,
                max_evaluations: int = DEFAULT_MAX_EVALUATIONS,
                integrator: str | None = None, engine: str = "auto") -> SweepResult:
    """``n`` runs of a scenario, each with the uncertain quantities drawn afresh.

    Parameters
    ----------
    scenario : paper.Scenario or str
        The scenario (with a ``Scenario.recipe``), or
        the name of one of :data:`adaptive_hinf.paper.SCENARIOS`.  Its
        keyword values not drawn stay as they are.
    n : int
        Number of runs, >= 1.
    seed : int
        Seed (>= 0) of ``numpy.random.SeedSequence``; run i draws from its i-th
        spawned child, each quantity from its own stream of it, so run i's
        draws depend neither on ``n`` nor on the executor.
    perturb : dict, optional
        ``{name: distribution}`` updating the scenario family's default table
        (:data:`DEFAULT_PERTURBATIONS`, :func:`register_family`); ``name`` a
        keyword of the scenario's
        factory; ``distribution`` a callable ``f(rng) -> value`` (e.g.
        :class:`Uniform`, :class:`Normal`, or any function of a
        :class:`numpy.random.Generator`) returning a value of the quantity's
        shape, a fixed value, or None (keep the scenario's value).  Required
        for scenario families without a default table.

        The defaults draw, for the cart-pendulum (the paper's value in
        brackets; every range wider than the paper's):

        ========================= ============================ ============
        ``cart_mass_amplitude``   U(0, 0.25) kg                [0.1]
        ``cart_mass_frequency``   U(0.5, 10) rad/s             [2]
        ``pole_mass_scale``       U(0.5, 2) x the paper's m_p  [1]
        ``disturbance_amplitude`` U(0, 5)                      [2]
        ``disturbance_frequency`` U(1, 20) rad/s               [5]
        ``initial_state``         U([-0.5, -1], [0.5, 1])      [(0.05, 0)]
        ========================= ============================ ============

        and for Genesio-Tesi, with
        ``theta_i(t) = mean_i + amplitude_i sin(frequency_i t + phase_i)``:

        ========================= ============================ ===================
        ``theta_mean``            U([-2, 0, 0], [2, 4, 2.4])   [(0, 2, 1.2)]
        ``theta_amplitude``       U(0, [9, 3, 1.5])            [(6, 2, 1)]
        ``theta_frequency``       U(0.5, 2) rad/s              [(1, 1, 1)]
        ``theta_phase``           U(0, 2 pi)                   [(0, pi/2, pi)]
        ``drive_initial_state``   U([-1, -2, 0], [1, 0, 2])    [(0, -1, 1)]
        ========================= ============================ ===================

        A draw leaving the set the bounds were designed for is flagged in its
        record (``outside_design_set``, ``design_set_violation``): for the
        cart-pendulum masses with ``m_p(t) <= m_c(t) <= m_max`` failing
        somewhere on [0, T] (what ``b(X)`` assumes); for Genesio-Tesi a drive
        that diverges (the theorems assume a bounded reference; the bounds
        ``L = x1^2``, ``phi = -X`` hold for every theta(t)).
    executor : concurrent.futures.Executor, optional
        Runs the simulations (e.g. a ``ProcessPoolExecutor``, or
        ``dask.distributed.Client(...).get_executor()``).  If it breaks, the
        sweep stops with :class:`SweepInterrupted`, the finished records kept.
    workers : int, optional
        Run in the toolbox's own pool of this many processes.  A worker process
        that dies mid-run makes that run a failed record saying so, and the
        sweep goes on in a fresh pool.  Default (neither ``executor`` nor
        ``workers``): in this process.
    progress : bool, optional
        A tqdm progress bar (``tqdm.auto``) when tqdm is installed (default).
    T : float, optional
        Horizon (s); default the scenario's.
    out : path, optional
        A JSON-lines file receiving each record as its run finishes.
    resume : bool, optional
        Continue the sweep in ``out``: run only the runs missing there (same
        seed, same draws) and give the result of an uninterrupted sweep.  A
        larger ``n`` extends a finished sweep: its first runs are the same
        draws, so only the new ones run.
    max_evaluations : int, optional
        Budget of right-hand-side evaluations of each run (see
        :func:`adaptive_hinf.simulate`); default 200,000, ten times what the
        paper's scenarios need over their horizons, so that a run grinding
        through a diverging or nearly discontinuous loop fails in about a
        second instead of half a minute.
    integrator : str, optional
        The integrator of every run (:func:`adaptive_hinf.simulate`'s
        ``integrator``); default :func:`~adaptive_hinf.simulate`'s.  It is part
        of the sweep (its ``out`` file's header): a sweep is resumed with the
        integrator it was started with.
    engine : {'auto', 'ensemble', 'pool'}, optional
        How the runs execute; the records do not depend on it.  ``'pool'``:
        each run by ``Scenario.simulate`` in this process, in the toolbox's
        pool (``workers``) or on ``executor``.  ``'ensemble'`` (the ``fast``
        extra; implies ``integrator='compiled'``): in this process, the runs
        built one by one and those whose loops compile and share a structure
        integrated together, :data:`ENSEMBLE_CHUNK` at a time, in one compiled
        call over all cores, each to the bit as its own ``simulate(...,
        integrator='compiled')`` (``wall_time_s`` is then the run's share of
        its chunk's integration); the other runs one by one as with
        ``'pool'``; the records written as each chunk finishes.  ``'auto'``
        (default): ``'ensemble'`` for ``integrator='compiled'`` without
        ``executor`` or ``workers``, else ``'pool'``.  Without numba,
        ``'ensemble'`` says so in a warning and runs as ``'pool'`` (and
        ``simulate`` falls back from ``'compiled'`` to ``'odeint'``, saying so
        in each record's warnings).

    Returns
    -------
    SweepResult
        ``n`` records in run order, the drawn quantities in ``parameters``,
        and the tracking error of every run on a common grid of
        :data:`ERROR_SAMPLES` samples.

    Raises
    ------
    ValueError
        Naming the argument: ``scenario`` unknown or neither a recipe nor a
        loop; ``n`` or ``max_evaluations`` not an integer >= 1; ``seed`` not
        an integer >= 0; ``T`` not a finite horizon > 0; both ``executor``
        and ``workers``, or either of the wrong type; ``engine`` or
        ``integrator`` unknown or incompatible; ``perturb`` naming no keyword
        of the factory or a distribution giving a value of the wrong shape, or
        no default table for the family; ``resume`` without ``out``, ``out``
        an existing file without ``resume``, or a file of another sweep.
    SweepInterrupted
        If ``executor`` breaks; the finished records are kept.

    Warns
    -----
    UserWarning
        With ``engine='ensemble'`` when numba is not installed.

    See Also
    --------
    adaptive_hinf.sweep.grid : one run per combination of design values.
    adaptive_hinf.sweep.register_family : default perturbations of a family.
    adaptive_hinf.plotting.plot_error_envelope : draws the result's errors.
    adaptive_hinf.plotting.plot_metric_histograms : draws its metrics.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> res = ah.sweep.monte_carlo("cart_pendulum_case1_rho0.3", 4, seed=1, T=0.5,
    ...                            progress=False)
    >>> res.counts()["runs"], res.errors.shape
    (4, (4, 1, 201))
    >>> sorted(res.parameters)[:2]
    ['cart_mass_amplitude', 'cart_mass_frequency']
    """
    scenario = _as_scenario(scenario)
    factory, base = scenario.recipe
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n (the number of runs) must be an integer >= 1, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    T = _check_T(T, scenario)
    _check_executor(executor, workers)
    progress = _check_flag(progress, "progress")
    resume = _check_flag(resume, "resume")
    budget = _check_budget(max_evaluations)
    integrator, engine = _check_engine(integrator, engine, executor, workers)
    table = _perturbation_table(factory, base, perturb, scenario)
    runs = []
    for child in np.random.SeedSequence(int(seed)).spawn(int(n)):
        runs.append({name: _draw(dist, name, _stream(child, name),
                                 _nominal(factory, base, name, scenario))
                     for name, dist in table.items()})
    header = {"kind": "monte_carlo", "factory": factory, "scenario": scenario.name,
              "base": _plain(base), "seed": int(seed), "n": int(n), "T": T,
              "parameters": list(table), "max_evaluations": budget,
              "integrator": integrator}
    return _sweep(header, scenario, factory, base, tuple(table), runs, T, executor,
                  workers, progress, out, resume, engine)


def grid(scenario: Scenario | str, values: dict, *, executor: cf.Executor | None = None,
         workers: int | None = None, progress: bool = True, T: float | None = None,
         out: str | os.PathLike | None = None, resume: bool = False,
         max_evaluations: int = DEFAULT_MAX_EVALUATIONS, integrator: str | None = None,
         engine: str = "auto") -> SweepResult:
    """One run for every combination of design values.

    Parameters
    ----------
    scenario : paper.Scenario or str
        The scenario (any with a ``Scenario.recipe``),
        or the name of one of :data:`adaptive_hinf.paper.SCENARIOS`.
    values : dict
        ``{name: sequence of values}``, ``name`` a keyword of the scenario's
        factory: for the paper's scenarios ``rho`` (with ``r = rho^2``), ``r``,
        ``gamma``, ``delta1``, ``sigma1``, ``delta2``, ``sigma2``, ``poles``,
        ``K``, ``P``, ``smoothing_floor``, and the physical quantities.  The
        runs go through ``itertools.product`` of the sequences, the last name
        varying fastest.  A combination the factory refuses (e.g. (6) or the
        Hurwitz test fails) is recorded as infeasible with the reason.
    executor : concurrent.futures.Executor, optional
        Runs the simulations; as for :func:`monte_carlo`.
    workers : int, optional
        The toolbox's own pool of this many processes; as for
        :func:`monte_carlo`.  Default (neither): in this process.
    progress : bool, optional
        A tqdm progress bar when tqdm is installed; default True.
    T : float, optional
        Horizon (s); default the scenario's.
    out : str or os.PathLike, optional
        A JSON-lines file receiving each record as its run finishes.
    resume : bool, optional
        Run only the runs missing in ``out``; default False.
    max_evaluations : int, optional
        Budget of right-hand-side evaluations of each run; default 200,000.
    integrator : str, optional
        The integrator of every run (:func:`adaptive_hinf.simulate`'s);
        default its default.
    engine : {'auto', 'ensemble', 'pool'}, optional
        How the runs execute (see :func:`monte_carlo`); default ``'auto'``.

    Returns
    -------
    SweepResult
        One record per combination, in ``itertools.product`` order, the
        gridded names in ``parameters``; infeasible combinations recorded
        with ``feasible=False`` and the reason in ``message``.

    Raises
    ------
    ValueError
        Naming the argument: ``values`` empty, naming no keyword of the
        factory, or with an empty sequence; and as :func:`monte_carlo`
        (``T``, ``executor``, ``workers``, ``engine``, ``out``, ``resume``).
    SweepInterrupted
        If ``executor`` breaks; the finished records are kept.

    See Also
    --------
    adaptive_hinf.sweep.monte_carlo : runs with the uncertain quantities drawn.
    adaptive_hinf.plotting.plot_grid_heatmap : draws one metric over two names.
    adaptive_hinf.baselines.compare : a grid over controllers and conditions.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> res = ah.sweep.grid("cart_pendulum_case1_rho1",
    ...                     {"rho": [0.3, 1.0], "poles": [[-1 + 1j, -1 - 1j], [-3, -4]]},
    ...                     T=0.5, progress=False)
    >>> [r["feasible"] for r in res.records]
    [True, False, True, False]
    >>> res.records[1]["message"][:60]
    "ValueError: the paper's P does not satisfy (6) for rho = 0.3"
    """
    scenario = _as_scenario(scenario)
    factory, base = scenario.recipe
    if not isinstance(values, Mapping) or not values:
        raise ValueError(f"values must be a non-empty dict {{name: sequence of values}}, "
                         f"got {values!r}")
    _check_names(list(values), factory, "the grid", scenario)
    for name, vals in values.items():
        if isinstance(vals, (str, bytes, Mapping)) or not hasattr(vals, "__iter__") \
                or len(list(vals)) == 0:
            raise ValueError(f"grid values of {name!r} must be a non-empty sequence, "
                             f"got {vals!r}")
    T = _check_T(T, scenario)
    _check_executor(executor, workers)
    progress = _check_flag(progress, "progress")
    resume = _check_flag(resume, "resume")
    budget = _check_budget(max_evaluations)
    integrator, engine = _check_engine(integrator, engine, executor, workers)
    names = tuple(values)
    runs = [dict(zip(names, _plain(list(combo)), strict=True))
            for combo in itertools.product(*(list(v) for v in values.values()))]
    header = {"kind": "grid", "factory": factory, "scenario": scenario.name,
              "base": _plain(base), "seed": None, "n": len(runs), "T": T,
              "parameters": list(names), "max_evaluations": budget,
              "integrator": integrator}
    return _sweep(header, scenario, factory, base, names, runs, T, executor, workers,
                  progress, out, resume, engine)


# --- execution -----------------------------------------------------------------------

def _progress_bar(total: int, initial: int, enabled: bool, desc: str):
    if not enabled:
        return None
    try:
        with warnings.catch_warnings():   # without ipywidgets: the text bar, silently
            warnings.simplefilter("ignore")
            from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=initial, desc=desc, unit="run", mininterval=0.5)


def _load(path: Path, header: dict, runs: list) -> tuple[dict, bool]:
    """The records already in ``path`` (a sweep with the same header), and
    whether this call extends it (a Monte-Carlo sweep with more runs: its
    first runs are the same draws, the seeds being spawned by run index)."""
    done: dict[int, dict] = {}
    with path.open() as fh:
        lines = fh.read().splitlines()
    if not lines:
        return done, False
    try:
        first = json.loads(lines[0])
    except json.JSONDecodeError:
        raise ValueError(f"out = {str(path)!r} is not a sweep file of this toolbox") from None
    if first.get("format") != _FORMAT:
        raise ValueError(f"out = {str(path)!r} is not a sweep file of this toolbox")
    extends = False
    if header.get("kind") == "monte_carlo" and isinstance(first.get("n"), int) \
            and first["n"] != header["n"]:
        if first["n"] > header["n"]:
            raise ValueError(f"out = {str(path)!r} holds a sweep of n = {first['n']} runs; "
                             f"this call asks for n = {header['n']}: resume with n >= "
                             f"{first['n']} (more runs extend it), or write to another file")
        extends = True
    for key, value in header.items():
        if key == "n" and extends:
            continue
        if key == "integrator" and key not in first and value is None:
            continue          # a file written before sweeps chose integrators
        if _plain(first.get(key)) != _plain(value):
            raise ValueError(
                f"out = {str(path)!r} holds another sweep: its {key} is "
                f"{first.get(key)!r}, this call's is {value!r}; resume with the same "
                "arguments, or write to another file")
    for line in lines[1:]:
        try:
            item = _decode(json.loads(line))
        except json.JSONDecodeError:   # a line cut short by a crash
            continue
        i = item.get("run")
        if not isinstance(i, int) or not 0 <= i < len(runs):
            continue
        if _plain(item["values"]) != _plain(runs[i]):
            raise ValueError(f"out = {str(path)!r}: run {i} was made with other values "
                             f"({item['values']}) than this call draws ({runs[i]}); "
                             "were the distributions changed?")
        done[i] = item["record"]
    return done, extends


def _sweep(header, scenario, factory, base, names, runs, T, executor, workers, progress,
           out, resume, engine="pool") -> SweepResult:
    if resume and out is None:
        raise ValueError("resume=True needs out=PATH, the file of the sweep to continue")
    if out is not None and not isinstance(out, (str, os.PathLike)):
        raise ValueError(f"out must be a file path, got {out!r}")
    path = None if out is None else Path(out)
    done: dict = {}
    if path is not None:
        if path.exists() and not resume:
            raise ValueError(f"out = {str(path)!r} exists; pass resume=True to continue "
                             "that sweep, or choose another file")
        if path.exists() and path.stat().st_size > 0:
            done, extends = _load(path, header, runs)
            with path.open("rb+") as fb:   # a line cut short by a crash: end it
                fb.seek(-1, os.SEEK_END)
                if fb.read(1) != b"\n":
                    fb.write(b"\n")
            if extends:   # the header says how many runs the file is for
                lines = path.read_text().splitlines(keepends=True)
                lines[0] = json.dumps(_encode({"format": _FORMAT, **header})) + "\n"
                tmp = path.with_name(path.name + ".tmp")
                tmp.write_text("".join(lines))
                os.replace(tmp, path)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            with path.open("w") as fhead:
                fhead.write(json.dumps(_encode({"format": _FORMAT, **header})) + "\n")
    check = _DESIGN_SETS.get(factory)
    own = scenario if factory == OWN_LOOP else None
    tasks = [_Task(i, factory, {**base, **runs[i]}, T, check, header["max_evaluations"],
                   own, header["integrator"]) for i in range(len(runs)) if i not in done]
    bar = _progress_bar(len(runs), len(done), progress, scenario.name)
    fh = path.open("a") if path is not None else None

    def emit(task: _Task, record: dict) -> None:
        done[task.index] = record
        if fh is not None:
            fh.write(json.dumps(_encode({"run": task.index, "values": runs[task.index],
                                         "record": record})) + "\n")
            fh.flush()
        if bar is not None:
            bar.update(1)

    def result() -> SweepResult:
        return _assemble(header, scenario, factory, names, runs, done, T)

    try:
        if engine == "ensemble":
            _ensemble(tasks, emit)
        elif executor is None and workers is None:
            for task in tasks:
                emit(task, _run(task))
        elif executor is None:
            _own_pool(tasks, int(workers), emit)
        else:
            failure = _user_executor(executor, tasks, emit)
            if failure is not None:
                left = len(runs) - len(done)
                where = (f"they are in out = {str(path)!r}; call again with the same "
                         "arguments and resume=True (with a working executor) to run the "
                         f"{left} missing runs" if path is not None else
                         "pass out=PATH to keep records across calls and resume=True to "
                         "run only the missing ones")
                raise SweepInterrupted(
                    f"the executor broke ({failure}) after {len(done)} of {len(runs)} "
                    f"runs; the finished runs are kept: {where}", result())
    finally:
        if fh is not None:
            fh.close()
        if bar is not None:
            bar.close()
    return result()


def _user_executor(executor, tasks, emit) -> str | None:
    """Run ``tasks`` on a user's executor; the first failure ends the sweep."""
    futures = {}
    try:
        for task in tasks:
            futures[executor.submit(_run, task)] = task
    except Exception as exc:   # noqa: BLE001 - e.g. a pool already broken or shut down
        for f in futures:
            f.cancel()
        return f"{type(exc).__name__}: {exc}"
    failure = None
    for f in cf.as_completed(futures):
        try:
            rec = f.result()
        except BaseException as exc:   # noqa: BLE001 - the executor's failure
            if isinstance(exc, KeyboardInterrupt):
                raise
            failure = failure or f"{type(exc).__name__}: {exc}"
            continue
        emit(futures[f], rec)
    if failure is not None:
        for f in futures:
            f.cancel()
    return failure


def _own_pool(tasks, workers: int, emit) -> None:
    """Run ``tasks`` in a pool of ``workers`` processes; a run whose worker
    dies becomes a failed record, and the rest go on in a fresh pool."""
    pending = deque(tasks)
    breaks: dict = {}
    futile = 0
    ctx = multiprocessing.get_context()
    while pending:
        slots = ctx.Array("q", [-1] * (2 * workers), lock=False)
        counter = ctx.Value("i", 0)
        pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                      initializer=_worker_init, initargs=(slots, counter))
        inflight: dict = {}
        broken = False
        try:
            while pending or inflight:
                while pending and len(inflight) < 2 * workers:
                    try:
                        future = pool.submit(_run, pending[0])
                    except cf.process.BrokenProcessPool:
                        broken = True
                        break
                    inflight[future] = pending.popleft()
                if broken and not inflight:
                    break
                finished, _ = cf.wait(inflight, return_when=cf.FIRST_COMPLETED)
                for f in finished:
                    try:
                        rec = f.result()
                    except cf.process.BrokenProcessPool:
                        broken = True
                        continue
                    emit(inflight.pop(f), rec)
                if broken:
                    break
        except KeyboardInterrupt:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        if not broken:
            pool.shutdown()
            return
        processes = dict(getattr(pool, "_processes", None) or {})
        pool.shutdown(wait=True)
        lost = []
        for f, task in inflight.items():
            if f.done() and not f.cancelled() and f.exception() is None:
                emit(task, f.result())   # finished before the pool broke
            else:
                lost.append(task)
        futile = futile + 1 if not lost else 0
        if futile >= 3:
            raise RuntimeError("the process pool broke three times in a row before any run "
                               "started (can worker processes start here?); the finished "
                               "runs are kept in out= if given: resume=True continues")
        culprits = {}
        for k in range(workers):
            pid, run = int(slots[2 * k]), int(slots[2 * k + 1])
            if run >= 0:
                culprits[run] = pid
        for task in reversed(lost):
            if task.index in culprits:
                pid = culprits[task.index]
                emit(task, _died(task, pid, processes.get(pid)))
                continue
            breaks[task.index] = breaks.get(task.index, 0) + 1
            if breaks[task.index] >= 3:
                emit(task, _died(task, None, None, breaks[task.index]))
            else:
                pending.appendleft(task)


def _died(task: _Task, pid, process, times: int = 1) -> dict:
    rec = {"feasible": True, "success": False, "outside_design_set": False,
           "design_set_violation": "", "warnings": ""}
    rec.update({m: math.nan for m in METRICS})
    if pid is None:
        rec["message"] = (f"the process pool broke {times} times while this run was "
                          "pending, and no worker was seen running it")
    else:
        how = ""
        code = getattr(process, "exitcode", None)
        if code is not None and code < 0:
            with contextlib.suppress(ValueError):
                how = f", killed by {signal.Signals(-code).name}"
        elif code is not None:
            how = f", exit code {code}"
        rec["message"] = (f"the worker process running this run (pid {pid}) died{how}; "
                          "the sweep went on in a fresh pool")
    rec["error"] = None
    return rec


def _assemble(header, scenario, factory, names, runs, done, T) -> SweepResult:
    records, errs = [], []
    ncomp = len(scenario.error_components)
    for i, values in enumerate(runs):
        rec = done.get(i)
        if rec is None:
            continue
        rec = dict(rec)
        e = rec.pop("error", None)
        errs.append(np.full((ncomp, ERROR_SAMPLES), np.nan) if e is None
                    else np.asarray(e, dtype=float))
        records.append({"run": i, **values, **rec})
    horizon = scenario.T if T is None else T
    errors = (np.stack(errs) if errs else np.zeros((0, ncomp, ERROR_SAMPLES)))
    state_units, input_unit = plant_units(scenario.system)
    error_units = None if state_units is None else tuple(
        state_units[i] if i < len(state_units) else "" for i in scenario.error_components)
    return SweepResult(kind=header["kind"], scenario=scenario.name, factory=factory,
                       parameters=tuple(names), records=records,
                       time=np.linspace(0.0, horizon, ERROR_SAMPLES), errors=errors,
                       seed=header["seed"], T=float(horizon),
                       integrator=header.get("integrator"), error_units=error_units,
                       input_unit=input_unit)

