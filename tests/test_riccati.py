"""Inequality (6) for every sign of c = 1/rho^2 - 1/r: solve, check, LMI route.

The reference values here do not come from the code under test:

* the H-infinity norm of ``G(s) = Q^{1/2}(sI - A)^{-1} B`` is measured by a
  dense frequency sweep refined with a scalar optimiser (``sweep_norm``);
* feasibility for ``c > 0`` follows from the bounded-real lemma with that norm
  (``N sqrt(c) <= 1``); cases within 1e-3 of the boundary are skipped, where
  only the non-strict limit exists;
* left sides of (6) are recomputed here with numpy;
* the cart-pendulum values (Sect. 4.1) are worked by hand in the comments.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.linalg import solve_continuous_lyapunov
from scipy.optimize import minimize_scalar

from adaptive_hinf import design

cvxpy = pytest.importorskip("cvxpy", reason="the LMI route needs the 'lmi' extra")

# --------------------------------------------------------------------------- helpers

A_CART = np.array([[0.0, 1.0], [-2.0, -2.0]])      # Lambda - B K^T, K = [2, 2]
B2 = np.array([[0.0], [1.0]])
Q_CART = 2.0 * np.eye(2)
P_CART = np.array([[20.0, 2.0], [2.0, 6.0]])
A_GT = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-2.0, -2.0, -2.0]])
P_GT_PRINTED = np.array([[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [10.0, 0.0, 5.0]])

# |G(jw)|^2 = 2 (1 + w^2) / |2 - w^2 + 2jw|^2 = 2 (1 + w^2)/(w^4 + 4) for the cart;
# with x = w^2, d/dx = 0 gives x^2 + 2x - 4 = 0, x = sqrt(5) - 1, and the peak
# 2 sqrt(5)/((sqrt(5) - 1)^2 + 4) = (1 + sqrt(5))/4.
CART_N2 = (1.0 + math.sqrt(5.0)) / 4.0
CART_W_PEAK = math.sqrt(math.sqrt(5.0) - 1.0)

SETTINGS = settings(max_examples=40, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def sqrt_psd(Q):
    lam, V = np.linalg.eigh(Q)
    return (V * np.sqrt(np.clip(lam, 0, None))) @ V.T


def sigma(A, B, Qh, w):
    n = A.shape[0]
    G = Qh @ np.linalg.solve(1j * np.asarray(w)[..., None, None] * np.eye(n) - A,
                             np.broadcast_to(B, np.shape(w) + B.shape))
    return np.linalg.svd(G, compute_uv=False)[..., 0]


def sweep_norm(A, B, Q):
    """||Q^{1/2}(sI - A)^{-1}B||_inf by a 4000-point sweep, the best three
    local maxima refined with a bounded scalar search.  A lower bound, accurate
    to ~1e-10 for the well-damped systems generated here."""
    Qh = sqrt_psd(Q)
    scale = max(1e-3, float(np.abs(np.linalg.eigvals(A)).max()))
    w = np.concatenate([[0.0], np.geomspace(1e-4 * scale, 1e3 * scale, 4000)])
    s = sigma(A, B, Qh, w)
    best = float(s.max())
    peaks = [i for i in range(1, len(w) - 1) if s[i] >= s[i - 1] and s[i] >= s[i + 1]]
    for i in sorted(peaks, key=lambda i: -s[i])[:3]:
        res = minimize_scalar(lambda x: -float(sigma(A, B, Qh, x)), method="bounded",
                              bounds=(w[i - 1], w[i + 1]), options={"xatol": 1e-13 * w[i + 1]})
        best = max(best, -float(res.fun))
    return best


def lhs6(P, A, B, Q, rho, r):
    c = 1 / rho ** 2 - 1 / r
    L = A.T @ P + P @ A + Q + c * P @ B @ B.T @ P
    return 0.5 * (L + L.T)


def lhs_terms_scale(P, A, B, Q, rho, r):
    c = 1 / rho ** 2 - 1 / r
    return (np.linalg.norm(A.T @ P + P @ A, 2) + np.linalg.norm(Q, 2)
            + abs(c) * np.linalg.norm(P @ B @ B.T @ P, 2))


# --------------------------------------------------------------------------- strategies

def _floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def companion_systems(draw):
    """A = Lambda - B K^T with K from random stable poles (via np.poly), B = e_n."""
    n = draw(st.integers(1, 5))
    poles = []
    while len(poles) < n:
        re_ = -draw(_floats(0.3, 3.0))
        if n - len(poles) >= 2 and draw(st.booleans()):
            im = draw(_floats(0.1, 3.0))
            poles += [re_ + 1j * im, re_ - 1j * im]
        else:
            poles.append(re_)
    a = np.real(np.poly(poles))           # [1, a_{n-1}, ..., a_0]
    A = np.eye(n, k=1)
    A[-1, :] = -a[1:][::-1]               # last row -[a_0, ..., a_{n-1}]
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    return A, B


@st.composite
def general_systems(draw):
    """A random Hurwitz A (shifted random matrix), random n x m B, m in {1, 2}."""
    n = draw(st.integers(1, 5))
    m = draw(st.integers(1, 2))
    M = np.array(draw(st.lists(_floats(-2, 2), min_size=n * n, max_size=n * n))).reshape(n, n)
    shift = draw(_floats(0.3, 2.0))
    A = M - (np.max(np.linalg.eigvals(M).real) + shift) * np.eye(n)
    B = np.array(draw(st.lists(_floats(-2, 2), min_size=n * m, max_size=n * m))).reshape(n, m)
    assume(np.abs(B).max() > 0.1)
    return A, B


systems = st.one_of(companion_systems(), general_systems())


@st.composite
def problems(draw):
    """(A, B, Q, rho, r, N) in one of four regimes, drawn evenly:

    * ``'infeasible'``: ``rho = f rho_min(r)``, f < 1 (``rho_min`` from the sweep);
    * ``'bounded_real'``: ``rho_min < rho < sqrt(r)``, so ``c > 0`` and feasible;
    * ``'lyapunov'``: ``r = rho^2``;
    * ``'lqr'``: ``rho > sqrt(r)``, ``c < 0``.
    """
    A, B = draw(systems)
    n = A.shape[0]
    L = np.array(draw(st.lists(_floats(-1, 1), min_size=n * n, max_size=n * n))).reshape(n, n)
    Q = L @ L.T + draw(_floats(0.1, 2.0)) * np.eye(n)
    Q = 0.5 * (Q + Q.T)
    N = sweep_norm(A, B, Q)
    r = 10 ** draw(_floats(-2, 2))
    rho_min = math.sqrt(r * N * N / (r + N * N))
    regime = draw(st.sampled_from(["bounded_real", "lqr", "lyapunov", "infeasible"]))
    if regime == "infeasible":
        rho = rho_min * draw(_floats(0.5, 0.998))
    elif regime == "bounded_real":
        u = draw(_floats(0.02, 0.98))
        rho = rho_min + u * (math.sqrt(r) - rho_min)
    elif regime == "lyapunov":
        rho = math.sqrt(r)
        r = rho * rho
    else:
        rho = math.sqrt(r) * (1 + draw(_floats(0.01, 2.0)))
    return A, B, Q, rho, r, N


def feasible(N, rho, r):
    """Bounded-real lemma: (6) solvable iff c <= 0 or N sqrt(c) <= 1 (A Hurwitz)."""
    c = 1 / rho ** 2 - 1 / r
    return c <= 0 or N * math.sqrt(c) <= 1


def near_boundary(N, rho, r, band=1e-3):
    c = 1 / rho ** 2 - 1 / r
    return c > 0 and abs(N * math.sqrt(c) - 1) < band


# --------------------------------------------------------------------------- H-infinity norm

@SETTINGS
@given(systems, _floats(0.1, 2.0))
def test_hinf_norm_matches_frequency_sweep(sys_, q):
    A, B = sys_
    Q = q * np.eye(A.shape[0])
    N_sweep = sweep_norm(A, B, Q)
    N, w = design.hinf_norm(A, B, Q, return_frequency=True)
    # the sweep is a lower bound; both agree to far better than the 1e-3 band
    assert N >= N_sweep * (1 - 1e-9)
    assert N == pytest.approx(N_sweep, rel=1e-7)
    # the reported frequency attains the peak (flat maximum: 1e-8 in value)
    assert float(sigma(A, B, sqrt_psd(Q), w)) == pytest.approx(N, rel=1e-8)


def test_hinf_norm_cart_by_hand():
    N, w = design.hinf_norm(A_CART, B2, Q_CART, return_frequency=True)
    assert N ** 2 == pytest.approx(CART_N2, rel=1e-10)
    assert w == pytest.approx(CART_W_PEAK, rel=1e-4)


def test_hinf_norm_first_order_by_hand():
    # G(s) = sqrt(q) b/(s + a): peak at w = 0, sqrt(q) |b| / a
    N = design.hinf_norm([[-4.0]], [[3.0]], [[2.0]])
    assert N == pytest.approx(math.sqrt(2.0) * 3 / 4, rel=1e-12)


def test_hinf_norm_refuses_non_hurwitz():
    with pytest.raises(ValueError, match="Hurwitz"):
        design.hinf_norm(np.eye(2), B2, Q_CART)


# --------------------------------------------------------------------------- Riccati route

@SETTINGS
@given(problems())
def test_solve_then_check_holds_or_refused(prob):
    A, B, Q, rho, r, N = prob
    assume(not near_boundary(N, rho, r))
    c = 1 / rho ** 2 - 1 / r
    if not feasible(N, rho, r):
        with pytest.raises(ValueError) as exc:
            design.solve_riccati_inequality(A, B, Q, rho, r)
        msg = str(exc.value)
        assert "Hurwitz" not in msg
        # the message gives the norm found and the bound it must stay under
        found = float(re.search(r"but it is ([-+0-9.eE]+)", msg).group(1))
        bound = float(re.search(r"1/sqrt\(1/rho\^2 - 1/r\) = ([-+0-9.eE]+)", msg).group(1))
        assert found == pytest.approx(N, rel=1e-5)
        assert bound == pytest.approx(1 / math.sqrt(c), rel=1e-5)
        return
    P = design.solve_riccati_inequality(A, B, Q, rho, r)
    np.testing.assert_array_equal(P, P.T)
    assert np.linalg.eigvalsh(P).min() > 0
    L = lhs6(P, A, B, Q, rho, r)
    assert np.linalg.eigvalsh(L).max() <= 1e-8 * lhs_terms_scale(P, A, B, Q, rho, r)
    check = design.check_riccati_inequality(P, A, B, Q, rho, r)
    assert check.holds and check.symmetric and check.reason == ""
    # it is the stabilizing (equality) solution: A + c B B^T P is Hurwitz
    assert np.linalg.eigvals(A + c * B @ B.T @ P).real.max() < 0


@SETTINGS
@given(problems())
def test_perturbed_P_violating_6_fails_the_check(prob):
    A, B, Q, rho, r, N = prob
    assume(feasible(N, rho, r) and not near_boundary(N, rho, r))
    c = 1 / rho ** 2 - 1 / r
    P = design.solve_riccati_inequality(A, B, Q, rho, r)
    # Along E = -X with Acl^T X + X Acl = -I (Acl = A + c B B^T P, Hurwitz, X > 0)
    # the left side grows as LHS(P - sX) = LHS(P) + s I + c s^2 X B B^T X.
    Acl = A + c * B @ B.T @ P
    X = solve_continuous_lyapunov(Acl.T, -np.eye(A.shape[0]))
    XB2 = np.linalg.norm(X @ B, 2) ** 2
    s = min(0.5 * np.linalg.eigvalsh(P).min() / np.linalg.norm(X, 2),   # keeps P' > 0
            0.25 / (abs(c) * XB2) if c < 0 and XB2 > 0 else np.inf)
    Pp = P - s * X
    L = lhs6(Pp, A, B, Q, rho, r)
    lam = float(np.linalg.eigvalsh(L).max())
    assume(lam > 1e-6 * lhs_terms_scale(Pp, A, B, Q, rho, r))   # clearly violated
    assert np.linalg.eigvalsh(Pp).min() > 0
    check = design.check_riccati_inequality(Pp, A, B, Q, rho, r)
    assert not check.holds
    assert check.symmetric
    assert check.max_eigenvalue == pytest.approx(lam, rel=1e-6, abs=1e-12)
    assert check.margin > 0
    assert "(6)" in check.reason
    # a non-symmetric P and an indefinite P do not hold either
    Z = np.zeros_like(P)
    if P.shape[0] > 1:
        Z[0, -1] = 1e-3 * np.abs(P).max()
        ns = design.check_riccati_inequality(P + Z, A, B, Q, rho, r)
        assert not ns.holds and not ns.symmetric and "symmetric" in ns.reason
    ind = design.check_riccati_inequality(-P, A, B, Q, rho, r)
    assert not ind.holds and "positive definite" in ind.reason
    assert ind.margin >= np.linalg.eigvalsh(P).min() * (1 - 1e-12)


@SETTINGS
@given(systems, _floats(0.01, 2.0), st.sampled_from([(1.0, 0.5), (1.0, 1.0), (0.5, 1.0)]))
def test_non_hurwitz_refused_for_every_sign(sys_, shift, rho_r):
    # (shift >= 0.01: repeated poles are computed only to ~eps^(1/n) ~ 1e-3)
    A, B = sys_
    n = A.shape[0]
    A_bad = A + (shift - np.linalg.eigvals(A).real.max()) * np.eye(n)   # max Re = shift > 0
    with pytest.raises(ValueError, match="Hurwitz"):
        design.solve_riccati_inequality(A_bad, B, np.eye(n), *rho_r)
    with pytest.raises(ValueError, match="Hurwitz"):
        design.lmi_synthesis(A_bad, B, np.eye(n), *rho_r)


@pytest.mark.parametrize("A", [np.array([[0.0]]),                       # integrator
                               np.array([[0.0, 1.0], [-1.0, 0.0]]),      # eig +-j
                               np.array([[0.0, 1.0], [0.0, -1.0]]),      # eig 0, -1
                               # eig -1e-16 +- j by rounding of the sum: still marginal
                               np.array([[-1e-16, 1.0], [-1.0, -1e-16]])])
@pytest.mark.parametrize("rho, r", [(1.0, 0.5), (1.0, 1.0), (0.5, 1.0)])
def test_marginally_stable_A_refused(A, rho, r):
    n = A.shape[0]
    B = np.zeros((n, 1))
    B[-1] = 1.0
    with pytest.raises(ValueError, match="Hurwitz"):
        design.solve_riccati_inequality(A, B, np.eye(n), rho, r)


# --------------------------------------------------------------------------- LMI route

@SETTINGS
@given(problems())
def test_lmi_and_riccati_routes_agree(prob):
    A, B, Q, rho, r, N = prob
    assume(not near_boundary(N, rho, r, band=1e-2))
    ok = feasible(N, rho, r)
    if not ok:
        with pytest.raises(ValueError, match="infeasible"):
            design.lmi_synthesis(A, B, Q, rho, r)
        with pytest.raises(ValueError):
            design.solve_riccati_inequality(A, B, Q, rho, r)
        return
    P_ric = design.solve_riccati_inequality(A, B, Q, rho, r)
    P_lmi = design.lmi_synthesis(A, B, Q, rho, r)
    for P in (P_ric, P_lmi):
        assert design.check_riccati_inequality(P, A, B, Q, rho, r).holds
        L = lhs6(P, A, B, Q, rho, r)
        assert np.linalg.eigvalsh(L).max() <= 1e-8 * lhs_terms_scale(P, A, B, Q, rho, r)
    # The Riccati solution is the smallest P (every solution P' has P' >= P),
    # so the smallest-trace LMI solution is (close to) it, and never below it.
    scale = np.abs(P_ric).max()
    assert np.linalg.eigvalsh(P_lmi - P_ric).min() >= -1e-5 * scale
    np.testing.assert_allclose(P_lmi, P_ric, atol=1e-3 * scale)


@settings(max_examples=15, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(problems())
def test_max_margin_is_a_solution_above_the_smallest(prob):
    A, B, Q, rho, r, N = prob
    assume(feasible(N, rho, r) and not near_boundary(N, rho, r, band=1e-2))
    P_ric = design.solve_riccati_inequality(A, B, Q, rho, r)
    P_mm = design.lmi_synthesis(A, B, Q, rho, r, objective="max_margin")
    L = lhs6(P_mm, A, B, Q, rho, r)
    # strictly feasible, and at least as large as the smallest solution
    assert np.linalg.eigvalsh(L).max() < 0
    assert np.linalg.eigvalsh(P_mm - P_ric).min() >= -1e-5 * np.abs(P_ric).max()


@SETTINGS
@given(systems, _floats(0.1, 2.0), _floats(-2, 2))
def test_smallest_attenuation_both_methods_match_sweep(sys_, q, logr):
    A, B = sys_
    Q = q * np.eye(A.shape[0])
    r = 10 ** logr
    N = sweep_norm(A, B, Q)
    expected = math.sqrt(r * N * N / (r + N * N))     # bounded-real lemma
    assert design.smallest_attenuation(A, B, Q, r, method="hamiltonian") == \
        pytest.approx(expected, rel=1e-7)
    assert design.smallest_attenuation(A, B, Q, r) == pytest.approx(expected, rel=1e-4)
    # just above it (6) is solvable, just below it is not
    P = design.solve_riccati_inequality(A, B, Q, expected * 1.001, r)
    assert design.check_riccati_inequality(P, A, B, Q, expected * 1.001, r).holds
    with pytest.raises(ValueError, match="H-infinity norm"):
        design.solve_riccati_inequality(A, B, Q, expected * 0.999, r)


def test_lmi_needs_cvxpy_message(monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "cvxpy", None)
    monkeypatch.delitem(sys.modules, "adaptive_hinf._lmi", raising=False)
    with pytest.raises(ImportError, match=r'pip install "adaptive-hinf\[lmi\]"'):
        design.lmi_synthesis(A_CART, B2, Q_CART, 1.0, 1.0)
    with pytest.raises(ImportError, match="adaptive-hinf"):
        design.smallest_attenuation(A_CART, B2, Q_CART, 1.0)
    # the analytic route needs no cvxpy
    assert design.smallest_attenuation(A_CART, B2, Q_CART, 1.0, method="hamiltonian") > 0


# --------------------------------------------------------------------------- the paper's matrices

class TestCartPendulum:
    # A^T P + P A + Q = [[-6, 4], [4, -18]] (hand, tests/test_design.py), P B = [2, 6]^T,
    # P B B^T P = [[4, 12], [12, 36]].  With c = 1/rho^2 - 1/r:
    #   LHS(c) = [[-6 + 4c, 4 + 12c], [4 + 12c, -18 + 36c]],
    #   trace -24 + 40c, det (-6 + 4c)(-18 + 36c) - (4 + 12c)^2 = 92 - 384c,
    # so the printed P satisfies (6) iff c <= 92/384 = 23/96.
    C_MAX = 23.0 / 96.0

    @pytest.mark.parametrize("rho, r", [(1.0, 1.0), (0.3, 0.09)])
    def test_printed_P_holds_for_both_choices(self, rho, r):
        check = design.check_riccati_inequality(P_CART, A_CART, B2, Q_CART, rho, r)
        assert check.holds
        # margin: max(-12 + sqrt(52), -(13 - sqrt(53))) = -12 + sqrt(52)
        assert check.margin == pytest.approx(-12 + math.sqrt(52), rel=1e-9)
        assert "holds" in repr(check) and "margin" in repr(check)

    def test_printed_P_boundary_in_c(self):
        def at(c):
            # rho = 0.3 fixed, r from c = 1/0.09 - 1/r
            r = 1.0 / (1.0 / 0.09 - c)
            return design.check_riccati_inequality(P_CART, A_CART, B2, Q_CART, 0.3, r)
        assert at(self.C_MAX - 1e-4).holds
        assert not at(self.C_MAX + 1e-4).holds
        edge = at(self.C_MAX)             # det = 0: feasible without margin
        assert edge.holds
        assert abs(edge.max_eigenvalue) < 1e-9
        # c = 23/96 at rho = 0.3 is r = 1/(100/9 - 23/96) = 1/10.8715277... = 0.0919834...
        assert 1.0 / (1.0 / 0.09 - self.C_MAX) == pytest.approx(0.0919834, rel=1e-6)

    def test_feasible_region_boundary(self):
        # (6) solvable iff c <= 1/N^2: for rho = 0.3, r <= rho^2 N^2/(N^2 - rho^2)
        r_max = 0.09 * CART_N2 / (CART_N2 - 0.09)
        assert r_max == pytest.approx(0.1012654, rel=1e-6)
        for r in (r_max * (1 - 1e-6), r_max):      # the boundary itself is feasible
            P = design.solve_riccati_inequality(A_CART, B2, Q_CART, 0.3, r)
            assert design.check_riccati_inequality(P, A_CART, B2, Q_CART, 0.3, r).holds
        # On the boundary c = 1/N^2 = 2/phi (N^2 = phi/2, phi the golden ratio), and
        # (6) with equality for P = [[p, q], [q, s]] (see test_bounded_real_solution_by_hand):
        #   -4q + 2 + c q^2 = 0: sqrt(16 - 8c) = 4/phi, q = (4 - 4/phi)/(2c) = 1/phi;
        #   c s^2 - 4s + 2 + 2q = 0 with 2 + 2/phi = 2 phi: discriminant 16 - 8c phi = 0,
        #   the double root s = 2/c = phi (the boundary's signature);
        #   p = 2q + 2s - c q s = 2/phi + 2 phi - 2/phi = 2 phi.
        phi = (1 + math.sqrt(5)) / 2
        np.testing.assert_allclose(P, [[2 * phi, 1 / phi], [1 / phi, phi]], rtol=1e-4)
        with pytest.raises(ValueError, match=r"choose r <= 0\.10126"):
            design.solve_riccati_inequality(A_CART, B2, Q_CART, 0.3, r_max * (1 + 1e-6))
        # rho >= N: every r works, however large
        P = design.solve_riccati_inequality(A_CART, B2, Q_CART, 0.9, 1e6)
        assert design.check_riccati_inequality(P, A_CART, B2, Q_CART, 0.9, 1e6).holds
        with pytest.raises(ValueError, match="H-infinity"):
            design.solve_riccati_inequality(A_CART, B2, Q_CART, 0.899, 1e6)

    def test_bounded_real_solution_by_hand(self):
        # rho = 0.3, r = 0.1: c = 100/9 - 10 = 10/9.  P = [[p, q], [q, s]] with
        # A^T P + P A + Q + c P B B^T P = 0:
        #   (1,1): -4q + 2 + c q^2 = 0, (2,2): 2q - 4s + 2 + c s^2 = 0,
        #   (1,2): p - 2q - 2s + c q s = 0.
        # Stabilizing root of (1,1): q = (4 - sqrt(16 - 8c))/(2c) = 0.6 (c = 10/9);
        # (2,2): (10/9) s^2 - 4 s + 3.2 = 0 -> s = 1.2 (smaller root);
        # (1,2): p = 1.2 + 2.4 - 0.8 = 2.8.
        P = design.solve_riccati_inequality(A_CART, B2, Q_CART, 0.3, 0.1)
        np.testing.assert_allclose(P, [[2.8, 0.6], [0.6, 1.2]], rtol=1e-9)
        P_lmi = design.lmi_synthesis(A_CART, B2, Q_CART, 0.3, 0.1)
        np.testing.assert_allclose(P_lmi, [[2.8, 0.6], [0.6, 1.2]], rtol=1e-4)

    def test_paper_P_from_the_lmi_with_a_margin(self):
        # The printed P is not the smallest; max_margin finds one at least that good
        # within the same size bound.
        P = design.lmi_synthesis(A_CART, B2, Q_CART, 0.3, 0.09, objective="max_margin",
                                 p_max=float(np.linalg.eigvalsh(P_CART).max()))
        L = lhs6(P, A_CART, B2, Q_CART, 0.3, 0.09)
        assert np.linalg.eigvalsh(L).max() <= (-12 + math.sqrt(52)) * (1 - 1e-6)

    def test_smallest_attenuation_cart(self):
        # rho_min(r) = sqrt(r N^2/(r + N^2)); r = 0.09: 0.2845877...
        expected = math.sqrt(0.09 * CART_N2 / (0.09 + CART_N2))
        assert expected == pytest.approx(0.2845877, rel=1e-6)
        assert design.smallest_attenuation(A_CART, B2, Q_CART, 0.09) == \
            pytest.approx(expected, rel=1e-5)


def test_genesio_tesi_printed_P_refused_with_reason():
    check = design.check_lyapunov_inequality(P_GT_PRINTED, A_GT)
    assert not check.holds
    assert check.symmetric is False
    assert "symmetric" in check.reason
    # its symmetric part [[5,0,5],[0,5,0],[5,0,5]] has eigenvalues 0, 5, 10: singular
    assert check.min_eigenvalue_P == pytest.approx(0.0, abs=1e-12)
    assert "fails" in repr(check)
    # and it is refused by the Theorem 1 check as well, whatever rho, r
    assert not design.check_riccati_inequality(P_GT_PRINTED, A_GT, np.eye(3)[:, [2]],
                                               np.eye(3), 1.0, 1.0).holds


def test_margin_follows_the_worst_eigenvalue():
    # feasp's tmin: the largest eigenvalue over {LHS(P) <= 0, -P < 0}
    P = np.diag([1.0, -0.5])
    check = design.check_riccati_inequality(P, A_CART, B2, Q_CART, 1.0, 1.0)
    L = lhs6(P, A_CART, B2, Q_CART, 1.0, 1.0)
    assert check.margin == pytest.approx(max(np.linalg.eigvalsh(L).max(), 0.5), rel=1e-12)
    assert not check.holds


def test_tolerance_is_validated_and_relative():
    with pytest.raises(ValueError, match="tol"):
        design.check_riccati_inequality(P_CART, A_CART, B2, Q_CART, 1.0, 1.0, tol=-1.0)
    # The Lyapunov solution [[2.5, 0.5], [0.5, 0.75]] (hand, tests/test_design.py) has a zero
    # left side at r = rho^2; scaling A, Q and P together keeps the verdict.
    P0 = np.array([[2.5, 0.5], [0.5, 0.75]])
    for s in (1e-6, 1.0, 1e6):
        assert design.check_riccati_inequality(P0, s * A_CART, B2, s * Q_CART, 1.0, 1.0).holds
    # raising Q by a relative 1e-6 breaks it (beyond the default 1e-9 rounding allowance)
    assert not design.check_riccati_inequality(P0, A_CART, B2, Q_CART * (1 + 1e-6), 1.0, 1.0).holds


@pytest.mark.parametrize("rho, r", [(1.0, 1.0), (0.3, 0.05)])
def test_max_margin_respects_the_size_bound(rho, r):
    # for r <= rho^2 the margin grows with P without bound; p_max caps it
    for p_max in (5.0, 50.0):
        P = design.lmi_synthesis(A_CART, B2, Q_CART, rho, r, objective="max_margin", p_max=p_max)
        assert np.linalg.eigvalsh(P).max() <= p_max * (1 + 1e-6)
        assert np.linalg.eigvalsh(P).max() >= 0.9 * p_max      # the bound is active
