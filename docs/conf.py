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
sys.path.insert(0, str(HERE / "_ext"))

from toolbox_lists import expand  # noqa: E402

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
    # the lists of names generated from the modules (the plant library, the gallery's
    # tasks): docs/_ext/toolbox_lists.py
    "toolbox_lists",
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
# Methods and properties of classes included; not data (constants, documented by a '#:'
# comment).
numpydoc_validation_checks = {"GL08", "PR01", "PR02", "PR03", "PR04", "PR07", "PR10", "RT01",
                              "RT03", "SA01", "EX01"}
numpydoc_validation_exclude = {
    r"\.[A-Z][A-Z0-9_]*$",                      # data: SCENARIOS, RIGOR, C_FLAGS, ...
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
    # included), none hidden in a "More" menu, and in one row from 1280 px up: the
    # links start right after the project's name (not at the article's left edge),
    # search is an icon (Ctrl+K still opens it), and _static/adaptive_hinf.css sets
    # the links' size and spacing (docs/check_rendered.py measures the rows)
    "header_links_before_dropdown": 12,
    "navbar_align": "left",
    "navbar_persistent": ["search-button"],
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

#: TeX in a notebook's title or summary, for the gallery and the tab: plain text (see _plain)
_TEX_PLAIN = {
    r"\alpha": "α", r"\beta": "β", r"\gamma": "γ", r"\delta": "δ", r"\sigma": "σ",
    r"\rho": "ρ", r"\theta": "θ", r"\phi": "φ", r"\eta": "η", r"\lambda": "λ",
    r"\Lambda": "Λ", r"\omega": "ω", r"\mu": "μ", r"\pi": "π", r"\Omega": "Ω",
    r"\infty": "∞", r"\le": "≤", r"\ge": "≥", r"\cdot": "·", r"\in": "∈", r"\to": "→",
}
#: TeX that only shapes a formula: dropped from the plain text (``\mathrm{d}t`` is ``dt``)
_TEX_DROP = re.compile(r"\\(?:mathrm|mathbf|mathcal|text|operatorname|left|right|big|Big|"
                       r"bigg|Bigg|tfrac|dfrac|dot|ddot|hat|tilde|bar|vec)(?![A-Za-z])|[{}]")
#: abbreviations a sentence does not end at (``Sect. 4.1``, ``Figs. 3-5``)
_ABBREVIATIONS = ("Sect", "Sects", "Fig", "Figs", "Eq", "Eqs", "Ref", "Refs", "Thm", "No",
                  "e.g", "i.e", "cf", "vs", "resp", "approx")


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


def _plain_markdown(text: str) -> str:
    r"""Markdown prose as plain text: a display formula becomes its ``\tag`` (or goes),
    inline math its plain form (:func:`_plain` and :data:`_TEX_DROP`), emphasis, code
    marks and links their text."""
    def display(m):
        tag = re.search(r"\\tag\{([^}]*)\}", m.group(0))
        return f" ({tag.group(1)})" if tag else " "

    def inline(m):
        tex = re.sub(r"\\[,;:! ]|\\q?quad(?![A-Za-z])", " ", m.group(1).replace(r"\|", "‖"))
        plain = _TEX_DROP.sub("", _plain(tex))
        return re.sub(r"[_^](?=[^\x00-\x7f])", "", plain)     # H_∞ is H∞

    text = re.sub(r"\$\$.*?\$\$", display, text, flags=re.S)
    text = re.sub(r"\\begin\{(\w+\*?)\}.*?\\end\{\1\}", display, text, flags=re.S)
    text = re.sub(r"(?<!\\)\$(.+?)(?<!\\)\$", inline, text, flags=re.S)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)           # [text](url)
    text = re.sub(r"\*+|`+", "", text)
    text = " ".join(text.split())
    return re.sub(r" ([,.;:)])", r"\1", text)


