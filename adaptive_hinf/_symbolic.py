"""Sympy expressions as the toolbox's code templates.

A plant or its bounds given as sympy expressions of the states ``x1 ... xn``
(:func:`state_symbols`) become a :class:`~adaptive_hinf._codegen.ScalarFunction`
(:func:`scalar_function`): straight-line Python over ``X[0], X[1], ...``, ``t``,
parameter names, float literals and the names of
:data:`~adaptive_hinf._codegen.MATH`, which runs as it is, is written into the
fused right-hand side and is compiled by numba.

How an expression is written
----------------------------
* **Common subexpressions** (:func:`sympy.cse`) are computed once, into locals
  ``_s0, _s1, ...``.  A ``Piecewise`` is a conditional expression
  (``a if c else b``) computed into a local ``_pw0, ...`` of its own, and
  nothing is taken out of its branches (a branch is evaluated only where its
  condition holds: ``Piecewise((log(x1), x1 > 0), (0, True))`` never calls
  ``log`` of a negative number).
* **Numbers** are float literals, ``repr(float(number))``: a rational such as
  1/3 is ``0.3333333333333333``, the float nearest to it (what Python's
  ``1/3`` gives), one literal with no division at run time and no integer
  arithmetic (no integer division, no huge integer powers); an integer too
  large for a float is refused.  ``pi`` and ``oo`` are the names ``pi`` and
  ``inf``; any other constant (``E``, ``sqrt(2)``, ``log(3)/4``, the constant
  factors of a product) is one float literal, evaluated by sympy.
* **Powers**: ``b**2``, ``b**3``, ``b**4`` are repeated multiplications
  ``b*b*b`` (exact as the hand-written templates, no ``pow`` call; a compound
  base is first computed into a local), ``b**(-n)`` is ``1.0/(...)``,
  ``b**(1/2)`` is ``sqrt(b)``; any other exponent is a float, ``b**5.0``,
  ``b**0.3333333333333333`` (Python and numba both call the C ``pow``; with a
  float exponent a huge integer exponent is never expanded).  As in Python and
  in sympy, a negative base with a fractional exponent is not real (Python
  returns a complex number): keep such bases positive.
* **Functions**: the one-argument functions of MATH under their names, ``Abs``
  as ``fabs``, ``atan2``, ``floor``/``ceiling`` as ``float(floor(...))``,
  ``cot``, ``sec``, ``csc``, ``coth``, ``sech``, ``csch`` as reciprocals,
  ``log1p``, ``expm1``, ``hypot`` of :mod:`sympy.codegen.cfunctions`; ``sign``,
  ``Heaviside``, ``Max`` and ``Min`` (of any number of arguments, pairwise) as
  conditional expressions.

Refused, with a :class:`ValueError` naming them: free symbols other than the
states, ``t`` and the parameters; functions and objects without a counterpart
(an undefined ``sympy.Function('h')``, ``gamma``, ``Derivative``, ...); non-real
expressions (containing ``I``) and ``nan``, ``zoo``; a ``Piecewise`` without an
otherwise branch ``(value, True)``.

sympy is imported by the functions that need it (the ``symbolic`` extra).
"""

from __future__ import annotations

import functools
import importlib
import keyword
import math
import re
import sys
from collections.abc import Sequence
from typing import Any, TypeAlias

from ._checks import check_integer
from ._codegen import MATH, MATH_FUNCTIONS, ScalarFunction

__all__ = ["is_expression", "scalar_function", "state_symbols", "time_expression"]

#: A sympy object (sympy ships no type information, so that to mypy it is ``Any``).
SympySymbol: TypeAlias = Any
SympyExpr: TypeAlias = Any

_MISSING = "sympy is needed for expressions: pip install 'adaptive_hinf[symbolic]'"

#: The largest integer power written as a repeated multiplication.
_MAX_MULTIPLY = 4

_KEYWORDS = frozenset(keyword.kwlist)

#: The functions of MATH that sympy calls by the same name.
_SAME_NAME = ("sin", "cos", "tan", "exp", "log", "tanh", "sinh", "cosh", "asin", "acos",
              "atan", "atan2")


def _sympy() -> Any:
    """The sympy module, or the ImportError that says how to install it."""
    try:
        return importlib.import_module("sympy")
    except ImportError as exc:
        raise ImportError(_MISSING) from exc


# --- the symbols -------------------------------------------------------------

