"""Reference blocks: a trajectory ``yr`` and its derivatives up to order n.

Every reference block has no inputs and the outputs ``yr[0]``, ...,
``yr[n]``, where ``yr[k]`` is the k-th time derivative of the reference.  A
controller for an n-th order plant uses ``yr[0..n-1]`` to form the tracking
error ``E`` and ``yr[n]`` in ``M(X) = L(X) - yr^(n) + K^T E``.
"""

from __future__ import annotations

from collections.abc import Callable

import control as ct
import numpy as np

from ._naming import check_positive, param_keys, reference_names, state_names

__all__ = ["sinusoid_reference", "function_reference", "drive_reference",
           "genesio_tesi_drive"]


def _check_order(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"reference order n must be an integer >= 1, got {n!r}")
    return int(n)


def sinusoid_reference(amplitude: float, frequency: float, n: int, *,
                       phase: float = 0.0, name: str = "reference"
                       ) -> ct.NonlinearIOSystem:
    """Sinusoidal reference ``yr(t) = amplitude sin(frequency t + phase)``.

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
    name : str, optional
        Block name, default ``'reference'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs or states; outputs ``yr[0]``..``yr[n]``; parameters
        ``'<name>.amplitude'``, ``'<name>.frequency'``, ``'<name>.phase'``.

    Examples
    --------
    The reference of Sect. 4.1, ``0.12 sin(pi t / 3)``:

    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> ref = ah.sinusoid_reference(0.12, np.pi / 3, n=2)
    >>> ref.output_labels
    ['yr[0]', 'yr[1]', 'yr[2]']
    >>> ref.output(0.0, [], []).round(4)     # yr, yr', yr'' at t = 0
    array([0.    , 0.1257, 0.    ])
    """
    n = _check_order(n)
    A = float(amplitude)
    if not np.isfinite(A):
        raise ValueError(f"amplitude must be finite, got {amplitude!r}")
    w = check_positive(frequency, "frequency")
    ph = float(phase)
    if not np.isfinite(ph):
        raise ValueError(f"phase must be finite, got {phase!r}")
    keys = param_keys(name, ["amplitude", "frequency", "phase"])
    kA, kw, kp = keys["amplitude"], keys["frequency"], keys["phase"]
    signs_sin = np.array([(1.0, 0.0, -1.0, 0.0)[k % 4] for k in range(n + 1)])
    signs_cos = np.array([(0.0, 1.0, 0.0, -1.0)[k % 4] for k in range(n + 1)])
    powers = np.arange(n + 1)

    def outfcn(t, x, u, params):
        amp, om = params[kA], params[kw]
        arg = om * t + params[kp]
        return amp * om ** powers * (signs_sin * np.sin(arg) + signs_cos * np.cos(arg))

    return ct.nlsys(None, outfcn, inputs=[], outputs=reference_names(n),
                    name=name, params={kA: A, kw: w, kp: ph})


def function_reference(fun: Callable[[float], np.ndarray], n: int, *,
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
    value = np.asarray(fun(0.0), dtype=float)
    if value.shape != (n + 1,):
        raise ValueError(f"fun(t) must return {n + 1} values (yr and its derivatives "
                         f"up to order {n}), got shape {value.shape}")

    def outfcn(t, x, u, params):
        return np.asarray(fun(t), dtype=float)

    return ct.nlsys(None, outfcn, inputs=[], outputs=reference_names(n),
                    name=name)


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

    def updfcn(t, x, u, params):
        dx = np.empty(n)
        dx[:-1] = x[1:]
        dx[-1] = f(x, t)
        return dx

    def outfcn(t, x, u, params):
        y = np.empty(n + 1)
        y[:n] = x
        y[n] = f(x, t)
        return y

    sys = ct.nlsys(updfcn, outfcn, inputs=[], outputs=reference_names(n),
                   states=state_names(n), name=name)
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
    a, b, c = (float(v) for v in (a, b, c))
    if not all(np.isfinite([a, b, c])):
        raise ValueError("a, b and c must be finite")

    def f(X, t):
        x1 = X[0]
        return -a * x1 - b * X[1] - c * X[2] + x1 * x1

    return drive_reference(f, 3, name=name)
