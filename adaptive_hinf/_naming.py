"""Signal and parameter naming shared by every block of the toolbox."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable

import numpy as np

__all__ = ["state_names", "reference_names", "param_key", "param_keys",
           "check_positive", "check_finite", "check_name", "as_real_array",
           "SimulationError"]


def state_names(n: int, prefix: str = "x") -> list[str]:
    """Names of an n-dimensional state vector, ``['x[0]', ..., 'x[n-1]']``."""
    return [f"{prefix}[{i}]" for i in range(n)]


def reference_names(n: int) -> list[str]:
    """Names of a reference and its derivatives up to order n,
    ``['yr[0]', ..., 'yr[n]']`` where ``yr[k]`` is the k-th derivative."""
    return [f"yr[{k}]" for k in range(n + 1)]


def param_key(name: str, param: str) -> str:
    """Key of a block parameter: ``'<block name>.<parameter>'``.

    python-control 0.10.2 merges the parameters of all blocks of an
    interconnection into one dictionary, the last block winning on a shared
    key.  Prefixing every key with the block's name keeps each block's
    values its own.
    """
    return f"{name}.{param}"


def param_keys(name: str, params: Iterable[str]) -> dict[str, str]:
    """Map each parameter to its block-prefixed key."""
    return {p: param_key(name, p) for p in params}


def check_finite(value, what: str) -> float:
    """Return ``value`` as a finite float, or raise ``ValueError`` naming ``what``.

    A bool is refused (``True`` is not a number one means to pass), and so is
    anything that is not a real scalar (a string, None, a complex number, an
    array).
    """
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{what} must be a real number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{what} must be a real number, got {value!r}") from None
    if isinstance(value, str):
        raise ValueError(f"{what} must be a real number, got the string {value!r}")
    if not math.isfinite(v):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return v


def check_positive(value, what: str, allow_zero: bool = False) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` naming ``what``."""
    if isinstance(value, (bool, np.bool_, str)):
        raise ValueError(f"{what} must be a real number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{what} must be a real number, got {value!r}") from None
    ok = v >= 0 if allow_zero else v > 0
    if not (ok and v < float("inf")):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{what} must be finite and {bound}, got {value!r}")
    return v


def check_name(name, what: str = "name") -> str:
    """Return a block name, or raise ``ValueError``: a non-empty string
    without ``'.'`` (python-control's separator of block and signal)."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"{what} must be a non-empty string, got {name!r}")
    if "." in name:
        raise ValueError(f"{what} must not contain '.', got {name!r}")
    return name


def as_real_array(value, what: str) -> np.ndarray:
    """``value`` as a float array, or ``ValueError`` naming ``what`` when it is
    not an array of real numbers (strings, None, complex, ragged lists).
    Finiteness is left to the caller, which knows the shape it needs."""
    if value is None or isinstance(value, str):
        raise ValueError(f"{what} must be an array of real numbers, got {value!r}")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", np.exceptions.ComplexWarning)
            arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError, np.exceptions.ComplexWarning):
        raise ValueError(f"{what} must be an array of real numbers, got {value!r}") from None
    return arr


class SimulationError(RuntimeError):
    """A simulation could not go on; the message names the time, the
    offending quantity and the state."""
