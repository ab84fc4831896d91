"""The tables of results in the docs: read, held against a fresh run, rewritten by one command.

Both tables are what ``python -m adaptive_hinf reproduce`` prints, and were the README's
until it became a front page: the paper's six scenarios (the table of the first Quick
start command, in ``docs/reproduction.md``) and, with ``--gallery``, the plant library's
tasks (``docs/gallery_plants.md``).  From the repository's root::

    python tests/readme_tables.py           # each printed number, a fresh run's, the tolerance
    python tests/readme_tables.py --write   # run the command, write its tables into the pages

so that a release or a processor that moves a number needs a command, not a hand edit.
``tests/test_readme.py`` holds the pages to a fresh run of the command with
:func:`compare`.

What another machine may change, and so what is compared:

* the horizon ``T`` and the gallery's certificate verdict: exactly;
* the physical columns (late and rms error, ``alpha_hat(T)``, ``max|u|``, the error over
  the amplitude): within :func:`tolerance`.  They come from LSODA at the toolbox's
  tolerances (rtol 2e-7, atol 1e-9); a processor of another family (numpy's and the C
  library's ``sin``, ``cos``, ``exp`` and powers dispatched to other SIMD kernels) or
  another release of scipy changes the last bits of the right-hand side, the solver then
  takes other steps, and the same command gives a number that differs by up to the two
  runs' integration errors.  How far is estimated from the same run at other
  tolerances (:data:`FACTORS`), each another step sequence;
* the right-hand-side evaluations and the wall times: not at all.  The counts follow the
  steps: on one machine, with the C library's AVX2 and FMA kernels switched off
  (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX``), they moved by 0.2 to 6 % on the
  paper's scenarios and by up to 19 % on the gallery (flexible_joint: 26,063 against
  21,053), while the physical numbers kept their printed digits but three: both
  Genesio-Tesi max|u| (80.203 against 80.204, 103.996 against 103.822) and flexible_joint's
  late error (1.552e-03 against 1.550e-03).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

#: The runs that estimate how far another machine's run of the command may land: the
#: same scenario at its default tolerances times each factor (other step sequences, as
#: another processor's last bits give; 1/100 is nearly the exact value).  Eight of them:
#: where a run is sensitive (Genesio-Tesi with the printed P does not synchronise, and
#: its max|u| took 104.00, 103.82 and 104.27 at factors 1, 0.9 and 1.25 on one machine
#: and 103.82 at factor 1 on another), a few runs can all land on one side.
FACTORS = (0.5, 0.7, 0.8, 0.9, 1.1, 1.25, 2.0, 0.01)
#: The printed run is one more step sequence: the tolerance allows it this many times
#: the spread of the fresh run and those of :data:`FACTORS` about each other.
SAFETY = 2.0
#: A floor, relative, for a spread that is zero by luck (the same sample decides every
#: run, e.g. max|u| at t = 0): five times the default rtol; and for max|u|, the largest
#: of the 2001 samples of u, 1e-3: where the peak sits on a fast swing of the robust
#: term, its sampled value moves more than the states do (Genesio-Tesi: 80.163 on the
#: machine that wrote the table first, 80.2027 on another, 80.2022 by Radau at rtol 1e-10).
FLOOR = {"max_abs_u": 1e-3}
FLOOR_DEFAULT = 1e-6


@dataclass(frozen=True)
class Table:
    """One table of the docs: its page, where it is on the page, what each column holds."""

    name: str
    #: the page that holds it
    path: Path
    #: the fenced block, its group 1 the table (header, rule, rows)
    pattern: str
    #: the field each whitespace-separated column of a row holds: a metric's key, "T",
    #: "verdict", or None (not compared: the counts and the wall times)
    columns: tuple[str | None, ...]
    #: where the scenarios are built: "paper" or "gallery"
    module: str
    #: where the command's output holds the table, its group 1 the table
    printed: str

    def block(self, text: str) -> re.Match:
        m = re.search(self.pattern, text, re.S)
        assert m, f"{self.path.name} has no {self.name} table ({self.pattern!r})"
        return m


PAPER = Table("reproduction", DOCS / "reproduction.md", r"```\n(scenario .*?)```", (
    "T", "max_abs_error_last_5s", "rms_error", "alpha_hat_final", "max_abs_u", None, None),
    "paper", r"^(scenario .*?)\n\n")
GALLERY = Table("gallery", DOCS / "gallery_plants.md",
                r"```\n\$ python -m adaptive_hinf reproduce --out results "
                r"--gallery --no-plots\n(.*?)```", (
                    "T", "max_abs_error_last_5s", "error_over_amplitude", "max_abs_u",
                    "alpha_hat_final", "verdict", None, None),
                "gallery", r"^Plant gallery.*?\n(task .*?)\n\n")
TABLES = (PAPER, GALLERY)
COMMAND = ("reproduce", "--no-plots", "--gallery")


def readme_rows(table: Table, text: str | None = None) -> dict[str, dict[str, str]]:
    """The table's rows as printed on its page (or in ``text``): ``{name: {field: value}}``."""
    text = table.path.read_text() if text is None else text
    rows = {}
    for line in table.block(text).group(1).splitlines()[2:]:
        name, *values = line.split()
        assert len(values) == len(table.columns), (table.name, line)
        rows[name] = {k: v for k, v in zip(table.columns, values, strict=True) if k}
    return rows


