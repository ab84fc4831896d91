"""Baseline controllers: what Theorems 1 and 2 are compared against.

The controllers an engineer would otherwise use, as blocks with the signals
of :mod:`adaptive_hinf.controllers` (inputs ``x[0..n-1]``, ``yr[0..n]``,
``alpha_hat``; outputs ``u``, ``s``, ``phi_s_norm``), so that
:func:`adaptive_hinf.closed_loop`, :func:`adaptive_hinf.simulate` and the
sweeps take them unchanged:

* :func:`certainty_equivalence_controller`: adaptive, certainty equivalence
  with a gradient (Lyapunov) update of the unknown parameters, designed for
  constant parameters; the estimates are states of the controller block;
* :func:`sliding_mode_controller`: a fixed switching gain sized from the
  bounds ``L``, ``phi``, ``b``, with a boundary layer;
* :func:`feedback_linearizing_controller`: the nominal model cancelled, the
  gain K, nothing robust or adaptive;
* :func:`linear_hinf_controller`: the nominal model cancelled and a linear
  H-infinity state feedback on the linear error system it leaves.

None of them uses ``alpha_hat``; in a loop they take :func:`frozen_adaptation`
(``alpha_hat' = 0``), which also gives Theorem 1 or 2 with the adaptation
frozen at ``alpha_hat(0)``.

Every baseline uses the same sliding variable as the theorems where it needs
one, ``s = B^T P E`` with the P of the theorems (B^T P is P's last row); with
``p_n = (B^T P)_n > 0`` the normalised ``sigma = s / p_n`` obeys
``sigma' = x_n' - v`` with::

    v = yr^(n) - (1/p_n) sum_{i<n-1} (B^T P)_i e^(i+1)

The comparison of the theorems against these controllers, and its registry
of baselines and plants, is :mod:`adaptive_hinf.comparison`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._checks import check_integer, check_name, check_positive
from ._codegen import BlockCode, FixedConstants, block_functions, make_block
from ._errors import SimulationError
from ._names import param_keys, reference_names, state_names
from .bounds import UncertaintyBounds
from .design import (
    as_gain,
    check_symmetric_positive_definite,
    closed_loop_matrix,
    companion,
    solve_riccati_inequality,
    square_matrix,
)
from .plants import ControlAffinePlant

__all__ = ["BaselineController", "Regressor", "cart_pendulum_regressor",
           "genesio_tesi_regressor", "certainty_equivalence_controller",
           "sliding_mode_controller", "feedback_linearizing_controller",
           "linear_hinf_controller", "frozen_adaptation"]


def _raise_singular(what: str, t: float, X, value: float) -> None:
    raise SimulationError(
        f"{what} = {value!r} at t = {t:.6g} s, X = {np.array2string(np.asarray(X))}: "
        "the control law divides by it")


def _singular(what: str) -> Callable:
    """The stop ``k_fail(t, X, value)`` of a law that divides by ``what``."""
    return functools.partial(_raise_singular, what)


class BaselineController(ct.NonlinearIOSystem):
    """A baseline controller block (made by the factories of this module).

    A ``control.NonlinearIOSystem`` with the signals of the theorems'
    controllers: inputs ``x[0..n-1]``, ``yr[0..n]``, ``alpha_hat``; outputs
    ``u``, ``s``, ``phi_s_norm``.  Build it with the factories, not directly.

    Parameters
    ----------
    kind : str
        ``'certainty_equivalence'``, ``'sliding_mode'``,
        ``'feedback_linearizing'`` or ``'linear_hinf'``; kept as ``kind``.
    code : BlockCode
        The block's generated arithmetic (private to the toolbox).
    order : int
        n, the plant's order; kept as ``order``.
    design : dict
        The design values (K, P, gains), for the record; kept as ``design``.
    name : str
        Block name.
    params : dict
        The block's python-control parameters (``'<name>.<parameter>'``).
    states : list of str, optional
        State names (default none: a static block).

    Attributes
    ----------
    tracking_controller : bool
        True: :func:`adaptive_hinf.closed_loop` takes the block as a controller.

    See Also
    --------
    adaptive_hinf.baselines.sliding_mode_controller : one of the factories.
    adaptive_hinf.baselines.certainty_equivalence_controller : another one.
    adaptive_hinf.TrackingController : the theorems' controllers.
    adaptive_hinf.closed_loop : wires it into a loop.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ctrl = ah.baselines.feedback_linearizing_controller(
    ...     ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3), [2, 2])
    >>> isinstance(ctrl, ah.baselines.BaselineController), ctrl.kind, ctrl.order
    (True, 'feedback_linearizing', 2)
    >>> ctrl.output_labels
    ['u', 's', 'phi_s_norm']
    """

    tracking_controller = True

    def __init__(self, kind: str, code: BlockCode, order: int, design: dict, *,
                 name: str, params: dict, states: list[str] | None = None) -> None:
        self.kind = kind
        self.order = order
        self.design = design
        self._code = code
        updfcn, outfcn = block_functions(code, name)
        super().__init__(updfcn, outfcn,
                         inputs=state_names(order) + reference_names(order) + ["alpha_hat"],
                         outputs=["u", "s", "phi_s_norm"], states=states,
                         name=name, params=params)


# --- the shared pieces of the templates ---------------------------------------------

def _check_P(P, n: int) -> np.ndarray:
    P = square_matrix(P, n, "P")
    check_symmetric_positive_definite(P, "P")
    return P


def _error_lines(n: int) -> list[str]:
    return [f"_e{i} = u{i} - u{n + i}" for i in range(n)]


def _s_lines(n: int) -> list[str]:
    """``_s = B^T P E`` and ``_v``, the reference of ``x_n'`` (module docstring)."""
    lines = ["_s = " + " + ".join(f"k_p{i} * _e{i}" for i in range(n))]
    inner = " + ".join(f"k_p{i} * _e{i + 1}" for i in range(n - 1))
    lines.append(f"_v = u{2 * n}" + (f" - k_ipn * ({inner})" if n > 1 else ""))
    return lines


