"""Plant blocks: control-affine systems ``y^(n) = f(X,t) + g(X,t) u + d``.

Every plant is a chain of integrators (1) of the paper,

    x1' = x2, ..., x_{n-1}' = x_n,   x_n' = f(X, t) + g(X, t) u + d,

made into a :class:`control.NonlinearIOSystem` with inputs ``u`` and ``d``
and the full state ``X`` as output (signals ``x[0]``, ..., ``x[n-1]``).
The physical constants of a plant are fixed when the block is built; build
another block to change them.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike

from ._checks import (
    MAX_ORDER,
    as_real_array,
    check_finite,
    check_integer,
    check_name,
    check_positive,
    check_state_names,
    probe_plant,
)
from ._codegen import ScalarFunction
from ._names import state_names
from .bounds import (
    UncertaintyBounds,
    template_bounds,
)
from .models import (
    ControlAffinePlant,
    Parameter,
    PlantFamily,
    ScalarFn,
    TimeLaw,
    register_family,
    sinusoid_law,
    value_at,
)

__all__ = ["ControlAffinePlant", "control_affine_plant", "cart_pendulum",
           "genesio_tesi", "paper_cart_mass", "paper_pole_mass",
           "paper_genesio_tesi_theta", "PAPER_CART_MASS", "PAPER_POLE_MASS",
           "PAPER_GENESIO_TESI_LAWS", "CART_PENDULUM", "GENESIO_TESI"]

PairFn = Callable[[np.ndarray, float], tuple[float, float]]


def control_affine_plant(f: ScalarFn | Any, g: ScalarFn | Any, n: int, *,
                         name: str = "plant",
                         states: list[str] | None = None,
                         theta: Callable[[float], np.ndarray] | Sequence | None = None
                         ) -> ControlAffinePlant:
    """Build the control-affine plant (1) of order ``n`` as an I/O block.

    Parameters
    ----------
    f, g : callable or sympy expression
        ``f(X, t) -> float`` and ``g(X, t) -> float`` with ``X`` the state
        vector (a 1-D array of length n) and ``t`` the time; or sympy
        expressions of the symbols of ``X, t = ah.state_symbols(n)`` (numbers
        allowed), written into the block's template (the ``symbolic`` extra).
        Assumption 1 of the theorems asks ``g(X, t) >= b(X) > 0``.
    n : int
        Order of the plant, n >= 1.
    name : str, optional
        Block name (default ``'plant'``).
    states : list of str, optional
        State (and output) names; default ``['x[0]', ..., 'x[n-1]']``.
    theta : callable or sequence of sympy expressions, optional
        The plant's true parameter ``theta(t)`` (what the certificates use
        for alpha): a function of t, or expressions of the ``t`` of
        ``ah.state_symbols``; kept as the plant's ``theta``.

    Returns
    -------
    ControlAffinePlant
        Inputs ``u`` and ``d``; outputs and states ``x[0]``...``x[n-1]``
        (or ``states``); no parameter.  ``family`` is None for callables
        (a family without parameters for expressions); ``theta`` as given.

    Raises
    ------
    ValueError
        If ``n`` is not an integer in 1..1000; ``states`` is not a list of n
        distinct non-empty names without ``'.'``; ``f`` or ``g`` is neither callable
        nor a sympy expression; calling ``f`` or ``g`` at test states and t = 0
        raises an error that is not a domain error (a wrong signature, e.g.
        ``f(t, X)``) or returns something other than a real scalar; ``name`` is not a
        non-empty string free of ``'.'``; or ``theta`` is neither callable nor a
        sequence of expressions of t.
    ImportError
        For sympy expressions without sympy (the ``symbolic`` extra).

    See Also
    --------
    adaptive_hinf.ControlAffinePlant : The block it returns.
    adaptive_hinf.PlantFamily : A model with named parameters, written once.
    adaptive_hinf.UncertaintyBounds : The bounds the controllers need for the plant.
    adaptive_hinf.state_symbols : The sympy symbols of X and t.

    Examples
    --------
    A damped pendulum ``x'' = -sin x1 - 0.1 x2 + 2 u + d``:

    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> plant = ah.control_affine_plant(
    ...     lambda X, t: -np.sin(X[0]) - 0.1 * X[1], lambda X, t: 2.0, n=2)
    >>> plant.input_labels, plant.output_labels
    (['u', 'd'], ['x[0]', 'x[1]'])

    The same plant as sympy expressions (the ``symbolic`` extra), written into
    the block's template, with its true parameter as an expression of t:

    >>> import sympy as sp
    >>> X, t = ah.state_symbols(2)
    >>> plant = ah.control_affine_plant(-sp.sin(X[0]) - 0.1 * X[1], 2, n=2,
    ...                                 theta=[1 + 0.1 * sp.sin(t)])
    >>> float(plant.f([0.0, 1.0], 0.0)), float(plant.theta(0.0)[0])
    (-0.1, 1.0)
    """
    from ._symbolic import is_expression

    n = check_integer(n, "plant order n", 1, MAX_ORDER)
    states = state_names(n) if states is None else check_state_names(states, n)
    if is_expression(f) or is_expression(g):
        return _symbolic_plant(f, g, n, name, states, theta)
    if not callable(f) or not callable(g):
        raise ValueError("f and g must be callables f(X, t) and g(X, t), or sympy "
                         "expressions of ah.state_symbols(n)")
    probe_plant(f, g, n)
    plant = ControlAffinePlant(f, g, n, name=name, states=states)
    if theta is not None:
        plant.theta = _theta_function(theta)
    return plant


class _LawVector:
    """theta(t) from laws, one per component (picklable)."""

    def __init__(self, laws: Sequence[TimeLaw]) -> None:
        self.laws = tuple(laws)

    def __call__(self, t):
        return np.array([law(t) for law in self.laws])


def _theta_function(theta):
    """theta(t) from a callable, or from sympy expressions of t (TimeLaws)."""
    from ._symbolic import is_expression, state_symbols, time_expression

    if callable(theta) and not is_expression(theta):
        return theta
    if isinstance(theta, (str, bytes)) or not hasattr(theta, "__len__"):
        raise ValueError(f"theta must be a function of t or a sequence of expressions of "
                         f"t, got {theta!r}")
    _, t = state_symbols(1)
    return _LawVector([TimeLaw(time_expression(e, t)) for e in theta])


def _symbolic_plant(f, g, n, name, states, theta):
    """A plant from sympy expressions of ``ah.state_symbols(n)``: a family with
    no parameters whose template is the expressions' code."""
    from ._symbolic import scalar_function, state_symbols

    X, t = state_symbols(n)
    fg = scalar_function("symbolic_fg", [("f", f), ("g", g)], X, t)
    family = PlantFamily("symbolic_plant", n, parameters=(), body=fg.body,
                         description="a plant given as sympy expressions")
    plant = family.plant(name=name, states=states)
    plant.expressions = {"f": f, "g": g}
    if theta is not None:
        plant.theta = _theta_function(theta)
    return plant





def _check_time(t):
    """t as given if it is a finite real number or array of them, else ValueError."""
    if isinstance(t, float):
        if not math.isfinite(t):
            raise ValueError(f"t must be finite, got {t!r}")
        return t
    if isinstance(t, (bool, np.bool_, str)) or t is None:
        raise ValueError(f"t must be a real number or array, got {t!r}")
    try:
        arr = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"t must be a real number or array, got {t!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"t must be finite, got {t!r}")
    return t if isinstance(t, (int, np.integer, np.floating)) else arr


# --- Cart-pendulum, Sect. 4.1 -------------------------------------------

#: The cart mass of Sect. 4.1 as a law, ``m_c(t) = 1 + 0.1 sin 2t`` (kg).
PAPER_CART_MASS = sinusoid_law(1.0, 0.1, 2.0, description="cart mass of Sect. 4.1 (kg)")
#: The pole mass of Sect. 4.1 as a law (kg), for t >= 0.
PAPER_POLE_MASS = TimeLaw(
    "scale * (0.15 + (t * t + 2.0 * t + 0.1) / (t ** 3 + 1.5 * t * t + 3.0 * t + 1.0))",
    "pole mass of Sect. 4.1 (kg), scaled", scale=1.0)


@overload
def paper_cart_mass(t: float) -> float: ...
@overload
def paper_cart_mass(t: ArrayLike) -> np.ndarray: ...
def paper_cart_mass(t: Any) -> float | np.ndarray:
    """Cart mass of Section 4.1, ``m_c(t) = 1 + 0.1 sin 2t`` (kg).

    The function of :data:`~adaptive_hinf.plants.PAPER_CART_MASS` (its attribute ``law``), so that
    a plant given it writes the law into its template.

    Parameters
    ----------
    t : float or array_like
        Time [s], finite.

    Returns
    -------
    float or numpy.ndarray
        ``m_c(t)`` [kg]: a float for a number, an array of the shape of ``t``
        for an array.

    Raises
    ------
    ValueError
        If ``t`` is not a finite real number or array of them.

    See Also
    --------
    adaptive_hinf.paper_pole_mass : The pole mass of Sect. 4.1.
    adaptive_hinf.cart_pendulum : The plant whose default cart mass it is.
    adaptive_hinf.cart_pendulum_bounds : Its ``m_max`` bounds this mass (1.1 kg).

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> ah.paper_cart_mass(0.0), ah.paper_cart_mass([0.0, np.pi / 4])   # the largest at pi/4
    (1.0, array([1. , 1.1]))
    >>> ah.paper_cart_mass.law is ah.plants.PAPER_CART_MASS
    True
    """
    return PAPER_CART_MASS(_check_time(t))


@overload
def paper_pole_mass(t: float) -> float: ...
@overload
def paper_pole_mass(t: ArrayLike) -> np.ndarray: ...
def paper_pole_mass(t: Any) -> float | np.ndarray:
    """Pole mass of Section 4.1,
    ``m_p(t) = 0.15 + (t^2 + 2t + 0.1)/(t^3 + 1.5t^2 + 3t + 1)`` (kg), for t >= 0
    (the denominator vanishes near t = -0.361); the function of
    :data:`~adaptive_hinf.plants.PAPER_POLE_MASS` (its attribute ``law``).

    Parameters
    ----------
    t : float or array_like
        Time [s], finite, >= 0.

    Returns
    -------
    float or numpy.ndarray
        ``m_p(t)`` [kg]: a float for a number, an array of the shape of ``t``
        for an array.

    Raises
    ------
    ValueError
        If ``t`` is not a finite real number or array of them, or is < 0.

    See Also
    --------
    adaptive_hinf.paper_cart_mass : The cart mass of Sect. 4.1.
    adaptive_hinf.cart_pendulum : The plant whose default pole mass it is.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.paper_pole_mass(0.0), round(ah.paper_pole_mass(1.0), 6)   # 0.15 + 0.1, 0.15 + 3.1/6.5
    (0.25, 0.626923)
    """
    t = _check_time(t)
    if not (np.min(t) >= 0 if not isinstance(t, float) else t >= 0.0):
        raise ValueError(f"t must be >= 0 for the pole-mass profile, got {t!r}")
    return PAPER_POLE_MASS(t)


paper_cart_mass.law = PAPER_CART_MASS      # type: ignore[attr-defined]
paper_pole_mass.law = PAPER_POLE_MASS      # type: ignore[attr-defined]


def _cart_theta(values: dict, t: float) -> np.ndarray:
    """eta(t) = m_p/(m_c + m_p), the theta of the bounds (27)."""
    m_p = value_at(values["pole_mass"], t)
    return np.array([m_p / (value_at(values["cart_mass"], t) + m_p)])


def _masses_outside(t: np.ndarray, mc: np.ndarray, mp: np.ndarray, m_max: float) -> str:
    """Where the sampled masses leave ``m_p <= m_c <= m_max``, or ''."""
    why = []
    if mc.max() > m_max:
        k = int(np.argmax(mc))
        why.append(f"m_c(t) reaches {mc[k]:.4g} kg > m_max = {m_max:g} kg "
                   f"(t = {t[k]:.3g} s)")
    if np.any(mp > mc):
        k = int(np.argmax(mp - mc))
        why.append(f"m_p(t) = {mp[k]:.4g} kg exceeds m_c(t) = {mc[k]:.4g} kg "
                   f"(t = {t[k]:.3g} s)")
    return "; ".join(why) + ("; b(X) assumes m_p <= m_c <= m_max" if why else "")


def _cart_design_set(values: dict, T: float, m_max: float = 1.1, samples: int = 2001) -> str:
    """Why the masses leave ``m_p(t) <= m_c(t) <= m_max`` on [0, T] (the set
    ``b(X)`` of Sect. 4.1 assumes), or ''."""
    t = np.linspace(0.0, T, samples)
    mc = np.broadcast_to(np.asarray(value_at(values["cart_mass"], t), dtype=float), t.shape)
    mp = np.broadcast_to(np.asarray(value_at(values["pole_mass"], t), dtype=float), t.shape)
    return _masses_outside(t, mc, mp, m_max)


