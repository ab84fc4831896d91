"""One run of a sweep: what rebuilds it (:class:`Task`), and its record."""

from __future__ import annotations

import importlib
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .._errors import DesignHintWarning
from ..simulate import tracking_error

# the package's ERROR_SAMPLES, METRICS and DEFAULT_MAX_EVALUATIONS (documented there)
ERROR_SAMPLES = 201
METRICS = ("max_abs_error_last_5s", "rms_error", "alpha_hat_final", "max_abs_u",
           "rhs_evaluations", "wall_time_s")
DEFAULT_MAX_EVALUATIONS = 200_000


@dataclass(frozen=True)
class Task:
    """What a worker needs to repeat one run: plain, picklable data."""

    index: int
    factory: str
    kwargs: dict
    T: float | None
    check: Callable | None = None
    max_evaluations: int = DEFAULT_MAX_EVALUATIONS
    scenario: Any = None          # a scenario without a recipe: varied, not rebuilt
    integrator: str | None = None  # simulate's integrator (None: its default)


def load_factory(name: str) -> Callable:
    module, _, func = name.partition(":")
    return getattr(importlib.import_module(module), func)


def run(task: Task) -> dict:
    """One run, in whatever process: a record, never an exception."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rec, scenario = begin(task)
        if scenario is not None:
            T = scenario.T if task.T is None else task.T
            response, failure = None, None
            try:
                options = {} if task.integrator is None else {"integrator": task.integrator}
                response = scenario.simulate(T, max_evaluations=task.max_evaluations,
                                             **options)
            except Exception as exc:   # noqa: BLE001 - a failed run is recorded
                failure = exc
            conclude(task, rec, scenario, T, response, failure)
    rec["warnings"] = said(caught)
    return rec


def said(caught) -> str:
    """The messages of the warnings ``caught``, each once, in order."""
    return "; ".join(dict.fromkeys(str(w.message) for w in caught))


def new_record() -> dict:
    """A run's record before anything is known of it."""
    rec = {"feasible": True, "success": False, "message": "", "outside_design_set": False,
           "design_set_violation": "", "warnings": ""}
    rec.update({m: math.nan for m in METRICS})
    rec["error"] = None
    return rec


def refused(rec: dict, exc: BaseException) -> dict:
    """``rec`` of a run whose values the factory refuses, saying why."""
    rec.update(feasible=False, message=f"{type(exc).__name__}: {exc}")
    return rec


def begin(task: Task) -> tuple[dict, Any]:
    """A run's record before its simulation, and its scenario (None when the
    factory refuses the values: the record says why)."""
    rec = new_record()
    try:
        with warnings.catch_warnings():    # the design's hints: said of the base scenario
            warnings.simplefilter("ignore", DesignHintWarning)
            scenario = (task.scenario.varied(**task.kwargs) if task.scenario is not None
                        else load_factory(task.factory)(**task.kwargs))
    except Exception as exc:   # noqa: BLE001 - an infeasible design, recorded
        return refused(rec, exc), None
    return rec, scenario


def conclude(task: Task, rec: dict, scenario, T: float, response, failure,
             kwargs: dict | None = None) -> None:
    """Fill in a run's record from its response (or the exception that ended it);
    ``kwargs``: the run's keyword values when ``scenario`` is another run's
    (default its recipe's)."""
    ncomp = len(scenario.error_components)
    if failure is None:
        try:
            m = scenario.metrics(response)
            e = tracking_error(response, scenario.error_components)
            rec.update({k: m[k] for k in METRICS})
            rec["rhs_evaluations"] = int(m["rhs_evaluations"])
            rec["success"] = True
            rec["error"] = e[:, ::(e.shape[1] - 1) // (ERROR_SAMPLES - 1)].tolist()
        except Exception as exc:   # noqa: BLE001 - a failed run is recorded
            failure = exc
    if failure is not None:
        rec["message"] = f"{type(failure).__name__}: {failure}"
        rec["error"] = [[math.nan] * ERROR_SAMPLES for _ in range(ncomp)]
    if task.check is not None:
        try:
            why = task.check(scenario.recipe[1] if kwargs is None else kwargs, T, response)
        except Exception as exc:   # noqa: BLE001
            why = f"could not be checked ({type(exc).__name__}: {exc})"
        rec.update(outside_design_set=bool(why), design_set_violation=why)
