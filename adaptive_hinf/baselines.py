"""Baseline controllers, and the comparison of Theorems 1 and 2 against them.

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

:func:`compare` runs the comparison (:func:`comparison_scenario` builds one run
from plain values, so the runs go through :func:`adaptive_hinf.sweep.grid`
and its executors).
"""

from __future__ import annotations

import concurrent.futures
import functools
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._codegen import BlockCode, FixedConstants, block_functions, make_block
from ._naming import (
    SimulationError,
    check_name,
    check_positive,
    param_keys,
    reference_names,
    state_names,
)
from .bounds import UncertaintyBounds
from .config import get_default
from .design import (
    _as_gain,
    _square,
    check_symmetric_positive_definite,
    closed_loop_matrix,
    companion,
    solve_riccati_inequality,
)
from .models import TimeLaw
from .plants import ControlAffinePlant

if TYPE_CHECKING:
    import pandas

    from .paper import Scenario

__all__ = ["BaselineController", "Regressor", "cart_pendulum_regressor",
           "genesio_tesi_regressor", "certainty_equivalence_controller",
           "sliding_mode_controller", "feedback_linearizing_controller",
           "linear_hinf_controller", "frozen_adaptation", "comparison_scenario", "compare",
           "ComparisonResult", "tune", "CONTROLLERS", "DISTURBANCES", "TUNING_KNOBS",
           "TUNING_GRID", "TUNED_GAINS", "TUNED_LIMITS", "ACTUATOR_LAG",
           "TUNED_GAINS_LAGGED", "TUNING_MAX_EVALUATIONS", "DEFAULT_OMEGA",
           "COMPARE_MAX_EVALUATIONS"]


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
    P = _square(P, n, "P")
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
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) \
                    or v < 1:
                raise ValueError(f"Regressor.{what} must be an integer >= 1, got {v!r}")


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
    P = _square(P, None, "P")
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
    K = _as_gain(K)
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
        _square(Q, n, "Q"), "Q")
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
    adaptive_hinf.baselines.comparison_scenario : uses it for the baselines.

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





# --- the comparison -------------------------------------------------------------------

#: The controllers of the comparison, by plant.  ``'theorem1_frozen'`` and
#: ``'theorem2_frozen'``: the theorem's controller with ``alpha_hat`` frozen
#: at ``alpha_hat(0) = 0`` (:func:`frozen_adaptation`).
CONTROLLERS = {
    "cart_pendulum": ("theorem1", "theorem1_frozen", "certainty_equivalence", "sliding_mode",
                      "feedback_linearizing", "linear_hinf"),
    "genesio_tesi": ("theorem2", "theorem2_frozen", "certainty_equivalence", "sliding_mode"),
}
#: The disturbances of the comparison: the paper's sinusoid, a filtered random
#: signal (:func:`adaptive_hinf.random_disturbance`) and a chirp
#: (:func:`adaptive_hinf.chirp_disturbance`).
DISTURBANCES = ("periodic", "random", "chirp")
#: The one gain of each baseline that the tuning sets (:func:`tune`): the
#: certainty-equivalence ``kd``, the sliding-mode ``boundary_layer``, the
#: linear H-infinity ``rho``.  The others have none.
TUNING_KNOBS = {"certainty_equivalence": "kd", "sliding_mode": "boundary_layer",
                "linear_hinf": "rho"}
_CART_NOMINAL = (1.0, 0.3)     # m_c, m_p of the nominal model
_CART_M_MAX = 1.1              # the bounds (27)' m_max
_GT_MEAN = (0.0, 2.0, 1.2)
_GT_AMPLITUDE = (6.0, 2.0, 1.0)
_GT_PHASE = (0.0, math.pi / 2, math.pi)
_GT_ALPHA = 6.75      # max ||theta(t)|| of the paper's theta(t), 6.731, rounded up
_FACTORY = f"{__name__}:comparison_scenario"


def _multisine_law(seed: int, corner: float, mean: float, amplitude: float,
                   components: int = 8) -> TimeLaw:
    """``mean + amplitude r(t)`` as a law, r a non-periodic function of t with
    values in [-1, 1]: the mean of ``components`` sinusoids with the
    frequencies and phases of :func:`adaptive_hinf.random_disturbance`."""
    from .signals import _multisine

    w, ph = _multisine(seed, corner, components, 10.0 * corner)
    terms = " + ".join(f"sin(w{k} * t + p{k})" for k in range(components))
    coeffs = {**{f"w{k}": float(v) for k, v in enumerate(w)},
              **{f"p{k}": float(v) for k, v in enumerate(ph)}}
    return TimeLaw(f"mean + amplitude * (({terms}) / {float(components)!r})",
                   "a bounded multisine", mean=mean, amplitude=amplitude, **coeffs)


def _cart_mass_laws(variation: str, seed: int, omega: float, amplitude: float,
                    pole_mass_scale: float) -> tuple[TimeLaw, TimeLaw]:
    """The cart's masses of a comparison run: ``m_c`` about the nominal 1 kg,
    sinusoidal or a bounded multisine, ``m_p`` the paper's profile scaled."""
    from .paper import cart_masses

    mc, mp = cart_masses(_CART_NOMINAL[0], amplitude, omega, pole_mass_scale)
    if variation == "random":
        mc = _multisine_law(seed, omega, _CART_NOMINAL[0], amplitude)
    return mc, mp


def _choice(value, allowed, what):
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{what} must be one of {list(allowed)}, got {value!r}")
    return value


