"""The documentation site: built with warnings as errors, every public name on a page.

The build is the one the README describes (``python -m sphinx -W -n -b html docs
docs/_build/html``), run once per test session into a temporary directory.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import textwrap
from pathlib import Path

import pytest

import adaptive_hinf as ah

sphinx = pytest.importorskip("sphinx", reason="the docs extra is not installed")
from sphinx.cmd.build import build_main  # noqa: E402
from sphinx.pycode import ModuleAnalyzer  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"


def public_names() -> dict[str, object]:
    """Every public name, by the dotted name its page has: the top-level names as
    ``adaptive_hinf.<name>``, the other names of each public module as
    ``adaptive_hinf.<module>.<name>``."""
    names = {}
    modules = [m.name for m in pkgutil.iter_modules(ah.__path__) if not m.name.startswith("_")]
    for m in modules:
        module = importlib.import_module(f"adaptive_hinf.{m}")
        for n in module.__all__:
            top = n in ah.__all__ and getattr(ah, n) is getattr(module, n)
            key = f"adaptive_hinf.{n}" if top else f"adaptive_hinf.{m}.{n}"
            names[key] = (module, n)
    for n in ah.__all__:
        if n not in modules and n != "__version__" and f"adaptive_hinf.{n}" not in names:
            names[f"adaptive_hinf.{n}"] = (ah, n)
    return names


@pytest.fixture(scope="session")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("html")
    status = build_main(["-W", "--keep-going", "-n", "-q", "-b", "html", str(DOCS), str(out)])
    assert status == 0, "sphinx-build -W -n reported warnings (see the captured output)"
    return out


def test_site_builds_without_warnings(site):
    for page in ("index", "getting_started", "theory", "reproduction", "design",
                 "practical", "examples/index", "api/index"):
        assert (site / f"{page}.html").is_file(), page


def test_every_public_name_has_a_page_and_a_docstring(site):
    names = public_names()
    assert len(names) > 50
    missing_page = [k for k in names if not (site / "api" / "generated" / f"{k}.html").is_file()]
    assert not missing_page, f"public names without a page in docs/api/*.rst: {missing_page}"
    undocumented = []
    for key, (module, n) in names.items():
        obj = getattr(module, n)
        if inspect.isclass(obj) or callable(obj) or inspect.ismodule(obj):
            doc = inspect.getdoc(obj)
        else:   # data: a '#:' comment above its assignment
            attr_docs = ModuleAnalyzer.for_module(module.__name__).find_attr_docs()
            doc = "".join(attr_docs.get(("", n), []))
        if not (doc and doc.strip()):
            undocumented.append(key)
    assert not undocumented, f"public names without a docstring: {undocumented}"


def test_the_generated_lists_of_plants_are_on_their_pages(site):
    """The lists that docs/_ext/toolbox_lists.py generates from plants.py and
    gallery.py (``.. toolbox-names::``, ``.. plant-table::``) are rendered: each name a
    link to its page, on the page the list belongs to; a row of the plant library's
    table for each task of the gallery, its plant and bounds linked."""
    import html
    import sys

    sys.path.insert(0, str(DOCS / "_ext"))
    import toolbox_lists

    page_of = {"paper-plants": "plants", "library-plants": "plants",
               "plant-functions": "plants", "families": "plants", "plant-laws": "plants",
               "plant-bounds": "bounds", "gallery-tasks": "gallery"}
    assert set(page_of) == set(toolbox_lists.LISTS)
    for which, page in page_of.items():
        text = (site / "api" / f"{page}.html").read_text(encoding="utf-8")
        for module, names in toolbox_lists.names(which):
            for n in names:
                assert f'href="generated/{module}.{n}.html"' in text, (page, n)
    text = (site / "gallery_plants.html").read_text(encoding="utf-8")
    body = text[text.index("<table"):text.index("</table>")]
    rows = toolbox_lists.plant_rows()
    assert body.count("<tr") == 1 + len(rows)
    for system, source, _, _ in rows:
        for target in system.replace("~", "").split("`")[1::4]:
            assert f'href="api/generated/{target}.html' in body, target
        assert html.escape(source, quote=False) in body, source


def test_every_notebook_is_in_the_gallery_with_a_thumbnail(site):
    gallery = (site / "examples" / "index.html").read_text(encoding="utf-8")
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        assert (site / "examples" / f"{nb.stem}.html").is_file(), nb.name
        assert f'href="{nb.stem}.html"' in gallery, nb.name
        assert f'src="../_images/{nb.stem}.png"' in gallery, f"{nb.name} has no thumbnail"


def test_stored_outputs_are_rendered_not_recomputed(site):
    page = (site / "examples" / "01_cart_pendulum.html").read_text(encoding="utf-8")
    assert "<img" in page      # the figures the notebook stored


def test_a_broken_reference_to_the_toolbox_fails_the_build(tmp_path):
    """nitpick_ignore covers other projects' names only: a reference to a toolbox
    name that does not exist is an error, one to numpy's is left plain."""
    src = tmp_path / "src"
    src.mkdir()
    conf = (DOCS / "conf.py").read_text(encoding="utf-8")
    start = conf.index("nitpicky = True")
    block = conf[start:conf.index("]\n", start) + 2]
    (src / "conf.py").write_text(
        "extensions = ['sphinx.ext.autodoc']\n" + block, encoding="utf-8")
    (src / "index.rst").write_text(textwrap.dedent("""\
        Test
        ====

        :func:`numpy.linspace` and :class:`control.NonlinearIOSystem` stay plain;
        :func:`adaptive_hinf.no_such_function` is an error.
        """), encoding="utf-8")
    warnings = tmp_path / "warnings.txt"
    status = build_main(["-W", "-n", "-q", "-w", str(warnings), "-b", "html", str(src),
                         str(tmp_path / "out")])
    text = warnings.read_text(encoding="utf-8")
    assert status != 0
    assert "adaptive_hinf.no_such_function" in text
    assert "numpy" not in text and "control.NonlinearIOSystem" not in text


def test_version_comes_from_the_package_metadata():
    import re

    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert ah.__version__ == re.search(r'^version\s*=\s*"([^"]+)"', pyproject, re.M).group(1)
    assert not re.search(r"__version__\s*=\s*['\"]", (ROOT / "adaptive_hinf" / "__init__.py")
                         .read_text(encoding="utf-8"))
