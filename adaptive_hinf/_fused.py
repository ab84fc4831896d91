"""Fuse an interconnection of python-control blocks into one right-hand side.

python-control evaluates an :class:`control.InterconnectedSystem` by calling
every block's output function repeatedly until the internal signals stop
changing (starting from zero inputs), then every update function, copying the
parameter dictionaries on the way.  :func:`fuse` instead generates, once per
simulation, the source of a single Python function (``FusedSystem.source``)
that evaluates every block exactly once, in dependency order, on scalar local
variables, with the blocks' constants hoisted out of the call, and compiles it.

Every block enters the generator as a :class:`~adaptive_hinf._codegen.BlockCode`
template (:func:`block_code`).  Three kinds of block are known:

* **the toolbox's blocks** carry their template (``block._code``); their own
  ``updfcn``/``outfcn`` are made from the same template
  (:mod:`adaptive_hinf._codegen`), so the result is the same to the last bit.
  A constant of a template that is a
  :class:`~adaptive_hinf._codegen.ScalarFunction` (the paper's ``f, g`` of the
  plants, ``L, ||phi||^2, b`` of the bounds, the Genesio-Tesi drive) is
  written out in the fused code (:func:`~adaptive_hinf._codegen.inline_calls`):
  the same operations in the same order on scalar local variables instead of
  a call on a state view, which rounds the same (measured: the trajectories
  of ``tests/test_fused.py`` stay python-control's to the bit) and lets
  ``adaptive_hinf._compiled`` compile the whole loop;
* **linear blocks**, :class:`control.StateSpace` (what ``ct.ss``,
  ``ct.summing_junction`` and a ``ct.tf`` inside ``ct.interconnect`` give, which
  python-control 0.10.2 converts to ``StateSpace`` in
  ``InterconnectedSystem.__init__``), continuous or discrete: a template is
  written from the matrices ``A, B, C, D``.  python-control evaluates
  ``A @ x + B @ u`` (and ``C @ x + D @ u``).  Where every row of each matrix
  has one nonzero entry, or two of magnitude 1 (a lag, a gain, a summing
  junction of two signals), the template is one scalar expression per state
  and output, zero entries left out and unit gains written as the signal
  itself, which rounds exactly as the matrix product does; otherwise the
  BLAS kernel behind ``@`` may fuse multiplications and additions or sum in
  another order (measured: one ulp on a second-order ``tf``), so the
  template evaluates the same matrix products as python-control, on the
  block's state slice and a new array of its inputs;
* **any other** :class:`control.NonlinearIOSystem` ("foreign" blocks): the
  template calls the block's own ``outfcn`` and ``updfcn`` once per
  evaluation with ``(t, x, u, params)``, where ``x`` is the block's slice of
  the state, ``u`` a new array of its inputs and ``params`` the very
  dictionary python-control would pass (``block._current_params``, set by
  ``InterconnectedSystem._update_params``: the block's own parameters
  updated with the interconnection's merged dictionary and the call's
  overrides).  Results go through ``np.asarray(...).reshape(-1)`` as in
  python-control.  A foreign block with an output function is taken to read
  its inputs in it (feed-through); without one (``outfcn=None``, outputs the
  states) it is not.  A block that overrides python-control's ``_rhs``/``_out``
  (a nested interconnection) is called through those.

The blocks' lines are written through two callbacks, so that a compiler
gets its own code from the generator instead of rewriting the text:
:class:`FusedParts` (``FusedSystem.parts``) holds the loop's structure (its
blocks as :class:`FusedBlock`, with their constants and declared stops) and
``FusedParts.code(const, stop)``, the per-block lines (:class:`FusedCode`)
with every reference to a block's constant ``k_<name>`` written by ``const``
(a :data:`ConstantNamer`) and every call of a declared stop (a line
``k_fail(args)`` of its own, for ``'k_fail'`` in ``BlockCode.stops``) by
``stop`` (a :data:`StopWriter`).  The Python fused code is the one with
:func:`python_constant` (the global ``b<i>k_<name>``, bound in the code's
namespace) and :func:`python_stop` (the call itself, which raises);
``adaptive_hinf._compiled`` asks for ``k[<index>]`` reads of its constant
array and ``return _stop(...)``.

Where feed-through blocks read each other in a cycle and one of them is
foreign (a user's observer written with an output function that reads its
state only, say), that block is evaluated first, with zero inputs, as in
python-control's first pass; after every block's outputs the generated code
calls its output function again at its actual inputs, and if the outputs
differ (the block does read its inputs: a true algebraic loop) that call of
the right-hand side returns python-control's own evaluation instead
(``system._rhs``, ``system._out``), which iterates as python-control does
(the first such call warns once, naming the blocks: it is slow).  When they
agree, python-control's iteration reaches the same signals, so the result is
the same either way.

What cannot be fused: an algebraic loop of the toolbox's or linear blocks
alone; a system that is not an interconnection, or has external inputs
(unless ``inputs=True``).

python-control 0.10.2 private attributes this module relies on:
``InterconnectedSystem.syslist``, ``connect_map``, ``input_map``,
``output_map`` (columns: the blocks' outputs, then the blocks' inputs),
``_update_params`` and each block's ``_current_params``; ``StateSpace.A``,
``B``, ``C``, ``D``.
"""