def comparison_scenario(plant: str = "cart_pendulum", controller: str = "theorem1", *,
                        omega: float | None = None, amplitude: float | None = None,
                        disturbance: str = "periodic", variation: str = "sinusoid",
                        seed: int = 0, gain: float | None = None,
                        pole_mass_scale: float = 1.0, u_max: float | None = None,
                        actuator_lag: float | None = None,
                        gains: dict[str, float] | None = None) -> Scenario:
    """One run of the comparison, built from plain values (so it pickles).

    Cart-pendulum (Sect. 4.1, T = 20 s): ``m_c(t) = 1 + amplitude sin(omega t)``
    (``variation='sinusoid'``; default 0.1 kg, 2 rad/s: the paper's) or
    ``1 + amplitude r(t)`` (``'random'``: r a non-periodic signal in [-1, 1],
    the mean of 8 sinusoids drawn as for :func:`adaptive_hinf.random_disturbance`
    with corner omega and ``seed``), ``m_p(t)`` the paper's times
    ``pole_mass_scale``, the
    reference ``0.12 sin(pi t/3)``, ``X(0) = [0.05, 0]``; every design uses
    ``K = [2, 2]``, ``P = [[20, 2], [2, 6]]`` and the bounds (27) with
    ``m_max = 1.1`` (the largest cart mass the bounds allow is ``1 + 0.1``).
    Theorem 1 with ``rho = 0.3``, ``r = rho^2``, ``gamma = 0.5``; the nominal
    model of the feedback-linearising baselines ``m_c = 1``, ``m_p = 0.3``
    (the mean of ``m_p(t)`` over 20 s); the certainty-equivalence estimates
    start there, ``theta_hat(0) = [1.3, 0.3]``, with ``gamma = 0.5``; the
    sliding mode has ``alpha = 0.5`` (``eta = m_p/(m_c + m_p) <= 1/2`` where
    ``m_p <= m_c``), ``D = 2``, ``eta = 0.1``.  Disturbances: ``'periodic'``
    ``2 sin 5t`` (Case 1), ``'random'`` :func:`adaptive_hinf.random_disturbance`
    with rms ``sqrt 2`` (the sinusoid's), corner 5 rad/s and ``seed``,
    ``'chirp'`` amplitude 2 from 0.5 to 20 rad/s over 20 s.  The designs
    never change with ``amplitude``, ``omega`` or ``pole_mass_scale``: those
    move the plant, not what the controllers were told.

    Genesio-Tesi (Sect. 4.2, T = 60 s): ``theta_i(t) = mean_i + amplitude
    amp_i sin(omega t + phase_i)`` (``variation='sinusoid'``; amplitude 1
    and omega = 1 rad/s are the paper's) or ``mean_i + amplitude amp_i r_i(t)``
    (``'random'``: r_i a non-periodic signal in [-1, 1], the mean of 8
    sinusoids drawn as for :func:`adaptive_hinf.random_disturbance` with
    corner omega and seed ``seed + i``); Theorem 2 as in the paper; the
    certainty-equivalence estimates start at the mean ``(0, 2, 1.2)`` with
    ``gamma = 0.2``; the sliding mode has ``alpha = 6.75`` (the largest
    ``||theta(t)||`` of the paper's theta), ``D = 0.5``.  Disturbances
    ``0.5 sin 2t``, a random signal of rms ``0.5/sqrt 2`` and corner 2 rad/s,
    a chirp of amplitude 0.5 from 0.2 to 10 rad/s over 60 s.

    Parameters
    ----------
    plant : {'cart_pendulum', 'genesio_tesi'}, optional
        The plant; default ``'cart_pendulum'``.
    controller : str, optional
        One of :data:`CONTROLLERS` for the plant; default ``'theorem1'``.
    omega : float, optional
        The parameters' variation frequency (rad/s), >= 0.
    amplitude : float, optional
        Cart: the cart-mass amplitude a (kg), ``0 <= a < 1``; Genesio-Tesi: the
        factor on the paper's amplitudes of theta, >= 0.
    disturbance : {'periodic', 'random', 'chirp'}, optional
        The disturbance (see above); default ``'periodic'``.
    variation : {'sinusoid', 'random'}, optional
        How the cart mass or theta varies; default ``'sinusoid'``.
    seed : int, optional
        Seed (>= 0) of the random disturbance and of a random cart mass or
        theta; default 0.
    gain : float, optional
        The baseline's tuned gain (:data:`TUNING_KNOBS`); default
        :data:`TUNED_GAINS`.
    pole_mass_scale : float, optional
        Cart: the factor on the paper's pole mass ``m_p(t)``
        (:func:`adaptive_hinf.paper_pole_mass`), > 0; default 1.  Beyond about
        1.6 the pole outweighs the cart somewhere on [0, 20 s], outside the set
        ``m_p <= m_c <= m_max`` the bounds (27) assume.  Genesio-Tesi: 1 only.
    u_max : float, optional
        A saturation of the control at ``+-u_max``
        (:func:`adaptive_hinf.saturation` as the loop's actuator), > 0;
        ``math.inf`` for none.  Default :data:`TUNED_LIMITS` (the effort
        budget of a baseline the tuning could not keep within it), else none.
    actuator_lag : float, optional
        The corner frequency w_a (rad/s) of a first-order actuator
        ``w_a/(s + w_a)`` between the controller (after the saturation, if
        any) and the plant, > 0; default none (an ideal actuator).
    gains : dict, optional
        ``{controller: gain}``: the gain of this run's controller when ``gain``
        is not given (e.g. the gains :func:`tune` chose behind an actuator);
        other controllers' entries are ignored.  Default :data:`TUNED_GAINS`.

    Returns
    -------
    adaptive_hinf.paper.Scenario
        With ``recipe`` naming this function, for :mod:`adaptive_hinf.sweep`.

    Raises
    ------
    ValueError
        Naming the argument: an unknown ``plant``, ``controller``,
        ``disturbance`` or ``variation``; ``omega`` or ``amplitude`` < 0, a
        cart amplitude >= 1 kg, ``omega = 0`` with ``variation='random'``;
        ``pole_mass_scale``, ``u_max``, ``actuator_lag`` or a gain not > 0, or
        ``pole_mass_scale`` other than 1 for Genesio-Tesi; ``gain`` for a
        controller without a tuned gain, or ``gains`` not a dict of tuned
        controllers; ``seed`` not an integer >= 0.

    See Also
    --------
    adaptive_hinf.baselines.compare : runs these scenarios over a grid.
    adaptive_hinf.baselines.tune : chooses the baselines' gains.
    adaptive_hinf.paper.cart_pendulum_scenario : the paper's Case 1 it starts from.

    Examples
    --------
    >>> from adaptive_hinf import baselines
    >>> s = baselines.comparison_scenario("cart_pendulum", "sliding_mode", omega=10.0)
    >>> s.name, s.blocks["controller"].kind
    ('cart_pendulum_sliding_mode', 'sliding_mode')
    """
    from . import paper
    from .closed_loop import closed_loop
    from .closed_loop import initial_state as initial_state_of
    from .signals import _check_seed, chirp_disturbance, random_disturbance

    plant = _choice(plant, CONTROLLERS, "plant")
    controller = _choice(controller, CONTROLLERS[plant], "controller")
    disturbance = _choice(disturbance, DISTURBANCES, "disturbance")
    variation = _choice(variation, ("sinusoid", "random"), "variation")
    seed = _check_seed(seed)
    cart = plant == "cart_pendulum"
    omega = (2.0 if cart else 1.0) if omega is None else check_positive(
        omega, "omega", allow_zero=True)
    amplitude = (0.1 if cart else 1.0) if amplitude is None else check_positive(
        amplitude, "amplitude", allow_zero=True)
    if cart and not amplitude < _CART_NOMINAL[0]:
        raise ValueError(f"amplitude (the cart_mass_amplitude a) must be < "
                         f"{_CART_NOMINAL[0]:g} kg for the cart-pendulum (m_c(t) = 1 + a "
                         f"sin(omega t) stays positive), got {amplitude!r}")
    if variation == "random" and not omega > 0:
        raise ValueError("omega must be > 0 for variation='random' (the corner frequency "
                         f"of the random parameters), got {omega!r}")
    mps = check_positive(pole_mass_scale, "pole_mass_scale")
    if not cart and mps != 1.0:
        raise ValueError(f"pole_mass_scale: Genesio-Tesi has no pole mass, got {mps!r}")
    u_max_given = u_max
    lag_corner = None if actuator_lag is None else check_positive(actuator_lag, "actuator_lag")
    if u_max is None:
        u_max = TUNED_LIMITS.get((plant, controller))
    elif not (isinstance(u_max, (int, float)) and not isinstance(u_max, bool)
              and u_max == math.inf):
        u_max = check_positive(u_max, "u_max")
    knob = TUNING_KNOBS.get(controller)
    gain_given = gain
    if gains is not None:
        if not isinstance(gains, dict) or not all(
                isinstance(k, str) and k in TUNING_KNOBS for k in gains):
            raise ValueError(f"gains must be a dict {{controller: gain}} with controllers "
                             f"among {list(TUNING_KNOBS)}, got {gains!r}")
        gains = {k: check_positive(v, f"gains[{k!r}]") for k, v in gains.items()}
        if gain is None and controller in gains:
            gain = gains[controller]
    if gain_given is not None and knob is None:
        raise ValueError(f"gain: the controller {controller!r} has no tuned gain")
    if knob is not None:
        gain = TUNED_GAINS.get((plant, controller), math.nan) if gain is None else \
            check_positive(gain, "gain")
        if not math.isfinite(gain):
            raise ValueError(f"gain: no tuned value for {(plant, controller)}; run tune()")
    if cart:
        base = paper.cart_pendulum_scenario(1, 0.3, cart_mass_amplitude=amplitude,
                                            cart_mass_frequency=omega,
                                            pole_mass_scale=mps)
        dist = {"periodic": lambda: base.blocks["disturbance"],
                "random": lambda: random_disturbance(math.sqrt(2.0), 5.0, seed=seed),
                "chirp": lambda: chirp_disturbance(2.0, 0.5, 20.0, 20.0)}[disturbance]()
        K, P, bounds = base.design["K"], base.design["P"], base.design["bounds"]
        x0 = {"plant": [0.05, 0.0]}
        reg, ce_gamma, theta0 = cart_pendulum_regressor(), 0.5, [1.3, 0.3]
        smc_alpha, smc_D = 0.5, 2.0
        plant_block = base.blocks["plant"]
        if variation == "random":
            from .plants import cart_pendulum

            mc, mp = _cart_mass_laws(variation, seed, omega, amplitude, mps)
            plant_block = cart_pendulum(cart_mass=mc, pole_mass=mp)
    else:
        amps = tuple(amplitude * a for a in _GT_AMPLITUDE)
        base = paper.genesio_tesi_scenario(theta_amplitude=amps,
                                           theta_frequency=(omega,) * 3)
        dist = {"periodic": lambda: base.blocks["disturbance"],
                "random": lambda: random_disturbance(0.5 / math.sqrt(2.0), 2.0, seed=seed),
                "chirp": lambda: chirp_disturbance(0.5, 0.2, 10.0, 60.0)}[disturbance]()
        K, P, bounds = base.design["K"], base.design["P"], base.design["bounds"]
        x0 = {"plant": [-2.0, 2.0, -2.0], "reference": [0.0, -1.0, 1.0]}
        reg, ce_gamma, theta0 = genesio_tesi_regressor(), 0.2, list(_GT_MEAN)
        smc_alpha, smc_D = _GT_ALPHA, 0.5
        plant_block = base.blocks["plant"]
        if variation == "random":
            from .plants import genesio_tesi

            a, b, c = (_multisine_law(seed + i, omega, _GT_MEAN[i], amps[i])
                       for i in range(3))
            plant_block = genesio_tesi(a=a, b=b, c=c)
    adapt = base.blocks["adaptation"]
    if controller.startswith("theorem"):
        ctrl = base.blocks["controller"]
        if controller.endswith("frozen"):
            adapt = frozen_adaptation()
    else:
        adapt = frozen_adaptation()
        g = math.nan if gain is None else float(gain)
        if controller == "certainty_equivalence":
            ctrl = certainty_equivalence_controller(reg, P, kd=g, gamma=ce_gamma)
            x0["controller"] = theta0
        elif controller == "sliding_mode":
            ctrl = sliding_mode_controller(bounds, P, alpha=smc_alpha,
                                           disturbance_bound=smc_D, boundary_layer=g)
        else:
            from .plants import cart_pendulum

            model = cart_pendulum(cart_mass=_CART_NOMINAL[0], pole_mass=_CART_NOMINAL[1])
            ctrl = (feedback_linearizing_controller(model, K)
                    if controller == "feedback_linearizing"
                    else linear_hinf_controller(model, K, rho=g))
    blocks = {"plant": plant_block, "reference": base.blocks["reference"],
              "disturbance": dist, "controller": ctrl, "adaptation": adapt}
    limit = None if u_max is None or u_max == math.inf else float(u_max)
    chain: list = []
    if limit is not None:
        from .actuators import saturation

        chain.append(saturation(limit))
    if lag_corner is not None:
        chain.append(ct.tf([lag_corner], [1.0, lag_corner], name="lag"))
    if chain:
        blocks["actuator"] = chain[0] if len(chain) == 1 else chain
    system = closed_loop(**blocks)
    kwargs = {"plant": plant, "controller": controller, "omega": omega,
              "amplitude": amplitude, "disturbance": disturbance, "variation": variation,
              "seed": seed, "gain": None if gain_given is None else gain,
              "pole_mass_scale": mps, "u_max": u_max_given, "actuator_lag": lag_corner,
              "gains": gains}
    return paper.Scenario(
        name=f"{plant}_{controller}", system=system,
        initial_state=initial_state_of(system, x0), T=base.T,
        error_components=base.error_components, blocks=blocks,
        design={**(base.design if controller.startswith("theorem") else {}),
                "K": K, "P": P, "bounds": bounds, "gain": gain, "knob": knob,
                "u_max": limit, "actuator_lag": lag_corner,
                "theta": paper.theorem_theta(plant_block)},
        description=f"{plant}, {controller}, omega = {omega:g} rad/s, amplitude = "
                    f"{amplitude:g}, disturbance {disturbance}, variation {variation}"
                    + (f", pole mass x {mps:g}" if mps != 1.0 else "")
                    + (f", |u| <= {limit:g}" if limit is not None else "")
                    + (f", actuator lag {lag_corner:g} rad/s" if lag_corner else ""),
        recipe=(_FACTORY, kwargs))