def cart_pendulum_bounds(*, length: float = 0.3, gravity: float = 9.8,
                         m_max: float = 1.1) -> UncertaintyBounds:
    """Bounds (27) and ``b(X)`` of Section 4.1 for :func:`~adaptive_hinf.cart_pendulum`.

    ::

        L(X)   = 3 gravity/(4 l) |sin x1| + 3/4 x2^2 |sin x1 cos x1|
        phi(X) = 9/4 |sin x1| cos^2 x1 (gravity/l + x2^2 |cos x1|)   (p = 1, theta = eta)
        b(X)   = 3 cos x1 / (8 l m_max)

    ``m_max`` bounds the cart mass (``m_p <= m_c <= m_max``); the paper
    does not print it, and 1.1 kg is the largest value of
    ``m_c(t) = 1 + 0.1 sin 2t``.

    Parameters
    ----------
    length : float, optional
        Half the pole length l [m], > 0; default 0.3 (as the plant's).
    gravity : float, optional
        Gravitational acceleration [m/s^2], > 0; default 9.8.
    m_max : float, optional
        Upper bound of the cart mass [kg], > 0; default 1.1.

    Returns
    -------
    UncertaintyBounds
        ``p = 1`` (``theta = eta(t) = m_p/(m_c + m_p)``, the plant's
        ``theta``); ``L`` in rad/s^2, ``b`` in rad/(s^2 N).

    Raises
    ------
    ValueError
        If ``length``, ``gravity`` or ``m_max`` is not a finite number > 0.

    See Also
    --------
    adaptive_hinf.cart_pendulum : The plant these bounds describe.
    adaptive_hinf.plants.CART_PENDULUM : Its family, whose default bounds these are.
    adaptive_hinf.bounds.audit : Checks the bounds against the plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> bounds = ah.cart_pendulum_bounds()
    >>> round(bounds.b([0.0, 0.0]), 4)   # 3 / (8 * 0.3 * 1.1)
    1.1364
    """
    ell = check_positive(length, "length")
    grav = check_positive(gravity, "gravity")
    m = check_positive(m_max, "m_max")
    gl = grav / ell
    L0 = 0.75 * gl
    b0 = 3.0 / (8.0 * ell * m)

    # L(X), phi(X) (p = 1) and b(X), sharing sin x1 and cos x1, as a template
    # that the fused right-hand side inlines
    return template_bounds("cart_pendulum", 1, f"""
        s = sin(X[0])
        c = cos(X[0])
        abs_s = fabs(s)
        x2sq = X[1] * X[1]
        L = {L0!r} * abs_s + 0.75 * x2sq * fabs(s * c)
        phi0 = 2.25 * abs_s * c * c * ({gl!r} + x2sq * fabs(c))
        b = {b0!r} * c""", description=f"cart-pendulum (27): l={ell}, gravity={grav}, m_max={m}")


#: The cart-pendulum (26) of Sect. 4.1.
CART_PENDULUM = register_family(PlantFamily(
    "cart_pendulum", 2,
    parameters=(Parameter("length", 0.3, "m", positive=True, description="half the pole"),
                Parameter("gravity", 9.8, "m/s^2", positive=True),
                Parameter("cart_mass", PAPER_CART_MASS, "kg", positive=True),
                Parameter("pole_mass", PAPER_POLE_MASS, "kg", positive=True,
                          allow_zero=True)),
    body="""
        x1 = X[0]
        x2 = X[1]
        s = sin(x1)
        c = cos(x1)
        m_c = cart_mass
        m_p = pole_mass
        m = m_c + m_p
        eta = m_p / m
        den = length * (4.0 / 3.0 - eta * c * c)
        f = (gravity * s - eta * length * x2 * x2 * s * c) / den
        g = c / (m * den)""",
    theta=_cart_theta, state_units=("rad", "rad/s"), input_unit="N",
    reference_amplitude=0.12, design_set=_cart_design_set, bounds=cart_pendulum_bounds,
    description="inverted pendulum on a cart with time-varying masses, (26)"))


def cart_pendulum(*, length: float = 0.3, gravity: float = 9.8,
                  cart_mass: TimeLaw | Callable[[float], float] | float = PAPER_CART_MASS,
                  pole_mass: TimeLaw | Callable[[float], float] | float = PAPER_POLE_MASS,
                  name: str = "plant") -> ControlAffinePlant:
    """Inverted pendulum on a cart with time-varying masses, (26).

    ``x1`` is the pole angle (rad, ``|x1| < pi/2``), ``x2`` its rate (rad/s),
    ``u`` the force on the cart (N) and ``d`` a disturbance (rad/s^2).  With
    ``eta(t) = m_p/(m_c + m_p)``::

        f(X,t) = (gravity sin x1 - eta l x2^2 sin x1 cos x1) / (l (4/3 - eta cos^2 x1))
        g(X,t) = cos x1 / ((m_c + m_p) l (4/3 - eta cos^2 x1))

    The family :data:`~adaptive_hinf.plants.CART_PENDULUM`; the plant's ``theta`` is ``eta(t)``,
    the parameter of the bounds (27).

    Parameters
    ----------
    length : float, optional
        Half the pole length l (m), > 0; default 0.3.
    gravity : float, optional
        Gravitational acceleration (m/s^2), > 0; default 9.8.
    cart_mass, pole_mass : TimeLaw, callable or float, optional
        ``m_c(t)`` (> 0) and ``m_p(t)`` (>= 0) (kg); default the profiles of Sect. 4.1,
        :data:`~adaptive_hinf.plants.PAPER_CART_MASS` and
        :data:`~adaptive_hinf.plants.PAPER_POLE_MASS`.  A
        :class:`~adaptive_hinf.TimeLaw` is written into the plant's template
        (so the loop compiles); a plain function of t is called.

    name : str, optional
        Block name, default ``'plant'``.

    Returns
    -------
    ControlAffinePlant
        Order 2; inputs ``u``, ``d``; outputs ``x[0]`` (angle), ``x[1]`` (rate).

    Raises
    ------
    ValueError
        If ``name`` is not a non-empty string free of ``'.'``; ``length`` or
        ``gravity`` is not a finite number > 0; or ``cart_mass`` (> 0) or
        ``pole_mass`` (>= 0) is neither such a finite number, a
        :class:`~adaptive_hinf.TimeLaw` nor a callable.

    See Also
    --------
    adaptive_hinf.cart_pendulum_bounds : Its bounds (27) and ``b(X)``.
    adaptive_hinf.plants.CART_PENDULUM : Its family.
    adaptive_hinf.paper_cart_mass : The cart mass of Sect. 4.1.
    adaptive_hinf.paper_pole_mass : The pole mass of Sect. 4.1.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> plant = ah.cart_pendulum()
    >>> round(float(plant.g([0.0, 0.0], 0.0)), 4)   # 1/((1 + 0.25) 0.3 (4/3 - 0.2))
    2.3529
    >>> plant.theta(0.0)                             # eta(0) = 0.25 / 1.25
    array([0.2])
    """
    check_name(name)
    return CART_PENDULUM.plant(name=name, length=length, gravity=gravity,
                               cart_mass=cart_mass, pole_mass=pole_mass)


# --- Genesio-Tesi, Sect. 4.2 --------------------------------------------

#: theta(t) = [a(t), b(t), c(t)] of Sect. 4.2 as laws: 6 sin t, 2 (1 + cos t), 1.2 - sin t.
PAPER_GENESIO_TESI_LAWS = (sinusoid_law(0.0, 6.0, 1.0, 0.0),
                           sinusoid_law(2.0, 2.0, 1.0, np.pi / 2),
                           sinusoid_law(1.2, 1.0, 1.0, np.pi))


def paper_genesio_tesi_theta(t: ArrayLike) -> np.ndarray:
    """theta(t) = [a(t), b(t), c(t)] = [6 sin t, 2(1 + cos t), 1.2 - sin t] of Section 4.2.

    The same values as the laws
    :data:`~adaptive_hinf.plants.PAPER_GENESIO_TESI_LAWS`, the default
    coefficients of :func:`~adaptive_hinf.genesio_tesi`.

    Parameters
    ----------
    t : float or array_like
        Time [s], finite.

    Returns
    -------
    numpy.ndarray
        ``[a(t), b(t), c(t)]`` (dimensionless): shape (3,) for a number,
        ``(3,) + t.shape`` for an array.

    Raises
    ------
    ValueError
        If ``t`` is not a finite real number or array of them.

    See Also
    --------
    adaptive_hinf.genesio_tesi : The plant whose coefficients these are.
    adaptive_hinf.genesio_tesi_bounds : The bounds theta(t) refers to.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> ah.paper_genesio_tesi_theta(0.0)
    array([0. , 4. , 1.2])
    >>> ah.paper_genesio_tesi_theta(np.pi / 2).round(6)
    array([6. , 2. , 0.2])
    """
    t = _check_time(t)
    st = np.sin(t)
    return np.array([6.0 * st, 2.0 * (1.0 + np.cos(t)), 1.2 - st])


def _genesio_tesi_theta(values: dict, t: float) -> np.ndarray:
    return np.array([float(value_at(values[k], t)) for k in "abc"])


def genesio_tesi_bounds() -> UncertaintyBounds:
    """Bounds of Section 4.2 for :func:`~adaptive_hinf.genesio_tesi`:
    ``L(X) = x1^2``, ``phi(X) = [-x1, -x2, -x3]``, ``b(X) = 1``.

    With ``theta(t) = [a(t), b(t), c(t)]`` (the plant's ``theta``),
    ``f = L + phi^T theta`` exactly.

    Returns
    -------
    UncertaintyBounds
        ``p = 3``; the bounds are dimensionless (as the model).

    See Also
    --------
    adaptive_hinf.genesio_tesi : The plant these bounds describe.
    adaptive_hinf.genesio_tesi_drive : The drive system it is synchronised with.
    adaptive_hinf.bounds.audit : Checks the bounds against the plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.genesio_tesi_bounds().L([2.0, 0.0, 0.0])
    4.0
    """
    return template_bounds("genesio_tesi", 3, """
        x1 = X[0]
        x2 = X[1]
        x3 = X[2]
        L = x1 * x1
        phi0 = -x1
        phi1 = -x2
        phi2 = -x3
        b = 1.0""", description="Genesio-Tesi, Sect. 4.2")


#: The Genesio-Tesi response system (29) of Sect. 4.2.
GENESIO_TESI = register_family(PlantFamily(
    "genesio_tesi", 3,
    parameters=tuple(Parameter(k, law) for k, law in zip("abc", PAPER_GENESIO_TESI_LAWS,
                                                       strict=True)),
    body="""
        x1 = X[0]
        f = -a * x1 - b * X[1] - c * X[2] + x1 * x1
        g = 1.0""",
    theta=_genesio_tesi_theta, description="Genesio-Tesi system (29) with inputs",
    bounds=genesio_tesi_bounds))


def genesio_tesi(*, a: TimeLaw | Callable[[float], float] | float | None = None,
                 b: TimeLaw | Callable[[float], float] | float | None = None,
                 c: TimeLaw | Callable[[float], float] | float | None = None,
                 name: str = "plant") -> ControlAffinePlant:
    """Genesio-Tesi system as a plant: the response system (29).

    ``y3' = -a(t) y1 - b(t) y2 - c(t) y3 + y1^2 + u + d`` with
    ``y1' = y2, y2' = y3``.  By default ``a, b, c`` follow theta(t) of
    Sect. 4.2 (:data:`~adaptive_hinf.plants.PAPER_GENESIO_TESI_LAWS`); pass constants
    ``a=6, b=2.92, c=1.2`` for the chaotic unforced system (28) with inputs.
    For (28) used as the reference to synchronise with, see
    :func:`adaptive_hinf.genesio_tesi_drive`.  The family
    :data:`~adaptive_hinf.plants.GENESIO_TESI`; the plant's ``theta`` is ``[a(t), b(t), c(t)]``.

    Parameters
    ----------
    a, b, c : TimeLaw, callable or float, optional
        Coefficients (dimensionless), constants, laws or functions of t.  Give
        all three or none; default None: the laws of Sect. 4.2.
    name : str, optional
        Block name, default ``'plant'``.

    Returns
    -------
    ControlAffinePlant
        Order 3; inputs ``u``, ``d``; outputs ``x[0]``, ``x[1]``, ``x[2]``
        (the paper's y1, y2, y3).

    Raises
    ------
    ValueError
        If only some of ``a``, ``b``, ``c`` are given, one is neither a finite
        number, a :class:`~adaptive_hinf.TimeLaw` nor a callable, or ``name`` is not
        a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.genesio_tesi_bounds : Its bounds of Sect. 4.2.
    adaptive_hinf.genesio_tesi_drive : The drive (28), the reference to synchronise with.
    adaptive_hinf.paper_genesio_tesi_theta : theta(t) of Sect. 4.2.
    adaptive_hinf.plants.GENESIO_TESI : Its family.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> plant = ah.genesio_tesi()
    >>> float(plant.f([1.0, 0.0, 0.0], 0.0))   # -a(0)*1 + 1^2 with a(0) = 0
    1.0
    """
    check_name(name)
    given = [v is not None for v in (a, b, c)]
    if any(given) and not all(given):
        raise ValueError("give all of a, b, c, or none (for theta(t) of Sect. 4.2)")
    values: dict[str, Any] = {} if not any(given) else {"a": a, "b": b, "c": c}
    return GENESIO_TESI.plant(name=name, **values)


