"""Certificates of the baseline controllers (adaptive_hinf.certificates.check
on loops with a controller of adaptive_hinf.baselines).

Each certificate is shown both ways: the corrected one (with the terms the
run's violations add) holds along the comparison's runs; the textbook one
fails where its assumption is violated and holds where it is met; and a
deliberately wrong input (theta, rho, the disturbance bound) makes one fail.
The quantities are checked against expressions written here from the
formulas (the cart-pendulum (26) and its regressor, the error dynamics).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

import adaptive_hinf as ah
from adaptive_hinf import baselines as bl
from adaptive_hinf import comparison as cmp
from adaptive_hinf.certificates import check

from paper_values import output

T = 5.0
ELL, G0 = 0.3, 9.8            # the cart-pendulum's half-length and gravity (Sect. 4.1)
P_LAST = np.array([2.0, 6.0])  # last row of the theorems' P = [[20, 2], [2, 6]]


def _run(plant, controller, **kwargs):
    s = cmp.comparison_scenario(plant, controller, **kwargs)
    return s, s.simulate(T=T)


@pytest.fixture(scope="module")
def cart_ce():
    return _run("cart_pendulum", "certainty_equivalence")


@pytest.fixture(scope="module")
def cart_hinf():
    return _run("cart_pendulum", "linear_hinf", gain=0.1)     # rho = 0.1


def _constant_mass_loop(controller):
    """The cart with constant masses m_c = 1, m_p = 0.3 (the nominal model of
    the comparison) and d = 0: the textbooks' own case."""
    b = cmp.comparison_scenario("cart_pendulum", controller).blocks
    loop = ah.closed_loop(ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3), b["reference"],
                          b["controller"], bl.frozen_adaptation(), ah.zero_disturbance())
    x0 = {"plant": [0.05, 0.0]}
    if controller == "certainty_equivalence":
        x0["controller"] = [1.0, 0.1]        # estimates away from the truth [1.3, 0.3]
    return loop, ah.simulate(loop, np.linspace(0.0, T, 10001), ah.initial_state(loop, x0))


def _all_hold(certs):
    return {c.label: c.holds for c in certs.values()}


# --- certainty equivalence -------------------------------------------------------------

def test_ce_cart_corrected_holds_textbook_fails(cart_ce):
    """The paper's time-varying masses and d = 2 sin 5t: the textbook's
    dV/dt <= -kd sigma^2 fails, the corrected one holds (with equality: the
    law makes the identity exact), and the preconditions say why."""
    s, r = cart_ce
    rep = check(s, r)
    assert rep.theorem is None and rep.baseline == "certainty_equivalence"
    assert sorted(rep) == ["Lyapunov decrease", "Lyapunov decrease corrected"]
    assert rep["Lyapunov decrease corrected"].holds
    assert abs(rep["Lyapunov decrease corrected"].worst_margin) < 1e-8
    assert not rep["Lyapunov decrease"].holds
    assert rep["Lyapunov decrease"].worst_margin < -0.1
    pre = rep.preconditions
    assert pre["g > 0"].holds
    assert not pre["theta constant"].holds and not pre["d = 0"].holds


def test_ce_textbook_holds_with_constant_parameters_and_no_disturbance():
    loop, r = _constant_mass_loop("certainty_equivalence")
    rep = check(loop, r)
    assert all(c.holds for c in {**rep.preconditions, **rep}.values()), _all_hold(rep)
    # and V decreases by what kd sigma^2 takes: V(0) - V(T) = kd int sigma^2
    V, sigma = rep.signals["V"], rep.signals["sigma"]
    assert np.all(np.diff(V) <= 1e-12 * (1 + np.abs(V[:-1])))
    kd = cmp.TUNED_GAINS[("cart_pendulum", "certainty_equivalence")]
    lost = kd * cumulative_simpson(sigma ** 2, x=r.time, initial=0.0)
    assert np.allclose(V[0] - V, lost, rtol=1e-3, atol=1e-3 * (V[0] - V[-1]))