#: The values :func:`tune` chooses from: 36 values from 1e-4 to 1e3, five a decade.
TUNING_GRID = tuple(float(v) for v in np.logspace(-4.0, 3.0, 36))


#: The gains :func:`tune` chose (``TUNING_GRID[k]``), the defaults of
#: :func:`comparison_scenario`; ``tests/test_baselines.py`` runs the tuning
#: again.  Both sliding modes sit at the grid's lower edge: in these models
#: (no sampling, no unmodelled dynamics) a thinner boundary layer lowers the
#: late error about in proportion and costs no peak ``|u|``.
TUNED_GAINS: dict[tuple[str, str], float] = {
    ("cart_pendulum", "certainty_equivalence"): TUNING_GRID[28],   # kd = 10^1.6
    ("cart_pendulum", "sliding_mode"): TUNING_GRID[0],             # boundary layer 1e-4
    ("cart_pendulum", "linear_hinf"): TUNING_GRID[14],             # rho = 10^-1.2
    ("genesio_tesi", "certainty_equivalence"): TUNING_GRID[29],    # kd = 10^1.8
    ("genesio_tesi", "sliding_mode"): TUNING_GRID[0],              # boundary layer 1e-4
}

#: The saturation :func:`tune` gave a baseline that no gain keeps within the
#: budget (``u_max`` of :func:`comparison_scenario`): the cart-pendulum's
#: sliding mode demands ``k(X(0))/b(X(0)) = 4.58 N`` at t = 0 whatever its
#: boundary layer (below 0.65), against Theorem 1's peak of 3.7534 N; the
#: limit is that budget rounded down.
TUNED_LIMITS: dict[tuple[str, str], float] = {
    ("cart_pendulum", "sliding_mode"): 3.753,
}

