"""Lists of the toolbox's names that the documentation generates from its modules.

The plant library is written once, in ``adaptive_hinf/plants.py`` (each plant's
:class:`~adaptive_hinf.PlantFamily`, its factory, its bounds) and
``adaptive_hinf/gallery.py`` (its task in :data:`adaptive_hinf.gallery.SCENARIOS`).
The API pages and the plant library's table are read from there when the
documentation is built, so that a new plant needs no edit of the docs:

``.. toolbox-names:: <list>``
    An autosummary table (with stubs) of one of :data:`LISTS`, each name as it is
    reached from the package (``adaptive_hinf.van_der_pol``,
    ``adaptive_hinf.plants.VAN_DER_POL``).
``.. plant-table::``
    The table of the plant library: for each task of the gallery, its plant and
    bounds, where the model is from and how it is written in the form (1) (the
    family's ``source`` and ``form``), and the task (the first paragraph of its
    factory's docstring).  reST: on a MyST page, inside ``{eval-rst}``.

:func:`names` and :func:`plant_rows` are what the directives show, for the build
(``docs/conf.py``) and the tests.
"""

from __future__ import annotations

import inspect
import re
from collections.abc import Callable
from pathlib import Path

import adaptive_hinf as ah
from adaptive_hinf import gallery, plants
from adaptive_hinf.bounds import UncertaintyBounds
from adaptive_hinf.models import ControlAffinePlant, PlantFamily


def qualified(module, name: str) -> str:
    """``name`` of ``module`` as the API pages document it: ``adaptive_hinf.<name>``
    for a top-level name (the same object), ``<module>.<name>`` otherwise."""
    obj = getattr(module, name)
    if name in ah.__all__ and getattr(ah, name) is obj:
        return f"adaptive_hinf.{name}"
    return f"{module.__name__}.{name}"


def _name_in(module, obj, what: str) -> str:
    """The name of ``obj`` in ``module.__all__`` (a clear error if it has none)."""
    for name in module.__all__:
        if getattr(module, name) is obj:
            return name
    raise ValueError(f"{what} {obj!r} is not a name of {module.__name__}.__all__")


def families() -> list[tuple[str, PlantFamily]]:
    """The families that ``plants.py`` declares: ``(name in plants, family)``, in the
    order of ``plants.__all__``."""
    return [(n, getattr(plants, n)) for n in plants.__all__
            if isinstance(getattr(plants, n), PlantFamily)]


def factory(family: PlantFamily) -> str:
    """The name in ``plants`` of the family's factory: the function named as the family."""
    fn = getattr(plants, family.name, None)
    if family.name not in plants.__all__ or not inspect.isfunction(fn):
        raise ValueError(f"family {family.name!r} has no factory {family.name}() in "
                         "adaptive_hinf.plants.__all__")
    return family.name


def bounds(family: PlantFamily) -> str:
    """The name in ``plants`` of the family's default bounds (its ``bounds`` field)."""
    if family.bounds is None:
        raise ValueError(f"family {family.name!r} has no default bounds")
    return _name_in(plants, family.bounds, f"the bounds of family {family.name!r},")


def _returns(fn: Callable, cls: type) -> bool:
    ret = inspect.signature(fn, eval_str=True).return_annotation
    return inspect.isclass(ret) and issubclass(ret, cls)


def _plants_of(in_gallery: bool) -> list[str]:
    return [factory(fam) for _, fam in families() if (fam.name in gallery.SCENARIOS) is in_gallery]


def _plant_functions() -> list[str]:
    """The functions of ``plants`` that are neither a plant factory nor a bounds
    factory (by what they return): the laws of t and the models' other functions."""
    out = []
    for n in plants.__all__:
        fn = getattr(plants, n)
        if inspect.isfunction(fn) and not (_returns(fn, ControlAffinePlant)
                                           or _returns(fn, UncertaintyBounds)):
            out.append(n)
    return out


def _plant_data() -> list[str]:
    """The data of ``plants`` but the families: the laws of the default parameters."""
    return [n for n in plants.__all__
            if not (inspect.isclass(getattr(plants, n)) or inspect.isfunction(getattr(plants, n))
                    or isinstance(getattr(plants, n), PlantFamily))]


def _tasks() -> list[str]:
    return list(dict.fromkeys(_name_in(gallery, gallery.SCENARIOS[k], f"the task {k!r},")
                              for k in gallery.SCENARIOS))


#: The lists of ``.. toolbox-names::``: ``{list: (module, function of its names)}``.
LISTS: dict[str, tuple[object, Callable[[], list[str]]]] = {
    # the plants of the paper's examples: the families without a task in the gallery
    "paper-plants": (plants, lambda: _plants_of(False)),
    # the plant library: the families with a task in the gallery
    "library-plants": (plants, lambda: _plants_of(True)),
    "plant-functions": (plants, _plant_functions),
    "families": (plants, lambda: [n for n, _ in families()]),
    "plant-laws": (plants, _plant_data),
    "plant-bounds": (plants, lambda: [bounds(fam) for _, fam in families()]),
    "gallery-tasks": (gallery, _tasks),
}


