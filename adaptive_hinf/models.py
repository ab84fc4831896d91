"""Plant families: a model written once, every form generated from it.

A control-affine plant ``x_n' = f(X, t) + g(X, t) u + d`` of (1) is declared
once, as a :class:`PlantFamily`: its parameters (values, their time laws,
their units), ``f`` and ``g`` as one template, the conditions that leave the
model's domain, the true ``theta(t)`` its default bounds refer to, units, the
amplitude of its tasks' references and the check of the set its bounds were
designed for.  From that description, :meth:`~adaptive_hinf.PlantFamily.plant` makes the
block (:class:`~adaptive_hinf.ControlAffinePlant`), whose own functions, the
fused right-hand side and the compiled one all run the same template: a
constant parameter is a block constant, a :class:`TimeLaw` is written into
the template as its expression, and a plain Python function of ``t`` is
called (and compiled by numba where numba can).

Nothing is chosen by a function's identity: the template follows from the
kinds of the parameter values (number, law, function).

Examples
--------
A pendulum arm whose payload changes in time, declared once:

>>> import adaptive_hinf as ah
>>> arm = ah.PlantFamily(
...     "payload_arm", 2,
...     parameters=[ah.Parameter("inertia", 0.05, "kg m^2", positive=True),
...                 ah.Parameter("moment", ah.TimeLaw("0.2 + 0.05 * sin(t)"), "kg m")],
...     body='''
...         f = -moment * 9.81 * sin(X[0]) / inertia
...         g = 1.0 / inertia''')
>>> plant = arm.plant()
>>> round(float(plant.f([0.5, 0.0], 0.0)), 4)        # -0.2 * 9.81 sin(0.5) / 0.05
-18.8127
>>> plant.parameters["moment"]
TimeLaw('0.2 + 0.05 * sin(t)')
"""

from __future__ import annotations

import ast
import functools
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import control as ct
import numpy as np

from ._checks import (
    MAX_ORDER,
    add_entry,
    check_finite,
    check_integer,
    check_name,
    check_positive,
    check_state_names,
    probe_plant,
    remove_entry,
)
from ._codegen import (
    MATH,
    MATH_CONSTANTS,
    MATH_FUNCTIONS,
    BlockCode,
    FixedConstants,
    ScalarFunction,
    block_functions,
    compiled_text,
)
from ._errors import SimulationError
from ._names import state_names

if TYPE_CHECKING:
    from .bounds import UncertaintyBounds

__all__ = ["TimeLaw", "Parameter", "PlantFamily", "sinusoid_law", "FAMILIES",
           "register_family", "unregister_family"]

_NUMPY = {**{name: getattr(np, {"fabs": "abs", "asin": "arcsin", "acos": "arccos",
                                "atan": "arctan", "atan2": "arctan2"}.get(name, name))
             for name in MATH_FUNCTIONS}, **MATH_CONSTANTS}
_IDENT = re.compile(r"\b([A-Za-z_]\w*)\b")


@functools.lru_cache(maxsize=1024)
def _names(expression: str, what: str) -> frozenset[str]:
    """The names an expression reads, refusing anything but arithmetic (once
    per text: an error is raised again on every call, as it is not cached)."""
    try:
        tree = ast.parse(expression.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"{what}: {expression!r} is not an expression ({exc.msg})") from None
    allowed = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Call, ast.Name, ast.Load,
               ast.Constant, ast.IfExp, ast.Compare, ast.BoolOp, ast.operator,
               ast.unaryop, ast.cmpop, ast.boolop, ast.Subscript)
    for node in ast.walk(tree):
        if not isinstance(node, allowed):
            raise ValueError(f"{what}: {expression!r} uses {type(node).__name__}; write "
                             "arithmetic on t, numbers and the math functions "
                             f"{', '.join(MATH_FUNCTIONS)}")
        if isinstance(node, ast.Subscript) and not (
                isinstance(node.value, ast.Name) and node.value.id == "X"
                and isinstance(node.slice, ast.Constant) and isinstance(node.slice.value, int)):
            raise ValueError(f"{what}: {expression!r}: only the states X[i] may be indexed")
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name)
                                               and node.func.id in MATH_FUNCTIONS):
            raise ValueError(f"{what}: {expression!r} calls "
                             f"{ast.unparse(node.func)}, which is not one of "
                             f"{', '.join(MATH_FUNCTIONS)}")
    return frozenset(n.id for n in ast.walk(tree) if isinstance(n, ast.Name))


