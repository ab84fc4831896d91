"""Sympy expressions as code templates (:mod:`adaptive_hinf._symbolic`).

The generated :class:`~adaptive_hinf._codegen.ScalarFunction` is compared with
``sympy.lambdify(..., modules="math")`` at random points, to a relative 1e-12
(relative to ``max(|value|, 1)``): both evaluate the same functions of
:mod:`math` on the same floats, and differ only in the order of the operations
(common subexpressions, ``1/3`` as the literal ``0.3333333333333333`` where
lambdify divides by 3, ``x*x*x`` where lambdify calls ``pow``), each a few
roundings of 1.1e-16; 1e-12 leaves room for some cancellation, while a wrong
sign, constant, exponent or branch is far above it.
"""

from __future__ import annotations

import ast
import math
import sys

import numpy as np
import pytest

from adaptive_hinf._codegen import MATH, ScalarFunction, inline_calls

sp = pytest.importorskip("sympy", reason="sympy is not installed (the symbolic extra)")

cf = pytest.importorskip("sympy.codegen.cfunctions")

from adaptive_hinf._symbolic import (  # noqa: E402 - after the skip
    is_expression,
    scalar_function,
    state_symbols,
    time_expression,
)

X, t = state_symbols(3)
x1, x2, x3 = X
a = sp.Symbol("a", positive=True)
b = sp.Symbol("b", real=True)
PARAMS = [("a", a), ("b", b)]
RTOL = 1e-12

#: name: (expression, the states' range)
CASES = {
    "trig": (sp.sin(x1) * sp.cos(x2) - sp.tan(x3 / 2) + sp.atan(x1 * x2), (-1.5, 1.5)),
    "exp_log": (sp.exp(-x1 ** 2) * sp.log(1 + x2 ** 2) + sp.log(x3) / sp.exp(x1), (0.2, 2.0)),
    "powers": (x1 ** 2 + x2 ** 3 - x3 ** -2 + x1 ** 7 + (x1 + x2) ** 3 + x1 ** sp.Rational(3, 2)
               + x2 ** -0.5 + 2 ** x3, (0.3, 1.7)),
    "rationals": (sp.Rational(1, 3) * x1 - sp.Rational(2, 7) / x2 + sp.Rational(10 ** 20, 3)
                  * x3 / 10 ** 19, (0.5, 2.0)),
    "abs_sign": (sp.Abs(x1 - x2) + sp.sign(x3) * x1 - sp.Abs(sp.sin(x3)), (-2.0, 2.0)),
    "roots": (sp.sqrt(x1 ** 2 + x2 ** 2) + 1 / sp.sqrt(x3) + sp.sqrt(2) * x1, (0.1, 3.0)),
    "product": (t * x1 * x2 * x3 * sp.sin(x1) * sp.exp(x2) * (1 + x3) * sp.cos(t) / (2 + x1),
                (-1.0, 1.0)),
    "piecewise": (sp.Piecewise((sp.oo, x3 > 1.9), (sp.log(x1) + sp.log(x1) ** 2, x1 > 1),
                               (x1 - 1, sp.And(x1 > 0, x2 < 0)),
                               (x2 * x3, sp.Or(x3 > 0.5, sp.Eq(x1, 0))), (-1, True)),
                  (-2.0, 2.0)),
    "params": (a * x1 + a ** 2 * sp.sin(t) - b * x2 / a + sp.exp(b * t), (-1.0, 1.0)),
    "max_min": (sp.Max(x1, x2 ** 2, sp.sin(x3)) + sp.Min(x1 + 1, 2) - sp.Max(x1 * x2, 0),
                (-2.0, 2.0)),
    "hyperbolic": (sp.tanh(x1) + sp.sinh(x2) * sp.cosh(x3) + sp.asin(x1 / 3) * sp.acos(x2 / 3)
                   + sp.atan2(x2, x1) + cf.log1p(x1 ** 2) + cf.expm1(x2 / 4) + cf.hypot(x1, x3),
                   (-2.0, 2.0)),
    "constants": (sp.pi * x1 + sp.E * x2 + sp.EulerGamma + sp.floor(3 * x3) + sp.cot(x1 + 3),
                  (-1.0, 1.0)),
    "cart_pendulum": ((9.8 * sp.sin(x1) - 0.1 * x2 ** 2 * sp.sin(x1) * sp.cos(x1))
                      / (0.5 * (sp.Rational(4, 3) - 0.1 * sp.cos(x1) ** 2)), (-3.0, 3.0)),
}


