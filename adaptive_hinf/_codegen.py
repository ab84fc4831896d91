"""One source for every block's arithmetic: code templates.

Each block of the toolbox describes its output and update functions once, as
a short template of straight-line Python over scalar names:

* ``t``: time; ``u0, u1, ...``: inputs; ``x0, x1, ...``: states; ``X``: the
  state vector as an array (for user functions ``f(X, t)``);
* ``y0, y1, ...``: outputs (assigned by the output template);
* ``dx0, dx1, ...``: derivatives (assigned by the update template, which may
  read the block's outputs);
* ``k_<name>``: constants made by the block's ``setup(params)`` from its
  parameters (hoisted: computed once per simulation, not per call);
* ``_<name>``: temporaries;
* the functions of :data:`MATH` (``sin``, ``cos``, ``exp``, ``sqrt``,
  ``fabs``, ``np``, ...).

From the template, :func:`block_functions` makes the ``updfcn``/``outfcn``
pair a :class:`control.NonlinearIOSystem` calls, and
:func:`adaptive_hinf._fused.fuse` makes one right-hand side for a whole
interconnection, evaluating every block once per call in dependency order.
Both run the same operations in the same order, so they agree to the last bit.
"""

from __future__ import annotations

import functools
import math
import re
import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from types import CodeType

import control as ct
import numpy as np

from ._pickling import require_picklable

__all__ = ["BlockCode", "BlockFunctions", "FixedConstants", "MATH", "ScalarFunction",
           "block_functions", "inline_calls", "make_block", "rename"]

#: The math functions every template may use (one argument each, from :mod:`math`,
#: which numba compiles too).
MATH_FUNCTIONS = ("sin", "cos", "tan", "exp", "log", "sqrt", "fabs", "tanh", "sinh",
                  "cosh", "asin", "acos", "atan", "atan2", "log1p", "expm1", "floor",
                  "ceil", "hypot")
#: The constants every template may use.
MATH_CONSTANTS = {"pi": math.pi, "inf": math.inf}
#: Names every template may use.
MATH = {**{name: getattr(math, name) for name in MATH_FUNCTIONS}, **MATH_CONSTANTS,
        "np": np, "float": float, "_array": np.array, "_dot": np.dot}


@dataclass(frozen=True)
class BlockCode:
    """The arithmetic of one block, as templates (see the module docstring).

    Attributes
    ----------
    ninputs, noutputs, nstates : int
        Sizes.
    setup : callable
        ``setup(params) -> dict`` of constants ``k_<name>`` from the block's
        parameter dictionary.
    output : str
        Template assigning ``y0, ..., y{noutputs-1}``.
    update : str
        Template assigning ``dx0, ..., dx{nstates-1}`` (empty for static blocks).
    feedthrough : bool
        Whether the outputs read the inputs.
    vectors : dict
        ``{'_name': (start, stop)}``: temporaries holding the inputs
        ``u[start:stop]`` as an array (for user functions of a state vector),
        set before the output template runs.
    state_outputs : bool
        Whether the outputs are the states (``y_i = x_i``), so that a block
        reading them may read the state vector itself.
    stops : tuple of str
        The constants (``k_<name>``) that stop a simulation: each is a
        callable raising :class:`~adaptive_hinf.SimulationError` (b(X) <= 0, a
        state outside the model's domain), called on a line of its own in the
        templates.  The compiled right-hand side replaces such a call by its
        own stop, and the Python one then raises the same message.
    descriptions : dict
        ``{'k_<name>': what it is}`` for the constants a reader of generated
        code needs explained (the exported C's parameter struct).
    """

    ninputs: int
    noutputs: int
    nstates: int
    setup: Callable[[dict], dict]
    output: str
    update: str = ""
    feedthrough: bool = True
    vectors: dict = field(default_factory=dict)
    state_outputs: bool = False
    stops: tuple = ()
    descriptions: dict = field(default_factory=dict)
    uses_X: bool = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "uses_X", bool(re.search(r"\bX\b", self.output + self.update)))


@functools.lru_cache(maxsize=4096)
def compiled_text(source: str, filename: str, mode: str = "exec") -> CodeType:
    """``compile(source, filename, mode)``, once per text: the templates of
    blocks built again and again (every run of a sweep builds its scenario)
    are the same texts, and a code object is immutable."""
    return compile(source, filename, mode)