from __future__ import annotations

import functools
import textwrap
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import control as ct
import numpy as np

from ._codegen import MATH, BlockCode, ScalarFunction, _indent, inline_calls, rename
from ._errors import EvaluationCounter, budget_error, nonfinite_error, size_error

__all__ = ["FusedSystem", "FusedParts", "FusedBlock", "FusedCode", "ConstantNamer",
           "StopWriter", "fuse", "block_code", "python_constant", "python_stop"]


#: ``const(block, name) -> str``: the text that reads the constant ``name``
#: (``'k_<name>'``) of block number ``block`` (its index in ``system.syslist``)
#: in the generated code.
ConstantNamer = Callable[[int, str], str]
#: ``stop(block, name, args) -> str``: the statement that a call ``name(args)``
#: of a declared stop (:attr:`BlockCode.stops <adaptive_hinf._codegen.BlockCode>`)
#: of block number ``block`` becomes; ``args`` already renamed.
StopWriter = Callable[[int, str, str], str]


def python_constant(block: int, name: str) -> str:
    """The Python fused code's name of a constant: the global ``b<block>k_<name>``."""
    return f"b{block}{name}"


def python_stop(block: int, name: str, args: str) -> str:
    """The Python fused code's stop: the call of the constant itself (it raises)."""
    return f"{python_constant(block, name)}({args})"


@dataclass(frozen=True)
class FusedCode:
    """The per-block lines of a fused loop, written with one naming of the
    constants and stops (:meth:`FusedParts.code`).

    Attributes
    ----------
    x_lines : tuple of str
        ``b<i>_X = x[a:b]``: the state views of the blocks that read ``X``.
    out_lines : tuple of str
        Each block's output code (its vector inputs, then its output
        template), in evaluation order.
    upd_lines : tuple of str
        Each block's update code (blocks with states), in evaluation order.
    check_lines : tuple of str
        The checks of the blocks evaluated early (``return FALLBACK`` when
        their outputs depend on their inputs after all).
    """

    x_lines: tuple[str, ...]
    out_lines: tuple[str, ...]
    upd_lines: tuple[str, ...]
    check_lines: tuple[str, ...]


