"""The uncertainty description of Assumptions 1 and 2, kept apart from the plant.

The controllers of the paper know the plant only through three functions:

* ``b(X) > 0`` with ``g(X, t) >= b(X)`` (Assumption 1);
* ``L(X)`` and the regressor ``phi(X)`` with
  ``|f(X, t)| <= L(X) + phi(X)^T theta(t)``, ``||theta(t)|| <= alpha``
  (Assumption 2, read with the absolute value the proofs use).

This module holds their description (:class:`~adaptive_hinf.UncertaintyBounds`, written as a
template by :func:`template_bounds`) and their audit against a plant
(:func:`audit`); the bounds of the toolbox's plants sit beside their models in
:mod:`adaptive_hinf.plants`, and :func:`derive` derives them from a model.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._checks import as_real_array, check_integer, check_positive
from ._codegen import ScalarFunction

if TYPE_CHECKING:
    from .models import ControlAffinePlant

__all__ = ["UncertaintyBounds"]


@dataclass(frozen=True)
class UncertaintyBounds:
    """``L(X)``, ``phi(X)`` and ``b(X)`` of Assumptions 1 and 2.

    Parameters
    ----------
    L : callable or sympy expression
        ``L(X) -> float``, the known part of the bound on ``|f|``.
    phi : callable or sequence of sympy expressions
        ``phi(X) -> array of shape (p,)``, the regressor.
    b : callable or sympy expression
        ``b(X) -> float``, a positive lower bound on ``g(X, t)``.

        Any of the three may be given as sympy expressions of the states of
        ``ah.state_symbols(n)`` (``phi`` as a list of p expressions; numbers
        allowed): then all three are written into one template, which the
        controllers inline and numba compiles (the ``symbolic`` extra).
    n_params : int
        p, the length of ``phi(X)`` and of theta(t).
    description : str, optional
        Where the bound comes from, for the record; default ``''``.
    evaluate : callable, optional
        ``evaluate(X) -> (L(X), ||phi(X)||^2, b(X))`` in one call, what the
        controllers need; give it when the three share work.  Default: from
        ``L``, ``phi`` and ``b``.

    Raises
    ------
    ValueError
        If ``L``, ``phi`` or ``b`` is neither callable nor (for all given as
        expressions) a sympy expression, ``n_params`` is not an integer >= 1,
        ``phi`` given as expressions does not have ``n_params`` of them,
        ``description`` is not a string, or ``evaluate`` is given and not
        callable.

    See Also
    --------
    adaptive_hinf.bounds.template_bounds : The same bounds written as one template.
    adaptive_hinf.bounds.audit : Checks Assumptions 1 and 2 against a plant.
    adaptive_hinf.bounds.derive : Derives the bounds from a plant family's model.
    adaptive_hinf.adaptive_controller : A controller that reads the bounds.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> bounds = ah.UncertaintyBounds(
    ...     L=lambda X: X[0] ** 2, phi=lambda X: -np.asarray(X), b=lambda X: 1.0,
    ...     n_params=3)
    >>> bounds.phi([1.0, 2.0, 3.0])
    array([-1., -2., -3.])

    As sympy expressions:

    >>> import sympy as sp
    >>> X, t = ah.state_symbols(2)
    >>> bd = ah.UncertaintyBounds(L=9.81 * sp.Abs(sp.sin(X[0])), phi=[X[1]], b=2,
    ...                           n_params=1)
    >>> bd.evaluate([0.0, 3.0])
    (0.0, 9.0, 2.0)
    """

    L: Callable[[np.ndarray], float]
    phi: Callable[[np.ndarray], np.ndarray]
    b: Callable[[np.ndarray], float]
    n_params: int
    description: str = ""
    evaluate: Callable[[np.ndarray], tuple[float, float, float]] | None = None

    def __reduce__(self):
        return _reduce_bounds(self)

    def __setstate__(self, state):
        _set_state(self, state)

    def __post_init__(self):
        if _any_expression(self.L, self.phi, self.b):
            _expressions_to_template(self)
            return
        for fname in ("L", "phi", "b"):
            if not callable(getattr(self, fname)):
                raise ValueError(f"UncertaintyBounds.{fname} must be callable")
        p = self.n_params
        check_integer(p, "n_params", 1)
        if not isinstance(self.description, str):
            raise ValueError(f"description must be a string, got {self.description!r}")
        if self.evaluate is None:
            L, phi, b = self.L, self.phi, self.b
            evaluate = functools.partial(_combined, L, phi, b)

            if all(_is_numba(fn) for fn in (L, phi, b)):
                # numba functions: so is their combination, which a compiled
                # right-hand side (simulate(..., integrator='numba')) then calls
                import numba

                def combined(X):
                    ph = phi(X)
                    return L(X), np.dot(ph, ph), b(X)

                evaluate = numba.njit(combined)

            object.__setattr__(self, "evaluate", evaluate)
            object.__setattr__(self, "_evaluate_made", True)
        elif not callable(self.evaluate):
            raise ValueError("UncertaintyBounds.evaluate must be callable")


def _combined(L, phi, b, X):
    """``(L(X), ||phi(X)||^2, b(X))`` from the three functions (what the
    controllers read when no ``evaluate`` is given)."""
    ph = phi(X)
    return L(X), float(np.dot(ph, ph)), b(X)


def _reduce_bounds(self):
    """Pickle as the arguments that rebuild the bounds (the ``evaluate`` made
    from L, phi, b is made again), with what the expressions left."""
    evaluate = None if getattr(self, "_evaluate_made", False) else self.evaluate
    state = {k: v for k, v in vars(self).items() if k == "expressions"}
    return (UncertaintyBounds, (self.L, self.phi, self.b, self.n_params, self.description,
                                evaluate), state or None)


def _set_state(self, state):
    for key, value in state.items():
        object.__setattr__(self, key, value)


def _any_expression(L, phi, b) -> bool:
    from ._symbolic import is_expression

    items = [L, b] + (list(phi) if isinstance(phi, (list, tuple)) else [phi])
    return any(is_expression(v) for v in items)


def _expressions_to_template(self) -> None:
    """``L``, ``phi``, ``b`` given as sympy expressions of ``ah.state_symbols``:
    written as one template (:func:`template_bounds`), its functions replacing
    the expressions."""
    import sympy as sp

    from ._symbolic import scalar_function, state_symbols

    phi = list(self.phi) if isinstance(self.phi, (list, tuple)) else [self.phi]
    p = self.n_params
    check_integer(p, "n_params", 1)
    if len(phi) != p:
        raise ValueError(f"phi has {len(phi)} expressions but n_params = {p}")
    items = [self.L, *phi, self.b]
    used = set().union(*(sp.sympify(v).free_symbols for v in items))
    index = [int(s.name[1:]) for s in used if s.name[:1] == "x" and s.name[1:].isdigit()]
    X, t = state_symbols(max(index, default=1))
    body = scalar_function("bounds_terms", [("L", self.L), *[(f"phi{i}", e)
                                                            for i, e in enumerate(phi)],
                                            ("b", self.b)], X, t).body
    made = template_bounds("symbolic", int(p), body, description=self.description)
    for fname in ("L", "phi", "b", "evaluate"):
        object.__setattr__(self, fname, getattr(made, fname))
    object.__setattr__(self, "expressions", {"L": items[0], "phi": phi, "b": items[-1]})


def _is_numba(fn) -> bool:
    """Whether ``fn`` is a function compiled by ``numba.njit``."""
    return type(fn).__name__ == "CPUDispatcher" and hasattr(fn, "py_func")


class _Term:
    """One result of a bounds template (``L`` or ``b``), or the regressor
    ``phi`` (an array of results ``start:stop``), as a picklable function of X."""

    def __init__(self, terms: ScalarFunction, start: int, stop: int | None = None) -> None:
        self.terms, self.start, self.stop = terms, start, stop
        self.__name__ = self.__qualname__ = f"{terms.name}[{start}]"

    def __call__(self, X):
        out = self.terms(X)
        if self.stop is None:
            return out[self.start]
        return np.array(out[self.start:self.stop])


def template_bounds(name: str, n_params: int, body: str, *, description: str = "",
                    squared_norm: str = "sum") -> UncertaintyBounds:
    """:class:`UncertaintyBounds` written once, as a template.

    Parameters
    ----------
    name : str
        Name of the generated functions.
    n_params : int
        p, the length of the regressor.
    body : str
        Straight-line template of ``X`` (read as ``X[0]``, ...) assigning
        ``L``, ``phi0``, ..., ``phi{p-1}`` and ``b``, with the functions of
        ``math`` the templates know.
    description : str, optional
        Where the bound comes from; default ``''``.
    squared_norm : {'sum', 'dot'}, optional
        How ``||phi||^2`` is summed: ``'sum'`` term by term, left to right;
        ``'dot'`` with :func:`numpy.dot` (which may fuse multiplications and
        additions, so it rounds differently, as the BLAS of the machine does,
        and makes a vector at every evaluation of compiled code; for
        reproducing a result computed that way).  Default ``'sum'``, which
        every plant of the library uses.

    Returns
    -------
    UncertaintyBounds
        Its ``evaluate`` is the template the controllers inline.

    Raises
    ------
    ValueError
        If ``n_params`` is not an integer >= 1, ``squared_norm`` is neither
        ``'sum'`` nor ``'dot'``, or ``body`` is not a valid template.

    See Also
    --------
    adaptive_hinf.UncertaintyBounds : The bounds from three functions or sympy expressions.
    adaptive_hinf.bounds.audit : Checks the bounds against a plant.
    adaptive_hinf.bounds.derive : Derives the bounds from a plant family's model.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> bd = ah.bounds.template_bounds(
    ...     "pendulum", 1, "L = 9.81 * fabs(sin(X[0]))\\nphi0 = X[1]\\nb = 2.0")
    >>> bd.evaluate([0.0, 3.0]), bd.phi([0.0, 3.0])
    ((0.0, 9.0, 2.0), array([3.]))
    """
    p = n_params
    check_integer(p, "n_params", 1)
    phis = tuple(f"phi{i}" for i in range(p))
    if squared_norm == "sum":
        pp = "pp = " + " + ".join(f"{v} * {v}" for v in phis)
    elif squared_norm == "dot":
        pp = f"_ph = _array([{', '.join(phis)}])\npp = float(_dot(_ph, _ph))"
    else:
        raise ValueError(f"squared_norm must be 'sum' or 'dot', got {squared_norm!r}")
    terms = ScalarFunction(f"{name}_terms", ("X",), ("L", *phis, "b"), body)
    evaluate = ScalarFunction(f"{name}_bounds", ("X",), ("L", "pp", "b"), body + "\n" + pp)
    return UncertaintyBounds(_Term(terms, 0), _Term(terms, 1, 1 + p), _Term(terms, 1 + p),
                             p, description=description, evaluate=evaluate)


# --- audit of the bounds against a plant ------------------------------------

@dataclass(frozen=True)
class AuditCheck:
    """One condition of :func:`audit`, over all sampled states and times.

    Made by :func:`audit`, not by hand; each parameter is kept as the
    attribute of the same name.  ``str()`` gives a one-line verdict.

    Parameters
    ----------
    statement : str
        The condition.
    holds : bool
        Whether its margin is >= 0 (up to round-off) at every sample.
    worst_margin : float
        The smallest margin (the worst violation when negative).
    where_X : numpy.ndarray or None
        The state of the worst margin (None for a condition on theta alone).
    where_t : float or None
        The time of the worst margin (None for a condition on X alone).
    required : bool
        Whether the proofs need it (``AuditResult.holds`` is the conjunction
        of the required conditions); default True.

    See Also
    --------
    adaptive_hinf.bounds.audit : The audit that makes the checks.
    adaptive_hinf.bounds.AuditResult : The checks of one audit together.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> plant = ah.genesio_tesi()
    >>> result = ah.bounds.audit(plant, ah.genesio_tesi_bounds(), [(-1, 1)] * 3,
    ...                          theta=plant.theta, alpha=8.5, n_states=20, n_times=11)
    >>> check = result.checks["theta in Omega"]
    >>> check.holds, round(check.worst_margin, 3), check.where_X, check.where_t
    (True, 2.133, None, 14.0)
    >>> print(check)
    theta(t) in Omega: ||theta(t)|| <= alpha: holds; worst margin 2.133 at t = 14 s
    """

    statement: str
    holds: bool
    worst_margin: float
    where_X: np.ndarray | None
    where_t: float | None
    required: bool = True

    def __str__(self) -> str:
        where = []
        if self.where_X is not None:
            where.append("X = " + np.array2string(np.asarray(self.where_X), precision=4))
        if self.where_t is not None:
            where.append(f"t = {self.where_t:.4g} s")
        verdict = "holds" if self.holds else "FAILS"
        tag = "" if self.required else " (not required by the proofs)"
        return (f"{self.statement}: {verdict}{tag}; worst margin {self.worst_margin:.4g}"
                + (f" at {', '.join(where)}" if where else ""))


@dataclass(frozen=True)
class AuditResult:
    """The result of :func:`audit`.

    Made by :func:`audit`, not by hand; each parameter is kept as the
    attribute of the same name.  ``str()`` gives a report, one line per check.

    Parameters
    ----------
    holds : bool
        All required conditions hold on the samples.
    checks : dict
        ``name -> AuditCheck``: ``'Assumption 1: b > 0'``,
        ``'Assumption 1: g >= b'``, ``'Assumption 2'`` (``|f| <= L + alpha
        ||phi||``, theta in its set, the reading the proofs use) and, with
        ``theta``, ``'theta in Omega'``, ``'Assumption 2 with ||theta(t)||'``
        (``|f| <= L + ||theta(t)|| ||phi||``), and, not required,
        ``'Assumption 2 with theta(t)'`` (``|f| <= L + phi^T theta(t)``) and
        ``'(5) as printed'`` (``f <= L + phi^T theta(t)``).
    alpha : float
        The radius of Omega used.
    alpha_required : float
        The smallest alpha with which ``|f| <= L + alpha ||phi||`` holds on the
        samples (``inf`` if ``|f| > L`` where ``phi = 0``).
    n_samples : int
        Number of (state, time) pairs evaluated.

    Attributes
    ----------
    worst_violation : AuditCheck or None
        The failed required condition with the most negative margin, or None
        when all required conditions hold.

    See Also
    --------
    adaptive_hinf.bounds.audit : The audit that makes the result.
    adaptive_hinf.bounds.AuditCheck : One of its checks.
    adaptive_hinf.bounds.DerivedBounds : Derived bounds, audited by their own method.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> plant = ah.genesio_tesi()
    >>> result = ah.bounds.audit(plant, ah.genesio_tesi_bounds(), [(-1, 1)] * 3,
    ...                          theta=plant.theta, alpha=8.5, n_states=20, n_times=11)
    >>> result.holds, result.n_samples, result.alpha, round(result.alpha_required, 4)
    (True, 319, 8.5, 5.6451)
    >>> result.worst_violation is None
    True
    """

    holds: bool
    checks: dict
    alpha: float
    alpha_required: float
    n_samples: int

    @property
    def worst_violation(self) -> AuditCheck | None:
        """The failed required condition with the most negative margin, or None.

        None when every required condition holds.

        See Also
        --------
        adaptive_hinf.bounds.AuditCheck : What it is: a check, with its worst margin and where.
        adaptive_hinf.bounds.audit : The audit that makes the result.

        Examples
        --------
        The bounds of (28) with a radius of Omega too small for theta(t):

        >>> import adaptive_hinf as ah
        >>> result = ah.bounds.audit(ah.genesio_tesi(), ah.genesio_tesi_bounds(),
        ...                          [(-1, 1)] * 3, alpha=1.0, n_states=20, n_times=11)
        >>> worst = result.worst_violation
        >>> worst.statement
        'Assumption 2: |f(X,t)| <= L(X) + alpha ||phi(X)|| (theta in Omega)'
        >>> worst.holds, worst.worst_margin < 0
        (False, True)
        """
        failed = [c for c in self.checks.values() if c.required and not c.holds]
        return min(failed, key=lambda c: c.worst_margin) if failed else None

    def __str__(self) -> str:
        head = (f"audit over {self.n_samples} (X, t) samples, alpha = {self.alpha:.6g} "
                f"(smallest admissible {self.alpha_required:.6g}): "
                + ("holds" if self.holds else "FAILS"))
        return "\n".join([head] + [f"  {c}" for c in self.checks.values()])


def _audit_check(statement, margin, scale, Xs, ts, required=True, strict=False):
    """Worst of a margin array of shape (n_states, n_times), (n_states,) or
    (n_times,); ``strict`` asks margin > 0, else margin >= -round-off."""
    margin = np.asarray(margin, dtype=float)
    m = np.where(np.isfinite(margin), margin, -np.inf)
    k = np.unravel_index(int(np.argmin(m)), m.shape)
    if strict:
        holds = bool(np.all(m > 0))
    else:
        holds = bool(np.all(m >= -1e-12 * (1.0 + np.asarray(scale))))
    if m.ndim == 2:
        wX, wt = Xs[k[0]].copy(), float(ts[k[1]])
    elif Xs is None:
        wX, wt = None, float(ts[k[0]])
    else:
        wX, wt = Xs[k[0]].copy(), None
    return AuditCheck(statement, holds, float(m[k]), wX, wt, required)


def _audit_inputs(plant, bounds, box, T, alpha, theta, n_states, n_times, seed):
    """The arguments of :func:`audit` checked (the same errors, in the same
    order): ``(box, n, T, alpha)``."""
    if not isinstance(bounds, UncertaintyBounds):
        raise ValueError(f"bounds must be an UncertaintyBounds, got {type(bounds).__name__}")
    if not (callable(getattr(plant, "f", None)) and callable(getattr(plant, "g", None))):
        raise ValueError("plant must have f(X, t) and g(X, t) (a ControlAffinePlant)")
    if alpha is None and theta is None:
        raise ValueError("give alpha (the radius of Omega) or theta(t) (the true parameter)")
    box = as_real_array(box, "box")
    n = getattr(plant, "order", box.shape[0] if box.ndim == 2 else 0)
    if box.shape != (n, 2) or not np.all(np.isfinite(box)) or np.any(box[:, 1] < box[:, 0]):
        raise ValueError(f"box must be {n} finite (low, high) pairs")
    T = check_positive(T, "T")
    if alpha is not None:
        alpha = check_positive(alpha, "alpha", allow_zero=True)
    if theta is not None and not callable(theta):
        raise ValueError("theta must be a callable theta(t) -> array")
    check_integer(seed, "seed", 0)
    for v, nm in ((n_states, "n_states"), (n_times, "n_times")):
        check_integer(v, nm, 1)
    return box, n, T, alpha


@dataclass(frozen=True)
class _Samples:
    """The states ``Xs`` (m x n) and times ``ts`` of :func:`audit` and, on them,
    ``F = f(X, t)``, ``G = g(X, t)`` (m x times), ``Lv = L(X)``,
    ``Phi = phi(X)`` (m x p), ``Bv = b(X)``, ``phin = ||phi(X)||``; made
    once by ``_samples``."""

    Xs: np.ndarray
    ts: np.ndarray
    F: np.ndarray
    G: np.ndarray
    Lv: np.ndarray
    Phi: np.ndarray
    Bv: np.ndarray
    phin: np.ndarray


def _samples(plant, bounds, box, n, T, n_states, n_times, states, seed) -> _Samples:
    """Random states in the box, its centre and (for n <= 8) corners, the
    ``states`` given; uniform times on ``[0, T]``; the plant and the bounds
    evaluated on them."""
    rng = np.random.default_rng(seed)
    lo, hi = box[:, 0], box[:, 1]
    parts = [lo + (hi - lo) * rng.random((n_states, n)), 0.5 * (lo + hi)[None, :]]
    if n <= 8:
        corners = np.array(np.meshgrid(*box, indexing="ij")).reshape(n, -1).T
        parts.append(corners)
    if states is not None:
        extra = np.atleast_2d(as_real_array(states, "states"))
        if extra.ndim != 2 or extra.shape[1] != n:
            raise ValueError(f"states must have shape (m, {n}), got {extra.shape}")
        if not np.all(np.isfinite(extra)):
            raise ValueError("states must be finite")
        parts.append(extra)
    Xs = np.concatenate(parts)
    ts = np.linspace(0.0, T, n_times)

    F = np.array([[float(plant.f(X, t)) for t in ts] for X in Xs])
    G = np.array([[float(plant.g(X, t)) for t in ts] for X in Xs])
    Lv = np.array([float(bounds.L(X)) for X in Xs])
    Phi = np.array([np.atleast_1d(np.asarray(bounds.phi(X), dtype=float)) for X in Xs])
    Bv = np.array([float(bounds.b(X)) for X in Xs])
    phin = np.linalg.norm(Phi, axis=1)
    return _Samples(Xs, ts, F, G, Lv, Phi, Bv, phin)


@dataclass(frozen=True)
class _ThetaSamples:
    """``th = theta(t)`` (times x p) on the times of the samples, its norm
    ``thn`` and ``pt = L(X) + phi(X)^T theta(t)`` (m x times); made once by
    ``_theta_samples``."""

    th: np.ndarray
    thn: np.ndarray
    pt: np.ndarray


def _theta_samples(theta, s: _Samples) -> _ThetaSamples:
    """theta(t) at the sampled times (with as many values as phi(X))."""
    th = np.array([np.atleast_1d(np.asarray(theta(t), dtype=float)) for t in s.ts])
    if th.shape[1] != s.Phi.shape[1]:
        raise ValueError(f"theta(t) has {th.shape[1]} values, phi(X) {s.Phi.shape[1]}")
    thn = np.linalg.norm(th, axis=1)
    return _ThetaSamples(th, thn, s.Lv[:, None] + s.Phi @ th.T)


def _assumption_1_b_positive(s: _Samples) -> AuditCheck:
    """Assumption 1, first half: ``b(X) > 0`` at every sampled state (strict)."""
    return _audit_check("Assumption 1: b(X) > 0", s.Bv, 0.0, s.Xs, None, strict=True)


def _assumption_1_g_above_b(s: _Samples) -> AuditCheck:
    """Assumption 1, second half: ``g(X, t) >= b(X)`` at every (X, t)."""
    return _audit_check("Assumption 1: g(X,t) >= b(X)", s.G - s.Bv[:, None], np.abs(s.G),
                        s.Xs, s.ts)


def _alpha_required(s: _Samples) -> float:
    """The smallest alpha with ``|f| <= L + alpha ||phi||`` on the samples,
    ``max (|f| - L)/||phi||`` (``inf`` if ``|f| > L`` where ``phi = 0``)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        excess = np.abs(s.F) - s.Lv[:, None]
        need = np.where(s.phin[:, None] > 0, excess / s.phin[:, None],
                        np.where(excess > 0, np.inf, 0.0))
    return float(max(np.max(need), 0.0))


