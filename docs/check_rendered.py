"""Checks of the built documentation site: is every formula typeset, offline, and
does everything fit its box?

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
    Loads each page in headless Chromium, driven over the DevTools protocol
    (:class:`Browser`), served on loopback by ``http.server`` or opened from disk
    (``file://``), in a window 1400 px wide unless told otherwise.  Once MathJax has
    typeset the page and its fonts and images have loaded (:data:`PAGE_SCRIPT`):

    * the DOM it leaves: MathJax error nodes (``mjx-merror``, ``data-mjx-error``),
      formulas left untypeset (a ``class="math"`` element with no ``mjx-container``),
      raw TeX in the text outside scripts and code; and any font (MathJax's above all)
      that failed to load;
    * the layout, in the article column: an element whose box clips its content
      (``overflow`` hidden or clip) while what is drawn inside (its descendants' boxes
      and text, not MathJax's hidden copy for screen readers) reaches past it: a code
      line, an output, a table, a formula or an image cut off instead of scrolling; an
      element reaching beyond the column's right edge that no box of its own scrolls or
      clips; a page that scrolls sideways; and a top bar on more than one row.

From the command line::

    python docs/check_rendered.py SITE_DIR             # both checks, every page
    python docs/check_rendered.py --build SITE_DIR     # build the site first
    python docs/check_rendered.py SITE_DIR theory.html examples/01_cart_pendulum.html
    python docs/check_rendered.py --mathjax-pages SITE_DIR   # browser: pages with math

    python docs/check_rendered.py --width 1280 SITE_DIR index.html   # a laptop's width
    python docs/check_rendered.py --from-disk SITE_DIR theory.html   # file:// URLs

A page takes one to three seconds in Chromium (two browsers at a time: ``--workers``);
the whole site (some 270 pages) takes a few minutes on two cores.

It prints one line per finding and exits with status 1 when there is one.
"""

from __future__ import annotations

import argparse
import functools
import html
import http.server
import json
import os
import re
import select
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse
from collections.abc import Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from html.parser import HTMLParser
from pathlib import Path

__all__ = ["Browser", "Finding", "browser_problems", "chromium", "served", "static_problems"]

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


#: Puts two inherited pipe ends on file descriptors 3 and 4, where Chromium's
#: ``--remote-debugging-pipe`` expects them, and runs Chromium (``argv[3:]``).
_AT_3_AND_4 = """
import os, sys
read, write = os.dup(int(sys.argv[1])), os.dup(int(sys.argv[2]))
os.dup2(read, 3)
os.dup2(write, 4)
for fd in {int(sys.argv[1]), int(sys.argv[2]), read, write} - {3, 4}:
    os.close(fd)
os.set_inheritable(3, True)
os.set_inheritable(4, True)
os.execv(sys.argv[3], sys.argv[3:])
"""