#: The corner frequency (rad/s) of the first-order actuator behind which
#: :data:`TUNED_GAINS_LAGGED` were tuned.
ACTUATOR_LAG = 20.0

#: The gains ``tune(plant, controller, actuator_lag=ACTUATOR_LAG)`` chose
#: (``TUNING_GRID[k]``; ``tests/test_baselines.py`` runs the tuning again):
#: behind the actuator every baseline keeps within the budget unsaturated
#: and no gain sits at the grid's edge.  With an ideal actuator the
#: sliding modes' thinnest layer wins; behind this one it chatters, and a
#: thinner layer needs more evaluations: on Genesio-Tesi 153,000 at 10^-2.4,
#: 210,000 at 10^-2.6 and 346,000 at 10^-3.  10^-2.6 sits at the tuning's
#: budget (:data:`TUNING_MAX_EVALUATIONS`), so it finishes within it on some
#: processors and not on others; the stored layer is the thinnest that
#: finishes with a margin, 10^-2.4.
TUNED_GAINS_LAGGED: dict[tuple[str, str], float] = {
    ("cart_pendulum", "certainty_equivalence"): TUNING_GRID[31],   # kd = 10^2.2
    ("cart_pendulum", "sliding_mode"): TUNING_GRID[3],             # boundary layer 10^-3.4
    ("cart_pendulum", "linear_hinf"): TUNING_GRID[13],             # rho = 10^-1.4
    ("genesio_tesi", "certainty_equivalence"): TUNING_GRID[34],    # kd = 10^2.8
    ("genesio_tesi", "sliding_mode"): TUNING_GRID[8],              # boundary layer 10^-2.4
}

