"""Straight-line template code (the fused loop's lines) written as C99.

The fuser writes a loop's blocks as lines of a small subset of Python
(:mod:`adaptive_hinf._codegen`): assignments to scalar names, ``if``
statements, conditional expressions, arithmetic, comparisons, ``and``,
``or``, ``not`` and the functions of ``MATH``.  :func:`c_statements` parses
them with :mod:`ast` and writes the same operations in the same order in C,
with every binary operation parenthesised, so that a C compiler in ISO mode
(no contraction into fused multiply-adds, ``-std=c99``) evaluates them as
Python does.  What is outside the subset is refused with the line.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NoReturn

from ._codegen import MATH_CONSTANTS, MATH_FUNCTIONS

__all__ = ["CTarget", "Untranslatable", "c_statements"]


class Untranslatable(ValueError):
    """A line outside the subset :func:`c_statements` writes."""


@dataclass(frozen=True)
class CTarget:
    """How numbers and functions are written: ``double`` or ``float``."""

    real: str = "double"

    @property
    def suffix(self) -> str:
        return "f" if self.real == "float" else ""

    def literal(self, value: float) -> str:
        if math.isinf(value):
            return f"({'-' if value < 0 else ''}({self.real})INFINITY)"
        if math.isnan(value):
            raise Untranslatable("a NaN literal")
        text = repr(float(value))
        if "e" not in text and "." not in text:
            text += ".0"
        return text + self.suffix

    def function(self, name: str) -> str:
        return name + self.suffix


_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/"}
_COMPARE = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==",
            ast.NotEq: "!="}
_TWO_ARGUMENTS = {"atan2", "hypot"}


class _Writer:
    def __init__(self, target: CTarget, name: Callable[[str], str],
                 stop: Callable[[ast.Call], str], source: str) -> None:
        self.target = target
        self.name = name
        self.stop = stop
        self.source = source
        self.assigned: list[str] = []
        self.arrays: dict[str, list[ast.expr]] = {}

    def refuse(self, node: ast.AST, what: str) -> NoReturn:
        line = ast.get_source_segment(self.source, node) or ast.dump(node)
        raise Untranslatable(f"{what}: {line!r}")

    # --- expressions ---------------------------------------------------------
    def expr(self, node: ast.AST) -> str:
        t = self.target
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool):
                return "1" if node.value else "0"
            if isinstance(node.value, (int, float)):
                return t.literal(float(node.value))
            self.refuse(node, "a constant that is not a number")
        if isinstance(node, ast.Name):
            if node.id in self.arrays:
                self.refuse(node, "a vector where a number is read")
            if node.id in MATH_CONSTANTS:
                return t.literal(float(MATH_CONSTANTS[node.id]))
            return self.name(node.id)
        if isinstance(node, ast.BinOp):
            left, right = self.expr(node.left), self.expr(node.right)
            if isinstance(node.op, ast.Pow):
                return f"{t.function('pow')}({left}, {right})"
            op = _BINARY.get(type(node.op))
            if op is None:
                self.refuse(node, "an operator C does not have in the same meaning")
            return f"({left} {op} {right})"
        if isinstance(node, ast.UnaryOp):
            operand = self.expr(node.operand)
            if isinstance(node.op, ast.USub):
                return f"(-{operand})"
            if isinstance(node.op, ast.UAdd):
                return operand
            if isinstance(node.op, ast.Not):
                return f"(!{operand})"
            self.refuse(node, "an operator C does not have in the same meaning")
        if isinstance(node, ast.BoolOp):
            op = " && " if isinstance(node.op, ast.And) else " || "
            return "(" + op.join(self.expr(v) for v in node.values) + ")"
        if isinstance(node, ast.Compare):
            parts: list[str] = []
            lhs: ast.expr = node.left
            for cmp, rhs in zip(node.ops, node.comparators, strict=True):
                sym = _COMPARE.get(type(cmp))
                if sym is None:
                    self.refuse(node, "a comparison C does not have")
                parts.append(f"({self.expr(lhs)} {sym} {self.expr(rhs)})")
                lhs = rhs
            return parts[0] if len(parts) == 1 else "(" + " && ".join(parts) + ")"
        if isinstance(node, ast.IfExp):
            return (f"({self.expr(node.test)} ? {self.expr(node.body)} : "
                    f"{self.expr(node.orelse)})")
        if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name) \
                and node.value.id in self.arrays and isinstance(node.slice, ast.Constant) \
                and isinstance(node.slice.value, int):
            items = self.arrays[node.value.id]
            if not 0 <= node.slice.value < len(items):
                self.refuse(node, "an index outside the vector")
            return self.expr(items[node.slice.value])
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            fn, args = node.func.id, node.args
            if fn == "_dot" and len(args) == 2 and all(
                    isinstance(a, ast.Name) and a.id in self.arrays for a in args):
                a, b = (self.arrays[v.id] for v in args if isinstance(v, ast.Name))
                if len(a) != len(b) or not a:
                    self.refuse(node, "a dot product of vectors of different sizes")
                total = f"({self.expr(a[0])} * {self.expr(b[0])})"
                for x, y in zip(a[1:], b[1:], strict=True):
                    total = f"({total} + ({self.expr(x)} * {self.expr(y)}))"
                return total
            if fn == "float" and len(args) == 1:
                return f"(({t.real}) {self.expr(args[0])})"
            if fn in MATH_FUNCTIONS and len(args) == (2 if fn in _TWO_ARGUMENTS else 1):
                return f"{t.function(fn)}({', '.join(self.expr(a) for a in args)})"
        self.refuse(node, "an expression outside the templates' arithmetic")
        raise AssertionError  # unreachable

    # --- statements ----------------------------------------------------------
    def statements(self, body: list[ast.stmt], indent: str) -> list[str]:
        out: list[str] = []
        for node in body:
            if isinstance(node, ast.Assign) and len(node.targets) == 1 \
                    and isinstance(node.targets[0], ast.Name):
                target = node.targets[0].id
                value = node.value
                if (isinstance(value, ast.Call) and isinstance(value.func, ast.Name)
                        and value.func.id == "_array" and len(value.args) == 1
                        and isinstance(value.args[0], (ast.List, ast.Tuple))):
                    # a vector of the template's scalars: its entries, read
                    # where it is indexed or multiplied (no C array)
                    self.arrays[target] = list(value.args[0].elts)
                    continue
                if target not in self.assigned:
                    self.assigned.append(target)
                out.append(f"{indent}{self.name(target)} = {self.expr(node.value)};")
            elif isinstance(node, ast.If):
                out.append(f"{indent}if ({self.expr(node.test)}) {{")
                out += self.statements(node.body, indent + "    ")
                if node.orelse:
                    out.append(f"{indent}}} else {{")
                    out += self.statements(node.orelse, indent + "    ")
                out.append(f"{indent}}}")
            elif isinstance(node, ast.Expr) and isinstance(node.value, ast.Call):
                out.append(f"{indent}{self.stop(node.value)}")
            elif isinstance(node, ast.Pass):
                continue
            else:
                self.refuse(node, "a statement outside the templates' straight-line code")
        return out


def _kept(body: list[ast.stmt], read: set[str]) -> list[ast.stmt]:
    kept = []
    for node in body:
        if (isinstance(node, ast.Assign) and len(node.targets) == 1
                and isinstance(node.targets[0], ast.Name) and node.targets[0].id not in read):
            continue
        if isinstance(node, ast.If):
            node.body = _kept(node.body, read) or [ast.Pass()]
            node.orelse = _kept(node.orelse, read)
        kept.append(node)
    return kept


def _dead(tree: ast.Module) -> ast.Module:
    """``tree`` without the assignments whose names nothing reads (the state
    vectors the stops would have printed)."""
    while True:
        read = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)
                and isinstance(n.ctx, ast.Load)}

        before = ast.dump(tree)
        tree.body = _kept(tree.body, read)
        if ast.dump(tree) == before:
            return tree


def c_statements(lines: str, target: CTarget, name: Callable[[str], str],
                 stop: Callable[[ast.Call], str], keep: set[str]) -> tuple[list[str], list[str]]:
    """The C statements of ``lines`` and the names of the locals they assign.

    ``name(identifier)`` gives the C text of a name (an input, a state, a
    constant of the parameters' struct, a local); ``stop(call)`` the C
    statement of a declared stop's call; ``keep``: the names read after
    ``lines`` (the outputs and next states), kept even when nothing in
    ``lines`` reads them.
    """
    tree = ast.parse(lines)
    tail = ast.parse("\n".join(f"_keep({k})" for k in sorted(keep)) or "pass")
    tree.body += tail.body
    tree = _dead(tree)
    tree.body = tree.body[:len(tree.body) - len(tail.body)] if keep else tree.body
    writer = _Writer(target, name, stop, lines)
    out = writer.statements(tree.body, "    ")
    return out, writer.assigned
