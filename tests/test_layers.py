"""The package's layers, read from its source: no import cycle, no upward
import, no import of another module's private name, no import inside a
function except of an optional extra.

The layers, lowest first, are the table of the docs page "How the toolbox is
built" (docs/architecture.md), read from it: a module may import from its own
layer and the ones below, and within a layer the imports form no cycle.
"""

from __future__ import annotations

import ast
import functools
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "adaptive_hinf"

DOC = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"


def _layer_table() -> dict[int, tuple[str, ...]]:
    """The table of docs/architecture.md: its rows ``| N name | `mod.py`, `pkg/`, ... | ... |``."""
    layers = {}
    for line in DOC.read_text(encoding="utf-8").splitlines():
        m = re.match(r"\|\s*(\d+)\s[^|]*\|([^|]*)\|", line)
        if m:
            layers[int(m.group(1))] = tuple(re.findall(r"`(\w+)(?:\.py|/)`", m.group(2)))
    return layers


#: layer -> its modules, read from the page (a subpackage counts as one module)
LAYERS = _layer_table()
LAYER = {m: k for k, ms in LAYERS.items() for m in ms}
#: what a function may import lazily: the optional extras (and the toolbox's
#: modules that need one), and matplotlib, whose import costs about a second
#: that a simulation does not need
OPTIONAL = {"numba", "sympy", "pandas", "tqdm", "dask", "distributed", "cvxpy", "ipywidgets",
            "IPython", "matplotlib", "_symbolic", "_compiled", "_stiff", "interactive"}


def _module_of(path: Path) -> str:
    rel = path.relative_to(ROOT)
    return rel.parts[0].removesuffix(".py")


@functools.cache
def _imports() -> list[tuple[str, str, tuple[str, ...], bool, int]]:
    """(importing module, imported toolbox module or extra, names, inside a
    function, line) for every import of the package's source."""
    out = []
    for path in sorted(ROOT.rglob("*.py")):
        if path.name == "__init__.py" and path.parent == ROOT:
            continue
        mod = _module_of(path)
        inside = path.parent != ROOT          # a module of a subpackage
        tree = ast.parse(path.read_text())
        checking = set()
        for node in ast.walk(tree):           # `if TYPE_CHECKING:` blocks: annotations only
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                checking.update(id(n) for b in node.body for n in ast.walk(b))
        in_function = set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                in_function.update(id(n) for n in ast.walk(node))
        for node in ast.walk(tree):
            if id(node) in checking:
                continue
            lazy = id(node) in in_function
            if isinstance(node, ast.ImportFrom):
                names = tuple(a.name for a in node.names)
                if node.level == 0:
                    top = (node.module or "").split(".")[0]
                    if top == "adaptive_hinf":
                        target = (node.module.split(".") + [""])[1]
                        out.append((mod, target, names, lazy, node.lineno))
                    else:
                        out.append((mod, top, names, lazy, node.lineno))
                    continue
                level = node.level - (1 if inside else 0)
                if level > 1:
                    continue
                if node.module:
                    target = node.module.split(".")[0]
                    if inside and level == 0:      # a sibling inside the subpackage
                        continue
                    out.append((mod, target, names, lazy, node.lineno))
                else:
                    for name in names:
                        if not (inside and level == 0):
                            out.append((mod, name, (), lazy, node.lineno))
            elif isinstance(node, ast.Import):
                for a in node.names:
                    parts = a.name.split(".")
                    own = parts[0] == "adaptive_hinf" and len(parts) > 1
                    target = parts[1] if own else parts[0]
                    out.append((mod, target, (), lazy, node.lineno))
    return out


def _toolbox(name: str) -> bool:
    return (ROOT / f"{name}.py").exists() or (ROOT / name / "__init__.py").exists()


def test_the_table_is_read():
    assert sorted(LAYERS) == list(range(7)) and all(LAYERS.values())


def test_every_module_has_a_layer():
    modules = {_module_of(p) for p in ROOT.rglob("*.py")} - {"__init__"}
    assert sorted(modules - set(LAYER)) == []
    assert sorted(set(LAYER) - modules) == []


def _edges():
    return {(a, b) for a, b, _, _, _ in _imports() if _toolbox(b) and a != b}


def test_no_upward_import():
    up = sorted(f"{a} (layer {LAYER[a]}) imports {b} (layer {LAYER[b]}), line {line}"
                for a, b, _, _, line in _imports()
                if _toolbox(b) and a != b and LAYER[b] > LAYER[a])
    assert up == []


def test_no_import_cycle():
    graph: dict[str, set[str]] = {}
    for a, b in _edges():
        graph.setdefault(a, set()).add(b)
    state: dict[str, int] = {}
    cycles = []

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append(" -> ".join(path[path.index(nxt):] + [nxt]))
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert cycles == []


def test_no_private_name_of_another_module():
    found = sorted(f"{a} imports {n} from {b}, line {line}"
                   for a, b, names, _, line in _imports()
                   if _toolbox(b) and a != b and not b.startswith("_")
                   for n in names if n.startswith("_"))
    assert found == []


def test_no_import_inside_a_function_but_optional_extras():
    lazy = sorted(f"{a} imports {b} inside a function, line {line}"
                  for a, b, _, inside, line in _imports()
                  if inside and b not in OPTIONAL and a != "__main__")
    assert lazy == []


@pytest.mark.parametrize("source, expected", [
    ("from .paper import Scenario\n", {("x", "paper")}),
    ("def f():\n    from .sweep import grid\n", {("x", "sweep")}),
])
def test_the_walker_sees_an_import(tmp_path, monkeypatch, source, expected):
    """The walker itself finds a module-level and a lazy import (a check that
    the tests above could fail)."""
    (tmp_path / "x.py").write_text(source)
    for name in ("paper", "sweep"):
        (tmp_path / f"{name}.py").write_text("")
    monkeypatch.setattr(__import__(__name__), "ROOT", tmp_path)
    _imports.cache_clear()
    try:
        got = {(a, b) for a, b, *_ in _imports()}
    finally:
        _imports.cache_clear()
    assert expected <= got
