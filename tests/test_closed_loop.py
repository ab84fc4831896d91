"""The wired closed loop against an independent right-hand side written from
the paper's equations, parameter name-spacing, and the wiring helpers."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_lyapunov

import adaptive_hinf as ah

from paper_values import A_GT, CART_P, output

TIGHT = dict(rtol=1e-10, atol=1e-12)


# --- independent right-hand sides ------------------------------------------

def cart_rhs_factory(rho, gamma=0.5, decay=0.0):
    """Cart-pendulum closed loop of Sect. 4.1 (Theorem 1), state [x1, x2, alpha_hat].

    Plant (26), bounds (27), b(X) = 3 cos x1/(8 l m_max), control law (7)-(9),
    adaptation law (10); B^T P E = [2, 6] E for P = [[20, 2], [2, 6]].
    """
    length, grav, m_max = 0.3, 9.8, 1.1
    r = rho ** 2
    w_ref = math.pi / 3
    delta1 = delta2 = 0.5
    sigma1 = sigma2 = 0.1

    def control(t, x1, x2, ah_):
        yr = 0.12 * math.sin(w_ref * t)
        yr1 = 0.12 * w_ref * math.cos(w_ref * t)
        yr2 = -0.12 * w_ref ** 2 * math.sin(w_ref * t)
        e1, e2 = x1 - yr, x2 - yr1
        s = 2.0 * e1 + 6.0 * e2
        sn, cs = math.sin(x1), math.cos(x1)
        L = 3 * grav / (4 * length) * abs(sn) + 0.75 * x2 ** 2 * abs(sn * cs)
        phi = 2.25 * abs(sn) * cs ** 2 * (grav / length + x2 ** 2 * abs(cs))
        b = 3 * cs / (8 * length * m_max)
        M = L - yr2 + 2.0 * e1 + 2.0 * e2
        t1 = M * M * s / (abs(M * s) + delta1 * math.exp(-sigma1 * t))
        ua = ah_ ** 2 * phi * phi * s / (abs(phi * s) * ah_ + delta2 * math.exp(-sigma2 * t))
        ur = s / (2 * r)
        return -(t1 + ua + ur) / b, abs(phi * s)

    def rhs(t, x):
        x1, x2, ah_ = x
        u, phis = control(t, x1, x2, ah_)
        mc = 1 + 0.1 * math.sin(2 * t)
        mp = 0.15 + (t * t + 2 * t + 0.1) / (t ** 3 + 1.5 * t * t + 3 * t + 1)
        eta = mp / (mc + mp)
        den = length * (4.0 / 3.0 - eta * math.cos(x1) ** 2)
        f = (grav * math.sin(x1) - eta * length * x2 * x2 * math.sin(x1) * math.cos(x1)) / den
        g = math.cos(x1) / ((mc + mp) * den)
        d = 2 * math.exp(-decay * t) * math.sin(5 * t)
        return [x2, f + g * u + d, gamma * phis]

    return rhs, control


def gt_rhs_factory():
    """Genesio-Tesi synchronisation of Sect. 4.2 (Theorem 2), state
    [y1, y2, y3, x1, x2, x3, alpha_hat]: response (29), drive (28), law (7)
    with u_r = 0 and (19), adaptation (20); P from A^T P + P A = -I (scipy)."""
    P = solve_continuous_lyapunov(A_GT.T, -np.eye(3))
    p3 = P[2, :]                     # B^T P with B = e3
    delta1 = delta2 = 2.0
    sigma1 = sigma2 = 0.1
    gamma_a = 0.2

    def rhs(t, z):
        y = z[0:3]
        x = z[3:6]
        ah_ = z[6]
        x3dot = -6 * x[0] - 2.92 * x[1] - 1.2 * x[2] + x[0] ** 2
        E = y - x
        s = float(p3 @ E)
        M = y[0] ** 2 - x3dot + 2 * (E[0] + E[1] + E[2])
        pa2 = y @ y + 1.0             # ||phi_a||^2, phi_a = [-y; 1]
        t1 = M * M * s / (abs(M * s) + delta1 * math.exp(-sigma1 * t))
        norm = math.sqrt(pa2) * abs(s)
        ua = ah_ ** 2 * pa2 * s / (norm * ah_ + delta2 * math.exp(-sigma2 * t))
        u = -(t1 + ua)                # b(X) = 1
        a, b, c = 6 * math.sin(t), 2 * (1 + math.cos(t)), 1.2 - math.sin(t)
        y3dot = -a * y[0] - b * y[1] - c * y[2] + y[0] ** 2 + u + 0.5 * math.sin(2 * t)
        return [y[1], y[2], y3dot, x[1], x[2], x3dot, gamma_a * norm]

    return rhs


# --- closed loop against the independent RHS --------------------------------

@pytest.fixture(scope="module")
def cart_short():
    """Case 1, rho = 0.3, on [0, 3] s: toolbox (LSODA, rtol 1e-10) and the
    independent RHS (same solver and tolerances)."""
    s = ah.paper.cart_pendulum_scenario(case=1, rho=0.3)
    t = np.linspace(0.0, 3.0, 301)
    resp = ah.simulate(s.system, t, s.initial_state, method="LSODA", **TIGHT)
    rhs, control = cart_rhs_factory(0.3)
    ref = solve_ivp(rhs, (0.0, 3.0), [0.05, 0.0, 0.0], method="LSODA", t_eval=t, **TIGHT)
    assert ref.success
    return s, resp, ref, control


def test_cart_state_labels(cart_short):
    s, resp, _, _ = cart_short
    assert s.system.state_labels == ["plant_x[0]", "plant_x[1]", "adaptation_alpha_hat"]
    assert list(resp.output_labels) == ["x[0]", "x[1]", "yr[0]", "yr[1]", "yr[2]", "d",
                                        "u", "s", "phi_s_norm", "alpha_hat"]
    np.testing.assert_array_equal(s.initial_state, [0.05, 0.0, 0.0])


def test_cart_matches_independent_rhs(cart_short):
    _, resp, ref, _ = cart_short
    # tolerance: both solutions are within ~1e-9 of the exact one at rtol 1e-10;
    # 1e-7 leaves room for LSODA's different step sequences
    np.testing.assert_allclose(resp.states, ref.y, rtol=0, atol=1e-7)
    # and the trajectory is not trivial: the error moved and alpha_hat grew
    assert np.ptp(ref.y[0]) > 0.05
    assert ref.y[2, -1] > 0.1


def test_cart_outputs_match_independent_law(cart_short):
    _, resp, ref, control = cart_short
    u_ref = np.array([control(t, *x)[0] for t, x in zip(ref.t, ref.y.T, strict=True)])
    np.testing.assert_allclose(output(resp, "u"), u_ref, rtol=0,
                               atol=1e-5 * max(1.0, np.abs(u_ref).max()))
    np.testing.assert_allclose(output(resp, "alpha_hat"), ref.y[2], atol=1e-7)


def test_cart_input_output_response_matches_independent_rhs():
    """The same loop through python-control's own simulator."""
    s = ah.paper.cart_pendulum_scenario(case=2, rho=1.0)
    t = np.linspace(0.0, 2.0, 201)
    resp = ct.input_output_response(s.system, t, 0, s.initial_state,
                                    solve_ivp_method="LSODA", solve_ivp_kwargs=dict(TIGHT))
    rhs, _ = cart_rhs_factory(1.0, decay=0.5)
    ref = solve_ivp(rhs, (0.0, 2.0), [0.05, 0.0, 0.0], method="LSODA", t_eval=t, **TIGHT)
    np.testing.assert_allclose(resp.states, ref.y, rtol=0, atol=1e-7)
    # d is Case 2's 2 e^{-0.5 t} sin 5t
    np.testing.assert_allclose(output(resp, "d"), 2 * np.exp(-0.5 * t) * np.sin(5 * t),
                               atol=1e-12)