def _points(rng: np.random.Generator, low: float, high: float, n: int = 40):
    for _ in range(n):
        yield (rng.uniform(low, high, 3).tolist(), float(rng.uniform(0.0, 3.0)),
               float(rng.uniform(0.5, 2.0)), float(rng.uniform(-1.0, 1.0)))


def _close(got: float, want: float) -> bool:
    return got == want or abs(got - want) <= RTOL * max(abs(want), 1.0)


def _allowed_names(fn: ScalarFunction) -> set[str]:
    tree = ast.parse(fn.body)
    local = {target.id for node in ast.walk(tree) if isinstance(node, ast.Assign)
             for target in node.targets if isinstance(target, ast.Name)}
    return set(MATH) | set(fn.params) | local


def _check_body(fn: ScalarFunction) -> None:
    """Every name is one of MATH, an argument or a local; every call is one of
    MATH; every number is a float (ints only as the index of X); no attribute."""
    allowed = _allowed_names(fn)
    tree = ast.parse(fn.body)
    indices = {id(node.slice) for node in ast.walk(tree) if isinstance(node, ast.Subscript)}
    for node in ast.walk(tree):
        assert not isinstance(node, ast.Attribute), ast.unparse(node)
        if isinstance(node, ast.Name):
            assert node.id in allowed, node.id
        if isinstance(node, ast.Call):
            assert isinstance(node.func, ast.Name) and node.func.id in MATH, ast.unparse(node)
        if isinstance(node, ast.Subscript):
            assert isinstance(node.value, ast.Name) and node.value.id == "X"
            assert isinstance(node.slice, ast.Constant) and type(node.slice.value) is int
        if isinstance(node, ast.Constant) and id(node) not in indices:
            assert type(node.value) is float, ast.unparse(node)
        assert not isinstance(node, ast.BinOp) or not isinstance(node.op, ast.FloorDiv)


@pytest.mark.parametrize("case", sorted(CASES))
def test_agrees_with_lambdify(case):
    expr, (low, high) = CASES[case]
    fn = scalar_function(case, [("r", expr)], X, t, params=PARAMS)
    assert fn.params == ("X", "t", "a", "b") and fn.results == ("r",)
    _check_body(fn)
    ref = sp.lambdify([X, t, a, b], expr, modules="math")
    rng = np.random.default_rng(sum(map(ord, case)))
    for Xv, tv, av, bv in _points(rng, low, high):
        got, want = fn(Xv, tv, av, bv), float(ref(Xv, tv, av, bv))
        assert type(got) is float
        assert _close(got, want), (case, Xv, tv, got, want, fn.body)


def _all_cases() -> ScalarFunction:
    return scalar_function("all_cases", [(name, e) for name, (e, _) in CASES.items()],
                           X, t, params=PARAMS)


def _point_in_every_domain():
    return [0.7, 0.4, 0.9], 1.3, 1.2, -0.4


def test_many_results_in_one_function():
    fn = _all_cases()
    _check_body(fn)
    Xv, tv, av, bv = _point_in_every_domain()
    values = fn(Xv, tv, av, bv)
    for (name, (expr, _)), got in zip(CASES.items(), values, strict=True):
        want = float(sp.lambdify([X, t, a, b], expr, modules="math")(Xv, tv, av, bv))
        assert _close(got, want), name


def test_common_subexpressions_once():
    fn = scalar_function("f", [("f", sp.sin(x1) ** 2 + sp.sin(x1)), ("g", sp.sin(x1) * x2)],
                         X, t)
    assert fn.body.count("sin(") == 1
    assert fn([0.5, 2.0, 0.0], 0.0) == pytest.approx(
        (math.sin(0.5) ** 2 + math.sin(0.5), 2 * math.sin(0.5)), rel=RTOL)


def test_piecewise_branches_are_not_hoisted():
    """A branch runs only where its condition holds: log of a negative number is
    never taken, although log(x1) appears twice in the branch."""
    expr = sp.Piecewise((sp.log(x1) + sp.log(x1) ** 2, x1 > 0), (0, True)) + sp.log(x2)
    fn = scalar_function("f", [("r", expr)], X, t)
    assert fn([-1.0, 1.0, 0.0], 0.0) == 0.0
    assert fn([math.e, 1.0, 0.0], 0.0) == pytest.approx(2.0, rel=RTOL)