def state_symbols(n: int) -> tuple[tuple[SympySymbol, ...], SympySymbol]:
    """The states ``x1`` to ``xn`` and the time ``t``, as real sympy symbols.

    The states are numbered from 1 as in the paper; in the generated code the
    i-th of them is ``X[i-1]``.  sympy identifies a symbol by its name and
    assumptions, so every call returns the same symbols.

    Parameters
    ----------
    n : int
        Number of states, at least 1.

    Returns
    -------
    X : tuple of sympy.Symbol
        ``(x1, ..., xn)``.
    t : sympy.Symbol
        Time.

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 1.
    ImportError
        If sympy is not installed.

    See Also
    --------
    adaptive_hinf.control_affine_plant : A plant from expressions of these symbols.
    adaptive_hinf.UncertaintyBounds : Bounds from expressions of these symbols.

    Examples
    --------
    >>> import sympy as sp
    >>> from adaptive_hinf._symbolic import state_symbols
    >>> X, t = state_symbols(2)
    >>> X, t
    ((x1, x2), t)
    >>> -sp.sin(X[0]) - 0.1 * X[1] + t
    t - 0.1*x2 - sin(x1)
    >>> state_symbols(2) == (X, t)
    True
    """
    check_integer(n, "state_symbols: the number of states", 1)
    sp = _sympy()
    states = tuple(sp.Symbol(f"x{i}", real=True) for i in range(1, int(n) + 1))
    return states, sp.Symbol("t", real=True)


def is_expression(obj: object) -> bool:
    """Whether ``obj`` is a sympy expression (a :class:`sympy.Expr`: a symbol, a
    number of sympy, a formula).

    sympy is not imported: an object cannot be a sympy expression unless sympy
    has been imported already.  A sympy symbol is callable; ask this before
    ``callable(obj)`` when accepting a function or an expression.

    Parameters
    ----------
    obj : object
        Anything.

    Returns
    -------
    bool

    Examples
    --------
    >>> import sympy as sp
    >>> from adaptive_hinf._symbolic import is_expression
    >>> is_expression(sp.Symbol("x") + 1), is_expression(2.0), is_expression(lambda X, t: 0.0)
    (True, False, False)
    """
    sp = sys.modules.get("sympy")
    if sp is None:
        return False
    return isinstance(obj, sp.Expr)


# --- checks ------------------------------------------------------------------

def _check_name(value: object, what: str, taken: set[str]) -> str:
    if not isinstance(value, str) or not value.isidentifier() or value in _KEYWORDS:
        raise ValueError(f"{what} must be a Python identifier, got {value!r}")
    if value in MATH or value in ("X", "t"):
        raise ValueError(f"{what} {value!r} is a name of the templates (X, t or one of MATH)")
    if value in taken:
        raise ValueError(f"{what} {value!r} is used twice")
    taken.add(value)
    return value


@functools.cache
def _tables() -> dict[str, Any]:
    """The sympy classes the printer writes, by kind."""
    sp = _sympy()
    cf = importlib.import_module("sympy.codegen.cfunctions")
    function: Any = sp.Function

    class TemplateMax(function):
        """``Max`` of two arguments, unevaluated (so that cse sees the pairs)."""

        nargs = 2

    class TemplateMin(function):
        """``Min`` of two arguments, unevaluated."""

        nargs = 2

    calls = {getattr(sp, name): name for name in _SAME_NAME if name in MATH_FUNCTIONS}
    calls.update({fn: name for fn, name in ((sp.Abs, "fabs"), (cf.log1p, "log1p"),
                                             (cf.expm1, "expm1"), (cf.hypot, "hypot"))
                  if name in MATH_FUNCTIONS})
    reciprocals = {sp.cot: "tan", sp.sec: "cos", sp.csc: "sin", sp.coth: "tanh",
                   sp.sech: "cosh", sp.csch: "sinh"}
    rounding = {sp.floor: "floor", sp.ceiling: "ceil"}
    conditional = (sp.sign, sp.Heaviside, sp.Max, sp.Min, sp.Piecewise, TemplateMax,
                   TemplateMin)
    structure = (sp.Add, sp.Mul, sp.Pow, sp.Symbol, sp.NumberSymbol,
                 sp.Integer, sp.Rational, sp.Float, type(sp.oo), type(-sp.oo),
                 sp.core.relational.Relational, sp.And, sp.Or, sp.Not,
                 sp.logic.boolalg.BooleanTrue, sp.logic.boolalg.BooleanFalse,
                 sp.functions.elementary.piecewise.ExprCondPair)
    return {"calls": calls, "reciprocals": reciprocals, "rounding": rounding,
            "allowed": tuple(calls) + tuple(reciprocals) + tuple(rounding) + conditional
            + structure, "Max": TemplateMax, "Min": TemplateMin}