class TimeLaw:
    """A parameter's law in time, written once as an expression of ``t``.

    Calling it evaluates the expression (a float for a float ``t``, an array
    for an array); a plant built with it writes the expression into its
    template, so that the fused and compiled right-hand sides evaluate the
    same operations.  Its coefficients, when named, are block constants: a
    change of their values does not change the generated code.

    Parameters
    ----------
    expression : str
        Arithmetic on ``t``, number literals, the coefficients' names and the
        functions of ``math`` the templates know (``sin``, ``cos``,
        ``exp``, ``tanh``, ``sqrt``, ...), e.g. ``'1 + 0.1 * sin(2 * t)'``.
    description : str, optional
        What the law describes, for the record; default ``''``.
    **coefficients : float
        Named coefficients of the expression, finite numbers (in the units
        the expression gives them; t is in s).

    Raises
    ------
    ValueError
        If ``expression`` is not a string or not arithmetic (a statement, an
        attribute, a call of a function outside the templates' math
        functions, an index), it reads a name other than ``t``, the
        coefficients and the math names, ``description`` is not a string, a
        coefficient is not a finite number, or a coefficient's name is
        reserved (a math name, ``t``, a leading ``_``) or not an identifier.

    See Also
    --------
    adaptive_hinf.sinusoid_law : The sinusoidal law, written in its simplest form.
    adaptive_hinf.Parameter : A family's parameter, whose default may be a law.
    adaptive_hinf.PlantFamily : The model whose template the law is written into.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> m = ah.TimeLaw("mean + amplitude * sin(frequency * t)", mean=1.0,
    ...                amplitude=0.1, frequency=2.0)
    >>> m(0.0), m
    (1.0, TimeLaw('mean + amplitude * sin(frequency * t)', mean=1.0, amplitude=0.1, frequency=2.0))
    >>> m([0.0, 0.25 * 3.141592653589793]).round(6)
    array([1. , 1.1])
    """

    __slots__ = ("expression", "description", "coefficients", "_code")

    def __init__(self, expression: str, /, description: str = "",
                 **coefficients: float) -> None:
        if not isinstance(expression, str):
            raise ValueError(f"a TimeLaw's expression must be a string, got {expression!r}")
        if not isinstance(description, str):
            raise ValueError(f"description must be a string, got {description!r}")
        coeffs = {k: check_finite(v, f"coefficient {k!r}") for k, v in coefficients.items()}
        names = _names(expression, "TimeLaw")
        unknown = names - set(MATH_FUNCTIONS) - set(MATH_CONSTANTS) - set(coeffs) - {"t"}
        if unknown:
            raise ValueError(f"TimeLaw {expression!r} reads {sorted(unknown)}: only t, the "
                             "coefficients given as keywords and the math functions")
        bad = [k for k in coeffs if k in MATH or k == "t" or not k.isidentifier()
               or k.startswith("_")]
        if bad:
            raise ValueError(f"TimeLaw coefficient names {bad} are reserved or invalid")
        self.expression = " ".join(expression.split())
        self.description = description
        self.coefficients = coeffs
        self._code = compiled_text(self.expression, f"<TimeLaw {self.expression}>", "eval")

    def __call__(self, t: Any) -> Any:
        if isinstance(t, (float, int)) and not isinstance(t, bool):
            return float(eval(self._code, dict(MATH), {**self.coefficients, "t": float(t)}))
        arr = np.asarray(t, dtype=float)
        value = eval(self._code, dict(_NUMPY), {**self.coefficients, "t": arr})
        return np.broadcast_to(np.asarray(value, dtype=float), arr.shape).copy()

    def template(self, names: Mapping[str, str]) -> str:
        """The expression with each coefficient renamed by ``names``.

        Parameters
        ----------
        names : mapping of str to str
            The new name (or text, e.g. a number literal) of each name of the
            expression to replace, by its current name; the names it does not
            hold are kept.

        Returns
        -------
        str
            The expression with the names replaced (whole identifiers only).

        See Also
        --------
        adaptive_hinf.PlantFamily.function : Writes a law into a family's
            template this way.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> law = ah.TimeLaw("mean + amplitude * sin(t)", mean=1.0, amplitude=0.1)
        >>> law.template({"mean": "m__mean", "amplitude": "0.1"})
        'm__mean + 0.1 * sin(t)'
        """
        return _IDENT.sub(lambda m: names.get(m.group(1), m.group(1)), self.expression)

    def __reduce__(self):
        return (_time_law, (self.expression, self.description, self.coefficients))

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, TimeLaw) and other.expression == self.expression
                and other.coefficients == self.coefficients)

    def __hash__(self) -> int:
        return hash((self.expression, tuple(sorted(self.coefficients.items()))))

    def __repr__(self) -> str:
        extra = "".join(f", {k}={v!r}" for k, v in self.coefficients.items())
        return f"TimeLaw({self.expression!r}{extra})"


def _time_law(expression: str, description: str, coefficients: dict) -> TimeLaw:
    return TimeLaw(expression, description, **coefficients)


def sinusoid_law(mean: float, amplitude: float, frequency: float, phase: float = 0.0,
                 *, description: str = "") -> TimeLaw:
    """``mean + amplitude sin(frequency t + phase)`` as a :class:`TimeLaw`.

    Written in the exact closed form where the phase is a multiple of a
    quarter turn (``cos`` for pi/2, ``-sin`` for pi, ``-cos`` for 3 pi/2) and
    without the terms that are exactly neutral (a zero mean, a unit frequency,
    a zero phase, a unit amplitude), so that the paper's ``2 (1 + cos t)``
    rounds as printed.

    Parameters
    ----------
    mean : float
        Constant term, finite (in the parameter's unit).
    amplitude : float
        Amplitude of the sinusoid, finite (in the parameter's unit).
    frequency : float
        Angular frequency [rad/s], finite.
    phase : float, optional
        Phase [rad], finite; default 0.
    description : str, optional
        What the law describes, for the record; default ``''``.

    Returns
    -------
    TimeLaw
        The law, with the coefficients it keeps (among ``mean``,
        ``amplitude``, ``frequency``, ``phase``) as named coefficients.

    Raises
    ------
    ValueError
        If ``mean``, ``amplitude``, ``frequency`` or ``phase`` is not a finite
        number, or ``description`` not a string.

    See Also
    --------
    adaptive_hinf.TimeLaw : The general law of an expression of t.
    adaptive_hinf.Parameter : A family's parameter, whose default may be a law.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.sinusoid_law(2.0, 2.0, 1.0, 3.141592653589793 / 2)
    TimeLaw('mean + amplitude * cos(t)', mean=2.0, amplitude=2.0)
    >>> ah.sinusoid_law(0.0, 6.0, 1.0)(3.141592653589793 / 2)
    6.0
    """
    mean = check_finite(mean, "mean")
    amplitude = check_finite(amplitude, "amplitude")
    frequency = check_finite(frequency, "frequency")
    phase = check_finite(phase, "phase")
    coeffs: dict[str, float] = {}
    arg = "t"
    if frequency != 1.0:
        arg, coeffs["frequency"] = "frequency * t", frequency
    quarter = {0.0: ("sin", ""), math.pi / 2: ("cos", ""), math.pi: ("sin", "-"),
               3 * math.pi / 2: ("cos", "-")}
    if phase in quarter:
        fn, sign = quarter[phase]
        wave = f"{fn}({arg})"
    else:
        fn, sign = "sin", ""
        wave = f"sin({arg} + phase)"
        coeffs["phase"] = phase
    term = wave if amplitude == 1.0 else f"amplitude * {wave}"
    if amplitude != 1.0:
        coeffs["amplitude"] = amplitude
    if mean == 0.0:
        expression = f"-{term}" if sign else term
        if sign and amplitude != 1.0:
            expression = f"-amplitude * {wave}"
    else:
        expression = f"mean {'-' if sign else '+'} {term}"
        coeffs = {"mean": mean, **coeffs}
    return TimeLaw(expression, description, **coeffs)