@dataclass(frozen=True)
class FusedBlock:
    """One block of a fused loop, as a compiler sees it.

    Attributes
    ----------
    index : int
        Its index in ``system.syslist`` (the ``<i>`` of the generated names).
    name : str
        The block's name.
    kind : {'template', 'linear', 'foreign', 'nested'}
        The toolbox's block (a :class:`~adaptive_hinf._codegen.BlockCode`), a
        :class:`control.StateSpace` written from its matrices, a
        :class:`control.NonlinearIOSystem` called through its own
        ``updfcn``/``outfcn``, or one called through its own ``_rhs``/``_out``
        (a nested interconnection).
    system : control.InputOutputSystem
        The python-control block itself.
    constants : dict
        ``{'k_<name>': value}``, what the block's template reads (its
        ``setup`` at the simulation's parameters).
    stops : tuple of str
        The constants that stop a simulation (``BlockCode.stops``); their
        calls are written by the :data:`StopWriter`.
    """

    index: int
    name: str
    kind: str
    system: object
    constants: dict[str, Any]
    stops: tuple[str, ...]


@dataclass(frozen=True)
class FusedParts:
    """What a compiler of the loop needs (``adaptive_hinf._compiled``).

    Attributes
    ----------
    nx : int
        Number of states.
    ny : int
        Number of the system's outputs.
    inputs : bool
        Whether the system has external inputs.
    early : tuple of str
        The foreign blocks evaluated early (before the blocks they read).
    blocks : tuple of FusedBlock
        Every block, in the order of ``system.syslist``.
    dx_names : tuple of str
        The derivatives ``b<i>_dx<k>``, in the order of the state vector.
    sys_out : tuple of str
        The expressions of the system's outputs.
    write : callable
        ``write(const, stop) -> FusedCode``: the blocks' lines with every
        constant reference written by ``const`` and every declared stop
        call by ``stop``; :meth:`code`.
    """

    nx: int
    ny: int
    inputs: bool
    early: tuple[str, ...]
    blocks: tuple[FusedBlock, ...]
    dx_names: tuple[str, ...]
    sys_out: tuple[str, ...]
    write: Callable[[ConstantNamer, StopWriter], FusedCode] = field(repr=False)

    def code(self, const: ConstantNamer = python_constant,
             stop: StopWriter = python_stop) -> FusedCode:
        """The blocks' lines with constants named by ``const`` and stops written
        by ``stop`` (default: the Python fused code's, ``FusedSystem.source``)."""
        return self.write(const, stop)


@dataclass
class FusedSystem:
    """The fused right-hand side and output function of a closed loop.

    Attributes
    ----------
    rhs : callable
        ``rhs(t, x) -> dx`` (a new array); for a discrete-time system, the
        next state.
    outputs : callable
        ``outputs(t, x) -> y``, the system's outputs.
    counter : EvaluationCounter
        The number of rhs calls, the last t and x, and the budget of calls
        (:class:`adaptive_hinf._errors.EvaluationCounter`): past the budget
        the right-hand side raises :class:`SimulationError`.
    source : str
        The generated code, for inspection.
    outputs_all : callable or None
        ``outputs_all(times, states_by_time) -> y`` of shape (noutputs,
        len(times)): ``outputs`` at every sample in one call (``states_by_time``
        iterates over the state vectors, e.g. ``states.T``); None for a system
        with inputs.
    parts : FusedParts or None
        The structure of the loop, for ``adaptive_hinf._compiled``.
    """

    rhs: Callable
    outputs: Callable
    counter: EvaluationCounter
    source: str
    outputs_all: Callable | None = None
    parts: FusedParts | None = None


def _render(template: str, stops: tuple[str, ...],
            mapping: Callable[[str, int | None, str], str],
            stop: Callable[[str, str], str]) -> str:
    """``rename(template, mapping)``, with each line that calls a declared stop
    (``k_fail(args)`` alone on its line) written by ``stop(name, args)``."""
    if not stops:
        return rename(template, mapping)
    out = []
    for line in template.split("\n"):
        body = line.strip()
        name = next((s for s in stops if body.startswith(s + "(") and body.endswith(")")
                     and body[len(s) + 1:-1].count("(") == body[len(s) + 1:-1].count(")")),
                    None)
        if name is None:
            out.append(rename(line, mapping))
            continue
        indent, tail = line[:len(line) - len(line.lstrip())], line[len(line.rstrip()):]
        out.append(indent + stop(name, rename(body[len(name) + 1:-1], mapping)) + tail)
    return "\n".join(out)