#: The evaluation budget of each tuning run: a run that needs more (a boundary
#: layer too thin for the actuator, which chatters) does not succeed.
TUNING_MAX_EVALUATIONS = 200_000


def _tuning_runs(plant, controller, values, u_max, lag):
    tried = []
    for g in values:
        s = comparison_scenario(plant, controller, gain=g,
                                u_max=math.inf if u_max is None else u_max, actuator_lag=lag)
        try:
            with warnings.catch_warnings():   # a diverging run overflows: it is recorded
                warnings.simplefilter("ignore", RuntimeWarning)
                m = s.metrics(s.simulate(max_evaluations=TUNING_MAX_EVALUATIONS))
            tried.append((g, m["max_abs_u"], m["max_abs_error_last_5s"]))
        except SimulationError:
            tried.append((g, math.nan, math.nan))
    return tried


def tune(plant: str, controller: str, *, target: float | None = None,
         grid: Sequence[float] = TUNING_GRID, actuator_lag: float | None = None) -> dict:
    """The tuning rule: the baseline's one gain (:data:`TUNING_KNOBS`), chosen
    once, on the paper's case, within the theorem's control effort.

    The paper's case is :func:`comparison_scenario` with its defaults (the
    cart-pendulum's Case 1; Genesio-Tesi as in Sect. 4.2).  Every value of
    ``grid`` is run there, without a saturation; among the runs that succeed
    (within :data:`TUNING_MAX_EVALUATIONS` evaluations) with a peak ``|u|`` at
    most ``target`` (default: the peak ``|u|`` of Theorem 1, ``rho = 0.3``, or
    of Theorem 2 on the same case), the one with
    the smallest late error (``max_abs_error_last_5s``) is chosen: the best
    the baseline does within the same effort.  When no value keeps within the
    budget, the budget is imposed: every value is run again with the control
    saturated at ``+-target`` (``u_max``), and the one with the smallest late
    error among the runs that succeed is chosen.  The peak ``|u|`` is not
    monotone in the gains (a weak gain lets the pendulum fall, which costs
    effort too), hence a grid, not a bisection.

    Parameters
    ----------
    plant : {'cart_pendulum', 'genesio_tesi'}
        The plant.
    controller : {'certainty_equivalence', 'sliding_mode', 'linear_hinf'}
        The baseline, compared on ``plant`` (:data:`CONTROLLERS`).
    target : float, optional
        The budget on the peak ``|u|`` (the plant's input unit, N for the
        cart), > 0; default the theorem's.
    grid : sequence of float, optional
        The values tried, each > 0; default :data:`TUNING_GRID`.
    actuator_lag : float, optional
        Tune behind a first-order actuator of this corner frequency (rad/s;
        :func:`comparison_scenario`); the default budget is then the theorem's
        peak ``|u|`` behind the same actuator.  Default: an ideal actuator (how
        :data:`TUNED_GAINS` were chosen).

    Returns
    -------
    dict
        ``'gain'``, ``'within_budget'`` (bool: a value kept within it
        unsaturated), ``'u_max'`` (the saturation imposed, or None),
        ``'at_edge'`` (bool: the gain is the grid's smallest or largest
        value), ``'target'``, ``'max_abs_u'`` and ``'max_abs_error_last_5s'``
        of the chosen run, and ``'tried'``: ``(gain, max_abs_u,
        max_abs_error_last_5s)`` for every value, unsaturated (NaN for a run
        that failed), and ``'tried_saturated'`` the same with the
        saturation (empty when none was needed).

    Raises
    ------
    ValueError
        If ``plant`` or ``controller`` is unknown or not compared on that
        plant, ``grid`` is not a non-empty sequence of gains > 0, ``target``
        or ``actuator_lag`` is not > 0, or no value of the grid gives a run
        that succeeds within the budget, saturated or not.

    See Also
    --------
    adaptive_hinf.baselines.TUNED_GAINS : what this rule chose.
    adaptive_hinf.baselines.comparison_scenario : the runs it makes.
    adaptive_hinf.baselines.compare : uses the tuned gains.

    Examples
    --------
    >>> from adaptive_hinf import baselines
    >>> res = baselines.tune("cart_pendulum", "linear_hinf", grid=[0.1, 0.3, 1.0])
    >>> res["gain"], res["within_budget"], res["u_max"], res["at_edge"]
    (0.1, True, None, True)
    """
    plant = _choice(plant, CONTROLLERS, "plant")
    controller = _choice(controller, TUNING_KNOBS, "controller")
    if controller not in CONTROLLERS[plant]:
        raise ValueError(f"controller {controller!r} is not compared on {plant!r}")
    if isinstance(grid, (str, bytes)) or not hasattr(grid, "__iter__"):
        raise ValueError(f"grid must be a sequence of gains > 0, got {grid!r}")
    values = [check_positive(g, "grid") for g in grid]
    if not values:
        raise ValueError("grid must hold at least one gain")
    lag = None if actuator_lag is None else check_positive(actuator_lag, "actuator_lag")
    if target is None:
        s = comparison_scenario(plant, CONTROLLERS[plant][0], actuator_lag=lag)
        target = s.metrics(s.simulate())["max_abs_u"]
    target = check_positive(target, "target")
    tried = _tuning_runs(plant, controller, values, None, lag)
    within = [t for t in tried if math.isfinite(t[1]) and t[1] <= target]
    saturated: list = []
    if not within:
        saturated = _tuning_runs(plant, controller, values, target, lag)
        within = [t for t in saturated if math.isfinite(t[1])]
    if not within:
        raise ValueError(f"grid: no value of {TUNING_KNOBS[controller]} gives a run of "
                         f"{controller} on {plant} that succeeds within the budget "
                         f"{target:g}, saturated or not")
    best = min(within, key=lambda t: t[2])
    return {"gain": best[0], "within_budget": not saturated,
            "u_max": target if saturated else None,
            "at_edge": best[0] in (min(values), max(values)), "target": target,
            "max_abs_u": best[1], "max_abs_error_last_5s": best[2], "tried": tried,
            "tried_saturated": saturated}


