"""Checks of the built documentation site: is every formula typeset, offline?

Two checks, both on a built HTML site (``python -m sphinx -b html docs DIR``):

``static_problems(site)``
    Reads every ``*.html`` page as text (no browser).  Outside ``<code>``, ``<pre>``,
    ``<script>``, ``<style>`` and the math containers Sphinx writes (``class="math"``),
    the text of a page must not hold a raw math delimiter: ``$$``, a ``$`` that is not
    a price (``$`` followed by a digit), ``\\(``, ``\\)``, ``\\[``, ``\\]``, or a TeX
    command such as ``\\rho`` or ``\\frac``.  That is what a formula the Markdown parser
    did not recognise leaves behind (and, in titles, what a heading with math leaves in
    the sidebar and the browser tab).  The ``alt`` and ``title`` attributes are read
    too.  Inside the math containers, a formula with two ``\\tag`` and no environment
    that has rows is a MathJax error ("Multiple \\tag").  Every page is also searched
    for a MathJax script, or any script or style sheet, loaded from a CDN.
    ``docs/conf.py`` runs it at the end of every build and fails the build on a finding.

``browser_problems(site, pages)``
    Loads each page in headless Chromium (served on loopback by ``http.server``),
    lets MathJax run (``--virtual-time-budget``) and reads the DOM it leaves:
    MathJax error nodes (``mjx-merror``, ``data-mjx-error``), formulas left untypeset
    (a ``class="math"`` element with no ``mjx-container``) and raw TeX in the text
    outside scripts and code.

From the command line::

    python docs/check_rendered.py SITE_DIR             # both checks, every page
    python docs/check_rendered.py --build SITE_DIR     # build the site first
    python docs/check_rendered.py SITE_DIR theory.html examples/01_cart_pendulum.html
    python docs/check_rendered.py --mathjax-pages SITE_DIR   # browser: pages with math

Every page takes a few seconds in Chromium (two at a time: ``--workers``); the whole
site (some 270 pages) takes five to ten minutes on two cores.

It prints one line per finding and exits with status 1 when there is one.
"""

from __future__ import annotations

import argparse
import functools
import html
import http.server
import os
import re
import shutil
import subprocess
import sys
import threading
from collections.abc import Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from html.parser import HTMLParser
from pathlib import Path

__all__ = ["Finding", "browser_problems", "chromium", "served", "static_problems"]

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "param",
        "source", "track", "wbr"}
#: elements whose text is not prose: code, scripts, and what MathJax (or its source) owns
SKIP_TAGS = {"code", "pre", "script", "style", "textarea", "kbd", "samp", "svg", "math",
             "mjx-container", "mjx-assistive-mml"}
#: classes of elements whose text is a formula or code
SKIP_CLASSES = {"math", "highlight", "MathJax", "MathJax_Preview", "sig", "sig-object"}

#: TeX commands that mean a formula was left untypeset when they show in prose
TEX_COMMANDS = (
    "frac|tfrac|dfrac|sqrt|sum|int|oint|prod|lim|infty|partial|nabla|cdot|cdots|ldots|dots|"
    "times|le|leq|ge|geq|ne|neq|approx|sim|equiv|in|notin|subset|cup|cap|to|mapsto|"
    "alpha|beta|gamma|Gamma|delta|Delta|epsilon|varepsilon|zeta|eta|theta|Theta|vartheta|"
    "iota|kappa|lambda|Lambda|mu|nu|xi|Xi|pi|Pi|rho|varrho|sigma|Sigma|tau|upsilon|phi|Phi|"
    "varphi|chi|psi|Psi|omega|Omega|hat|bar|tilde|dot|ddot|vec|mathbf|mathrm|mathcal|"
    "mathbb|operatorname|text|left|right|big|Big|begin|end|tag|label|quad|qquad|lvert|"
    "rvert|lVert|rVert|underbrace|overbrace|boldsymbol|max|min|sup|inf|exp|log|ln|sin|cos|"
    "tan|det|mathsf|pm|mp")
