"""Sphinx configuration of the adaptive_hinf documentation.

Build with ``python -m sphinx -W -n -b html docs docs/_build/html`` from the
repository root (the ``docs`` extra holds what it needs).  The notebooks are
rendered with their stored outputs, not executed again; before each build
they are copied next to these pages (``docs/examples/``, not kept in git) and a
thumbnail is taken from the last figure each one stored (see :func:`_prepare_notebooks`).
"""

from __future__ import annotations

import base64
import json
import re
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

import adaptive_hinf  # noqa: E402

project = "adaptive_hinf"
author = "adaptive_hinf developers"
copyright = "adaptive_hinf developers"  # noqa: A001
version = release = adaptive_hinf.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    # MathJax 3 shipped with the site (``_static/mathjax``), not loaded from a CDN: the
    # pages show their formulas offline.  It sets ``mathjax_path``; do not set it here.
    "sphinx-mathjax-offline",
    "numpydoc",
    "myst_nb",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "**.ipynb_checkpoints", "jupyter_execute"]
templates_path = ["_templates"]

# The API reference: one page per public name, from its numpydoc docstring.
autosummary_generate = True
autosummary_imported_members = False
autodoc_typehints = "none"          # numpydoc lists the types
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
# numpydoc's own validation of every public function and class: Parameters (with
# types), Returns, See Also and Examples; a finding is a build warning, so -W fails.
# Not (yet) the methods of classes, nor data (constants, documented by a '#:' comment).
numpydoc_validation_checks = {"GL08", "PR01", "PR02", "PR03", "PR04", "PR07", "PR10", "RT01",
                              "RT03", "SA01", "EX01"}
numpydoc_validation_exclude = {
    r"\.[A-Z][A-Z0-9_]*$",                      # data: SCENARIOS, RIGOR, C_FLAGS, ...
    r"\.[A-Z]\w*\.[a-z_]\w*$",                   # methods and properties of classes
    r"^adaptive_hinf\.FAMILIES$",
}

# Warnings are errors (-W) and every reference must resolve (-n) ...
nitpicky = True
# ... except names of other projects: CI reaches the package index and nothing
# else, so no intersphinx inventory can be fetched; they stay plain text.
nitpick_ignore_regex = [
    (r"py:.*", r"(control|numpy|np|scipy|matplotlib|mpl|pandas|dask|tqdm|numba|cvxpy|pickle|"
               r"concurrent|collections|typing|builtins|pathlib|os|types|abc)(\..*)?"),
    (r"py:.*", r"(ct|plt)\..*"),
    (r"py:class", r"(callable|optional|array_like|array-like|iterable|sequence|"
                  r"str|int|float|bool|dict|list|tuple|set|None|object|complex|"
                  r"function|Callable|Any|Sequence|Mapping|Iterable|"
                  r"ndarray|Figure|Axes|DataFrame|TimeResponseData|"
                  r"NonlinearIOSystem|InterconnectedSystem|StateSpace|Executor)"),
]

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = "off"           # CI executes the notebooks; render what they stored
nb_merge_streams = True
suppress_warnings = ["mystnb.unknown_mime_type", "misc.highlighting_failure"]

html_theme = "pydata_sphinx_theme"
html_title = "adaptive_hinf"
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    # every page of the root toctree in the top bar (Examples and API reference
    # included), none hidden in a "More" menu
    "header_links_before_dropdown": 12,
    "navbar_end": ["genindex-link", "theme-switcher", "navbar-icon-links"],
}
html_static_path = ["_static"]
html_css_files = ["adaptive_hinf.css"]

#: Short names in the top bar for the pages of the root toctree (their titles are long:
#: all of them in one row, Examples and API reference included).  A page missing here
#: keeps its title; the full title stays the link's tooltip.
NAV_LABELS = {
    "The theory in brief": "Theory",
    "The paper’s reproduction": "Reproduction",
    "The paper's reproduction": "Reproduction",
    "Design of K and P": "Design",
    "Practical use": "Practical use",
    "Deploying the controller: C code": "Deployment",
    "The plant library": "Plants",
    "Robustness sweeps": "Sweeps",
    "Against the usual alternatives": "Baselines",
    "Speed and solvers": "Speed",
    "Example notebooks": "Examples",
    "API reference": "API reference",
}

#: TeX in a notebook's title, for the gallery and the tab: plain text (see _plain)
_TEX_PLAIN = {
    r"\alpha": "α", r"\beta": "β", r"\gamma": "γ", r"\delta": "δ", r"\sigma": "σ",
    r"\rho": "ρ", r"\theta": "θ", r"\phi": "φ", r"\eta": "η", r"\lambda": "λ",
    r"\Lambda": "Λ", r"\infty": "∞", r"\le": "≤", r"\ge": "≥", r"\cdot": "·",
}


def _last_png(notebook: dict) -> bytes | None:
    """The last PNG a notebook stored among its outputs."""
    found = None
    for cell in notebook.get("cells", []):
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if "image/png" in data:
                png = data["image/png"]
                found = "".join(png) if isinstance(png, list) else png
    return base64.b64decode(found) if found else None