def _s_consts(BtP: np.ndarray) -> dict:
    consts = {f"k_p{i}": float(v) for i, v in enumerate(BtP)}
    consts["k_ipn"] = 1.0 / float(BtP[-1])
    return consts


# --- certainty equivalence ----------------------------------------------------------

@dataclass(frozen=True)
class Regressor:
    """A plant written linearly in constant unknown parameters theta, for
    :func:`certainty_equivalence_controller`.

    ``function(X, v, sigma) -> (Y0, Y)`` with ``Y`` a sequence of p numbers
    such that, for the true theta, the certainty-equivalence law
    ``u = Y0 + Y(X, v, sigma) theta_hat - kd sigma`` gives
    ``h(X) sigma' + (1/2) h'(X) sigma = Y (theta_hat - theta) - kd sigma``
    (plus the disturbance) with a known inertia ``h(X) > 0`` (``1/g``), so
    that ``V = h sigma^2 / 2 + (theta_hat - theta)^T Gamma^{-1}
    (theta_hat - theta) / 2`` decreases under ``theta_hat' = -Gamma Y^T sigma``.

    Parameters
    ----------
    function : callable
        ``function(X, v, sigma) -> (Y0, Y)``, with X the plant's state, v the
        signal of the module docstring and ``sigma = s / p_n``; a
        module-level function (or a ``functools.partial`` of one), so that it
        pickles.
    n_params : int
        p, the number of unknown parameters, >= 1.
    order : int
        n, the plant's order, >= 1.
    names : tuple of str, optional
        What each parameter is, for the record; default empty.
    description : str, optional
        Where the parametrisation comes from; default ``''``.

    Raises
    ------
    ValueError
        If ``function`` is not callable, or ``n_params`` or ``order`` is not
        an integer >= 1.

    See Also
    --------
    adaptive_hinf.baselines.cart_pendulum_regressor : the cart-pendulum's.
    adaptive_hinf.baselines.genesio_tesi_regressor : Genesio-Tesi's.
    adaptive_hinf.baselines.certainty_equivalence_controller : its user.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> reg = ah.baselines.genesio_tesi_regressor()
    >>> reg.function([1.0, 2.0, 3.0], 0.5, 0.0)
    (-0.5, (1.0, 2.0, 3.0))
    """

    function: Callable
    n_params: int
    order: int
    names: tuple = ()
    description: str = ""

    def __post_init__(self):
        if not callable(self.function):
            raise ValueError("Regressor.function must be callable function(X, v, sigma)")
        for what in ("n_params", "order"):
            v = getattr(self, what)
            check_integer(v, f"Regressor.{what}", 1)


