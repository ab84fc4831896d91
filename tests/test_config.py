"""The default settings of ``adaptive_hinf.config``: read by ``simulate`` at each
call, restored by ``reset_defaults``, checked where they are used."""

from __future__ import annotations

import importlib
import re

import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf import config

T = 2.0


@pytest.fixture(autouse=True)
def _restore_defaults():
    yield
    config.reset_defaults()


@pytest.fixture(scope="module")
def scenario():
    return ah.paper.cart_pendulum_scenario(case=1, rho=0.3)


def run(s, **options):
    return ah.simulate(s.system, T, s.initial_state, **options)


def test_a_changed_odeint_rtol_is_used_on_the_next_call_and_reset_restores_it(scenario):
    base = run(scenario)
    assert base.integrator == "odeint"
    # the documented default, given explicitly: the same run
    np.testing.assert_array_equal(run(scenario, rtol=2e-7).states, base.states)
    loose = run(scenario, rtol=1e-4)            # the explicit tolerance: another path
    assert not np.array_equal(loose.states, base.states)
    config.defaults["simulate.odeint_rtol"] = 1e-4
    changed = run(scenario)
    np.testing.assert_array_equal(changed.states, loose.states)
    assert changed.rhs_evaluations == loose.rhs_evaluations < base.rhs_evaluations
    # solve_ivp has its own default, untouched
    np.testing.assert_array_equal(run(scenario, integrator="solve_ivp").states,
                                  run(scenario, integrator="solve_ivp", rtol=1e-6).states)
    config.reset_defaults()
    again = run(scenario)
    np.testing.assert_array_equal(again.states, base.states)
    assert again.rhs_evaluations == base.rhs_evaluations


def test_changed_integrator_npoints_and_budget_defaults_are_used(scenario):
    config.defaults["simulate.integrator"] = "solve_ivp"
    r = run(scenario)
    assert r.integrator == "solve_ivp"
    config.reset_defaults()
    np.testing.assert_array_equal(r.states, run(scenario, integrator="solve_ivp").states)

    config.defaults["simulate.npoints"] = 11
    r = run(scenario)
    np.testing.assert_array_equal(r.time, np.linspace(0.0, T, 11))
    assert scenario.simulate(T=T).time.size == 11
    config.reset_defaults()

    config.defaults["simulate.max_evaluations"] = 50
    with pytest.raises(ah.SimulationError, match="budget of 50 right-hand-side"):
        run(scenario)
    assert run(scenario, max_evaluations=10_000).rhs_evaluations > 50


def test_a_changed_method_selects_solve_ivp_under_auto(scenario):
    config.defaults["simulate.method"] = "BDF"
    r = run(scenario)
    assert (r.integrator, r.solver) == ("solve_ivp", "BDF")
    with pytest.raises(ValueError, match="integrator 'odeint' is LSODA without options"):
        run(scenario, integrator="odeint")
    assert run(scenario, integrator="odeint", method="LSODA").integrator == "odeint"


@pytest.mark.parametrize("key, value, options", [
    ("simulate.odeint_rtol", -1e-6, {}),
    ("simulate.odeint_atol", float("nan"), {}),
    ("simulate.rtol", "tight", {"integrator": "solve_ivp"}),
    ("simulate.atol", 0.0, {"integrator": "solve_ivp"}),
    ("simulate.integrator", "rk4", {}),
    ("simulate.method", 45, {}),
    ("simulate.npoints", 1, {}),
    ("simulate.npoints", 2.5, {}),
    ("simulate.max_evaluations", True, {}),
    ("simulate.max_evaluations", 0, {}),
])
def test_a_bad_default_is_a_value_error_naming_its_key(scenario, key, value, options):
    config.defaults[key] = value
    with pytest.raises(ValueError, match=re.escape(f"config.defaults[{key!r}]")):
        run(scenario, **options)


def test_a_bad_default_the_call_does_not_use_is_not_an_error(scenario):
    config.defaults["simulate.rtol"] = -1.0           # solve_ivp's: odeint does not read it
    config.defaults["simulate.max_evaluations"] = 0
    r = run(scenario, max_evaluations=100_000)
    assert r.integrator == "odeint"
    with pytest.raises(ValueError, match=re.escape("config.defaults['simulate.rtol']")):
        run(scenario, integrator="solve_ivp", max_evaluations=100_000)
    assert run(scenario, integrator="solve_ivp", rtol=1e-6,
               max_evaluations=100_000).integrator == "solve_ivp"


def test_reset_defaults_restores_removed_keys_and_drops_added_ones(scenario):
    before = dict(config.defaults)
    del config.defaults["simulate.odeint_rtol"]
    config.defaults["simulate.unknown"] = 1
    with pytest.raises(ValueError, match="is missing"):
        run(scenario)
    config.reset_defaults()
    assert config.defaults == before
    with pytest.raises(ValueError, match="not a setting"):
        config.get_default("simulate.unknown")


def test_the_old_module_constants_are_gone_and_integrators_is_in_config():
    module = importlib.import_module("adaptive_hinf.simulate")
    for old in ("DEFAULT_METHOD", "DEFAULT_RTOL", "ODEINT_RTOL", "COMPILED_RTOL",
                "DEFAULT_INTEGRATOR", "DEFAULT_NPOINTS", "DEFAULT_MAX_EVALUATIONS"):
        assert not hasattr(module, old), old
    assert ah.config.INTEGRATORS == ("auto", "odeint", "solve_ivp", "numba", "compiled")
    assert config.defaults["simulate.integrator"] in config.INTEGRATORS
