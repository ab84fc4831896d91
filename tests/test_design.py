"""Gain design: K, P and the matrix inequalities (6) and A^T P + P A < 0."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

import adaptive_hinf as ah
from adaptive_hinf import design

from paper_values import A_CART, A_GT, B2, CART_P, CART_Q, GT_PRINTED_P


def test_companion_and_closed_loop_matrix():
    Lam, B = design.companion(3)
    np.testing.assert_array_equal(Lam, [[0, 1, 0], [0, 0, 1], [0, 0, 0]])
    np.testing.assert_array_equal(B, [[0], [0], [1]])
    np.testing.assert_array_equal(design.closed_loop_matrix([2, 2]), A_CART)
    np.testing.assert_array_equal(design.closed_loop_matrix([2, 2, 2]), A_GT)
    # column or row vector K accepted
    np.testing.assert_array_equal(design.closed_loop_matrix([[2], [2]]), A_CART)


class TestHurwitzGain:
    def test_paper_cart_gain(self):
        # poles -1 +- j: s^2 + 2 s + 2, A = [[0,1],[-k1,-k2]] -> K = [2, 2]
        K = design.hurwitz_gain(2, [-1 + 1j, -1 - 1j])
        np.testing.assert_allclose(K, [2.0, 2.0], rtol=1e-10)
        eig = np.sort_complex(np.linalg.eigvals(A_CART))
        np.testing.assert_allclose(eig, [-1 - 1j, -1 + 1j], atol=1e-12)

    def test_repeated_poles(self):
        # (s + 1)^3 = s^3 + 3 s^2 + 3 s + 1; char poly of A is s^3 + k3 s^2 + k2 s + k1
        K = design.hurwitz_gain(3, [-1, -1, -1])
        np.testing.assert_allclose(K, [1.0, 3.0, 3.0], rtol=1e-9)

    def test_distinct_real_poles(self):
        # (s+1)(s+2)(s+3) = s^3 + 6 s^2 + 11 s + 6
        K = design.hurwitz_gain(3, [-1, -2, -3])
        np.testing.assert_allclose(K, [6.0, 11.0, 6.0], rtol=1e-9)

    @pytest.mark.parametrize("poles", [[-1, 1], [-1, 0], [-1], [-1, -2, -3]])
    def test_rejects(self, poles):
        with pytest.raises(ValueError):
            design.hurwitz_gain(2, poles)


class TestRiccatiInequality:
    # Hand calculation, A = [[0,1],[-2,-2]], P = [[20,2],[2,6]], Q = 2 I:
    #   P A = [[-4, 16], [-12, -10]],  A^T P = (P A)^T = [[-4, -12], [16, -10]]
    #   A^T P + P A + Q = [[-6, 4], [4, -18]]           (r = rho^2: quadratic term 0)
    #   trace -24, det 108 - 16 = 92 -> eigenvalues (-24 +- sqrt(576 - 368))/2
    #                                              = -12 +- sqrt(52)
    #   largest: -12 + sqrt(52) = -4.78890...
    LHS = np.array([[-6.0, 4.0], [4.0, -18.0]])
    MAX_EIG = -12.0 + math.sqrt(52.0)

    def test_hand_calculation_itself(self):
        np.testing.assert_allclose(A_CART.T @ CART_P + CART_P @ A_CART + CART_Q, self.LHS)
        assert self.MAX_EIG == pytest.approx(np.linalg.eigvalsh(self.LHS).max(), rel=1e-12)
        assert self.MAX_EIG == pytest.approx(-4.78890, abs=1e-5)

    @pytest.mark.parametrize("rho, r", [(1.0, 1.0), (0.3, 0.09)])
    def test_paper_P_holds(self, rho, r):
        check = design.check_riccati_inequality(CART_P, A_CART, B2, CART_Q, rho, r)
        assert check.holds
        assert check.symmetric
        assert check.reason == ""
        assert check.max_eigenvalue == pytest.approx(self.MAX_EIG, rel=1e-9)
        # min eigenvalue of P: (26 - sqrt(196 + 16))/2 = 13 - sqrt(53)
        assert check.min_eigenvalue_P == pytest.approx(13 - math.sqrt(53), rel=1e-12)

    def test_quadratic_term(self):
        # rho = 1, r = 0.5: coefficient 1/rho^2 - 1/r = -1, P B B^T P = [[4,12],[12,36]]
        #   LHS = [[-6,4],[4,-18]] - [[4,12],[12,36]] = [[-10,-8],[-8,-54]]
        #   eigenvalues (-64 +- sqrt(64^2 - 4*(540 - 64)))/2 = -32 +- sqrt(548)
        check = design.check_riccati_inequality(CART_P, A_CART, B2, CART_Q, 1.0, 0.5)
        assert check.holds
        assert check.max_eigenvalue == pytest.approx(-32 + math.sqrt(548), rel=1e-9)
        # rho = 0.3, r = 1: coefficient 1/0.09 - 1 = 10.111..., (6) fails:
        #   LHS[1,1] = -18 + 10.111*36 > 0
        bad = design.check_riccati_inequality(CART_P, A_CART, B2, CART_Q, 0.3, 1.0)
        assert not bad.holds
        assert bad.max_eigenvalue > 0

    def test_violating_P_fails(self):
        # P = diag(1, 0.1): A^T P + P A + Q = [[2, 0.8], [0.8, 1.6]],
        # largest eigenvalue 1.8 + sqrt(0.04 + 0.64) = 2.62462...
        P = np.diag([1.0, 0.1])
        check = design.check_riccati_inequality(P, A_CART, B2, CART_Q, 1.0, 1.0)
        assert not check.holds
        assert check.symmetric
        assert check.max_eigenvalue == pytest.approx(1.8 + math.sqrt(0.68), rel=1e-12)
        assert "(6)" in check.reason

    def test_negative_definite_P_fails(self):
        check = design.check_riccati_inequality(-CART_P, A_CART, B2, CART_Q, 1.0, 1.0)
        assert not check.holds
        assert check.min_eigenvalue_P < 0
        assert "positive definite" in check.reason

    def test_nonsymmetric_P_fails(self):
        P = np.array([[20.0, 2.0], [2.5, 6.0]])
        check = design.check_riccati_inequality(P, A_CART, B2, CART_Q, 1.0, 1.0)
        assert not check.holds
        assert check.symmetric is False
        assert "symmetric" in check.reason

    def test_repr_mentions_verdict(self):
        check = design.check_riccati_inequality(np.diag([1.0, 0.1]), A_CART, B2, CART_Q,
                                                1.0, 1.0)
        assert "fails" in repr(check)


class TestSolveLyapunov:
    def test_residual_and_scipy(self):
        W = np.diag([1.0, 2.0, 3.0])
        P = design.solve_lyapunov(A_GT, W)
        np.testing.assert_allclose(A_GT.T @ P + P @ A_GT, -W, atol=1e-10)
        np.testing.assert_allclose(P, P.T, atol=0)
        assert np.linalg.eigvalsh(P).min() > 0
        # scipy solves a X + X a^H = q; with a = A^T, q = -W this is the same equation
        np.testing.assert_allclose(P, solve_continuous_lyapunov(A_GT.T, -W), rtol=1e-9)

    def test_cart_hand_value(self):
        # A = [[0,1],[-2,-2]], P = [[p, q], [q, s]]:
        #   P A = [[-2q, p - 2q], [-2s, q - 2s]],
        #   A^T P + P A = [[-4q, p - 2q - 2s], [p - 2q - 2s, 2q - 4s]] = -2 I
        #   -> q = 1/2, s = 3/4, p = 2q + 2s = 5/2
        P = design.solve_lyapunov(A_CART, 2 * np.eye(2))
        np.testing.assert_allclose(P, [[2.5, 0.5], [0.5, 0.75]], rtol=1e-12)

    @pytest.mark.parametrize("A", [np.array([[0.0, 1.0], [1.0, 0.0]]),    # eig +-1
                                   np.array([[0.0, 1.0], [0.0, 0.0]]),    # eig 0, 0
                                   np.array([[1.0, 0.0], [0.0, -1.0]])])
    def test_non_hurwitz_raises(self, A):
        with pytest.raises(ValueError, match="Hurwitz"):
            design.solve_lyapunov(A, np.eye(2))

    @pytest.mark.parametrize("W", [np.diag([1.0, -1.0]), np.zeros((2, 2)),
                                   np.array([[1.0, 2.0], [0.0, 1.0]])])
    def test_bad_W_raises(self, W):
        with pytest.raises(ValueError):
            design.solve_lyapunov(A_CART, W)


class TestLyapunovInequality:
    def test_printed_genesio_tesi_P_fails(self):
        check = design.check_lyapunov_inequality(GT_PRINTED_P, A_GT)
        assert not check.holds
        assert check.symmetric is False
        assert "symmetric" in check.reason

    def test_designed_P_holds(self):
        P = solve_continuous_lyapunov(A_GT.T, -np.eye(3))
        check = design.check_lyapunov_inequality(P, A_GT)
        assert check.holds and check.symmetric
        # A^T P + P A = -I: every eigenvalue is -1
        assert check.max_eigenvalue == pytest.approx(-1.0, rel=1e-9)

    def test_symmetric_but_not_lyapunov_fails(self):
        # P = I: A^T + A for A_GT = [[0,1,-2],[1,0,-1],[-2,-1,-4]] has trace -4 but
        # det = 0*(0-1) - 1*(-4-2) + (-2)*(-1-0) = 8 > 0 with a negative trace:
        # it has a positive eigenvalue, so (A^T P + P A < 0) fails.
        S = A_GT.T + A_GT
        assert np.linalg.det(S) == pytest.approx(8.0)
        check = design.check_lyapunov_inequality(np.eye(3), A_GT)
        assert check.symmetric and not check.holds
        assert check.max_eigenvalue > 0

    def test_strict_inequality(self):
        # A = -I, P = I: A^T P + P A = -2 I holds; A = 0 gives 0: not strictly negative
        assert design.check_lyapunov_inequality(np.eye(2), -np.eye(2)).holds
        assert not design.check_lyapunov_inequality(np.eye(2), np.zeros((2, 2))).holds


class TestSolveRiccatiInequality:
    @pytest.mark.parametrize("rho, r", [(1.0, 0.5), (0.3, 0.05), (2.0, 1.0)])
    def test_r_below_rho_squared(self, rho, r):
        P = design.solve_riccati_inequality(A_CART, B2, CART_Q, rho, r)
        assert P.shape == (2, 2)
        np.testing.assert_allclose(P, P.T, atol=1e-12)
        assert np.linalg.eigvalsh(P).min() > 0
        coef = 1 / rho ** 2 - 1 / r
        residual = A_CART.T @ P + P @ A_CART + CART_Q + coef * P @ B2 @ B2.T @ P
        # the Riccati equation holds with equality (so (6) holds, up to rounding)
        np.testing.assert_allclose(residual, 0.0, atol=1e-8 * np.abs(P).max())
        assert design.check_riccati_inequality(P, A_CART, B2, CART_Q, rho, r).holds

    def test_r_equal_rho_squared_is_lyapunov(self):
        P = design.solve_riccati_inequality(A_CART, B2, CART_Q, 1.0, 1.0)
        # A^T P + P A = -2 I, solved by hand in TestSolveLyapunov.test_cart_hand_value
        np.testing.assert_allclose(P, [[2.5, 0.5], [0.5, 0.75]], rtol=1e-10)

    def test_r_above_rho_squared(self):
        # Bounded-real case, c = 1/rho^2 - 1/r > 0: (6) is solvable iff
        # ||Q^(1/2) (sI - A)^(-1) B||_inf^2 <= 1/c.  By hand, (sI - A)^(-1) B =
        # [1, s]^T/(s^2 + 2s + 2), so |G(jw)|^2 = 2(1 + w^2)/(w^4 + 4); with v = w^2 the
        # maximum is at v^2 + 2v - 4 = 0, v = sqrt5 - 1, value (1 + sqrt5)/4 = 0.809017.
        # rho = 0.3: feasible iff r <= 1/(1/0.09 - 4/(1 + sqrt5)) = 0.101265.
        w = np.linspace(0.0, 10.0, 200001)
        G2 = 2 * (1 + w ** 2) / (w ** 4 + 4)
        assert G2.max() == pytest.approx((1 + math.sqrt(5)) / 4, rel=1e-9)
        r_max = 1.0 / (1 / 0.09 - 4 / (1 + math.sqrt(5)))
        assert r_max == pytest.approx(0.101265, abs=1e-6)
        # infeasible: refused (NotImplementedError in versions without this case)
        for r in (1.0, 1.05 * r_max):
            with pytest.raises((ValueError, NotImplementedError)):
                design.solve_riccati_inequality(A_CART, B2, CART_Q, 0.3, r)
        try:
            P = design.solve_riccati_inequality(A_CART, B2, CART_Q, 0.3, 0.1)
        except NotImplementedError:
            pytest.skip("this version does not solve the bounded-real case r > rho^2")
        np.testing.assert_allclose(P, P.T, atol=1e-12)
        assert np.linalg.eigvalsh(P).min() > 0
        c = 1 / 0.09 - 1 / 0.1
        lhs = A_CART.T @ P + P @ A_CART + CART_Q + c * P @ B2 @ B2.T @ P
        assert np.linalg.eigvalsh(lhs).max() <= 1e-8 * np.abs(P).max()

    def test_rejects_non_hurwitz(self):
        with pytest.raises(ValueError):
            design.solve_riccati_inequality(np.eye(2), B2, CART_Q, 1.0, 0.5)


def test_check_symmetric_positive_definite():
    np.testing.assert_array_equal(design.check_symmetric_positive_definite(CART_P, "P"),
                                  CART_P)
    with pytest.raises(ValueError, match="symmetric"):
        design.check_symmetric_positive_definite(GT_PRINTED_P, "P")
    with pytest.raises(ValueError, match="positive definite"):
        design.check_symmetric_positive_definite(np.diag([1.0, 0.0]), "P")


def test_public_names():
    # the design module is reachable as ah.design
    assert ah.design.check_riccati_inequality is design.check_riccati_inequality
