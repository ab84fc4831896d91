"""State observers for output feedback: the state X estimated from y = x1.

Theorems 1 and 2 feed back the whole state ``X = [y, y', ..., y^(n-1)]``; a
plant usually measures y alone.  An observer block estimates X from the
measurement and the control input, and :func:`adaptive_hinf.closed_loop`
(``sensor=``, ``observer=``) feeds the estimate ``xhat`` to the controller in
place of X.  Both observers here are written for the chain of integrators
the plants of this toolbox are,

    x_i' = x_{i+1} (i < n),   x_n' = f(X, t) + g(X, t) u + d,   y = x_1,

and both model the last line by the nominal term ``b0 u`` (``input_gain``,
default 0: no model at all), leaving ``f``, the error of ``b0`` and ``d`` to
the observer's gains.
"""

from __future__ import annotations

import functools
from math import comb

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._checks import as_real_array, check_finite, check_integer, check_name, check_positive
from ._codegen import BlockCode, make_block
from ._names import param_keys

__all__ = ["high_gain_observer", "luenberger_observer", "DEFAULT_EPSILON"]

#: Default epsilon of :func:`high_gain_observer` [s]: observer poles at
#: -1/epsilon = -2000 rad/s, chosen on the cart-pendulum of the paper (see
#: the function's docstring).
DEFAULT_EPSILON = 5e-4



def _check_limits(limits, n: int, required: bool) -> np.ndarray | None:
    if limits is None:
        if required:
            raise ValueError("limits (the saturation levels of the estimates) must be given: "
                             "one value > 0 per state, or one for all")
        return None
    lim = as_real_array(limits, "limits")
    if lim.ndim > 1 or lim.size not in (1, n):
        raise ValueError(f"limits must be one value or {n} values (one per state), "
                         f"got {limits!r}")
    lim = np.broadcast_to(lim.reshape(-1), (n,)).astype(float)
    if np.any(np.isnan(lim)) or np.any(lim <= 0):
        raise ValueError(f"limits must be > 0 (inf for no saturation), got {limits!r}")
    return lim


def _saturated_outputs(n: int, limits) -> str:
    if limits is None:
        return "\n".join(f"y{i} = x{i}" for i in range(n))
    lines = []
    for i in range(n):
        if np.isinf(limits[i]):
            lines.append(f"y{i} = x{i}")
        else:
            lines.append(f"y{i} = k_M{i} if x{i} > k_M{i} else "
                         f"(-k_M{i} if x{i} < -k_M{i} else x{i})")
    return "\n".join(lines)


def _observer_constants(n: int, gains_of, kb0: str, lim: np.ndarray | None,
                        p: dict) -> dict:
    """The constants of an observer (its ``setup``): the gains ``gains_of(p)``,
    the input gain and the saturation levels."""
    h = gains_of(p)
    consts = {f"k_h{i}": float(h[i]) for i in range(n)}
    consts["k_b0"] = p[kb0]
    if lim is not None:
        consts.update({f"k_M{i}": float(lim[i]) for i in range(n)})
    return consts


def _high_gain_gains(a: np.ndarray, key: str, n: int, p: dict) -> list:
    """``alpha_i / epsilon^i``, the gains of :func:`high_gain_observer`."""
    e = p[key]
    return [a[i] / e ** (i + 1) for i in range(n)]


def _fixed_gains(L: np.ndarray, p: dict) -> np.ndarray:
    """The gains of :func:`luenberger_observer`, whatever the parameters."""
    return L