def _cart_pendulum_regressor(a: float, b: float, ell: float, g0: float, X, v: float,
                             sigma: float) -> tuple:
    """The function of :func:`cart_pendulum_regressor`, ``a = 4l/3``, ``b = 2l/3``."""
    x1, x2 = X[0], X[1]
    s1, c = math.sin(x1), math.cos(x1)
    return 0.0, (a / c * v - b * s1 / (c * c) * x2 * sigma - g0 * s1 / c,
                 -ell * c * v - 0.5 * ell * s1 * x2 * sigma + ell * x2 * x2 * s1)


def cart_pendulum_regressor(*, length: float = 0.3, gravity: float = 9.8) -> Regressor:
    """The cart-pendulum (26) linear in its masses, ``theta = [m_c + m_p, m_p]``.

    Multiplying (26) by ``h = 1/g`` gives, with ``M = m_c + m_p``, ``s1 = sin x1``,
    ``c = cos x1``, ``l`` the half-length and ``g0`` gravity::

        h(X) x2' = u + M g0 tan x1 - m_p l x2^2 s1 + h d,
        h(X) = M 4l/(3c) - m_p l c,   h' = (M 4l s1/(3c^2) + m_p l s1) x2,

    both linear in theta.  The regressor of ``h v - h' sigma/2 - h f`` is::

        Y_M  = 4l/(3c) v - (2l/3) s1/c^2 x2 sigma - g0 tan x1
        Y_mp = -l c v - (l/2) s1 x2 sigma + l x2^2 s1

    (Slotine and Li, *Applied Nonlinear Control*, 1991: the adaptive
    tracking design of Sect. 8.5 for ``h y^(n) + sum_i a_i f_i(X, t) = u``
    with constant h, here with an inertia h(X) depending on the state,
    written as for one joint of the adaptive robot trajectory controller of
    Sect. 9.2,
    ``tau = Y a_hat - K_D s``, ``a_hat' = -Gamma Y^T s``; the term
    ``-h' sigma/2`` in Y is what their skew-symmetry argument supplies there.)

    Parameters
    ----------
    length : float, optional
        ``l``, half the pole's length (m), > 0; default 0.3 (Sect. 4.1).
    gravity : float, optional
        ``g0`` (m/s^2), > 0; default 9.8.

    Returns
    -------
    Regressor
        ``n_params = 2`` (``theta = [m_c + m_p, m_p]``, kg), ``order = 2``.

    Raises
    ------
    ValueError
        If ``length`` or ``gravity`` is not a finite number > 0.

    See Also
    --------
    adaptive_hinf.baselines.certainty_equivalence_controller : uses it.
    adaptive_hinf.baselines.genesio_tesi_regressor : the other plant's.
    adaptive_hinf.cart_pendulum : the plant (26).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> Y0, Y = ah.baselines.cart_pendulum_regressor().function([0.0, 0.0], 1.0, 0.0)
    >>> Y0, [round(y, 4) for y in Y]     # 4 l / 3 = 0.4 and -l
    (0.0, [0.4, -0.3])
    """
    ell = check_positive(length, "length")
    g0 = check_positive(gravity, "gravity")
    a, b = 4.0 * ell / 3.0, 2.0 * ell / 3.0
    function = functools.partial(_cart_pendulum_regressor, a, b, ell, g0)
    return Regressor(function, 2, 2, ("m_c + m_p", "m_p"),
                     f"cart-pendulum (26), l = {ell}, gravity = {g0}")


