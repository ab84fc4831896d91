"""The documentation site's navigation, and its pages read in a browser.

* Two clicks: from the landing page, following the links a reader sees, two clicks at
  most reach every page of the API reference, every notebook, the theory and the quick
  start (one click for those two).  A static walk over the built HTML (no browser,
  under a second); a link folded away in a collapsed ``<details>`` (the sidebar's
  sub-lists) is not one click, and the walk does not go through the general index or
  the search page (an alphabetical list of every name is not a route a reader takes).
* The API reference's index lists every public name, with its summary.
* The general index is linked from the top bar of every page, and its links land.
* In headless Chromium (``docs/check_rendered.py``): the rules of the layout check on
  a page written for the purpose, and on a few pages of the site at a laptop's width
  (1280 px): nothing cut off, the top bar in one row; one page opened from disk
  (``file://``) has its formulas typeset with the MathJax shipped with the site.
  Skipped when ``chromium`` is not on PATH.

The site is the one ``tests/test_docs_math.py`` uses (built once per session, or named by
``ADAPTIVE_HINF_DOCS_SITE``).
"""

from __future__ import annotations

import posixpath
import re
import runpy
import textwrap
from html.parser import HTMLParser
from pathlib import Path

import pytest
from test_docs_math import cr, site_for_tests

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"

#: pages the walk does not go through: alphabetical lists of everything, not routes
INDICES = {"genindex.html", "py-modindex.html", "search.html"}

#: pages loaded in the browser at 1280 px: the landing page, the gallery, the API
#: index (its widest table), an API page and the notebooks with the widest outputs
LAYOUT_PAGES = ["index.html", "examples/index.html", "api/index.html",
                "api/generated/adaptive_hinf.closed_loop.html",
                "examples/05_robustness.html", "examples/09_comparison.html"]

needs_chromium = pytest.mark.skipif(
    cr.chromium() is None,
    reason="chromium is not on PATH (apt-get install chromium): the pages are not "
           "loaded in a browser")


@pytest.fixture(scope="module")
def built_site(tmp_path_factory):
    return site_for_tests(tmp_path_factory)


# --- the walk ----------------------------------------------------------------------------

class _Links(HTMLParser):
    """The ``href`` of every link a reader sees without unfolding anything: not inside
    a closed ``<details>`` (its ``<summary>`` excepted), nor in an element with the
    ``hidden`` attribute."""

    VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta",
            "source", "track", "wbr"}

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.hrefs: list[str] = []
        self.stack: list[tuple[str, bool]] = []      # (tag, hides what it holds)

    def folded(self) -> bool:
        for i, (_, hides) in enumerate(self.stack):
            in_summary = i + 1 < len(self.stack) and self.stack[i + 1][0] == "summary"
            if hides and not in_summary:
                return True
        return False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "a" and a.get("href") and not self.folded():
            self.hrefs.append(a["href"])
        if tag not in self.VOID:
            hides = (tag == "details" and "open" not in a) or "hidden" in a
            self.stack.append((tag, hides))

    def handle_endtag(self, tag):
        if any(t == tag for t, _ in self.stack):
            while self.stack and self.stack.pop()[0] != tag:
                pass


def links(site: Path, page: str) -> set[str]:
    """The pages of the site that ``page`` links to, as a reader sees them."""
    parser = _Links()
    parser.feed((site / page).read_text(encoding="utf-8"))
    parser.close()
    found = set()
    for href in parser.hrefs:
        if re.match(r"[a-z][a-z0-9+.-]*:", href, re.I) or href.startswith(("#", "/")):
            continue                         # another site, mail, or this page
        path = href.split("#")[0].split("?")[0]
        if not path:
            continue
        target = posixpath.normpath(posixpath.join(posixpath.dirname(page), path))
        if target.endswith("/") or (site / target).is_dir():
            target = posixpath.join(target, "index.html")
        if target.endswith(".html") and (site / target).is_file():
            found.add(target)
    return found


def clicks(site: Path, start: str = "index.html", depth: int = 2) -> dict[str, int]:
    """Breadth first from ``start``: each page reached within ``depth`` clicks, with
    the fewest clicks it takes (the indices are reached but not gone through)."""
    seen = {start: 0}
    frontier = [start]
    for n in range(1, depth + 1):
        nxt = []
        for page in frontier:
            if page in INDICES:
                continue
            for target in sorted(links(site, page)):
                if target not in seen:
                    seen[target] = n
                    nxt.append(target)
        frontier = nxt
    return seen