def test_genesio_tesi_matches_independent_rhs():
    s = ah.paper.genesio_tesi_scenario()
    t = np.linspace(0.0, 3.0, 301)
    resp = ah.simulate(s.system, t, s.initial_state, method="DOP853", **TIGHT)
    z0 = [-2.0, 2.0, -2.0, 0.0, -1.0, 1.0, 0.0]
    np.testing.assert_array_equal(s.initial_state, z0)
    ref = solve_ivp(gt_rhs_factory(), (0.0, 3.0), z0, method="DOP853", t_eval=t, **TIGHT)
    assert ref.success
    scale = np.abs(ref.y).max(axis=1, keepdims=True)
    np.testing.assert_allclose(resp.states, ref.y, rtol=0, atol=1e-7 * scale.max())
    assert np.ptp(ref.y[0]) > 1.0          # non-trivial trajectory


def test_genesio_tesi_full_horizon_matches_independent_rhs(genesio_tesi_run):
    """The whole 60 s run (toolbox defaults: LSODA, rtol 1e-6) against the
    independent RHS at rtol 1e-8, compared through the max |E| over 5 s
    windows.  Measured: both give 3.47572, 2.60451, ..., 0.00422 on [30, 35],
    1.3152 vs 1.31516 on [35, 40] (a burst of the error, present in both),
    ..., 0.03368 on [55, 60]."""
    s, resp = genesio_tesi_run
    t = resp.time
    ref = solve_ivp(gt_rhs_factory(), (0.0, 60.0), s.initial_state, method="LSODA",
                    t_eval=t, rtol=1e-8, atol=1e-11)
    assert ref.success
    E_ref = ref.y[:3] - ref.y[3:6]
    E = ah.tracking_error(resp)

    def win(e):
        return np.array([np.abs(e[:, (t >= a) & (t <= a + 5)]).max() for a in range(0, 60, 5)])

    np.testing.assert_allclose(win(E), win(E_ref), rtol=2e-3, atol=1e-5)


