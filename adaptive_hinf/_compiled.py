"""The fused right-hand side compiled with numba (the ``fast`` extra).

:func:`compile_loop` asks the fuser for the lines of a
:class:`~adaptive_hinf._fused.FusedSystem` (``fused.parts``, a
:class:`~adaptive_hinf._fused.FusedParts`: the same per-block lines, in the
same order, as the Python fused code) written with its own naming of the
blocks' constants and stops (:meth:`FusedParts.code
<adaptive_hinf._fused.FusedParts.code>`), and makes a module of three functions,

* ``rhs(t, x, k) -> dx``, called by :func:`scipy.integrate.odeint` directly
  (``args=(k,)``), so that no Python runs between LSODA's steps;
* ``deriv(t, x, k, dx)``, the same lines writing into ``dx``, with numpy's
  error model, stepped by the compiled BDF of :mod:`adaptive_hinf._stiff`
  (:meth:`CompiledLoop.integrate`, :meth:`CompiledLoop.integrate_many`), which
  takes it by its address as a first-class function, so that the integrator
  is compiled once per machine rather than once per loop;
* ``outputs_all(ts, xs, k) -> y`` at every sample,

compiled by ``numba.njit``.  The generated code is never parsed again: the
fuser writes every constant reference through the compiler's naming
callback, which gives

* for a number (or a 1-D array of numbers), a read of the array ``k``:
  ``k[<index>]`` (``k[<start>:<stop>]``), so that a change of parameters does
  not recompile;
* for a function, the name of a global of the module bound to a numba
  function: the user's own ``numba.njit`` functions as they are, and a plain
  Python function (a user's ``f(X, t)``, ``g(X, t)``, the bounds' ``L``,
  ``phi``, ``b`` and the ``evaluate`` combining them, a reference's or a
  disturbance's ``fun``, a :class:`~adaptive_hinf._codegen.ScalarFunction`
  the fuser did not write out, a :func:`functools.partial` of one) given to
  ``numba.njit`` (:func:`jit_function`, once per function object in the
  process), with the plain Python functions it calls through its globals or
  closure variables compiled the same way.

A block's declared stops (:attr:`BlockCode.stops
<adaptive_hinf._codegen.BlockCode>`: ``b(X) <= 0`` in a controller, a state
outside a plant's domain) are written by the compiler's stop callback: every
such call becomes ``return _stop(1, t, x, k)`` in ``rhs`` (and
``_stop(1, t, x, k); continue`` in ``outputs_all``), whatever the block.  The
module imports the names templates may use from
:data:`adaptive_hinf._codegen.MATH` (the functions of ``MATH_FUNCTIONS`` from
:mod:`math`, the constants of ``MATH_CONSTANTS``, ``np``, ``_array`` as
``np.array``).

``k`` holds the evaluation count, the budget and the error record in its
header (the indices of :mod:`adaptive_hinf._errors`: ``k[K_ERROR]`` the error
code, 1: a block's own stop; 2: the budget is used up; 3: a non-finite
derivative; ``k[K_TIME]`` its time and ``k[K_HEADER:K_HEADER + nx]`` its state).  On
an error the compiled rhs returns NaN (at once on every later call), LSODA
gives up, and :meth:`CompiledLoop.raise_error` evaluates the Python fused rhs
at the recorded (t, x) to raise the very message the Python path raises.
After the constants, ``k`` holds ``deriv``'s cache of its terms of time alone
(:func:`_time_only`; :attr:`CompiledLoop.time_slots` slots, NaN until the first
call), which the integrator's many evaluations at one time read instead of
computing them again.

numba compiles a function for the argument types of its first call, so a
function it cannot type (a call of a Python-only library) fails only then:
:func:`compile_loop` compiles ``rhs`` and ``outputs_all`` for the types
odeint gives them at once, and on a failure names the block, the function
(its ``__qualname__``) and the first line of numba's error, and returns no
loop (the caller runs the Python right-hand side).  numba freezes the values
of the globals and closure variables a function reads when it compiles it;
a function whose referenced globals or closure variables have been rebound
since is compiled again.

numba caches compiled functions by source file, and cannot cache functions
made by ``exec``: the module is written to a file named by the SHA-256 of its
source in the cache directory (``$ADAPTIVE_HINF_CACHE``, else
``~/.cache/adaptive_hinf``) and imported from there, so a second process finds
numba's cache beside it.  The source holds the structure of the loop only
(and the literals of the blocks' templates, fixed when a block is built), so
the file name changes exactly when the compiled code would.  A loop calling
functions (the user's, compiled or not by numba) is compiled without numba's
disk cache: they are not part of the source.

The constants are read in the order :attr:`CompiledLoop.plan` records, so
that another loop of the same :func:`structure` (another build of a
scenario, other parameter values) runs on the same module with its own
constants (:meth:`CompiledLoop.with_constants`).

What is not compiled (:func:`compile_loop` returns the reason): a loop with
external inputs; a block called through its own python-control functions
(a :class:`control.NonlinearIOSystem` that is not one of the toolbox's, a
nested interconnection: they take python-control's parameter dictionary);
a block constant that is not a number, a 1-D array of numbers or a function
(e.g. a matrix of a :class:`control.StateSpace` block that does not reduce to
scalar code); a function numba cannot compile.
"""

