"""Pickle support for python-control's systems and the toolbox's blocks.

:mod:`pickle` saves a function by its module and name, so it cannot save a
lambda or a function defined inside another function.  python-control keeps
such functions in the systems it makes:

* ``NonlinearIOSystem.__init__`` sets ``updfcn`` of a static system (and
  ``outfcn`` of one without outputs) to ``lambda t, x, u, params: np.zeros(0)``;
* ``StateSpace.__init__`` sets ``updfcn``, ``outfcn`` to lambdas computing
  ``A x + B u`` and ``C x + D u`` from the system itself (a ``ct.tf`` in
  :func:`control.interconnect` becomes such a StateSpace), and
  :func:`control.nlsys` of a StateSpace to lambdas of that StateSpace;
* ``InterconnectedSystem.__init__`` sets them to local functions that update
  the parameters and call the system's ``_rhs``, ``_out``.

The reducer registered here with :mod:`copyreg` saves a system's
``__dict__`` with each of these functions replaced by an object of this
module that computes the same thing the same way (so that an unpickled loop
simulates to the same trajectory, to the bit) and that pickle can save.  It
is registered for python-control's system classes and the toolbox's
(``ControlAffinePlant``, ``TrackingController``, ...), found by
:func:`register_all`, which ``adaptive_hinf/__init__.py`` calls once every
module is imported; a class defined later is registered by :func:`register`.  Copies made by
:func:`copy.deepcopy` (``system.copy()``) go through it too, and get
functions of the copy instead of the original's.

A user's function in a block (``function_reference(fun)``, ...) that pickle
cannot save makes the block raise :class:`pickle.PicklingError` saying which
function of which block, and what to do (:func:`require_picklable`).
"""

from __future__ import annotations

import copyreg
import functools
import pickle
import sys
import types
from collections.abc import Callable, Iterator

import control as ct
import numpy as np

__all__ = ["register", "register_all", "require_picklable"]

_REMEDY = ("define it with def at module level (or give sympy expressions) so that pickle "
           "can save it by name")


def _unsaved_reason(fn: types.FunctionType) -> str | None:
    """Why pickle cannot save the function ``fn`` by name, or None if it can."""
    qualname = fn.__qualname__
    if fn.__name__ == "<lambda>":
        return "a lambda"
    if "<locals>" in qualname:
        return "a function defined inside another function"
    obj = sys.modules.get(fn.__module__)
    for part in qualname.split("."):
        obj = getattr(obj, part, None)
    if obj is not fn:
        return f"not found under its name in module {fn.__module__!r}"
    return None


def _functions(value: object) -> Iterator[types.FunctionType]:
    """The plain functions of ``value``: itself, or those a functools.partial holds."""
    if isinstance(value, types.FunctionType):
        yield value
    elif isinstance(value, functools.partial):
        for part in (value.func, *value.args, *(value.keywords or {}).values()):
            yield from _functions(part)


def require_picklable(fn: object, what: str, block: str) -> None:
    """Raise :class:`pickle.PicklingError` if pickle cannot save the function
    ``fn`` (a lambda, a local function; also inside a functools.partial).

    Parameters
    ----------
    fn : object
        The function; other objects are left to pickle.
    what : str
        What it is, e.g. ``'the reference function fun'``.
    block : str
        The name of the block holding it.

    Examples
    --------
    >>> import pickle
    >>> from adaptive_hinf._pickling import require_picklable
    >>> require_picklable(abs, "the function", "block")      # saved by name
    >>> try:
    ...     require_picklable(lambda t: t, "the reference function fun", "reference")
    ... except pickle.PicklingError as err:
    ...     print(err)                                   # doctest: +NORMALIZE_WHITESPACE
    cannot pickle block 'reference': the reference function fun of block 'reference'
    is a lambda (__qualname__ '<lambda>'); define it with def at module level (or give
    sympy expressions) so that pickle can save it by name
    """
    for f in _functions(fn):
        reason = _unsaved_reason(f)
        if reason is not None:
            raise pickle.PicklingError(
                f"cannot pickle block {block!r}: {what} of block {block!r} is {reason} "
                f"(__qualname__ {f.__qualname__!r}); {_REMEDY}")


# --- python-control's functions, and what replaces them ------------------------------

def _no_signal(t, x, u, params):
    """python-control's ``updfcn`` of a static system (``outfcn`` of one
    without outputs)."""
    return np.zeros(0)


class _LinearUpdate:
    """``A x + B u`` of a StateSpace, as python-control's ``updfcn`` computes it."""

    def __init__(self, system: ct.StateSpace) -> None:
        self.system = system

    def __call__(self, t, x, u, params):
        s = self.system
        return s.A @ np.atleast_1d(x) + s.B @ np.atleast_1d(u)