def _observer_block(n, gains_of, limits, input_gain, name, params, extra_keys):
    """An observer of a chain of integrators with output injection gains
    ``gains_of(params) -> h[0..n-1]``: ``xhat_i' = xhat_{i+1} + h_i (y - xhat_1)``,
    ``xhat_n' = b0 u + h_n (y - xhat_1)``; outputs the (saturated) estimates."""
    keys = param_keys(name, ["input_gain"])
    lim = limits
    setup = functools.partial(_observer_constants, n, gains_of, keys["input_gain"], lim)
    update = "_r = u0 - x0\n" + "\n".join(
        f"dx{i} = x{i + 1} + k_h{i} * _r" for i in range(n - 1))
    update += f"\ndx{n - 1} = k_b0 * u1 + k_h{n - 1} * _r"
    described = {**{f"k_h{i}": f"output injection gain h_{i}" for i in range(n)},
                 "k_b0": "input gain b0 (the model of g)",
                 **{f"k_M{i}": f"saturation level of the estimate xhat[{i}]" for i in range(n)}}
    code = BlockCode(2, n, n, setup, _saturated_outputs(n, lim), update,
                     feedthrough=False, state_outputs=lim is None or bool(np.all(np.isinf(lim))),
                     descriptions=described)
    all_params = {keys["input_gain"]: input_gain, **params}
    return make_block(code, name, inputs=["y[0]", "u"],
                      outputs=[f"xhat[{i}]" for i in range(n)],
                      states=[f"xhat[{i}]" for i in range(n)], params=all_params)