def _summary(notebook: dict) -> str:
    """What a notebook shows, in a line for its gallery card: the first sentence of the
    prose under its title (two when the first is short), as plain text.  The prose stops
    at the first list or heading; a sentence that leads into a list ends with a full
    stop instead of its colon."""
    prose = None
    for cell in notebook.get("cells", []):
        if cell.get("cell_type") != "markdown":
            continue
        lines = "".join(cell.get("source", [])).splitlines()
        if prose is None:
            if not any(line.startswith("# ") for line in lines):
                continue
            lines = lines[next(i for i, line in enumerate(lines) if line.startswith("# ")) + 1:]
            prose = []
        for line in lines:
            if re.match(r"\s*(?:[-*+]|\d+[.)])\s|#", line):
                break
            prose.append(line)
        else:
            if not " ".join(prose).strip():
                continue
        break
    if not prose:
        return ""
    text = _plain_markdown("\n".join(prose))
    abbreviation = "|".join(re.escape(a) for a in _ABBREVIATIONS)
    ends = [m.end() for m in re.finditer(r"[.!?:](?=\s+[A-Z(\"“‘]|\s*$)", text)
            if not re.search(rf"(?:^|[\s(])(?:{abbreviation})$", text[:m.start()])]
    if not ends:
        return text
    cut = ends[0] if ends[0] >= 60 or len(ends) == 1 else ends[1]
    line = text[:cut].strip()
    return line[:-1] + "." if line.endswith(":") else line


#: the MIME type of a live Jupyter widget (a progress bar, a slider) in a stored output
_WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def _without_widgets(notebook: dict) -> dict:
    """The notebook without its live widgets' outputs and state: on a static page a
    widget cannot run (its script would come from a CDN, which the build refuses), and
    its text fallback is the widget's first frame (a progress bar at 0 %)."""
    notebook.get("metadata", {}).pop("widgets", None)
    for cell in notebook.get("cells", []):
        if "outputs" in cell:
            cell["outputs"] = [out for out in cell["outputs"]
                               if _WIDGET_VIEW not in out.get("data", {})]
    return notebook


def _prepare_notebooks() -> None:
    """Copy ``notebooks/*.ipynb`` into ``docs/examples/`` and write the gallery page:
    a card for each, with a thumbnail (the last figure the notebook stored), its title
    and a line saying what it shows (:func:`_summary`)."""
    src = ROOT / "notebooks"
    dest = HERE / "examples"
    if dest.exists():
        shutil.rmtree(dest)
    (dest / "thumbnails").mkdir(parents=True)
    entries = []
    for path in sorted(src.glob("*.ipynb")):
        notebook = json.loads(path.read_text(encoding="utf-8"))
        (dest / path.name).write_text(json.dumps(_without_widgets(notebook), indent=1,
                                                 ensure_ascii=False) + "\n", encoding="utf-8")
        png = _last_png(notebook)
        thumb = None
        if png is not None:
            thumb = f"thumbnails/{path.stem}.png"
            (dest / thumb).write_bytes(png)
        entries.append((path.stem, _title(notebook, path.stem), _summary(notebook), thumb))
    lines = ["Example notebooks", "=================", "",
             "Each notebook is executed by the test suite; the pages below show the",
             "outputs stored with it.  The source of each is in ``notebooks/``.", "",
             ".. toctree::", "   :hidden:", ""]
    lines += [f"   {stem}" for stem, *_ in entries]
    lines += ["", ".. container:: ah-gallery", ""]
    for stem, title, summary, thumb in entries:
        number = stem.split("_", 1)[0]
        lines += ["   .. container:: ah-card", ""]
        if thumb:
            lines += [f"      .. image:: {thumb}", f"         :alt: {title}",
                      f"         :target: {stem}.html", ""]
        else:
            lines += ["      .. container:: ah-card-nothumb", "", "         (no figure)", ""]
        lines += ["      .. container:: ah-card-title", "",
                  f"         :doc:`{number} · {title} <{stem}>`", ""]
        if summary:
            lines += ["      .. container:: ah-card-text", "",
                      "         " + re.sub(r"([\\`*_|])", r"\\\1", summary), ""]
    (dest / "index.rst").write_text("\n".join(lines) + "\n", encoding="utf-8")