RAW_PATTERNS = [
    ("$$", re.compile(r"\$\$")),
    ("$ (not a price)", re.compile(r"\$(?![0-9])")),
    (r"\( or \)", re.compile(r"\\[()]")),
    (r"\[ or \]", re.compile(r"\\[\[\]]")),
    ("TeX command", re.compile(r"\\(?:" + TEX_COMMANDS + r")(?![A-Za-z])")),
]
#: a script, style sheet or font loaded from a content delivery network, or MathJax's own
CDN = re.compile(r"""(?:src|href)\s*=\s*["']?\s*((?:https?:)?//[^"'\s>]*"""
                 r"""(?:cdn|jsdelivr|unpkg|mathjax\.org|cloudflare|googleapis)[^"'\s>]*)""",
                 re.I)
MATHJAX_REMOTE = re.compile(r"""(?:src|href)\s*=\s*["']?\s*((?:https?:)?//[^"'\s>]*"""
                            r"""mathjax[^"'\s>]*)""", re.I)
TAG = re.compile(r"\\tag\b")
#: a page without any of these (as characters or character references) needs no parsing
MAYBE_MATH = re.compile(r"[$\\]|&#0*36;|&#x0*24;|&#0*92;|&#x0*5c;|&dollar;|&bsol;", re.I)


@dataclass(frozen=True)
class Finding:
    """One problem on one page: the page (relative to the site), what, and where."""

    page: str
    kind: str
    snippet: str

    def __str__(self) -> str:
        return f"{self.page}: {self.kind}: {self.snippet!r}"


