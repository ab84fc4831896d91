"""The uncertainty description of Assumptions 1 and 2, kept apart from the plant.

The controllers of the paper know the plant only through three functions:

* ``b(X) > 0`` with ``g(X, t) >= b(X)`` (Assumption 1);
* ``L(X)`` and the regressor ``phi(X)`` with
  ``|f(X, t)| <= L(X) + phi(X)^T theta(t)``, ``||theta(t)|| <= alpha``
  (Assumption 2, read with the absolute value the proofs use).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._naming import check_positive

__all__ = ["UncertaintyBounds", "cart_pendulum_bounds", "genesio_tesi_bounds"]


@dataclass(frozen=True)
class UncertaintyBounds:
    """``L(X)``, ``phi(X)`` and ``b(X)`` of Assumptions 1 and 2.

    Parameters
    ----------
    L : callable
        ``L(X) -> float``, the known part of the bound on ``|f|``.
    phi : callable
        ``phi(X) -> array of shape (p,)``, the regressor.
    b : callable
        ``b(X) -> float``, a positive lower bound on ``g(X, t)``.
    n_params : int
        p, the length of ``phi(X)`` and of theta(t).
    description : str, optional
        Where the bound comes from, for the record.
    evaluate : callable, optional
        ``evaluate(X) -> (L(X), ||phi(X)||^2, b(X))`` in one call, what the
        controllers need; give it when the three share work.  Default: from
        ``L``, ``phi`` and ``b``.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> bounds = ah.UncertaintyBounds(
    ...     L=lambda X: X[0] ** 2, phi=lambda X: -np.asarray(X), b=lambda X: 1.0,
    ...     n_params=3)
    >>> bounds.phi([1.0, 2.0, 3.0])
    array([-1., -2., -3.])
    """

    L: Callable[[np.ndarray], float]
    phi: Callable[[np.ndarray], np.ndarray]
    b: Callable[[np.ndarray], float]
    n_params: int
    description: str = ""
    evaluate: Callable[[np.ndarray], tuple[float, float, float]] | None = None

    def __post_init__(self):
        for fname in ("L", "phi", "b"):
            if not callable(getattr(self, fname)):
                raise ValueError(f"UncertaintyBounds.{fname} must be callable")
        p = self.n_params
        if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 1:
            raise ValueError(f"n_params must be an integer >= 1, got {p!r}")
        if self.evaluate is None:
            L, phi, b = self.L, self.phi, self.b

            def evaluate(X):
                ph = phi(X)
                return L(X), float(np.dot(ph, ph)), b(X)

            object.__setattr__(self, "evaluate", evaluate)
        elif not callable(self.evaluate):
            raise ValueError("UncertaintyBounds.evaluate must be callable")


def cart_pendulum_bounds(*, length: float = 0.3, gravity: float = 9.8,
                         m_max: float = 1.1) -> UncertaintyBounds:
    """Bounds (27) and ``b(X)`` of Sect. 4.1 for :func:`~adaptive_hinf.cart_pendulum`.

    ::

        L(X)   = 3 gravity/(4 l) |sin x1| + 3/4 x2^2 |sin x1 cos x1|
        phi(X) = 9/4 |sin x1| cos^2 x1 (gravity/l + x2^2 |cos x1|)   (p = 1, theta = eta)
        b(X)   = 3 cos x1 / (8 l m_max)

    ``m_max`` bounds the cart mass (``m_p <= m_c <= m_max``); the paper
    does not print it, and 1.1 kg is the largest value of
    ``m_c(t) = 1 + 0.1 sin 2t``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> bounds = ah.cart_pendulum_bounds()
    >>> round(bounds.b([0.0, 0.0]), 4)   # 3 / (8 * 0.3 * 1.1)
    1.1364
    """
    l = check_positive(length, "length")
    grav = check_positive(gravity, "gravity")
    m = check_positive(m_max, "m_max")
    gl = grav / l
    L0 = 0.75 * gl
    b0 = 3.0 / (8.0 * l * m)

    def terms(X):   # L(X), phi(X) (p = 1) and b(X), sharing sin x1 and cos x1
        s, c = math.sin(X[0]), math.cos(X[0])
        abs_s, x2sq = abs(s), X[1] * X[1]
        return (L0 * abs_s + 0.75 * x2sq * abs(s * c),
                2.25 * abs_s * c * c * (gl + x2sq * abs(c)), b0 * c)

    def L(X):
        return terms(X)[0]

    def phi(X):
        return np.array([terms(X)[1]])

    def b(X):
        return terms(X)[2]

    def evaluate(X):
        L_, phi_, b_ = terms(X)
        return L_, phi_ * phi_, b_

    return UncertaintyBounds(L, phi, b, 1, description=(
        f"cart-pendulum (27): l={l}, gravity={grav}, m_max={m}"), evaluate=evaluate)


def genesio_tesi_bounds() -> UncertaintyBounds:
    """Bounds of Sect. 4.2 for :func:`~adaptive_hinf.genesio_tesi`:
    ``L(X) = x1^2``, ``phi(X) = [-x1, -x2, -x3]``, ``b(X) = 1``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.genesio_tesi_bounds().L([2.0, 0.0, 0.0])
    4.0
    """
    def L(X):
        return X[0] * X[0]

    def phi(X):
        return -np.asarray(X, dtype=float)

    def b(X):
        return 1.0

    def evaluate(X):
        x1, x2, x3 = X[0], X[1], X[2]
        return x1 * x1, x1 * x1 + x2 * x2 + x3 * x3, 1.0

    return UncertaintyBounds(L, phi, b, 3, description="Genesio-Tesi, Sect. 4.2",
                             evaluate=evaluate)
