"""The design assistant: the sliding surface, the reference's bandwidth, the report
of any design, and autodesign's verified designs.

The full criterion on every gallery task (the assistant's late error within 1.25
times the hand design's, given u_max = the hand design's peak |u|) is
``python benchmarks/bench_autodesign.py``; here it is checked on the
mass-spring-damper (about a second), the rest at reduced grids.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf import design
from adaptive_hinf._compiled import numba_available

needs_numba = pytest.mark.skipif(not numba_available(),
                                 reason="numba (the fast extra) is not installed: the "
                                 "assistant's searches would take minutes")


# --- the sliding surface -------------------------------------------------------------

def test_sliding_surface_roots_are_those_of_the_last_row():
    # s = 2 e + 6 e': root -1/3 (the paper's cart P)
    np.testing.assert_allclose(design.sliding_surface_roots([[20.0, 2.0], [2.0, 6.0]]),
                               [-1.0 / 3.0], rtol=1e-14)
    rng = np.random.default_rng(3)
    for n in (3, 4):
        M = rng.normal(size=(n, n))
        P = M @ M.T + n * np.eye(n)
        roots = design.sliding_surface_roots(P)
        p = P[-1]
        # p_0 + p_1 z + ... + p_{n-1} z^{n-1} vanishes at each root (Horner, by hand)
        for z in roots:
            value = 0.0
            for c in p[::-1]:
                value = value * z + c
            assert abs(value) <= 1e-10 * np.abs(p).sum() * max(1.0, abs(z)) ** (n - 1)
        assert np.all(np.diff(np.abs(np.real(roots))) >= 0)      # slowest first


# --- the reference's bandwidth -------------------------------------------------------

@pytest.mark.parametrize("amplitude, w", [(0.5, 3.0), (2.0, 0.25)])
def test_the_bandwidth_of_a_sinusoid_is_its_frequency(amplitude, w):
    # yr'' = -w^2 yr sample by sample: the fit is exact to rounding, on 1.6 periods too
    got = ah.assistant.reference_bandwidth(ah.sinusoid_reference(amplitude, w, 2), T=40.0)
    assert got == pytest.approx(w, rel=1e-9)


# --- the report of a given design ----------------------------------------------------

def test_the_report_flags_the_mass_spring_dampers_q_i_design():
    """The hand study: Q = I leaves 88 % of the amplitude; Q = 10 I 1.3 %."""
    weak = ah.design.design_report(ah.gallery.mass_spring_damper_task(Q=1.0))
    assert any("below a tenth of delta1" in n for n in weak.notes)
    good = ah.design.design_report(ah.gallery.mass_spring_damper_task())
    assert good.notes == []


def test_the_report_flags_the_flexible_joints_slow_root():
    """Q = I puts the slowest root at 0.36 1/s (late error 7.5 %); the tuned
    Q = diag(27, 9, 3, 1) at 1.1 1/s (0.31 %)."""
    slow = ah.design.design_report(ah.gallery.flexible_joint_task(Q=1.0))
    assert slow.slow_root and any("slowest sliding-surface root, 0.356" in n
                                  for n in slow.notes)
    tuned = ah.design.design_report(ah.gallery.flexible_joint_task())
    assert not tuned.slow_root and tuned.notes == []


def test_the_reports_numbers_against_independent_calculations():
    s = ah.paper.scenario("cart_pendulum_case1_rho0.3")
    rep = ah.design.design_report(s)
    P = s.design["P"]
    # the root of 2 e + 6 e' = 0 and s(0) = B^T P E(0), E(0) = X(0) - (yr(0), yr'(0))
    np.testing.assert_allclose(rep.roots, np.roots(P[-1][::-1]), rtol=1e-14)
    yr0 = np.array([0.0, 0.12 * math.pi / 3])          # yr = 0.12 sin(pi t / 3)
    E0 = np.array([0.05, 0.0]) - yr0
    assert rep.s0 == pytest.approx(P[-1] @ E0, rel=1e-12)
    # (11) on [0, 20]: I0 + rho^2 int (2 sin 5t)^2 dt, the integral in closed form
    T, rho = 20.0, 0.3
    d2 = 4.0 * (T / 2 - math.sin(10 * T) / 20)
    I0 = 2 * (0.5 * E0 @ P @ E0 + 0.5 / 0.1 + 0.5 / 0.1)
    assert rep.bound_11 == pytest.approx(I0 + rho ** 2 * d2, rel=1e-5)   # trapezoid, 2001 pts
    # the control at t = 0 is the controller's own output
    c = s.blocks["controller"]
    u0 = c.output(0.0, [], [0.05, 0.0, *yr0, 0.0, 0.0])[0]
    assert rep.u0 == pytest.approx(u0, rel=1e-12)


# --- autodesign ------------------------------------------------------------------------

def _task(name):
    task = ah.gallery.scenario(name)
    b = task.blocks
    n = b["controller"].order
    return task, dict(plant=b["plant"], bounds=task.design["bounds"],
                      reference=b["reference"]), dict(disturbance=b["disturbance"],
                                                      x0=task.initial_state[:n])


@needs_numba
def test_autodesign_meets_the_hand_designs_late_error_on_the_mass_spring_damper():
    task, args, kw = _task("mass_spring_damper")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        hand = task.metrics(task.simulate(integrator="compiled"))
    d = ah.design.autodesign(**args, **kw, u_max=hand["max_abs_u"])
    assert d.report.effort_met and d.report.peak_u <= hand["max_abs_u"]
    assert d.report.late_error <= 1.25 * hand["max_abs_error_last_5s"]
    # what it returns is what it verified: simulated again (here on odeint) it
    # gives the same numbers within the two integrators' tolerances
    m = d.scenario.metrics(d.scenario.simulate())
    assert m["max_abs_error_last_5s"] == pytest.approx(d.report.late_error, rel=0.05)
    assert m["max_abs_u"] == pytest.approx(d.report.peak_u, rel=1e-3)


@needs_numba
def test_autodesign_returns_a_design_satisfying_6_with_its_margin():
    _, args, kw = _task("duffing_holmes")
    d = ah.design.autodesign(**args, **kw, T=10.0, pole_scales=(2.0, 4.0), q_scales=(10.0,))
    A = design.closed_loop_matrix(d.K)
    _, B = design.companion(2)
    check = design.check_riccati_inequality(d.P, A, B, d.Q, d.rho, d.r)
    lmin = np.linalg.eigvalsh(d.Q).min()
    # A^T P + P A + Q + c P B B^T P = -MARGIN Q: its largest eigenvalue at most
    # -MARGIN lambda_min(Q) (to rounding)
    assert check.holds and check.max_eigenvalue <= -0.99 * ah.assistant.MARGIN * lmin
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A).real), np.sort(d.poles))
    assert d.report.margin == pytest.approx(check.margin)


@needs_numba
def test_autodesign_is_deterministic():
    _, args, kw = _task("van_der_pol")
    small = dict(T=10.0, pole_scales=(2.0,), q_scales=(10.0, 100.0))
    a = ah.design.autodesign(**args, **kw, **small)
    b = ah.design.autodesign(**args, **kw, **small)
    np.testing.assert_array_equal(a.P, b.P)
    np.testing.assert_array_equal(a.K, b.K)
    assert a.gamma == b.gamma and a.report.late_error == b.report.late_error


@needs_numba
def test_theorem_2_on_the_gyros():
    task, args, kw = _task("chaotic_gyro")
    d = ah.design.autodesign(**args, **kw, theorem=2, T=10.0, pole_scales=(1.0,),
                             q_scales=(1.0, 10.0))
    assert d.theorem == 2 and d.rho is None and d.r is None
    assert d.controller.theorem == 2
    assert math.isnan(d.report.bound_11)


@needs_numba
def test_an_effort_limit_that_cannot_be_met_binds_and_says_what_it_would_take():
    _, args, kw = _task("mass_spring_damper")
    d = ah.design.autodesign(**args, **kw, u_max=0.01, T=10.0, pole_scales=(1.0, 2.0),
                             q_scales=(1.0, 10.0))
    assert not d.report.effort_met and d.report.binding == "effort"
    assert "a larger u_max" in d.report.advice


@needs_numba
def test_a_target_that_cannot_be_met_binds_and_says_what_it_would_take():
    _, args, kw = _task("mass_spring_damper")
    d = ah.design.autodesign(**args, **kw, target=1e-12, T=10.0, pole_scales=(1.0,),
                             q_scales=(1.0,))
    assert not d.report.target_met and d.report.binding == "target"
    assert "a slower reference" in d.report.advice
    assert "NOT met" in str(d.report)


@needs_numba
def test_a_sample_period_restricts_the_designs():
    _, args, kw = _task("mass_spring_damper")
    d = ah.design.autodesign(**args, **kw, dt=0.05, T=10.0)
    assert d.report.sample_period >= 0.05
    free = ah.design.autodesign(**args, **kw, T=10.0, dt=None)
    assert free.report.sample_period < 0.05       # the free search goes faster
    default = ah.design.autodesign(**args, **kw, T=10.0)
    assert default.report.sample_period >= ah.assistant.DEFAULT_SAMPLE_PERIOD


# --- bad input ---------------------------------------------------------------------------

@pytest.mark.parametrize("change, words", [
    ({"u_max": 0.0}, "u_max"),
    ({"u_max": -1.0}, "u_max"),
    ({"target": 0.0}, "target"),
    ({"T": 4.0}, "T must be longer than 5 s"),
    ({"theorem": 3}, "theorem must be 1 or 2"),
    ({"x0": [0.0]}, "x0 must be the plant's 2"),
    ({"dt": 0.0}, "dt"),
    ({"plant": None}, "plant must be a ControlAffinePlant"),
    ({"bounds": None}, "bounds must be an UncertaintyBounds"),
    ({"reference": ah.sinusoid_reference(0.2, 1.0, 1)}, "reference has 2 outputs"),
    ({"disturbance": ah.sinusoid_reference(0.2, 1.0, 2)}, "disturbance must be"),
])
def test_bad_input_is_refused_by_name(change, words):
    _, args, kw = _task("mass_spring_damper")
    merged = {**args, **kw, **change}
    with pytest.raises(ValueError, match=words):
        ah.design.autodesign(**merged)


def test_the_report_refuses_a_loop_without_a_theorem_controller():
    s = ah.comparison.comparison_scenario("cart_pendulum", "sliding_mode")
    with pytest.raises(ValueError, match="hinf_controller or adaptive_controller"):
        ah.design.design_report(s)


@needs_numba
def test_a_small_monte_carlo_of_the_chosen_design_is_reported():
    """Seeded: two calls give the same records; the report says what was drawn."""
    _, args, kw = _task("mass_spring_damper")
    small = dict(T=10.0, pole_scales=(2.0,), q_scales=(10.0,), monte_carlo_runs=6, seed=5)
    a = ah.design.autodesign(**args, **kw, **small)
    b = ah.design.autodesign(**args, **kw, **small)
    rb = a.report.robustness
    assert rb == b.report.robustness
    assert rb["runs"] == 6 and rb["failed"] == 0
    assert 0 < rb["worst_late_error"] < 1.0            # a finite error of every run
    # half the largest deviation of yr = 0.2 sin t from its mean on [0, 10]; d = 0.5 sin 3t
    yr = 0.2 * np.sin(np.linspace(0.0, 10.0, 401))
    assert rb["state_spread"] == pytest.approx(0.5 * np.max(np.abs(yr - yr.mean())), rel=1e-9)
    assert rb["amplitude_max"] == pytest.approx(1.0)
    assert "Monte-Carlo: 6 runs, 0 failed" in str(a.report)
    with pytest.raises(ValueError, match="monte_carlo_runs"):
        ah.design.autodesign(**args, **kw, T=10.0, monte_carlo_runs=-1)


# --- the construction-time hints (DesignHintWarning) ----------------------------

def test_no_hint_on_the_papers_and_the_gallerys_loops():
    """The hints are calibrated not to fire on the loops that work (the paper's
    printed Genesio-Tesi P, which does not, is built with its warnings off)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", ah.DesignHintWarning)
        for name in ah.paper.SCENARIOS:
            ah.paper.scenario(name)
        for name in ah.gallery.SCENARIOS:
            ah.gallery.scenario(name)


