"""Blocks between the controller and the plant: actuator saturation, a rate limiter
and a noisy sensor."""

from __future__ import annotations

import functools
from collections.abc import Callable

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._checks import as_real_array, check_finite, check_integer, check_name, check_positive
from ._codegen import BlockCode, FixedConstants, make_block
from ._names import param_keys, state_names

__all__ = ["saturation", "noisy_sensor", "sinusoidal_noise", "rate_limiter"]



def _saturation_constants(klo: str, khi: str, params: dict) -> dict:
    """The constants of :func:`saturation` (its ``setup``)."""
    return {"k_lo": params[klo], "k_hi": params[khi]}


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
        ``'<name>.upper'``; no state.

    Raises
    ------
    ValueError
        If ``limit`` is not a finite number > 0, ``lower`` (when given) not
        finite or not < ``limit``, or ``name`` not a non-empty string free of
        ``'.'``.

    See Also
    --------
    adaptive_hinf.rate_limiter : The other actuator model, limiting the slew rate.
    adaptive_hinf.closed_loop : Places the block (``actuator=``).
    adaptive_hinf.noisy_sensor : The block on the measurement side.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> sat = ah.saturation(10.0)
    >>> float(sat.output(0.0, [], [25.0])[0]), float(sat.output(0.0, [], [-3.0])[0])
    (10.0, -3.0)
    """
    check_name(name)
    hi = check_positive(limit, "limit")
    lo = -hi if lower is None else check_finite(lower, "lower")
    if not lo < hi:
        raise ValueError(f"lower must be < limit = {hi}, got {lower!r}")
    keys = param_keys(name, ["lower", "upper"])
    setup = functools.partial(_saturation_constants, keys["lower"], keys["upper"])
    code = BlockCode(1, 1, 0, setup,
                     "y0 = k_hi if u0 > k_hi else (k_lo if u0 < k_lo else u0)",
                     descriptions={"k_lo": "lower limit of u", "k_hi": "upper limit of u"})
    return make_block(code, name, inputs=["u_cmd"], outputs=["u"],
                      params={keys["lower"]: lo, keys["upper"]: hi})


def _sinusoidal_noise(gain: np.ndarray, w: np.ndarray, ph: np.ndarray, t: float
                      ) -> np.ndarray:
    """The noise of :func:`sinusoidal_noise` at t."""
    return np.sum(gain * np.sin(w * t + ph), axis=1)


def sinusoidal_noise(amplitude: ArrayLike, n: int, *, terms: int = 30,
                     band: ArrayLike = (20.0, 200.0),
                     seed: int = 0) -> Callable[[float], np.ndarray]:
    """A smooth, bounded, reproducible noise ``v(t)`` of n channels.

    Each channel is a sum of ``terms`` sinusoids with frequencies drawn
    uniformly in ``band`` (rad/s) and random phases, scaled so that its RMS
    value is ``amplitude`` (a scalar or one value per channel).  Smooth, so
    that variable-step solvers integrate it without trouble.

    Parameters
    ----------
    amplitude : float or sequence of float
        RMS value of each channel, >= 0 (units of the signal it perturbs, e.g.
        rad for an angle measured), one for all channels or one per channel.
    n : int
        Number of channels, >= 1.
    terms : int, optional
        Number of sinusoids per channel, >= 1; default 30.
    band : (float, float), optional
        ``(low, high)`` bounds of the frequencies [rad/s], ``0 < low < high``;
        default ``(20.0, 200.0)``.
    seed : int, optional
        Seed (>= 0) of the :func:`numpy.random.default_rng` that draws the
        frequencies and phases; default 0.  The same seed gives the same noise.

    Returns
    -------
    callable
        ``v(t) -> numpy.ndarray`` of shape ``(n,)``: the noise at time t [s].

    Raises
    ------
    ValueError
        If ``n`` or ``terms`` is not an integer >= 1, ``amplitude`` not one or
        n finite values >= 0, ``band`` not ``(low, high)`` with
        ``0 < low < high < inf``, or ``seed`` not an integer >= 0.

    See Also
    --------
    adaptive_hinf.noisy_sensor : The sensor block that adds this noise to the state.
    adaptive_hinf.random_disturbance : A random disturbance d(t) of the plant.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> v = ah.sinusoidal_noise(0.01, 2)
    >>> v(0.3).shape
    (2,)
    >>> t = np.linspace(0, 100, 4001)
    >>> round(float(np.sqrt(np.mean(np.array([v(ti)[0] for ti in t]) ** 2))), 3)
    0.01
    """
    n = check_integer(n, "n", 1)
    terms = check_integer(terms, "terms", 1)
    amp = as_real_array(amplitude, "amplitude")
    if amp.ndim > 1 or amp.size not in (1, n):
        raise ValueError(f"amplitude must be one value or {n} values, got {amplitude!r}")
    amp = np.broadcast_to(amp.reshape(-1), (n,)).copy()
    if not np.all(np.isfinite(amp)) or np.any(amp < 0):
        raise ValueError(f"amplitude must be finite and >= 0, got {amplitude!r}")
    b = as_real_array(band, "band")
    if b.shape != (2,) or not (0 < b[0] < b[1] < np.inf):
        raise ValueError(f"band must be (low, high) with 0 < low < high < inf, got {band!r}")
    lo, hi = float(b[0]), float(b[1])
    check_integer(seed, "seed", 0)
    rng = np.random.default_rng(seed)
    w = rng.uniform(lo, hi, (n, terms))
    ph = rng.uniform(0, 2 * np.pi, (n, terms))
    gain = amp[:, None] * np.sqrt(2.0 / terms)     # RMS of the sum = amplitude
    return functools.partial(_sinusoidal_noise, gain, w, ph)


def noisy_sensor(n: int, noise: Callable[[float], np.ndarray], *, name: str = "sensor"
                 ) -> ct.NonlinearIOSystem:
    """Measured state ``X_m = X + v(t)``.

    Placed by :func:`adaptive_hinf.closed_loop` (``sensor=``) between the
    plant's state outputs and the controller.

    Parameters
    ----------
    n : int
        Number of states, >= 1.
    noise : callable
        ``noise(t) -> array of n values`` (in the states' units) at time t [s]
        (e.g. :func:`sinusoidal_noise`); checked once at t = 0.
    name : str, optional
        Block name, default ``'sensor'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``x[0..n-1]``, outputs ``xm[0..n-1]``; no state, no
        parameter.

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 1, ``name`` not a non-empty string free
        of ``'.'``, ``noise`` not callable, or ``noise(0.0)`` not n finite
        real values.

    See Also
    --------
    adaptive_hinf.sinusoidal_noise : A smooth, reproducible noise to feed it.
    adaptive_hinf.closed_loop : Places the block (``sensor=``).
    adaptive_hinf.observers.high_gain_observer : Estimates the state from a measured output.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> sensor = ah.noisy_sensor(2, lambda t: [0.1, -0.1])
    >>> sensor.output(0.0, [], [1.0, 2.0])
    array([1.1, 1.9])
    """
    n = check_integer(n, "n", 1)
    check_name(name)
    if not callable(noise):
        raise ValueError("noise must be a callable noise(t) -> n values")
    v0 = as_real_array(noise(0.0), "noise(0)")
    if v0.shape != (n,):
        raise ValueError(f"noise(t) must return {n} values, got shape {v0.shape}")
    if not np.all(np.isfinite(v0)):
        raise ValueError(f"noise(t) must be finite, got noise(0) = {v0}")
    output = "_v = k_noise(t)\n" + "\n".join(f"y{i} = u{i} + float(_v[{i}])" for i in range(n))
    setup = FixedConstants({"k_noise": noise}, name, {"k_noise": "the noise function noise"})
    code = BlockCode(n, n, 0, setup, output)
    return make_block(code, name, inputs=state_names(n), outputs=state_names(n, "xm"))


def _rate_limiter_constants(kr: str, ktau: str, params: dict) -> dict:
    """The constants of :func:`rate_limiter` (its ``setup``)."""
    return {"k_r": params[kr], "k_w": 1.0 / params[ktau]}


def rate_limiter(rate: float, *, time_constant: float = 0.01, name: str = "rate_limiter"
                 ) -> ct.NonlinearIOSystem:
    """Actuator whose output follows its input at a limited rate.

    ``u' = min(max((u_cmd - u) / tau, -rate), rate)``, ``y = u``: a first-order
    lag of time constant ``tau`` (``time_constant``) whose slew rate is
    clipped to ``rate``, the usual continuous model of a slew-rate-limited
    actuator (a pure rate limiter is the limit tau -> 0, which an ODE solver
    cannot integrate: its right-hand side is discontinuous in u_cmd - u).

    Placed by :func:`adaptive_hinf.closed_loop` (``actuator=``) between the
    controller's output and the plant's input.

    Parameters
    ----------
    rate : float
        Largest rate of change of u, > 0 (units of u per second, e.g. N/s).
    time_constant : float, optional
        Time constant tau of the lag, > 0 [s]; default 0.01.
    name : str, optional
        Block name, default ``'rate_limiter'``.

    Returns
    -------
    control.NonlinearIOSystem
        Input ``u_cmd``; state and output ``u``; parameters ``'<name>.rate'``
        and ``'<name>.time_constant'``; no feed-through.

    Raises
    ------
    ValueError
        If ``rate`` or ``time_constant`` is not a finite number > 0, or
        ``name`` not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.saturation : The other actuator model, limiting the amplitude.
    adaptive_hinf.closed_loop : Places the block (``actuator=``).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> rl = ah.rate_limiter(20.0, time_constant=0.01)
    >>> float(rl.dynamics(0.0, [0.0], [0.1])[0]), float(rl.dynamics(0.0, [0.0], [5.0])[0])
    (10.0, 20.0)
    """
    check_name(name)
    r = check_positive(rate, "rate")
    tau = check_positive(time_constant, "time_constant")
    keys = param_keys(name, ["rate", "time_constant"])
    setup = functools.partial(_rate_limiter_constants, keys["rate"], keys["time_constant"])
    code = BlockCode(1, 1, 1, setup, "y0 = x0",
                     "_v = (u0 - x0) * k_w\n"
                     "dx0 = k_r if _v > k_r else (-k_r if _v < -k_r else _v)",
                     feedthrough=False, state_outputs=True)
    return make_block(code, name, inputs=["u_cmd"], outputs=["u"], states=["u"],
                      params={keys["rate"]: r, keys["time_constant"]: tau})
