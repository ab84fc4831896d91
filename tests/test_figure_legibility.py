"""Figures legible at the documentation's width: the smallest text of the figures the
toolbox's plotting functions make, and of the figures the notebooks' code makes, as the
reader sees it in the page's column.

A text of ``s`` points in a figure saved at ``d`` dpi, ``W`` px wide (its natural
width), shows at ``s * d / 72 * min(1, COLUMN_PX / W)`` CSS px in the article column of a
notebook page, :data:`check_figures.COLUMN_PX` px wide (measured in headless Chromium at
1400 x 900 on the built site: ``python docs/check_figures.py column SITE``); none may be
below :data:`check_figures.MIN_TEXT_PX` (the reason is given there).

* The toolbox's functions: each figure is made from small, quick inputs at matplotlib's
  default style and dpi (what a notebook uses unless it sets one) and drawn with a
  renderer that notes the size of every text drawn (``check_figures.smallest_text``);
  its natural width is that of the PNG the notebooks' inline backend saves
  (``bbox_inches="tight"``: the tight bounding box, padded).
* The notebooks: running them takes minutes, and their stored outputs are regenerated
  from their code, so the code is read instead (``ast``): the figure widths a cell asks
  for (``figsize=``, ``set_size_inches``, a toolbox function's own figure), the dpi and
  font sizes the notebook sets (``rcParams``), and every font size the cell names
  (``fontsize=``, ``size=``, ``labelsize=``, in the cell or in a function of the notebook
  it calls), with the smallest text of the toolbox's functions and of python-control's
  ``plot()`` it calls, measured as above.  A cell's smallest size is taken for all of
  its figures, and a figure's natural width as its width plus the inline backend's
  padding; the notebooks' own executed figures are measured with
  ``python docs/check_figures.py execute`` and ``table``.
"""

from __future__ import annotations

import ast
import io
import json
import sys
from pathlib import Path

import control as ct
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
from matplotlib.font_manager import font_scalings  # noqa: E402

import adaptive_hinf as ah  # noqa: E402
from adaptive_hinf import plotting  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS))
import check_figures as cf  # noqa: E402

sys.path.remove(str(DOCS))

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
#: matplotlib's own defaults: what a figure gets unless the notebook sets rcParams
DEFAULTS = matplotlib.rcParamsDefault
T = 0.5


# --- the toolbox's figures -------------------------------------------------------------

def measured(fig) -> dict:
    """Natural width (px), dpi, smallest text (pt) and its size as seen in the column.

    The natural width is that of the PNG the inline backend saves: the figure's tight
    bounding box, padded by ``savefig.pad_inches``, at its dpi.
    """
    pt, text = cf.smallest_text(fig)
    box = fig.get_tightbbox(fig.canvas.get_renderer()).padded(DEFAULTS["savefig.pad_inches"])
    width = box.width * fig.dpi
    return {"width": width, "dpi": fig.dpi, "pt": pt, "text": text,
            "px": cf.seen_px(pt, fig.dpi, width)}


def _figure(drawn):
    """The figure of what a plotting function returned (a figure, axes, an array of
    axes, or python-control's ControlPlot)."""
    if isinstance(drawn, matplotlib.figure.Figure):
        return drawn
    if hasattr(drawn, "figure"):                # python-control's ControlPlot
        return drawn.figure
    first = drawn if isinstance(drawn, matplotlib.axes.Axes) else list(drawn)[0]
    return first.figure


@pytest.fixture(scope="module")
def inputs():
    return {
        "cart": ah.paper.scenario("cart_pendulum_case1_rho1").simulate(T=T),
        "cart03": ah.paper.scenario("cart_pendulum_case1_rho0.3").simulate(T=T),
        "genesio": ah.paper.scenario("genesio_tesi").simulate(T=T),
        # some runs inside, some outside the design set: the histograms' legend
        "mc": ah.sweep.monte_carlo("cart_pendulum_case1_rho0.3", 6, seed=0, T=T,
                                   progress=False),
        # as wide a grid as the notebooks draw (7 values of rho)
        "grid": ah.sweep.grid("cart_pendulum_case1_rho1",
                              {"rho": [0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0],
                               "gamma": [0.5, 2.0]}, T=T, progress=False),
    }