_KNOWN = (", ".join(sorted(set(_SAME_NAME) & set(MATH_FUNCTIONS))) + ", sqrt, Abs, floor, "
          "ceiling, cot, sec, csc, coth, sech, csch, sign, Heaviside, Max, Min, Piecewise; "
          "log1p, expm1, hypot of sympy.codegen.cfunctions")


def _prepare(value: object, names: dict, where: str) -> SympyExpr:
    """``value`` as a sympy expression checked for the printer, its ``Max`` and
    ``Min`` written pairwise."""
    sp = _sympy()
    if isinstance(value, bool):
        raise TypeError(f"{where}: expected a sympy expression or a number, got {value!r}")
    try:
        expr = sp.sympify(value, strict=True)
    except sp.SympifyError as exc:
        raise TypeError(f"{where}: expected a sympy expression or a number, got "
                        f"{type(value).__name__} {value!r}") from exc
    if not isinstance(expr, sp.Expr):
        raise TypeError(f"{where}: expected a sympy expression or a number, got "
                        f"{type(expr).__name__} {expr}")
    tables = _tables()
    unsupported, pieces = set(), []
    walk = sp.preorder_traversal(expr)
    for node in walk:
        if node is sp.I or node is sp.nan or node is sp.zoo:
            within = "" if node is expr else f" (it contains {node})"
            raise ValueError(f"{where}: {expr} is not a real number{within}; the templates "
                             f"compute with floats")
        if not isinstance(node, tables["allowed"]):
            unsupported.add(type(node).__name__)
            walk.skip()
        elif isinstance(node, sp.Piecewise):
            pieces.append(node)
    if unsupported:
        raise ValueError(f"{where}: {', '.join(sorted(unsupported))} in {expr}: no "
                         f"counterpart in the templates' functions (the printer knows "
                         f"{_KNOWN})")
    foreign = expr.free_symbols - set(names)
    if foreign:
        labels = sorted(str(s) for s in foreign)
        known = ", ".join(str(s) for s in names)
        hint = ""
        if {str(s) for s in foreign} & {str(s) for s in names}:
            hint = ("; a symbol of the same name but other assumptions is another symbol: "
                    "use those of state_symbols")
        raise ValueError(f"{where}: free symbol{'s' if len(labels) > 1 else ''} "
                         f"{', '.join(labels)} of {expr} not among {known}{hint}")
    for pw in pieces:
        if pw.args[-1].cond is not sp.true:
            raise ValueError(f"{where}: {pw} has no otherwise branch (a last pair "
                             f"(value, True)): it is undefined for some arguments")

    def pairwise(kind):
        cls = tables[kind]

        def build(*args):
            acc = args[0]
            for arg in args[1:]:
                acc = cls(acc, arg)
            return acc

        return build

    if expr.has(sp.Max):
        expr = expr.replace(sp.Max, pairwise("Max"))
    if expr.has(sp.Min):
        expr = expr.replace(sp.Min, pairwise("Min"))
    return expr


# --- the printer ---------------------------------------------------------------

_SIMPLE = re.compile(r"[A-Za-z_]\w*(?:\[\d+\])?|\d+(?:\.\d*)?(?:e[+-]?\d+)?")
_LEADING_NAME = re.compile(r"[A-Za-z_]\w*")


def _is_operand(text: str) -> bool:
    """Whether ``text`` can be an operand as it is: a name, ``X[i]``, a number
    that is not negative, a call, or text in parentheses."""
    if _SIMPLE.fullmatch(text):
        return True
    m = _LEADING_NAME.match(text)
    start = m.end() if m else 0
    if start >= len(text) or text[start] != "(" or not text.endswith(")"):
        return False
    depth = 0
    for i in range(start, len(text)):
        if text[i] == "(":
            depth += 1
        elif text[i] == ")":
            depth -= 1
            if depth == 0:
                return i == len(text) - 1
    return False


