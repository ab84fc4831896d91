"""Ensembles whose runs differ only in a factory's loop constants
(``scenario_factory(loop_constants=...)``): each run's values written into one
compiled loop give the records of the runs built by the factory, to the bit;
refused values, stops and a factory that transforms a declared keyword."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf import sweep
from adaptive_hinf.scenario import loop_keywords, scenario_factory
from adaptive_hinf.simulate import compiled_loop
from adaptive_hinf.sweep import _ensemble, _variation
from adaptive_hinf.sweep._runs import Task, load_factory

pytest.importorskip("numba", reason="the fast extra (numba) is not installed")

CART = "cart_pendulum_case1_rho1"


def _records(res):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in res.records]


def _tasks(name, runs):
    s = ah.paper.SCENARIOS[name]()
    factory, base = s.recipe
    return [Task(i, factory, {**base, **run}, None) for i, run in enumerate(runs)]


def _both(monkeypatch, study):
    """A study's records with the variation (which must be derived) and with
    every run built by the factory (the variation switched off)."""
    derived = []

    def derive(tasks, names):
        derived.append(_variation.derive(tasks, names))
        return derived[-1]

    monkeypatch.setattr(_ensemble, "derive", derive)
    fast = study()
    assert derived and derived[0] is not None, "the runs were built by the factory"
    monkeypatch.setattr(_ensemble, "derive", lambda tasks, names: None)
    built = study()
    monkeypatch.undo()
    return fast, built


@pytest.mark.parametrize("name, T", [(CART, 2.0), ("cart_pendulum_case2_rho0.3", 2.0),
                                     ("genesio_tesi", 3.0)])
def test_monte_carlo_records_are_those_of_the_runs_built_by_the_factory(monkeypatch, name, T):
    """The default perturbations of the paper's families are all loop
    constants: the ensemble writes them into one loop, and every record (the
    metrics, the error samples, the evaluations) is the one of the run built
    by the factory, to the bit."""
    s = ah.paper.SCENARIOS[name]()
    table = sweep.DEFAULT_PERTURBATIONS[s.recipe[0]]
    assert set(table) <= set(loop_keywords(load_factory(s.recipe[0])))
    fast, built = _both(monkeypatch, lambda: sweep.monte_carlo(
        name, 10, seed=3, T=T, progress=False, engine="ensemble"))
    assert all(r["success"] for r in fast.records)
    assert _records(fast) == _records(built)
    np.testing.assert_array_equal(fast.errors, built.errors)


#: a Monte-Carlo table of each gallery task's loop constants: the initial
#: states (both components) and, for the gyro, the adaptation gain
_GALLERY_DRAWS = {
    "mass_spring_damper": {"x0": sweep.Uniform([-0.2, -0.5], [0.2, 0.5])},
    "van_der_pol": {"x0": sweep.Uniform([-2.0, -2.0], [2.0, 2.0])},
    "duffing_holmes": {"x0": sweep.Uniform([-1.0, -1.0], [1.0, 1.0])},
    "magnetic_levitation": {"x0": sweep.Uniform([-0.06, -0.05], [-0.04, 0.05])},
    "chaotic_gyro": {"gamma": sweep.Uniform(0.2, 2.0),
                     "x0": sweep.Uniform([-1.5, -1.5], [1.5, 1.5]),
                     "drive_x0": sweep.Uniform([0.5, -1.5], [1.5, -0.5])},
}


@pytest.mark.parametrize("name", sorted(_GALLERY_DRAWS))
def test_gallery_studies_of_loop_constants_are_those_of_the_runs_built(monkeypatch, name):
    """The gallery's tasks declare their initial states (and the gyro its
    adaptation gain) as loop constants: a Monte-Carlo of them writes each
    run's values into one loop, and every record is the one of the run built
    by the factory, to the bit."""
    s = ah.gallery.scenario(name)
    assert set(_GALLERY_DRAWS[name]) == set(loop_keywords(load_factory(s.recipe[0])))
    fast, built = _both(monkeypatch, lambda: sweep.monte_carlo(
        s, 6, seed=4, T=1.0, perturb=_GALLERY_DRAWS[name], progress=False,
        engine="ensemble"))
    assert all(r["success"] for r in fast.records)
    assert _records(fast) == _records(built)
    np.testing.assert_array_equal(fast.errors, built.errors)


def test_the_flexible_joint_declares_no_loop_constants():
    """Its x0 is the physical state, mapped to the plant's coordinates by the
    factory: not a loop constant, so its studies build every run."""
    assert loop_keywords(ah.gallery.flexible_joint_task) == ()


def test_the_variation_is_derived_for_the_paper_families():
    """Where each keyword goes: the cart's masses' coefficients and the
    disturbance in the constants, its initial state in the plant's states."""
    rng = np.random.default_rng(0)
    runs = [{"cart_mass_amplitude": float(rng.uniform(0, 0.25)),
             "disturbance_frequency": float(rng.uniform(1, 20)),
             "initial_state": rng.uniform(-0.5, 0.5, 2).tolist()} for _ in range(4)]
    var = _variation.derive(_tasks(CART, runs), list(runs[0]))
    assert var is not None
    places = {p.name: p for p in var.places}
    assert places["cart_mass_amplitude"].k_at.size == 1
    assert places["cart_mass_amplitude"].x_at.size == 0
    np.testing.assert_array_equal(places["initial_state"].x_at, [0, 1])
    np.testing.assert_array_equal(places["initial_state"].x_from, [0, 1])
    k, x0 = var.run_constants(_tasks(CART, runs)[2].kwargs, 1000.0)
    one = ah.paper.cart_pendulum_scenario(1, 1.0, **runs[2])
    loop = compiled_loop(one.system, None, True)[0]
    expected = loop.fresh_constants(1000.0)
    np.testing.assert_array_equal(k, expected)
    np.testing.assert_array_equal(x0, one.initial_state)