def high_gain_observer(n: int, epsilon: float = DEFAULT_EPSILON, *, limits: ArrayLike,
                       alpha: ArrayLike | None = None, input_gain: float = 0.0,
                       name: str = "observer") -> ct.NonlinearIOSystem:
    """Khalil's high-gain observer of ``X = [y, y', ..., y^(n-1)]`` from ``y = x1``.

    ::

        xhat_i' = xhat_{i+1} + (alpha_i / epsilon^i) (y - xhat_1),   i = 1..n-1
        xhat_n' = b0 u       + (alpha_n / epsilon^n) (y - xhat_1)
        output  = sat(xhat) = min(max(xhat_i, -M_i), M_i)

    The choices, with their sources (H. K. Khalil, *Nonlinear Systems*, 3rd
    ed., Prentice Hall 2002, Sec. 14.5, and H. K. Khalil and L. Praly, "High-gain
    observers in nonlinear feedback control", *Int. J. Robust Nonlinear
    Control* 24(6), 2014, Secs. 2-3):

    * **gains** ``alpha_i/epsilon^i``: the scaled estimation error
      ``eta_i = (x_i - xhat_i)/epsilon^(n-i)`` obeys
      ``epsilon eta' = A0 eta + epsilon B delta`` with ``A0`` the companion
      matrix of ``s^n + alpha_1 s^(n-1) + ... + alpha_n``, which must be
      Hurwitz; the observer's poles are the polynomial's roots divided by
      epsilon.  Default ``alpha_i = C(n, i)`` (binomial), i.e.
      ``(s + 1)^n``: every pole at ``-1/epsilon``, no overshoot of the error
      modes (Khalil's examples use ``alpha = (2, 1)`` for n = 2, the same).
    * **nominal model** ``phi0 = b0 u`` (``input_gain``, default 0): Khalil and
      Praly allow any nominal ``phi0``, including 0, which makes the observer
      linear; the unmodelled part ``delta`` of ``x_n'`` then costs an
      estimation error of order ``epsilon^(n-i+1) |delta|`` in ``x_i``.
    * **saturation of the estimates against peaking**: from an initial error
      the fast modes make ``xhat_i`` peak like ``1/epsilon^(i-1)`` during the
      first instants; fed to the controller, that peak can drive the plant
      out of the region of attraction (or, on the cart-pendulum, to the
      singular angle ``|theta| = pi/2``).  Saturating the estimates the
      controller reads outside a compact set that contains the trajectories
      of interest (``limits``, which only the user knows, hence no default)
      makes the control globally bounded in ``xhat`` and removes the peaking
      from the loop (Khalil, Sec. 14.5.1; Khalil-Praly, Sec. 2.2).  The
      observer's own states are not saturated.
    * **epsilon** default 5e-4 s (poles at -2000 rad/s): the separation
      principle of high-gain observers (Khalil, Thm. 14.6) recovers the
      state-feedback performance as epsilon -> 0; smaller epsilon amplifies
      measurement noise (as 1/epsilon^(i-1) in xhat_i) and stiffens the
      loop.  The default was chosen by measurement on the paper's
      cart-pendulum (Case 1, rho = 0.3, the angle alone measured,
      ``limits = [1, 2]``, ``xhat(0) = [y(0), 0]``, 20 s): the switching-like
      robust terms of the law make ``x2'`` rich in high frequencies, so the
      error of the estimate of x2, of order ``epsilon |x2'|``, must stay
      well below the tracking error.  ``max |e|`` over the last 5 s was
      2.6e-3 at epsilon = 5e-4 (2.5e-3 with the state fed back), 3.2e-3 at
      1e-3 with ``|u|`` up to 9.2, 6.2e-3 at 2e-3 with alpha_hat wound up to
      13 and ``|u|`` to 102, and 0.12 at 1e-2 (no tracking);
      ``notebooks/08_composition.ipynb`` shows the runs.

    Parameters
    ----------
    n : int
        Order of the chain of integrators (the plant's n), >= 1.
    epsilon : float, optional
        Time scale of the observer, > 0 [s]; default :data:`DEFAULT_EPSILON`.
        Also a parameter ``'<name>.epsilon'`` that ``simulate(params=)`` changes.
    limits : float or sequence of float
        Saturation levels ``M_i > 0`` of the estimates, in the states' units
        (``inf``: none), one per state or one for all.  Required, keyword.
    alpha : sequence of float, optional
        ``alpha_1..alpha_n`` (``s^n + alpha_1 s^(n-1) + ... + alpha_n`` Hurwitz);
        default the binomial coefficients.
    input_gain : float, optional
        Nominal input gain ``b0`` of the model ``x_n' = b0 u`` (units of g),
        finite; default 0.
    name : str, optional
        Block name, default ``'observer'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``y[0]`` (the measured x1) and ``u`` (the control); states and
        outputs ``xhat[0..n-1]`` (outputs saturated); no feed-through.
        Parameters ``'<name>.epsilon'`` and ``'<name>.input_gain'``.

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 1; ``epsilon`` not a finite number > 0;
        ``limits`` missing, not one value or n values, or not all > 0; ``alpha``
        not n finite values or its polynomial not Hurwitz; ``input_gain`` not
        finite; or ``name`` not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.observers.luenberger_observer : Same structure, poles placed freely.
    adaptive_hinf.closed_loop : Feeds the estimate to the controller (``observer=``).
    adaptive_hinf.sampled_observer : The observer discretised for a sampled loop.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> obs = ah.observers.high_gain_observer(2, 0.01, limits=[1.0, 5.0])
    >>> obs.input_labels, obs.output_labels
    (['y[0]', 'u'], ['xhat[0]', 'xhat[1]'])
    >>> obs.dynamics(0.0, [0.0, 0.0], [1e-3, 0.0])    # (2/0.01, 1/0.01^2) * 1e-3
    array([ 0.2, 10. ])
    >>> obs.output(0.0, [0.5, 50.0], [0.0, 0.0])      # the estimate of x2 saturated
    array([0.5, 5. ])
    """
    n = check_integer(n, "n (the order of the chain of integrators)", 1)
    check_name(name)
    eps = check_positive(epsilon, "epsilon")
    lim = _check_limits(limits, n, required=True)
    if alpha is None:
        a = np.array([comb(n, i) for i in range(1, n + 1)], dtype=float)
    else:
        a = as_real_array(alpha, "alpha").reshape(-1)
        if a.size != n or not np.all(np.isfinite(a)):
            raise ValueError(f"alpha must be {n} finite values alpha_1..alpha_n, got {alpha!r}")
        roots = np.roots(np.concatenate([[1.0], a]))
        if not np.all(roots.real < 0):
            raise ValueError(f"alpha must make s^{n} + alpha_1 s^{n - 1} + ... + alpha_{n} "
                             f"Hurwitz; its roots are {np.round(roots, 6).tolist()}")
    b0 = check_finite(input_gain, "input_gain")
    key = f"{name}.epsilon"
    gains_of = functools.partial(_high_gain_gains, a, key, n)
    return _observer_block(n, gains_of, lim, b0, name, {key: eps}, [key])


