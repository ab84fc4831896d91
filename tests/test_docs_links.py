"""Links in the documentation's text: every toolbox name cited in a narrative page
(``docs/*.md``) or in a notebook's markdown links to its API page, the links name
documented objects, and the notebooks link to one another.

A toolbox name is an inline code span whose leading dotted name is a public object of
the toolbox: ``ah.name``, ``ah.module.name``, ``module.name``, ``Class.method``, or a
bare public function or class whose name no other public object has (``simulate``,
``Scenario``; not ``scenario``, which names two functions).  What follows the name does
not matter (``ah.simulate(loop, 20.0, x0)`` names :func:`adaptive_hinf.simulate`); a
keyword argument (``rho=``), an attribute of a result (``res.t``), a path
(``adaptive_hinf/_fused.py``) or a bare module name (the ``sweep`` extra) is not one.
A span is linked when it is a role's content (``{func}`...```) or inside the text of a
Markdown link (``[`ah.simulate`](#adaptive_hinf.simulate)``, the form the notebooks use:
it reads as a link in Jupyter, and MyST resolves ``#target`` to the object's page).

No Sphinx build: the files are read as text; the build (``tests/test_docs.py``) checks
that every reference resolves.
"""

from __future__ import annotations

import importlib
import inspect
import json
import pkgutil
import re
import sys
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from typing import NamedTuple

import pytest

import adaptive_hinf as ah

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
NOTEBOOKS = ROOT / "notebooks"
PAGES = sorted(DOCS.glob("*.md"))
NOTEBOOK_FILES = sorted(NOTEBOOKS.glob("*.ipynb"))
sys.path.insert(0, str(DOCS / "_ext"))

import toolbox_lists  # noqa: E402

#: the Python roles of MyST, whose content is a link to an object
PY_ROLES = ("func", "class", "mod", "data", "meth", "attr", "exc", "obj")

_FENCE = re.compile(r"^[ \t]*(`{3,}|~{3,})")
_CODE_SPAN = re.compile(r"(?<!`)(`+)(?!`)(.+?)(?<!`)\1(?!`)", re.S)
_ROLE = re.compile(r"\{(?:py:)?([a-z]+)\}$")
#: a Markdown link (not an image): its text, then its destination
_LINK = re.compile(r"(?<!!)\[((?:[^\[\]]|\[[^\[\]]*\])*)\]"
                   r"\(\s*(<[^>]*>|[^()\s]*)(?:\s+\"[^\"]*\")?\s*\)")
_LEADING_NAME = re.compile(r"\s*([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)(.?)")


# --- the toolbox's public names ------------------------------------------------------

@cache
def public_modules() -> dict[str, object]:
    """The public modules: the modules and subpackages of ``adaptive_hinf`` not
    starting with ``_``."""
    return {m.name: importlib.import_module(f"adaptive_hinf.{m.name}")
            for m in sorted(pkgutil.iter_modules(ah.__path__), key=lambda m: m.name)
            if not m.name.startswith("_")}


def _is_function_or_class(obj) -> bool:
    return inspect.isclass(obj) or (callable(obj) and not inspect.ismodule(obj))


@cache
def bare_names() -> dict[str, object]:
    """The public functions and classes a bare name identifies: those whose name, in
    ``adaptive_hinf.__all__`` and every public module's ``__all__``, is one object."""
    found: dict[str, dict[int, object]] = {}
    scopes = [(ah, ah.__all__)] + [(m, m.__all__) for m in public_modules().values()]
    for module, names in scopes:
        for name in names:
            obj = getattr(module, name)
            if not inspect.ismodule(obj):
                found.setdefault(name, {})[id(obj)] = obj
    return {name: next(iter(objs.values())) for name, objs in found.items()
            if len(objs) == 1 and _is_function_or_class(next(iter(objs.values())))}


