"""The toolbox's version, kept in one place: the installed distribution's
metadata (``pyproject.toml``), or ``pyproject.toml`` of a source tree."""

from __future__ import annotations

import re
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

__all__ = ["__version__"]


def _find_version() -> str:
    try:
        return version("adaptive-hinf")
    except PackageNotFoundError:
        pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
        found = re.search(r'^version\s*=\s*"([^"]+)"', pyproject.read_text(encoding="utf-8"),
                          re.M) if pyproject.is_file() else None
        return found.group(1) if found else "0+unknown"


__version__ = _find_version()