#: Default frequencies of the parameters' variation (rad/s) of :func:`compare`.
DEFAULT_OMEGA = (0.01, 0.1, 1.0, 10.0, 100.0)


@dataclass
class ComparisonResult:
    """The runs of :func:`compare`.

    Made by :func:`compare`; each parameter is kept as the attribute of the
    same name.

    Parameters
    ----------
    plant : str
        ``'cart_pendulum'`` or ``'genesio_tesi'``.
    sweep : adaptive_hinf.sweep.SweepResult
        The runs, as the sweep made them (records, errors on a common grid).
    u_max : float or None, optional
        The saturation :func:`compare` was given (N for the cart; None, the
        default: each controller's :data:`TUNED_LIMITS`).
    actuator_lag : float or None, optional
        The corner frequency (rad/s) of the actuator :func:`compare` was
        given (None, the default: ideal).

    See Also
    --------
    adaptive_hinf.baselines.compare : makes it.
    adaptive_hinf.sweep.SweepResult : the runs it holds.

    Examples
    --------
    >>> from adaptive_hinf import baselines
    >>> res = baselines.compare("cart_pendulum", controllers=["theorem1"], omega=[2.0],
    ...                         disturbance=["periodic"], T=0.5)
    >>> [[r["controller"], r["omega"], r["success"]] for r in res.rows()]
    [['theorem1', 2.0, True]]
    """

    plant: str
    sweep: object
    u_max: float | None = None
    actuator_lag: float | None = None

    def __len__(self) -> int:
        return len(self.sweep.records)   # type: ignore[attr-defined]

    def rows(self) -> list[dict]:
        """The runs as a table: one row per run, in run order.

        Returns
        -------
        list of dict
            Per run: ``controller``, ``omega``, ``disturbance``,
            ``amplitude``, ``variation``, ``pole_mass_scale``, ``seed``, the
            metrics of ``metrics.json`` (:data:`adaptive_hinf.sweep.METRICS`),
            ``success``, ``reason`` (why a run failed, '' if it did not),
            ``u_max`` (the saturation of the control, ``inf`` for none),
            ``actuator_lag`` (the actuator's corner frequency in rad/s,
            ``inf`` for an ideal one), ``outside_design_set`` and
            ``design_set_violation`` (how the run's plant or disturbance
            leaves the set the designs assume, '' if not).

        See Also
        --------
        ComparisonResult.to_pandas : These rows as a data frame.
        adaptive_hinf.sweep.SweepResult.rows : The sweep's own records, flattened.

        Examples
        --------
        >>> from adaptive_hinf import baselines
        >>> res = baselines.compare("cart_pendulum", controllers=["linear_hinf"],
        ...                         omega=[2.0], disturbance=["chirp"], T=0.5)
        >>> row = res.rows()[0]
        >>> row["controller"], row["u_max"], row["outside_design_set"]
        ('linear_hinf', inf, False)
        """
        from .sweep import METRICS

        out = []
        for r in self.sweep.records:   # type: ignore[attr-defined]
            row = {k: r.get(k) for k in ("controller", "omega", "disturbance", "amplitude",
                                         "variation", "pole_mass_scale", "seed")}
            row.update({m: r[m] for m in METRICS})
            row["success"] = bool(r["success"])
            row["reason"] = r["message"]
            lim = TUNED_LIMITS.get((self.plant, row["controller"]), math.inf) \
                if self.u_max is None else self.u_max
            row["u_max"] = float(lim)
            row["actuator_lag"] = math.inf if self.actuator_lag is None \
                else float(self.actuator_lag)
            row["outside_design_set"] = bool(r.get("outside_design_set", False))
            row["design_set_violation"] = r.get("design_set_violation", "")
            out.append(row)
        return out

    def to_pandas(self) -> pandas.DataFrame:
        """The runs as a :class:`pandas.DataFrame` (the ``sweep`` extra).

        Returns
        -------
        pandas.DataFrame
            One row per run, the columns of :meth:`rows`, indexed from 0.

        Raises
        ------
        ImportError
            If pandas is not installed.

        See Also
        --------
        ComparisonResult.rows : The same rows as a list of dicts.
        adaptive_hinf.sweep.SweepResult.to_pandas : The sweep's records as a data frame.

        Examples
        --------
        >>> from adaptive_hinf import baselines
        >>> res = baselines.compare("genesio_tesi", controllers=["sliding_mode"],
        ...                         omega=[1.0], disturbance=["periodic"], T=0.5)
        >>> list(res.to_pandas().columns)[:3]
        ['controller', 'omega', 'disturbance']
        """
        try:
            import pandas as pd
        except ImportError:   # pragma: no cover - pandas is in the test extra
            raise ImportError("ComparisonResult.to_pandas needs pandas: install the 'sweep' "
                              'extra, pip install "adaptive-hinf[sweep]"') from None
        return pd.DataFrame(self.rows())


