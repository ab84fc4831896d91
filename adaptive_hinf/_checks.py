"""Argument checks shared by the toolbox: each quantity refused where it is
given, with a ValueError naming it; and the probes of a user's functions when a
block is built."""

from __future__ import annotations

import math
import warnings

import numpy as np

from ._errors import SimulationError

__all__ = ["add_entry", "remove_entry", "same_entry", "check_integer", "check_positive",
           "check_finite", "check_name", "as_real_array",
           "check_params", "check_state_names", "probe_states", "probe_plant",
           "is_domain_error", "MAX_ORDER", "PARAM_RULES", "DOMAIN_ERRORS", "SHAPE_WORDS"]


#: The largest order n of a plant, a reference or a design (a guard against a
#: typo such as 10**6 that would allocate n x n matrices).
MAX_ORDER = 1000


def check_integer(value, what: str, minimum: int | None = None,
                  maximum: int | None = None) -> int:
    """``value`` as an ``int``: an integer (not a bool) within
    ``[minimum, maximum]``; a ValueError naming ``what`` otherwise."""
    integer = not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer))
    if minimum is not None and maximum is not None:
        if not (integer and minimum <= value <= maximum):
            raise ValueError(f"{what} must be an integer in {minimum}..{maximum}, got {value!r}")
    elif not integer or (minimum is not None and value < minimum):
        bound = "" if minimum is None else f" >= {minimum}"
        raise ValueError(f"{what} must be an integer{bound}, got {value!r}")
    elif maximum is not None and value > maximum:
        raise ValueError(f"{what} must be an integer <= {maximum}, got {value!r}")
    return int(value)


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


def _rule_fraction(value, what):
    v = check_positive(value, what, allow_zero=True)
    if v > 1:
        raise ValueError(f"{what} must be in [0, 1], got {value!r}")
    return v


def _rule_alpha_max(value, what):
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value == math.inf:
        return math.inf
    return check_positive(value, what)


#: What each block parameter (by the name after the block's) must be.
PARAM_RULES = {
    "gamma": check_positive, "leakage": lambda v, w: check_positive(v, w, allow_zero=True),
    "alpha_max": _rule_alpha_max,
    "delta1": check_positive, "delta2": check_positive, "r": check_positive,
    "sigma1": lambda v, w: check_positive(v, w, allow_zero=True),
    "sigma2": lambda v, w: check_positive(v, w, allow_zero=True),
    "smoothing_floor": _rule_fraction,
    "frequency": check_positive, "decay": lambda v, w: check_positive(v, w, allow_zero=True),
    "epsilon": check_positive,
}


def check_params(params, known) -> dict:
    """Check parameter overrides given at simulation time against the system's
    parameters ``known`` (a dict): every key must exist, every value obey the
    rule of its parameter (finite real numbers at least); ``ValueError``
    naming the key otherwise."""
    if params is None:
        return {}
    if not isinstance(params, dict):
        raise ValueError(f"params must be a dict of '<block>.<parameter>': value, "
                         f"got {type(params).__name__}")
    out = {}
    for key, value in params.items():
        if key not in known:
            raise ValueError(f"params: unknown parameter {key!r}; the system's parameters "
                             f"are {sorted(known)}")
        if not isinstance(known[key], (int, float, np.floating, np.integer)):
            out[key] = value      # a non-numeric parameter: the block's own business
            continue
        rule = PARAM_RULES.get(key.rsplit(".", 1)[-1], check_finite)
        out[key] = rule(value, key)
    return out


#: Errors a user's function may raise at one particular state without being wrong:
#: a division by zero, an overflow, a math domain error (ValueError), a
#: SimulationError of its own.  ValueErrors that speak of shapes
#: (:data:`SHAPE_WORDS`) are mistakes of signature all the same (numpy's
#: broadcasting, unpacking X).
DOMAIN_ERRORS = (ArithmeticError, ValueError, SimulationError)