def test_the_walk_counts_clicks_and_not_what_is_folded(tmp_path):
    """On a small site: a link in a closed <details> is not a click, one in its
    <summary> or in an open one is, and the general index is not gone through."""
    pages = {
        "index.html": """<header><a href="a.html">A</a> <a href="genindex.html">Index</a>
            </header><nav><details><summary><a href="d.html">D</a></summary>
            <ul><li><a href="b.html">B</a></li></ul></details>
            <details open><a href="c.html">C</a></details>
            <div hidden><a href="h.html">H</a></div>
            <a href="https://example.org/x.html">out</a> <a href="#top">here</a></nav>""",
        "a.html": '<a href="sub/e.html#part">E</a>',
        "sub/e.html": '<a href="../f.html">F</a>',
        "genindex.html": '<a href="g.html">G</a>',
        "b.html": "", "c.html": "", "d.html": "", "f.html": "", "g.html": "", "h.html": "",
    }
    for name, body in pages.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(f"<html><body>{body}</body></html>", encoding="utf-8")
    assert clicks(tmp_path) == {"index.html": 0, "a.html": 1, "genindex.html": 1,
                                "d.html": 1, "c.html": 1, "sub/e.html": 2}
    assert clicks(tmp_path, depth=3)["f.html"] == 3


def site_pages(site: Path) -> list[str]:
    return cr.pages(site)


def some(items: list[str], n: int = 12) -> str:
    """A list for a failure message: its first items, and how many there are."""
    more = f" ... ({len(items)} in all)" if len(items) > n else ""
    return ", ".join(items[:n]) + more


def test_two_clicks_from_the_landing_page(built_site):
    """The quick start and the theory in one click; every API page, every notebook
    and the two indices of the site's parts (examples, API) in at most two."""
    reached = clicks(built_site)
    everything = site_pages(built_site)
    api = [p for p in everything if p.startswith("api/generated/")]
    notebooks = [p for p in everything if p.startswith("examples/") and p.count("/") == 1]
    assert len(api) > 50 and len(notebooks) > 5
    one = ["getting_started.html", "theory.html", "examples/index.html", "api/index.html"]
    far = [p for p in one if reached.get(p, 3) > 1]
    far += [p for p in api + notebooks if reached.get(p, 3) > 2]
    assert not far, f"more than two clicks (one for the first four) from index.html: {some(far)}"


def test_the_api_index_lists_every_name_with_its_summary(built_site):
    """The API reference's index links every API page from its article, in a table
    row that gives the name's summary, and every module page: one click from the top
    bar's "API reference" to any name."""
    text = (built_site / "api" / "index.html").read_text(encoding="utf-8")
    article = text[text.index("<article"):text.index("</article>")]
    rows = re.findall(r"<tr[^>]*>(.*?)</tr>", article, re.S)
    summaries = {}
    for row in rows:
        cells = re.findall(r"<td[^>]*>(.*?)</td>", row, re.S)
        href = re.search(r'href="(generated/[^"#]+\.html)', cells[0]) if cells else None
        if href:
            summaries[href.group(1)] = re.sub(r"<[^>]+>", "", cells[-1]).strip()
    pages = sorted(p.removeprefix("api/") for p in site_pages(built_site)
                   if p.startswith("api/generated/"))
    missing = [p for p in pages if p not in summaries]
    assert not missing, f"API pages not in the index's tables: {some(missing)}"
    empty = [p for p in pages if not summaries[p]]
    assert not empty, f"names listed without a summary: {some(empty)}"
    modules = sorted(p.name for p in (DOCS / "api").glob("*.rst") if p.name != "index.rst")
    for module in modules:
        assert f'href="{module[:-4]}.html"' in article, f"no link to the page {module}"


def test_every_page_links_the_general_index_from_its_top_bar(built_site):
    no_link = []
    for page in site_pages(built_site):
        text = (built_site / page).read_text(encoding="utf-8")
        if "<header" not in text:
            continue
        header = text[text.index("<header"):text.index("</header>")]
        hrefs = re.findall(r'<a class="nav-link ah-genindex-link" href="([^"]*)"', header)
        if not hrefs:
            no_link.append(page)
            continue
        href = hrefs[0].split("#")[0]
        target = posixpath.normpath(posixpath.join(posixpath.dirname(page), href)) \
            if href else page                                 # the index itself
        if target != "genindex.html":
            no_link.append(page)
    assert not no_link, f"pages without the general index in their top bar: {some(no_link)}"


def test_the_general_index_lands_on_every_name(built_site):
    """Every link of the general index lands on a page and an anchor that exist, and
    every API page is among them."""
    text = (built_site / "genindex.html").read_text(encoding="utf-8")
    body = text[text.index("<article"):text.index("</article>")]
    targets = set(re.findall(r'href="([^"#]+\.html)#([^"]+)"', body))
    assert len(targets) > 100
    ids: dict[str, set[str]] = {}
    broken = []
    for page, anchor in sorted(targets):
        if page not in ids:
            source = (built_site / page).read_text(encoding="utf-8") \
                if (built_site / page).is_file() else ""
            ids[page] = set(re.findall(r'id="([^"]+)"', source))
        if anchor not in ids[page]:
            broken.append(f"{page}#{anchor}")
    assert not broken, f"general index links that land nowhere: {some(broken)}"
    linked = {page for page, _ in targets}
    api = [p for p in site_pages(built_site) if p.startswith("api/generated/")]
    absent = [p for p in api if p not in linked]
    assert not absent, f"API pages missing from the general index: {some(absent)}"


