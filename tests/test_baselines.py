"""The baseline controllers: each against a right-hand side written here from the
textbook formulas, and each meeting its own textbook property on its design case."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import adaptive_hinf as ah
from adaptive_hinf import baselines as bl
from adaptive_hinf import comparison as cmp

# Paper values (Sect. 4.1), written here once.
P2 = np.array([[20.0, 2.0], [2.0, 6.0]])
K2 = np.array([2.0, 2.0])
L_, G0 = 0.3, 9.8
W = math.pi / 3.0


def yref(t):
    return [0.12 * math.sin(W * t), 0.12 * W * math.cos(W * t),
            -0.12 * W * W * math.sin(W * t)]


def cart_fg(X, mc, mp):
    """(26) written again."""
    x1, x2 = X
    s, c = math.sin(x1), math.cos(x1)
    m = mc + mp
    eta = mp / m
    den = L_ * (4.0 / 3.0 - eta * c * c)
    return (G0 * s - eta * L_ * x2 * x2 * s * c) / den, c / (m * den)


def loop_of(controller, plant, disturbance=None, x0=None):
    loop = ah.closed_loop(plant, ah.sinusoid_reference(0.12, W, 2), controller,
                          bl.frozen_adaptation(), disturbance)
    return loop, ah.initial_state(loop, {"plant": [0.05, 0.0], **(x0 or {})})


def states_in_box(rng, k=20):
    return [(rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0)) for _ in range(k)]


# --- each law against the formula written here ------------------------------------

def ce_law_here(X, r, th, kd):
    """Slotine-Li certainty equivalence for the cart-pendulum, from the derivation."""
    e = [X[0] - r[0], X[1] - r[1]]
    s = P2[1, 0] * e[0] + P2[1, 1] * e[1]
    sg = s / P2[1, 1]
    v = r[2] - P2[1, 0] / P2[1, 1] * e[1]
    s1, c = math.sin(X[0]), math.cos(X[0])
    h_M, h_mp = 4 * L_ / (3 * c), -L_ * c                    # h = M h_M + m_p h_mp
    dh_M, dh_mp = 4 * L_ * s1 / (3 * c * c) * X[1], L_ * s1 * X[1]
    f_M, f_mp = G0 * math.tan(X[0]), -L_ * X[1] ** 2 * s1    # h f = M f_M + m_p f_mp
    Y = np.array([h_M * v - dh_M * sg / 2 - f_M, h_mp * v - dh_mp * sg / 2 - f_mp])
    return float(Y @ th - kd * sg), -0.5 * Y * sg, s


def test_certainty_equivalence_law_matches_the_formula():
    ctrl = bl.certainty_equivalence_controller(bl.cart_pendulum_regressor(), P2, kd=3.0,
                                               gamma=0.5)
    rng = np.random.default_rng(1)
    for X in states_in_box(rng):
        t = rng.uniform(0, 10)
        th = rng.uniform(0.0, 2.0, 2)
        u, dth, s = ce_law_here(X, yref(t), th, 3.0)
        ins = [*X, *yref(t), 0.0]
        y = ctrl.output(t, th, ins)
        assert y[0] == pytest.approx(u, rel=1e-12, abs=1e-12)
        assert y[1] == pytest.approx(s, rel=1e-12, abs=1e-14)
        np.testing.assert_allclose(ctrl.dynamics(t, th, ins), dth, rtol=1e-12, atol=1e-14)


def smc_law_here(X, r, alpha, D, phi, eta):
    e = [X[0] - r[0], X[1] - r[1]]
    s = P2[1, 0] * e[0] + P2[1, 1] * e[1]
    v = r[2] - P2[1, 0] / P2[1, 1] * e[1]
    s1, c = math.sin(X[0]), math.cos(X[0])
    L = 3 * G0 / (4 * L_) * abs(s1) + 0.75 * X[1] ** 2 * abs(s1 * c)          # (27)
    ph = 2.25 * abs(s1) * c * c * (G0 / L_ + X[1] ** 2 * abs(c))
    b = 3 * c / (8 * L_ * 1.1)
    k = L + alpha * ph + D + abs(v) + eta
    return -k / b * max(-1.0, min(1.0, s / phi)), s


def test_sliding_mode_law_matches_the_formula():
    ctrl = bl.sliding_mode_controller(ah.cart_pendulum_bounds(), P2, alpha=0.5,
                                      disturbance_bound=2.0, boundary_layer=0.4, eta=0.2)
    rng = np.random.default_rng(2)
    for X in states_in_box(rng):
        t = rng.uniform(0, 10)
        u, s = smc_law_here(X, yref(t), 0.5, 2.0, 0.4, 0.2)
        y = ctrl.output(t, [], [*X, *yref(t), 0.0])
        assert y[0] == pytest.approx(u, rel=1e-12, abs=1e-12)
        assert y[1] == pytest.approx(s, rel=1e-12, abs=1e-14)


@pytest.mark.parametrize("kind", ["feedback_linearizing", "linear_hinf"])
def test_feedback_linearizing_laws_match_the_formula(kind):
    model = ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3)
    if kind == "feedback_linearizing":
        ctrl = bl.feedback_linearizing_controller(model, K2)
        Pl, ur = np.zeros((2, 2)), 0.0
    else:
        ctrl = bl.linear_hinf_controller(model, K2, rho=0.5)
        # r = rho^2: (6) is the Lyapunov equation A^T P + P A = -2 I, solved here by hand:
        # A = [[0, 1], [-2, -2]] gives P = [[5/2, 1/2], [1/2, 3/4]]
        Pl, ur = np.array([[2.5, 0.5], [0.5, 0.75]]), 1.0 / (2 * 0.25)
        np.testing.assert_allclose(ctrl.design["P"], Pl, rtol=1e-10)
    rng = np.random.default_rng(3)
    for X in states_in_box(rng):
        t = rng.uniform(0, 10)
        r = yref(t)
        e = np.array([X[0] - r[0], X[1] - r[1]])
        f0, g0 = cart_fg(X, 1.0, 0.3)
        u = (r[2] - f0 - K2 @ e - ur * (Pl[1] @ e)) / g0
        assert ctrl.output(t, [], [*X, *r, 0.0])[0] == pytest.approx(u, rel=1e-12, abs=1e-12)


def test_certainty_equivalence_loop_matches_an_independent_right_hand_side():
    """The closed loop (plant (26), paper masses, d = 2 sin 5t) integrated here."""
    ctrl = bl.certainty_equivalence_controller(bl.cart_pendulum_regressor(), P2, kd=3.0,
                                               gamma=0.5)
    loop, x0 = loop_of(ctrl, ah.cart_pendulum(), ah.sinusoid_disturbance(2.0, 5.0),
                       {"controller": [1.3, 0.3]})
    T = np.linspace(0, 5, 501)
    resp = ah.simulate(loop, T, x0)

    def rhs(t, z):
        X, th = z[:2], z[2:4]
        u, dth, _ = ce_law_here(X, yref(t), th, 3.0)
        f, g = cart_fg(X, ah.paper_cart_mass(t), ah.paper_pole_mass(t))
        return [X[1], f + g * u + 2 * math.sin(5 * t), *dth, 0.0]

    sol = solve_ivp(rhs, (0, 5), x0, method="LSODA", t_eval=T, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(resp.states, sol.y, atol=2e-5)


@pytest.mark.parametrize("controller", ["certainty_equivalence", "sliding_mode",
                                        "feedback_linearizing", "linear_hinf",
                                        "theorem1_frozen"])
def test_baseline_loops_fuse_to_python_controls_trajectory(controller):
    s = cmp.comparison_scenario("cart_pendulum", controller, disturbance="random")
    fast = ah.simulate(s.system, np.linspace(0, 2, 201), s.initial_state)
    slow = ah.simulate(s.system, np.linspace(0, 2, 201), s.initial_state, fast=False)
    assert np.array_equal(fast.states, slow.states)


# --- the textbook properties ----------------------------------------------------------

def test_certainty_equivalence_tracks_with_constant_parameters():
    """Design case: constant masses, no disturbance; the estimates start 30% off."""
    ctrl = bl.certainty_equivalence_controller(bl.cart_pendulum_regressor(), P2, kd=3.0,
                                               gamma=2.0)
    loop, x0 = loop_of(ctrl, ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3),
                       x0={"controller": [0.9, 0.2]})
    resp = ah.simulate(loop, 40.0, x0)
    e = ah.tracking_error(resp)
    late = resp.time >= 30
    assert np.abs(e[:, late]).max() < 1e-3
    # and the Lyapunov function V = h sigma^2/2 + |theta_tilde|^2/(2 gamma) never increases
    th = np.array([1.3, 0.3])
    sig = (P2[1] @ e) / P2[1, 1]
    c = np.cos(resp.states[0])
    h = th[0] * 4 * L_ / (3 * c) - th[1] * L_ * c
    V = 0.5 * h * sig ** 2 + np.sum((resp.states[2:4] - th[:, None]) ** 2, axis=0) / 4.0
    assert np.all(np.diff(V) <= 1e-7 * V[0])
    assert V[-1] < 0.5 * V[0]


def test_sliding_mode_error_stays_in_its_boundary_layer():
    """Design case: the paper's Case 1 (|d| <= 2, ||theta|| = eta(t) <= 0.5)."""
    phi = 0.2
    ctrl = bl.sliding_mode_controller(ah.cart_pendulum_bounds(), P2, alpha=0.5,
                                      disturbance_bound=2.0, boundary_layer=phi)
    loop, x0 = loop_of(ctrl, ah.cart_pendulum(), ah.sinusoid_disturbance(2.0, 5.0))
    resp = ah.simulate(loop, 20.0, x0)
    s = resp.outputs[list(resp.output_labels).index("s")]
    assert abs(s[0]) > phi                       # it starts outside the layer
    reached = int(np.argmax(np.abs(s) <= phi))
    assert 0 < reached and resp.time[reached] < 2.0
    assert np.abs(s[reached:]).max() <= phi * (1 + 1e-6)