def _values(value, default, what, check):
    vals = default if value is None else value
    if isinstance(vals, (str, bytes)) or not hasattr(vals, "__iter__"):
        raise ValueError(f"{what} must be a sequence, got {value!r}")
    vals = [check(v) for v in vals]
    if not vals:
        raise ValueError(f"{what} must not be empty")
    return vals


#: Default budget of right-hand-side evaluations per run of :func:`compare`:
#: enough for every run of the stated experiments that does not diverge.
COMPARE_MAX_EVALUATIONS = 500_000


def compare(plant: str, *, controllers: Sequence[str] | None = None,
            omega: Sequence[float] | None = None,
            disturbance: Sequence[str] | None = None,
            amplitude: Sequence[float] | None = None,
            variation: Sequence[str] | None = None,
            pole_mass_scale: Sequence[float] | None = None, seed: int = 0,
            T: float | None = None, workers: int | None = None,
            executor: concurrent.futures.Executor | None = None,
            progress: bool = False, u_max: float | None = None,
            actuator_lag: float | None = None, gains: dict[str, float] | None = None,
            max_evaluations: int = COMPARE_MAX_EVALUATIONS) -> ComparisonResult:
    """Theorem 1 or 2 against the baselines, on the same plant, disturbances and effort.

    One run of :func:`comparison_scenario` for every combination of the
    controllers, ``omega``, the disturbances, ``amplitude``, ``variation``
    and ``pole_mass_scale``,
    through :func:`adaptive_hinf.sweep.grid` (so ``workers=N`` runs them in
    N processes and ``executor=`` on any :class:`concurrent.futures.Executor`);
    each baseline with its tuned gain (:data:`TUNED_GAINS`, :func:`tune`).

    Parameters
    ----------
    plant : {'cart_pendulum', 'genesio_tesi'}
        The plant.
    controllers : sequence of str, optional
        Default all of :data:`CONTROLLERS` for the plant.
    omega : sequence of float, optional
        The parameters' variation frequencies (rad/s); default
        :data:`DEFAULT_OMEGA`, 0.01 to 100 rad/s.
    disturbance : sequence of str, optional
        Default :data:`DISTURBANCES` (periodic, random, chirp).
    amplitude : sequence of float, optional
        Default the paper's (cart: a = 0.1 kg, the largest the bounds allow;
        Genesio-Tesi: the factor 1).
    variation : sequence of str, optional
        ``'sinusoid'`` and/or ``'random'`` (the cart mass or theta); default
        ``['sinusoid']``.
    pole_mass_scale : sequence of float, optional
        Cart: factors on the paper's pole mass, each > 0; default ``[1]``.
    seed : int, optional
        Seed of the random signals, default 0.
    T : float, optional
        Horizon (s); default the scenario's (20 s, 60 s).
    workers : int, optional
        Run in the toolbox's own pool of this many processes
        (:func:`adaptive_hinf.sweep.grid`); default in this process.
    executor : concurrent.futures.Executor, optional
        Run on this executor instead (not with ``workers``).
    progress : bool, optional
        A progress bar; default False.
    u_max : float, optional
        Saturate every controller's output at ``+-u_max`` (the same actuator
        for all; ``math.inf``: no saturation for any).  Default: each
        controller's :data:`TUNED_LIMITS` entry, if it has one.
    actuator_lag : float, optional
        Put every controller behind the same first-order actuator of this
        corner frequency (rad/s; :func:`comparison_scenario`).
    gains : dict, optional
        ``{controller: gain}`` instead of :data:`TUNED_GAINS` (e.g. what
        ``tune(..., actuator_lag=...)`` chose).
    max_evaluations : int, optional
        Budget of right-hand-side evaluations per run, default
        :data:`COMPARE_MAX_EVALUATIONS` (the sweeps' default, 200,000, stops
        Theorem 2 on Genesio-Tesi at omega = 100 rad/s near t = 51 s of 60 s:
        that run needs about 243,000; a run that diverges stops earlier).

    Returns
    -------
    ComparisonResult
        Every row says whether the run's plant left the set the designs were
        made for (``outside_design_set``, ``design_set_violation``): the cart's
        ``m_p <= m_c <= m_max = 1.1 kg`` and the sliding modes' ``|d| <= D``,
        Genesio-Tesi's ``||theta(t)|| <= 6.75`` and ``|d| <= D`` (what only
        the sliding mode assumes; the bounds of Theorem 2 hold for every theta).

    Raises
    ------
    ValueError
        Naming the argument: an unknown ``plant``, controller, disturbance or
        variation; an empty sequence; ``omega`` or ``amplitude`` < 0,
        ``pole_mass_scale`` not > 0 (or other than 1 for Genesio-Tesi); and as
        :func:`comparison_scenario` and :func:`adaptive_hinf.sweep.grid`.
    adaptive_hinf.sweep.SweepInterrupted
        If ``executor`` breaks; the finished records are kept.

    See Also
    --------
    adaptive_hinf.baselines.comparison_scenario : one run of the comparison.
    adaptive_hinf.baselines.tune : how the baselines' gains were chosen.
    adaptive_hinf.sweep.grid : what runs the combinations.

    Examples
    --------
    >>> from adaptive_hinf import baselines
    >>> res = baselines.compare("cart_pendulum", controllers=["theorem1", "sliding_mode"],
    ...                         omega=[2.0], disturbance=["random"], T=0.5)
    >>> len(res)
    2
    """
    from . import sweep
    from .signals import _check_seed

    plant = _choice(plant, CONTROLLERS, "plant")
    ctrls = _values(controllers, CONTROLLERS[plant], "controllers",
                    lambda c: _choice(c, CONTROLLERS[plant], "controllers"))
    omegas = _values(omega, DEFAULT_OMEGA, "omega",
                     lambda w: check_positive(w, "omega", allow_zero=True))
    dists = _values(disturbance, DISTURBANCES, "disturbance",
                    lambda d: _choice(d, DISTURBANCES, "disturbance"))
    amps = _values(amplitude, [0.1 if plant == "cart_pendulum" else 1.0], "amplitude",
                   lambda a: check_positive(a, "amplitude", allow_zero=True))
    vars_ = _values(variation, ["sinusoid"], "variation",
                    lambda v: _choice(v, ("sinusoid", "random"), "variation"))
    scales = _values(pole_mass_scale, [1.0], "pole_mass_scale",
                     lambda m: check_positive(m, "pole_mass_scale"))
    if plant != "cart_pendulum" and scales != [1.0]:
        raise ValueError(f"pole_mass_scale: Genesio-Tesi has no pole mass, got {scales!r}")
    base = comparison_scenario(plant, ctrls[0], seed=_check_seed(seed), u_max=u_max,
                               actuator_lag=actuator_lag, gains=gains)
    if u_max is not None:
        u_max = float(base.recipe[1]["u_max"])
    actuator_lag = base.recipe[1]["actuator_lag"]
    res = sweep.grid(base, {"controller": ctrls, "omega": omegas, "disturbance": dists,
                            "amplitude": amps, "variation": vars_,
                            "pole_mass_scale": scales},
                     T=T, workers=workers, executor=executor, progress=progress,
                     max_evaluations=max_evaluations)
    for r in res.records:
        r["seed"] = seed
    return ComparisonResult(plant, res, u_max, actuator_lag)