def _assumption_2(s: _Samples, alpha: float) -> AuditCheck:
    """Assumption 2 as the proofs use it (theta anywhere in Omega):
    ``|f(X, t)| <= L(X) + alpha ||phi(X)||`` at every (X, t)."""
    bound = s.Lv[:, None] + alpha * s.phin[:, None]
    return _audit_check(
        "Assumption 2: |f(X,t)| <= L(X) + alpha ||phi(X)|| (theta in Omega)",
        bound - np.abs(s.F), np.abs(s.F) + bound, s.Xs, s.ts)


def _theta_in_omega(s: _Samples, th: _ThetaSamples, alpha: float) -> AuditCheck:
    """``theta(t)`` in Omega: ``||theta(t)|| <= alpha`` at every sampled time."""
    return _audit_check("theta(t) in Omega: ||theta(t)|| <= alpha", alpha - th.thn, alpha,
                        None, s.ts)


def _assumption_2_theta_norm(s: _Samples, th: _ThetaSamples) -> AuditCheck:
    """Assumption 2 with theta(t) in its set at each t (what the proof of
    Theorem 2 needs to fold d(t) into theta_a(t)):
    ``|f(X, t)| <= L(X) + ||theta(t)|| ||phi(X)||``."""
    tv = s.Lv[:, None] + s.phin[:, None] * th.thn[None, :]
    return _audit_check(
        "|f(X,t)| <= L(X) + ||theta(t)|| ||phi(X)|| (theta(t) in its set at each t)",
        tv - np.abs(s.F), np.abs(s.F) + tv, s.Xs, s.ts)


