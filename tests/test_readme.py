"""The README stays true: its Quick start, its table and its code."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import matplotlib
import pytest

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


def _readme_table() -> dict:
    block = re.search(r"```\nscenario .*?```", README, re.S).group(0)
    rows = {}
    for line in block.splitlines()[3:-1]:
        name, *vals = line.split()
        rows[name] = vals
    return rows


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """Run the first Quick start command's job (without figures) in a subprocess."""
    out = tmp_path_factory.mktemp("results")
    proc = subprocess.run(
        [sys.executable, "-m", "adaptive_hinf", "reproduce", "--out", str(out),
         "--no-plots"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "metrics.json").read_text()), proc.stdout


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


def test_readme_table_matches_a_fresh_reproduction(reproduced):
    """Every deterministic number of the README's table, to its printed digits."""
    metrics, stdout = reproduced
    table = _readme_table()
    assert set(table) == set(metrics["scenarios"])
    for name, vals in table.items():
        m = metrics["scenarios"][name]
        T, emax, erms, alpha, umax, nfev, _wall = vals
        assert float(T) == m["T"]
        assert f"{m['max_abs_error_last_5s']:.3e}" == emax, name
        assert f"{m['rms_error']:.3e}" == erms, name
        assert f"{m['alpha_hat_final']:.4f}" == alpha, name
        assert f"{m['max_abs_u']:.3f}" == umax, name
        assert int(nfev) == m["rhs_evaluations"], name
    assert "max|e| last 5s" in stdout


def test_readme_python_blocks_run():
    code = "\n".join(re.findall(r"```python\n(.*?)```", README, re.S))
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102
    import matplotlib.pyplot as plt
    plt.close("all")