def test_printing_choices():
    def body(expr):
        return scalar_function("f", [("r", expr)], X, t).body

    assert body(sp.Rational(1, 3) * x1) == "r = 0.3333333333333333*X[0]"
    assert body(x1 ** 2) == "r = X[0]*X[0]"
    assert body(x1 ** 4 - x2 ** 5) == "r = X[0]*X[0]*X[0]*X[0] - X[1]**5.0"
    assert body(x1 ** -2) == "r = 1.0/(X[0]*X[0])"
    assert body(x1 ** (10 ** 30)) == "r = X[0]**1e+30"
    assert body(sp.sqrt(x1)) == "r = sqrt(X[0])"
    assert body(sp.Abs(x1)) == "r = fabs(X[0])"
    assert body(sp.sqrt(2) * x1 + sp.E) == "r = 1.4142135623730951*X[0] + 2.718281828459045"
    assert body(-sp.pi / 4 + x1) == "r = X[0] - 0.7853981633974483"
    assert body(sp.pi * t + sp.oo) == "r = inf"
    assert body(sp.pi * t) == "r = pi*t"
    assert body((x1 + x2) ** 3) == "_s0 = X[0] + X[1]\nr = _s0*_s0*_s0"
    assert body(sp.Integer(2) ** 100 * x1) == "r = 1.2676506002282294e+30*X[0]"
    with pytest.raises(ValueError, match="too large for a float"):
        body(sp.Integer(10) ** 400 * x1)


@pytest.mark.parametrize("value", [2, 2.5, sp.Integer(3), sp.Rational(1, 2), sp.pi])
def test_numbers_as_results(value):
    fn = scalar_function("f", [("r", value), ("s", x1)], X, t)
    got = fn([4.0, 0.0, 0.0], 0.0)
    assert got == (float(value), 4.0) and type(got[0]) is float


def test_inline():
    """Written into a template by inline_calls, as the fuser does."""
    fn = _all_cases()
    targets = [f"y{k}" for k in range(len(CASES))]
    template = f"{', '.join(targets)} = k_fn(X, t, k_a, k_b)"
    text = inline_calls(template, {"k_fn": fn}, {"X": ["x0", "x1", "x2"]}, "io")
    assert "k_fn" not in text
    Xv, tv, av, bv = _point_in_every_domain()
    ns = dict(MATH, x0=Xv[0], x1=Xv[1], x2=Xv[2], t=tv, k_a=av, k_b=bv)
    exec(text, ns)  # noqa: S102 - generated from our templates
    assert tuple(ns[y] for y in targets) == fn(Xv, tv, av, bv)


def test_numba_compiles_it():
    numba = pytest.importorskip("numba", reason="numba is not installed (the fast extra)")
    fn = _all_cases()
    ns = dict(MATH)
    exec(fn.source, ns)  # noqa: S102 - generated from our templates
    jitted = numba.njit(ns[fn.name])
    Xv, tv, av, bv = _point_in_every_domain()
    for got, want in zip(jitted(np.array(Xv), tv, av, bv), fn(Xv, tv, av, bv), strict=True):
        assert _close(got, want)


def test_time_expression():
    law = 0.15 + (t * t + 2 * t + sp.Rational(1, 10)) / (t ** 3 + 1.5 * t ** 2 + 3 * t + 1)
    text = time_expression(law, t)
    assert text.startswith("(") and text.endswith(")")
    names = {n.id for n in ast.walk(ast.parse(text)) if isinstance(n, ast.Name)}
    assert names <= set(MATH) | {"t"}
    ref = sp.lambdify([t], law, modules="math")
    for tv in (0.0, 0.3, 1.7, 12.0):
        assert _close(eval(text, dict(MATH, t=tv)), ref(tv))  # noqa: S307 - our own text
    assert time_expression(sp.Piecewise((t, t < 1), (1, True)), t) == "(t if t < 1.0 else 1.0)"
    assert time_expression(2, t) == "2.0"
    assert time_expression(sp.sin(t), t) == "sin(t)"
    with pytest.raises(ValueError, match=r"free symbol x1 .* not among t"):
        time_expression(x1 * t, t)


