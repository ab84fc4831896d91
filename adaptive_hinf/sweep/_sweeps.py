"""The two sweeps, :func:`monte_carlo` and :func:`grid`, and the body they share."""

from __future__ import annotations

import concurrent.futures as cf
import itertools
import json
import os
import warnings
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .._checks import check_integer
from ..scenario import Scenario
from ._checks import (
    OWN_LOOP,
    as_scenario,
    check_names,
    check_run_options,
)
from ._draws import draw, nominal_value, perturbation_table, stream
from ._ensemble import run_ensemble
from ._families import DESIGN_SETS
from ._pool import own_pool, user_executor
from ._runs import DEFAULT_MAX_EVALUATIONS, Task, run
from ._store import FORMAT, SweepInterrupted, SweepResult, assemble, encode, load, plain


def monte_carlo(scenario: Scenario | str, n: int, seed: int, *, perturb: dict | None = None,
                executor: cf.Executor | None = None, workers: int | None = None,
                progress: bool = True, T: float | None = None,
                out: str | os.PathLike | None = None, resume: bool = False,
                max_evaluations: int = DEFAULT_MAX_EVALUATIONS,
                integrator: str | None = None, engine: str = "auto") -> SweepResult:
    """``n`` runs of a scenario, each with the uncertain quantities drawn afresh.

    Parameters
    ----------
    scenario : Scenario or str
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
        integrated together, ``config.defaults['sweep.ensemble_chunk']``
        (:mod:`adaptive_hinf.config`) at a time, in one compiled call over all
        cores, each to the bit as its own ``simulate(...,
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
    scenario = as_scenario(scenario)
    factory, base = scenario.recipe
    check_integer(n, "n (the number of runs)", 1)
    check_integer(seed, "seed", 0)
    T, progress, resume, budget, integrator, engine = check_run_options(
        scenario, T, executor, workers, progress, resume, max_evaluations, integrator, engine)
    table = perturbation_table(factory, base, perturb, scenario)
    runs = []
    for child in np.random.SeedSequence(int(seed)).spawn(int(n)):
        runs.append({name: draw(dist, name, stream(child, name),
                                nominal_value(factory, base, name, scenario))
                     for name, dist in table.items()})
    header = {"kind": "monte_carlo", "factory": factory, "scenario": scenario.name,
              "base": plain(base), "seed": int(seed), "n": int(n), "T": T,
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
    scenario : Scenario or str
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
    adaptive_hinf.comparison.compare : a grid over controllers and conditions.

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
    scenario = as_scenario(scenario)
    factory, base = scenario.recipe
    if not isinstance(values, Mapping) or not values:
        raise ValueError(f"values must be a non-empty dict {{name: sequence of values}}, "
                         f"got {values!r}")
    check_names(list(values), factory, "the grid", scenario)
    for name, vals in values.items():
        if isinstance(vals, (str, bytes, Mapping)) or not hasattr(vals, "__iter__") \
                or len(list(vals)) == 0:
            raise ValueError(f"grid values of {name!r} must be a non-empty sequence, "
                             f"got {vals!r}")
    T, progress, resume, budget, integrator, engine = check_run_options(
        scenario, T, executor, workers, progress, resume, max_evaluations, integrator, engine)
    names = tuple(values)
    runs = [dict(zip(names, plain(list(combo)), strict=True))
            for combo in itertools.product(*(list(v) for v in values.values()))]
    header = {"kind": "grid", "factory": factory, "scenario": scenario.name,
              "base": plain(base), "seed": None, "n": len(runs), "T": T,
              "parameters": list(names), "max_evaluations": budget,
              "integrator": integrator}
    return _sweep(header, scenario, factory, base, names, runs, T, executor, workers,
                  progress, out, resume, engine)


# --- the common body: the file, the tasks, the engine --------------------------------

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
            done, extends = load(path, header, runs)
            with path.open("rb+") as fb:   # a line cut short by a crash: end it
                fb.seek(-1, os.SEEK_END)
                if fb.read(1) != b"\n":
                    fb.write(b"\n")
            if extends:   # the header says how many runs the file is for
                lines = path.read_text().splitlines(keepends=True)
                lines[0] = json.dumps(encode({"format": FORMAT, **header})) + "\n"
                tmp = path.with_name(path.name + ".tmp")
                tmp.write_text("".join(lines))
                os.replace(tmp, path)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            with path.open("w") as fhead:
                fhead.write(json.dumps(encode({"format": FORMAT, **header})) + "\n")
    check = DESIGN_SETS.get(factory)
    own = scenario if factory == OWN_LOOP else None
    tasks = [Task(i, factory, {**base, **runs[i]}, T, check, header["max_evaluations"],
                  own, header["integrator"]) for i in range(len(runs)) if i not in done]
    bar = _progress_bar(len(runs), len(done), progress, scenario.name)
    fh = path.open("a") if path is not None else None

    def emit(task: Task, record: dict) -> None:
        done[task.index] = record
        if fh is not None:
            fh.write(json.dumps(encode({"run": task.index, "values": runs[task.index],
                                        "record": record})) + "\n")
            fh.flush()
        if bar is not None:
            bar.update(1)

    def result() -> SweepResult:
        return assemble(header, scenario, factory, names, runs, done, T)

    try:
        if engine == "ensemble":
            run_ensemble(tasks, emit, names)
        elif executor is None and workers is None:
            for task in tasks:
                emit(task, run(task))
        elif executor is None:
            own_pool(tasks, int(workers), emit)
        else:
            failure = user_executor(executor, tasks, emit)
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