# --- parameters keep their block ---------------------------------------------

def test_reference_and_disturbance_keep_their_parameters(cart_case1_rho03):
    """Both blocks have 'amplitude' and 'frequency'; without the block prefix the
    disturbance (the later block) would overwrite the reference's values."""
    s, resp = cart_case1_rho03
    t = resp.time
    w = math.pi / 3
    np.testing.assert_allclose(output(resp, "yr[0]"), 0.12 * np.sin(w * t), atol=1e-12)
    np.testing.assert_allclose(output(resp, "yr[1]"), 0.12 * w * np.cos(w * t), atol=1e-12)
    np.testing.assert_allclose(output(resp, "yr[2]"), -0.12 * w ** 2 * np.sin(w * t),
                               atol=1e-12)
    np.testing.assert_allclose(output(resp, "d"), 2 * np.sin(5 * t), atol=1e-12)
    p = s.system.params
    assert p["reference.amplitude"] == 0.12 and p["disturbance.amplitude"] == 2.0
    assert p["reference.frequency"] == pytest.approx(w) and p["disturbance.frequency"] == 5.0
    assert p["controller.r"] == pytest.approx(0.09) and p["adaptation.gamma"] == 0.5


def cart_loop(gamma=0.5, r=0.09):
    bounds = ah.cart_pendulum_bounds()
    return ah.closed_loop(
        ah.cart_pendulum(), ah.sinusoid_reference(0.12, math.pi / 3, 2),
        ah.hinf_controller(bounds, [2, 2], CART_P, r=r),
        ah.adaptation_law(gamma), ah.sinusoid_disturbance(2.0, 5.0))


@pytest.fixture(scope="module")
def param_runs():
    t = np.linspace(0.0, 3.0, 301)
    x0 = [0.05, 0.0, 0.0]
    loop = cart_loop()
    base = ah.simulate(loop, t, x0)
    g1 = ah.simulate(loop, t, x0, params={"adaptation.gamma": 1.0})
    base_again = ah.simulate(loop, t, x0)
    built_g1 = ah.simulate(cart_loop(gamma=1.0), t, x0)
    r1 = ah.simulate(loop, t, x0, params={"controller.r": 1.0})
    built_r1 = ah.simulate(cart_loop(r=1.0), t, x0)
    d0 = ah.simulate(loop, t, x0, params={"disturbance.amplitude": 0.0})
    return dict(base=base, g1=g1, base_again=base_again, built_g1=built_g1, r1=r1,
                built_r1=built_r1, d0=d0)


def test_gamma_override_equals_built_loop(param_runs):
    np.testing.assert_allclose(param_runs["g1"].states, param_runs["built_g1"].states,
                               rtol=0, atol=1e-12)
    # and it did change something: alpha_hat doubles its rate
    assert np.abs(param_runs["g1"].states[2] - param_runs["base"].states[2]).max() > 0.05


def test_gamma_override_changes_only_adaptation(param_runs):
    for label in ("yr[0]", "yr[1]", "yr[2]", "d"):
        np.testing.assert_array_equal(output(param_runs["g1"], label),
                                      output(param_runs["base"], label))


def test_r_override_equals_built_loop(param_runs):
    np.testing.assert_allclose(param_runs["r1"].states, param_runs["built_r1"].states,
                               rtol=0, atol=1e-12)
    assert np.abs(param_runs["r1"].states[0] - param_runs["base"].states[0]).max() > 1e-3


def test_override_does_not_leak(param_runs):
    np.testing.assert_allclose(param_runs["base_again"].states, param_runs["base"].states,
                               rtol=0, atol=1e-12)


def test_disturbance_amplitude_override(param_runs):
    d0 = param_runs["d0"]
    np.testing.assert_array_equal(output(d0, "d"), 0.0)
    t = d0.time
    np.testing.assert_allclose(output(d0, "yr[0]"), 0.12 * np.sin(math.pi / 3 * t),
                               atol=1e-12)


# --- wiring helpers -------------------------------------------------------------