def toolbox_object(dotted: str) -> tuple[str, object] | None:
    """The toolbox object a dotted name names, as (``module.name``, object), or None.

    ``ah.X`` and ``adaptive_hinf.X`` look ``X`` up in ``adaptive_hinf.__all__`` (or
    the public modules), ``module.X`` in that module's ``__all__``, ``Class.attr`` among
    the class's public attributes, a bare name among :func:`bare_names`."""
    parts = dotted.split(".")
    modules = public_modules()
    if parts[0] in ("ah", "adaptive_hinf"):
        if len(parts) == 1:
            return ("adaptive_hinf", ah) if parts[0] == "adaptive_hinf" else None
        scope, names, rest = ah, set(ah.__all__) | set(modules), parts[1:]
        if len(rest) > 1 and rest[0] in modules:     # ah.simulate.tracking_error: the module
            scope, names, rest = modules[rest[0]], set(modules[rest[0]].__all__), rest[1:]
    elif parts[0] in modules and len(parts) > 1:
        scope, names, rest = modules[parts[0]], set(modules[parts[0]].__all__), parts[1:]
    elif parts[0] in bare_names():
        obj = bare_names()[parts[0]]
        where = f"{obj.__module__}.{parts[0]}"
        if len(parts) == 1:
            return where, obj
        if inspect.isclass(obj) and len(parts) == 2 and _public_attribute(obj, parts[1]):
            return f"{where}.{parts[1]}", getattr(obj, parts[1])
        return None
    else:
        return None
    if rest[0] not in names:
        return None
    obj = getattr(scope, rest[0])
    if inspect.ismodule(obj) and rest[0] in modules:
        obj = modules[rest[0]]
    where = f"{scope.__name__}.{rest[0]}"
    if len(rest) == 1:
        return where, obj
    if inspect.ismodule(obj) and len(rest) == 2 and rest[1] in getattr(obj, "__all__", ()):
        return f"{obj.__name__}.{rest[1]}", getattr(obj, rest[1])
    if inspect.isclass(obj) and len(rest) == 2 and _public_attribute(obj, rest[1]):
        return f"{where}.{rest[1]}", getattr(obj, rest[1])
    return None


def _public_attribute(cls, name: str) -> bool:
    return not name.startswith("_") and hasattr(cls, name)


def _resolve(dotted: str):
    """The object a full dotted name ``adaptive_hinf....`` stands for, as Sphinx reads
    it: by attribute first (``adaptive_hinf.simulate`` is the function), then by module
    (``adaptive_hinf.simulate.tracking_error``); None if none."""
    parts = dotted.split(".")
    obj = importlib.import_module(parts[0])
    for k in range(1, len(parts)):
        step = getattr(obj, parts[k], None)
        if step is None or (k + 1 < len(parts) and not hasattr(step, parts[k + 1])):
            try:
                step = importlib.import_module(".".join(parts[:k + 1]))
            except ImportError:
                pass
        if step is None:
            return None
        obj = step
    return obj


@cache
def _pages_by_object() -> dict[int, list[str]]:
    """The documented names of each documented function, class and module, by object."""
    pages: dict[int, list[str]] = {}
    for name in sorted(documented()):
        obj = _resolve(name)
        if obj is not None and (_is_function_or_class(obj) or inspect.ismodule(obj)):
            pages.setdefault(id(obj), []).append(name)
    return pages


def page_of(where: str, obj) -> str | None:
    """The documented name whose page documents the object found as ``where`` (the
    target a link to it takes), or None if it has no page."""
    if is_documented(where):
        return where
    owner, _, attr = where.rpartition(".")
    owner_obj = _resolve(owner)
    if inspect.isclass(owner_obj) and not inspect.ismodule(obj) and hasattr(owner_obj, attr):
        owner_page = page_of(owner, owner_obj)     # Class.method: on its class's page
        return f"{owner_page}.{attr}" if owner_page else None
    if not (_is_function_or_class(obj) or inspect.ismodule(obj)):
        return None                                 # data: documented where it is
    names = _pages_by_object().get(id(obj), [])
    short = where.rpartition(".")[2]
    for preferred in (f"adaptive_hinf.{short}", f"{getattr(obj, '__module__', '')}.{short}"):
        if preferred in names:
            return preferred
    return names[0] if names else None