# --- The plant library: the systems the paper names in Sects. 1 and 4 --------

class TransformedPlant(ControlAffinePlant):
    """A plant in the form (1) reached from a physical model by a change of
    coordinates (or of input).

    Its states, the chain-of-integrators coordinates ``X`` the controllers
    read, are what the block integrates; :meth:`to_physical` and
    :meth:`from_physical` map them to and from the physical coordinates
    named by ``physical_states``, and :meth:`physical_input` maps the
    input ``u`` of (1) to the physical input.

    Parameters
    ----------
    f, g : callable
        ``f(X, t) -> float`` and ``g(X, t) -> float`` in the coordinates X of
        (1), as for :class:`~adaptive_hinf.ControlAffinePlant`.
    n : int
        Order of the plant, an integer in 1..1000.
    name : str
        Block name.
    states : list of str
        The n state (and output) names.
    fg : callable or None
        ``fg(X, t) -> (f, g)`` both at once, or None.
    to_physical : callable
        ``to_physical(X, t) -> q``: the physical coordinates of the states X
        (shape (n,) or (n, N)) at the times t [s] (a number or N values).
    from_physical : callable
        ``from_physical(q, t) -> X``, the inverse of ``to_physical``.
    physical_states : sequence of str
        Names (with units) of the physical coordinates, e.g. ``'q1 (rad)'``.
    physical_input : callable, optional
        ``physical_input(u, X) -> array``: the physical input for the input u
        of (1) at the states X (None when not needed); default None, the
        physical input is u itself.
    physical_input_name : str, optional
        Name (with unit) of the physical input; default ``'u'``.

    Attributes
    ----------
    physical_states : list of str
        Names (with units) of the physical coordinates.
    physical_input_name : str
        Name (with unit) of the physical input.

    Raises
    ------
    ValueError
        As :class:`~adaptive_hinf.ControlAffinePlant`.  Its methods raise
        ``ValueError`` for states, coordinates or inputs that are not finite,
        or not of shape (n,) or (n, N), and for times that do not match.

    See Also
    --------
    adaptive_hinf.flexible_joint : A fourth-order arm, in the link angle's derivatives.
    adaptive_hinf.magnetic_levitation : A levitated ball, with the squared current as input.
    adaptive_hinf.ControlAffinePlant : The plant in the form (1) it extends.

    Examples
    --------
    Made by :func:`flexible_joint` and :func:`magnetic_levitation`:

    >>> import adaptive_hinf as ah
    >>> arm = ah.flexible_joint()
    >>> arm.physical_states, arm.physical_input_name
    (['q1 (rad)', "q1' (rad/s)", 'q2 (rad)', "q2' (rad/s)"], 'tau (N m)')
    >>> arm.to_physical([0.0, 0.0, 0.0, 0.0], t=1.0)     # at rest, spring unloaded
    array([0., 0., 0., 0.])
    """

    def __init__(self, f: ScalarFn, g: ScalarFn, n: int, *, name: str, states: list[str],
                 fg: PairFn | None,
                 to_physical: Callable[[np.ndarray, np.ndarray], ArrayLike],
                 from_physical: Callable[[np.ndarray, np.ndarray], ArrayLike],
                 physical_states: Sequence[str],
                 physical_input: Callable[[np.ndarray, np.ndarray | None], np.ndarray]
                 | None = None,
                 physical_input_name: str = "u") -> None:
        super().__init__(f, g, n, name=name, states=states, fg=fg)
        self._to_phys = to_physical
        self._from_phys = from_physical
        self._phys_input = physical_input
        self.physical_states = list(physical_states)
        self.physical_input_name = physical_input_name

    def _coords(self, Z: ArrayLike, t: ArrayLike, what: str) -> tuple[np.ndarray, np.ndarray]:
        Z = as_real_array(Z, what)
        if Z.ndim == 0 or Z.shape[0] != self.order or Z.ndim > 2 or 0 in Z.shape:
            raise ValueError(f"{what} must have shape ({self.order},) or ({self.order}, N) "
                             f"with N >= 1, got {Z.shape}")
        if not np.all(np.isfinite(Z)):
            raise ValueError(f"{what} must be finite")
        t = np.asarray(_check_time(t), dtype=float)
        if t.ndim > 1 or (t.ndim == 1 and (Z.ndim != 2 or t.shape[0] != Z.shape[1])):
            raise ValueError(f"t must be a number or have one value per column of {what}")
        return Z, t

    def to_physical(self, X: ArrayLike, t: ArrayLike = 0.0) -> np.ndarray:
        """Physical coordinates (``physical_states``) of the states ``X`` at time ``t``.

        Parameters
        ----------
        X : array_like
            States of (1), shape (n,) or (n, N) (e.g. a response's ``states``),
            in the states' units.
        t : float or array_like, optional
            Time (s), a number or, with ``X`` of shape (n, N), N times (e.g. a
            response's ``time``); default 0.

        Returns
        -------
        numpy.ndarray
            The physical coordinates, one per ``physical_states`` (a column per
            column of ``X``).

        Raises
        ------
        ValueError
            If ``X`` is not a finite array of shape (n,) or (n, N), or ``t`` is
            not finite or neither a number nor N values.

        See Also
        --------
        adaptive_hinf.TransformedPlant.from_physical : The inverse map.
        adaptive_hinf.TransformedPlant.physical_input : The map of the input.

        Examples
        --------
        >>> import numpy as np
        >>> import adaptive_hinf as ah
        >>> arm = ah.flexible_joint()
        >>> X = np.zeros((4, 3))
        >>> X[1] = 0.1                       # link velocity 0.1 rad/s at three times
        >>> q = arm.to_physical(X, [0.0, 1.0, 2.0])
        >>> q.shape, q[1].round(6)           # q1' = X[1]
        ((4, 3), array([0.1, 0.1, 0.1]))
        """
        X, t = self._coords(X, t, "X")
        return np.asarray(self._to_phys(X, t), dtype=float)

    def from_physical(self, q: ArrayLike, t: ArrayLike = 0.0) -> np.ndarray:
        """States ``X`` of (1) from the physical coordinates ``q`` at time ``t``.

        The inverse of :meth:`to_physical`.

        Parameters
        ----------
        q : array_like
            Physical coordinates (``physical_states``), shape (n,) or (n, N).
        t : float or array_like, optional
            Time (s), a number or, with ``q`` of shape (n, N), N times; default 0.

        Returns
        -------
        numpy.ndarray
            The states X, of the shape of ``q``.

        Raises
        ------
        ValueError
            If ``q`` is not a finite array of shape (n,) or (n, N), or ``t`` is
            not finite or neither a number nor N values.

        See Also
        --------
        adaptive_hinf.TransformedPlant.to_physical : The map it inverts.

        Examples
        --------
        >>> import numpy as np
        >>> import adaptive_hinf as ah
        >>> arm = ah.flexible_joint()
        >>> X = np.array([0.1, 0.2, 0.0, 0.0])
        >>> np.allclose(arm.from_physical(arm.to_physical(X, 1.5), 1.5), X)
        True
        """
        q, t = self._coords(q, t, "q")
        return np.asarray(self._from_phys(q, t), dtype=float)

    def physical_input(self, u: ArrayLike, X: ArrayLike | None = None) -> np.ndarray:
        """The physical input (``physical_input_name``) for the input ``u`` of (1).

        Parameters
        ----------
        u : float or array_like
            Input of (1): a number, or one value per column of ``X``.
        X : array_like, optional
            States of (1), shape (n,) or (n, N); needed where the map of the
            input depends on the state.  Default None.

        Returns
        -------
        numpy.ndarray or float
            The physical input; ``u`` itself (a copy) for a plant whose input
            is not transformed.

        Raises
        ------
        ValueError
            If ``u`` is not finite, ``X`` is not a finite array of shape (n,)
            or (n, N), ``X`` is needed and not given, or no physical input
            gives ``u`` (e.g. a negative squared current of
            :func:`~adaptive_hinf.magnetic_levitation`).

        See Also
        --------
        adaptive_hinf.TransformedPlant.to_physical : The map of the states.

        Examples
        --------
        The squared coil current as input, ``i = sqrt(u)`` (A):

        >>> import adaptive_hinf as ah
        >>> ball = ah.magnetic_levitation(inductance=0.01, compensation=None)
        >>> ball.physical_input([1.0, 4.0])
        array([1., 2.])
        >>> ball.physical_input(-1.0)
        Traceback (most recent call last):
            ...
        ValueError: u = -1.0 asks for i^2 = -1.0 < 0: no current exists for it (a magnet only pulls)
        """
        u = as_real_array(u, "u")
        if not np.all(np.isfinite(u)):
            raise ValueError("u must be finite")
        if X is not None:
            X, _ = self._coords(X, 0.0, "X")
        return u.copy() if self._phys_input is None else self._phys_input(u, X)


def _family_plant(family, name, **values):
    check_name(name)
    return family.plant(name=name, **values)


# Mass-spring-damper ---------------------------------------------------------

#: The mass (kg) of the default mass-spring-damper as a law.
MASS_SPRING_DAMPER_LOAD = TimeLaw("1.0 + 0.25 * (1.0 + tanh(t - 10.0))",
                                  "a 1 kg cart picking up 0.5 kg near t = 10 s (kg)")


def mass_spring_damper_load(t: float) -> float:
    """Mass (kg) of the default mass-spring-damper: a 1 kg cart that picks up
    a 0.5 kg load around t = 10 s, ``m(t) = 1 + 0.25 (1 + tanh(t - 10))``.

    The function of :data:`~adaptive_hinf.plants.MASS_SPRING_DAMPER_LOAD`
    (its attribute ``law``).

    Parameters
    ----------
    t : float or array_like
        Time [s], finite.

    Returns
    -------
    float or numpy.ndarray
        ``m(t)`` [kg], in (1, 1.5): a float for a number, an array of the
        shape of ``t`` for an array.

    Raises
    ------
    ValueError
        If ``t`` is not a finite real number or array of them.

    See Also
    --------
    adaptive_hinf.mass_spring_damper : The plant whose default mass it is.
    adaptive_hinf.mass_spring_damper_bounds : Bounds for a mass in ``[m_min, m_max]``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.mass_spring_damper_load(10.0), round(ah.mass_spring_damper_load(20.0), 6)
    (1.25, 1.5)
    """
    return MASS_SPRING_DAMPER_LOAD(_check_time(t))


mass_spring_damper_load.law = MASS_SPRING_DAMPER_LOAD   # type: ignore[attr-defined]


def _inverse_mass_theta(values: dict, t: float) -> np.ndarray:
    return np.array([-1.0 / value_at(values["mass"], t)])