def _kind(block) -> str:
    if isinstance(getattr(block, "_code", None), BlockCode):
        return "template"
    if isinstance(block, ct.StateSpace):
        return "linear"
    plain = (type(block)._rhs is ct.NonlinearIOSystem._rhs
             and type(block)._out is ct.NonlinearIOSystem._out)
    return "foreign" if plain else "nested"


def _why_not(system, inputs) -> str | None:
    if not isinstance(system, ct.InterconnectedSystem):
        return f"{type(system).__name__} is not an InterconnectedSystem"
    if system.ninputs and not inputs:
        return "the system has external inputs"
    return None


def _linear_expr(row, names) -> str:
    """``sum_j row[j] * names[j]`` over the nonzero entries, left to right."""
    terms = []
    for j in np.flatnonzero(row):
        g = float(row[j])
        if g == 1.0:
            terms.append(names[j])
        elif g == -1.0:
            terms.append(f"(-{names[j]})")
        else:
            terms.append(f"({g!r} * {names[j]})")
    return " + ".join(terms)


def _affine(m1, n1, m2, n2, k) -> str:
    a, b = _linear_expr(m1[k], n1), _linear_expr(m2[k], n2)
    if a and b:
        return f"({a}) + ({b})"
    return a or b or "0.0"


def _scalar_exact(m1, m2) -> bool:
    """Whether scalar code rounds exactly as ``m1 @ x + m2 @ u``: each row of
    each matrix has one nonzero entry, or two of magnitude 1 (exact products,
    and a sum of two terms does not depend on its order)."""
    for m in (m1, m2):
        for row in m:
            nz = row[row != 0]
            if nz.size > 2 or (nz.size == 2 and not np.all(np.abs(nz) == 1.0)):
                return False
    return True