def test_feedback_linearization_with_the_exact_model_gives_the_linear_error():
    """With the plant itself as the model, e'' = -K^T E: compare with the solution of
    the linear error equation, integrated here."""
    plant = ah.cart_pendulum()
    loop, x0 = loop_of(bl.feedback_linearizing_controller(plant, K2), plant)
    T = np.linspace(0, 10, 1001)
    e = ah.tracking_error(ah.simulate(loop, T, x0))
    sol = solve_ivp(lambda t, z: [z[1], -2 * z[0] - 2 * z[1]], (0, 10),
                    [0.05, -0.12 * W], t_eval=T, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(e, sol.y, atol=1e-5)


def test_linear_hinf_with_the_exact_model_attenuates_as_designed():
    """With the plant as the model the error system is linear,
    E' = (A - B B^T P/(2r)) E + B d; its steady state under d = sin 5t is the
    frequency response, computed here from the matrices."""
    plant = ah.cart_pendulum()
    ctrl = bl.linear_hinf_controller(plant, K2, rho=0.5)
    P = ctrl.design["P"]
    loop, x0 = loop_of(ctrl, plant, ah.sinusoid_disturbance(1.0, 5.0))
    resp = ah.simulate(loop, 30.0, x0)
    e = ah.tracking_error(resp, [0])[0]
    Acl = np.array([[0.0, 1.0], [-2.0, -2.0]]) - np.outer([0, 1], P[1]) / (2 * 0.25)
    G = np.linalg.solve(5j * np.eye(2) - Acl, np.array([0.0, 1.0]))[0]
    late = resp.time >= 20
    assert np.abs(e[late]).max() == pytest.approx(abs(G), rel=2e-3)


def test_frozen_adaptation_holds_theorem_1_at_alpha_hat_0():
    s = ah.paper.cart_pendulum_scenario(case=1, rho=0.3)
    b = s.blocks
    loop = ah.closed_loop(b["plant"], b["reference"], b["controller"], bl.frozen_adaptation(),
                          b["disturbance"])
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "adaptation": 0.7})
    resp = ah.simulate(loop, 5.0, x0)
    a = resp.outputs[list(resp.output_labels).index("alpha_hat")]
    assert np.all(a == 0.7)