def test_ce_textbook_fails_with_constant_parameters_and_a_disturbance():
    s = cmp.comparison_scenario("cart_pendulum", "certainty_equivalence")
    b = s.blocks
    loop = ah.closed_loop(ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3), b["reference"],
                          b["controller"], bl.frozen_adaptation(), b["disturbance"])
    r = ah.simulate(loop, np.linspace(0.0, T, 1001),
                    ah.initial_state(loop, {"plant": [0.05, 0.0], "controller": [1.3, 0.3]}))
    rep = check(loop, r)
    assert rep.preconditions["theta constant"].holds and not rep.preconditions["d = 0"].holds
    assert not rep["Lyapunov decrease"].holds and rep["Lyapunov decrease corrected"].holds


def test_ce_textbook_fails_with_varying_parameters_and_no_disturbance():
    s = cmp.comparison_scenario("cart_pendulum", "certainty_equivalence", omega=5.0)
    loop = ah.closed_loop(**dict(s.blocks, disturbance=ah.zero_disturbance()))
    r = ah.simulate(loop, np.linspace(0.0, T, 1001),
                    ah.initial_state(loop, {"plant": [0.05, 0.0], "controller": [1.3, 0.3]}))
    rep = check(loop, r)
    assert rep.preconditions["d = 0"].holds and not rep.preconditions["theta constant"].holds
    assert not rep["Lyapunov decrease"].holds and rep["Lyapunov decrease corrected"].holds


def test_ce_v_against_the_formula(cart_ce):
    """V = h sigma^2/2 + sum (theta_hat - theta)^2/(2 gamma), with h = 1/g of
    (26) and theta = [m_c + m_p, m_p] written here."""
    s, r = cart_ce
    sg = check(s, r).signals
    t = r.time
    x1, x2 = output(r, "x[0]"), output(r, "x[1]")
    E = np.array([x1 - output(r, "yr[0]"), x2 - output(r, "yr[1]")])
    sigma = P_LAST @ E / 6.0
    mc, mp = 1.0 + 0.1 * np.sin(2.0 * t), ah.paper_pole_mass(t)
    h = (mc + mp) * 4.0 * ELL / (3.0 * np.cos(x1)) - mp * ELL * np.cos(x1)
    th_hat = np.asarray(r.states)[2:4]
    tt = th_hat - np.array([mc + mp, mp])
    V = 0.5 * h * sigma ** 2 + np.sum(tt ** 2, axis=0) / (2.0 * 0.5)
    assert np.allclose(sg["V"], V, rtol=1e-10, atol=1e-14)
    assert np.allclose(sg["theta"], [mc + mp, mp], rtol=1e-14)


def test_ce_vdot_integrates_to_v():
    """dV/dt (the right-hand side and the central differences of h and
    theta) integrates to V: the derivative is V's."""
    s = cmp.comparison_scenario("cart_pendulum", "certainty_equivalence", omega=20.0)
    r = ah.simulate(s.system, np.linspace(0.0, 3.0, 6001), s.initial_state,
                    rtol=1e-10, atol=1e-12)
    sg = check(s, r).signals
    integral = cumulative_simpson(sg["Vdot"], x=sg["t"], initial=0.0)
    assert np.abs(sg["V"][0] + integral - sg["V"]).max() < 1e-6 * np.abs(sg["V"]).max()


def test_ce_wrong_theta_fails(cart_ce):
    """theta frozen at the nominal [1.3, 0.3] while the masses vary: the
    corrected certificate fails by sigma Y (theta_wrong - theta)."""
    s, r = cart_ce
    rep = check(s, r, theta=lambda t: np.array([1.3, 0.3]))
    assert rep.preconditions["theta constant"].holds
    assert not rep["Lyapunov decrease corrected"].holds
    assert rep["Lyapunov decrease corrected"].worst_margin < -1e-3


@pytest.mark.parametrize("variation", ["sinusoid", "random"])
def test_ce_genesio_tesi(variation):
    s = cmp.comparison_scenario("genesio_tesi", "certainty_equivalence", variation=variation,
                               omega=3.0)
    rep = check(s, s.simulate(T=T))
    assert rep["Lyapunov decrease corrected"].holds
    assert not rep["Lyapunov decrease"].holds
    # theta = [a, b, c] of the plant: its f is -theta^T X + x1^2
    X = np.array([1.0, -2.0, 0.5])
    k = 123
    tk = rep.signals["t"][k]
    f = s.blocks["plant"].f(X, tk)
    assert f == pytest.approx(-rep.signals["theta"][:, k] @ X + 1.0, rel=1e-12)