def test_the_q_i_mass_spring_damper_is_hinted_when_built():
    """s(0) = B^T P E(0) computed here from P's last row and the initial
    error (x0 against yr(0) = 0 of the sine reference), against the message."""
    with pytest.warns(ah.DesignHintWarning, match=r"\|s\(0\)\| = (\S+) is below 0.1 x "
                      r"delta1 = 0.5") as caught:
        sc = ah.gallery.mass_spring_damper_task(Q=1.0)
    P = sc.blocks["controller"].P
    yr0 = np.asarray(sc.blocks["reference"].output(0.0, np.zeros(
        sc.blocks["reference"].nstates), []), float)
    s0 = float(P[-1] @ (sc.initial_state[:2] - yr0[:2]))
    shown = float(str(caught[0].message).split("= ")[1].split(" ")[0])
    assert shown == pytest.approx(abs(s0), rel=5e-3)      # printed to 3 digits
    assert abs(s0) < 0.1 * 0.5


def test_a_sliding_surface_root_that_does_not_decay_is_hinted():
    """P's last row [-2, 6]: 6 e' - 2 e = 0 has the root +1/3 (by hand)."""
    bounds = ah.cart_pendulum_bounds()
    with pytest.warns(ah.DesignHintWarning, match=r"root 0.3333 1/s, which does not decay"):
        ah.hinf_controller(bounds, K=[2, 2], P=[[20.0, -2.0], [-2.0, 6.0]], r=0.09,
                           validate=False)
    with pytest.warns(ah.DesignHintWarning, match=r"root -?0\+1.414j 1/s"):   # 5 z^2 + 10
        ah.adaptive_controller(ah.genesio_tesi_bounds(), K=[1, 3, 3],
                               P=ah.paper.GENESIO_TESI_PRINTED_P, validate=False)
    with warnings.catch_warnings():     # the printed cart P: root -1/3, no hint
        warnings.simplefilter("error", ah.DesignHintWarning)
        ah.hinf_controller(bounds, K=[2, 2], P=ah.paper.CART_P, r=0.09)