def test_closed_loop_still_refuses_a_block_that_is_no_controller():
    s = ah.paper.cart_pendulum_scenario()
    b = s.blocks
    with pytest.raises(ValueError, match="controller must come from"):
        ah.closed_loop(b["plant"], b["reference"], ah.saturation(1.0), b["adaptation"])


# --- the non-periodic disturbances -----------------------------------------------------

def test_random_disturbance_is_seeded_and_has_its_rms():
    def samples(seed, t):
        block = ah.random_disturbance(2.0, 5.0, seed=seed)
        return np.array([block.output(x, [], [])[0] for x in t])

    few = np.linspace(0, 20, 201)
    assert np.array_equal(samples(7, few), samples(7, few))
    assert not np.allclose(samples(7, few), samples(8, few))
    t = np.linspace(0, 300, 12001)       # Nyquist 126 rad/s
    d = samples(7, t)
    assert np.sqrt(np.mean(d ** 2)) == pytest.approx(2.0, rel=0.15)
    # low-pass: no power above 10 wc (the truncation)
    spec = np.abs(np.fft.rfft(d * np.hanning(t.size))) ** 2
    freq = 2 * np.pi * np.fft.rfftfreq(t.size, t[1] - t[0])
    assert spec[freq > 60].sum() < 1e-4 * spec.sum()


