"""The toolbox's exception and warning classes (:class:`SimulationError`,
:class:`DesignHintWarning`), and the errors a simulation stops with, written
once for every integration path.

``simulate`` (its ``solve_ivp`` and ``odeint`` paths, python-control's
evaluation) and the fused right-hand side (``adaptive_hinf._fused``, Python or
compiled) raise these, so that a stop says the same thing whichever path ran:
the time, the state, the cause when a block can tell, and the remedy.

The record each path keeps of where it is, for those messages, is written
here too: :class:`EvaluationCounter` for a Python right-hand side, and the
header of the constant array ``k`` of a compiled one (``k[K_COUNT]`` the
evaluations, ``k[K_BUDGET]`` their budget, ``k[K_ERROR]`` the code of a stop,
``k[K_TIME]`` its time and ``k[K_HEADER:K_HEADER + nx]`` its state).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["describe", "causes", "budget_error", "nonfinite_error", "solver_stop_error",
           "size_error", "EvaluationCounter", "K_COUNT", "K_BUDGET", "K_ERROR", "K_TIME",
           "K_HEADER", "SimulationError", "DesignHintWarning"]


class SimulationError(RuntimeError):
    """A simulation could not go on; the message names the time, the
    offending quantity and the state.

    See Also
    --------
    adaptive_hinf.simulate : Raises it when a run stops.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> plant = ah.magnetic_levitation()           # holds for gaps y = -x1 > 0
    >>> try:
    ...     plant.f([0.01, 0.0], 0.0)
    ... except ah.SimulationError as exc:
    ...     print(str(exc).split(":")[0])
    the ball touches the coil face (gap y = -x1 = -0.01 m <= 0) at t = 0.0 s
    """


class DesignHintWarning(UserWarning):
    """A loop of Theorem 1 or 2 built with a design that will track poorly,
    found from its numbers when it is built (a sliding-surface root that does
    not decay; ``|s(0)|`` far below the smoothing ``delta1``).
    :func:`adaptive_hinf.design.design_report` says more and what to change;
    ``warnings.simplefilter("ignore", ah.DesignHintWarning)`` silences it.

    See Also
    --------
    adaptive_hinf.design.design_report : The report that explains the hint.
    adaptive_hinf.scenario.SMALL_S_RATIO : The threshold on ``abs(s(0)) / delta1``.

    Examples
    --------
    >>> import warnings
    >>> import adaptive_hinf as ah
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always", ah.DesignHintWarning)
    ...     task = ah.gallery.mass_spring_damper_task(Q=1.0)
    >>> [w.category.__name__ for w in caught]
    ['DesignHintWarning']
    """

#: Index in a compiled loop's constants ``k`` of the number of right-hand-side evaluations.
K_COUNT = 0
#: Index of the budget of evaluations.
K_BUDGET = 1
#: Index of the code of a stop (0: none; 1: a block's own stop; 2: the budget
#: is used up; 3: a non-finite derivative).
K_ERROR = 2
#: Index of the time of the stop.
K_TIME = 3
#: Size of the header: the state of the stop follows it (``nx`` values), then
#: the blocks' constants.
K_HEADER = 4


class EvaluationCounter:
    """The record a Python right-hand side keeps as it is called.

    ``count`` calls so far, the ``t`` and ``x`` of the last one (where a
    solver that stops stopped), and the ``budget`` of calls past which the
    right-hand side raises :class:`~adaptive_hinf.SimulationError`.  Slots, so
    that the right-hand side's reads and writes cost what a list's do.
    """

    __slots__ = ("count", "t", "x", "budget")
    count: int
    t: float | None
    x: Any
    budget: float

    def __init__(self) -> None:
        self.count = 0
        self.t = None
        self.x = None
        self.budget = float("inf")

    def start(self, t: float, x: Any, budget: float) -> None:
        """A fresh run from (t, x) with ``budget`` calls (the count is kept)."""
        self.t, self.x, self.budget = t, x, budget


def describe(labels: Sequence[str], values) -> str:
    """``{label: value, ...}`` with 6 significant digits."""
    return "{" + ", ".join(f"{k}: {v:.6g}" for k, v in zip(labels, values, strict=False)) + "}"


def causes(system, t: float) -> list[str]:
    """What the blocks that can tell (a ``diagnose(t, params)`` method) say
    about a solver stop at t."""
    found = []
    for block in getattr(system, "syslist", ()):
        diagnose = getattr(block, "diagnose", None)
        cause = diagnose(t, block._current_params) if diagnose else None
        if cause:
            found.append(cause)
    return found


def budget_error(system, budget: float, t: float, x) -> SimulationError:
    """The budget of right-hand-side evaluations is used up at (t, x)."""
    why = causes(system, t)
    return SimulationError(
        f"the solver used up its budget of {budget} right-hand-side evaluations at "
        f"t = {t:.6g} s, state {describe(system.state_labels, x)}"
        + "".join(f"; cause: {c}" for c in why)
        + ("; or raise max_evaluations" if why else
           "; remedy: find why the loop is so stiff (a noisy or discontinuous signal, "
           "the tolerances), or raise max_evaluations"))


def nonfinite_error(labels: Sequence[str], t: float, x, dx) -> SimulationError:
    """The state derivative at (t, x) is not finite."""
    return SimulationError(f"non-finite state derivative at t = {t:.6g} s: "
                           f"{describe(labels, x)} -> {describe(labels, dx)}")


def solver_stop_error(system, method: str, t: float, T: float, message: str, x
                      ) -> SimulationError:
    """The solver stopped at (t, x) before the horizon T."""
    return SimulationError(
        f"solver {method} stopped at t = {t:.6g} s of {T:g} s: {message}; state "
        f"{describe(system.state_labels, x)}"
        + "".join(f"; cause: {c}" for c in causes(system, t)))


def size_error(block: str, what: str, expected: int, got: int, t: float) -> ValueError:
    """A foreign block's function returned the wrong number of values."""
    return ValueError(f"block {block!r}: its {what} function returned {got} values at "
                      f"t = {t:.6g} s, expected {expected} (its number of "
                      f"{'outputs' if what == 'output' else 'states'})")