# --- sliding mode ----------------------------------------------------------------------

@pytest.mark.parametrize("plant, layer", [("cart_pendulum", 0.05), ("genesio_tesi", None)])
def test_sliding_mode_holds_with_its_preconditions(plant, layer):
    s, r = _run(plant, "sliding_mode", gain=layer)
    rep = check(s, r)
    assert rep.baseline == "sliding_mode" and rep.alpha == s.blocks["controller"].design["alpha"]
    assert all(c.holds for c in rep.preconditions.values()), _all_hold(rep.preconditions)
    assert all(c.holds for c in rep.values()), _all_hold(rep)
    cert = rep["sliding condition"]
    assert cert.time.size > 0                  # it applies somewhere (outside the layer)
    # sigma sigma' against sigma = s/p_n and sigma' = s'/p_n written here
    sg = rep.signals
    s_out = output(r, "s")
    pn = s.blocks["controller"].design["P"][-1, -1]
    assert np.allclose(sg["sigma"], s_out / pn, rtol=1e-12, atol=1e-15)
    outside = np.abs(s_out) > s.blocks["controller"].params["controller.boundary_layer"]
    assert np.array_equal(cert.time, r.time[outside])


def test_sliding_mode_too_small_disturbance_bound_fails():
    """D = 0.2 against |d| = 2: the sliding condition and the layer fail, the
    corrected condition (with Delta_d) holds."""
    s = cmp.comparison_scenario("cart_pendulum", "sliding_mode", gain=0.05)
    r = s.simulate(T=10.0, params={"controller.disturbance_bound": 0.2})
    rep = check(s, r)
    assert not rep.preconditions["|d| <= D"].holds
    assert rep.preconditions["Assumption 1"].holds and rep.preconditions["Assumption 2"].holds
    assert not rep["sliding condition"].holds and not rep["boundary layer"].holds
    assert rep["sliding condition corrected"].holds
    k = np.argmin(rep["sliding condition"].margin)
    sel = np.nonzero(np.abs(output(r, "s")) > 0.05)[0][k]
    assert rep.signals["Delta_d"][sel] > 0


def test_sliding_mode_theta_precondition():
    s, r = _run("genesio_tesi", "sliding_mode")
    rep = check(s, r, theta=ah.paper_genesio_tesi_theta)
    assert rep.preconditions["||theta|| <= alpha"].holds       # max ||theta|| = 6.731 <= 6.75
    rep = check(s, r, theta=lambda t: 2.0 * ah.paper_genesio_tesi_theta(t))
    assert not rep.preconditions["||theta|| <= alpha"].holds


# --- feedback linearisation and linear H-infinity ---------------------------------------

def _w_by_hand(r, t):
    """w = f + g u + d - f0 - g0 u with (26) written here: the paper's
    masses in f, g and m_c = 1, m_p = 0.3 in the model's."""
    x1, x2 = output(r, "x[0]"), output(r, "x[1]")
    u, d = output(r, "u"), output(r, "d")

    def fg(mc, mp):
        eta = mp / (mc + mp)
        den = ELL * (4.0 / 3.0 - eta * np.cos(x1) ** 2)
        return ((G0 * np.sin(x1) - eta * ELL * x2 ** 2 * np.sin(x1) * np.cos(x1)) / den,
                np.cos(x1) / ((mc + mp) * den))
    f, g = fg(1.0 + 0.1 * np.sin(2.0 * t), ah.paper_pole_mass(t))
    f0, g0 = fg(1.0, 0.3)
    return f + g * u + d - f0 - g0 * u


def test_linear_hinf_corrected_holds_textbook_fails(cart_hinf):
    s, r = cart_hinf
    rep = check(s, r)
    assert sorted(rep) == ["attenuation", "attenuation corrected", "dissipation",
                           "dissipation corrected"]
    assert rep.preconditions["(6)"].holds and not rep.preconditions["nominal model"].holds
    assert rep["dissipation corrected"].holds and rep["attenuation corrected"].holds
    assert not rep["dissipation"].holds
    # w from the formulas, and the ratio the note reports
    w = _w_by_hand(r, r.time)
    assert np.allclose(rep.signals["w"], w, rtol=1e-9, atol=1e-9)
    d = output(r, "d")
    ratio = np.trapezoid(w ** 2, r.time) / np.trapezoid(d ** 2, r.time)
    assert f"int w^2 / int d^2 = {ratio:.4g}" in rep["dissipation corrected"].note