def mass_spring_damper_bounds(*, m_min: float = 1.0, m_max: float = 1.5,
                              damping: float = 2.0, stiffness: float = 20.0,
                              hardening: float = 5.0) -> UncertaintyBounds:
    """Bounds for :func:`~adaptive_hinf.mass_spring_damper`: the spring and the
    friction known, the mass only by its range ``m_min <= m(t) <= m_max``.

    With ``h(X) = c x2 + k x1 + k3 x1^3`` (N), ``f = -h(X)/m(t)`` exactly, so
    with ``theta(t) = -1/m(t)`` (1/kg, ``||theta|| <= 1/m_min = alpha``)::

        L(X) = 0,   phi(X) = [h(X)],   b(X) = 1/m_max <= 1/m(t) = g

    and ``|f| = ||phi|| |theta|`` (Assumption 2 with equality).

    Parameters
    ----------
    m_min, m_max : float, optional
        Range of the mass ``m(t)`` [kg], ``0 < m_min <= m_max``; defaults 1.0
        and 1.5 (the range of :func:`~adaptive_hinf.mass_spring_damper_load`).
    damping : float, optional
        Viscous friction c [N s/m], >= 0; default 2.0.
    stiffness : float, optional
        Linear spring constant k [N/m], >= 0; default 20.0.
    hardening : float, optional
        Cubic spring constant k3 [N/m^3], >= 0; default 5.0.

    Returns
    -------
    UncertaintyBounds
        ``p = 1``; ``phi`` in N, ``b`` in 1/kg (so that ``alpha = 1/m_min``).

    Raises
    ------
    ValueError
        If ``m_min`` or ``m_max`` is not a finite number > 0, ``m_max < m_min``,
        or ``damping``, ``stiffness`` or ``hardening`` is not a finite number
        >= 0.

    See Also
    --------
    adaptive_hinf.mass_spring_damper : The plant these bounds describe.
    adaptive_hinf.gallery.mass_spring_damper_task : A task that closes the loop with them.
    adaptive_hinf.bounds.audit : Checks the bounds against the plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> bd = ah.mass_spring_damper_bounds()
    >>> bd.phi([0.1, 1.0]), round(bd.b([0.0, 0.0]), 4)   # 2 + 2 + 0.005
    (array([4.005]), 0.6667)
    """
    lo = check_positive(m_min, "m_min")
    hi = check_positive(m_max, "m_max")
    if hi < lo:
        raise ValueError(f"m_max must be >= m_min, got m_max = {m_max!r} < m_min = {m_min!r}")
    c = check_positive(damping, "damping", allow_zero=True)
    k = check_positive(stiffness, "stiffness", allow_zero=True)
    k3 = check_positive(hardening, "hardening", allow_zero=True)
    b0 = 1.0 / hi
    return template_bounds("mass_spring_damper", 1, f"""
        x1 = X[0]
        L = 0.0
        phi0 = {c!r} * X[1] + ({k!r} + {k3!r} * x1 * x1) * x1
        b = {b0!r}""", description=f"mass-spring-damper: m in [{lo}, {hi}] kg, c = {c}, k = {k}, "
                   f"k3 = {k3}")


#: The mass-spring-damper with a hardening spring (Khalil, Sect. 1.2.3).
MASS_SPRING_DAMPER = register_family(PlantFamily(
    "mass_spring_damper", 2,
    parameters=(Parameter("mass", MASS_SPRING_DAMPER_LOAD, "kg", positive=True,
                          range=(1.0, 1.5)),
                Parameter("damping", 2.0, "N s/m", positive=True, allow_zero=True),
                Parameter("stiffness", 20.0, "N/m", positive=True, allow_zero=True),
                Parameter("hardening", 5.0, "N/m^3", positive=True, allow_zero=True)),
    body="""
        x1 = X[0]
        inv = 1.0 / mass
        f = -(damping * X[1] + (stiffness + hardening * x1 * x1) * x1) * inv
        g = inv""",
    theta=_inverse_mass_theta, state_units=("m", "m/s"), input_unit="N",
    reference_amplitude=0.2, bounds=mass_spring_damper_bounds,
    description="mass-spring-damper with a hardening spring and a changing load",
    source="Khalil, Sect. 1.2.3, hardening spring",
    form="as is; the mass ``m(t)`` picks up a load"))


def mass_spring_damper(*, mass: TimeLaw | Callable[[float], float] | float =
                       MASS_SPRING_DAMPER_LOAD,
                       damping: float = 2.0, stiffness: float = 20.0,
                       hardening: float = 5.0, name: str = "plant") -> ControlAffinePlant:
    """Mass-spring-damper with a hardening spring and a load that changes.

    The cart of Khalil, *Nonlinear Systems* (3rd ed., 2002), Sect. 1.2.3,
    with viscous friction and a hardening spring ``k x + k3 x^3``::

        m(t) x'' + c x' + k x + k3 x^3 = F

    Divided by ``m(t)``, with ``x1 = x`` (m), ``x2 = x'`` (m/s), ``u = F``
    (N) and ``d`` an acceleration (m/s^2), this is already (1)::

        f(X, t) = -(c x2 + k x1 + k3 x1^3) / m(t),   g(X, t) = 1/m(t)

    Parameters
    ----------
    mass : TimeLaw, callable or float, optional
        ``m(t)`` (kg), > 0; default :func:`mass_spring_damper_load` (1 kg,
        1.5 kg after a load is picked up near t = 10 s).
    damping : float, optional
        c (N s/m), >= 0; default 2.
    stiffness : float, optional
        k (N/m), >= 0; default 20.
    hardening : float, optional
        k3 (N/m^3), >= 0; default 5.
    name : str, optional
        Block name, default ``'plant'``.

    Returns
    -------
    ControlAffinePlant
        Order 2; inputs ``u`` (N), ``d``; outputs ``x[0]`` (m), ``x[1]`` (m/s).

    Raises
    ------
    ValueError
        If ``mass`` is neither a finite number > 0, a
        :class:`~adaptive_hinf.TimeLaw` nor a callable; ``damping``,
        ``stiffness`` or ``hardening`` is not a finite number >= 0; or
        ``name`` is not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.mass_spring_damper_bounds : Its bounds, the mass known by its range.
    adaptive_hinf.mass_spring_damper_load : Its default mass.
    adaptive_hinf.plants.MASS_SPRING_DAMPER : Its family.
    adaptive_hinf.gallery.mass_spring_damper_task : A tracking task on it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> plant = ah.mass_spring_damper()
    >>> round(float(plant.f([0.1, 0.0], 0.0)), 6)   # -(20 * 0.1 + 5 * 0.001) / m(0)
    -2.005
    """
    return _family_plant(MASS_SPRING_DAMPER, name, mass=mass, damping=damping,
                         stiffness=stiffness, hardening=hardening)


# Van der Pol ----------------------------------------------------------------

#: The damping parameter of the default van der Pol oscillator as a law.
VAN_DER_POL_MU = TimeLaw("1.0 + 0.3 * sin(0.2 * t)", "damping drifting as the element warms")


def van_der_pol_mu(t: float) -> float:
    """Damping parameter of the default van der Pol oscillator, drifting as
    the active element warms: ``mu(t) = 1 + 0.3 sin(0.2 t)``.

    The function of :data:`~adaptive_hinf.plants.VAN_DER_POL_MU` (its
    attribute ``law``).

    Parameters
    ----------
    t : float or array_like
        Time [s], finite.

    Returns
    -------
    float or numpy.ndarray
        ``mu(t)`` (dimensionless), in [0.7, 1.3]: a float for a number, an
        array of the shape of ``t`` for an array.

    Raises
    ------
    ValueError
        If ``t`` is not a finite real number or array of them.

    See Also
    --------
    adaptive_hinf.van_der_pol : The plant whose default damping it is.
    adaptive_hinf.van_der_pol_bounds : Its bounds, with ``theta = mu(t)``.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> round(ah.van_der_pol_mu(2.5 * np.pi), 6)     # the largest value, at 0.2 t = pi/2
    1.3
    """
    return VAN_DER_POL_MU(_check_time(t))


van_der_pol_mu.law = VAN_DER_POL_MU   # type: ignore[attr-defined]


def _mu_theta(values: dict, t: float) -> np.ndarray:
    return np.array([float(value_at(values["mu"], t))])


def van_der_pol_bounds(*, omega: float = 1.0, gain_min: float = 1.0) -> UncertaintyBounds:
    """Bounds for :func:`~adaptive_hinf.van_der_pol`: omega known, the damping
    ``mu(t)`` unknown.

    ``f = mu(t) omega (1 - x1^2) x2 - omega^2 x1``, so with ``theta = mu(t)``::

        L(X) = omega^2 |x1|,   phi(X) = [omega (1 - x1^2) x2],   b(X) = gain_min

    and ``|f| <= L + |theta| ||phi||`` by the triangle inequality.

    Parameters
    ----------
    omega : float, optional
        Natural frequency [rad/s], > 0, as the plant's; default 1.0.
    gain_min : float, optional
        Lower bound of the plant's input gain (``b(X)``), > 0; default 1.0.

    Returns
    -------
    UncertaintyBounds
        ``p = 1`` (``theta = mu(t)``, the plant's ``theta``); ``L`` and ``phi``
        in V/s^2.

    Raises
    ------
    ValueError
        If ``omega`` or ``gain_min`` is not a finite number > 0.

    See Also
    --------
    adaptive_hinf.van_der_pol : The plant these bounds describe.
    adaptive_hinf.gallery.van_der_pol_task : A task that closes the loop with them.
    adaptive_hinf.bounds.audit : Checks the bounds against the plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.van_der_pol_bounds().phi([2.0, 1.0])          # 1 - 4
    array([-3.])
    """
    w = check_positive(omega, "omega")
    b0 = check_positive(gain_min, "gain_min")
    w2 = w * w
    return template_bounds("van_der_pol", 1, f"""
        x1 = X[0]
        L = {w2!r} * fabs(x1)
        phi0 = {w!r} * (1.0 - x1 * x1) * X[1]
        b = {b0!r}""", description=f"van der Pol: omega = {w}, gain >= {b0}")


#: Van der Pol's oscillator with an input (Khalil, Sect. 1.2.4).
VAN_DER_POL = register_family(PlantFamily(
    "van_der_pol", 2,
    parameters=(Parameter("mu", VAN_DER_POL_MU, "1", positive=True, allow_zero=True),
                Parameter("omega", 1.0, "rad/s", positive=True),
                Parameter("gain", 1.0, "1", positive=True)),
    body="""
        x1 = X[0]
        f = mu * omega * (1.0 - x1 * x1) * X[1] - omega * omega * x1
        g = gain""",
    theta=_mu_theta, state_units=("V", "V/s"), input_unit="V/s^2",
    reference_amplitude=1.5, description="van der Pol oscillator, drifting damping",
    bounds=van_der_pol_bounds, source="van der Pol (1926)",
    form="as is; the damping ``mu(t)`` drifts"))


def van_der_pol(*, mu: TimeLaw | Callable[[float], float] | float = VAN_DER_POL_MU,
                omega: float = 1.0, gain: float = 1.0, name: str = "plant"
                ) -> ControlAffinePlant:
    """Van der Pol's oscillator with a drifting damping parameter.

    Van der Pol, "On relaxation-oscillations", *Phil. Mag.* 2 (1926)
    978-992; the form of Khalil, *Nonlinear Systems* (3rd ed.),
    Sect. 1.2.4, with an input: with ``x1`` the voltage (V) across the tank
    circuit (scaled so that the nonlinearity is ``1 - x1^2``), ``x2`` its
    rate (V/s), ``u`` an injected signal (V/s^2 per unit gain)::

        x1'' - mu(t) omega (1 - x1^2) x1' + omega^2 x1 = gain u

    so that ``f = mu(t) omega (1 - x1^2) x2 - omega^2 x1`` and ``g = gain``.

    Parameters
    ----------
    mu : TimeLaw, callable or float, optional
        ``mu(t)`` (dimensionless), >= 0; default :func:`van_der_pol_mu`.
    omega : float, optional
        Natural frequency (rad/s), > 0; default 1.
    gain : float, optional
        Input gain g (dimensionless: ``u`` in V/s^2), > 0; default 1.
    name : str, optional
        Block name, default ``'plant'``.

    Returns
    -------
    ControlAffinePlant
        Order 2; inputs ``u``, ``d``; outputs ``x[0]`` (V), ``x[1]`` (V/s).

    Raises
    ------
    ValueError
        If ``mu`` is neither a finite number >= 0, a
        :class:`~adaptive_hinf.TimeLaw` nor a callable; ``omega`` or ``gain``
        is not a finite number > 0; or ``name`` is not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.van_der_pol_bounds : Its bounds, omega known, mu(t) unknown.
    adaptive_hinf.van_der_pol_mu : Its default damping.
    adaptive_hinf.plants.VAN_DER_POL : Its family.
    adaptive_hinf.gallery.van_der_pol_task : A tracking task on it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> float(ah.van_der_pol(mu=1.0).f([0.0, 1.0], 0.0))   # mu (1 - 0) * 1
    1.0
    """
    return _family_plant(VAN_DER_POL, name, mu=mu, omega=omega, gain=gain)


# Duffing-Holmes -------------------------------------------------------------

def _duffing_theta(values: dict, t: float) -> np.ndarray:
    return np.array([values["p1"], values["p2"],
                     values["q"] * math.cos(values["omega"] * t)])