def test_closed_loop_genesio_tesi_labels():
    s = ah.paper.genesio_tesi_scenario()
    assert s.system.state_labels == [
        "plant_x[0]", "plant_x[1]", "plant_x[2]", "reference_x[0]", "reference_x[1]",
        "reference_x[2]", "adaptation_alpha_hat"]
    assert s.system.output_labels == ["x[0]", "x[1]", "x[2]", "yr[0]", "yr[1]", "yr[2]",
                                      "yr[3]", "d", "u", "s", "phi_s_norm", "alpha_hat"]
    assert s.system.ninputs == 0


def test_closed_loop_default_disturbance_is_zero():
    loop = ah.closed_loop(
        ah.cart_pendulum(), ah.sinusoid_reference(0.12, math.pi / 3, 2),
        ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2], CART_P, r=1.0),
        ah.adaptation_law(0.5))
    y = loop.output(1.3, [0.05, 0.0, 0.0], [])
    assert y[list(loop.output_labels).index("d")] == 0.0


def test_closed_loop_rejects_order_mismatch():
    ctrl2 = ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2], CART_P, r=1.0)
    with pytest.raises(ValueError):
        ah.closed_loop(ah.genesio_tesi(), ah.sinusoid_reference(1.0, 1.0, 2), ctrl2,
                       ah.adaptation_law(0.5))
    with pytest.raises(ValueError):   # reference of the wrong order
        ah.closed_loop(ah.cart_pendulum(), ah.sinusoid_reference(1.0, 1.0, 3), ctrl2,
                       ah.adaptation_law(0.5))


def test_closed_loop_rejects_duplicate_names_and_non_controller():
    ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2], CART_P, r=1.0)
    with pytest.raises(ValueError):
        ah.closed_loop(ah.cart_pendulum(), ah.sinusoid_reference(1.0, 1.0, 2), ctrl,
                       ah.adaptation_law(0.5, name="plant"))
    with pytest.raises(ValueError):
        ah.closed_loop(ah.cart_pendulum(), ah.sinusoid_reference(1.0, 1.0, 2),
                       ah.adaptation_law(0.5, name="c"), ah.adaptation_law(0.5))


class TestInitialState:
    def loop(self):
        return ah.paper.genesio_tesi_scenario().system

    def test_assembles_in_block_order(self):
        x0 = ah.initial_state(self.loop(), {"adaptation": 0.7, "plant": [1, 2, 3]})
        np.testing.assert_array_equal(x0, [1, 2, 3, 0, 0, 0, 0.7])

    def test_defaults_zero(self):
        np.testing.assert_array_equal(ah.initial_state(self.loop(), {}), np.zeros(7))

    @pytest.mark.parametrize("values", [{"nosuch": 1.0}, {"plant": [1.0, 2.0]},
                                        {"controller": 0.0}, {"plant": [np.nan, 0, 0]},
                                        {"plant": 1.0}])
    def test_rejects(self, values):
        with pytest.raises(ValueError):
            ah.initial_state(self.loop(), values)


class TestSimulateArguments:
    def test_horizon_gives_2001_samples(self):
        s = ah.paper.cart_pendulum_scenario(case=2, rho=1.0)
        resp = ah.simulate(s.system, 0.5, s.initial_state)
        np.testing.assert_allclose(resp.time, np.linspace(0, 0.5, 2001))
        assert resp.outputs.shape == (10, 2001)
        assert resp.states.shape == (3, 2001)
        assert resp.rhs_evaluations > 0 and resp.solver == "LSODA"

    @pytest.mark.parametrize("bad", [dict(timepts=[0.0, 1.0, 0.5]), dict(timepts=-1.0),
                                     dict(x0=[0.05, 0.0]), dict(x0=[np.inf, 0, 0])])
    def test_rejects(self, bad):
        s = ah.paper.cart_pendulum_scenario(case=2, rho=1.0)
        with pytest.raises(ValueError):
            ah.simulate(s.system, bad.get("timepts", 1.0), bad.get("x0", s.initial_state))

    def test_rejects_system_with_inputs(self):
        with pytest.raises(ValueError):
            ah.simulate(ah.cart_pendulum(), 1.0, [0.0, 0.0])

    def test_simulation_error_when_b_nonpositive(self):
        # start beyond pi/2: b(X) = 3 cos x1 /(8 l m_max) < 0 at once
        s = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
        with pytest.raises(ah.SimulationError):
            ah.simulate(s.system, 0.1, [2.0, 0.0, 0.0])

    def test_scenario_rejects_bad_X0(self):
        s = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
        with pytest.raises(ValueError):
            s.simulate(T=0.1, X0=[0.1, 0.0, 0.0])