SHAPE_WORDS = ("broadcast", "shape", "dimension", "not aligned", "unpack",
               "array element with a sequence")


def probe_states(n: int) -> tuple[np.ndarray, ...]:
    """The states a user's function is tried at: 0, then two nonzero ones (a
    function singular at 0 is tried again away from it)."""
    return (np.zeros(n), np.full(n, 0.1), np.linspace(0.3, -0.2, n))


def is_domain_error(exc: BaseException) -> bool:
    """Whether ``exc`` is a domain error of the function at that state (not a
    mistake of signature or shape)."""
    return isinstance(exc, DOMAIN_ERRORS) and not (
        isinstance(exc, ValueError) and not isinstance(exc, SimulationError)
        and any(w in str(exc) for w in SHAPE_WORDS))


def probe_plant(f, g, n: int) -> None:
    """Call ``f(X, t)`` and ``g(X, t)`` at test states of length n and t = 0 and
    refuse a mistake of signature (an error that is not a domain error at that
    state) or a result that is not a real scalar, naming the function."""
    of_x = f"(X the state vector of length n = {n}, t the time in s)"
    for fname, fn in (("f", f), ("g", g)):
        for X in probe_states(n):
            try:
                with np.errstate(all="ignore"):
                    value = fn(X.copy(), 0.0)
            except Exception as exc:   # noqa: BLE001 - judged below
                if is_domain_error(exc):
                    continue           # singular at this state: try the next one
                raise ValueError(
                    f"{fname}(X, t) raised {type(exc).__name__}: {exc} at X = {X.tolist()}, "
                    f"t = 0.0 {of_x}; write it as {fname}(X, t) with the state first "
                    f"(is it {fname}(t, X)?) for a plant of order {n}") from exc
            if not (np.ndim(value) == 0 and np.asarray(value).dtype.kind in "iuf"):
                raise ValueError(f"{fname}(X, t) must return a real scalar (a float) {of_x}, "
                                 f"got {type(value).__name__} {value!r}"[:300])
            break


def check_state_names(states, n: int) -> list[str]:
    """``states`` as a list of n distinct signal names (no '.')."""
    if isinstance(states, str) or not isinstance(states, (list, tuple)):
        raise ValueError(f"states must be a list of {n} signal names, got {states!r}")
    states = list(states)
    if len(states) != n:
        raise ValueError(f"states must name {n} signals, got {len(states)}")
    if not all(isinstance(s, str) and s and "." not in s for s in states):
        raise ValueError(f"states must be non-empty strings without '.', got {states!r}")
    if len(set(states)) != n:
        raise ValueError(f"states must be distinct, got {states!r}")
    return states


# --- the registries: one rule for adding and removing an entry -------------------------

def same_entry(a, b) -> bool:
    """Whether two entries of a registry are equal: ``==``, or for entries of one
    type with attributes (dataclasses that compare by identity), equal
    attributes; attributes holding distinct arrays count as different."""
    if a is b:
        return True
    try:
        if a == b:
            return True
        return type(a) is type(b) and hasattr(a, "__dict__") and bool(vars(a) == vars(b))
    except ValueError:          # an array of several values has no truth value
        return False


def add_entry(registry: dict, name: str, entry, what: str, replace: bool):
    """Register ``entry`` under ``name``: a different entry registered already is
    refused unless ``replace`` (which keeps its place in the order); an equal one
    is kept and returned, so that running a definition twice changes nothing."""
    if name in registry and not replace:
        if same_entry(registry[name], entry):
            return registry[name]
        raise ValueError(f"a different {what} {name!r} is registered already; pass "
                         "replace=True to replace it")
    registry[name] = entry
    return entry


def remove_entry(registry: dict, name, what: str):
    """Remove and return the entry registered under ``name``; a ValueError listing
    the registered names when there is none."""
    if not isinstance(name, str) or name not in registry:
        known = ", ".join(repr(k) for k in registry)
        raise ValueError(f"no {what} {name!r} is registered (registered: {known})")
    return registry.pop(name)

