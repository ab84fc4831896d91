"""The theorems' inequalities, and the baselines', checked along a simulated trajectory.

:func:`check` takes a closed loop of this toolbox (a
:class:`~adaptive_hinf.scenario.Scenario` or a system from
:func:`~adaptive_hinf.closed_loop`) and one of its responses and evaluates,
at every sample of the response, the inequalities the proofs of Theorems 1
and 2 claim, exactly as printed, and next to each one the inequality a
correct proof gives for the same control law:

===================  ==========================================================
key                  inequality
===================  ==========================================================
``'(16)'``           ``dV/dt <= -1/2 E^T Q E + 1/2 rho^2 d^2 + d1 e^{-s1 t}
                     + d2 e^{-s2 t}``, V from (12)                (Theorem 1)
``'(17)'``           (16) integrated, with the printed ``d/s (1 - d e^{-sT})``
``'(11)'``           ``int E^T Q E <= I0 + rho^2 int d^2``,
                     ``I0 = 2 (V(0) + d1/s1 + d2/s2)``
``'(24)'``           ``dV/dt <= -E^T W E + d1 e^{-s1 t} + d2 e^{-s2 t}``,
                     V from (21)                                  (Theorem 2)
``'(25)'``           (24) integrated, with the printed ``d/s (1 - d e^{-sT})``
``'... corrected'``  the same statement as a correct proof gives it
===================  ==========================================================

(``d`` and ``s`` above stand for delta and sigma.)  What the corrections
repair:

* **The step (13) -> (15)** bounds ``(f - yr^(n) + K^T E) B^T P E`` by
  ``|M B^T P E| + alpha ||phi B^T P E||`` with ``M = L - yr^(n) + K^T E``.
  Assumption 2 gives ``|f| <= L + alpha ||phi||``, hence only
  ``s (f + N) <= |s| L + s N + alpha ||phi s||`` with ``s = B^T P E`` and
  ``N = K^T E - yr^(n)``; this exceeds ``|M s| + alpha ||phi s||`` by
  ``Delta_M = max(0, |s| L + s N - |M s|) = 2 |s| min(L, |N|)`` when ``s < 0``
  and ``N < 0`` (zero otherwise).  The corrected (16), (17), (11), (24), (25)
  carry ``Delta_M`` (or its integral).  Along the paper's trajectories the
  printed (16) still holds, because ``g/b`` is near 2 there and the control
  law over-compensates.
* **(21) without the 1/2.**  With ``V = E^T P E + alpha_tilde^2/(2 gamma_a)``
  the cross terms come with a factor 2 while the adaptation law (20)
  cancels them once: ``dV/dt`` exceeds the right side of (24) by up to
  ``(alpha_a - alpha_hat_a) ||phi_a B^T P E|| + d1 e^{-s1 t} + d2 e^{-s2 t}``,
  and (24) fails where the estimate is still below ``alpha_a``.  (22)-(23)
  also write ``gamma`` for ``gamma_a``.  The corrected (24) uses the
  Lyapunov function of Theorem 1, ``V = 1/2 E^T P E + alpha_tilde^2/(2 gamma_a)``,
  and ``dV/dt <= -1/2 E^T W E + ...`` (twice this is the same statement for
  ``E^T P E + alpha_tilde^2/gamma_a``).
* **The integral in (17) and (25).**  ``int_0^T d e^{-s t} dt`` is
  ``d/s (1 - e^{-sT})``, not the printed ``d/s (1 - d e^{-sT})``; for
  ``delta > 1`` the printed value is smaller, negative at T = 0, and the
  printed (25) (or (17)) fails at T = 0 whatever the trajectory, by
  ``sum_i delta_i/sigma_i (1 - delta_i)``; for ``delta < 1`` it is larger and
  errs on the safe side.

The corrected inequalities use the smoothing terms the controller actually
applies, ``eps_i(t) = delta_i max(e^{-sigma_i t}, smoothing_floor)`` when the
controller has a ``smoothing_floor`` parameter (``delta_i e^{-sigma_i t}``
otherwise); on the paper's horizons the two agree.

How the quantities are evaluated:

* ``E = X - [yr, ..., yr^(n-1)]`` and ``alpha_hat`` from the response;
  ``dE/dt = dX/dt - [yr', ..., yr^(n)]`` and ``d alpha_hat/dt`` from the
  closed loop's right-hand side at each sample (not a finite difference);
* the true ``alpha`` (Theorem 1) is ``max ||theta(t)||`` and ``alpha_a``
  (Theorem 2) ``max ||[theta(t); d(t)]||`` over the horizon, on a grid ten
  times finer than the response's;
* the integrals by the trapezoidal rule on the response's samples.  An
  inequality *holds* when its margin (right side minus left side) is at least
  ``-tolerance`` at every sample; the tolerance is ``1e-9`` times the size of
  the terms, plus, for the integrated inequalities, the difference between
  the trapezoidal and Simpson's rule values of the same integrals (an
  estimate of the quadrature error).

Along the trajectory the preconditions are checked too
(``CertificateReport.preconditions``): Assumption 1 ``g >= b > 0``,
Assumption 2 as the proofs use it, ``|f| <= L + alpha ||phi||`` (Theorem 1)
or ``|f + d| <= L + alpha_a ||phi_a||`` (Theorem 2), and the design condition
((6) for Theorem 1; ``P = P^T > 0`` and ``W = -(A^T P + P A) > 0`` for
Theorem 2).

So are the hypotheses the theorems make of the loop itself
(``CertificateReport.hypotheses``), from its wiring and, where a block
stands in between, from the signals along the run: the controller reads
the plant's state X itself (state feedback: no observer or sensor between
them, or one that passes X unchanged at every sample); the plant receives
the controller's u (no actuator dynamics or saturation, or one that never
acts along the run); the disturbance is the plant's input d, exogenous (a
block without inputs, or none: d = 0; when the response does not record
it, d is what the plant received); the adaptation law is (10) or (20) (no
leakage, a projection never reached); and, not required, theta(t) known
(from ``scenario.design['theta']`` or the plant's ``theta``, never from a
scenario's name).  Where a required hypothesis does not hold the
inequalities are still evaluated, and each is marked ``outside`` the
theorem with what the loop has instead: a failure there says nothing
against the theorem.  The baselines' textbook designs make the same three
hypotheses of the wiring (their corrected certificates with the mismatch
``w`` take an actuator in: they stay inside behind one).

Controller kinds
----------------

The certificate of a loop is found by the ``kind`` its controller block
carries: :func:`check` calls the certificate function registered for that
kind (:func:`register`), with the loop and its response read once
(:class:`LoopRun`).  The toolbox registers ``'hinf'`` (Theorem 1,
:func:`~adaptive_hinf.hinf_controller`), ``'adaptive'`` (Theorem 2,
:func:`~adaptive_hinf.adaptive_controller`) and the kinds of
:mod:`adaptive_hinf.baselines`; a controller written outside the toolbox
(a block with ``kind``, ``order`` and the controllers' signals) gets its
certificate by registering a function for its kind, which :func:`check`
then completes with the hypotheses on the loop's wiring above.

The baselines
-------------

A loop whose controller comes from :mod:`adaptive_hinf.baselines` gets the
certificate its own textbook design claims, evaluated the same way (the
right-hand side for every derivative of a state, the same tolerances and
quadrature), as printed in the textbook and, where the textbook assumes
something the run violates, with the terms that a correct argument adds for
the actual run.  With ``s = B^T P E``, ``p_n = (B^T P)_n``,
``sigma = s / p_n`` (so ``sigma' = x_n' - v``, v of
:mod:`adaptive_hinf.baselines`) and ``w = f + g u + d - (f0 + g0 u)``
(``f0``, ``g0`` the nominal model's: what the model leaves in ``e_n'``):

=================================  ===========================================
key                                inequality
=================================  ===========================================
certainty equivalence
``'Lyapunov decrease'``            ``dV/dt <= -kd sigma^2``,
                                   ``V = h sigma^2/2 + theta_tilde^T Gamma^-1
                                   theta_tilde/2``, ``h = 1/g``,
                                   ``theta_tilde = theta_hat - theta(t)``
``'... corrected'``                ``dV/dt <= -kd sigma^2 + h sigma d
                                   + 1/2 (dh/dt)_t sigma^2 - theta_tilde^T
                                   Gamma^-1 theta'``
sliding mode
``'sliding condition'``            ``sigma sigma' <= -eta |sigma|`` where
                                   ``|s| > boundary_layer``
``'... corrected'``                ``... + |sigma| (Delta_f + Delta_d +
                                   Delta_g)``
``'boundary layer'``               ``|s(t)| <= max(boundary_layer,
                                   |s(0)| - p_n eta t)``
feedback linearisation
``'Lyapunov decrease'``            ``dV/dt <= -1/2 E^T W E``, ``V = 1/2 E^T P
                                   E``, ``A^T P + P A = -W``, ``W = I``
``'... corrected'``                ``dV/dt <= -1/2 E^T W E + s w``
linear H-infinity
``'dissipation'``                  ``dV/dt <= -1/2 E^T Q E + 1/2 rho^2 d^2``,
                                   ``V = 1/2 E^T P E``
``'... corrected'``                the same with ``w`` for ``d``
``'attenuation'``                  ``int E^T Q E <= 2 V(0) + rho^2 int d^2``
``'... corrected'``                the same with ``w`` for ``d``
=================================  ===========================================

How they follow from the blocks' templates:

* **Certainty equivalence.**  The regressor makes
  ``h v - (dh/dt)_X sigma/2 - h f = Y0 + Y theta`` exact, with
  ``(dh/dt)_X = grad_X h . X'`` the part of ``dh/dt`` through the state, so
  the law ``u = Y0 + Y theta_hat - kd sigma`` gives
  ``h sigma' + (dh/dt)_X sigma/2 = Y theta_tilde - kd sigma + h d`` and the
  update ``theta_hat' = -Gamma Y^T sigma`` cancels ``sigma Y theta_tilde``:
  ``dV/dt = -kd sigma^2 + h sigma d + 1/2 (dh/dt)_t sigma^2 - theta_tilde^T
  Gamma^-1 theta'``, an identity (the corrected certificate holds with
  equality, to round-off).  ``(dh/dt)_t`` is the part through the
  parameters (for the cart, ``h = (m_c + m_p) 4l/(3 cos x1) - m_p l cos
  x1`` moves with the masses; zero for Genesio-Tesi, ``h = 1``).  The
  textbook drops the last three terms: constant theta and ``d = 0``, the
  preconditions ``'theta constant'`` and ``'d = 0'``.  theta(t) is the
  plant's own (``[m_c + m_p, m_p]`` from its ``cart_mass`` and
  ``pole_mass``, ``[a, b, c]`` for Genesio-Tesi: the ``parameters`` of
  :class:`~adaptive_hinf.ControlAffinePlant`) or the ``theta`` given;
  ``theta'``, ``dh/dt`` and ``(dh/dt)_t`` by central differences (step
  1e-6 s), whose error estimate joins the tolerance.
* **Sliding mode.**  Outside the layer ``u = -k sgn(s)/b`` with
  ``k = L + alpha ||phi|| + D + |v| + eta``, so
  ``sigma sigma' = sigma (f + d - v) - |sigma| k g/b
  <= -eta |sigma| + |sigma| (Delta_f + Delta_d + Delta_g)`` with
  ``Delta_f = max(0, |f| - L - alpha ||phi||)``,
  ``Delta_d = max(0, |d| - D)``, ``Delta_g = k max(0, 1 - g/b)``: zero
  when the preconditions hold (``'Assumption 1'`` ``g >= b > 0``,
  ``'Assumption 2'`` ``|f| <= L + alpha ||phi||`` with the design's alpha,
  ``'|d| <= D'``; ``'||theta|| <= alpha'`` too when ``theta`` is given).
  Then ``d|sigma|/dt <= -eta`` outside the layer, which is reached by
  ``t = (|s(0)| - boundary_layer)/(p_n eta)`` and never left: the
  ``'boundary layer'`` bound (the textbook's; no corrected version, since a
  violated precondition lets the layer be left).
* **Feedback linearisation.**  ``g0 u = yr^(n) - f0 - K^T E`` leaves
  ``E' = A E + B w``, ``A = Lambda - B K^T``; ``dV/dt = -1/2 E^T W E + s w``
  with P from the Lyapunov equation (an identity).  The textbook's
  ``w = 0`` needs the preconditions ``'nominal model'`` (``w = d``) and
  ``'d = 0'``.
* **Linear H-infinity.**  ``g0 u = yr^(n) - f0 - K^T E - s/(2r)`` leaves
  ``E' = (A - B B^T P/(2r)) E + B w``; (6) for the block's P, Q, rho, r
  (the precondition ``'(6)'``) gives
  ``dV/dt <= -1/2 E^T Q E - s^2/(2 rho^2) + s w <= -1/2 E^T Q E
  + 1/2 rho^2 w^2`` and, integrated (``V(T) >= 0``), the attenuation.  The
  textbook's ``w = d`` holds for the nominal model only (precondition
  ``'nominal model'``); the corrected certificate attenuates ``w``, which
  carries the model mismatch: the note gives ``int w^2 / int d^2``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import control as ct
import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import cumulative_simpson, cumulative_trapezoid

from ._checks import add_entry, check_positive
from ._fused import fuse
from .design import (
    check_riccati_inequality,
    check_symmetric_positive_definite,
    closed_loop_matrix,
    companion,
    solve_lyapunov,
)
from .plants import (
    ControlAffinePlant,
    paper_cart_mass,
    paper_genesio_tesi_theta,
    paper_pole_mass,
)
from .simulate import output_signal

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["Certificate", "CertificateReport", "check", "paper_theta", "LoopRun",
           "ControllerKind", "register", "unregister", "registered"]

_ROUNDOFF = 1e-9
_DENSE = 10


@dataclass
class Certificate:
    """One inequality evaluated along a trajectory.

    Made by :func:`~adaptive_hinf.certificates.check` (the values of a
    :class:`~adaptive_hinf.certificates.CertificateReport` and of its
    ``preconditions``); the fields are kept as attributes of the same names.

    Parameters
    ----------
    label : str
        The paper's equation label (``'(16)'``) or, for a baseline, the name
        of its textbook property (``'dissipation'``), with ``' corrected'``
        for the version a correct proof gives.
    statement : str
        The inequality in words and symbols.
    holds : bool
        Whether ``margin >= -tolerance`` at every sample.
    worst_margin : float
        The smallest margin (right side minus left side).
    where : float or None
        The time (s) of the worst margin (None for a condition that does not
        depend on time).
    time, lhs, rhs, margin, tolerance : numpy.ndarray
        Per sample: the time (s), both sides, their difference (right minus
        left) and the rounding tolerance.
    note : str, optional
        What the evaluation used, or why the inequality fails; default ``''``.
    outside : str, optional
        Empty (the default) when the loop meets the hypotheses of the theorem (or of the
        textbook design) the inequality comes from; otherwise which of them
        it does not meet (``CertificateReport.hypotheses``): the inequality
        is still evaluated, but it is then outside the theorem, and a failure
        says nothing against the theorem.

    Attributes
    ----------
    fraction_violated : float
        (property) Fraction of the samples at which ``margin < -tolerance``.

    See Also
    --------
    adaptive_hinf.certificates.check : evaluates the certificates of a run.
    adaptive_hinf.certificates.CertificateReport : the dict they are kept in.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.scenario("genesio_tesi")
    >>> cert = ah.certificates.check(s, s.simulate(T=10.0))["(25)"]
    >>> cert.label, cert.holds, round(cert.worst_margin, 6), cert.where
    ('(25)', False, -40.0, 0.0)
    >>> cert.time.shape == cert.margin.shape
    True
    >>> print(cert)
    (25): FAILS at 30% of the samples; worst margin -40 at t = 0 s
    """

    label: str
    statement: str
    holds: bool
    worst_margin: float
    where: float | None
    time: np.ndarray = field(repr=False)
    lhs: np.ndarray = field(repr=False)
    rhs: np.ndarray = field(repr=False)
    margin: np.ndarray = field(repr=False)
    tolerance: np.ndarray = field(repr=False)
    note: str = ""
    outside: str = ""

    @classmethod
    def from_sides(cls, label: str, statement: str, time: ArrayLike, lhs: ArrayLike,
                   rhs: ArrayLike, tolerance: ArrayLike | None = None, *,
                   note: str = "") -> Certificate:
        """The certificate ``lhs <= rhs`` evaluated at every sample.

        The margin is ``rhs - lhs``; the inequality holds where the margin
        is at least ``-tolerance`` at every sample (a non-finite margin
        fails).

        Parameters
        ----------
        label : str
            The certificate's label (its key in the report).
        statement : str
            The inequality in words and symbols.
        time : array_like
            The samples (s).
        lhs, rhs : array_like
            Both sides per sample (or scalars, broadcast).
        tolerance : array_like, optional
            The tolerance per sample (or a scalar); default the round-off
            tolerance of :func:`check`, ``1e-9 (1 + |lhs| + |rhs|)``.
        note : str, optional
            What the evaluation used; default ``''``.

        Returns
        -------
        Certificate
            With the worst margin and its time.

        See Also
        --------
        adaptive_hinf.certificates.register : Certificate functions return these.

        Examples
        --------
        >>> import numpy as np
        >>> import adaptive_hinf as ah
        >>> t = np.linspace(0.0, 1.0, 11)
        >>> c = ah.certificates.Certificate.from_sides("decay", "e^-t <= 1", t, np.exp(-t), 1.0)
        >>> c.holds, float(c.worst_margin), c.where
        (True, 0.0, 0.0)
        """
        t = np.asarray(time, dtype=float)
        lhs_ = np.broadcast_to(np.asarray(lhs, dtype=float), t.shape)
        rhs_ = np.broadcast_to(np.asarray(rhs, dtype=float), t.shape)
        tol = _ptol(lhs_, rhs_) if tolerance is None else tolerance
        return _cert(label, statement, t, lhs_, rhs_, tol, note=note)

    @property
    def fraction_violated(self) -> float:
        """Fraction of the samples at which the inequality fails.

        The samples at which ``margin < -tolerance``, in [0, 1]; for a
        condition that does not depend on time (no samples), 0 when it holds
        and 1 when it does not.

        See Also
        --------
        adaptive_hinf.certificates.check : Evaluates the certificates.
        CertificateReport.summary : This fraction for every certificate.

        Examples
        --------
        >>> import numpy as np
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("genesio_tesi")
        >>> r = ah.simulate(s.system, np.linspace(0, 10, 101), s.initial_state)
        >>> cert = ah.certificates.check(s, r)["(25)"]
        >>> cert.holds, round(cert.fraction_violated, 2)
        (False, 0.31)
        """
        if self.margin.size == 0:
            return 0.0 if self.holds else 1.0
        return float(np.mean(self.margin < -self.tolerance))

    def __str__(self) -> str:
        at = "" if self.where is None else f" at t = {self.where:.4g} s"
        if self.holds:
            verdict = "holds"
        elif self.where is None:
            verdict = "FAILS"
        else:
            verdict = f"FAILS at {100 * self.fraction_violated:.2g}% of the samples"
        text = f"{self.label}: {verdict}; worst margin {self.worst_margin:.4g}{at}"
        if self.outside:
            text += f" [outside: {self.outside}]"
        return text


@dataclass(frozen=True)
class Hypothesis:
    """One hypothesis of a theorem (or of a baseline's textbook design),
    judged on the loop and its run (``CertificateReport.hypotheses``).

    Attributes
    ----------
    label : str
        ``'state feedback'``, ``'ideal actuator'``, ``'disturbance d'``,
        ``'adaptation law'``, ``'theta known'``.
    statement : str
        The hypothesis in words.
    holds : bool
        Whether the loop meets it.
    reason : str
        What was found: the wiring, the signals compared, where values came
        from; why it does not hold.
    required : bool
        Whether the inequalities rest on it: a required hypothesis that
        does not hold marks them ``outside`` the theorem.
    found : str
        What the loop has instead, in a few words (the wiring: ``'x[0] <-
        observer.xhat[0]'``, ``'controller.u -> lag (1 state) -> plant.u'``),
        what ``Certificate.outside`` quotes.
    """

    label: str
    statement: str
    holds: bool
    reason: str
    required: bool = True
    found: str = ""

    def __str__(self) -> str:
        verdict = "holds" if self.holds else ("DOES NOT HOLD" if self.required
                                              else "does not hold (not required)")
        return f"hypothesis {self.label}: {verdict}; {self.reason}"


class CertificateReport(dict):
    """The result of :func:`check`: a dict ``label -> Certificate``.

    Made empty and filled by :func:`~adaptive_hinf.certificates.check`;
    ``str(report)`` lists the unmet hypotheses, then every certificate, one a
    line.

    Attributes
    ----------
    kind : str
        The controller's kind, whose registered certificate made the report
        (``'hinf'``, ``'adaptive'``, a baseline's, or one registered with
        :func:`~adaptive_hinf.certificates.register`).
    theorem : int or None
        1 or 2; None for a baseline controller (or another kind).
    baseline : str or None
        The baseline's ``kind`` (``'certainty_equivalence'``,
        ``'sliding_mode'``, ``'feedback_linearizing'``, ``'linear_hinf'``);
        None for Theorem 1 or 2.
    alpha : float
        The ``alpha`` (Theorem 1) or ``alpha_a`` (Theorem 2) used in V; the
        sliding mode's design alpha; NaN for the other baselines.
    alpha_source : str
        Where ``alpha`` came from.
    preconditions : dict
        ``'Assumption 1'``, ``'Assumption 2'`` (along the trajectory) and the
        design condition (``'(6)'`` or ``'P, W'``), each a :class:`Certificate`;
        for a baseline, the assumptions of its textbook design (module
        docstring).
    hypotheses : dict
        The hypotheses of the theorem (or textbook design) on the loop
        itself, each with ``.label``, ``.statement``, ``.holds``,
        ``.reason`` and ``.required``: ``'state feedback'`` (the controller
        reads the plant's state X itself: no sensor or observer between
        them, or one that passes X unchanged at every sample),
        ``'ideal actuator'`` (the plant receives the controller's u: no
        actuator dynamics or saturation, or one that passes u unchanged at
        every sample), ``'disturbance d'`` (the disturbance enters as the
        plant's input d, from a signal source or not at all, d = 0); for
        Theorems 1 and 2 also ``'adaptation law'`` ((10) or (20): no
        leakage, the projection never reached) and ``'theta known'`` (the
        true theta(t) or alpha given, not required: without it alpha is the
        smallest for which Assumption 2 holds along the run).
    outside : str
        (property) Why the loop is outside the theorem; empty when it is not.
    samples : int
        Number of samples of the response.
    signals : dict
        The signals the inequalities are made of, per sample: ``'t'``, ``'E'``
        (n x samples), ``'alpha_hat'``, ``'s'`` (``B^T P E``), ``'V'`` and
        ``'Vdot'`` (the printed Lyapunov function, (12) or (21), and its
        derivative from the right-hand side), ``'V_half'`` and ``'Vdot_half'``
        (``1/2 E^T P E + (alpha - alpha_hat)^2/(2 gamma)``), ``'Delta_M'``,
        ``'eps1'``, ``'eps2'``, ``'d'`` (the plant's input d).  For a
        baseline: ``'t'``, ``'E'`` and its own (``'V'``, ``'Vdot'``;
        ``'sigma'``, ``'theta'``, ``'theta_hat'``, ``'h'`` ...; ``'w'``,
        ``'s'``).

    See Also
    --------
    adaptive_hinf.certificates.check : makes the report.
    adaptive_hinf.certificates.Certificate : the values of the dict.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.scenario("genesio_tesi")
    >>> report = ah.certificates.check(s, s.simulate(T=2.0))
    >>> report.theorem, sorted(report.preconditions)
    (2, ['Assumption 1', 'Assumption 2', 'P, W'])
    >>> report.outside
    ''
    >>> [row["label"] for row in report.summary()][:3]
    ['Assumption 1', 'Assumption 2', 'P, W']
    """

    kind: str
    theorem: int | None
    baseline: str | None = None
    alpha: float
    alpha_source: str
    preconditions: dict
    hypotheses: dict
    samples: int
    signals: dict

    @property
    def outside(self) -> str:
        """Why the loop is outside the theorem: the required hypotheses it does not meet.

        Empty when every required hypothesis of ``hypotheses`` holds;
        otherwise ``'label: reason'`` of each that does not, joined by
        ``'; '`` (every inequality is then marked ``outside`` too).

        See Also
        --------
        CertificateReport.summary : Each certificate's own ``outside``.
        adaptive_hinf.certificates.check : Judges the hypotheses.

        Examples
        --------
        An adaptation law with leakage is not the printed law (10):

        >>> import numpy as np
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("cart_pendulum_case1_rho1")
        >>> leak = ah.closed_loop(**dict(s.blocks,
        ...                              adaptation=ah.adaptation_law(0.5, leakage=0.1)))
        >>> r = ah.simulate(leak, np.linspace(0, 0.5, 51),
        ...                 ah.initial_state(leak, {"plant": [0.05, 0.0]}))
        >>> ah.certificates.check(leak, r, rho=1.0).outside.split(":")[0]
        'adaptation law'
        >>> ah.certificates.check(s, r).outside        # the paper's loop meets them all
        ''
        """
        return "; ".join(f"{h.label}: {h.reason}" for h in getattr(self, "hypotheses", {})
                         .values() if h.required and not h.holds)

    def summary(self) -> list[dict]:
        """The report as a table: one row per certificate, preconditions first.

        Returns
        -------
        list of dict
            One ``dict`` per certificate, the ``preconditions`` then the
            inequalities: ``'kind'`` (``'precondition'`` or
            ``'inequality'``), ``'label'``, ``'holds'``, ``'worst_margin'``,
            ``'where_s'`` (the time of the worst margin, s, or None),
            ``'fraction_violated'`` and ``'outside'`` (why it is outside the
            theorem; empty when it is not).

        See Also
        --------
        Certificate.fraction_violated : The fraction in each row.
        CertificateReport.outside : Why the whole loop is outside the theorem.

        Examples
        --------
        >>> import numpy as np
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("cart_pendulum_case1_rho1")
        >>> r = ah.simulate(s.system, np.linspace(0, 0.5, 51), s.initial_state)
        >>> rows = ah.certificates.check(s, r).summary()
        >>> [(row["kind"], row["label"], row["holds"]) for row in rows[2:4]]
        [('precondition', '(6)', True), ('inequality', '(16)', True)]
        """
        rows = []
        for group, certs in (("precondition", self.preconditions), ("inequality", self)):
            for c in certs.values():
                rows.append({"kind": group, "label": c.label, "holds": c.holds,
                             "worst_margin": c.worst_margin, "where_s": c.where,
                             "fraction_violated": c.fraction_violated,
                             "outside": c.outside})
        return rows

    def __str__(self) -> str:
        unmet = [str(h) for h in getattr(self, "hypotheses", {}).values() if not h.holds]
        return "\n".join([*unmet, *(str(c) for c in (*self.preconditions.values(),
                                                     *self.values()))])


def paper_theta(name: str) -> Callable[[float], np.ndarray] | None:
    """theta(t) of the paper's examples, by scenario name, or None.

    ``'cart_pendulum...'``: ``eta(t) = m_p(t)/(m_c(t) + m_p(t))`` with the
    masses of Sect. 4.1; ``'genesio_tesi...'``: ``[6 sin t, 2(1 + cos t),
    1.2 - sin t]`` of Sect. 4.2.

    Parameters
    ----------
    name : str
        A scenario name; only its prefix (``'cart_pendulum'`` or
        ``'genesio_tesi'``) is read.

    Returns
    -------
    callable or None
        ``theta(t) -> numpy.ndarray`` (t in s; one value for the
        cart-pendulum, three for Genesio-Tesi), or None for any other name.

    See Also
    --------
    adaptive_hinf.certificates.check : takes it as ``theta``.
    adaptive_hinf.paper.scenario : the scenarios these names belong to.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> theta = ah.certificates.paper_theta("cart_pendulum_case1_rho1")
    >>> theta(0.0).round(4)       # 0.25 / (1 + 0.25)
    array([0.2])
    """
    if name.startswith("cart_pendulum"):
        def eta(t):
            mp = paper_pole_mass(t)
            return np.array([mp / (paper_cart_mass(t) + mp)])
        return eta
    if name.startswith("genesio_tesi"):
        return paper_genesio_tesi_theta
    return None


# --- the closed loop's parts ---------------------------------------------

def _block_index(system, block) -> int:
    for k, b in enumerate(system.syslist):
        if b is block:
            return k
    raise ValueError(f"block {block.name!r} is not part of {system.name}")


def _sources(system, block, label: str) -> tuple[list[tuple[Any, int, float]], bool]:
    """What drives the input ``label`` of ``block`` in ``system``: a list of
    (source block, its output index, gain) from the connection map, and
    whether an external input of the loop drives it too.  An input not in
    ``block.input_labels`` has no sources."""
    if label not in block.input_labels:
        return [], False
    row = system.input_offset[_block_index(system, block)] + block.input_labels.index(label)
    cmap = np.asarray(system.connect_map)
    found = []
    for k, b in enumerate(system.syslist):
        off = system.output_offset[k]
        for j in range(b.noutputs):
            gain = float(cmap[row, off + j])
            if gain != 0.0:
                found.append((b, j, gain))
    external = bool(np.any(np.asarray(system.input_map)[row] != 0))
    return found, external


def _single_source(system, block, label):
    """The one block driving ``block.label`` with gain 1 (no external input),
    else None."""
    found, external = _sources(system, block, label)
    if len(found) == 1 and not external and found[0][2] == 1.0:
        return found[0][0]
    return None


def _is_controller(block) -> bool:
    """A controller block in a loop: one with ``tracking_controller = True``
    (the theorems', the baselines', a user's for :func:`adaptive_hinf.closed_loop`),
    or one carrying a ``kind`` and an output ``u``."""
    return (getattr(block, "tracking_controller", False) is True
            or (isinstance(getattr(block, "kind", None), str) and "u" in block.output_labels))


def _roles(scenario):
    """(system, blocks by role, name, design dict) of a Scenario or a loop.

    In a loop given as a system the controller is found by its attributes
    (``tracking_controller`` or ``kind``) and the plant by type; the
    adaptation law, the disturbance and the reference by what they are wired
    to (the block driving the controller's ``alpha_hat``, the plant's ``d``,
    the controller's ``yr[0]``), else by their signals."""
    if isinstance(scenario, ct.InterconnectedSystem):
        system, design, name = scenario, {}, scenario.name
        blocks = {}
        for b in system.syslist:
            if isinstance(b, ControlAffinePlant):
                blocks["plant"] = b
            elif _is_controller(b):
                blocks["controller"] = b
            elif b.ninputs == 0 and b.output_labels == ["d"]:
                blocks["disturbance"] = b
            elif b.ninputs == 0 and b.output_labels and b.output_labels[0] == "yr[0]":
                blocks["reference"] = b
            elif b.ninputs == 1 and b.nstates == 1:
                blocks["adaptation"] = b
        ctrl, plant = blocks.get("controller"), blocks.get("plant")
        if ctrl is not None:
            src = _single_source(system, ctrl, "alpha_hat")
            if src is not None and src.nstates >= 1:
                blocks["adaptation"] = src
            src = _single_source(system, ctrl, "yr[0]")
            if src is not None and src.ninputs == 0:
                blocks["reference"] = src
        if plant is not None:
            src = _single_source(system, plant, "d")
            if src is not None and src.ninputs == 0:
                blocks["disturbance"] = src
    else:
        system = getattr(scenario, "system", None)
        blocks = dict(getattr(scenario, "blocks", {}))
        design = dict(getattr(scenario, "design", {}) or {})
        name = getattr(scenario, "name", "")
        if not isinstance(system, ct.InterconnectedSystem):
            raise ValueError("scenario must be a Scenario or a closed loop from "
                             "adaptive_hinf.closed_loop")
    if not system.isctime():
        raise ValueError(f"{system.name} is a discrete-time loop (dt = {system.dt}): the "
                         "theorems and the baselines' designs are continuous-time, their "
                         "inequalities are not checked on a sampled loop")
    if system.ninputs != 0:
        raise ValueError(f"{system.name} has {system.ninputs} external inputs "
                         f"{system.input_labels}: the certificates take a closed loop "
                         "without inputs (as adaptive_hinf.closed_loop makes it), every "
                         "signal generated by a block of the loop")
    for role in ("plant", "controller"):
        if role not in blocks:
            raise ValueError(f"no {role} block found in {system.name}")
    if not isinstance(blocks["plant"], ControlAffinePlant):
        raise ValueError("the plant must be a ControlAffinePlant (it supplies f and g)")
    return system, blocks, name, design


def _params(block, override):
    p = dict(block.params)
    for k, v in (override or {}).items():
        if k in p:
            p[k] = v
    return p


def _state_slice(system, block):
    off = 0
    for b in system.syslist:
        if b is block:
            return slice(off, off + b.nstates)
        off += b.nstates
    raise ValueError(f"block {block.name!r} is not part of {system.name}")


def _rhs_function(system, params):
    fused, _ = fuse(system, params)
    if fused is not None:
        return fused.rhs
    system._update_params(params)
    u0 = np.zeros(0)
    return lambda t, x: system._rhs(t, x, u0)


# --- smoothing terms and their integrals ---------------------------------

def _printed_integral(delta, sigma, T):
    """``delta/sigma (1 - delta e^{-sigma T})`` as printed in (17)/(25)."""
    if sigma == 0:          # the printed formula is undefined; its intent is delta T
        return delta * T
    return delta / sigma * (1.0 - delta * np.exp(-sigma * T))


def _eps(delta, sigma, floor, t):
    return delta * np.maximum(np.exp(-sigma * t), floor)


def _eps_integral(delta, sigma, floor, T):
    """Exact ``int_0^T delta max(e^{-sigma t}, floor) dt``."""
    if sigma == 0:
        return delta * T
    tstar = math.inf if floor <= 0 else -math.log(floor) / sigma
    T1 = np.minimum(T, tstar)
    return delta / sigma * (1.0 - np.exp(-sigma * T1)) + delta * floor * np.maximum(T - tstar, 0)


# --- certificates and integrals ---------------------------------------------

def _cert(label, statement, t, lhs, rhs, tol, note="", timed=True):
    lhs, rhs = np.asarray(lhs, float), np.asarray(rhs, float)
    margin = rhs - lhs
    tol = np.broadcast_to(np.asarray(tol, float), margin.shape).copy()
    bad = ~np.isfinite(margin)
    m = np.where(bad, -np.inf, margin)
    k = int(np.argmin(m))
    holds = bool(np.all(m >= -tol))
    return Certificate(label, statement, holds, float(m[k]),
                       float(t[k]) if timed else None, t, lhs, rhs, margin, tol, note)


def _quad(y, t):
    """Cumulative trapezoid integral of y over t and an error estimate."""
    trap = cumulative_trapezoid(y, t, initial=0.0)
    if t.size >= 3:
        simp = cumulative_simpson(y, x=t, initial=0.0)
        err = np.abs(trap - simp)
    else:
        err = np.zeros_like(trap)
    return trap, err


# --- the quantities along the trajectory, computed once -----------------------

@dataclass
class _Trajectory:
    """What the inequalities are made of, per sample, computed once by
    ``_trajectory``.

    ``E``, ``Edot`` (n x samples) and ``a_hat``, ``a_dot`` (alpha_hat and its
    derivative, from the closed loop's right-hand side); ``d``, ``yr_n``
    (``yr^(n)``); the plant's ``f``, ``g`` and the bounds' ``L``, ``phin``
    (``||phi||``, or ``||phi_a||`` for Theorem 2), ``b``, with ``f_unc`` the
    term Assumption 2 bounds (``f``, or ``f + d`` for Theorem 2); the gains
    ``K``, ``P`` (``Ps`` its symmetric part), ``A = Lambda - B K^T`` and
    ``W = -(A^T P + P A)`` (Theorem 2's); the controller's parameters, the
    smoothing terms' ``delta_i``, ``sigma_i`` and floor, the adaptation gain;
    ``alpha`` and its source; then the terms several inequalities share:
    ``a_tilde = alpha - alpha_hat``, ``ePe = E^T P E``, ``ePedot = E^T P dE/dt``,
    the Lyapunov function of Theorem 1 ``V_half`` and its derivative
    ``Vdot_half``, ``s = B^T P E``, ``delta_M``, the smoothing terms as printed
    (``e1p``, ``e2p``) and as applied (``e1``, ``e2``), their exact integrals
    (``I_e1``, ``I_e2``) and the printed ones (``P_e1``, ``P_e2``), the
    integral of ``Delta_M`` with its error estimate.
    """

    theorem: _Theorem
    design: dict
    params: dict
    prefix: str
    t: np.ndarray
    E: np.ndarray
    Edot: np.ndarray
    a_hat: np.ndarray
    a_dot: np.ndarray
    d: np.ndarray
    yr_n: np.ndarray
    f: np.ndarray
    g: np.ndarray
    L: np.ndarray
    phin: np.ndarray
    b: np.ndarray
    f_unc: np.ndarray
    n: int
    K: np.ndarray
    P: np.ndarray
    Ps: np.ndarray
    A: np.ndarray
    W: np.ndarray
    d1: float
    s1: float
    d2: float
    s2: float
    floor: float
    gamma: float
    alpha: float
    alpha_source: str
    a_tilde: np.ndarray
    ePe: np.ndarray
    ePedot: np.ndarray
    V_half: np.ndarray
    Vdot_half: np.ndarray
    s: np.ndarray
    delta_M: np.ndarray
    e1p: np.ndarray
    e2p: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    I_e1: np.ndarray
    I_e2: np.ndarray
    P_e1: np.ndarray
    P_e2: np.ndarray
    I_dM: np.ndarray
    err_dM: np.ndarray
    eps_note: str


def _form(E: np.ndarray, M: np.ndarray, Y: np.ndarray | None = None) -> np.ndarray:
    """``E^T M Y`` per sample (``Y = E`` by default)."""
    return np.einsum("it,ij,jt->t", E, M, E if Y is None else Y)


def _ptol(*terms) -> np.ndarray:
    """The round-off tolerance: ``1e-9 (1 + sum |term|)``."""
    return np.asarray(_ROUNDOFF * (1.0 + sum(np.abs(x) for x in terms)))


@dataclass
class LoopRun:
    """A closed loop and one of its responses, read once: what every certificate reads.

    Made by :func:`~adaptive_hinf.certificates.check` (or
    :meth:`LoopRun.of`) and given to the certificate function of the
    controller's kind (:func:`~adaptive_hinf.certificates.register`); every
    array has one column (or entry) per sample of the response.  The
    fields are kept as attributes of the same names.

    Parameters
    ----------
    system : control.InterconnectedSystem
        The closed loop.
    blocks : dict
        Its blocks by role: ``'plant'``, ``'controller'``, and those found of
        ``'adaptation'``, ``'reference'``, ``'disturbance'``, ...
    name : str
        The scenario's (or the loop's) name.
    design : dict
        The scenario's design values (``rho``, ``Q``, ``theta``, ...); empty
        for a loop given as a system.
    override : dict
        The response's parameter values (they override the blocks').
    response : control.TimeResponseData
        The response.
    n : int
        The plant's order.
    t : numpy.ndarray
        The samples (s), from 0.
    xs, dx : numpy.ndarray
        The loop's states and their derivatives from the loop's right-hand
        side (states x samples).
    X : numpy.ndarray
        The plant's state (n x samples).
    yr : numpy.ndarray
        The reference and its derivatives, ``yr[k]`` the k-th (n + 1 rows).
    d : numpy.ndarray
        The plant's input d; ``d_source`` says where it came from.
    E, Edot : numpy.ndarray
        ``E = X - [yr, ..., yr^(n-1)]`` and its derivative (from ``dx``).
    f, g : numpy.ndarray
        The plant's ``f(X, t)`` and ``g(X, t)``.
    d_source : str
        Where ``d`` came from.

    See Also
    --------
    adaptive_hinf.certificates.register : The certificate functions that read it.
    adaptive_hinf.certificates.check : Makes it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.scenario("genesio_tesi")
    >>> run = ah.certificates.LoopRun.of(s, s.simulate(T=1.0))
    >>> run.n, run.E.shape == (3, run.t.size), run.blocks["controller"].kind
    (3, True, 'adaptive')
    """

    system: ct.InterconnectedSystem
    blocks: dict
    name: str
    design: dict
    override: dict
    response: ct.TimeResponseData
    n: int
    t: np.ndarray
    xs: np.ndarray
    dx: np.ndarray
    X: np.ndarray
    yr: np.ndarray
    d: np.ndarray
    E: np.ndarray
    Edot: np.ndarray
    f: np.ndarray
    g: np.ndarray
    d_source: str = ""
    _io: tuple[np.ndarray, np.ndarray] | None = field(default=None, init=False, repr=False)

    @classmethod
    def of(cls, scenario: Scenario | ct.InterconnectedSystem,
           response: ct.TimeResponseData | None = None) -> LoopRun:
        """Read a loop and its response, as :func:`check` does.

        Parameters
        ----------
        scenario : Scenario or control.InterconnectedSystem
            A scenario or a closed loop, as for :func:`check`.
        response : control.TimeResponseData, optional
            A response of it with its states; default ``scenario.simulate()``.

        Returns
        -------
        LoopRun
            The loop's blocks and the signals along the response.

        Raises
        ------
        ValueError
            As :func:`check`, for a loop or a response it does not take.

        See Also
        --------
        adaptive_hinf.certificates.check : Reads the loop the same way.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("genesio_tesi")
        >>> run = ah.certificates.LoopRun.of(s, s.simulate(T=1.0))
        >>> float(run.t[0]), run.X.shape[0]
        (0.0, 3)
        """
        return _run(scenario, response)

    def _signals(self) -> tuple[np.ndarray, np.ndarray]:
        """(inputs, outputs) of all blocks, stacked as the loop's connection
        map orders them, one column per sample (python-control's evaluation
        of the loop, computed on first use)."""
        if self._io is None:
            self._io = _loop_io(self.system, self.override, self.t, self.xs)
        return self._io

    def inputs_of(self, block: ct.InputOutputSystem) -> np.ndarray:
        """The inputs of a block of the loop at every sample.

        Parameters
        ----------
        block : control.InputOutputSystem
            A block of the loop (one of ``blocks``).

        Returns
        -------
        numpy.ndarray
            ``block.ninputs x samples``, in the order of ``block.input_labels``.

        Raises
        ------
        ValueError
            For a block not part of the loop.

        See Also
        --------
        LoopRun.outputs_of : Its outputs.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("genesio_tesi")
        >>> run = ah.certificates.LoopRun.of(s, s.simulate(T=1.0))
        >>> ctrl = run.blocks["controller"]
        >>> bool((run.inputs_of(ctrl)[0] == run.X[0]).all())     # x[0] is the plant's
        True
        """
        k = _block_index(self.system, block)
        off = self.system.input_offset[k]
        return self._signals()[0][off:off + block.ninputs]

    def outputs_of(self, block: ct.InputOutputSystem) -> np.ndarray:
        """The outputs of a block of the loop at every sample.

        Parameters
        ----------
        block : control.InputOutputSystem
            A block of the loop (one of ``blocks``).

        Returns
        -------
        numpy.ndarray
            ``block.noutputs x samples``, in the order of ``block.output_labels``.

        Raises
        ------
        ValueError
            For a block not part of the loop.

        See Also
        --------
        LoopRun.inputs_of : Its inputs.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("genesio_tesi")
        >>> run = ah.certificates.LoopRun.of(s, s.simulate(T=1.0))
        >>> run.outputs_of(run.blocks["controller"]).shape == (3, run.t.size)
        True
        """
        k = _block_index(self.system, block)
        off = self.system.output_offset[k]
        return self._signals()[1][off:off + block.noutputs]

    def states_of(self, block: ct.InputOutputSystem) -> tuple[np.ndarray, np.ndarray]:
        """The states of a block of the loop and their derivatives at every sample.

        Parameters
        ----------
        block : control.InputOutputSystem
            A block of the loop (one of ``blocks``).

        Returns
        -------
        tuple of numpy.ndarray
            ``(x, dx/dt)``, each ``block.nstates x samples``; the derivatives
            from the loop's right-hand side.

        Raises
        ------
        ValueError
            For a block not part of the loop.

        See Also
        --------
        LoopRun.inputs_of : Its inputs.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> s = ah.paper.scenario("genesio_tesi")
        >>> run = ah.certificates.LoopRun.of(s, s.simulate(T=1.0))
        >>> a_hat, a_dot = run.states_of(run.blocks["adaptation"])
        >>> a_hat.shape == (1, run.t.size), bool((a_dot >= 0).all())
        (True, True)
        """
        sl = _state_slice(self.system, block)
        return self.xs[sl], self.dx[sl]


def _loop_io(system, params, t, xs) -> tuple[np.ndarray, np.ndarray]:
    """Every block's inputs and outputs at the samples (python-control's own
    evaluation of the interconnection)."""
    system._update_params(params)
    u0 = np.zeros(0)
    U, Y = [], []
    with np.errstate(all="ignore"):
        for k, tk in enumerate(t):
            ulist, ylist = system._compute_static_io(tk, xs[:, k], u0)
            U.append(np.asarray(ulist, dtype=float))
            Y.append(np.asarray(ylist, dtype=float)[:system.connect_map.shape[1]])
    return np.array(U).T, np.array(Y).T


def _run(scenario, response, roles=None) -> LoopRun:
    """Read the blocks (``roles``, from ``_roles``, found unless given) and the
    response, evaluate the right-hand side and the plant's ``f`` and ``g`` at
    every sample."""
    system, blocks, name, design = _roles(scenario) if roles is None else roles
    if response is None:
        if not hasattr(scenario, "simulate"):
            raise ValueError("give the response of the closed loop")
        response = scenario.simulate()
    plant, ctrl = blocks["plant"], blocks["controller"]
    states = getattr(response, "states", None)
    if states is None or np.asarray(states).shape[0] != system.nstates:
        raise ValueError(f"the response must carry the {system.nstates} states of "
                         f"{system.name}")
    t = np.asarray(response.time, dtype=float)
    if t.size < 2 or t[0] != 0.0:
        raise ValueError("the response must start at t = 0 and have at least two samples "
                         "(the theorems integrate from t = 0)")
    xs = np.asarray(states, dtype=float)
    override = response.params
    n = int(getattr(ctrl, "order", plant.nstates))

    # Signals: X from the states; yr, d from the outputs (what the controller
    # and the plant receive when the response does not record them).
    X = xs[_state_slice(system, plant)]
    run = LoopRun(system, blocks, name, design, override, response, n, t, xs, xs, X, xs, xs,
               xs, xs, xs, xs)
    labels = list(response.output_labels)
    if all(f"yr[{k}]" in labels for k in range(n + 1)):
        yr = np.array([output_signal(response, f"yr[{k}]") for k in range(n + 1)])
    else:
        yr = np.array([run.inputs_of(ctrl)[ctrl.input_labels.index(f"yr[{k}]")]
                       for k in range(n + 1)])
    found, _ = _sources(system, plant, "d")
    if "d" in labels:
        d, run.d_source = output_signal(response, "d"), "the response's output d"
    elif not found:
        d, run.d_source = np.zeros_like(t), "d = 0: the plant's input d is not connected"
    else:
        d = run.inputs_of(plant)[plant.input_labels.index("d")]
        run.d_source = ("the plant's input d evaluated along the run (the response records "
                        "no output d)")
    E = X - yr[:n]
    rhs = _rhs_function(system, override)
    dx = np.array([rhs(tk, xs[:, k]) for k, tk in enumerate(t)]).T
    Edot = dx[_state_slice(system, plant)] - yr[1:]
    f = np.array([float(plant.f(X[:, k], tk)) for k, tk in enumerate(t)])
    g = np.array([float(plant.g(X[:, k], tk)) for k, tk in enumerate(t)])
    run.dx, run.yr, run.d, run.E, run.Edot, run.f, run.g = dx, yr, d, E, Edot, f, g
    return run


# --- the theorems' hypotheses on the loop ---------------------------------------

def _name_of(block, j: int) -> str:
    return f"{block.name}.{block.output_labels[j]}"


def _wiring_text(found, external) -> str:
    parts = [_name_of(b, j) + ("" if g == 1.0 else f" (gain {g:g})") for b, j, g in found]
    if external:
        parts.append("an external input")
    return " + ".join(parts) if parts else "nothing (not connected)"


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """a and b equal at every sample, to rounding."""
    return bool(np.all(np.abs(a - b) <= _ROUNDOFF * (1.0 + np.abs(b))))


def _where_differ(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> str:
    """``'max |a - b| = ... at k of N samples, t in [t0, t1] s'``."""
    diff = np.abs(a - b)
    if diff.ndim > 1:
        diff, scale = diff.max(axis=0), (1.0 + np.abs(b)).max(axis=0)
    else:
        scale = 1.0 + np.abs(b)
    bad = diff > _ROUNDOFF * scale
    return (f"max {float(diff.max()):.3g} at {int(bad.sum())} of {t.size} samples, "
            f"t in [{float(t[bad][0]):.4g}, {float(t[bad][-1]):.4g}] s")


def _state_feedback(run: LoopRun) -> Hypothesis:
    """The controller's inputs x[0..n-1] are the plant's state: wired straight
    to it, or equal to it at every sample."""
    system, plant, ctrl, n = run.system, run.blocks["plant"], run.blocks["controller"], run.n
    statement = ("the controller reads the plant's state X itself (state feedback: no "
                 "sensor, observer or other block between the plant's state and the "
                 "controller's inputs x[0..n-1])")
    wrong = []
    for i in range(n):
        found, external = _sources(system, ctrl, f"x[{i}]")
        direct = (len(found) == 1 and not external and found[0][0] is plant
                  and found[0][1] == i and found[0][2] == 1.0)
        if not direct:
            wrong.append(f"x[{i}] <- {_wiring_text(found, external)}")
    if not wrong:
        return Hypothesis("state feedback", statement, True,
                          f"x[0..{n - 1}] <- {plant.name}'s state")
    blocks_between = sorted({b.name for i in range(n)
                             for b, _, _ in _sources(system, ctrl, f"x[{i}]")[0]
                             if b is not plant})
    between = (f" (between them: {', '.join(blocks_between)})" if blocks_between else "")
    wiring = "; ".join(wrong)
    xin = np.array([run.inputs_of(ctrl)[ctrl.input_labels.index(f"x[{i}]")]
                    for i in range(n)])
    if _same(xin, run.X):
        return Hypothesis("state feedback", statement, True,
                          f"{wiring}{between}, but the controller's x equals the plant's "
                          "state at every sample of this run")
    return Hypothesis("state feedback", statement, False,
                      f"the controller does not read the plant's state: {wiring}{between}; "
                      f"|x_controller - X|: {_where_differ(xin, run.X, run.t)} (the theorems "
                      "and the textbook designs are state feedback)", found=wiring)


def _actuator_chain_text(system, plant, ctrl) -> str:
    """``'controller.u -> lag -> plant.u'``, following single-input blocks
    back from the plant's u."""
    chain, block, label = [], plant, "u"
    for _ in range(len(system.syslist)):
        found, external = _sources(system, block, label)
        if len(found) != 1 or external:
            chain.append(_wiring_text(found, external))
            break
        src, j, _ = found[0]
        if src is ctrl:
            chain.append(_name_of(src, j))
            break
        kind = f"{src.nstates} state{'s' if src.nstates != 1 else ''}" if src.nstates \
            else "static"
        chain.append(f"{src.name} ({kind})")
        if src.ninputs != 1:
            break
        block, label = src, src.input_labels[0]
    return " -> ".join([*reversed(chain), f"{plant.name}.u"])


def _ideal_actuator(run: LoopRun) -> Hypothesis:
    """The plant's input u is the controller's output u: wired straight to it,
    or equal to it at every sample."""
    system, plant, ctrl = run.system, run.blocks["plant"], run.blocks["controller"]
    statement = ("u reaches the plant as the controller computes it (no actuator dynamics, "
                 "saturation or other block between the controller's u and the plant's u)")
    ku = ctrl.output_labels.index("u")
    found, external = _sources(system, plant, "u")
    if len(found) == 1 and not external and found[0][0] is ctrl and found[0][1] == ku \
            and found[0][2] == 1.0:
        return Hypothesis("ideal actuator", statement, True, f"{plant.name}.u <- "
                          f"{ctrl.name}.u")
    chain = _actuator_chain_text(system, plant, ctrl)
    u_plant = run.inputs_of(plant)[0]
    u_ctrl = run.outputs_of(ctrl)[ku]
    if _same(u_plant, u_ctrl):
        return Hypothesis("ideal actuator", statement, True,
                          f"{chain}, but the plant's u equals the controller's u at every "
                          "sample of this run (a saturation never reached)")
    return Hypothesis("ideal actuator", statement, False,
                      f"the plant does not receive the controller's u: {chain}; |u_plant - "
                      f"u_controller|: {_where_differ(u_plant, u_ctrl, run.t)} (actuator "
                      "dynamics or saturation: the theorems and the textbook designs take "
                      "the controller's u as the plant's input)", found=chain)


def _disturbance(run: LoopRun) -> Hypothesis:
    """The disturbance is the plant's input d, an exogenous signal: driven by
    blocks without inputs, or not at all (d = 0)."""
    system, plant = run.system, run.blocks["plant"]
    statement = ("the disturbance enters as the plant's input d, an exogenous signal (from "
                 "a block without inputs, or none: d = 0), known along the run")
    found, external = _sources(system, plant, "d")
    fed = sorted({b.name for b, _, _ in found if b.ninputs > 0})
    if fed or external:
        wiring = f"{plant.name}.d <- {_wiring_text(found, external)}"
        return Hypothesis(
            "disturbance d", statement, False,
            f"{wiring}: "
            + (f"{', '.join(fed)} has inputs, so d depends on the loop's signals and is "
               "not an exogenous disturbance" if fed else "an external input of the loop"),
            found=wiring)
    return Hypothesis("disturbance d", statement, True,
                      f"{plant.name}.d <- {_wiring_text(found, external)}; {run.d_source}")


def _loop_hypotheses(run: LoopRun) -> dict:
    """The hypotheses on the loop's wiring that Theorems 1 and 2 and the
    baselines' textbook designs share."""
    hyps = (_state_feedback(run), _ideal_actuator(run), _disturbance(run))
    return {h.label: h for h in hyps}


def _adaptation_hypothesis(run: LoopRun, tr) -> Hypothesis:
    """(10) or (20) as printed: no leakage, the projection (if any) never reached."""
    adapt = run.blocks["adaptation"]
    p = _params(adapt, run.override)
    statement = ("the adaptation law is (10) (Theorem 1) or (20) (Theorem 2), alpha_hat' = "
                 "gamma ||phi B^T P E||: no leakage, no projection acting")
    leak = [float(v) for k, v in p.items() if k.endswith(".leakage")]
    amax = [float(v) for k, v in p.items() if k.endswith(".alpha_max")]
    if leak and leak[0] > 0:
        return Hypothesis("adaptation law", statement, False,
                          f"{adapt.name} has leakage {leak[0]:g} (sigma-modification): "
                          "alpha_hat' = gamma (||phi B^T P E|| - leakage alpha_hat)",
                          found=f"leakage {leak[0]:g}")
    if amax and math.isfinite(amax[0]):
        top = float(np.max(tr.a_hat))
        if top >= amax[0] * (1.0 - 1e-12):
            k = int(np.argmax(tr.a_hat >= amax[0] * (1.0 - 1e-12)))
            return Hypothesis("adaptation law", statement, False,
                              f"{adapt.name}'s projection alpha_max = {amax[0]:g} is reached "
                              f"at t = {tr.t[k]:.4g} s (alpha_hat is stopped there)",
                              found=f"projection at alpha_max = {amax[0]:g} reached")
        return Hypothesis("adaptation law", statement, True,
                          f"{adapt.name} has a projection at alpha_max = {amax[0]:g}, never "
                          f"reached (max alpha_hat = {top:.4g})")
    return Hypothesis("adaptation law", statement, True,
                      f"{adapt.name}: gamma = {tr.gamma:g}" + ("" if leak or amax else
                                                               " (its leakage unknown)"))


def _theta_hypothesis(tr) -> Hypothesis:
    statement = ("alpha (Theorem 1) or alpha_a (Theorem 2) of V is the true bound "
                 "max ||theta(t)|| (or ||[theta(t); d(t)]||), theta(t) known, or alpha given")
    if tr.alpha_source.startswith("smallest"):
        return Hypothesis("theta known", statement, False,
                          "no theta(t) (not given, no design['theta'], no plant.theta) and no "
                          "alpha: alpha is the smallest value for which Assumption 2 holds "
                          "along this run, a property of the run, not of the plant",
                          required=False)
    return Hypothesis("theta known", statement, True, f"alpha from {tr.alpha_source}")


_ASSUMES = {"state feedback": "state feedback (the controller reads X)",
            "ideal actuator": "u reaching the plant unchanged",
            "disturbance d": "an exogenous disturbance d at the plant's input",
            "adaptation law": "the adaptation law (10)/(20) as printed"}


def _mark_outside(certs: dict, hypotheses: dict, theorem: str, keep=()) -> None:
    """Mark every certificate of ``certs`` (but the labels in ``keep``)
    ``outside`` the theorem when a required hypothesis does not hold."""
    unmet = [h for h in hypotheses.values() if h.required and not h.holds]
    if not unmet:
        return
    for label, cert in certs.items():
        why = [h for h in unmet if (label, h.label) not in keep]
        if why:
            cert.outside = (f"{theorem} assumes " + "; ".join(
                f"{_ASSUMES.get(h.label, h.label)}, here {h.found or h.reason}" for h in why))


@dataclass(frozen=True)
class _Theorem:
    """What the shared machinery of Theorems 1 and 2 reads from the theorem:
    its number, and whether its regressor is the augmented ``phi_a = [phi;
    1]`` (Theorem 2: the disturbance is absorbed into ``theta_a = [theta;
    d]``, Assumption 2 bounds ``f + d`` with ``alpha_a``)."""

    number: int
    augmented: bool

    @property
    def assumption_2(self) -> str:
        if self.augmented:
            return "|f(X,t) + d(t)| <= L(X) + alpha_a ||phi_a(X)|| along the trajectory"
        return "|f(X,t)| <= L(X) + alpha ||phi(X)|| along the trajectory"


def _trajectory(run: LoopRun, theta, alpha, theorem: _Theorem) -> _Trajectory:
    """The theorems' quantities on top of ``run``: the controller's and the
    adaptation law's parameters, the bounds' ``L``, ``phi``, ``b``,
    ``alpha`` and the shared terms."""
    system, blocks, design = run.system, run.blocks, run.design
    ctrl, adapt = blocks["controller"], blocks["adaptation"]
    t, xs, override, d, E, Edot, yr = run.t, run.xs, run.override, run.d, run.E, run.Edot, run.yr
    cp, ap = _params(ctrl, override), _params(adapt, override)
    pre = ctrl.name + "."
    d1, s1, d2, s2 = (float(cp[pre + k]) for k in ("delta1", "sigma1", "delta2", "sigma2"))
    floor = float(cp.get(pre + "smoothing_floor", 0.0))
    gkeys = [k for k in ap if k.endswith(".gamma")]
    if not ap and adapt.nstates == 1:
        raise ValueError(
            f"the adaptation block {adapt.name!r} has no gain: alpha_hat is frozen "
            "(frozen_adaptation), and the theorems' inequalities rest on the adaptation "
            "law (10) or (20); check the loop with its adaptation law")
    if len(gkeys) != 1:
        raise ValueError(f"cannot find the adaptation gain among {list(ap)}")
    gamma = float(ap[gkeys[0]])
    n, K, P, bounds = ctrl.order, np.asarray(ctrl.K, float), np.asarray(ctrl.P, float), ctrl.bounds
    Ps = 0.5 * (P + P.T)
    A = closed_loop_matrix(K)

    # alpha_hat from the states.
    X = run.X
    ia = _state_slice(system, adapt)
    a_hat = xs[ia][0]
    a_dot = run.dx[ia][0]
    f, g = run.f, run.g

    # Bounds at each sample.
    Lpb = np.array([bounds.evaluate(X[:, k]) for k in range(t.size)], dtype=float)
    L, phi2, b = Lpb[:, 0], Lpb[:, 1], Lpb[:, 2]
    if theorem.augmented:
        phi2 = phi2 + 1.0
        f_unc = f + d         # theta_a^T phi_a collects d
    else:
        f_unc = f
    phin = np.sqrt(phi2)
    alpha, source = _alpha(theta, alpha, plant=blocks["plant"], design=design,
                           augmented=theorem.augmented,
                           disturbance=blocks.get("disturbance"), override=override, t=t,
                           d=d, f_unc=f_unc, L=L, phin=phin)

    # The terms the inequalities share.
    at = alpha - a_hat
    ePe, ePedot = _form(E, Ps), _form(E, Ps, Edot)
    V_half = 0.5 * ePe + at * at / (2.0 * gamma)
    Vdot_half = ePedot - at * a_dot / gamma
    s = P[-1, :] @ E
    N = K @ E - yr[n]
    M = L + N
    delta_M = np.maximum(0.0, np.abs(s) * L + s * N - np.abs(M * s))
    e1p, e2p = d1 * np.exp(-s1 * t), d2 * np.exp(-s2 * t)
    e1, e2 = _eps(d1, s1, floor, t), _eps(d2, s2, floor, t)
    I_e1, I_e2 = _eps_integral(d1, s1, floor, t), _eps_integral(d2, s2, floor, t)
    P_e1, P_e2 = _printed_integral(d1, s1, t), _printed_integral(d2, s2, t)
    I_dM, err_dM = _quad(delta_M, t)
    eps_note = ("eps_i = delta_i e^{-sigma_i t}" if floor <= 0 else
                f"eps_i = delta_i max(e^(-sigma_i t), {floor:g}) (the controller's floor)")
    W = -(A.T @ Ps + Ps @ A)
    return _Trajectory(
        theorem, design, cp, pre, t, E, Edot, a_hat, a_dot, d, yr[n], f, g, L, phin, b, f_unc,
        n, K, P, Ps, A, W, d1, s1, d2, s2, floor, gamma, alpha, source, at, ePe, ePedot,
        V_half, Vdot_half, s, delta_M, e1p, e2p, e1, e2, I_e1, I_e2, P_e1, P_e2, I_dM, err_dM,
        eps_note)


def _theta_of(theta, design: dict, plant) -> tuple[Callable | None, str]:
    """theta(t) and where it came from: given; the scenario's
    ``design['theta']``; the plant's attribute ``theta`` (the true theta(t) its
    family's default bounds refer to); else None.  Nothing is chosen by a
    scenario's name."""
    if theta is not None:
        return theta, "theta given"
    th = design.get("theta")
    if callable(th):
        return th, "the scenario's design['theta']"
    th = getattr(plant, "theta", None)
    if callable(th):
        return th, f"the plant's theta ({plant.name}.theta)"
    return None, ""


def _alpha(theta, alpha, *, plant, design, augmented, disturbance, override, t, d, f_unc, L,
           phin) -> tuple[float, str]:
    """``alpha`` (Theorem 1) or ``alpha_a`` (Theorem 2) of V, and its source:
    given; ``max ||theta(t)||`` or ``max ||[theta(t); d(t)]||`` on a grid ten
    times finer than the response's, theta(t) from ``_theta_of``; or the
    smallest value for which Assumption 2 holds along the trajectory."""
    if alpha is not None:
        return float(alpha), "given"
    theta, theta_src = _theta_of(theta, design, plant)
    if theta is not None:
        td = np.linspace(t[0], t[-1], _DENSE * (t.size - 1) + 1)
        th = np.array([np.atleast_1d(np.asarray(theta(tk), float)) for tk in td])
        sq = np.sum(th * th, axis=1)
        if not augmented:
            return (float(np.sqrt(sq.max())),
                    f"max ||theta(t)|| on a grid 10x finer than the response's, theta(t) "
                    f"from {theta_src}")
        if disturbance is not None and disturbance.nstates == 0:
            dp = _params(disturbance, override)
            dd = np.array([float(disturbance.output(tk, [], [], params=dp)[0]) for tk in td])
            src = "on a grid 10x finer than the response's"
        else:
            td, sq, dd = t, np.interp(t, td, sq), d
            src = "on the response's samples"
        sq = sq + dd * dd
        return (float(np.sqrt(sq.max())),
                f"max ||[theta(t); d(t)]|| {src}, theta(t) from {theta_src}")
    with np.errstate(divide="ignore", invalid="ignore"):
        need = np.where(phin > 0, (np.abs(f_unc) - L) / phin,
                        np.where(np.abs(f_unc) > L, np.inf, 0.0))
    return (float(max(np.max(need), 0.0)),
            "smallest alpha for which Assumption 2 holds along the trajectory")


# --- the preconditions ------------------------------------------------------

def _assumption_1(tr: _Trajectory) -> Certificate:
    """Assumption 1, ``g(X, t) >= b(X) > 0``, at every sample (by
    ``_assumption_1_on``)."""
    return _assumption_1_on(tr.t, tr.g, tr.b)


def _assumption_1_on(t: np.ndarray, g: np.ndarray, b: np.ndarray) -> Certificate:
    """Assumption 1, ``g >= b > 0``, on the samples: the margin is
    ``min(g - b, b)``, written as ``0 - (-min(g - b, b))``."""
    return _cert("Assumption 1", "g(X,t) >= b(X) > 0 along the trajectory", t,
                 -np.minimum(g - b, b), np.zeros_like(t), _ptol(g, b),
                 note="margin min(g - b, b)")


def _assumption_2(tr: _Trajectory) -> Certificate:
    """Assumption 2 as the proofs use it, at every sample:
    ``|f| <= L + alpha ||phi||`` (Theorem 1) or
    ``|f + d| <= L + alpha_a ||phi_a||`` (Theorem 2)."""
    return _cert("Assumption 2", tr.theorem.assumption_2, tr.t, np.abs(tr.f_unc),
                 tr.L + tr.alpha * tr.phin,
                 _ptol(tr.f_unc, tr.L, tr.alpha * tr.phin),
                 note=f"alpha = {tr.alpha:.6g} ({tr.alpha_source})")


def _theorem_1_weights(tr: _Trajectory, rho, Q, ctrl=None) -> tuple[float, float, np.ndarray,
                                                                    np.ndarray, str]:
    """``rho``, ``r``, ``B`` and ``Q`` of Theorem 1, with a note on Q: rho and
    Q given, else the design's, else the controller's (``hinf_controller(...,
    rho=, Q=)``); without Q, the largest (6) admits,
    ``-(A^T P + P A + (1/rho^2 - 1/r) P B B^T P)``."""
    rho = tr.design.get("rho") if rho is None else rho
    if rho is None:
        rho = getattr(ctrl, "rho", None)
    if rho is None:
        raise ValueError("Theorem 1 needs the attenuation level: pass rho (and Q), or build "
                         "the controller with hinf_controller(..., rho=, Q=)")
    rho = float(rho)
    r = float(tr.params[tr.prefix + "r"])
    _, B = companion(tr.n)
    if Q is None:
        Q = tr.design.get("Q")
    if Q is None:
        Q = getattr(ctrl, "Q", None)
    if Q is None:
        Ps, A = tr.Ps, tr.A
        Q = -(A.T @ Ps + Ps @ A + (1.0 / rho ** 2 - 1.0 / r) * (Ps @ B @ B.T @ Ps))
        q_note = "Q the largest (6) admits"
    else:
        q_note = "Q given"
    return rho, r, B, np.asarray(Q, float), q_note


def _condition_6(tr: _Trajectory, rho: float, r: float, B: np.ndarray, Q: np.ndarray,
                 q_note: str) -> Certificate:
    """The design condition (6) of Theorem 1 for the controller's P and
    ``A = Lambda - B K^T`` (by ``_riccati_condition``)."""
    return _riccati_condition(tr.P, tr.A, rho, r, B, Q, q_note)


def _riccati_condition(P: np.ndarray, A: np.ndarray, rho: float, r: float, B: np.ndarray,
                       Q: np.ndarray, q_note: str) -> Certificate:
    """The design condition (6),
    ``A^T P + P A + Q + P B (1/rho^2 - 1/r) B^T P <= 0`` with ``P = P^T > 0``
    (by ``check_riccati_inequality``; no time)."""
    ric = check_riccati_inequality(P, A, B, Q, rho, r)
    cert = _cert(
        "(6)", "A^T P + P A + Q + P B (1/rho^2 - 1/r) B^T P <= 0, P = P^T > 0",
        np.zeros(1), np.array([float(ric.margin)]), np.zeros(1), np.array([1e-9]),
        note=f"{ric}; {q_note}", timed=False)
    cert.holds = bool(ric.holds)
    return cert


def _lyapunov_condition(tr: _Trajectory) -> Certificate:
    """The design condition of Theorem 2, ``P = P^T > 0`` and
    ``W = -(A^T P + P A) > 0`` (the Lyapunov equation; no time): the margin
    is the smallest eigenvalue of P and W."""
    W = tr.W
    assert W is not None
    eigP, eigW = np.linalg.eigvalsh(tr.Ps), np.linalg.eigvalsh(0.5 * (W + W.T))
    asym = float(np.max(np.abs(tr.P - tr.P.T)))
    pm = min(float(eigP.min()), float(eigW.min()))
    cert = _cert(
        "P, W", "P = P^T > 0 and W = -(A^T P + P A) > 0 (the Lyapunov equation)",
        np.zeros(1), np.array([-pm]), np.zeros(1), np.array([0.0]),
        note=(f"min eig P = {eigP.min():.4g}, min eig W = {eigW.min():.4g}, "
              f"max |P - P^T| = {asym:.4g}"), timed=False)
    cert.holds = bool(eigP.min() > 0 and eigW.min() > 0 and asym == 0.0)
    return cert


# --- Theorem 1: (16), (17), (11) --------------------------------------------

@dataclass
class _Theorem1Terms:
    """``rho``, ``E^T Q E`` and ``d^2`` per sample, their integrals with error
    estimates, and the note on V, computed once by ``_theorem_1_terms``."""

    rho: float
    eQe: np.ndarray
    dd2: np.ndarray
    I_eQe: np.ndarray
    err_eQe: np.ndarray
    I_d2: np.ndarray
    err_d2: np.ndarray
    note: str


def _theorem_1_terms(tr: _Trajectory, rho: float, r: float, Q: np.ndarray) -> _Theorem1Terms:
    """The terms (16), (17) and (11) share."""
    eQe = _form(tr.E, Q)
    dd2 = tr.d * tr.d
    I_eQe, err_eQe = _quad(eQe, tr.t)
    I_d2, err_d2 = _quad(dd2, tr.t)
    note = (f"V = 1/2 E^T P E + (alpha - alpha_hat)^2/(2 gamma), alpha = {tr.alpha:.6g} "
            f"({tr.alpha_source}), gamma = {tr.gamma:g}, rho = {rho:g}, r = {r:g}")
    return _Theorem1Terms(rho, eQe, dd2, I_eQe, err_eQe, I_d2, err_d2, note)


def _inequality_16(tr: _Trajectory, w: _Theorem1Terms) -> tuple[Certificate, Certificate]:
    """(16) of Theorem 1 at every sample, printed and corrected:
    ``dV/dt <= -1/2 E^T Q E + 1/2 rho^2 d^2 + delta1 e^{-sigma1 t}
    + delta2 e^{-sigma2 t}`` with V from (12); the correction puts the applied
    ``eps_i(t)`` and ``Delta_M(t)`` on the right."""
    base = -0.5 * w.eQe + 0.5 * w.rho ** 2 * w.dd2
    printed = _cert(
        "(16)", "dV/dt <= -1/2 E^T Q E + 1/2 rho^2 d^2 + delta1 e^{-sigma1 t} "
        "+ delta2 e^{-sigma2 t}", tr.t, tr.Vdot_half, base + tr.e1p + tr.e2p,
        _ptol(tr.Vdot_half, base, tr.e1p, tr.e2p), note=w.note)
    corrected = _cert(
        "(16) corrected", "dV/dt <= -1/2 E^T Q E + 1/2 rho^2 d^2 + eps1(t) + eps2(t) "
        "+ Delta_M(t)", tr.t, tr.Vdot_half, base + tr.e1 + tr.e2 + tr.delta_M,
        _ptol(tr.Vdot_half, base, tr.e1, tr.e2, tr.delta_M), note=w.note + "; " + tr.eps_note)
    return printed, corrected


def _inequality_17(tr: _Trajectory, w: _Theorem1Terms) -> tuple[Certificate, Certificate]:
    """(17) of Theorem 1, (16) integrated over ``[0, T]`` for every sample T,
    printed (with ``delta/sigma (1 - delta e^{-sigma T})``) and corrected (the
    exact integrals of ``eps_i`` and ``Delta_M``); the tolerance adds the
    quadrature error estimates."""
    qerr = 0.5 * w.err_eQe + 0.5 * w.rho ** 2 * w.err_d2
    V = tr.V_half
    lhs = 0.5 * w.I_eQe + V
    core = V[0] + 0.5 * w.rho ** 2 * w.I_d2
    printed = _cert(
        "(17)", "1/2 int_0^T E^T Q E dt + V(T) <= V(0) + delta1/sigma1 (1 - delta1 "
        "e^{-sigma1 T}) + delta2/sigma2 (1 - delta2 e^{-sigma2 T}) + 1/2 rho^2 "
        "int_0^T d^2 dt", tr.t, lhs, core + tr.P_e1 + tr.P_e2,
        qerr + _ptol(lhs, core, tr.P_e1, tr.P_e2), note=w.note)
    corrected = _cert(
        "(17) corrected", "1/2 int_0^T E^T Q E dt + V(T) <= V(0) + int_0^T (eps1 + eps2 "
        "+ Delta_M) dt + 1/2 rho^2 int_0^T d^2 dt", tr.t, lhs,
        core + tr.I_e1 + tr.I_e2 + tr.I_dM,
        qerr + tr.err_dM + _ptol(lhs, core, tr.I_e1, tr.I_e2, tr.I_dM),
        note=w.note + "; " + tr.eps_note)
    return printed, corrected


def _inequality_11(tr: _Trajectory, w: _Theorem1Terms) -> tuple[Certificate, Certificate]:
    """(11), the H-infinity tracking claim of Theorem 1, for every sample T:
    ``int_0^T E^T Q E dt <= I0 + rho^2 int_0^T d^2 dt`` with
    ``I0 = 2 (V(0) + delta1/sigma1 + delta2/sigma2)``; the correction takes
    ``max(delta_i/sigma_i, int eps_i)`` in I0 and adds ``2 int Delta_M``."""
    d1, s1, d2, s2 = tr.d1, tr.s1, tr.d2, tr.s2
    V = tr.V_half
    I0 = 2.0 * (V[0] + d1 / s1 + d2 / s2) if s1 > 0 and s2 > 0 else np.inf
    qerr = w.err_eQe + w.rho ** 2 * w.err_d2
    printed = _cert(
        "(11)", "int_0^T E^T Q E dt <= I0 + rho^2 int_0^T d^2 dt, "
        "I0 = 2 (V(0) + delta1/sigma1 + delta2/sigma2)", tr.t, w.I_eQe,
        I0 + w.rho ** 2 * w.I_d2, qerr + _ptol(w.I_eQe, I0, w.rho ** 2 * w.I_d2),
        note=w.note + f"; I0 = {I0:.6g}")
    b1 = tr.I_e1 if s1 == 0 else np.maximum(d1 / s1, tr.I_e1)
    b2 = tr.I_e2 if s2 == 0 else np.maximum(d2 / s2, tr.I_e2)
    I0c = 2.0 * (V[0] + b1 + b2)
    corrected = _cert(
        "(11) corrected", "int_0^T E^T Q E dt <= I0 + rho^2 int_0^T d^2 dt "
        "+ 2 int_0^T Delta_M dt", tr.t, w.I_eQe, I0c + w.rho ** 2 * w.I_d2 + 2.0 * tr.I_dM,
        qerr + 2 * tr.err_dM + _ptol(w.I_eQe, I0c, w.rho ** 2 * w.I_d2, tr.I_dM),
        note=w.note + "; I0 = 2 (V(0) + max(delta_i/sigma_i, int eps_i))")
    return printed, corrected


# --- Theorem 2: (24), (25) -------------------------------------------------

@dataclass
class _Theorem2Terms:
    """``E^T W E`` per sample and its integral with an error estimate, the
    printed Lyapunov function (21) ``V`` and its derivative ``Vdot``, and the
    notes on V (21) and on the V of the corrections, computed once by
    ``_theorem_2_terms``."""

    eWe: np.ndarray
    I_eWe: np.ndarray
    err_eWe: np.ndarray
    V: np.ndarray
    Vdot: np.ndarray
    note: str
    note_half: str


def _theorem_2_terms(tr: _Trajectory) -> _Theorem2Terms:
    """The terms (24) and (25) share."""
    W = tr.W
    assert W is not None
    eWe = _form(tr.E, W)
    I_eWe, err_eWe = _quad(eWe, tr.t)
    at = tr.a_tilde
    V21 = tr.ePe + at * at / (2.0 * tr.gamma)
    Vdot21 = 2.0 * tr.ePedot - at * tr.a_dot / tr.gamma
    note21 = (f"V = E^T P E + (alpha_a - alpha_hat_a)^2/(2 gamma_a) (21), alpha_a = "
              f"{tr.alpha:.6g} ({tr.alpha_source}), gamma_a = {tr.gamma:g}")
    note_h = (f"V = 1/2 E^T P E + (alpha_a - alpha_hat_a)^2/(2 gamma_a), alpha_a = "
              f"{tr.alpha:.6g} ({tr.alpha_source}), gamma_a = {tr.gamma:g}; " + tr.eps_note)
    return _Theorem2Terms(eWe, I_eWe, err_eWe, V21, Vdot21, note21, note_h)


def _inequality_24(tr: _Trajectory, w: _Theorem2Terms) -> tuple[Certificate, Certificate]:
    """(24) of Theorem 2 at every sample, printed
    (``dV/dt <= -E^T W E + delta1 e^{-sigma1 t} + delta2 e^{-sigma2 t}``, V
    from (21)) and corrected (V of Theorem 1, ``-1/2 E^T W E``, the applied
    ``eps_i(t)`` and ``Delta_M(t)``)."""
    printed = _cert(
        "(24)", "dV/dt <= -E^T W E + delta1 e^{-sigma1 t} + delta2 e^{-sigma2 t}",
        tr.t, w.Vdot, -w.eWe + tr.e1p + tr.e2p, _ptol(w.Vdot, w.eWe, tr.e1p, tr.e2p),
        note=w.note)
    corrected = _cert(
        "(24) corrected", "dV/dt <= -1/2 E^T W E + eps1(t) + eps2(t) + Delta_M(t), "
        "V = 1/2 E^T P E + (alpha_a - alpha_hat_a)^2/(2 gamma_a)", tr.t, tr.Vdot_half,
        -0.5 * w.eWe + tr.e1 + tr.e2 + tr.delta_M,
        _ptol(tr.Vdot_half, w.eWe, tr.e1, tr.e2, tr.delta_M), note=w.note_half)
    return printed, corrected


def _inequality_25(tr: _Trajectory, w: _Theorem2Terms) -> tuple[Certificate, Certificate]:
    """(25) of Theorem 2, (24) integrated over ``[0, T]`` for every sample T,
    printed (V from (21), ``delta/sigma (1 - delta e^{-sigma T})``) and
    corrected (V of Theorem 1, the exact integrals of ``eps_i`` and
    ``Delta_M``); the tolerance adds the quadrature error estimates."""
    lhs = w.I_eWe + w.V
    printed = _cert(
        "(25)", "int_0^T E^T W E dt + V(T) <= V(0) + delta1/sigma1 (1 - delta1 "
        "e^{-sigma1 T}) + delta2/sigma2 (1 - delta2 e^{-sigma2 T})", tr.t, lhs,
        w.V[0] + tr.P_e1 + tr.P_e2, w.err_eWe + _ptol(lhs, w.V[0], tr.P_e1, tr.P_e2),
        note=w.note)
    lhs_c = 0.5 * w.I_eWe + tr.V_half
    corrected = _cert(
        "(25) corrected", "1/2 int_0^T E^T W E dt + V(T) <= V(0) + int_0^T (eps1 + eps2 "
        "+ Delta_M) dt, V = 1/2 E^T P E + (alpha_a - alpha_hat_a)^2/(2 gamma_a)", tr.t,
        lhs_c, tr.V_half[0] + tr.I_e1 + tr.I_e2 + tr.I_dM,
        0.5 * w.err_eWe + tr.err_dM + _ptol(lhs_c, tr.V_half[0], tr.I_e1, tr.I_e2, tr.I_dM),
        note=w.note_half)
    return printed, corrected


# --- the baselines ------------------------------------------------------------

_STEP = 1e-6          # step (s) of the central differences of theta(t) and h(X, t)
_EPS = float(np.finfo(float).eps)


def _derivative(F: Callable[[float], ArrayLike], t0: float) -> tuple[np.ndarray, np.ndarray]:
    """``dF/dt`` at ``t0`` and an estimate of its error.

    Central differences with the steps h and 2h (``h = _STEP``); where
    ``t0 < 2h`` the one-sided second-order formula, so that F is never asked
    for t < 0.  The error estimate is ``|D_h - D_2h|`` (about three times
    the truncation error of ``D_h``) plus the round-off ``4 eps max|F| / h``.
    """
    h = _STEP
    if t0 >= 2.0 * h:
        tp1, tm1, tp2, tm2 = t0 + h, t0 - h, t0 + 2.0 * h, t0 - 2.0 * h
        vals = [np.asarray(F(tk), dtype=float) for tk in (tp1, tm1, tp2, tm2)]
        d1 = (vals[0] - vals[1]) / (tp1 - tm1)
        d2 = (vals[2] - vals[3]) / (tp2 - tm2)
    else:
        vals = [np.asarray(F(tk), dtype=float) for tk in (t0, t0 + h, t0 + 2 * h, t0 + 4 * h)]
        # (-3 F0 + 4 F1 - F2) / 2h, written so that a constant F gives exactly 0
        d1 = (4.0 * (vals[1] - vals[0]) - (vals[2] - vals[0])) / (2.0 * h)
        d2 = (4.0 * (vals[2] - vals[0]) - (vals[3] - vals[0])) / (4.0 * h)
    size = np.max(np.abs(np.array(vals)), axis=0)
    return d1, np.abs(d1 - d2) + 4.0 * _EPS * size / h


def _cert_where(mask: np.ndarray, label: str, statement: str, t: np.ndarray, lhs, rhs, tol,
                note: str = "") -> Certificate:
    """``_cert`` on the samples where ``mask`` is true (an inequality that
    claims something only there); with no such sample it holds, void."""
    if not np.any(mask):
        empty = np.zeros(0)
        return Certificate(label, statement, True, math.inf, None, empty, empty, empty,
                           empty, empty, (note + "; " if note else "") +
                           "no sample where it applies")
    b = lambda x: np.broadcast_to(np.asarray(x, float), t.shape)[mask]   # noqa: E731
    return _cert(label, statement, t[mask], b(lhs), b(rhs), b(tol), note=note)


def _zero_condition(label: str, statement: str, t: np.ndarray, size: np.ndarray,
                    tol, note: str = "") -> Certificate:
    """A precondition ``size(t) = 0`` (``size >= 0``) at every sample."""
    return _cert(label, statement, t, size, np.zeros_like(t), tol, note=note)


def _sliding_variable(run: LoopRun, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                         float]:
    """``s = B^T P E``, ``sigma = s / p_n`` and ``sigma' = B^T P E' / p_n``
    (from the right-hand side), and ``p_n``, as the baselines' templates
    compute them."""
    BtP = np.asarray(P, float)[-1, :]
    pn = float(BtP[-1])
    s = BtP @ run.E
    return s, s * (1.0 / pn), (BtP @ run.Edot) * (1.0 / pn), pn


def _constant(value: float, t: float) -> float:
    """A plant parameter given as a number, as a function of t."""
    return value


def _regressor_theta(regressor, plant: ControlAffinePlant
                     ) -> tuple[Callable[[float], np.ndarray], str]:
    """theta(t) of a regressor of :mod:`adaptive_hinf.baselines`, from the
    plant's own parameters: ``[m_c + m_p, m_p]`` of
    :func:`~adaptive_hinf.baselines.cart_pendulum_regressor` from the plant's
    ``cart_mass`` and ``pole_mass``, ``[a, b, c]`` of
    :func:`~adaptive_hinf.baselines.genesio_tesi_regressor` from its ``a``,
    ``b``, ``c``."""
    par = {k: (v if callable(v) else functools.partial(_constant, float(v)))
           for k, v in (getattr(plant, "parameters", {}) or {}).items()
           if callable(v) or isinstance(v, (int, float, np.number))}
    names = tuple(regressor.names)
    if names == ("m_c + m_p", "m_p") and {"cart_mass", "pole_mass"} <= par.keys():
        mc, mp = par["cart_mass"], par["pole_mass"]

        def cart(t):
            m_p = float(mp(t))
            return np.array([float(mc(t)) + m_p, m_p])
        return cart, "theta = [m_c(t) + m_p(t), m_p(t)], the plant's cart_mass and pole_mass"
    if names == ("a", "b", "c") and {"a", "b", "c"} <= par.keys():
        fa, fb, fc = par["a"], par["b"], par["c"]
        return (lambda t: np.array([float(fa(t)), float(fb(t)), float(fc(t))]),
                "theta = [a(t), b(t), c(t)], the plant's coefficients")
    raise ValueError(f"theta: give theta(t), the true values of the regressor's parameters "
                     f"{list(names)}; the plant does not name them")


def _theta_samples(theta, t: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta(t), d theta/dt and its error estimate (p x samples each)."""
    if not callable(theta):
        raise ValueError(f"theta must be a function theta(t) -> {p} values, got {theta!r}")

    def value(tk):
        v = np.atleast_1d(np.asarray(theta(tk), dtype=float))
        if v.shape != (p,) or not np.all(np.isfinite(v)):
            raise ValueError(f"theta({tk:.6g}) must be {p} finite values, got {v!r}")
        return v
    th = np.array([value(tk) for tk in t]).T
    der = [_derivative(value, tk) for tk in t]
    return th, np.array([d[0] for d in der]).T, np.array([d[1] for d in der]).T


def _certainty_equivalence(run: LoopRun, ctrl, theta):
    """The certainty-equivalence baseline: ``V = h sigma^2/2 + theta_tilde^T
    Gamma^{-1} theta_tilde/2`` with ``h = 1/g`` and ``theta_tilde =
    theta_hat - theta(t)``; textbook ``dV/dt <= -kd sigma^2``; corrected
    ``dV/dt <= -kd sigma^2 + h sigma d + 1/2 (dh/dt)_t sigma^2 - theta_tilde^T
    Gamma^{-1} theta'``.  ``dh/dt`` along the run and its explicit time part
    ``(dh/dt)_t``, and ``theta'``, by ``_derivative``."""
    reg = ctrl.design["regressor"]
    p = reg.n_params
    cp, pre = _params(ctrl, run.override), ctrl.name + "."
    kd = float(cp[pre + "kd"])
    gam = np.array([float(cp[pre + f"gamma[{j}]"]) for j in range(p)])
    plant = run.blocks["plant"]
    if theta is None:
        theta, source = _regressor_theta(reg, plant)
    else:
        source = "theta given"
    t, d, g = run.t, run.d, run.g
    th, thd, thd_err = _theta_samples(theta, t, p)
    _, sig, sigd, pn = _sliding_variable(run, ctrl.design["P"])
    ic = _state_slice(run.system, ctrl)
    th_hat, th_hat_dot = run.xs[ic], run.dx[ic]
    Xdot = run.dx[_state_slice(run.system, plant)]
    pg = plant.g
    hdot, hdot_err, ht, ht_err = (np.empty(t.size) for _ in range(4))
    for k, tk in enumerate(t):
        Xk, Xdk = run.X[:, k], Xdot[:, k]
        hdot[k], hdot_err[k] = _derivative(
            lambda tau: 1.0 / float(pg(Xk + (tau - tk) * Xdk, tau)), tk)   # noqa: B023
        ht[k], ht_err[k] = _derivative(lambda tau: 1.0 / float(pg(Xk, tau)), tk)   # noqa: B023
    h = 1.0 / g
    tt = th_hat - th
    ig = (1.0 / gam)[:, None]
    V = 0.5 * h * sig * sig + 0.5 * np.sum(ig * tt * tt, axis=0)
    a_s, a_h = h * sig * sigd, 0.5 * hdot * sig * sig
    a_est, a_th = np.sum(ig * tt * th_hat_dot, axis=0), np.sum(ig * tt * thd, axis=0)
    Vdot = a_s + a_h + a_est - a_th
    kd_s2 = kd * sig * sig
    d_term, t_term = h * sig * d, 0.5 * ht * sig * sig
    roundoff = _ptol(a_s, a_h, a_est, a_th, kd_s2, d_term, t_term)
    note = (f"V = h sigma^2/2 + theta_tilde^T Gamma^-1 theta_tilde/2, h = 1/g, sigma = s/p_n, "
            f"p_n = {pn:g}, kd = {kd:g}, Gamma = diag({', '.join(f'{v:g}' for v in gam)}); "
            f"{source}")
    certs = {
        "Lyapunov decrease": _cert(
            "Lyapunov decrease", "dV/dt <= -kd sigma^2 (constant theta, d = 0)", t, Vdot,
            -kd_s2, roundoff + 0.5 * sig * sig * hdot_err
            + np.sum(ig * np.abs(tt) * thd_err, axis=0), note=note),
        "Lyapunov decrease corrected": _cert(
            "Lyapunov decrease corrected", "dV/dt <= -kd sigma^2 + h sigma d + 1/2 (dh/dt)_t "
            "sigma^2 - theta_tilde^T Gamma^-1 theta'", t, Vdot, -kd_s2 + d_term + t_term - a_th,
            roundoff + 0.5 * sig * sig * (hdot_err + ht_err), note=note),
    }
    thd_norm = np.sqrt(np.sum(thd * thd, axis=0))
    pre_c = {
        "g > 0": _cert("g > 0", "g(X,t) > 0 along the trajectory (h = 1/g, the inertia)", t,
                       -g, np.zeros_like(t), np.zeros_like(t), note="margin g"),
        "theta constant": _zero_condition(
            "theta constant", "theta'(t) = 0 (the textbook's constant parameters)", t,
            thd_norm, np.sqrt(np.sum(thd_err * thd_err, axis=0)) + _ptol(thd_norm),
            note=source),
        "d = 0": _zero_condition("d = 0", "d(t) = 0 (the textbook's undisturbed plant)", t,
                                 np.abs(d), _ptol(d)),
    }
    signals = {"sigma": sig, "theta": th, "theta_dot": thd, "theta_hat": th_hat,
               "theta_tilde": tt, "h": h, "hdot": hdot, "V": V, "Vdot": Vdot}
    return pre_c, certs, signals, math.nan, ""


def _sliding_mode(run: LoopRun, ctrl, theta):
    """The sliding-mode baseline: outside the layer ``|s| > boundary_layer``,
    textbook ``sigma sigma' <= -eta |sigma|``, corrected
    ``sigma sigma' <= -eta |sigma| + |sigma| (Delta_f + Delta_d + Delta_g)``;
    the layer ``|s(t)| <= max(boundary_layer, |s(0)| - p_n eta t)``."""
    cp, pre = _params(ctrl, run.override), ctrl.name + "."
    al, D, phi_l, eta = (float(cp[pre + k]) for k in
                         ("alpha", "disturbance_bound", "boundary_layer", "eta"))
    t, d, f, g, n, E, yr = run.t, run.d, run.f, run.g, run.n, run.E, run.yr
    P = np.asarray(ctrl.design["P"], float)
    s, sig, sigd, pn = _sliding_variable(run, P)
    BtP = P[-1, :]
    v = yr[n] - (1.0 / pn) * (BtP[:-1] @ E[1:]) if n > 1 else yr[n]
    bounds = ctrl.design["bounds"]
    Lpb = np.array([bounds.evaluate(run.X[:, k]) for k in range(t.size)], dtype=float)
    L, phin, b = Lpb[:, 0], np.sqrt(Lpb[:, 1]), Lpb[:, 2]
    k_gain = L + al * phin + D + np.abs(v) + eta
    lhs = sig * sigd
    asig = np.abs(sig)
    viol_f = np.maximum(0.0, np.abs(f) - L - al * phin)
    viol_d = np.maximum(0.0, np.abs(d) - D)
    with np.errstate(divide="ignore", invalid="ignore"):
        viol_g = k_gain * np.maximum(0.0, 1.0 - g / b)
    out = np.abs(s) > phi_l
    tol = _ptol(lhs, eta * asig, asig * k_gain, asig * (np.abs(f) + np.abs(d) + np.abs(v)))
    note = (f"sigma = s/p_n, p_n = {pn:g}, boundary layer {phi_l:g}, eta = {eta:g}, "
            f"alpha = {al:g}, D = {D:g}; {int(out.sum())} of {t.size} samples outside the "
            "layer")
    corr = asig * (viol_f + viol_d + viol_g)
    reach = np.maximum(phi_l, np.abs(s[0]) - pn * eta * t)
    inside = np.nonzero(~out)[0]
    t_in = f"{t[inside[0]]:.4g} s" if inside.size else "not on the horizon"
    certs = {
        "sliding condition": _cert_where(
            out, "sliding condition", "sigma sigma' <= -eta |sigma| where |s| > "
            "boundary_layer", t, lhs, -eta * asig, tol, note=note),
        "sliding condition corrected": _cert_where(
            out, "sliding condition corrected", "sigma sigma' <= -eta |sigma| + |sigma| "
            "(Delta_f + Delta_d + Delta_g) where |s| > boundary_layer", t, lhs,
            -eta * asig + corr, tol + _ptol(corr), note=note + "; Delta_f = max(0, |f| - L - "
            "alpha ||phi||), Delta_d = max(0, |d| - D), Delta_g = k max(0, 1 - g/b)"),
        "boundary layer": _cert(
            "boundary layer", "|s(t)| <= max(boundary_layer, |s(0)| - p_n eta t): the layer "
            "is reached by t = (|s(0)| - boundary_layer)/(p_n eta) and never left", t,
            np.abs(s), reach, _ptol(s, reach),
            note=f"reached at {t_in}; bound {max(0.0, abs(s[0]) - phi_l) / (pn * eta):.4g} s"),
    }
    pre_c = {
        "Assumption 1": _assumption_1_on(t, g, b),
        "Assumption 2": _cert("Assumption 2", "|f(X,t)| <= L(X) + alpha ||phi(X)|| along the "
                              "trajectory", t, np.abs(f), L + al * phin,
                              _ptol(f, L, al * phin), note=f"alpha = {al:.6g} (the design's)"),
        "|d| <= D": _cert("|d| <= D", "|d(t)| <= D along the trajectory", t, np.abs(d),
                          np.full_like(t, D), _ptol(d, D), note=f"D = {D:g} (the design's)"),
    }
    if theta is not None:
        p = bounds.n_params
        th, _, _ = _theta_samples(theta, t, p)
        thn = np.sqrt(np.sum(th * th, axis=0))
        pre_c["||theta|| <= alpha"] = _cert(
            "||theta|| <= alpha", "||theta(t)|| <= alpha along the trajectory", t, thn,
            np.full_like(t, al), _ptol(thn, al), note="theta given")
    signals = {"sigma": sig, "sigma_dot": sigd, "k": k_gain, "Delta_f": viol_f,
               "Delta_d": viol_d, "Delta_g": viol_g}
    return pre_c, certs, signals, al, "the sliding-mode design's alpha"


def _mismatch(run: LoopRun, ctrl) -> tuple[np.ndarray, np.ndarray]:
    """``w = f + g u + d - (f0 + g0 u_c)``, what the nominal model leaves in
    ``e_n'`` (``u`` the plant's input, ``u_c`` the controller's output, the
    same without an actuator), and ``w - d``."""
    model = ctrl.design["model"]
    t, X = run.t, run.X
    f0 = np.array([float(model.f(X[:, k], tk)) for k, tk in enumerate(t)])
    g0 = np.array([float(model.g(X[:, k], tk)) for k, tk in enumerate(t)])
    labels = list(run.response.output_labels)
    plant = run.blocks["plant"]
    if "u" in labels and "u_cmd" in labels:         # closed_loop's, with an actuator
        u, uc = output_signal(run.response, "u"), output_signal(run.response, "u_cmd")
    elif "u" in labels and _single_source(run.system, plant, "u") is ctrl:
        u = uc = output_signal(run.response, "u")
    else:                                           # what the plant and controller see
        u = run.inputs_of(plant)[plant.input_labels.index("u")]
        uc = run.outputs_of(ctrl)[ctrl.output_labels.index("u")]
    w_model = (run.f + run.g * u) - (f0 + g0 * uc)
    return w_model + run.d, w_model


def _nominal_model_condition(run: LoopRun, w_model: np.ndarray) -> Certificate:
    return _zero_condition(
        "nominal model", "f + g u = f0 + g0 u along the trajectory (the model is the plant)",
        run.t, np.abs(w_model), _ptol(w_model), note="lhs |w - d|")


def _feedback_linearizing(run: LoopRun, ctrl, theta):
    """The feedback-linearising baseline: ``E' = A E + B w``; ``V = 1/2
    E^T P E`` with ``A^T P + P A = -W``, ``W = I``; textbook ``dV/dt <= -1/2
    E^T W E`` (w = 0), corrected ``dV/dt <= -1/2 E^T W E + s w``,
    ``s = B^T P E``."""
    t, E = run.t, run.E
    A = closed_loop_matrix(ctrl.design["K"])
    W = np.eye(run.n)
    P = solve_lyapunov(A, W)
    w, w_model = _mismatch(run, ctrl)
    V, Vdot = 0.5 * _form(E, P), _form(E, P, run.Edot)
    s = P[-1, :] @ E
    eWe, sw = _form(E, W), s * w
    note = f"V = 1/2 E^T P E, A^T P + P A = -I, P = {np.round(P, 6).tolist()}"
    certs = {
        "Lyapunov decrease": _cert("Lyapunov decrease", "dV/dt <= -1/2 E^T W E (the "
                                   "nominal model, d = 0)", t, Vdot, -0.5 * eWe,
                                   _ptol(Vdot, eWe), note=note),
        "Lyapunov decrease corrected": _cert(
            "Lyapunov decrease corrected", "dV/dt <= -1/2 E^T W E + s w, s = B^T P E, "
            "w = f + g u + d - f0 - g0 u", t, Vdot, -0.5 * eWe + sw, _ptol(Vdot, eWe, sw),
            note=note),
    }
    pre_c = {"nominal model": _nominal_model_condition(run, w_model),
             "d = 0": _zero_condition("d = 0", "d(t) = 0 along the trajectory", t,
                                      np.abs(run.d), _ptol(run.d))}
    return pre_c, certs, {"w": w, "s": s, "V": V, "Vdot": Vdot}, math.nan, ""


def _linear_hinf(run: LoopRun, ctrl, rho, Q):
    """The linear H-infinity baseline: ``E' = (A - B B^T P/(2r)) E + B w``;
    ``V = 1/2 E^T P E``; (6) gives ``dV/dt <= -1/2 E^T Q E + 1/2 rho^2 w^2``
    and ``int E^T Q E <= 2 V(0) + rho^2 int w^2``; the textbook's ``w = d``."""
    t, E, d = run.t, run.E, run.d
    des = ctrl.design
    K, P, r = np.asarray(des["K"], float), np.asarray(des["P"], float), float(des["r"])
    rho_ = float(des["rho"]) if rho is None else float(rho)
    Q_ = np.asarray(des["Q"], float) if Q is None else np.asarray(Q, float)
    q_note = "Q given" if Q is not None else "Q the design's"
    A = closed_loop_matrix(K)
    _, B = companion(run.n)
    w, w_model = _mismatch(run, ctrl)
    V, Vdot = 0.5 * _form(E, P), _form(E, P, run.Edot)
    eQe = _form(E, Q_)
    r2 = rho_ ** 2
    I_eQe, err_eQe = _quad(eQe, t)
    I_d2, err_d2 = _quad(d * d, t)
    I_w2, err_w2 = _quad(w * w, t)
    ratio = I_w2[-1] / I_d2[-1] if I_d2[-1] > 0 else math.inf
    note = (f"V = 1/2 E^T P E, rho = {rho_:g}, r = {r:g}; int w^2 / int d^2 = {ratio:.4g} "
            f"over [0, {t[-1]:g}] s (w = d + the model mismatch)")
    certs = {
        "dissipation": _cert("dissipation", "dV/dt <= -1/2 E^T Q E + 1/2 rho^2 d^2 (the "
                             "nominal model)", t, Vdot, -0.5 * eQe + 0.5 * r2 * d * d,
                             _ptol(Vdot, eQe, r2 * d * d), note=note),
        "dissipation corrected": _cert(
            "dissipation corrected", "dV/dt <= -1/2 E^T Q E + 1/2 rho^2 w^2, "
            "w = f + g u + d - f0 - g0 u", t, Vdot, -0.5 * eQe + 0.5 * r2 * w * w,
            _ptol(Vdot, eQe, r2 * w * w), note=note),
        "attenuation": _cert(
            "attenuation", "int_0^T E^T Q E dt <= 2 V(0) + rho^2 int_0^T d^2 dt", t, I_eQe,
            2.0 * V[0] + r2 * I_d2, err_eQe + r2 * err_d2 + _ptol(I_eQe, V[0], r2 * I_d2),
            note=note),
        "attenuation corrected": _cert(
            "attenuation corrected", "int_0^T E^T Q E dt <= 2 V(0) + rho^2 int_0^T w^2 dt", t,
            I_eQe, 2.0 * V[0] + r2 * I_w2,
            err_eQe + r2 * err_w2 + _ptol(I_eQe, V[0], r2 * I_w2), note=note),
    }
    pre_c = {"(6)": _riccati_condition(P, A, rho_, r, B, Q_, q_note),
             "nominal model": _nominal_model_condition(run, w_model)}
    signals = {"w": w, "s": P[-1, :] @ E, "V": V, "Vdot": Vdot, "int_w2": I_w2,
               "int_d2": I_d2}
    return pre_c, certs, signals, math.nan, ""


def _baseline_report(run: LoopRun, parts) -> CertificateReport:
    """The report of a baseline's certificate function from its parts
    (preconditions, certificates, signals, alpha and its source)."""
    pre_c, certs, signals, alpha_, source = parts
    report = CertificateReport(certs)
    report.baseline = run.blocks["controller"].kind
    report.alpha = alpha_
    report.alpha_source = source
    report.preconditions = pre_c
    report.signals = signals
    return report


def _certainty_equivalence_certificate(run: LoopRun, *, theta) -> CertificateReport:
    """The registered certificate of the certainty-equivalence baseline."""
    return _baseline_report(run, _certainty_equivalence(run, run.blocks["controller"], theta))


def _sliding_mode_certificate(run: LoopRun, *, theta) -> CertificateReport:
    """The registered certificate of the sliding-mode baseline."""
    return _baseline_report(run, _sliding_mode(run, run.blocks["controller"], theta))


def _feedback_linearizing_certificate(run: LoopRun) -> CertificateReport:
    """The registered certificate of the feedback-linearising baseline."""
    return _baseline_report(run, _feedback_linearizing(run, run.blocks["controller"], None))


def _linear_hinf_certificate(run: LoopRun, *, rho, Q) -> CertificateReport:
    """The registered certificate of the linear H-infinity baseline (rho > 0
    and Q symmetric positive definite when given)."""
    if rho is not None:
        rho = check_positive(rho, "rho")
    if Q is not None:
        Q = check_symmetric_positive_definite(Q, "Q")
        if Q.shape != (run.n, run.n):
            raise ValueError(f"Q must be ({run.n}, {run.n}), got shape {Q.shape}")
    return _baseline_report(run, _linear_hinf(run, run.blocks["controller"], rho, Q))


# --- Theorems 1 and 2 as registered certificates -------------------------------

_THEOREM_1 = _Theorem(1, augmented=False)
_THEOREM_2 = _Theorem(2, augmented=True)


def _theorem_report(run: LoopRun, tr: _Trajectory, report: CertificateReport, pre_c: dict,
                    V: np.ndarray, Vdot: np.ndarray) -> CertificateReport:
    """What the reports of Theorems 1 and 2 share: the theorem, alpha, the
    preconditions, the hypotheses on the adaptation law and theta, the
    signals."""
    report.theorem = tr.theorem.number
    report.alpha = tr.alpha
    report.alpha_source = tr.alpha_source
    report.preconditions = pre_c
    report.hypotheses = {"adaptation law": _adaptation_hypothesis(run, tr),
                         "theta known": _theta_hypothesis(tr)}
    report.signals = {"alpha_hat": tr.a_hat, "s": tr.s, "V": V, "Vdot": Vdot,
                      "V_half": tr.V_half, "Vdot_half": tr.Vdot_half,
                      "Delta_M": tr.delta_M, "eps1": tr.e1, "eps2": tr.e2, "d": tr.d}
    return report


def _theorem_1_certificate(run: LoopRun, *, theta, alpha, rho, Q) -> CertificateReport:
    """The registered certificate of Theorem 1: (16), (17), (11), printed and
    corrected; the preconditions Assumptions 1-2 and (6)."""
    tr = _trajectory(run, theta, alpha, _THEOREM_1)
    report = CertificateReport()
    pre_c = {"Assumption 1": _assumption_1(tr), "Assumption 2": _assumption_2(tr)}
    rho_, r, B, Q_, q_note = _theorem_1_weights(tr, rho, Q, run.blocks["controller"])
    pre_c["(6)"] = _condition_6(tr, rho_, r, B, Q_, q_note)
    w1 = _theorem_1_terms(tr, rho_, r, Q_)
    report["(16)"], report["(16) corrected"] = _inequality_16(tr, w1)
    report["(17)"], report["(17) corrected"] = _inequality_17(tr, w1)
    report["(11)"], report["(11) corrected"] = _inequality_11(tr, w1)
    return _theorem_report(run, tr, report, pre_c, tr.V_half, tr.Vdot_half)


def _theorem_2_certificate(run: LoopRun, *, theta, alpha, rho=None, Q=None
                           ) -> CertificateReport:
    """The registered certificate of Theorem 2: (24), (25), printed and
    corrected; the preconditions Assumptions 1-2 and ``P, W``.  ``rho`` and
    ``Q`` (Theorem 1's) are not read."""
    tr = _trajectory(run, theta, alpha, _THEOREM_2)
    report = CertificateReport()
    pre_c = {"Assumption 1": _assumption_1(tr), "Assumption 2": _assumption_2(tr),
             "P, W": _lyapunov_condition(tr)}
    w2 = _theorem_2_terms(tr)
    report["(24)"], report["(24) corrected"] = _inequality_24(tr, w2)
    report["(25)"], report["(25) corrected"] = _inequality_25(tr, w2)
    return _theorem_report(run, tr, report, pre_c, w2.V, w2.Vdot)


# --- the registry of controller kinds --------------------------------------------

_OPTIONS = ("theta", "alpha", "rho", "Q")


@dataclass(frozen=True, eq=False)
class ControllerKind:
    """The certificate of a kind of controller: an entry of the registry.

    Made by :func:`~adaptive_hinf.certificates.register`; the fields are
    its arguments, kept as attributes of the same names.

    Parameters
    ----------
    kind : str
        The kind, as the controller blocks carry it (``block.kind``).
    certificate : callable
        ``certificate(run, **options)``: the certificates of a run
        (:class:`~adaptive_hinf.certificates.LoopRun`), a
        :class:`~adaptive_hinf.certificates.CertificateReport` or a dict
        ``label -> Certificate``.
    options : tuple of str
        The keywords of :func:`check` it takes (of ``'theta'``,
        ``'alpha'``, ``'rho'``, ``'Q'``), passed on by name.
    requires : tuple of str
        The blocks besides the plant and the controller the loop must have
        (``('adaptation',)`` for Theorems 1 and 2).
    design : str
        Whose claims the certificates are, as the ``outside`` of a
        certificate names it (``'Theorem 1'``).
    absorbs : dict
        ``label -> hypotheses``: the certificates that stay inside the
        design though those hypotheses of the loop fail (the corrected
        certificates of a baseline that carry what an actuator does).

    See Also
    --------
    adaptive_hinf.certificates.register : Makes and registers one.
    adaptive_hinf.certificates.registered : The registered ones.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> entry = ah.certificates.registered()["hinf"]
    >>> entry.design, entry.options, entry.requires
    ('Theorem 1', ('theta', 'alpha', 'rho', 'Q'), ('adaptation',))
    """

    kind: str
    certificate: Callable[..., Any]
    options: tuple[str, ...] = ()
    requires: tuple[str, ...] = ()
    design: str = ""
    absorbs: dict = field(default_factory=dict)


_KINDS: dict[str, ControllerKind] = {}


def register(kind: str, certificate: Callable[..., Any], *, options: Sequence[str] = (),
             requires: Sequence[str] = (), design: str | None = None,
             absorbs: Mapping[str, Sequence[str]] | None = None,
             replace: bool = False) -> ControllerKind:
    """Register the certificate function of a kind of controller.

    :func:`check` reads the ``kind`` the loop's controller block carries
    and calls the function registered for it with the run
    (:class:`~adaptive_hinf.certificates.LoopRun`) and the options it
    takes; it adds the hypotheses on the loop's wiring (state feedback, an
    ideal actuator, an exogenous d), marks the certificates ``outside`` the
    design where one does not hold, and the samples and the signals ``'t'``
    and ``'E'``.  The kinds of the toolbox are registered: ``'hinf'``
    (Theorem 1), ``'adaptive'`` (Theorem 2) and the baselines'
    (``'certainty_equivalence'``, ``'sliding_mode'``,
    ``'feedback_linearizing'``, ``'linear_hinf'``).  Registering a kind
    again with the fields it has (every one ``==``) leaves its entry there,
    so that running a definition twice registers it once; other fields for
    a kind already registered are refused unless ``replace``.

    Parameters
    ----------
    kind : str
        The kind, as the blocks carry it in their attribute ``kind``.
    certificate : callable
        ``certificate(run, **options)`` returning the certificates, a
        :class:`~adaptive_hinf.certificates.CertificateReport` (with, if it
        likes, ``preconditions``, ``hypotheses``, ``signals``, ``alpha``,
        ``alpha_source``, ``theorem``, ``baseline``) or a dict
        ``label -> Certificate`` (make them with
        :meth:`Certificate.from_sides`).
    options : sequence of str, optional
        The keywords of :func:`check` it takes, of ``'theta'``, ``'alpha'``,
        ``'rho'``, ``'Q'`` (each passed, None when not given); :func:`check`
        refuses the others.  Default none.
    requires : sequence of str, optional
        The roles of the blocks it reads besides ``'plant'`` and
        ``'controller'`` (``'adaptation'``, ``'disturbance'``,
        ``'reference'``); :func:`check` refuses a loop without them.
        Default none.
    design : str, optional
        Whose claims the certificates are, in the ``outside`` of a
        certificate (``'Theorem 1 assumes ...'``); default ``'the <kind>
        controller's design'``.
    absorbs : dict, optional
        ``label -> hypotheses``: certificates that stay inside the design
        though those hypotheses fail; default none.
    replace : bool, optional
        Replace the entry of a kind already registered with other fields;
        default False.

    Returns
    -------
    ControllerKind
        The entry registered (the one registered already, if its fields are
        these).

    Raises
    ------
    ValueError
        For a ``kind`` that is not a non-empty string, a ``certificate``
        that is not callable, an option that :func:`check` does not have,
        or a kind already registered with other fields (without
        ``replace``).

    See Also
    --------
    adaptive_hinf.certificates.unregister : Removes an entry.
    adaptive_hinf.certificates.registered : The registered entries.
    adaptive_hinf.certificates.check : Calls the entry of the loop's controller.

    Examples
    --------
    A proportional-derivative law from outside the toolbox on the
    cart-pendulum, a block carrying ``kind = 'pd'``, with the certificate
    ``dV/dt <= 0`` for ``V = 1/2 E^T E``:

    >>> import numpy as np
    >>> import control as ct
    >>> import adaptive_hinf as ah
    >>> def pd_law(t, x, u, params):
    ...     e0, e1 = u[0] - u[2], u[1] - u[3]
    ...     return [-20.0 * e0 - 10.0 * e1, e1 + e0, 0.0]
    >>> pd = ct.nlsys(None, pd_law,
    ...               inputs=["x[0]", "x[1]", "yr[0]", "yr[1]", "yr[2]", "alpha_hat"],
    ...               outputs=["u", "s", "phi_s_norm"], name="controller")
    >>> pd.kind, pd.order, pd.tracking_controller = "pd", 2, True
    >>> def pd_certificate(run):
    ...     V_dot = np.einsum("it,it->t", run.E, run.Edot)
    ...     return {"V decreases": ah.certificates.Certificate.from_sides(
    ...         "V decreases", "d/dt (1/2 E^T E) <= 0", run.t, V_dot, 0.0)}
    >>> ah.certificates.register("pd", pd_certificate)        # doctest: +ELLIPSIS
    ControllerKind(kind='pd', ...)
    >>> s = ah.paper.cart_pendulum_scenario(case=1, rho=0.3)
    >>> loop = ah.closed_loop(s.blocks["plant"], s.blocks["reference"], pd,
    ...                       ah.baselines.frozen_adaptation())
    >>> r = ah.simulate(loop, 1.0, ah.initial_state(loop, {"plant": [0.05, 0.0]}))
    >>> report = ah.certificates.check(loop, r)
    >>> report.kind, list(report), report.hypotheses["state feedback"].holds
    ('pd', ['V decreases'], True)
    >>> ah.certificates.unregister("pd").kind
    'pd'
    """
    if not isinstance(kind, str) or not kind:
        raise ValueError(f"kind must be a non-empty string, got {kind!r}")
    if not callable(certificate):
        raise ValueError(f"certificate must be a function certificate(run, **options), "
                         f"got {certificate!r}")
    options = tuple(options)
    bad = [o for o in options if o not in _OPTIONS]
    if bad:
        raise ValueError(f"options {bad} are not options of check (its options: "
                         f"{list(_OPTIONS)})")
    entry = ControllerKind(kind, certificate, options, tuple(requires),
                           design if design is not None else f"the {kind} controller's design",
                           {label: tuple(h) for label, h in (absorbs or {}).items()})
    return add_entry(_KINDS, kind, entry, "certificate of kind", replace)


def unregister(kind: str) -> ControllerKind:
    """Remove the certificate of a kind from the registry.

    Parameters
    ----------
    kind : str
        A registered kind.

    Returns
    -------
    ControllerKind
        The entry removed (pass its fields to :func:`register` to restore it).

    Raises
    ------
    ValueError
        For a kind that is not registered (the message lists those that are).

    See Also
    --------
    adaptive_hinf.certificates.register : Registers one.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.certificates.unregister("no_such_kind")   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: no certificate is registered for the kind 'no_such_kind' (registered: 'hinf', ...
    """
    return _KINDS.pop(_registered_kind(kind))


def registered() -> dict[str, ControllerKind]:
    """The registered kinds of controller and their certificates (a copy).

    Returns
    -------
    dict
        ``kind -> ControllerKind``, the toolbox's kinds first.

    See Also
    --------
    adaptive_hinf.certificates.register : Registers another.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> list(ah.certificates.registered())  # doctest: +NORMALIZE_WHITESPACE
    ['hinf', 'adaptive', 'certainty_equivalence', 'sliding_mode', 'feedback_linearizing',
     'linear_hinf']
    """
    return dict(_KINDS)


def _registered_kind(kind, block=None) -> str:
    """``kind`` if registered, else the error naming it and the registered ones."""
    if isinstance(kind, str) and kind in _KINDS:
        return kind
    known = ", ".join(repr(k) for k in _KINDS)
    of = f" of the controller {block.name!r}" if block is not None else ""
    raise ValueError(f"no certificate is registered for the kind {kind!r}{of} (registered: "
                     f"{known}); register one with adaptive_hinf.certificates.register")


def _entry_of(ctrl) -> ControllerKind:
    """The registry's entry of a controller block, by its ``kind``."""
    kind = getattr(ctrl, "kind", None)
    if kind is None:
        raise ValueError(f"the controller block {ctrl.name!r} carries no kind: the "
                         "certificates are found by the attribute kind of the controller "
                         "(the theorems' controllers, the baselines and a block registered "
                         "with adaptive_hinf.certificates.register carry one)")
    return _KINDS[_registered_kind(kind, ctrl)]


register("hinf", _theorem_1_certificate, options=_OPTIONS, requires=("adaptation",),
         design="Theorem 1")
register("adaptive", _theorem_2_certificate, options=_OPTIONS, requires=("adaptation",),
         design="Theorem 2")
register("certainty_equivalence", _certainty_equivalence_certificate, options=("theta",),
         design="the certainty_equivalence baseline's textbook design")
register("sliding_mode", _sliding_mode_certificate, options=("theta",),
         design="the sliding_mode baseline's textbook design")
# w = f + g u + d - (f0 + g0 u_c) carries what an actuator does to u: the
# corrected certificates of these two hold behind one (module docstring)
register("feedback_linearizing", _feedback_linearizing_certificate,
         design="the feedback_linearizing baseline's textbook design",
         absorbs={"Lyapunov decrease corrected": ("ideal actuator",)})
register("linear_hinf", _linear_hinf_certificate, options=("rho", "Q"),
         design="the linear_hinf baseline's textbook design",
         absorbs={"dissipation corrected": ("ideal actuator",),
                  "attenuation corrected": ("ideal actuator",)})


# --- the check ----------------------------------------------------------------

def check(scenario: Scenario | ct.InterconnectedSystem,
          response: ct.TimeResponseData | None = None, *,
          theta: Callable[[float], np.ndarray] | None = None,
          alpha: float | None = None, rho: float | None = None, Q: ArrayLike | None = None
          ) -> CertificateReport:
    """Check the inequalities of Theorem 1 or 2, or of a baseline controller's
    textbook design, along a simulated trajectory.

    The certificate is the one registered for the ``kind`` the loop's
    controller block carries (:func:`register`; ``'hinf'``, ``'adaptive'``,
    the baselines' and those registered from outside the toolbox).

    Parameters
    ----------
    scenario : Scenario or control.InterconnectedSystem
        A scenario (:mod:`adaptive_hinf.paper` or any
        :class:`~adaptive_hinf.scenario.Scenario`) or a closed loop from
        :func:`adaptive_hinf.closed_loop`.  Everything is read from its blocks: the plant's
        ``f`` and ``g``, the controller's ``K``, ``P``, bounds, theorem and parameters
        (``delta_i``, ``sigma_i``, ``r``), the adaptation gain.  A controller from
        :mod:`adaptive_hinf.baselines` gets its own certificates (module docstring), read
        from its ``design`` and parameters; a controller of another registered kind, those
        its certificate function computes.
    response : control.TimeResponseData, optional
        A response of that loop with its states (``Scenario.simulate()`` or
        :func:`adaptive_hinf.simulate`); its ``params`` override the blocks'.
        Default: ``scenario.simulate()``.
    theta : callable, optional
        ``theta(t) -> array`` (p values), the plant's true time-varying
        parameter, used for the true ``alpha = max ||theta(t)||`` (Theorem 1)
        or ``alpha_a = max ||[theta(t); d(t)]||`` (Theorem 2) over the
        horizon.  Default: ``scenario.design['theta']`` when the scenario
        has it (the paper's scenarios, the tasks of
        :mod:`adaptive_hinf.gallery`), else the plant block's attribute
        ``theta`` (the true theta(t) its default bounds refer to), else none;
        nothing is chosen by a scenario's name.  For the
        certainty-equivalence baseline: the true values of its regressor's
        parameters (``[m_c + m_p, m_p]``, ``[a, b, c]``); default from the
        plant's ``parameters``.  For the sliding mode: the theta of
        Assumption 2, for the precondition ``||theta|| <= alpha`` (none by
        default).  Refused for the other baselines.
    alpha : float, optional
        Use this ``alpha`` (or ``alpha_a``) instead (Theorems 1 and 2 only;
        a baseline's design values come from its block and the response's
        params).  Without ``theta`` or
        ``alpha`` (a loop that is not the paper's), ``alpha`` is the
        smallest value for which Assumption 2 holds along the trajectory,
        ``max (|f| - L)/||phi||`` (Theorem 1) or ``max (|f + d| - L)/||phi_a||``
        (Theorem 2).
    rho : float, optional
        Attenuation level of Theorem 1; default ``scenario.design['rho']``.
        For the linear H-infinity baseline, > 0; default its
        ``design['rho']``.
    Q : array_like, optional
        Weighting matrix of Theorem 1; default ``scenario.design['Q']``, or,
        when only ``rho`` is known, the largest Q that (6) admits,
        ``-(A^T P + P A + (1/rho^2 - 1/r) P B B^T P)``.  For the linear
        H-infinity baseline, n x n symmetric positive definite; default its
        ``design['Q']``.

    Returns
    -------
    CertificateReport
        A dict ``label -> Certificate``: ``'(16)'``, ``'(16) corrected'``,
        ``'(17)'``, ``'(17) corrected'``, ``'(11)'``, ``'(11) corrected'``
        (Theorem 1) or ``'(24)'``, ``'(24) corrected'``, ``'(25)'``,
        ``'(25) corrected'`` (Theorem 2); ``.preconditions`` holds the
        assumptions and the design condition along the trajectory.  For a
        baseline (``.theorem`` None, ``.baseline`` its kind):
        ``'Lyapunov decrease'`` and ``'Lyapunov decrease corrected'``
        (certainty equivalence, feedback linearisation); ``'sliding
        condition'``, ``'sliding condition corrected'``, ``'boundary layer'``
        (sliding mode); ``'dissipation'``, ``'attenuation'`` and their
        ``' corrected'`` (linear H-infinity).  ``.hypotheses`` holds the
        hypotheses of the theorem (or textbook design) on the loop: state
        feedback (the controller reads the plant's state X itself), an
        ideal actuator (u reaches the plant without dynamics or saturation),
        the disturbance as the plant's input d, and for the theorems the
        adaptation law (10)/(20) and whether theta(t) is known.  Where a
        required one does not hold (an observer, an actuator lag, a
        saturation that acts, a leakage) the inequalities are still
        evaluated, and each is marked ``outside`` the theorem with the reason
        (``CertificateReport.outside``), in its printed form too.

    Raises
    ------
    ValueError
        For bad arguments; a loop that is not a continuous-time closed loop
        without external inputs, with a plant of the toolbox and a controller
        block carrying a ``kind``; a kind with no registered certificate (the
        message lists the registered kinds); an option (``theta``,
        ``alpha``, ``rho``, ``Q``) the kind's certificate does not take; a
        loop without a block the kind requires (the adaptation law for
        Theorems 1 and 2); a response without the loop's states or not
        starting at t = 0; Theorem 1 without rho (given, the scenario's or
        the controller's).

    See Also
    --------
    adaptive_hinf.certificates.CertificateReport : the report returned.
    adaptive_hinf.certificates.register : the certificate of a kind of controller.
    adaptive_hinf.certificates.paper_theta : the true theta(t) of the paper's loops.
    adaptive_hinf.design.check_riccati_inequality : the design condition (6) alone.
    adaptive_hinf.simulate : a response to check.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.scenario("genesio_tesi")
    >>> report = ah.certificates.check(s, s.simulate(T=10.0))
    >>> sorted(report)
    ['(24)', '(24) corrected', '(25)', '(25) corrected']
    >>> report["(24)"].holds, report["(24) corrected"].holds
    (False, True)
    >>> round(report["(25)"].worst_margin, 6), report["(25)"].where   # printed integral
    (-40.0, 0.0)

    A baseline: linear H-infinity on the cart-pendulum with the paper's
    time-varying masses; the textbook's dissipation (``w = d``) fails, the
    one with the model mismatch in ``w`` holds:

    >>> from adaptive_hinf import comparison
    >>> s = comparison.comparison_scenario("cart_pendulum", "linear_hinf")
    >>> report = ah.certificates.check(s, s.simulate(T=5.0))
    >>> report.baseline, report["dissipation"].holds, report["dissipation corrected"].holds
    ('linear_hinf', False, True)

    Behind an actuator lag the loop is outside Theorem 1: the inequalities are
    evaluated and marked with the hypothesis the loop does not meet:

    >>> import control as ct
    >>> import numpy as np
    >>> s = ah.paper.cart_pendulum_scenario(case=1, rho=0.3)
    >>> loop = ah.closed_loop(**s.blocks, actuator=ct.tf([20], [1, 20], name="lag"))
    >>> r = ah.simulate(loop, 2.0, ah.initial_state(loop, {"plant": [0.05, 0.0]}))
    >>> report = ah.certificates.check(loop, r, rho=0.3, Q=2 * np.eye(2))
    >>> report.hypotheses["ideal actuator"].holds
    False
    >>> print(report["(16)"].outside)
    Theorem 1 assumes u reaching the plant unchanged, here controller.u -> lag (1 state) -> plant.u
    """
    roles = _roles(scenario)
    system, blocks = roles[0], roles[1]
    entry = _entry_of(blocks["controller"])
    given = {"theta": theta, "alpha": alpha, "rho": rho, "Q": Q}
    refused = [k for k, v in given.items() if v is not None and k not in entry.options]
    if refused:
        takes = ", ".join(entry.options) if entry.options else "none"
        raise ValueError(f"{', '.join(refused)}: the certificate of the controller kind "
                         f"{entry.kind!r} ({entry.design}) does not take "
                         f"{' or '.join(refused)} (its options: {takes})")
    for role in entry.requires:
        if role not in blocks:
            raise ValueError(f"no {role} block found in {system.name}")
    run = _run(scenario, response, roles)
    result = entry.certificate(run, **{k: given[k] for k in entry.options})
    report = result if isinstance(result, CertificateReport) else CertificateReport(result)
    wrong = [k for k, c in report.items() if not isinstance(c, Certificate)]
    if wrong:
        raise ValueError(f"the certificate function of the kind {entry.kind!r} returned "
                         f"{wrong} not as Certificate values (make them with "
                         "Certificate.from_sides)")
    report.kind = entry.kind
    hyps = _loop_hypotheses(run)
    hyps.update(getattr(report, "hypotheses", None) or {})
    keep = {(label, h) for label, hs in entry.absorbs.items() for h in hs}
    _mark_outside(report, hyps, entry.design, keep=keep)
    for attr, default in (("theorem", None), ("baseline", None), ("alpha", math.nan),
                          ("alpha_source", "")):
        if not hasattr(report, attr):
            setattr(report, attr, default)
    report.preconditions = dict(getattr(report, "preconditions", None) or {})
    report.hypotheses = hyps
    report.samples = int(run.t.size)
    report.signals = {"t": run.t, "E": run.E, **(getattr(report, "signals", None) or {})}
    return report