@functools.cache
def _printer_class() -> type:
    sp = _sympy()
    str_printer: Any = importlib.import_module("sympy.printing.str").StrPrinter
    tables = _tables()

    class TemplatePrinter(str_printer):
        """Writes a checked expression (:func:`_prepare`) as template text."""

        printmethod = "_adaptive_hinf_template"

        def __init__(self, names: dict) -> None:
            super().__init__()
            self._names = names

        def emptyPrinter(self, expr):
            raise ValueError(f"no template for {type(expr).__name__} {expr}")

        _print_Basic = emptyPrinter

        def _print(self, expr, **kwargs) -> str:
            # a constant (E, sqrt(2), log(3)/4, ...) is one literal; pi is a name
            if (isinstance(expr, sp.Expr) and expr.is_number and not expr.is_Number
                    and expr is not sp.pi):
                return self._print_Number(expr)
            return super()._print(expr, **kwargs)

        def _operand(self, expr) -> str:
            text = self._print(expr)
            return text if _is_operand(text) else f"({text})"

        # numbers and names
        def _print_Number(self, expr) -> str:
            try:
                value = float(expr)
            except TypeError:  # asin(2), (-8)**(1/3): complex
                raise ValueError(f"{expr} is not a real number; the templates compute "
                                 f"with floats") from None
            if not math.isfinite(value):
                raise ValueError(f"the number {expr} is too large for a float")
            return repr(value)

        _print_Integer = _print_Rational = _print_Float = _print_Zero = _print_Number

        def _print_Pi(self, expr) -> str:
            return "pi"

        def _print_Infinity(self, expr) -> str:
            return "inf"

        def _print_NegativeInfinity(self, expr) -> str:
            return "-inf"

        def _print_Symbol(self, expr) -> str:
            try:
                return self._names[expr]
            except KeyError:
                raise ValueError(f"the symbol {expr} has no name in the template") from None

        _print_Dummy = _print_Symbol

        # arithmetic
        def _print_Add(self, expr) -> str:
            terms = expr.as_ordered_terms()
            text = self._print(terms[0])
            for term in terms[1:]:
                negative = (term.is_Number and term.is_negative) or (
                    term.is_Mul and term.as_coeff_Mul()[0].is_negative)
                if negative:
                    term = -term
                part = self._print(term)
                if term.is_Add:
                    part = f"({part})"
                text += (" - " if negative else " + ") + part
            return text

        def _print_Mul(self, expr) -> str:
            # the constant factors (numbers, pi, sqrt(2), ...) are one literal, first
            coeff = sp.Mul(*(f for f in expr.args if f.is_number))
            rest = [f for f in expr.args if not f.is_number]
            if coeff.is_negative:
                return "-" + self._product(-coeff, rest)
            return self._product(coeff, rest)

        def _product(self, coeff, rest) -> str:
            num, den = [], []
            for factor in rest:
                if factor.is_Pow and factor.exp.is_Rational and factor.exp.is_negative:
                    exp = -factor.exp
                    den.append(factor.base if exp == 1 else
                               sp.Pow(factor.base, exp, evaluate=False))
                elif factor is not sp.S.One:
                    num.append(factor)
            parts = [] if coeff == 1 else [self._print(coeff)]
            parts += [self._operand(f) for f in num]
            text = "*".join(parts) or "1.0"
            if den:
                ds = [self._operand(f) for f in den]
                text += "/" + (ds[0] if len(ds) == 1 else "(" + "*".join(ds) + ")")
            return text

        def _print_Pow(self, expr) -> str:
            base, exp = expr.base, expr.exp
            if exp == 1:
                return self._print(base)
            if exp.is_Rational and exp.is_negative:
                inverse = base if exp == -1 else sp.Pow(base, -exp, evaluate=False)
                return "1.0/" + self._operand(inverse)
            if exp == sp.S.Half:
                return f"sqrt({self._print(base)})"
            if exp.is_Integer and 2 <= exp <= _MAX_MULTIPLY:
                return "*".join([self._operand(base)] * int(exp))
            return f"{self._operand(base)}**{self._operand(exp)}"

        # functions
        def _print_Function(self, expr) -> str:
            func, args = expr.func, expr.args
            if func in tables["calls"]:
                return f"{tables['calls'][func]}({', '.join(self._print(a) for a in args)})"
            if func in tables["reciprocals"]:
                return f"(1.0/{tables['reciprocals'][func]}({self._print(args[0])}))"
            if func in tables["rounding"]:
                return f"float({tables['rounding'][func]}({self._print(args[0])}))"
            if func is tables["Max"] or func is tables["Min"]:
                a, b = (self._operand(x) for x in args)
                return f"({a} if {a} {'>=' if func is tables['Max'] else '<='} {b} else {b})"
            if func is sp.sign:
                a = self._operand(args[0])
                return f"(1.0 if {a} > 0.0 else (-1.0 if {a} < 0.0 else 0.0))"
            raise ValueError(f"no template for the function {func.__name__}")

        def _print_Heaviside(self, expr) -> str:
            a = self._operand(expr.args[0])
            h0 = self._print(expr.args[1] if len(expr.args) > 1 else sp.S.Half)
            return f"(1.0 if {a} > 0.0 else (0.0 if {a} < 0.0 else {h0}))"

        # conditions
        def _print_Piecewise(self, expr) -> str:
            pairs = expr.args
            text = self._print(pairs[-1].expr)  # the otherwise branch (checked)
            for pair in reversed(pairs[:-1]):
                text = f"({self._print(pair.expr)} if {self._print(pair.cond)} else {text})"
            return text

        def _print_Relational(self, expr) -> str:
            return f"{self._print(expr.lhs)} {expr.rel_op} {self._print(expr.rhs)}"

        def _print_And(self, expr) -> str:
            return "(" + " and ".join(self._print(a) for a in expr.args) + ")"

        def _print_Or(self, expr) -> str:
            return "(" + " or ".join(self._print(a) for a in expr.args) + ")"

        def _print_Not(self, expr) -> str:
            return f"(not {self._print(expr.args[0])})"

        def _print_BooleanTrue(self, expr) -> str:
            return "True"

        def _print_BooleanFalse(self, expr) -> str:
            return "False"

    return TemplatePrinter