def luenberger_observer(n: int, poles: ArrayLike, *, limits: ArrayLike | None = None,
                        input_gain: float = 0.0, name: str = "observer") -> ct.NonlinearIOSystem:
    """Linear (Luenberger) observer of a chain of integrators from ``y = x1``.

    ``xhat' = A xhat + B b0 u + L (y - C xhat)`` with ``A`` the shift matrix of
    the chain (``x_i' = x_{i+1}``), ``B = e_n``, ``C = e_1^T``, and ``L`` from
    :func:`control.place` so that ``A - L C`` has the given poles (``place``
    on the dual pair ``(A^T, C^T)``).  The same structure as
    :func:`high_gain_observer`, with the poles chosen freely instead of as
    ``-(roots)/epsilon``; ``control.place`` (scipy's ``place_poles``) needs the
    poles distinct.

    Parameters
    ----------
    n : int
        Order of the chain, >= 1.
    poles : sequence of complex
        n distinct poles [rad/s] in the open left half-plane (complex ones in
        conjugate pairs).
    limits : float or sequence of float, optional
        Saturation levels of the estimates (see :func:`high_gain_observer`);
        default none.
    input_gain : float, optional
        Nominal input gain ``b0``; default 0.
    name : str, optional
        Block name, default ``'observer'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``y[0]``, ``u``; states and outputs ``xhat[0..n-1]``.  The
        gains are in the attribute ``gains``.  Parameter
        ``'<name>.input_gain'``; no feed-through.

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 1; ``poles`` not n values, not finite,
        not all in the open left half-plane, not distinct, or not placeable by
        :func:`control.place`; ``limits`` (when given) not one value or n
        values > 0; ``input_gain`` not finite; or ``name`` not a non-empty
        string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.observers.high_gain_observer : Poles at ``-(roots)/epsilon``, against peaking.
    adaptive_hinf.closed_loop : Feeds the estimate to the controller (``observer=``).
    control.place : The pole placement that computes the gains.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> obs = ah.observers.luenberger_observer(2, [-20.0, -30.0])
    >>> obs.gains                     # s^2 + 50 s + 600 = (s + 20)(s + 30)
    array([ 50., 600.])
    """
    n = check_integer(n, "n (the order of the chain of integrators)", 1)
    check_name(name)
    p = np.atleast_1d(np.asarray(poles, dtype=complex)) if not isinstance(poles, str) \
        else None
    if p is None or p.ndim != 1 or p.size != n:
        raise ValueError(f"poles must be {n} values (one per state), got {poles!r}")
    if not np.all(np.isfinite(p)) or not np.all(p.real < 0):
        raise ValueError(f"poles must be finite and in the open left half-plane, got {poles!r}")
    if np.unique(np.round(p, 12)).size != n:
        raise ValueError(f"poles must be distinct (control.place), got {poles!r}")
    lim = _check_limits(limits, n, required=False)
    b0 = check_finite(input_gain, "input_gain")
    A = np.eye(n, k=1)
    C = np.zeros((1, n))
    C[0, 0] = 1.0
    try:
        L = np.asarray(ct.place(A.T, C.T, p)).T.reshape(-1)
    except ValueError as err:
        raise ValueError(f"poles {poles!r} cannot be placed: {err}") from None
    block = _observer_block(n, functools.partial(_fixed_gains, L), lim, b0, name, {}, [])
    block.gains = L.copy()
    return block
