"""The README stays true: its Quick start, its table and its code."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import pytest

import readme_tables

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _section(title: str) -> str:
    m = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## )", README, re.S | re.M)
    assert m, f"README has no section {title!r}"
    return m.group(1)


def _quick_start_commands() -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)```", _section("Quick start"), re.S)
    assert len(blocks) == 1
    return [line for line in blocks[0].splitlines() if line.strip()]


def test_quick_start_holds_exactly_two_commands_and_ci_runs_the_second():
    cmds = _quick_start_commands()
    assert len(cmds) == 2
    assert "adaptive_hinf reproduce" in cmds[0]
    assert "pytest" in cmds[1] and ".[test]" in cmds[1]
    ci = (ROOT / ".ci" / "run").read_text()
    assert cmds[1] in ci.splitlines()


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
def test_readme_table_matches_a_fresh_reproduction(reproduced, table):
    """Every physical number of the README's tables against a fresh run of the command
    that printed them, within what another machine may change (tests/readme_tables.py:
    the horizon and the verdicts exactly; errors, alpha_hat and max|u| within the
    spread of the same runs at other tolerances; counts and wall times not at all)."""
    metrics, stdout = reproduced
    cells = readme_tables.compare(table, metrics)
    assert {c.row for c in cells} == set(readme_tables.fresh_metrics(table, metrics))
    assert {c.field for c in cells} == {f for f in table.columns if f}
    bad = [str(c) for c in cells if not c.ok]
    assert not bad, ("README numbers outside their tolerance (rerun "
                     "`python tests/readme_tables.py --write` if a change meant to move "
                     "them):\n" + "\n".join(bad))
    assert "max|e| last 5s" in stdout
    if table is readme_tables.GALLERY:
        assert all(c.printed == "hold" for c in cells if c.field == "verdict")


def test_write_replaces_the_tables_and_nothing_else(reproduced):
    """``python tests/readme_tables.py --write`` (the command that rewrites the tables)
    changes the README's tables and nothing else; a table it writes reads back."""
    _, stdout = reproduced
    written = readme_tables.write(stdout, README)
    for table in readme_tables.TABLES:
        assert table.block(written).group(1) in stdout
        rows = readme_tables.readme_rows(table, written)
        assert list(rows) == list(readme_tables.readme_rows(table))
    assert re.sub(r"```.*?```", "", README, flags=re.S) == re.sub(r"```.*?```", "", written,
                                                                  flags=re.S)
    # the columns left uncompared still say what they are: counts and wall times
    for table in readme_tables.TABLES:
        header = table.block(README).group(1).splitlines()[0]
        assert header.rstrip().endswith("rhs evals  wall [s]")
        for line in table.block(README).group(1).splitlines()[2:]:
            nfev, wall = line.split()[-2:]
            assert int(nfev) > 0 and float(wall) >= 0.0


def test_readme_python_blocks_run():
    code = "\n".join(re.findall(r"```python\n(.*?)```", README, re.S))
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102
    import matplotlib.pyplot as plt
    plt.close("all")