def names_a_toolbox_object(span: str) -> str | None:
    """The toolbox object an inline code span names by its leading dotted name: the
    documented name of its page, or ``'(no page) module.name'``."""
    m = _LEADING_NAME.match(span)
    if m is None:
        return None
    dotted, after = m.groups()
    if after in ("=", "/") or (after == "." and not span[m.end():m.end() + 1].isalpha()):
        return None           # a keyword argument, a path, a sentence's full stop
    found = toolbox_object(dotted)
    if found is None:
        return None
    return page_of(*found) or f"(no page) {found[0]}"


@cache
def documented() -> frozenset[str]:
    """The dotted names with a page of their own, from ``docs/api/*.rst``: the modules
    of ``automodule`` (unless ``:no-index:``), the entries of every ``autosummary`` under
    its ``currentmodule`` (the generated ones, ``.. toolbox-names::``, written out by
    ``docs/_ext/toolbox_lists.py``), and ``.. data::`` entries."""
    names = set()
    for rst in sorted((DOCS / "api").glob("*.rst")):
        current, in_summary = "", False
        lines = toolbox_lists.expand(rst.read_text(encoding="utf-8")).splitlines() + [""]
        for line, following in zip(lines, lines[1:], strict=False):
            if m := re.match(r"\.\. (currentmodule|automodule|data)::\s*(\S+)", line):
                kind, name = m.groups()
                if kind == "currentmodule":
                    current = name
                elif kind == "automodule":
                    if ":no-index:" not in following:   # the name is the function's then
                        names.add(name)
                else:
                    names.add(f"{current}.{name}")
                in_summary = False
            elif line.startswith(".. autosummary::"):
                in_summary = True
            elif in_summary and re.match(r"   [A-Za-z_]\w*\s*$", line):
                names.add(f"{current}.{line.strip()}")
            elif in_summary and line.strip() and not line.startswith("   "):
                in_summary = False
    return frozenset(names)


def is_documented(target: str) -> bool:
    """A page documents ``target``: its own, or its class's (``Class.method``)."""
    if target in documented():
        return True
    owner, _, attr = target.rpartition(".")
    if owner not in documented():
        return False
    module, _, name = owner.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        return False
    return inspect.isclass(cls) and _public_attribute(cls, attr)


# --- the texts ------------------------------------------------------------------------

def texts() -> list[tuple[str, str]]:
    """(where, text): each narrative page, and each markdown cell of each
    notebook (``notebooks/NN.ipynb, cell k``)."""
    out = [(str(p.relative_to(ROOT)), p.read_text(encoding="utf-8")) for p in PAGES]
    for nb in NOTEBOOK_FILES:
        cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
        for k, cell in enumerate(cells):
            if cell["cell_type"] == "markdown":
                source = cell["source"]
                text = "".join(source) if isinstance(source, list) else source
                out.append((f"{nb.relative_to(ROOT)}, cell {k}", text))
    return out


def without_fences(text: str) -> str:
    """The text with fenced blocks (code, directives) blanked: every character of theirs
    but the line ends a space, so that offsets and lines stay those of ``text``."""
    lines, fence = text.split("\n"), None
    for i, line in enumerate(lines):
        m = _FENCE.match(line)
        if fence is None and m:
            fence = m.group(1)
            lines[i] = " " * len(line)
        elif fence is not None:
            if m and m.group(1)[0] == fence[0] and len(m.group(1)) >= len(fence) \
                    and not line.strip()[len(m.group(1)):].strip():
                fence = None
            lines[i] = " " * len(line)
    return "\n".join(lines)


class Span(NamedTuple):
    """An inline code span: where it is in the text (``start``, ``end``, the backticks
    included), its content, whether it is linked (a role's content, or inside a Markdown
    link's text), the role and the target of the role or the link."""
    start: int
    end: int
    body: str
    linked: bool
    role: str | None
    target: str | None