def names(which: str) -> list[tuple[str, list[str]]]:
    """The names of the list ``which`` of :data:`LISTS` as runs of one current module:
    ``[(module, [name, ...]), ...]``, in the list's order."""
    if which not in LISTS:
        raise ValueError(f"no list {which!r}; the lists are {sorted(LISTS)}")
    module, listed = LISTS[which]
    runs: list[tuple[str, list[str]]] = []
    for name in listed():
        current, short = qualified(module, name).rsplit(".", 1)
        if runs and runs[-1][0] == current:
            runs[-1][1].append(short)
        else:
            runs.append((current, [short]))
    return runs


def _summary(fn: Callable) -> str:
    """The first paragraph of a docstring, on one line."""
    return " ".join((inspect.getdoc(fn) or "").split("\n\n")[0].split())


def plant_rows() -> list[tuple[str, str, str, str]]:
    """The rows of the plant library's table, one a task of the gallery, in the order
    of :data:`adaptive_hinf.gallery.SCENARIOS`: (plant / bounds, model from, form (1),
    task), in reST."""
    by_name = {fam.name: fam for _, fam in families()}
    rows = []
    for task in gallery.SCENARIOS:
        if task not in by_name:
            raise ValueError(f"the gallery's task {task!r} names no family of "
                             f"adaptive_hinf.plants (families: {sorted(by_name)})")
        fam = by_name[task]
        system = (f":func:`~{qualified(plants, factory(fam))}` / "
                  f":func:`~{qualified(plants, bounds(fam))}`")
        rows.append((system, fam.source, fam.form, _summary(gallery.SCENARIOS[task])))
    return rows


HEADER = ("system (plant / bounds)", "model from", "form (1)", "task")


def plant_table() -> str:
    """:func:`plant_rows` as a reST list-table."""
    lines = [".. list-table::", "   :header-rows: 1", "   :widths: 36 17 21 26", ""]
    for row in (HEADER, *plant_rows()):
        lines += [f"   * - {row[0]}"] + [f"     - {cell}" for cell in row[1:]]
    return "\n".join(lines) + "\n"


_DIRECTIVE = re.compile(r"^\.\. toolbox-names::\s*(\S+)\s*$")
_MODULE = re.compile(r"^\.\. (?:auto|current)module::\s*(\S+)")


def autosummary(which: str, current: str | None) -> list[str]:
    """The reST of ``.. toolbox-names:: which`` on a page whose current module is
    ``current``: an autosummary table with stubs (``:toctree: generated``) for each run
    of :func:`names`, then ``current`` again."""
    out = []
    for module, listed in names(which):
        out += [f".. currentmodule:: {module}", "", ".. autosummary::", "   :toctree: generated",
                ""] + [f"   {n}" for n in listed] + [""]
    return out + [f".. currentmodule:: {current or 'None'}", ""]


def expand(text: str) -> str:
    """A page's reST with each ``.. toolbox-names::`` written out (:func:`autosummary`):
    what the page documents, as those who read the pages' sources see it."""
    out: list[str] = []
    current = None
    for line in text.splitlines():
        if m := _MODULE.match(line):
            current = m.group(1)
        if m := _DIRECTIVE.match(line):
            out += autosummary(m.group(1), current)
        else:
            out.append(line)
    return "\n".join(out) + "\n"


def _write_stubs(app) -> None:
    """The autosummary stubs of the names the directives list (autosummary writes the
    stubs of the tables it finds in the sources; these are generated)."""
    import tempfile

    from sphinx.ext.autosummary.generate import generate_autosummary_docs

    for page in sorted(Path(app.srcdir).rglob("*.rst")):
        text = page.read_text(encoding="utf-8")
        if not any(_DIRECTIVE.match(line) for line in text.splitlines()):
            continue
        with tempfile.TemporaryDirectory() as tmp:
            source = Path(tmp) / page.name
            source.write_text(expand(text), encoding="utf-8")
            generate_autosummary_docs([str(source)], output_dir=page.parent / "generated",
                                      app=app, imported_members=app.config
                                      .autosummary_imported_members)


def setup(app):
    from sphinx.util.docutils import SphinxDirective

    class ToolboxNames(SphinxDirective):
        """``.. toolbox-names:: <list>``: an autosummary of the list, with stubs."""

        required_arguments = 1
        has_content = False

        def run(self):
            current = self.env.ref_context.get("py:module")
            return self.parse_text_to_nodes("\n".join(autosummary(self.arguments[0], current)))

    class PlantTable(SphinxDirective):
        """``.. plant-table::``: the plant library's table."""

        has_content = False

        def run(self):
            # the tasks' summaries name the gallery's functions as its docstrings do
            current = self.env.ref_context.get("py:module")
            return self.parse_text_to_nodes(f".. currentmodule:: adaptive_hinf.gallery\n\n"
                                            f"{plant_table()}\n"
                                            f".. currentmodule:: {current or 'None'}\n")

    app.add_directive("toolbox-names", ToolboxNames)
    app.add_directive("plant-table", PlantTable)
    # after docs/conf.py has removed the stubs of an earlier build (priority 100)
    app.connect("builder-inited", _write_stubs, priority=200)
    return {"parallel_read_safe": True}