#: name -> function of the inputs making one figure the way a notebook calls it
CASES = {
    "plot_tracking": lambda i: plotting.plot_tracking(
        {"rho = 1": i["cart"], "rho = 0.3": i["cart03"]},
        title="Fig. 1: cart-pendulum, Theorem 1, case 1, d = 2 sin 5t"),
    "plot_synchronization": lambda i: plotting.plot_synchronization(
        i["genesio"], title="Fig. 3: drive (dotted) and response (solid)"),
    "plot_synchronization_errors": lambda i: plotting.plot_synchronization_errors(
        i["genesio"], title="Fig. 4: synchronisation errors"),
    "plot_control": lambda i: plotting.plot_control(i["genesio"], title="Fig. 5"),
    "plot_error_envelope": lambda i: plotting.plot_error_envelope(i["mc"]),
    "plot_metric_histograms": lambda i: plotting.plot_metric_histograms(i["mc"]),
    "plot_grid_heatmap": lambda i: plotting.plot_grid_heatmap(
        i["grid"], "max_abs_error_last_5s", x="rho", y="gamma"),
    # python-control's own plot of a response (a notebook calls resp.plot()); its
    # sizes do not depend on the system: a first-order lag's step response
    "python-control plot()": lambda i: ct.step_response(ct.tf([1], [1, 1])).plot(),
}


@pytest.fixture(scope="module")
def toolbox(inputs):
    """name -> measured() of its figure (at matplotlib's default style and dpi)."""
    found = {}
    with matplotlib.style.context("default"):
        for name, make in CASES.items():
            fig = _figure(make(inputs))
            found[name] = {**measured(fig), "inches": fig.get_size_inches()[0]}
            plt.close(fig)
    return found


def test_the_measure_reads_what_is_drawn():
    # a 6 pt legend in a figure twice the column's width: 6 * 100/72 * ~1/2 px
    with matplotlib.style.context("default"):
        fig, ax = plt.subplots(figsize=(2 * cf.COLUMN_PX / 100, 2))
        ax.plot([0, 1], label="six points")
        ax.legend(fontsize=6)
        ax.set_title("hidden", fontsize=3).set_visible(False)
        got = measured(fig)
        saved = io.BytesIO()
        fig.savefig(saved, format="png", bbox_inches="tight")
        plt.close(fig)
    assert (got["pt"], got["text"]) == (6.0, "six points")
    assert got["width"] == pytest.approx(cf.png_info(saved.getvalue())["width"], abs=1)
    assert got["width"] > cf.COLUMN_PX
    assert got["px"] == pytest.approx(6 * 100 / 72 * cf.COLUMN_PX / got["width"])
    assert got["px"] < cf.MIN_TEXT_PX


@pytest.mark.parametrize("name", list(CASES))
def test_the_toolbox_figures_are_legible_at_the_column_width(toolbox, name):
    got = toolbox[name]
    assert got["px"] >= cf.MIN_TEXT_PX, (
        f"{name}: smallest text {got['text']!r}, {got['pt']:.2f} pt in a figure "
        f"{got['width']:.0f} px wide at {got['dpi']:g} dpi, shows at {got['px']:.1f} px in the "
        f"{cf.COLUMN_PX} px column (at least {cf.MIN_TEXT_PX:g})")


# --- the notebooks' figures, from their code -------------------------------------------

#: calls whose ``size=`` is a font size
TEXT_CALLS = {"text", "annotate", "set_title", "set_xlabel", "set_ylabel", "suptitle",
              "legend", "title", "xlabel", "ylabel", "figtext", "supxlabel", "supylabel",
              "set_fontsize", "set_size"}
FIGURE_CALLS = {"subplots", "figure", "subplot_mosaic"}
FONT_KEYS = {"fontsize", "labelsize", "titlesize"}


def _code(cell) -> str:
    """A code cell's source, IPython's magics and shell lines left out."""
    return "\n".join(line for line in "".join(cell["source"]).splitlines()
                     if not line.lstrip().startswith(("%", "!")))


def _value(node):
    try:
        return ast.literal_eval(node)
    except ValueError:
        return None


