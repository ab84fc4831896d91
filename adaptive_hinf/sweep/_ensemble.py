"""The ensemble engine: the runs of one loop structure integrated together, in
one compiled call over all cores."""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence

import numpy as np

from .._errors import K_ERROR
from ..config import get_default
from ..simulate import (
    compiled_loop,
    compiled_response,
)
from ._runs import Task, begin, conclude, new_record, refused, run, said
from ._variation import Variation, derive

#: stops of the right-hand side whose message the run's own loop must give
#: (code 2, the budget, is said from the counts alone)
_OWN_STOPS = (1.0, 3.0)


def run_ensemble(tasks: list[Task], emit: Callable[[Task, dict], None],
                 names: Sequence[str] = (), chunk: int | None = None) -> None:
    """Run ``tasks`` (varying the keywords ``names``) in chunks.

    When the runs differ only in their factory's loop constants
    (:mod:`._variation`), each run's values are written into the reference
    run's compiled loop; otherwise each run's scenario is built here.  The
    runs whose loops compile and share a structure are integrated together
    by the compiled BDF over all cores (``simulate(..., integrator='compiled')``
    run by run, to the bit), the others one by one as :func:`run` does; each
    chunk's records are emitted in run order."""
    chunk = get_default("sweep.ensemble_chunk") if chunk is None else chunk
    variation = derive(tasks, names)
    for start in range(0, len(tasks), chunk):
        batch = tasks[start:start + chunk]
        records: dict[int, dict] = {}
        groups: dict[tuple, list] = {}
        for task in batch:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                entry = (_varied(task, variation) if variation is not None
                         else _built(task))
            if entry is None:                   # a loop that does not compile: alone
                records[task.index] = run(task)
                continue
            if isinstance(entry, dict):         # refused by the factory
                entry["warnings"] = said(caught)
                records[task.index] = entry
                continue
            rec, scenario, T, loop, k, x0 = entry
            groups.setdefault((id(loop.module), T), []).append(
                (task, rec, scenario, T, loop, k, x0, list(caught)))
        for runs in groups.values():
            _integrate(runs, records, variation)
        for task in batch:
            emit(task, records[task.index])


def _built(task: Task):
    """The run's scenario built by its factory, ready to integrate; its
    record when the factory refuses it; None when its loop does not compile."""
    rec, scenario = begin(task)
    if scenario is None:
        return rec
    T = scenario.T if task.T is None else task.T
    loop = compiled_loop(scenario.system, scenario.params or None, True)[0]
    if loop is None:
        return None
    return (rec, scenario, T, loop, loop.fresh_constants(task.max_evaluations),
            np.asarray(scenario.initial_state, dtype=float))


def _varied(task: Task, variation: Variation):
    """The run's values written into the reference run's loop; or its record
    when the factory's check refuses them."""
    rec = new_record()
    try:
        k, x0 = variation.run_constants(task.kwargs, task.max_evaluations)
    except Exception as exc:   # noqa: BLE001 - an infeasible run, recorded
        return refused(rec, exc)
    scenario = variation.scenario
    T = scenario.T if task.T is None else task.T
    return rec, scenario, T, variation.loop, k, x0


def _integrate(runs: list, records: dict, variation: Variation | None) -> None:
    T = runs[0][3]
    times = np.linspace(0.0, T, get_default("simulate.npoints"))
    first = runs[0][4]
    first.prepare_integrator()
    ks = np.array([r[5] for r in runs])
    x0s = np.array([r[6] for r in runs])
    began = time.perf_counter()
    xs, infos, ends = first.integrate_many(
        times, x0s, ks, get_default("simulate.compiled_rtol"),
        get_default("simulate.compiled_atol"))
    wall = (time.perf_counter() - began) / len(runs)
    for i, (task, rec, scenario, T, loop, _, _, caught) in enumerate(runs):
        with warnings.catch_warnings(record=True) as later:
            warnings.simplefilter("always")
            kwargs = None if variation is None else task.kwargs
            if variation is not None and ks[i][K_ERROR] in _OWN_STOPS:
                # the stop's message from the run's own loop, built as before
                _, own = begin(task)
                if own is not None:
                    scenario, kwargs = own, None
                    loop = compiled_loop(own.system, own.params or None, True)[0] or loop
            response, failure = None, None
            try:
                response = compiled_response(
                    scenario.system, scenario.params or None, loop, None, times, xs[i],
                    ks[i], infos[i], ends[i], wall, 0.0)
            except Exception as exc:   # noqa: BLE001 - a failed run is recorded
                failure = exc
            conclude(task, rec, scenario, T, response, failure, kwargs)
        rec["warnings"] = said(caught + list(later))
        records[task.index] = rec
