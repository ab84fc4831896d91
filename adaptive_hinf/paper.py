"""The paper's scenarios (Section 4), fully configured.

* :func:`cart_pendulum_scenario`: Theorem 1 on the cart-pendulum (Sect. 4.1,
  Figs. 1-2), Case 1 ``d = 2 sin 5t`` or Case 2 ``d = 2 e^{-0.5t} sin 5t``,
  attenuation ``rho = 1`` or ``0.3`` with ``r = rho^2``.
* :func:`genesio_tesi_scenario`: Theorem 2 synchronising two Genesio-Tesi
  systems (Sect. 4.2, Figs. 3-5).

Choices the paper leaves open, made here: the cart gain ``K = [2, 2]`` (printed
"[22]"), ``m_max = 1.1`` kg (the largest cart mass), ``alpha_hat(0) = 0``, a
20 s horizon for the cart and 60 s for Genesio-Tesi; the Genesio-Tesi P is
designed from ``A^T P + P A = -I`` because the printed one is not symmetric.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from ._checks import as_real_array, check_finite, check_positive
from .adaptation import adaptation_law
from .closed_loop import closed_loop
from .closed_loop import initial_state as initial_state_of
from .controllers import (
    Smoothing,
    adaptive_controller,
    hinf_controller,
)
from .design import (
    check_lyapunov_inequality,
    check_riccati_inequality,
    closed_loop_matrix,
    companion,
    hurwitz_gain,
    solve_lyapunov,
    solve_riccati_inequality,
)
from .models import TimeLaw, sinusoid_law
from .plants import (
    PAPER_CART_MASS,
    PAPER_POLE_MASS,
    ControlAffinePlant,
    cart_pendulum,
    cart_pendulum_bounds,
    genesio_tesi,
    genesio_tesi_bounds,
)
from .references import genesio_tesi_drive, sinusoid_reference
from .scenario import Scenario, ScenarioTable, scenario_factory
from .signals import sinusoid_disturbance

__all__ = ["cart_pendulum_scenario", "genesio_tesi_scenario", "SCENARIOS", "scenario",
           "theorem_theta", "cart_masses", "CART_P", "GENESIO_TESI_PRINTED_P"]

#: P printed in Sect. 4.1 for both attenuation levels.
CART_P = np.array([[20.0, 2.0], [2.0, 6.0]])
#: P printed in Sect. 4.2, exactly as printed (it is not symmetric).
GENESIO_TESI_PRINTED_P = np.array([[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [10.0, 0.0, 5.0]])


def _check_rho(rho, what: str = "rho") -> float:
    rho = check_positive(rho, what)
    r = rho * rho
    if not (0 < r < np.inf and 0 < 1.0 / r < np.inf):
        raise ValueError(f"{what} = {rho!r} is out of range: r = {what}^2 = {r!r} under- or "
                         "overflows")
    return rho


def _plain_vector(value, n: int, what: str) -> tuple:
    """``value`` as a tuple of n finite floats, checked (naming ``what``)."""
    if isinstance(value, (str, bytes, dict)) or value is None:
        raise ValueError(f"{what} must be {n} finite numbers, got {value!r}")
    arr = as_real_array(value, what)
    if arr.shape != (n,):
        raise ValueError(f"{what} must hold {n} values, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite, got {arr}")
    return tuple(float(v) for v in arr)


def _gain(n: int, poles, K, default: np.ndarray) -> np.ndarray:
    """K from ``poles`` or ``K`` (at most one), Hurwitz-tested."""
    if poles is not None and K is not None:
        raise ValueError("give poles or K, not both")
    if poles is not None:
        if isinstance(poles, (str, bytes)) or not hasattr(poles, "__len__"):
            raise ValueError(f"poles must be {n} numbers, got {poles!r}")
        return hurwitz_gain(n, poles)
    if K is not None:
        Kv = np.asarray(_plain_vector(K, n, "K"))
        eig = np.linalg.eigvals(closed_loop_matrix(Kv))
        if np.max(eig.real) >= 0:
            raise ValueError(f"K = {Kv} fails the Hurwitz test: A = Lambda - B K^T has "
                             f"eigenvalues {np.round(eig, 6)}")
        return Kv
    return default.copy()


def cart_masses(mean: float = 1.0, amplitude: float = 0.1, frequency: float = 2.0,
                pole_mass_scale: float = 1.0) -> tuple[TimeLaw, TimeLaw]:
    """The cart-pendulum's masses as laws of time.

    ``m_c(t) = mean + amplitude sin(frequency t)`` and ``m_p(t)`` =
    ``pole_mass_scale`` times the profile of Sect. 4.1 (kg); the defaults are
    the paper's (:data:`adaptive_hinf.plants.PAPER_CART_MASS`,
    :data:`adaptive_hinf.plants.PAPER_POLE_MASS`).  The values are not
    checked here (:func:`cart_pendulum_scenario` checks them).

    Parameters
    ----------
    mean : float, optional
        Mean cart mass (kg), default 1.
    amplitude : float, optional
        Amplitude of the cart mass's variation (kg), default 0.1.
    frequency : float, optional
        Its angular frequency (rad/s), default 2.
    pole_mass_scale : float, optional
        Factor on the paper's pole-mass profile, default 1.

    Returns
    -------
    cart_mass, pole_mass : adaptive_hinf.TimeLaw
        ``m_c(t)`` and ``m_p(t)`` (kg), callables of t (s).

    See Also
    --------
    adaptive_hinf.cart_pendulum : the plant that takes these laws.
    adaptive_hinf.paper.cart_pendulum_scenario : the scenario built with them.
    adaptive_hinf.paper.theorem_theta : ``eta(t)`` made from them.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> mc, mp = ah.paper.cart_masses(amplitude=0.2)
    >>> round(mc(3.141592653589793 / 4), 6), round(mp(0.0), 6)
    (1.2, 0.25)
    """
    cart = TimeLaw(PAPER_CART_MASS.expression, PAPER_CART_MASS.description,
                   mean=mean, amplitude=amplitude, frequency=frequency)
    pole = TimeLaw(PAPER_POLE_MASS.expression, PAPER_POLE_MASS.description,
                   scale=pole_mass_scale)
    return cart, pole


def theorem_theta(plant: ControlAffinePlant) -> Callable[[float], np.ndarray] | None:
    """theta(t) of the theorems for a plant of the toolbox.

    The plant's ``theta`` attribute, which its family
    (:class:`adaptive_hinf.PlantFamily`) makes from its parameter values (the
    cart's ``eta(t) = m_p(t)/(m_c(t) + m_p(t))``, Sect. 4.1; Genesio-Tesi's
    ``[a(t), b(t), c(t)]``, Sect. 4.2).  Scenarios keep it as
    ``design['theta']``, where :func:`adaptive_hinf.certificates.check` finds
    the true alpha of the plant they were built with.

    Parameters
    ----------
    plant : adaptive_hinf.ControlAffinePlant
        A plant block, e.g. from :func:`adaptive_hinf.cart_pendulum`.

    Returns
    -------
    callable or None
        ``theta(t) -> numpy.ndarray`` (t in s); None for a plant given as
        plain ``f``, ``g``.

    See Also
    --------
    adaptive_hinf.certificates.check : uses it for the true alpha.
    adaptive_hinf.paper.cart_masses : the laws the cart's theta is made from.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> theta = ah.paper.theorem_theta(ah.cart_pendulum(cart_mass=1.0, pole_mass=0.25))
    >>> theta(3.0)
    array([0.2])
    """
    return getattr(plant, "theta", None)


def _cart_physical(*, cart_mass_mean: float, cart_mass_amplitude: float,
                   cart_mass_frequency: float, pole_mass_scale: float,
                   disturbance_amplitude: float, disturbance_frequency: float,
                   initial_state: ArrayLike) -> dict:
    """The physical keywords of :func:`cart_pendulum_scenario`, checked; each
    reaches the loop only as a coefficient of a block or the plant's
    initial state (its ``loop_constants``)."""
    mc0 = check_positive(cart_mass_mean, "cart_mass_mean")
    mca = check_finite(cart_mass_amplitude, "cart_mass_amplitude")
    mcw = check_positive(cart_mass_frequency, "cart_mass_frequency", allow_zero=True)
    if abs(mca) >= mc0:
        raise ValueError(f"cart_mass_amplitude = {mca!r} must be smaller than "
                         f"cart_mass_mean = {mc0!r}: the cart mass "
                         "m_c(t) = mean + amplitude sin(frequency t) would reach 0")
    mps = check_positive(pole_mass_scale, "pole_mass_scale", allow_zero=True)
    dA = check_finite(disturbance_amplitude, "disturbance_amplitude")
    dw = check_positive(disturbance_frequency, "disturbance_frequency")
    x0 = _plain_vector(initial_state, 2, "initial_state")
    if not abs(x0[0]) < np.pi / 2:
        raise ValueError(f"initial_state: the angle x1(0) = {x0[0]!r} must satisfy "
                         "|x1(0)| < pi/2 (the model (26) and b(X) need cos x1 > 0)")
    return {"cart_mass_mean": mc0, "cart_mass_amplitude": mca, "cart_mass_frequency": mcw,
            "pole_mass_scale": mps, "disturbance_amplitude": dA,
            "disturbance_frequency": dw, "initial_state": x0}


@scenario_factory(loop_constants=_cart_physical)
def cart_pendulum_scenario(case: int = 1, rho: float = 1.0, *, r: float | None = None,
                           gamma: float = 0.5, smoothing: Smoothing = Smoothing(),
                           poles: ArrayLike | None = None,
                           K: ArrayLike | None = None,
                           P: str | np.ndarray = "paper", m_max: float = 1.1,
                           cart_mass_mean: float = 1.0, cart_mass_amplitude: float = 0.1,
                           cart_mass_frequency: float = 2.0, pole_mass_scale: float = 1.0,
                           disturbance_amplitude: float = 2.0,
                           disturbance_frequency: float = 5.0,
                           initial_state: ArrayLike = (0.05, 0.0)) -> Scenario:
    """Theorem 1 on the cart-pendulum of Section 4.1.

    Plant (26) with ``l = 0.3`` m, ``g = 9.8`` m/s^2 and the time-varying
    masses of Sect. 4.1; reference ``yr = 0.12 sin(pi t/3)``; ``K = [2, 2]``,
    ``Q = 2 I``, ``P = [[20, 2], [2, 6]]``, ``r = rho^2``, ``gamma = 0.5``,
    ``delta_i = 0.5``, ``sigma_i = 0.1``; ``X(0) = [0.05, 0]``,
    ``alpha_hat(0) = 0``; T = 20 s.  Every keyword after ``rho`` changes one
    design value or one physical quantity from the paper's (the defaults);
    studies (:mod:`adaptive_hinf.sweep`) vary them by name.

    Parameters
    ----------
    case : {1, 2}
        1: ``d = 2 sin 5t`` (bounded); 2: ``d = 2 e^{-0.5t} sin 5t`` (bounded
        and square integrable).
    rho : float
        Attenuation level (the paper shows 1 and 0.3).
    r : float, optional
        H-infinity gain of (8); default ``rho^2`` (the paper's choice).
    gamma : float, optional
        Adaptation gain of (10), default 0.5.
    smoothing : Smoothing, optional
        The smoothing terms ``delta_i max(e^{-sigma_i t}, smoothing_floor)``
        (:class:`~adaptive_hinf.Smoothing`); default ``Smoothing()``: the
        paper's ``delta_i = 0.5``, ``sigma_i = 0.1``, and the floor 1e-3, which
        acts only after 69 s, beyond the paper's horizon (``strict=True``: the
        paper's law exactly, no floor).  Its fields may also be given by name
        (``delta1=0.3``, ``strict=True``), as studies vary them.
    poles, K : optional
        The eigenvalues of ``A = Lambda - B K^T`` (K by pole placement) or K
        itself; default ``K = [2, 2]`` (poles ``-1 +- 1j``).  A K for which A is
        not Hurwitz is refused.
    P : {'paper', 'riccati'} or array_like, optional
        ``'paper'`` (default): the printed ``[[20, 2], [2, 6]]``;
        ``'riccati'``: the smallest P solving (6)
        (:func:`adaptive_hinf.design.solve_riccati_inequality`); or a 2 x 2
        matrix.  A P for which (6) fails is refused with the reason.
    m_max : float, optional
        The bound on the cart mass in ``b(X)`` (kg), default 1.1.
    cart_mass_mean, cart_mass_amplitude, cart_mass_frequency : float, optional
        ``m_c(t) = mean + amplitude sin(frequency t)`` (kg, kg, rad/s);
        default the paper's ``1 + 0.1 sin 2t``.
    pole_mass_scale : float, optional
        ``m_p(t)`` is this factor times the paper's profile
        (:func:`adaptive_hinf.paper_pole_mass`); default 1.
    disturbance_amplitude, disturbance_frequency : float, optional
        ``d = amplitude sin(frequency t)`` (times ``e^{-0.5t}`` in case 2);
        default 2 and 5 rad/s.
    initial_state : sequence of 2 floats, optional
        ``X(0) = [x1(0), x2(0)]`` (rad, rad/s), ``|x1(0)| < pi/2``; default
        ``[0.05, 0]``.

    Returns
    -------
    Scenario
        Named ``'cart_pendulum_case<case>_rho<rho>'``, T = 20 s, error
        component 0; its ``recipe`` rebuilds it (:meth:`~adaptive_hinf.scenario.Scenario.rebuild`).

    Raises
    ------
    ValueError
        Naming the quantity: ``case`` not 1 or 2; ``rho``, ``r``, ``gamma``,
        ``delta_i``, ``m_max``, ``cart_mass_mean`` or
        ``disturbance_frequency`` not > 0 (``sigma_i``,
        ``cart_mass_frequency``, ``pole_mass_scale`` not >= 0,
        ``smoothing_floor`` not in [0, 1]); both ``poles`` and ``K``, or a K
        for which A is not Hurwitz; ``|cart_mass_amplitude| >=
        cart_mass_mean``; ``|x1(0)| >= pi/2``; a P that is not 2 x 2 or for
        which (6) fails.

    See Also
    --------
    adaptive_hinf.paper.scenario : the paper's four cart-pendulum cases by name.
    adaptive_hinf.paper.genesio_tesi_scenario : Theorem 2, Sect. 4.2.
    adaptive_hinf.hinf_controller : the controller of Theorem 1.
    adaptive_hinf.sweep.grid : studies over these keywords.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(case=1, rho=0.3)
    >>> s.name, s.design["r"]
    ('cart_pendulum_case1_rho0.3', 0.09)
    >>> ah.paper.cart_pendulum_scenario(gamma=2.0, cart_mass_amplitude=0.2).design["gamma"]
    2.0
    """
    if case not in (1, 2) or isinstance(case, bool):
        raise ValueError(f"case must be 1 or 2, got {case!r}")
    case = int(case)
    rho = _check_rho(rho)
    r_given = r
    r = rho * rho if r is None else check_positive(r, "r")
    if not 0 < 1.0 / r < np.inf:
        raise ValueError(f"r = {r_given!r} is out of range: 1/r overflows")
    gamma = check_positive(gamma, "gamma")
    K = _gain(2, poles, K, np.array([2.0, 2.0]))
    m_max = check_positive(m_max, "m_max")
    mc0, mca, mcw, mps, dA, dw, x0 = _cart_physical(
        cart_mass_mean=cart_mass_mean, cart_mass_amplitude=cart_mass_amplitude,
        cart_mass_frequency=cart_mass_frequency, pole_mass_scale=pole_mass_scale,
        disturbance_amplitude=disturbance_amplitude,
        disturbance_frequency=disturbance_frequency, initial_state=initial_state).values()
    Q = 2.0 * np.eye(2)
    A = closed_loop_matrix(K)
    _, B = companion(2)
    if isinstance(P, str) and P == "paper":
        Pm = CART_P
    elif isinstance(P, str) and P == "riccati":
        Pm = solve_riccati_inequality(A, B, Q, rho, r)
    elif isinstance(P, str):
        raise ValueError(f"P must be 'paper', 'riccati' or a 2 x 2 matrix, got {P!r}")
    else:
        Pm = as_real_array(P, "P")
        if Pm.shape != (2, 2) or not np.all(np.isfinite(Pm)):
            raise ValueError(f"P must be a finite 2 x 2 matrix, got shape {Pm.shape}")
    check = check_riccati_inequality(Pm, A, B, Q, rho, r)
    if not check.holds:
        which = "the paper's P" if isinstance(P, str) and P == "paper" else "P"
        raise ValueError(f"{which} does not satisfy (6) for rho = {rho:g}, "
                         f"r = {r:g}, K = {K}: {check.reason}")
    cart_mass, pole_mass = cart_masses(mc0, mca, mcw, mps)
    bounds = cart_pendulum_bounds(length=0.3, gravity=9.8, m_max=m_max)
    blocks = {
        "plant": cart_pendulum(length=0.3, gravity=9.8, cart_mass=cart_mass,
                               pole_mass=pole_mass),
        "reference": sinusoid_reference(0.12, np.pi / 3.0, 2),
        "disturbance": sinusoid_disturbance(dA, dw, decay=0.0 if case == 1 else 0.5),
        "controller": hinf_controller(bounds, K, Pm, r=r, smoothing=smoothing),
        "adaptation": adaptation_law(gamma),
    }
    system = closed_loop(**blocks)
    x0_full = initial_state_of(system, {"plant": list(x0), "adaptation": 0.0})
    dist = (f"{dA:g} sin {dw:g}t" if case == 1 else f"{dA:g} exp(-0.5 t) sin {dw:g}t")
    return Scenario(
        name=f"cart_pendulum_case{case}_rho{rho:g}", system=system, initial_state=x0_full,
        T=20.0, error_components=(0,), blocks=blocks,
        design={"K": K, "P": Pm, "Q": Q, "rho": rho, "r": r, "gamma": gamma,
                **smoothing.design_entries(), "smoothing": smoothing,
                "bounds": bounds, "check": check, "theta": theorem_theta(blocks["plant"])},
        description=f"cart-pendulum, Theorem 1, case {case} (d = {dist}), rho = {rho:g}")


#: theta(t) = mean + amplitude sin(frequency t + phase) of Sect. 4.2, by component.
_GT_THETA = {"theta_mean": (0.0, 2.0, 1.2), "theta_amplitude": (6.0, 2.0, 1.0),
             "theta_frequency": (1.0, 1.0, 1.0), "theta_phase": (0.0, np.pi / 2, np.pi)}


def _gt_physical(*, theta_mean: ArrayLike, theta_amplitude: ArrayLike,
                 theta_frequency: ArrayLike, theta_phase: ArrayLike,
                 disturbance_amplitude: float, disturbance_frequency: float,
                 initial_state: ArrayLike, drive_initial_state: ArrayLike) -> dict:
    """The physical keywords of :func:`genesio_tesi_scenario`, checked; each
    reaches the loop only as a coefficient of a block or an initial state
    (its ``loop_constants``)."""
    out: dict = {nm: _plain_vector(v, 3, nm) for nm, v in (
        ("theta_mean", theta_mean), ("theta_amplitude", theta_amplitude),
        ("theta_frequency", theta_frequency), ("theta_phase", theta_phase))}
    if any(w < 0 for w in out["theta_frequency"]):
        raise ValueError(f"theta_frequency must be >= 0, got {out['theta_frequency']}")
    out["disturbance_amplitude"] = check_finite(disturbance_amplitude, "disturbance_amplitude")
    out["disturbance_frequency"] = check_positive(disturbance_frequency,
                                                  "disturbance_frequency")
    out["initial_state"] = _plain_vector(initial_state, 3, "initial_state")
    out["drive_initial_state"] = _plain_vector(drive_initial_state, 3, "drive_initial_state")
    return out


@scenario_factory(loop_constants=_gt_physical)
def genesio_tesi_scenario(P: str | np.ndarray = "lyapunov", validate: bool = True, *,
                          gamma: float = 0.2,
                          smoothing: Smoothing = Smoothing(delta1=2.0, delta2=2.0),
                          poles: ArrayLike | None = None, K: ArrayLike | None = None,
                          W: ArrayLike | None = None,
                          theta_mean: ArrayLike = (0.0, 2.0, 1.2),
                          theta_amplitude: ArrayLike = (6.0, 2.0, 1.0),
                          theta_frequency: ArrayLike = (1.0, 1.0, 1.0),
                          theta_phase: ArrayLike = (0.0, np.pi / 2, np.pi),
                          disturbance_amplitude: float = 0.5,
                          disturbance_frequency: float = 2.0,
                          initial_state: ArrayLike = (-2.0, 2.0, -2.0),
                          drive_initial_state: ArrayLike = (0.0, -1.0, 1.0)) -> Scenario:
    """Theorem 2 synchronising Genesio-Tesi systems, Section 4.2.

    Drive (28) with ``a = 6, b = 2.92, c = 1.2`` from ``[0, -1, 1]``; response
    (29) with ``theta(t) = [6 sin t, 2(1 + cos t), 1.2 - sin t]`` and
    ``d = 0.5 sin 2t`` from ``[-2, 2, -2]``; ``K = [2, 2, 2]``,
    ``delta_i = 2``, ``sigma_i = 0.1``, ``gamma_a = 0.2``,
    ``alpha_hat_a(0) = 0``; T = 60 s.  The keywords after ``validate`` change
    one design value or one physical quantity from the paper's (the
    defaults); studies (:mod:`adaptive_hinf.sweep`) vary them by name.

    Parameters
    ----------
    P : {'lyapunov', 'paper'} or array_like
        ``'lyapunov'`` (default): P solves ``A^T P + P A = -W``.
        ``'paper'``: the matrix printed in Sect. 4.2, which is not symmetric.
        Or any 3 x 3 matrix.
    validate : bool, optional
        Default True: refuse (``ValueError`` naming the failed check) a P for which
        ``P = P^T > 0, A^T P + P A < 0`` fails.  With ``False`` the scenario
        is built anyway, with a warning, so that its behaviour can be shown.
    gamma : float, optional
        Adaptation gain ``gamma_a`` of (20), default 0.2.
    smoothing : Smoothing, optional
        The smoothing terms (:class:`~adaptive_hinf.Smoothing`); default
        ``Smoothing(delta1=2.0, delta2=2.0)``: the paper's ``delta_i = 2``,
        ``sigma_i = 0.1``, the floor 1e-3 (``strict=True``: the paper's law
        exactly).  Its fields may also be given by name (``delta1=1.0``).
    poles, K : optional
        Eigenvalues of ``A = Lambda - B K^T`` or K itself; default
        ``K = [2, 2, 2]``.  A K for which A is not Hurwitz is refused.
    W : array_like, optional
        Weight of ``A^T P + P A = -W`` for ``P = 'lyapunov'``; default I.
    theta_mean, theta_amplitude, theta_frequency, theta_phase : sequences of 3 floats
        ``theta_i(t) = mean_i + amplitude_i sin(frequency_i t + phase_i)``
        for ``theta = [a, b, c]``; the defaults ``(0, 2, 1.2)``,
        ``(6, 2, 1)``, ``(1, 1, 1)`` rad/s, ``(0, pi/2, pi)`` are the paper's
        ``[6 sin t, 2(1 + cos t), 1.2 - sin t]``.
    disturbance_amplitude, disturbance_frequency : float, optional
        ``d = amplitude sin(frequency t)``, default 0.5 and 2 rad/s.
    initial_state, drive_initial_state : sequences of 3 floats, optional
        The response's ``y(0)`` (default ``[-2, 2, -2]``) and the drive's
        ``x(0)`` (default ``[0, -1, 1]``).

    Returns
    -------
    Scenario
        Named ``'genesio_tesi'`` (``P = 'lyapunov'``), ``'genesio_tesi_paper_P'``
        or ``'genesio_tesi_given_P'``; T = 60 s, error components (0, 1, 2).

    Raises
    ------
    ValueError
        Naming the quantity: a design value out of range (as
        :func:`cart_pendulum_scenario`); ``theta_*`` not 3 finite values or a
        negative ``theta_frequency``; a P or W that is not 3 x 3, or W with a
        P other than ``'lyapunov'``; a P failing the Theorem 2 check while
        ``validate`` is True.

    Warns
    -----
    UserWarning
        With ``validate=False``, when P fails the Theorem 2 check.

    See Also
    --------
    adaptive_hinf.paper.scenario : the paper's two Genesio-Tesi scenarios by name.
    adaptive_hinf.paper.cart_pendulum_scenario : Theorem 1, Sect. 4.1.
    adaptive_hinf.adaptive_controller : the controller of Theorem 2.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.paper.genesio_tesi_scenario().design["check"].holds
    True
    >>> ah.paper.genesio_tesi_scenario(theta_amplitude=(9, 2, 1)).name
    'genesio_tesi'
    """
    gamma = check_positive(gamma, "gamma")
    if not isinstance(validate, (bool, np.bool_)):
        raise ValueError(f"validate must be True or False, got {validate!r}")
    K = _gain(3, poles, K, np.array([2.0, 2.0, 2.0]))
    theta = _gt_physical(theta_mean=theta_mean, theta_amplitude=theta_amplitude,
                         theta_frequency=theta_frequency, theta_phase=theta_phase,
                         disturbance_amplitude=disturbance_amplitude,
                         disturbance_frequency=disturbance_frequency,
                         initial_state=initial_state, drive_initial_state=drive_initial_state)
    dA, dw = theta.pop("disturbance_amplitude"), theta.pop("disturbance_frequency")
    y0, xd0 = theta.pop("initial_state"), theta.pop("drive_initial_state")
    A = closed_loop_matrix(K)
    if isinstance(P, str):
        if P == "lyapunov":
            if W is None:
                Wm = np.eye(3)
            else:
                Wm = as_real_array(W, "W")
                if Wm.shape != (3, 3) or not np.all(np.isfinite(Wm)):
                    raise ValueError(f"W must be a finite 3 x 3 matrix, got shape {Wm.shape}")
            Pm, label = solve_lyapunov(A, Wm), "lyapunov"
        elif P == "paper":
            Pm, label = GENESIO_TESI_PRINTED_P.copy(), "paper"
        else:
            raise ValueError(f"P must be 'lyapunov', 'paper' or a 3 x 3 matrix, got {P!r}")
    else:
        Pm, label = as_real_array(P, "P"), "given"
        if Pm.shape != (3, 3) or not np.all(np.isfinite(Pm)):
            raise ValueError(f"P must be a finite 3 x 3 matrix, got shape {Pm.shape}")
    if W is not None and label != "lyapunov":
        raise ValueError("W is the weight of P = 'lyapunov'; give W only with it")
    check = check_lyapunov_inequality(Pm, A)
    if not check.holds:
        msg = f"P ({label}) fails the Theorem 2 check {check.inequality}: {check.reason}"
        if validate:
            raise ValueError(msg + "; pass validate=False to build the scenario anyway")
        warnings.warn(msg + "; Theorem 2 gives no guarantee for this loop",
                      stacklevel=2)
    # theta_i(t) = mean_i + amplitude_i sin(frequency_i t + phase_i), written as laws
    # (the paper's 6 sin t, 2 (1 + cos t), 1.2 - sin t in their closed forms)
    laws = [sinusoid_law(*v) for v in zip(theta["theta_mean"], theta["theta_amplitude"],
                                          theta["theta_frequency"], theta["theta_phase"],
                                          strict=True)]
    plant = genesio_tesi(a=laws[0], b=laws[1], c=laws[2])
    bounds = genesio_tesi_bounds()
    blocks = {
        "plant": plant,
        "reference": genesio_tesi_drive(a=6.0, b=2.92, c=1.2),
        "disturbance": sinusoid_disturbance(dA, dw),
        "controller": adaptive_controller(bounds, K, Pm, smoothing=smoothing, validate=False),
        "adaptation": adaptation_law(gamma),
    }
    system = closed_loop(**blocks)
    x0 = initial_state_of(system, {"plant": list(y0), "reference": list(xd0),
                                   "adaptation": 0.0})
    name = {"lyapunov": "genesio_tesi", "paper": "genesio_tesi_paper_P"}.get(
        label, "genesio_tesi_given_P")
    return Scenario(
        name=name, system=system, initial_state=x0, T=60.0,
        error_components=(0, 1, 2), blocks=blocks,
        design={"K": K, "P": Pm,
                "W": Wm if label == "lyapunov" else None,
                "gamma": gamma, **smoothing.design_entries(), "smoothing": smoothing,
                "bounds": bounds, "check": check, "theta": theorem_theta(blocks["plant"])},
        description=f"Genesio-Tesi synchronisation, Theorem 2, P = {label}")


def _gt_paper() -> Scenario:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return genesio_tesi_scenario(P="paper", validate=False)


#: The six scenarios of the reproduction, by name: ``SCENARIOS[name]()``
#: builds one (as :func:`scenario` does).
SCENARIOS = ScenarioTable({
    "cart_pendulum_case1_rho1": functools.partial(cart_pendulum_scenario, 1, 1.0),
    "cart_pendulum_case1_rho0.3": functools.partial(cart_pendulum_scenario, 1, 0.3),
    "cart_pendulum_case2_rho1": functools.partial(cart_pendulum_scenario, 2, 1.0),
    "cart_pendulum_case2_rho0.3": functools.partial(cart_pendulum_scenario, 2, 0.3),
    "genesio_tesi": functools.partial(genesio_tesi_scenario, "lyapunov"),
    "genesio_tesi_paper_P": _gt_paper,
}, calls={"genesio_tesi_paper_P": "genesio_tesi_scenario('paper', validate=False)"})


def scenario(name: str) -> Scenario:
    """Build one of :data:`SCENARIOS` by name.

    The paper-P Genesio-Tesi scenario is built without its warning (its P
    fails the Theorem 2 check, as the paper prints it).

    Parameters
    ----------
    name : str
        One of ``list(SCENARIOS)``: ``'cart_pendulum_case1_rho1'``,
        ``'cart_pendulum_case1_rho0.3'``, ``'cart_pendulum_case2_rho1'``,
        ``'cart_pendulum_case2_rho0.3'``, ``'genesio_tesi'``,
        ``'genesio_tesi_paper_P'``.

    Returns
    -------
    Scenario
        A new scenario, with the paper's values.

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`SCENARIOS`.

    See Also
    --------
    adaptive_hinf.paper.cart_pendulum_scenario : the cart-pendulum's factory.
    adaptive_hinf.paper.genesio_tesi_scenario : the Genesio-Tesi factory.
    adaptive_hinf.gallery.scenario : the same for the gallery's tasks.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.paper.scenario("genesio_tesi").T
    60.0
    """
    if not isinstance(name, str) or name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose from {list(SCENARIOS)}")
    return SCENARIOS[name]()
