"""Disturbance blocks: exogenous signals ``d(t)`` entering the plant's ``d`` input."""

from __future__ import annotations

from collections.abc import Callable

import control as ct

from ._codegen import BlockCode, make_block
from ._naming import check_finite, check_name, check_positive, param_keys

__all__ = ["sinusoid_disturbance", "function_disturbance", "zero_disturbance"]


def sinusoid_disturbance(amplitude: float, frequency: float, *,
                         decay: float = 0.0, name: str = "disturbance"
                         ) -> ct.NonlinearIOSystem:
    """``d(t) = amplitude e^{-decay t} sin(frequency t)``.

    The paper's disturbances are all of this form: Case 1 of Sect. 4.1,
    ``2 sin 5t`` (bounded, not L2); Case 2, ``2 e^{-0.5t} sin 5t`` (bounded
    and L2); Sect. 4.2, ``0.5 sin 2t``.

    Parameters
    ----------
    amplitude : float
        Amplitude (units of ``x_n'``).
    frequency : float
        Angular frequency (rad/s), > 0.
    decay : float, optional
        Exponential decay rate (1/s), >= 0; default 0.
    name : str, optional
        Block name, default ``'disturbance'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs or states; output ``d``; parameters ``'<name>.amplitude'``,
        ``'<name>.frequency'``, ``'<name>.decay'``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> dist = ah.sinusoid_disturbance(2.0, 5.0, decay=0.5)
    >>> dist.output(1.0, [], []).round(4)    # 2 e^-0.5 sin 5
    array([-1.1632])
    """
    A = check_finite(amplitude, "amplitude")
    w = check_positive(frequency, "frequency")
    lam = check_positive(decay, "decay", allow_zero=True)
    check_name(name)
    keys = param_keys(name, ["amplitude", "frequency", "decay"])
    kA, kw, kl = keys["amplitude"], keys["frequency"], keys["decay"]

    def setup(params):
        return {"k_A": params[kA], "k_w": params[kw], "k_nl": -params[kl]}

    return _block(BlockCode(0, 1, 0, setup, "y0 = k_A * exp(k_nl * t) * sin(k_w * t)",
                            feedthrough=False), name, params={kA: A, kw: w, kl: lam})


def function_disturbance(fun: Callable[[float], float], *,
                         name: str = "disturbance") -> ct.NonlinearIOSystem:
    """Disturbance given by a user function ``d = fun(t)``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> step = ah.function_disturbance(lambda t: 1.0 if t >= 2 else 0.0)
    >>> step.output(3.0, [], [])
    array([1.])
    """
    if not callable(fun):
        raise ValueError("fun must be a callable fun(t) -> float")
    check_name(name)
    d0 = fun(0.0)
    try:
        check_finite(d0, "fun(0.0)")
    except ValueError:
        raise ValueError(f"fun(t) must return a finite real number, got fun(0.0) = "
                         f"{d0!r}") from None

    return _block(BlockCode(0, 1, 0, lambda params: {"k_fun": fun}, "y0 = float(k_fun(t))",
                            feedthrough=False), name)


def zero_disturbance(*, name: str = "disturbance") -> ct.NonlinearIOSystem:
    """``d(t) = 0``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.zero_disturbance().output(1.0, [], [])
    array([0.])
    """
    check_name(name)
    return _block(BlockCode(0, 1, 0, lambda params: {}, "y0 = 0.0", feedthrough=False),
                  name)


def _block(code: BlockCode, name: str, **kwargs) -> ct.NonlinearIOSystem:
    return make_block(code, name, inputs=[], outputs=["d"], **kwargs)
