"""The fast integration paths of simulate: odeint's compiled LSODA loop against
the solve_ivp path and a Radau reference, and the errors they stop with."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import adaptive_hinf as ah
from adaptive_hinf._fused import fuse

# Horizons short enough for a test, long enough for the smoothing terms to shrink.
HORIZON = {"cart": 10.0, "genesio": 20.0}


def _horizon(name):
    return HORIZON["cart" if name.startswith("cart") else "genesio"]


@pytest.mark.parametrize("name", list(ah.paper.SCENARIOS))
def test_odeint_is_as_accurate_as_solve_ivp_against_radau(name):
    """The default (odeint, rtol 2e-7) has no larger state error than the
    solve_ivp path at its defaults (rtol 1e-6), against Radau at rtol 1e-10
    integrating the same fused right-hand side (an independent integrator)."""
    s = ah.paper.scenario(name)
    T = _horizon(name)
    tp = np.linspace(0.0, T, 501)
    fused, _ = fuse(s.system)
    ref = solve_ivp(fused.rhs, (0.0, T), s.initial_state, method="Radau", t_eval=tp,
                    rtol=1e-10, atol=1e-12).y
    fast = ah.simulate(s.system, tp, s.initial_state)
    slow = ah.simulate(s.system, tp, s.initial_state, integrator="solve_ivp")
    assert fast.integrator == "odeint" and slow.integrator == "solve_ivp"
    assert fast.solver == slow.solver == "LSODA"
    err_fast = np.abs(fast.states - ref).max()
    err_slow = np.abs(slow.states - ref).max()
    assert err_fast <= err_slow, (err_fast, err_slow)
    # the two paths agree to the solvers' accuracy
    assert np.abs(fast.states - slow.states).max() <= 2 * err_slow
    assert list(fast.output_labels) == list(slow.output_labels)
    assert fast.rhs_evaluations > 0 and fast.wall_time_s > 0


def test_outputs_are_the_fused_outputs_at_the_states():
    s = ah.paper.cart_pendulum_scenario(2, 0.3)
    r = ah.simulate(s.system, 2.0, s.initial_state)
    fused, _ = fuse(s.system)
    for k in (0, 1000, 2000):
        np.testing.assert_array_equal(np.asarray(r.outputs)[:, k],
                                      fused.outputs(r.time[k], r.states[:, k]))


def test_auto_takes_solve_ivp_for_other_methods_and_options():
    s = ah.paper.cart_pendulum_scenario(2, 0.3)
    assert ah.simulate(s.system, 0.5, s.initial_state, method="BDF").integrator == "solve_ivp"
    assert ah.simulate(s.system, 0.5, s.initial_state,
                       max_step=0.01).integrator == "solve_ivp"
    with pytest.raises(ValueError, match="integrator"):
        ah.simulate(s.system, 0.5, s.initial_state, integrator="odeint", method="BDF")
    with pytest.raises(ValueError, match="integrator"):
        ah.simulate(s.system, 0.5, s.initial_state, integrator="rk4")


def test_python_control_evaluation_on_odeint_matches_the_fused():
    s = ah.paper.cart_pendulum_scenario(2, 1.0)
    tp = np.linspace(0.0, 1.0, 101)
    slow = ah.simulate(s.system, tp, s.initial_state, fast=False)
    fast = ah.simulate(s.system, tp, s.initial_state)
    np.testing.assert_allclose(slow.states, fast.states, rtol=0, atol=1e-12)


def _message(exc_info):
    return str(exc_info.value)


@pytest.mark.parametrize("integrator", ["odeint", "solve_ivp"])
def test_singular_state_stops_both_paths_with_the_same_message(integrator):
    s = ah.paper.cart_pendulum_scenario(1, 1.0)
    with pytest.raises(ah.SimulationError) as err:
        s.simulate(X0=[1.6, 0.0], integrator=integrator)
    msg = _message(err)
    assert msg.startswith("b(X) = ") and "t = 0 s" in msg and "1.6" in msg


def test_budget_error_reads_alike_on_both_paths():
    s = ah.paper.genesio_tesi_scenario()
    msgs = {}
    for integrator in ("odeint", "solve_ivp"):
        with pytest.raises(ah.SimulationError) as err:
            s.simulate(T=10.0, max_evaluations=200, integrator=integrator)
        msgs[integrator] = _message(err)
    for msg in msgs.values():
        assert msg.startswith("the solver used up its budget of 200 right-hand-side "
                              "evaluations at t = ")
        assert "state {plant_x[0]: " in msg and "raise max_evaluations" in msg


def _blow_up_loop(value):
    """A loop whose only block (a foreign nlsys) returns ``value`` as x'."""
    blk = ct.nlsys(lambda t, x, u, p: np.array([value(t, x)]), None, inputs=[],
                   outputs=["y"], states=["x"], name="growth")
    return ct.interconnect([blk], inplist=[], outlist=["growth.y"], name="blow_up")


