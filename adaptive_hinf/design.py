"""Gain design: K, P and the matrix inequalities of Theorems 1 and 2.

Notation of the paper: ``Lambda`` is the n x n shift matrix, ``B = e_n``,
``A = Lambda - B K^T`` must be Hurwitz; Theorem 1 needs a symmetric
positive-definite P with the Riccati-like inequality (6)

    A^T P + P A + Q + P B (1/rho^2 - 1/r) B^T P <= 0,

and Theorem 2 a P = P^T > 0 with ``A^T P + P A = -W``, ``W > 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from ._naming import check_positive

__all__ = ["companion", "closed_loop_matrix", "hurwitz_gain", "solve_lyapunov",
           "solve_riccati_inequality", "check_riccati_inequality",
           "check_lyapunov_inequality", "check_symmetric_positive_definite",
           "InequalityCheck"]


def companion(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The shift matrix ``Lambda`` and ``B = e_n`` of the error dynamics (3).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> Lam, B = ah.design.companion(2)
    >>> Lam
    array([[0., 1.],
           [0., 0.]])
    >>> B.ravel()
    array([0., 1.])
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"order n must be an integer >= 1, got {n!r}")
    Lam = np.eye(n, k=1)
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    return Lam, B


def _as_gain(K, n: int | None = None) -> np.ndarray:
    K = np.asarray(K, dtype=float)
    if K.ndim == 2 and 1 in K.shape:
        K = K.ravel()
    if K.ndim != 1 or (n is not None and K.shape[0] != n):
        want = f"({n},)" if n is not None else "(n,)"
        raise ValueError(f"gain K must have shape {want}, got {np.shape(K)}")
    if not np.all(np.isfinite(K)):
        raise ValueError(f"gain K must be finite, got {K}")
    return K


def closed_loop_matrix(K) -> np.ndarray:
    """``A = Lambda - B K^T`` for the gain vector K (length n).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.design.closed_loop_matrix([2, 2])
    array([[ 0.,  1.],
           [-2., -2.]])
    """
    K = _as_gain(K)
    Lam, B = companion(K.shape[0])
    return Lam - B @ K[None, :]


def hurwitz_gain(n: int, poles) -> np.ndarray:
    """Gain K placing the eigenvalues of ``A = Lambda - B K^T`` at ``poles``.

    Uses :func:`control.place` (or :func:`control.acker` for repeated poles).

    Parameters
    ----------
    n : int
        Plant order.
    poles : array_like
        n poles, all with negative real part (complex ones in conjugate pairs).

    Returns
    -------
    numpy.ndarray
        K of shape (n,).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.design.hurwitz_gain(2, [-1 + 1j, -1 - 1j])   # the paper's K = [2, 2]
    array([2., 2.])
    """
    Lam, B = companion(n)
    poles = np.atleast_1d(np.asarray(poles, dtype=complex))
    if poles.shape != (n,):
        raise ValueError(f"poles must hold {n} values, got {poles.shape[0]}")
    if not np.all(np.isfinite(poles)) or np.any(poles.real >= 0):
        raise ValueError(f"poles must be finite with negative real part, got {poles}")
    if len(np.unique(np.round(poles, 12))) < n:
        K = ct.acker(Lam, B, poles)
    else:
        K = ct.place(Lam, B, poles)
    return np.real_if_close(np.asarray(K)).astype(float).ravel()


def _square(M, n: int | None, what: str) -> np.ndarray:
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if M.ndim != 2 or M.shape[0] != M.shape[1] or (n is not None and M.shape[0] != n):
        want = f"({n}, {n})" if n is not None else "square"
        raise ValueError(f"{what} must be {want}, got shape {np.shape(M)}")
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{what} must be finite")
    return M


def check_symmetric_positive_definite(M, what: str) -> np.ndarray:
    """Return M if it is symmetric positive definite, else raise ``ValueError``
    naming ``what``."""
    M = _square(M, None, what)
    scale = max(1.0, float(np.abs(M).max()))
    if not np.allclose(M, M.T, rtol=0.0, atol=1e-12 * scale):
        raise ValueError(f"{what} must be symmetric: max |{what} - {what}^T| = "
                         f"{np.abs(M - M.T).max():.6g}")
    lam = float(np.linalg.eigvalsh(M).min())
    if lam <= 0:
        raise ValueError(f"{what} must be positive definite: its smallest eigenvalue is {lam:.6g}")
    return M


def _is_hurwitz(A) -> tuple[bool, float]:
    a = float(np.max(np.linalg.eigvals(A).real))
    return a < 0, a


def solve_lyapunov(A, W) -> np.ndarray:
    """Solve ``A^T P + P A = -W`` for P (Theorem 2), with :func:`control.lyap`.

    Parameters
    ----------
    A : array_like
        Hurwitz matrix, n x n.
    W : array_like
        Symmetric positive-definite n x n matrix.

    Returns
    -------
    numpy.ndarray
        The symmetric positive-definite solution P.

    Raises
    ------
    ValueError
        If A is not Hurwitz or W is not symmetric positive definite.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2, 2])
    >>> P = ah.design.solve_lyapunov(A, np.eye(3))
    >>> bool(np.allclose(A.T @ P + P @ A, -np.eye(3)))
    True
    """
    A = _square(A, None, "A")
    W = _square(W, A.shape[0], "W")
    ok, a = _is_hurwitz(A)
    if not ok:
        raise ValueError(f"A is not Hurwitz: its largest eigenvalue real part is {a:.6g} >= 0")
    check_symmetric_positive_definite(W, "W")
    P = np.asarray(ct.lyap(A.T, W))
    return 0.5 * (P + P.T)


def solve_riccati_inequality(A, B, Q, rho: float, r: float) -> np.ndarray:
    """A symmetric positive-definite P satisfying (6), for ``r <= rho^2``.

    * ``r = rho^2``: (6) is the Lyapunov inequality ``A^T P + P A + Q <= 0``;
      P solves ``A^T P + P A = -Q`` (:func:`control.lyap`).
    * ``r < rho^2``: the quadratic term is negative; P solves the Riccati
      equation ``A^T P + P A - P B (1/r - 1/rho^2) B^T P + Q = 0``
      (:func:`control.care`).

    The case ``r > rho^2`` (a bounded-real, H-infinity-type condition) is not
    solved by this version and raises ``NotImplementedError``.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2]); B = np.array([[0.], [1.]])
    >>> P = ah.design.solve_riccati_inequality(A, B, 2 * np.eye(2), rho=1.0, r=1.0)
    >>> ah.design.check_riccati_inequality(P, A, B, 2 * np.eye(2), 1.0, 1.0).holds
    True
    """
    A = _square(A, None, "A")
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, -1)
    Q = check_symmetric_positive_definite(_square(Q, n, "Q"), "Q")
    rho = check_positive(rho, "rho")
    r = check_positive(r, "r")
    ok, a = _is_hurwitz(A)
    if not ok:
        raise ValueError(f"A is not Hurwitz: its largest eigenvalue real part is {a:.6g} >= 0")
    if np.isclose(r, rho * rho, rtol=1e-12, atol=0.0):
        return solve_lyapunov(A, Q)
    coef = 1.0 / rho ** 2 - 1.0 / r
    if coef < 0:
        m = B.shape[1]
        P, _, _ = ct.care(A, B, Q, np.eye(m) / (-coef))
        P = np.asarray(P)
        return 0.5 * (P + P.T)
    raise NotImplementedError(
        f"r = {r:g} > rho^2 = {rho * rho:g}: the bounded-real case of (6) is not "
        "solved by this version; choose r <= rho^2")


@dataclass(frozen=True)
class InequalityCheck:
    """Outcome of checking a matrix inequality ``LHS(P) <= 0`` with ``P = P^T > 0``.

    Attributes
    ----------
    holds : bool
        True when P is symmetric, positive definite and the largest eigenvalue
        of the left side is <= the tolerance.
    max_eigenvalue : float
        Largest eigenvalue of the (symmetric part of the) left side; its sign
        is the margin, as LMI solvers report ``tmin``: negative means strictly
        feasible.
    min_eigenvalue_P : float
        Smallest eigenvalue of the symmetric part of P.
    symmetric : bool
        Whether P is symmetric (to rounding).
    inequality : str
        Which inequality was checked.
    reason : str
        Empty when it holds; otherwise which conditions failed.
    """

    holds: bool
    max_eigenvalue: float
    min_eigenvalue_P: float
    symmetric: bool
    inequality: str
    reason: str

    def __repr__(self) -> str:
        verdict = "holds" if self.holds else f"fails ({self.reason})"
        return (f"InequalityCheck({self.inequality}: {verdict}; "
                f"max eig of left side = {self.max_eigenvalue:.6g}, "
                f"min eig of P = {self.min_eigenvalue_P:.6g}, "
                f"symmetric = {self.symmetric})")


def _judge(P, lhs, tol, inequality) -> InequalityCheck:
    scale = max(1.0, float(np.abs(P).max()))
    symmetric = bool(np.allclose(P, P.T, rtol=0.0, atol=1e-12 * scale))
    Ps = 0.5 * (P + P.T)
    min_p = float(np.linalg.eigvalsh(Ps).min())
    max_l = float(np.linalg.eigvalsh(0.5 * (lhs + lhs.T)).max())
    reasons = []
    if not symmetric:
        reasons.append(f"P is not symmetric (max |P - P^T| = {np.abs(P - P.T).max():.6g})")
    if min_p <= 0:
        reasons.append(f"P is not positive definite (min eigenvalue {min_p:.6g})")
    if tol is None:   # strict inequality
        if max_l >= 0:
            reasons.append(f"left side of {inequality} is not negative definite "
                           f"(max eigenvalue {max_l:.6g})")
    elif max_l > tol * max(1.0, float(np.abs(lhs).max())):
        reasons.append(f"left side of {inequality} is not negative semidefinite "
                       f"(max eigenvalue {max_l:.6g})")
    return InequalityCheck(not reasons, max_l, min_p, symmetric, inequality,
                           "; ".join(reasons))


def check_riccati_inequality(P, A, B, Q, rho: float, r: float, *,
                             tol: float = 1e-9) -> InequalityCheck:
    """Check the Riccati-like inequality (6) of Theorem 1 for a given P.

    Parameters
    ----------
    P, A : array_like
        n x n matrices.
    B : array_like
        n x 1 (``e_n`` for the paper's error dynamics).
    Q : array_like
        n x n weighting matrix.
    rho, r : float
        Attenuation level and H-infinity gain, both > 0.
    tol : float, optional
        The left side may have eigenvalues up to ``tol`` times its largest
        entry (rounding); default 1e-9.

    Examples
    --------
    The paper's cart-pendulum design (Sect. 4.1):

    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2]); B = np.array([[0.], [1.]])
    >>> ah.design.check_riccati_inequality(
    ...     [[20, 2], [2, 6]], A, B, 2 * np.eye(2), rho=0.3, r=0.09).holds
    True
    """
    A = _square(A, None, "A")
    n = A.shape[0]
    P = _square(P, n, "P")
    B = np.asarray(B, dtype=float).reshape(n, -1)
    Q = _square(Q, n, "Q")
    rho = check_positive(rho, "rho")
    r = check_positive(r, "r")
    coef = 1.0 / rho ** 2 - 1.0 / r
    lhs = A.T @ P + P @ A + Q + coef * (P @ B @ B.T @ P)
    return _judge(P, lhs, tol, "(6)")


def check_lyapunov_inequality(P, A) -> InequalityCheck:
    """Check that ``P = P^T > 0`` and ``A^T P + P A < 0`` (Theorem 2).

    Theorem 2 needs ``A^T P + P A = -W`` with W positive definite, so the
    inequality is strict: the largest eigenvalue of the left side must be
    negative.

    Examples
    --------
    The matrix printed in Sect. 4.2 is not symmetric:

    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2, 2])
    >>> check = ah.design.check_lyapunov_inequality(
    ...     [[5, 0, 0], [0, 5, 0], [10, 0, 5]], A)
    >>> check.holds, check.symmetric
    (False, False)
    """
    A = _square(A, None, "A")
    P = _square(P, A.shape[0], "P")
    return _judge(P, A.T @ P + P @ A, None, "A^T P + P A < 0")
