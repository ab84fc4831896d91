"""The documentation's formulas: typeset, offline, with no raw TeX left on a page.

``docs/check_rendered.py`` holds the two checks; ``docs/conf.py`` runs the static one at
the end of every build.  Here:

* the rules themselves, on small pages written for the purpose (no build, < 1 s);
* a stray ``$`` fails a Sphinx build that uses the hook of ``docs/conf.py`` (~2 s);
* the static check on the whole site, and the local MathJax it must load;
* the browser check (headless Chromium) on a few representative pages: the theory page,
  notebooks 01, 02 and 04 and an API page.  Skipped when ``chromium`` is not on PATH.

The site is built once per session.  When ``tests/test_docs.py`` ran first in the same
session (as in a plain ``pytest`` run: it sorts first) its build is reused; otherwise this
module builds the site itself (four to eight minutes on two cores).  The environment
variable ``ADAPTIVE_HINF_DOCS_SITE`` may name a site built beforehand instead.  The
browser check adds one to three seconds a page.
"""

from __future__ import annotations

import html
import json
import os
import re
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("sphinx", reason="the docs extra is not installed")
pytest.importorskip("myst_nb", reason="the docs extra is not installed")
from sphinx.cmd.build import build_main  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS))
import check_rendered as cr  # noqa: E402

sys.path.remove(str(DOCS))

#: the pages the browser check loads: the ones whose formulas broke, and an API page
BROWSER_PAGES = ["theory.html", "examples/01_cart_pendulum.html",
                 "examples/02_genesio_tesi.html", "examples/04_certificates.html",
                 "api/generated/adaptive_hinf.hinf_controller.html"]


def page(body: str, head: str = "") -> str:
    return f"<html><head><title>T</title>{head}</head><body>{body}</body></html>"


def kinds(source: str) -> list[str]:
    return [f.kind for f in cr.page_problems("p.html", source)]


# --- the rules -------------------------------------------------------------------------

@pytest.mark.parametrize("body", [
    "<p>A licence costs $5 and a second one $12.50.</p>",                 # prices
    r'<p>the law <span class="math notranslate nohighlight">\(\rho\)</span> holds</p>',
    r'<div class="math notranslate nohighlight">\[u = \frac{1}{2r}B^TPE \tag{8}\]</div>',
    r"<p>run <code class='docutils literal'><span class='pre'>$HOME/bin</span></code></p>",
    '<div class="highlight"><pre>$ python -m adaptive_hinf reproduce</pre></div>',
    r"<script>window.MathJax = {tex: {inlineMath: [['\\(', '\\)']]}}</script>",
    r'<div class="math">\[\begin{gather} a \tag{1}\\ b \tag{2}\end{gather}\]</div>',
    "<p>ρ = 0.3, ‖E‖, α̂ₐ, x₁²</p>",                                       # Unicode
    '<img src="a.png" alt="Theorem 1: inequality (6) for every choice of ρ and r">',
    '<script src="_static/mathjax/tex-chtml.js" defer></script>',
])
def test_the_static_check_leaves_code_math_prices_and_unicode_alone(body):
    assert cr.page_problems("p.html", page(body)) == []


@pytest.mark.parametrize(("body", "kind"), [
    ("<p>Hurwitz, the error obeys (4) $</p>", "$"),                      # a stray dollar
    (r"<p>$$|f(X,t)| \le L(X)$$</p>", "$$"),                              # display not parsed
    (r"<p>the bound <em>f</em> \le L + \phi^T\theta</p>", "TeX command"),  # letter soup
    (r"<p>a heading about \(\rho\)</p>", r"\("),
    (r"<p>\[ x \]</p>", r"\["),
    (r'<a href="x.html" title="the choice of $\rho$">x</a>', "attribute"),
    (r'<img src="t.png" alt="every choice of $\rho$ and $r$">', "attribute"),
    (r'<div class="math">\[u_r = x, \tag{8}\qquad u_a = y, \tag{9}\]</div>', r"two \tag"),
    ('<script defer src="https://cdn.jsdelivr.net/npm/mathjax@4/tex-mml-chtml.js"></script>',
     "CDN"),
    ('<script src="//cdnjs.cloudflare.com/ajax/libs/require.js/2.3.4/require.min.js">'
     "</script>", "CDN"),
])
def test_the_static_check_finds_raw_math_and_cdns(body, kind):
    found = kinds(page(body))
    assert any(kind in k for k in found), found