_TOKEN = re.compile(r"\b(?:(u|x|y|dx)(\d+)|(X)|(k_\w+|_\w+))\b")


def rename(template: str, mapping: Callable[[str, int | None, str], str]) -> str:
    """Rewrite the names of a template: ``mapping(kind, index, token)`` gives
    the new text for each ``u<i>``, ``x<i>``, ``y<i>``, ``dx<i>``, ``X``,
    ``k_*`` and ``_*`` token (not the names of :data:`MATH`)."""

    def sub(m):
        if m.group(1):
            return mapping(m.group(1), int(m.group(2)), m.group(0))
        if m.group(3):
            return mapping("X", None, "X")
        tok = m.group(4)
        if tok in MATH:             # the templates' own names (_array, _dot)
            return tok
        return mapping("k" if tok.startswith("k_") else "tmp", None, tok)

    return _TOKEN.sub(sub, template)


def _indent(text: str, n: int = 4) -> str:
    text = textwrap.dedent(text)
    return "\n".join(" " * n + line for line in text.splitlines() if line.strip())


def _sources(code: BlockCode) -> tuple[str, str | None]:
    """The Python source of a block's output function ``_out(t, x, u)`` and,
    for a block with states, of its update function ``_upd(t, x, u)``."""
    nu, ny, nx = code.ninputs, code.noutputs, code.nstates
    unpack_u = (f"    {', '.join(f'u{i}' for i in range(nu))}{',' if nu == 1 else ''}"
                f" = u.tolist()\n") if nu else ""
    unpack_x = (f"    {', '.join(f'x{i}' for i in range(nx))}{',' if nx == 1 else ''}"
                f" = x.tolist()\n") if nx else ""
    x_line = "    X = x\n" if code.uses_X else ""
    vec_lines = "".join(f"    {v} = u[{a}:{b}]\n" for v, (a, b) in code.vectors.items())
    head = unpack_u + unpack_x + x_line + vec_lines
    out_src = (f"def _out(t, x, u):\n{head}{_indent(code.output)}\n"
               f"    return _array([{', '.join(f'y{i}' for i in range(ny))}])\n")
    upd_src = None
    if nx:
        reads_y = bool(re.search(r"\by\d+\b", code.update))
        pre = _indent(code.output) + "\n" if reads_y else ""
        upd_src = (f"def _upd(t, x, u):\n{head}{pre}{_indent(code.update)}\n"
                   f"    return _array([{', '.join(f'dx{i}' for i in range(nx))}])\n")
    return out_src, upd_src


#: ``BlockFunctions._params`` before the first call: no parameter dictionary.
_UNBOUND = object()


class BlockFunctions:
    """The output and update functions of one block, compiled from its templates.

    :meth:`output` and :meth:`update` are the ``outfcn`` and ``updfcn``
    python-control calls.  Both are compiled once per parameter dictionary
    (python-control hands the same dictionary to every call of a
    simulation), in one namespace holding the constants of
    ``code.setup(params)``.  Bound methods of one object, they share that
    namespace, pickle (by the object: its templates, not the compiled code,
    which pickle cannot save) and are compiled again on the first call after
    unpickling.

    Parameters
    ----------
    code : BlockCode
        The block's templates.
    name : str
        The block's name (for the file names of the compiled code).
    """

    def __init__(self, code: BlockCode, name: str) -> None:
        self.code = code
        self.name = name
        self._out_src, self._upd_src = _sources(code)
        self._forget()
        self._compiled()     # a template that does not compile fails here, not in a run

    def _forget(self) -> None:
        """Drop the compiled code and functions (made again on the next call)."""
        self._out_code: CodeType | None = None
        self._upd_code: CodeType | None = None
        self._params: object = _UNBOUND     # the dictionary _out, _upd were made for
        self._out: Callable | None = None
        self._upd: Callable | None = None

    def _compiled(self) -> tuple[CodeType, CodeType | None]:
        """The code of the output and update functions, compiled on first use."""
        if self._out_code is None:
            self._out_code = compiled_text(self._out_src, f"<{self.name} output>")
            self._upd_code = (compiled_text(self._upd_src, f"<{self.name} update>")
                              if self._upd_src else None)
        return self._out_code, self._upd_code

    def _bind(self, params: dict) -> None:
        """Compile the functions with the constants of ``params``."""
        out_code, upd_code = self._compiled()
        ns = dict(MATH)
        ns.update(self.code.setup(params))
        exec(out_code, ns)  # noqa: S102 - our own template
        if upd_code is not None:
            exec(upd_code, ns)  # noqa: S102
        self._out, self._upd = ns["_out"], ns.get("_upd")
        self._params = params

    def output(self, t, x, u, params):
        """The block's outputs (python-control's ``outfcn``)."""
        if params is not self._params:
            self._bind(params)
        return self._out(t, np.asarray(x, dtype=float), np.asarray(u, dtype=float))

    def update(self, t, x, u, params):
        """The derivatives, or the next state, of the block's states
        (python-control's ``updfcn``)."""
        if params is not self._params:
            self._bind(params)
        return self._upd(t, np.asarray(x, dtype=float), np.asarray(u, dtype=float))

    def __getstate__(self) -> dict:
        # the templates; the compiled code and functions are made again
        return {"code": self.code, "name": self.name, "_out_src": self._out_src,
                "_upd_src": self._upd_src}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._forget()

    def __repr__(self) -> str:
        return f"BlockFunctions({self.name!r})"