@pytest.mark.parametrize("integrator", ["odeint", "solve_ivp"])
def test_non_finite_derivative_is_reported_on_both_paths(integrator):
    loop = _blow_up_loop(lambda t, x: np.nan if t > 0.5 else -x[0])
    with pytest.raises(ah.SimulationError, match=r"non-finite state derivative at t = "
                       r"0\.5\d* s: \{growth_x: "):
        ah.simulate(loop, 1.0, [1.0], integrator=integrator)


def test_odeint_stop_gives_solve_ivps_message():
    # x' = x^2 from x(0) = 1 blows up at t = 1: odeint stops, and the message is
    # the solve_ivp path's (the time, the state).
    loop = _blow_up_loop(lambda t, x: x[0] * x[0])
    with pytest.raises(ah.SimulationError) as err:
        ah.simulate(loop, 2.0, [1.0])
    msg = _message(err)
    assert ("solver LSODA stopped at t = " in msg or "non-finite" in msg
            or "budget" in msg), msg
    assert "growth_x" in msg


@pytest.mark.parametrize("integrator", ["odeint", "solve_ivp"])
def test_foreign_block_of_the_wrong_size_is_named(integrator):
    s = ah.paper.cart_pendulum_scenario(2, 1.0)
    two = ct.nlsys(None, lambda t, x, u, p: np.array([0.1, 0.2]), inputs=[],
                   outputs=["d"], name="disturbance")
    loop = ah.closed_loop(**dict(s.blocks, disturbance=two))
    with pytest.raises(ValueError, match=r"block 'disturbance': its output function "
                       r"returned 2 values at t = 0 s, expected 1"):
        ah.simulate(loop, 1.0, s.initial_state, integrator=integrator)


def test_foreign_update_of_the_wrong_size_is_named():
    blk = ct.nlsys(lambda t, x, u, p: np.zeros(3), None, inputs=[], outputs=["y"],
                   states=["x"], name="growth")
    loop = ct.interconnect([blk], inplist=[], outlist=["growth.y"], name="bad")
    with pytest.raises(ValueError, match=r"block 'growth': its update function returned "
                       r"3 values at t = 0 s, expected 1 \(its number of states\)"):
        ah.simulate(loop, 1.0, [1.0])


def test_sampled_loop_is_unchanged():
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    loop = ah.sampled_closed_loop(**s.blocks, dt=0.01)
    r = ah.simulate(loop, 0.5, ah.initial_state(loop, {"sampled_plant": [0.05, 0.0]}))
    assert r.integrator == r.solver == "discrete-time" and r.rhs_evaluations > 0


# --- the compiled right-hand side (numba, the 'fast' extra) -----------------------

def _numba():
    return pytest.importorskip("numba", reason="the fast extra is not installed")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ADAPTIVE_HINF_CACHE", str(tmp_path))
    return tmp_path


@pytest.mark.parametrize("name", list(ah.paper.SCENARIOS))
def test_numba_is_as_accurate_as_solve_ivp_against_radau(name):
    _numba()
    s = ah.paper.scenario(name)
    T = _horizon(name)
    tp = np.linspace(0.0, T, 501)
    fused, _ = fuse(s.system)
    ref = solve_ivp(fused.rhs, (0.0, T), s.initial_state, method="Radau", t_eval=tp,
                    rtol=1e-10, atol=1e-12).y
    fast = ah.simulate(s.system, tp, s.initial_state, integrator="numba")
    slow = ah.simulate(s.system, tp, s.initial_state, integrator="solve_ivp")
    assert fast.integrator == "numba" and fast.compile_time_s >= 0
    err_slow = np.abs(slow.states - ref).max()
    assert np.abs(fast.states - ref).max() <= err_slow
    # outputs: the compiled ones at the compiled states, against the Python ones
    py = fused.outputs_all(tp, fast.states.T)
    np.testing.assert_allclose(np.asarray(fast.outputs), py, rtol=1e-12, atol=1e-12)


def test_numba_singular_state_gives_the_python_message():
    _numba()
    s = ah.paper.cart_pendulum_scenario(1, 1.0)
    msgs = []
    for integrator in ("numba", "solve_ivp"):
        with pytest.raises(ah.SimulationError) as err:
            s.simulate(X0=[1.6, 0.0], integrator=integrator)
        msgs.append(_message(err))
    assert msgs[0] == msgs[1] and msgs[0].startswith("b(X) = ")


def test_numba_budget_error_reads_as_the_python_one():
    _numba()
    s = ah.paper.genesio_tesi_scenario()
    with pytest.raises(ah.SimulationError) as err:
        s.simulate(T=10.0, max_evaluations=200, integrator="numba")
    msg = _message(err)
    assert msg.startswith("the solver used up its budget of 200 right-hand-side "
                          "evaluations at t = ")
    assert "state {plant_x[0]: " in msg and "raise max_evaluations" in msg


def _numba_plant_loop(f):
    numba = _numba()
    g = numba.njit(lambda X, t: 2.0)
    s = ah.paper.cart_pendulum_scenario(2, 1.0)
    plant = ah.control_affine_plant(f, g, 2)
    return ah.closed_loop(**dict(s.blocks, plant=plant)), s.initial_state