class Browser:
    """Headless Chromium driven over the DevTools protocol (``--remote-debugging-pipe``:
    JSON messages ended by a NUL byte, commands on file descriptor 3, answers on 4).

    One tab, ``width`` x ``height`` CSS pixels.  :meth:`load` opens a page and waits for
    its ``load`` event; :meth:`evaluate` runs a JavaScript expression in it (awaiting a
    promise) and returns its value.  Use it as a context manager.
    """

    def __init__(self, *, width: int = 1400, height: int = 900, executable: str | None = None,
                 timeout: float = 60.0) -> None:
        exe = executable or chromium()
        if exe is None:
            raise FileNotFoundError("chromium is not on PATH")
        self.timeout = timeout
        self._profile = tempfile.mkdtemp(prefix="check-rendered-")
        to_browser, self._out = os.pipe()
        self._in, from_browser = os.pipe()
        args = [exe, "--headless", "--disable-gpu", "--no-sandbox", "--disable-dev-shm-usage",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", "--disable-sync", "--mute-audio",
                "--hide-scrollbars", "--remote-debugging-pipe",
                f"--user-data-dir={self._profile}", "about:blank"]
        self._proc = subprocess.Popen(
            [sys.executable, "-c", _AT_3_AND_4, str(to_browser), str(from_browser), *args],
            pass_fds=(to_browser, from_browser), stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser)
        os.close(from_browser)
        self._buffer = b""
        self._id = 0
        self._events: list[dict] = []
        try:
            target = self._call("Target.createTarget", {"url": "about:blank"})["targetId"]
            self._session = self._call("Target.attachToTarget",
                                       {"targetId": target, "flatten": True})["sessionId"]
            self._call("Page.enable", session=True)
            self._call("Emulation.setDeviceMetricsOverride",
                       {"width": width, "height": height, "deviceScaleFactor": 1,
                        "mobile": False}, session=True)
        except BaseException:
            self.close()
            raise

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _receive(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._in], [], [], left)[0]:
                raise TimeoutError(f"chromium did not answer within {self.timeout:g} s")
            chunk = os.read(self._in, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the connection (crashed?)")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def _call(self, method: str, params: dict | None = None, *, session: bool = False,
              timeout: float | None = None) -> dict:
        self._id += 1
        message = {"id": self._id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = self._session
        os.write(self._out, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            answer = self._receive(deadline)
            if answer.get("id") == self._id:
                if "error" in answer:
                    raise RuntimeError(f"{method}: {answer['error'].get('message')}")
                return answer.get("result", {})
            self._events.append(answer)

    def load(self, url: str) -> None:
        """Open ``url`` and wait for its ``load`` event."""
        self._events.clear()
        result = self._call("Page.navigate", {"url": url}, session=True)
        if result.get("errorText"):
            raise RuntimeError(f"{url}: {result['errorText']}")
        deadline = time.monotonic() + self.timeout
        while True:
            while self._events:
                event = self._events.pop(0)
                if (event.get("method") == "Page.loadEventFired"
                        and event.get("sessionId") == self._session):
                    return
            self._events.append(self._receive(deadline))

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page (a promise is awaited)."""
        result = self._call("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                                 "returnByValue": True}, session=True)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise RuntimeError(f"JavaScript error: {text}")
        return result["result"].get("value")

    def close(self) -> None:
        """End the browser and remove its profile."""
        if self._proc.poll() is None:
            try:
                os.write(self._out, json.dumps({"id": 0, "method": "Browser.close"}).encode()
                         + b"\0")
            except OSError:
                pass
            try:
                self._proc.wait(10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        for fd in (self._out, self._in):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self._profile, ignore_errors=True)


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


#: Run in each page once it has loaded: waits for MathJax's first typesetting, the fonts
#: and the images, then returns the DOM (as ``--dump-dom`` would) and the layout findings
#: as [kind, where] pairs.  What it measures is described in the module docstring.
PAGE_SCRIPT = r"""
(async () => {
  const mj = window.MathJax;
  if (mj && mj.startup && mj.startup.promise) { try { await mj.startup.promise; } catch (e) {} }
  if (document.fonts) { try { await document.fonts.ready; } catch (e) {} }
  await Promise.all([...document.images].filter(i => !i.complete).map(i => new Promise(r => {
    i.addEventListener('load', r);
    i.addEventListener('error', r);
  })));
  await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));

  const out = [];
  const px = v => Math.round(v);
  const describe = el => {
    let s = el.tagName.toLowerCase();
    const cls = [...el.classList].filter(c => c !== 'docutils' && c !== 'notranslate').slice(0, 3);
    if (cls.length) s += '.' + cls.join('.');
    const text = (el.getAttribute('alt') || el.textContent || el.getAttribute('src') || '')
      .replace(/\s+/g, ' ').trim();
    return text ? `${s} "${text.slice(0, 60)}${text.length > 60 ? '…' : ''}"` : s;
  };
  const clips = v => v === 'hidden' || v === 'clip';
  // not drawn: MathJax's copy for screen readers, anything clipped away on purpose
  const undrawn = el => {
    if (el.tagName === 'MJX-ASSISTIVE-MML') return true;
    const s = getComputedStyle(el);
    return (s.clip && s.clip !== 'auto') || (s.clipPath && s.clipPath !== 'none');
  };
  // where the drawn content of an element reaches: its descendants' boxes and text
  const extent = el => {
    const e = {left: Infinity, top: Infinity, right: -Infinity, bottom: -Infinity};
    const walker = document.createTreeWalker(el, NodeFilter.SHOW_ELEMENT | NodeFilter.SHOW_TEXT, {
      acceptNode: n => n.nodeType === 1 && undrawn(n) ? NodeFilter.FILTER_REJECT
                                                      : NodeFilter.FILTER_ACCEPT});
    for (let n = walker.nextNode(); n; n = walker.nextNode()) {
      let r;
      if (n.nodeType === 3) {
        if (!n.textContent.trim()) continue;
        const range = document.createRange();
        range.selectNodeContents(n);
        r = range.getBoundingClientRect();
      } else {
        r = n.getBoundingClientRect();
      }
      if (r.width <= 0 || r.height <= 0) continue;
      e.left = Math.min(e.left, r.left); e.top = Math.min(e.top, r.top);
      e.right = Math.max(e.right, r.right); e.bottom = Math.max(e.bottom, r.bottom);
    }
    return e;
  };
  const article = document.querySelector('article.bd-article') ||
                  document.querySelector('[role=main]') || document.body;
  const edge = article.getBoundingClientRect().right;
  const reported = new Set();
  const contained = el => {   // inside a box that scrolls or clips sideways, or reported
    for (let a = el.parentElement; a && a !== article; a = a.parentElement) {
      if (reported.has(a) || getComputedStyle(a).overflowX !== 'visible') return true;
    }
    return false;
  };
  const all = [...article.querySelectorAll('*')];
  const skip = new Set();
  for (const el of all) {
    if (skip.has(el.parentElement) || undrawn(el)) { skip.add(el); continue; }
    const cs = getComputedStyle(el);
    if (cs.display === 'none' || cs.visibility === 'hidden' || cs.position === 'fixed') continue;
    const r = el.getBoundingClientRect();
    if (r.width <= 1 || r.height <= 1) continue;        // empty, or hidden for screen readers
    const wide = el.scrollWidth > el.clientWidth + 1 && clips(cs.overflowX);
    const tall = el.scrollHeight > el.clientHeight + 1 && clips(cs.overflowY);
    if (wide || tall) {
      // the padding box clips; compare what is drawn inside with it
      const box = {left: r.left + el.clientLeft, top: r.top + el.clientTop};
      box.right = box.left + el.clientWidth;
      box.bottom = box.top + el.clientHeight;
      const e = extent(el);
      const x = Math.max(0, box.left - e.left) + Math.max(0, e.right - box.right);
      const y = Math.max(0, box.top - e.top) + Math.max(0, e.bottom - box.bottom);
      if (wide && x > 1) {
        out.push(['cut off: content wider than its box, which clips it',
                  `${describe(el)}: ${px(x)} px of ${px(e.right - e.left)} px hidden`]);
        reported.add(el);
        continue;
      }
      if (tall && y > 1) {
        out.push(['cut off: content taller than its box, which clips it',
                  `${describe(el)}: ${px(y)} px of ${px(e.bottom - e.top)} px hidden`]);
        reported.add(el);
        continue;
      }
    }
    if (r.right > edge + 1 && !contained(el)) {
      out.push(['reaches beyond the article column',
                `${describe(el)}: its right edge at ${px(r.right)} px, ` +
                `the column's at ${px(edge)} px`]);
      reported.add(el);
    }
  }
  const root = document.documentElement;
  if (root.scrollWidth > root.clientWidth + 1) {
    out.push(['the page scrolls sideways',
              `${root.scrollWidth} px of content in a ${root.clientWidth} px window`]);
  }
  // the top bar, in the desktop layout (the theme folds it into a menu below 960 px)
  const bar = document.querySelector('.bd-header .navbar-header-items');
  if (bar && getComputedStyle(bar).display !== 'none') {
    const items = [...document.querySelectorAll(
      '.bd-header .navbar-header-items__start > .navbar-item, ' +
      '.bd-header .navbar-header-items li.nav-item, ' +
      '.bd-header .navbar-header-items__end > .navbar-item')]
      .filter(e => e.getBoundingClientRect().height > 0);
    const rows = [];
    for (const e of items) {
      const r = e.getBoundingClientRect(), mid = (r.top + r.bottom) / 2;
      const row = rows.find(w => Math.abs(w.mid - mid) < r.height / 2);
      if (row) row.items.push(e); else rows.push({mid, items: [e]});
    }
    if (rows.length > 1) {
      rows.sort((a, b) => a.mid - b.mid);
      const later = rows.slice(1).flatMap(w => w.items)
        .map(e => e.textContent.replace(/\s+/g, ' ').trim() || describe(e));
      out.push(['the top bar is on more than one row',
                `${rows.length} rows at ${root.clientWidth} px; ` +
                `below the first: ${later.join(', ')}`]);
    }
  }
  const fonts = document.fonts ? [...document.fonts].filter(f => f.status === 'error')
    .map(f => f.family) : [];
  return {dom: '<!DOCTYPE html>\n' + root.outerHTML, layout: out, fonts: [...new Set(fonts)]};
})()
"""


def load_problems(browser: Browser, page: str, url: str, *, layout: bool = True) -> list[Finding]:
    """The browser findings on one page: load ``url`` in ``browser`` and read what the
    page's scripts left (:func:`dom_problems`) and, with ``layout``, its layout."""
    try:
        browser.load(url)
        result = browser.evaluate(PAGE_SCRIPT)
    except (RuntimeError, TimeoutError) as exc:
        return [Finding(page, "chromium failed", str(exc)[:300])]
    found = dom_problems(page, result["dom"])
    found += [Finding(page, "a font failed to load", family) for family in result["fonts"]]
    if layout:
        found += [Finding(page, kind, where) for kind, where in result["layout"]]
    return found


