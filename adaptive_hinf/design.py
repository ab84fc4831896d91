"""Gain design: K, P and the matrix inequalities of Theorems 1 and 2.

Notation of the paper: ``Lambda`` is the n x n shift matrix, ``B = e_n``,
``A = Lambda - B K^T`` must be Hurwitz; Theorem 1 needs a symmetric
positive-definite P with the Riccati-like inequality (6)

    A^T P + P A + Q + P B (1/rho^2 - 1/r) B^T P <= 0,

and Theorem 2 a P = P^T > 0 with ``A^T P + P A = -W``, ``W > 0``.

Inequality (6) changes character with the sign of ``c = 1/rho^2 - 1/r``:

* ``c < 0`` (``r < rho^2``): the quadratic term is negative, an LQR-type
  Riccati inequality, solvable for every Hurwitz A;
* ``c = 0`` (``r = rho^2``, the paper's choice): the Lyapunov inequality
  ``A^T P + P A + Q <= 0``, solvable for every Hurwitz A;
* ``c > 0`` (``r > rho^2``): the bounded-real lemma.  With ``G(s) =
  Q^{1/2} (sI - A)^{-1} B`` a P exists iff A is Hurwitz and
  ``||G||_inf <= 1/sqrt(c)`` (:func:`hinf_norm`); equivalently
  ``rho >= rho_min(r) = sqrt(r N^2 / (r + N^2))`` with ``N = ||G||_inf``
  (:func:`smallest_attenuation`).

:func:`solve_riccati_inequality` solves all three (Riccati / Lyapunov
equations), :func:`check_riccati_inequality` judges a given P, and, with the
``lmi`` extra (cvxpy), :func:`lmi_synthesis` and :func:`smallest_attenuation`
solve the same problem as linear matrix inequalities.
"""

from __future__ import annotations

import importlib
import warnings
from dataclasses import dataclass
from typing import Literal, overload

import control as ct
import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from ._checks import MAX_ORDER, as_real_array, check_integer, check_positive

__all__ = ["companion", "closed_loop_matrix", "hurwitz_gain", "solve_lyapunov",
           "solve_riccati_inequality", "check_riccati_inequality",
           "check_lyapunov_inequality", "check_symmetric_positive_definite",
           "InequalityCheck", "hinf_norm", "lmi_synthesis", "smallest_attenuation",
           "sliding_surface_roots", "HinfDesign", "check_poles"]