@dataclass(frozen=True)
class Parameter:
    """One parameter of a :class:`PlantFamily`.

    Parameters
    ----------
    name : str
        Its name in the template (an identifier).
    default : float, TimeLaw or callable
        The value a plant gets unless given: a number, a :class:`TimeLaw`,
        or a function of t.
    unit : str, optional
        Its unit (e.g. ``'kg'``), for the record and for labels; default ``''``.
    positive : bool, optional
        Whether a number must be > 0 (``allow_zero``: >= 0); default False
        (any finite number).
    allow_zero : bool, optional
        With ``positive``, whether 0 is allowed; default False.
    description : str, optional
        What it is; default ``''``.
    range : (float, float), optional
        The interval the family's default bounds assume the value stays in
        (over time, for a law or a function); :meth:`PlantFamily.check_design_set`
        reports where it leaves it.  Default: no assumption.

    Raises
    ------
    ValueError
        If ``name`` is not an identifier, is ``t``, ``X`` or a math name, or
        starts with ``'_'``; ``default`` is neither a finite number (> 0, or
        >= 0 with ``allow_zero``, when ``positive``), a :class:`TimeLaw` nor a
        callable; or ``range`` is not ``(low, high)`` with ``low <= high``.

    See Also
    --------
    adaptive_hinf.PlantFamily : The family the parameter belongs to.
    adaptive_hinf.TimeLaw : A law in time, a parameter's value or default.

    Notes
    -----
    A callable value with an attribute ``law`` that is a :class:`TimeLaw` is
    replaced by that law (as the plants' ``paper_*`` functions are).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> mass = ah.Parameter("mass", 1.0, "kg", positive=True, range=(0.5, 2))
    >>> mass.default, mass.range, mass.check(2)
    (1.0, (0.5, 2.0), 2.0)
    >>> mass.check(-1.0)
    Traceback (most recent call last):
        ...
    ValueError: mass must be finite and > 0, got -1.0 (give a number, a TimeLaw or a function of t)
    """

    name: str
    default: Any
    unit: str = ""
    positive: bool = False
    allow_zero: bool = False
    description: str = ""
    range: tuple | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier() \
                or self.name in MATH or self.name.startswith("_") or self.name in ("t", "X"):
            raise ValueError(f"parameter name {self.name!r} must be an identifier other "
                             "than t, X, the math names, and not start with '_'")
        object.__setattr__(self, "default", self.check(self.default))
        if self.range is not None:
            try:
                lo, hi = (float(v) for v in self.range)
            except (TypeError, ValueError):
                raise ValueError(f"{self.name}: range must be (low, high), two numbers, got "
                                 f"{self.range!r}") from None
            if not lo <= hi:
                raise ValueError(f"{self.name}: range must be (low, high) with low <= high, "
                                 f"got {self.range!r}")
            object.__setattr__(self, "range", (lo, hi))

    def check(self, value: Any) -> Any:
        """Check a value of the parameter.

        Parameters
        ----------
        value : float, TimeLaw or callable
            A number (in the parameter's unit), a :class:`TimeLaw` or a
            function of t (s).

        Returns
        -------
        float, TimeLaw or callable
            A number as a float, a law as given, a function as given, or its
            attribute ``law`` where that is a :class:`TimeLaw`.

        Raises
        ------
        ValueError
            If ``value`` is neither a callable nor a finite number (> 0, or
            >= 0 with ``allow_zero``, where ``positive``).

        See Also
        --------
        adaptive_hinf.PlantFamily.values : Checks every value given to a family.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> mass = ah.Parameter("mass", 1.0, "kg", positive=True)
        >>> mass.check(3)
        3.0
        >>> mass.check(ah.paper_cart_mass)          # a function that declares its law
        TimeLaw('mean + amplitude * sin(frequency * t)', mean=1.0, frequency=2.0, amplitude=0.1)
        >>> mass.check("1 kg")
        Traceback (most recent call last):
            ...
        ValueError: mass must be a real number, got '1 kg' (give a number, ...)
        """
        if isinstance(value, TimeLaw):
            return value
        if callable(value):       # a function that declares its law is that law
            law = getattr(value, "law", None)
            return law if isinstance(law, TimeLaw) else value
        try:
            if self.positive:
                return check_positive(value, self.name, allow_zero=self.allow_zero)
            return check_finite(value, self.name)
        except ValueError as exc:
            raise ValueError(f"{exc} (give a number, a TimeLaw or a function of t)") from None


def template_statements(body: str) -> list[str]:
    """The statements of a template body (a line, or lines inside open brackets)."""
    out, buf, depth = [], [], 0
    for line in body.splitlines():
        buf.append(line)
        depth += line.count("(") + line.count("[") - line.count(")") - line.count("]")
        if depth <= 0:
            out.append(" ".join(buf))
            buf, depth = [], 0
    if buf:
        out.append(" ".join(buf))
    return out


class _Stop:
    """A stop of a plant's simulation where its model leaves its domain."""

    def __init__(self, message: Callable[[float, np.ndarray], str]) -> None:
        self.message = message

    def __call__(self, t, X):
        raise SimulationError(self.message(t, X))


def _compiled_stops(stops: tuple, name: str) -> tuple:
    """A family's stop conditions compiled once, with their messages."""
    return tuple((compiled_text(cond, f"<{name} stop>", "eval"), message)
                 for cond, message in stops)