class _Prose(HTMLParser):
    """The text of a page outside code, scripts and math, with the math apart."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.stack: list[tuple[str, bool, bool]] = []   # (tag, skipped, is a math container)
        self.skip = 0
        self.math_depth = 0
        self.text: list[str] = []          # prose, one entry per text node
        self.attrs: list[str] = []         # alt / title attributes
        self.maths: list[str] = []         # the source of each math container
        self._math: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for name in ("alt", "title", "aria-label"):
            if a.get(name) and not self.skip:
                self.attrs.append(a[name])
        if tag in VOID:
            return
        classes = set((a.get("class") or "").split())
        is_math = "math" in classes and tag in {"span", "div"}
        skipped = tag in SKIP_TAGS or bool(classes & SKIP_CLASSES)
        if is_math and self.math_depth == 0:
            self._math = []
        self.stack.append((tag, skipped, is_math))
        self.skip += skipped
        self.math_depth += is_math

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.handle_endtag(tag)

    def handle_endtag(self, tag):
        if tag in VOID or not any(t == tag for t, _, _ in self.stack):
            return
        while self.stack:
            t, skipped, is_math = self.stack.pop()
            self.skip -= skipped
            self.math_depth -= is_math
            if is_math and self.math_depth == 0 and self._math is not None:
                self.maths.append("".join(self._math))
                self._math = None
            if t == tag:
                break

    def handle_data(self, data):
        if self._math is not None:
            self._math.append(data)
        if not self.skip:
            self.text.append(data)


def _snippet(text: str, start: int, end: int, width: int = 40) -> str:
    lo, hi = max(0, start - width), min(len(text), end + width)
    return " ".join(text[lo:hi].split())


def raw_math_in_text(texts: Iterable[str]) -> Iterator[tuple[str, str]]:
    """(kinds, snippet) for each text holding raw math delimiters or TeX commands: one
    entry per text, the snippet around the first of them."""
    seen = set()
    for text in texts:
        hits = [(m.start(), m.end(), kind) for kind, pattern in RAW_PATTERNS
                if (m := pattern.search(text))]
        if hits:
            start, end, _ = min(hits)
            entry = (", ".join(kind for _, _, kind in hits), _snippet(text, start, end))
            if entry not in seen:
                seen.add(entry)
                yield entry


def page_problems(page: str, source: str) -> list[Finding]:
    """The static findings on one page, from its HTML source."""
    found = []
    parser = _Prose()
    if MAYBE_MATH.search(source):      # most pages hold no $ and no backslash at all
        parser.feed(source)
        parser.close()
    for kind, snippet in raw_math_in_text(parser.text):
        found.append(Finding(page, f"raw math in the text ({kind})", snippet))
    for kind, snippet in raw_math_in_text(parser.attrs):
        found.append(Finding(page, f"raw math in an alt/title attribute ({kind})", snippet))
    for formula in parser.maths:
        if len(TAG.findall(formula)) > 1 and r"\begin" not in formula:
            found.append(Finding(page, r"two \tag in one formula (MathJax: Multiple \tag)",
                                 " ".join(formula.split())[:120]))
    for m in CDN.finditer(source):
        found.append(Finding(page, "loads from a CDN", m.group(1)))
    for m in MATHJAX_REMOTE.finditer(source):
        if not CDN.match(source, m.start()):
            found.append(Finding(page, "loads MathJax from the network", m.group(1)))
    return found


def pages(site: Path) -> list[str]:
    """Every HTML page of a built site, relative to it, sorted."""
    return sorted(p.relative_to(site).as_posix() for p in Path(site).rglob("*.html")
                  if "_static" not in p.relative_to(site).parts)


def static_problems(site: Path | str, only: Iterable[str] | None = None) -> list[Finding]:
    """The static check (see the module docstring) on every page of a built site."""
    site = Path(site)
    found = []
    for page in (list(only) if only is not None else pages(site)):
        found += page_problems(page, (site / page).read_text(encoding="utf-8"))
    return found


# --- the browser check ---------------------------------------------------------------

def chromium() -> str | None:
    """The Chromium executable on PATH, if there is one."""
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@contextmanager
def served(site: Path | str) -> Iterator[str]:
    """Serve a built site on 127.0.0.1 (a free port) while the block runs; yields its URL."""
    handler = functools.partial(_Quiet, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


def dump_dom(url: str, *, budget_ms: int = 15000, timeout: float = 120.0,
             browser: str | None = None) -> str:
    """The DOM of a page after its scripts ran, from headless Chromium."""
    exe = browser or chromium()
    if exe is None:
        raise FileNotFoundError("chromium is not on PATH")
    with _profile() as profile:
        proc = subprocess.run(
            [exe, "--headless", "--disable-gpu", "--no-sandbox", "--disable-dev-shm-usage",
             "--no-first-run", "--no-default-browser-check", "--disable-extensions",
             "--disable-background-networking", "--disable-sync", "--mute-audio",
             f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}",
             "--run-all-compositor-stages-before-draw", "--dump-dom", url],
            capture_output=True, text=True, timeout=timeout, check=False)
    if proc.returncode != 0 or "<html" not in proc.stdout.lower():
        raise RuntimeError(f"chromium failed on {url} (status {proc.returncode}): "
                           f"{proc.stderr.strip()[-500:]}")
    return proc.stdout


@contextmanager
def _profile() -> Iterator[str]:
    import tempfile

    path = tempfile.mkdtemp(prefix="check-rendered-")
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


class _Dom(_Prose):
    """What MathJax left: error nodes, math containers without output, prose."""

    def __init__(self) -> None:
        super().__init__()
        self.errors: list[str] = []
        self.untypeset: list[str] = []
        # per open math container: [depth, typeset?, its text, error seen?]
        self._open: list[list] = []
        self.mathjax_seen = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "mjx-merror" or "data-mjx-error" in a:
            # one finding per formula (the error node and its attribute count once)
            if not (self._open and self._open[-1][3]):
                self.errors.append(a.get("data-mjx-error") or tag)
            if self._open:
                self._open[-1][3] = True
        if tag == "mjx-container":
            self.mathjax_seen = True
            if self._open:
                self._open[-1][1] = True
        classes = set((a.get("class") or "").split())
        if tag not in VOID and "math" in classes and tag in {"span", "div"}:
            self._open.append([len(self.stack), False, [], False])
        super().handle_starttag(tag, attrs)

    def handle_endtag(self, tag):
        super().handle_endtag(tag)
        while self._open and self._open[-1][0] >= len(self.stack):
            _, typeset, text, _ = self._open.pop()
            if not typeset:
                self.untypeset.append(" ".join("".join(text).split())[:120])

    def handle_data(self, data):
        for entry in self._open:
            entry[2].append(data)
        super().handle_data(data)


def dom_problems(page: str, dom: str) -> list[Finding]:
    """The findings on one page's DOM after MathJax ran."""
    parser = _Dom()
    parser.feed(dom)
    parser.close()
    found = [Finding(page, "MathJax error", e) for e in parser.errors]
    found += [Finding(page, "formula not typeset", s) for s in parser.untypeset]
    for kind, snippet in raw_math_in_text(parser.text):
        found.append(Finding(page, f"raw TeX in the rendered text ({kind})", snippet))
    return found