def _assumption_2_theta(s: _Samples, th: _ThetaSamples) -> AuditCheck:
    """Assumption 2 pointwise, ``|f(X, t)| <= L(X) + phi(X)^T theta(t)``
    (for the record: the proofs do not need it)."""
    return _audit_check("|f(X,t)| <= L(X) + phi(X)^T theta(t)", th.pt - np.abs(s.F),
                        np.abs(s.F) + np.abs(th.pt), s.Xs, s.ts, required=False)


def _inequality_5(s: _Samples, th: _ThetaSamples) -> AuditCheck:
    """(5) as printed, one-sided: ``f(X, t) <= L(X) + phi(X)^T theta(t)``
    (for the record: the proofs use the absolute value)."""
    return _audit_check("(5) as printed: f(X,t) <= L(X) + phi(X)^T theta(t)", th.pt - s.F,
                        np.abs(s.F) + np.abs(th.pt), s.Xs, s.ts, required=False)


def audit(plant: ControlAffinePlant, bounds: UncertaintyBounds, box: ArrayLike, *,
          T: float = 20.0, alpha: float | None = None,
          theta: Callable[[float], np.ndarray] | None = None, n_states: int = 400,
          n_times: int = 101, states: ArrayLike | None = None, seed: int = 0
          ) -> AuditResult:
    """Audit Assumptions 1 and 2 of the paper for ``bounds`` against ``plant``.

    Samples states X in a box (uniformly at random, plus the box's centre and
    corners, plus any ``states`` given) and times on ``[0, T]``, evaluates the
    plant's ``f(X, t)``, ``g(X, t)`` and the bounds' ``L(X)``, ``phi(X)``,
    ``b(X)`` at every pair, and checks

    * Assumption 1: ``b(X) > 0`` and ``g(X, t) >= b(X)``;
    * Assumption 2, ``|f(X, t)| <= L(X) + phi(X)^T theta`` for some theta in
      ``Omega = {||theta|| <= alpha}``, i.e. ``|f| <= L + alpha ||phi||``: the
      reading the proofs use (they bound ``theta^T phi B^T P E`` by
      ``alpha ||phi B^T P E||``);
    * with ``theta``: ``||theta(t)|| <= alpha`` and
      ``|f| <= L + ||theta(t)|| ||phi||`` at each t (what the proof of
      Theorem 2 needs to fold ``d(t)`` into ``theta_a(t)``), and, for the
      record (not required by the proofs), the pointwise
      ``|f| <= L + phi^T theta(t)`` and the one-sided (5) as printed,
      ``f <= L + phi^T theta(t)``.

    Parameters
    ----------
    plant : ControlAffinePlant
        Supplies ``f(X, t)`` and ``g(X, t)`` (:mod:`adaptive_hinf.plants`).
    bounds : UncertaintyBounds
        ``L``, ``phi``, ``b``.
    box : sequence of (low, high)
        One interval per state, in the states' units (e.g. rad, rad/s).
    T : float, optional
        Horizon (s) of the sampled times, default 20.
    alpha : float, optional
        Radius of Omega.  Default ``max ||theta(t)||`` over the sampled times.
    theta : callable, optional
        ``theta(t) -> array`` (p values), the plant's true parameter.  One of
        ``alpha`` and ``theta`` must be given.
    n_states, n_times : int, optional
        Random states (default 400) and uniform times (default 101).
    states : array_like, optional
        More states to audit, shape (m, n) (e.g. a simulated trajectory).
    seed : int, optional
        Seed (>= 0) of the random states; default 0.

    Returns
    -------
    AuditResult
        ``.holds``, ``.checks`` (each with its worst margin and where),
        ``.worst_violation``, ``.alpha_required``.

    Raises
    ------
    ValueError
        If ``bounds`` is not an :class:`~adaptive_hinf.UncertaintyBounds`;
        ``plant`` has no callable ``f`` and ``g``; neither ``alpha`` nor
        ``theta`` is given; ``box`` is not n finite ``(low, high)`` pairs with
        ``low <= high``; ``T`` is not a finite number > 0; ``alpha`` is not a
        finite number >= 0; ``theta`` is not callable or ``theta(t)`` has not
        as many values as ``phi(X)``; ``states`` is not a finite array of shape
        (m, n); ``seed`` is not an integer >= 0; or ``n_states`` or
        ``n_times`` is not an integer >= 1.  What the plant's or the bounds'
        functions raise at a sampled state propagates.

    See Also
    --------
    adaptive_hinf.bounds.AuditResult : What the audit returns.
    adaptive_hinf.bounds.derive : Derived bounds, with the audit as a method.
    adaptive_hinf.UncertaintyBounds : The bounds audited.
    adaptive_hinf.certificates.check : The theorems' inequalities along a simulated run.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> eta = lambda t: np.array([ah.paper_pole_mass(t)
    ...                           / (ah.paper_cart_mass(t) + ah.paper_pole_mass(t))])
    >>> box = [(-1.5, 1.5), (-5.0, 5.0)]
    >>> ah.bounds.audit(ah.cart_pendulum(), ah.cart_pendulum_bounds(), box,
    ...                 theta=eta, n_states=100, n_times=21).holds
    True
    >>> wrong = ah.cart_pendulum_bounds(m_max=0.5)        # b(X) too large
    >>> result = ah.bounds.audit(ah.cart_pendulum(), wrong, box, theta=eta,
    ...                          n_states=100, n_times=21)
    >>> result.holds, result.worst_violation.statement
    (False, 'Assumption 1: g(X,t) >= b(X)')
    """
    box, n, T, alpha = _audit_inputs(plant, bounds, box, T, alpha, theta, n_states, n_times,
                                     seed)
    s = _samples(plant, bounds, box, n, T, n_states, n_times, states, seed)
    checks = {"Assumption 1: b > 0": _assumption_1_b_positive(s),
              "Assumption 1: g >= b": _assumption_1_g_above_b(s)}
    th = None
    if theta is not None:
        th = _theta_samples(theta, s)
        if alpha is None:
            alpha = float(th.thn.max())
    alpha = check_positive(alpha, "alpha", allow_zero=True)
    alpha_required = _alpha_required(s)
    checks["Assumption 2"] = _assumption_2(s, alpha)
    if th is not None:
        checks["theta in Omega"] = _theta_in_omega(s, th, alpha)
        checks["Assumption 2 with ||theta(t)||"] = _assumption_2_theta_norm(s, th)
        checks["Assumption 2 with theta(t)"] = _assumption_2_theta(s, th)
        checks["(5) as printed"] = _inequality_5(s, th)
    holds = all(c.holds for c in checks.values() if c.required)
    return AuditResult(holds, checks, alpha, alpha_required, int(s.Xs.shape[0] * s.ts.size))

__all__ += ["AuditCheck", "AuditResult", "audit"]


__all__ += ["template_bounds"]


# --- bounds derived from a model (built on the audit above) --------------------

#: The rigour of a step of :func:`derive`, from the strongest to the weakest:
#: ``'exact'`` (up to round-off), ``'rigorous'`` (an interval enclosure, possibly
#: wider than the true range), ``'given'`` (a range stated, taken as true),
#: ``'sampled'`` (widened by a margin, not proven).
RIGOR = ("exact", "rigorous", "given", "sampled")

__all__ += ["RIGOR"]