def test_raw_math_in_the_title_is_found():
    source = r"<html><head><title>Designing P for \(\rho\) — adaptive_hinf</title></head></html>"
    assert kinds(source)


def test_a_finding_names_the_page_and_shows_the_text():
    (f,) = cr.page_problems("examples/01.html", page("<p>the paper obtains (27): $$|f|</p>"))
    assert f.page == "examples/01.html" and "the paper obtains (27)" in f.snippet
    assert "examples/01.html" in str(f)


def test_the_browser_rules_on_a_dom_after_mathjax():
    typeset = ('<span class="math"><mjx-container class="MathJax" jax="CHTML">'
               "<mjx-math><mjx-mi>ρ</mjx-mi></mjx-math></mjx-container></span>")
    assert cr.dom_problems("p.html", page(f"<p>{typeset}</p>")) == []
    error = ('<span class="math"><mjx-container><mjx-merror data-mjx-error="Multiple \\tag">'
             "<mjx-mtext>Multiple \\tag</mjx-mtext></mjx-merror></mjx-container></span>")
    assert [f.kind for f in cr.dom_problems("p.html", page(error))] == ["MathJax error"]
    left = r'<span class="math notranslate nohighlight">\(\rho\)</span>'
    assert "formula not typeset" in [f.kind for f in cr.dom_problems("p.html", page(left))]
    soup = r"<p>\frac{1}{2r} and $$</p>"
    assert cr.dom_problems("p.html", page(soup))


# --- the build hook --------------------------------------------------------------------

def test_a_stray_dollar_fails_the_build(tmp_path):
    """The hook of docs/conf.py, in a one-page MyST project: the build stops and names
    the page and the text."""
    src = tmp_path / "src"
    src.mkdir()
    (src / "conf.py").write_text(textwrap.dedent(f"""\
        import runpy
        _docs = runpy.run_path({str(DOCS / "conf.py")!r})
        extensions = ["myst_parser", "sphinx.ext.mathjax", "sphinx-mathjax-offline"]
        myst_enable_extensions = ["dollarmath", "amsmath"]

        def setup(app):
            app.connect("build-finished", _docs["_check_site"], priority=900)
        """), encoding="utf-8")
    (src / "index.md").write_text(textwrap.dedent("""\
        # Test

        A formula $\\rho > 0$ that renders, and one that does not: the error obeys (4)
        $$\\dot E = A E$$ with a dollar left over $.
        """), encoding="utf-8")
    warnings = tmp_path / "warnings.txt"
    status = build_main(["-q", "-w", str(warnings), "-b", "html", str(src),
                         str(tmp_path / "out")])
    assert status != 0
    assert (tmp_path / "out" / "index.html").is_file()
    found = cr.static_problems(tmp_path / "out")
    assert [f.page for f in found] == ["index.html"], found
    assert "_static/mathjax/tex-chtml.js" in (tmp_path / "out" / "index.html").read_text(
        encoding="utf-8")


# --- the whole site --------------------------------------------------------------------

def site_for_tests(tmp_path_factory) -> Path:
    """The built site the tests read: $ADAPTIVE_HINF_DOCS_SITE, or one built earlier in
    this session (by tests/test_docs.py, or by the first module that needed one), or a
    fresh build.  tests/test_docs_navigation.py uses it too: one build per session."""
    given = os.environ.get("ADAPTIVE_HINF_DOCS_SITE")
    if given:
        return Path(given)
    for candidate in sorted(tmp_path_factory.getbasetemp().glob("html*")):
        if (candidate / "searchindex.js").is_file() and (candidate / "theory.html").is_file():
            return candidate
    out = tmp_path_factory.mktemp("html-math")
    status = build_main(["-W", "--keep-going", "-n", "-q", "-b", "html", str(DOCS), str(out)])
    assert status == 0, "sphinx-build -W -n reported warnings (see the captured output)"
    return out


