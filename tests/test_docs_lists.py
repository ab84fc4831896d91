"""The lists of plants in the docs are generated from plants.py and gallery.py.

``docs/_ext/toolbox_lists.py`` reads the plant library (the families of
``adaptive_hinf.plants``, their factories and bounds, the gallery's tasks) for the API
pages (``.. toolbox-names::``) and the plant library's table (``.. plant-table::``);
``adaptive_hinf/__init__.py`` offers the library's classes and functions at the top
level.  A new plant is then seen by all of them with no edit outside the two modules:
checked here with a plant added to the modules for the test.  No Sphinx build (the
build itself is ``tests/test_docs.py``).
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path

import pytest
from sphinx.ext.autosummary.generate import find_autosummary_in_lines

import adaptive_hinf as ah
from adaptive_hinf import gallery, plants
from adaptive_hinf.models import ControlAffinePlant, Parameter, PlantFamily

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))

import toolbox_lists  # noqa: E402


def listed(which: str) -> list[str]:
    """The dotted names of one generated list."""
    return [f"{module}.{n}" for module, names in toolbox_lists.names(which) for n in names]


def documented(*pages: str) -> list[str]:
    """The dotted names the autosummary tables of ``docs/api/<page>.rst`` list, with
    the generated tables written out, as autosummary reads them for its stubs."""
    out = []
    for page in pages:
        text = toolbox_lists.expand((DOCS / "api" / f"{page}.rst").read_text(encoding="utf-8"))
        out += [e.name for e in find_autosummary_in_lines(text.splitlines()) if e.path]
    return out


def dotted(module, name: str) -> str:
    obj = getattr(module, name)
    top = name in ah.__all__ and getattr(ah, name) is obj
    return f"adaptive_hinf.{name}" if top else f"{module.__name__}.{name}"


# --- the library as it is -------------------------------------------------------------

def test_every_family_its_plant_and_its_bounds_are_listed():
    fams = [(n, obj) for n, obj in vars(plants).items()
            if isinstance(obj, PlantFamily) and n in plants.__all__]
    assert len(fams) >= 8
    factories = listed("paper-plants") + listed("library-plants")
    for n, fam in fams:
        assert f"adaptive_hinf.plants.{n}" in listed("families"), n
        assert dotted(plants, fam.name) in factories, fam.name
        bounds = next(b for b in plants.__all__ if getattr(plants, b) is fam.bounds)
        assert dotted(plants, bounds) in listed("plant-bounds"), bounds
    # the plant library is what the gallery closes, the rest the paper's examples
    assert [s.rsplit(".", 1)[1] for s in listed("library-plants")] == list(gallery.SCENARIOS)
    assert {s.rsplit(".", 1)[1] for s in listed("paper-plants")} == {"cart_pendulum",
                                                                      "genesio_tesi"}


def test_every_gallery_task_is_listed_and_has_a_row():
    tasks = listed("gallery-tasks")
    assert tasks == [f"adaptive_hinf.gallery.{gallery.SCENARIOS[k].__name__}"
                     for k in gallery.SCENARIOS]
    rows = toolbox_lists.plant_rows()
    assert len(rows) == len(gallery.SCENARIOS) >= 6
    for (system, source, form, task), name in zip(rows, gallery.SCENARIOS, strict=True):
        fam = ah.FAMILIES[name]
        assert system.startswith(f":func:`~{dotted(plants, name)}` / ")
        assert source == fam.source and source, name
        assert form == fam.form and form, name
        first = inspect.getdoc(gallery.SCENARIOS[name]).split("\n\n")[0]
        assert task == " ".join(first.split())


def test_the_api_pages_document_every_name_of_plants_and_gallery_once():
    """Hand-written and generated tables together: each name of ``plants.__all__`` on
    the plants or the bounds page, each of ``gallery.__all__`` on the gallery's page,
    once, under the name the package offers it by."""
    for module, pages in ((plants, ("plants", "bounds")), (gallery, ("gallery",))):
        expected = {dotted(module, n) for n in module.__all__}
        got = [d for d in documented(*pages) if d in expected]
        assert set(got) == expected, (module.__name__, expected - set(got))
        assert len(got) == len(set(got)), module.__name__

def test_the_top_level_offers_the_classes_and_functions_of_plants():
    for n in plants.__all__:
        obj = getattr(plants, n)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert n in ah.__all__ and getattr(ah, n) is obj, n
        else:
            assert n not in ah.__all__ and not hasattr(ah, n), n


def test_the_plant_table_is_generated_on_its_page():
    page = (DOCS / "gallery_plants.md").read_text(encoding="utf-8")
    assert "```{eval-rst}\n.. plant-table::\n```" in page
    for system, *_ in toolbox_lists.plant_rows():
        assert system.split("`")[1] not in page      # no hand-written row left
    table = toolbox_lists.plant_table()
    assert table.startswith(".. list-table::") and table.count("   * - ") == 1 + len(
        gallery.SCENARIOS)


# --- a new plant ----------------------------------------------------------------------

def _toy_plant() -> ControlAffinePlant:
    """A toy plant."""
    return TOY.plant(name="plant")


def _toy_bounds() -> ah.UncertaintyBounds:
    """Its bounds."""
    raise NotImplementedError


def _toy_task() -> ah.scenario.Scenario:
    """Theorem 1: the toy tracks ``sin t``.

    More text.
    """
    raise NotImplementedError


TOY = PlantFamily("toy_plant", 1, parameters=(Parameter("a", 1.0),), body="f = a * X[0]\ng = 1.0",
                  bounds=_toy_bounds, description="a toy", source="nowhere (2025)",
                  form="as is; ``a`` fixed")


@pytest.fixture
def toy(monkeypatch):
    """A plant added as plants.py and gallery.py add one: the family, its factory and
    bounds in plants and its ``__all__``, the task in gallery, ``SCENARIOS`` and
    ``__all__``."""
    for name, obj in (("TOY_PLANT", TOY), ("toy_plant", _toy_plant),
                      ("toy_plant_bounds", _toy_bounds)):
        monkeypatch.setattr(plants, name, obj, raising=False)
    monkeypatch.setattr(plants, "__all__", [*plants.__all__, "TOY_PLANT", "toy_plant",
                                            "toy_plant_bounds"])
    monkeypatch.setattr(gallery, "toy_plant_task", _toy_task, raising=False)
    monkeypatch.setattr(gallery, "__all__", [*gallery.__all__, "toy_plant_task"])
    monkeypatch.setitem(gallery.SCENARIOS, "toy_plant", _toy_task)


def test_a_new_plant_shows_up_in_the_lists_and_the_table(toy):
    assert "adaptive_hinf.plants.TOY_PLANT" in listed("families")
    assert "adaptive_hinf.plants.toy_plant" in listed("library-plants")
    assert "adaptive_hinf.plants.toy_plant_bounds" in listed("plant-bounds")
    assert "adaptive_hinf.gallery.toy_plant_task" in listed("gallery-tasks")
    documented_names = documented("plants", "bounds", "gallery")
    for name in ("plants.TOY_PLANT", "plants.toy_plant", "plants.toy_plant_bounds",
                 "gallery.toy_plant_task"):
        assert f"adaptive_hinf.{name}" in documented_names, name
    row = toolbox_lists.plant_rows()[-1]
    assert row == (":func:`~adaptive_hinf.plants.toy_plant` / "
                   ":func:`~adaptive_hinf.plants.toy_plant_bounds`",
                   "nowhere (2025)", "as is; ``a`` fixed", "Theorem 1: the toy tracks ``sin t``.")
    assert "nowhere (2025)" in toolbox_lists.plant_table()


def test_a_task_without_a_family_or_a_family_without_a_factory_is_an_error(toy, monkeypatch):
    monkeypatch.setitem(gallery.SCENARIOS, "no_such_plant", _toy_task)
    with pytest.raises(ValueError, match="'no_such_plant' names no family"):
        toolbox_lists.plant_rows()
    monkeypatch.delitem(gallery.SCENARIOS, "no_such_plant")
    monkeypatch.setattr(plants, "__all__", [n for n in plants.__all__ if n != "toy_plant"])
    with pytest.raises(ValueError, match=r"no factory toy_plant\(\)"):
        toolbox_lists.names("library-plants")
    with pytest.raises(ValueError, match="no list 'plantz'"):
        toolbox_lists.names("plantz")


def test_a_family_rejects_prose_that_is_not_text():
    with pytest.raises(ValueError, match="source must be a string"):
        PlantFamily("toy", 1, parameters=(), body="f = 0.0\ng = 1.0", source=None)
    with pytest.raises(ValueError, match="form must be a string"):
        PlantFamily("toy", 1, parameters=(), body="f = 0.0\ng = 1.0", form=3)