def duffing_holmes_bounds(*, cubic: float = 1.0) -> UncertaintyBounds:
    """Bounds for :func:`~adaptive_hinf.duffing_holmes`: the cubic known, the
    stiffness, the damping and the forcing unknown.

    ``f = -x1^3 + phi(X)^T theta(t)`` with ``theta(t) = [p1, p2, q cos(omega t)]``
    and, with ``cubic >= 1`` bounding the cubic stiffness (1 in the model)::

        L(X) = cubic |x1|^3,   phi(X) = [-x1, -x2, 1],   b(X) = 1

    The regressor's constant 1 carries the forcing: ``||phi(X)|| >= 1``
    everywhere, so the adaptive term never vanishes where ``B^T P E`` does not.

    Parameters
    ----------
    cubic : float, optional
        Coefficient of ``|x1|^3`` in ``L(X)`` (dimensionless), >= 0; default 1.0,
        the model's cubic stiffness.  Assumption 2 holds only for ``cubic >= 1``
        (smaller values are accepted, and the audit then fails).

    Returns
    -------
    UncertaintyBounds
        ``p = 3`` (``theta = [p1, p2, q cos(omega t)]``, the plant's ``theta``).

    Raises
    ------
    ValueError
        If ``cubic`` is not a finite number >= 0.

    See Also
    --------
    adaptive_hinf.duffing_holmes : The plant these bounds describe.
    adaptive_hinf.gallery.duffing_holmes_task : A task that closes the loop with them.
    adaptive_hinf.bounds.audit : Checks the bounds against the plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.duffing_holmes_bounds().phi([0.5, -1.0])
    array([-0.5,  1. ,  1. ])
    """
    k3 = check_positive(cubic, "cubic", allow_zero=True)

    return template_bounds("duffing_holmes", 3, f"""
        x1 = X[0]
        L = {k3!r} * fabs(x1 * x1 * x1)
        phi0 = -x1
        phi1 = -X[1]
        phi2 = 1.0
        b = 1.0""",
        description=f"Duffing-Holmes: L = {k3} |x1|^3, theta = [p1, p2, q cos(omega t)]")


#: The forced Duffing-Holmes oscillator (Holmes 1979).
DUFFING_HOLMES = register_family(PlantFamily(
    "duffing_holmes", 2,
    parameters=(Parameter("p1", -1.0), Parameter("p2", 0.25), Parameter("q", 0.3),
                Parameter("omega", 1.0, "rad/s", positive=True)),
    body="""
        x1 = X[0]
        f = -p1 * x1 - p2 * X[1] - x1 * x1 * x1 + q * cos(omega * t)
        g = 1.0""",
    theta=_duffing_theta, reference_amplitude=1.0, bounds=duffing_holmes_bounds,
    description="forced Duffing-Holmes oscillator (chaotic)",
    source="Holmes (1979), Chang and Yan [5]", form="as is; chaotic, the forcing in f"))


def duffing_holmes(*, p1: float = -1.0, p2: float = 0.25, q: float = 0.3,
                   omega: float = 1.0, name: str = "plant") -> ControlAffinePlant:
    """The forced Duffing-Holmes oscillator, chaotic for the default values.

    Holmes, "A nonlinear oscillator with a strange attractor", *Phil. Trans.
    R. Soc. A* 292 (1979) 419-448; with an input as in Chang and Yan [5] of
    the paper::

        x'' = -p1 x - p2 x' - x^3 + q cos(omega t) + u

    (dimensionless; the magneto-elastic beam of Moon and Holmes in units of
    its first mode).  ``f = -p1 x1 - p2 x2 - x1^3 + q cos(omega t)``,
    ``g = 1``.  The forcing makes f time-varying.

    Parameters
    ----------
    p1, p2 : float, optional
        Linear stiffness (negative: the two-well potential) and damping,
        finite (dimensionless); defaults -1 and 0.25.
    q, omega : float, optional
        Forcing amplitude (finite, dimensionless) and frequency (> 0, rad per
        unit of the scaled time); defaults 0.3 and 1.
    name : str, optional
        Block name, default ``'plant'``.

    Returns
    -------
    ControlAffinePlant
        Order 2; inputs ``u``, ``d``; outputs ``x[0]``, ``x[1]``.

    Raises
    ------
    ValueError
        If ``p1``, ``p2`` or ``q`` is not finite, ``omega`` not a finite
        number > 0, or ``name`` is not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.duffing_holmes_bounds : Its bounds, the cubic known.
    adaptive_hinf.plants.DUFFING_HOLMES : Its family.
    adaptive_hinf.gallery.duffing_holmes_task : A tracking task on it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> float(ah.duffing_holmes().f([1.0, 0.0], 0.0))   # 1 - 1 + 0.3
    0.3
    """
    values = {"p1": check_finite(p1, "p1"), "p2": check_finite(p2, "p2"),
              "q": check_finite(q, "q"), "omega": check_positive(omega, "omega")}
    return _family_plant(DUFFING_HOLMES, name, **values)


# Magnetic levitation --------------------------------------------------------

#: The inductance coefficient (H) of the default levitated ball as a law.
MAGNETIC_LEVITATION_COEFFICIENT = TimeLaw("0.01 * (1.0 - 0.1 * (1.0 - exp(-t / 5.0)))",
                                          "0.01 H falling by 10% as the coil warms (H)")


def magnetic_levitation_coefficient(t: float) -> float:
    """Inductance coefficient ``L0(t)`` (H) of the default levitated ball: 0.01 H
    falling by 10% as the coil warms, ``L0(t) = 0.01 (1 - 0.1 (1 - e^{-t/5}))``.

    The function of
    :data:`~adaptive_hinf.plants.MAGNETIC_LEVITATION_COEFFICIENT` (its
    attribute ``law``).

    Parameters
    ----------
    t : float or array_like
        Time [s], finite.

    Returns
    -------
    float or numpy.ndarray
        ``L0(t)`` [H], in (0.009, 0.01] for t >= 0: a float for a number, an
        array of the shape of ``t`` for an array.

    Raises
    ------
    ValueError
        If ``t`` is not a finite real number or array of them.

    See Also
    --------
    adaptive_hinf.magnetic_levitation : The plant whose default coefficient it is.
    adaptive_hinf.magnetic_levitation_bounds : Its ``inductance_min`` (0.009 H) bounds it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> L0 = ah.magnetic_levitation_coefficient
    >>> L0(0.0), round(L0(100.0), 6)
    (0.01, 0.009)
    """
    return MAGNETIC_LEVITATION_COEFFICIENT(_check_time(t))


magnetic_levitation_coefficient.law = MAGNETIC_LEVITATION_COEFFICIENT  # type: ignore[attr-defined]


def _ball_at_coil(t: float, X) -> str:
    return (f"the ball touches the coil face (gap y = -x1 = {-float(X[0])!r} m <= 0) at "
            f"t = {float(t)!r} s: the model holds for gaps y > 0")


def _levitation_theta(values: dict, t: float) -> np.ndarray:
    km = values["friction"] / values["mass"]
    if values["compensation"] > 0.0:
        L0 = value_at(values["inductance"], t)
        return np.array([values["gravity"] * (L0 / values["compensation"] - 1.0), -km])
    return np.array([-km])


def _negate(X, t):
    return -X


def _levitation_current(mass, gravity, length, compensation, u, X):
    """The coil current for the input u of (1) (``compensation`` 0: ``u = i^2``)."""
    if compensation == 0.0:
        i2 = u
    else:
        if X is None:
            raise ValueError("X is needed for the current of a gravity-compensated input")
        i2 = u + 2.0 * mass * gravity * (length - X[0]) ** 2 / (compensation * length)
    if np.any(i2 < 0):
        raise ValueError(f"u = {u} asks for i^2 = {i2} < 0: no current exists for it "
                         "(a magnet only pulls)")
    return np.sqrt(i2)


def magnetic_levitation_bounds(*, mass: float = 0.1, length: float = 0.05,
                               inductance_min: float = 0.009, gravity: float = 9.81,
                               compensation: float | None = 0.01) -> UncertaintyBounds:
    """Bounds for :func:`~adaptive_hinf.magnetic_levitation` (with the same
    ``compensation``): the friction unknown, the inductance coefficient
    ``L0(t)`` known only by its smallest value.

    Compensated input (``compensation = Lc``):
    ``f = gravity (L0(t)/Lc - 1) - (k/m) x2``, so with
    ``theta(t) = [gravity (L0(t)/Lc - 1), -k/m]``::

        L(X) = 0,   phi(X) = [1, x2]

    Raw input ``u = i^2`` (``compensation=None``): ``f = -gravity - (k/m) x2``,
    ``theta = -k/m``::

        L(X) = gravity,   phi(X) = [x2]

    In both cases ``g(X, t) = L0(t) a / (2 m (a - x1)^2)``, so::

        b(X) = inductance_min a / (2 m (a - x1)^2)   (gaps y = -x1 > 0)

    b(X) decreases as the ball moves away from the coil: over elevations
    ``x1`` in ``[x_low, x_high]`` it falls by ``((a - x_high)/(a - x_low))^2``
    from its largest to its smallest value.  It does not vanish for any gap:
    the current-driven model's input gain is largest at the coil face.  (In
    the voltage-driven third-order model, not built here, the voltage enters
    the third derivative of y with a gain proportional to the current, which
    vanishes with it.)

    Parameters
    ----------
    mass : float, optional
        Ball mass m [kg], > 0; default 0.1.
    length : float, optional
        Length scale a of the inductance [m], > 0; default 0.05.
    inductance_min : float, optional
        Smallest value of the coefficient ``L0(t)`` [H], > 0; default 0.009
        (the final value of
        :func:`~adaptive_hinf.magnetic_levitation_coefficient`).
    gravity : float, optional
        Gravitational acceleration [m/s^2], > 0; default 9.81.
    compensation : float or None, optional
        Lc [H], > 0, the nominal coefficient of the plant's gravity
        compensation (give the plant's); default 0.01.  None: the raw input
        ``u = i^2``.

    Returns
    -------
    UncertaintyBounds
        ``p = 2`` with compensation, ``p = 1`` without; ``b`` in m/(s^2 A^2)
        (0 for ``x1 >= a``, outside the model's domain).

    Raises
    ------
    ValueError
        If ``mass``, ``length``, ``inductance_min`` or ``gravity`` is not a
        finite number > 0, or ``compensation`` is neither None nor a finite
        number > 0.

    See Also
    --------
    adaptive_hinf.magnetic_levitation : The plant these bounds describe.
    adaptive_hinf.gallery.magnetic_levitation_task : A task that closes the loop with them.
    adaptive_hinf.bounds.audit : Checks the bounds against the plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> bd = ah.magnetic_levitation_bounds()
    >>> round(bd.b([-0.05, 0.0]), 6), bd.phi([-0.05, 0.1])   # 0.009*0.05/(0.2*0.01)
    (0.225, array([1. , 0.1]))
    """
    m = check_positive(mass, "mass")
    a = check_positive(length, "length")
    L0 = check_positive(inductance_min, "inductance_min")
    grav = check_positive(gravity, "gravity")
    comp = compensation is not None
    if comp:
        check_positive(compensation, "compensation")
    ca = L0 * a / (2.0 * m)

    regressor = ("L = 0.0\nphi0 = 1.0\nphi1 = X[1]" if comp
                 else f"L = {grav!r}\nphi0 = X[1]")
    return template_bounds("magnetic_levitation", 2 if comp else 1, f"""
        den = {a!r} - X[0]
        b = {ca!r} / (den * den) if den > 0 else 0.0
        {regressor}""", description=
                   f"magnetic levitation: m = {m} kg, a = {a} m, L0 >= {L0} H, "
                   + (f"gravity compensated with Lc = {compensation} H" if comp
                      else "input i^2"))


#: The magnetic levitation of a steel ball, current as input (Khalil, Ex. 1.18).
MAGNETIC_LEVITATION = register_family(PlantFamily(
    "magnetic_levitation", 2,
    parameters=(Parameter("mass", 0.1, "kg", positive=True),
                Parameter("friction", 0.001, "N s/m", positive=True, allow_zero=True),
                Parameter("length", 0.05, "m", positive=True),
                Parameter("inductance", MAGNETIC_LEVITATION_COEFFICIENT, "H", positive=True,
                          range=(0.009, math.inf)),
                Parameter("gravity", 9.81, "m/s^2", positive=True),
                Parameter("compensation", 0.01, "H", positive=True, allow_zero=True,
                          description="Lc of the gravity compensation, 0 for none")),
    body="""
        x1 = X[0]
        den = length - x1
        f = (gravity * (inductance / compensation - 1.0) - friction / mass * X[1]
             if compensation > 0.0 else -gravity - friction / mass * X[1])
        g = inductance * (length / (2.0 * mass)) / (den * den)""",
    theta=_levitation_theta, stops=(("not X[0] < 0.0", _ball_at_coil),),
    state_units=("m", "m/s"), input_unit="A^2", reference_amplitude=0.005,
    bounds=magnetic_levitation_bounds,
    description="magnetic levitation, current input (elevation coordinates)",
    source="Yang and Tateishi [29], Khalil Ex. 1.18 and 12.8",
    form="elevation ``-y``, input ``i^2`` about the holding current; ``L0(t)`` drifts"))