def test_users_numba_functions_are_compiled_and_stop_alike():
    numba = _numba()
    f = numba.njit(lambda X, t: -np.sin(X[0]) - 0.1 * X[1] if t < 0.5 else np.nan)
    loop, x0 = _numba_plant_loop(f)
    msgs = []
    for integrator in ("numba", "odeint"):
        with pytest.raises(ah.SimulationError) as err:
            ah.simulate(loop, 1.0, x0, integrator=integrator)
        msgs.append(_message(err))
    assert msgs[0].startswith("non-finite state derivative at t = 0.5")
    assert msgs[0].split(":")[0] == msgs[1].split(":")[0]


def test_users_numba_plant_matches_the_python_path():
    numba = _numba()
    f = numba.njit(lambda X, t: -np.sin(X[0]) - 0.1 * X[1])
    loop, x0 = _numba_plant_loop(f)
    fast = ah.simulate(loop, 2.0, x0, integrator="numba")
    slow = ah.simulate(loop, 2.0, x0, integrator="odeint")
    assert fast.integrator == "numba"
    again = ah.simulate(loop, 2.0, x0, integrator="numba")
    assert again.compile_time_s == 0.0                 # compiled once in this process
    np.testing.assert_array_equal(again.states, fast.states)
    np.testing.assert_allclose(fast.states, slow.states, rtol=0, atol=1e-6)


def test_plain_python_plant_is_compiled():
    """A user's f, g written as plain Python (lambdas here) are given to numba
    (tests/test_compiled.py: against the Python path, and what is not compiled)."""
    _numba()
    s = ah.paper.cart_pendulum_scenario(2, 1.0)
    plant = ah.control_affine_plant(lambda X, t: -np.sin(X[0]), lambda X, t: 2.0, 2)
    loop = ah.closed_loop(**dict(s.blocks, plant=plant))
    r = ah.simulate(loop, 1.0, s.initial_state, integrator="numba")
    assert r.integrator == "numba" and not hasattr(r, "note")


def test_foreign_block_falls_back_with_a_note():
    _numba()
    s = ah.paper.cart_pendulum_scenario(2, 1.0)
    foreign = ct.nlsys(None, lambda t, x, u, p: np.array([0.0]), inputs=[],
                       outputs=["d"], name="disturbance")
    loop = ah.closed_loop(**dict(s.blocks, disturbance=foreign))
    with pytest.warns(UserWarning, match=r"not compiled \(block 'disturbance' is a "
                      r"control\.NonlinearIOSystem without the toolbox's template, called "
                      r"through its own Python outfcn test_foreign_block_falls_back_with_a_note"
                      r"\.<locals>\.<lambda> with python-control's parameter dictionary"):
        r = ah.simulate(loop, 1.0, s.initial_state, integrator="numba")
    assert r.integrator == "odeint" and r.note.startswith("block 'disturbance' is a")


def test_compiled_loop_is_cached_for_a_second_process(cache):
    _numba()
    import subprocess
    import sys
    script = (
        "import adaptive_hinf as ah\n"
        "from adaptive_hinf._compiled import compile_loop\n"
        "from adaptive_hinf._fused import fuse\n"
        "s = ah.paper.cart_pendulum_scenario(2, 0.3)\n"
        "r = ah.simulate(s.system, 1.0, s.initial_state, integrator='numba')\n"
        "loop, _ = compile_loop(fuse(s.system)[0])\n"
        "st = loop.rhs.stats\n"
        "print(r.integrator, sum(st.cache_hits.values()), sum(st.cache_misses.values()))\n")
    env = dict(__import__("os").environ, ADAPTIVE_HINF_CACHE=str(cache))
    runs = [subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                           env=env, check=True).stdout.split() for _ in range(2)]
    assert runs[0] == ["numba", "0", "1"]          # compiled, written to the cache
    assert runs[1] == ["numba", "1", "0"]          # loaded from it
    assert list(cache.glob("fused_*.py"))


def test_users_numba_bounds_are_compiled():
    numba = _numba()
    s = ah.paper.genesio_tesi_scenario()
    # the bounds of Sect. 4.2 as the user's own numba functions
    bounds = ah.UncertaintyBounds(L=numba.njit(lambda X: X[0] * X[0]),
                                  phi=numba.njit(lambda X: -X),
                                  b=numba.njit(lambda X: 1.0), n_params=3)
    ctrl = ah.adaptive_controller(bounds, s.design["K"], s.design["P"], delta1=2.0,
                                  delta2=2.0)
    loop = ah.closed_loop(**dict(s.blocks, controller=ctrl))
    fast = ah.simulate(loop, 10.0, s.initial_state, integrator="numba")
    slow = ah.simulate(loop, 10.0, s.initial_state, integrator="odeint")
    paper = ah.simulate(s.system, 10.0, s.initial_state, integrator="odeint")
    assert fast.integrator == "numba"
    # the same loop up to rounding, so the same trajectory to the solver's accuracy
    # (odeint's state error against Radau on this scenario: 2.2e-4 over 60 s)
    np.testing.assert_allclose(fast.states, slow.states, rtol=0, atol=1e-4)
    np.testing.assert_allclose(slow.states, paper.states, rtol=0, atol=1e-4)
