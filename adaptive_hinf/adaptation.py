"""Adaptation-law blocks: ``alpha_hat' = gamma ||phi(X) B^T P E||``, (10) and (20)."""

from __future__ import annotations

import functools
import math

import control as ct

from ._checks import check_name, check_positive
from ._codegen import BlockCode, make_block
from ._names import param_keys

__all__ = ["adaptation_law"]


def _adaptation_constants(kg: str, kl: str, km: str, params: dict) -> dict:
    """The constants of :func:`adaptation_law` (its ``setup``)."""
    return {"k_gamma": params[kg], "k_leak": params[kl], "k_amax": params[km]}


def adaptation_law(gamma: float, *, leakage: float = 0.0, alpha_max: float | None = None,
                   name: str = "adaptation") -> ct.NonlinearIOSystem:
    """Adaptation law ``alpha_hat' = gamma * phi_s_norm``, optionally robustified.

    Fed by the ``phi_s_norm`` output of a controller block, this is (10)
    (``||phi B^T P E||``, Theorem 1) or (20) (``||phi_a B^T P E||``,
    Theorem 2).  The output has no feed-through, so a loop through it has no
    algebraic loop.

    The paper's law only ever increases ``alpha_hat``: with measurement noise
    ``phi_s_norm`` never vanishes and the estimate drifts without bound.  Two
    standard cures, both off by default (the paper's law):

    * leakage (sigma-modification): ``alpha_hat' = gamma (phi_s_norm - leakage * alpha_hat)``;
    * projection: ``alpha_hat`` is stopped at ``alpha_max`` (its derivative is
      set to 0 there while it points outwards).

    Either departs from the theorems' proofs: leakage trades the convergence
    of Theorems 1-2 for uniform ultimate boundedness; projection keeps them
    only if ``alpha_max`` is at least the true ``alpha``.

    Parameters
    ----------
    gamma : float
        Adaptation gain, > 0 (the paper's gamma or gamma_a).
    leakage : float, optional
        Leakage rate sigma_l >= 0 (1/s when multiplied by gamma); default 0.
    alpha_max : float, optional
        Upper bound of the projection, > 0; default none.
    name : str, optional
        Block name, default ``'adaptation'``.

    Returns
    -------
    control.NonlinearIOSystem
        Input ``phi_s_norm``; state and output ``alpha_hat``; parameters
        ``'<name>.gamma'``, ``'<name>.leakage'``, ``'<name>.alpha_max'``
        (``inf`` for no projection).

    Raises
    ------
    ValueError
        If ``gamma`` is not a finite number > 0, ``leakage`` not a finite
        number >= 0, ``alpha_max`` (when given) not a finite number > 0, or
        ``name`` not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.adaptive_controller : Theorem 2's controller, whose ``phi_s_norm`` feeds (20).
    adaptive_hinf.hinf_controller : Theorem 1's controller, whose ``phi_s_norm`` feeds (10).
    adaptive_hinf.closed_loop : Connects plant, controller and this law.
    adaptive_hinf.sampled_adaptation_law : The same law, discretised for a sampled loop.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.adaptation_law(0.5).dynamics(0.0, [0.0], [2.0])
    array([1.])
    >>> ah.adaptation_law(0.5, leakage=0.1).dynamics(0.0, [10.0], [2.0])   # 0.5 (2 - 1)
    array([0.5])
    >>> ah.adaptation_law(0.5, alpha_max=3.0).dynamics(0.0, [3.0], [2.0])
    array([0.])
    """
    check_name(name)
    g = check_positive(gamma, "gamma")
    leak = check_positive(leakage, "leakage", allow_zero=True)
    amax = math.inf if alpha_max is None else check_positive(alpha_max, "alpha_max")
    keys = param_keys(name, ["gamma", "leakage", "alpha_max"])
    kg, kl, km = keys["gamma"], keys["leakage"], keys["alpha_max"]
    setup = functools.partial(_adaptation_constants, kg, kl, km)
    code = BlockCode(1, 1, 1, setup, "y0 = x0",
                     "_r = k_gamma * (u0 - k_leak * x0)\n"
                     "dx0 = _r if (x0 < k_amax or _r < 0.0) else 0.0",
                     feedthrough=False, state_outputs=True)
    return make_block(code, name, inputs=["phi_s_norm"], outputs=["alpha_hat"],
                      states=["alpha_hat"], params={kg: g, kl: leak, km: amax})
