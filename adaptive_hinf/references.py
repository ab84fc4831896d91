"""Reference blocks: a trajectory ``yr`` and its derivatives up to order n.

Every reference block has no inputs and the outputs ``yr[0]``, ...,
``yr[n]``, where ``yr[k]`` is the k-th time derivative of the reference.  A
controller for an n-th order plant uses ``yr[0..n-1]`` to form the tracking
error ``E`` and ``yr[n]`` in ``M(X) = L(X) - yr^(n) + K^T E``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._codegen import BlockCode, FixedConstants, ScalarFunction, make_block
from ._naming import (
    as_real_array,
    check_finite,
    check_name,
    check_positive,
    param_keys,
    reference_names,
    state_names,
)

__all__ = ["sinusoid_reference", "function_reference", "drive_reference",
           "genesio_tesi_drive"]


def _block(code: BlockCode, name: str, **kwargs) -> ct.NonlinearIOSystem:
    return make_block(code, name, inputs=[], **kwargs)


_MAX_ORDER = 1000


def _check_order(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"reference order n must be an integer >= 1, got {n!r}")
    if n > _MAX_ORDER:
        raise ValueError(f"reference order n must be at most {_MAX_ORDER}, got {n!r}")
    return int(n)


def _sinusoid_constants(kA: str, kw: str, kp: str, n: int, params: dict,
                        ko: str | None = None) -> dict:
    """The constants of :func:`sinusoid_reference` (its ``setup``)."""
    amp, om = params[kA], params[kw]
    consts = {"k_w": om, "k_ph": params[kp]}
    if ko is not None:
        consts["k_off"] = params[ko]
    for k in range(n + 1):   # d^k/dt^k sin = sin, cos, -sin, -cos, ...
        consts[f"k_c{k}"] = (-1.0 if k % 4 >= 2 else 1.0) * amp * om ** k
    return consts


def sinusoid_reference(amplitude: float, frequency: float, n: int, *,
                       phase: float = 0.0, offset: float = 0.0, name: str = "reference"
                       ) -> ct.NonlinearIOSystem:
    """Sinusoidal reference ``yr(t) = offset + amplitude sin(frequency t + phase)``.

    Parameters
    ----------
    amplitude : float
        Amplitude (units of the plant output).
    frequency : float
        Angular frequency (rad/s), > 0.
    n : int
        Plant order: the block outputs ``yr`` and its derivatives up to order n.
    phase : float, optional
        Phase (rad), default 0.
    offset : float, optional
        Constant added to ``yr`` (units of the plant output), default 0
        (a parameter of the block only when given).
    name : str, optional
        Block name, default ``'reference'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs or states; outputs ``yr[0]``..``yr[n]``; parameters
        ``'<name>.amplitude'``, ``'<name>.frequency'``, ``'<name>.phase'``
        (and ``'<name>.offset'`` when an offset is given).

    Examples
    --------
    The reference of Sect. 4.1, ``0.12 sin(pi t / 3)``:

    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> ref = ah.sinusoid_reference(0.12, np.pi / 3, n=2)
    >>> ref.output_labels
    ['yr[0]', 'yr[1]', 'yr[2]']
    >>> ref.output(1.5, [], []).round(4)     # yr, yr', yr'' at t = 1.5 s
    array([ 0.12  ,  0.    , -0.1316])
    """
    n = _check_order(n)
    A = check_finite(amplitude, "amplitude")
    w = check_positive(frequency, "frequency")
    ph = check_finite(phase, "phase")
    off = check_finite(offset, "offset")
    check_name(name)
    keys = param_keys(name, ["amplitude", "frequency", "phase", "offset"])
    kA, kw, kp, ko = keys["amplitude"], keys["frequency"], keys["phase"], keys["offset"]
    params = {kA: A, kw: w, kp: ph}
    if off != 0.0:
        params[ko] = off
    setup = functools.partial(_sinusoid_constants, kA, kw, kp, n, ko=ko if off else None)
    output = "_arg = k_w * t + k_ph\n_s = sin(_arg)\n_c = cos(_arg)\n" + "\n".join(
        f"y{k} = {'k_off + ' if k == 0 and off else ''}k_c{k} * "
        f"{'_s' if k % 2 == 0 else '_c'}" for k in range(n + 1))
    return _block(BlockCode(0, n + 1, 0, setup, output, feedthrough=False), name,
                  outputs=reference_names(n), params=params)


def function_reference(fun: Callable[[float], ArrayLike], n: int, *,
                       name: str = "reference") -> ct.NonlinearIOSystem:
    """Reference given by a user function ``fun(t) -> [yr, yr', ..., yr^(n)]``.

    Parameters
    ----------
    fun : callable
        Returns the n + 1 values of the reference and its derivatives at t.
    n : int
        Plant order.
    name : str, optional
        Block name, default ``'reference'``.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> ref = ah.function_reference(lambda t: [t ** 2, 2 * t, 2.0], n=2)
    >>> ref.output(1.0, [], [])
    array([1., 2., 2.])
    """
    n = _check_order(n)
    if not callable(fun):
        raise ValueError("fun must be a callable fun(t) -> sequence of n + 1 values")
    check_name(name)
    value = as_real_array(fun(0.0), "fun(0.0)")
    if value.shape != (n + 1,):
        raise ValueError(f"fun(t) must return {n + 1} values (yr and its derivatives "
                         f"up to order {n}), got shape {value.shape}")
    if not np.all(np.isfinite(value)):
        raise ValueError(f"fun(t) must return finite values, got fun(0.0) = {value}")

    output = "_v = k_fun(t)\n" + "\n".join(f"y{k} = float(_v[{k}])" for k in range(n + 1))
    setup = FixedConstants({"k_fun": fun}, name, {"k_fun": "the reference function fun"})
    return _block(BlockCode(0, n + 1, 0, setup, output, feedthrough=False), name,
                  outputs=reference_names(n))


def drive_reference(f: Callable[[np.ndarray, float], float], n: int, *,
                    name: str = "reference") -> ct.NonlinearIOSystem:
    """An autonomous drive system ``x_n' = f(X, t)`` used as the reference.

    The drive's state ``X = [x1, ..., xn]`` is the reference and its first
    n - 1 derivatives, and ``f(X, t)`` its n-th derivative, so that a
    controller driving the plant onto this reference synchronises the two
    systems.

    Parameters
    ----------
    f : callable
        ``f(X, t) -> float``.
    n : int
        Order of the drive system.
    name : str, optional
        Block name, default ``'reference'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs; states ``x[0]``..``x[n-1]``; outputs ``yr[0]``..``yr[n]``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> harmonic = ah.drive_reference(lambda X, t: -X[0], n=2)
    >>> harmonic.output(0.0, [1.0, 0.0], [])
    array([ 1.,  0., -1.])
    """
    n = _check_order(n)
    if not callable(f):
        raise ValueError("f must be a callable f(X, t)")
    check_name(name)

    output = "\n".join([f"y{k} = x{k}" for k in range(n)] + [f"y{n} = k_f(X, t)"])
    update = "\n".join([f"dx{k} = x{k + 1}" for k in range(n - 1)] + [f"dx{n - 1} = y{n}"])
    setup = FixedConstants({"k_f": f}, name, {"k_f": "the drive function f"})
    sys = _block(BlockCode(0, n + 1, n, setup, output, update, feedthrough=False), name,
                 outputs=reference_names(n), states=state_names(n))
    sys.f = f
    return sys


def genesio_tesi_drive(*, a: float = 6.0, b: float = 2.92, c: float = 1.2,
                       name: str = "reference") -> ct.NonlinearIOSystem:
    """The unforced Genesio-Tesi system (28) as a drive (reference) block.

    ``x3' = -a x1 - b x2 - c x3 + x1^2``; chaotic for the default
    ``a = 6, b = 2.92, c = 1.2``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> drive = ah.genesio_tesi_drive()
    >>> drive.output(0.0, [0.0, -1.0, 1.0], [])   # x3' = 2.92 - 1.2
    array([ 0.  , -1.  ,  1.  ,  1.72])
    """
    a, b, c = (check_finite(v, nm) for v, nm in ((a, "a"), (b, "b"), (c, "c")))

    # a template, so that the fused right-hand side inlines it
    f = ScalarFunction("genesio_tesi_drive_f", ("X", "t"), ("f",), f"""
        x1 = X[0]
        f = ({-a!r}) * x1 - ({b!r}) * X[1] - ({c!r}) * X[2] + x1 * x1""")

    return drive_reference(f, 3, name=name)