def test_chirp_sweeps_its_frequency():
    d = ah.chirp_disturbance(1.0, 1.0, 9.0, 10.0)
    for t in (0.5, 3.0, 10.0):
        assert d.output(t, [], [])[0] == pytest.approx(math.sin(t + 0.4 * t * t), abs=1e-12)
    # after the sweep: frequency 9 rad/s, phase continuous
    assert d.output(12.0, [], [])[0] == pytest.approx(math.sin(50.0 + 18.0), abs=1e-12)


# --- the comparison ---------------------------------------------------------------------

def test_comparison_rows_are_single_simulate_calls():
    """Each row against the loop built here from the blocks and simulated alone."""
    res = cmp.compare("cart_pendulum",
                     controllers=["theorem1_frozen", "certainty_equivalence", "linear_hinf"],
                     omega=[0.1, 20.0], disturbance=["chirp"], T=5.0)
    assert len(res) == 6
    nominal = ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3)
    for row in res.rows():
        assert row["success"] and row["reason"] == ""
        w = row["omega"]
        plant = ah.cart_pendulum(cart_mass=lambda t, w=w: 1.0 + 0.1 * math.sin(w * t))
        adaptation = bl.frozen_adaptation()
        x0 = {}
        if row["controller"] == "theorem1_frozen":
            ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), K2, P2, r=0.09)
        elif row["controller"] == "certainty_equivalence":
            ctrl = bl.certainty_equivalence_controller(
                bl.cart_pendulum_regressor(), P2, kd=10 ** 1.6, gamma=0.5)
            x0 = {"controller": [1.3, 0.3]}
        else:
            ctrl = bl.linear_hinf_controller(nominal, K2, rho=10 ** -1.2)
        loop = ah.closed_loop(plant, ah.sinusoid_reference(0.12, W, 2), ctrl, adaptation,
                              ah.chirp_disturbance(2.0, 0.5, 20.0, 20.0))
        resp = ah.simulate(loop, 5.0, ah.initial_state(loop, {"plant": [0.05, 0.0], **x0}))
        m = ah.tracking_metrics(resp, [0])
        for key in ("max_abs_error_last_5s", "rms_error", "max_abs_u", "alpha_hat_final"):
            assert row[key] == pytest.approx(m[key], rel=1e-9, abs=1e-12), (row, key)


def test_comparison_of_theorem_1_is_the_paper_scenario():
    s = cmp.comparison_scenario("cart_pendulum", "theorem1")
    m = s.metrics(s.simulate())
    # the table of docs/reproduction.md (python -m adaptive_hinf reproduce): Case 1, rho = 0.3
    assert m["max_abs_error_last_5s"] == pytest.approx(2.511e-03, rel=1e-3)
    assert m["max_abs_u"] == pytest.approx(3.753, rel=1e-3)


def test_comparison_runs_rebuild_from_their_recipe():
    import pickle

    s = cmp.comparison_scenario("genesio_tesi", "certainty_equivalence", omega=3.0,
                               variation="random", disturbance="random", seed=4)
    factory, kwargs = pickle.loads(pickle.dumps(s.recipe))
    again = s.rebuild()
    r1, r2 = s.simulate(2.0), again.simulate(2.0)
    assert np.array_equal(r1.states, r2.states)
    assert kwargs["variation"] == "random" and factory.endswith(":comparison_scenario")