def _statespace_code(block: ct.StateSpace) -> BlockCode:
    """Template of a linear block from its matrices (python-control's
    ``A @ x + B @ u`` and ``C @ x + D @ u``): scalar expressions where they
    round as the matrix products do, else the same matrix products."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (block.A, block.B, block.C, block.D))
    nx, nu, ny = block.nstates, block.ninputs, block.noutputs
    xs = [f"x{j}" for j in range(nx)]
    us = [f"u{j}" for j in range(nu)]
    feedthrough = bool(D.any())
    build_u = ("_u = k_arr([" + ", ".join(us) + "])") if nu else "_u = k_empty"
    out_scalar, upd_scalar = _scalar_exact(C, D), _scalar_exact(A, B)
    if out_scalar:
        output = "\n".join(f"y{k} = {_affine(C, xs, D, us, k)}" for k in range(ny))
    else:
        output = (f"{build_u}\n" + ", ".join(f"y{k}" for k in range(ny))
                  + ", = (k_C @ X + k_D @ _u).tolist()")
    if upd_scalar:
        update = "\n".join(f"dx{k} = {_affine(A, xs, B, us, k)}" for k in range(nx))
    else:
        update = ("" if not out_scalar else build_u + "\n") + \
            ", ".join(f"dx{k}" for k in range(nx)) + ", = (k_A @ X + k_B @ _u).tolist()"
    if not out_scalar and not feedthrough:
        # outputs computed before the inputs are known: C @ x + D @ u with D = 0
        # still reads u, so build the vector from zeros as python-control's
        # first pass would not; use the state part alone (D @ u is exactly 0).
        output = (", ".join(f"y{k}" for k in range(ny))
                  + ", = (k_C @ X + k_D @ k_zu).tolist()")
        if not upd_scalar:
            update = build_u + "\n" + update
    state_outputs = (nx == ny and nx > 0 and not feedthrough
                     and np.array_equal(C, np.eye(nx)))

    def setup(params):
        return {"k_A": A, "k_B": B, "k_C": C, "k_D": D, "k_arr": np.array,
                "k_empty": np.zeros(0), "k_zu": np.zeros(nu)}

    return BlockCode(nu, ny, nx, setup, output, update,
                     feedthrough=feedthrough, state_outputs=state_outputs)


def _checked_flat(name: str, what: str, size: int):
    """``_flat`` checking that a foreign block's function returned ``size``
    values (python-control's own evaluation would fail further on, or not at
    all, with a message that does not name the block)."""
    def flat(value, t):
        out = np.asarray(value, dtype=float).reshape(-1).tolist()
        if len(out) != size:
            raise size_error(name, what, size, len(out), t)
        return out

    return flat


def _is_foreign(block) -> bool:
    return (not isinstance(getattr(block, "_code", None), BlockCode)
            and not isinstance(block, ct.StateSpace))


def _foreign_code(block: ct.NonlinearIOSystem, early: bool = False) -> BlockCode:
    """Template calling a foreign block's own functions with its parameters.

    ``early=True``: the output function is called with zero inputs (what
    python-control's first pass gives it), so that the block can be evaluated
    before the blocks it reads; :func:`fuse` then checks, on every call, that
    the outputs at the actual inputs are the same (:data:`_EARLY_CHECK`)."""
    nx, nu, ny = block.nstates, block.ninputs, block.noutputs
    plain = (type(block)._rhs is ct.NonlinearIOSystem._rhs
             and type(block)._out is ct.NonlinearIOSystem._out)
    if plain:
        out_fn = block.outfcn
        upd_fn = block.updfcn
    else:                                     # e.g. a nested interconnection
        def out_fn(t, x, u, params):
            return block._out(t, x, u)

        def upd_fn(t, x, u, params):
            return block._rhs(t, x, u)
    feedthrough = not (plain and block.outfcn is None)
    build_u = ("_u = k_arr([" + ", ".join(f"u{j}" for j in range(nu)) + "])"
               if nu else "_u = k_empty")

    def unpack(prefix, count):
        return ", ".join(f"{prefix}{k}" for k in range(count)) + ","

    if early:
        output = f"{unpack('y', ny)} = k_fout(k_out(t, X, k_zu, k_p), t)"
    elif feedthrough:
        output = (f"{build_u}\n"
                  f"{unpack('y', ny)} = k_fout(k_out(t, X, _u, k_p), t)") if ny else build_u
    else:
        output = "\n".join(f"y{k} = x{k}" for k in range(ny))
    update = ""
    if nx:
        update = ("" if feedthrough else build_u + "\n") + \
            f"{unpack('dx', nx)} = k_fupd(k_upd(t, X, _u, k_p), t)"

    def setup(params):
        return {"k_out": out_fn, "k_upd": upd_fn, "k_p": params,
                "k_fout": _checked_flat(block.name, "output", ny),
                "k_fupd": _checked_flat(block.name, "update", nx),
                "k_arr": np.array, "k_empty": np.zeros(0), "k_zu": np.zeros(nu)}

    return BlockCode(nu, ny, nx, setup, output, update, feedthrough=feedthrough and not early,
                     state_outputs=(not feedthrough and ny == nx and nx > 0))


def _early_check(nu: int, ny: int) -> str:
    """Template of the check of a block evaluated early: its outputs at the
    actual inputs must be those at zero inputs, else the whole call goes to
    python-control's evaluation (``FALLBACK``)."""
    return ("_u = k_arr([" + ", ".join(f"u{j}" for j in range(nu)) + "])\n"
            "if k_fout(k_out(t, X, _u, k_p), t) != [" + ", ".join(f"y{k}" for k in range(ny))
            + "]:\n    return FALLBACK")


def block_code(block) -> BlockCode:
    """The template :func:`fuse` uses for ``block``: the toolbox's own, one
    written from a :class:`control.StateSpace` block's matrices, or one
    calling a foreign block's ``outfcn``/``updfcn`` (see the module
    docstring)."""
    code = getattr(block, "_code", None)
    if isinstance(code, BlockCode):
        return code
    if isinstance(block, ct.StateSpace):
        return _statespace_code(block)
    return _foreign_code(block)


def _vector(cmap, start, stop, codes, owner, yoff, xoff, ynames) -> str:
    """Expression for the inputs ``start:stop`` as an array: a view of a state
    slice when they are consecutive states read through a block whose outputs
    are its states, else a new array."""
    rows = cmap[start:stop]
    cols = [np.flatnonzero(r) for r in rows]
    if all(len(c) == 1 for c in cols) and all(rows[k, c[0]] == 1.0 for k, c in enumerate(cols)):
        js = [int(c[0]) for c in cols]
        i = owner[js[0]] if all(j < len(owner) for j in js) else None
        if (i is not None and codes[i].state_outputs and all(owner[j] == i for j in js)
                and js == list(range(js[0], js[0] + len(js)))):
            if codes[i].uses_X and js[0] == yoff[i] and len(js) == codes[i].nstates:
                return f"b{i}_X"          # the view the owner block already made
            a = xoff[i] + js[0] - yoff[i]
            return f"x[{a}:{a + len(js)}]"
    return "np.array([" + ", ".join(_sum_expr(r, ynames) for r in rows) + "])"


def _sum_expr(row, names) -> str:
    terms = []
    for j in np.flatnonzero(row):
        g = float(row[j])
        terms.append(names[j] if g == 1.0 else f"({g!r} * {names[j]})")
    if not terms:
        return "0.0"
    return terms[0] if len(terms) == 1 else "(" + " + ".join(terms) + ")"


def fuse(system, params: dict | None = None, *, inputs: bool = False, inline: bool = True
         ) -> tuple[FusedSystem | None, str | None]:
    """Generate the fused right-hand side of ``system``.

    Returns ``(FusedSystem, None)``, or ``(None, reason)`` when the system
    cannot be fused (not an interconnection, external inputs, an algebraic
    loop of blocks that are not foreign).  With ``inputs=True`` a
    system with external inputs is fused too, into ``rhs(t, x, u)`` and
    ``outputs(t, x, u)``.  ``inline=False`` calls the blocks' template
    functions (:class:`~adaptive_hinf._codegen.ScalarFunction`) instead of
    writing them out.
    """
    reason = _why_not(system, inputs)
    if reason:
        return None, reason
    system._update_params(params)
    blocks = system.syslist
    codes = [_inlined(block_code(b), b._current_params) if inline else block_code(b)
             for b in blocks]

    # Offsets of each block's states, inputs and outputs in the system's vectors.
    xoff, uoff, yoff = [], [], []
    nx = nu = ny = 0
    for c in codes:
        xoff.append(nx)
        uoff.append(nu)
        yoff.append(ny)
        nx, nu, ny = nx + c.nstates, nu + c.ninputs, ny + c.noutputs
    ynames = [f"b{i}_y{k}" for i, c in enumerate(codes) for k in range(c.noutputs)]
    owner = [i for i, c in enumerate(codes) for _ in range(c.noutputs)]
    nin = system.ninputs
    unames_ext = [f"U_{j}" for j in range(nin)]
    cmap = np.hstack([np.asarray(system.connect_map), np.asarray(system.input_map)])

    # Input expressions and dependencies.
    uexpr, deps = [], []
    for i, c in enumerate(codes):
        rows = cmap[uoff[i]:uoff[i] + c.ninputs]
        uexpr.append([_sum_expr(r, ynames + unames_ext) for r in rows])
        deps.append({owner[j] for r in rows for j in np.flatnonzero(r) if j < ny})

    # Dependency order: blocks without feed-through first, then the others
    # once everything they read is computed.
    order = [i for i, c in enumerate(codes) if not c.feedthrough]
    done = set(order)
    pending = [i for i, c in enumerate(codes) if c.feedthrough]
    early: set[int] = set()
    while pending:
        ready = [i for i in pending if deps[i] <= done]
        if not ready:
            foreign = [i for i in pending if _is_foreign(blocks[i])]
            if not foreign:
                return None, ("algebraic loop through blocks "
                              f"{[blocks[i].name for i in pending]} (each reads the "
                              "others' outputs in its own output function)")
            # A foreign block whose output function may not read its inputs
            # (an observer): evaluated first, with zero inputs, and checked.
            i = foreign[0]
            codes[i] = _foreign_code(blocks[i], early=True)
            early.add(i)
            ready = [i]
        for i in ready:
            order.append(i)
            done.add(i)
            pending.remove(i)

    ns: dict = dict(MATH)
    consts: dict[int, dict] = {}
    for i in order:
        consts[i] = codes[i].setup(blocks[i]._current_params)
        for key, value in consts[i].items():
            ns[f"b{i}{key}"] = value

    def write(const: ConstantNamer, stop: StopWriter) -> FusedCode:
        out_lines, upd_lines, x_lines, check_lines = [], [], [], []
        for i in order:
            c = codes[i]

            def mapping(kind, k, tok, i=i):
                if kind == "u":
                    return uexpr[i][k]
                if kind == "x":
                    return f"xs_{xoff[i] + k}"
                if kind == "y":
                    return f"b{i}_y{k}"
                if kind == "dx":
                    return f"b{i}_dx{k}"
                if kind == "X":
                    return f"b{i}_X"
                return const(i, tok) if kind == "k" else f"b{i}t{tok}"

            def render(template, i=i, c=c, mapping=mapping):
                return _render(template, c.stops, mapping,
                               lambda name, args, i=i: stop(i, name, args))

            vec = "".join(
                f"{rename(v, mapping)} = "
                + _vector(cmap, uoff[i] + a, uoff[i] + b, codes, owner, yoff, xoff,
                          ynames + unames_ext) + "\n"
                for v, (a, b) in c.vectors.items())
            out_lines.append(vec + textwrap.dedent(render(c.output)))
            if i in early:
                check_lines.append(render(_early_check(c.ninputs, c.noutputs)))
            if c.nstates:
                upd_lines.append(render(c.update))
            if c.uses_X:
                x_lines.append(f"b{i}_X = x[{xoff[i]}:{xoff[i] + c.nstates}]")
        return FusedCode(tuple(x_lines), tuple(out_lines), tuple(upd_lines),
                         tuple(check_lines))

    lines = write(python_constant, python_stop)
    out_lines, upd_lines, x_lines, check_lines = (
        lines.out_lines, lines.upd_lines, lines.x_lines, lines.check_lines)

    dx_names = [f"b{i}_dx{k}" for i, c in enumerate(codes) for k in range(c.nstates)]
    unames = [e for i in range(len(codes)) for e in uexpr[i]]
    omap = np.asarray(system.output_map)
    omap = np.hstack([omap, np.zeros((omap.shape[0], nin))])
    sys_out = [_sum_expr(row, ynames + unames + unames_ext) for row in omap]

    def body(lines):
        return "\n".join(_indent(block) for block in lines if block.strip())

    unpack = (f"    {', '.join(f'xs_{j}' for j in range(nx))}{',' if nx == 1 else ''}"
              " = x.tolist()\n") if nx else ""
    if nin:
        unpack += (f"    {', '.join(unames_ext)}{',' if nin == 1 else ''}"
                   " = np.asarray(u, dtype=float).tolist()\n")
    head = unpack + body(x_lines) + ("\n" if x_lines else "")
    check = " + ".join(dx_names) if dx_names else "0.0"
    args = "t, x, u" if nin else "t, x"
    src = (
        f"def _rhs({args}):\n"
        "    _counter.count += 1\n"
        "    if _counter.count > _counter.budget:\n"
        "        _over_budget(t, x)\n"
        "    _counter.t = t\n"
        "    _counter.x = x\n"
        f"{head}{body(out_lines)}\n"
        + body(check_lines).replace("FALLBACK", f"_fb_rhs(t, x, {'u' if nin else '_empty'})")
        + f"\n{body(upd_lines)}\n"
        f"    _chk = {check}\n"
        "    if _chk - _chk != 0.0:\n"
        f"        _nonfinite(t, x, [{', '.join(dx_names)}])\n"
        f"    return _array([{', '.join(dx_names)}])\n"
        "\n"
        f"def _outputs({args}):\n"
        f"{head}{body(out_lines)}\n"
        + body(check_lines).replace("FALLBACK", f"_fb_out(t, x, {'u' if nin else '_empty'})")
        + f"\n    return _array([{', '.join(sys_out)}])\n")
    if not nin:
        # the outputs at every sample time in one call (the same code as _outputs)
        per_sample = (f"{head}{body(out_lines)}\n"
                      + body([c.replace("return FALLBACK",
                                        "_res.append(_fb_out(t, x, _empty).tolist())"
                                        "\n    continue") for c in check_lines])
                      + f"\n    _res.append([{', '.join(sys_out)}])")
        src += ("\n"
                "def _outputs_all(_ts, _xt):\n"
                "    _res = []\n"
                "    for t, x in zip(_ts.tolist(), _xt):\n"
                f"{_indent(per_sample, 8)}\n"
                "    return _array(_res).T.copy()\n")
    counter = EvaluationCounter()
    ns["_counter"] = counter
    ns["_over_budget"] = _over_budget_factory(system, counter)
    ns["_nonfinite"] = _nonfinite_factory(system.state_labels)
    ns["_fb_rhs"], ns["_fb_out"], ns["_empty"] = system._rhs, system._out, np.zeros(0)
    if early:
        said = [False]
        names = [blocks[i].name for i in sorted(early)]

        def loud(fn):
            def fallback(t, x, u):
                if not said[0]:
                    said[0] = True
                    warnings.warn(
                        f"simulate: {names} in a cycle of feed-through blocks read their "
                        f"inputs in their output functions (an algebraic loop, first at t = "
                        f"{t:.6g} s): those evaluations go through python-control's "
                        "interconnection, which is slower", stacklevel=2)
                return fn(t, x, u)
            return fallback
        ns["_fb_rhs"], ns["_fb_out"] = loud(system._rhs), loud(system._out)
    exec(_compiled_source(src, system.name), ns)  # noqa: S102
    fused = FusedSystem(ns["_rhs"], ns["_outputs"], counter, src, ns.get("_outputs_all"))
    # what a compiler of the loop needs (``adaptive_hinf._compiled``)
    fused.parts = FusedParts(
        nx=nx, ny=len(sys_out), inputs=bool(nin),
        early=tuple(blocks[i].name for i in sorted(early)),
        blocks=tuple(FusedBlock(i, b.name, _kind(b), b, consts.get(i, {}), codes[i].stops)
                     for i, b in enumerate(blocks)),
        dx_names=tuple(dx_names), sys_out=tuple(sys_out), write=write)
    return fused, None


@functools.lru_cache(maxsize=64)
def _compiled_source(src: str, name: str):
    """The code object of a generated source: the source depends on the loop's
    structure only (the parameters' values are in the namespace), so repeated
    simulations of a loop compile it once."""
    return compile(src, f"<fused {name}>", "exec")


def _inlined(code: BlockCode, params: dict) -> BlockCode:
    """``code`` with its calls of :class:`~adaptive_hinf._codegen.ScalarFunction`
    constants written out (the same operations, on scalar names)."""
    consts = code.setup(params)
    if not any(isinstance(v, ScalarFunction) for v in consts.values()):
        return code
    vectors = {"X": [f"x{k}" for k in range(code.nstates)]}
    vectors.update({v: [f"u{j}" for j in range(a, b)] for v, (a, b) in code.vectors.items()})
    return replace(code, output=inline_calls(code.output, consts, vectors, "io"),
                   update=inline_calls(code.update, consts, vectors, "iu"))


def _over_budget_factory(system, counter):
    def _over_budget(t, x):
        raise budget_error(system, counter.budget, t, x)

    return _over_budget


def _nonfinite_factory(labels):
    def _nonfinite(t, x, dx):
        raise nonfinite_error(labels, t, x, dx)

    return _nonfinite