def magnetic_levitation(*, mass: float = 0.1, friction: float = 0.001,
                        length: float = 0.05,
                        inductance: Callable[[float], float] | float =
                        magnetic_levitation_coefficient,
                        gravity: float = 9.81, compensation: float | None = 0.01,
                        name: str = "plant") -> TransformedPlant:
    """A steel ball levitated under an electromagnet, the current as input.

    The model of Yang and Tateishi [29] of the paper and Khalil, *Nonlinear
    Systems* (3rd ed.), Exercise 1.18 (values of its Exercise 12.8): with
    ``y >= 0`` the gap between the coil face and the ball (m, downwards) and
    ``i`` the coil current (A), the coil inductance
    ``L(y) = L1 + L0 a/(a + y)`` gives the force ``-L0 a i^2/(2 (a + y)^2)``::

        m y'' = -k y' + m gravity - L0(t) a i^2 / (2 (a + y)^2)

    **To the form (1).**  The force is affine in ``i^2``, not in ``i``, and
    pulls upwards, against the sign (1) needs for ``g > 0``.  Take the
    ball's elevation above the coil face as the output and the squared
    current as the input::

        x1 = -y (m, <= 0),  x2 = -y' (m/s),  u = i^2 (A^2)

    then ``x1'' = -y''`` is (1) with::

        f(X)    = -gravity - (k/m) x2
        g(X, t) = L0(t) a / (2 m (a - x1)^2)   > 0

    and the physical current is ``i = sqrt(u)``, which exists only while
    ``u >= 0``.  The gain g falls as the ball moves away from the coil (by
    the factor ``(a/(a + y))^2``) and is largest, ``L0/(2 m a)``, at the
    coil face; the model holds for gaps ``y > 0`` (a state with ``x1 >= 0``
    stops a simulation with a :class:`SimulationError`).
    The coil's resistance does not enter: a current-driven coil (an inner
    current loop) is assumed; the coil's warming enters through ``L0(t)``.

    **Gravity compensation** (``compensation = Lc``, the default).  The
    controllers of Theorems 1 and 2 are symmetric in u, while a magnet only
    pulls (``u = i^2 >= 0``).  With a nominal coefficient ``Lc`` the input is
    taken relative to the squared current that holds the ball for
    ``L0 = Lc``, ``i_g^2(x1) = 2 m gravity (a - x1)^2 / (Lc a)``::

        u = i^2 - i_g^2(x1),   f(X, t) = gravity (L0(t)/Lc - 1) - (k/m) x2

    (g unchanged), so that u is a small correction about the holding
    current and ``i = sqrt(u + i_g^2(x1))`` exists while
    ``u >= -i_g^2(x1)``.  :meth:`TransformedPlant.physical_input` refuses a
    u for which no current exists.

    Parameters
    ----------
    mass : float, optional
        m (kg), > 0; default 0.1.
    friction : float, optional
        Viscous coefficient k (N s/m), >= 0; default 0.001.
    length : float, optional
        a (m), the length scale of the inductance, > 0; default 0.05.
    inductance : TimeLaw, callable or float, optional
        ``L0(t)`` (H), > 0; default :func:`magnetic_levitation_coefficient`.
    gravity : float, optional
        Gravitational acceleration (m/s^2), > 0; default 9.81.
    compensation : float or None, optional
        Lc (H), the nominal coefficient of the gravity compensation, > 0;
        default 0.01.  None: the raw input ``u = i^2``.
    name : str, optional
        Block name, default ``'plant'``.

    Returns
    -------
    TransformedPlant
        Order 2; inputs ``u`` (A^2), ``d`` (m/s^2); outputs ``x[0]``
        (elevation, m), ``x[1]`` (m/s); :meth:`~TransformedPlant.to_physical`
        gives ``[y, y']``, :meth:`~TransformedPlant.physical_input` the
        current.

    Raises
    ------
    ValueError
        If ``mass``, ``length`` or ``gravity`` is not a finite number > 0;
        ``compensation`` is neither None nor a finite number > 0;
        ``friction`` is not a finite number >= 0; ``inductance`` is neither a
        finite number > 0, a :class:`~adaptive_hinf.TimeLaw` nor a callable;
        or ``name`` is not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.magnetic_levitation_bounds : Its bounds (give the same ``compensation``).
    adaptive_hinf.magnetic_levitation_coefficient : Its default ``L0(t)``.
    adaptive_hinf.TransformedPlant : The class of the block, with the physical maps.
    adaptive_hinf.gallery.magnetic_levitation_task : A tracking task on it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> plant = ah.magnetic_levitation(inductance=0.01, compensation=None)
    >>> round(float(plant.g([-0.05, 0.0], 0.0)), 6)   # 0.01 * 0.05 / (0.2 * 0.1^2)
    0.25
    >>> plant.to_physical([-0.05, 0.1])                 # gap y, y'
    array([ 0.05, -0.1 ])
    >>> round(float(plant.physical_input(39.24)), 3)   # i = sqrt(u), A
    6.264
    >>> held = ah.magnetic_levitation(inductance=0.01)   # compensated: u = 0 holds it
    >>> round(float(held.physical_input(0.0, [-0.05, 0.0])), 3)
    6.264
    """
    m = check_positive(mass, "mass")
    a = check_positive(length, "length")
    grav = check_positive(gravity, "gravity")
    Lc = 0.0 if compensation is None else check_positive(compensation, "compensation")
    check_name(name)
    values = MAGNETIC_LEVITATION.values(mass=m, friction=friction, length=a,
                                        inductance=inductance, gravity=grav,
                                        compensation=Lc)
    return TransformedPlant._from_family(
        MAGNETIC_LEVITATION, values, name=name, _to_phys=_negate, _from_phys=_negate,
        physical_states=["y (m)", "y' (m/s)"],
        _phys_input=functools.partial(_levitation_current, m, grav, a, Lc),
        physical_input_name="i (A)")


# Flexible-joint arm ---------------------------------------------------------

def flexible_joint(*, link_inertia: float = 0.01, link_moment: float = 0.05,
                   arm_length: float = 0.3, payload_mass: float = 0.1,
                   payload_swing: float = 0.02, payload_frequency: float = 0.5,
                   stiffness: float = 1.0, motor_inertia: float = 0.01,
                   gravity: float = 9.81, name: str = "plant") -> TransformedPlant:
    """Single-link arm with an elastic joint and a payload that changes.

    Spong, "Modeling and control of elastic joint robots", *ASME J. Dyn. Syst.
    Meas. Control* 109 (1987) 310-319: with ``q1`` the link angle, ``q2`` the
    motor angle (rad), ``tau`` the motor torque (N m)::

        I(t) q1'' + N(t) sin q1 + k (q1 - q2) = 0
        J q2''    - k (q1 - q2)              = tau

    The payload ``M(t) = M0 + dM sin(w t)`` (kg) at the tip (``arm_length``
    l) enters, as the paper's cart-pendulum masses do, the constant-mass
    equations: ``I(t) = I_link + M(t) l^2``, ``N(t) = (m_l l_c + M(t) l)
    gravity``.  Write ``a = N/I``, ``c = k/I`` (and ``a'``, ``a''``, ``c'``,
    ``c''`` their time derivatives, known in closed form).

    **To the form (1)** (fourth order).  The torque reaches the link through
    the spring only, so take the link angle and its first three derivatives
    as the states::

        z1 = q1,  z2 = q1',  z3 = q1'' = -a sin q1 - c (q1 - q2),
        z4 = q1''' = -a' sin q1 - a cos q1 q1' - c' (q1 - q2) - c (q1' - q2')

    Differentiating z4 once more and replacing ``q2'' = (tau + k (q1 - q2))/J``
    gives ``z4' = f(Z, t) + g(t) tau`` with ``g = c/J = k/(I J) > 0`` and,
    eliminating ``D = q1 - q2 = -(z3 + a sin z1)/c`` and
    ``D' = q1' - q2' = -(z4 + a' sin z1 + a cos z1 z2 + c' D)/c``,
    ``f = phi(Z)^T theta(t)`` with::

        phi(Z) = [sin z1, cos z1 z2, sin z1 z2^2, cos z1 z3, z3, z4]
        theta  = [-a'' + a c''/c + 2 a' c'/c - 2 a c'^2/c^2 - a k/J,
                  -2 a' + 2 a c'/c,   a,   -a,
                  c''/c - 2 c'^2/c^2 - k/J - c,   2 c'/c]

    (the plant's ``theta(t)``, :func:`flexible_joint_theta`).  The map is a
    diffeomorphism for every t (``c > 0``): :meth:`~TransformedPlant.to_physical`
    gives ``[q1, q1', q2, q2']``, :meth:`~TransformedPlant.from_physical`
    the inverse.

    Parameters
    ----------
    link_inertia : float, optional
        I_link (kg m^2) about the joint, > 0; default 0.01.
    link_moment : float, optional
        ``m_l l_c`` (kg m), the link's mass times its centre of mass
        distance, >= 0; default 0.05.
    arm_length : float, optional
        l (m), the payload's distance from the joint, > 0; default 0.3.
    payload_mass, payload_swing, payload_frequency : float, optional
        M0 (kg, >= 0), dM (kg, ``0 <= dM <= M0``) and w (rad/s, >= 0) of
        ``M(t)``; defaults 0.1, 0.02, 0.5.
    stiffness : float, optional
        Joint stiffness k (N m/rad), > 0; default 1.
    motor_inertia : float, optional
        J (kg m^2), > 0; default 0.01.
    gravity : float, optional
        Gravitational acceleration (m/s^2), > 0; default 9.81.
    name : str, optional
        Block name, default ``'plant'``.

    Returns
    -------
    TransformedPlant
        Order 4; inputs ``u`` (the torque, N m), ``d`` (rad/s^4); outputs
        ``x[0]`` .. ``x[3]`` (q1 and its derivatives up to the third, rad,
        rad/s, rad/s^2, rad/s^3).

    Raises
    ------
    ValueError
        If ``link_inertia``, ``arm_length``, ``stiffness``,
        ``motor_inertia`` or ``gravity`` is not a finite number > 0;
        ``link_moment``, ``payload_mass``, ``payload_swing`` or
        ``payload_frequency`` is not a finite number >= 0;
        ``payload_swing > payload_mass``; or ``name`` is not a non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.flexible_joint_bounds : Its bounds, the payload known by its range.
    adaptive_hinf.flexible_joint_theta : Its ``theta(t)``.
    adaptive_hinf.TransformedPlant : The class of the block, with the physical maps.
    adaptive_hinf.gallery.flexible_joint_task : A tracking task on it.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> arm = ah.flexible_joint(payload_swing=0.0)
    >>> q = np.array([0.3, 0.1, 0.2, -0.1])             # q1, q1', q2, q2'
    >>> np.allclose(arm.to_physical(arm.from_physical(q)), q)
    True
    >>> round(float(arm.g(np.zeros(4), 0.0)), 2)        # k / (I J)
    5263.16
    """
    theta = flexible_joint_theta(
        link_inertia=link_inertia, link_moment=link_moment, arm_length=arm_length,
        payload_mass=payload_mass, payload_swing=payload_swing,
        payload_frequency=payload_frequency, stiffness=stiffness,
        motor_inertia=motor_inertia, gravity=gravity)
    check_name(name)
    values = FLEXIBLE_JOINT.values(**dict(zip(_FLEX_PARAMETERS, theta._p, strict=True)))
    return TransformedPlant._from_family(
        FLEXIBLE_JOINT, values, name=name,
        _to_phys=functools.partial(_flexible_to_physical, theta),
        _from_phys=functools.partial(_flexible_from_physical, theta),
        physical_states=["q1 (rad)", "q1' (rad/s)", "q2 (rad)", "q2' (rad/s)"],
        _phys_input=None, physical_input_name="tau (N m)")


def _flexible_to_physical(theta, Z, t):
    a, a1, _, c, c1, _ = theta.coefficients(t)
    s, co = np.sin(Z[0]), np.cos(Z[0])
    D = -(Z[2] + a * s) / c
    D1 = -(Z[3] + a1 * s + a * co * Z[1] + c1 * D) / c
    return np.array([Z[0], Z[1], Z[0] - D, Z[1] - D1])


def _flexible_from_physical(theta, q, t):
    a, a1, _, c, c1, _ = theta.coefficients(t)
    s, co = np.sin(q[0]), np.cos(q[0])
    D, D1 = q[0] - q[2], q[1] - q[3]
    return np.array([q[0], q[1], -a * s - c * D, -a1 * s - a * co * q[1] - c1 * D - c * D1])