def _genesio_tesi_regressor(X, v: float, sigma: float) -> tuple:
    """The function of :func:`genesio_tesi_regressor`."""
    x1 = X[0]
    return v - x1 * x1, (x1, X[1], X[2])


def genesio_tesi_regressor() -> Regressor:
    """The Genesio-Tesi response (29) linear in ``theta = [a, b, c]``:
    ``y3' = -theta^T X + y1^2 + u + d`` (``h = 1``), so ``Y0 = v - y1^2`` and
    ``Y = X``.

    Returns
    -------
    Regressor
        ``n_params = 3``, ``order = 3``.

    See Also
    --------
    adaptive_hinf.baselines.certainty_equivalence_controller : uses it.
    adaptive_hinf.baselines.cart_pendulum_regressor : the other plant's.
    adaptive_hinf.genesio_tesi : the plant (29).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.baselines.genesio_tesi_regressor().n_params
    3
    """
    return Regressor(_genesio_tesi_regressor, 3, 3, ("a", "b", "c"), "Genesio-Tesi response (29)")


def _ce_constants(regressor: FixedConstants, BtP: np.ndarray, keys: dict, p: int,
                  params: dict) -> dict:
    """The constants of :func:`certainty_equivalence_controller` (its ``setup``)."""
    consts = _s_consts(BtP)
    consts.update(regressor(params))          # k_reg, the regressor's function
    consts["k_kd"] = params[keys["kd"]]
    consts.update({f"k_g{j}": params[keys[f"gamma[{j}]"]] for j in range(p)})
    return consts


def certainty_equivalence_controller(regressor: Regressor, P: ArrayLike, *, kd: float,
                                     gamma: float | Sequence[float],
                                     name: str = "controller") -> BaselineController:
    """Certainty-equivalence adaptive controller with a gradient update.

    The classical design for constant unknown parameters (Slotine and Li,
    *Applied Nonlinear Control*, 1991, Sects. 8.5 and 9.2; see
    :func:`cart_pendulum_regressor`)::

        u = Y0 + Y(X, v, sigma) theta_hat - kd sigma,
        theta_hat' = -Gamma Y(X, v, sigma)^T sigma,

    with ``sigma = s / p_n``, ``s = B^T P E`` and v of the module docstring.
    ``V = h sigma^2/2 + theta_tilde^T Gamma^{-1} theta_tilde / 2`` gives
    ``V' = -kd sigma^2`` for constant theta and no disturbance, so E -> 0;
    with time-varying theta the terms in ``theta'`` are not compensated.
    The estimates ``theta_hat`` are the block's states (its initial state
    is the initial estimate, e.g. ``initial_state(loop, {"controller": ...})``).

    Parameters
    ----------
    regressor : Regressor
        The plant's linear parametrisation (:func:`cart_pendulum_regressor`,
        :func:`genesio_tesi_regressor`).
    P : array_like
        n x n symmetric positive definite: ``s = B^T P E`` (the theorems' P).
    kd : float
        Feedback gain on sigma, > 0.
    gamma : float or sequence of p floats
        Adaptation gains, ``Gamma = diag(gamma)``, > 0.
    name : str, optional
        Block name, default ``'controller'``.

    Returns
    -------
    BaselineController
        States ``theta_hat[0..p-1]``; outputs ``u``, ``s``, and
        ``phi_s_norm = ||Y|| |sigma|`` (for the record: no adaptation law
        reads it); parameters ``'<name>.kd'``, ``'<name>.gamma[j]'``.

    Raises
    ------
    ValueError
        If ``regressor`` is not a :class:`Regressor`; P is not n x n symmetric
        positive definite; ``kd`` is not > 0; ``gamma`` is not one or p
        positive numbers; or ``name`` is not a valid block name.

    See Also
    --------
    adaptive_hinf.baselines.Regressor : the parametrisation it needs.
    adaptive_hinf.baselines.sliding_mode_controller : a robust, non-adaptive baseline.
    adaptive_hinf.hinf_controller : Theorem 1's controller.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ctrl = ah.baselines.certainty_equivalence_controller(
    ...     ah.baselines.cart_pendulum_regressor(), [[20, 2], [2, 6]], kd=5.0, gamma=0.5)
    >>> ctrl.state_labels
    ['theta_hat[0]', 'theta_hat[1]']
    """
    if not isinstance(regressor, Regressor):
        raise ValueError(f"regressor must be a Regressor, got {type(regressor).__name__}")
    check_name(name)
    n, p = regressor.order, regressor.n_params
    P = _check_P(P, n)
    kd = check_positive(kd, "kd")
    g = np.atleast_1d(np.asarray(gamma, dtype=float)) if not isinstance(
        gamma, (str, bytes)) else None
    if g is None or g.ndim != 1 or g.size not in (1, p) or not np.all(np.isfinite(g)) \
            or np.any(g <= 0):
        raise ValueError(f"gamma must be a positive number or {p} positive numbers, "
                         f"got {gamma!r}")
    g = np.broadcast_to(g, (p,)).astype(float)
    keys = param_keys(name, ["kd"] + [f"gamma[{j}]" for j in range(p)])
    BtP = P[-1, :]
    reg = FixedConstants({"k_reg": regressor.function}, name,
                         {"k_reg": "the regressor's function"})
    setup = functools.partial(_ce_constants, reg, BtP, keys, p)

    output = "\n".join(
        _error_lines(n) + _s_lines(n)
        + ["_sg = _s * k_ipn",
           "_Y0, _Y = k_reg(_X, _v, _sg)",
           "y0 = _Y0 + " + " + ".join(f"_Y[{j}] * x{j}" for j in range(p)) + " - k_kd * _sg",
           "y1 = _s",
           "y2 = sqrt(" + " + ".join(f"_Y[{j}] * _Y[{j}]" for j in range(p)) + ") * fabs(_sg)"])
    # the update reads y1 (= s), so a block's own update function runs the output first
    update = "\n".join(["_gs = y1 * k_ipn"]
                       + [f"dx{j} = -k_g{j} * _Y[{j}] * _gs" for j in range(p)])
    code = BlockCode(2 * n + 2, 3, p, setup, output, update, feedthrough=True,
                     vectors={"_X": (0, n)})
    params = {keys["kd"]: kd, **{keys[f"gamma[{j}]"]: float(g[j]) for j in range(p)}}
    return BaselineController("certainty_equivalence", code, n,
                              {"P": P, "kd": kd, "gamma": g.copy(), "regressor": regressor},
                              name=name, params=params, states=state_names(p, "theta_hat"))


