"""The uncertainty description of Assumptions 1 and 2 derived from a plant's
model: :func:`adaptive_hinf.bounds.derive` (whose Notes give the method).

The family's template (``f`` and ``g`` as straight-line code) is read into
sympy expressions of the states, the known parameters (numbers) and the
uncertain ones (symbols: those given a range, those that change in time, and
``t`` itself where the body reads it); the ranges, the monotonicity and the
sign of ``b`` come from the interval arithmetic of :mod:`._interval`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ._checks import as_real_array, check_finite, check_integer, check_positive
from ._interval import NoEnclosure, enclose, sign_over
from .bounds import RIGOR, AuditResult, UncertaintyBounds, audit
from .models import PlantFamily, TimeLaw, template_statements, value_at

if TYPE_CHECKING:
    from .models import ControlAffinePlant

__all__ = ["DerivationStep", "DerivedBounds", "derive"]

#: Samples of a law on [0, T] (its range), and of t in a coefficient.
LAW_SAMPLES = 20001
#: An interval enclosure is used where it is at most this much wider than the
#: sampled range (else the enclosure is refined on subintervals, then sampled).
ENCLOSURE_SLACK = 0.25
#: An enclosure is the range where it exceeds the sampled range by at most
#: this fraction of the width on either side.
TIGHT = 1e-6
#: The most enclosures computed to refine one range by splitting.
ENCLOSURE_BUDGET = 4000
#: The most parameter points of an envelope (vertices times grid points).
MAX_ENVELOPE_POINTS = 64


@dataclass(frozen=True)
class DerivationStep:
    """One step of :func:`~adaptive_hinf.bounds.derive`.

    Made by :func:`~adaptive_hinf.bounds.derive`, not by hand (its
    ``DerivedBounds.steps``); each parameter is kept as the attribute of the
    same name.

    Parameters
    ----------
    quantity : str
        What was derived (``'range of cart_mass'``, ``'L(X)'``, ``'b(X)'``, ...).
    result : str
        Its value.
    method : str
        How it was obtained.
    rigor : str
        One of :data:`~adaptive_hinf.bounds.RIGOR`: ``'exact'``,
        ``'rigorous'``, ``'given'``, ``'sampled'``.

    See Also
    --------
    adaptive_hinf.bounds.derive : The derivation that records the steps.
    adaptive_hinf.bounds.DerivedBounds : The result that holds them (``steps``).
    adaptive_hinf.bounds.RIGOR : The rigours, from the strongest to the weakest.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> d = ah.bounds.derive(ah.FAMILIES["mass_spring_damper"], box=[(-1, 1), (-1, 1)])
    >>> step = d.steps[0]
    >>> step.quantity, step.result, step.rigor
    ('range of mass', '[1, 1.5] kg', 'exact')
    """

    quantity: str
    result: str
    method: str
    rigor: str


@dataclass(frozen=True)
class DerivedBounds:
    """The result of :func:`~adaptive_hinf.bounds.derive`.

    Made by :func:`~adaptive_hinf.bounds.derive`, not by hand; each parameter
    is kept as the attribute of the same name.  ``str()`` gives a summary line
    and the table of the steps (:meth:`table`).

    Parameters
    ----------
    bounds : UncertaintyBounds
        ``L``, ``phi``, ``b`` (written from sympy expressions into one template,
        so the controllers inline and numba compiles them).
    alpha : float
        The radius of Omega, ``sup ||theta(t)||``.
    theta : callable
        ``theta(t) -> array`` for the model's parameter values (the true
        parameter the bounds refer to; what :meth:`audit` checks).
    form : str
        ``'regressor'`` or ``'envelope'``.
    ranges : dict
        The range of each uncertain quantity (``'t'`` included where the
        model reads the time), by name.
    box : numpy.ndarray
        The states' box, shape (n, 2).
    T : float
        The horizon (s) of the laws' ranges.
    steps : tuple of DerivationStep
        How each part was obtained, and how rigorous it is.
    expressions : dict
        The sympy expressions ``'L'``, ``'phi'`` (a list), ``'b'``.
    plant : ControlAffinePlant
        The plant the model describes (what :meth:`audit` checks by default).

    Attributes
    ----------
    rigor : str
        The weakest rigour of the steps (one of
        :data:`~adaptive_hinf.bounds.RIGOR`).

    See Also
    --------
    adaptive_hinf.bounds.derive : The derivation that makes the result.
    adaptive_hinf.bounds.DerivationStep : One step of the derivation.
    adaptive_hinf.bounds.audit : The audit that :meth:`audit` runs.
    adaptive_hinf.design.autodesign : A design from derived bounds.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> d = ah.bounds.derive(ah.FAMILIES["mass_spring_damper"], box=[(-1, 1), (-1, 1)])
    >>> d.form, d.rigor, d.bounds.n_params, round(d.alpha, 6)    # 1/1 - 1/1.5, halved
    ('regressor', 'rigorous', 1, 0.333333)
    >>> [round(v, 6) for v in d.ranges["mass"]], d.T
    ([1.0, 1.5], 20.0)
    >>> d.audit(n_states=50, n_times=21).holds
    True
    """

    bounds: UncertaintyBounds
    alpha: float
    theta: Callable[[float], np.ndarray]
    form: str
    ranges: dict
    box: np.ndarray
    T: float
    steps: tuple
    expressions: dict
    plant: Any

    @property
    def rigor(self) -> str:
        """The weakest rigour of the steps (one of :data:`~adaptive_hinf.bounds.RIGOR`).

        See Also
        --------
        adaptive_hinf.bounds.RIGOR : The rigours, from the strongest to the weakest.
        adaptive_hinf.bounds.DerivedBounds.table : Each step with its rigour.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> d = ah.bounds.derive(ah.FAMILIES["mass_spring_damper"], box=[(-1, 1), (-1, 1)])
        >>> d.rigor, d.steps[-1].quantity, d.steps[-1].rigor   # b > 0 by an enclosure
        ('rigorous', 'b(X) > 0', 'rigorous')
        """
        return max((s.rigor for s in self.steps), key=RIGOR.index)

    def audit(self, plant: ControlAffinePlant | None = None, *, box: ArrayLike | None = None,
              T: float | None = None, **options: Any) -> AuditResult:
        """:func:`~adaptive_hinf.bounds.audit` of these bounds, with their
        ``alpha`` and ``theta``, against ``plant`` (default the model's) on
        ``box`` (default the derivation's) and [0, T].

        Parameters
        ----------
        plant : ControlAffinePlant, optional
            The plant to check against.
        box : sequence of (low, high), optional
            The states' box.
        T : float, optional
            Horizon (s).
        **options
            Passed on to :func:`~adaptive_hinf.bounds.audit` (``n_states``,
            ``n_times``, ``states``, ``seed``).

        Returns
        -------
        AuditResult
            The audit's result, with ``alpha`` and ``theta`` of the derivation.

        See Also
        --------
        adaptive_hinf.bounds.audit : The audit, with its checks and its errors.
        adaptive_hinf.bounds.AuditResult : What it returns.

        Examples
        --------
        The bounds derived for masses in [1, 1.5] kg hold for the model, not for
        a 2 kg cart:

        >>> import adaptive_hinf as ah
        >>> d = ah.bounds.derive(ah.FAMILIES["mass_spring_damper"], box=[(-1, 1), (-1, 1)])
        >>> d.audit(box=[(-2, 2), (-2, 2)], T=5.0, n_states=20, n_times=11).holds
        True
        >>> heavy = d.audit(ah.mass_spring_damper(mass=2.0), n_states=20, n_times=11)
        >>> heavy.holds, heavy.worst_violation.statement
        (False, 'Assumption 1: g(X,t) >= b(X)')
        """
        return audit(self.plant if plant is None else plant, self.bounds,
                     self.box if box is None else box, T=self.T if T is None else T,
                     alpha=self.alpha, theta=self.theta, **options)

    def table(self) -> str:
        """The steps as a plain-text table (what ``str`` shows).

        Returns
        -------
        str
            A header line and one line per step: its quantity, result and
            rigour (each cut to 44 characters) and how it was obtained.

        See Also
        --------
        adaptive_hinf.bounds.DerivationStep : One line of the table.
        adaptive_hinf.bounds.DerivedBounds.rigor : The weakest rigour in the table.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> d = ah.bounds.derive(ah.FAMILIES["mass_spring_damper"], box=[(-1, 1), (-1, 1)])
        >>> lines = d.table().splitlines()
        >>> lines[0].split(), len(lines) == 1 + len(d.steps)
        (['quantity', 'result', 'rigour', 'how'], True)
        >>> " ".join(lines[-1].split())
        'b(X) > 0 >= 0.666667 on the box rigorous interval arithmetic over the box'
        """
        rows = [("quantity", "result", "rigour", "how")]
        rows += [(s.quantity, s.result, s.rigor, s.method) for s in self.steps]
        w = [min(max(len(r[i]) for r in rows), 44) for i in range(3)]
        lines = []
        for r in rows:
            cells = [(r[i] if len(r[i]) <= w[i] else r[i][:w[i] - 3] + "...").ljust(w[i])
                     for i in range(3)]
            lines.append("  ".join(cells + [r[3]]).rstrip())
        return "\n".join(lines)

    def __str__(self) -> str:
        return (f"{self.form} bounds, p = {self.bounds.n_params}, alpha = {self.alpha:.6g}, "
                f"weakest step: {self.rigor}\n{self.table()}")


# --- the model as sympy expressions ------------------------------------------

def _namespace(sp) -> dict:
    """The template's functions and constants as sympy's."""
    return {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "exp": sp.exp, "log": sp.log,
            "sqrt": sp.sqrt, "fabs": sp.Abs, "tanh": sp.tanh, "sinh": sp.sinh,
            "cosh": sp.cosh, "asin": sp.asin, "acos": sp.acos, "atan": sp.atan,
            "atan2": sp.atan2, "log1p": lambda a: sp.log(1 + a),
            "expm1": lambda a: sp.exp(a) - 1, "floor": sp.floor, "ceil": sp.ceiling,
            "hypot": lambda a, b: sp.sqrt(a * a + b * b), "pi": sp.pi, "inf": sp.oo,
            "float": lambda v: v}


def _law_expression(sp, law: TimeLaw, t):
    """A TimeLaw as a sympy expression of ``t``."""
    ns = {**_namespace(sp), **{k: sp.Float(v) for k, v in law.coefficients.items()}, "t": t}
    return sp.sympify(eval(law.expression, {"__builtins__": {}}, ns))


def _model_expressions(sp, family: PlantFamily, known: dict, uncertain: dict, X, t):
    """f and g of the family's body, with the states ``X``, the known
    parameters as numbers and the uncertain ones as symbols; the temporaries
    that read no state but an uncertain quantity kept as atoms (so that f is
    collected in few terms), with their expressions."""
    ns: dict[str, Any] = {**_namespace(sp), "X": X, "t": t,
                          **{k: sp.Float(v) for k, v in known.items()}, **uncertain}
    states = set(X)
    quantities = set(uncertain.values()) | {t}
    atoms: dict = {}
    for line in template_statements(family.body):
        target, rhs = (s.strip() for s in line.split("=", 1))
        try:
            value = eval(rhs, {"__builtins__": {}}, ns)
        except TypeError as exc:
            raise ValueError(f"derive: the model {family.name!r} computes {target} by "
                             f"{rhs!r}, which branches on an uncertain quantity or a state "
                             f"({exc}); derive needs f and g as expressions") from None
        value = sp.sympify(value)
        free = value.free_symbols
        if target not in ("f", "g") and not free & states and free & (quantities | set(atoms)) \
                and not value.is_Symbol:
            atom = sp.Symbol(f"_{target}", real=True)
            atoms[atom] = value.xreplace(atoms)
            value = atom
        ns[target] = value
    return ns["f"], ns["g"], atoms


# --- ranges ------------------------------------------------------------------

def _widened(lo: float, hi: float, margin: float) -> tuple[float, float]:
    w = hi - lo
    if w == 0.0:
        w = abs(hi)
    return lo - margin * w, hi + margin * w


def _tight(enc: tuple[float, float], sampled: tuple[float, float]) -> bool:
    """Whether an enclosure is the sampled range, to :data:`TIGHT` of its width
    (a grid misses a smooth extremum by about its spacing squared)."""
    tol = TIGHT * max(sampled[1] - sampled[0], 1e-12 * (1.0 + abs(sampled[1])))
    return enc[0] >= sampled[0] - tol and enc[1] <= sampled[1] + tol


def _refined(expr, box: dict, sym, sampled: tuple[float, float]) -> tuple[float, float]:
    """The enclosure of ``expr`` over ``box`` as the union of the enclosures on
    pieces of the interval of ``sym``, the pieces whose enclosure reaches
    beyond the ``sampled`` range split in two until the union is that range
    or :data:`ENCLOSURE_BUDGET` enclosures have been computed."""
    lo, hi = box[sym]
    edges = np.linspace(lo, hi, 65)
    pieces = [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]
    tol = TIGHT * max(sampled[1] - sampled[0], 1e-12 * (1.0 + abs(sampled[1])))
    spent = 0
    while True:
        encs = [enclose(expr, {**box, sym: piece}) for piece in pieces]
        spent += len(pieces)
        out = (min(e[0] for e in encs), max(e[1] for e in encs))
        if _tight(out, sampled) or spent >= ENCLOSURE_BUDGET:
            return out
        loose = [k for k, e in enumerate(encs)
                 if e[0] < sampled[0] - tol or e[1] > sampled[1] + tol]
        if len(loose) + spent > ENCLOSURE_BUDGET:
            return out
        split = []
        for k, piece in enumerate(pieces):
            if k in set(loose):
                m = 0.5 * (piece[0] + piece[1])
                split += [(piece[0], m), (m, piece[1])]
            else:
                split.append(piece)
        pieces = split


def _sampled_range(sp, expr, box: dict, monotone: set, n_dense: int) -> tuple[float, float]:
    """``expr`` on the vertices of the monotone symbols times a grid of the
    others (``n_dense`` points each)."""
    syms = sorted(expr.free_symbols, key=str)
    axes = [np.array(box[s]) if s in monotone else np.linspace(box[s][0], box[s][1], n_dense)
            for s in syms]
    grids = np.meshgrid(*axes, indexing="ij")
    fn = sp.lambdify(syms, expr, modules="numpy")
    with np.errstate(all="ignore"):
        vals = np.broadcast_to(np.asarray(fn(*grids), dtype=float), grids[0].shape)
    if not np.all(np.isfinite(vals)):
        raise ValueError(f"derive: {expr} is not finite everywhere on the parameter box")
    return float(vals.min()), float(vals.max())


def _range_of(sp, expr, box: dict, margin: float
              ) -> tuple[float, float, str, str]:
    """``(low, high, method, rigour)``: the range of ``expr`` (of the symbols of
    ``box``) over the box."""
    syms = sorted(expr.free_symbols, key=str)
    if not syms:
        v = float(expr)
        return v, v, "a constant", "exact"
    monotone = {s for s in syms if sign_over(sp.diff(expr, s), box) is not None}
    if len(monotone) == len(syms) and len(syms) <= 10:
        vals = [float(expr.xreplace(dict(zip(syms, v, strict=True))))
                for v in itertools.product(*(box[s] for s in syms))]
        names = ", ".join(str(s) for s in syms)
        return (min(vals), max(vals), f"monotone in {names} (the sign of each derivative, "
                "by interval arithmetic): its extremes at the vertices", "exact")
    others = [s for s in syms if s not in monotone]
    n_dense = LAW_SAMPLES if len(others) == 1 else max(3, int(200000 ** (1 / len(others))))
    sampled = _sampled_range(sp, expr, box, monotone, n_dense)
    width = sampled[1] - sampled[0]
    best = None
    for how in ("", " on subintervals"):
        try:
            if not how:
                enc = enclose(expr, box)
            elif len(others) == 1:
                enc = _refined(expr, box, others[0], sampled)
            else:
                break
        except NoEnclosure:
            continue
        if _tight(enc, sampled):
            return (enc[0], enc[1], f"interval arithmetic{how}: the enclosure, equal to the "
                    "range sampled on a grid", "exact")
        if best is None or enc[1] - enc[0] < best[1][1] - best[1][0]:
            best = (how, enc)
    if best is not None and best[1][1] - best[1][0] <= (1.0 + ENCLOSURE_SLACK) * width:
        how, enc = best
        wider = f", {(enc[1] - enc[0]) / width - 1:.1%} wider than the sampled range" \
            if width > 0 else ""
        return enc[0], enc[1], f"interval arithmetic{how} (an enclosure{wider})", "rigorous"
    lo, hi = _widened(*sampled, margin)
    return (lo, hi, f"sampled on a grid ({n_dense} points per non-monotone quantity) and "
            f"widened by {margin:.0%} of its width", "sampled")


def _parameter_range(sp, p, value, given, T: float, margin: float, t
                     ) -> tuple[float, float, str, str]:
    """The range of an uncertain parameter and how it was found."""
    ts = np.linspace(0.0, T, LAW_SAMPLES)
    if callable(value) and not isinstance(value, TimeLaw):    # a function of a float t
        v = np.array([float(value(float(tt))) for tt in ts])
    else:
        v = np.broadcast_to(np.asarray(value_at(value, ts), dtype=float), ts.shape)
    if not np.all(np.isfinite(v)):
        k = int(np.argmax(~np.isfinite(v)))
        raise ValueError(f"derive: the parameter {p.name} is not finite at t = {ts[k]:.4g} s")
    sampled = (float(v.min()), float(v.max()))
    if given is not None:
        lo, hi = given
        tol = 1e-12 * (1.0 + abs(lo) + abs(hi))
        if sampled[0] < lo - tol or sampled[1] > hi + tol:
            k = int(np.argmax((v < lo - tol) | (v > hi + tol)))
            raise ValueError(f"derive: {p.name} = {v[k]:.6g} {p.unit} at t = {ts[k]:.4g} s "
                             f"leaves its range [{lo:g}, {hi:g}]".replace("  ", " "))
        return lo, hi, "stated in ranges= (the value stays in it on [0, T])", "given"
    if isinstance(value, TimeLaw):
        expr = _law_expression(sp, value, t)
        try:
            enc = enclose(expr, {t: (0.0, T)})
            if not _tight(enc, sampled):
                enc = _refined(expr, {t: (0.0, T)}, t, sampled)
        except NoEnclosure:
            enc = None
        if enc is not None and _tight(enc, sampled):
            return (enc[0], enc[1], f"its law {value.expression} over t in [0, "
                    f"{T:g}] s: interval arithmetic, equal to the sampled range", "exact")
        if enc is not None and enc[1] - enc[0] <= (1 + ENCLOSURE_SLACK) * (sampled[1]
                                                                          - sampled[0]):
            return (enc[0], enc[1], f"its law {value.expression} over t in [0, {T:g}] s: "
                    "interval arithmetic (an enclosure)", "rigorous")
    if p.range is not None and np.isfinite(p.range).all():
        return p.range[0], p.range[1], "the range the family declares", "given"
    lo, hi = _widened(*sampled, margin)
    return (lo, hi, f"sampled at {LAW_SAMPLES} times on [0, {T:g}] s, widened by "
            f"{margin:.0%} of its width", "sampled")


# --- the parts of the bounds ------------------------------------------------

def _collect(sp, f, states: tuple, quantities: set):
    """``(h0, [(c_j, h_j)])`` with ``f = h0 + sum c_j h_j`` (``c_j`` of the
    quantities alone, ``h_j`` of the states alone), or None where f is not
    affine in the quantities; proportional coefficients merged."""
    groups: dict = {}
    for term in sp.Add.make_args(sp.expand(f)):
        coef, xpart = term.as_independent(*states, as_Add=False)
        if xpart.free_symbols & quantities:
            return None
        groups[xpart] = groups.get(xpart, 0) + coef
    h0 = sp.Integer(0)
    merged: list = []
    for xpart, coef in groups.items():
        if not coef.free_symbols & quantities:
            h0 += coef * xpart
            continue
        for item in merged:
            ratio = sp.cancel(coef / item[0])
            if ratio.is_number:
                item[1] += ratio * xpart
                break
        else:
            merged.append([coef, xpart])
    return h0, [(c, h) for c, h in merged]


def _monotone_points(sp, F, states, box_all: dict, qs: list, grid: int):
    """The parameter points of an envelope: the two ends of each quantity in
    which ``F`` is monotone at every state, ``grid`` points of the others;
    and the quantities not shown monotone."""
    fixed = frozenset(states)
    axes, loose = [], []
    for q in qs:
        if sign_over(sp.diff(F, q), box_all, fixed=fixed) is not None:
            axes.append(box_all[q])
        else:
            axes.append(tuple(np.linspace(box_all[q][0], box_all[q][1], grid)))
            loose.append(q)
    points = list(itertools.product(*axes))
    if len(points) > MAX_ENVELOPE_POINTS:
        raise ValueError(f"derive: the envelope needs {len(points)} parameter points (more "
                         f"than {MAX_ENVELOPE_POINTS}): it is not shown monotone in "
                         f"{', '.join(map(str, loose))}; give fewer uncertain quantities, a "
                         f"smaller grid, or bounds by hand")
    return points, loose


def _rigor_of(*rigors: str) -> str:
    return max(rigors, key=RIGOR.index)


class _Theta:
    """``theta(t)`` of derived bounds: each coefficient minus its midpoint,
    with the model's parameter values at t (picklable: the sympy expressions
    are kept as text and compiled on first use)."""

    def __init__(self, names: tuple, values: dict, coefficients: tuple, mids: tuple) -> None:
        self.names, self.values = names, values
        self.coefficients, self.mids = coefficients, np.asarray(mids, dtype=float)
        self._fn: Any = None

    def __getstate__(self):
        return {k: v for k, v in vars(self).items() if k != "_fn"}

    def __setstate__(self, state):
        vars(self).update(state)
        self._fn = None

    def __call__(self, t: float) -> np.ndarray:
        if self._fn is None:
            import sympy as sp

            syms = [sp.Symbol(n, real=True) for n in self.names]
            self._fn = sp.lambdify(syms, [sp.sympify(c, locals=dict(zip(
                self.names, syms, strict=True))) for c in self.coefficients], modules="math")
        args = [float(t) if n == "t" else float(value_at(self.values[n], float(t)))
                for n in self.names]
        return np.asarray(self._fn(*args), dtype=float) - self.mids


class _One:
    """``theta(t) = [1]`` of the envelope form."""

    def __call__(self, t: float) -> np.ndarray:
        return np.ones(1)


def _short(expr, limit: int = 70) -> str:
    text = str(expr)
    return text if len(text) <= limit else text[:limit - 3] + "..."


# --- derive -------------------------------------------------------------------

def _model(model) -> tuple[PlantFamily, dict, Any]:
    if isinstance(model, PlantFamily):
        return model, model.defaults(), model.plant()
    family = getattr(model, "family", None)
    if isinstance(family, PlantFamily):
        return family, dict(model.parameters), model
    raise ValueError("derive: model must be a PlantFamily or a plant built from one (a "
                     "library plant, PlantFamily(...).plant(), or control_affine_plant with "
                     f"sympy expressions), got {type(model).__name__}")


def _check_ranges(ranges, family: PlantFamily) -> dict:
    if ranges is None:
        return {}
    if not isinstance(ranges, Mapping):
        raise ValueError(f"derive: ranges must be a mapping name -> (low, high), got "
                         f"{type(ranges).__name__}")
    names = [p.name for p in family.parameters]
    out = {}
    for name, rng in ranges.items():
        if name not in names:
            raise ValueError(f"derive: {family.name} has no parameter {name!r}; its "
                             f"parameters are {names}")
        try:
            lo, hi = rng
        except (TypeError, ValueError):
            raise ValueError(f"derive: the range of {name} must be (low, high), got "
                             f"{rng!r}") from None
        lo, hi = check_finite(lo, f"the low end of {name}'s range"), \
            check_finite(hi, f"the high end of {name}'s range")
        if not lo <= hi:
            raise ValueError(f"derive: the range of {name} must have low <= high, got "
                             f"({lo:g}, {hi:g})")
        out[name] = (lo, hi)
    return out


def derive(model: PlantFamily | ControlAffinePlant, ranges: Mapping | None = None, *,
           box: ArrayLike, T: float = 20.0, form: str = "auto", grid: int = 9,
           margin: float = 0.05) -> DerivedBounds:
    """``L(X)``, ``phi(X)``, ``b(X)`` and ``alpha`` of Assumptions 1 and 2,
    derived from a plant's model.

    The uncertain quantities are the parameters given a range in ``ranges``,
    the parameters whose values change in time (a :class:`~adaptive_hinf.TimeLaw`
    or a function of t) and the time itself where the model reads it.  Where f
    is affine in them, the bounds have one regressor per group of terms
    (``'regressor'`` form); otherwise they are f's envelope over the
    parameter box (``'envelope'``).  ``DerivedBounds.steps`` says how each
    part was obtained and how rigorous it is.

    Parameters
    ----------
    model : PlantFamily or ControlAffinePlant
        The model: a family (its default parameter values) or a plant built
        from one (its values).
    ranges : mapping of str to (float, float), optional
        The range of each parameter that is not known exactly, by name (in
        the parameter's unit).  A parameter that changes in time and has no
        range here gets its law's range on [0, T].
    box : sequence of (low, high)
        One interval per state (the states' units): where the bounds must
        hold (monotonicity, ``b > 0``, the audit).
    T : float, optional
        Horizon (s) over which the laws' ranges are taken, default 20.
    form : {'auto', 'regressor', 'envelope'}, optional
        ``'auto'``: the regressor form where f is affine in the uncertain
        quantities, the envelope otherwise.
    grid : int, optional
        Points of a quantity the envelope is not shown monotone in (>= 2).
    margin : float, optional
        Fraction of a sampled range's width added on each side (>= 0).

    Returns
    -------
    DerivedBounds
        ``.bounds`` (an :class:`~adaptive_hinf.UncertaintyBounds`), ``.alpha``,
        ``.theta``, ``.steps``, ``.audit()``.

    Raises
    ------
    ValueError
        For a model that is not a family's, an unknown parameter in
        ``ranges``, a value leaving its range, a body that branches on an
        uncertain quantity, nothing uncertain, a ``b(X)`` that is not
        positive on the box, bad ``box``, ``T``, ``form``, ``grid`` or
        ``margin``.
    ImportError
        Without sympy (the ``symbolic`` extra).

    See Also
    --------
    adaptive_hinf.bounds.audit : checks bounds against a plant by sampling.
    adaptive_hinf.design.autodesign : a design from the bounds.

    Notes
    -----
    *Regressor form.* sympy collects ``f = h0(X) + sum_j c_j(p) h_j(X)`` by
    the factors of the states (proportional coefficients merged).  With each
    coefficient's range ``[lo_j, hi_j]``, its midpoint ``m_j`` and half-width
    ``r_j``: ``L = |h0 + sum_j m_j h_j|``, ``phi_j = h_j``,
    ``theta_j(t) = c_j(p(t)) - m_j``, ``alpha = ||r||``; so
    ``|f| <= L + ||phi|| ||theta||`` by the triangle and Cauchy-Schwarz
    inequalities.  A term that reads no state (a forcing) adds ``r_j |h_j|``
    to L instead of a regressor.

    *Envelope form.* Where f is monotone in each uncertain quantity at every
    state of the box (the signs of the factors of its derivatives, by
    interval arithmetic), its extremes over the parameter box are at the
    vertices; with ``f_hi``, ``f_lo`` the largest and smallest of f there,
    ``L = |f_hi + f_lo| / 2``, ``phi = (f_hi - f_lo) / 2``, ``theta = 1``:
    ``L + phi = sup_p |f|``.  A quantity f is not shown monotone in is
    sampled on ``grid`` points and the half-width widened by ``2 margin``.

    *b(X).* For ``g = c(p) h(X)``, ``b = min(c_lo h, c_hi h)``; otherwise the
    smallest of g over the vertices (monotone) or the grid (lowered by the
    margin).  ``b > 0`` is shown on the box by interval arithmetic, or checked
    on sampled states.

    *Ranges.* A range given is taken as true, after a check that the value
    stays in it on [0, T].  A law's range is enclosed by interval arithmetic
    over t (refined on subintervals) and is *exact* where the enclosure
    equals the range sampled on 20,001 points (to 1e-6 of its width); else
    the family's declared range, or the sampled range widened by the margin.

    Rigour of a step: ``'exact'`` (up to round-off), ``'rigorous'`` (an
    enclosure, possibly wider than the true range), ``'given'`` (a stated
    range), ``'sampled'`` (widened by the margin, not proven).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> d = ah.bounds.derive(ah.FAMILIES["genesio_tesi"], box=[(-3, 3)] * 3)
    >>> d.form, d.bounds.n_params, round(d.alpha, 4)      # ||(6, 2, 1)||
    ('regressor', 3, 6.4031)
    >>> d.audit(n_states=50, n_times=21).holds
    True
    """
    from ._symbolic import _sympy, state_symbols

    sp = _sympy()
    family, values, plant = _model(model)
    n = family.order
    box_arr = as_real_array(box, "box")
    if box_arr.shape != (n, 2) or not np.all(np.isfinite(box_arr)) \
            or np.any(box_arr[:, 1] < box_arr[:, 0]):
        raise ValueError(f"derive: box must be {n} finite (low, high) pairs, one per state")
    T = check_positive(T, "T")
    if form not in ("auto", "regressor", "envelope"):
        raise ValueError(f"derive: form must be 'auto', 'regressor' or 'envelope', got "
                         f"{form!r}")
    check_integer(grid, "derive: grid", 2)
    margin = check_positive(margin, "margin", allow_zero=True)
    given = _check_ranges(ranges, family)

    X, t = state_symbols(n)
    known, uncertain, steps = {}, {}, []
    qbox: dict = {}
    for p in family.parameters:
        v = values[p.name]
        if p.name in given or callable(v):
            sym = sp.Symbol(p.name, real=True)
            uncertain[p.name] = sym
            lo, hi, how, rigor = _parameter_range(sp, p, v, given.get(p.name), T, margin, t)
            qbox[sym] = (lo, hi)
            steps.append(DerivationStep(f"range of {p.name}",
                                        f"[{lo:.6g}, {hi:.6g}] {p.unit}".rstrip(), how, rigor))
        else:
            known[p.name] = float(v)
    f, g, atoms = _model_expressions(sp, family, known, uncertain, X, t)
    f_full, g_full = f.xreplace(atoms), g.xreplace(atoms)
    if t in (f_full.free_symbols | g_full.free_symbols):
        qbox[t] = (0.0, T)
        steps.append(DerivationStep("range of t", f"[0, {T:g}] s",
                                    "the model reads the time: the horizon", "exact"))
    if not qbox:
        raise ValueError(f"derive: nothing in {family.name} is uncertain; give ranges= for "
                         f"the parameters not known exactly (its parameters are "
                         f"{[p.name for p in family.parameters]})")
    used = {q for q in qbox if q in (f_full.free_symbols | g_full.free_symbols)}
    qbox = {q: r for q, r in qbox.items() if q in used}
    quantities = set(qbox) | set(atoms)
    xbox = {x: (float(lo), float(hi)) for x, (lo, hi) in zip(X, box_arr, strict=True)}
    box_all = {**xbox, **qbox}

    collected = _collect(sp, f, X, quantities) if form != "envelope" else None
    if form == "regressor" and collected is None:
        raise ValueError(f"derive: f of {family.name} is not affine in the uncertain "
                         f"quantities {sorted(map(str, qbox))}; use form='envelope'")
    if collected is not None:
        L, phi, alpha, theta, fsteps = _regressor(sp, collected, atoms, qbox, values, margin)
        form_used = "regressor"
    else:
        L, phi, alpha, theta, fsteps = _envelope(sp, f_full, X, box_all, list(qbox), grid,
                                                 margin)
        form_used = "envelope"
    steps += fsteps
    b, bsteps = _lower_bound(sp, g_full, X, xbox, box_all, list(qbox), grid, margin)
    steps += bsteps
    description = (f"derived from {family.name} ({form_used} form; weakest step: "
                   f"{_rigor_of(*(s.rigor for s in steps))})")
    expressions: Any = list(phi)           # sympy expressions, written into a template
    bounds = UncertaintyBounds(L=L, phi=expressions, b=b, n_params=len(phi),
                               description=description)
    return DerivedBounds(bounds, float(alpha), theta, form_used,
                         {str(q): r for q, r in qbox.items()}, box_arr.copy(), float(T),
                         tuple(steps), {"L": L, "phi": list(phi), "b": b}, plant)


def _regressor(sp, collected, atoms: dict, qbox: dict, values: dict, margin: float):
    h0, groups = collected
    steps = [DerivationStep("f(X, t)", f"affine in the uncertain quantities: {len(groups)} "
                            "regressor(s)" if groups else "known exactly",
                            "sympy: expanded, collected by the factors of the states, "
                            "proportional coefficients merged", "exact")]
    nominal, spread = h0, sp.Integer(0)
    phi, mids, halves, coefs, rigors = [], [], [], [], []
    for c, h in groups:
        c_full = sp.sympify(c).xreplace(atoms)
        lo, hi, how, rigor = _range_of(sp, c_full, qbox, margin)
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        nominal += mid * h
        rigors.append(rigor)
        into_L = not sp.sympify(h).free_symbols
        steps.append(DerivationStep(f"coefficient of {_short(h, 40)}",
                                    f"{_short(c_full, 40)} in [{lo:.6g}, {hi:.6g}]", how,
                                    rigor))
        if into_L:         # a term that reads no state: its largest deviation into L
            spread += half * sp.Abs(h)
            steps.append(DerivationStep(f"term {_short(c_full * h, 40)}", f"into L: "
                                        f"+ {float(half * abs(float(h))):.6g}",
                                        "it reads no state: its largest deviation from the "
                                        "midpoint is added to L (no regressor)", rigor))
            continue
        phi.append(h)
        mids.append(mid)
        halves.append(half)
        coefs.append(c_full)
    L = sp.Abs(nominal) + spread
    if not phi:            # f known: a zero regressor, alpha = 0
        phi, coefs, mids = [sp.Integer(0)], [sp.Integer(0)], [0.0]
    alpha = math.sqrt(sum(h * h for h in halves))
    steps.append(DerivationStep("L(X)", _short(L), "|f| at the coefficients' midpoints"
                                + (", plus the terms that read no state" if spread != 0 else ""),
                                "exact"))
    steps.append(DerivationStep("phi(X)", _short(phi), "the terms each coefficient "
                                "multiplies; theta_j(t) = coefficient - midpoint", "exact"))
    steps.append(DerivationStep("alpha", f"{alpha:.6g}", "the norm of the half-widths: "
                                "sup ||theta(t)|| where the coefficients vary independently, "
                                "an upper bound otherwise", _rigor_of("exact", *rigors)))
    names = tuple(sorted({str(s) for c in coefs for s in sp.sympify(c).free_symbols}))
    theta = _Theta(names, values, tuple(str(c) for c in coefs), tuple(mids))
    return L, phi, alpha, theta, steps


def _envelope(sp, F, X, box_all: dict, qs: list, grid: int, margin: float):
    points, loose = _monotone_points(sp, F, X, box_all, qs, grid)
    vals = [F.xreplace(dict(zip(qs, pt, strict=True))) for pt in points]
    hi = sp.Max(*vals, evaluate=False) if len(vals) > 1 else vals[0]
    lo = sp.Min(*vals, evaluate=False) if len(vals) > 1 else vals[0]
    widen = 1.0 + 2.0 * margin if loose else 1.0
    L = sp.Abs(hi + lo) / 2
    phi = [widen * (hi - lo) / 2]
    names = ", ".join(str(q) for q in qs)
    if loose:
        how = (f"f on a grid of {grid} points in {', '.join(map(str, loose))} (not shown "
               f"monotone) and the ends of the others; the half-width widened by "
               f"{2 * margin:.0%}")
        rigor = "sampled"
    else:
        how = (f"f is monotone in {names} at every state of the box (the sign of the "
               "factors of each derivative, by interval arithmetic): its extremes over "
               f"the parameter box at its {len(points)} vertices")
        rigor = "exact"
    steps = [DerivationStep("f(X, t)", f"not affine in {names}: envelope over "
                            f"{len(points)} parameter points", how, rigor),
             DerivationStep("L(X)", "|f_hi + f_lo| / 2", "the envelope's centre", rigor),
             DerivationStep("phi(X)", "(f_hi - f_lo) / 2", "the envelope's half-width; "
                            "theta(t) = 1", rigor),
             DerivationStep("alpha", "1", "L + phi = max(|f_hi|, |f_lo|)", rigor)]
    return L, phi, 1.0, _One(), steps


def _lower_bound(sp, G, X, xbox: dict, box_all: dict, qs: list, grid: int, margin: float):
    quantities = set(qs)
    steps = []
    coef, xpart = G.as_independent(*X, as_Add=False)
    if not G.free_symbols & quantities:
        b, how, rigor = G, "g is known: b = g", "exact"
    elif not xpart.free_symbols & quantities:
        lo, hi, chow, rigor = _range_of(sp, coef, {q: box_all[q] for q in qs}, margin)
        try:
            hlo, hhi = enclose(xpart, xbox)
        except NoEnclosure:
            hlo, hhi = -math.inf, math.inf
        if hlo >= 0.0:
            b = lo * xpart
        elif hhi <= 0.0:
            b = hi * xpart
        else:
            b = sp.Min(lo * xpart, hi * xpart, evaluate=False)
        how = (f"g = c h(X) with c = {_short(coef, 40)} in [{lo:.6g}, {hi:.6g}] ({chow}): "
               "b = min(c_lo h, c_hi h)")
    else:
        points, loose = _monotone_points(sp, G, X, box_all, qs, grid)
        vals = [G.xreplace(dict(zip(qs, pt, strict=True))) for pt in points]
        b = sp.Min(*vals, evaluate=False) if len(vals) > 1 else vals[0]
        if loose:
            b = b - margin * sp.Abs(b)
            how = (f"the smallest of g on a grid of {grid} points in "
                   f"{', '.join(map(str, loose))} and the ends of the others, lowered by "
                   f"{margin:.0%}")
            rigor = "sampled"
        else:
            how = (f"g is monotone in {', '.join(map(str, qs))} at every state of the box: "
                   f"the smallest of g at the {len(points)} vertices of the parameter box")
            rigor = "exact"
    steps.append(DerivationStep("b(X)", _short(b), how, rigor))
    steps.append(_positive(sp, b, X, xbox))
    return b, steps


def _positive(sp, b, X, xbox: dict) -> DerivationStep:
    """``b > 0`` on the box: by interval arithmetic, else on sampled states
    (refused where a sample is not positive)."""
    try:
        lo, _ = enclose(b, xbox)
        if lo > 0.0:
            return DerivationStep("b(X) > 0", f">= {lo:.6g} on the box",
                                  "interval arithmetic over the box", "rigorous")
    except NoEnclosure:
        pass
    rng = np.random.default_rng(0)
    box = np.array([xbox[x] for x in X])
    n = len(X)
    parts = [box[:, 0] + (box[:, 1] - box[:, 0]) * rng.random((4000, n))]
    if n <= 8:
        parts.append(np.array(np.meshgrid(*box, indexing="ij")).reshape(n, -1).T)
    pts = np.concatenate(parts)
    fn = sp.lambdify(list(X), b, modules="numpy")
    with np.errstate(all="ignore"):
        vals = np.broadcast_to(np.asarray(fn(*pts.T), dtype=float), (pts.shape[0],))
    bad = ~(vals > 0.0)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise ValueError(f"derive: b(X) = {vals[k]:.4g} <= 0 at X = {pts[k].tolist()}: g can "
                         "vanish or change sign in the box; narrow the box")
    return DerivationStep("b(X) > 0", f">= {vals.min():.6g} at {pts.shape[0]} states",
                          "sampled states of the box (random, and the corners)", "sampled")
