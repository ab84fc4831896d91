"""Legibility of the notebooks' figures: the size of their smallest text as the reader sees it.

A notebook stores each figure as a PNG at the figure's dpi, cropped to what it drew
(the inline backend saves with ``bbox_inches="tight"``): that is its *natural* width in
pixels.  The documentation shows it at that width, or shrunk to the article column when
it is wider (measured below: every image is shown ``min(natural width, column)`` CSS px
wide).  A text of ``size`` points is therefore seen at

    size × dpi / 72 × min(1, column / natural width)   CSS px.

:data:`COLUMN_PX` is the width of the article column of a notebook page in a browser
window of 1400 × 900 (the ``column`` command, on a built site); :data:`MIN_TEXT_PX` is the
smallest text size the figures may show at that width.

Three commands::

    python docs/check_figures.py column SITE_DIR [PAGE ...]
        # headless Chromium at 1400 x 900: the column width of each notebook page and
        # the natural and shown width of each of its images
    python docs/check_figures.py execute --out DIR notebooks/NAME.ipynb ...
        # run the notebooks into DIR; each figure records in its PNG the smallest text
        # it drew (font size in points, and the text)
    python docs/check_figures.py table DIR/NAME.ipynb ...
        # one row per figure of executed notebooks: cell, size, dpi, smallest text in
        # points and as seen at COLUMN_PX; exits with status 1 if one is below MIN_TEXT_PX

The recording (:func:`install`) wraps the Agg canvas's ``print_figure``: before the
figure is saved it is drawn once more with a renderer that notes the size of every text
drawn (tick labels, axis labels, titles, legends, colour bars, annotations), so only
what shows is counted (not tick labels hidden by shared axes, nor ticks outside the
limits).
"""

from __future__ import annotations

import argparse
import base64
import functools
import http.server
import io
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

__all__ = ["COLUMN_PX", "MIN_TEXT_PX", "VIEWPORT", "install", "png_info", "seen_px",
           "smallest_text", "stored_figures"]

#: The browser window the documentation is measured in (CSS px).
VIEWPORT = (1400, 900)
#: Width in CSS px of the article column of a notebook page (``examples/*.html``) at
#: :data:`VIEWPORT`, measured with ``python docs/check_figures.py column SITE`` on the
#: built site (pydata-sphinx-theme 0.25, both sidebars shown): 714 px on every notebook
#: page.  A figure wider than this is shrunk to it.
COLUMN_PX = 714
#: The smallest text, in CSS px as shown at :data:`COLUMN_PX`, a figure may have.  At
#: 9 px the x-height of DejaVu Sans (matplotlib's font, 0.55 em) is 5 px, about the
#: least at which e/c/o and 3/8/5/6 stay distinct on a screen of one pixel per CSS px;
#: it is matplotlib's ``x-small`` (6.9 pt) at the default 100 dpi, not shrunk.
MIN_TEXT_PX = 9.0

#: The PNG text key under which an executed figure records its smallest text.
KEY = "smallest-text"


# --- the smallest text a figure draws ----------------------------------------------------

