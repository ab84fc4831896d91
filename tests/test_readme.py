"""The README and the pages that took over its manual stay true.

The README is the front page: its Quick start (exactly two commands, the second the one
CI runs), its example, its links.  The sections it held until it became a front page
live in ``docs/``: the tables of results (``docs/reproduction.md``,
``docs/gallery_plants.md``, held to a fresh run by ``tests/readme_tables.py``) and the
code blocks (run here page by page).
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import pytest

import readme_tables

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
README = (ROOT / "README.md").read_text()

#: The pages that hold the README's former code blocks, with how many each took (the
#: tour: 2, composition and a plant of one's own: 2, the plant library, the sweeps,
#: the comparison: 1 each); the other pages' blocks run too.
FORMER_README_BLOCKS = {"getting_started.md": 2, "practical.md": 2, "gallery_plants.md": 1,
                        "sweeps.md": 1, "comparison.md": 1}


def _section(title: str, text: str = README) -> str:
    m = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert m, f"no section {title!r}"
    return m.group(1)


def _commands(section: str) -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)```", section, re.S)
    assert len(blocks) == 1
    return [line for line in blocks[0].splitlines() if line.strip()]


def _quick_start_commands() -> list[str]:
    return _commands(_section("Quick start"))


def _python_blocks(text: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", text, re.S | re.M)


def test_quick_start_holds_exactly_two_commands_and_ci_runs_the_second():
    cmds = _quick_start_commands()
    assert len(cmds) == 2
    assert "adaptive_hinf reproduce" in cmds[0]
    assert "pytest" in cmds[1] and ".[test]" in cmds[1]
    ci = (ROOT / ".ci" / "run").read_text()
    assert cmds[1] in ci.splitlines()


def test_getting_started_gives_the_quick_start_commands():
    page = (DOCS / "getting_started.md").read_text()
    assert _commands(_section("Install and run", page)) == _quick_start_commands()


def test_readme_is_a_front_page_whose_links_resolve():
    """Under 200 lines; every relative link (docs pages as their .md sources, the
    notebooks, CITATION.cff, the figure) names a file of the repository; every notebook
    and every narrative page of the docs' toctree is linked; no page includes a slice of
    the README any more (one home for each text)."""
    assert len(README.splitlines()) < 200
    targets = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", README)
    relative = [t for t in targets if "://" not in t]
    missing = [t for t in relative if not (ROOT / t).is_file()]
    assert not missing, missing
    notebooks = {f"notebooks/{nb.name}" for nb in (ROOT / "notebooks").glob("*.ipynb")}
    assert notebooks <= set(relative), notebooks - set(relative)
    toctree = re.search(r"```\{toctree\}\n(.*?)```", (DOCS / "index.md").read_text(), re.S)
    pages = [line.strip() for line in toctree.group(1).splitlines()
             if line.strip() and not line.startswith(":") and "/" not in line]
    assert {f"docs/{p}.md" for p in pages} <= set(relative), pages
    for page in DOCS.glob("*.md"):
        assert "README.md" not in page.read_text(), f"{page.name} includes the README"
    assert "docs-" not in "".join(re.findall(r"<!--.*?-->", README, re.S))


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """Run the first Quick start command's job, with the gallery and without figures
    (``python -m adaptive_hinf reproduce --no-plots --gallery``), in a subprocess."""
    return readme_tables.run_command(tmp_path_factory.mktemp("results"))


def test_metrics_json_has_every_scenario_and_field(reproduced):
    metrics, _ = reproduced
    names = {"cart_pendulum_case1_rho1", "cart_pendulum_case1_rho0.3",
             "cart_pendulum_case2_rho1", "cart_pendulum_case2_rho0.3",
             "genesio_tesi", "genesio_tesi_paper_P"}
    assert set(metrics["scenarios"]) == names
    fields = {"T", "max_abs_error_last_5s", "rms_error", "alpha_hat_final", "max_abs_u",
              "rhs_evaluations", "wall_time_s"}
    for m in metrics["scenarios"].values():
        assert set(m) == fields


@pytest.mark.parametrize("table", readme_tables.TABLES, ids=lambda t: t.name)
def test_docs_table_matches_a_fresh_reproduction(reproduced, table):
    """Every physical number of the tables of results (docs/reproduction.md, the
    paper's six scenarios; docs/gallery_plants.md, the plant library) against a fresh
    run of the command that printed them, within what another machine may change
    (tests/readme_tables.py: the horizon and the verdicts exactly; errors, alpha_hat and
    max|u| within the spread of the same runs at other tolerances; counts and wall
    times not at all)."""
    metrics, stdout = reproduced
    cells = readme_tables.compare(table, metrics)
    assert {c.row for c in cells} == set(readme_tables.fresh_metrics(table, metrics))
    assert {c.field for c in cells} == {f for f in table.columns if f}
    bad = [str(c) for c in cells if not c.ok]
    assert not bad, (f"{table.path.name}: numbers outside their tolerance (rerun "
                     "`python tests/readme_tables.py --write` if a change meant to move "
                     "them):\n" + "\n".join(bad))
    assert "max|e| last 5s" in stdout
    if table is readme_tables.GALLERY:
        assert all(c.printed == "hold" for c in cells if c.field == "verdict")


def test_write_replaces_the_tables_and_nothing_else(reproduced):
    """``python tests/readme_tables.py --write`` (the command that rewrites the tables)
    changes the tables on their pages and nothing else; a table it writes reads back."""
    _, stdout = reproduced
    written = readme_tables.write(stdout)
    assert set(written) == {t.path for t in readme_tables.TABLES}
    for table in readme_tables.TABLES:
        assert table.block(written[table.path]).group(1) in stdout
        rows = readme_tables.readme_rows(table, written[table.path])
        assert list(rows) == list(readme_tables.readme_rows(table))
    for path, text in written.items():
        before = path.read_text()
        assert re.sub(r"```.*?```", "", before, flags=re.S) == re.sub(r"```.*?```", "", text,
                                                                      flags=re.S)
    # the columns left uncompared still say what they are: counts and wall times
    for table in readme_tables.TABLES:
        block = table.block(table.path.read_text()).group(1)
        header = block.splitlines()[0]
        assert header.rstrip().endswith("rhs evals  wall [s]")
        for line in block.splitlines()[2:]:
            nfev, wall = line.split()[-2:]
            assert int(nfev) > 0 and float(wall) >= 0.0


def _run(code: str, name: str) -> None:
    namespace: dict = {"__name__": "__docs__"}
    exec(compile(code, name, "exec"), namespace)  # noqa: S102
    import matplotlib.pyplot as plt
    plt.close("all")


def test_readme_python_blocks_run():
    blocks = _python_blocks(README)
    assert blocks, "the README has no example"
    _run("\n".join(blocks), "README.md")


def _docs_pages_with_code() -> list[str]:
    return sorted(p.name for p in DOCS.glob("*.md") if _python_blocks(p.read_text()))


def test_the_former_readme_blocks_are_on_their_pages():
    for page, count in FORMER_README_BLOCKS.items():
        assert len(_python_blocks((DOCS / page).read_text())) >= count, page
    assert set(FORMER_README_BLOCKS) <= set(_docs_pages_with_code())


@pytest.mark.parametrize("page", _docs_pages_with_code())
def test_docs_python_blocks_run(page, tmp_path, monkeypatch):
    """Each page's python blocks, in order, in one namespace per page (a page's blocks
    build on each other, as a reader runs them), in a scratch directory (a block may
    write files, e.g. the C code of docs/deploy.md)."""
    monkeypatch.chdir(tmp_path)
    _run("\n".join(_python_blocks((DOCS / page).read_text())), f"docs/{page}")