def browser_problems(site: Path | str, only: Iterable[str] | None = None, *, workers: int = 2,
                     width: int = 1400, layout: bool = True, from_disk: bool = False,
                     timeout: float = 60.0, progress: bool = False) -> list[Finding]:
    """The browser check (see the module docstring) on the pages of a built site.

    The pages are served on loopback (:func:`served`), or with ``from_disk`` opened as
    ``file://`` URLs; ``workers`` browsers load them, each in a ``width`` px wide window.
    """
    site = Path(site).resolve()
    todo = list(only) if only is not None else pages(site)
    results: dict[str, list[Finding]] = {}
    pending = iter(todo)
    lock = threading.Lock()

    def worker(base: str) -> None:
        browser = Browser(width=width, timeout=timeout)
        try:
            while True:
                with lock:
                    page = next(pending, None)
                if page is None:
                    return
                found = load_problems(browser, page, base + urllib.parse.quote(page),
                                      layout=layout)
                results[page] = found
                if any(f.kind == "chromium failed" for f in found):
                    browser.close()                 # start afresh after a crash or a hang
                    browser = Browser(width=width, timeout=timeout)
                if progress and len(results) % 20 == 0:
                    print(f"  {len(results)}/{len(todo)} pages", file=sys.stderr)
        finally:
            browser.close()

    source = nullcontext(site.as_uri() + "/") if from_disk else served(site)
    with source as base, ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        for future in [pool.submit(worker, base) for _ in range(min(workers, len(todo)))]:
            future.result()
    return [f for page in todo for f in results.get(page, [])]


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
    parser.add_argument("--width", type=int, default=1400,
                        help="the browser window's width in CSS pixels (default 1400)")
    parser.add_argument("--from-disk", action="store_true",
                        help="open the pages as file:// URLs instead of serving them on loopback")
    parser.add_argument("--no-layout", action="store_true",
                        help="the MathJax checks only, not the layout")
    parser.add_argument("--timeout", type=float, default=60.0,
                        help="seconds a page may take to load and typeset")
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
            start = time.monotonic()
            browser = browser_problems(args.site, only, workers=args.workers, width=args.width,
                                       layout=not args.no_layout, from_disk=args.from_disk,
                                       timeout=args.timeout, progress=True)
            bad = len({f.page for f in browser})
            how = "from disk" if args.from_disk else "served on loopback"
            print(f"browser check ({how}, {args.width} px): {n} pages in "
                  f"{time.monotonic() - start:.0f} s, {len(browser)} findings on {bad} pages")
            found += browser
    for f in found:
        print(html.unescape(str(f)))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