def _plain(text: str) -> str:
    r"""A title without TeX: ``$\rho$`` becomes ``ρ`` (titles should be plain already;
    the check at the end of the build reports any TeX left on a page)."""
    for tex, char in _TEX_PLAIN.items():
        text = re.sub(re.escape(tex) + r"(?![A-Za-z])", char, text)
    return re.sub(r"\$+", "", text).strip()


def _title(notebook: dict, fallback: str) -> str:
    for cell in notebook.get("cells", []):
        if cell.get("cell_type") == "markdown":
            for line in "".join(cell.get("source", [])).splitlines():
                if line.startswith("# "):
                    return _plain(line[2:])
    return fallback


def _prepare_notebooks() -> None:
    """Copy ``notebooks/*.ipynb`` into ``docs/examples/`` and write the gallery
    page with a thumbnail of each (the last figure the notebook stored)."""
    src = ROOT / "notebooks"
    dest = HERE / "examples"
    if dest.exists():
        shutil.rmtree(dest)
    (dest / "thumbnails").mkdir(parents=True)
    entries = []
    for path in sorted(src.glob("*.ipynb")):
        shutil.copy2(path, dest / path.name)
        notebook = json.loads(path.read_text(encoding="utf-8"))
        png = _last_png(notebook)
        thumb = None
        if png is not None:
            thumb = f"thumbnails/{path.stem}.png"
            (dest / thumb).write_bytes(png)
        entries.append((path.stem, _title(notebook, path.stem), thumb))
    lines = ["Example notebooks", "=================", "",
             "Each notebook is executed by the test suite; the pages below show the",
             "outputs stored with it.  The source of each is in ``notebooks/``.", "",
             ".. toctree::", "   :hidden:", ""]
    lines += [f"   {stem}" for stem, _, _ in entries]
    lines += ["", ".. container:: ah-gallery", ""]
    for stem, title, thumb in entries:
        number = stem.split("_", 1)[0]
        lines += ["   .. container:: ah-card", ""]
        if thumb:
            lines += [f"      .. image:: {thumb}", f"         :alt: {title}",
                      f"         :target: {stem}.html", ""]
        else:
            lines += ["      .. container:: ah-card-nothumb", "", "         (no figure)", ""]
        lines += ["      .. container:: ah-card-title", "",
                  f"         :doc:`{number} · {title} <{stem}>`", ""]
    (dest / "index.rst").write_text("\n".join(lines) + "\n", encoding="utf-8")


def _fresh_api_stubs() -> None:
    """Remove the autosummary stubs of an earlier build: the names may have
    changed since (autosummary writes them again, from ``docs/api/*.rst``)."""
    shutil.rmtree(HERE / "api" / "generated", ignore_errors=True)


def _check_site(app, exc) -> None:
    r"""Fail the build when a page shows raw math or loads anything from a CDN.

    The rules are those of ``docs/check_rendered.py`` (:func:`static_problems`): outside
    code, scripts and math containers no ``$``, ``\(``, ``\[`` or TeX command may
    remain, no formula may carry two ``\tag``, and no page may load a script or style
    sheet (MathJax above all) from a content delivery network."""
    if exc is not None or app.builder.format != "html":
        return
    from sphinx.errors import SphinxError

    sys.path.insert(0, str(HERE))
    try:
        from check_rendered import static_problems
    finally:
        sys.path.remove(str(HERE))
    found = static_problems(app.outdir)
    if found:
        shown = "\n  ".join(str(f) for f in found[:60])
        more = f"\n  ... and {len(found) - 60} more" if len(found) > 60 else ""
        npages = len({f.page for f in found})
        raise SphinxError(f"{len(found)} findings on {npages} pages: raw math, two \\tag in a "
                          f"formula or a CDN (docs/check_rendered.py):\n  {shown}{more}")


def _short_nav_labels(app, pagename, templatename, context, doctree) -> None:
    """Put :data:`NAV_LABELS` in the top bar the pydata theme generates."""
    import html

    make = context.get("generate_header_nav_html")
    if make is None or getattr(make, "_short_labels", False):
        return

    def short(*args, **kwargs):
        out = str(make(*args, **kwargs))
        for title, label in NAV_LABELS.items():
            for text in {title, html.escape(title)}:
                out = re.sub(r'(<a class="nav-link[^"]*"[^>]*?)>\s*' + re.escape(text) + r"\s*</a>",
                             lambda m, t=text, lab=label: f'{m.group(1)} title="{t}">{lab}</a>',
                             out)
        return out

    short._short_labels = True  # type: ignore[attr-defined]
    context["generate_header_nav_html"] = short


def setup(app):
    # sphinx-mathjax-offline only sets mathjax_path and copies MathJax at the end of the
    # build; it does not say so, and a parallel build (-j) would warn, i.e. fail with -W
    offline = app.extensions.get("sphinx-mathjax-offline")
    if offline is not None:
        offline.parallel_read_safe = offline.parallel_write_safe = True
    # after the pydata theme has put its navigation functions in the context
    app.connect("html-page-context", _short_nav_labels, priority=900)
    # after sphinx-mathjax-offline has copied MathJax (priority 500)
    app.connect("build-finished", _check_site, priority=900)
    # before autosummary's own handler (priority 500) writes the stubs
    app.connect("builder-inited", lambda app: _fresh_api_stubs(), priority=100)
    app.connect("builder-inited", lambda app: _prepare_notebooks())
    return {"parallel_read_safe": True}
