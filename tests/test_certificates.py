"""Certificates along trajectories (adaptive_hinf.certificates) and the audit
of Assumptions 1-2 against a plant (adaptive_hinf.bounds.audit).

Each check is shown both ways: it passes where the theory says it must, and
it fails when something is deliberately wrong (a wrong alpha, rho or
disturbance record, a wrong bound, a plant on which the printed proof step
breaks).
"""

from __future__ import annotations

import copy
import warnings

import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf.certificates import check, paper_theta

THEOREM1_KEYS = ["(11)", "(11) corrected", "(16)", "(16) corrected", "(17)", "(17) corrected"]
THEOREM2_KEYS = ["(24)", "(24) corrected", "(25)", "(25) corrected"]
CART_BOX = [(-1.5, 1.5), (-5.0, 5.0)]
GT_BOX = [(-5.0, 5.0)] * 3


@pytest.fixture(scope="module")
def gt_report(genesio_tesi_run):
    s, r = genesio_tesi_run
    return check(s, r)


# --- Theorem 1 on the cart-pendulum -----------------------------------------

@pytest.mark.parametrize("fixture", ["cart_case1_rho1", "cart_case1_rho03", "cart_case2_rho03"])
def test_cart_every_certificate_holds(fixture, request):
    s, r = request.getfixturevalue(fixture)
    report = check(s, r)
    assert sorted(report) == THEOREM1_KEYS
    assert report.theorem == 1
    for cert in {**report.preconditions, **report}.values():
        assert cert.holds, f"{s.name}: {cert}"
    # alpha is the true max of eta(t) = m_p/(m_c + m_p) over the horizon
    tt = np.linspace(0.0, s.T, 200001)
    eta = ah.paper_pole_mass(tt) / (ah.paper_cart_mass(tt) + ah.paper_pole_mass(tt))
    assert report.alpha == pytest.approx(eta.max(), rel=1e-6)
    # (16) is tight only by the smoothing terms at the end of the run
    d16 = report["(16)"]
    assert 0 < d16.worst_margin < 0.2 and d16.where > 15.0
    # the printed integral in (17) is looser than the true one for delta = 0.5
    assert report["(17)"].worst_margin >= report["(17) corrected"].worst_margin


def test_vdot_is_the_derivative_of_v():
    """V-dot from the right-hand side integrates to V (and is not a finite
    difference of it: the two differ by the difference's error)."""
    from scipy.integrate import cumulative_simpson
    for name in ("cart_pendulum_case1_rho1", "genesio_tesi"):
        s = ah.paper.scenario(name)
        r = ah.simulate(s.system, np.linspace(0.0, 4.0, 8001), s.initial_state,
                        rtol=1e-10, atol=1e-12)
        sg = check(s, r).signals
        integral = cumulative_simpson(sg["Vdot"], x=sg["t"], initial=0.0)
        err = np.abs(sg["V"][0] + integral - sg["V"])
        assert err.max() < 1e-6 * np.abs(sg["V"]).max(), name


def test_cart_detects_a_corrupted_response(cart_case1_rho1):
    s, r = cart_case1_rho1
    bad = copy.deepcopy(r)
    bad.outputs[list(bad.output_labels).index("d")] = 0.0     # disturbance record erased
    report = check(s, bad)
    assert not report["(16)"].holds and not report["(16) corrected"].holds
    assert report["(16)"].worst_margin < -0.1


def test_cart_detects_a_wrong_rho(cart_case1_rho1):
    s, r = cart_case1_rho1
    report = check(s, r, rho=0.2)
    assert not report.preconditions["(6)"].holds
    assert not report["(16)"].holds


def test_response_params_are_used_printed_17_fails_for_delta_above_one():
    """delta1 = 2 given through the response's params: the printed integral of
    (17) makes it fail at T = 0 by sum delta_i/sigma_i (1 - delta_i)."""
    s = ah.paper.scenario("cart_pendulum_case2_rho1")
    r = ah.simulate(s.system, np.linspace(0.0, 10.0, 1001), s.initial_state,
                    params={"controller.delta1": 2.0, "controller.sigma1": 0.5})
    report = check(s, r)
    assert not report["(17)"].holds and report["(17)"].where == 0.0
    assert report["(17)"].worst_margin == pytest.approx(2.0 / 0.5 * (1 - 2.0) + 0.5 / 0.1 * 0.5)
    assert report["(17) corrected"].holds and report["(16)"].holds
    with pytest.raises(ValueError, match="t = 0"):
        r2 = ah.simulate(s.system, np.linspace(1.0, 2.0, 11), s.initial_state)
        check(s, r2)