def companion(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The shift matrix ``Lambda`` and ``B = e_n`` of the error dynamics (3).

    Parameters
    ----------
    n : int
        Plant order, an integer in ``[1, 1000]``.

    Returns
    -------
    Lam : numpy.ndarray
        The n x n shift matrix ``Lambda`` (ones on the superdiagonal).
    B : numpy.ndarray
        The n x 1 input matrix ``e_n`` (a one in the last row).

    Raises
    ------
    ValueError
        If n is not an integer (a bool is refused), is below 1 or above 1000.

    See Also
    --------
    adaptive_hinf.design.closed_loop_matrix : ``A = Lambda - B K^T`` for a gain K.
    adaptive_hinf.design.hurwitz_gain : K placing the eigenvalues of that A.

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
    check_integer(n, "order n", 1, MAX_ORDER)
    Lam = np.eye(n, k=1)
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    return Lam, B


def as_gain(K, n: int | None = None) -> np.ndarray:
    """``K`` as a gain vector (of n entries when n is given), or a ValueError naming K."""
    K = as_real_array(K, "gain K")
    if K.ndim == 2 and 1 in K.shape:
        K = K.ravel()
    if K.ndim != 1 or (n is not None and K.shape[0] != n):
        want = f"({n},)" if n is not None else "(n,)"
        raise ValueError(f"gain K must have shape {want}, got {np.shape(K)}")
    if K.shape[0] == 0:
        raise ValueError("gain K must have at least one entry (one per state)")
    if not np.all(np.isfinite(K)):
        raise ValueError(f"gain K must be finite, got {K}")
    return K


def closed_loop_matrix(K: ArrayLike) -> np.ndarray:
    """``A = Lambda - B K^T`` for the gain vector K (length n).

    Parameters
    ----------
    K : array_like
        Gain vector of n finite entries, n >= 1 (a 1 x n or n x 1 array is
        taken as a vector).

    Returns
    -------
    numpy.ndarray
        A, n x n, in companion form: last row ``-K``.

    Raises
    ------
    ValueError
        If K is not a non-empty vector of finite real numbers.

    See Also
    --------
    adaptive_hinf.design.companion : ``Lambda`` and ``B`` themselves.
    adaptive_hinf.design.hurwitz_gain : a K making this A Hurwitz.
    adaptive_hinf.design.solve_riccati_inequality : P for this A, from (6).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.design.closed_loop_matrix([2, 2])
    array([[ 0.,  1.],
           [-2., -2.]])
    """
    K = as_gain(K)
    Lam, B = companion(K.shape[0])
    return Lam - B @ K[None, :]


def hurwitz_gain(n: int, poles: ArrayLike) -> np.ndarray:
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

    Raises
    ------
    ValueError
        If n is not an integer in ``[1, 1000]``, or ``poles`` is not n finite
        numbers with negative real parts.

    See Also
    --------
    adaptive_hinf.design.closed_loop_matrix : the A this K makes.
    adaptive_hinf.design.companion : ``Lambda`` and ``B`` of the placement.
    control.place : the pole placement used for distinct poles.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.design.hurwitz_gain(2, [-1 + 1j, -1 - 1j])   # the paper's K = [2, 2]
    array([2., 2.])
    """
    Lam, B = companion(n)
    if poles is None or isinstance(poles, str):
        raise ValueError(f"poles must be {n} numbers, got {poles!r}")
    try:
        poles = np.atleast_1d(np.asarray(poles, dtype=complex))
    except (TypeError, ValueError):
        raise ValueError(f"poles must be {n} numbers, got {poles!r}") from None
    if poles.shape != (n,):
        raise ValueError(f"poles must hold {n} values, got {poles.shape[0]}")
    if not np.all(np.isfinite(poles)) or np.any(poles.real >= 0):
        raise ValueError(f"poles must be finite with negative real part, got {poles}")
    if len(np.unique(np.round(poles, 12))) < n:
        K = ct.acker(Lam, B, poles)
    else:
        K = ct.place(Lam, B, poles)
    return np.real_if_close(np.asarray(K)).astype(float).ravel()


def square_matrix(M, n: int | None, what: str) -> np.ndarray:
    """``M`` as a square (n x n when n is given) real matrix, or a ValueError naming ``what``."""
    M = np.atleast_2d(as_real_array(M, what))
    if M.ndim != 2 or M.shape[0] != M.shape[1] or (n is not None and M.shape[0] != n):
        want = f"({n}, {n})" if n is not None else "square"
        raise ValueError(f"{what} must be {want}, got shape {np.shape(M)}")
    if M.size == 0:
        raise ValueError(f"{what} must not be empty")
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{what} must be finite")
    return M


def gain_and_P(K, P, what: str = "P") -> tuple[np.ndarray, np.ndarray]:
    """K as a gain vector of n entries and P as an n x n matrix of the same
    order n, or ``ValueError`` blaming the quantity that is wrong: K's own
    shape (``as_gain``), P's own shape (``square_matrix``), or, when each
    is well formed but they disagree, both, saying that they must be for the
    same plant order."""
    K = as_gain(K)
    M = square_matrix(P, None, what)
    n, m = K.shape[0], M.shape[0]
    if m != n:
        raise ValueError(
            f"K has {n} entr{'y' if n == 1 else 'ies'} but {what} is {m} x {m}: K and "
            f"{what} are for a plant of order n (one gain per state, {what} n x n); give "
            f"both for the plant's order (K of {m} entries for this {what}, or {what} "
            f"{n} x {n} for this K)")
    return K, M


def _input_matrix(B, n: int) -> np.ndarray:
    """B as an n x m matrix (a vector of n values is a column), finite."""
    B = as_real_array(B, "B")
    if B.ndim <= 1:
        B = B.reshape(-1, 1)
    if B.ndim != 2 or B.shape[0] != n or B.shape[1] == 0:
        raise ValueError(f"B must have shape ({n}, m) with m >= 1 (or be a vector of "
                         f"{n} values), got shape {np.shape(B)}")
    if not np.all(np.isfinite(B)):
        raise ValueError("B must be finite")
    return B


def check_symmetric_positive_definite(M: ArrayLike, what: str) -> np.ndarray:
    """Return M if it is symmetric positive definite, else raise ``ValueError``
    naming ``what``.

    Symmetry is judged to an absolute tolerance of ``1e-12 max(1, max |M|)``;
    positive definiteness by the smallest eigenvalue of M, which must be > 0.

    Parameters
    ----------
    M : array_like
        A finite, non-empty square matrix.
    what : str
        The matrix's name, used in the error messages (``'Q'``, ``'W'``).

    Returns
    -------
    numpy.ndarray
        M as a float array, unchanged.

    Raises
    ------
    ValueError
        If ``what`` is not a string, or M is not a finite non-empty square
        matrix, not symmetric, or not positive definite (the message gives
        the asymmetry or the smallest eigenvalue).

    See Also
    --------
    adaptive_hinf.design.check_riccati_inequality : judges P together with (6).
    adaptive_hinf.design.solve_lyapunov : checks its W with this function.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.design.check_symmetric_positive_definite([[2.0, 1.0], [1.0, 2.0]], "Q")
    array([[2., 1.],
           [1., 2.]])
    >>> ah.design.check_symmetric_positive_definite([[1.0, 2.0], [2.0, 1.0]], "Q")
    Traceback (most recent call last):
    ...
    ValueError: Q must be positive definite: its smallest eigenvalue is -1
    """
    if not isinstance(what, str):
        raise ValueError(f"what must be a string naming the matrix, got {what!r}")
    M = square_matrix(M, None, what)
    scale = max(1.0, float(np.abs(M).max()))
    if not np.allclose(M, M.T, rtol=0.0, atol=1e-12 * scale):
        raise ValueError(f"{what} must be symmetric: max |{what} - {what}^T| = "
                         f"{np.abs(M - M.T).max():.6g}")
    lam = float(np.linalg.eigvalsh(M).min())
    if lam <= 0:
        raise ValueError(f"{what} must be positive definite: its smallest eigenvalue is {lam:.6g}")
    return M


def _check_semidefinite(M, what: str) -> None:
    """Refuse a non-symmetric or indefinite (beyond rounding) M."""
    scale = max(1.0, float(np.abs(M).max()))
    if not np.allclose(M, M.T, rtol=0.0, atol=1e-12 * scale):
        raise ValueError(f"{what} must be symmetric: max |{what} - {what}^T| = "
                         f"{np.abs(M - M.T).max():.6g}")
    lam = float(np.linalg.eigvalsh(0.5 * (M + M.T)).min())
    if lam < -1e-12 * scale:
        raise ValueError(f"{what} must be positive semidefinite: its smallest eigenvalue "
                         f"is {lam:.6g}")


def _is_hurwitz(A) -> tuple[bool, float]:
    """Whether every eigenvalue of A has real part < 0, beyond rounding
    (``-1e-12 ||A||``): an eigenvalue on the imaginary axis computed as
    ``-1e-16`` does not count as stable."""
    a = float(np.max(np.linalg.eigvals(A).real))
    return a < -1e-12 * float(np.linalg.norm(A, 2)), a


def _require_hurwitz(A) -> None:
    ok, a = _is_hurwitz(A)
    if not ok:
        raise ValueError(f"A is not Hurwitz: its largest eigenvalue real part is {a:.6g}, "
                         "not < 0 (to rounding)")


def solve_lyapunov(A: ArrayLike, W: ArrayLike) -> np.ndarray:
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
        If A or W is not a finite square matrix of the same order, A is not
        Hurwitz, or W is not symmetric positive definite.

    See Also
    --------
    adaptive_hinf.design.check_lyapunov_inequality : judge the P it returns.
    adaptive_hinf.adaptive_controller : the Theorem 2 controller built on P.
    control.lyap : the solver used.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2, 2])
    >>> P = ah.design.solve_lyapunov(A, np.eye(3))
    >>> bool(np.allclose(A.T @ P + P @ A, -np.eye(3)))
    True
    """
    A = square_matrix(A, None, "A")
    W = square_matrix(W, A.shape[0], "W")
    _require_hurwitz(A)
    check_symmetric_positive_definite(W, "W")
    P = np.asarray(ct.lyap(A.T, W))
    return 0.5 * (P + P.T)


def _weight_sqrt(Q) -> np.ndarray:
    """Symmetric square root of a symmetric positive-semidefinite Q."""
    lam, V = np.linalg.eigh(0.5 * (Q + Q.T))
    return (V * np.sqrt(np.clip(lam, 0.0, None))) @ V.T


def _sigma_max(A, B, Qh, w: float) -> float:
    n = A.shape[0]
    G = Qh @ np.linalg.solve(1j * w * np.eye(n) - A, B)
    return float(np.linalg.svd(G, compute_uv=False)[0])


def _hinf_norm(A, B, Q, rtol: float = 1e-10) -> tuple[float, float]:
    """``(||Q^{1/2}(sI - A)^{-1} B||_inf, peak frequency)`` for Hurwitz A.

    The two-step algorithm of Boyd, Balakrishnan, Bruinsma and Steinbuch: a
    level ``g`` is exceeded by the largest singular value exactly between
    consecutive frequencies ``w`` at which the Hamiltonian
    ``[[A, B B^T / g^2], [-Q, -A^T]]`` has the eigenvalue ``j w``; the
    midpoints of those intervals give a better lower bound, until no level
    above the lower bound is crossed.  Candidate frequencies are taken
    generously (eigenvalues near the axis): an extra candidate only splits an
    interval, whose midpoints still lie inside it, so the bound stays valid.
    """
    if not np.any(B) or not np.any(Q):
        return 0.0, 0.0
    Qh = _weight_sqrt(Q)
    poles = np.linalg.eigvals(A)
    scale = max(1e-12, float(np.abs(poles).max()))
    cand = np.concatenate([[0.0], np.abs(poles), np.abs(poles.imag),
                           np.geomspace(1e-3 * scale, 1e3 * scale, 61)])
    vals = [_sigma_max(A, B, Qh, w) for w in cand]
    k = int(np.argmax(vals))
    lb, w_peak = vals[k], float(cand[k])
    if lb == 0.0:
        return 0.0, 0.0
    BB = B @ B.T
    for _ in range(100):
        g = (1.0 + 2.0 * rtol) * lb
        H = np.block([[A, BB / g ** 2], [-Q, -A.T]])
        ev = np.linalg.eigvals(H)
        hscale = max(1.0, float(np.abs(ev).max()))
        near = ev[np.abs(ev.real) <= 1e-5 * hscale]
        ws = np.unique(np.round(np.abs(near.imag), 14))
        if ws.size == 0:
            break
        mids = ws if ws.size == 1 else np.concatenate([ws, 0.5 * (ws[:-1] + ws[1:])])
        vals = [_sigma_max(A, B, Qh, w) for w in mids]
        k = int(np.argmax(vals))
        if vals[k] <= lb * (1.0 + rtol):
            break
        lb, w_peak = vals[k], float(mids[k])
    return float(lb), w_peak


@overload
def hinf_norm(A: ArrayLike, B: ArrayLike, Q: ArrayLike, *,
              return_frequency: Literal[False] = ...) -> float: ...


@overload
def hinf_norm(A: ArrayLike, B: ArrayLike, Q: ArrayLike, *,
              return_frequency: Literal[True]) -> tuple[float, float]: ...


@overload
def hinf_norm(A: ArrayLike, B: ArrayLike, Q: ArrayLike, *,
              return_frequency: bool = ...) -> float | tuple[float, float]: ...


def hinf_norm(A: ArrayLike, B: ArrayLike, Q: ArrayLike, *,
              return_frequency: bool = False) -> float | tuple[float, float]:
    """H-infinity norm of ``G(s) = Q^{1/2} (sI - A)^{-1} B``.

    This is the quantity that decides (6) when ``r > rho^2``: with ``c = 1/rho^2
    - 1/r > 0`` a P exists iff A is Hurwitz and ``hinf_norm(A, B, Q) <=
    1/sqrt(c)`` (bounded-real lemma).  Computed without slycot, by the
    Boyd-Balakrishnan-Bruinsma-Steinbuch iteration on the imaginary-axis
    eigenvalues of the Hamiltonian ``[[A, B B^T/g^2], [-Q, -A^T]]``, to a
    relative accuracy of about 1e-10.

    Parameters
    ----------
    A : array_like
        Hurwitz n x n matrix.
    B : array_like
        n x m input matrix.
    Q : array_like
        Symmetric positive-semidefinite n x n weight (``C^T C`` of the
        output ``C = Q^{1/2}``).
    return_frequency : bool, optional
        Also return the frequency (rad/s) at which the peak is attained (a
        flat maximum: the frequency is accurate to about 1e-5 relative).

    Returns
    -------
    float or (float, float)
        The norm, or ``(norm, frequency)``.

    Raises
    ------
    ValueError
        If A is not Hurwitz (the norm is then infinite or undefined), a
        matrix is not finite or of the wrong shape, or Q is not symmetric
        positive semidefinite.

    See Also
    --------
    adaptive_hinf.design.smallest_attenuation : rho_min from this norm.
    adaptive_hinf.design.solve_riccati_inequality : where the norm decides (6).

    Examples
    --------
    The cart-pendulum design (Sect. 4.1): ``|G(jw)|^2 = 2 (1 + w^2)/(w^4 + 4)``
    peaks at ``w^2 = sqrt(5) - 1`` with value ``(1 + sqrt(5))/4``:

    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2]); B = np.array([[0.], [1.]])
    >>> N, w = ah.design.hinf_norm(A, B, 2 * np.eye(2), return_frequency=True)
    >>> round(N ** 2, 9), round(float(1 + np.sqrt(5)) / 4, 9)
    (0.809016994, 0.809016994)
    >>> round(w, 3), round(float(np.sqrt(np.sqrt(5) - 1)), 3)
    (1.112, 1.112)
    """
    A = square_matrix(A, None, "A")
    n = A.shape[0]
    B = _input_matrix(B, n)
    Q = square_matrix(Q, n, "Q")
    _check_semidefinite(Q, "Q")
    _require_hurwitz(A)
    N, w = _hinf_norm(A, B, Q)
    return (N, w) if return_frequency else N


def _coefficient(rho: float, r: float) -> float:
    """``1/rho^2 - 1/r``, or ``ValueError`` naming rho or r when a term
    overflows (rho or r so small that the inequality has no finite meaning)."""
    with np.errstate(over="ignore", divide="ignore"):
        a, b = np.float64(1.0) / np.float64(rho) ** 2, np.float64(1.0) / np.float64(r)
    if not np.isfinite(a):
        raise ValueError(f"rho = {rho!r} is too small: 1/rho^2 overflows")
    if not np.isfinite(b):
        raise ValueError(f"r = {r!r} is too small: 1/r overflows")
    return 1.0 / rho ** 2 - 1.0 / r


def _rho_min(N: float, r: float) -> float:
    """Smallest rho for which (6) is feasible, given ``N = ||G||_inf`` and r."""
    return float(np.sqrt(r * N * N / (r + N * N))) if N > 0 else 0.0


def _hamiltonian_riccati(A, B, Q, c: float) -> np.ndarray:
    """Stabilizing solution from the stable invariant subspace [U1; U2] of the
    Hamiltonian ``[[A, c B B^T], [-Q, -A^T]]`` (ordered real Schur form):
    ``P = U2 U1^{-1}``."""
    n = A.shape[0]
    H = np.block([[A, c * (B @ B.T)], [-Q, -A.T]])
    T, U, sdim = scipy.linalg.schur(H, output="real", sort="lhp")
    if sdim != n:
        raise np.linalg.LinAlgError(f"Hamiltonian has {sdim} stable eigenvalues, not {n}")
    return np.linalg.solve(U[:n, :n].T, U[n:, :n].T).T


def _stabilizing_riccati(A, B, Q, c: float) -> np.ndarray | None:
    """Stabilizing solution of ``A^T P + P A + Q + c P B B^T P = 0`` (c != 0),
    or None when it does not exist (Hamiltonian eigenvalues on the imaginary
    axis).  :func:`control.care` with ``R = -I/c`` (indefinite for c > 0)
    first; scipy without balancing and the Hamiltonian's Schur form as
    fall-backs (scipy's balancing overflows on subnormal entries)."""
    m = B.shape[1]
    R = -np.eye(m) / c
    # entries 1e-100 times smaller than the largest are rounding noise to every
    # solver, but overflow scipy's balancing: drop them
    As, Bs, Qs = (np.where(np.abs(M) > 1e-100 * np.abs(M).max(), M, 0.0) if np.any(M) else M
                  for M in (A, B, Q))
    attempts = (lambda: ct.care(As, Bs, Qs, R)[0],
                lambda: scipy.linalg.solve_continuous_are(As, Bs, Qs, R, balanced=False),
                lambda: _hamiltonian_riccati(As, Bs, Qs, c))
    for attempt in attempts:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                P = np.asarray(attempt(), dtype=float)
        except (ValueError, np.linalg.LinAlgError, ArithmeticError):
            continue
        P = 0.5 * (P + P.T)
        if not np.all(np.isfinite(P)):
            continue
        if np.max(np.linalg.eigvals(A + c * B @ B.T @ P).real) >= 0:
            continue
        sym, quad = A.T @ P + P @ A, P @ B @ B.T @ P
        scale = np.linalg.norm(sym, 2) + np.linalg.norm(Q, 2) + abs(c) * np.linalg.norm(quad, 2)
        if np.linalg.norm(sym + Q + c * quad, 2) > 1e-8 * scale:
            continue
        return P
    return None


def solve_riccati_inequality(A: ArrayLike, B: ArrayLike, Q: ArrayLike, rho: float,
                             r: float) -> np.ndarray:
    """The smallest symmetric positive-definite P satisfying (6).

    With ``c = 1/rho^2 - 1/r``, P solves (6) with equality and is the
    stabilizing solution (``A + c B B^T P`` Hurwitz); every other solution P'
    of (6) satisfies ``P' >= P``.

    * ``r < rho^2`` (``c < 0``): the Riccati equation
      ``A^T P + P A - P B (1/r - 1/rho^2) B^T P + Q = 0`` (:func:`control.care`).
    * ``r = rho^2`` (``c = 0``): the Lyapunov equation ``A^T P + P A = -Q``
      (:func:`control.lyap`).
    * ``r > rho^2`` (``c > 0``, bounded real): the Riccati equation with the
      indefinite weight ``R = -I/c`` (:func:`control.care`).  It is solvable
      iff ``||Q^{1/2}(sI - A)^{-1} B||_inf <= 1/sqrt(c)`` (:func:`hinf_norm`);
      on the boundary itself P is the limit from inside, and (6) holds only
      without margin.

    The result is verified with :func:`check_riccati_inequality` before it is
    returned.

    Parameters
    ----------
    A : array_like
        n x n, Hurwitz (Theorem 1's ``A = Lambda - B K^T``; for ``r >= rho^2``
        Hurwitz A is also necessary for (6)).
    B : array_like
        n x m (``e_n`` for the paper's error dynamics).
    Q : array_like
        Symmetric positive-definite n x n weight.
    rho, r : float
        Attenuation level and H-infinity gain, both > 0.

    Returns
    -------
    numpy.ndarray
        P, symmetric positive definite, n x n.

    Raises
    ------
    ValueError
        If the inputs are invalid, A is not Hurwitz, or (for ``r > rho^2``)
        the H-infinity norm is too large: the message gives the norm, the
        bound ``1/sqrt(1/rho^2 - 1/r)``, the smallest feasible rho for this r
        and the largest feasible r for this rho.  Also when (rho, r) lies on
        the boundary of feasibility to rounding, or the computed P fails the
        final check (numerical trouble).

    See Also
    --------
    adaptive_hinf.design.check_riccati_inequality : judge a given P against (6).
    adaptive_hinf.design.lmi_synthesis : the same problem as an LMI (cvxpy).
    adaptive_hinf.design.smallest_attenuation : the smallest feasible rho for r.
    adaptive_hinf.hinf_controller : the Theorem 1 controller built on P.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2]); B = np.array([[0.], [1.]])
    >>> Q = 2 * np.eye(2)
    >>> P = ah.design.solve_riccati_inequality(A, B, Q, rho=1.0, r=1.0)
    >>> ah.design.check_riccati_inequality(P, A, B, Q, 1.0, 1.0).holds
    True

    ``r > rho^2`` is feasible while ``||G||_inf = 0.8995`` stays below
    ``1/sqrt(1/rho^2 - 1/r)``:

    >>> P = ah.design.solve_riccati_inequality(A, B, Q, rho=0.3, r=0.1)
    >>> ah.design.check_riccati_inequality(P, A, B, Q, 0.3, 0.1).holds
    True
    >>> ah.design.solve_riccati_inequality(A, B, Q, rho=0.3, r=1.0)
    Traceback (most recent call last):
    ...
    ValueError: (6) has no solution for rho = 0.3, r = 1: ...
    """
    A = square_matrix(A, None, "A")
    n = A.shape[0]
    B = _input_matrix(B, n)
    Q = check_symmetric_positive_definite(square_matrix(Q, n, "Q"), "Q")
    rho = check_positive(rho, "rho")
    r = check_positive(r, "r")
    _coefficient(rho, r)
    _require_hurwitz(A)
    P: np.ndarray | None
    if np.isclose(r, rho * rho, rtol=1e-12, atol=0.0):
        P = solve_lyapunov(A, Q)
        c = 0.0
    else:
        c = 1.0 / rho ** 2 - 1.0 / r
        P = None
        if c > 0:
            N, w = _hinf_norm(A, B, Q)
            bound = 1.0 / np.sqrt(c)
            if N > bound * (1.0 + 1e-8):
                r_max = rho * rho * N * N / (N * N - rho * rho)
                raise ValueError(
                    f"(6) has no solution for rho = {rho:g}, r = {r:g}: with "
                    f"1/rho^2 - 1/r = {c:.6g} > 0 the H-infinity norm of "
                    f"Q^(1/2)(sI - A)^(-1)B must not exceed 1/sqrt(1/rho^2 - 1/r) = "
                    f"{bound:.6g}, but it is {N:.6g} (peak at {w:.4g} rad/s); "
                    f"for this r choose rho >= {_rho_min(N, r):.6g}, for this rho "
                    f"choose r <= {r_max:.6g}")
            # on the boundary the stabilizing solution is approached from inside
            for shrink in (0.0, 1e-12, 1e-10, 1e-8):
                P = _stabilizing_riccati(A, B, Q, c * (1.0 - shrink))
                if P is not None and check_riccati_inequality(P, A, B, Q, rho, r).holds:
                    break
            if P is None:
                raise ValueError(
                    f"(6) for rho = {rho:g}, r = {r:g} is on the boundary of "
                    f"feasibility: the H-infinity norm {N:.10g} equals the bound "
                    f"1/sqrt(1/rho^2 - 1/r) = {bound:.10g} to rounding and no P with "
                    "a usable margin exists; move (rho, r) into the feasible region")
        else:
            P = _stabilizing_riccati(A, B, Q, c)
            if P is None:   # not expected for Hurwitz A and Q > 0
                raise ValueError(f"the Riccati equation of (6) for rho = {rho:g}, "
                                 f"r = {r:g} has no stabilizing solution")
    check = check_riccati_inequality(P, A, B, Q, rho, r)
    if not check.holds:
        raise ValueError(f"the computed P does not satisfy (6) for rho = {rho:g}, "
                         f"r = {r:g} (numerical trouble): {check.reason}")
    return P


@dataclass(frozen=True)
class InequalityCheck:
    """Outcome of checking a matrix inequality ``LHS(P) <= 0`` with ``P = P^T > 0``.

    Made by :func:`~adaptive_hinf.design.check_riccati_inequality` and
    :func:`~adaptive_hinf.design.check_lyapunov_inequality`; the fields are
    kept as attributes of the same names.

    Parameters
    ----------
    holds : bool
        True when P is symmetric, positive definite and the largest eigenvalue
        of the left side is <= the tolerance (< 0 for a strict inequality).
    max_eigenvalue : float
        Largest eigenvalue of the (symmetric part of the) left side.  Negative
        means that the inequality holds strictly, with that much to spare.
    min_eigenvalue_P : float
        Smallest eigenvalue of the symmetric part of P.
    symmetric : bool
        Whether P is symmetric (to rounding).
    inequality : str
        Which inequality was checked.
    reason : str
        Empty when it holds; otherwise which conditions failed.

    Attributes
    ----------
    margin : float
        (property) The worst eigenvalue of the whole system, as ``feasp``'s
        ``tmin``.

    See Also
    --------
    adaptive_hinf.design.check_riccati_inequality : the check of (6), Theorem 1.
    adaptive_hinf.design.check_lyapunov_inequality : the check of Theorem 2.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2])
    >>> check = ah.design.check_lyapunov_inequality(np.array([[3.0, 0.5], [0.5, 0.5]]), A)
    >>> check.holds, check.symmetric, check.inequality
    (True, True, 'A^T P + P A < 0')
    >>> round(check.margin, 4), check.reason
    (-0.382, '')
    """

    holds: bool
    max_eigenvalue: float
    min_eigenvalue_P: float
    symmetric: bool
    inequality: str
    reason: str

    @property
    def margin(self) -> float:
        """The worst eigenvalue of the whole system ``LHS(P) <= 0, -P < 0``.

        That is ``max(max_eigenvalue, -min_eigenvalue_P)``, as LMI Lab's
        ``feasp`` reports ``tmin``: negative means strictly feasible, zero
        feasible without margin, positive infeasible for this P.

        See Also
        --------
        adaptive_hinf.design.check_riccati_inequality : The check of (6), Theorem 1.
        adaptive_hinf.design.check_lyapunov_inequality : The check of Theorem 2.

        Examples
        --------
        >>> import numpy as np
        >>> import adaptive_hinf as ah
        >>> A = ah.design.closed_loop_matrix([2, 2])
        >>> ok = ah.design.check_lyapunov_inequality(np.array([[3.0, 0.5], [0.5, 0.5]]), A)
        >>> round(ok.margin, 4), round(ok.max_eigenvalue, 4)
        (-0.382, -0.382)
        >>> bad = ah.design.check_lyapunov_inequality(-np.eye(2), A)  # P < 0
        >>> bad.holds, round(bad.margin, 4)
        (False, 4.2361)
        """
        return float(max(self.max_eigenvalue, -self.min_eigenvalue_P))

    def __repr__(self) -> str:
        verdict = "holds" if self.holds else f"fails ({self.reason})"
        return (f"InequalityCheck({self.inequality}: {verdict}; "
                f"margin (tmin) = {self.margin:.6g}, "
                f"max eig of left side = {self.max_eigenvalue:.6g}, "
                f"min eig of P = {self.min_eigenvalue_P:.6g}, "
                f"symmetric = {self.symmetric})")


def _judge(P, lhs, tol, inequality, scale: float | None = None) -> InequalityCheck:
    pscale = max(1.0, float(np.abs(P).max()))
    symmetric = bool(np.allclose(P, P.T, rtol=0.0, atol=1e-12 * pscale))
    Ps = 0.5 * (P + P.T)
    min_p = float(np.linalg.eigvalsh(Ps).min())
    max_l = float(np.linalg.eigvalsh(0.5 * (lhs + lhs.T)).max())
    if scale is None:
        scale = max(1.0, float(np.abs(lhs).max()))
    reasons = []
    if not symmetric:
        reasons.append(f"P is not symmetric (max |P - P^T| = {np.abs(P - P.T).max():.6g})")
    if not min_p > 0:
        reasons.append(f"P is not positive definite (min eigenvalue {min_p:.6g})")
    if tol is None:   # strict inequality
        if not max_l < 0:
            reasons.append(f"left side of {inequality} is not negative definite "
                           f"(max eigenvalue {max_l:.6g})")
    elif not max_l <= tol * scale:
        reasons.append(f"left side of {inequality} is not negative semidefinite "
                       f"(max eigenvalue {max_l:.6g})")
    return InequalityCheck(not reasons, max_l, min_p, symmetric, inequality,
                           "; ".join(reasons))


def check_riccati_inequality(P: ArrayLike, A: ArrayLike, B: ArrayLike, Q: ArrayLike,
                             rho: float, r: float, *,
                             tol: float = 1e-9) -> InequalityCheck:
    """Check the Riccati-like inequality (6) of Theorem 1 for a given P.

    (6) holds when P is symmetric and positive definite and the largest
    eigenvalue of ``A^T P + P A + Q + (1/rho^2 - 1/r) P B B^T P`` is <= 0, up
    to rounding.  A non-symmetric or indefinite P does not hold, whatever the
    left side.

    Parameters
    ----------
    P, A : array_like
        n x n matrices.
    B : array_like
        n x m (``e_n`` for the paper's error dynamics).
    Q : array_like
        n x n weighting matrix.
    rho, r : float
        Attenuation level and H-infinity gain, both > 0.
    tol : float, optional
        Relative rounding allowance: the left side may have eigenvalues up to
        ``tol`` times the size of its terms, ``||A^T P + P A|| + ||Q|| +
        |1/rho^2 - 1/r| ||P B B^T P||`` (spectral norms); default 1e-9.  Use
        ``tol=0`` for the exact non-strict inequality.

    Returns
    -------
    InequalityCheck
        ``.holds``, ``.max_eigenvalue`` (of the left side), ``.margin`` (the
        sign of the worst eigenvalue, as ``feasp``'s ``tmin``),
        ``.min_eigenvalue_P``, ``.symmetric``, ``.reason``.

    Raises
    ------
    ValueError
        If a matrix is not finite, not square or of the wrong shape, rho, r
        or tol is not a finite number (> 0, > 0, >= 0), 1/rho^2 or 1/r
        overflows, or the left side of (6) overflows.

    See Also
    --------
    adaptive_hinf.design.solve_riccati_inequality : the smallest P satisfying (6).
    adaptive_hinf.design.check_lyapunov_inequality : the same check for Theorem 2.
    adaptive_hinf.design.InequalityCheck : the result returned.

    Examples
    --------
    The paper's cart-pendulum design (Sect. 4.1):

    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2]); B = np.array([[0.], [1.]])
    >>> check = ah.design.check_riccati_inequality(
    ...     [[20, 2], [2, 6]], A, B, 2 * np.eye(2), rho=0.3, r=0.09)
    >>> check.holds, round(check.margin, 5)
    (True, -4.7889)
    >>> ah.design.check_riccati_inequality(
    ...     [[20, 2], [2, 6]], A, B, 2 * np.eye(2), rho=0.3, r=1.0).holds
    False
    """
    A = square_matrix(A, None, "A")
    n = A.shape[0]
    P = square_matrix(P, n, "P")
    B = _input_matrix(B, n)
    Q = square_matrix(Q, n, "Q")
    rho = check_positive(rho, "rho")
    r = check_positive(r, "r")
    if tol is None:
        raise ValueError("tol must be a finite number >= 0, got None")
    tol = check_positive(tol, "tol", allow_zero=True)
    coef = _coefficient(rho, r)
    with np.errstate(over="ignore", invalid="ignore"):
        sym = A.T @ P + P @ A
        quad = P @ B @ B.T @ P
        lhs = sym + Q + coef * quad
        if not (np.all(np.isfinite(lhs)) and np.all(np.isfinite(quad))):
            raise ValueError("the left side of (6) overflows: the entries of P, A, B or Q "
                             "are too large (scale the problem)")
        scale = (np.linalg.norm(sym, 2) + np.linalg.norm(Q, 2)
                 + abs(coef) * np.linalg.norm(quad, 2))
    return _judge(P, lhs, tol, "(6)", scale=float(scale))


def riccati_admissible(P: np.ndarray, A: np.ndarray, B: np.ndarray, r: float, *,
                        rho: float | None = None,
                        Q: np.ndarray | None = None) -> InequalityCheck:
    """Whether (6) can hold for this P and r, for some rho > 0 and Q > 0 not given.

    (6) reads ``A^T P + P A + Q + (1/rho^2 - 1/r) P B B^T P <= 0``.  Written as

        S(P) + Q + (1/rho^2) P B B^T P <= 0,   S(P) = A^T P + P A - P B B^T P / r,

    its last two terms are ``Q > 0`` and ``P B B^T P / rho^2 >= 0``, so (6)
    gives ``S(P) <= -Q < 0``: **S(P) negative definite is necessary**, for every
    rho and Q.  It is also sufficient for some pair: with ``S(P) <= -mu I``
    (``mu > 0``), ``Q = mu/2 I`` and any ``rho^2 >= 2 ||P B||^2 / mu`` satisfy (6).
    So with neither given, the check is ``S(P) < 0`` (strict); with rho given
    and Q free, the same argument on ``A^T P + P A + (1/rho^2 - 1/r) P B B^T P
    < 0`` (Q can be any ``0 < Q <=`` minus that); with Q given and rho free,
    ``A^T P + P A + Q - P B B^T P / r <= 0`` (the limit rho -> infinity; a
    necessary condition); with both given, (6) itself
    (:func:`check_riccati_inequality`).

    P, A, B are finite arrays of matching shapes; ``r > 0``.
    """
    if rho is not None and Q is not None:
        return check_riccati_inequality(P, A, B, Q, rho, r)
    sym = A.T @ P + P @ A
    quad = P @ B @ B.T @ P
    with np.errstate(over="ignore", invalid="ignore"):
        if rho is not None:
            lhs = sym + _coefficient(rho, r) * quad
            inequality = "A^T P + P A + (1/rho^2 - 1/r) P B B^T P < 0"
        elif Q is not None:
            lhs = sym + Q - quad / r
            inequality = "A^T P + P A + Q - P B B^T P / r <= 0"
        else:
            lhs = sym - quad / r
            inequality = "A^T P + P A - P B B^T P / r < 0"
    if not np.all(np.isfinite(lhs)):
        raise ValueError("the left side of (6) overflows: the entries of P, A, B or r are "
                         "too large or too small (scale the problem)")
    if Q is not None:
        scale = float(np.linalg.norm(sym, 2) + np.linalg.norm(Q, 2)
                      + np.linalg.norm(quad, 2) / r)
        return _judge(P, lhs, 1e-9, inequality, scale=scale)
    return _judge(P, lhs, None, inequality)


def check_lyapunov_inequality(P: ArrayLike, A: ArrayLike) -> InequalityCheck:
    """Check that ``P = P^T > 0`` and ``A^T P + P A < 0`` (Theorem 2).

    Theorem 2 needs ``A^T P + P A = -W`` with W positive definite, so the
    inequality is strict: the largest eigenvalue of the left side must be
    negative.

    Parameters
    ----------
    P : array_like
        n x n matrix to check (not symmetrised: a non-symmetric P fails).
    A : array_like
        n x n matrix, ``A = Lambda - B K^T`` for the paper's error dynamics.

    Returns
    -------
    InequalityCheck
        ``.holds`` (P symmetric positive definite and ``A^T P + P A``
        negative definite), ``.max_eigenvalue``, ``.margin``,
        ``.min_eigenvalue_P``, ``.symmetric``, ``.reason``.

    Raises
    ------
    ValueError
        If A or P is not a finite square matrix, or they differ in order.

    See Also
    --------
    adaptive_hinf.design.solve_lyapunov : a P for which it holds.
    adaptive_hinf.design.check_riccati_inequality : the check of (6), Theorem 1.
    adaptive_hinf.design.InequalityCheck : the result returned.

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
    A = square_matrix(A, None, "A")
    P = square_matrix(P, A.shape[0], "P")
    return _judge(P, A.T @ P + P @ A, None, "A^T P + P A < 0")


def _import_lmi():
    """The cvxpy-based module, or ImportError saying how to get it."""
    try:
        _lmi = importlib.import_module(f"{__package__}._lmi")
    except ImportError as exc:   # cvxpy missing (or broken)
        raise ImportError(
            "LMI synthesis needs cvxpy (the 'lmi' extra): "
            'pip install "adaptive-hinf[lmi]"') from exc
    return _lmi


def _design_inputs(A: ArrayLike, B: ArrayLike, Q: ArrayLike, rho: float | None = None,
                   r: float | None = None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float | None, float | None]:
    A = square_matrix(A, None, "A")
    n = A.shape[0]
    B = _input_matrix(B, n)
    Qp = check_symmetric_positive_definite(square_matrix(Q, n, "Q"), "Q")
    Qs = 0.5 * (Qp + Qp.T)
    if rho is not None:
        rho = check_positive(rho, "rho")
    if r is not None:
        r = check_positive(r, "r")
    _require_hurwitz(A)
    return A, B, Qs, rho, r


def lmi_synthesis(A: ArrayLike, B: ArrayLike, Q: ArrayLike, rho: float, r: float,
                  objective: str = "min_trace", *,
                  margin: float | None = None, p_max: float | None = None,
                  solver: str | None = None) -> np.ndarray:
    """A P satisfying (6), found by semidefinite programming (cvxpy).

    (6) written as a linear matrix inequality, with ``c = 1/rho^2 - 1/r``:

    * ``r > rho^2`` (``c > 0``): ``[[A^T P + P A + Q, P B], [B^T P, -I/c]] <= 0``
      (Schur complement of the quadratic term);
    * ``r = rho^2``: ``A^T P + P A + Q <= 0``;
    * ``r < rho^2`` (``c < 0``): (6) is not convex in P; with ``X = P^{-1}``
      it is ``[[X A^T + A X + c B B^T, X], [X, -Q^{-1}]] <= 0``, an LMI in X.

    Parameters
    ----------
    A : array_like
        Hurwitz n x n matrix.
    B : array_like
        n x m input matrix (a vector of n values is a column).
    Q : array_like
        Symmetric positive-definite n x n weight.
    rho : float
        Attenuation level, > 0.
    r : float
        H-infinity gain, > 0.
    objective : {'min_trace', 'max_margin'}
        ``'min_trace'`` (default): the P of smallest trace, with the left side
        of (6) kept below ``-margin I`` so that rounding in the solver cannot
        push it over zero.  It approaches the Riccati solution of
        :func:`solve_riccati_inequality`, which is the smallest P.
        ``'max_margin'``: the P with ``P <= p_max I`` whose left side has the
        most negative largest eigenvalue (``feasp``'s ``tmin``).
    margin : float, optional
        Tightening for ``'min_trace'``.  By default ``1e-7`` times the largest
        eigenvalue of Q, raised to 1e-5 and 1e-3 times it if the solver's
        answer fails :func:`check_riccati_inequality` by rounding.
    p_max : float, optional
        Bound on the largest eigenvalue of P for ``'max_margin'`` (the margin
        grows without bound with P for ``r <= rho^2``); default ten times
        that of the ``'min_trace'`` solution.
    solver : str, optional
        A cvxpy solver name; default CLARABEL, else SCS.

    Returns
    -------
    numpy.ndarray
        P, verified with :func:`check_riccati_inequality`.

    Raises
    ------
    ImportError
        Without cvxpy (``pip install "adaptive-hinf[lmi]"``).
    ValueError
        For invalid inputs, non-Hurwitz A, an unknown ``objective``, an
        infeasible LMI (the message names the solver status), or a solver
        answer that fails the check.

    See Also
    --------
    adaptive_hinf.design.solve_riccati_inequality : the same P without cvxpy.
    adaptive_hinf.design.check_riccati_inequality : the check applied to P.
    adaptive_hinf.design.smallest_attenuation : rho_min, also by an LMI.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2]); B = np.array([[0.], [1.]])
    >>> Q = 2 * np.eye(2)
    >>> P = ah.design.lmi_synthesis(A, B, Q, rho=0.3, r=0.05)   # r < rho^2
    >>> ah.design.check_riccati_inequality(P, A, B, Q, 0.3, 0.05).holds
    True
    >>> P_ric = ah.design.solve_riccati_inequality(A, B, Q, 0.3, 0.05)
    >>> bool(np.allclose(P, P_ric, rtol=1e-4))
    True
    >>> ah.design.lmi_synthesis(A, B, Q, rho=0.3, r=1.0)
    Traceback (most recent call last):
    ...
    ValueError: the LMI of (6) for rho = 0.3, r = 1 is infeasible ...
    """
    lmi = _import_lmi()
    rho, r = check_positive(rho, "rho"), check_positive(r, "r")
    A, B, Q, _, _ = _design_inputs(A, B, Q, rho, r)
    if objective not in ("min_trace", "max_margin"):
        raise ValueError(f"objective must be 'min_trace' or 'max_margin', got {objective!r}")
    c = 0.0 if np.isclose(r, rho * rho, rtol=1e-12, atol=0.0) else 1.0 / rho ** 2 - 1.0 / r
    qmax = float(np.linalg.eigvalsh(Q).max())
    delta = 1e-7 * qmax if margin is None else check_positive(margin, "margin", allow_zero=True)

    def fail(status, used):
        extra = (f"; with 1/rho^2 - 1/r = {c:.6g} > 0 this needs the H-infinity norm "
                 f"of Q^(1/2)(sI - A)^(-1)B to be at most {1 / np.sqrt(c):.6g}"
                 if c > 0 else "")
        return ValueError(f"the LMI of (6) for rho = {rho:g}, r = {r:g} is infeasible "
                          f"(solver {used}: {status}){extra}")

    # The solver's own accuracy (~1e-8, amplified by P = X^{-1} when r < rho^2)
    # can leave the left side a hair above zero: tighten further if it does.
    ladder = (delta,) if margin is not None else (delta, 1e2 * delta, 1e4 * delta)
    for d in ladder:
        P, status, used = lmi.min_trace(A, B, Q, c, d, solver)
        if P is None or status not in lmi._OK:
            raise fail(status, used)
        if check_riccati_inequality(P, A, B, Q, rho, r).holds:
            break
    if objective == "max_margin":
        if p_max is None:
            p_max = 10.0 * float(np.linalg.eigvalsh(P).max())
        p_max = check_positive(p_max, "p_max")
        P, t, status, used = lmi.max_margin(A, B, Q, c, p_max, solver)
        if P is None or status not in lmi._OK:
            raise fail(status, used)
    check = check_riccati_inequality(P, A, B, Q, rho, r)
    if not check.holds:
        raise ValueError(f"the LMI solver ({used}, status {status}) returned a P that "
                         f"fails (6) for rho = {rho:g}, r = {r:g}: {check.reason}")
    return P


def smallest_attenuation(A: ArrayLike, B: ArrayLike, Q: ArrayLike, r: float, *,
                         method: str = "lmi",
                         solver: str | None = None) -> float:
    """The smallest attenuation level rho for which (6) has a solution, given r.

    For ``r <= rho^2`` (6) is solvable for every Hurwitz A, so the limit lies
    in the bounded-real region ``r > rho^2``: (6) is solvable iff
    ``1/rho^2 - 1/r <= 1/N^2`` with ``N = ||Q^{1/2}(sI - A)^{-1} B||_inf``,
    i.e. ``rho >= rho_min = sqrt(r N^2 / (r + N^2))``, attained (without
    margin).  ``rho_min < min(N, sqrt(r))``: it tends to N as r grows and to
    ``sqrt(r)`` as r shrinks.

    Parameters
    ----------
    A : array_like
        Hurwitz n x n matrix.
    B : array_like
        n x m input matrix (a vector of n values is a column).
    Q : array_like
        Symmetric positive-definite n x n weight.
    r : float
        H-infinity gain, > 0.
    method : {'lmi', 'hamiltonian'}
        ``'lmi'`` (default, needs cvxpy): ``N^2`` as the smallest ``tau`` with
        ``[[A^T P + P A + Q, P B], [B^T P, -tau I]] <= 0`` (bounded-real lemma).
        ``'hamiltonian'``: N from :func:`hinf_norm`, no cvxpy needed.
    solver : str, optional
        cvxpy solver for ``'lmi'``; default CLARABEL, else SCS.

    Returns
    -------
    float
        rho_min (0 when ``B = 0``).

    Raises
    ------
    ImportError
        For ``method='lmi'`` without cvxpy.
    ValueError
        For invalid inputs, non-Hurwitz A, an unknown ``method``, or a
        bounded-real LMI the solver cannot solve.

    See Also
    --------
    adaptive_hinf.design.hinf_norm : the norm N it is computed from.
    adaptive_hinf.design.solve_riccati_inequality : P once rho >= rho_min.
    adaptive_hinf.design.lmi_synthesis : P by semidefinite programming.

    Examples
    --------
    The cart-pendulum: ``N^2 = (1 + sqrt(5))/4``, so for ``r = 0.09`` the paper's
    ``rho = 0.3`` could be lowered to ``sqrt(0.09 N^2/(0.09 + N^2)) = 0.2846``:

    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> A = ah.design.closed_loop_matrix([2, 2]); B = np.array([[0.], [1.]])
    >>> Q = 2 * np.eye(2)
    >>> round(ah.design.smallest_attenuation(A, B, Q, 0.09, method="hamiltonian"), 6)
    0.284588
    >>> round(ah.design.smallest_attenuation(A, B, Q, 0.09), 4)
    0.2846
    """
    r = check_positive(r, "r")
    A, B, Q, _, _ = _design_inputs(A, B, Q, None, r)
    if method == "hamiltonian":
        N, _ = _hinf_norm(A, B, Q)
        return _rho_min(N, r)
    if method != "lmi":
        raise ValueError(f"method must be 'lmi' or 'hamiltonian', got {method!r}")
    lmi = _import_lmi()
    tau, status, used = lmi.min_hinf_level(A, B, Q, solver)
    if tau is None or status not in lmi._OK:
        raise ValueError(f"the bounded-real LMI could not be solved (solver {used}: {status})")
    return _rho_min(float(np.sqrt(max(tau, 0.0))), r)


def sliding_surface_roots(P: ArrayLike) -> np.ndarray:
    """The roots of the sliding surface ``s = B^T P E = 0``.

    With ``B = e_n``, ``s = sum_i p_i e^(i)`` for ``p = P[-1, :]`` (P's last
    row), so on ``s = 0`` the error obeys the ODE of the polynomial
    ``p_{n-1} z^{n-1} + ... + p_1 z + p_0``: its n - 1 roots (1/s) are the
    corners through which the error follows what is left of s.  A root slower
    than the reference's bandwidth lets that residual through.

    Parameters
    ----------
    P : array_like
        n x n (n >= 2); only its last row is read.

    Returns
    -------
    numpy.ndarray
        The n - 1 roots, slowest first (by their real parts' magnitude).

    Raises
    ------
    ValueError
        For P not square, of order 1 (no surface dynamics), or with
        ``p_{n-1} = 0``.

    See Also
    --------
    adaptive_hinf.design.design_report : judges these roots against the reference.
    adaptive_hinf.design.solve_riccati_inequality : the P whose surface it is.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> ah.design.sliding_surface_roots(np.array([[20.0, 2.0], [2.0, 6.0]]))   # 2 e + 6 e'
    array([-0.33333333])
    """
    P = square_matrix(P, None, "P")
    n = P.shape[0]
    if n < 2:
        raise ValueError("P must be at least 2 x 2: for n = 1 the surface s = p e has no "
                         "dynamics")
    p = P[-1, :]
    if p[-1] == 0:
        raise ValueError("P[-1, -1] = 0: the sliding surface does not contain e^(n-1)")
    roots = np.roots(p[::-1])
    order = np.argsort(np.abs(roots.real), kind="stable")
    roots = roots[order]
    return roots.real if np.all(roots.imag == 0) else roots


# --- the design values of a Theorem 1 loop, as one record -----------------------------

def _plain_numbers(arr: np.ndarray):
    """An array as nested tuples of Python numbers (a record's plain value)."""
    if arr.ndim == 0:
        v = arr.item()
        return float(v.real) if isinstance(v, complex) and v.imag == 0 else v
    return tuple(_plain_numbers(a) for a in arr)


def check_poles(poles: ArrayLike, n: int | None = None) -> tuple:
    """Closed-loop poles checked: numbers with negative real part (n of them).

    Parameters
    ----------
    poles : sequence of complex
        Eigenvalues of ``A = Lambda - B K^T`` (1/s).
    n : int, optional
        The order they are for: then exactly n values.

    Returns
    -------
    tuple
        The poles as Python numbers (floats where real).

    Raises
    ------
    ValueError
        Naming ``poles``: not numbers, a real part >= 0, or not n of them.

    See Also
    --------
    hurwitz_gain : the gain that places them.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.design.check_poles([-1 + 1j, -1 - 1j])
    ((-1+1j), (-1-1j))
    """
    message = f"poles must be {'' if n is None else f'{n} '}numbers with negative real " \
              f"part, got {poles!r}"
    if poles is None or isinstance(poles, (str, bytes)):
        raise ValueError(message)
    try:
        arr = np.atleast_1d(np.asarray(poles, dtype=complex))
    except (TypeError, ValueError):
        raise ValueError(message) from None
    if arr.ndim != 1 or not arr.size or not np.all(np.isfinite(arr)) \
            or not np.all(arr.real < 0):
        raise ValueError(message)
    if n is not None and arr.shape != (n,):
        raise ValueError(f"poles must hold {n} values, got {poles!r}")
    return tuple(complex(p) if p.imag else float(p.real) for p in arr)


@dataclass(frozen=True)
class HinfDesign:
    """The design values of a Theorem 1 loop, checked once.

    K places the eigenvalues of ``A = Lambda - B K^T`` at ``poles``
    (:func:`hurwitz_gain`), P is the smallest solution of (6) for the weight
    ``Q``, ``rho`` and ``r`` (:func:`solve_riccati_inequality`), and ``gamma``
    is the gain of the adaptation law (10).  The gallery's Theorem 1 tasks take
    their design as this record.  What does not depend on the plant's order is
    checked here; the task checks the lengths against its order.  Each field
    is kept as the attribute of the same name, as plain data (floats, tuples).

    Parameters
    ----------
    rho : float, optional
        Attenuation level of (8), > 0; default 0.5.
    Q : float or array_like, optional
        Weight of (6): a number (times I), n diagonal weights or an n x n
        symmetric positive definite matrix; default 1.
    r : float, optional
        H-infinity gain of (8), > 0; default None, meaning ``rho^2``
        (:attr:`r_value`).
    gamma : float, optional
        Adaptation gain of (10), > 0; default 1.
    poles : sequence of complex, optional
        Eigenvalues of ``A`` (1/s), real part < 0; default ``(-2, -3)``.

    Raises
    ------
    ValueError
        Naming the field: ``rho``, ``r`` or ``gamma`` not > 0 (or ``1/rho^2``,
        ``1/r`` overflowing); a ``Q`` that is not a positive number, positive
        weights or a symmetric positive definite matrix; ``poles`` that are
        not numbers with negative real part.

    See Also
    --------
    adaptive_hinf.gallery.mass_spring_damper_task : a task that takes it.
    adaptive_hinf.Smoothing : the record of the smoothing terms.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> d = ah.design.HinfDesign(rho=0.3, Q=[27, 9, 3, 1], poles=[-1.5, -2, -2.5, -3])
    >>> d.Q, d.r_value
    ((27.0, 9.0, 3.0, 1.0), 0.09)
    >>> ah.design.HinfDesign(poles=(-1.0, 2.0))
    Traceback (most recent call last):
    ...
    ValueError: poles must be numbers with negative real part, got (-1.0, 2.0)
    """

    rho: float = 0.5
    Q: float | tuple = 1.0
    r: float | None = None
    gamma: float = 1.0
    poles: tuple = (-2.0, -3.0)

    def __post_init__(self) -> None:
        rho = check_positive(self.rho, "rho")
        r = None if self.r is None else check_positive(self.r, "r")
        rr = rho * rho if r is None else r
        if not (0 < rr < np.inf and 0 < 1.0 / rr < np.inf and 0 < 1.0 / (rho * rho) < np.inf):
            raise ValueError(f"rho = {self.rho!r}, r = {self.r!r} out of range: 1/rho^2 or "
                             "1/r overflows")
        object.__setattr__(self, "rho", rho)
        object.__setattr__(self, "r", r)
        object.__setattr__(self, "gamma", check_positive(self.gamma, "gamma"))
        object.__setattr__(self, "Q", self._weight(self.Q))
        object.__setattr__(self, "poles", check_poles(self.poles))

    @staticmethod
    def _weight(Q):
        arr = as_real_array(Q, "Q")
        ok = np.all(np.isfinite(arr)) and arr.ndim <= 2
        if ok and arr.ndim < 2:
            ok = bool(np.all(arr > 0))
        elif ok:
            ok = arr.shape[0] == arr.shape[1] and np.allclose(arr, arr.T) \
                and np.linalg.eigvalsh(0.5 * (arr + arr.T)).min() > 0
        if not ok:
            raise ValueError("Q must be a number > 0, positive diagonal weights or a "
                             f"symmetric positive definite matrix, got {Q!r}")
        return _plain_numbers(arr.astype(float))

    @property
    def r_value(self) -> float:
        """The H-infinity gain used: ``r``, or ``rho^2`` when ``r`` is None.

        See Also
        --------
        solve_riccati_inequality : the P of (6) for ``rho`` and this ``r``.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> ah.design.HinfDesign(rho=0.3).r_value, ah.design.HinfDesign(r=0.5).r_value
        (0.09, 0.5)
        """
        return self.rho * self.rho if self.r is None else self.r