def block_functions(code: BlockCode, name: str):
    """The ``(updfcn, outfcn)`` of a block, for :class:`control.NonlinearIOSystem`:
    the methods of a :class:`BlockFunctions` (``updfcn`` None for a static block).

    The template is compiled once per parameter dictionary (python-control
    hands the same dictionary to every call of a simulation), with the
    constants of ``code.setup(params)`` bound as globals.
    """
    fns = BlockFunctions(code, name)
    return (fns.update if code.nstates else None), fns.output


class FixedConstants:
    """A block's ``setup`` whose constants do not depend on the parameters.

    ``setup(params)`` returns a copy of ``constants``.  Pickles if the
    functions among them do; :func:`adaptive_hinf._pickling.require_picklable`
    names the one that cannot be saved (a lambda, a local function).

    Parameters
    ----------
    constants : dict
        ``{'k_<name>': value}``.
    block : str, optional
        The block's name, for that message.
    functions : dict, optional
        ``{'k_<name>': description}`` of the constants that are a user's
        functions, e.g. ``{'k_fun': 'the reference function fun'}``.

    Examples
    --------
    >>> from adaptive_hinf._codegen import FixedConstants
    >>> FixedConstants({"k_c": 2.0})({"any": 1.0})
    {'k_c': 2.0}
    """

    def __init__(self, constants: dict, block: str = "",
                 functions: dict[str, str] | None = None) -> None:
        self.constants = dict(constants)
        self.block = block
        self.functions = dict(functions or {})

    def __call__(self, params: dict) -> dict:
        return dict(self.constants)

    def __reduce__(self):
        for key, what in self.functions.items():
            require_picklable(self.constants[key], what, self.block)
        return type(self), (self.constants, self.block, self.functions)

    # copies share the constants (a block never changes them); and copying,
    # unlike pickling, takes any function
    def __copy__(self) -> FixedConstants:
        return self

    def __deepcopy__(self, memo: dict) -> FixedConstants:
        return self

    def __repr__(self) -> str:
        return f"FixedConstants({sorted(self.constants)})"


def make_block(code: BlockCode, name: str, **kwargs):
    """A :class:`control.NonlinearIOSystem` whose functions come from ``code``
    (``kwargs``: python-control's ``inputs``, ``outputs``, ``states``,
    ``params``, ``dt``), carrying ``code`` for :func:`adaptive_hinf._fused.fuse`."""
    updfcn, outfcn = block_functions(code, name)
    sys = ct.nlsys(updfcn, outfcn, name=name, **kwargs)
    sys._code = code
    return sys


_KEYWORDS = frozenset({"if", "else", "not", "and", "or", "True", "False", "None"})
_BODY_TOKEN = re.compile(r"\b([A-Za-z_]\w*)(?:\[(\d+)\])?")