def browser_problems(site: Path | str, only: Iterable[str] | None = None, *, workers: int = 2,
                     budget_ms: int = 15000, progress: bool = False) -> list[Finding]:
    """The browser check (see the module docstring) on the pages of a built site."""
    site = Path(site)
    todo = list(only) if only is not None else pages(site)
    found: list[Finding] = []
    with served(site) as base:
        def one(page: str) -> list[Finding]:
            try:
                return dom_problems(page, dump_dom(base + page, budget_ms=budget_ms))
            except (RuntimeError, subprocess.TimeoutExpired) as exc:
                return [Finding(page, "chromium failed", str(exc)[:300])]

        with ThreadPoolExecutor(max_workers=workers) as pool:
            for i, result in enumerate(pool.map(one, todo), 1):
                found += result
                if progress and i % 20 == 0:
                    print(f"  {i}/{len(todo)} pages", file=sys.stderr)
    return found


def build(site: Path | str) -> None:
    """Build the site as CI does (warnings are errors; the static check runs in it)."""
    docs = Path(__file__).resolve().parent
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(docs.parent),
                                                      env.get("PYTHONPATH")]))
    subprocess.run([sys.executable, "-m", "sphinx", "-W", "-n", "-q", "-b", "html",
                    str(docs), str(site)], check=True, env=env)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("site", type=Path, help="the built HTML site (the build's output)")
    parser.add_argument("pages", nargs="*", help="pages to load (default: every page)")
    parser.add_argument("--build", action="store_true", help="build the site into SITE first")
    parser.add_argument("--static-only", action="store_true", help="skip the browser check")
    parser.add_argument("--mathjax-pages", action="store_true",
                        help="load only the pages that load MathJax (a quick run; the "
                             "static check still reads every page)")
    parser.add_argument("--workers", type=int, default=2, help="Chromium processes at once")
    parser.add_argument("--budget", type=int, default=15000,
                        help="virtual milliseconds each page's scripts get (MathJax)")
    args = parser.parse_args(argv)
    if args.build:
        build(args.site)
    only = args.pages or None
    found = static_problems(args.site, only)
    n = len(only) if only else len(pages(args.site))
    print(f"static check: {n} pages, {len(found)} findings")
    if args.mathjax_pages:
        only = [p for p in (only or pages(args.site))
                if "mathjax" in (args.site / p).read_text(encoding="utf-8").lower()]
        n = len(only)
    if not args.static_only:
        if chromium() is None:
            print("browser check skipped: chromium is not on PATH")
        else:
            browser = browser_problems(args.site, only, workers=args.workers,
                                       budget_ms=args.budget, progress=True)
            bad = len({f.page for f in browser})
            print(f"browser check: {n} pages, {len(browser)} findings on {bad} pages")
            found += browser
    for f in found:
        print(html.unescape(str(f)))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
