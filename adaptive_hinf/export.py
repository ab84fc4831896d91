"""C code of the sampled-data controller, for a microcontroller or a real-time PC.

:func:`c_controller` writes ``NAME.h`` and ``NAME.c`` (C99, ``math.h`` only)
holding what a sampled loop (:func:`adaptive_hinf.sampled_closed_loop`) runs
at each sample: the observer when the loop has one, the control law of
Theorem 1 or 2 (or a baseline's) with the bounds L, phi, b written out, the
saturation applied before the hold, and the adaptation law with its leakage
and projection.  The code is written from the same block templates and the
same fused lines as the simulation, in the same order of operations, so the
control sequence it computes is the simulation's (the tests compile it and
compare, sample by sample).

The C interface, for any harness::

    NAME_state s;                      /* the controller's states, status */
    NAME_init(&s, &NAME_default_params);
    every dt:                          /* t = 0, dt, 2 dt, ... */
        u = NAME_step(&s, &NAME_default_params, t, y, yr);
        /* y: the n states (or the m measurements of a loop with an observer),
           yr: the reference and its n derivatives at t; u held until t + dt */

``NAME_step`` returns NaN and sets ``s.status`` (1: b(X) <= 0, the law (7)
cannot divide by it; 2: a non-finite value) when the law cannot be
evaluated; the harness then goes to its own safe state.  The parameters are
a const struct (``NAME_default_params``), which a user copies and edits
(gains, smoothing terms, initial adaptation) without regenerating.  No heap,
no recursion, no global state: several controllers run side by side, each
with its own ``NAME_state``.
"""

from __future__ import annotations

import ast
import copy
import ctypes
import functools
import math
import os
import re
import shutil
import subprocess
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from . import gallery, paper
from ._ctrans import CTarget, Untranslatable, c_statements
from ._fused import fuse
from ._version import __version__
from .sampled import controller_side, fastest_rate, sampled_closed_loop, split_actuator
from .scenario import Scenario

__all__ = ["c_controller", "sample_period_limit", "build", "CController", "c_compiler",
           "sampled_loop", "run_against_plant", "as_scenario", "FLOAT_TYPES",
           "SAMPLE_RATE_LIMIT", "C_FLAGS",
           "ExportError"]

#: The C types the code can be written for.
FLOAT_TYPES = ("double", "float")

#: The largest ``dt * omega`` :func:`c_controller` accepts, omega the fastest
#: rate of the loop's linear part (see :func:`sample_period_limit`).  Held
#: over a period, a first-order mode ``s' = -omega s`` becomes
#: ``s[k+1] = (1 - omega dt) s[k]`` to first order: for ``omega dt <= 1`` it
#: decays without changing sign; beyond 1 it alternates (chatter), beyond 2 it
#: diverges.
SAMPLE_RATE_LIMIT = 1.0

_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto "
    "if inline int long register restrict return short signed sizeof static struct switch "
    "typedef union unsigned void volatile while".split())


class ExportError(ValueError):
    """A loop, a sample period or a destination the export refuses.

    A ``ValueError``, so that ``except ValueError`` catches it too; the
    message names the quantity refused and, where there is one, the remedy.

    See Also
    --------
    adaptive_hinf.export.c_controller : raises it for what it cannot export.
    adaptive_hinf.export.build : raises it when there is no compiler.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.export.as_scenario("no_such_loop")
    Traceback (most recent call last):
    ...
    adaptive_hinf.export.ExportError: unknown scenario 'no_such_loop'; choose from ...
    >>> issubclass(ah.export.ExportError, ValueError)
    True
    """


def _c_name(text: str) -> str:
    return re.sub(r"\W", "_", text)


