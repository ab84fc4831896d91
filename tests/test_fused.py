"""The fused right-hand side: same trajectory as python-control, fallbacks said."""

from __future__ import annotations

import warnings

import control as ct
import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf._fused import fuse

SETTINGS = dict(rtol=1e-6, atol=1e-9)


def _control(system, tp, x0, params=None):
    return ct.input_output_response(system, tp, 0, x0, params=params,
                                    solve_ivp_method="LSODA", solve_ivp_kwargs=SETTINGS)


@pytest.mark.parametrize("name", list(ah.paper.SCENARIOS))
def test_same_trajectory_as_input_output_response(name):
    """Requirement: state difference within 1e-9 relative (measured: exactly 0)."""
    s = ah.paper.scenario(name)
    tp = np.linspace(0.0, 4.0, 401)
    ours = ah.simulate(s.system, tp, s.initial_state, **SETTINGS, integrator="solve_ivp")
    theirs = _control(s.system, tp, s.initial_state)
    scale = np.abs(theirs.states).max()
    assert np.abs(ours.states - theirs.states).max() <= 1e-9 * scale
    assert np.abs(np.asarray(ours.outputs) - np.asarray(theirs.outputs)).max() <= \
        1e-9 * np.abs(np.asarray(theirs.outputs)).max()
    assert list(ours.output_labels) == list(theirs.output_labels)


def test_rhs_and_outputs_equal_python_controls_at_random_states():
    rng = np.random.default_rng(1)
    for name in ("cart_pendulum_case2_rho0.3", "genesio_tesi"):
        s = ah.paper.scenario(name)
        fused, why = fuse(s.system)
        assert why is None
        s.system._update_params(None)
        for _ in range(20):
            t = float(rng.uniform(0, 30))
            x = s.initial_state + rng.normal(scale=0.05, size=s.initial_state.size)
            x[-1] = abs(x[-1])
            np.testing.assert_array_equal(fused.rhs(t, x), s.system._rhs(t, x, np.zeros(0)))
            np.testing.assert_array_equal(fused.outputs(t, x),
                                          s.system._out(t, x, np.zeros(0)))


def test_params_at_simulation_time_reach_the_fused_path():
    s = ah.paper.cart_pendulum_scenario(1, 1.0)
    tp = np.linspace(0.0, 2.0, 201)
    p = {"adaptation.gamma": 2.0, "controller.delta1": 0.2}
    ours = ah.simulate(s.system, tp, s.initial_state, params=p, **SETTINGS, integrator="solve_ivp")
    theirs = _control(s.system, tp, s.initial_state, params=p)
    np.testing.assert_allclose(ours.states, theirs.states, rtol=0, atol=1e-12)
    base = ah.simulate(s.system, tp, s.initial_state, **SETTINGS, integrator="solve_ivp")
    assert np.abs(base.states[-1] - ours.states[-1]).max() > 1e-3   # gamma mattered


def _loop_with(extra_block_for_disturbance):
    s = ah.paper.cart_pendulum_scenario(2, 1.0)
    blocks = dict(s.blocks, disturbance=extra_block_for_disturbance)
    system = ah.closed_loop(**blocks)
    return system, s.initial_state


def test_foreign_block_is_fused_silently_with_the_same_result():
    # A disturbance d(t) = 0.3 sin 2t made with plain control.nlsys: called
    # through its own output function inside the fused right-hand side.
    foreign = ct.nlsys(None, lambda t, x, u, p: np.array([0.3 * np.sin(2 * t)]),
                       inputs=[], outputs=["d"], name="disturbance")
    system, x0 = _loop_with(foreign)
    fused, why = fuse(system)
    assert why is None and "k_out(" in fused.source
    tp = np.linspace(0.0, 2.0, 201)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ours = ah.simulate(system, tp, x0, **SETTINGS, integrator="solve_ivp")
    theirs = _control(system, tp, x0)
    np.testing.assert_array_equal(ours.states, theirs.states)
    assert ours.rhs_evaluations > 0


def test_fast_false_uses_python_control_silently():
    s = ah.paper.cart_pendulum_scenario(2, 1.0)
    tp = np.linspace(0.0, 1.0, 101)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        slow = ah.simulate(s.system, tp, s.initial_state, fast=False, **SETTINGS,
                           integrator="solve_ivp")
    fast = ah.simulate(s.system, tp, s.initial_state, **SETTINGS, integrator="solve_ivp")
    np.testing.assert_array_equal(slow.states, fast.states)


def test_discrete_time_system_falls_back_to_input_output_response():
    # x[k+1] = 0.5 x[k], sampled every 0.1 s.
    sys_d = ct.nlsys(lambda t, x, u, p: 0.5 * x, None, inputs=[], outputs=["y"],
                     states=["x"], dt=0.1, name="halving")
    tp = np.arange(0.0, 1.0001, 0.1)
    r = ah.simulate(sys_d, tp, [1.0])
    np.testing.assert_allclose(r.states[0], 0.5 ** np.arange(tp.size), rtol=1e-15)
    assert r.rhs_evaluations == tp.size


def test_algebraic_loop_between_toolbox_blocks_is_reported():
    # Two Theorem 2 controllers reading each other's output as alpha_hat.
    bounds = ah.genesio_tesi_bounds()
    K = [2.0, 2.0, 2.0]
    P = ah.design.solve_lyapunov(ah.design.closed_loop_matrix(K), np.eye(3))
    c1 = ah.adaptive_controller(bounds, K, P, name="c1")
    c2 = ah.adaptive_controller(bounds, K, P, name="c2")
    plant = ah.genesio_tesi()
    ref = ah.genesio_tesi_drive()
    dist = ah.zero_disturbance()
    conns = ([["plant.u", "c1.u"], ["plant.d", "disturbance.d"],
              ["c1.alpha_hat", "c2.s"], ["c2.alpha_hat", "c1.s"]]
             + [[f"{c}.x[{i}]", f"plant.x[{i}]"] for c in ("c1", "c2") for i in range(3)]
             + [[f"{c}.yr[{k}]", f"reference.yr[{k}]"] for c in ("c1", "c2")
                for k in range(4)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ring = ct.interconnect([plant, ref, dist, c1, c2], connections=conns,
                               inplist=[], outlist=["plant.x[0]"])
    fused, why = fuse(ring)
    assert fused is None and "algebraic loop" in why


def test_generated_source_evaluates_each_block_once():
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    fused, _ = fuse(s.system)
    rhs_src = fused.source.split("def _outputs")[0]
    # the paper's bounds and plant are templates, written out in the fused code
    assert "b3k_eval(" not in rhs_src and "b0k_fg(" not in rhs_src
    assert rhs_src.count("b3t_pp = ") == 1          # bounds once per call
    assert rhs_src.count("b0t_f, b0t_g") + rhs_src.count("b0t_f = ") == 1   # f and g once
    # m_c(t) = mean + amplitude sin(frequency t) once, its coefficients block constants
    assert rhs_src.count("sin((b0k_cart_mass__frequency) * (t))") == 1
    assert "params" not in rhs_src                  # constants hoisted


def test_fused_and_the_error_messages_import_no_simulate():
    """No import cycle: the fuser and the errors it raises do not import simulate."""
    import ast
    from pathlib import Path

    import adaptive_hinf
    root = Path(adaptive_hinf.__file__).parent
    for name in ("_fused.py", "_errors.py", "_codegen.py", "_compiled.py"):
        tree = ast.parse((root / name).read_text())
        imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert "simulate" not in imported, name
