"""The ensemble engine: the runs of one loop structure integrated together, in
one compiled call over all cores."""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable

import numpy as np

from ..config import get_default
from ..simulate import (
    compiled_loop,
    compiled_response,
)
from ._runs import Task, begin, conclude, run


def run_ensemble(tasks: list[Task], emit: Callable[[Task, dict], None],
                 chunk: int | None = None) -> None:
    """Run ``tasks`` in chunks: each run's scenario built here, the runs whose
    loops compile and share a structure integrated together by the compiled
    BDF over all cores (``simulate(..., integrator='compiled')`` run by run,
    to the bit), the others one by one as :func:`run` does; each chunk's
    records emitted in run order."""
    chunk = get_default("sweep.ensemble_chunk") if chunk is None else chunk
    for start in range(0, len(tasks), chunk):
        batch = tasks[start:start + chunk]
        records: dict[int, dict] = {}
        groups: dict[tuple, list] = {}
        for task in batch:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                rec, scenario = begin(task)
                loop = None
                if scenario is not None:
                    T = scenario.T if task.T is None else task.T
                    loop, _, _, _ = compiled_loop(scenario.system,
                                                  scenario.params or None, True)
            if scenario is None or loop is None:
                records[task.index] = (run(task) if scenario is not None else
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
                    conclude(task, rec, scenario, T, response, failure)
                rec["warnings"] = "; ".join(dict.fromkeys(
                    str(w.message) for w in caught + list(later)))
                records[task.index] = rec
        for task in batch:
            emit(task, records[task.index])