def run_command(out: Path) -> tuple[dict, str]:
    """``python -m adaptive_hinf reproduce --no-plots --gallery``: its metrics.json, stdout."""
    proc = subprocess.run([sys.executable, "-m", "adaptive_hinf", *COMMAND, "--out", str(out)],
                          capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "metrics.json").read_text()), proc.stdout


def fresh_metrics(table: Table, metrics: dict) -> dict[str, dict]:
    """The command's metrics of the table's rows, with the verdict where it has one."""
    entries = metrics["scenarios" if table is PAPER else "gallery"]
    out = {}
    for name, m in entries.items():
        m = dict(m)
        if "corrected_certificates_hold" in m:
            m["verdict"] = "hold" if m["corrected_certificates_hold"] else "FAIL"
        out[name] = m
    return out


def ensemble_metrics(table: Table, names) -> dict[str, list[dict]]:
    """Each row's metrics from the same run at its tolerances times each of :data:`FACTORS`."""
    import adaptive_hinf as ah

    rtol, atol = (ah.config.defaults[f"simulate.odeint_{k}"] for k in ("rtol", "atol"))

    build = getattr(ah, table.module).scenario
    out: dict[str, list[dict]] = {}
    for name in names:
        s = build(name)
        out[name] = []
        for f in FACTORS:
            m = s.metrics(s.simulate(rtol=rtol * f, atol=atol * f))
            if "amplitude" in s.design:
                m["error_over_amplitude"] = m["max_abs_error_last_5s"] / s.design["amplitude"]
            out[name].append(m)
    return out


def half_unit(printed: str) -> float:
    """Half a unit of a printed number's last digit: ``'8.086e-03'`` gives 5e-7."""
    return 0.5 * 10.0 ** Decimal(printed).as_tuple().exponent


def tolerance(field: str, printed: str, fresh: float, others) -> float:
    """How far a printed number may lie from a fresh run's value: the printed rounding,
    plus :data:`SAFETY` times the spread of the fresh value and ``others`` (the same
    quantity from the runs of :data:`FACTORS`), plus the field's :data:`FLOOR`."""
    values = [fresh, *others]
    return (half_unit(printed) + SAFETY * (max(values) - min(values))
            + FLOOR.get(field, FLOOR_DEFAULT) * abs(fresh))


@dataclass(frozen=True)
class Cell:
    """One printed number against a fresh run."""

    row: str
    field: str
    printed: str
    fresh: object
    tolerance: float | None      # None: compared exactly

    @property
    def ok(self) -> bool:
        if self.tolerance is None:
            return self.printed == self.fresh
        return abs(float(self.printed) - float(self.fresh)) <= self.tolerance

    def __str__(self) -> str:
        if self.tolerance is None:
            return f"{self.row:28s} {self.field:22s} {self.printed:>10s} {self.fresh!s:>14s}"
        diff = abs(float(self.printed) - float(self.fresh))
        return (f"{self.row:28s} {self.field:22s} {self.printed:>10s} {self.fresh:14.7g} "
                f"{diff:9.2e} {self.tolerance:9.2e} {'ok' if self.ok else 'OUT'}")


def compare(table: Table, metrics: dict, text: str | None = None) -> list[Cell]:
    """Every compared number of ``table`` on its page (or in ``text``) against the
    command's ``metrics`` (its metrics.json), with the tolerance each is held to."""
    rows = readme_rows(table, text)
    fresh = fresh_metrics(table, metrics)
    assert list(rows) == list(fresh), (
        f"{table.path.name}: the {table.name} table's rows {list(rows)} are not the "
        f"command's {list(fresh)} (a task added or removed: run "
        "`python tests/readme_tables.py --write`)")
    ensemble = ensemble_metrics(table, rows)
    cells = []
    for name, printed in rows.items():
        for field, value in printed.items():
            got = fresh[name][field]
            if field == "T":
                cells.append(Cell(name, field, value, f"{got:.0f}", None))
            elif field == "verdict":
                cells.append(Cell(name, field, value, got, None))
            else:
                others = [m[field] for m in ensemble[name]]
                cells.append(Cell(name, field, value, got, tolerance(field, value, got, others)))
    return cells


def write_table(table: Table, stdout: str, text: str) -> str:
    """``text`` (the table's page) with the table replaced by the one in ``stdout``."""
    printed = re.search(table.printed, stdout, re.S | re.M)
    assert printed, f"the command printed no {table.name} table"
    m = table.block(text)
    return text[:m.start(1)] + printed.group(1) + "\n" + text[m.end(1):]


def write(stdout: str, texts: dict[Path, str] | None = None) -> dict[Path, str]:
    """Each table's page (its text from ``texts``, or read) with every table it holds
    replaced by the one in the command's ``stdout``: ``{path: new text}``."""
    out = {} if texts is None else dict(texts)
    for table in TABLES:
        text = out[table.path] if table.path in out else table.path.read_text()
        out[table.path] = write_table(table, stdout, text)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--write", action="store_true",
                        help="run the command and write its tables into their pages")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        metrics, stdout = run_command(Path(tmp))
    if args.write:
        for path, text in write(stdout).items():
            path.write_text(text)
            print(f"wrote the tables of `python -m adaptive_hinf {' '.join(COMMAND)}` "
                  f"into {path.relative_to(ROOT)}")
    bad = 0
    for table in TABLES:
        print(f"\n{table.name} ({table.path.relative_to(ROOT)}): {'row':22s} {'field':22s} "
              f"{'printed':>10s} {'fresh':>14s} "
              f"{'|diff|':>9s} {'tolerance':>9s}")
        for cell in compare(table, metrics):
            print(cell)
            bad += not cell.ok
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