def test_random_theta_stays_within_its_amplitude():
    s = cmp.comparison_scenario("genesio_tesi", "theorem2", variation="random", omega=2.0)
    plant = s.blocks["plant"]
    # theta_1 = a(t) = 0 + 6 r_1(t), |r_1| <= 1: read through f at X = [1, 0, 0]
    for t in np.linspace(0, 60, 601):
        a = -(plant.f(np.array([1.0, 0.0, 0.0]), t) - 1.0)
        assert abs(a) <= 6.0


def _reduced_grid(gain: float) -> list[float]:
    """The stored gain and its three neighbours on each side on the tuning grid: the
    suite's size of the tuning (seven runs, against 36; the grid's far ends chatter to
    the evaluation budget and cost most); ``python -m adaptive_hinf tune
    [--actuator-lag 20]`` runs the whole grid."""
    k = cmp.TUNING_GRID.index(gain)
    return list(cmp.TUNING_GRID[max(0, k - 3):k + 4])


#: A stored gain stays right while its late error is at most this factor times the best
#: on the grid: it allows the neighbour of the best and refuses a gain two steps away.
#: One step of the grid is 10^0.2, over which a sliding mode's late error, about
#: proportional to its layer, moves by 1.585 (two steps: 2.51).  Which of two neighbours
#: wins can follow the solver's last bits: where their late errors nearly tie, or where a
#: run sits at the tuning's evaluation budget (behind the actuator, on Genesio-Tesi, the
#: layer 10^-2.6 needs about TUNING_MAX_EVALUATIONS and finishes on some processors
#: only, so that 10^-2.6 or the stored 10^-2.4 wins).
NEAR_TIE = 2.0


@pytest.mark.parametrize("lag", [None, cmp.ACTUATOR_LAG], ids=["ideal", "lagged"])
@pytest.mark.parametrize("pair", list(cmp.TUNED_GAINS), ids="/".join)
def test_the_stored_gains_are_what_the_tuning_rule_chooses(pair, lag):
    """The rule checked on what it optimises, on a reduced grid: the stored gain meets
    the rule's constraints (the run succeeds within the budget, or saturated at it where
    no value keeps within it), its late error is within NEAR_TIE of the best, and the
    rule's choice is the smallest late error among the runs that meet them."""
    plant, ctrl = pair
    gain = (cmp.TUNED_GAINS if lag is None else cmp.TUNED_GAINS_LAGGED)[pair]
    res = cmp.tune(plant, ctrl, grid=_reduced_grid(gain), actuator_lag=lag)
    saturated = lag is None and pair in cmp.TUNED_LIMITS
    assert res["within_budget"] == (not saturated)
    runs = res["tried_saturated"] if saturated else res["tried"]
    ok = {g: e for g, u, e in runs if math.isfinite(e) and (saturated or u <= res["target"])}
    assert gain in ok, (pair, lag, runs)                       # the constraints
    assert res["max_abs_error_last_5s"] == min(ok.values())    # the rule
    assert ok[gain] <= NEAR_TIE * res["max_abs_error_last_5s"], (pair, lag, ok)
    assert res["max_abs_u"] <= res["target"]
    # the window holds the rule's optimum: its choice is at the window's edge only where
    # that is the whole grid's edge (the ideal sliding modes' thinnest layer)
    window = _reduced_grid(gain)
    assert res["at_edge"] == (res["gain"] in (window[0], window[-1]))
    whole = (cmp.TUNING_GRID[0], cmp.TUNING_GRID[-1])
    assert not res["at_edge"] or res["gain"] in whole, (pair, lag, runs)
    if lag is not None:
        assert res["gain"] not in whole
    if saturated:
        # the stored limit is the budget rounded down (3 decimals)
        assert res["u_max"] == res["target"]
        assert res["target"] - 1e-3 < cmp.TUNED_LIMITS[pair] <= res["target"]
        # no unsaturated value kept within the budget: that is why it is saturated
        assert all(not u <= res["target"] for _, u, _ in res["tried"])
    else:
        assert res["u_max"] is None and res["tried_saturated"] == []