def sample_period_limit(scenario: Scenario, *, observer: ct.NonlinearIOSystem | None = None
                        ) -> tuple[float, str]:
    """The longest sample period :func:`c_controller` accepts, and why.

    The check is ``dt * omega <= SAMPLE_RATE_LIMIT`` with omega the fastest
    rate of the loop's linear part: the error dynamics ``|eig(A - B K)|``,
    the linear term of Theorem 1's law, ``B^T P B / (2 r)`` (the rate at
    which it alone drives s to 0, since g >= b), and an observer's fastest
    eigenvalue.  It is necessary, not sufficient: the robust terms, whose
    slope near s = 0 grows as the smoothing terms shrink, may need a shorter
    period; simulate :func:`~adaptive_hinf.sampled_closed_loop` at the chosen
    ``dt`` to confirm.

    Parameters
    ----------
    scenario : Scenario
        The loop; its block ``controller`` is read (``K``, ``P`` and the
        parameter ``'<name>.r'`` where it has them), and its ``observer``, if
        any.
    observer : control.NonlinearIOSystem, optional
        An observer to judge in place of the scenario's own (its rate from
        the Jacobian of its dynamics at the origin); default the scenario's
        block ``observer``, if any.

    Returns
    -------
    limit : float
        The longest sample period (s), ``SAMPLE_RATE_LIMIT / omega``; inf
        when the loop has no linear part to bound it.
    reason : str
        The rate that sets it, with its value in 1/s.

    Raises
    ------
    KeyError
        For a scenario without a ``controller`` block.

    See Also
    --------
    adaptive_hinf.export.c_controller : refuses a ``dt`` above this limit.
    adaptive_hinf.sampled_closed_loop : the sampled loop to confirm it on.
    adaptive_hinf.assistant.autodesign : designs within it for its ``dt``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.scenario("cart_pendulum_case1_rho1")
    >>> limit, why = ah.export.sample_period_limit(s)
    >>> round(limit, 4), why
    (0.3333, 'B^T P B / (2 r) = 3 1/s')

    A high-gain observer is much faster than the law:

    >>> obs = ah.observers.high_gain_observer(2, limits=[1.0, 5.0])
    >>> limit, why = ah.export.sample_period_limit(s, observer=obs)
    >>> round(limit, 6), why
    (0.0005, "the observer's fastest eigenvalue 2000 1/s")
    """
    blocks = scenario.blocks
    controller = blocks["controller"]
    observer = blocks.get("observer") if observer is None else observer
    rates: list[tuple[float, str]] = []
    K = getattr(controller, "K", None)
    if K is not None:
        n = controller.order
        A = np.eye(n, k=1)
        B = np.zeros((n, 1))
        B[-1, 0] = 1.0
        w = float(np.max(np.abs(np.linalg.eigvals(A - B @ np.reshape(K, (1, n))))))
        rates.append((w, f"|eig(A - B K)| = {w:.4g} 1/s"))
    key = f"{controller.name}.r"
    P = getattr(controller, "P", None)
    if P is not None and key in controller.params:
        w = float(np.asarray(P)[-1, -1]) / (2.0 * float(controller.params[key]))
        rates.append((w, f"B^T P B / (2 r) = {w:.4g} 1/s"))
    if observer is not None:
        w = fastest_rate(observer)
        rates.append((w, f"the observer's fastest eigenvalue {w:.4g} 1/s"))
    if not rates:
        return math.inf, "no linear part to bound it"
    w, why = max(rates)
    return SAMPLE_RATE_LIMIT / w, why


@dataclass
class _Parts:
    """The pieces the C text is written from."""

    n: int
    m: int
    nx: int
    state_labels: list
    x0: np.ndarray
    fields: list          # (C name, size or 0, values, origin)
    body: list
    locals_: list
    command: str
    next_states: list


def _what_function(value) -> str:
    """``'is the Python function 'f''``, or for a partial of functions (the
    bounds' combination of L, phi, b) ``'calls the Python functions ...'``."""
    if not callable(value):
        return f"is a {type(value).__name__}"
    if isinstance(value, functools.partial):
        inner = [a for a in value.args if callable(a)]
        if inner:
            names = ", ".join(repr(getattr(a, "__qualname__", repr(a))) for a in inner)
            return f"calls the Python functions {names}"
        value = value.func
    return f"is the Python function {getattr(value, '__qualname__', repr(value))!r}"


def as_scenario(scenario: Scenario | str) -> Scenario:
    """A :class:`~adaptive_hinf.scenario.Scenario` as given, or built from its name
    (:data:`adaptive_hinf.paper.SCENARIOS`, :data:`adaptive_hinf.gallery.SCENARIOS`).

    Parameters
    ----------
    scenario : Scenario or str
        A scenario, or the name of one of the paper's or the gallery's.

    Returns
    -------
    Scenario
        The scenario itself, or a new one built by
        :func:`adaptive_hinf.paper.scenario` or :func:`adaptive_hinf.gallery.scenario`.

    Raises
    ------
    ExportError
        For an unknown name (the message lists the known ones) or an object
        that is neither a scenario nor a string.

    See Also
    --------
    adaptive_hinf.paper.scenario : the paper's scenarios by name.
    adaptive_hinf.gallery.scenario : the gallery's scenarios by name.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.export.as_scenario("van_der_pol").name
    'van_der_pol'
    """
    if isinstance(scenario, str):
        if scenario in paper.SCENARIOS:
            return paper.scenario(scenario)
        if scenario in gallery.SCENARIOS:
            return gallery.scenario(scenario)
        raise ExportError(f"unknown scenario {scenario!r}; choose from "
                          f"{list(paper.SCENARIOS) + list(gallery.SCENARIOS)}")
    if not isinstance(scenario, Scenario):
        raise ExportError(f"scenario must be a Scenario or the name of one, got "
                          f"{type(scenario).__name__}")
    return scenario


def _side(scenario, dt: float):
    blocks = scenario.blocks
    missing = [k for k in ("controller", "adaptation") if k not in blocks]
    if missing:
        raise ExportError(f"scenario {scenario.name!r} has no {' and no '.join(missing)} "
                          "block: there is no sampled controller to export")
    controller = blocks["controller"]
    if not getattr(controller, "tracking_controller", False) and not hasattr(
            controller, "theorem"):
        raise ExportError(f"scenario {scenario.name!r}: its controller block "
                          f"{controller.name!r} is not a controller of the toolbox")
    before, _ = split_actuator(blocks.get("actuator"))
    try:
        return controller_side(controller, blocks["adaptation"], dt,
                               observer=blocks.get("observer"), actuator=before)
    except ValueError as exc:
        raise ExportError(f"scenario {scenario.name!r}: {exc}") from None


