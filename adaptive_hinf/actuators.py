"""Blocks between the controller and the plant: actuator saturation and a noisy sensor."""

from __future__ import annotations

from collections.abc import Callable

import control as ct
import numpy as np

from ._codegen import BlockCode, block_functions
from ._naming import check_positive, param_keys, state_names

__all__ = ["saturation", "noisy_sensor", "sinusoidal_noise"]


def saturation(limit: float, *, lower: float | None = None, name: str = "actuator"
               ) -> ct.NonlinearIOSystem:
    """Actuator saturation ``u = min(max(u_cmd, lower), limit)``.

    Placed by :func:`adaptive_hinf.closed_loop` (``actuator=``) between the
    controller's output and the plant's input.

    Parameters
    ----------
    limit : float
        Upper limit (units of u, e.g. N for the cart), > 0.
    lower : float, optional
        Lower limit, < limit; default ``-limit``.
    name : str, optional
        Block name, default ``'actuator'``.

    Returns
    -------
    control.NonlinearIOSystem
        Input ``u_cmd``, output ``u``; parameters ``'<name>.lower'`` and
        ``'<name>.upper'``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> sat = ah.saturation(10.0)
    >>> float(sat.output(0.0, [], [25.0])[0]), float(sat.output(0.0, [], [-3.0])[0])
    (10.0, -3.0)
    """
    hi = check_positive(limit, "limit")
    lo = -hi if lower is None else float(lower)
    if not (np.isfinite(lo) and lo < hi):
        raise ValueError(f"lower must be finite and < limit = {hi}, got {lower!r}")
    keys = param_keys(name, ["lower", "upper"])

    def setup(params):
        return {"k_lo": params[keys["lower"]], "k_hi": params[keys["upper"]]}

    code = BlockCode(1, 1, 0, setup,
                     "y0 = k_hi if u0 > k_hi else (k_lo if u0 < k_lo else u0)")
    outfcn = block_functions(code, name)[1]
    sys = ct.nlsys(None, outfcn, inputs=["u_cmd"], outputs=["u"], name=name,
                   params={keys["lower"]: lo, keys["upper"]: hi})
    sys._code = code
    return sys


def sinusoidal_noise(amplitude, n: int, *, terms: int = 30, band=(20.0, 200.0),
                     seed: int = 0) -> Callable[[float], np.ndarray]:
    """A smooth, bounded, reproducible noise ``v(t)`` of n channels.

    Each channel is a sum of ``terms`` sinusoids with frequencies drawn
    uniformly in ``band`` (rad/s) and random phases, scaled so that its RMS
    value is ``amplitude`` (a scalar or one value per channel).  Smooth, so
    that variable-step solvers integrate it without trouble.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> v = ah.sinusoidal_noise(0.01, 2)
    >>> v(0.3).shape
    (2,)
    >>> t = np.linspace(0, 100, 20001)
    >>> round(float(np.sqrt(np.mean(np.array([v(ti)[0] for ti in t]) ** 2))), 3)
    0.01
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    amp = np.broadcast_to(np.asarray(amplitude, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(amp)) or np.any(amp < 0):
        raise ValueError(f"amplitude must be finite and >= 0, got {amplitude!r}")
    lo, hi = (float(b) for b in band)
    if not (0 < lo < hi < np.inf):
        raise ValueError(f"band must be 0 < low < high, got {band!r}")
    rng = np.random.default_rng(seed)
    w = rng.uniform(lo, hi, (n, terms))
    ph = rng.uniform(0, 2 * np.pi, (n, terms))
    gain = amp[:, None] * np.sqrt(2.0 / terms)     # RMS of the sum = amplitude

    def noise(t):
        return np.sum(gain * np.sin(w * t + ph), axis=1)

    return noise


def noisy_sensor(n: int, noise: Callable[[float], np.ndarray], *, name: str = "sensor"
                 ) -> ct.NonlinearIOSystem:
    """Measured state ``X_m = X + v(t)``.

    Placed by :func:`adaptive_hinf.closed_loop` (``sensor=``) between the
    plant's state outputs and the controller.

    Parameters
    ----------
    n : int
        Number of states.
    noise : callable
        ``noise(t) -> array of n values`` (e.g. :func:`sinusoidal_noise`).
    name : str, optional
        Block name, default ``'sensor'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``x[0..n-1]``, outputs ``xm[0..n-1]``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> sensor = ah.noisy_sensor(2, lambda t: [0.1, -0.1])
    >>> sensor.output(0.0, [], [1.0, 2.0])
    array([1.1, 1.9])
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    if not callable(noise):
        raise ValueError("noise must be a callable noise(t) -> n values")
    if np.shape(noise(0.0)) != (n,):
        raise ValueError(f"noise(t) must return {n} values, got shape {np.shape(noise(0.0))}")
    output = "_v = k_noise(t)\n" + "\n".join(f"y{i} = u{i} + float(_v[{i}])" for i in range(n))
    code = BlockCode(n, n, 0, lambda params: {"k_noise": noise}, output)
    outfcn = block_functions(code, name)[1]
    sys = ct.nlsys(None, outfcn, inputs=state_names(n), outputs=state_names(n, "xm"),
                   name=name)
    sys._code = code
    return sys