# --- the set the designs assume ----------------------------------------------------

def _comparison_design_set(kw: dict, T: float, response=None) -> str:
    """Why a run of :func:`comparison_scenario` leaves the set its controller's
    bounds assume (for :func:`adaptive_hinf.sweep.register_family`), or ''.

    Only the designs that rest on bounds have such a set: Theorem 1 (frozen
    or not) and the cart's sliding mode assume ``m_p <= m_c <= m_max`` (the
    bounds (27)); the sliding modes also ``|d| <= D`` and, on Genesio-Tesi,
    ``||theta(t)|| <= alpha``.  Theorem 2's bounds hold for every theta; the
    certainty-equivalence, feedback-linearising and linear H-infinity designs
    use no bounds."""
    from .plants import CART_PENDULUM

    ctrl, cart = kw["controller"], kw["plant"] == "cart_pendulum"
    smc = ctrl == "sliding_mode"
    if not (smc or (cart and ctrl.startswith("theorem"))):
        return ""
    t = np.linspace(0.0, T, get_default("simulate.npoints"))
    why = []
    if cart:       # the cart family's own check, on the run's laws
        mc, mp = _cart_mass_laws(kw["variation"], kw["seed"], kw["omega"], kw["amplitude"],
                                 kw["pole_mass_scale"])
        masses = CART_PENDULUM.check_design_set({"cart_mass": mc, "pole_mass": mp}, T,
                                                m_max=_CART_M_MAX,
                                                samples=get_default("simulate.npoints"))
        if masses:
            why.append(masses)
    if not smc:
        return "; ".join(why)
    s = comparison_scenario(**kw)        # the sliding mode's D and alpha, the plant, d(t)
    if response is not None:
        d = np.asarray(response.outputs[list(response.output_labels).index("d")])
        td = np.asarray(response.time)
    else:
        blk = s.blocks["disturbance"]
        d = np.array([float(np.asarray(blk.output(tk, np.zeros(blk.nstates),
                                                  np.zeros(0))).ravel()[0]) for tk in t])
        td = t
    D = s.blocks["controller"].design["disturbance_bound"]
    if np.abs(d).max() > D:
        k = int(np.argmax(np.abs(d)))
        why.append(f"|d(t)| reaches {abs(d[k]):.4g} > D = {D:g} (t = {td[k]:.3g} s)")
    if not cart:
        f = s.blocks["plant"].f
        # theta(t) read through f(X, t) = -a x1 - b x2 - c x3 + x1^2 at unit vectors
        th = np.array([[-(f(np.array(e), tk) - e[0]) for e in
                        ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))] for tk in t])
        nrm = np.sqrt((th * th).sum(axis=1))
        alpha = s.blocks["controller"].design["alpha"]
        if nrm.max() > alpha:
            k = int(np.argmax(nrm))
            why.append(f"||theta(t)|| reaches {nrm[k]:.4g} > alpha = {alpha:g} "
                       f"(t = {t[k]:.3g} s)")
    return "; ".join(why)


def _register() -> None:
    from .sweep import Uniform, register_family

    register_family(_FACTORY, {"omega": Uniform(0.01, 10.0)},
                    design_set=_comparison_design_set)


_register()