def smallest_text(fig) -> tuple[float, str]:
    """The smallest font size (points) of the texts ``fig`` draws, and one such text.

    The figure is drawn with an Agg renderer whose ``draw_text`` notes each text's size;
    ``(inf, '')`` if it draws none.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    renderer = canvas.get_renderer()
    seen: list[tuple[float, str]] = []
    draw_text = renderer.draw_text

    def noting(gc, x, y, s, prop, angle, ismath=False, mtext=None):
        if str(s).strip():
            seen.append((float(prop.get_size_in_points()), str(s)))
        return draw_text(gc, x, y, s, prop, angle, ismath=ismath, mtext=mtext)

    renderer.draw_text = noting
    try:
        fig.draw(renderer)
    finally:
        del renderer.draw_text
    return min(seen, key=lambda p: p[0]) if seen else (float("inf"), "")


def seen_px(size_pt: float, dpi: float, natural_px: float, column_px: float = COLUMN_PX
            ) -> float:
    """A text of ``size_pt`` in an image ``natural_px`` wide at ``dpi``, as shown in a
    column ``column_px`` wide (CSS px)."""
    return size_pt * dpi / 72.0 * min(1.0, column_px / natural_px)


def install() -> None:
    """Make every PNG the Agg canvas saves record its smallest text (key :data:`KEY`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    original = FigureCanvasAgg.print_figure
    if getattr(original, "_records_smallest_text", False):
        return

    @functools.wraps(original)
    def print_figure(self, filename, *args, **kwargs):
        fmt = kwargs.get("format") or "png"
        if fmt == "png":
            size, text = smallest_text(self.figure)
            kwargs["metadata"] = {**(kwargs.get("metadata") or {}),
                                  KEY: json.dumps({"pt": size, "text": text[:60]})}
        return original(self, filename, *args, **kwargs)

    print_figure._records_smallest_text = True
    FigureCanvasAgg.print_figure = print_figure


# --- the figures a notebook stores -------------------------------------------------------

def png_info(data: bytes) -> dict:
    """Width, height (px), dpi and the recorded smallest text (if any) of a PNG."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    info: dict = {"dpi": None, KEY: None}
    pos = 8
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            info["width"], info["height"] = struct.unpack(">II", body[:8])
        elif kind == b"pHYs":
            ppm, _, unit = struct.unpack(">IIB", body)
            if unit == 1:
                info["dpi"] = round(ppm * 0.0254, 1)
        elif kind == b"tEXt":
            key, _, value = body.partition(b"\0")
            if key.decode("latin-1") == KEY:
                info[KEY] = json.loads(value.decode("latin-1"))
        pos += 12 + n
    return info


def stored_figures(notebook: str | os.PathLike) -> list[dict]:
    """One dict per PNG a notebook stores: its cell (index among all cells), width,
    height, dpi and recorded smallest text."""
    cells = json.loads(Path(notebook).read_text(encoding="utf-8"))["cells"]
    found = []
    for index, cell in enumerate(cells):
        for output in cell.get("outputs", []):
            png = output.get("data", {}).get("image/png")
            if png:
                found.append({"cell": index, **png_info(base64.b64decode(png))})
    return found


def table(notebooks, column_px: float = COLUMN_PX) -> list[dict]:
    """The rows of the ``table`` command."""
    rows = []
    for nb in notebooks:
        for fig in stored_figures(nb):
            dpi, rec = fig["dpi"] or 72.0, fig[KEY]
            pt = rec["pt"] if rec else None
            rows.append({"notebook": Path(nb).name, "cell": fig["cell"],
                         "inches": (fig["width"] / dpi, fig["height"] / dpi), "dpi": dpi,
                         "width": fig["width"], "height": fig["height"],
                         "shown": min(fig["width"], column_px), "pt": pt,
                         "text": rec["text"] if rec else "",
                         "px": None if pt is None else seen_px(pt, dpi, fig["width"],
                                                               column_px)})
    return rows


def execute(notebooks, out: str | os.PathLike, timeout: int = 900) -> list[Path]:
    """Run ``notebooks`` (in their own folder, this checkout's package first on the
    path) into ``out`` with the recording installed in their kernels."""
    import nbformat
    from nbclient import NotebookClient

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    root = Path(__file__).resolve().parents[1]
    written = []
    with tempfile.TemporaryDirectory(prefix="check-figures-ipython-") as ipython_dir:
        startup = Path(ipython_dir, "profile_default", "startup")
        startup.mkdir(parents=True)
        startup.joinpath("00-record-smallest-text.py").write_text(
            f"import sys\nsys.path.insert(0, {str(Path(__file__).resolve().parent)!r})\n"
            "import check_figures\ncheck_figures.install()\n"
            f"sys.path.remove({str(Path(__file__).resolve().parent)!r})\n", encoding="utf-8")
        saved = {k: os.environ.get(k) for k in ("IPYTHONDIR", "PYTHONPATH")}
        os.environ["IPYTHONDIR"] = ipython_dir
        os.environ["PYTHONPATH"] = os.pathsep.join(
            [str(root)] + ([saved["PYTHONPATH"]] if saved["PYTHONPATH"] else []))
        try:
            for path in map(Path, notebooks):
                nb = nbformat.read(path, as_version=4)
                NotebookClient(nb, timeout=timeout, kernel_name="python3",
                               resources={"metadata": {"path": str(path.resolve().parent)}}
                               ).execute()
                target = out / path.name
                nbformat.write(nb, target)
                written.append(target)
                print(f"executed {path} -> {target}", file=sys.stderr)
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
    return written


# --- the column of the built site --------------------------------------------------------

_MEASURE = """<script>
window.addEventListener("load", function () { setTimeout(function () {
  var art = document.querySelector("article.bd-article"), s = getComputedStyle(art);
  var res = {column: art.clientWidth - parseFloat(s.paddingLeft) - parseFloat(s.paddingRight),
             images: []};
  document.querySelectorAll("div.cell_output img").forEach(function (im) {
    res.images.push([im.naturalWidth, im.naturalHeight, im.getBoundingClientRect().width]);
  });
  var pre = document.createElement("pre");
  pre.id = "check-figures"; pre.textContent = JSON.stringify(res);
  document.body.appendChild(pre);
}, 300); });
</script></body>"""


class _Measuring(http.server.SimpleHTTPRequestHandler):
    """Serves the site, with the measuring script added to every HTML page."""

    def log_message(self, *args):
        pass

    def send_head(self):
        path = self.translate_path(self.path)
        if not path.endswith(".html") or not os.path.isfile(path):
            return super().send_head()
        body = Path(path).read_text(encoding="utf-8").replace("</body>", _MEASURE, 1).encode()
        self.send_response(200)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        return io.BytesIO(body)


def column(site: str | os.PathLike, pages=None, viewport=VIEWPORT) -> dict[str, dict]:
    """``{page: {"column": px, "images": [[natural w, natural h, shown w], ...]}}`` for
    notebook pages of a built site, measured in headless Chromium at ``viewport``."""
    site = Path(site)
    pages = list(pages or sorted(str(p.relative_to(site))
                                 for p in (site / "examples").glob("[0-9]*.html")))
    exe = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                if shutil.which(n)), None)
    if exe is None:
        raise FileNotFoundError("chromium is not on PATH")
    handler = functools.partial(_Measuring, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{server.server_address[1]}/"
    found = {}
    try:
        for page in pages:
            with tempfile.TemporaryDirectory(prefix="check-figures-") as profile:
                proc = subprocess.run(
                    [exe, "--headless", "--disable-gpu", "--no-sandbox",
                     "--disable-dev-shm-usage", "--no-first-run", "--hide-scrollbars",
                     "--disable-extensions", "--disable-background-networking",
                     f"--user-data-dir={profile}", f"--window-size={viewport[0]},{viewport[1]}",
                     "--virtual-time-budget=10000", "--dump-dom", url + page],
                    capture_output=True, text=True, timeout=120, check=False)
            m = re.search(r'<pre id="check-figures">(.*?)</pre>', proc.stdout, re.S)
            if m is None:
                raise RuntimeError(f"no measurement from {page}: {proc.stderr.strip()[-300:]}")
            found[page] = json.loads(m.group(1))
    finally:
        server.shutdown()
        server.server_close()
    return found


# --- command line ------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("column", help="column and image widths of a built site (Chromium)")
    p.add_argument("site")
    p.add_argument("pages", nargs="*")
    p = sub.add_parser("execute", help="run notebooks, recording each figure's smallest text")
    p.add_argument("--out", required=True)
    p.add_argument("notebooks", nargs="+")
    p = sub.add_parser("table", help="smallest text of each figure of executed notebooks")
    p.add_argument("--column", type=float, default=COLUMN_PX)
    p.add_argument("notebooks", nargs="+")
    args = parser.parse_args(argv)

    if args.command == "column":
        status = 0
        for page, m in column(args.site, args.pages).items():
            off = [im for im in m["images"] if abs(im[2] - min(im[0], m["column"])) > 1]
            print(f"{page}: column {m['column']:g} px; images (natural -> shown): "
                  + ", ".join(f"{w}->{s:.0f}" for w, _, s in m["images"]))
            if off:
                status = 1
                print(f"  not shown at min(natural, column): {off}")
        return status
    if args.command == "execute":
        execute(args.notebooks, args.out)
        return 0
    rows = table(args.notebooks, args.column)
    print(f"{'notebook':26s} {'cell':>4s} {'inches':>11s} {'dpi':>4s} {'px (natural)':>12s}"
          f" {'shown':>5s} {'pt':>5s} {'px seen':>7s}  smallest text")
    low = 0
    for r in rows:
        px = "-" if r["px"] is None else f"{r['px']:.1f}"
        low += r["px"] is not None and r["px"] < MIN_TEXT_PX
        print(f"{r['notebook']:26s} {r['cell']:4d} {r['inches'][0]:5.2f}x{r['inches'][1]:<5.2f}"
              f" {r['dpi']:4.0f} {r['width']:5d}x{r['height']:<6d} {r['shown']:5.0f}"
              f" {'-' if r['pt'] is None else format(r['pt'], '5.2f'):>5s} {px:>7s}"
              f"{'  <' if r['px'] is not None and r['px'] < MIN_TEXT_PX else '   '}"
              f" {r['text']!r}")
    print(f"{low} of {len(rows)} figures below {MIN_TEXT_PX:g} px at a {args.column:g} px column")
    return 1 if low else 0


if __name__ == "__main__":
    sys.exit(main())