def _stop_if_outside(conditions: tuple, X, t) -> None:
    """Raise the stop of the first condition that holds at (X, t)."""
    if conditions:
        ns = {**MATH, "X": X, "t": t}
        for code, message in conditions:
            if eval(code, ns):  # noqa: S307 - the family's own condition
                raise SimulationError(message(t, X))


class _Guarded(ScalarFunction):
    """A plant's ``f(X, t)`` or ``g(X, t)`` as a template with the values
    written in, which other blocks inline (a drive, a nominal model), and which,
    called, first stops where the model leaves its domain (``stops``)."""

    def __init__(self, name: str, params: tuple, results: tuple, body: str,
                 stops: tuple = ()) -> None:
        super().__init__(name, params, results, body)
        self.stops = tuple(stops)
        self._conditions = _compiled_stops(self.stops, name)

    def __call__(self, *args):
        _stop_if_outside(self._conditions, args[0], args[1])
        return self._fn(*args)

    def __reduce__(self):
        return (_Guarded, (self.name, self.params, self.results, self.body, self.stops))


class _Evaluated:
    """``f(X, t)``, ``g(X, t)`` or ``(f, g)`` of a plant built from a family:
    its template function with the parameter values (numbers, and laws or
    functions evaluated at t)."""

    def __init__(self, fn: ScalarFunction, args: tuple, index: int | None,
                 stops: tuple = ()) -> None:
        self.fn, self.args, self.index, self.stops = fn, args, index, tuple(stops)
        self.__name__ = fn.name + ("" if index is None else ("_f", "_g")[index])
        self.__qualname__ = self.__name__
        self._conditions = _compiled_stops(self.stops, self.__name__)

    def __getstate__(self):
        return {k: v for k, v in vars(self).items() if k != "_conditions"}

    def __setstate__(self, state):
        vars(self).update(state)
        self._conditions = _compiled_stops(self.stops, self.__name__)

    def __call__(self, X, t):
        X = np.asarray(X, dtype=float)
        _stop_if_outside(self._conditions, X, t)
        values = [a(t) if callable(a) else a for a in self.args]
        out = self.fn(X, t, *values)
        return out if self.index is None else out[self.index]


