"""The names of signals and parameters shared by every block of the toolbox."""

from __future__ import annotations

from collections.abc import Iterable

__all__ = ["state_names", "reference_names", "param_key", "param_keys"]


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