def spans(text: str) -> Iterator[Span]:
    """The inline code spans of a Markdown text, outside its fenced blocks."""
    text = without_fences(text)
    links = [(m.start(1), m.end(1), m.group(2).strip("<>")) for m in _LINK.finditer(text)]
    for m in _CODE_SPAN.finditer(text):
        if re.search(r"\n[ \t]*\n", m.group(2)):
            continue                       # a lone backtick, not a span across paragraphs
        body = m.group(2).strip()
        role = _ROLE.search(text[max(0, m.start() - 16):m.start()])
        if role:
            target = re.search(r"<([^<>]+)>$", body)
            target = (target.group(1) if target else body).lstrip("~!")
            yield Span(m.start(), m.end(), body, True, role.group(1), target)
            continue
        inside = [dest for a, b, dest in links if a <= m.start() and m.end() <= b]
        yield Span(m.start(), m.end(), body, bool(inside), None, inside[0] if inside else None)


def line_of(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def unlinked_names() -> list[str]:
    found = []
    for where, text in texts():
        for span in spans(text):
            obj = names_a_toolbox_object(span.body)
            if obj and not span.linked:
                shown = " ".join(span.body.split())
                found.append(f"{where}, line {line_of(text, span.start)}: `{shown}` "
                             f"({obj})")
    return found


def notebook_links(path: Path) -> list[str]:
    """The targets of the Markdown links in a notebook's markdown cells."""
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    text = "\n\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    return [m.group(2).strip("<>") for m in _LINK.finditer(without_fences(text))]


# --- the scanner, on examples ---------------------------------------------------------

@pytest.mark.parametrize("span, expected", [
    ("ah.simulate(loop, 20.0, x0)", "adaptive_hinf.simulate"),
    ("ah.simulate.tracking_error", "adaptive_hinf.tracking_error"),
    ("ah.design.hurwitz_gain", "adaptive_hinf.design.hurwitz_gain"),
    ("ah.bounds.UncertaintyBounds", "adaptive_hinf.UncertaintyBounds"),
    ("ah.scenario.Scenario.varied", "adaptive_hinf.scenario.Scenario.varied"),
    ("ah.sweep", "adaptive_hinf.sweep"),
    ("paper.cart_pendulum_scenario(case, rho)", "adaptive_hinf.paper.cart_pendulum_scenario"),
    ("sweep.monte_carlo", "adaptive_hinf.sweep.monte_carlo"),
    ("simulate", "adaptive_hinf.simulate"),
    ("design_report", "adaptive_hinf.assistant.design_report"),
    ("Scenario", "adaptive_hinf.scenario.Scenario"),
    ("SimulationError", "adaptive_hinf.SimulationError"),
    ("DerivedBounds.audit", "adaptive_hinf.bounds.DerivedBounds.audit"),
    ("adaptive_hinf", "adaptive_hinf"),
    ("closed_loop(..., actuator=saturation(3.5))", "adaptive_hinf.closed_loop"),
])
def test_a_toolbox_name_is_recognised(span, expected):
    assert names_a_toolbox_object(span) == expected


@pytest.mark.parametrize("span", [
    "rho", "x0=", "strict=True", "res.t", "plant.f", "s.metrics(resp)", ".audit()",
    "scenario",                     # paper.scenario and gallery.scenario: ambiguous
    "sweep", "design", "interactive",   # bare module names: extras, subcommands
    "SCENARIOS",                    # bare data
    "sweep.jsonl", "adaptive_hinf/_fused.py", "tests/test_export.py",
    "python -m adaptive_hinf reproduce", "control.interconnect", "ct.tf", "np.eye(2)",
    "'adaptation.gamma'", "tuner.design()", "ah.no_such_name", "ah",
])
def test_other_code_is_not_a_toolbox_name(span):
    assert names_a_toolbox_object(span) is None


def test_a_span_is_linked_inside_a_role_or_a_link_and_not_in_a_fence():
    text = ("{func}`~adaptive_hinf.simulate` and [`ah.simulate`](#adaptive_hinf.simulate) "
            "and `ah.simulate`\n```python\nx = `ah.simulate`\n```\n")
    found = [(s.body, s.linked, s.target) for s in spans(text)]
    assert found == [("~adaptive_hinf.simulate", True, "adaptive_hinf.simulate"),
                     ("ah.simulate", True, "#adaptive_hinf.simulate"),
                     ("ah.simulate", False, None)]


# --- the documentation ----------------------------------------------------------------

def test_the_files_are_found():
    assert len(PAGES) >= 10 and len(NOTEBOOK_FILES) >= 10
    assert sum(1 for _ in texts()) > len(PAGES) + len(NOTEBOOK_FILES)


def test_every_toolbox_name_links_to_its_page():
    found = unlinked_names()
    assert not found, ("toolbox names without a link (a role such as {func}`~adaptive_hinf.x` "
                       "on a page, [`ah.x`](#adaptive_hinf.x) in a notebook):\n  "
                       + "\n  ".join(found))


def test_every_link_to_the_toolbox_names_a_documented_object():
    wrong = []
    for where, text in texts():
        for span in spans(text):
            if span.role in PY_ROLES:
                name = span.target
            elif span.target and span.target.startswith("#adaptive_hinf"):
                name = span.target[1:]
            else:
                continue
            if not is_documented(name):
                wrong.append(f"{where}, line {line_of(text, span.start)}: `{span.body}` -> {name}")
    assert not wrong, "links to names without a page in docs/api/:\n  " + "\n  ".join(wrong)


def notebook_link_problems(paths: list[Path]) -> tuple[list[str], list[str]]:
    """The notebooks among ``paths`` that link to no other notebook, and the links to
    files that do not exist: a notebook's link to another is read beside it (in Jupyter
    and in the built site alike), a link to a page in the built site, where the notebooks
    are in ``docs/examples/``."""
    alone, broken = [], []
    for nb in paths:
        targets = [t.split("#", 1)[0] for t in notebook_links(nb)]
        if not [t for t in targets if t.endswith(".ipynb") and Path(t).name != nb.name]:
            alone.append(nb.name)
        for t in targets:
            if t.endswith(".ipynb") and not (nb.parent / t).is_file():
                broken.append(f"{nb.name}: {t}")
            elif t.endswith(".md") and not (DOCS / "examples" / t).resolve().is_file():
                broken.append(f"{nb.name}: {t}")
    return alone, broken


def test_a_notebook_without_links_or_with_a_broken_one_is_found(tmp_path):
    def notebook(name, text):
        cell = {"cell_type": "markdown", "metadata": {}, "source": [text]}
        (tmp_path / name).write_text(json.dumps({"cells": [cell]}), encoding="utf-8")
        return tmp_path / name

    first = notebook("01_a.ipynb", "Next: [notebook 02](02_b.ipynb), [missing](03_c.ipynb).")
    second = notebook("02_b.ipynb", "`notebook 01` is not a link; [this one](02_b.ipynb) is "
                      "itself; [a page](../design.md) exists.")
    assert notebook_link_problems([first, second]) == (["02_b.ipynb"], ["01_a.ipynb: 03_c.ipynb"])


def test_notebooks_link_to_one_another_and_the_targets_exist():
    alone, broken = notebook_link_problems(NOTEBOOK_FILES)
    assert not alone, f"notebooks that link to no other notebook: {alone}"
    assert not broken, f"links to files that do not exist: {broken}"


def test_every_doc_link_of_the_pages_exists():
    missing = []
    for where, text in texts():
        for span in spans(text):
            if span.role != "doc":
                continue
            doc = span.target
            if doc.startswith("examples/"):
                exists = (NOTEBOOKS / f"{doc.removeprefix('examples/')}.ipynb").is_file() \
                    or doc == "examples/index"
            else:
                exists = (DOCS / f"{doc}.md").is_file() or (DOCS / f"{doc}.rst").is_file()
            if not exists:
                missing.append(f"{where}, line {line_of(text, span.start)}: {span.target}")
    assert not missing, "{doc} links to pages that do not exist:\n  " + "\n  ".join(missing)