def _parts(scenario, dt: float, target: CTarget) -> _Parts:
    side = _side(scenario, dt)
    sub = ct.interconnect(list(side.blocks), connections=side.connections,
                          inplist=side.measurements + side.references,
                          outlist=[side.command], name="exported", check_unused=False)
    params = {k: v for k, v in scenario.params.items() if k in sub.params}
    fused, why = fuse(sub, params, inputs=True)
    if fused is None or fused.parts is None:
        raise ExportError(f"scenario {scenario.name!r}: the controller cannot be written "
                          f"out ({why})")
    parts = fused.parts
    for b in parts.blocks:
        if b.kind != "template":
            raise ExportError(f"block {b.name!r} of scenario {scenario.name!r} cannot be "
                              f"exported: it is a {type(b.system).__name__} without the "
                              "toolbox's template (a Python function or a foreign block)")
    fields: list = []
    field_of: dict[str, str] = {}

    def const(block: int, tok: str) -> str:
        owner = parts.blocks[block]
        key = f"b{block}{tok}"
        if key in field_of:
            return field_of[key]
        value = owner.constants.get(tok)
        cname = f"{_c_name(owner.name)}_{tok[2:]}"
        if isinstance(value, (bool, np.bool_)):
            value = float(value)
        described = getattr(getattr(owner.system, "_code", None), "descriptions", {})
        origin = f"{owner.name}: {described.get(tok, tok)}"
        if isinstance(value, (int, float, np.integer, np.floating)):
            fields.append((cname, 0, [float(value)], origin))
        elif isinstance(value, np.ndarray) and value.ndim == 1 and value.dtype.kind in "biuf":
            fields.append((cname, value.size, [float(v) for v in value], origin))
        else:
            raise ExportError(f"block {owner.name!r} of scenario {scenario.name!r} cannot be "
                              f"exported: its {tok[2:]} {_what_function(value)}, not a number "
                              "(write it as a template or an expression model to export it)")
        field_of[key] = f"P__{cname}"
        return field_of[key]

    def stop(block: int, tok: str, args: str) -> str:
        return f"_stop_b_not_positive({block})"

    code = parts.code(const, stop)
    text = "\n".join(line for chunk in (code.x_lines, code.out_lines, code.upd_lines)
                     for line in chunk if line.strip())
    text = textwrap.dedent(text)
    m = len(side.measurements)
    n = len(side.references) - 1
    command = parts.sys_out[0]
    nxt = list(parts.dx_names)
    labels = list(sub.state_labels)
    full = list(scenario.system.state_labels)
    x0 = np.array([float(scenario.initial_state[full.index(lab)]) if lab in full else 0.0
                   for lab in labels])

    def name(ident: str) -> str:
        if ident.startswith("P__"):
            return "p->" + ident[3:]
        hit = re.fullmatch(r"U_(\d+)", ident)
        if hit:
            i = int(hit.group(1))
            return f"(({target.real}) y[{i}])" if i < m else f"(({target.real}) yr[{i - m}])"
        hit = re.fullmatch(r"xs_(\d+)", ident)
        if hit:
            return f"s->x[{hit.group(1)}]"
        if ident == "t":
            return "tt"
        if not _IDENTIFIER.match(ident) or ident in _C_KEYWORDS:
            raise ExportError(f"a name of the generated code, {ident!r}, is not a C name")
        return ident

    def stop_c(call: ast.Call) -> str:
        if isinstance(call.func, ast.Name) and call.func.id == "_stop_b_not_positive":
            return "{ s->status = 1; s->failed_at = t; return (double) NAN; }"
        raise Untranslatable(f"a call that is not a declared stop: {ast.unparse(call)!r}")

    keep = {command, *nxt} if command.isidentifier() else set(nxt)
    try:
        body, locals_ = c_statements(text, target, name, stop_c, keep)
        command_c = _expression(command, target, name)
        next_c = [_expression(e, target, name) for e in nxt]
    except Untranslatable as exc:
        raise ExportError(f"scenario {scenario.name!r}: the controller's code cannot be "
                          f"written in C: {exc}") from None
    return _Parts(n, m, len(labels), labels, x0, fields, body, locals_, command_c, next_c)


def _expression(text: str, target: CTarget, name) -> str:
    """One expression in C (the command, a next state)."""
    out, _ = c_statements(f"_e = {text}", target, name, lambda c: "", {"_e"})
    return out[-1].split(" = ", 1)[1].rstrip(";")


def _nested(arr: np.ndarray) -> str:
    if arr.ndim == 0:
        return f"{float(arr):.6g}"
    return "[" + ", ".join(_nested(a) for a in arr) + "]"