# --- sliding mode ---------------------------------------------------------------------

def _smc_constants(evaluate, BtP: np.ndarray, keys: dict, params: dict) -> dict:
    """The constants of :func:`sliding_mode_controller` (its ``setup``)."""
    consts = _s_consts(BtP)
    consts.update({"k_eval": evaluate, "k_fail": _singular("b(X)"),
                   "k_al": params[keys["alpha"]],
                   "k_D": params[keys["disturbance_bound"]],
                   "k_iphi": 1.0 / params[keys["boundary_layer"]],
                   "k_eta": params[keys["eta"]]})
    return consts


def sliding_mode_controller(bounds: UncertaintyBounds, P: ArrayLike, *, alpha: float,
                            disturbance_bound: float, boundary_layer: float,
                            eta: float = 0.1, name: str = "controller"
                            ) -> BaselineController:
    """Sliding-mode controller with a boundary layer, its gain sized from the bounds.

    With ``s = B^T P E``, ``sigma = s/p_n`` and v of the module docstring
    (Slotine and Li, *Applied Nonlinear Control*, 1991, Sect. 7.1: the
    sliding condition; Sect. 7.2: the boundary layer)::

        k(X, t) = L(X) + alpha ||phi(X)|| + D + |v| + eta
        u = -k(X, t) / b(X) sat(s / boundary_layer)

    Where ``|f| <= L + alpha ||phi||`` (Assumption 2 with ``||theta|| <=
    alpha``), ``|d| <= D`` and ``g >= b > 0`` (Assumption 1), outside the
    layer ``sigma sigma' <= -eta |sigma|``: the layer ``|s| <= boundary_layer``
    is reached in finite time and never left.  The gain is fixed: alpha and D
    are design values, not estimates.

    Parameters
    ----------
    bounds : UncertaintyBounds
        ``L``, ``phi``, ``b`` (the theorems' bounds).
    P : array_like
        n x n symmetric positive definite (the theorems' P).
    alpha : float
        Bound on ``||theta(t)||``, >= 0.
    disturbance_bound : float
        D, bound on ``|d(t)|``, >= 0.
    boundary_layer : float
        Width of the layer on s, > 0.
    eta : float, optional
        Reaching rate, > 0; default 0.1.
    name : str, optional
        Block name, default ``'controller'``.

    Returns
    -------
    BaselineController
        No states; outputs ``u``, ``s``, ``phi_s_norm = 0``; parameters
        ``'<name>.alpha'``, ``'<name>.disturbance_bound'``,
        ``'<name>.boundary_layer'``, ``'<name>.eta'``.

    Raises
    ------
    ValueError
        If ``bounds`` is not an :class:`adaptive_hinf.UncertaintyBounds`; P is
        not square symmetric positive definite; ``alpha`` or
        ``disturbance_bound`` is not >= 0, ``boundary_layer`` or ``eta`` not
        > 0; or ``name`` is not a valid block name.
    SimulationError
        In a simulation, when ``b(X)`` is not > 0 (the law divides by it).

    See Also
    --------
    adaptive_hinf.cart_pendulum_bounds : bounds to size the gain from.
    adaptive_hinf.baselines.certainty_equivalence_controller : an adaptive baseline.
    adaptive_hinf.hinf_controller : Theorem 1's controller, on the same bounds.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ctrl = ah.baselines.sliding_mode_controller(
    ...     ah.cart_pendulum_bounds(), [[20, 2], [2, 6]], alpha=0.5,
    ...     disturbance_bound=2.0, boundary_layer=0.5)
    >>> ctrl.kind, ctrl.nstates
    ('sliding_mode', 0)
    """
    if not isinstance(bounds, UncertaintyBounds):
        raise ValueError(f"bounds must be an UncertaintyBounds, got {type(bounds).__name__}")
    check_name(name)
    P = square_matrix(P, None, "P")
    n = P.shape[0]
    P = _check_P(P, n)
    vals = {"alpha": check_positive(alpha, "alpha", allow_zero=True),
            "disturbance_bound": check_positive(disturbance_bound, "disturbance_bound",
                                                allow_zero=True),
            "boundary_layer": check_positive(boundary_layer, "boundary_layer"),
            "eta": check_positive(eta, "eta")}
    keys = param_keys(name, list(vals))
    setup = functools.partial(_smc_constants, bounds.evaluate, P[-1, :], keys)

    output = "\n".join(
        _error_lines(n) + _s_lines(n)
        + ["_L, _pp, _b = k_eval(_X)",
           "_k = _L + k_al * sqrt(_pp) + k_D + fabs(_v) + k_eta",
           "_q = _s * k_iphi",
           "_q = 1.0 if _q > 1.0 else (-1.0 if _q < -1.0 else _q)",
           "if not _b > 0:",
           "    k_fail(t, _X, _b)",
           "y0 = -_k * _q / _b",
           "y1 = _s",
           "y2 = 0.0"])
    code = BlockCode(2 * n + 2, 3, 0, setup, output, feedthrough=True,
                     vectors={"_X": (0, n)}, stops=("k_fail",))
    return BaselineController("sliding_mode", code, n, {"P": P, "bounds": bounds, **vals},
                              name=name, params={keys[k]: v for k, v in vals.items()})


