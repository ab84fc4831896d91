"""``simulate``'s steps: an ``odeint`` run that stops is run again on
``solve_ivp`` (one path for the Python and the compiled right-hand side), and
the evaluations it reports are the calls of the right-hand side."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf._compiled import numba_available

#: tolerances LSODA rejects at once ("illegal input"): odeint stops at t = 0
REJECTED = dict(rtol=1e-20, atol=1e-30)


@pytest.fixture(scope="module")
def scenario():
    return ah.paper.cart_pendulum_scenario(case=1, rho=1.0)


@pytest.mark.parametrize("integrator", [
    "odeint",
    pytest.param("numba", marks=pytest.mark.skipif(not numba_available(),
                                                   reason="the fast extra is not installed")),
])
def test_a_stopped_odeint_run_is_solve_ivps_run(scenario, integrator):
    s = scenario
    with pytest.warns(UserWarning) as caught:
        r = ah.simulate(s.system, 0.05, s.initial_state, integrator=integrator, **REJECTED)
    with pytest.warns(UserWarning, match="rtol"):       # scipy raises rtol to 100 eps
        direct = ah.simulate(s.system, 0.05, s.initial_state, integrator="solve_ivp",
                             **REJECTED)
    said = [w for w in caught if "odeint stopped" in str(w.message)]
    assert len(said) == 1 and str(said[0].message).endswith("the result is solve_ivp's")
    assert said[0].filename == __file__          # the warning points at the caller
    assert r.integrator == "solve_ivp"
    np.testing.assert_array_equal(r.states, direct.states)
    assert r.rhs_evaluations == direct.rhs_evaluations


@pytest.mark.parametrize("integrator", ["odeint", "solve_ivp"])
@pytest.mark.parametrize("fast", [True, False])
def test_the_evaluations_are_the_calls_of_the_right_hand_side(scenario, integrator, fast):
    """Counted independently: python-control's own right-hand side, wrapped; the
    fused one (``fast=True``) takes the same steps, so as many calls."""
    s = scenario
    loop = s.system
    calls = []
    original = loop._rhs

    def counted(t, x, u):
        calls.append(t)
        return original(t, x, u)

    r = ah.simulate(loop, 0.5, s.initial_state, integrator=integrator, fast=fast)
    loop._rhs = counted
    try:
        slow = ah.simulate(loop, 0.5, s.initial_state, integrator=integrator, fast=False)
    finally:
        del loop._rhs
    assert slow.rhs_evaluations == len(calls) > 0
    assert r.rhs_evaluations == slow.rhs_evaluations
    np.testing.assert_array_equal(r.states, slow.states)

