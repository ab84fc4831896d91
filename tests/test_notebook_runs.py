"""The notebooks' test harness (notebooks/conftest.py): their environment and the
kernel-start retry."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def harness():
    # loaded under a name of its own: pytest loads it as ``conftest`` for the notebooks
    spec = importlib.util.spec_from_file_location(
        "notebooks_harness", ROOT / "notebooks" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class _Run:
    """Stands in for nbmake's NotebookRun: fails with the given errors, then passes."""

    filename = Path("demo.ipynb")

    def __init__(self, errors):
        self.errors = list(errors)
        self.calls = 0

    def execute(self):
        self.calls += 1
        if self.errors:
            raise self.errors.pop(0)
        return "result"


def _retrying(harness, run):
    return harness.with_kernel_start_retry(type(run).execute)(run)


def test_a_kernel_that_dies_while_it_starts_is_started_again(harness, capsys):
    run = _Run([RuntimeError("Kernel died before replying to kernel_info"),
                RuntimeError("Kernel didn't respond in 60 seconds")])
    assert _retrying(harness, run) == "result" and run.calls == 3
    err = capsys.readouterr().err
    assert "demo.ipynb: the kernel failed to start" in err and "attempt 3 of 3" in err


def test_the_retry_gives_up_after_three_attempts(harness):
    run = _Run([RuntimeError("Kernel died before replying to kernel_info")] * 3)
    with pytest.raises(RuntimeError, match="kernel_info"):
        _retrying(harness, run)
    assert run.calls == 3


@pytest.mark.parametrize("error", [RuntimeError("Kernel died"), ValueError("a cell failed")],
                         ids=["dies-after-start", "other-error"])
def test_any_other_failure_is_reported_at_once(harness, error):
    run = _Run([error])
    with pytest.raises(type(error), match=str(error)):
        _retrying(harness, run)
    assert run.calls == 1


def test_the_retry_is_installed_once_on_nbmake(harness):
    from nbmake.nb_run import NotebookRun

    harness.pytest_configure(None)
    installed = NotebookRun.execute
    assert installed._retries_kernel_start
    harness.pytest_configure(None)
    assert NotebookRun.execute is installed


def test_the_notebooks_run_reduced_with_a_fault_handler(harness):
    import os

    # set when notebooks/conftest.py is loaded, before any kernel starts (setdefault:
    # ADAPTIVE_HINF_NOTEBOOKS=full in the environment makes the full-size outputs)
    assert os.environ["ADAPTIVE_HINF_NOTEBOOKS"] in ("reduced", "full")
    assert os.environ["PYTHONFAULTHANDLER"] == "1"
    assert harness.collect_ignore == ["conftest.py"]