def test_check_needs_rho_for_a_bare_theorem1_loop(cart_case1_rho1):
    s, r = cart_case1_rho1
    with pytest.raises(ValueError, match="rho"):
        check(s.system, r, theta=paper_theta(s.name))
    # with rho alone, Q is the largest (6) admits: (6) holds with equality
    report = check(s.system, r, theta=paper_theta(s.name), rho=1.0)
    assert report.preconditions["(6)"].holds
    assert abs(report.preconditions["(6)"].worst_margin) < 1e-6


def _counterexample(c=2.0):
    """A plant meeting Assumptions 1-2 on which the step (13)->(15) breaks:
    f = -c x1^2 + theta(t) x2, g = b = 1, L = c x1^2, phi = |x2|."""
    theta = lambda t: np.array([0.05 * (1.0 + np.sin(t))])          # noqa: E731
    plant = ah.control_affine_plant(
        lambda X, t: -c * X[0] ** 2 + 0.05 * (1.0 + np.sin(t)) * X[1], lambda X, t: 1.0, n=2)
    bounds = ah.UncertaintyBounds(L=lambda X: c * X[0] ** 2,
                                  phi=lambda X: np.array([abs(X[1])]), b=lambda X: 1.0,
                                  n_params=1)
    loop = ah.closed_loop(plant, ah.sinusoid_reference(1.0, 2.0, 2),
                          ah.hinf_controller(bounds, [2, 2], [[20, 2], [2, 6]], r=1.0),
                          ah.adaptation_law(0.5), ah.sinusoid_disturbance(1.0, 5.0))
    return plant, bounds, theta, loop


def test_printed_theorem1_fails_on_an_admissible_plant_and_the_correction_holds():
    plant, bounds, theta, loop = _counterexample()
    assert ah.bounds.audit(plant, bounds, [(-3, 3), (-10, 10)], theta=theta,
                           n_states=100, n_times=21).holds
    r = ah.simulate(loop, 20.0, ah.initial_state(loop, {"plant": [0.5, 0.0]}))
    report = check(loop, r, theta=theta, rho=1.0, Q=2 * np.eye(2))
    assert all(c.holds for c in report.preconditions.values())
    for label in ("(16)", "(17)", "(11)"):
        assert not report[label].holds, label
        assert report[label + " corrected"].holds, label
    # the failures are where the dropped term Delta_M is active
    k = np.argmin(report["(16)"].margin)
    assert report.signals["Delta_M"][k] > -report["(16)"].worst_margin


# --- Theorem 2 on Genesio-Tesi ----------------------------------------------

def test_gt_printed_24_25_fail_corrected_hold(gt_report, genesio_tesi_run):
    s, _ = genesio_tesi_run
    rep = gt_report
    assert sorted(rep) == THEOREM2_KEYS and rep.theorem == 2
    assert all(c.holds for c in rep.preconditions.values())
    assert not rep["(24)"].holds and rep["(24)"].worst_margin < -1.0
    assert rep["(24) corrected"].holds and rep["(25) corrected"].holds
    # (25) as printed fails at T = 0 by sum delta_i/sigma_i (1 - delta_i) = -40
    assert not rep["(25)"].holds
    assert rep["(25)"].where == 0.0
    assert rep["(25)"].worst_margin == pytest.approx(2 * (2.0 / 0.1) * (1 - 2.0))
    # alpha_a = max ||[theta(t); d(t)]|| over the horizon
    tt = np.linspace(0.0, s.T, 60001)
    th = np.array([ah.paper_genesio_tesi_theta(t) for t in tt])
    dd = 0.5 * np.sin(2 * tt)
    assert rep.alpha == pytest.approx(np.sqrt((th ** 2).sum(1) + dd ** 2).max(), rel=1e-5)


