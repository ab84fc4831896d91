"""Disturbance blocks: exogenous signals ``d(t)`` entering the plant's ``d`` input."""

from __future__ import annotations

import functools
from collections.abc import Callable

import control as ct
import numpy as np

from ._checks import check_finite, check_integer, check_name, check_positive
from ._codegen import BlockCode, FixedConstants, make_block
from ._names import param_keys

__all__ = ["sinusoid_disturbance", "function_disturbance", "zero_disturbance",
           "random_disturbance", "chirp_disturbance", "multisine_frequencies", "check_seed"]


def _sinusoid_constants(kA: str, kw: str, kl: str, params: dict) -> dict:
    """The constants of :func:`sinusoid_disturbance` (its ``setup``)."""
    return {"k_A": params[kA], "k_w": params[kw], "k_nl": -params[kl]}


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
        Amplitude (units of ``x_n'``, e.g. m/s^2 or rad/s^2), finite.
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
        ``'<name>.frequency'``, ``'<name>.decay'``; no feed-through.

    Raises
    ------
    ValueError
        If ``amplitude`` is not finite, ``frequency`` not a finite number > 0,
        ``decay`` not a finite number >= 0, or ``name`` not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.chirp_disturbance : A sinusoid whose frequency sweeps.
    adaptive_hinf.random_disturbance : A non-periodic, filtered random signal.
    adaptive_hinf.function_disturbance : Any user function of time.
    adaptive_hinf.closed_loop : Connects the disturbance to the plant's ``d`` input.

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
    setup = functools.partial(_sinusoid_constants, kA, kw, kl)
    return _block(BlockCode(0, 1, 0, setup, "y0 = k_A * exp(k_nl * t) * sin(k_w * t)",
                            feedthrough=False), name, params={kA: A, kw: w, kl: lam})


def function_disturbance(fun: Callable[[float], float], *,
                         name: str = "disturbance") -> ct.NonlinearIOSystem:
    """Disturbance given by a user function ``d = fun(t)``.

    Parameters
    ----------
    fun : callable
        ``fun(t) -> float``: the disturbance (units of ``x_n'``) at time t [s].
        Called once at t = 0 to check it, then by the solver at every step.
    name : str, optional
        Block name, default ``'disturbance'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs or states; output ``d``; no parameter, no feed-through.

    Raises
    ------
    ValueError
        If ``fun`` is not callable, ``fun(0.0)`` is not a finite real number, or
        ``name`` not a non-empty string free of ``'.'``.  What ``fun(0.0)`` itself
        raises propagates.

    See Also
    --------
    adaptive_hinf.sinusoid_disturbance : The paper's disturbances, with parameters.
    adaptive_hinf.zero_disturbance : No disturbance.
    adaptive_hinf.function_reference : The same for a reference signal.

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

    setup = FixedConstants({"k_fun": fun}, name, {"k_fun": "the disturbance function fun"})
    return _block(BlockCode(0, 1, 0, setup, "y0 = float(k_fun(t))", feedthrough=False), name)


def zero_disturbance(*, name: str = "disturbance") -> ct.NonlinearIOSystem:
    """``d(t) = 0``.

    Parameters
    ----------
    name : str, optional
        Block name, default ``'disturbance'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs or states; output ``d`` (always 0); no parameter.

    Raises
    ------
    ValueError
        If ``name`` not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.sinusoid_disturbance : A sinusoidal disturbance.
    adaptive_hinf.function_disturbance : Any user function of time.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.zero_disturbance().output(1.0, [], [])
    array([0.])
    """
    check_name(name)
    return _block(BlockCode(0, 1, 0, FixedConstants({}, name), "y0 = 0.0", feedthrough=False),
                  name)


def _block(code: BlockCode, name: str, **kwargs) -> ct.NonlinearIOSystem:
    return make_block(code, name, inputs=[], outputs=["d"], **kwargs)


# --- non-periodic disturbances -------------------------------------------------------

def multisine_frequencies(seed: int, corner_frequency: float, components: int,
                          max_frequency: float) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and phases of the random multisine of :func:`adaptive_hinf.random_disturbance`.

    The frequencies are drawn from the spectrum ``1/(1 + (w/wc)^2)`` of white
    noise through a first-order low-pass filter of corner ``wc``, truncated at
    ``max_frequency`` (inverse-CDF draw ``w = wc tan(U arctan(wmax/wc))``, U
    uniform on [0, 1]), the phases uniform on [0, 2 pi); the same ``seed``
    gives the same draw.  Other signals that must share the disturbance's
    draw (the comparison's random parameter variations,
    :mod:`adaptive_hinf.comparison`) take it from here.

    Parameters
    ----------
    seed : int
        Seed of the draw, >= 0 (not checked here: see :func:`adaptive_hinf.signals.check_seed`).
    corner_frequency : float
        The filter's corner ``wc`` (rad/s), > 0.
    components : int
        How many sinusoids.
    max_frequency : float
        The truncation ``wmax`` (rad/s), > 0.

    Returns
    -------
    w : numpy.ndarray
        The ``components`` frequencies (rad/s), in ``[0, max_frequency]``.
    phase : numpy.ndarray
        The ``components`` phases (rad).

    See Also
    --------
    adaptive_hinf.random_disturbance : the disturbance made of these sinusoids.
    adaptive_hinf.signals.check_seed : the check of a seed.

    Examples
    --------
    >>> from adaptive_hinf.signals import multisine_frequencies
    >>> w, phase = multisine_frequencies(0, 5.0, 4, 50.0)
    >>> w.shape, bool((w >= 0).all() and (w <= 50.0).all())
    ((4,), True)
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    u = rng.uniform(0.0, 1.0, components)
    w = corner_frequency * np.tan(u * np.arctan(max_frequency / corner_frequency))
    phase = rng.uniform(0.0, 2.0 * np.pi, components)
    return w, phase


def check_seed(seed: object) -> int:
    """A random signal's seed, checked: an integer >= 0, returned as an int.

    Parameters
    ----------
    seed : int
        The seed (a Python or numpy integer, not a bool).

    Returns
    -------
    int
        ``seed`` as a Python int.

    Raises
    ------
    ValueError
        If ``seed`` is not an integer >= 0.

    See Also
    --------
    adaptive_hinf.random_disturbance : takes such a seed.
    adaptive_hinf.signals.multisine_frequencies : the draw it seeds.

    Examples
    --------
    >>> import numpy as np
    >>> from adaptive_hinf.signals import check_seed
    >>> check_seed(np.int64(3))
    3
    """
    return check_integer(seed, "seed", 0)


def _random_constants(kA: str, scale: float, w: np.ndarray, phase: np.ndarray,
                      params: dict) -> dict:
    """The constants of :func:`random_disturbance` (its ``setup``)."""
    return {"k_A": params[kA] * scale, "k_w": w, "k_ph": phase}


def random_disturbance(rms: float, corner_frequency: float, *, seed: int,
                       components: int = 32, max_frequency: float | None = None,
                       name: str = "disturbance") -> ct.NonlinearIOSystem:
    """A filtered random signal: white noise through a first-order low-pass
    filter, as a smooth, seeded function of time.

    ``d(t) = rms sqrt(2/N) sum_k sin(w_k t + phi_k)``, the spectral
    representation of a stationary Gaussian process (Shinozuka and Deodatis,
    Appl. Mech. Rev. 44, 1991): the N frequencies ``w_k`` are drawn from the
    spectrum ``1/(1 + (w/wc)^2)`` of the filter (truncated at
    ``max_frequency``), the phases ``phi_k`` uniformly on [0, 2 pi), all from
    ``numpy.random.SeedSequence(seed)``.  Its mean square over a long
    horizon is ``rms^2``; the frequencies are incommensurate, so it is not
    periodic.  Being a smooth function of t, it leaves the solver's step
    control alone (white noise sampled and held would not).

    Parameters
    ----------
    rms : float
        Root mean square (units of ``x_n'``), >= 0.
    corner_frequency : float
        Corner frequency ``wc`` of the filter (rad/s), > 0.
    seed : int
        Seed, >= 0 (required, keyword): the same seed gives the same signal.
    components : int, optional
        N, the number of sinusoids, an integer in 1..10000; default 32.
    max_frequency : float, optional
        Largest frequency (rad/s), > ``corner_frequency``; default
        ``10 * corner_frequency``.
    name : str, optional
        Block name, default ``'disturbance'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs or states; output ``d``; parameter ``'<name>.rms'``; no
        feed-through.

    Raises
    ------
    ValueError
        If ``rms`` is not a finite number >= 0, ``corner_frequency`` not a
        finite number > 0, ``seed`` not an integer >= 0, ``components`` not an
        integer in 1..10000, ``max_frequency`` not finite, > 0 and greater than
        ``corner_frequency``, or ``name`` not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.sinusoid_disturbance : A periodic disturbance.
    adaptive_hinf.chirp_disturbance : A swept-frequency disturbance.
    adaptive_hinf.sinusoidal_noise : The analogous smooth noise for a sensor.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> dist = ah.random_disturbance(1.0, 5.0, seed=3)
    >>> d = [dist.output(t, [], [])[0] for t in np.linspace(0, 200, 4001)]
    >>> round(float(np.sqrt(np.mean(np.square(d)))), 1)
    1.0
    >>> again = ah.random_disturbance(1.0, 5.0, seed=3)
    >>> bool(dist.output(1.0, [], []) == again.output(1.0, [], []))
    True
    """
    A = check_positive(rms, "rms", allow_zero=True)
    wc = check_positive(corner_frequency, "corner_frequency")
    seed = check_seed(seed)
    check_integer(components, "components", 1, 10_000)
    wmax = 10.0 * wc if max_frequency is None else check_positive(max_frequency,
                                                                   "max_frequency")
    if not wmax > wc:
        raise ValueError(f"max_frequency = {max_frequency!r} must exceed "
                         f"corner_frequency = {corner_frequency!r}")
    check_name(name)
    w, phase = multisine_frequencies(seed, wc, int(components), wmax)
    scale = float(np.sqrt(2.0 / components))
    kA = param_keys(name, ["rms"])["rms"]
    setup = functools.partial(_random_constants, kA, scale, w, phase)
    return _block(BlockCode(0, 1, 0, setup, "y0 = k_A * float(np.sin(k_w * t + k_ph).sum())",
                            feedthrough=False), name, params={kA: A})


def _chirp_constants(kA: str, k0: str, k1: str, kD: str, params: dict) -> dict:
    """The constants of :func:`chirp_disturbance` (its ``setup``)."""
    w0, w1, D = params[k0], params[k1], params[kD]
    return {"k_A": params[kA], "k_w0": w0, "k_w1": w1, "k_D": D,
            "k_c": (w1 - w0) / (2.0 * D), "k_pD": w0 * D + (w1 - w0) * D / 2.0}


def chirp_disturbance(amplitude: float, start_frequency: float, stop_frequency: float,
                      duration: float, *, name: str = "disturbance") -> ct.NonlinearIOSystem:
    """A linear chirp: ``d(t) = amplitude sin(phi(t))`` whose frequency
    ``phi'(t)`` sweeps from ``start_frequency`` to ``stop_frequency`` over
    ``[0, duration]`` and stays at ``stop_frequency`` afterwards.

    ``phi(t) = w0 t + (w1 - w0) t^2 / (2 duration)`` for ``t <= duration``,
    then ``phi(duration) + w1 (t - duration)``: the phase is continuous.

    Parameters
    ----------
    amplitude : float
        Amplitude (units of ``x_n'``).
    start_frequency, stop_frequency : float
        ``w0`` and ``w1`` (rad/s), >= 0.
    duration : float
        Length of the sweep (s), > 0.
    name : str, optional
        Block name, default ``'disturbance'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs or states; output ``d``; parameters ``'<name>.amplitude'``,
        ``'<name>.start_frequency'``, ``'<name>.stop_frequency'``,
        ``'<name>.duration'``; no feed-through.

    Raises
    ------
    ValueError
        If ``amplitude`` is not finite, ``start_frequency`` or
        ``stop_frequency`` not a finite number >= 0, ``duration`` not a finite
        number > 0, or ``name`` not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.sinusoid_disturbance : A sinusoid of fixed frequency.
    adaptive_hinf.random_disturbance : A broadband, non-periodic disturbance.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> dist = ah.chirp_disturbance(2.0, 1.0, 3.0, 10.0)
    >>> bool(float(dist.output(4.0, [], [])[0]) == 2.0 * np.sin(1.0 * 4 + 2.0 * 16 / 20))
    True
    """
    A = check_finite(amplitude, "amplitude")
    w0 = check_positive(start_frequency, "start_frequency", allow_zero=True)
    w1 = check_positive(stop_frequency, "stop_frequency", allow_zero=True)
    D = check_positive(duration, "duration")
    check_name(name)
    keys = param_keys(name, ["amplitude", "start_frequency", "stop_frequency", "duration"])
    kA, k0, k1, kD = (keys[k] for k in ("amplitude", "start_frequency", "stop_frequency",
                                        "duration"))
    setup = functools.partial(_chirp_constants, kA, k0, k1, kD)
    output = ("_ph = k_w0 * t + k_c * t * t if t <= k_D else k_pD + k_w1 * (t - k_D)\n"
              "y0 = k_A * sin(_ph)")
    return _block(BlockCode(0, 1, 0, setup, output, feedthrough=False), name,
                  params={kA: A, k0: w0, k1: w1, kD: D})