# --- feedback linearisation, with and without a linear H-infinity term ---------------

def _nominal(model, K):
    if not isinstance(model, ControlAffinePlant):
        raise ValueError(f"model must be a ControlAffinePlant (the nominal plant, e.g. "
                         f"cart_pendulum(cart_mass=1.0, pole_mass=0.3)), got "
                         f"{type(model).__name__}")
    K = as_gain(K)
    n = K.shape[0]
    if model.order != n:
        raise ValueError(f"model has order {model.order} but K has {n} entries")
    eig = np.linalg.eigvals(closed_loop_matrix(K))
    if np.max(eig.real) >= 0:
        raise ValueError(f"K = {K} does not make A = Lambda - B K^T Hurwitz "
                         f"(eigenvalues {np.round(eig, 6)})")
    return K, n


def _fl_block(kind, model, K, n, BtP, ur, design, name):
    consts = {"k_f": model.f, "k_g": model.g, "k_fail": _singular("the nominal g(X)"),
              **{f"k_K{i}": float(K[i]) for i in range(n)}}
    if BtP is not None:
        consts.update({f"k_p{i}": float(BtP[i]) for i in range(n)})
        consts["k_ur"] = ur
    setup = FixedConstants(consts, name, {"k_f": "the nominal model's f",
                                          "k_g": "the nominal model's g"})

    KE = " + ".join(f"k_K{i} * _e{i}" for i in range(n))
    lines = _error_lines(n) + ["_f = k_f(_X, t)", "_g = k_g(_X, t)",
                               "if _g == 0.0:", "    k_fail(t, _X, _g)"]
    if BtP is None:
        lines += [f"_s = {KE}", f"y0 = (u{2 * n} - _f - _s) / _g"]
    else:
        lines += ["_s = " + " + ".join(f"k_p{i} * _e{i}" for i in range(n)),
                  f"y0 = (u{2 * n} - _f - ({KE}) - k_ur * _s) / _g"]
    lines += ["y1 = _s", "y2 = 0.0"]
    code = BlockCode(2 * n + 2, 3, 0, setup, "\n".join(lines), feedthrough=True,
                     vectors={"_X": (0, n)}, stops=("k_fail",))
    return BaselineController(kind, code, n, design, name=name, params={})