class _LinearOutput(_LinearUpdate):
    """``C x + D u`` of a StateSpace, as python-control's ``outfcn`` computes it."""

    def __call__(self, t, x, u, params):
        s = self.system
        return s.C @ np.atleast_1d(x) + s.D @ np.atleast_1d(u)


class _InterconnectedUpdate:
    """An InterconnectedSystem's ``updfcn``: its parameters, then its ``_rhs``."""

    def __init__(self, system: ct.InterconnectedSystem) -> None:
        self.system = system

    def __call__(self, t, x, u, params):
        self.system._update_params(params)
        return self.system._rhs(t, x, u)


class _InterconnectedOutput(_InterconnectedUpdate):
    """An InterconnectedSystem's ``outfcn``: its parameters, then its ``_out``."""

    def __call__(self, t, x, u, params):
        self.system._update_params(params)
        return self.system._out(t, x, u)


@functools.cache
def _replacements() -> dict[types.CodeType, tuple[Callable, str | None]]:
    """The code of each function python-control makes -> (what replaces it,
    the name of the variable of its closure the replacement is made of).

    Read from small systems of each kind (named, so that python-control's
    counter of generic names is left alone)."""
    ss = ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], name="_pickling_ss")
    static = ct.nlsys(None, None, inputs=1, outputs=0, name="_pickling_static")
    ic = ct.InterconnectedSystem([static], inplist=[], outlist=[], name="_pickling_ic")
    converted = ct.nlsys(ss, name="_pickling_converted")
    table: dict[types.CodeType, tuple[Callable, str | None]] = {
        static.updfcn.__code__: (_no_signal, None),
        static.outfcn.__code__: (_no_signal, None),
        ic.updfcn.__code__: (_InterconnectedUpdate, "self"),
        ic.outfcn.__code__: (_InterconnectedOutput, "self"),
    }
    for sys_, var in ((ss, "self"), (converted, "sys_ss")):
        table[sys_.updfcn.__code__] = (_LinearUpdate, var)
        table[sys_.outfcn.__code__] = (_LinearOutput, var)
    return table


def _portable(fn: object) -> object:
    """``fn``, or what replaces it if python-control made it."""
    if not isinstance(fn, types.FunctionType):
        return fn
    entry = _replacements().get(fn.__code__)
    if entry is None:
        return fn
    make, var = entry
    if var is None:
        return make
    cells = dict(zip(fn.__code__.co_freevars, fn.__closure__ or (), strict=True))
    return make(cells[var].cell_contents)


#: The attributes a system's state starts with.
_FIRST = ("_code", "updfcn", "outfcn")


def _reduce_system(system: ct.NonlinearIOSystem):
    """The copyreg reducer: a new object of the class, with the ``__dict__``
    of ``system`` in which python-control's functions are replaced.

    The block's functions come first, so that a user's function pickle cannot
    save is named by its role in them (:func:`require_picklable`) before pickle
    meets it elsewhere (a controller's ``design``, a reference's ``f``)."""
    attrs = system.__dict__
    state = {k: attrs[k] for k in _FIRST if k in attrs}
    state.update(attrs)
    for attr in ("updfcn", "outfcn"):
        if attr in state:
            state[attr] = _portable(state[attr])
    return copyreg.__newobj__, (type(system),), state   # type: ignore[attr-defined]


_OWN_PICKLING = ("__reduce__", "__reduce_ex__", "__getstate__", "__setstate__")


def register(cls: type) -> None:
    """Pickle (and deep-copy) the systems of class ``cls`` with the reducer of
    this module (:mod:`copyreg` dispatches on the exact class).

    Examples
    --------
    >>> import pickle, control as ct
    >>> from adaptive_hinf._pickling import register
    >>> class Mine(ct.NonlinearIOSystem):
    ...     pass
    >>> register(Mine)
    """
    if not (isinstance(cls, type) and issubclass(cls, ct.NonlinearIOSystem)):
        raise TypeError(f"cls must be a subclass of control.NonlinearIOSystem, got {cls!r}")
    copyreg.pickle(cls, _reduce_system)


def _system_classes() -> Iterator[type]:
    """python-control's and the toolbox's system classes that do not pickle
    themselves."""
    todo, seen = [ct.NonlinearIOSystem], set()
    while todo:
        cls = todo.pop()
        if cls in seen:
            continue
        seen.add(cls)
        todo.extend(cls.__subclasses__())
        own = any(name in vars(k) for k in cls.__mro__ if k is not object
                  for name in _OWN_PICKLING)
        if cls.__module__.split(".")[0] in ("control", "adaptive_hinf") and not own:
            yield cls


def register_all() -> None:
    """Register every system class of python-control and of the toolbox
    defined so far; called by ``adaptive_hinf/__init__.py`` once every
    module is imported (this module imports none of them)."""
    for cls in _system_classes():
        register(cls)