def test_a_value_the_factory_refuses_gets_its_message(monkeypatch):
    """An amplitude drawn past the cart's mean mass: the check refuses it with
    the factory's message; the other runs finish."""
    perturb = {"cart_mass_amplitude": sweep.Uniform(0.5, 1.5)}
    fast, built = _both(monkeypatch, lambda: sweep.monte_carlo(
        CART, 8, seed=1, T=1.0, perturb=perturb, progress=False, engine="ensemble"))
    assert _records(fast) == _records(built)
    refused = [r for r in fast.records if not r["feasible"]]
    assert refused and all("must be smaller than cart_mass_mean" in r["message"]
                           for r in refused)
    assert any(r["success"] for r in fast.records)


def test_stops_and_budgets_inside_the_variation_give_the_single_runs_messages(monkeypatch):
    """Initial states at the edge of b(X) > 0 stop some runs (the stop's
    message from the run's own loop), and a small budget stops all: the
    records of the factory's builds."""
    perturb = {"initial_state": sweep.Uniform([1.4, 5.0], [1.56, 12.0])}
    fast, built = _both(monkeypatch, lambda: sweep.monte_carlo(
        CART, 6, seed=2, T=2.0, perturb=perturb, progress=False, engine="ensemble"))
    assert _records(fast) == _records(built)
    assert any(not r["success"] and "b(X)" in r["message"] for r in fast.records)
    tight, tight_built = _both(monkeypatch, lambda: sweep.monte_carlo(
        CART, 3, seed=0, T=3.0, progress=False, engine="ensemble", max_evaluations=400))
    assert _records(tight) == _records(tight_built)
    assert all("budget of 400" in r["message"] for r in tight.records)


def test_a_grid_over_a_loop_constant_uses_the_variation(monkeypatch):
    values = {"disturbance_amplitude": [0.5, 1.0, 3.0]}
    grid, built = _both(monkeypatch, lambda: sweep.grid(
        CART, values, T=1.0, progress=False, engine="ensemble"))
    pool = sweep.grid(CART, values, T=1.0, progress=False, integrator="compiled",
                      engine="pool")
    assert _records(grid) == _records(built) == _records(pool)


def test_a_design_keyword_is_not_a_loop_constant():
    """rho changes the gains through the design: the runs are built by the
    factory."""
    tasks = _tasks(CART, [{"rho": 1.0}, {"rho": 0.5}, {"rho": 0.3}])
    assert _variation.derive(tasks, ["rho"]) is None


