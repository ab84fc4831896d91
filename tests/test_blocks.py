"""Each block alone: signal names, shapes and values against the paper's
formulas, written independently here with numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest

import adaptive_hinf as ah

from paper_values import CART_P, GT_PRINTED_P

RNG_SEED = 20240611


# --- independent versions of the paper's formulas ----------------------

def mc_paper(t):
    """m_c(t) = 1 + 0.1 sin 2t (Sect. 4.1)."""
    return 1.0 + 0.1 * math.sin(2.0 * t)


def mp_paper(t):
    """m_p(t) = 0.15 + (t^2 + 2t + 0.1)/(t^3 + 1.5 t^2 + 3t + 1) (Sect. 4.1)."""
    return 0.15 + (t ** 2 + 2 * t + 0.1) / (t ** 3 + 1.5 * t ** 2 + 3 * t + 1)


def cart_f_g(x1, x2, t, length=0.3, grav=9.8):
    """f and g of (26) written in the form (1)."""
    mc, mp = mc_paper(t), mp_paper(t)
    eta = mp / (mc + mp)
    den = 4.0 / 3.0 - eta * math.cos(x1) ** 2
    f = (grav * math.sin(x1) / (length * den)
         - eta * x2 ** 2 * math.sin(x1) * math.cos(x1) / den)
    g = (math.cos(x1) / (mc + mp)) / (length * den)
    return f, g, eta


def cart_L_phi_b(x1, x2, length=0.3, grav=9.8, m_max=1.1):
    """L, phi of (27) and b(X) = 3 cos x1 / (8 l m_max)."""
    s, c = math.sin(x1), math.cos(x1)
    L = 3 * grav / (4 * length) * abs(s) + 0.75 * x2 ** 2 * abs(s * c)
    phi = 9.0 / 4.0 * abs(s) * c ** 2 * (grav / length + x2 ** 2 * abs(c))
    b = 3 * c / (8 * length * m_max)
    return L, phi, b


def gt_theta(t):
    """theta(t) = [6 sin t, 2(1 + cos t), 1.2 - sin t] (Sect. 4.2)."""
    return np.array([6 * math.sin(t), 2 * (1 + math.cos(t)), 1.2 - math.sin(t)])


# --- plants -------------------------------------------------------------

class TestCartPendulum:
    def test_signals(self):
        plant = ah.cart_pendulum()
        assert plant.input_labels == ["u", "d"]
        assert plant.output_labels == ["x[0]", "x[1]"]
        assert plant.state_labels == ["x[0]", "x[1]"]
        assert plant.name == "plant"
        assert plant.order == 2
        assert (plant.ninputs, plant.noutputs, plant.nstates) == (2, 2, 2)

    def test_g_at_origin_by_hand(self):
        # t = 0: m_c = 1, m_p = 0.15 + 0.1 = 0.25, eta = 0.25/1.25 = 0.2;
        # g = 1 / (1.25 * 0.3 * (4/3 - 0.2)) = 1 / 0.425 = 2.352941...
        plant = ah.cart_pendulum()
        assert plant.g(np.array([0.0, 0.0]), 0.0) == pytest.approx(1 / 0.425, rel=1e-12)
        assert plant.f(np.array([0.0, 0.0]), 0.0) == pytest.approx(0.0, abs=1e-15)

    def test_mass_profiles(self):
        # m_p(0) = 0.15 + 0.1/1 = 0.25; m_c(pi/4) = 1 + 0.1 sin(pi/2) = 1.1
        assert ah.paper_pole_mass(0.0) == pytest.approx(0.25, rel=1e-14)
        assert ah.paper_cart_mass(math.pi / 4) == pytest.approx(1.1, rel=1e-14)
        for t in (0.3, 1.7, 12.0):
            assert ah.paper_pole_mass(t) == pytest.approx(mp_paper(t), rel=1e-13)
            assert ah.paper_cart_mass(t) == pytest.approx(mc_paper(t), rel=1e-13)

    def test_f_g_against_numpy(self):
        plant = ah.cart_pendulum()
        rng = np.random.default_rng(RNG_SEED)
        for _ in range(20):
            x1 = rng.uniform(-1.4, 1.4)
            x2 = rng.uniform(-3.0, 3.0)
            t = rng.uniform(0.0, 20.0)
            f, g, _ = cart_f_g(x1, x2, t)
            X = np.array([x1, x2])
            assert plant.f(X, t) == pytest.approx(f, rel=1e-12, abs=1e-12)
            assert plant.g(X, t) == pytest.approx(g, rel=1e-12)

    def test_dynamics(self):
        plant = ah.cart_pendulum()
        x1, x2, t, u, d = 0.3, -1.2, 2.5, 0.7, -0.4
        f, g, _ = cart_f_g(x1, x2, t)
        dx = plant.dynamics(t, [x1, x2], [u, d])
        assert dx.shape == (2,)
        np.testing.assert_allclose(dx, [x2, f + g * u + d], rtol=1e-12)
        np.testing.assert_allclose(plant.output(t, [x1, x2], [u, d]), [x1, x2])

    def test_constant_masses_and_other_length(self):
        plant = ah.cart_pendulum(length=0.5, cart_mass=2.0, pole_mass=0.5)
        # eta = 0.5/2.5 = 0.2; at x1 = 0: g = 1/(2.5 * 0.5 * (4/3 - 0.2)) = 1/1.41666...
        assert plant.g(np.zeros(2), 7.0) == pytest.approx(1 / (2.5 * 0.5 * (4 / 3 - 0.2)))

    @pytest.mark.parametrize("kw", [{"length": 0.0}, {"length": -1.0},
                                    {"gravity": 0.0}, {"cart_mass": float("nan")}])
    def test_bad_arguments(self, kw):
        with pytest.raises(ValueError):
            ah.cart_pendulum(**kw)


class TestGenesioTesiPlant:
    def test_signals(self):
        plant = ah.genesio_tesi()
        assert plant.input_labels == ["u", "d"]
        assert plant.output_labels == ["x[0]", "x[1]", "x[2]"]
        assert plant.state_labels == ["x[0]", "x[1]", "x[2]"]
        assert plant.order == 3

    def test_f_by_hand(self):
        plant = ah.genesio_tesi()
        # t = 0: a = 0, b = 4, c = 1.2 -> f([1,0,0]) = 1^2 = 1
        assert plant.f(np.array([1.0, 0.0, 0.0]), 0.0) == pytest.approx(1.0)
        # t = pi/2: a = 6, b = 2, c = 0.2 -> f([1,2,3]) = -6 - 4 - 0.6 + 1 = -9.6
        assert plant.f(np.array([1.0, 2.0, 3.0]), math.pi / 2) == pytest.approx(-9.6)
        assert plant.g(np.array([1.0, 2.0, 3.0]), 1.0) == 1.0

    def test_f_against_numpy(self):
        plant = ah.genesio_tesi()
        rng = np.random.default_rng(RNG_SEED)
        for _ in range(10):
            X = rng.uniform(-3, 3, size=3)
            t = rng.uniform(0, 60)
            a, b, c = gt_theta(t)
            expected = -a * X[0] - b * X[1] - c * X[2] + X[0] ** 2
            assert plant.f(X, t) == pytest.approx(expected, rel=1e-12, abs=1e-12)

    def test_constant_coefficients(self):
        plant = ah.genesio_tesi(a=6.0, b=2.92, c=1.2)
        # -6 - 2.92 - 1.2 + 1 = -9.12
        assert plant.f(np.ones(3), 5.0) == pytest.approx(-9.12)

    def test_dynamics(self):
        plant = ah.genesio_tesi()
        X, t, u, d = np.array([0.5, -1.0, 2.0]), 1.3, 3.0, 0.25
        a, b, c = gt_theta(t)
        f = -a * X[0] - b * X[1] - c * X[2] + X[0] ** 2
        np.testing.assert_allclose(plant.dynamics(t, X, [u, d]),
                                   [X[1], X[2], f + u + d], rtol=1e-12)

    def test_theta(self):
        for t in (0.0, 1.0, 4.0):
            np.testing.assert_allclose(ah.paper_genesio_tesi_theta(t), gt_theta(t),
                                       rtol=1e-14, atol=1e-15)

    def test_partial_coefficients_rejected(self):
        with pytest.raises(ValueError):
            ah.genesio_tesi(a=6.0)


def test_control_affine_plant_generic():
    plant = ah.control_affine_plant(lambda X, t: -X[0] * t, lambda X, t: 2.0, n=3,
                                    name="p3")
    assert plant.name == "p3"
    assert plant.state_labels == ["x[0]", "x[1]", "x[2]"]
    # x3' = -x1 t + 2 u + d = -1*2 + 2*0.5 + 0.1 = -0.9
    np.testing.assert_allclose(plant.dynamics(2.0, [1.0, 4.0, 5.0], [0.5, 0.1]),
                               [4.0, 5.0, -0.9])
    with pytest.raises(ValueError):
        ah.control_affine_plant(lambda X, t: 0.0, lambda X, t: 1.0, n=0)
    with pytest.raises(ValueError):
        ah.control_affine_plant(lambda X, t: 0.0, lambda X, t: 1.0, n=2, states=["a"])


# --- bounds -------------------------------------------------------------

class TestCartBounds:
    def test_b_by_hand(self):
        bounds = ah.cart_pendulum_bounds()
        # b(0) = 3 / (8 * 0.3 * 1.1) = 3 / 2.64 = 1.136363...
        assert bounds.b(np.zeros(2)) == pytest.approx(3 / 2.64, rel=1e-12)
        # x1 = pi/3: cos = 1/2 -> 1.5 / 2.64
        assert bounds.b(np.array([math.pi / 3, 5.0])) == pytest.approx(1.5 / 2.64, rel=1e-12)
        assert bounds.n_params == 1

    def test_L_phi_by_hand(self):
        bounds = ah.cart_pendulum_bounds()
        # x1 = pi/2, x2 = 0: L = 3*9.8/(4*0.3) = 24.5, phi = 0 (cos = 0)
        X = np.array([math.pi / 2, 0.0])
        assert bounds.L(X) == pytest.approx(24.5, rel=1e-12)
        assert np.asarray(bounds.phi(X)).shape == (1,)
        assert bounds.phi(X)[0] == pytest.approx(0.0, abs=1e-12)
        # x1 = pi/4, x2 = 2: s = c = 1/sqrt2, sc = 1/2, c^2 = 1/2
        # L = 24.5/sqrt2 + 0.75*4*0.5 = 17.3241... + 1.5
        # phi = 9/4 * (1/sqrt2) * 0.5 * (9.8/0.3 + 4/sqrt2)
        X = np.array([math.pi / 4, 2.0])
        r2 = math.sqrt(2.0)
        assert bounds.L(X) == pytest.approx(24.5 / r2 + 1.5, rel=1e-12)
        assert bounds.phi(X)[0] == pytest.approx(
            2.25 / r2 * 0.5 * (9.8 / 0.3 + 4 / r2), rel=1e-12)

    def test_against_numpy(self):
        bounds = ah.cart_pendulum_bounds()
        rng = np.random.default_rng(RNG_SEED + 1)
        for _ in range(20):
            x1, x2 = rng.uniform(-1.5, 1.5), rng.uniform(-4, 4)
            L, phi, b = cart_L_phi_b(x1, x2)
            X = np.array([x1, x2])
            assert bounds.L(X) == pytest.approx(L, rel=1e-12, abs=1e-14)
            assert bounds.phi(X)[0] == pytest.approx(phi, rel=1e-12, abs=1e-14)
            assert bounds.b(X) == pytest.approx(b, rel=1e-12)

    def test_assumptions_hold_for_the_plant(self):
        """Audit: g >= b > 0 (Assumption 1) and |f| <= L + phi eta (Assumption 2,
        with the absolute value) on a grid of states and times, with f, g written
        here from (26).  |x1| < pi/2 as Sect. 4.1 requires."""
        bounds = ah.cart_pendulum_bounds()
        for t in np.linspace(0.0, 20.0, 41):
            for x1 in np.linspace(-1.5, 1.5, 31):
                for x2 in (-4.0, -1.0, 0.0, 0.5, 3.0):
                    f, g, eta = cart_f_g(x1, x2, t)
                    X = np.array([x1, x2])
                    b = bounds.b(X)
                    assert b > 0
                    assert g >= b * (1 - 1e-12)
                    rhs = bounds.L(X) + bounds.phi(X)[0] * eta
                    assert abs(f) <= rhs * (1 + 1e-12) + 1e-12

    def test_m_max_changes_b(self):
        assert ah.cart_pendulum_bounds(m_max=2.2).b(np.zeros(2)) == pytest.approx(
            3 / (8 * 0.3 * 2.2))
        with pytest.raises(ValueError):
            ah.cart_pendulum_bounds(m_max=0.0)


class TestGenesioTesiBounds:
    def test_values(self):
        bounds = ah.genesio_tesi_bounds()
        assert bounds.L(np.array([2.0, 0.0, 0.0])) == pytest.approx(4.0)
        np.testing.assert_array_equal(bounds.phi(np.array([1.0, 2.0, -3.0])), [-1, -2, 3])
        assert bounds.b(np.array([5.0, 1.0, 1.0])) == 1.0
        assert bounds.n_params == 3

    def test_f_equals_L_plus_phi_theta(self):
        # Sect. 4.2: f = x1^2 + phi^T theta exactly, phi = -X
        bounds = ah.genesio_tesi_bounds()
        plant = ah.genesio_tesi()
        rng = np.random.default_rng(RNG_SEED + 2)
        for _ in range(10):
            X, t = rng.uniform(-3, 3, 3), rng.uniform(0, 60)
            assert plant.f(X, t) == pytest.approx(
                bounds.L(X) + bounds.phi(X) @ gt_theta(t), rel=1e-12, abs=1e-12)


def test_uncertainty_bounds_validation():
    with pytest.raises(ValueError):
        ah.UncertaintyBounds(L=1.0, phi=lambda X: X, b=lambda X: 1.0, n_params=1)
    with pytest.raises(ValueError):
        ah.UncertaintyBounds(L=lambda X: 0.0, phi=lambda X: X, b=lambda X: 1.0,
                             n_params=0)


# --- references -----------------------------------------------------------

class TestSinusoidReference:
    def test_signals_and_paper_values(self):
        ref = ah.sinusoid_reference(0.12, np.pi / 3, n=2)
        assert ref.output_labels == ["yr[0]", "yr[1]", "yr[2]"]
        assert ref.ninputs == 0 and ref.nstates == 0
        assert ref.state_labels == []
        # t = 0: yr = 0, yr' = 0.12 * pi/3 = 0.04 pi, yr'' = 0
        np.testing.assert_allclose(ref.output(0.0, [], []), [0.0, 0.04 * np.pi, 0.0],
                                   atol=1e-15)
        # t = 1.5: pi t/3 = pi/2: yr = 0.12, yr' = 0, yr'' = -0.12 (pi/3)^2
        np.testing.assert_allclose(ref.output(1.5, [], []),
                                   [0.12, 0.0, -0.12 * np.pi ** 2 / 9], atol=1e-15)

    @pytest.mark.parametrize("t", [0.0, 0.37, 2.0, 11.3])
    def test_derivatives_up_to_order_5(self, t):
        A, w, ph = 1.7, 2.3, 0.4
        ref = ah.sinusoid_reference(A, w, n=5, phase=ph)
        arg = w * t + ph
        expected = [A * math.sin(arg), A * w * math.cos(arg), -A * w ** 2 * math.sin(arg),
                    -A * w ** 3 * math.cos(arg), A * w ** 4 * math.sin(arg),
                    A * w ** 5 * math.cos(arg)]
        np.testing.assert_allclose(ref.output(t, [], []), expected, rtol=1e-12, atol=1e-12)

    def test_derivatives_consistent_with_finite_differences(self):
        ref = ah.sinusoid_reference(0.12, np.pi / 3, n=3)
        t, h = 2.2, 1e-5
        y_plus, y_minus = ref.output(t + h, [], []), ref.output(t - h, [], [])
        np.testing.assert_allclose((y_plus[:-1] - y_minus[:-1]) / (2 * h),
                                   ref.output(t, [], [])[1:], rtol=1e-8, atol=1e-10)

    def test_prefixed_parameters(self):
        ref = ah.sinusoid_reference(0.12, np.pi / 3, n=2, name="myref")
        assert set(ref.params) == {"myref.amplitude", "myref.frequency", "myref.phase"}
        assert ref.params["myref.amplitude"] == 0.12
        # override: amplitude 1, frequency 1 -> at t = 0.5: [sin .5, cos .5, -sin .5]
        y = ref.output(0.5, [], [], params={"myref.amplitude": 1.0, "myref.frequency": 1.0})
        np.testing.assert_allclose(y, [math.sin(0.5), math.cos(0.5), -math.sin(0.5)])

    @pytest.mark.parametrize("args", [(1.0, 0.0, 2), (1.0, -1.0, 2), (1.0, 1.0, 0),
                                      (float("inf"), 1.0, 2)])
    def test_bad_arguments(self, args):
        with pytest.raises(ValueError):
            ah.sinusoid_reference(*args)


def test_function_reference():
    ref = ah.function_reference(lambda t: [t ** 2, 2 * t, 2.0], n=2)
    np.testing.assert_allclose(ref.output(3.0, [], []), [9.0, 6.0, 2.0])
    with pytest.raises(ValueError):
        ah.function_reference(lambda t: [t, 1.0], n=2)


class TestDriveReference:
    def test_harmonic(self):
        drive = ah.drive_reference(lambda X, t: -X[0], n=2)
        assert drive.state_labels == ["x[0]", "x[1]"]
        assert drive.output_labels == ["yr[0]", "yr[1]", "yr[2]"]
        assert drive.ninputs == 0
        np.testing.assert_allclose(drive.output(0.0, [1.0, 0.0], []), [1.0, 0.0, -1.0])
        np.testing.assert_allclose(drive.dynamics(0.0, [1.0, 0.5], []), [0.5, -1.0])

    def test_genesio_tesi_drive(self):
        drive = ah.genesio_tesi_drive()
        assert drive.state_labels == ["x[0]", "x[1]", "x[2]"]
        assert drive.output_labels == ["yr[0]", "yr[1]", "yr[2]", "yr[3]"]
        # x3' = -6*0 - 2.92*(-1) - 1.2*1 + 0^2 = 1.72
        np.testing.assert_allclose(drive.output(0.0, [0.0, -1.0, 1.0], []),
                                   [0.0, -1.0, 1.0, 1.72], rtol=1e-14)
        np.testing.assert_allclose(drive.dynamics(0.0, [0.0, -1.0, 1.0], []),
                                   [-1.0, 1.0, 1.72], rtol=1e-14)
        # x = [2, 1, -1]: -12 - 2.92 + 1.2 + 4 = -9.72
        assert drive.output(3.0, [2.0, 1.0, -1.0], [])[3] == pytest.approx(-9.72)


# --- disturbances ---------------------------------------------------------

class TestDisturbances:
    @pytest.mark.parametrize("t", [0.0, 0.3, 1.0, 7.7])
    def test_paper_disturbances(self, t):
        case1 = ah.sinusoid_disturbance(2.0, 5.0)
        case2 = ah.sinusoid_disturbance(2.0, 5.0, decay=0.5)
        gt = ah.sinusoid_disturbance(0.5, 2.0)
        assert case1.output(t, [], [])[0] == pytest.approx(2 * math.sin(5 * t), abs=1e-14)
        assert case2.output(t, [], [])[0] == pytest.approx(
            2 * math.exp(-0.5 * t) * math.sin(5 * t), abs=1e-14)
        assert gt.output(t, [], [])[0] == pytest.approx(0.5 * math.sin(2 * t), abs=1e-14)

    def test_signals_and_params(self):
        dist = ah.sinusoid_disturbance(2.0, 5.0, decay=0.5)
        assert dist.output_labels == ["d"]
        assert dist.ninputs == 0 and dist.nstates == 0
        assert dist.params == {"disturbance.amplitude": 2.0, "disturbance.frequency": 5.0,
                               "disturbance.decay": 0.5}

    def test_bad_decay(self):
        with pytest.raises(ValueError):
            ah.sinusoid_disturbance(2.0, 5.0, decay=-0.1)

    def test_zero_and_function(self):
        assert ah.zero_disturbance().output(3.0, [], [])[0] == 0.0
        assert ah.zero_disturbance().output_labels == ["d"]
        step = ah.function_disturbance(lambda t: 1.0 if t >= 2 else 0.0)
        assert step.output(1.0, [], [])[0] == 0.0
        assert step.output(2.5, [], [])[0] == 1.0


# --- controllers ------------------------------------------------------------

def control_law_numpy(X, Yr, alpha_hat, t, *, L, phi, b, K, P, delta1, sigma1,
                      delta2, sigma2, r=None):
    """(7)-(9) (r given: Theorem 1) or (7) with u_r = 0 and (19) (r None:
    Theorem 2), straight from the paper.  Returns (u, B^T P E, ||phi B^T P E||)."""
    X = np.asarray(X, float)
    n = X.size
    E = X - np.asarray(Yr[:n], float)
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    s = float((B.T @ P @ E)[0])
    M = L - Yr[n] + float(np.dot(K, E))
    ph = np.atleast_1d(np.asarray(phi, float))
    if r is None:
        ph = np.concatenate([ph, [1.0]])      # phi_a = [phi; 1], (18)
    term1 = M ** 2 * s / (abs(M * s) + delta1 * math.exp(-sigma1 * t))
    norm = float(np.linalg.norm(ph * s))
    u_a = alpha_hat ** 2 * float(ph @ ph) * s / (norm * alpha_hat + delta2 * math.exp(-sigma2 * t))
    u_r = 0.0 if r is None else s / (2 * r)
    return -(term1 + u_a + u_r) / b, s, norm


def simple_bounds():
    return ah.UncertaintyBounds(L=lambda X: 1.0, phi=lambda X: np.array([1.0]),
                                b=lambda X: 2.0, n_params=1)


class TestHinfController:
    def test_signals(self):
        ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2], CART_P, r=0.09)
        assert ctrl.input_labels == ["x[0]", "x[1]", "yr[0]", "yr[1]", "yr[2]", "alpha_hat"]
        assert ctrl.output_labels == ["u", "s", "phi_s_norm"]
        assert ctrl.nstates == 0
        assert ctrl.theorem == 1 and ctrl.order == 2
        assert set(ctrl.params) == {"controller.delta1", "controller.sigma1",
                                    "controller.delta2", "controller.sigma2",
                                    "controller.smoothing_floor", "controller.r"}

    def test_hand_example(self):
        # L = 1, phi = [1], b = 2, K = [2, 2], P = [[20,2],[2,6]], r = 1, delta = 0.5,
        # X = [0.1, 0], yr = 0, alpha_hat = 1, t = 0:
        #   E = [0.1, 0], s = B^T P E = 2*0.1 = 0.2, M = 1 + 2*0.1 = 1.2, M s = 0.24
        #   term1 = 1.44*0.2/(0.24 + 0.5) = 0.288/0.74 = 0.389189189...
        #   u_a = 1*1*0.2/(0.2*1 + 0.5) = 2/7 = 0.285714286...
        #   u_r = 0.2/2 = 0.1
        #   u = -(0.389189189 + 0.285714286 + 0.1)/2 = -0.387451737...
        ctrl = ah.hinf_controller(simple_bounds(), [2, 2], CART_P, r=1.0)
        y = ctrl.output(0.0, [], [0.1, 0.0, 0.0, 0.0, 0.0, 1.0])
        expected_u = -(0.288 / 0.74 + 2 / 7 + 0.1) / 2
        np.testing.assert_allclose(y, [expected_u, 0.2, 0.2], rtol=1e-12)
        assert expected_u == pytest.approx(-0.387451737, abs=1e-9)

    @pytest.mark.parametrize("rho", [1.0, 0.3])
    def test_against_numpy_cart(self, rho):
        r = rho ** 2
        bounds = ah.cart_pendulum_bounds()
        ctrl = ah.hinf_controller(bounds, [2, 2], CART_P, r=r, delta1=0.5, sigma1=0.1,
                                  delta2=0.4, sigma2=0.2)
        rng = np.random.default_rng(RNG_SEED + 3)
        for _ in range(15):
            X = np.array([rng.uniform(-1, 1), rng.uniform(-2, 2)])
            Yr = rng.uniform(-1, 1, 3)
            a = rng.uniform(0, 3)
            t = rng.uniform(0, 20)
            L, phi, b = cart_L_phi_b(*X)
            exp = control_law_numpy(X, Yr, a, t, L=L, phi=phi, b=b, K=np.array([2., 2.]),
                                    P=CART_P, delta1=0.5, sigma1=0.1, delta2=0.4,
                                    sigma2=0.2, r=r)
            y = ctrl.output(t, [], np.concatenate([X, Yr, [a]]))
            np.testing.assert_allclose(y, exp, rtol=1e-10, atol=1e-12)

    def test_param_override_r(self):
        ctrl = ah.hinf_controller(simple_bounds(), [2, 2], CART_P, r=1.0)
        uin = [0.1, 0.0, 0.0, 0.0, 0.0, 1.0]
        # r = 0.5: u_r = 0.2/(2*0.5) = 0.2 instead of 0.1
        y = ctrl.output(0.0, [], uin, params={"controller.r": 0.5})
        assert y[0] == pytest.approx(-(0.288 / 0.74 + 2 / 7 + 0.2) / 2, rel=1e-12)

    def test_zero_inputs_finite(self):
        # python-control evaluates outputs with zero inputs (DESIGN.md)
        ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2], CART_P, r=0.09)
        y = ctrl.output(0.0, [], np.zeros(6))
        np.testing.assert_array_equal(y, [0.0, 0.0, 0.0])

    def test_b_nonpositive_raises(self):
        # x1 = 2 rad > pi/2: b(X) = 3 cos 2/(8 l m_max) < 0
        ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2], CART_P, r=1.0)
        with pytest.raises(ah.SimulationError, match="b\\(X\\)"):
            ctrl.output(0.0, [], [2.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    @pytest.mark.parametrize("kw", [
        dict(K=[-1, 2], P=CART_P, r=1.0),                  # A not Hurwitz
        dict(K=[2, 2], P=-CART_P, r=1.0),                  # P not positive definite
        dict(K=[2, 2], P=[[20, 2], [3, 6]], r=1.0),        # P not symmetric
        dict(K=[2, 2], P=CART_P, r=0.0),
        dict(K=[2, 2], P=CART_P, r=1.0, delta1=0.0),
        dict(K=[2, 2], P=CART_P, r=1.0, sigma2=-0.1),
        dict(K=[2, 2, 2], P=CART_P, r=1.0),                # sizes disagree
    ])
    def test_rejects_bad_design(self, kw):
        with pytest.raises(ValueError):
            ah.hinf_controller(ah.cart_pendulum_bounds(), **kw)


class TestAdaptiveController:
    def test_signals(self):
        K = [2, 2, 2]
        P = ah.design.solve_lyapunov(ah.design.closed_loop_matrix(K), np.eye(3))
        ctrl = ah.adaptive_controller(ah.genesio_tesi_bounds(), K, P, delta1=2, delta2=2)
        assert ctrl.theorem == 2 and ctrl.order == 3
        assert ctrl.input_labels == ["x[0]", "x[1]", "x[2]", "yr[0]", "yr[1]", "yr[2]",
                                     "yr[3]", "alpha_hat"]
        assert ctrl.output_labels == ["u", "s", "phi_s_norm"]
        assert "controller.r" not in ctrl.params

    def test_hand_example(self):
        # As TestHinfController.test_hand_example, Theorem 2: u_r = 0, phi_a = [1, 1]:
        #   phi_a^T phi_a = 2, ||phi_a s|| = sqrt2*0.2 = 0.282842712
        #   u_a = 1*2*0.2/(0.282842712 + 0.5) = 0.4/0.782842712 = 0.5109578...
        #   u = -(0.3891892 + 0.5109578)/2 = -0.4500735...
        ctrl = ah.adaptive_controller(simple_bounds(), [2, 2], CART_P)
        y = ctrl.output(0.0, [], [0.1, 0.0, 0.0, 0.0, 0.0, 1.0])
        w = math.sqrt(2) * 0.2
        expected_u = -(0.288 / 0.74 + 0.4 / (w + 0.5)) / 2
        np.testing.assert_allclose(y, [expected_u, 0.2, w], rtol=1e-12)
        assert expected_u == pytest.approx(-0.4500735, abs=1e-6)

    def test_against_numpy_genesio_tesi(self):
        bounds = ah.genesio_tesi_bounds()
        K = np.array([2.0, 2.0, 2.0])
        P = np.array([[3.0, 1.0, 0.5], [1.0, 4.0, 1.5], [0.5, 1.5, 2.5]])  # any SPD P
        # strict=True: the paper's law, no floor under e^{-sigma t} (t reaches 60 s)
        ctrl = ah.adaptive_controller(bounds, K, P, delta1=2.0, sigma1=0.1, delta2=1.5,
                                      sigma2=0.3, strict=True)
        rng = np.random.default_rng(RNG_SEED + 4)
        for _ in range(15):
            X = rng.uniform(-3, 3, 3)
            Yr = rng.uniform(-3, 3, 4)
            a, t = rng.uniform(0, 5), rng.uniform(0, 60)
            exp = control_law_numpy(X, Yr, a, t, L=X[0] ** 2, phi=-X, b=1.0, K=K, P=P,
                                    delta1=2.0, sigma1=0.1, delta2=1.5, sigma2=0.3)
            y = ctrl.output(t, [], np.concatenate([X, Yr, [a]]))
            np.testing.assert_allclose(y, exp, rtol=1e-10, atol=1e-12)

    def test_nonsymmetric_P_uses_last_row(self):
        # validate=False accepts the printed P; B^T P = last row [10, 0, 5].
        ctrl = ah.adaptive_controller(ah.genesio_tesi_bounds(), [2, 2, 2], GT_PRINTED_P,
                                      validate=False)
        # X = [1, 0, 0], yr = 0: E = [1, 0, 0], s = 10
        y = ctrl.output(0.0, [], [1.0, 0.0, 0.0, 0, 0, 0, 0, 0.0])
        assert y[1] == pytest.approx(10.0)
        with pytest.raises(ValueError):
            ah.adaptive_controller(ah.genesio_tesi_bounds(), [2, 2, 2], GT_PRINTED_P)


# --- adaptation law ------------------------------------------------------------

class TestAdaptationLaw:
    def test_signals_and_dynamics(self):
        law = ah.adaptation_law(0.5)
        assert law.input_labels == ["phi_s_norm"]
        assert law.output_labels == ["alpha_hat"]
        assert law.state_labels == ["alpha_hat"]
        # the paper's law: no leakage, no projection bound
        assert law.params == {"adaptation.gamma": 0.5, "adaptation.leakage": 0.0,
                              "adaptation.alpha_max": float("inf")}
        # alpha_hat' = gamma * input = 0.5 * 2 = 1
        np.testing.assert_allclose(law.dynamics(0.0, [3.0], [2.0]), [1.0])
        np.testing.assert_allclose(law.output(0.0, [3.0], [2.0]), [3.0])
        np.testing.assert_allclose(
            law.dynamics(0.0, [3.0], [2.0], params={"adaptation.gamma": 0.2}), [0.4])

    def test_named(self):
        law = ah.adaptation_law(0.2, name="adapt2")
        assert law.params == {"adapt2.gamma": 0.2, "adapt2.leakage": 0.0,
                              "adapt2.alpha_max": float("inf")}
        np.testing.assert_allclose(law.dynamics(1.0, [0.0], [5.0]), [1.0])

    @pytest.mark.parametrize("gamma", [0.0, -1.0, float("nan")])
    def test_bad_gamma(self, gamma):
        with pytest.raises(ValueError):
            ah.adaptation_law(gamma)