def feedback_linearizing_controller(model: ControlAffinePlant, K: ArrayLike, *,
                                    name: str = "controller") -> BaselineController:
    """Feedback linearisation on a nominal model, with the gain K.

    ``u = (yr^(n) - f0(X, t) - K^T E) / g0(X, t)``, with ``f0``, ``g0`` the
    nominal model's: the error obeys ``e^(n) = -K^T E`` exactly when the
    model is the plant, and nothing corrects the mismatch otherwise.

    Parameters
    ----------
    model : ControlAffinePlant
        The nominal plant, e.g. ``cart_pendulum(cart_mass=1.0, pole_mass=0.3)``.
    K : array_like
        Gain (n,), making ``A = Lambda - B K^T`` Hurwitz (the theorems' K).
    name : str, optional
        Block name, default ``'controller'``.

    Returns
    -------
    BaselineController
        No states or parameters; outputs ``u``, ``s = K^T E``, ``phi_s_norm = 0``.

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`adaptive_hinf.ControlAffinePlant`, its
        order differs from K's length, K does not make A Hurwitz, or ``name``
        is not a valid block name.
    SimulationError
        In a simulation, when the nominal ``g0(X, t)`` is 0.

    See Also
    --------
    adaptive_hinf.baselines.linear_hinf_controller : the same with an H-infinity term.
    adaptive_hinf.design.hurwitz_gain : K from closed-loop poles.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ctrl = ah.baselines.feedback_linearizing_controller(
    ...     ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3), [2, 2])
    >>> round(float(ctrl.output(0.0, [], [0.0, 0.0, 0.0, 0.0, 1.0, 0.0])[0]), 4)   # yr'' / g0(0)
    0.43
    """
    K, n = _nominal(model, K)
    check_name(name)
    return _fl_block("feedback_linearizing", model, K, n, None, 0.0,
                     {"K": K, "model": model}, name)


