"""The checks of the sweeps' arguments."""

from __future__ import annotations

import concurrent.futures as cf
import inspect
import math
import warnings

import control as ct
import numpy as np

from .. import _compiled
from .._checks import check_integer
from ..config import INTEGRATORS
from ..paper import scenario as named_scenario
from ..scenario import Scenario, factory_keywords
from ._runs import load_factory


def as_scenario(scenario: Scenario | str) -> Scenario:
    if isinstance(scenario, str):
        return named_scenario(scenario)
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a Scenario or the name of one of "
                         f"paper.SCENARIOS, got {type(scenario).__name__}")
    if not scenario.recipe[0] and not isinstance(scenario.system, ct.InterconnectedSystem):
        raise ValueError(f"scenario {scenario.name!r} has neither a recipe (factory and "
                         "keyword values) to rebuild it from in a worker nor a loop (an "
                         "InterconnectedSystem) to vary; sweeps need one of them")
    return scenario


#: The factory of a scenario without a recipe (built from blocks): its runs
#: are the scenario itself, pickled to the workers and varied there.
OWN_LOOP = ""


def check_names(names, factory: str, what: str, scenario: Scenario | None = None) -> None:
    if factory == OWN_LOOP and scenario is not None:
        known = scenario.parameter_names()
        for name in names:
            if name not in known:
                raise ValueError(f"unknown name {name!r} in {what}: scenario "
                                 f"{scenario.name!r} (built from blocks) varies {known}")
        return
    fn = load_factory(factory)
    params = inspect.signature(fn).parameters
    var_kw = any(p.kind is p.VAR_KEYWORD for p in params.values())
    keywords = factory_keywords(fn)
    for name in names:
        if not isinstance(name, str):
            raise ValueError(f"{what} keys must be keyword names of {factory}, got {name!r}")
        if var_kw or (name in keywords and name not in params):   # a record's field
            continue
        if name not in params or params[name].kind in (params[name].POSITIONAL_ONLY,
                                                       params[name].VAR_POSITIONAL):
            known = [p for p, v in params.items() if v.kind in (
                v.POSITIONAL_OR_KEYWORD, v.KEYWORD_ONLY)]
            known += [k for k in keywords if k not in params and "." not in k]
            raise ValueError(f"unknown name {name!r} in {what}: {factory} takes {known}")


def check_T(T, scenario) -> float | None:
    if T is None:
        return None
    if isinstance(T, bool) or not isinstance(T, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(T) and T > 0):
        raise ValueError(f"T must be a finite horizon > 0 (s), got {T!r}")
    return float(T)


def check_budget(value) -> int:
    check_integer(value, "max_evaluations", 1)
    return int(value)


# the package's ENGINES (documented there)
ENGINES = ("auto", "ensemble", "pool")


def check_engine(integrator, engine, executor, workers) -> tuple[str | None, str]:
    """The sweep's integrator and the engine that runs it (see ``monte_carlo``)."""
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
    if _compiled.numba_available():
        return integrator, "ensemble"
    if engine == "ensemble":
        warnings.warn("sweep: numba is not installed (pip install 'adaptive_hinf[fast]'); "
                      "engine='ensemble' runs the simulations one by one (engine='pool')",
                      stacklevel=3)
    return integrator, "pool"


def check_flag(value, what: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{what} must be True or False, got {value!r}")
    return bool(value)


def check_executor(executor, workers):
    if executor is not None and workers is not None:
        raise ValueError("give executor or workers, not both")
    if executor is not None and not isinstance(executor, cf.Executor):
        raise ValueError(f"executor must be a concurrent.futures.Executor (e.g. a "
                         f"ProcessPoolExecutor, or dask.distributed.Client(...)"
                         f".get_executor()), got {type(executor).__name__}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(
            workers, (int, np.integer)) or workers < 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")


def check_run_options(scenario, T, executor, workers, progress, resume, max_evaluations,
                      integrator, engine) -> tuple:
    """The options :func:`monte_carlo` and :func:`grid` share, checked:
    ``(T, progress, resume, budget, integrator, engine)``."""
    T = check_T(T, scenario)
    check_executor(executor, workers)
    progress = check_flag(progress, "progress")
    resume = check_flag(resume, "resume")
    budget = check_budget(max_evaluations)
    integrator, engine = check_engine(integrator, engine, executor, workers)
    return T, progress, resume, budget, integrator, engine