def test_the_tune_command_prints_chosen_and_stored_gains(tmp_path, capsys):
    """``python -m adaptive_hinf tune``, here on one pair and its window: the rule's
    choice, the stored gain, the stored gain's late error over the best (1 when they are
    the same), and tuning.json with every run."""
    import json

    from adaptive_hinf.__main__ import main, tune

    pair = ("cart_pendulum", "linear_hinf")
    gain = cmp.TUNED_GAINS[pair]
    res = tune(tmp_path, pairs=[pair], grid=_reduced_grid(gain))
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.startswith("cart_pendulum"))
    fields = row.split()
    assert fields[:3] == ["cart_pendulum", "linear_hinf", "rho"]
    assert float(fields[3]) == pytest.approx(res[pair]["gain"], rel=1e-2)
    assert float(fields[4]) == pytest.approx(gain, rel=1e-2)
    ratio = dict((g, e) for g, _, e in res[pair]["tried"])[gain] / res[pair][
        "max_abs_error_last_5s"]
    assert float(fields[6]) == pytest.approx(ratio, rel=1e-3) and ratio >= 1.0
    payload = json.loads((tmp_path / "tuning.json").read_text())
    assert payload["actuator_lag"] is None and payload["grid"] == _reduced_grid(gain)
    assert payload["runs"][0]["stored"] == gain and len(payload["runs"][0]["tried"]) == 7
    with pytest.raises(SystemExit):
        main(["tune", "--actuator-lag", "-1"])
    assert "actuator_lag" in capsys.readouterr().err


def test_cart_sliding_mode_demands_k_over_b_at_t0():
    """Why the cart's sliding mode needs the saturation: at t = 0 |s| exceeds
    any layer below 0.65, so u = k/b, computed here from the bounds (27)."""
    ctrl = cmp.comparison_scenario("cart_pendulum", "sliding_mode", u_max=math.inf)
    bounds = ctrl.design["bounds"]
    X = np.array([0.05, 0.0])
    E = X - np.array([0.0, 0.12 * W])
    s0 = float(np.array([2.0, 6.0]) @ E)
    assert abs(s0) > 0.65
    L, pp, b = bounds.evaluate(X)
    v = 0.12 * 0.0 - (2.0 / 6.0) * E[1]     # yr''(0) = 0
    k = L + 0.5 * math.sqrt(pp) + 2.0 + abs(v) + 0.1
    resp = ctrl.simulate(0.01)
    u0 = resp.outputs[list(resp.output_labels).index("u")][0]
    assert abs(u0) == pytest.approx(k / b, rel=1e-12)
    assert k / b > 4.5 > cmp.TUNED_LIMITS[("cart_pendulum", "sliding_mode")]


def test_a_thinner_boundary_layer_lowers_the_late_error_in_proportion():
    """Slotine and Li, Sect. 7.2: inside the layer the precision is about
    layer / lambda^(n-1); measured on Genesio-Tesi from 1e-3 to 1e-2."""
    errs = {}
    for layer in (1e-3, 1e-2):
        s = cmp.comparison_scenario("genesio_tesi", "sliding_mode", gain=layer)
        errs[layer] = s.metrics(s.simulate())["max_abs_error_last_5s"]
    assert 5.0 < errs[1e-2] / errs[1e-3] < 20.0


def test_u_max_saturates_the_control_and_inf_removes_it():
    s = cmp.comparison_scenario("cart_pendulum", "theorem1", u_max=3.5)
    assert s.blocks["actuator"].name == "actuator" and s.design["u_max"] == 3.5
    m = s.metrics(s.simulate(5.0))      # unsaturated, Theorem 1 reaches 3.753 N
    assert m["max_abs_u"] <= 3.5 and m["max_abs_u"] == pytest.approx(3.5)
    tuned = cmp.comparison_scenario("cart_pendulum", "sliding_mode")
    assert tuned.design["u_max"] == cmp.TUNED_LIMITS[("cart_pendulum", "sliding_mode")]
    free = cmp.comparison_scenario("cart_pendulum", "sliding_mode", u_max=math.inf)
    assert "actuator" not in free.blocks and free.design["u_max"] is None
    assert free.metrics(free.simulate(1.0))["max_abs_u"] > 4.5