def linear_hinf_controller(model: ControlAffinePlant, K: ArrayLike, *, rho: float,
                           r: float | None = None, Q: ArrayLike | None = None,
                           name: str = "controller") -> BaselineController:
    """Conventional H-infinity control: nominal feedback linearisation and a
    linear H-infinity state feedback.

    The nominal term leaves the linear error system ``E' = Lambda E + B (w + d)``
    (exact for the nominal model); its H-infinity state feedback
    ``w = -K^T E - B^T P E / (2r)``, with P the smallest solution of (6),
    ``A^T P + P A + Q + (1/rho^2 - 1/r) P B B^T P <= 0``,
    ``A = Lambda - B K^T`` (:func:`adaptive_hinf.design.solve_riccati_inequality`),
    attenuates d to ``Q^{1/2} E`` with level rho.  So::

        u = (yr^(n) - f0(X, t) - K^T E - B^T P E / (2r)) / g0(X, t)

    Theorem 1 is this law with ``b(X)`` for ``g0``, and the robust and
    adaptive terms added.

    Parameters
    ----------
    model : ControlAffinePlant
        The nominal plant.
    K : array_like
        Gain (n,), Hurwitz (the theorems' K).
    rho : float
        Attenuation level, > 0.
    r : float, optional
        H-infinity gain, default ``rho^2`` (the paper's choice).
    Q : array_like, optional
        Weight, n x n, symmetric positive definite; default ``2 I`` (the
        cart-pendulum's).
    name : str, optional
        Block name, default ``'controller'``.

    Returns
    -------
    BaselineController
        No states or parameters; outputs ``u``, ``s = B^T P E``,
        ``phi_s_norm = 0``; ``design['P']`` holds P.

    Raises
    ------
    ValueError
        As :func:`feedback_linearizing_controller`; and if ``rho`` or ``r`` is
        not > 0, Q is not n x n symmetric positive definite, or (6) has no
        solution (:func:`adaptive_hinf.design.solve_riccati_inequality`).

    See Also
    --------
    adaptive_hinf.baselines.feedback_linearizing_controller : without the H-infinity term.
    adaptive_hinf.design.solve_riccati_inequality : the P of (6).
    adaptive_hinf.hinf_controller : Theorem 1, this law made robust and adaptive.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ctrl = ah.baselines.linear_hinf_controller(
    ...     ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3), [2, 2], rho=0.3)
    >>> ctrl.design["P"].round(3)
    array([[2.5 , 0.5 ],
           [0.5 , 0.75]])
    """
    K, n = _nominal(model, K)
    check_name(name)
    rho = check_positive(rho, "rho")
    r = rho * rho if r is None else check_positive(r, "r")
    Qm = 2.0 * np.eye(n) if Q is None else check_symmetric_positive_definite(
        square_matrix(Q, n, "Q"), "Q")
    A = closed_loop_matrix(K)
    _, B = companion(n)
    P = solve_riccati_inequality(A, B, Qm, rho, r)
    return _fl_block("linear_hinf", model, K, n, P[-1, :], 1.0 / (2.0 * r),
                     {"K": K, "P": P, "Q": Qm, "rho": rho, "r": r, "model": model}, name)


def frozen_adaptation(*, name: str = "adaptation") -> ct.NonlinearIOSystem:
    """An adaptation block that holds ``alpha_hat`` at its initial value.

    ``alpha_hat' = 0``, whatever ``phi_s_norm``: in a loop with a baseline
    controller (which reads no ``alpha_hat``), or with Theorem 1 or 2 to
    show what the adaptation adds (``alpha_hat`` frozen at ``alpha_hat(0)``).

    Parameters
    ----------
    name : str, optional
        Block name, default ``'adaptation'``.

    Returns
    -------
    control.NonlinearIOSystem
        Input ``phi_s_norm``; state and output ``alpha_hat``.

    Raises
    ------
    ValueError
        If ``name`` is not a valid block name.

    See Also
    --------
    adaptive_hinf.adaptation_law : the adaptation of Theorems 1 and 2.
    adaptive_hinf.comparison.comparison_scenario : uses it for the baselines.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.baselines.frozen_adaptation().dynamics(0.0, [1.5], [2.0])
    array([0.])
    """
    check_name(name)
    code = BlockCode(1, 1, 1, FixedConstants({}, name), "y0 = x0", "dx0 = 0.0 * u0",
                     feedthrough=False, state_outputs=True)
    return make_block(code, name, inputs=["phi_s_norm"], outputs=["alpha_hat"],
                      states=["alpha_hat"])