from __future__ import annotations

import ast
import builtins
import dataclasses
import functools
import hashlib
import importlib
import importlib.util
import inspect
import math
import os
import re
import sys
import tempfile
import textwrap
import time
import types
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._codegen import MATH, MATH_CONSTANTS, MATH_FUNCTIONS, ScalarFunction, _indent
from ._errors import K_BUDGET, K_COUNT, K_ERROR, K_HEADER, K_TIME, SimulationError, budget_error
from ._fused import FusedParts, _inlined, block_code, python_constant

__all__ = ["CompiledLoop", "compile_loop", "cache_dir", "jit_function", "numba_available"]



def numba_available() -> bool:
    """Whether numba can be imported (the ``fast`` extra)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def cache_dir() -> Path:
    """Where the generated modules (and numba's cache beside them) live."""
    root = os.environ.get("ADAPTIVE_HINF_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "adaptive_hinf"


@dataclass
class CompiledLoop:
    """A loop compiled by :func:`compile_loop`.

    Attributes
    ----------
    rhs, outputs_all : numba dispatchers
        See the module docstring.
    constants : numpy.ndarray
        The template of ``k`` (header zeros, then the constants).
    nx : int
        Number of states.
    path : pathlib.Path
        The generated module.
    cached : bool
        Whether numba's disk cache is used.
    compile_time_s : float
        Seconds spent compiling (or loading from the cache) in this process, 0
        once loaded.
    """

    rhs: Callable
    outputs_all: Callable
    constants: np.ndarray
    nx: int
    path: Path
    cached: bool
    compile_time_s: float = 0.0
    module: Any = None
    plan: tuple = ()
    structure: tuple = ()
    #: the number of slots of ``deriv``'s cache of its terms of time alone, after
    #: the constants (the time first, NaN until the first call: :func:`_time_only`)
    time_slots: int = 0

    def with_constants(self, constants: list[dict]) -> CompiledLoop | None:
        """This loop with the blocks' constants ``constants`` (one dict per
        block, from :func:`structure`), read in the order of :attr:`plan`;
        None when they do not fit it (the size of an array constant, a
        function constant that is not the one compiled in)."""
        values: list[float] = []
        for block, tok, size, fn in self.plan:
            value = constants[block].get(tok)
            if size < 0:
                if value is not fn:
                    return None
                continue
            try:
                arr = np.asarray(value, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                return None
            if arr.size != size:
                return None
            values.extend(arr.tolist())
        return dataclasses.replace(
            self, constants=_constants(self.nx, values, self.time_slots), compile_time_s=0.0)

    def prepare_integrator(self) -> float:
        """Compile the loop's ``deriv`` for :mod:`adaptive_hinf._stiff` and
        load the integrator (or load both from numba's cache); the seconds it
        took, 0 once done in this process."""
        module = self.module
        if getattr(module, "_integrator_ready", False):
            return 0.0
        start = time.perf_counter()
        from . import _stiff

        module.deriv.compile(_stiff.DERIV_SIGNATURE.args)
        module._deriv_fn = _function_address(module.deriv, _stiff.DERIV_SIGNATURE)
        module._integrator_ready = True
        return time.perf_counter() - start

    def integrate(self, ts: np.ndarray, x0: np.ndarray, k: np.ndarray, rtol: float,
                  atol: float, max_step: float = math.inf
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One run on the compiled BDF (:func:`adaptive_hinf._stiff.solve`):
        the states at ``ts`` (shape ``(ts.size, nx)``), the ``info`` record and
        the state at the time reached.  Call :meth:`prepare_integrator` first."""
        from ._stiff import INFO_SIZE, solve, work_size

        xs = np.full((ts.size, self.nx), np.nan)
        info = np.zeros(INFO_SIZE)
        y = np.empty(self.nx)
        solve(self.module._deriv_fn, np.ascontiguousarray(ts, dtype=float),
              np.ascontiguousarray(x0, dtype=float), k, float(rtol), float(atol),
              float(max_step), xs, info, y, np.empty(work_size(self.nx)),
              np.empty(self.nx, dtype=np.int64))
        return xs, info, y

    def integrate_many(self, ts: np.ndarray, x0s: np.ndarray, ks: np.ndarray, rtol: float,
                       atol: float, max_step: float = math.inf
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Runs of the loop, one per row of ``x0s`` and of ``ks`` (each row a
        :meth:`fresh_constants` array of a loop of this structure, written in
        place), integrated in one compiled call over the machine's cores
        (:func:`adaptive_hinf._stiff.solve_many`): the states (shape
        ``(runs, ts.size, nx)``), the ``info`` records and the states at the
        times reached (one row per run).  Call :meth:`prepare_integrator` first."""
        from ._stiff import INFO_SIZE, solve_many

        runs = x0s.shape[0]
        xs = np.full((runs, ts.size, self.nx), np.nan)
        infos = np.zeros((runs, INFO_SIZE))
        ends = np.zeros((runs, self.nx))
        solve_many(self.module._deriv_fn, np.ascontiguousarray(ts, dtype=float),
                   np.ascontiguousarray(x0s, dtype=float), ks, float(rtol), float(atol),
                   float(max_step), xs, infos, ends)
        return xs, infos, ends

    def fresh_constants(self, budget: float) -> np.ndarray:
        k = self.constants.copy()
        k[K_BUDGET] = budget
        return k

    def raise_error(self, k: np.ndarray, system, fused) -> None:
        """Raise the Python path's error for the record in ``k`` (no-op without one)."""
        code = int(k[K_ERROR])
        if code == 0:
            return
        t, x = float(k[K_TIME]), k[K_HEADER:K_HEADER + self.nx].copy()
        if code == 2:
            raise budget_error(system, int(k[K_BUDGET]), t, x)
        counter = fused.counter
        counter.count, counter.budget = 0, math.inf
        fused.rhs(t, x)                   # raises the same error as the Python path
        fused.outputs(t, x)
        raise SimulationError(f"the compiled right-hand side stopped at t = {t:.6g} s "
                              f"(code {code}) where the Python one does not; state {x}")


def _function_address(dispatcher, signature):
    """``dispatcher`` as numba passes a first-class function, its address
    looked up once: handed to the compiled integrator from Python, a
    dispatcher costs about 0.1 ms of lookups per call, this object about a
    third of that.  numba's private helper; the dispatcher itself where it
    is missing."""
    try:
        from numba import types
        from numba.experimental.function_type import _get_wrapper_address

        address = _get_wrapper_address(dispatcher, signature)
    except Exception:  # noqa: BLE001 - another numba: pass the dispatcher itself
        return dispatcher

    class _Address(types.WrapperAddressProtocol):
        def __wrapper_address__(self):
            return address

        def signature(self):
            return signature

    held = _Address()
    held.dispatcher = dispatcher           # keeps the compiled code alive
    return held


# --- plain Python functions given to numba --------------------------------------------

@dataclass(eq=False)
class _Jitted:
    """A plain Python function given to ``numba.njit`` by :func:`jit_function`.

    ``fingerprint`` identifies the values of the globals and closure
    variables it reads (numba freezes them); ``children`` are the records of
    the plain Python functions among them, compiled too and called in their
    stead."""

    dispatcher: Any
    qualname: str
    fingerprint: tuple
    children: dict[str, _Jitted] = field(default_factory=dict)


#: function object -> its record (within the process; dropped with the function)
_JITTED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
#: libraries whose plain Python functions numba knows (or must not be replaced)
_LIBRARIES = frozenset({"numpy", "scipy", "numba", "math", "cmath", "builtins"})


def _python_function(value) -> types.FunctionType | None:
    """The plain Python function to compile for ``value``, or None: a
    function or lambda not from a library numba knows, the function of a
    :class:`~adaptive_hinf._codegen.ScalarFunction` (not of a subclass that
    does more when called, e.g. checks a domain first), or a function standing
    for a :func:`functools.partial` of one (:func:`_partial_function`)."""
    if isinstance(value, ScalarFunction):
        return value._fn if type(value).__call__ is ScalarFunction.__call__ else None
    if isinstance(value, functools.partial):
        return _partial_function(value)
    if isinstance(value, types.FunctionType) and not _is_dispatcher(value):
        module = (getattr(value, "__module__", None) or "").partition(".")[0]
        if module not in _LIBRARIES:
            return value
    return None


#: functools.partial -> the plain function standing for it
_PARTIALS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _partial_function(value: functools.partial) -> types.FunctionType | None:
    """``partial(fn, *args)`` (no keywords) as a plain function
    ``fn_(*rest) = fn(*args, *rest)`` whose globals hold ``fn`` and ``args``
    (which numba then freezes), once per partial object; None when ``fn`` is
    not a plain Python function or the arguments left are not plain ones."""
    hit = _PARTIALS.get(value)
    if hit is not None:
        return hit
    fn = _python_function(value.func)
    if fn is None or value.keywords:
        return None
    try:
        rest = list(inspect.signature(value).parameters.values())
    except (TypeError, ValueError):
        return None
    if any(p.kind is not inspect.Parameter.POSITIONAL_OR_KEYWORD for p in rest):
        return None
    bound = [f"_partial_arg{i}" for i in range(len(value.args))]
    names = [p.name for p in rest]
    glob: dict[str, Any] = {"_partial_fn": fn, **dict(zip(bound, value.args, strict=True))}
    exec(f"def {fn.__name__}({', '.join(names)}):\n"  # noqa: S102 - our own wrapper
         f"    return _partial_fn({', '.join(bound + names)})\n", glob)
    wrapper = glob[fn.__name__]
    wrapper.__qualname__ = f"partial({fn.__qualname__})"
    _PARTIALS[value] = wrapper
    return wrapper


def _code_names(code: types.CodeType) -> set[str]:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):      # comprehensions, inner functions
            names |= _code_names(const)
    return names


def _references(fn: types.FunctionType) -> list[tuple[str, str, Any]]:
    """``(where, name, value)`` of the globals (``'global'``) and closure
    variables (``'cell'``) ``fn`` reads."""
    refs = []
    glob = fn.__globals__
    for name in sorted(_code_names(fn.__code__)):
        if name in glob:
            refs.append(("global", name, glob[name]))
    for name, cell in zip(fn.__code__.co_freevars, fn.__closure__ or (), strict=True):
        try:
            refs.append(("cell", name, cell.cell_contents))
        except ValueError:                          # an empty cell
            continue
    return refs


def jit_function(fn: Callable) -> Any:
    """``numba.njit`` of a plain Python function, with the plain Python
    functions it reads as globals or closure variables compiled too (and
    called in their stead), once per function object in the process.

    Compiling happens at the first call (numba types the arguments then);
    nothing is compiled here.  ``fn`` itself is not changed: numba gets a copy
    of it whose globals and closure cells hold the compiled callees.
    """
    py = _python_function(fn)
    if py is None:
        raise TypeError(f"{fn!r} is not a plain Python function")
    return _jit(py, {}).dispatcher


def _jit_or_none(fn: types.FunctionType | None, active: dict) -> _Jitted | None:
    """:func:`_jit` of a function, None for none."""
    return None if fn is None else _jit(fn, active)


def _jit(fn: types.FunctionType, active: dict) -> _Jitted:
    if fn in active:                                # recursion
        return active[fn]
    refs = _references(fn)
    fingerprint = tuple((where, name, id(value)) for where, name, value in refs)
    hit = _JITTED.get(fn)
    if hit is not None and hit.fingerprint == fingerprint:
        active[fn] = hit
        if all(_jit_or_none(_python_function(v), active) is hit.children[name]
               for _, name, v in refs if name in hit.children):
            return hit
        del active[fn]
    import numba

    calls = {(where, name): py for where, name, value in refs
             if (py := _python_function(value)) is not None}
    glob = fn.__globals__
    if any(where == "global" for where, _ in calls):
        glob = dict(glob)                           # the copy's globals: the callees
    closure = fn.__closure__
    cells: dict[str, Any] = {}
    if any(where == "cell" for where, _ in calls):
        new = []
        for name, cell in zip(fn.__code__.co_freevars, closure or (), strict=True):
            if ("cell", name) in calls:
                cells[name] = cell = types.CellType(cell.cell_contents)
            new.append(cell)
        closure = tuple(new)
    copy = types.FunctionType(fn.__code__, glob, fn.__name__, fn.__defaults__, closure)
    copy.__kwdefaults__ = fn.__kwdefaults__
    copy.__qualname__ = fn.__qualname__
    copy.__module__ = fn.__module__
    record = _Jitted(numba.njit(copy), fn.__qualname__, fingerprint)
    active[fn] = record
    for (where, name), py in calls.items():
        child = _jit(py, active)
        record.children[name] = child
        if where == "global":
            glob[name] = child.dispatcher
        else:
            cells[name].cell_contents = child.dispatcher
    _JITTED[fn] = record
    return record


def _is_dispatcher(value) -> bool:
    try:
        from numba.core.registry import CPUDispatcher
    except ImportError:
        return False
    return isinstance(value, CPUDispatcher)


def _numba_knows(value) -> bool:
    """Whether numba types ``value`` as a function by itself (``math.sin``,
    ``abs``, a numpy ufunc)."""
    from numba.core import types as nbtypes
    from numba.core.registry import cpu_target

    ctx = cpu_target.typing_context
    ctx.refresh()
    try:
        ty = ctx.resolve_value_type(value)
    except Exception:  # noqa: BLE001 - numba says it does not know it
        return False
    return isinstance(ty, nbtypes.Function)


def _failures(dispatcher) -> list[BaseException]:
    """The typing errors numba recorded for ``dispatcher`` (numba keeps them
    per argument types, ``Dispatcher._compiler._failed_cache``)."""
    cache = getattr(getattr(dispatcher, "_compiler", None), "_failed_cache", None)
    return list(cache.values()) if isinstance(cache, dict) else []


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def _first_line(exc: BaseException) -> str:
    """The first line of numba's message that says something (numba nests
    its messages under 'Failed in ... pipeline' headers)."""
    lines = [ln.strip() for ln in _ANSI.sub("", str(exc)).splitlines()]
    lines = [ln for ln in lines if ln and not ln.startswith("Failed in ")]
    return lines[0] if lines else type(exc).__name__


def _roots(record: _Jitted, seen: set) -> list[_Jitted]:
    """The functions whose own code numba could not type, under ``record``
    (a function that fails because a callee fails is not one)."""
    if id(record) in seen:
        return []
    seen.add(id(record))
    below = [r for child in record.children.values() for r in _roots(child, seen)]
    if below:
        return below
    return [record] if _failures(record.dispatcher) else []


# --- the module -------------------------------------------------------------------

class _NotCompilable(Exception):
    pass


class _Writer:
    """The compiler's naming of the constants (:data:`~adaptive_hinf._fused.ConstantNamer`):
    numbers and 1-D arrays of numbers read from ``k``, functions as globals
    of the module bound to numba functions."""

    def __init__(self, parts: FusedParts) -> None:
        self.parts = parts
        self.values: list[float] = []
        self.reads: dict[str, str] = {}
        self.callees: dict[str, Any] = {}
        #: global name -> (block index, constant, record or None for the user's numba functions)
        self.origin: dict[str, tuple[int, str, _Jitted | None]] = {}
        #: every constant read, in the order of ``values``: (block index, constant,
        #: number of values, or -1 for a function with the function itself)
        self.plan: list[tuple[int, str, int, Any]] = []

    def constant(self, block: int, tok: str) -> str:
        name = python_constant(block, tok)
        if name in self.reads:
            return self.reads[name]
        owner = self.parts.blocks[block]
        if tok not in owner.constants:
            raise _NotCompilable(f"block {owner.name!r}: its template reads {tok}, which "
                                 "its setup does not give")
        value = owner.constants[tok]
        before = len(self.values)
        text = self._read(block, tok, name, value)
        self.reads[name] = text
        size = len(self.values) - before
        self.plan.append((block, tok, size, None) if size else (block, tok, -1, value))
        return text

    def _read(self, block, tok, name, value) -> str:
        start = K_HEADER + self.parts.nx + len(self.values)
        if isinstance(value, (int, float, np.integer, np.floating, np.bool_)):
            self.values.append(float(value))
            return f"k[{start}]"
        if isinstance(value, np.ndarray) and value.dtype.kind in "biuf":
            if value.ndim == 0:
                self.values.append(float(value))
                return f"k[{start}]"
            if value.ndim == 1:
                self.values.extend(float(v) for v in value)
                return f"k[{start}:{start + value.size}]"
        if _is_dispatcher(value):
            self.callees[name] = value
            self.origin[name] = (block, tok, None)
            return name
        py = _python_function(value)
        if py is not None:
            record = _jit(py, {})
            self.callees[name] = record.dispatcher
            self.origin[name] = (block, tok, record)
            return name
        if callable(value) and _numba_knows(value):
            self.callees[name] = value
            return name
        what = tok[2:]
        kind = (f"an array of shape {value.shape}" if isinstance(value, np.ndarray)
                else repr(value))
        raise _NotCompilable(f"block {self.parts.blocks[block].name!r}: its {what} "
                             f"({kind}) is not a number, a 1-D array of numbers or a "
                             "function numba can compile")

    def diagnose(self) -> list[str]:
        """After a failed compilation: which functions numba could not type, and why."""
        notes = []
        for _, (block, tok, record) in self.origin.items():
            bname, what = self.parts.blocks[block].name, tok[2:]
            if record is None:
                fails = _failures(self.callees[python_constant(block, tok)])
                if fails:
                    fn = self.callees[python_constant(block, tok)].py_func
                    notes.append(f"block {bname!r}: numba cannot compile its {what}, the "
                                 f"numba function {fn.__qualname__}: {_first_line(fails[0])}")
                continue
            for root in _roots(record, set()):
                why = _first_line(_failures(root.dispatcher)[0])
                if root is record:
                    notes.append(f"block {bname!r}: numba cannot compile its {what}, the "
                                 f"Python function {root.qualname}: {why}")
                else:
                    notes.append(f"block {bname!r}: numba cannot compile the Python "
                                 f"function {root.qualname} that its {what} "
                                 f"({record.qualname}) calls: {why}")
        return list(dict.fromkeys(notes))


def _stop_in_rhs(block: int, name: str, args: str) -> str:
    return "return _stop(1, t, x, k)"


def _stop_in_outputs(block: int, name: str, args: str) -> str:
    return "_stop(1, t, x, k); continue"


def _stop_in_deriv(block: int, name: str, args: str) -> str:
    return "_stop(1, t, x, k); return"


#: the compiled integrator's source, whose digest goes into every generated
#: module's source (numba's cache of a module does not see a change of the
#: functions it calls in another file)
_STIFF_DIGEST = hashlib.sha256(
    (Path(__file__).with_name("_stiff.py")).read_bytes()).hexdigest()[:16]


def _math_imports() -> str:
    """The module's imports of the names templates may use (:data:`MATH`)."""
    lines = ["import numpy as np"]
    lines.append("from math import " + ", ".join(MATH_FUNCTIONS))
    for name, value in MATH_CONSTANTS.items():
        lines.append(f"{name} = float({repr(float(value))!r})")
    for name, value in MATH.items():
        if name in MATH_FUNCTIONS or name in MATH_CONSTANTS or value is np:
            continue
        if isinstance(value, types.ModuleType):
            lines.append(f"import {value.__name__} as {name}")
        elif getattr(builtins, name, None) is value:
            continue                                   # float, ...
        else:
            module, attr = getattr(value, "__module__", None), getattr(value, "__name__", "")
            if not isinstance(module, str):
                continue
            try:
                found = getattr(importlib.import_module(module), attr) is value
            except (ImportError, TypeError, ValueError, AttributeError):
                found = False
            if not found:
                continue              # not importable: numba says so if a template uses it
            lines.append(f"from {module} import {attr} as {name}")
    return "\n".join(lines) + "\n"


def _foreign(parts: FusedParts) -> str | None:
    """Why the blocks called through their own python-control functions are
    not compiled, block by block."""
    reasons = []
    for b in parts.blocks:
        if b.kind == "foreign":
            # the block's own functions (python-control fills in defaults of its own)
            system: Any = b.system
            own = (("updfcn", system.updfcn if system.nstates else None),
                   ("outfcn", system.outfcn))
            fns = [f"{what} {getattr(fn, '__qualname__', repr(fn))}" for what, fn in own
                   if fn is not None and not getattr(fn, "__qualname__", "").startswith(
                       "NonlinearIOSystem.")]
            reasons.append(
                f"block {b.name!r} is a control.NonlinearIOSystem without the toolbox's "
                f"template, called through its own Python {' and '.join(fns) or 'functions'} with "
                "python-control's parameter dictionary, which a compiled loop does not "
                "pass (build it with the toolbox, e.g. ah.function_disturbance or "
                "ah.control_affine_plant, to compile it)")
        elif b.kind == "nested":
            reasons.append(f"block {b.name!r} is a {type(b.system).__name__} that "
                           "python-control evaluates (a nested interconnection)")
    return "; ".join(reasons) or None


_MODULES: dict[str, Any] = {}


def structure(system, params: dict | None = None, *, update: bool = False
              ) -> tuple[tuple, list[dict]]:
    """What decides the code :func:`compile_loop` writes for ``system`` (its
    wiring, and each block's template as the fuser writes it out, with the
    number of its states, inputs and outputs), and the blocks' constants at
    ``params`` (``update=True``: set them first; else the values the last
    fuse set).  Two systems of the same structure run on the same compiled
    module, each with its own constants (:meth:`CompiledLoop.with_constants`,
    which checks that the function constants are the very ones compiled in)."""
    if update:
        system._update_params(params)
    shape: list = [system.nstates, system.noutputs,
                   np.asarray(system.connect_map).tobytes(), np.shape(system.connect_map),
                   np.asarray(system.output_map).tobytes(), np.shape(system.output_map),
                   np.asarray(system.input_map).tobytes(), np.shape(system.input_map)]
    constants = []
    for b in system.syslist:
        code = _inlined(block_code(b), b._current_params)
        shape.append((code.ninputs, code.noutputs, code.nstates, code.output, code.update,
                      code.feedthrough, tuple(sorted(code.vectors.items())),
                      code.state_outputs, code.stops))
        constants.append(code.setup(b._current_params))
    return tuple(shape), constants


def _constants(nx: int, values, cache: int) -> np.ndarray:
    """A loop's ``k``: the header, the constants, the cache's slots (NaN: empty)."""
    return np.concatenate([np.zeros(K_HEADER + nx), np.array(values, dtype=float),
                           np.full(cache, np.nan)])


#: what a time-only term may call and read besides t, k and other such terms
_TIME_CALLS = frozenset(MATH_FUNCTIONS) - {"floor", "ceil"}     # those give integers
_TIME_NAMES = frozenset(MATH_CONSTANTS) | {"t", "k"}


def _time_only(source: str, at: int) -> tuple[list[str], str]:
    """``deriv``'s body (``source``, statements at four spaces) with its terms
    of time alone cached in ``k[at:]``.

    The integrator evaluates the loop at one time again and again (the
    Newton iterations of a step, the columns of a Jacobian), and the
    reference's, the disturbance's and the laws' terms (sines, exponentials)
    do not change with the state.  A statement is such a term when it
    assigns, once in the body, a name to arithmetic of ``t``, numbers,
    scalar constants ``k[i]``, the math functions and other such terms (no
    comparison, no condition, no other call), and reads ``t`` through them.
    They are computed when ``t`` is not the time in ``k[at]`` and kept in
    ``k[at + 1:]``, else read from there; the same operations in the same
    order, so the same numbers to the bit.  Returns the names kept (those
    the rest of the body reads) and the body."""
    tree = ast.parse(textwrap.dedent(source))
    lines = textwrap.dedent(source).split("\n")
    counts: dict[str, int] = {}
    for node in ast.walk(tree):
        for target in getattr(node, "targets", ()):
            for name in ast.walk(target):
                if isinstance(name, ast.Name):
                    counts[name.id] = counts.get(name.id, 0) + 1
    timed: list[str] = []
    hoisted, rest = [], []
    for stmt in tree.body:
        text = "\n".join(lines[stmt.lineno - 1:stmt.end_lineno])
        if (isinstance(stmt, ast.Assign) and len(stmt.targets) == 1
                and isinstance(stmt.targets[0], ast.Name)
                and counts[stmt.targets[0].id] == 1 and _of_time(stmt.value, set(timed))):
            timed.append(stmt.targets[0].id)
            hoisted.append(text)
        else:
            rest.append(text)
    read = {n.id for stmt in rest for n in ast.walk(ast.parse(stmt)) if isinstance(n, ast.Name)}
    kept = [v for v in timed if v in read]     # the others serve only the cached terms
    if not kept:
        return [], _indent("\n".join(hoisted + rest))
    cache = (f"if k[{at}] != t:\n" + _indent("\n".join(hoisted)) + "\n"
             + f"    k[{at}] = t\n"
             + "".join(f"    k[{at + 1 + i}] = {v}\n" for i, v in enumerate(kept))
             + "else:\n"
             + "".join(f"    {v} = k[{at + 1 + i}]\n" for i, v in enumerate(kept)))
    return kept, _indent(cache + "\n".join(rest))


def _of_time(expr: ast.expr, timed: set[str]) -> bool:
    """Whether ``expr`` is a term of time alone (see :func:`_time_only`)."""
    reads_t = False
    for node in ast.walk(expr):
        if isinstance(node, (ast.Compare, ast.BoolOp, ast.IfExp, ast.Lambda, ast.Attribute,
                             ast.Starred, ast.NamedExpr)):
            return False
        if isinstance(node, ast.Call):
            if not (isinstance(node.func, ast.Name) and node.func.id in _TIME_CALLS
                    and not node.keywords):
                return False
        elif isinstance(node, ast.Subscript):
            if not (isinstance(node.value, ast.Name) and node.value.id == "k"
                    and isinstance(node.slice, ast.Constant)
                    and isinstance(node.slice.value, int)):
                return False
        elif isinstance(node, ast.Name):
            if node.id in timed or node.id == "t":
                reads_t = True
            elif node.id not in _TIME_NAMES and node.id not in _TIME_CALLS:
                return False
        elif isinstance(node, ast.Constant) and not isinstance(node.value, (int, float)):
            return False
    return reads_t


def compile_loop(fused) -> tuple[CompiledLoop | None, str | None]:
    """Compile ``fused`` (from :func:`~adaptive_hinf._fused.fuse`), or say why not."""
    if not numba_available():
        return None, "numba is not installed (pip install 'adaptive_hinf[fast]')"
    parts = fused.parts
    if parts is None or parts.inputs:
        return None, "the loop has external inputs"
    why = _foreign(parts)
    if why:
        return None, why
    nx = parts.nx
    writer = _Writer(parts)
    try:
        rhs_code = parts.code(writer.constant, _stop_in_rhs)
        out_code = parts.code(writer.constant, _stop_in_outputs)
        deriv_code = parts.code(writer.constant, _stop_in_deriv)
    except _NotCompilable as exc:
        return None, str(exc)

    def body(lines):
        return "\n".join(_indent(b) for b in lines if b.strip())

    x_unpack = "\n".join(f"    xs_{j} = x[{j}]" for j in range(nx))
    xl = body(rhs_code.x_lines)
    dx = parts.dx_names
    body_rhs = (f"{x_unpack}\n{xl}\n{body(rhs_code.out_lines)}\n{body(rhs_code.upd_lines)}\n"
                f"    _chk = {' + '.join(dx) if dx else '0.0'}\n"
                "    if _chk - _chk != 0.0:\n"
                "        return _stop(3, t, x, k)\n"
                f"    _dx = np.empty({nx})\n"
                + "".join(f"    _dx[{j}] = {d}\n" for j, d in enumerate(dx))
                + "    return _dx\n")
    kept, deriv_lines = _time_only(
        f"{x_unpack}\n{body(deriv_code.x_lines)}\n{body(deriv_code.out_lines)}\n"
        f"{body(deriv_code.upd_lines)}\n", K_HEADER + nx + len(writer.values))
    body_deriv = (f"{deriv_lines}\n"
                  f"    _chk = {' + '.join(dx) if dx else '0.0'}\n"
                  "    if _chk - _chk != 0.0:\n"
                  "        _stop(3, t, x, k)\n"
                  "        return\n"
                  + "".join(f"    _dx[{j}] = {d}\n" for j, d in enumerate(dx)))
    per_sample = (f"{x_unpack}\n{xl}\n{body(out_code.out_lines)}\n"
                  + "".join(f"    _y[{j}, _i] = {e}\n" for j, e in enumerate(parts.sys_out)))
    callees = writer.callees
    cache = not callees
    src = (
        "# generated by adaptive_hinf._compiled: a fused closed loop for numba\n"
        f"# integrator adaptive_hinf._stiff {_STIFF_DIGEST}\n"
        f"{_math_imports()}"
        "from numba import njit\n\n"
        f"@njit(cache={cache})\n"
        "def _stop(code, t, x, k):\n"
        f"    if k[{K_ERROR}] == 0.0:\n"
        f"        k[{K_ERROR}] = code\n"
        f"        k[{K_TIME}] = t\n"
        f"        for _j in range({nx}):\n"
        f"            k[{K_HEADER} + _j] = x[_j]\n"
        f"    return np.full({nx}, np.nan)\n\n"
        f"@njit(cache={cache})\n"
        "def rhs(t, x, k):\n"
        f"    if k[{K_ERROR}] != 0.0:\n"
        f"        return np.full({nx}, np.nan)\n"
        f"    k[{K_COUNT}] += 1.0\n"
        f"    if k[{K_COUNT}] > k[{K_BUDGET}]:\n"
        "        return _stop(2, t, x, k)\n"
        f"{body_rhs}\n"
        # called through a function pointer, which no exception can cross:
        # a division by zero gives inf or NaN, which the check below stops on
        f"@njit(cache={cache}, error_model='numpy')\n"
        "def deriv(t, x, k, _dx):\n"
        f"    if k[{K_ERROR}] != 0.0:\n"
        "        return\n"
        f"    k[{K_COUNT}] += 1.0\n"
        f"    if k[{K_COUNT}] > k[{K_BUDGET}]:\n"
        "        _stop(2, t, x, k)\n"
        "        return\n"
        f"{body_deriv}\n"
        f"@njit(cache={cache})\n"
        "def outputs_all(ts, xs, k):\n"
        f"    _y = np.empty(({parts.ny}, ts.size))\n"
        "    for _i in range(ts.size):\n"
        "        t = ts[_i]\n"
        "        x = xs[_i]\n"
        f"{_indent(per_sample, 8)}\n"
        "    return _y\n")
    digest = hashlib.sha256(src.encode()).hexdigest()[:20]
    # in this process: one module per source and (for a loop calling functions)
    # per set of callees
    key = digest + "".join(f"_{id(v):x}" for v in callees.values())
    module = _MODULES.get(key)
    start = time.perf_counter()
    if module is None:
        module = _load(src, digest, callees, key)
        _MODULES[key] = module
    if getattr(module, "_failure", None):
        return None, module._failure
    slots = len(kept) + 1 if kept else 0
    loop = CompiledLoop(module.rhs, module.outputs_all, _constants(nx, writer.values, slots),
                        nx, Path(module.__file__), cache, module=module,
                        plan=tuple(writer.plan), time_slots=slots)
    if not getattr(module, "_warmed", False):
        # compile (or load numba's cache) now, for the types odeint and simulate
        # pass, so that a function numba cannot type is found before the run and
        # the integration is timed alone
        from numba import float64

        vector, matrix = float64[::1], float64[:, ::1]
        try:
            module.rhs.compile((float64, vector, vector))
            module.outputs_all.compile((vector, matrix, vector))
        except Exception as exc:  # noqa: BLE001 - a numba error: say it, use Python
            notes = writer.diagnose()
            module._failure = "; ".join(notes) if notes else (
                f"numba could not compile the loop ({type(exc).__name__}: "
                f"{_first_line(exc)})")
            return None, module._failure
        module._warmed = True
        loop.compile_time_s = time.perf_counter() - start
    return loop, None


def _write(directory: Path, name: str, src: str) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / name
    if not path.exists() or path.read_text() != src:
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(src)
        os.replace(tmp, path)        # atomic: another process may read it at once
    return path


def _load(src: str, digest: str, callees: dict, key: str) -> Any:
    try:
        path = _write(cache_dir(), f"fused_{digest}.py", src)
    except OSError:                  # an unwritable cache: a private temporary one
        path = _write(Path(tempfile.mkdtemp(prefix="adaptive_hinf_")), f"fused_{digest}.py",
                      src)
    name = f"adaptive_hinf_fused_{key}"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    module.__dict__.update(callees)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