def test_random_cart_mass_and_the_pole_mass_scale_enter_the_plant():
    s = cmp.comparison_scenario("cart_pendulum", "theorem1", variation="random", omega=3.0,
                               amplitude=0.5, pole_mass_scale=2.0, seed=7)
    plant = s.blocks["plant"]
    mcs = []
    for t in np.linspace(0.0, 20.0, 401):
        # g(0, t) = 1/((m_c + m_p) l (4/3 - m_p/(m_c + m_p))) with l = 0.3, solved for m_c
        mp = 2.0 * ah.paper_pole_mass(t)
        g0 = plant.g(np.array([0.0, 0.0]), t)
        # (m_c + m_p)(4/3) - m_p = 1/(0.3 g0)
        mc = (1.0 / (0.3 * g0) + mp) * 0.75 - mp
        mcs.append(mc)
    mcs = np.array(mcs)
    assert np.all(np.abs(mcs - 1.0) <= 0.5 + 1e-12)
    assert mcs.max() - mcs.min() > 0.3            # it moves by a good part of its range
    again = cmp.comparison_scenario("cart_pendulum", "theorem1", variation="random",
                                   omega=3.0, amplitude=0.5, pole_mass_scale=2.0, seed=7)
    other = cmp.comparison_scenario("cart_pendulum", "theorem1", variation="random",
                                   omega=3.0, amplitude=0.5, pole_mass_scale=2.0, seed=8)
    X = np.array([0.1, 0.2])
    assert again.blocks["plant"].f(X, 4.2) == plant.f(X, 4.2)
    assert other.blocks["plant"].f(X, 4.2) != plant.f(X, 4.2)


def test_the_design_set_flags_what_each_design_assumes():
    t = np.linspace(0.0, 20.0, 201)
    # independent: where 2 m_p(t) first exceeds m_c(t) = 1 + 0.1 sin 2t
    over = 2.0 * ah.paper_pole_mass(t) > 1.0 + 0.1 * np.sin(2.0 * t)
    assert over.any()
    res = cmp.compare("cart_pendulum", controllers=["theorem1", "certainty_equivalence",
                                                   "sliding_mode"],
                     omega=[2.0], disturbance=["periodic", "random"],
                     pole_mass_scale=[1.0, 2.0], T=2.0)
    rows = {(r["controller"], r["disturbance"], r["pole_mass_scale"]): r for r in res.rows()}
    for d in ("periodic", "random"):
        assert not rows[("theorem1", d, 1.0)]["outside_design_set"]
        assert "m_p(t)" in rows[("theorem1", d, 2.0)]["design_set_violation"]
        for m in (1.0, 2.0):   # certainty equivalence rests on no bounds
            assert not rows[("certainty_equivalence", d, m)]["outside_design_set"]
    # the random disturbance of rms sqrt 2 exceeds the sliding mode's D = 2
    dist = ah.random_disturbance(math.sqrt(2.0), 5.0, seed=0)
    peak = max(abs(dist.output(tk, [], [])[0]) for tk in np.linspace(0.0, 2.0, 201))
    viol = rows[("sliding_mode", "random", 1.0)]["design_set_violation"]
    assert (peak > 2.0) == ("|d(t)|" in viol)
    assert rows[("sliding_mode", "periodic", 1.0)]["design_set_violation"] == ""
    gt = cmp.compare("genesio_tesi", controllers=["theorem2", "sliding_mode"], omega=[1.0],
                    disturbance=["periodic"], amplitude=[1.0, 2.0], T=5.0)
    g = {(r["controller"], r["amplitude"]): r for r in gt.rows()}
    assert "||theta(t)||" in g[("sliding_mode", 2.0)]["design_set_violation"]
    assert g[("sliding_mode", 1.0)]["design_set_violation"] == ""
    assert not g[("theorem2", 2.0)]["outside_design_set"]   # (28)'s bounds are exact


def test_monte_carlo_on_a_comparison_scenario_uses_its_design_set():
    s = cmp.comparison_scenario("cart_pendulum", "theorem1", pole_mass_scale=2.0)
    res = ah.sweep.monte_carlo(s, 2, seed=1, T=1.0, progress=False)
    assert res.parameters == ("omega",)
    assert all(r["outside_design_set"] for r in res.records)


