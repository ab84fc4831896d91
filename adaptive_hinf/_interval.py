"""Interval arithmetic on sympy expressions, for the bounds that
:func:`adaptive_hinf.bounds.derive` proves.

:func:`enclose` returns an interval that contains every value of an
expression when each of its symbols ranges over an interval (a *natural
interval extension*: each operation on intervals, evaluated in floating
point, so the enclosure is rigorous up to round-off and may be wider than the
true range where a symbol occurs more than once).  :func:`sign_over` says
whether an expression keeps one sign over a box, from the enclosures of its
factors.  Expressions outside the supported functions raise
:class:`NoEnclosure`, and the caller falls back to another argument.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import Any

Interval = tuple[float, float]

__all__ = ["Interval", "NoEnclosure", "enclose", "sign_over"]


class NoEnclosure(ValueError):
    """An expression that :func:`enclose` cannot enclose (an unsupported
    function, a division by an interval that contains 0, a domain left)."""


def _hull(values) -> Interval:
    vals = [float(v) for v in values]
    if any(math.isnan(v) for v in vals):
        raise NoEnclosure("a product of 0 and infinity")
    return min(vals), max(vals)


def _mul(a: Interval, b: Interval) -> Interval:
    prods = []
    for x in a:
        for y in b:
            prods.append(0.0 if (x == 0.0 or y == 0.0) else x * y)
    return _hull(prods)


def _reciprocal(a: Interval) -> Interval:
    lo, hi = a
    if lo <= 0.0 <= hi:
        raise NoEnclosure("a division by an interval that contains 0")
    return 1.0 / hi, 1.0 / lo


def _int_power(a: Interval, k: int) -> Interval:
    if k == 0:
        return 1.0, 1.0
    if k < 0:
        return _reciprocal(_int_power(a, -k))
    lo, hi = a
    if k % 2 == 1:
        return lo ** k, hi ** k
    if lo >= 0.0:
        return lo ** k, hi ** k
    if hi <= 0.0:
        return hi ** k, lo ** k
    return 0.0, max(lo ** k, hi ** k)


def _periodic(a: Interval, fn, peak: float) -> Interval:
    """The range of ``sin`` (``peak = pi/2``) or ``cos`` (``peak = 0``) on ``a``:
    the end values and every extremum ``peak + k pi`` inside."""
    lo, hi = a
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo >= 2.0 * math.pi:
        return -1.0, 1.0
    values = [fn(lo), fn(hi)]
    k = math.ceil((lo - peak) / math.pi)
    while peak + k * math.pi <= hi:
        values.append(1.0 if k % 2 == 0 else -1.0)
        k += 1
    return max(-1.0, min(values)), min(1.0, max(values))


def _increasing(fn, a: Interval, domain: Interval = (-math.inf, math.inf)) -> Interval:
    lo, hi = a
    if lo < domain[0] or hi > domain[1]:
        raise NoEnclosure(f"{fn.__name__} outside its domain [{domain[0]}, {domain[1]}]")
    return fn(lo), fn(hi)


@functools.cache
def _sympy_tables():
    import sympy as sp

    increasing = {sp.exp: (math.exp, (-math.inf, math.inf)),
                  sp.log: (math.log, (0.0, math.inf)),
                  sp.tanh: (math.tanh, (-math.inf, math.inf)),
                  sp.atan: (math.atan, (-math.inf, math.inf)),
                  sp.asin: (math.asin, (-1.0, 1.0)),
                  sp.sinh: (math.sinh, (-math.inf, math.inf)),
                  sp.asinh: (math.asinh, (-math.inf, math.inf)),
                  sp.floor: (math.floor, (-math.inf, math.inf)),
                  sp.ceiling: (math.ceil, (-math.inf, math.inf))}
    return sp, increasing


def enclose(expr: Any, box: Mapping[Any, Interval]) -> Interval:
    """An interval that contains ``expr`` for every point of ``box``.

    Parameters
    ----------
    expr : sympy expression
        Of the symbols of ``box`` (any other symbol raises
        :class:`NoEnclosure`).
    box : mapping of sympy.Symbol to (float, float)
        The interval of each symbol.

    Returns
    -------
    (float, float)
        ``(low, high)``, rigorous up to round-off.

    Raises
    ------
    NoEnclosure
        For a function it does not know, a symbol outside ``box``, a
        division by an interval that contains 0 or an argument outside a
        function's domain.

    Examples
    --------
    >>> import sympy as sp
    >>> from adaptive_hinf._interval import enclose
    >>> x = sp.Symbol("x", real=True)
    >>> enclose(sp.sin(x) + x ** 2, {x: (0.0, 2.0)})
    (0.0, 5.0)
    """
    sp, increasing = _sympy_tables()
    return _enclose(sp, increasing, expr, box)


def _enclose(sp, increasing, e, box) -> Interval:
    rec = lambda a: _enclose(sp, increasing, a, box)   # noqa: E731
    if e.is_Number or e.is_NumberSymbol:
        v = float(e)
        return v, v
    if e.is_Symbol:
        if e not in box:
            raise NoEnclosure(f"no interval for the symbol {e}")
        lo, hi = box[e]
        return float(lo), float(hi)
    if e.is_Add:
        lo = hi = 0.0
        for a in e.args:
            alo, ahi = rec(a)
            lo, hi = lo + alo, hi + ahi
        if math.isnan(lo) or math.isnan(hi):
            raise NoEnclosure("infinity minus infinity")
        return lo, hi
    if e.is_Mul:
        acc: Interval = (1.0, 1.0)
        for a in e.args:
            acc = _mul(acc, rec(a))
        return acc
    if e.is_Pow:
        base, ex = e.args
        if ex.is_Integer:
            return _int_power(rec(base), int(ex))
        if ex.is_number:
            q = float(ex)
            blo, bhi = rec(base)
            if blo < 0.0 or (q < 0.0 and blo <= 0.0):
                raise NoEnclosure(f"{base} ** {ex} with a base that may be "
                                  f"{'negative' if blo < 0.0 else 'zero'}")
            a, b = blo ** q, bhi ** q
            return (a, b) if q >= 0.0 else (b, a)
        raise NoEnclosure(f"a power with a symbolic exponent, {e}")
    fn = e.func
    if fn in increasing:
        f, dom = increasing[fn]
        return _increasing(f, rec(e.args[0]), dom)
    if fn is sp.sin:
        return _periodic(rec(e.args[0]), math.sin, math.pi / 2)
    if fn is sp.cos:
        return _periodic(rec(e.args[0]), math.cos, 0.0)
    if fn is sp.tan:
        lo, hi = rec(e.args[0])
        k = math.ceil((lo - math.pi / 2) / math.pi)
        if not (math.isfinite(lo) and math.isfinite(hi)) or math.pi / 2 + k * math.pi <= hi:
            raise NoEnclosure("tan over an interval that contains a pole")
        return math.tan(lo), math.tan(hi)
    if fn is sp.acos:
        lo, hi = rec(e.args[0])
        if lo < -1.0 or hi > 1.0:
            raise NoEnclosure("acos outside [-1, 1]")
        return math.acos(hi), math.acos(lo)
    if fn is sp.cosh:
        lo, hi = rec(e.args[0])
        top = max(math.cosh(lo), math.cosh(hi))
        return (1.0 if lo <= 0.0 <= hi else min(math.cosh(lo), math.cosh(hi))), top
    if fn is sp.Abs:
        lo, hi = rec(e.args[0])
        if lo >= 0.0:
            return lo, hi
        if hi <= 0.0:
            return -hi, -lo
        return 0.0, max(-lo, hi)
    if fn is sp.sign:
        lo, hi = rec(e.args[0])
        return float(math.copysign(1.0, lo)) if lo != 0.0 else 0.0, \
            float(math.copysign(1.0, hi)) if hi != 0.0 else 0.0
    if fn in (sp.Max, sp.Min):
        parts = [rec(a) for a in e.args]
        pick = max if fn is sp.Max else min
        return pick(p[0] for p in parts), pick(p[1] for p in parts)
    if isinstance(e, sp.Piecewise):
        return _hull([v for a in e.args for v in rec(a.expr)])
    raise NoEnclosure(f"no interval rule for {fn.__name__}")


def sign_over(expr: Any, box: Mapping[Any, Interval], *, fixed: frozenset = frozenset()
              ) -> int | None:
    """+1 (``>= 0``), -1 (``<= 0``) or None (not shown) for ``expr`` over
    ``box``, each point of the symbols in ``fixed`` held apart.

    The expression is factored (``sympy.factor``); a factor of the ``fixed``
    symbols alone keeps one sign at each of their points and is left out, each
    other factor's sign comes from its enclosure.  So ``+1`` says: at every
    point of the ``fixed`` symbols, ``expr`` has one sign over the rest of
    the box (what a monotonicity argument needs, with ``fixed`` the states);
    the sign may differ between points of ``fixed``.

    Examples
    --------
    >>> import sympy as sp
    >>> from adaptive_hinf._interval import sign_over
    >>> x, m = sp.symbols("x m", real=True)
    >>> sign_over(sp.sin(x) / (m + 1) ** 2, {x: (-1.0, 1.0), m: (0.0, 1.0)},
    ...           fixed=frozenset({x}))
    1
    """
    import sympy as sp

    if expr == 0:
        return 1
    sign = 1
    factored = sp.factor(sp.together(expr))
    for factor in sp.Mul.make_args(factored):
        if factor.is_number:
            value = float(factor)
            if value == 0.0:
                return 1
            sign = sign if value > 0.0 else -sign
            continue
        if factor.free_symbols <= fixed:
            continue
        try:
            lo, hi = enclose(factor, box)
        except NoEnclosure:
            return None
        if lo >= 0.0:
            continue
        if hi <= 0.0:
            sign = -sign
            continue
        return None
    return sign
