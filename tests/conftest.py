"""Shared fixtures: the paper's scenarios, simulated once per test session.

The simulations use the toolbox's default solver settings (LSODA,
rtol=1e-6, atol=1e-9, 2001 uniform samples), i.e. exactly what a user gets
from ``Scenario.simulate()``.  Each costs about 0.7 s (cart, 20 s) or 1.5 s
(Genesio-Tesi, 60 s), so they are shared by every test that needs them.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

import adaptive_hinf as ah

# Not a module to collect (``--doctest-modules``): beside notebooks/conftest.py, pytest
# would import it as a second module named ``conftest`` and refuse it.
collect_ignore = ["conftest.py"]

# In CI the property tests draw the same examples every run, so that a run is
# reproducible; locally they explore new examples each time.
settings.register_profile("ci", derandomize=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


def _xdist_group(name: str) -> str | None:
    """The worker group of a test module: tests that share a build which writes into
    the source tree run on one worker together, so that it is built once and no two
    builds write into the same place at once (``docs/examples``, ``build/``)."""
    if name.startswith("test_docs"):
        return "docs"       # one built site, a session fixture of tests/test_docs.py
    if name == "test_package.py":
        return "package"    # one wheel and sdist, built in the source tree
    return None


def pytest_collection_modifyitems(config, items):
    """The suite runs on every core (``-n auto --dist loadgroup`` in pyproject.toml's
    addopts); see :func:`_xdist_group` for the tests kept on one worker."""
    for item in items:
        group = _xdist_group(item.path.name)
        if group:
            item.add_marker(pytest.mark.xdist_group(group))


def pytest_report_header(config):
    """What the run ran with, so that a red run says what moved: the releases of the
    numerical dependencies, the processor and the SIMD kernels numpy dispatches to
    (the last bits of ``sin``, ``cos`` and powers, and with them an adaptive
    integrator's step count, follow the processor family)."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    def ver(name):
        try:
            return version(name)
        except PackageNotFoundError:
            return "not installed"

    deps = ", ".join(f"{name} {ver(name)}"
                     for name in ("numpy", "scipy", "control", "matplotlib", "numba"))
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            cpu = next((line.split(":", 1)[1].strip() for line in info
                        if line.startswith("model name")), cpu)
    except OSError:
        pass
    try:
        from numpy._core._multiarray_umath import __cpu_features__
        simd = " ".join(k for k, v in __cpu_features__.items()
                        if v and k.startswith(("AVX", "FMA", "X86_V", "NEON", "ASIMD", "SVE")))
    except ImportError:
        simd = "unknown"
    return [f"adaptive_hinf suite with {deps}",
            f"processor: {cpu} ({platform.machine()}); numpy SIMD: {simd or 'baseline only'}; "
            f"python {platform.python_version()}"]


@pytest.fixture(scope="session")
def cart_case1_rho1():
    s = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
    return s, s.simulate()


@pytest.fixture(scope="session")
def cart_case1_rho03():
    s = ah.paper.cart_pendulum_scenario(case=1, rho=0.3)
    return s, s.simulate()


@pytest.fixture(scope="session")
def cart_case2_rho03():
    s = ah.paper.cart_pendulum_scenario(case=2, rho=0.3)
    return s, s.simulate()


@pytest.fixture(scope="session")
def genesio_tesi_run():
    s = ah.paper.genesio_tesi_scenario()
    return s, s.simulate()