@dataclass(frozen=True)
class PlantFamily:
    """A plant family: the model of a control-affine plant (1), written once.

    Parameters
    ----------
    name : str
        The family's name (an identifier), e.g. ``'cart_pendulum'``.
    order : int
        n, the number of states.
    parameters : sequence of Parameter
        Its parameters, with their defaults.
    body : str
        Straight-line template assigning ``f`` and ``g`` (one statement a
        line) from the states ``X[0]``, ..., ``X[n-1]``, the time ``t``, the
        parameters by name and the functions of ``math`` the templates
        know; temporaries are local names.
    theta : callable, optional
        ``theta(values, t) -> array``: the true parameter ``theta(t)`` that
        the family's default bounds refer to, from the plant's parameter
        values (laws and functions are called at t).  A module-level
        function, so that it pickles.  Default None: no true parameter.
    stops : sequence of (str, callable), optional
        Where the model leaves its domain: a condition on ``X[i]`` and ``t``
        (e.g. ``'not X[0] < 0.0'``) and a module-level function
        ``message(t, X) -> str``; a simulation reaching the condition stops
        with :class:`~adaptive_hinf.SimulationError` and that message.
        Default none.
    state_units : sequence of str, optional
        Units of the n states (default dimensionless, ``'1'`` each).
    input_unit : str, optional
        Unit of u; default ``'1'``.
    reference_amplitude : float, optional
        The amplitude of the references of the family's tasks (the scale of
        their tracking claims), in the unit of the first state; default None.
    design_set : callable, optional
        ``design_set(values, T, **bound_values) -> str``: why the parameter
        values leave the set the default bounds were designed for on
        [0, T] ('' if they do not), beyond the parameters' ``range``; what
        sweeps check.  Default None: the ranges alone.
    description : str, optional
        One line: what the plant is; default ``''``.
    bounds : callable, optional
        The factory of the family's default bounds (``bounds(**kwargs) ->
        UncertaintyBounds``), the bounds that ``theta`` refers to; default
        None (:meth:`default_bounds` then refuses).
    source : str, optional
        Where the model is from (its references), in reST; default ``''``.
        The table of the plant library (``docs/gallery_plants.md``) shows it.
    form : str, optional
        How the physical model is written in the form (1) (``'as is'``, or
        the change of coordinates), and what in it varies, in reST; default
        ``''``.  The table of the plant library shows it.

    Raises
    ------
    ValueError
        If ``name`` is not an identifier; ``order`` not an integer >= 1;
        ``parameters`` not all :class:`Parameter` objects or their names not
        distinct; a line of ``body`` assigns no single name, or ``body`` does
        not assign both ``f`` and ``g``; ``state_units`` does not name
        ``order`` units; a stop's condition is not arithmetic on ``X[i]``
        and ``t``, or its message not callable; or ``source`` or ``form`` is
        not a string.

    See Also
    --------
    adaptive_hinf.Parameter : One parameter of the family.
    adaptive_hinf.register_family : Adds a family to :data:`~adaptive_hinf.FAMILIES`.
    adaptive_hinf.ControlAffinePlant : The block that :meth:`PlantFamily.plant` builds.
    adaptive_hinf.bounds.template_bounds : Bounds of a family's template.

    Examples
    --------
    See the module docstring; the toolbox's own families are in
    :data:`FAMILIES`:

    >>> import adaptive_hinf as ah
    >>> fam = ah.FAMILIES["cart_pendulum"]
    >>> fam.order, [p.name for p in fam.parameters]
    (2, ['length', 'gravity', 'cart_mass', 'pole_mass'])
    >>> fam.theta_of(fam.defaults())(0.0)        # eta(0) = 0.25 / 1.25
    array([0.2])
    """

    name: str
    order: int
    parameters: tuple
    body: str
    theta: Callable | None = None
    stops: tuple = ()
    state_units: tuple = ()
    input_unit: str = "1"
    reference_amplitude: float | None = None
    design_set: Callable | None = None
    description: str = ""
    bounds: Callable | None = None
    source: str = ""
    form: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"family name must be an identifier, got {self.name!r}")
        n = self.order
        check_integer(n, "order", 1)
        params = tuple(self.parameters)
        if not all(isinstance(p, Parameter) for p in params):
            raise ValueError("parameters must be Parameter objects")
        names = [p.name for p in params]
        if len(set(names)) != len(names):
            raise ValueError(f"parameter names must be distinct, got {names}")
        object.__setattr__(self, "parameters", params)
        body = "\n".join(ln.strip() for ln in self.body.splitlines() if ln.strip())
        assigned = set()
        for line in template_statements(body):
            target = line.split("=", 1)[0].strip() if "=" in line else ""
            if not target.isidentifier():
                raise ValueError(f"family {self.name!r}: every line of the body must "
                                 f"assign one name, got {line!r}")
            assigned.add(target)
        if not {"f", "g"} <= assigned:
            raise ValueError(f"family {self.name!r}: the body must assign f and g")
        object.__setattr__(self, "body", body)
        units = tuple(self.state_units) or ("1",) * n
        if len(units) != n:
            raise ValueError(f"state_units must name {n} units, got {units}")
        object.__setattr__(self, "state_units", units)
        object.__setattr__(self, "stops", tuple(self.stops))
        for field in ("source", "form"):
            if not isinstance(getattr(self, field), str):
                raise ValueError(f"family {self.name!r}: {field} must be a string, got "
                                 f"{getattr(self, field)!r}")
        for cond, message in self.stops:
            _names(cond, f"family {self.name!r} stop condition")
            if not callable(message):
                raise ValueError("a stop's message must be a function message(t, X) -> str")

    def __repr__(self) -> str:
        params = ", ".join(p.name for p in self.parameters)
        return f"PlantFamily({self.name!r}, order={self.order}, parameters=[{params}])"

    # --- values -----------------------------------------------------------------

    def defaults(self) -> dict:
        """The default parameter values, by name.

        Returns
        -------
        dict
            ``name -> default`` (a float, a :class:`TimeLaw` or a function of
            t), in the order of ``parameters``.

        See Also
        --------
        adaptive_hinf.PlantFamily.values : The defaults with some values replaced.
        adaptive_hinf.PlantFamily.plant : A plant of the family.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> ah.FAMILIES["duffing_holmes"].defaults()
        {'p1': -1.0, 'p2': 0.25, 'q': 0.3, 'omega': 1.0}
        """
        return {p.name: p.default for p in self.parameters}

    def values(self, **given: Any) -> dict:
        """The parameter values: the defaults updated with ``given``, each checked.

        Parameters
        ----------
        **given : float, TimeLaw or callable
            Values replacing the defaults, by parameter name (numbers in the
            parameters' units, laws, or functions of t).

        Returns
        -------
        dict
            ``name -> value`` for every parameter, in the order of
            ``parameters``; each given value as :meth:`Parameter.check` returns it.

        Raises
        ------
        ValueError
            If a name is not one of the family's parameters (the message
            lists them), or a value fails its parameter's check.

        See Also
        --------
        adaptive_hinf.PlantFamily.defaults : The values when none is given.
        adaptive_hinf.Parameter.check : The check of one value.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> fam = ah.FAMILIES["duffing_holmes"]
        >>> fam.values(q=0.5)
        {'p1': -1.0, 'p2': 0.25, 'q': 0.5, 'omega': 1.0}
        >>> fam.values(forcing=0.5)
        Traceback (most recent call last):
            ...
        ValueError: duffing_holmes has no parameter(s) ['forcing']; its parameters are ['p1', ...]
        """
        known = {p.name: p for p in self.parameters}
        unknown = set(given) - set(known)
        if unknown:
            raise ValueError(f"{self.name} has no parameter(s) {sorted(unknown)}; its "
                             f"parameters are {list(known)}")
        return {nm: (p.check(given[nm]) if nm in given else p.default)
                for nm, p in known.items()}

    # --- the generated template --------------------------------------------------

    def function(self, values: Mapping[str, Any], *, literal: bool = False
                 ) -> tuple[ScalarFunction, tuple]:
        """The template function of f and g for ``values``, and its arguments
        after ``X, t``.

        A number is an argument (``literal=True``: written into the body), a
        TimeLaw's coefficients are arguments (literals with ``literal``) and
        its expression is written into the body, a function of t is an
        argument evaluated by the caller at t.

        Parameters
        ----------
        values : mapping of str to float, TimeLaw or callable
            A value for every parameter, checked (as :meth:`values` returns
            them).
        literal : bool, optional
            Whether the numbers (and the laws' coefficients) are written into
            the body as literals instead of being arguments; default False.

        Returns
        -------
        function : ScalarFunction
            ``function(X, t, *args) -> (f, g)``, named ``'<family>_fg'``.
        args : tuple
            The values of its arguments after ``X, t``, in order: numbers, and
            the functions of t, which the caller evaluates at t before the call.

        Raises
        ------
        KeyError
            If ``values`` lacks one of the parameters.

        See Also
        --------
        adaptive_hinf.PlantFamily.plant : The block, which calls this function.
        adaptive_hinf.TimeLaw.template : How a law is written into the body.

        Examples
        --------
        The mass is a law without coefficients, written into the body; the
        other values are arguments:

        >>> import numpy as np
        >>> import adaptive_hinf as ah
        >>> fam = ah.FAMILIES["mass_spring_damper"]
        >>> fg, args = fam.function(fam.defaults())
        >>> fg.params, args
        (('X', 't', 'damping', 'stiffness', 'hardening'), (2.0, 20.0, 5.0))
        >>> f, g = fg(np.array([0.1, 0.0]), 0.0, *args)
        >>> round(float(f), 4), round(float(g), 4)     # -(20 x1 + 5 x1^3) / m, 1 / m
        (-2.005, 1.0)
        >>> fam.function(fam.defaults(), literal=True)[0].params
        ('X', 't')
        """
        params, args, lines = ["X", "t"], [], []
        for p in self.parameters:
            v = values[p.name]
            if isinstance(v, TimeLaw):
                names = {c: f"{p.name}__{c}" for c in v.coefficients}
                if literal:
                    lines.append(f"{p.name} = {v.template(_literals(v.coefficients))}")
                else:
                    params += list(names.values())
                    args += list(v.coefficients.values())
                    lines.append(f"{p.name} = {v.template(names)}")
            elif callable(v):
                params.append(p.name)
                args.append(v)
            elif literal:
                lines.append(f"{p.name} = {float(v)!r}")
            else:
                params.append(p.name)
                args.append(float(v))
        body = "\n".join(lines + [self.body])
        return ScalarFunction(f"{self.name}_fg", tuple(params), ("f", "g"), body), tuple(args)

    def plant(self, *, name: str = "plant", states: Sequence[str] | None = None,
              **values: Any) -> ControlAffinePlant:
        """A :class:`~adaptive_hinf.ControlAffinePlant` of this family.

        Parameters
        ----------
        name : str, optional
            Block name, default ``'plant'``.
        states : list of str, optional
            State names; default ``['x[0]', ..., 'x[n-1]']``.
        **values
            Parameter values (numbers, TimeLaws or functions of t) replacing
            the defaults, as for :meth:`values`.

        Returns
        -------
        ControlAffinePlant
            The block (inputs ``u``, ``d``); its attributes ``parameters``
            (the values, by name), ``family`` (this family) and ``theta``
            (:meth:`theta_of` the values).

        Raises
        ------
        ValueError
            If a value is refused by :meth:`values`; ``name`` is not a
            non-empty string free of ``'.'``; ``states`` are not n distinct
            such strings; or, at the test states, f or g raises (other than
            for a state outside the model's domain) or returns no real number.

        See Also
        --------
        adaptive_hinf.PlantFamily.values : The values the plant gets.
        adaptive_hinf.PlantFamily.default_bounds : The family's bounds.
        adaptive_hinf.control_affine_plant : A plant from f and g alone.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> fam = ah.FAMILIES["cart_pendulum"]
        >>> plant = fam.plant(name="arm", cart_mass=1.0, pole_mass=0.1)
        >>> plant.name, plant.family is fam, plant.theta(0.0).round(4)   # 0.1 / 1.1
        ('arm', True, array([0.0909]))
        """
        vals = self.values(**values)
        return ControlAffinePlant._from_family(self, vals, name=name, states=states)

    def theta_of(self, values: Mapping[str, Any]) -> Callable[[float], np.ndarray] | None:
        """The true parameter ``theta(t)`` for the parameter ``values``.

        Parameters
        ----------
        values : mapping of str to float, TimeLaw or callable
            The parameter values (as :meth:`values` returns them); laws and
            functions are called at t.

        Returns
        -------
        callable or None
            ``theta(t) -> numpy.ndarray`` (t in s), picklable; None when the
            family declares no ``theta``.

        See Also
        --------
        adaptive_hinf.PlantFamily.default_bounds : The bounds ``theta`` refers to.
        adaptive_hinf.PlantFamily.plant : A plant, whose ``theta`` this is.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> fam = ah.FAMILIES["genesio_tesi"]
        >>> theta = fam.theta_of(fam.defaults())
        >>> theta(0.0).round(6)                  # (6 sin t, 2 + 2 cos t, 1.2 - sin t)
        array([0. , 4. , 1.2])
        """
        if self.theta is None:
            return None
        return functools.partial(_theta, self.theta, dict(values))

    def check_design_set(self, values: Mapping[str, Any], T: float, **bound_values: Any
                         ) -> str:
        """Why ``values`` leave the set the bounds were designed for on
        [0, T], or '': each parameter against its ``range`` (sampled at
        ``samples`` times for a law or a function), then the family's own
        ``design_set``.

        Parameters
        ----------
        values : mapping of str to float, TimeLaw or callable
            The parameter values: at least those of the parameters with a
            ``range`` and those the family's ``design_set`` reads
            (:meth:`values` gives them all).
        T : float
            Horizon (s).
        **bound_values
            ``samples`` (int, the number of times on [0, T], default 2001) and
            the bounds' values the family's ``design_set`` reads (e.g.
            ``m_max`` of :func:`~adaptive_hinf.cart_pendulum_bounds`).

        Returns
        -------
        str
            The reasons, joined by ``'; '``; ``''`` if the values stay in the set.

        Raises
        ------
        KeyError
            If ``values`` lacks a parameter that has a ``range``.

        See Also
        --------
        adaptive_hinf.PlantFamily.default_bounds : The bounds the set belongs to.
        adaptive_hinf.Parameter : Whose ``range`` is checked.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> fam = ah.FAMILIES["mass_spring_damper"]
        >>> fam.check_design_set(fam.values(mass=2.0), 20.0)
        'mass = 2 kg leaves [1, 1.5] kg (at t = 0 s)'
        >>> cart = ah.FAMILIES["cart_pendulum"]
        >>> cart.check_design_set(cart.defaults(), 20.0)
        ''
        >>> cart.check_design_set(cart.defaults(), 20.0, m_max=1.0)
        'm_c(t) reaches 1.1 kg > m_max = 1 kg (t = 10.2 s); b(X) assumes m_p <= m_c <= m_max'
        """
        samples = int(bound_values.pop("samples", 2001))
        t = np.linspace(0.0, float(T), samples)
        why = []
        for p in self.parameters:
            if p.range is None:
                continue
            v = np.broadcast_to(np.asarray(value_at(values[p.name], t), dtype=float), t.shape)
            lo, hi = p.range
            out = (v < lo) | (v > hi)
            if np.any(out):
                k = int(np.argmax(out))
                why.append(f"{p.name} = {v[k]:.4g} {p.unit} leaves [{lo:g}, {hi:g}] {p.unit} "
                           f"(at t = {t[k]:.3g} s)".replace("  ", " "))
        if self.design_set is not None:
            own = self.design_set(dict(values), T, samples=samples, **bound_values)
            if own:
                why.append(own)
        return "; ".join(why)

    def default_bounds(self, **kwargs: Any) -> UncertaintyBounds:
        """The family's default bounds: its ``bounds`` factory called with ``kwargs``.

        Parameters
        ----------
        **kwargs
            The factory's keywords (e.g. ``m_max`` of
            :func:`~adaptive_hinf.cart_pendulum_bounds`).

        Returns
        -------
        UncertaintyBounds
            The bounds that ``theta`` refers to.

        Raises
        ------
        ValueError
            If the family declares no ``bounds``; what the factory raises
            propagates.

        See Also
        --------
        adaptive_hinf.PlantFamily.theta_of : The true parameter the bounds refer to.
        adaptive_hinf.PlantFamily.check_design_set : Where the bounds hold.
        adaptive_hinf.bounds.template_bounds : Bounds of a family without a factory.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> bounds = ah.FAMILIES["cart_pendulum"].default_bounds(m_max=1.2)
        >>> bounds.n_params, bounds.description
        (1, 'cart-pendulum (27): l=0.3, gravity=9.8, m_max=1.2')
        >>> ah.PlantFamily("integrator", 1, parameters=[],
        ...                body="f = 0.0\\ng = 1.0").default_bounds()
        Traceback (most recent call last):
            ...
        ValueError: family 'integrator' declares no default bounds; give UncertaintyBounds ...
        """
        if self.bounds is None:
            raise ValueError(f"family {self.name!r} declares no default bounds; give "
                             "UncertaintyBounds (or bounds.template_bounds) yourself")
        return self.bounds(**kwargs)


