"""The paper's scenarios (Sect. 4): their configuration, and the qualitative
claims of the simulations.

Measured values quoted below come from

    python -c "import adaptive_hinf as ah; s = ah.paper.cart_pendulum_scenario(1, 0.3); \
               print(s.metrics(s.simulate()))"

(and the same for the other scenarios), i.e. the default solver (LSODA,
rtol 1e-6, atol 1e-9, 2001 samples), control 0.10.2, scipy 1.17.1.  The
Genesio-Tesi numbers did not change (to 5 digits) with LSODA at rtol 1e-8
and 1e-10 or Radau at rtol 1e-8.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import adaptive_hinf as ah

from paper_values import CART_P, GT_PRINTED_P, output, window_max_abs

# --- scenario construction ---------------------------------------------------

class TestCartScenario:
    @pytest.mark.parametrize("case", [0, 3, True, "1"])
    def test_rejects_case(self, case):
        with pytest.raises(ValueError):
            ah.paper.cart_pendulum_scenario(case=case)

    @pytest.mark.parametrize("rho", [0.0, -0.3, float("nan"), "abc"])
    def test_rejects_rho(self, rho):
        with pytest.raises(ValueError):
            ah.paper.cart_pendulum_scenario(case=1, rho=rho)

    @pytest.mark.parametrize("case, rho", [(1, 1.0), (1, 0.3), (2, 1.0), (2, 0.3)])
    def test_paper_design_values(self, case, rho):
        s = ah.paper.cart_pendulum_scenario(case=case, rho=rho)
        d = s.design
        np.testing.assert_array_equal(d["K"], [2.0, 2.0])
        np.testing.assert_array_equal(d["P"], CART_P)
        np.testing.assert_array_equal(d["Q"], 2 * np.eye(2))
        assert d["r"] == pytest.approx(rho ** 2)          # r = rho^2 (Sect. 4.1)
        assert d["gamma"] == 0.5
        assert d["check"].holds
        assert s.T == 20.0
        assert s.error_components == (0,)
        np.testing.assert_array_equal(s.initial_state, [0.05, 0.0, 0.0])
        p = s.system.params
        assert p["disturbance.decay"] == (0.0 if case == 1 else 0.5)
        assert p["controller.r"] == pytest.approx(rho ** 2)
        assert p["controller.delta1"] == p["controller.delta2"] == 0.5
        assert p["controller.sigma1"] == p["controller.sigma2"] == 0.1

    def test_small_rho_builds_with_r_equal_rho_squared(self):
        # r = rho^2 makes (6) the Lyapunov inequality, which the paper's P meets for any rho
        assert ah.paper.cart_pendulum_scenario(case=1, rho=0.1).design["check"].holds


class TestGenesioTesiScenario:
    def test_printed_P_refused(self):
        with pytest.raises(ValueError, match="symmetric"):
            ah.paper.genesio_tesi_scenario(P="paper")

    def test_printed_P_with_validate_false_warns_and_builds(self):
        with pytest.warns(UserWarning, match="symmetric"):
            s = ah.paper.genesio_tesi_scenario(P="paper", validate=False)
        np.testing.assert_array_equal(s.design["P"], GT_PRINTED_P)
        assert not s.design["check"].holds
        assert s.system.nstates == 7
        # the controller uses the printed P's last row, [10, 0, 5], as B^T P
        np.testing.assert_array_equal(s.blocks["controller"].P[-1], [10.0, 0.0, 5.0])

    def test_default_design(self):
        s = ah.paper.genesio_tesi_scenario()
        A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-2.0, -2.0, -2.0]])
        P = s.design["P"]
        np.testing.assert_allclose(A.T @ P + P @ A, -np.eye(3), atol=1e-10)
        assert s.design["check"].holds
        np.testing.assert_array_equal(s.initial_state, [-2, 2, -2, 0, -1, 1, 0])
        assert s.T == 60.0
        p = s.system.params
        assert p["adaptation.gamma"] == 0.2
        assert p["controller.delta1"] == p["controller.delta2"] == 2.0
        assert p["disturbance.amplitude"] == 0.5 and p["disturbance.frequency"] == 2.0
        assert "controller.r" not in p

    @pytest.mark.parametrize("P", ["nope", np.eye(2)])
    def test_rejects_bad_P(self, P):
        with pytest.raises(ValueError):
            ah.paper.genesio_tesi_scenario(P=P)


def test_scenario_registry():
    assert set(ah.paper.SCENARIOS) == {
        "cart_pendulum_case1_rho1", "cart_pendulum_case1_rho0.3",
        "cart_pendulum_case2_rho1", "cart_pendulum_case2_rho0.3",
        "genesio_tesi", "genesio_tesi_paper_P"}
    with warnings.catch_warnings():
        warnings.simplefilter("error")      # the registry builds the paper-P one silently
        s = ah.paper.scenario("genesio_tesi_paper_P")
    assert not s.design["check"].holds
    assert ah.paper.scenario("cart_pendulum_case2_rho0.3").design["r"] == pytest.approx(0.09)
    with pytest.raises(ValueError):
        ah.paper.scenario("nope")


# --- metrics are what they say -------------------------------------------------

@pytest.mark.parametrize("fixture", ["cart_case1_rho03", "genesio_tesi_run"])
def test_metrics_consistent_with_response(fixture, request):
    s, resp = request.getfixturevalue(fixture)
    m = s.metrics(resp)
    for key in ("T", "max_abs_error_last_5s", "rms_error", "alpha_hat_final",
                "max_abs_u", "rhs_evaluations", "wall_time_s"):
        assert key in m
    t = resp.time
    n = len(s.error_components)
    E = np.array([output(resp, f"x[{i}]") - output(resp, f"yr[{i}]")
                  for i in s.error_components])
    assert E.shape == (n, t.size)
    assert m["T"] == pytest.approx(s.T)
    assert m["rms_error"] == pytest.approx(np.sqrt(np.mean(np.sum(E ** 2, axis=0))),
                                           rel=1e-12)
    assert m["max_abs_error_last_5s"] == pytest.approx(
        np.abs(E[:, t >= s.T - 5.0]).max(), rel=1e-12)
    assert m["alpha_hat_final"] == pytest.approx(resp.states[-1, -1], rel=1e-12)
    assert m["max_abs_u"] == pytest.approx(np.abs(output(resp, "u")).max(), rel=1e-12)
    assert m["rhs_evaluations"] == resp.rhs_evaluations > 0
    # tracking_error agrees
    np.testing.assert_allclose(ah.tracking_error(resp, s.error_components), E, atol=0)


@pytest.mark.parametrize("fixture", ["cart_case1_rho1", "cart_case1_rho03",
                                     "cart_case2_rho03", "genesio_tesi_run"])
def test_alpha_hat_nondecreasing(fixture, request):
    # (10)/(20): alpha_hat' = gamma ||...|| >= 0
    _, resp = request.getfixturevalue(fixture)
    a = output(resp, "alpha_hat")
    assert a[0] == 0.0
    # up to the solver's local error (rtol 1e-6): measured a dip of -1.2e-7 on
    # alpha_hat = 5.8 at t = 52.7 s in the Genesio-Tesi run, none at rtol 1e-9
    assert np.all(np.diff(a) >= -1e-6 * np.maximum(1.0, np.abs(a[1:])))
    assert a[-1] > 0.5          # measured 1.10-1.34 (cart), 5.82 (Genesio-Tesi)


# --- Sect. 4.1, Case 1: bounded disturbance 2 sin 5t ------------------------

def test_case1_tracks_for_both_rho(cart_case1_rho1, cart_case1_rho03):
    # Fig. 1: x1 tracks 0.12 sin(pi t/3) for both attenuation levels.
    # Measured max |e| over [15, 20]: 0.00809 (rho = 1), 0.00251 (rho = 0.3),
    # against a reference amplitude of 0.12 and an initial error of 0.05.
    for s, resp in (cart_case1_rho1, cart_case1_rho03):
        assert s.metrics(resp)["max_abs_error_last_5s"] < 0.02
        # bounded control: measured max |u| 3.65 and 3.75
        assert s.metrics(resp)["max_abs_u"] < 10.0


def test_case1_lower_rho_attenuates_better(cart_case1_rho1, cart_case1_rho03):
    # Sect. 4.1: "choosing a lower level of attenuation can more effectively
    # override the effect of external disturbances".  Measured late errors
    # 0.002511 (rho = 0.3) and 0.008086 (rho = 1): ratio 0.31; asserted < 0.6.
    s1, r1 = cart_case1_rho1
    s3, r3 = cart_case1_rho03
    late1 = s1.metrics(r1)["max_abs_error_last_5s"]
    late3 = s3.metrics(r3)["max_abs_error_last_5s"]
    assert late3 < 0.6 * late1
    # and over the whole run (rms 0.01913 vs 0.02305)
    assert s3.metrics(r3)["rms_error"] < s1.metrics(r1)["rms_error"]


# --- Sect. 4.1, Case 2: bounded, square-integrable disturbance ---------------

def test_case2_error_converges(cart_case2_rho03):
    # "the tracking error converges to zero".  Measured max |e| over
    # [0,5], [5,10], [10,15], [15,20]: 0.0541, 0.0124, 0.00274, 0.00162.
    s, resp = cart_case2_rho03
    t = resp.time
    e = output(resp, "x[0]") - output(resp, "yr[0]")
    windows = [window_max_abs(t, e, a, a + 5.0) for a in (0.0, 5.0, 10.0, 15.0)]
    assert all(later < earlier for earlier, later in zip(windows, windows[1:], strict=False))
    assert windows[-1] < 0.1 * windows[0]        # measured ratio 0.030
    assert windows[-1] < 0.005                   # measured 0.00162


def test_case2_disturbance_decays_in_response(cart_case2_rho03):
    _, resp = cart_case2_rho03
    t = resp.time
    np.testing.assert_allclose(output(resp, "d"), 2 * np.exp(-0.5 * t) * np.sin(5 * t),
                               atol=1e-12)


# --- Sect. 4.2: Genesio-Tesi synchronisation ----------------------------------

def test_genesio_tesi_synchronises(genesio_tesi_run):
    # ||E(0)|| = ||[-2, 2, -2] - [0, -1, 1]|| = ||[-2, 3, -3]|| = sqrt(22) = 4.690
    # Measured (see the module docstring): max_abs_error_last_5s = 0.0337,
    # rms_error = 0.922.  Threshold 0.1 (about 3x the measured value, 2% of ||E(0)||).
    # Note: the error is not monotone; it falls to 0.0042 on [30, 35] s, then a
    # burst to 1.32 on [35, 40] s (present at every tolerance tried), and decays again.
    s, resp = genesio_tesi_run
    E = ah.tracking_error(resp)
    assert np.linalg.norm(E[:, 0]) == pytest.approx(math.sqrt(22.0), rel=1e-12)
    m = s.metrics(resp)
    assert m["max_abs_error_last_5s"] < 0.1
    assert m["max_abs_error_last_5s"] < 0.03 * np.linalg.norm(E[:, 0])
    t = resp.time
    # the error shrinks from the first 5 s (measured 3.48) to the last 5 s
    assert window_max_abs(t, E, 55.0, 60.0) < 0.02 * window_max_abs(t, E, 0.0, 5.0)


def test_genesio_tesi_drive_is_the_reference(genesio_tesi_run):
    # yr[3] = x3' of the drive (28) with a = 6, b = 2.92, c = 1.2
    _, resp = genesio_tesi_run
    x1, x2, x3 = (output(resp, f"yr[{k}]") for k in range(3))
    np.testing.assert_allclose(output(resp, "yr[3]"),
                               -6 * x1 - 2.92 * x2 - 1.2 * x3 + x1 ** 2, atol=1e-10)
    np.testing.assert_allclose(output(resp, "d"), 0.5 * np.sin(2 * resp.time), atol=1e-12)
    # the drive stays chaotic-sized rather than collapsing: x1 spans several units
    assert np.ptp(x1) > 3.0


def test_scenarios_rebuild_from_their_recipe():
    """A scenario's recipe is plain picklable data that rebuilds the same loop."""
    import pickle
    import warnings

    for name in ah.paper.SCENARIOS:
        s = ah.paper.scenario(name)
        assert pickle.loads(pickle.dumps(s.recipe)) == s.recipe
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            again = s.rebuild()
        assert again.name == s.name
        np.testing.assert_array_equal(again.initial_state, s.initial_state)
        np.testing.assert_array_equal(again.design["P"], s.design["P"])
    assert ah.paper.cart_pendulum_scenario(1, 1.0).rebuild(rho=0.3).design["r"] == 0.09
    with pytest.raises(ValueError, match="no recipe"):
        ah.scenario.Scenario("x", None, np.zeros(1), 1.0, (0,), {}).rebuild()
