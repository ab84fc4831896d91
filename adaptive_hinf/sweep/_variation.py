"""Runs that differ only in a factory's loop constants: each run's values
written into one compiled loop, without a call of the factory per run.

A scenario factory declares, with ``scenario_factory(loop_constants=check)``,
the keywords that reach its loop only as numbers (a law's coefficients, a
disturbance's amplitude, an initial state) and their check.  For a study that
varies only those, :func:`derive` builds a reference run with the factory
and, for each varied keyword, the same run with that keyword at another run's
value: the places where the two loops' constants (and initial states) differ,
each holding the keyword's value (or one of its components) in both, are
where a run's value goes.  The two loops must share their compiled module; a
place holding anything else (a value computed from the keyword), a warning
while building, or a third run built by the factory whose constants differ
from the ones written, and the study builds every run with the factory as
before.  A run at a value for which the factory writes the same function in
another form (``sinusoid_law`` at a phase of pi/2: ``cos t`` for
``sin(t + phase)``) gets the reference's form, rounded as it rounds."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._errors import K_BUDGET, DesignHintWarning
from ..scenario import loop_keywords
from ..simulate import compiled_loop
from ._runs import Task, load_factory

#: how many of a study's first runs are tried as the reference and as the whole
#: run checked against the factory, and how many builds may find a keyword's places
_TRIES = 8


@dataclass(frozen=True)
class _Place:
    name: str
    k_at: np.ndarray          # positions in the constants
    k_from: np.ndarray        # the component of the value each one holds
    x_at: np.ndarray          # positions in the initial state
    x_from: np.ndarray


@dataclass(frozen=True)
class Variation:
    """The reference run's scenario and compiled loop, and where a run's
    values of the varied keywords go."""

    check: Callable[..., dict]
    keywords: tuple[str, ...]
    scenario: Any
    loop: Any
    x0: np.ndarray
    places: tuple[_Place, ...]

    def run_constants(self, kwargs: dict, budget: float) -> tuple[np.ndarray, np.ndarray]:
        """The constants (with ``budget`` in their header) and the initial state
        of the run of keyword values ``kwargs``; the factory's error for a
        value it refuses."""
        values = self.check(**{name: kwargs[name] for name in self.keywords})
        k = self.loop.constants.copy()
        k[K_BUDGET] = budget
        x0 = self.x0.copy()
        for place in self.places:
            v = np.asarray(values[place.name], dtype=float).reshape(-1)
            k[place.k_at] = v[place.k_from]
            x0[place.x_at] = v[place.x_from]
        return k, x0


def _build(factory: Callable, check: Callable, keywords: Sequence[str], kwargs: dict
           ) -> tuple[Any, Any, dict] | None:
    """The run of ``kwargs`` built by the factory: (scenario, compiled loop,
    checked loop values), or None (refused, a warning, no compiled loop)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warnings.simplefilter("ignore", DesignHintWarning)   # said of the base scenario
        values = _build_values(check, keywords, kwargs)
        if values is None:
            return None
        try:
            scenario = factory(**kwargs)
            loop = compiled_loop(scenario.system, scenario.params or None, True)[0]
        except Exception:   # noqa: BLE001 - a refused run is not a reference
            return None
    if caught or loop is None:
        return None
    return scenario, loop, values


def _flat(value) -> np.ndarray:
    return np.asarray(value, dtype=float).reshape(-1)