class ScalarFunction:
    """A function of scalars and state vectors written once, as a template.

    Calling it runs the Python function compiled from ``body``; the fuser
    (:func:`inline_calls`) writes ``body`` into the generated right-hand side
    instead of calling it, so the fused code evaluates the same operations on
    scalar local variables (and can be compiled).

    Parameters
    ----------
    name : str
        Function name (for the generated source).
    params : tuple of str
        Argument names; a vector argument is read as ``X[0]``, ``X[1]``, ...
    results : tuple of str
        Names assigned by ``body``; one result is returned as a float, several
        as a tuple.
    body : str
        Straight-line Python over the arguments, number literals and the
        functions of :data:`MATH` (``sin``, ``cos``, ``exp``, ``sqrt``,
        ``fabs``); no attribute access, no other names than its own locals.
    """

    def __init__(self, name: str, params: tuple[str, ...], results: tuple[str, ...],
                 body: str) -> None:
        self.name = name
        self.params = tuple(params)
        self.results = tuple(results)
        # straight-line code: no indented blocks, so every line is stripped
        self.body = "\n".join(ln.strip() for ln in body.splitlines() if ln.strip())
        ret = results[0] if len(results) == 1 else "(" + ", ".join(results) + ")"
        self.source = (f"def {name}({', '.join(params)}):\n{_indent(self.body)}\n"
                       f"    return {ret}\n")
        ns = dict(MATH)
        exec(compiled_text(self.source, f"<{name}>"), ns)  # noqa: S102 - our own template
        self._fn = ns[name]
        self.__name__ = name

    def __call__(self, *args):
        return self._fn(*args)

    def __reduce__(self):
        # from the constructor's arguments: the compiled function is made again
        return type(self), (self.name, self.params, self.results, self.body)

    def __repr__(self) -> str:
        return f"ScalarFunction({self.name}({', '.join(self.params)}))"

    def inline(self, targets: list[str], args: list, prefix: str) -> str:
        """``body`` with the arguments substituted (a vector argument given as
        the list of its element expressions), its locals prefixed with
        ``prefix`` (which starts with ``_``), and ``targets`` assigned the
        results."""
        if len(args) != len(self.params) or len(targets) != len(self.results):
            raise ValueError(f"{self.name}: {len(args)} arguments and {len(targets)} "
                             f"targets for {self.params} -> {self.results}")
        return _inlined_body(self.name, self.body, self.params, self.results, tuple(targets),
                             tuple(tuple(a) if isinstance(a, list) else a for a in args),
                             prefix)


@functools.lru_cache(maxsize=4096)
def _inlined_body(name: str, body: str, params: tuple, results: tuple, targets: tuple,
                  args: tuple, prefix: str) -> str:
    """:meth:`ScalarFunction.inline`, once per text (a vector argument is a tuple)."""
    binding = dict(zip(params, args, strict=True))

    def sub(m):
        token, index = m.group(1), m.group(2)
        if token in binding:
            value = binding[token]
            if isinstance(value, tuple):
                if index is None:
                    raise ValueError(f"{name}: vector {token} used whole")
                return f"({value[int(index)]})"
            return f"({value})" + (f"[{index}]" if index is not None else "")
        tail = f"[{index}]" if index is not None else ""
        if token in MATH or token in _KEYWORDS:
            return token + tail
        return f"{prefix}{token}{tail}"

    lines = [_BODY_TOKEN.sub(sub, line) for line in body.splitlines() if line.strip()]
    lines += [f"{t} = {prefix}{r}" for t, r in zip(targets, results, strict=True)]
    return "\n".join(lines)


_CALL = re.compile(r"^(?P<ind>\s*)(?P<targets>[A-Za-z_][\w ,]*?)\s*=\s*(?P<fn>k_\w+)"
                   r"\((?P<args>[^()]*)\)\s*$")


def inline_calls(template: str, consts: dict, vectors: dict[str, list[str]],
                 tag: str) -> str:
    """Replace every line ``a, b = k_fn(args)`` of ``template`` whose ``k_fn``
    is a :class:`ScalarFunction` in ``consts`` by the function's body
    (:meth:`ScalarFunction.inline`); ``vectors`` gives the element names of
    the vector arguments (``'X'``: the block's states, ``'_X'``: an input
    vector)."""
    out = []
    for n, line in enumerate(template.splitlines()):
        m = _CALL.match(line)
        fn = consts.get(m.group("fn")) if m else None
        if m is None or not isinstance(fn, ScalarFunction):
            out.append(line)
            continue
        targets = [s.strip() for s in m.group("targets").split(",") if s.strip()]
        args = [a.strip() for a in m.group("args").split(",") if a.strip()]
        args = [vectors.get(a, a) for a in args]
        body = fn.inline(targets, args, f"_{tag}{n}_")
        out.extend(m.group("ind") + b for b in body.splitlines())
    return "\n".join(out)