def test_linear_hinf_error_dynamics(cart_hinf):
    """E' = (A - B B^T P/(2r)) E + B w: e2' from the right-hand side equals
    -K^T E - B^T P E/(2r) + w, the dissipation's V-dot is E^T P E'."""
    s, r = cart_hinf
    rep = check(s, r)
    des = s.blocks["controller"].design
    E = rep.signals["E"]
    Edot_2 = (rep.signals["Vdot"] - (des["P"][0] @ E) * E[1]) / (des["P"][1] @ E)
    ok = np.abs(des["P"][1] @ E) > 1e-3
    expect = -des["K"] @ E - (des["P"][1] @ E) / (2 * des["r"]) + rep.signals["w"]
    assert np.allclose(Edot_2[ok], expect[ok], rtol=1e-6, atol=1e-8)


def test_linear_hinf_wrong_rho_fails(cart_hinf):
    s, r = cart_hinf
    rho = s.blocks["controller"].design["rho"]
    rep = check(s, r, rho=0.5 * rho)
    assert not rep.preconditions["(6)"].holds
    assert not rep["dissipation corrected"].holds


@pytest.mark.parametrize("controller", ["feedback_linearizing", "linear_hinf"])
def test_nominal_model_textbook_holds(controller):
    """The plant is the model and d = 0: the textbook certificates hold."""
    loop, r = _constant_mass_loop(controller)
    rep = check(loop, r)
    assert all(c.holds for c in {**rep.preconditions, **rep}.values()), _all_hold(rep)
    assert np.abs(rep.signals["w"]).max() < 1e-12


def test_feedback_linearizing_cart():
    s, r = _run("cart_pendulum", "feedback_linearizing")
    rep = check(s, r)
    assert rep["Lyapunov decrease corrected"].holds and not rep["Lyapunov decrease"].holds
    assert not rep.preconditions["nominal model"].holds
    assert np.allclose(rep.signals["w"], _w_by_hand(r, r.time), rtol=1e-9, atol=1e-9)
    # V = 1/2 E^T P E with A^T P + P A = -I, A = [[0, 1], [-2, -2]]: P by hand
    P = np.array([[1.25, 0.25], [0.25, 0.375]])
    E = rep.signals["E"]
    assert np.allclose(rep.signals["V"], 0.5 * np.einsum("it,ij,jt->t", E, P, E), rtol=1e-12)
    # a wrong record of d breaks the corrected one
    bad = copy.deepcopy(r)
    bad.outputs[list(bad.output_labels).index("d")] *= 0.5
    assert not check(s, bad)["Lyapunov decrease corrected"].holds


def test_reports_print(cart_ce):
    s, r = cart_ce
    text = str(check(s, r))
    assert "Lyapunov decrease corrected: holds" in text and "theta constant: FAILS" in text
    assert math.isnan(check(s, r).alpha)


# --- the theorems in the comparison: the plant's own theta ------------------------------

def test_comparison_theorem_1_is_checked_with_its_plants_alpha():
    """alpha = max eta(t) of the plant the run was built with (omega = 10 rad/s,
    pole mass x 1.5), computed here from the masses' formulas."""
    import math

    s = cmp.comparison_scenario("cart_pendulum", "theorem1", omega=10.0, pole_mass_scale=1.5)
    rep = ah.certificates.check(s, s.simulate(5.0))
    t = np.linspace(0.0, 5.0, 20001)
    mp = 1.5 * (0.15 + (t * t + 2 * t + 0.1) / (t ** 3 + 1.5 * t * t + 3 * t + 1))
    eta = mp / (1.0 + 0.1 * np.sin(10.0 * t) + mp)
    assert rep.alpha == pytest.approx(eta.max(), rel=1e-4)
    assert abs(rep.alpha - ah.certificates.paper_theta("cart_pendulum")(
        np.linspace(0, 5, 2001)).max()) > 0.05          # not the paper's masses
    assert rep["(16) corrected"].holds and rep["(11) corrected"].holds
    assert math.isfinite(rep["(11)"].worst_margin)