# a factory that declares a keyword but passes the loop a value computed from it
def _doubled_check(*, disturbance_amplitude: float) -> dict:
    return {"disturbance_amplitude": float(disturbance_amplitude)}


@scenario_factory(loop_constants=_doubled_check)
def doubled_disturbance(disturbance_amplitude: float = 1.0):
    return ah.paper.cart_pendulum_scenario(disturbance_amplitude=2.0 * disturbance_amplitude)


def test_a_keyword_reaching_the_loop_transformed_is_built_by_the_factory():
    """The places must hold the keyword's own value: twice it is not, and the
    runs are built one by one (their records as ever)."""
    base = doubled_disturbance()
    factory = base.recipe[0]
    assert factory.endswith(":doubled_disturbance")
    tasks = [Task(i, factory, {"disturbance_amplitude": a}, None)
             for i, a in enumerate([0.5, 1.5, 2.5])]
    assert _variation.derive(tasks, ["disturbance_amplitude"]) is None


def test_loop_constants_must_name_the_factorys_plain_keywords():
    def check(*, nope):
        return {}

    def factory(a: float = 1.0):
        raise AssertionError

    with pytest.raises(ValueError, match=r"loop_constants takes \['nope'\]"):
        scenario_factory(loop_constants=check)(factory)
    with pytest.raises(ValueError, match="loop_constants must be a function"):
        scenario_factory(loop_constants=3)(factory)
    assert loop_keywords(scenario_factory(factory)) == ()
    with pytest.raises(ValueError, match="factory must be a scenario factory"):
        loop_keywords("adaptive_hinf.paper:cart_pendulum_scenario")
    assert loop_keywords(ah.paper.cart_pendulum_scenario)[-1] == "initial_state"


def test_a_keyword_whose_value_changes_the_code_is_built_by_the_factory():
    """At the paper's phases the laws are written as sin t, cos t and -sin t, at
    other phases with a phase coefficient: another compiled module, so a grid
    starting at the paper's phases builds every run (records as the pool's)."""
    phases = [(0.0, np.pi / 2, np.pi), (0.3, 1.0, 2.0), (0.5, 1.2, 2.2)]
    tasks = _tasks("genesio_tesi", [{"theta_phase": list(p)} for p in phases])
    assert _variation.derive(tasks, ["theta_phase"]) is None
    values = {"theta_phase": phases}
    grid = sweep.grid("genesio_tesi", values, T=1.0, progress=False, engine="ensemble")
    pool = sweep.grid("genesio_tesi", values, T=1.0, progress=False, integrator="compiled",
                      engine="pool")
    assert _records(grid) == _records(pool)


def _initial_state_place(monkeypatch, states):
    """The place of ``initial_state`` for a grid of ``states``, after checking
    the grid's records against the factory's."""
    values = {"initial_state": states}
    grid, built = _both(monkeypatch, lambda: sweep.grid(
        CART, values, T=1.0, progress=False, engine="ensemble"))
    assert _records(grid) == _records(built)
    var = _variation.derive(_tasks(CART, [{"initial_state": list(v)} for v in states]),
                            ["initial_state"])
    return {p.name: p for p in var.places}["initial_state"]


def test_a_component_no_run_changes_needs_no_place(monkeypatch):
    """A grid of initial angles at zero rate: the rate's component never
    changes, so its places are not needed; the records as the factory's."""
    place = _initial_state_place(monkeypatch, [(0.05, 0.0), (0.2, 0.0), (-0.3, 0.0)])
    np.testing.assert_array_equal(place.x_at, [0])
    np.testing.assert_array_equal(place.x_from, [0])


def test_components_changed_by_different_runs_are_placed_by_several_builds(monkeypatch):
    """The angle changes in one run, the rate in another: two builds place
    both."""
    place = _initial_state_place(monkeypatch, [(0.05, 0.0), (0.2, 0.0), (0.05, 0.4)])
    assert sorted(zip(place.x_at.tolist(), place.x_from.tolist(), strict=True)) == \
        [(0, 0), (1, 1)]