_FLEX_PARAMETERS = ("link_inertia", "link_moment", "arm_length", "payload_mass",
                    "payload_swing", "payload_frequency", "stiffness", "motor_inertia",
                    "gravity")


def _flexible_theta(values: dict, t: float) -> np.ndarray:
    """theta(t) - theta_0: the deviation from the arm with its mean payload, what
    :func:`~adaptive_hinf.flexible_joint_bounds` leaves to the adaptation."""
    p = [values[k] for k in _FLEX_PARAMETERS]
    nominal = list(p)
    nominal[4] = nominal[5] = 0.0
    return _FlexibleJointTheta(*p)(t) - _FlexibleJointTheta(*nominal)(0.0)


# a, a', a'', c, c', c'' of the payload's law, and theta from them: written once,
# for the plant's template and for theta(t) and the change of coordinates
_FLEX_COEFFICIENTS = """
        sw = sin(payload_frequency * t)
        cw = cos(payload_frequency * t)
        M = payload_mass + payload_swing * sw
        M1 = payload_swing * payload_frequency * cw
        M2 = -payload_swing * payload_frequency * payload_frequency * sw
        In = link_inertia + M * arm_length * arm_length
        I1 = M1 * arm_length * arm_length
        I2 = M2 * arm_length * arm_length
        N = (link_moment + M * arm_length) * gravity
        N1 = M1 * arm_length * gravity
        N2 = M2 * arm_length * gravity
        a = N / In
        a1 = N1 / In - N * I1 / In ** 2
        a2 = (N2 / In - 2.0 * N1 * I1 / In ** 2 - N * I2 / In ** 2
              + 2.0 * N * I1 ** 2 / In ** 3)
        c = stiffness / In
        c1 = -stiffness * I1 / In ** 2
        c2 = -stiffness * I2 / In ** 2 + 2.0 * stiffness * I1 ** 2 / In ** 3
"""
_FLEX_THETA = """
        th0 = (-a2 + a * c2 / c + 2.0 * a1 * c1 / c - 2.0 * a * c1 * c1 / (c * c)
               - a * stiffness / motor_inertia)
        th1 = -2.0 * a1 + 2.0 * a * c1 / c
        th2 = a
        th3 = -a
        th4 = c2 / c - 2.0 * c1 * c1 / (c * c) - stiffness / motor_inertia - c
        th5 = 2.0 * c1 / c
"""


def flexible_joint_bounds(*, link_inertia: float = 0.01, link_moment: float = 0.05,
                          arm_length: float = 0.3, payload_mass: float = 0.1,
                          payload_max: float = 0.12, stiffness: float = 1.0,
                          motor_inertia: float = 0.01, gravity: float = 9.81
                          ) -> UncertaintyBounds:
    """Bounds for :func:`~adaptive_hinf.flexible_joint`: the arm known, the
    payload only by its nominal value and its largest value.

    In the coordinates ``Z = [q1, q1', q1'', q1''']`` the plant is
    ``f = phi(Z)^T theta(t)`` with the regressor and ``theta(t)`` given in
    :func:`~adaptive_hinf.flexible_joint`.  Split ``theta(t) = theta_0 +
    (theta(t) - theta_0)`` with ``theta_0`` the value for the constant
    nominal payload ``payload_mass``; then
    ``|f| <= |phi^T theta_0| + ||phi|| ||theta(t) - theta_0||``::

        L(Z)   = |phi(Z)^T theta_0|,
        phi(Z) = [sin z1, cos z1 z2, sin z1 z2^2, cos z1 z3, z3, z4],
        b(Z)   = k / (I_max J),   I_max = I_link + payload_max l^2

    and the adaptation estimates ``alpha >= ||theta(t) - theta_0||``, small
    when the payload varies little (the whole ``||theta(t)||`` is over 4000 for
    the defaults).  The arm's arguments are those of
    :func:`~adaptive_hinf.flexible_joint` (give the plant's).

    Parameters
    ----------
    link_inertia : float, optional
        I_link [kg m^2] about the joint, > 0; default 0.01.
    link_moment : float, optional
        ``m_l l_c`` [kg m], >= 0; default 0.05.
    arm_length : float, optional
        l [m], the payload's distance from the joint, > 0; default 0.3.
    payload_mass : float, optional
        Nominal payload M0 [kg] (``theta_0``), >= 0; default 0.1.
    payload_max : float, optional
        Largest payload [kg] (``b(Z)``), >= ``payload_mass``; default 0.12.
    stiffness : float, optional
        Joint stiffness k [N m/rad], > 0; default 1.0.
    motor_inertia : float, optional
        J [kg m^2], > 0; default 0.01.
    gravity : float, optional
        Gravitational acceleration [m/s^2], > 0; default 9.81.

    Returns
    -------
    UncertaintyBounds
        ``p = 6``; ``L`` in rad/s^4, ``b`` in rad/(s^4 N m).

    Raises
    ------
    ValueError
        If ``payload_mass`` or ``payload_max`` is not a finite number >= 0,
        ``payload_max < payload_mass``, or an argument of the arm is refused
        by :func:`~adaptive_hinf.flexible_joint_theta` (``link_inertia``,
        ``arm_length``, ``stiffness``, ``motor_inertia`` or ``gravity`` not a
        finite number > 0, ``link_moment`` not >= 0).

    See Also
    --------
    adaptive_hinf.flexible_joint : The plant these bounds describe.
    adaptive_hinf.flexible_joint_theta : Its ``theta(t)``, which gives ``theta_0``.
    adaptive_hinf.gallery.flexible_joint_task : A task that closes the loop with them.
    adaptive_hinf.bounds.audit : Checks the bounds against the plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> bd = ah.flexible_joint_bounds()
    >>> round(bd.b([0.0, 0.0, 0.0, 0.0]), 1)         # 1 / ((0.01 + 0.12 * 0.09) 0.01)
    4807.7
    """
    M0 = check_positive(payload_mass, "payload_mass", allow_zero=True)
    Mx = check_positive(payload_max, "payload_max", allow_zero=True)
    if Mx < M0:
        raise ValueError(f"payload_max must be >= payload_mass, got {payload_max!r} < "
                         f"{payload_mass!r}")
    th0 = flexible_joint_theta(link_inertia=link_inertia, link_moment=link_moment,
                               arm_length=arm_length, payload_mass=M0, payload_swing=0.0,
                               payload_frequency=0.0, stiffness=stiffness,
                               motor_inertia=motor_inertia, gravity=gravity)(0.0)
    I_max = float(link_inertia) + Mx * float(arm_length) ** 2
    b0 = float(stiffness) / (I_max * float(motor_inertia))
    t0, t1, t2, t3, t4, t5 = (float(v) for v in th0)
    return template_bounds("flexible_joint", 6, f"""
        z2 = X[1]
        z3 = X[2]
        z4 = X[3]
        s = sin(X[0])
        c = cos(X[0])
        phi0 = s
        phi1 = c * z2
        phi2 = s * z2 * z2
        phi3 = c * z3
        phi4 = z3
        phi5 = z4
        L = fabs({t0!r} * phi0 + {t1!r} * phi1 + {t2!r} * phi2 + {t3!r} * phi3
                 + {t4!r} * z3 + {t5!r} * z4)
        b = {b0!r}""",
        description=f"flexible joint: nominal payload {M0} kg, at most {Mx} kg")


#: The single-link arm with an elastic joint (Spong 1987), in the coordinates of (1).
FLEXIBLE_JOINT = register_family(PlantFamily(
    "flexible_joint", 4,
    parameters=(Parameter("link_inertia", 0.01, "kg m^2", positive=True),
                Parameter("link_moment", 0.05, "kg m", positive=True, allow_zero=True),
                Parameter("arm_length", 0.3, "m", positive=True),
                Parameter("payload_mass", 0.1, "kg", positive=True, allow_zero=True),
                Parameter("payload_swing", 0.02, "kg", positive=True, allow_zero=True),
                Parameter("payload_frequency", 0.5, "rad/s", positive=True,
                          allow_zero=True),
                Parameter("stiffness", 1.0, "N m/rad", positive=True),
                Parameter("motor_inertia", 0.01, "kg m^2", positive=True),
                Parameter("gravity", 9.81, "m/s^2", positive=True)),
    body=_FLEX_COEFFICIENTS + _FLEX_THETA + """
        z2 = X[1]
        z3 = X[2]
        s = sin(X[0])
        cz = cos(X[0])
        f = (th0 * s + th1 * cz * z2 + th2 * s * z2 * z2 + th3 * cz * z3 + th4 * z3
             + th5 * X[3])
        g = c / motor_inertia""",
    theta=_flexible_theta, state_units=("rad", "rad/s", "rad/s^2", "rad/s^3"),
    input_unit="N m", reference_amplitude=0.5, bounds=flexible_joint_bounds,
    description="single-link arm with an elastic joint and a changing payload",
    source="Spong (1987)",
    form="n = 4 in the link angle and its first three derivatives; "
         ":meth:`to_physical <adaptive_hinf.TransformedPlant.to_physical>`, "
         ":meth:`from_physical <adaptive_hinf.TransformedPlant.from_physical>` "
         "(:class:`~adaptive_hinf.TransformedPlant`)"))


class _FlexibleJointTheta:
    """theta(t) of :func:`flexible_joint` (callable), with the coefficients."""

    def __init__(self, I0, mlc, arm, M0, dM, w, k, J, grav):
        self._p = (I0, mlc, arm, M0, dM, w, k, J, grav)

    def coefficients(self, t):
        """``(a, a', a'', c, c', c'')`` at t (arrays for an array of times)."""
        if isinstance(t, float):
            return _FLEX_COEFFICIENT_FN(t, *self._p)
        values = [_FLEX_COEFFICIENT_FN(float(tk), *self._p)
                  for tk in np.asarray(t, dtype=float).ravel()]
        return tuple(np.array(v).reshape(np.shape(t)) for v in zip(*values, strict=True))

    def __call__(self, t):
        t = _check_time(t)
        if not isinstance(t, float):
            return np.array([self(float(tk)) for tk in np.atleast_1d(t)]).reshape(
                np.shape(t) + (6,))
        return np.array(_FLEX_THETA_FN(t, *self._p))


_FLEX_COEFFICIENT_FN = ScalarFunction(
    "flexible_joint_coefficients", ("t", *_FLEX_PARAMETERS), ("a", "a1", "a2", "c", "c1", "c2"),
    _FLEX_COEFFICIENTS)
_FLEX_THETA_FN = ScalarFunction(
    "flexible_joint_theta", ("t", *_FLEX_PARAMETERS),
    ("th0", "th1", "th2", "th3", "th4", "th5"), _FLEX_COEFFICIENTS + _FLEX_THETA)


def flexible_joint_theta(*, link_inertia: float = 0.01, link_moment: float = 0.05,
                         arm_length: float = 0.3, payload_mass: float = 0.1,
                         payload_swing: float = 0.02, payload_frequency: float = 0.5,
                         stiffness: float = 1.0, motor_inertia: float = 0.01,
                         gravity: float = 9.81) -> _FlexibleJointTheta:
    """``theta(t)`` (6 values) of :func:`flexible_joint` with the same
    arguments: ``f(Z, t) = phi(Z)^T theta(t)``.

    The returned callable also has ``.coefficients(t) -> (a, a', a'', c, c',
    c'')``.

    Parameters
    ----------
    link_inertia : float, optional
        I_link [kg m^2] about the joint, > 0; default 0.01.
    link_moment : float, optional
        ``m_l l_c`` [kg m], >= 0; default 0.05.
    arm_length : float, optional
        l [m], the payload's distance from the joint, > 0; default 0.3.
    payload_mass, payload_swing, payload_frequency : float, optional
        M0 [kg] (>= 0), dM [kg] (``0 <= dM <= M0``) and w [rad/s] (>= 0) of
        ``M(t) = M0 + dM sin(w t)``; defaults 0.1, 0.02, 0.5.
    stiffness : float, optional
        Joint stiffness k [N m/rad], > 0; default 1.0.
    motor_inertia : float, optional
        J [kg m^2], > 0; default 0.01.
    gravity : float, optional
        Gravitational acceleration [m/s^2], > 0; default 9.81.

    Returns
    -------
    callable
        ``theta(t) -> numpy.ndarray``: the 6 values at a time t [s] (shape
        (6,)), or at an array of times (shape ``t.shape + (6,)``); units
        1/s^4 for the first, then 1/s^3, 1/s^2, 1/s^2, 1/s^2, 1/s.  Its
        method ``coefficients(t)`` gives ``(a, a', a'', c, c', c'')``.

    Raises
    ------
    ValueError
        If ``link_inertia``, ``arm_length``, ``stiffness``,
        ``motor_inertia`` or ``gravity`` is not a finite number > 0;
        ``link_moment``, ``payload_mass``, ``payload_swing`` or
        ``payload_frequency`` is not a finite number >= 0; or
        ``payload_swing > payload_mass``.  The callable raises ValueError for
        a t that is not finite.

    See Also
    --------
    adaptive_hinf.flexible_joint : The plant it is the parameter of.
    adaptive_hinf.flexible_joint_bounds : Bounds that split it about the nominal payload.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> th = ah.flexible_joint_theta(payload_swing=0.0)
    >>> th(0.0).round(2)     # a = 0.08 * 9.81 / 0.019, c = 1 / 0.019, k/J = 100
    array([-4130.53,    -0.  ,    41.31,   -41.31,  -152.63,    -0.  ])
    """
    I0 = check_positive(link_inertia, "link_inertia")
    mlc = check_positive(link_moment, "link_moment", allow_zero=True)
    arm = check_positive(arm_length, "arm_length")
    M0 = check_positive(payload_mass, "payload_mass", allow_zero=True)
    dM = check_positive(payload_swing, "payload_swing", allow_zero=True)
    if dM > M0:
        raise ValueError(f"payload_swing must be <= payload_mass (a mass stays >= 0), "
                         f"got {payload_swing!r} > {payload_mass!r}")
    w = check_positive(payload_frequency, "payload_frequency", allow_zero=True)
    k = check_positive(stiffness, "stiffness")
    J = check_positive(motor_inertia, "motor_inertia")
    grav = check_positive(gravity, "gravity")
    return _FlexibleJointTheta(I0, mlc, arm, M0, dM, w, k, J, grav)


