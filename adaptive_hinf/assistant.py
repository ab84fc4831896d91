"""The design assistant: from a plant, its bounds and a reference to a verified design.

:func:`~adaptive_hinf.assistant.autodesign` chooses K, Q, P, rho, r, gamma and the
smoothing terms of Theorem 1 (or K, W, P of Theorem 2) for a plant the user brings, with the
toolbox's own design functions (K by pole placement,
:func:`~adaptive_hinf.design.hurwitz_gain`; P from (6) by
:func:`~adaptive_hinf.design.solve_riccati_inequality`, checked by
:func:`~adaptive_hinf.design.check_riccati_inequality`), and verifies every
candidate by simulating it.  Its search, in order:

1. the reference's bandwidth ``omega_r``
   (:func:`~adaptive_hinf.assistant.reference_bandwidth`) sets the scale of the
   error dynamics: the poles of ``A = Lambda - B K^T`` at
   ``-lambda (1, 1.5, 2, ...)`` with ``lambda`` a multiple of ``omega_r``;
2. the weight ``Q = q diag(lambda^(2(n-1)), ..., lambda^2, 1)`` (each error
   derivative weighted by the scale of the next), whose size ``q`` sets the
   size of ``s = B^T P E`` against the smoothing terms ``delta_i``;
3. a grid over ``lambda`` and ``q``, then a refinement around the best, each
   candidate simulated over ``T`` (on the compiled integrator when numba is
   there: a few milliseconds a run) and scored by its late error (``max |e|``
   over the last 5 s) among those whose peak ``|u|`` stays within ``u_max``.

The design it returns is one it simulated, with (6) holding at a stated
margin, and a :class:`~adaptive_hinf.assistant.DesignReport` that says what the numbers are and what
limits them: the sliding-surface roots against ``omega_r``, (6)'s margin, the
bound (11) for the given disturbance, the scale of ``s`` against ``delta`` at
``t = 0``, the control the law asks for at ``t = 0``, the verification run,
and, when the target and the effort limit cannot both be met, which one binds.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import trapezoid

from ._checks import as_real_array, check_integer, check_positive
from ._derive import DerivedBounds
from ._errors import DesignHintWarning
from .adaptation import adaptation_law
from .bounds import UncertaintyBounds
from .closed_loop import closed_loop, initial_state
from .controllers import TrackingController, adaptive_controller, hinf_controller
from .design import (
    check_lyapunov_inequality,
    check_riccati_inequality,
    closed_loop_matrix,
    companion,
    hurwitz_gain,
    sliding_surface_roots,
    solve_lyapunov,
    solve_riccati_inequality,
)
from .export import sample_period_limit
from .models import ControlAffinePlant
from .scenario import SMALL_S_RATIO, Scenario, initial_reference, initial_sliding_variable
from .signals import zero_disturbance
from .sweep import Uniform, monte_carlo

__all__ = ["autodesign", "design_report", "design_values", "design_from", "as_design",
           "AutoDesign", "DesignReport",
           "reference_bandwidth", "DEFAULT_SAMPLE_PERIOD", "SLOW_ROOT_RATIO",
           "LARGE_ERROR_FRACTION", "MARGIN", "SEARCH_POLE_SCALES", "SEARCH_Q_SCALES",
           "SEARCH_Q_SHAPES", "SEARCH_GAMMAS"]

#: A sliding-surface root slower than ``SLOW_ROOT_RATIO * omega_r`` is flagged:
#: on ``s = 0`` the error follows the residual of s through a filter with that
#: corner.  On the gallery: the flexible joint with Q = I has its slowest root
#: at 0.36 1/s against omega_r = 1 (late error 7.5 % of the amplitude), with
#: the tuned Q = diag(27, 9, 3, 1) at 1.1 1/s (0.31 %).
SLOW_ROOT_RATIO = 0.5
#: The notes diagnose a late error above this fraction of the reference's
#: amplitude (``max |yr - mean yr|`` over the run); below it the loop tracks
#: and the facts (the roots, ``s(0)``) are reported without a diagnosis.
LARGE_ERROR_FRACTION = 0.02
#: The pole scales ``lambda / omega_r`` of the first grid.
SEARCH_POLE_SCALES = (1.0, 2.0, 4.0, 8.0, 16.0)
#: The weight scales ``q`` of the first grid.
SEARCH_Q_SCALES = (1.0, 10.0, 100.0, 1e3, 1e4, 1e5)
#: The shapes of Q: ``'identity'`` (``q I``) and ``'graded'``
#: (``q diag(lambda^(2(n-1)), ..., lambda^2, 1)``).
SEARCH_Q_SHAPES = ("identity", "graded")
#: The adaptation gains tried around the best of the grid.
SEARCH_GAMMAS = (0.5, 1.0, 2.0)

#: The sample period :func:`~adaptive_hinf.assistant.autodesign` designs for by default (s): without
#: it the search drifts to gains of 10^5 to 10^6 1/s in the linear term of the
#: law, which no sampled controller could run.
DEFAULT_SAMPLE_PERIOD = 1e-3

#: P is designed for ``(1 + MARGIN) Q`` and checked with Q, so that (6) (or
#: ``A^T P + P A + Q < 0``) holds strictly, by ``MARGIN lambda_min(Q)``.
MARGIN = 0.1

_RHO = 0.5
_DELTA = 0.5
_SIGMA = 0.2


def reference_bandwidth(reference: ct.NonlinearIOSystem, T: float = 20.0,
                        samples: int = 2001, x0: ArrayLike | None = None) -> float:
    """The reference's bandwidth ``omega_r`` on [0, T].

    For n >= 2, ``omega_r^2`` is the least-squares fit of ``yr'' = -omega_r^2
    (yr - c)`` over the samples: for ``yr = c + A sin(omega t)`` it is omega
    exactly, whatever the horizon, and for a sum of sinusoids a mean of their
    frequencies weighted by their amplitudes squared.  When that fit is not
    oscillatory (and for n = 1), ``(rms(yr^(n)) / rms(yr - mean))^(1/n)``.

    Parameters
    ----------
    reference : control.NonlinearIOSystem
        No inputs; outputs ``yr[0..n]`` (a reference block of the toolbox).
    T : float, optional
        Horizon of the samples (s), default 20.
    samples : int, optional
        Number of uniform samples, default 2001.
    x0 : array_like, optional
        The reference's initial state (a drive's), default zeros.

    Returns
    -------
    float
        ``omega_r`` (rad/s), > 0.

    Raises
    ------
    ValueError
        For a reference that is not a python-control block without inputs,
        one without derivatives (one output), one that does not vary (or is
        not finite) on [0, T], or a T that is not a finite number > 0.

    See Also
    --------
    adaptive_hinf.assistant.autodesign : scales its search by this bandwidth.
    adaptive_hinf.design.design_report : compares the surface roots with it.
    adaptive_hinf.sinusoid_reference : a reference of known bandwidth.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> round(ah.assistant.reference_bandwidth(ah.sinusoid_reference(0.5, 3.0, 2)), 6)
    3.0
    """
    if not isinstance(reference, ct.NonlinearIOSystem) or reference.ninputs != 0:
        raise ValueError(f"reference must be a block without inputs, got {reference!r}")
    n = reference.noutputs - 1
    if n < 1:
        raise ValueError("reference must give yr and at least one derivative (outputs "
                         f"yr[0..n], n >= 1), got {reference.noutputs} output(s)")
    T = check_positive(T, "T")
    t = np.linspace(0.0, T, samples)
    state = np.zeros(reference.nstates) if x0 is None else np.asarray(x0, float).reshape(-1)
    r = ct.input_output_response(reference, t, 0, state)
    y = np.asarray(r.outputs).reshape(n + 1, -1)
    y0 = y[0] - y[0].mean()
    if not (np.all(np.isfinite(y)) and np.any(y0 != 0)):
        raise ValueError("reference does not vary on [0, T]: its bandwidth is undefined")
    if n >= 2:
        # yr'' = -omega^2 (yr - c) fitted by least squares: exact for a
        # sinusoid with an offset, on any horizon
        M = np.column_stack([y[0], np.ones_like(y[0])])
        slope = float(np.linalg.lstsq(M, y[2], rcond=None)[0][0])
        if slope < 0:
            return math.sqrt(-slope)
    low, high = math.sqrt(np.mean(y0 * y0)), math.sqrt(np.mean(y[n] * y[n]))
    if not high > 0:
        raise ValueError("reference does not vary on [0, T]: its bandwidth is undefined")
    return (high / low) ** (1.0 / n)


@dataclass
class DesignReport:
    """What :func:`~adaptive_hinf.assistant.autodesign` found, and what limits it.

    Made by :func:`~adaptive_hinf.assistant.design_report` (and by
    :func:`~adaptive_hinf.assistant.autodesign`, which fills in ``binding``,
    ``advice``, ``candidates`` and ``robustness``); the fields are kept as
    attributes of the same names, and ``str(report)`` prints them as a table.

    Parameters
    ----------
    bandwidth : float
        The reference's bandwidth ``omega_r`` (rad/s).
    roots : numpy.ndarray
        The roots of the sliding surface ``B^T P E = 0`` (1/s).
    slow_root : bool
        Whether the slowest root is slower than ``SLOW_ROOT_RATIO * omega_r``.
    margin : float
        The margin of (6) (Theorem 1) or of ``A^T P + P A < 0`` (Theorem 2),
        ``InequalityCheck.margin`` (negative: strict).
    bound_11 : float
        The right side of (11) on [0, T] for the given disturbance,
        ``I_0 + rho^2 int ||d||^2`` with ``I_0 = 2 (V(0) + delta1/sigma1 +
        delta2/sigma2)`` and ``V(0) = E(0)^T P E(0) / 2`` (the adaptation's
        initial error is left out: alpha is not known here); NaN for Theorem 2.
    rms_bound_11 : float
        ``sqrt(bound_11 / (T lambda_min(Q)))``: what (11) guarantees for the
        rms of ``||E||`` over [0, T].
    s0 : float
        ``s(0) = B^T P E(0)`` (units of the error, weighted by P's last row).
    delta : tuple of float
        ``(delta1, delta2)``.
    u0 : float
        The control the law asks for at t = 0 (units of u).
    late_error, peak_u, rms_error : float
        The verification run: ``max |e|`` over the last 5 s (units of y),
        ``max |u|`` (units of u), the rms error (units of y).
    target, u_max : float or None
        What was asked: the late error (units of y) and the peak ``|u|``
        (units of u); None when not asked.
    target_met, effort_met : bool
        Whether the verification run meets them (True when not asked).
    binding : str
        ``''``, ``'effort'`` or ``'target'``: which of the two could not be met.
    advice : str
        What it would take when they cannot both be met.
    candidates : int
        Designs simulated.
    sample_period : float, optional
        The longest sample period a sampled implementation of the design
        passes (:func:`adaptive_hinf.export.sample_period_limit`), s; default
        inf.
    sample_period_reason : str, optional
        Which rate sets it; default ``''``.
    robustness : dict, optional
        With ``monte_carlo=N`` of :func:`~adaptive_hinf.assistant.autodesign`:
        ``runs``, ``failed`` and ``worst_late_error`` (``max |e|`` over the
        last 5 s, the worst of the runs) of N runs with the initial state and
        the disturbance's amplitude drawn afresh (empty without); also
        ``state_spread`` and ``amplitude_max``, the ranges drawn from.
    notes : list of str, optional
        The flags raised (default none).

    See Also
    --------
    adaptive_hinf.assistant.design_report : makes a report for any loop.
    adaptive_hinf.assistant.autodesign : returns one with its design.
    adaptive_hinf.assistant.AutoDesign : the design a report belongs to.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> task = ah.gallery.scenario("mass_spring_damper")
    >>> b = task.blocks
    >>> s = ah.assistant.design_from(b["plant"], task.design["bounds"], b["reference"],
    ...                              poles=[-2, -3], Q=[10, 10], T=6.0)
    >>> rep = ah.design.design_report(s, s.simulate())
    >>> round(rep.bandwidth, 4), rep.roots.round(4), round(rep.margin, 4)
    (1.0, array([-0.7143]), -1.0)
    >>> round(rep.sample_period, 4), rep.sample_period_reason
    (0.3333, '|eig(A - B K)| = 3 1/s')
    >>> print(str(rep).splitlines()[0])
    reference bandwidth omega_r = 1 rad/s
    """

    bandwidth: float
    roots: np.ndarray
    slow_root: bool
    margin: float
    bound_11: float
    rms_bound_11: float
    s0: float
    delta: tuple
    u0: float
    late_error: float
    peak_u: float
    rms_error: float
    target: float | None
    u_max: float | None
    target_met: bool
    effort_met: bool
    binding: str
    advice: str
    candidates: int
    sample_period: float = math.inf
    sample_period_reason: str = ""
    robustness: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    def __str__(self) -> str:
        roots = ", ".join(f"{complex(z).real:.3g}" + (f"{complex(z).imag:+.3g}j" if
                                                       abs(complex(z).imag) > 0 else "")
                          for z in self.roots)
        lines = [
            f"reference bandwidth omega_r = {self.bandwidth:.4g} rad/s",
            f"sliding surface B^T P E = 0: roots {roots} 1/s"
            + ("  <- slower than the reference" if self.slow_root else ""),
            f"(6): margin {self.margin:.4g} (negative: holds strictly)",
            (f"(11): int ||E||_Q^2 <= {self.bound_11:.4g} on [0, T], rms ||E|| <= "
             f"{self.rms_bound_11:.3g}" if math.isfinite(self.bound_11) else
             "(11): not a Theorem 1 design"),
            f"s(0) = {self.s0:.4g} against delta = {self.delta[0]:g}, {self.delta[1]:g}",
            f"u(0) = {self.u0:.4g}",
            f"sampled implementation: dt <= {self.sample_period:.3g} s "
            f"({self.sample_period_reason})",
            f"verification: late error {self.late_error:.4g}, peak |u| {self.peak_u:.4g}, "
            f"rms error {self.rms_error:.4g}"
            + (f" ({self.candidates} designs simulated)" if self.candidates > 1 else ""),
        ]
        if self.target is not None:
            lines.append(f"target late error <= {self.target:g}: "
                         + ("met" if self.target_met else "NOT met"))
        if self.u_max is not None:
            lines.append(f"effort peak |u| <= {self.u_max:g}: "
                         + ("met" if self.effort_met else "NOT met"))
        if self.robustness:
            rb = self.robustness
            lines.append(f"Monte-Carlo: {rb['runs']} runs, {rb['failed']} failed, worst late "
                         f"error {rb['worst_late_error']:.4g} (the initial state within "
                         f"{rb['state_spread']:.3g} of x0, the disturbance's amplitude in "
                         f"[0, {rb['amplitude_max']:.3g}])")
        if self.advice:
            lines.append(self.advice)
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


@dataclass
class AutoDesign:
    """A design chosen and verified by :func:`~adaptive_hinf.assistant.autodesign`.

    Also made by :func:`~adaptive_hinf.assistant.as_design` (from a scenario of
    :func:`~adaptive_hinf.assistant.design_from`) and by the tuner of
    :mod:`adaptive_hinf.interactive`; the fields are kept as attributes of the
    same names.

    Parameters
    ----------
    K : numpy.ndarray
        Gain vector; ``A = Lambda - B K^T`` has the eigenvalues ``poles``.
    poles : list
        The eigenvalues of A.
    Q : numpy.ndarray
        The weight of (6) (Theorem 1) or W of ``A^T P + P A = -W`` (Theorem 2).
    P : numpy.ndarray
        The smallest solution of (6) (Theorem 1) or of the Lyapunov equation.
    rho, r : float or None
        Attenuation level and H-infinity gain (Theorem 1; None for Theorem 2).
    gamma : float
        Adaptation gain.
    delta, sigma : tuple of float
        The smoothing terms ``(delta1, delta2)``, ``(sigma1, sigma2)``.
    theorem : int
        1 or 2.
    controller : TrackingController
        The controller block (:func:`~adaptive_hinf.hinf_controller` or
        :func:`~adaptive_hinf.adaptive_controller`), named ``'controller'``.
    adaptation : control.NonlinearIOSystem
        The adaptation law (:func:`~adaptive_hinf.adaptation_law`), input
        ``phi_s_norm``, output and state ``alpha_hat``.
    loop : control.InterconnectedSystem
        The closed loop (:func:`~adaptive_hinf.closed_loop`).
    scenario : Scenario
        The loop as a scenario (``.simulate()``, ``.metrics()``, sweeps,
        certificates take it).
    report : DesignReport
        What the design's numbers are and what limits them.

    See Also
    --------
    adaptive_hinf.assistant.autodesign : chooses and verifies one.
    adaptive_hinf.assistant.as_design : one from a scenario of ``design_from``.
    adaptive_hinf.assistant.DesignReport : its ``report``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> task = ah.gallery.scenario("mass_spring_damper")
    >>> b = task.blocks
    >>> s = ah.assistant.design_from(b["plant"], task.design["bounds"], b["reference"],
    ...                              poles=[-2, -3], Q=[10, 10], T=6.0)
    >>> d = ah.assistant.as_design(s, ah.design.design_report(s, s.simulate()))
    >>> d.K, d.poles, d.theorem, d.rho, d.r
    (array([6., 5.]), [-2.0, -3.0], 1, 0.5, 0.25)
    >>> d.loop is d.scenario.system, d.controller.name
    (True, 'controller')
    """

    K: np.ndarray
    poles: list
    Q: np.ndarray
    P: np.ndarray
    rho: float | None
    r: float | None
    gamma: float
    delta: tuple
    sigma: tuple
    theorem: int
    controller: TrackingController
    adaptation: ct.NonlinearIOSystem
    loop: ct.InterconnectedSystem
    scenario: Scenario
    report: DesignReport

    def __repr__(self) -> str:
        return (f"AutoDesign(theorem {self.theorem}, poles {np.round(self.poles, 4).tolist()}, "
                f"late error {self.report.late_error:.3g}, peak |u| "
                f"{self.report.peak_u:.3g})")


@dataclass(frozen=True)
class _Candidate:
    scale: float          # lambda / omega_r
    q: float
    shape: str = "identity"
    gamma: float = 1.0


def _weights(lam: float, n: int, q: float, shape: str) -> np.ndarray:
    if shape == "identity":
        return q * np.eye(n)
    return q * np.diag([lam ** (2 * (n - 1 - i)) for i in range(n)])


def design_from(plant: Any, bounds: UncertaintyBounds, reference: ct.NonlinearIOSystem, *,
                poles: Sequence[complex], Q: ArrayLike, rho: float | None = _RHO,
                r: float | None = None, gamma: float = 1.0,
                delta: Sequence[float] = (_DELTA, _DELTA),
                sigma: Sequence[float] = (_SIGMA, _SIGMA),
                disturbance: ct.NonlinearIOSystem | None = None,
                x0: ArrayLike | None = None, T: float = 20.0, theorem: int = 1,
                name: str = "design") -> Scenario:
    """The loop of a design given by its values, built with the toolbox's design functions.

    K places ``poles`` (:func:`~adaptive_hinf.design.hurwitz_gain`); P is the
    smallest solution of (6) for ``(1 + MARGIN) Q`` (Theorem 1,
    :func:`~adaptive_hinf.design.solve_riccati_inequality`) or of
    ``A^T P + P A = -(1 + MARGIN) Q`` (Theorem 2), checked with Q.

    Parameters
    ----------
    plant : ControlAffinePlant
        The plant (inputs ``u``, ``d``; its n states as outputs), as for
        :func:`~adaptive_hinf.assistant.autodesign`.
    bounds : UncertaintyBounds
        ``L``, ``phi``, ``b`` of Assumptions 1-2 for it.
    reference : control.NonlinearIOSystem
        The reference with its n derivatives (``yr[0..n]``), no inputs.
    poles : sequence of complex
        The eigenvalues of ``A = Lambda - B K^T`` (conjugate pairs together).
    Q : array_like
        The weight: n x n, or n diagonal weights.
    rho, r : float, optional
        Attenuation level and H-infinity gain (Theorem 1, both > 0); default
        ``rho = 0.5`` (also when None), ``r = rho^2`` unless given.  Ignored
        for Theorem 2.
    gamma : float, optional
        Adaptation gain, > 0; default 1.
    delta, sigma : sequence of two floats, optional
        The smoothing terms ``(delta1, delta2)``, > 0, default (0.5, 0.5), and
        ``(sigma1, sigma2)`` (1/s), >= 0, default (0.2, 0.2).
    disturbance : control.NonlinearIOSystem, optional
        No inputs, one output ``d``; default ``d = 0``.
    x0 : array_like, optional
        The plant's initial state (n values); default zeros.
    T : float, optional
        The scenario's horizon (s); default 20.
    theorem : {1, 2}, optional
        Theorem 1 (default: P from (6)) or 2 (P from the Lyapunov equation).
    name : str, optional
        The scenario's name; default ``'design'``.

    Returns
    -------
    Scenario
        Its ``design`` holds K, P, Q, rho, r, gamma, poles, delta, sigma, the
        bounds and the check of the inequality.

    Raises
    ------
    ValueError
        For poles that are not n stable values, a Q that is not n weights or
        n x n, or not positive definite, a delta, sigma, gamma, rho or r out
        of range, (6) without a solution for rho and r, a P that fails its
        inequality, or blocks the controller or the loop refuses
        (:func:`~adaptive_hinf.hinf_controller`, :func:`~adaptive_hinf.closed_loop`).

    See Also
    --------
    adaptive_hinf.assistant.autodesign : searches such designs and verifies them.
    adaptive_hinf.assistant.as_design : the design object of the scenario.
    adaptive_hinf.design.hurwitz_gain : the pole placement used for K.
    adaptive_hinf.design.solve_riccati_inequality : the P of Theorem 1.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> task = ah.gallery.scenario("mass_spring_damper")
    >>> b = task.blocks
    >>> s = ah.assistant.design_from(b["plant"], task.design["bounds"], b["reference"],
    ...                              poles=[-2, -3], Q=[10, 10], gamma=2.0)
    >>> s.design["K"]
    array([6., 5.])
    """
    n = plant.noutputs
    K = hurwitz_gain(n, poles)
    A = closed_loop_matrix(K)
    _, B = companion(n)
    _check_theorem(theorem)
    Qm = as_real_array(Q, "Q")
    Qm = np.diag(Qm) if Qm.ndim == 1 else Qm
    if Qm.shape != (n, n):
        raise ValueError(f"Q must be {n} diagonal weights or an {n} x {n} matrix, got "
                         f"shape {Qm.shape}")
    d1, d2 = (check_positive(v, "delta") for v in delta)
    s1, s2 = (check_positive(v, "sigma", allow_zero=True) for v in sigma)
    gamma = check_positive(gamma, "gamma")
    r_value = 0.0
    if theorem == 1:
        rho = check_positive(_RHO if rho is None else rho, "rho")
        r = r_value = rho * rho if r is None else check_positive(r, "r")
        P = solve_riccati_inequality(A, B, (1.0 + MARGIN) * Qm, rho, r_value)
        check = check_riccati_inequality(P, A, B, Qm, rho, r_value)
        if not check.holds:
            raise ValueError(f"the design's P fails (6): {check.reason}")
    else:
        rho = r = None
        P = solve_lyapunov(A, (1.0 + MARGIN) * Qm)
        check = check_lyapunov_inequality(P, A)
        if not check.holds:
            raise ValueError(f"the design's P fails A^T P + P A < 0: {check.reason}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if theorem == 1:
            ctrl = hinf_controller(bounds, K, P, r=r_value, rho=rho, Q=Qm, delta1=d1,
                                   sigma1=s1, delta2=d2, sigma2=s2)
        else:
            ctrl = adaptive_controller(bounds, K, P, delta1=d1, sigma1=s1, delta2=d2,
                                       sigma2=s2)
        blocks = {"plant": plant, "reference": reference,
                  "disturbance": disturbance if disturbance is not None else zero_disturbance(),
                  "controller": ctrl, "adaptation": adaptation_law(gamma)}
        loop = closed_loop(**blocks)
    X0 = np.zeros(n) if x0 is None else as_real_array(x0, "x0").reshape(-1)
    x_init = initial_state(loop, {"plant": list(X0), "adaptation": 0.0})
    design = {"K": K, "P": P, "Q": Qm, "rho": rho, "r": r, "gamma": gamma,
              "poles": [complex(p) if complex(p).imag else float(complex(p).real)
                        for p in poles],
              "delta": (d1, d2), "sigma": (s1, s2), "bounds": bounds, "check": check,
              "theorem": theorem}
    return Scenario(name=name, system=loop, initial_state=x_init, T=float(T),
                    error_components=(0,), blocks=blocks, design=design,
                    description=f"Theorem {theorem}, poles {design['poles']}, gamma = {gamma:g}")


def _build(cand: _Candidate, omega: float, plant, bounds, reference, disturbance, X0, T,
           theorem: int, name: str):
    """The design of a candidate, its loop and scenario (or an exception)."""
    n = plant.noutputs
    lam = cand.scale * omega
    with warnings.catch_warnings():     # a candidate's hints: the report judges the chosen
        warnings.simplefilter("ignore", DesignHintWarning)
        return design_from(plant, bounds, reference,
                           poles=[-lam * (1.0 + 0.5 * k) for k in range(n)],
                           Q=_weights(lam, n, cand.q, cand.shape), gamma=cand.gamma,
                           disturbance=disturbance, x0=X0, T=T, theorem=theorem, name=name)


def _simulate(scenario: Scenario, integrator: str | None):
    """The candidate's metrics and response, or (None, None) when it fails."""
    options: dict[str, Any] = {} if integrator is None else {"integrator": integrator}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            response = scenario.simulate(**options)
        m = scenario.metrics(response)
    except Exception:   # noqa: BLE001 - a candidate that fails is not chosen
        return None, None
    if not all(math.isfinite(m[k]) for k in ("max_abs_error_last_5s", "max_abs_u")):
        return None, None
    return m, response


def _score(m: dict | None, u_max: float | None) -> tuple:
    """Lower is better: feasible (effort met) first, then the late error."""
    if m is None:
        return (2, math.inf)
    over = u_max is not None and m["max_abs_u"] > u_max
    return (1 if over else 0, m["max_abs_u"] if over else m["max_abs_error_last_5s"])


def _integrator() -> str | None:
    from ._compiled import numba_available

    return "compiled" if numba_available() else None


def _check_theorem(theorem) -> None:
    if theorem not in (1, 2) or isinstance(theorem, bool):
        raise ValueError(f"theorem must be 1 or 2, got {theorem!r}")


def _check_inputs(plant, bounds, reference, disturbance, u_max, target, T, theorem, x0):
    if not isinstance(plant, ControlAffinePlant):
        raise ValueError(f"plant must be a ControlAffinePlant (e.g. ah.control_affine_plant "
                         f"or a plant family's .plant()), got {type(plant).__name__}")
    if not isinstance(bounds, UncertaintyBounds):
        raise ValueError(f"bounds must be an UncertaintyBounds, got {type(bounds).__name__}")
    n = plant.noutputs
    if not isinstance(reference, ct.NonlinearIOSystem) or reference.ninputs != 0:
        raise ValueError("reference must be a block without inputs (e.g. "
                         "ah.sinusoid_reference)")
    if reference.noutputs != n + 1:
        raise ValueError(f"reference has {reference.noutputs} outputs but the plant is of "
                         f"order {n}: the laws read yr and its derivatives up to order {n} "
                         f"({n + 1} outputs); build the reference with n = {n}")
    if disturbance is not None and (not isinstance(disturbance, ct.NonlinearIOSystem)
                                    or disturbance.ninputs or disturbance.noutputs != 1):
        raise ValueError("disturbance must be a block without inputs and one output d")
    _check_theorem(theorem)
    u_max = None if u_max is None else check_positive(u_max, "u_max")
    target = None if target is None else check_positive(target, "target")
    T = 20.0 if T is None else check_positive(T, "T")
    if T <= 5.0:
        raise ValueError(f"T must be longer than 5 s (the late error is measured over the "
                         f"last 5 s), got {T!r}")
    X0 = np.zeros(n) if x0 is None else as_real_array(x0, "x0").reshape(-1)
    if X0.shape != (n,) or not np.all(np.isfinite(X0)):
        raise ValueError(f"x0 must be the plant's {n} finite initial states, got {x0!r}")
    return u_max, target, T, X0


def autodesign(plant: Any, bounds: UncertaintyBounds, reference: ct.NonlinearIOSystem, *,
               disturbance: ct.NonlinearIOSystem | None = None, u_max: float | None = None,
               target: float | None = None, T: float | None = None, theorem: int = 1,
               x0: ArrayLike | None = None, dt: float | None = DEFAULT_SAMPLE_PERIOD,
               monte_carlo_runs: int = 0, seed: int = 0, name: str = "autodesign",
               pole_scales: Sequence[float] = SEARCH_POLE_SCALES,
               q_scales: Sequence[float] = SEARCH_Q_SCALES) -> AutoDesign:
    """Choose and verify a design of Theorem 1 (or 2) for a plant of one's own.

    Parameters
    ----------
    plant : ControlAffinePlant
        The plant (inputs ``u``, ``d``; its state as outputs).
    bounds : UncertaintyBounds or DerivedBounds
        ``L``, ``phi``, ``b`` of Assumptions 1-2 for it (those of
        :func:`~adaptive_hinf.bounds.derive` taken as they are).
    reference : control.NonlinearIOSystem
        The reference with its n derivatives (``yr[0..n]``).
    disturbance : control.NonlinearIOSystem, optional
        The disturbance ``d`` the design is verified with (no inputs, one
        output); default none (``d = 0``).
    u_max : float, optional
        The largest ``|u|`` allowed (units of u); default no limit.
    target : float, optional
        The late error wanted: ``max |e|`` over the last 5 s (units of y).
    T : float, optional
        Horizon of the verification runs (s), > 5; default 20.
    theorem : {1, 2}, optional
        Theorem 1 (H-infinity, default) or 2.
    x0 : array_like, optional
        The plant's initial state; default zeros.
    dt : float or None, optional
        The sample period of the implementation (s): only designs that
        :func:`adaptive_hinf.export.sample_period_limit` accepts at ``dt`` are
        considered.  Default :data:`~adaptive_hinf.assistant.DEFAULT_SAMPLE_PERIOD`
        (1 ms); None: any, also designs that only a continuous-time controller could run (the
        report states the limit of the one chosen).
    monte_carlo_runs : int, optional
        Runs of a Monte-Carlo of the chosen design (:func:`adaptive_hinf.sweep.monte_carlo`,
        seeded by ``seed``): the plant's initial state drawn within half the
        reference's amplitude of ``x0`` in each state and, when the
        disturbance has an ``amplitude`` parameter, that amplitude in [0, 2
        times its value]; reported in ``report.robustness``.  Default 0 (none).
    seed : int, optional
        The Monte-Carlo's seed; default 0.
    name : str, optional
        The scenario's name; default ``'autodesign'``.
    pole_scales, q_scales : sequence of float, optional
        The first grid of the search (``lambda / omega_r`` and ``q``), each
        value > 0; default :data:`~adaptive_hinf.assistant.SEARCH_POLE_SCALES`
        and :data:`~adaptive_hinf.assistant.SEARCH_Q_SCALES`.

    Returns
    -------
    AutoDesign
        The design simulated with the best score: K, P, Q, rho, r, gamma, the
        smoothing terms, the controller, adaptation law, loop and scenario,
        and its :class:`~adaptive_hinf.assistant.DesignReport` (``binding``
        and ``advice`` when ``target`` and ``u_max`` cannot both be met).

    Raises
    ------
    ValueError
        For a bad input (named): a plant that is not a ``ControlAffinePlant``,
        bounds that are not an ``UncertaintyBounds``, a reference with inputs
        or other than n + 1 outputs, a disturbance that is not a
        one-output block without inputs, a ``theorem`` other than 1 or 2, a
        ``u_max``, ``target``, ``dt`` or grid value that is not > 0, T not
        longer than 5 s, an x0 that is not n finite values, a
        ``monte_carlo_runs`` that is not an integer >= 0; and when no
        candidate could be verified (none sampled at ``dt``, or none
        simulated).

    See Also
    --------
    adaptive_hinf.assistant.design_from : one design from given values.
    adaptive_hinf.design.solve_riccati_inequality : the P of each candidate.
    adaptive_hinf.design.hurwitz_gain : the K of each candidate.
    adaptive_hinf.interactive.tuner : tune the design by hand.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> task = ah.gallery.scenario("mass_spring_damper")
    >>> b = task.blocks
    >>> d = ah.design.autodesign(b["plant"], task.design["bounds"], b["reference"],
    ...                          disturbance=b["disturbance"], u_max=5.0, T=6.0,
    ...                          pole_scales=(2.0,), q_scales=(10.0, 100.0))
    >>> d.report.effort_met, d.K.shape
    (True, (2,))
    """
    if isinstance(bounds, DerivedBounds):
        bounds = bounds.bounds
    u_max, target, T, X0 = _check_inputs(plant, bounds, reference, disturbance, u_max,
                                         target, T, theorem, x0)
    dt = None if dt is None else check_positive(dt, "dt (sample period)")
    check_integer(monte_carlo_runs, "monte_carlo_runs", 0)
    if disturbance is None:
        disturbance = zero_disturbance()
    omega = reference_bandwidth(reference, T)
    integrator = _integrator()
    tried: dict[_Candidate, tuple] = {}
    responses: dict[_Candidate, Any] = {}

    def run(cand: _Candidate):
        if cand in tried:
            return tried[cand]
        try:
            scen = _build(cand, omega, plant, bounds, reference, disturbance, X0, T,
                          theorem, name)
        except ValueError:
            tried[cand] = (None, None)
            return tried[cand]
        if dt is not None and sample_period_limit(scen)[0] < dt:
            tried[cand] = (scen, None)       # too fast for the sample period
            return tried[cand]
        metrics, responses[cand] = _simulate(scen, integrator)
        tried[cand] = (scen, metrics)
        return tried[cand]

    for sc in pole_scales:
        for q in q_scales:
            for shape in (SEARCH_Q_SHAPES if plant.noutputs > 1 else ("identity",)):
                run(_Candidate(float(check_positive(sc, "pole scale")),
                               float(check_positive(q, "q scale")), shape))
    # refine around the best: the adaptation gain, then steps of the grid
    # halved (on a log scale), twice
    for factor in (math.sqrt(2.0), 2.0 ** 0.25):
        best = min(tried, key=lambda c: _score(tried[c][1], u_max))
        for ds in (1 / factor, 1.0, factor):
            for dq in (1 / factor ** 3, 1.0, factor ** 3):
                for g in SEARCH_GAMMAS:
                    run(_Candidate(best.scale * ds, best.q * dq, best.shape, g))
    best = min(tried, key=lambda c: _score(tried[c][1], u_max))
    scenario, metrics = tried[best]
    if metrics is None:
        why = ("none of them can be sampled at dt = "
               f"{dt:g} s (export.sample_period_limit)" if dt is not None else
               "they failed to simulate (b(X) <= 0, the model's domain left, a non-finite "
               "value); check the bounds and x0")
        raise ValueError(f"no design could be verified among the {len(tried)} candidates: "
                         f"{why}")
    design = _conclude(scenario, metrics, tried, omega, u_max, target, theorem,
                       responses[best])
    if monte_carlo_runs:
        design.report.robustness = _robustness(design.scenario, int(monte_carlo_runs), seed,
                                               integrator)
    return design


def _margin(ctrl: TrackingController, Q: np.ndarray | None, rho: float | None,
            r: float | None) -> float:
    """The margin of (6) (or of the Lyapunov inequality) for the controller's P."""
    A = closed_loop_matrix(ctrl.K)
    _, B = companion(ctrl.order)
    if ctrl.theorem == 1 and Q is not None and rho is not None and r is not None:
        return check_riccati_inequality(ctrl.P, A, B, Q, float(rho), r).margin
    return check_lyapunov_inequality(ctrl.P, A).margin


def design_values(scenario: Scenario) -> dict:
    """The design values of a loop of Theorem 1 or 2, read from its controller
    (and its ``design`` record, for what the controller does not keep).

    Parameters
    ----------
    scenario : Scenario
        A loop whose ``controller`` block comes from
        :func:`~adaptive_hinf.hinf_controller` or
        :func:`~adaptive_hinf.adaptive_controller`.

    Returns
    -------
    dict
        ``theorem``, ``n``, ``K``, ``P``, ``poles`` (of ``A = Lambda - B K^T``),
        ``Q`` (None when neither keeps it), ``rho`` and ``r`` (None for Theorem
        2), ``gamma``, ``delta`` and ``sigma`` (pairs), the scenario's parameter
        overrides applied.

    Raises
    ------
    ValueError
        For an argument that is not a ``Scenario``, or a scenario whose
        controller is not one of Theorems 1 and 2.

    See Also
    --------
    adaptive_hinf.assistant.design_report : what these values achieve.
    adaptive_hinf.assistant.design_from : a loop from such values.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> v = ah.assistant.design_values(ah.paper.scenario("cart_pendulum_case1_rho1"))
    >>> v["theorem"], v["rho"], v["r"], v["delta"]
    (1, 1.0, 1.0, (0.5, 0.5))
    """
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    ctrl = scenario.blocks.get("controller")
    if not isinstance(ctrl, TrackingController):
        raise ValueError("scenario's controller must come from hinf_controller or "
                         "adaptive_controller")
    d = scenario.design
    p = {**ctrl.params, **{k: v for k, v in scenario.params.items() if k in ctrl.params}}
    keys = ctrl._keys
    Q = ctrl.Q if ctrl.Q is not None else d.get("Q")
    rho = ctrl.rho if ctrl.rho is not None else d.get("rho")
    adapt = scenario.blocks.get("adaptation")
    gkey = f"{adapt.name}.gamma" if adapt is not None else ""
    gamma = (scenario.params.get(gkey, adapt.params[gkey]) if adapt is not None
             and gkey in adapt.params else d.get("gamma"))
    return {"theorem": ctrl.theorem, "n": ctrl.order, "K": np.asarray(ctrl.K, float),
            "P": np.asarray(ctrl.P, float),
            "poles": np.sort_complex(np.linalg.eigvals(closed_loop_matrix(ctrl.K))),
            "Q": None if Q is None else np.asarray(Q, float),
            "rho": None if ctrl.theorem == 2 or rho is None else float(rho),
            "r": float(p[keys["r"]]) if "r" in keys else None,
            "gamma": None if gamma is None else float(gamma),
            "delta": (float(p[keys["delta1"]]), float(p[keys["delta2"]])),
            "sigma": (float(p[keys["sigma1"]]), float(p[keys["sigma2"]]))}


def design_report(scenario: Scenario, response: ct.TimeResponseData | None = None, *,
                  target: float | None = None, u_max: float | None = None,
                  bandwidth: float | None = None) -> DesignReport:
    """What a design's numbers are and what limits them, for any Theorem 1 or 2 loop.

    Parameters
    ----------
    scenario : Scenario
        A loop with a controller of :func:`~adaptive_hinf.hinf_controller` or
        :func:`~adaptive_hinf.adaptive_controller` (its block ``controller``), a
        reference, a disturbance and an adaptation law.
    response : control.TimeResponseData, optional
        Its run; default ``scenario.simulate()``.
    target, u_max : float, optional
        The late error (``max |e|`` over the last 5 s, units of y) and the
        peak ``|u|`` (units of u) asked for, > 0; default none.
    bandwidth : float, optional
        The reference's bandwidth (rad/s); default
        :func:`~adaptive_hinf.assistant.reference_bandwidth` over the run.

    Returns
    -------
    DesignReport
        With ``candidates = 1``, ``binding`` and ``advice`` empty.

    Raises
    ------
    ValueError
        For an argument that is not a ``Scenario``, a loop whose controller
        is not one of Theorems 1 and 2, or a ``target`` or ``u_max`` that is
        not > 0.

    See Also
    --------
    adaptive_hinf.assistant.DesignReport : the fields of the report.
    adaptive_hinf.assistant.design_values : the values it reads.
    adaptive_hinf.design.sliding_surface_roots : the roots it reports.
    adaptive_hinf.export.sample_period_limit : the sample period it reports.

    Examples
    --------
    The mass-spring-damper with Q = I: its s is a tenth of the default's, and
    the report says that the smoothing, not the robust terms, acts:

    >>> import adaptive_hinf as ah
    >>> rep = ah.design.design_report(ah.gallery.mass_spring_damper_task(Q=1.0))
    >>> rep.notes[1].split(":")[0]
    '|s(0)| = 0.0192 is below a tenth of delta1 = 0.5'
    """
    v = design_values(scenario)
    ctrl = scenario.blocks["controller"]
    target = None if target is None else check_positive(target, "target")
    u_max = None if u_max is None else check_positive(u_max, "u_max")
    if response is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            options: dict[str, Any] = ({"integrator": _integrator()} if _integrator()
                                       else {})
            response = scenario.simulate(**options)
    metrics = scenario.metrics(response)
    T = float(metrics["T"])
    ref = scenario.blocks["reference"]
    xr0, yr0 = initial_reference(scenario)
    omega = (reference_bandwidth(ref, max(T, 1e-3), x0=xr0) if bandwidth is None
             else bandwidth)
    p = {**ctrl.params, **{k: val for k, val in scenario.params.items() if k in ctrl.params}}
    delta, sigma, r, Q, rho = v["delta"], v["sigma"], v["r"], v["Q"], v["rho"]
    P, n = v["P"], v["n"]
    roots = sliding_surface_roots(P) if n > 1 else np.zeros(0)
    slowest = float(np.min(np.abs(np.real(roots)))) if roots.size else math.inf
    slow = slowest < SLOW_ROOT_RATIO * omega
    X0 = np.asarray(scenario.initial_state[:n], float)
    found = initial_sliding_variable(scenario)
    assert found is not None           # design_values refused any other controller
    s0, E0, _ = found
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u0 = float(ctrl.output(0.0, [], np.concatenate([X0, yr0, [0.0]]), params=p)[0])
    if ctrl.theorem == 1 and Q is not None and rho is not None:
        dist = scenario.blocks.get("disturbance") or zero_disturbance()
        t = np.linspace(0.0, T, 2001)
        dr = ct.input_output_response(dist, t, 0, np.zeros(dist.nstates))
        dd = np.asarray(dr.outputs).reshape(-1)
        I0 = 2.0 * (0.5 * E0 @ P @ E0 + delta[0] / max(sigma[0], 1e-300)
                    + delta[1] / max(sigma[1], 1e-300))
        bound = I0 + float(rho) ** 2 * float(trapezoid(dd * dd, t))
        rms_bound = math.sqrt(bound / (T * float(np.linalg.eigvalsh(Q).min())))
    else:
        bound = rms_bound = math.nan
    late, peak = metrics["max_abs_error_last_5s"], metrics["max_abs_u"]
    yr = np.asarray(response.outputs[list(response.output_labels).index("yr[0]")], float)
    amplitude = float(np.max(np.abs(yr - yr.mean())))
    large = late > LARGE_ERROR_FRACTION * amplitude
    notes = []
    if large:
        notes.append(f"the late error {late:.3g} is {100 * late / amplitude:.3g} % of the "
                     f"reference's amplitude {amplitude:.3g}")
    if slow and large:
        notes.append(f"the slowest sliding-surface root, {slowest:.3g} 1/s, is slower than "
                     f"{SLOW_ROOT_RATIO:g} x the reference's bandwidth {omega:.3g} rad/s: on "
                     "s = 0 the error follows the reference with little attenuation; a "
                     "larger weight on the lower error derivatives (Q) or faster poles "
                     "move it")
    if large and E0.any() and abs(s0) < SMALL_S_RATIO * delta[0]:
        notes.append(f"|s(0)| = {abs(s0):.3g} is below a tenth of delta1 = {delta[0]:g}: the "
                     "smoothing, not the robust terms, acts on this error; a larger Q (a "
                     "larger P) or a smaller delta strengthens them")
    limit, why = sample_period_limit(scenario)
    return DesignReport(omega, roots, slow, _margin(ctrl, Q, rho, r), bound, rms_bound, s0, delta,
                        u0, late, peak, metrics["rms_error"], target, u_max,
                        target is None or late <= target, u_max is None or peak <= u_max,
                        "", "", 1, limit, why, notes=notes)


def as_design(scenario: Scenario, report: DesignReport | None = None) -> AutoDesign:
    """The design object of a scenario made by
    :func:`~adaptive_hinf.assistant.design_from` (and its report).

    Parameters
    ----------
    scenario : Scenario
        A scenario of :func:`~adaptive_hinf.assistant.design_from` (its
        ``design`` holds K, P, Q, rho, r, gamma, the poles and the smoothing
        terms).
    report : DesignReport, optional
        Its report; default :func:`~adaptive_hinf.assistant.design_report` of
        the scenario (which simulates it).

    Returns
    -------
    AutoDesign
        The design values, the blocks ``controller`` and ``adaptation``, the
        loop (``scenario.system``), the scenario and the report.

    Raises
    ------
    ValueError
        For a scenario not made by ``design_from`` (no ``theorem`` in its
        ``design``).

    See Also
    --------
    adaptive_hinf.assistant.design_from : makes the scenario.
    adaptive_hinf.assistant.AutoDesign : the object returned.
    adaptive_hinf.assistant.design_report : the default report.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> task = ah.gallery.scenario("mass_spring_damper")
    >>> b = task.blocks
    >>> s = ah.assistant.design_from(b["plant"], task.design["bounds"], b["reference"],
    ...                              poles=[-2, -3], Q=[10, 10], T=6.0)
    >>> d = ah.assistant.as_design(s, ah.design.design_report(s, s.simulate()))
    >>> d.K, d.report.candidates
    (array([6., 5.]), 1)
    """
    d = scenario.design
    if "theorem" not in d:
        raise ValueError(f"scenario {scenario.name!r} was not made by design_from")
    report = design_report(scenario) if report is None else report
    b = scenario.blocks
    return AutoDesign(d["K"], list(d["poles"]), d["Q"], d["P"], d["rho"], d["r"], d["gamma"],
                      d["delta"], d["sigma"], d["theorem"], b["controller"], b["adaptation"],
                      scenario.system, scenario, report)


def _conclude(scenario, metrics, tried, omega, u_max, target, theorem, response):
    report = design_report(scenario, response, target=target, u_max=u_max, bandwidth=omega)
    report.binding, report.advice = _binding(tried, target, u_max, report.target_met,
                                             report.effort_met, omega)
    report.candidates = len(tried)
    return as_design(scenario, report)


def _robustness(scenario: Scenario, runs: int, seed: int, integrator: str | None) -> dict:
    """A small Monte-Carlo of a design: the initial state and the disturbance's amplitude."""
    ref = scenario.blocks["reference"]
    n = scenario.blocks["controller"].order
    yr = np.asarray(ct.input_output_response(ref, np.linspace(0, scenario.T, 401), 0,
                                             np.zeros(ref.nstates)).outputs)[0]
    spread = 0.5 * float(np.max(np.abs(yr - yr.mean())))
    x0 = np.asarray(scenario.initial_state[:n], float)
    perturb: dict = {"initial_state": Uniform((x0 - spread).tolist(), (x0 + spread).tolist())}
    dist = scenario.blocks["disturbance"]
    key = f"{dist.name}.amplitude"
    amplitude = float(dist.params[key]) if key in dist.params else 0.0
    if amplitude > 0:
        perturb[key] = Uniform(0.0, 2.0 * amplitude)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = monte_carlo(scenario, runs, seed, perturb=perturb, progress=False,
                          integrator=integrator)
    late = res.column("max_abs_error_last_5s")
    counts = res.counts()
    return {"runs": counts["runs"], "failed": counts["runs"] - counts["succeeded"],
            "worst_late_error": float(np.nanmax(late)) if np.any(np.isfinite(late))
            else math.nan, "state_spread": spread, "amplitude_max": 2.0 * amplitude}


def _binding(tried, target, u_max, target_met, effort_met, omega) -> tuple[str, str]:
    """Which of target and effort limit binds, and what it would take."""
    if target_met and effort_met:
        return "", ""
    runs = [m for _, m in tried.values() if m is not None]
    if not effort_met:
        least = min(m["max_abs_u"] for m in runs)
        return "effort", (f"no design simulated keeps peak |u| <= {u_max:g}; the least peak "
                          f"found is {least:.4g}: a larger u_max, or a slower reference "
                          f"(omega_r = {omega:.3g} rad/s)")
    meeting = [m["max_abs_u"] for m in runs if m["max_abs_error_last_5s"] <= target]
    if meeting:
        return "effort", (f"the target {target:g} is met by designs with peak |u| >= "
                          f"{min(meeting):.4g}: u_max = {u_max:g} binds; allow u_max >= "
                          f"{min(meeting):.4g}")
    best = min(m["max_abs_error_last_5s"] for m in runs)
    return "target", (f"no design simulated reaches the target {target:g} (the best late "
                      f"error is {best:.4g}, whatever the effort): a slower reference than "
                      f"omega_r = {omega:.3g} rad/s, or a larger target")
