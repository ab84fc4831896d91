"""Controller blocks of Theorems 1 and 2.

Both are static blocks with inputs ``x[0..n-1]`` (plant state), ``yr[0..n]``
(reference and its derivatives) and ``alpha_hat`` (the adaptation state), and
outputs

* ``u``: the control law (7);
* ``s``: ``B^T P E``;
* ``phi_s_norm``: ``||phi(X) B^T P E||`` (Theorem 1) or
  ``||phi_a(X) B^T P E||`` (Theorem 2), which the adaptation law integrates.

With ``E = X - [yr, ..., yr^(n-1)]`` and ``M(X) = L(X) - yr^(n) + K^T E``
the law is::

    u = -1/b(X) [ M^2 s / (|M s| + delta1 e^{-sigma1 t}) + u_a + u_r ]      (7)

where Theorem 1 uses ``u_r = s/(2r)`` (8) and
``u_a = alpha_hat^2 phi^T phi s / (||phi s|| alpha_hat + delta2 e^{-sigma2 t})`` (9),
and Theorem 2 uses ``u_r = 0`` and the same ``u_a`` with the augmented
regressor ``phi_a = [phi; 1]`` (19).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._codegen import BlockCode, block_functions
from ._naming import (
    SimulationError,
    check_name,
    check_positive,
    param_keys,
    reference_names,
    state_names,
)
from .bounds import UncertaintyBounds
from .design import _as_gain, _square, check_symmetric_positive_definite, closed_loop_matrix

__all__ = ["TrackingController", "hinf_controller", "adaptive_controller"]


def _b_not_positive(t, X, b):
    raise SimulationError(
        f"b(X) = {b!r} <= 0 at t = {t:.6g} s, X = {np.array2string(X)}: the control "
        "law (7) divides by b(X), which Assumption 1 requires positive")


class TrackingController(ct.NonlinearIOSystem):
    """A controller block of Theorem 1 or 2.

    Made by :func:`hinf_controller` or :func:`adaptive_controller`.

    Attributes
    ----------
    theorem : int
        1 or 2.
    bounds : UncertaintyBounds
        ``L``, ``phi`` and ``b``.
    K : numpy.ndarray
        Gain vector, shape (n,).
    P : numpy.ndarray
        The matrix P, n x n (as given: ``B^T P`` is its last row).
    order : int
        n.
    """

    def __init__(self, theorem: int, bounds: UncertaintyBounds, K: ArrayLike, P: ArrayLike,
                 r: float | None, smoothing: Sequence[float], floor: float, *,
                 name: str) -> None:
        if theorem not in (1, 2) or isinstance(theorem, bool):
            raise ValueError(f"theorem must be 1 or 2, got {theorem!r}")
        name = check_name(name)
        K = _as_gain(K)
        P = _square(P, K.shape[0], "P")
        n = K.shape[0]
        self.theorem = theorem
        self.bounds = bounds
        self.K = K
        self.P = P
        self.order = n
        keys = param_keys(name, ["delta1", "sigma1", "delta2", "sigma2", "smoothing_floor"]
                          + (["r"] if theorem == 1 else []))
        kd1, ks1, kd2, ks2 = (keys[k] for k in ("delta1", "sigma1", "delta2", "sigma2"))
        kr, kfl = keys.get("r"), keys["smoothing_floor"]
        self._keys = keys
        params = dict(zip((kd1, ks1, kd2, ks2), smoothing, strict=True))
        params[kfl] = floor
        if theorem == 1:
            if kr is None or r is None:
                raise ValueError("a controller of Theorem 1 needs r, got None")
            params[kr] = r
        BtP = P[-1, :]
        evaluate = bounds.evaluate
        aug = theorem == 2

        def setup(params):
            consts = {"k_eval": evaluate, "k_fail": _b_not_positive,
                      "k_d1": params[kd1], "k_ns1": -params[ks1],
                      "k_d2": params[kd2], "k_ns2": -params[ks2], "k_fl": params[kfl]}
            for i in range(n):
                consts[f"k_p{i}"] = float(BtP[i])
                consts[f"k_K{i}"] = float(K[i])
            if not aug:
                consts["k_ur"] = 1.0 / (2.0 * params[kr])
            return consts

        # u0..u{n-1}: X;  u{n}..u{2n}: yr, ..., yr^(n);  u{2n+1}: alpha_hat.
        output = "\n".join(
            [f"_e{i} = u{i} - u{n + i}" for i in range(n)]
            + ["_L, _pp, _b = k_eval(_X)",
               "_s = " + " + ".join(f"k_p{i} * _e{i}" for i in range(n)),
               f"_M = _L - u{2 * n} + (" + " + ".join(f"k_K{i} * _e{i}" for i in range(n))
               + ")",
               "_Ms = _M * _s",
               # smoothing delta_i max(e^{-sigma_i t}, floor); the fractions
               # tend to 0 as s -> 0, also when the smoothing has vanished
               "_g1 = exp(k_ns1 * t)",
               "_g2 = exp(k_ns2 * t)",
               "_um = _M * _Ms / (fabs(_Ms) + k_d1 * (_g1 if _g1 > k_fl else k_fl)) "
               "if _Ms != 0.0 else 0.0",
               "_pp = _pp + 1.0" if aug else "",
               "_w = sqrt(_pp) * fabs(_s)",
               f"_a = u{2 * n + 1}",
               "_ua = _a * _a * _pp * _s / (_w * _a + k_d2 * (_g2 if _g2 > k_fl else k_fl)) "
               "if _s != 0.0 else 0.0",
               "if not _b > 0:",
               "    k_fail(t, _X, _b)",
               "y0 = -(_um + _ua) / _b" if aug else "y0 = -(_um + _ua + _s * k_ur) / _b",
               "y1 = _s",
               "y2 = _w"])
        self._code = BlockCode(2 * n + 2, 3, 0, setup, output, feedthrough=True,
                               vectors={"_X": (0, n)}, stops=("k_fail",))
        outfcn = block_functions(self._code, name)[1]

        super().__init__(None, outfcn,
                         inputs=state_names(n) + reference_names(n) + ["alpha_hat"],
                         outputs=["u", "s", "phi_s_norm"],
                         name=name, params=params)

    def smoothing(self, t: float, params: dict | None = None) -> tuple[float, float]:
        """The smoothing terms ``delta_i max(e^{-sigma_i t}, floor)``, i = 1, 2, at t."""
        p = dict(self.params, **(params or {}))
        k = self._keys
        fl = p[k["smoothing_floor"]]
        return tuple(p[k[f"delta{i}"]] * max(math.exp(-p[k[f"sigma{i}"]] * t), fl)
                     for i in (1, 2))

    def diagnose(self, t: float, params: dict | None = None) -> str | None:
        """Why a solver may have stopped at t, if this block can tell."""
        p = dict(self.params, **(params or {}))
        d1, d2 = self.smoothing(t, p)
        if min(d1 / p[self._keys["delta1"]], d2 / p[self._keys["delta2"]]) < 1e-3:
            return (f"the smoothing terms of {self.name} have nearly vanished "
                    f"(delta1 e^(-sigma1 t) = {d1:.3g}, delta2 e^(-sigma2 t) = {d2:.3g} at "
                    f"t = {t:.6g} s), so the control law (7) is close to a discontinuous "
                    "one that the solver cannot step across; remedy: keep the smoothing "
                    "above a floor (smoothing_floor > 0, the default, or strict=False), "
                    "or a shorter horizon")
        return None


DEFAULT_SMOOTHING_FLOOR = 1e-3


def _floor(smoothing_floor, strict) -> float:
    if strict:
        return 0.0
    fl = check_positive(smoothing_floor, "smoothing_floor", allow_zero=True)
    if fl > 1:
        raise ValueError(f"smoothing_floor must be in [0, 1], got {smoothing_floor!r}")
    return fl


def _prepare(bounds, K, P, smoothing, validate, name):
    check_name(name)
    if not isinstance(bounds, UncertaintyBounds):
        raise ValueError(f"bounds must be an UncertaintyBounds, got {type(bounds).__name__}")
    K = _as_gain(K)
    n = K.shape[0]
    P = _square(P, n, "P")
    names = ("delta1", "sigma1", "delta2", "sigma2")
    vals = tuple(check_positive(v, nm, allow_zero=nm.startswith("sigma"))
                 for v, nm in zip(smoothing, names, strict=True))
    A = closed_loop_matrix(K)
    if validate:
        eig = np.linalg.eigvals(A)
        if np.max(eig.real) >= 0:
            raise ValueError(f"K = {K} does not make A = Lambda - B K^T Hurwitz "
                             f"(eigenvalues {np.round(eig, 6)})")
        check_symmetric_positive_definite(P, "P")
    return K, P, vals


def hinf_controller(bounds: UncertaintyBounds, K: ArrayLike, P: ArrayLike, *, r: float,
                    delta1: float = 0.5, sigma1: float = 0.1,
                    delta2: float = 0.5, sigma2: float = 0.1,
                    smoothing_floor: float = DEFAULT_SMOOTHING_FLOOR, strict: bool = False,
                    validate: bool = True, name: str = "controller"
                    ) -> TrackingController:
    """Robust adaptive H-infinity controller of Theorem 1, (7)-(9).

    Parameters
    ----------
    bounds : UncertaintyBounds
        ``L(X)``, ``phi(X)`` and ``b(X)`` of Assumptions 1-2.
    K : array_like
        Gain vector (n,) making ``A = Lambda - B K^T`` Hurwitz.
    P : array_like
        Symmetric positive-definite n x n matrix satisfying (6); see
        :func:`adaptive_hinf.design.check_riccati_inequality`.
    r : float
        H-infinity controller gain of (8), > 0.
    delta1, sigma1, delta2, sigma2 : float, optional
        Smoothing terms ``delta_i e^{-sigma_i t}``; ``delta_i > 0``,
        ``sigma_i >= 0``.  Defaults 0.5 and 0.1 (the cart-pendulum values of
        Sect. 4.1).
    smoothing_floor : float, optional
        Lower bound on ``e^{-sigma_i t}``: the smoothing terms are
        ``delta_i max(e^{-sigma_i t}, smoothing_floor)``.  Default 1e-3, reached
        after ``ln(1000)/sigma_i`` (69 s for ``sigma_i = 0.1``), so the paper's
        horizons are untouched.  A departure from the paper: with the terms
        vanishing the law tends to a discontinuous one that no solver can
        follow for long (a cart-pendulum run stops near t = 110 s); held
        above the floor, the guarantee becomes an ultimately bounded error
        (the bound grows with ``delta_i * smoothing_floor``) instead of
        convergence to zero.
    strict : bool, optional
        The paper's law exactly (``smoothing_floor = 0``).
    validate : bool, optional
        Check that A is Hurwitz and P symmetric positive definite (default).
    name : str, optional
        Block name, default ``'controller'``.

    Returns
    -------
    TrackingController
        Inputs ``x[0..n-1]``, ``yr[0..n]``, ``alpha_hat``; outputs ``u``,
        ``s``, ``phi_s_norm``; parameters ``'<name>.delta1'``,
        ``'<name>.sigma1'``, ``'<name>.delta2'``, ``'<name>.sigma2'``,
        ``'<name>.r'``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), K=[2, 2],
    ...                           P=[[20, 2], [2, 6]], r=0.09)
    >>> ctrl.input_labels
    ['x[0]', 'x[1]', 'yr[0]', 'yr[1]', 'yr[2]', 'alpha_hat']
    >>> ctrl.output_labels
    ['u', 's', 'phi_s_norm']
    """
    r = check_positive(r, "r")
    K, P, sm = _prepare(bounds, K, P, (delta1, sigma1, delta2, sigma2), validate,
                         name)
    return TrackingController(1, bounds, K, P, r, sm, _floor(smoothing_floor, strict),
                              name=name)


def adaptive_controller(bounds: UncertaintyBounds, K: ArrayLike, P: ArrayLike, *,
                        delta1: float = 0.5, sigma1: float = 0.1,
                        delta2: float = 0.5, sigma2: float = 0.1,
                        smoothing_floor: float = DEFAULT_SMOOTHING_FLOOR,
                        strict: bool = False,
                        validate: bool = True, name: str = "controller"
                        ) -> TrackingController:
    """Adaptive controller of Theorem 2: (7) with ``u_r = 0`` and (19).

    The disturbance is absorbed into the augmented parameter
    ``theta_a = [theta; d]`` with regressor ``phi_a(X) = [phi(X); 1]`` (18).

    Parameters
    ----------
    bounds : UncertaintyBounds
        ``L(X)``, ``phi(X)`` and ``b(X)``.
    K : array_like
        Gain vector (n,) making ``A = Lambda - B K^T`` Hurwitz.
    P : array_like
        n x n, the solution of ``A^T P + P A = -W`` with ``W > 0``
        (:func:`adaptive_hinf.design.solve_lyapunov`).
    delta1, sigma1, delta2, sigma2, smoothing_floor, strict : optional
        Smoothing terms, as for :func:`hinf_controller`.
    validate : bool, optional
        Check that A is Hurwitz and P symmetric positive definite (default);
        ``False`` builds the block with any P (``B^T P`` is P's last row).
    name : str, optional
        Block name, default ``'controller'``.

    Returns
    -------
    TrackingController
        As :func:`hinf_controller`, without the parameter ``r``.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> K = [2, 2, 2]
    >>> P = ah.design.solve_lyapunov(ah.design.closed_loop_matrix(K), np.eye(3))
    >>> ctrl = ah.adaptive_controller(ah.genesio_tesi_bounds(), K, P,
    ...                               delta1=2, delta2=2)
    >>> ctrl.theorem
    2
    """
    K, P, sm = _prepare(bounds, K, P, (delta1, sigma1, delta2, sigma2), validate,
                         name)
    return TrackingController(2, bounds, K, P, None, sm, _floor(smoothing_floor, strict),
                              name=name)