def _fresh(prefix: str, taken: set[str]):
    k = 0
    while True:
        name = f"{prefix}{k}"
        k += 1
        if name not in taken:
            taken.add(name)
            yield name


# --- the public functions ------------------------------------------------------

def scalar_function(name: str, results: Sequence[tuple[str, object]], X: Sequence[SympySymbol],
                    t: SympySymbol, *, params: Sequence[tuple[str, SympySymbol]] = ()
                    ) -> ScalarFunction:
    """A :class:`~adaptive_hinf._codegen.ScalarFunction` of ``(X, t, *params)``
    computing sympy expressions.

    The common subexpressions of all the results are computed once
    (:func:`sympy.cse`); see the module docstring for how numbers, powers and
    functions are written.

    Parameters
    ----------
    name : str
        The function's name (an identifier).
    results : sequence of (str, expression)
        The names the function assigns and returns (in this order) and their
        expressions: sympy expressions of ``X``, ``t`` and the parameters'
        symbols, or numbers.
    X : sequence of sympy.Symbol
        The states (:func:`state_symbols`); ``X[i]`` in the code.
    t : sympy.Symbol
        Time; ``t`` in the code.
    params : sequence of (str, sympy.Symbol), optional
        Scalar arguments after ``t``: each argument's name and the symbol
        standing for it in the expressions.

    Returns
    -------
    ScalarFunction
        With ``params == ("X", "t", *names)``.

    Raises
    ------
    ValueError
        For a name that is not an identifier, is a name of the templates or is
        used twice; for an expression with free symbols other than ``X``, ``t``
        and the parameters' symbols, with a function that has no counterpart
        in the templates, that is not real, or with a ``Piecewise`` without an
        otherwise branch.
    TypeError
        For a result that is neither a sympy expression nor a number.

    Examples
    --------
    >>> import sympy as sp
    >>> from adaptive_hinf._symbolic import scalar_function, state_symbols
    >>> X, t = state_symbols(2)
    >>> a = sp.Symbol("a", positive=True)
    >>> fg = scalar_function("fg", [("f", -sp.sin(X[0]) - a * X[1]),
    ...                             ("g", 2 + sp.sin(X[0]) ** 2 / 3)], X, t,
    ...                      params=[("a", a)])
    >>> fg
    ScalarFunction(fg(X, t, a))
    >>> print(fg.body)
    _s0 = sin(X[0])
    f = -_s0 - X[1]*a
    g = 0.3333333333333333*(_s0*_s0) + 2.0
    >>> fg([0.0, 1.0], 0.0, 0.1)
    (-0.1, 2.0)
    """
    sp = _sympy()
    taken: set[str] = set()
    _check_name(name, "scalar_function: the name", set())
    states = tuple(X)
    for s in (*states, t):
        if not isinstance(s, sp.Symbol):
            raise TypeError(f"scalar_function {name!r}: X and t must be sympy symbols, "
                            f"got {s!r}")
    names: dict = {s: f"X[{i}]" for i, s in enumerate(states)}
    names[t] = "t"
    pnames = []
    for pair in params:
        pname, sym = pair
        pnames.append(_check_name(pname, f"scalar_function {name!r}: the parameter", taken))
        if not isinstance(sym, sp.Symbol):
            raise TypeError(f"scalar_function {name!r}: the parameter {pname!r} must be a "
                            f"sympy symbol, got {sym!r}")
        names[sym] = pname
    if len(names) != len(states) + 1 + len(pnames):
        raise ValueError(f"scalar_function {name!r}: the symbols of X, t and the parameters "
                         f"must be distinct")
    results = list(results)
    if not results:
        raise ValueError(f"scalar_function {name!r}: no results")
    rnames = [_check_name(r, f"scalar_function {name!r}: the result", taken)
              for r, _ in results]
    exprs = [_prepare(e, names, f"scalar_function {name!r}, result {r!r}")
             for r, e in results]

    # every outermost Piecewise is a local of its own, and cse does not look inside it
    pieces: dict = {}
    for e in exprs:
        walk = sp.preorder_traversal(e)
        for node in walk:
            if isinstance(node, sp.Piecewise):
                pieces.setdefault(node, sp.Dummy())
                walk.skip()
    hidden = [e.xreplace(pieces) for e in exprs]
    # compound arguments read twice by the printer (bases of b*b*b, arguments of the
    # conditional expressions): added as expressions of their own, cse makes them locals
    tables = _tables()
    twice = (sp.sign, sp.Heaviside, tables["Max"], tables["Min"])
    extras = []
    for e in hidden:
        for node in sp.preorder_traversal(e):
            if node.is_Pow and node.exp.is_Integer and 2 <= abs(node.exp) <= _MAX_MULTIPLY:
                extras.append(node.base)
            elif isinstance(node, twice):
                extras.extend(node.args[:2] if node.func is not sp.Heaviside else node.args[:1])
    extras = [x for x in extras if not x.is_Atom]
    replacements, reduced = sp.cse(hidden + extras, symbols=sp.numbered_symbols(cls=sp.Dummy))
    reduced = reduced[:len(hidden)]
    # drop what only the extras used
    needed = set().union(*(e.free_symbols for e in reduced))
    kept = []
    for sym, value in reversed(replacements):
        if sym in needed:
            kept.append((sym, value))
            needed |= value.free_symbols
    kept.reverse()

    taken |= set(MATH) | _KEYWORDS | {"X", "t"}
    pw_names, cse_names = _fresh("_pw", taken), _fresh("_s", taken)
    lines = []
    printer = _printer_class()(names)
    for piece, dummy in pieces.items():
        names[dummy] = next(pw_names)
        lines.append(f"{names[dummy]} = {printer.doprint(piece)}")
    for sym, value in kept:
        names[sym] = next(cse_names)
        lines.append(f"{names[sym]} = {printer.doprint(value)}")
    for r, e in zip(rnames, reduced, strict=True):
        lines.append(f"{r} = {printer.doprint(e)}")
    return ScalarFunction(name, ("X", "t", *pnames), tuple(rnames), "\n".join(lines))


