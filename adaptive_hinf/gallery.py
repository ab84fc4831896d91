"""The plant library closed with Theorems 1 and 2: ready tasks.

The paper says (Sects. 1 and 4) that a mass-spring-damper, van der Pol's
oscillator, the Duffing-Holmes system, a magnetic levitation system, a
single-link flexible-joint arm and chaotic gyros fit the model (1) and that
its controllers apply to them.  Each function of this module builds one such
task as a :class:`~adaptive_hinf.scenario.Scenario`, so that ``.simulate()``,
``.metrics()``, :func:`adaptive_hinf.certificates.check` and studies work on
it as on the paper's own:

==========================  ===========  ==============================================
task                        theorem      what is asked
==========================  ===========  ==============================================
``mass_spring_damper``      1            track ``0.2 sin t`` m through a load change
``van_der_pol``             1            track ``1.5 sin 0.5t`` V, damping drifting
``duffing_holmes``          1            track ``sin 0.5t`` out of the chaotic regime
``magnetic_levitation``     1            move the ball 50 +- 5 mm under the coil
``flexible_joint``          1            track ``0.5 sin t`` rad with the link (n = 4)
``chaotic_gyro``            2            synchronise two chaotic gyros
==========================  ===========  ==============================================

Every Theorem 1 task designs its gains with :mod:`adaptive_hinf.design`: K
places the closed-loop poles ``poles`` (:func:`~adaptive_hinf.design.hurwitz_gain`),
P is the smallest solution of (6) for the weight Q, ``rho`` and ``r``
(:func:`~adaptive_hinf.design.solve_riccati_inequality`, with ``r = rho^2``
unless ``r`` is given), and (6) is checked
(:func:`~adaptive_hinf.design.check_riccati_inequality`) before the loop is
built.  The Theorem 2 task solves ``A^T P + P A = -W``.  Each scenario's
``design`` holds, beside the gains, the plant's true ``theta(t)`` (key
``'theta'``, what the certificates use for ``alpha``) and the operating box
over which the bounds are audited (key ``'box'``).

A Theorem 1 task takes its design values as one
:class:`~adaptive_hinf.design.HinfDesign` (``design=``) and its smoothing
terms as one :class:`~adaptive_hinf.Smoothing` (``smoothing=``), each checked
once; their fields may also be given by name (``rho=0.3``, ``delta1=0.2``),
which is how studies vary them.  The factories are made with
:func:`~adaptive_hinf.scenario.scenario_factory`, so each call is recorded in
``Scenario.recipe`` and ``Scenario.rebuild(**changes)`` (and a worker process)
builds the task again.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ._checks import as_real_array, check_positive
from .adaptation import adaptation_law
from .closed_loop import closed_loop, initial_state
from .controllers import (
    Smoothing,
    adaptive_controller,
    hinf_controller,
)
from .design import (
    HinfDesign,
    check_lyapunov_inequality,
    check_poles,
    check_riccati_inequality,
    closed_loop_matrix,
    companion,
    hurwitz_gain,
    solve_lyapunov,
    solve_riccati_inequality,
)
from .models import FAMILIES, TimeLaw
from .plants import (
    chaotic_gyro,
    chaotic_gyro_bounds,
    duffing_holmes,
    duffing_holmes_bounds,
    flexible_joint,
    flexible_joint_bounds,
    flexible_joint_theta,
    magnetic_levitation,
    magnetic_levitation_bounds,
    magnetic_levitation_coefficient,
    mass_spring_damper,
    mass_spring_damper_bounds,
    van_der_pol,
    van_der_pol_bounds,
)
from .references import drive_reference, sinusoid_reference
from .scenario import Scenario, ScenarioTable, scenario_factory
from .signals import sinusoid_disturbance, zero_disturbance

__all__ = ["SCENARIOS", "scenario", "mass_spring_damper_task", "van_der_pol_task",
           "duffing_holmes_task", "magnetic_levitation_task", "flexible_joint_task",
           "chaotic_gyro_task", "REFERENCE_AMPLITUDE", "UNITS"]

#: The family of each task's plant (:data:`adaptive_hinf.FAMILIES`).
_FAMILIES = {name: FAMILIES[name] for name in (
    "mass_spring_damper", "van_der_pol", "duffing_holmes", "magnetic_levitation",
    "flexible_joint", "chaotic_gyro")}

#: Amplitude of each task's reference (the drive's largest state, ``max |x2|``
#: over its last 10 s, for the gyros): the scale of the tracking claim
#: ``max |e| over the last 5 s <= 5%`` of it; read from the plant's family.
REFERENCE_AMPLITUDE = {name: fam.reference_amplitude for name, fam in _FAMILIES.items()}


#: Units of each task's output ``x1`` and input ``u`` (for axis labels), read
#: from the plant's family.
UNITS = {name: (fam.state_units[0], fam.input_unit) for name, fam in _FAMILIES.items()}


def _weight(Q, n: int) -> np.ndarray:
    """The record's Q (checked there: a number times I, diagonal weights or a
    matrix) as the n x n matrix."""
    arr = np.asarray(Q, dtype=float)
    if arr.ndim == 0:
        return float(arr) * np.eye(n)
    if arr.shape == (n,):
        return np.diag(arr)
    if arr.shape == (n, n):
        return arr.copy()
    raise ValueError(f"Q must be a number, {n} diagonal weights or an {n} x {n} matrix, "
                     f"got shape {arr.shape}")


def _x0(x0, n: int, what: str = "x0") -> list:
    arr = np.atleast_1d(as_real_array(x0, what))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be {n} finite numbers, got {x0!r}")
    return [float(v) for v in arr]


def _plant_state(*, x0: Sequence[float]) -> dict:
    """The initial state of a 2-state task, checked: it reaches the loop only
    as the plant's initial state (the task's ``loop_constants``)."""
    return {"x0": _x0(x0, 2)}


def _gyro_constants(*, gamma: float, x0: Sequence[float],
                    drive_x0: Sequence[float]) -> dict:
    """The chaotic gyro's adaptation gain and the two gyros' initial states,
    checked: each reaches the loop only as the adaptation law's gain or an
    initial state (the task's ``loop_constants``)."""
    return {"gamma": check_positive(gamma, "gamma"), "x0": _x0(x0, 2),
            "drive_x0": _x0(drive_x0, 2, "drive_x0")}


def _theorem1(name, values: HinfDesign, smoothing: Smoothing, T, x0, *, n, plant, bounds,
              reference, disturbance, theta, box, description, extra=None, physical=None):
    """The task from its checked records: design K, P; check (6); wire the loop;
    the Scenario (its recipe is recorded by
    :func:`~adaptive_hinf.scenario.scenario_factory`).  ``physical``: maps
    ``x0`` (a physical state) to the plant's state; ``description`` may name
    ``{rho}``."""
    rho, r, gamma = values.rho, values.r_value, values.gamma
    poles = list(check_poles(values.poles, n))
    Q = _weight(values.Q, n)
    x0 = _x0(x0, n)
    T = check_positive(T, "T")
    X0 = x0 if physical is None else list(physical(x0))
    K = hurwitz_gain(n, poles)
    A = closed_loop_matrix(K)
    _, B = companion(n)
    P = solve_riccati_inequality(A, B, Q, rho, r)
    check = check_riccati_inequality(P, A, B, Q, rho, r)
    if not check.holds:       # solve_riccati_inequality verifies it; kept for the record
        raise ValueError(f"P does not satisfy (6) for rho = {rho:g}, r = {r:g}: {check.reason}")
    blocks = {
        "plant": plant, "reference": reference, "disturbance": disturbance,
        "controller": hinf_controller(bounds, K, P, r=r, smoothing=smoothing),
        "adaptation": adaptation_law(gamma),
    }
    system = closed_loop(**blocks)
    x0_full = initial_state(system, {"plant": X0, "adaptation": 0.0})
    design = {"K": K, "P": P, "Q": Q, "rho": rho, "r": r, "gamma": gamma, "poles": poles,
              **smoothing.design_entries(), "smoothing": smoothing, "hinf_design": values,
              "bounds": bounds, "check": check, "theta": theta, "box": box,
              "amplitude": REFERENCE_AMPLITUDE[name], "units": UNITS[name]}
    design.update(extra or {})
    if physical is not None:
        design["x0_physical"] = x0
    return Scenario(name=name, system=system, initial_state=x0_full, T=float(T),
                    error_components=(0,), blocks=blocks, design=design,
                    description=description.format(rho=rho))


# --- mass-spring-damper ------------------------------------------------------------

@scenario_factory(loop_constants=_plant_state)
def mass_spring_damper_task(
        *, design: HinfDesign = HinfDesign(Q=10.0, gamma=2.0),
        smoothing: Smoothing = Smoothing(sigma1=0.2, sigma2=0.2),
        T: float = 20.0, x0: Sequence[float] = (0.05, 0.0),
) -> Scenario:
    """Theorem 1: the mass-spring-damper tracks ``0.2 sin t`` m while it picks
    up a load.

    Plant :func:`~adaptive_hinf.mass_spring_damper` (c = 2 N s/m, k = 20
    N/m, k3 = 5 N/m^3, m(t) from 1 to 1.5 kg near t = 10 s); bounds
    :func:`~adaptive_hinf.mass_spring_damper_bounds` with
    ``m in [1, 1.5]`` kg (``theta(t) = -1/m(t)``); disturbance
    ``d = 0.5 sin 3t`` m/s^2; Q = 10 I; ``X(0) = x0``; operating box
    ``|x1| <= 0.5`` m, ``|x2| <= 1.5`` m/s.

    Parameters
    ----------
    design : HinfDesign, optional
        ``rho``, ``Q`` (n = 2), ``r``, ``gamma`` and ``poles``
        (:class:`~adaptive_hinf.design.HinfDesign`): K by pole placement, P the smallest solution of
        (6); default ``HinfDesign(Q=10.0, gamma=2.0)``: rho 0.5, Q = 10 I, r = rho^2, gamma 2, poles
        (-2, -3) (1/s). Q sets the size of P, so of ``s = B^T P E`` against the smoothing terms, and
        the roots of the sliding surface ``s = 0``.
    smoothing : Smoothing, optional
        The smoothing terms ``delta_i max(e^(-sigma_i t), smoothing_floor)``
        (:class:`~adaptive_hinf.Smoothing`); default ``Smoothing(sigma1=0.2, sigma2=0.2)``: delta_i
        0.5, sigma_i 0.2 1/s, floor 1e-3. Each field of ``design`` and ``smoothing`` may also be
        given by name (``rho=0.3``, ``delta1=0.2``), as studies vary them.
    T : float, optional
        Default horizon (s), > 0; default 20.
    x0 : sequence of 2 float, optional
        ``[x1(0), x2(0)]`` (m, m/s), the mass's position and velocity;
        default ``(0.05, 0)``.

    Returns
    -------
    Scenario
        Named ``'mass_spring_damper'``, error component 0; ``design['units']`` holds the
        output's and the input's units, ``design['box']`` the operating box.

    Raises
    ------
    ValueError
        Naming the quantity: a design value out of range, ``poles`` not 2
        numbers, a Q that is not symmetric positive definite, ``x0`` not 2
        finite numbers, ``T`` not > 0.

    See Also
    --------
    adaptive_hinf.mass_spring_damper : the plant block.
    adaptive_hinf.mass_spring_damper_bounds : the bounds the controller uses.
    adaptive_hinf.gallery.scenario : builds a task by name.
    adaptive_hinf.paper.cart_pendulum_scenario : Theorem 1 on the paper's plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.gallery.mass_spring_damper_task()
    >>> s.design["K"], s.design["check"].holds
    (array([6., 5.]), True)
    """
    plant = mass_spring_damper()
    return _theorem1(
        "mass_spring_damper", design, smoothing, T, x0, plant=plant,
        bounds=mass_spring_damper_bounds(m_min=1.0, m_max=1.5),
        reference=sinusoid_reference(0.2, 1.0, 2),
        disturbance=sinusoid_disturbance(0.5, 3.0), n=2, theta=plant.theta,
        box=[(-0.5, 0.5), (-1.5, 1.5)],
        description="mass-spring-damper with a load change, Theorem 1, rho = {rho:g}")


# --- van der Pol ----------------------------------------------------------------

@scenario_factory(loop_constants=_plant_state)
def van_der_pol_task(
        *, design: HinfDesign = HinfDesign(Q=100.0),
        smoothing: Smoothing = Smoothing(sigma1=0.2, sigma2=0.2),
        T: float = 20.0, x0: Sequence[float] = (2.0, 0.0),
) -> Scenario:
    """Theorem 1: van der Pol's oscillator leaves its limit cycle to track
    ``1.5 sin 0.5t`` V while its damping drifts.

    Plant :func:`~adaptive_hinf.van_der_pol` (omega = 1 rad/s,
    ``mu(t) = 1 + 0.3 sin 0.2t``); bounds
    :func:`~adaptive_hinf.van_der_pol_bounds` (``theta = mu(t)``);
    disturbance ``d = 0.2 sin 2t``; Q = 100 I; box ``|x1| <= 3``, ``|x2| <= 4``.

    Parameters
    ----------
    design : HinfDesign, optional
        ``rho``, ``Q`` (n = 2), ``r``, ``gamma`` and ``poles``
        (:class:`~adaptive_hinf.design.HinfDesign`): K by pole placement, P the smallest solution of
        (6); default ``HinfDesign(Q=100.0)``: rho 0.5, Q = 100 I, r = rho^2, gamma 1, poles (-2, -3)
        (1/s). Q sets the size of P, so of ``s = B^T P E`` against the smoothing terms, and the
        roots of the sliding surface ``s = 0``.
    smoothing : Smoothing, optional
        The smoothing terms ``delta_i max(e^(-sigma_i t), smoothing_floor)``
        (:class:`~adaptive_hinf.Smoothing`); default ``Smoothing(sigma1=0.2, sigma2=0.2)``: delta_i
        0.5, sigma_i 0.2 1/s, floor 1e-3. Each field of ``design`` and ``smoothing`` may also be
        given by name (``rho=0.3``, ``delta1=0.2``), as studies vary them.
    T : float, optional
        Default horizon (s), > 0; default 20.
    x0 : sequence of 2 float, optional
        ``[x1(0), x2(0)]`` (V, V/s); default ``(2, 0)``.

    Returns
    -------
    Scenario
        Named ``'van_der_pol'``, error component 0; ``design['units']`` holds the
        output's and the input's units, ``design['box']`` the operating box.

    Raises
    ------
    ValueError
        Naming the quantity: a design value out of range, ``poles`` not 2
        numbers, a Q that is not symmetric positive definite, ``x0`` not 2
        finite numbers, ``T`` not > 0.

    See Also
    --------
    adaptive_hinf.van_der_pol : the plant block.
    adaptive_hinf.van_der_pol_bounds : the bounds the controller uses.
    adaptive_hinf.gallery.scenario : builds a task by name.
    adaptive_hinf.paper.cart_pendulum_scenario : Theorem 1 on the paper's plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.gallery.van_der_pol_task(rho=1.0).design["r"]
    1.0
    """
    plant = van_der_pol()
    return _theorem1(
        "van_der_pol", design, smoothing, T, x0, plant=plant, bounds=van_der_pol_bounds(omega=1.0),
        reference=sinusoid_reference(1.5, 0.5, 2),
        disturbance=sinusoid_disturbance(0.2, 2.0), n=2, theta=plant.theta,
        box=[(-3.0, 3.0), (-4.0, 4.0)],
        description="van der Pol oscillator with drifting damping, Theorem 1, rho = {rho:g}")


# --- Duffing-Holmes ---------------------------------------------------------------

@scenario_factory(loop_constants=_plant_state)
def duffing_holmes_task(
        *, design: HinfDesign = HinfDesign(Q=10.0),
        smoothing: Smoothing = Smoothing(sigma1=0.2, sigma2=0.2),
        T: float = 20.0, x0: Sequence[float] = (1.0, 0.0),
) -> Scenario:
    """Theorem 1: the chaotic Duffing-Holmes oscillator tracks ``sin 0.5t``.

    Plant :func:`~adaptive_hinf.duffing_holmes` (p1 = -1, p2 = 0.25,
    q = 0.3, omega = 1: chaotic without control); bounds
    :func:`~adaptive_hinf.duffing_holmes_bounds` (``theta(t) = [p1, p2,
    q cos t]``); disturbance ``d = 0.1 sin 2t``; Q = 10 I; box ``|x1| <= 2``,
    ``|x2| <= 2``.

    Parameters
    ----------
    design : HinfDesign, optional
        ``rho``, ``Q`` (n = 2), ``r``, ``gamma`` and ``poles``
        (:class:`~adaptive_hinf.design.HinfDesign`): K by pole placement, P the smallest solution of
        (6); default ``HinfDesign(Q=10.0)``: rho 0.5, Q = 10 I, r = rho^2, gamma 1, poles (-2, -3)
        (1/s). Q sets the size of P, so of ``s = B^T P E`` against the smoothing terms, and the
        roots of the sliding surface ``s = 0``.
    smoothing : Smoothing, optional
        The smoothing terms ``delta_i max(e^(-sigma_i t), smoothing_floor)``
        (:class:`~adaptive_hinf.Smoothing`); default ``Smoothing(sigma1=0.2, sigma2=0.2)``: delta_i
        0.5, sigma_i 0.2 1/s, floor 1e-3. Each field of ``design`` and ``smoothing`` may also be
        given by name (``rho=0.3``, ``delta1=0.2``), as studies vary them.
    T : float, optional
        Default horizon (s), > 0; default 20.
    x0 : sequence of 2 float, optional
        ``[x1(0), x2(0)]`` (dimensionless); default ``(1, 0)``.

    Returns
    -------
    Scenario
        Named ``'duffing_holmes'``, error component 0; ``design['units']`` holds the
        output's and the input's units, ``design['box']`` the operating box.

    Raises
    ------
    ValueError
        Naming the quantity: a design value out of range, ``poles`` not 2
        numbers, a Q that is not symmetric positive definite, ``x0`` not 2
        finite numbers, ``T`` not > 0.

    See Also
    --------
    adaptive_hinf.duffing_holmes : the plant block.
    adaptive_hinf.duffing_holmes_bounds : the bounds the controller uses.
    adaptive_hinf.gallery.scenario : builds a task by name.
    adaptive_hinf.paper.cart_pendulum_scenario : Theorem 1 on the paper's plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.gallery.duffing_holmes_task().design["theta"](0.0)
    array([-1.  ,  0.25,  0.3 ])
    """
    plant = duffing_holmes()
    return _theorem1(
        "duffing_holmes", design, smoothing, T, x0, plant=plant, bounds=duffing_holmes_bounds(),
        reference=sinusoid_reference(1.0, 0.5, 2),
        disturbance=sinusoid_disturbance(0.1, 2.0), n=2, theta=plant.theta,
        box=[(-2.0, 2.0), (-2.0, 2.0)],
        description="Duffing-Holmes oscillator (chaotic), Theorem 1, rho = {rho:g}")


# --- magnetic levitation ------------------------------------------------------------

@scenario_factory(loop_constants=_plant_state)
def magnetic_levitation_task(
        *, design: HinfDesign = HinfDesign(Q=10000.0, poles=(-4.0, -5.0)),
        smoothing: Smoothing = Smoothing(delta1=0.05, sigma1=0.3, delta2=0.05, sigma2=0.3),
        T: float = 20.0, x0: Sequence[float] = (-0.055, 0.0),
) -> Scenario:
    """Theorem 1: the levitated ball holds a gap ``50 + 5 sin t`` mm under the
    coil, the current as input, while the coil warms.

    Plant :func:`~adaptive_hinf.magnetic_levitation` (m = 0.1 kg,
    k = 0.001 N s/m, a = 0.05 m, ``L0(t)`` from 0.01 H down to 0.009 H);
    bounds :func:`~adaptive_hinf.magnetic_levitation_bounds` with
    ``L0 >= 0.009`` H (``theta = -k/m``); elevation reference
    ``x1r = -(0.05 + 0.005 sin t)`` m (gap 45 to 55 mm); no disturbance;
    Q = 10^4 I; box: gap 30 to 80 mm, ``|y'| <= 0.2`` m/s.  Parameters as
    :func:`mass_spring_damper_task`.

    Parameters
    ----------
    design : HinfDesign, optional
        ``rho``, ``Q`` (n = 2), ``r``, ``gamma`` and ``poles``
        (:class:`~adaptive_hinf.design.HinfDesign`): K by pole placement, P the smallest solution of
        (6); default ``HinfDesign(Q=10000.0, poles=(-4.0, -5.0))``: rho 0.5, Q = 10^4 I, r = rho^2,
        gamma 1, poles (-4, -5) (1/s). Q sets the size of P, so of ``s = B^T P E`` against the
        smoothing terms, and the roots of the sliding surface ``s = 0``.
    smoothing : Smoothing, optional
        The smoothing terms ``delta_i max(e^(-sigma_i t), smoothing_floor)``
        (:class:`~adaptive_hinf.Smoothing`); default ``Smoothing(delta1=0.05, sigma1=0.3,
        delta2=0.05, sigma2=0.3)``: delta_i 0.05, sigma_i 0.3 1/s, floor 1e-3. Each field of
        ``design`` and ``smoothing`` may also be given by name (``rho=0.3``, ``delta1=0.2``), as
        studies vary them.
    T : float, optional
        Default horizon (s), > 0; default 20.
    x0 : sequence of 2 float, optional
        ``[x1(0), x2(0)]``: the elevation (m, minus the gap under the coil)
        and its rate (m/s); default ``(-0.055, 0)``, a gap of 55 mm.

    Returns
    -------
    Scenario
        Named ``'magnetic_levitation'``, error component 0; ``design['units']`` holds the
        output's and the input's units, ``design['box']`` the operating box.

    Raises
    ------
    ValueError
        Naming the quantity: a design value out of range, ``poles`` not 2
        numbers, a Q that is not symmetric positive definite, ``x0`` not 2
        finite numbers, ``T`` not > 0.

    See Also
    --------
    adaptive_hinf.magnetic_levitation : the plant block.
    adaptive_hinf.magnetic_levitation_bounds : the bounds the controller uses.
    adaptive_hinf.gallery.scenario : builds a task by name.
    adaptive_hinf.paper.cart_pendulum_scenario : Theorem 1 on the paper's plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.gallery.magnetic_levitation_task()
    >>> s.blocks["plant"].physical_states
    ['y (m)', "y' (m/s)"]
    """
    plant = magnetic_levitation(compensation=0.01)
    return _theorem1(
        "magnetic_levitation", design, smoothing, T, x0, plant=plant,
        bounds=magnetic_levitation_bounds(inductance_min=0.009, compensation=0.01),
        reference=sinusoid_reference(-0.005, 1.0, 2, offset=-0.05),
        disturbance=zero_disturbance(), n=2, theta=plant.theta,
        box=[(-0.08, -0.03), (-0.2, 0.2)],
        description="magnetic levitation (current input), Theorem 1, rho = {rho:g}",
        extra={"inductance": magnetic_levitation_coefficient})


# --- flexible-joint arm -------------------------------------------------------------

@scenario_factory
def flexible_joint_task(
        *, design: HinfDesign = HinfDesign(Q=(27.0, 9.0, 3.0, 1.0), poles=(-1.5, -2.0, -2.5, -3.0)),
        smoothing: Smoothing = Smoothing(sigma1=0.2, sigma2=0.2),
        T: float = 20.0, x0: Sequence[float] = (0.1, 0.0, 0.1, 0.0),
) -> Scenario:
    """Theorem 1 with n = 4: the flexible-joint arm's link tracks
    ``0.5 sin t`` rad while its payload varies.

    Plant :func:`~adaptive_hinf.flexible_joint` (payload
    ``0.1 + 0.02 sin 0.5t`` kg); bounds :func:`~adaptive_hinf.flexible_joint_bounds`
    (nominal payload 0.1 kg, at most 0.12 kg; ``theta(t) - theta_0``);
    no disturbance; Q = diag(27, 9, 3, 1); ``x0`` is the *physical* initial state
    ``[q1, q1', q2, q2']`` (default: link and motor at 0.1 rad, at rest),
    mapped to ``Z(0)`` by :meth:`~adaptive_hinf.TransformedPlant.from_physical`
    (``Scenario.simulate(X0=...)`` takes Z: map a physical state first);
    box ``|z1| <= 1``, ``|z2| <= 1.5``, ``|z3| <= 6``, ``|z4| <= 25``.

    Parameters
    ----------
    design : HinfDesign, optional
        ``rho``, ``Q`` (n = 4), ``r``, ``gamma`` and ``poles``
        (:class:`~adaptive_hinf.design.HinfDesign`): K by pole placement, P the smallest solution of
        (6); default ``HinfDesign(Q=(27.0, 9.0, 3.0, 1.0), poles=(-1.5, -2.0, -2.5, -3.0))``: rho
        0.5, Q = diag(27, 9, 3, 1), r = rho^2, gamma 1, poles (-1.5, -2, -2.5, -3) (1/s). Q sets the
        size of P, so of ``s = B^T P E`` against the smoothing terms, and the roots of the sliding
        surface ``s = 0``.
    smoothing : Smoothing, optional
        The smoothing terms ``delta_i max(e^(-sigma_i t), smoothing_floor)``
        (:class:`~adaptive_hinf.Smoothing`); default ``Smoothing(sigma1=0.2, sigma2=0.2)``: delta_i
        0.5, sigma_i 0.2 1/s, floor 1e-3. Each field of ``design`` and ``smoothing`` may also be
        given by name (``rho=0.3``, ``delta1=0.2``), as studies vary them.
    T : float, optional
        Default horizon (s), > 0; default 20.
    x0 : sequence of 4 float, optional
        The *physical* initial state ``[q1, q1', q2, q2']`` (rad, rad/s,
        rad, rad/s), mapped to ``Z(0)``; default ``(0.1, 0, 0.1, 0)``.

    Returns
    -------
    Scenario
        Named ``'flexible_joint'``, error component 0; ``design['units']`` holds the
        output's and the input's units, ``design['box']`` the operating box.

    Raises
    ------
    ValueError
        Naming the quantity: a design value out of range, ``poles`` not 4
        numbers, a Q that is not symmetric positive definite, ``x0`` not 4
        finite numbers, ``T`` not > 0.

    See Also
    --------
    adaptive_hinf.flexible_joint : the plant block.
    adaptive_hinf.flexible_joint_bounds : the bounds the controller uses.
    adaptive_hinf.gallery.scenario : builds a task by name.
    adaptive_hinf.paper.cart_pendulum_scenario : Theorem 1 on the paper's plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.gallery.flexible_joint_task()
    >>> s.blocks["plant"].order, s.design["check"].holds
    (4, True)
    """
    plant = flexible_joint()
    return _theorem1(
        "flexible_joint", design, smoothing, T, x0, plant=plant, bounds=flexible_joint_bounds(),
        reference=sinusoid_reference(0.5, 1.0, 4), disturbance=zero_disturbance(), n=4,
        theta=plant.theta,
        physical=lambda q: plant.from_physical(q, 0.0),
        box=[(-1.0, 1.0), (-1.5, 1.5), (-6.0, 6.0), (-25.0, 25.0)],
        description="flexible-joint arm (n = 4), Theorem 1, rho = {rho:g}",
        extra={"theta_full": flexible_joint_theta()})


# --- chaotic gyros (Theorem 2) -------------------------------------------------------

#: The response gyro's drifting coefficients.
_GYRO_ALPHA2 = TimeLaw("100.0 * (1.0 + 0.05 * sin(0.5 * t))")
_GYRO_C1 = TimeLaw("0.5 * (1.0 + 0.2 * cos(t))")


@scenario_factory(loop_constants=_gyro_constants)
def chaotic_gyro_task(
        *, gamma: float = 0.5, poles: Sequence = (-2.0, -3.0),
        smoothing: Smoothing = Smoothing(sigma1=0.2, sigma2=0.2),
        T: float = 30.0, x0: Sequence[float] = (-1.0, 1.0),
        drive_x0: Sequence[float] = (1.0, -1.0),
) -> Scenario:
    """Theorem 2: synchronise a gyro with uncertain, drifting coefficients to a
    chaotic drive gyro, as Sect. 4.2 does for Genesio-Tesi.

    Drive: :func:`~adaptive_hinf.chaotic_gyro` with its nominal (chaotic)
    coefficients as a reference block, from ``drive_x0``.  Response: the same
    gyro with ``alpha2(t) = 100 (1 + 0.05 sin 0.5t)`` and
    ``c1(t) = 0.5 (1 + 0.2 cos t)``, from ``x0``, with the disturbance
    ``d = 0.5 sin 3t``.  Bounds :func:`~adaptive_hinf.chaotic_gyro_bounds`
    about the nominal coefficients (``theta(t) = [-(alpha2(t) - 100), 0,
    -(c1(t) - 0.5), 0]``); K from ``poles``, P from ``A^T P + P A = -I``;
    box ``|x1| <= 2`` rad, ``|x2| <= 8`` rad/s.

    Parameters
    ----------
    gamma : float, optional
        Adaptation gain ``gamma_a`` of (20), > 0; default 0.5.
    poles : sequence of 2 complex, optional
        Eigenvalues of ``A = Lambda - B K^T`` (1/s), real part < 0; default
        ``(-2, -3)``.
    smoothing : Smoothing, optional
        The smoothing terms ``delta_i max(e^(-sigma_i t), smoothing_floor)``
        (:class:`~adaptive_hinf.Smoothing`); default ``Smoothing(sigma1=0.2, sigma2=0.2)``: delta_i
        0.5, sigma_i 0.2 1/s, floor 1e-3. Each of its fields may also be given by name
        (``delta1=0.2``), as studies vary them.
    T : float, optional
        Default horizon (s), > 0; default 30.
    x0, drive_x0 : sequence of 2 float, optional
        Initial states ``[angle, rate]`` (rad, rad/s) of the response and of
        the drive; default ``(-1, 1)`` and ``(1, -1)``.

    Returns
    -------
    Scenario
        Named ``'chaotic_gyro'``; error components (0, 1).

    Raises
    ------
    ValueError
        Naming the quantity: a design value out of range (the rules of
        :class:`~adaptive_hinf.Smoothing`), ``poles`` not 2 numbers with
        negative real part, ``x0`` or ``drive_x0`` not 2 finite numbers, ``T``
        not > 0.

    See Also
    --------
    adaptive_hinf.chaotic_gyro : the plant block (and the drive's dynamics).
    adaptive_hinf.chaotic_gyro_bounds : the bounds the controller uses.
    adaptive_hinf.paper.genesio_tesi_scenario : Theorem 2 on the paper's plant.
    adaptive_hinf.gallery.scenario : builds a task by name.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.gallery.chaotic_gyro_task()
    >>> s.design["check"].holds, s.error_components
    (True, (0, 1))
    """
    checked = _gyro_constants(gamma=gamma, x0=x0, drive_x0=drive_x0)
    gamma, X0, D0 = checked["gamma"], checked["x0"], checked["drive_x0"]
    pl = list(check_poles(poles, 2))
    T = check_positive(T, "T")
    K = hurwitz_gain(2, pl)
    A = closed_loop_matrix(K)
    W = np.eye(2)
    P = solve_lyapunov(A, W)
    check = check_lyapunov_inequality(P, A)
    drive_gyro = chaotic_gyro()
    bounds = chaotic_gyro_bounds()

    drive = drive_reference(drive_gyro.f, 2)
    plant = chaotic_gyro(alpha2=_GYRO_ALPHA2, c1=_GYRO_C1)
    blocks = {
        "plant": plant,
        "reference": drive,
        "disturbance": sinusoid_disturbance(0.5, 3.0),
        "controller": adaptive_controller(bounds, K, P, smoothing=smoothing),
        "adaptation": adaptation_law(gamma),
    }
    system = closed_loop(**blocks)
    x0_full = initial_state(system, {"plant": X0, "reference": D0, "adaptation": 0.0})
    return Scenario(
        name="chaotic_gyro", system=system, initial_state=x0_full, T=float(T),
        error_components=(0, 1), blocks=blocks,
        design={"K": K, "P": P, "W": W, "gamma": gamma, "poles": pl,
                **smoothing.design_entries(), "smoothing": smoothing,
                "bounds": bounds, "check": check, "theta": plant.theta,
                "box": [(-2.0, 2.0), (-8.0, 8.0)],
                "amplitude": REFERENCE_AMPLITUDE["chaotic_gyro"],
                "units": UNITS["chaotic_gyro"]},
        description="chaotic gyro synchronisation, Theorem 2")


#: The gallery's tasks, by name: ``SCENARIOS[name](**design)`` builds one (as
#: :func:`scenario` does).
SCENARIOS = ScenarioTable({
    "mass_spring_damper": mass_spring_damper_task,
    "van_der_pol": van_der_pol_task,
    "duffing_holmes": duffing_holmes_task,
    "magnetic_levitation": magnetic_levitation_task,
    "flexible_joint": flexible_joint_task,
    "chaotic_gyro": chaotic_gyro_task,
})


def scenario(name: str, **design: Any) -> Scenario:
    """Build one of :data:`SCENARIOS` by name, with optional design values.

    Parameters
    ----------
    name : str
        One of ``list(SCENARIOS)``: ``'mass_spring_damper'``,
        ``'van_der_pol'``, ``'duffing_holmes'``, ``'magnetic_levitation'``,
        ``'flexible_joint'``, ``'chaotic_gyro'``.
    **design
        Keywords of the task's factory (e.g. ``rho``, ``gamma``, ``poles``,
        ``T``, ``x0``: see :func:`mass_spring_damper_task`,
        :func:`chaotic_gyro_task`).

    Returns
    -------
    adaptive_hinf.scenario.Scenario
        The task, its ``recipe`` naming the factory and the values.

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`SCENARIOS`, or the factory refuses a
        design value.
    TypeError
        If ``design`` names a keyword the factory does not take.

    See Also
    --------
    adaptive_hinf.paper.scenario : the same for the paper's scenarios.
    adaptive_hinf.gallery.mass_spring_damper_task : one of the factories.
    adaptive_hinf.sweep.grid : studies over the design values.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.gallery.scenario("van_der_pol", rho=0.3)
    >>> s.name, round(s.design["r"], 4)
    ('van_der_pol', 0.09)
    """
    if not isinstance(name, str) or name not in SCENARIOS:
        raise ValueError(f"unknown gallery scenario {name!r}; choose from {list(SCENARIOS)}")
    return SCENARIOS[name](**design)