def _api_pages(index: Path) -> list[tuple[str, str, str | None, list[tuple[str, list[str]]]]]:
    """The pages of the API reference's toctree (``docs/api/index.rst``), each as
    (document, title, module it documents, its autosummary tables), a table as (the
    current module, the names it lists); the tables a page generates
    (``.. toolbox-names::``) included."""
    text = index.read_text(encoding="utf-8")
    block = text[text.index(".. toctree::"):].splitlines()[1:]
    docs = []
    for line in block:
        if line.strip() and not line.startswith(" "):
            break
        if line.strip() and not line.strip().startswith(":") and not line.strip().startswith("/"):
            docs.append(line.strip())      # (an entry "/page" is a page outside the API's)
    result = []
    for doc in docs:
        lines = expand((index.parent / f"{doc}.rst").read_text(encoding="utf-8")).splitlines()
        title = next(a.strip() for a, b in zip(lines, lines[1:], strict=False)
                     if a.strip() and re.fullmatch(r"=+", b.strip()))
        automodule = current = None
        tables: list[tuple[str, list[str]]] = []
        for i, line in enumerate(lines):
            if m := re.match(r"\.\. (auto)?(?:current)?module:: (\S+)", line):
                current = m.group(2)
                if m.group(1) and automodule is None:
                    automodule = current
            if line.startswith(".. autosummary::"):
                names = []
                for entry in lines[i + 1:]:
                    if entry.strip() and not entry.startswith(" "):
                        break
                    if entry.strip() and not entry.strip().startswith(":"):
                        names.append(entry.strip())
                tables.append((current, names))
        result.append((doc, title, automodule, tables))
    return result


def _api_names_directive():
    """The ``api-names`` directive of ``docs/api/index.rst``: for each page of that
    document's toctree, a link to it, the first line of its module's docstring and a
    table of every name the page documents with the first line of its docstring (an
    autosummary table without stubs: the pages themselves generate those).  The names
    are the ones the pages list, read from them (each name is written once), in the
    same current module (so that the summaries' references resolve as they do there),
    and shown as they are reached from the package (``design.hurwitz_gain``)."""
    import importlib
    import inspect

    from docutils import nodes
    from sphinx import addnodes
    from sphinx.util.docutils import SphinxDirective

    class ApiNames(SphinxDirective):
        has_content = False

        def run(self):
            index = Path(self.env.doc2path(self.env.docname))
            out = []
            for doc, title, module, tables in _api_pages(index):
                self.env.note_dependency(str(index.parent / f"{doc}.rst"))
                out += [f".. rubric:: :doc:`{title} <{doc}>`", "   :class: ah-api-module", ""]
                if module:
                    first = (inspect.getdoc(importlib.import_module(module)) or "").split("\n\n")[0]
                    if first:
                        out += [" ".join(first.split()), ""]
                for current, names in tables:
                    out += [f".. currentmodule:: {current}", "", ".. autosummary::",
                            "   :nosignatures:", ""] + [f"   {name}" for name in names] + [""]
            result = self.parse_text_to_nodes("\n".join(out))
            for tree in result:
                for row in tree.findall(nodes.row):
                    for xref in row.children[0].findall(addnodes.pending_xref):
                        shown = xref["reftarget"].removeprefix("adaptive_hinf.")
                        for literal in xref.findall(nodes.literal):
                            del literal[:]
                            literal += nodes.Text(shown)
            return result

    return ApiNames


def _data_comment(app, what, name, obj, options, lines) -> None:
    """The ``#:`` comment of a constant listed where it is imported (``ah.FAMILIES``,
    documented in ``adaptive_hinf/models.py``): autodoc reads comments in the module it
    is given only, so the page and the summary of such a name were empty.  Looked up in
    the submodule that holds the same object."""
    if what != "data" or not name.startswith("adaptive_hinf."):
        return
    import importlib
    import pkgutil

    from sphinx.errors import PycodeError
    from sphinx.pycode import ModuleAnalyzer

    parent, short = name.rsplit(".", 1)
    try:
        if ModuleAnalyzer.for_module(parent).find_attr_docs().get(("", short)):
            return                          # autodoc found it where it is listed
    except PycodeError:                     # not a module (a class attribute): leave it
        return
    for info in pkgutil.iter_modules(adaptive_hinf.__path__, "adaptive_hinf."):
        module = importlib.import_module(info.name)
        if getattr(module, short, None) is obj:
            comment = ModuleAnalyzer.for_module(info.name).find_attr_docs().get(("", short))
            if comment:
                lines[:] = list(comment)
                return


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
    app.add_directive("api-names", _api_names_directive())
    # before numpydoc (priority 500) reads the docstring
    app.connect("autodoc-process-docstring", _data_comment, priority=400)
    # after the pydata theme has put its navigation functions in the context
    app.connect("html-page-context", _short_nav_labels, priority=900)
    # after sphinx-mathjax-offline has copied MathJax (priority 500)
    app.connect("build-finished", _check_site, priority=900)
    # before autosummary's own handler (priority 500) writes the stubs
    app.connect("builder-inited", lambda app: _fresh_api_stubs(), priority=100)
    app.connect("builder-inited", lambda app: _prepare_notebooks())
    return {"parallel_read_safe": True}