def test_gt_24_fails_by_the_uncancelled_adaptation_term(gt_report):
    """V = E^T P E: dV/dt - rhs(24) <= (alpha_a - alpha_hat) ||phi_a s|| + eps1 + eps2
    + 2 Delta_M, and the failures happen while the estimate is below alpha_a."""
    rep, sg = gt_report, gt_report.signals
    cert = rep["(24)"]
    bad = cert.margin < -cert.tolerance
    assert bad.any()
    gamma = 0.2
    # (alpha_a - alpha_hat) ||phi_a s|| = (alpha_a - alpha_hat) alpha_hat_dot / gamma
    excess = sg["Vdot"] - 2 * sg["Vdot_half"]
    slack = excess + sg["eps1"] + sg["eps2"] + 2 * sg["Delta_M"]
    assert np.all(-cert.margin <= slack + 1e-6 * (1 + np.abs(slack)))
    assert np.all(sg["alpha_hat"][bad] < rep.alpha)
    assert excess[bad].min() > 0 and gamma > 0


def test_gt_detects_a_wrong_alpha(genesio_tesi_run):
    s, r = genesio_tesi_run
    rep = check(s, r, alpha=0.0)
    assert rep.alpha == 0.0 and not rep.preconditions["Assumption 2"].holds
    assert not rep["(24) corrected"].holds and not rep["(25) corrected"].holds


def test_gt_printed_p_fails_preconditions():
    s = ah.paper.scenario("genesio_tesi_paper_P")
    rep = check(s, s.simulate(T=10.0))
    assert not rep.preconditions["P, W"].holds
    assert not rep["(24) corrected"].holds


def test_a_bare_loop_takes_theta_from_its_plant_not_from_a_name(genesio_tesi_run):
    """A loop without a scenario (no design['theta']): the plant's attribute theta, the
    same theta(t) as the scenario's, so the same alpha."""
    s, r = genesio_tesi_run
    rep = check(s.system, r)
    assert "plant's theta" in rep.alpha_source
    assert rep.alpha == check(s, r).alpha
    assert rep.hypotheses["theta known"].holds


def test_smallest_alpha_default_for_a_loop_without_theta(genesio_tesi_run):
    """A plant given as f, g has no theta: alpha is the smallest for which Assumption 2
    holds along the run, and the report says that theta is not known (not required)."""
    s, r = genesio_tesi_run
    gt = s.blocks["plant"]
    bare = ah.control_affine_plant(gt.f, gt.g, 3)        # the same dynamics, no theta
    assert getattr(bare, "theta", None) is None
    loop = ah.closed_loop(**dict(s.blocks, plant=bare))
    rep = check(loop, r)                       # the same states: r is a response of loop
    assert "smallest" in rep.alpha_source
    assert rep.preconditions["Assumption 2"].worst_margin == pytest.approx(0.0, abs=1e-9)
    assert rep.alpha <= check(s, r).alpha
    theta_known = rep.hypotheses["theta known"]
    assert not theta_known.holds and not theta_known.required
    assert rep.outside == "" and all(c.outside == "" for c in rep.values())


# --- audit of Assumptions 1-2 -----------------------------------------------

def test_audit_paper_bounds_hold():
    cart = ah.bounds.audit(ah.cart_pendulum(), ah.cart_pendulum_bounds(), CART_BOX,
                           theta=paper_theta("cart_pendulum"))
    assert cart.holds and cart.worst_violation is None
    assert cart.checks["Assumption 2 with theta(t)"].holds
    gt = ah.bounds.audit(ah.genesio_tesi(), ah.genesio_tesi_bounds(), GT_BOX, T=60.0,
                         theta=paper_theta("genesio_tesi"))
    assert gt.holds
    # f = L + phi^T theta exactly: (5) holds (with equality), |f| <= L + phi^T theta does not
    assert gt.checks["(5) as printed"].holds
    assert abs(gt.checks["(5) as printed"].worst_margin) < 1e-9
    assert not gt.checks["Assumption 2 with theta(t)"].holds
    assert not gt.checks["Assumption 2 with theta(t)"].required