def _differ(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.flatnonzero(~((a == b) | (np.isnan(a) & np.isnan(b))))


def _matched(a0, a1, v0, v1) -> tuple[np.ndarray, np.ndarray] | None:
    """Where ``a0`` and ``a1`` differ, which component of the value (``v0`` at
    the reference, ``v1`` at the probe) each place holds; None if a place
    holds anything else, or more than one component could be it."""
    at = _differ(a0, a1)
    comps = []
    for p in at:
        j = np.flatnonzero((v0 == a0[p]) & (v1 == a1[p]))
        if j.size != 1:
            return None
        comps.append(int(j[0]))
    return at, np.array(comps, dtype=np.int64)


def derive(tasks: list[Task], names: Sequence[str]) -> Variation | None:
    """The variation of ``tasks`` (runs of one factory differing only in the
    keywords ``names``), or None when the runs must each be built by the
    factory (see the module docstring)."""
    if not tasks or not names or any(t.scenario is not None for t in tasks):
        return None
    factory = load_factory(tasks[0].factory)
    keywords = loop_keywords(factory)
    if not keywords or not set(names) <= set(keywords):
        return None
    check = factory.loop_constants  # type: ignore[attr-defined]
    head = tasks[:_TRIES]
    ref = next(((t.kwargs, built) for t in head
                if (built := _build(factory, check, keywords, t.kwargs)) is not None), None)
    if ref is None:
        return None
    ref_kwargs, (scenario, loop, ref_values) = ref
    x_ref = np.asarray(scenario.initial_state, dtype=float)
    places = []
    for name in names:
        place = _place(name, tasks, ref_kwargs, ref_values, factory, check, keywords, loop,
                       x_ref)
        if place is None:
            return None
        places.append(place)
    variation = Variation(check, keywords, scenario, loop, x_ref, tuple(places))
    # a whole run built by the factory against the values written
    for t in head:
        if t.kwargs is ref_kwargs:
            continue
        built = _build(factory, check, keywords, t.kwargs)
        if built is None:
            continue
        s2, loop2, _ = built
        k, x0 = variation.run_constants(t.kwargs, loop.constants[K_BUDGET])
        if loop2.module is not loop.module or not (
                np.array_equal(k, loop2.constants, equal_nan=True)
                and np.array_equal(x0, np.asarray(s2.initial_state, dtype=float))):
            return None
        return variation
    return None


def _place(name: str, tasks: list[Task], ref_kwargs: dict, ref_values: dict,
           factory: Callable, check: Callable, keywords: Sequence[str], loop,
           x_ref: np.ndarray) -> _Place | None:
    """Where the keyword ``name`` goes: the reference built again with ``name``
    at other runs' values until every component some run changes has been
    changed once (a component no run changes needs no place); None if that
    takes more than ``_TRIES`` builds or a place holds anything else."""
    v0 = _flat(ref_values[name])
    raw0 = _flat(ref_kwargs[name])
    needed: set[int] = set()
    for t in tasks:
        raw = _flat(t.kwargs[name])
        if raw.shape != raw0.shape:
            return None
        needed.update(np.flatnonzero(raw != raw0).tolist())
    found: tuple[dict[int, int], dict[int, int]] = ({}, {})
    covered: set[int] = set()
    builds = 0
    for t in tasks:
        if needed <= covered:
            break
        probe_kwargs = {**ref_kwargs, name: t.kwargs[name]}
        values = _build_values(check, keywords, probe_kwargs)
        if values is None:
            continue
        v1 = _flat(values[name])
        differs = set(np.flatnonzero(v1 != v0).tolist())
        if not differs - covered:
            continue
        if builds == _TRIES:
            return None
        builds += 1
        probe = _build(factory, check, keywords, probe_kwargs)
        if probe is None:
            continue
        s1, loop1, _ = probe
        if loop1.module is not loop.module or loop1.constants.shape != loop.constants.shape:
            return None
        for into, a0, a1 in ((found[0], loop.constants, loop1.constants),
                             (found[1], x_ref, np.asarray(s1.initial_state, dtype=float))):
            matched = _matched(a0, a1, v0, v1)
            if matched is None:
                return None
            for p, j in zip(*matched, strict=True):
                if into.setdefault(int(p), int(j)) != j:
                    return None
        covered |= differs
    if not needed <= covered:
        return None
    k_at, x_at = (np.array(list(d), dtype=np.int64) for d in found)
    k_from, x_from = (np.array(list(d.values()), dtype=np.int64) for d in found)
    return _Place(name, k_at, k_from, x_at, x_from)


def _build_values(check: Callable, keywords: Sequence[str], kwargs: dict) -> dict | None:
    try:
        return check(**{name: kwargs[name] for name in keywords})
    except Exception:   # noqa: BLE001 - a refused value is not a probe
        return None