def _literals(coefficients: dict[str, float]) -> dict[str, str]:
    """Each coefficient's name mapped to its value written as a literal."""
    return {k: repr(float(v)) for k, v in coefficients.items()}


def _theta(theta: Callable, values: dict, t: float) -> np.ndarray:
    return np.asarray(theta(values, t), dtype=float)


def value_at(value: Any, t: Any) -> Any:
    """A parameter value (number, law or function of t) at t."""
    return value(t) if callable(value) else value


#: The toolbox's plant families, by name (see :func:`register_family`).
FAMILIES: dict[str, PlantFamily] = {}


def register_family(family: PlantFamily, *, replace: bool = False) -> PlantFamily:
    """Add a family to :data:`FAMILIES` (by its name) and return it.

    A family equal (``==``) to the one registered under its name is left as
    it is, so that running a definition twice registers it once; a different
    family of a name already registered is refused unless ``replace``.

    Parameters
    ----------
    family : PlantFamily
        The family to register.
    replace : bool, optional
        Replace a different family registered under the same name; default
        False.

    Returns
    -------
    PlantFamily
        The family registered under its name: ``family``, or the equal one
        registered already (so that the call can decorate a definition).

    Raises
    ------
    ValueError
        If ``family`` is not a :class:`PlantFamily`, or a different family
        of its name is registered already (without ``replace``).

    See Also
    --------
    adaptive_hinf.unregister_family : Removes a family.
    adaptive_hinf.PlantFamily : The description of a family.
    adaptive_hinf.FAMILIES : The registry it adds to.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> fam = ah.register_family(ah.PlantFamily(
    ...     "double_integrator", 2, parameters=[ah.Parameter("gain", 1.0, positive=True)],
    ...     body="f = 0.0\\ng = gain"))
    >>> ah.FAMILIES["double_integrator"] is fam
    True
    >>> ah.unregister_family("double_integrator") is fam
    True
    """
    if not isinstance(family, PlantFamily):
        raise ValueError(f"family must be a PlantFamily, got {type(family).__name__}")
    return add_entry(FAMILIES, family.name, family, "plant family", replace)