def test_audit_catches_halved_L():
    b = ah.cart_pendulum_bounds()
    half = ah.UncertaintyBounds(L=lambda X: 0.5 * b.L(X), phi=b.phi, b=b.b, n_params=1)
    res = ah.bounds.audit(ah.cart_pendulum(), half, CART_BOX,
                          theta=paper_theta("cart_pendulum"))
    assert not res.holds
    assert not res.checks["Assumption 2"].holds
    assert not res.checks["Assumption 2 with ||theta(t)||"].holds
    worst = res.checks["Assumption 2"]
    assert worst.worst_margin < -1.0
    assert res.worst_violation.worst_margin <= worst.worst_margin
    X, t = worst.where_X, worst.where_t
    p = ah.cart_pendulum()
    assert abs(p.f(X, t)) > half.L(X) + res.alpha * np.linalg.norm(half.phi(X))
    assert res.alpha_required > res.alpha


def test_audit_catches_doubled_b():
    b = ah.cart_pendulum_bounds()
    double = ah.UncertaintyBounds(L=b.L, phi=b.phi, b=lambda X: 2.0 * b.b(X), n_params=1)
    res = ah.bounds.audit(ah.cart_pendulum(), double, CART_BOX, alpha=0.37)
    assert not res.holds
    assert res.worst_violation is res.checks["Assumption 1: g >= b"]
    X, t = res.worst_violation.where_X, res.worst_violation.where_t
    assert ah.cart_pendulum().g(X, t) < double.b(X)
    gt = ah.bounds.audit(ah.genesio_tesi(), ah.UncertaintyBounds(
        L=lambda X: X[0] ** 2, phi=lambda X: -np.asarray(X), b=lambda X: 2.0, n_params=3),
        GT_BOX, alpha=7.0)
    assert not gt.holds and gt.worst_violation.worst_margin == pytest.approx(-1.0)


def test_audit_catches_b_not_positive_and_wrong_alpha():
    res = ah.bounds.audit(ah.cart_pendulum(), ah.cart_pendulum_bounds(),
                          [(-2.0, 2.0), (-1.0, 1.0)], alpha=0.37)     # |x1| > pi/2: cos < 0
    assert not res.checks["Assumption 1: b > 0"].holds
    res = ah.bounds.audit(ah.cart_pendulum(), ah.cart_pendulum_bounds(), CART_BOX,
                          theta=paper_theta("cart_pendulum"), alpha=0.3)
    assert not res.checks["theta in Omega"].holds and not res.holds
    with pytest.raises(ValueError, match="alpha"):
        ah.bounds.audit(ah.cart_pendulum(), ah.cart_pendulum_bounds(), CART_BOX)
    with pytest.raises(ValueError, match="box"):
        ah.bounds.audit(ah.cart_pendulum(), ah.cart_pendulum_bounds(), [(-1, 1)], alpha=1.0)


# --- the theorems' hypotheses on the loop ---------------------------------------------

import control as ct  # noqa: E402

ANGLE = dict(inputs=2, outputs=["y[0]"], name="sensor")      # the angle alone measured


def _cart_variant(T=2.0, **wiring):
    """The paper's cart loop (case 1, rho = 0.3) with extra blocks, simulated for T s."""
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    loop = ah.closed_loop(**s.blocks, **wiring)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0]})
    return s, loop, ah.simulate(loop, np.linspace(0.0, T, 401), x0)


def _outside_everywhere(report, hypothesis):
    """Every inequality is marked outside, naming the hypothesis; a failing one is
    never printed as a bare FAILS."""
    for label, cert in report.items():
        assert cert.outside.startswith("Theorem 1 assumes"), label
        assert report.hypotheses[hypothesis].found in cert.outside, label
        assert "[outside: Theorem 1 assumes" in str(cert), label
    assert report.outside.startswith(hypothesis)
    assert all(row["outside"] for row in report.summary() if row["kind"] == "inequality")


def test_the_papers_loops_meet_every_hypothesis(cart_case1_rho03):
    s, r = cart_case1_rho03
    rep = check(s, r)
    assert sorted(rep.hypotheses) == ["adaptation law", "disturbance d", "ideal actuator",
                                      "state feedback", "theta known"]
    assert all(h.holds for h in rep.hypotheses.values())
    assert rep.outside == "" and all(c.outside == "" for c in rep.values())
    assert "hypothesis" not in str(rep)                 # nothing to report


@pytest.mark.parametrize("observer", [
    lambda: ah.observers.high_gain_observer(2, limits=[1.0, 5.0]),
    lambda: ah.observers.luenberger_observer(2, [-20.0, -30.0], limits=[1.0, 5.0])],
    ids=["high_gain", "luenberger"])