def test_sweeps_and_the_search_do_not_repeat_the_hint():
    """Built once, the scenario is hinted; the runs of a sweep (and the
    assistant's candidates) are not, and their records carry no hint."""
    with pytest.warns(ah.DesignHintWarning):
        sc = ah.gallery.mass_spring_damper_task(Q=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ah.DesignHintWarning)
        res = ah.sweep.monte_carlo(sc, 2, seed=0, T=0.5, progress=False,
                                   perturb={"x0": ah.sweep.Uniform([0.0, 0.0], [0.01, 0.0])})
    assert all("delta1" not in rec["warnings"] for rec in res.records)


def test_design_from_refuses_a_theorem_it_does_not_know():
    task = ah.gallery.scenario("mass_spring_damper")
    b = task.blocks
    with pytest.raises(ValueError, match=r"theorem must be 1 or 2, got 3"):
        ah.assistant.design_from(b["plant"], task.design["bounds"], b["reference"],
                                 poles=[-2.0, -3.0], Q=[10.0, 10.0], theorem=3)


def test_autodesign_refuses_bad_monte_carlo_runs_before_searching():
    """Refused at once (no candidate simulated: the search would take seconds)."""
    task = ah.gallery.scenario("mass_spring_damper")
    b = task.blocks
    with pytest.raises(ValueError, match=r"monte_carlo_runs must be an integer >= 0"):
        ah.design.autodesign(b["plant"], task.design["bounds"], b["reference"],
                             monte_carlo_runs=-1, pole_scales=(1.0,), q_scales=(1.0,))