def _plain_value(value) -> str | None:
    """A design value as the header's comment prints it (numbers, vectors and
    matrices of numbers, words), or None for what is not plain data."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, float, np.integer, np.floating)):
        return f"{float(value):.6g}"
    if isinstance(value, str):
        return value.replace("*/", "* /")
    if isinstance(value, (np.ndarray, list, tuple)):
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            return None
        return _nested(arr)
    return None


def _header_comment(scenario, dt: float, target: CTarget, parts: _Parts, name: str) -> str:
    design = [f"{key} = {text}" for key, value in scenario.design.items()
              if (text := _plain_value(value)) is not None]
    lines = [f"{name}: the sampled-data controller of scenario {scenario.name!r}",
             f"generated by adaptive_hinf {__version__} (adaptive_hinf.export.c_controller)",
             f"sample period dt = {dt!r} s; arithmetic in {target.real}",
             f"scenario: {scenario.description or scenario.name}"]
    if design:
        lines.append("design: " + "; ".join(design))
    lines += ["",
              f"inputs of {name}_step: t [s]; y[0..{parts.m - 1}] "
              + ("(the plant's state X)" if parts.m == parts.n and "xhat[0]" not in
                 str(parts.state_labels) else "(the measurements the observer reads)")
              + f"; yr[0..{parts.n}] (the reference and its derivatives)",
              f"states ({parts.nx}): " + ", ".join(parts.state_labels)]
    return "/*\n" + "\n".join(" * " + line if line else " *" for line in lines) + "\n */\n"


def _header_text(scenario, dt, target, parts: _Parts, name: str) -> str:
    N = name.upper()
    fields = []
    for cname, size, _values, origin in parts.fields:
        dim = f"[{size}]" if size else ""
        fields.append(f"    {target.real} {cname}{dim};   /* {origin} */")
    fields.append(f"    {target.real} x0[{max(parts.nx, 1)}];   /* initial states */")
    return (
        _header_comment(scenario, dt, target, parts, name)
        + f"#ifndef {N}_H\n#define {N}_H\n\n"
        f"#define {N}_N {parts.n}     /* order of the plant */\n"
        f"#define {N}_NY {parts.m}    /* measurements read by {name}_step */\n"
        f"#define {N}_NX {parts.nx}    /* states of the controller */\n"
        f"#define {N}_DT {dt!r}    /* sample period [s] */\n\n"
        f"typedef struct {name}_state {{\n"
        f"    {target.real} x[{max(parts.nx, 1)}];   /* {', '.join(parts.state_labels)} */\n"
        "    int status;      /* 0: running; 1: b(X) <= 0; 2: a non-finite value */\n"
        "    double failed_at;   /* the time of the failure [s] */\n"
        f"}} {name}_state;\n\n"
        f"typedef struct {name}_params {{\n" + "\n".join(fields) + "\n"
        f"}} {name}_params;\n\n"
        f"extern const {name}_params {name}_default_params;\n\n"
        f"/* Set the controller's states to p->x0 and its status to 0. */\n"
        f"void {name}_init({name}_state *s, const {name}_params *p);\n\n"
        f"/* The command u at sample time t, to hold until t + dt; advances the\n"
        f" * controller's states to t + dt.  NaN (and s->status != 0) when the law\n"
        f" * cannot be evaluated. */\n"
        f"double {name}_step({name}_state *s, const {name}_params *p, double t,\n"
        f"                 const double *y, const double *yr);\n\n"
        f"#endif /* {N}_H */\n")


def _source_text(scenario, dt, target, parts: _Parts, name: str) -> str:
    def values(vals):
        return ", ".join(target.literal(v) for v in vals)

    init = []
    for cname, size, vals, _origin in parts.fields:
        init.append(f"    .{cname} = {{{values(vals)}}}," if size
                    else f"    .{cname} = {values(vals)},")
    init.append(f"    .x0 = {{{values(parts.x0.tolist() or [0.0])}}}")
    decl = [f"    {target.real} {v};" for v in parts.locals_]
    uses_t = any(re.search(r"\btt\b", line)
                 for line in [*parts.body, parts.command, *parts.next_states])
    finite = "".join(f" || !isfinite(nx{i})" for i in range(parts.nx))
    nxt = [f"    const {target.real} nx{i} = {e};" for i, e in enumerate(parts.next_states)]
    store = [f"    s->x[{i}] = nx{i};" for i in range(parts.nx)]
    return (
        _header_comment(scenario, dt, target, parts, name)
        + f'#include <math.h>\n#include "{name}.h"\n\n'
        f"const {name}_params {name}_default_params = {{\n" + "\n".join(init) + "\n};\n\n"
        f"void {name}_init({name}_state *s, const {name}_params *p)\n{{\n"
        f"    int i;\n    for (i = 0; i < {parts.nx}; ++i) s->x[i] = p->x0[i];\n"
        "    s->status = 0;\n    s->failed_at = 0.0;\n}\n\n"
        f"double {name}_step({name}_state *s, const {name}_params *p, double t,\n"
        f"                 const double *y, const double *yr)\n{{\n"
        + (f"    const {target.real} tt = ({target.real}) t;\n" if uses_t else "")
        + "\n".join(decl) + "\n"
        f"    {target.real} u;\n"
        "    if (s->status != 0) return (double) NAN;\n"
        + "\n".join(parts.body) + "\n"
        f"    u = {parts.command};\n"
        + "\n".join(nxt) + "\n"
        f"    if (!isfinite(u){finite}) {{\n"
        "        s->status = 2;\n        s->failed_at = t;\n        return (double) NAN;\n"
        "    }\n"
        + "\n".join(store) + "\n"
        "    return (double) u;\n}\n")


def c_controller(scenario: Scenario | str, dt: float, out_dir: str | os.PathLike, *,
                 name: str = "ahctl",
                 float_type: str = "double", overwrite: bool = False) -> tuple[Path, Path]:
    """Write the scenario's controller, sampled at ``dt``, as C99.

    Parameters
    ----------
    scenario : Scenario or str
        The loop (its blocks: ``controller``, ``adaptation``, and optionally
        ``observer`` and ``actuator``), or the name of a scenario of
        :data:`adaptive_hinf.paper.SCENARIOS` or
        :data:`adaptive_hinf.gallery.SCENARIOS`.
    dt : float
        Sample period (s), > 0 and at most :func:`sample_period_limit`.
    out_dir : str or os.PathLike
        Folder for ``NAME.h`` and ``NAME.c`` (made if missing).
    name : str, optional
        Prefix of the files, types and functions (a C identifier), default ``'ahctl'``.
    float_type : {'double', 'float'}, optional
        The arithmetic of the controller (the interface stays ``double``).
    overwrite : bool, optional
        Replace existing files; default False (refused).

    Returns
    -------
    tuple of pathlib.Path
        The header and the source.

    Raises
    ------
    ExportError
        An unknown scenario, a loop without a sampled controller, a block that
        cannot be written in C (named), ``dt`` <= 0 or too long for the loop
        (:func:`sample_period_limit`), a bad ``name`` or ``float_type``, a
        folder that cannot be written, files that exist (without ``overwrite``).

    See Also
    --------
    adaptive_hinf.sampled_closed_loop : the loop the code reproduces.

    Examples
    --------
    >>> import tempfile
    >>> import adaptive_hinf as ah
    >>> h, c = ah.export.c_controller("cart_pendulum_case1_rho1", 1e-3, tempfile.mkdtemp())
    >>> h.name, c.name
    ('ahctl.h', 'ahctl.c')
    >>> "double ahctl_step(ahctl_state *s" in h.read_text()
    True
    """
    if not isinstance(name, str) or not _IDENTIFIER.match(name) or name in _C_KEYWORDS:
        raise ExportError(f"name must be a C identifier (letters, digits, _), got {name!r}")
    if float_type not in FLOAT_TYPES:
        raise ExportError(f"float_type must be one of {FLOAT_TYPES}, got {float_type!r}")
    if not isinstance(overwrite, bool):
        raise ExportError(f"overwrite must be True or False, got {overwrite!r}")
    scenario = as_scenario(scenario)
    if isinstance(dt, (bool, str)):
        raise ExportError(f"dt (the sample period) must be a number of seconds, got {dt!r}")
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        raise ExportError(f"dt (the sample period) must be a number of seconds, got "
                          f"{dt!r}") from None
    if not math.isfinite(dt) or dt <= 0:
        raise ExportError(f"dt (the sample period) must be > 0 and finite, got {dt!r}")
    limit, why = sample_period_limit(scenario)
    if dt > limit:
        raise ExportError(
            f"dt = {dt:g} s is too long for scenario {scenario.name!r}: the check is "
            f"dt * omega <= {SAMPLE_RATE_LIMIT:g} with omega the fastest rate of the loop's "
            f"linear part, here {why}, so dt <= {limit:.3g} s")
    target = CTarget(float_type)
    parts = _parts(scenario, dt, target)
    folder = Path(out_dir)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ExportError(f"out_dir {str(folder)!r} cannot be made: {exc.strerror}") from None
    if not folder.is_dir() or not os.access(folder, os.W_OK):
        raise ExportError(f"out_dir {str(folder)!r} is not a folder that can be written")
    paths = (folder / f"{name}.h", folder / f"{name}.c")
    existing = [str(p) for p in paths if p.exists()]
    if existing and not overwrite:
        raise ExportError(f"{' and '.join(existing)} exist; pass overwrite=True to replace")
    texts = (_header_text(scenario, dt, target, parts, name),
             _source_text(scenario, dt, target, parts, name))
    for path, text in zip(paths, texts, strict=True):
        try:
            path.write_text(text)
        except OSError as exc:
            raise ExportError(f"{str(path)!r} cannot be written: {exc.strerror}") from None
    return paths


# --- running the generated code from Python ------------------------------------------

def c_compiler() -> str | None:
    """The C compiler :func:`build` uses: ``$CC``, else ``cc``, ``gcc`` or
    ``clang`` on the ``PATH``; None when there is none.

    Returns
    -------
    str or None
        The first of ``$CC``, ``'cc'``, ``'gcc'``, ``'clang'`` that
        ``shutil.which`` finds, as given (not its full path); None when
        none is found.

    See Also
    --------
    adaptive_hinf.export.build : compiles with it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> cc = ah.export.c_compiler()      # e.g. 'cc' on Linux, None without a compiler
    >>> cc is None or isinstance(cc, str)
    True
    """
    for candidate in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if candidate and shutil.which(candidate):
            return candidate
    return None


#: The flags :func:`build` compiles with: ISO C99 (no contraction of a * b + c
#: into a fused multiply-add, so the arithmetic is Python's), optimised.
C_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic")


def _shim(name: str) -> str:
    """What :class:`CController` needs beyond the interface: the sizes and the
    defaults of the structs, and the status."""
    return (f'#include <stddef.h>\n#include "{name}.h"\n'
            f"size_t {name}__sizeof_state(void) {{ return sizeof({name}_state); }}\n"
            f"size_t {name}__sizeof_params(void) {{ return sizeof({name}_params); }}\n"
            f"const {name}_params *{name}__defaults(void) {{ return &{name}_default_params; }}\n"
            f"int {name}__status(const {name}_state *s) {{ return s->status; }}\n"
            f"double {name}__failed_at(const {name}_state *s) {{ return s->failed_at; }}\n")


class CController:
    """The generated controller, compiled and loaded (:func:`build`).

    Loading calls ``NAME_init`` with the default parameters
    (:meth:`reset`); :meth:`step` then runs ``NAME_step`` once per sample
    and :attr:`status` reads ``s.status``.

    Parameters
    ----------
    library : pathlib.Path
        The shared library :func:`build` compiled (``ctypes`` loads it).
    name : str
        The prefix of its functions (the ``name`` given to
        :func:`c_controller`).
    ny : int
        Size of ``y``: the n states, or the m measurements of a loop with an
        observer.
    nr : int
        Size of ``yr``: n + 1, the reference and its n derivatives.

    Attributes
    ----------
    name : str
        The prefix of its functions.
    library : pathlib.Path
        The shared library.
    ny, nr : int
        Sizes of ``y`` and ``yr``.

    Raises
    ------
    OSError
        When the library cannot be loaded.
    AttributeError
        When it lacks the functions of ``name`` (not built by :func:`build`).

    See Also
    --------
    adaptive_hinf.export.build : compiles the files and returns one.
    adaptive_hinf.export.run_against_plant : runs one against the sampled plant.

    Examples
    --------
    Compiling needs a C compiler (:func:`c_compiler`), so those lines are not
    run as doctests:

    >>> import tempfile
    >>> import adaptive_hinf as ah
    >>> paths = ah.export.c_controller("cart_pendulum_case1_rho1", 1e-3, tempfile.mkdtemp())
    >>> ctl = ah.export.build(paths)                  # doctest: +SKIP
    >>> ctl.name, ctl.ny, ctl.nr, ctl.status          # doctest: +SKIP
    ('ahctl', 2, 3, 0)
    >>> round(ctl.step(0.0, [0.05, 0.0], [0.0, 0.12 * 1.047, 0.0]), 6)    # doctest: +SKIP
    0.840213
    """

    def __init__(self, library: Path, name: str, ny: int, nr: int) -> None:
        self.library = Path(library)
        self.name = name
        self.ny, self.nr = ny, nr
        lib = ctypes.CDLL(str(self.library))
        self._lib = lib
        size = getattr(lib, f"{name}__sizeof_state")
        size.restype = ctypes.c_size_t
        self._state = ctypes.create_string_buffer(int(size()))
        defaults = getattr(lib, f"{name}__defaults")
        defaults.restype = ctypes.c_void_p
        self._params = ctypes.c_void_p(defaults())
        self._init = getattr(lib, f"{name}_init")
        self._init.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        self._init.restype = None
        dptr = ctypes.POINTER(ctypes.c_double)
        self._step = getattr(lib, f"{name}_step")
        self._step.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_double, dptr, dptr]
        self._step.restype = ctypes.c_double
        self._status = getattr(lib, f"{name}__status")
        self._status.argtypes = [ctypes.c_void_p]
        self._status.restype = ctypes.c_int
        self._y = (ctypes.c_double * ny)()
        self._yr = (ctypes.c_double * nr)()
        self.reset()

    def reset(self) -> None:
        """Restart the controller: ``NAME_init`` with the default parameters.

        Sets its states to their initial values and its status to 0; loading
        the library does the same.

        See Also
        --------
        CController.step : One sample of the controller.
        CController.status : Whether the law could be evaluated.

        Examples
        --------
        Compiling needs a C compiler (:func:`c_compiler`), so those lines are
        not run as doctests:

        >>> import tempfile
        >>> import adaptive_hinf as ah
        >>> paths = ah.export.c_controller("cart_pendulum_case1_rho1", 1e-3, tempfile.mkdtemp())
        >>> ctl = ah.export.build(paths)                  # doctest: +SKIP
        >>> u0 = ctl.step(0.0, [0.05, 0.0], [0.0, 0.12 * 1.047, 0.0])     # doctest: +SKIP
        >>> ctl.reset()                                   # doctest: +SKIP
        >>> ctl.step(0.0, [0.05, 0.0], [0.0, 0.12 * 1.047, 0.0]) == u0   # doctest: +SKIP
        True
        """
        self._init(self._state, self._params)

    @property
    def status(self) -> int:
        """The status ``s.status``: 0 running, 1 b(X) <= 0, 2 a non-finite value.

        Once it is not 0, :meth:`step` returns NaN until :meth:`reset`.

        See Also
        --------
        CController.step : Sets it when the law cannot be evaluated.
        CController.reset : Sets it back to 0.

        Examples
        --------
        Compiling needs a C compiler (:func:`c_compiler`), so those lines are
        not run as doctests:

        >>> import tempfile
        >>> import adaptive_hinf as ah
        >>> paths = ah.export.c_controller("cart_pendulum_case1_rho1", 1e-3, tempfile.mkdtemp())
        >>> ctl = ah.export.build(paths)                  # doctest: +SKIP
        >>> ctl.status                                    # doctest: +SKIP
        0
        """
        return int(self._status(self._state))

    def step(self, t: float, y: ArrayLike, yr: ArrayLike) -> float:
        """One sample: ``NAME_step(&s, &NAME_default_params, t, y, yr)``.

        Advances the controller's states to the next sample.

        Parameters
        ----------
        t : float
            The sample time (s): 0, dt, 2 dt, ...
        y : array_like
            The ``ny`` measurements at t: the plant's n states, or the m
            measurements of a loop with an observer (in the plant's units).
        yr : array_like
            The ``nr`` = n + 1 values of the reference and its n derivatives
            at t.

        Returns
        -------
        float
            The command u to hold until t + dt (the plant's input unit); NaN
            when the law cannot be evaluated (:attr:`status` then says why).

        Raises
        ------
        ValueError
            If `y` does not hold ``ny`` values or `yr` ``nr``.

        See Also
        --------
        CController.reset : Restarts the controller.
        CController.status : Whether the law could be evaluated.
        adaptive_hinf.export.run_against_plant : Runs it against the sampled plant.

        Examples
        --------
        Compiling needs a C compiler (:func:`c_compiler`), so those lines are
        not run as doctests:

        >>> import tempfile
        >>> import adaptive_hinf as ah
        >>> paths = ah.export.c_controller("cart_pendulum_case1_rho1", 1e-3, tempfile.mkdtemp())
        >>> ctl = ah.export.build(paths)                  # doctest: +SKIP
        >>> round(ctl.step(0.0, [0.05, 0.0], [0.0, 0.12 * 1.047, 0.0]), 6)    # doctest: +SKIP
        0.840213
        >>> ctl.step(1e-3, [0.05], [0.0, 0.0, 0.0])       # doctest: +SKIP
        Traceback (most recent call last):
        ...
        ValueError: ahctl_step reads 2 measurement(s) y and 3 reference values yr, got 1 and 3
        """
        yv = np.asarray(y, dtype=float).reshape(-1)
        rv = np.asarray(yr, dtype=float).reshape(-1)
        if yv.size != self.ny or rv.size != self.nr:
            raise ValueError(f"{self.name}_step reads {self.ny} measurement(s) y and "
                             f"{self.nr} reference values yr, got {yv.size} and {rv.size}")
        self._y[:] = yv.tolist()
        self._yr[:] = rv.tolist()
        return float(self._step(self._state, self._params, float(t), self._y, self._yr))


def build(paths: Sequence[str | os.PathLike], out: str | os.PathLike | None = None, *,
          flags: Sequence[str] = C_FLAGS) -> CController:
    """Compile the files :func:`c_controller` wrote into a shared library and load it.

    Parameters
    ----------
    paths : tuple of pathlib.Path
        ``(header, source)`` as :func:`c_controller` returns them.
    out : path, optional
        The library's path; default beside the source, ``libNAME.so``.
    flags : sequence of str, optional
        Compiler flags, default :data:`C_FLAGS`.

    Returns
    -------
    CController
        The library loaded and initialised with the default parameters; its
        ``step(t, y, yr)`` returns the command u for one sample.

    Raises
    ------
    ExportError
        When no C compiler is found (``$CC``, ``cc``, ``gcc``, ``clang``),
        the compiler fails (its message), or the header was not written by
        :func:`c_controller`.

    See Also
    --------
    adaptive_hinf.export.c_controller : writes the files it compiles.
    adaptive_hinf.export.c_compiler : the compiler it uses.
    adaptive_hinf.export.CController : the object returned.
    adaptive_hinf.export.run_against_plant : the result in the loop.

    Examples
    --------
    Compiling needs a C compiler (:func:`c_compiler`), so those lines are not
    run as doctests:

    >>> import tempfile
    >>> import adaptive_hinf as ah
    >>> paths = ah.export.c_controller("cart_pendulum_case1_rho1", 1e-3, tempfile.mkdtemp())
    >>> ctl = ah.export.build(paths)                  # doctest: +SKIP
    >>> ctl.library.name                              # doctest: +SKIP
    'libahctl.so'
    """
    header, source = (Path(p) for p in paths)
    name = source.stem
    cc = c_compiler()
    if cc is None:
        raise ExportError("no C compiler found ($CC, cc, gcc or clang on the PATH)")
    shim = source.with_name(f"{name}__shim.c")
    shim.write_text(_shim(name))
    lib = Path(out) if out is not None else source.with_name(f"lib{name}.so")
    cmd = [cc, *flags, "-fPIC", "-shared", "-I", str(header.parent), str(source), str(shim),
           "-o", str(lib), "-lm"]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise ExportError(f"{cc} failed on {source}: {done.stderr.strip()[:2000]}")
    text = header.read_text()
    sizes = {}
    for key in ("N", "NY"):
        found = re.search(rf"#define {name.upper()}_{key} (\d+)", text)
        if found is None:
            raise ExportError(f"{header} is not a header written by c_controller (no "
                              f"{name.upper()}_{key})")
        sizes[key] = int(found.group(1))
    ny, n = sizes["NY"], sizes["N"]
    return CController(lib, name, ny, n + 1)


def _with_params(block, params: dict):
    """``block`` (or each of a list of blocks) with the scenario's parameter
    overrides of its own keys (``'<block>.<name>'``) as its parameters."""
    if isinstance(block, (list, tuple)):
        return [_with_params(b, params) for b in block]
    own = {k: v for k, v in params.items()
           if isinstance(block, ct.InputOutputSystem) and k in block.params}
    if not own:
        return block
    changed = copy.copy(block)
    changed.params = {**block.params, **own}
    return changed


def sampled_loop(scenario: Scenario | str, dt: float, **kwargs: Any
                 ) -> tuple[ct.InterconnectedSystem, np.ndarray]:
    """The scenario's loop sampled at ``dt`` (:func:`adaptive_hinf.sampled_closed_loop`,
    which the exported code reproduces) and its initial state (the scenario's,
    state by state).

    The scenario's parameter overrides are applied to its blocks first.

    Parameters
    ----------
    scenario : Scenario or str
        The loop, or the name of a scenario (:func:`as_scenario`); its blocks
        (with an actuator, a sensor and an observer, if any) are passed on.
    dt : float
        Sample period (s), > 0.
    **kwargs
        Further keywords of :func:`adaptive_hinf.sampled_closed_loop`
        (``substeps``, ``name``).

    Returns
    -------
    loop : control.InterconnectedSystem
        Discrete-time, period ``dt``, no inputs; the signals of
        :func:`adaptive_hinf.sampled_closed_loop`.
    x0 : numpy.ndarray
        Its initial state: each state the scenario's value of the state of
        the same name, 0 for states the continuous loop does not have.

    Raises
    ------
    ExportError
        For an unknown scenario (:func:`as_scenario`).
    ValueError
        For a bad ``dt`` or blocks the sampled loop refuses.

    See Also
    --------
    adaptive_hinf.sampled_closed_loop : the loop it builds.
    adaptive_hinf.export.c_controller : the C code of its controller side.
    adaptive_hinf.export.run_against_plant : the C code against its plant.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> loop, x0 = ah.export.sampled_loop("cart_pendulum_case1_rho1", 1e-3)
    >>> loop.dt, x0.tolist()
    (0.001, [0.05, 0.0, 0.0])
    """
    scenario = as_scenario(scenario)
    blocks = {k: _with_params(v, scenario.params) for k, v in scenario.blocks.items()}
    loop = sampled_closed_loop(**blocks, dt=dt, **kwargs)
    full = list(scenario.system.state_labels)
    prefix = loop.syslist[0].name + "_"
    x0 = []
    for label in loop.state_labels:
        own = label[len(prefix):] if label.startswith(prefix) else label
        x0.append(float(scenario.initial_state[full.index(own)]) if own in full else 0.0)
    return loop, np.array(x0)


def run_against_plant(scenario: Scenario | str, controller: CController, dt: float, T: float
                      ) -> dict[str, np.ndarray]:
    """The generated controller in the loop with the toolbox's sampled plant.

    At each sample ``t_k = k dt`` the plant's outputs (its state, or the
    sensor's measurements) and the reference go to ``controller.step``, and
    the command it returns is held over the period by the plant's own
    integration (:func:`adaptive_hinf.sampled_plant`), as in
    :func:`adaptive_hinf.sampled_closed_loop`.

    Parameters
    ----------
    scenario : Scenario or str
        The loop the controller was generated for, or its name.
    controller : CController
        The compiled controller (:func:`build`); it is reset first.
    dt : float
        Sample period (s), the one the code was generated for.
    T : float
        Horizon (s); ``round(T / dt)`` periods are run.

    Returns
    -------
    dict
        ``t``, ``u`` (the commands) and ``X`` (the plant's state, n x samples)
        at the samples ``0, dt, ..., T``.

    Raises
    ------
    ExportError
        For an unknown scenario (:func:`as_scenario`).
    ValueError
        For a bad ``dt``, or a controller whose sizes of ``y`` and ``yr`` do
        not match the loop's.
    adaptive_hinf.SimulationError
        When the plant diverges over a period.

    See Also
    --------
    adaptive_hinf.export.build : the controller it runs.
    adaptive_hinf.export.sampled_loop : the same loop, all in Python.
    adaptive_hinf.sampled_plant : the plant integrated with u held.

    Examples
    --------
    Compiling needs a C compiler (:func:`c_compiler`), so those lines are not
    run as doctests:

    >>> import tempfile
    >>> import adaptive_hinf as ah
    >>> name = "cart_pendulum_case1_rho1"
    >>> paths = ah.export.c_controller(name, 1e-3, tempfile.mkdtemp())
    >>> ctl = ah.export.build(paths)                  # doctest: +SKIP
    >>> run = ah.export.run_against_plant(name, ctl, 1e-3, 1.0)      # doctest: +SKIP
    >>> run["t"].shape, run["X"].shape, round(float(run["u"][0]), 6)    # doctest: +SKIP
    ((1001,), (2, 1001), 0.840291)
    """
    scenario = as_scenario(scenario)
    loop, x0 = sampled_loop(scenario, dt)
    plant = loop.syslist[0]
    labels = list(plant.output_labels)
    n = controller.nr - 1
    iy = ([labels.index(f"ym[{j}]") for j in range(controller.ny)] if "ym[0]" in labels
          else list(range(controller.ny)))
    ir = [labels.index(f"yr[{k}]") for k in range(n + 1)]
    steps = int(round(T / dt))
    xp = x0[:plant.nstates].copy()
    # the plant block's own step and outputs (what its template calls)
    consts = plant._code.setup(dict(plant.params))
    step, output, u0 = consts["k_step"], consts["k_out"], consts["k_u0"]
    controller.reset()
    ts = dt * np.arange(steps + 1)
    us = np.empty(steps + 1)
    X = np.empty((n, steps + 1))
    for k, t in enumerate(ts):
        out = output(t, xp, u0)
        X[:, k] = out[:n]
        us[k] = controller.step(t, out[iy], out[ir])
        xp = step(t, xp, np.array([us[k]]))
    return {"t": ts, "u": us, "X": X}