def test_compare_applies_one_saturation_to_every_controller():
    res = cmp.compare("cart_pendulum", controllers=["theorem1", "certainty_equivalence"],
                     omega=[2.0], disturbance=["periodic"], T=3.0, u_max=3.5)
    for r in res.rows():     # unsaturated, both exceed 3.5 N (3.753 and 3.720 N)
        assert r["u_max"] == 3.5 and r["max_abs_u"] == pytest.approx(3.5)
    free = cmp.compare("cart_pendulum", controllers=["sliding_mode"], omega=[2.0],
                      disturbance=["periodic"], T=1.0, u_max=math.inf)
    assert free.rows()[0]["u_max"] == math.inf and free.rows()[0]["max_abs_u"] > 4.5


# --- behind an actuator ---------------------------------------------------------------------

def test_actuator_lag_is_a_first_order_lag_between_controller_and_plant():
    """The plant's input u obeys u' = w (u_cmd - u): checked on the states of
    the lag, recomputed here from the controller's command."""
    s = cmp.comparison_scenario("cart_pendulum", "linear_hinf", actuator_lag=20.0)
    assert s.design["actuator_lag"] == 20.0 and s.recipe[1]["actuator_lag"] == 20.0
    r = s.simulate(2.0)
    labels = list(r.output_labels)
    u = r.outputs[labels.index("u")]
    t = r.time
    # the lag integrates u' = 20 (u_cmd - u) from u(0) = 0
    assert u[0] == 0.0
    free = cmp.comparison_scenario("cart_pendulum", "linear_hinf")
    assert free.metrics(free.simulate(2.0))["max_abs_u"] != pytest.approx(
        np.abs(u).max(), rel=1e-3)
    ctrl = s.blocks["controller"]
    X = np.vstack([r.outputs[labels.index(f"x[{i}]")] for i in range(2)])
    YR = np.vstack([r.outputs[labels.index(f"yr[{i}]")] for i in range(3)])
    cmd = np.array([ctrl.output(tk, [], np.concatenate([X[:, k], YR[:, k], [0.0]]))[0]
                    for k, tk in enumerate(t)])
    du = np.gradient(u, t)
    mid = slice(5, -5)
    assert np.allclose(du[mid], 20.0 * (cmd - u)[mid], rtol=0.02,
                       atol=0.02 * np.abs(du).max())


def test_a_saturation_and_a_lag_chain_in_that_order():
    s = cmp.comparison_scenario("cart_pendulum", "sliding_mode", actuator_lag=50.0)
    chain = s.blocks["actuator"]
    assert [b.name for b in chain] == ["actuator", "lag"]
    m = s.metrics(s.simulate(3.0))
    assert m["max_abs_u"] <= cmp.TUNED_LIMITS[("cart_pendulum", "sliding_mode")]


def test_gains_choose_each_controllers_gain_and_rebuild():
    gains = {"sliding_mode": 0.01, "certainty_equivalence": 5.0}
    s = cmp.comparison_scenario("cart_pendulum", "sliding_mode", gains=gains)
    assert s.design["gain"] == 0.01 and s.blocks["controller"].design["boundary_layer"] == 0.01
    assert s.rebuild().design["gain"] == 0.01
    explicit = cmp.comparison_scenario("cart_pendulum", "sliding_mode", gain=0.2, gains=gains)
    assert explicit.rebuild().design["gain"] == 0.2          # gain= wins over gains=
    other = cmp.comparison_scenario("cart_pendulum", "linear_hinf", gains=gains)
    assert other.design["gain"] == cmp.TUNED_GAINS[("cart_pendulum", "linear_hinf")]
    res = cmp.compare("cart_pendulum", controllers=["sliding_mode", "theorem1"], omega=[2.0],
                     disturbance=["periodic"], T=2.0, gains=gains, actuator_lag=20.0)
    rows = {r["controller"]: r for r in res.rows()}
    assert rows["theorem1"]["actuator_lag"] == 20.0
    one = cmp.comparison_scenario("cart_pendulum", "sliding_mode", gains=gains,
                                 actuator_lag=20.0)
    m = one.metrics(one.simulate(2.0))
    assert rows["sliding_mode"]["max_abs_error_last_5s"] == m["max_abs_error_last_5s"]