class _Cell(ast.NodeVisitor):
    """What one cell's code asks for: the widths of the figures it makes and the font
    sizes it names (directly or through the functions it calls)."""

    def __init__(self, notebook: _Notebook, where: str):
        self.nb, self.where = notebook, where
        self.widths: list[float] = []
        self.sizes: list[float] = []
        self.defined: dict[str, tuple[list[float], list[float]]] = {}

    def fail(self, what: str, node) -> AssertionError:
        return AssertionError(f"{self.where}: cannot read the {what} {ast.unparse(node)!r}")

    def size(self, node) -> None:
        value = _value(node)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            self.sizes.append(float(value))
        elif isinstance(value, str) and value in font_scalings:
            self.sizes.append(font_scalings[value] * self.nb.rc["font.size"])
        else:
            raise self.fail("font size", node)

    def visit_FunctionDef(self, node):
        inner = _Cell(self.nb, self.where)
        inner.defined = self.defined
        for stmt in node.body:
            inner.visit(stmt)
        self.defined[node.name] = (inner.sizes, inner.widths)

    def visit_Call(self, node):
        self.generic_visit(node)                # what the call is made on and with, first
        func = node.func
        name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
        owner = ast.unparse(func.value) if isinstance(func, ast.Attribute) else ""
        kw = {k.arg: k.value for k in node.keywords if k.arg}
        for key in FONT_KEYS & kw.keys():
            self.size(kw[key])
        if "size" in kw and name in TEXT_CALLS:
            self.size(kw["size"])
        functions = {**self.nb.functions, **self.defined}
        if name in FIGURE_CALLS and owner in ("plt", "pyplot", "matplotlib.pyplot"):
            if "figsize" in kw:
                figsize = _value(kw["figsize"])
                if not isinstance(figsize, (tuple, list)):
                    raise self.fail("figure size", kw["figsize"])
                self.widths.append(float(figsize[0]))
            else:
                self.widths.append(float(self.nb.rc["figure.figsize"][0]))
        elif name == "set_size_inches":
            first = _value(node.args[0]) if node.args else None
            first = first[0] if isinstance(first, (tuple, list)) else first
            if not isinstance(first, (int, float)):
                raise self.fail("figure size", node)
            # resizes the figure the cell made last (a new one if it made none)
            self.widths[-1:] = [float(first)]
        elif name in plotting.__all__:
            self.sizes.append(self.nb.toolbox[name]["pt"])
            if "ax" not in kw and "axes" not in kw:
                self.widths.append(self.nb.toolbox[name]["inches"])
        elif name == "plot" and isinstance(func, ast.Attribute) and not node.args:
            # a response's own plot(): python-control's time_response_plot
            self.sizes.append(self.nb.toolbox["python-control plot()"]["pt"])
            self.widths.append(self.nb.toolbox["python-control plot()"]["inches"])
        elif name in functions:
            self.sizes += functions[name][0]
            self.widths += functions[name][1]
        elif name == "update" and owner.endswith("rcParams"):
            self.nb.set_rc(_value(node.args[0]) if node.args else None, self)


class _Notebook:
    """A notebook's figures read from its code, cell by cell in order."""

    def __init__(self, path: Path, toolbox: dict):
        self.toolbox = toolbox
        self.rc = {key: DEFAULTS[key] for key in ("font.size", "figure.dpi", "savefig.dpi",
                                                   "figure.figsize")}
        self.rc_sizes: list[float] = []       # font sizes set in rcParams
        self.functions: dict[str, tuple[list[float], list[float]]] = {}
        self.figures: list[dict] = []
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        for index, cell in enumerate(cells):
            if cell["cell_type"] != "code":
                continue
            seen = _Cell(self, f"{path.name} cell {index}")
            seen.visit(ast.parse(_code(cell)))
            self.functions.update(seen.defined)
            # the inline backend saves at savefig.dpi ('figure': the figure's)
            dpi = self.rc["savefig.dpi"]
            dpi = float(self.rc["figure.dpi"] if dpi == "figure" else dpi)
            smallest = min(seen.sizes + self.rc_sizes + [self.rc["font.size"]])
            for width in seen.widths:
                natural = (width + 2 * DEFAULTS["savefig.pad_inches"]) * dpi
                self.figures.append({"cell": index, "inches": width, "dpi": dpi, "pt": smallest,
                                     "px": cf.seen_px(smallest, dpi, natural)})

    def set_rc(self, values, cell: _Cell) -> None:
        if not isinstance(values, dict):
            raise AssertionError(f"{cell.where}: cannot read the rcParams it sets")
        for key, value in values.items():
            if key in self.rc:
                self.rc[key] = value
            elif key.endswith("size"):
                scale = font_scalings.get(value) if isinstance(value, str) else None
                self.rc_sizes.append(float(value) if scale is None
                                     else scale * self.rc["font.size"])


