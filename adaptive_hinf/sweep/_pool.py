"""Execution of a sweep's runs on several processes: the toolbox's own pool (and
the signals of its workers), or a user's executor (a process pool, dask)."""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import math
import multiprocessing
import os
import signal
from collections import deque

from ._runs import METRICS, Task, run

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


def _run_in_slot(task: Task) -> dict:
    """:func:`run` in a worker of the pool, its slot saying which run it is in."""
    if _SLOTS is not None:
        _SLOTS[2 * _SLOT + 1] = task.index
    try:
        return run(task)
    finally:
        if _SLOTS is not None:
            _SLOTS[2 * _SLOT + 1] = -1


def user_executor(executor, tasks, emit) -> str | None:
    """Run ``tasks`` on a user's executor; the first failure ends the sweep."""
    futures = {}
    try:
        for task in tasks:
            futures[executor.submit(run, task)] = task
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


def own_pool(tasks, workers: int, emit) -> None:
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
                        future = pool.submit(_run_in_slot, pending[0])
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
            pid, index = int(slots[2 * k]), int(slots[2 * k + 1])
            if index >= 0:
                culprits[index] = pid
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


def _died(task: Task, pid, process, times: int = 1) -> dict:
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