# Chaotic gyro ---------------------------------------------------------------

def chaotic_gyro(*, alpha2: TimeLaw | Callable[[float], float] | float = 100.0,
                 beta: TimeLaw | Callable[[float], float] | float = 1.0,
                 c1: TimeLaw | Callable[[float], float] | float = 0.5,
                 c2: TimeLaw | Callable[[float], float] | float = 0.05,
                 forcing: TimeLaw | Callable[[float], float] | float = 35.5,
                 frequency: float = 2.0, name: str = "plant") -> ControlAffinePlant:
    """Symmetric gyro with linear-plus-cubic damping, chaotic for the defaults.

    Chen, "Chaos and chaos synchronization of a symmetric gyro with
    linear-plus-cubic damping", *J. Sound Vib.* 255 (2002) 719-740, as used
    by Yau [27] of the paper: with ``x1 = theta`` the nutation angle (rad),
    ``x2`` its rate (rad/s)::

        x1'' + alpha2 (1 - cos x1)^2 / sin^3 x1 - beta sin x1 + c1 x2 + c2 x2^3
            = F sin(w t) + u

    (time and the torques scaled by the gyro's inertia, so ``u`` is in
    rad/s^2).  ``(1 - cos x)^2 / sin^3 x = tan(x/2) / (2 cos^2(x/2))``, the form
    evaluated here (no 0/0 at x = 0); it is singular at ``x1 = +-pi``.
    ``f = -alpha2 h(x1) + beta sin x1 - c1 x2 - c2 x2^3 + F sin(w t)``,
    ``g = 1``.

    Parameters
    ----------
    alpha2, beta, c1, c2, forcing : TimeLaw, callable or float, optional
        The coefficients (constants, laws or functions of t; time and
        torques scaled by the inertia, so in 1/s^2, 1/s^2, 1/s, s/rad^2 and
        rad/s^2); defaults 100, 1, 0.5, 0.05 and F = 35.5 (chaotic).
    frequency : float, optional
        w (rad/s), default 2.
    name : str, optional
        Block name, default ``'plant'``.

    Returns
    -------
    ControlAffinePlant
        Order 2; inputs ``u``, ``d``; outputs ``x[0]`` (rad), ``x[1]`` (rad/s).
        A state with ``|x1| >= pi`` stops a simulation with
        :class:`~adaptive_hinf.SimulationError`.

    Raises
    ------
    ValueError
        If ``frequency`` is not a finite number > 0; ``alpha2``, ``beta``, ``c1``,
        ``c2`` or ``forcing`` is neither a finite number, a
        :class:`~adaptive_hinf.TimeLaw` nor a callable; or ``name`` is not a
        non-empty string free of ``'.'``.

    See Also
    --------
    adaptive_hinf.chaotic_gyro_bounds : Its bounds, the nominal coefficients known.
    adaptive_hinf.gyro_h : The singular term of its model.
    adaptive_hinf.plants.GYRO : Its family.
    adaptive_hinf.gallery.chaotic_gyro_task : A tracking task on it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> gyro = ah.chaotic_gyro()
    >>> round(float(gyro.f([0.5, 0.0], 0.0)), 4)   # -100 h(0.5) + sin(0.5)
    -13.1201
    """
    check_name(name)
    return GYRO.plant(name=name, alpha2=alpha2, beta=beta, c1=c1, c2=c2, forcing=forcing,
                      frequency=check_positive(frequency, "frequency"))


def _gyro_beyond_pi(t: float, X) -> str:
    return (f"the gyro's angle x1 = {float(X[0])!r} rad at t = {float(t)!r} s is at or "
            "beyond +-pi, where its model is singular")


#: The nominal coefficients of the gyro (Chen 2002), which its bounds take as known.
_GYRO_NOMINAL = {"alpha2": 100.0, "beta": 1.0, "c1": 0.5, "c2": 0.05}


def _gyro_theta(values: dict, t: float) -> np.ndarray:
    """The deviations of the coefficients from their nominal values, signed as
    in :func:`~adaptive_hinf.chaotic_gyro_bounds`."""
    d = {k: value_at(values[k], t) - v for k, v in _GYRO_NOMINAL.items()}
    return np.array([-d["alpha2"], d["beta"], -d["c1"], -d["c2"]])


def chaotic_gyro_bounds(*, alpha2: float = 100.0, beta: float = 1.0, c1: float = 0.5,
                        c2: float = 0.05, forcing_max: float = 35.5) -> UncertaintyBounds:
    """Bounds for :func:`~adaptive_hinf.chaotic_gyro`: nominal coefficients
    known, their deviations and the forcing's phase unknown.

    With ``h(x1) = (1 - cos x1)^2/sin^3 x1`` and the nominal coefficients
    (``alpha2, beta, c1, c2``), ``f = f_0(X) + F(t) sin(w t) + phi(X)^T theta(t)``
    where ``f_0 = -alpha2 h + beta sin x1 - c1 x2 - c2 x2^3`` and
    ``theta(t) = [-(alpha2(t) - alpha2), beta(t) - beta, -(c1(t) - c1),
    -(c2(t) - c2)]``; with ``|F(t)| <= forcing_max``::

        L(X) = |f_0(X)| + forcing_max,   phi(X) = [h(x1), sin x1, x2, x2^3],
        b(X) = 1

    Valid for ``|x1| < pi`` (h is singular at ``+-pi``; there ``L`` is ``inf``).

    Parameters
    ----------
    alpha2, beta, c1, c2 : float, optional
        Nominal coefficients of the model (finite; time scaled by the gyro's
        inertia, so in 1/s^2, 1/s^2, 1/s and s/rad^2); defaults 100.0, 1.0,
        0.5 and 0.05, the plant's.
    forcing_max : float, optional
        Bound on the forcing amplitude ``|F(t)|`` [rad/s^2], >= 0; default
        35.5.

    Returns
    -------
    UncertaintyBounds
        ``p = 4`` (``theta`` the deviations from the nominal coefficients,
        the plant's ``theta``); ``L`` in rad/s^2.

    Raises
    ------
    ValueError
        If ``alpha2``, ``beta``, ``c1`` or ``c2`` is not finite, or
        ``forcing_max`` not a finite number >= 0.

    See Also
    --------
    adaptive_hinf.chaotic_gyro : The plant these bounds describe.
    adaptive_hinf.gyro_h : The singular term ``h(x1)`` of the regressor.
    adaptive_hinf.gallery.chaotic_gyro_task : A task that closes the loop with them.
    adaptive_hinf.bounds.audit : Checks the bounds against the plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> bd = ah.chaotic_gyro_bounds()
    >>> round(bd.L([0.0, 0.0]), 2)                   # the forcing alone
    35.5
    """
    a2, be, k1, k2 = (check_finite(v, nm) for v, nm in
                      ((alpha2, "alpha2"), (beta, "beta"), (c1, "c1"), (c2, "c2")))
    Fm = check_positive(forcing_max, "forcing_max", allow_zero=True)

    # h(x1) as gyro_h computes it, inf at and beyond +-pi
    return template_bounds("chaotic_gyro", 4, f"""
        x1 = X[0]
        x2 = X[1]
        ch = cos(0.5 * x1)
        h = 0.5 * tan(0.5 * x1) / (ch * ch) if fabs(x1) < pi else inf
        s = sin(x1)
        x23 = x2 * x2 * x2
        L = fabs({-a2!r} * h + {be!r} * s - {k1!r} * x2 - {k2!r} * x23) + {Fm!r}
        phi0 = h
        phi1 = s
        phi2 = x2
        phi3 = x23
        b = 1.0""",
        description=f"chaotic gyro: nominal alpha2 = {a2}, beta = {be}, c1 = {k1}, "
                    f"c2 = {k2}, |F| <= {Fm}")


#: The symmetric gyro with linear-plus-cubic damping (Chen 2002).
GYRO = register_family(PlantFamily(
    "chaotic_gyro", 2,
    parameters=(Parameter("alpha2", 100.0), Parameter("beta", 1.0), Parameter("c1", 0.5),
                Parameter("c2", 0.05), Parameter("forcing", 35.5, "rad/s^2"),
                Parameter("frequency", 2.0, "rad/s", positive=True)),
    body="""
        x1 = X[0]
        x2 = X[1]
        ch = cos(0.5 * x1)
        h = 0.5 * tan(0.5 * x1) / (ch * ch)
        f = (-alpha2 * h + beta * sin(x1) - c1 * x2 - c2 * x2 * x2 * x2
             + forcing * sin(frequency * t))
        g = 1.0""",
    theta=_gyro_theta, stops=(("not fabs(X[0]) < pi", _gyro_beyond_pi),),
    state_units=("rad", "rad/s"), input_unit="rad/s^2", reference_amplitude=3.66,
    bounds=chaotic_gyro_bounds,
    description="symmetric gyro with linear-plus-cubic damping (chaotic)",
    source="Chen (2002), Yau [27]", form="as is; chaotic"))


def gyro_h(x: float) -> float:
    """``(1 - cos x)^2 / sin^3 x = tan(x/2) / (2 cos^2(x/2))`` of
    :func:`~adaptive_hinf.chaotic_gyro`, for ``|x| < pi``.

    Parameters
    ----------
    x : float
        Angle [rad], finite, in ``(-pi, pi)``.

    Returns
    -------
    float
        ``h(x)`` (dimensionless); odd in x, 0 at 0, unbounded as ``|x| -> pi``.

    Raises
    ------
    ValueError
        If ``x`` is not a finite real number or not in ``(-pi, pi)``.

    See Also
    --------
    adaptive_hinf.chaotic_gyro : The plant whose model reads it.
    adaptive_hinf.chaotic_gyro_bounds : Its regressor's first component.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> round(ah.plants.gyro_h(1.0), 6)            # (1 - cos 1)^2 / sin^3 1
    0.354672
    """
    x = check_finite(x, "x")
    if not abs(x) < math.pi:
        raise ValueError(f"x must be in (-pi, pi), got {x!r}")
    ch = math.cos(0.5 * x)
    return 0.5 * math.tan(0.5 * x) / (ch * ch)


__all__ += ["TransformedPlant", "mass_spring_damper", "mass_spring_damper_load",
            "van_der_pol", "van_der_pol_mu", "duffing_holmes", "magnetic_levitation",
            "magnetic_levitation_coefficient", "flexible_joint", "flexible_joint_theta",
            "flexible_joint_bounds", "cart_pendulum_bounds", "genesio_tesi_bounds",
            "mass_spring_damper_bounds", "van_der_pol_bounds", "duffing_holmes_bounds",
            "magnetic_levitation_bounds", "chaotic_gyro_bounds",
            "chaotic_gyro", "gyro_h", "MASS_SPRING_DAMPER", "MASS_SPRING_DAMPER_LOAD",
            "VAN_DER_POL", "VAN_DER_POL_MU", "DUFFING_HOLMES", "MAGNETIC_LEVITATION",
            "MAGNETIC_LEVITATION_COEFFICIENT", "FLEXIBLE_JOINT", "GYRO"]