@pytest.fixture(scope="module")
def by_function(toolbox):
    """Each plotting function: the smallest text and the widest figure of its cases."""
    found = {name: {"pt": min(v["pt"] for k, v in toolbox.items() if k.split(" (")[0] == name),
                    "inches": max(v["inches"] for k, v in toolbox.items()
                                  if k.split(" (")[0] == name)}
             for name in plotting.__all__}
    found["python-control plot()"] = toolbox["python-control plot()"]
    return found


@pytest.fixture(scope="module")
def notebooks(by_function):
    return {p.name: _Notebook(p, by_function) for p in NOTEBOOKS}


def _notebook(tmp_path, *sources) -> Path:
    path = tmp_path / "demo.ipynb"
    cells = [{"cell_type": "code", "source": src, "outputs": [], "metadata": {}}
             for src in sources]
    path.write_text(json.dumps({"cells": cells}), encoding="utf-8")
    return path


def test_the_reader_reads_widths_dpi_and_font_sizes(tmp_path, by_function):
    nb = _Notebook(_notebook(
        tmp_path,
        'plt.rcParams.update({"figure.dpi": 70, "axes.grid": True})',
        'fig, ax = plt.subplots(1, 4, figsize=(15, 3))\nax[0].legend(fontsize="x-small")',
        'def titled(ax):\n    ax.set_title("t", fontsize=6)',
        "fig, ax = plt.subplots(figsize=(5, 3))\ntitled(ax)",
        "ah.plotting.plot_tracking(r)\nr.plot().figure.set_size_inches(4, 4)",
        "fig = plt.figure()\nsub = fig.subfigures(2, 1)\nsub[0].subplots(1, 2)"), by_function)
    got = [(f["cell"], f["inches"], f["dpi"], round(f["pt"], 2)) for f in nb.figures]
    tracking, ctrl = by_function["plot_tracking"], by_function["python-control plot()"]
    assert got == [(1, 15.0, 70.0, 6.94), (3, 5.0, 70.0, 6.0),
                   (4, tracking["inches"], 70.0, round(min(tracking["pt"], ctrl["pt"]), 2)),
                   (4, 4.0, 70.0, round(min(tracking["pt"], ctrl["pt"]), 2)),
                   (5, DEFAULTS["figure.figsize"][0], 70.0, 10.0)]
    # 6.94 pt at 70 dpi in a figure (15 + 0.2) in wide, shrunk to the column
    assert nb.figures[0]["px"] == pytest.approx(6.94 * 70 / 72 * cf.COLUMN_PX / (15.2 * 70))
    assert nb.figures[0]["px"] < cf.MIN_TEXT_PX
    with pytest.raises(AssertionError, match="cell 0: cannot read the font size 'fs'"):
        _Notebook(_notebook(tmp_path, "ax.legend(fontsize=fs)"), by_function)
    with pytest.raises(AssertionError, match="cannot read the figure size"):
        _Notebook(_notebook(tmp_path, "plt.subplots(figsize=size)"), by_function)


def test_the_reader_sees_every_figure_a_notebook_stores(notebooks):
    # every cell that stores a figure is one whose code the reader sees making one
    for path in NOTEBOOKS:
        stored = {f["cell"] for f in cf.stored_figures(path)}
        read = {f["cell"] for f in notebooks[path.name].figures}
        assert stored <= read, f"{path.name}: figures of cells {sorted(stored - read)} unread"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_the_notebooks_figures_are_legible_at_the_column_width(notebooks, path):
    low = [f for f in notebooks[path.name].figures if f["px"] < cf.MIN_TEXT_PX]
    assert not low, f"{path.name}: text below {cf.MIN_TEXT_PX:g} px in the {cf.COLUMN_PX} px " \
        "column: " + "; ".join(
            f"cell {f['cell']}: {f['inches']:g} in wide at {f['dpi']:g} dpi, "
            f"{f['pt']:.2f} pt -> {f['px']:.1f} px" for f in low)