def test_paper_scenario_with_other_masses_is_checked_with_them():
    s = ah.paper.cart_pendulum_scenario(1, 0.3, cart_mass_amplitude=0.05,
                                        cart_mass_frequency=0.5, pole_mass_scale=0.8)
    rep = ah.certificates.check(s, s.simulate(4.0))
    t = np.linspace(0.0, 4.0, 20001)
    mp = 0.8 * (0.15 + (t * t + 2 * t + 0.1) / (t ** 3 + 1.5 * t * t + 3 * t + 1))
    assert rep.alpha == pytest.approx((mp / (1.0 + 0.05 * np.sin(0.5 * t) + mp)).max(),
                                      rel=1e-4)
    gt = ah.paper.genesio_tesi_scenario(theta_amplitude=(3.0, 1.0, 0.5))
    theta = gt.design["theta"]
    assert theta(0.7) == pytest.approx([3.0 * math.sin(0.7), 2.0 + math.cos(0.7),
                                        1.2 - 0.5 * math.sin(0.7)], rel=1e-12)


def test_frozen_theorems_are_refused_with_the_reason():
    for plant, ctrl in (("cart_pendulum", "theorem1_frozen"), ("genesio_tesi", "theorem2_frozen")):
        s = cmp.comparison_scenario(plant, ctrl)
        with pytest.raises(ValueError, match="frozen"):
            ah.certificates.check(s, s.simulate(1.0))


def test_theorem_theta_is_the_plants_own():
    """paper.theorem_theta is the plant's attribute theta (what check reads for a loop
    without a scenario); a plant given as f, g has none."""
    msd = ah.mass_spring_damper()
    assert callable(msd.theta) and ah.paper.theorem_theta(msd) is msd.theta
    assert ah.paper.theorem_theta(ah.control_affine_plant(msd.f, msd.g, 2)) is None
    assert ah.paper.theorem_theta(object()) is None


# --- the textbook designs' hypotheses on the loop ------------------------------------------

LAG = 20.0      # rad/s: a first-order actuator the comparison can put before the plant


def test_behind_an_actuator_lag_the_textbook_certificates_are_outside_their_design():
    """linear H-infinity: w = f + g u + d - (f0 + g0 u_c) takes in what the lag does to
    u, so the corrected certificates stay inside (and hold); the textbook's are
    outside.  Certainty equivalence: its identity needs u = the law, all outside."""
    s = cmp.comparison_scenario("cart_pendulum", "linear_hinf", actuator_lag=LAG)
    rep = check(s, s.simulate(T=3.0))
    act = rep.hypotheses["ideal actuator"]
    assert not act.holds and act.found == "controller.u -> lag (1 state) -> plant.u"
    for label in ("dissipation", "attenuation"):
        assert rep[label].outside.startswith("the linear_hinf baseline's textbook design")
        assert rep[label + " corrected"].outside == ""
        assert rep[label + " corrected"].holds, label
    s = cmp.comparison_scenario("cart_pendulum", "certainty_equivalence", actuator_lag=LAG)
    rep = check(s, s.simulate(T=3.0))
    assert not rep.hypotheses["ideal actuator"].holds
    assert all("lag (1 state)" in c.outside for c in rep.values())
    assert not rep["Lyapunov decrease corrected"].holds       # measured: fails behind it
    assert "[outside:" in str(rep["Lyapunov decrease corrected"])


def test_the_comparisons_ideal_loops_meet_the_hypotheses(cart_ce, cart_hinf):
    for s, r in (cart_ce, cart_hinf):
        rep = check(s, r)
        assert all(h.holds for h in rep.hypotheses.values()), rep.hypotheses
        assert rep.outside == "" and all(c.outside == "" for c in rep.values())


def test_the_comparisons_sliding_mode_on_the_cart_saturates_at_first():
    """Measured: behind its tuned limit (TUNED_LIMITS) the cart's sliding-mode law is
    clipped during its first 10 ms only; its certificates hold, but outside the
    textbook design, which takes u unclipped."""
    s = cmp.comparison_scenario("cart_pendulum", "sliding_mode")
    rep = check(s, s.simulate(T=2.0))
    act = rep.hypotheses["ideal actuator"]
    assert not act.holds and act.found == "controller.u -> actuator (static) -> plant.u"
    assert act.reason.split("t in [")[1].startswith("0, 0.01]")
    assert all(c.holds and c.outside for c in rep.values())
