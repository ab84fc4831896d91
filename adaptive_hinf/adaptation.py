"""Adaptation-law blocks: ``alpha_hat' = gamma ||phi(X) B^T P E||``, (10) and (20)."""

from __future__ import annotations

import control as ct

from ._codegen import BlockCode, block_functions
from ._naming import check_positive, param_key

__all__ = ["adaptation_law"]


def adaptation_law(gamma: float, *, name: str = "adaptation") -> ct.NonlinearIOSystem:
    """Adaptation law ``alpha_hat' = gamma * phi_s_norm``.

    Fed by the ``phi_s_norm`` output of a controller block, this is (10)
    (``||phi B^T P E||``, Theorem 1) or (20) (``||phi_a B^T P E||``,
    Theorem 2).  The output has no feed-through, so a loop through it has no
    algebraic loop.

    Parameters
    ----------
    gamma : float
        Adaptation gain, > 0 (the paper's gamma or gamma_a).
    name : str, optional
        Block name, default ``'adaptation'``.

    Returns
    -------
    control.NonlinearIOSystem
        Input ``phi_s_norm``; state and output ``alpha_hat``; parameter
        ``'<name>.gamma'``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> law = ah.adaptation_law(0.5)
    >>> law.dynamics(0.0, [0.0], [2.0])
    array([1.])
    """
    g = check_positive(gamma, "gamma")
    kg = param_key(name, "gamma")

    code = BlockCode(1, 1, 1, lambda params: {"k_gamma": params[kg]}, "y0 = x0",
                     "dx0 = k_gamma * u0", feedthrough=False)
    updfcn, outfcn = block_functions(code, name)
    sys = ct.nlsys(updfcn, outfcn, inputs=["phi_s_norm"], outputs=["alpha_hat"],
                   states=["alpha_hat"], name=name, params={kg: g})
    sys._code = code
    return sys