def unregister_family(name: str) -> PlantFamily:
    """Remove a family from :data:`FAMILIES` and return it.

    Parameters
    ----------
    name : str
        The name of a registered family.

    Returns
    -------
    PlantFamily
        The family removed.

    Raises
    ------
    ValueError
        If no family of that name is registered (the message lists those
        that are).

    See Also
    --------
    adaptive_hinf.register_family : Adds a family.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.unregister_family("no_such_family")   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: no plant family 'no_such_family' is registered (registered: 'cart_pendulum', ...
    """
    return remove_entry(FAMILIES, name, "plant family")


ScalarFn = Callable[[np.ndarray, float], float]
PairFn = Callable[[np.ndarray, float], tuple[float, float]]


class ControlAffinePlant(ct.NonlinearIOSystem):
    """A control-affine plant ``x_n' = f(X,t) + g(X,t) u + d`` (1).

    Made by :func:`control_affine_plant`, by
    :meth:`adaptive_hinf.PlantFamily.plant` and the named plants of this module.
    Besides everything a :class:`control.NonlinearIOSystem` offers, it keeps
    its model for audits and tests.

    Parameters
    ----------
    f, g : callable
        ``f(X, t) -> float`` and ``g(X, t) -> float``, X the state (an array
        of n floats, in the states' units) and t the time [s].  Not probed
        here (:func:`control_affine_plant` probes them).
    n : int
        Order of the plant, an integer in 1..1000.
    name : str
        Block name.
    states : list of str
        The n state (and output) names, distinct, non-empty, without ``'.'``.
    fg : callable, optional
        ``fg(X, t) -> (f, g)``, both at once (sharing their common terms),
        used by the block's right-hand side in place of ``f`` and ``g``;
        default None.

    Attributes
    ----------
    f, g : callable
        ``f(X, t)`` and ``g(X, t)``, each returning a float.
    order : int
        The order n of the plant (its number of states).
    parameters : dict
        The parameter values the block was built with, by name: numbers,
        :class:`~adaptive_hinf.TimeLaw` objects or functions of t
        (``cart_mass``, ``pole_mass``, ``length``, ``gravity`` of
        :func:`cart_pendulum`; ``a``, ``b``, ``c`` of :func:`genesio_tesi`);
        empty when the plant was given as ``f``, ``g``.
    family : PlantFamily or None
        The family the plant was built from (None for ``f``, ``g`` given).
    theta : callable or None
        ``theta(t)``, the true parameter that the family's default bounds
        refer to (None when unknown).

    Raises
    ------
    ValueError
        If ``f`` or ``g`` is not callable, ``fg`` is neither None nor callable,
        ``n`` is not an integer in 1..1000, ``name`` is not a non-empty string free
        of ``'.'``, or ``states`` is not a list of n distinct non-empty names
        without ``'.'``.

    See Also
    --------
    adaptive_hinf.control_affine_plant : The factory that checks f and g first.
    adaptive_hinf.PlantFamily.plant : A plant from a family's template.
    adaptive_hinf.TransformedPlant : A plant reached by a change of coordinates.
    adaptive_hinf.bounds.audit : Checks bounds against the plant's f and g.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> plant = ah.ControlAffinePlant(lambda X, t: -X[0], lambda X, t: 2.0, 2,
    ...                               name="spring", states=["x[0]", "x[1]"])
    >>> plant.order, plant.input_labels
    (2, ['u', 'd'])
    >>> plant.dynamics(0.0, [1.0, 0.5], [3.0, 0.1])     # [x2, -x1 + 2 u + d]
    array([0.5, 5.1])
    """

    family: Any = None
    theta: Callable[[float], np.ndarray] | None = None

    def __init__(self, f: ScalarFn, g: ScalarFn, n: int, *, name: str,
                 states: list[str], fg: PairFn | None = None) -> None:
        if not callable(f) or not callable(g):
            raise ValueError("f and g must be callables f(X, t) and g(X, t)")
        if fg is not None and not callable(fg):
            raise ValueError("fg must be None or a callable fg(X, t) -> (f, g)")
        n = check_integer(n, "plant order n", 1, MAX_ORDER)
        check_name(name)
        states = check_state_names(states, n)
        self.f = f
        self.g = g
        self.order = n
        self.parameters: dict[str, Any] = {}
        if fg is None:
            last = f"dx{n - 1} = k_f(X, t) + k_g(X, t) * u0 + u1"
        else:   # f and g evaluated together, sharing their common terms
            last = f"_f, _g = k_fg(X, t)\ndx{n - 1} = _f + _g * u0 + u1"
        users = {"k_f": "the plant's f(X, t)", "k_g": "the plant's g(X, t)"}
        if fg is not None:
            users["k_fg"] = "the plant's fg(X, t)"
        self._build(n, name, states, "\n".join(
            [f"dx{i} = x{i + 1}" for i in range(n - 1)] + [last]),
            {"k_f": f, "k_g": g, "k_fg": fg}, functions=users)

    def _build(self, n: int, name: str, states: list[str], update: str, constants: dict,
               stops: tuple = (), functions: dict[str, str] | None = None) -> None:
        setup = FixedConstants(constants, block=name, functions=functions)
        self._code = BlockCode(
            ninputs=2, noutputs=n, nstates=n, setup=setup,
            output="\n".join(f"y{i} = x{i}" for i in range(n)), update=update,
            feedthrough=False, state_outputs=True, stops=stops)
        updfcn, outfcn = block_functions(self._code, name)
        ct.NonlinearIOSystem.__init__(self, updfcn, outfcn, inputs=["u", "d"],
                                      outputs=states, states=states, name=name)

    @classmethod
    def _from_family(cls, family, values: dict, *, name: str,
                     states: Sequence[str] | None = None, **extra: Any):
        """A plant of ``family`` with the checked parameter ``values``: its
        update template calls the family's template function with the
        numbers and the laws' coefficients as block constants and the
        functions of t evaluated at t."""
        n = family.order
        check_name(name)
        states = state_names(n) if states is None else check_state_names(states, n)
        fg, args = family.function(values)
        constants: dict[str, Any] = {"k_fg": fg}
        call, pre, users = [], [], {}
        for pname, value in zip(fg.params[2:], args, strict=True):
            constants[f"k_{pname}"] = value
            if callable(value):
                users[f"k_{pname}"] = f"the parameter {pname} (a function of t)"
                pre.append(f"_p_{pname} = k_{pname}(t)")
                call.append(f"_p_{pname}")
            else:
                call.append(f"k_{pname}")
        stop_lines, stops = [], []
        for i, (cond, message) in enumerate(family.stops):
            constants[f"k_stop{i}"] = _Stop(message)
            stops.append(f"k_stop{i}")
            cond = re.sub(r"\bX\[(\d+)\]", r"x\1", cond)
            stop_lines += [f"if {cond}:", f"    k_stop{i}(t, X)"]
        update = "\n".join([f"dx{i} = x{i + 1}" for i in range(n - 1)] + stop_lines + pre
                           + [f"_f, _g = k_fg(X, t{''.join(', ' + c for c in call)})",
                              f"dx{n - 1} = _f + _g * u0 + u1"])
        plant = cls.__new__(cls)
        f: Any
        g: Any
        if any(callable(a) for a in args):
            f = _Evaluated(fg, args, 0, family.stops)
            g = _Evaluated(fg, args, 1, family.stops)
        else:      # templates with the values written in: other blocks inline them
            lit, _ = family.function(values, literal=True)
            f = _Guarded(f"{family.name}_f", ("X", "t"), ("f",), lit.body, family.stops)
            g = _Guarded(f"{family.name}_g", ("X", "t"), ("g",), lit.body, family.stops)
        probe_plant(f, g, n)        # a mistake in the body is named here, not in a run
        plant.f, plant.g, plant.order = f, g, n
        plant.parameters = dict(values)
        plant.family = family
        plant.theta = family.theta_of(values)
        for key, value in extra.items():
            setattr(plant, key, value)
        plant._build(n, name, states, update, constants, tuple(stops), functions=users)
        return plant