# --- what is refused -----------------------------------------------------------

def test_foreign_symbol():
    y = sp.Symbol("y")
    with pytest.raises(ValueError, match=r"'f', result 'r': free symbols w, y of .* not among "
                                         r"x1, x2, x3, t, a"):
        scalar_function("f", [("r", x1 + y * sp.Symbol("w"))], X, t, params=[("a", a)])
    with pytest.raises(ValueError, match="same name but other assumptions"):
        scalar_function("f", [("r", sp.Symbol("x1") + x2)], X, t)


@pytest.mark.parametrize("expr, name", [
    (sp.Function("h")(x1) + 1, "h"),
    (sp.gamma(x1), "gamma"),
    (sp.Derivative(sp.Function("h")(x1), x1), "Derivative"),
    (sp.erf(x1) + sp.asinh(x2), "asinh, erf"),
])
def test_unsupported_function(expr, name):
    with pytest.raises(ValueError, match=rf"'f', result 'r': {name} in .*: no counterpart in "
                                         r"the templates' functions \(the printer knows .*sin"):
        scalar_function("f", [("r", expr)], X, t)


def test_not_real():
    with pytest.raises(ValueError, match=r"not a real number \(it contains I\)"):
        scalar_function("f", [("r", sp.exp(sp.I * x1))], X, t)
    with pytest.raises(ValueError, match="not a real number"):
        scalar_function("f", [("r", sp.log(-2) * x1)], X, t)
    with pytest.raises(ValueError, match=r"asin\(2\) is not a real number"):
        scalar_function("f", [("r", sp.asin(2) * x1)], X, t)
    with pytest.raises(ValueError, match="nan is not a real number"):
        scalar_function("f", [("r", sp.nan)], X, t)
    with pytest.raises(ValueError, match="contains zoo"):
        scalar_function("f", [("r", sp.zoo * x1)], X, t)


def test_piecewise_without_otherwise():
    with pytest.raises(ValueError, match=r"has no otherwise branch"):
        scalar_function("f", [("r", sp.Piecewise((x1, x1 > 0)))], X, t)


def test_bad_names_and_values():
    with pytest.raises(ValueError, match="identifier"):
        scalar_function("f", [("not a name", x1)], X, t)
    with pytest.raises(ValueError, match="'sin' is a name of the templates"):
        scalar_function("f", [("sin", x1)], X, t)
    with pytest.raises(ValueError, match="'a' is used twice"):
        scalar_function("f", [("a", x1)], X, t, params=[("a", a)])
    with pytest.raises(ValueError, match="must be distinct"):
        scalar_function("f", [("r", x1)], X, t, params=[("a", x1)])
    with pytest.raises(ValueError, match="no results"):
        scalar_function("f", [], X, t)
    with pytest.raises(TypeError, match="expected a sympy expression or a number"):
        scalar_function("f", [("r", "x1 + 1")], X, t)
    with pytest.raises(TypeError, match="expected a sympy expression or a number"):
        scalar_function("f", [("r", x1 > 0)], X, t)


# --- state_symbols, is_expression, sympy missing -------------------------------

def test_state_symbols():
    states, time = state_symbols(3)
    assert [str(s) for s in states] == ["x1", "x2", "x3"] and str(time) == "t"
    assert all(s.is_real for s in (*states, time))
    assert state_symbols(3) == (states, time)
    assert state_symbols(np.int64(1))[0] == (states[0],)


@pytest.mark.parametrize("n", [0, -1, 1.5, 2.0, True, "2", None])
def test_state_symbols_refuses(n):
    with pytest.raises(ValueError, match="integer >= 1"):
        state_symbols(n)


def test_is_expression(monkeypatch):
    assert is_expression(x1 + 1) and is_expression(sp.Integer(2)) and is_expression(x1)
    assert not is_expression(2.0) and not is_expression(lambda X, t: 0.0)
    assert not is_expression(x1 > 0) and not is_expression(sp.Matrix([x1]))
    monkeypatch.delitem(sys.modules, "sympy")
    assert not is_expression(x1)
    assert "sympy" not in sys.modules


def test_sympy_missing(monkeypatch):
    monkeypatch.setitem(sys.modules, "sympy", None)
    with pytest.raises(ImportError, match=r"pip install 'adaptive_hinf\[symbolic\]'"):
        state_symbols(2)
