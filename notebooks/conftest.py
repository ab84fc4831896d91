"""The notebook runs (nbmake): their environment, and a kernel that dies while it
starts is started again.

The kernels nbmake starts inherit this process's environment, set here before any of
them starts:

* ``ADAPTIVE_HINF_NOTEBOOKS=reduced``: each notebook runs its long sweeps and tuning
  at a reduced size.  Their stored outputs, which the documentation shows, are the
  full-size runs: ``ADAPTIVE_HINF_NOTEBOOKS=full python -m pytest --nbmake
  --overwrite notebooks/NAME.ipynb`` (CONTRIBUTING.md);
* ``PYTHONFAULTHANDLER=1``: a kernel that dies on a signal prints its threads'
  stacks into the item's captured stderr, so that a kernel's death says where.

jupyter_client picks the kernel's five TCP ports in this process (bind to port 0,
read the number, close), writes them to the connection file and starts the kernel,
which binds them once it has imported ipykernel: seconds later on a loaded machine.
A port that any other process takes in that window (another kernel's ports, any
outgoing connection's ephemeral port) stops the kernel in ``init_sockets`` with
``ZMQError: Address already in use``, and nbclient raises "Kernel died before
replying to kernel_info" (or, for the iopub port, the kernel hangs and nbclient
raises "Kernel didn't respond in 60 seconds"), which nbmake reports as
"NBMAKE INTERNAL ERROR".  jupyter_client documents the race (LocalPortCache,
jupyter/jupyter_client#487).  No cell has run when either error is raised, so the
notebook cannot have caused it, and the run is repeated in a fresh kernel (at most
twice, saying so on stderr).  Any other failure, including every failure after the
kernel replied, is reported as it is.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("ADAPTIVE_HINF_NOTEBOOKS", "reduced")
os.environ.setdefault("PYTHONFAULTHANDLER", "1")

# Not a module to collect (``--doctest-modules``): it would be imported as ``conftest``
# beside tests/conftest.py, and pytest refuses two modules of one name.
collect_ignore = ["conftest.py"]

_STARTUP_FAILURES = ("Kernel died before replying to kernel_info", "Kernel didn't respond in ")
_ATTEMPTS = 3


def with_kernel_start_retry(execute):
    """``execute`` (nbmake's ``NotebookRun.execute``) run again, at most
    ``_ATTEMPTS`` times in all, when it fails with one of ``_STARTUP_FAILURES``."""

    def execute_with_kernel_start_retry(self):
        for attempt in range(1, _ATTEMPTS + 1):
            try:
                return execute(self)
            except RuntimeError as exc:
                if attempt == _ATTEMPTS or not str(exc).startswith(_STARTUP_FAILURES):
                    raise
                print(f"{self.filename.name}: the kernel failed to start ({exc}); "
                      f"starting a fresh kernel (attempt {attempt + 1} of {_ATTEMPTS})",
                      file=sys.stderr)

    execute_with_kernel_start_retry._retries_kernel_start = True
    return execute_with_kernel_start_retry


def pytest_configure(config):
    try:
        from nbmake.nb_run import NotebookRun
    except ImportError:
        return
    if not getattr(NotebookRun.execute, "_retries_kernel_start", False):
        NotebookRun.execute = with_kernel_start_retry(NotebookRun.execute)
