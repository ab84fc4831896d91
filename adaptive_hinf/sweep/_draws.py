"""The Monte-Carlo draws: the table of distributions, each run's values from
its own streams of the seed."""

from __future__ import annotations

import zlib
from collections.abc import Mapping

import numpy as np

from ..scenario import Scenario, keyword_value
from ._checks import OWN_LOOP, check_names
from ._families import DEFAULT_PERTURBATIONS
from ._runs import load_factory


def nominal_value(factory: str, base: dict, name: str, scenario: Scenario | None = None):
    if name in base:
        return base[name]
    if factory == OWN_LOOP and scenario is not None:
        if name == "initial_state":
            return scenario.initial_state[:scenario.blocks["plant"].nstates].tolist()
        return scenario.params.get(name, scenario.system.params.get(name))
    return keyword_value(load_factory(factory), base, name)


def perturbation_table(factory: str, base: dict, perturb,
                       scenario: Scenario | None = None) -> dict:
    if perturb is not None and not isinstance(perturb, Mapping):
        raise ValueError(f"perturb must be a dict {{name: distribution}}, got "
                         f"{type(perturb).__name__}")
    default = DEFAULT_PERTURBATIONS.get(factory)
    if default is None and not perturb:
        raise ValueError(f"no default perturbations for scenarios of {factory}: pass "
                         "perturb={name: distribution} naming its keywords")
    table = dict(default or {})
    check_names(list(perturb or {}), factory, "perturb", scenario)
    for name, dist in (perturb or {}).items():
        if dist is None:
            table.pop(name, None)
        else:
            table[name] = dist
    return table


def draw(dist, name: str, rng, nominal):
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


def stream(run_seed: np.random.SeedSequence, name: str) -> np.random.Generator:
    key = zlib.crc32(name.encode())
    return np.random.default_rng(np.random.SeedSequence(
        run_seed.entropy, spawn_key=tuple(run_seed.spawn_key) + (key,)))