def time_expression(expr: object, t: SympySymbol) -> str:
    """A sympy expression of time as template text in ``t``.

    For a parameter's time law: the text reads only ``t``, float literals and
    the names of :data:`~adaptive_hinf._codegen.MATH`, written as by
    :func:`scalar_function` but in one expression (no common subexpressions
    taken out), in parentheses unless it is a name, a number or a call, so that
    it can be written into a larger expression.

    Parameters
    ----------
    expr : sympy expression or number
        A function of ``t`` only.
    t : sympy.Symbol
        The time symbol.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        For free symbols other than ``t``, unsupported functions, non-real
        expressions (see :func:`scalar_function`).

    Examples
    --------
    >>> import sympy as sp
    >>> from adaptive_hinf._symbolic import state_symbols, time_expression
    >>> _, t = state_symbols(1)
    >>> time_expression(1 + sp.sin(2 * t) / 10, t)
    '(0.1*sin(2.0*t) + 1.0)'
    >>> time_expression(sp.Rational(3, 2), t)
    '1.5'
    """
    sp = _sympy()
    if not isinstance(t, sp.Symbol):
        raise TypeError(f"time_expression: t must be a sympy symbol, got {t!r}")
    names = {t: "t"}
    prepared = _prepare(expr, names, "time_expression")
    text = _printer_class()(names).doprint(prepared)
    return text if _is_operand(text) else f"({text})"