def test_the_gallery_line_is_the_notebooks_first_sentence():
    """The gallery card's line (docs/conf.py ``_summary``): the first sentence under the
    title, as plain text; a display formula gives its tag, a sentence does not end at
    "Sect.", a short first sentence takes the next along, a list ends the prose."""
    summary = runpy.run_path(str(DOCS / "conf.py"))["_summary"]
    source = textwrap.dedent(r"""
        # A title with $\rho$

        The plant of Sect. 4.1 obeys the law
        $$\dot x = f(x) + g(x)u, \tag{1}$$
        with **unknown** $\theta$ and `ah.plant`. Then more.
        """)
    notebook = {"cells": [{"cell_type": "code", "source": "x = 1"},
                          {"cell_type": "markdown", "source": source}]}
    assert summary(notebook) == ("The plant of Sect. 4.1 obeys the law (1) with unknown "
                                 "θ and ah.plant.")
    short = {"cells": [{"cell_type": "markdown", "source": [
        "# T\n", "\n", "It is short. The second sentence says what it shows:\n",
        "\n", "1. a list\n", "2. more\n"]}]}
    assert summary(short) == "It is short. The second sentence says what it shows."


# --- in a browser ------------------------------------------------------------------------

PROBE = """<!DOCTYPE html><html><head><style>
  body { margin: 0; font: 16px monospace; }
  .bd-header .navbar-header-items { display: flex; flex-wrap: wrap; width: 600px; }
  .bd-header li.nav-item { display: inline-block; width: 150px; height: 20px; }
  article.bd-article { width: 400px; }
  pre { margin: 0; }
</style></head><body>
<header class="bd-header"><div class="navbar-header-items"><ul>
  <li class="nav-item">one</li><li class="nav-item">two</li><li class="nav-item">three</li>
  <li class="nav-item">four</li><li class="nav-item">five</li></ul></div></header>
<article class="bd-article">
  <pre id="scrolls" style="overflow-x: auto">{line}</pre>
  <pre id="clips" style="overflow: hidden">{line}</pre>
  <div style="overflow: hidden; height: 10px"><p style="margin: 0">tall<br>text</p></div>
  <span style="position: absolute; left: -9999px; overflow: hidden; width: 1px">x</span>
  <div id="wide" style="width: 700px">a box wider than the column</div>
  <p>prose that wraps inside the column as it should, however long it is</p>
</article></body></html>"""


@needs_chromium
def test_the_layout_check_finds_what_is_cut_off(tmp_path):
    """A page written for the purpose: a code line clipped by its box, text clipped
    vertically, a box wider than the column, a top bar on two rows, found; a line that
    scrolls and prose that wraps, not."""
    page = tmp_path / "probe.html"
    page.write_text(PROBE.replace("{line}", "x = " + "1234567890 " * 12), encoding="utf-8")
    found = cr.browser_problems(tmp_path, ["probe.html"], workers=1, width=1000,
                                from_disk=True)
    kinds = sorted(f.kind for f in found)
    assert kinds == sorted([
        "cut off: content wider than its box, which clips it",
        "cut off: content taller than its box, which clips it",
        "reaches beyond the article column",
        "the top bar is on more than one row",
    ]), "\n".join(map(str, found))
    wide = next(f for f in found if f.kind == "cut off: content wider than its box, which clips it")
    assert "x = 1234567890" in wide.snippet
    assert "a box wider" in next(f.snippet for f in found if "beyond" in f.kind)


@needs_chromium
def test_pages_fit_a_laptop_window(built_site):
    """At 1280 px: nothing cut off or beyond the article column, the top bar in one
    row, every formula typeset and every font loaded, on a few representative pages."""
    found = cr.browser_problems(built_site, LAYOUT_PAGES, workers=2, width=1280)
    assert not found, "\n".join(map(str, found))


@needs_chromium
def test_formulas_render_when_the_site_is_opened_from_disk(built_site):
    """``file://`` (no server, no network): MathJax from ``_static`` typesets the theory
    page, and its fonts load."""
    found = cr.browser_problems(built_site, ["theory.html"], workers=1, from_disk=True)
    assert not found, "\n".join(map(str, found))
    with cr.Browser() as browser:
        browser.load((built_site / "theory.html").resolve().as_uri())
        typeset = browser.evaluate(
            "MathJax.startup.promise.then(() => document.querySelectorAll("
            "'mjx-container').length)")
    assert typeset > 20, "MathJax typeset no formula from disk"