def test_an_observer_between_plant_and_controller_is_outside_theorem_1(observer):
    s, loop, r = _cart_variant(sensor=ct.ss([], [], [], [[1, 0]], **ANGLE), observer=observer())
    rep = check(loop, r, rho=0.3, Q=2 * np.eye(2))
    sf = rep.hypotheses["state feedback"]
    assert not sf.holds and sf.required
    assert sf.found == "x[0] <- observer.xhat[0]; x[1] <- observer.xhat[1]"
    assert "between them: observer" in sf.reason
    assert rep.hypotheses["ideal actuator"].holds and rep.hypotheses["disturbance d"].holds
    _outside_everywhere(rep, "state feedback")
    # the estimate starts at 0 while x1(0) = 0.05: the law acts on a wrong E at first
    xhat = np.asarray(r.outputs)[list(r.output_labels).index("xhat[0]")]
    assert xhat[0] == 0.0 and np.asarray(r.states)[0, 0] == 0.05


@pytest.mark.parametrize("actuator, found", [
    (lambda: ct.tf([20], [1, 20], name="lag"), "controller.u -> lag (1 state) -> plant.u"),
    (lambda: ah.saturation(3.5), "controller.u -> actuator (static) -> plant.u")],
    ids=["lag", "saturation"])
def test_an_actuator_between_controller_and_plant_is_outside_theorem_1(actuator, found):
    # the unsaturated law asks 3.75 N at t = 0 (tests/test_practical.py): 3.5 N clips it
    s, loop, r = _cart_variant(actuator=actuator())
    rep = check(loop, r, rho=0.3, Q=2 * np.eye(2))
    act = rep.hypotheses["ideal actuator"]
    assert not act.holds and act.found == found
    assert rep.hypotheses["state feedback"].holds
    _outside_everywhere(rep, "ideal actuator")


def test_a_saturation_never_reached_meets_the_hypothesis():
    """A limit of 1e6 N passes u unchanged at every sample: the run is the ideal
    actuator's, and so are its certificates."""
    s, loop, r = _cart_variant(actuator=ah.saturation(1e6))
    rep = check(loop, r, rho=0.3, Q=2 * np.eye(2))
    act = rep.hypotheses["ideal actuator"]
    assert act.holds and "equals the controller's u at every sample" in act.reason
    assert rep.outside == "" and all(c.outside == "" for c in rep.values())


