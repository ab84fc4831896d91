"""The distributions of the Monte-Carlo draws: :class:`Uniform` and :class:`Normal`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def bounds_array(value, what: str) -> np.ndarray:
    if isinstance(value, (str, bytes, bool)) or value is None:
        raise ValueError(f"{what} must be a number or a sequence of numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number or a sequence of numbers, "
                         f"got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return arr


@dataclass(frozen=True)
class Uniform:
    """Uniform distribution on ``[low, high]``, element by element.

    Called with a :class:`numpy.random.Generator`, returns a float (scalar
    bounds) or an array of the bounds' shape.  The bounds are stored as plain
    floats or lists, so the distribution pickles and prints readably.

    Parameters
    ----------
    low, high : float or sequence of float
        Finite bounds of the same shape, ``high >= low``, in the units of the
        quantity drawn.

    Raises
    ------
    ValueError
        If a bound is not a finite number or sequence of numbers, the shapes
        differ, or ``high < low`` somewhere.

    See Also
    --------
    adaptive_hinf.sweep.Normal : a normal distribution, optionally clipped.
    adaptive_hinf.sweep.monte_carlo : draws the quantities from such tables.
    adaptive_hinf.sweep.DEFAULT_PERTURBATIONS : the default tables.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> d = ah.sweep.Uniform([-0.5, -1.0], [0.5, 1.0])
    >>> d(np.random.default_rng(0)).shape
    (2,)
    """

    low: float | list | tuple
    high: float | list | tuple

    def __post_init__(self):
        lo = bounds_array(self.low, "Uniform low")
        hi = bounds_array(self.high, "Uniform high")
        if lo.shape != hi.shape:
            raise ValueError(f"Uniform low and high must have the same shape, got "
                             f"{lo.shape} and {hi.shape}")
        if np.any(hi < lo):
            raise ValueError(f"Uniform high must be >= low, got low = {self.low!r}, "
                             f"high = {self.high!r}")
        object.__setattr__(self, "low", lo.tolist())
        object.__setattr__(self, "high", hi.tolist())

    def __call__(self, rng: np.random.Generator):
        lo, hi = np.asarray(self.low), np.asarray(self.high)
        v = rng.uniform(lo, hi, size=lo.shape)
        return float(v) if v.ndim == 0 else v


@dataclass(frozen=True)
class Normal:
    """Normal distribution with ``mean`` and standard deviation ``std``,
    element by element, optionally clipped to ``[low, high]``.

    Called with a :class:`numpy.random.Generator`, returns a float or an array
    of the broadcast shape of ``mean`` and ``std``.

    Parameters
    ----------
    mean : float or sequence of float
        Mean, in the units of the quantity drawn.
    std : float or sequence of float
        Standard deviation, >= 0, broadcasting with ``mean``.
    low, high : float or sequence of float, optional
        Bounds the draws are clipped to; default none.

    Raises
    ------
    ValueError
        If a value is not finite, ``std < 0``, or ``mean`` and ``std`` do not
        broadcast.

    See Also
    --------
    adaptive_hinf.sweep.Uniform : a uniform distribution.
    adaptive_hinf.sweep.monte_carlo : draws the quantities from such tables.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> d = ah.sweep.Normal(1.0, 0.1, low=0.5)
    >>> 0.5 <= d(np.random.default_rng(0))
    True
    """

    mean: float | list | tuple
    std: float | list | tuple
    low: float | list | tuple | None = None
    high: float | list | tuple | None = None

    def __post_init__(self):
        m = bounds_array(self.mean, "Normal mean")
        s = bounds_array(self.std, "Normal std")
        if np.any(s < 0):
            raise ValueError(f"Normal std must be >= 0, got {self.std!r}")
        try:
            np.broadcast_shapes(m.shape, s.shape)
        except ValueError:
            raise ValueError(f"Normal mean and std have shapes {m.shape} and {s.shape} "
                             "that do not broadcast") from None
        for nm in ("low", "high"):
            v = getattr(self, nm)
            if v is not None:
                object.__setattr__(self, nm, bounds_array(v, f"Normal {nm}").tolist())
        object.__setattr__(self, "mean", m.tolist())
        object.__setattr__(self, "std", s.tolist())

    def __call__(self, rng: np.random.Generator):
        m, s = np.asarray(self.mean), np.asarray(self.std)
        v = rng.normal(m, s, size=np.broadcast_shapes(m.shape, s.shape))
        if self.low is not None or self.high is not None:
            v = np.clip(v, -np.inf if self.low is None else self.low,
                        np.inf if self.high is None else self.high)
        return float(v) if np.ndim(v) == 0 else v