@pytest.fixture(scope="module")
def built_site(tmp_path_factory):
    """The built site (:func:`site_for_tests`)."""
    return site_for_tests(tmp_path_factory)


def test_no_page_shows_raw_math_or_loads_from_a_cdn(built_site):
    found = cr.static_problems(built_site)
    assert not found, "\n".join(map(str, found))


def test_mathjax_is_shipped_with_the_site(built_site):
    assert (built_site / "_static" / "mathjax" / "tex-chtml.js").is_file()
    fonts = built_site / "_static" / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2"
    assert any(fonts.glob("*.woff")), "the MathJax fonts are missing"
    for name in ("theory.html", "examples/01_cart_pendulum.html"):
        text = (built_site / name).read_text(encoding="utf-8")
        assert "_static/mathjax/tex-chtml.js" in text, name
        assert "jsdelivr" not in text and "mathjax.org" not in text, name


def test_the_gallery_is_a_grid_of_cards(built_site):
    """A card per notebook: its thumbnail, its number and title, and one line of plain
    text taken from the notebook's own prose."""
    gallery = (built_site / "examples" / "index.html").read_text(encoding="utf-8")
    notebooks = sorted((ROOT / "notebooks").glob("*.ipynb"))
    assert 'class="ah-gallery' in gallery
    cards = gallery.split('class="ah-card docutils container"')[1:]
    assert len(cards) == len(notebooks)
    for nb, card in zip(notebooks, cards, strict=True):
        assert f"{nb.stem.split('_', 1)[0]} · " in card, nb.name
        assert f'src="../_images/{nb.stem}.png"' in card, f"{nb.name}: no thumbnail"
        m = re.search(r'class="ah-card-text docutils container">\s*<p>(.*?)</p>', card, re.S)
        assert m, f"{nb.name}: no line saying what it shows"
        line = html.unescape(re.sub(r"<[^>]+>", "", m.group(1))).strip()
        assert 20 <= len(line) <= 400 and line[-1] in ".!?", (nb.name, line)
        assert "$" not in line and "\\" not in line, (nb.name, line)
        # the notebook's words, not a description written elsewhere
        cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
        prose = " ".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
        prose = re.sub(r"[`*]", "", prose)          # the line drops code and emphasis marks
        words = re.findall(r"[A-Za-z]{4,}", line)[:6]
        assert words and all(w in prose for w in words), (nb.name, words)


def root_toctree() -> list[str]:
    """The pages of the root toctree (docs/index.md), in order."""
    text = (DOCS / "index.md").read_text(encoding="utf-8")
    block = text[text.index("```{toctree}") + len("```{toctree}"):]
    block = block[:block.index("```")]
    return [line.strip() for line in block.splitlines()
            if line.strip() and not line.strip().startswith(":")]


def test_examples_api_and_index_are_in_the_top_bar(built_site):
    """Every page of the root toctree is a link in the top bar (none in a "More" menu),
    and so is the general index."""
    text = (built_site / "getting_started.html").read_text(encoding="utf-8")
    header = text[text.index("<header"):text.index("</header>")]
    assert 'href="examples/index.html"' in header and 'href="api/index.html"' in header
    for doc in root_toctree():
        if doc != "getting_started":
            assert f'href="{doc}.html"' in header, doc
    assert "dropdown-menu" not in header.split("navbar-header-items__end")[0]
    assert 'href="genindex.html"' in header
    assert "adaptive_hinf.css" in text


@pytest.mark.skipif(cr.chromium() is None,
                    reason="chromium is not on PATH (apt-get install chromium): the pages "
                           "are not loaded in a browser")
def test_formulas_are_typeset_in_a_browser(built_site):
    """Headless Chromium, MathJax from the site itself: no error node, no formula left
    as TeX, no TeX in the text, every font loaded, and nothing cut off (the layout
    check), on the pages whose formulas broke before."""
    found = cr.browser_problems(built_site, BROWSER_PAGES, workers=2)
    assert not found, "\n".join(map(str, found))