def _without_disturbance(s):
    """The paper's cart loop wired by hand without a disturbance block: the plant's d
    is not connected and the loop has no output d (nor yr)."""
    b = s.blocks
    connections = ([["plant.u", "controller.u"], ["controller.x[0]", "plant.x[0]"],
                    ["controller.x[1]", "plant.x[1]"],
                    ["controller.alpha_hat", "adaptation.alpha_hat"],
                    ["adaptation.phi_s_norm", "controller.phi_s_norm"]]
                   + [[f"controller.yr[{k}]", f"reference.yr[{k}]"] for k in range(3)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")      # plant.d and controller.s left unconnected
        return ct.interconnect([b["plant"], b["reference"], b["controller"], b["adaptation"]],
                               connections=connections, inplist=[],
                               outlist=["plant.x[0]", "plant.x[1]", "plant.u"],
                               outputs=["x[0]", "x[1]", "u"], name="hand")


def test_a_loop_without_disturbance_is_checked_with_d_zero():
    """Refused before ("the response has no output 'd'"); now d = 0, the plant's
    input not being connected, and yr what the controller receives: the same
    certificates as the loop with closed_loop's zero disturbance, on the same run."""
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    hand = _without_disturbance(s)
    zero = ah.closed_loop(**dict(s.blocks, disturbance=None))
    assert hand.state_labels == zero.state_labels
    r = ah.simulate(zero, np.linspace(0.0, 2.0, 401),
                    ah.initial_state(zero, {"plant": [0.05, 0.0]}))
    rep = check(hand, r, rho=0.3, Q=2 * np.eye(2))
    ref = check(zero, r, rho=0.3, Q=2 * np.eye(2))
    dist = rep.hypotheses["disturbance d"]
    assert dist.holds and "not connected" in dist.reason
    assert all(h.holds for h in rep.hypotheses.values())
    for label, cert in ref.items():
        np.testing.assert_array_equal(rep[label].margin, cert.margin)
        assert cert.outside == rep[label].outside == ""


def test_a_disturbance_fed_by_the_loop_is_not_exogenous():
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    b = s.blocks
    coupling = ct.ss([], [], [], [[0.5, 0.0]], inputs=["a", "b"], outputs=["w"],
                     name="coupling")
    connections = ([["plant.u", "controller.u"], ["controller.x[0]", "plant.x[0]"],
                    ["controller.x[1]", "plant.x[1]"], ["plant.d", "coupling.w"],
                    ["coupling.a", "plant.x[0]"], ["coupling.b", "plant.x[1]"],
                    ["controller.alpha_hat", "adaptation.alpha_hat"],
                    ["adaptation.phi_s_norm", "controller.phi_s_norm"]]
                   + [[f"controller.yr[{k}]", f"reference.yr[{k}]"] for k in range(3)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        loop = ct.interconnect([b["plant"], b["reference"], b["controller"], b["adaptation"],
                                coupling], connections=connections, inplist=[],
                               outlist=["plant.x[0]", "plant.x[1]"], outputs=["x[0]", "x[1]"],
                               name="coupled")
    r = ah.simulate(loop, np.linspace(0.0, 1.0, 201),
                    ah.initial_state(loop, {"plant": [0.05, 0.0]}))
    rep = check(loop, r, rho=0.3, Q=2 * np.eye(2))
    dist = rep.hypotheses["disturbance d"]
    assert not dist.holds and dist.found == "plant.d <- coupling.w"
    assert "not an exogenous disturbance" in dist.reason
    _outside_everywhere(rep, "disturbance d")
    # d is what the plant received, 0.5 x1 (the response does not record it)
    np.testing.assert_allclose(rep.signals["d"], 0.5 * np.asarray(r.states)[0], rtol=1e-12)


def test_a_robustified_adaptation_law_is_outside_the_printed_law():
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    leak = ah.closed_loop(**dict(s.blocks, adaptation=ah.adaptation_law(0.5, leakage=0.1)))
    r = ah.simulate(leak, 2.0, ah.initial_state(leak, {"plant": [0.05, 0.0]}))
    rep = check(leak, r, rho=0.3)
    law = rep.hypotheses["adaptation law"]
    assert not law.holds and law.found == "leakage 0.1"
    _outside_everywhere(rep, "adaptation law")
    high = ah.closed_loop(**dict(s.blocks, adaptation=ah.adaptation_law(0.5, alpha_max=100.0)))
    rep = check(high, ah.simulate(high, 2.0, ah.initial_state(high, {"plant": [0.05, 0.0]})),
                rho=0.3)
    assert rep.hypotheses["adaptation law"].holds and rep.outside == ""


def test_a_sampled_loop_is_refused_as_outside_the_continuous_time_theorems():
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    loop = ah.sampled_closed_loop(**s.blocks, dt=1e-3)
    r = ah.simulate(loop, 0.01, ah.initial_state(loop, {"sampled_plant": [0.05, 0.0]}))
    with pytest.raises(ValueError, match="discrete-time loop .* continuous-time"):
        check(loop, r)


def test_theta_is_never_chosen_by_the_scenarios_name():
    """A scenario named 'cart_pendulum...' whose plant has other masses and whose
    design carries no theta: alpha from the plant's own theta, not paper_theta."""
    import dataclasses

    s = ah.paper.cart_pendulum_scenario(1, 0.3, pole_mass_scale=0.5)
    bare = dataclasses.replace(s, design={k: v for k, v in s.design.items() if k != "theta"})
    assert bare.name.startswith("cart_pendulum")
    r = bare.simulate(2.0)
    rep = check(bare, r)
    assert "plant's theta" in rep.alpha_source
    tt = np.linspace(0.0, 2.0, 8001)
    mp = 0.5 * ah.paper_pole_mass(tt)
    assert rep.alpha == pytest.approx((mp / (ah.paper_cart_mass(tt) + mp)).max(), rel=1e-5)
    assert paper_theta(bare.name)(tt)[0].max() - rep.alpha > 0.1     # the paper's masses
