"""Paper-style figures of closed-loop responses (Figures 1-5 of the paper).

Conventions shared by every function of this module:

* ``ax=`` names the matplotlib Axes to draw on (a sequence of them for the
  figures with several panels); without it a new figure is made.  Each
  function returns what it drew on.  ``axes=``, the former name of
  :func:`plot_tracking`'s and :func:`plot_synchronization`'s keyword, still
  works, with a ``DeprecationWarning``.
* Units on the axis labels default to the plant's: the ``state_units`` and
  ``input_unit`` of its family (:class:`adaptive_hinf.PlantFamily`), which
  :func:`adaptive_hinf.simulate` records on the response and the sweeps on
  their :class:`~adaptive_hinf.sweep.SweepResult`.  A plant without a family
  (plain ``f``, ``g``) gets no unit unless one is given; ``''`` shows none.
* A single run is drawn with a solid line; several runs take the paper's
  line styles in turn (dotted, solid, dashed, dash-dot).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, TypeAlias, overload

import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import ArrayLike

from ._checks import check_integer
from .simulate import output_signal, tracking_error

if TYPE_CHECKING:
    import control as ct
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.typing import ColorType

    from .sweep import SweepResult

    Responses: TypeAlias = (ct.TimeResponseData | Sequence[ct.TimeResponseData]
                            | Mapping[str, ct.TimeResponseData])

__all__ = ["plot_tracking", "plot_synchronization", "plot_synchronization_errors",
           "plot_control", "plot_error_envelope", "plot_metric_histograms", "plot_grid_heatmap"]

_PAPER_STYLES = (":", "-", "--", "-.")
#: Width (inches) of the figures made here, at most: at matplotlib's default 100 dpi a
#: figure this wide is shown unshrunk in a page column of some 700 px (the
#: documentation's), so its smallest text, ``x-small`` (6.9 pt), shows at 9.6 px.
_WIDTH = 7.0
_HISTOGRAMS_PER_ROW = 2


def _given_axes(axes, count: int, what: str):
    """The ``count`` axes passed as ``ax=``, as a flat list, or ValueError."""
    from matplotlib.axes import Axes
    flat = list(np.ravel(np.asarray(axes, dtype=object)))
    if len(flat) != count or not all(isinstance(a, Axes) for a in flat):
        raise ValueError(f"{what} must be {count} matplotlib Axes, got {axes!r}")
    return flat


def _given_ax(ax):
    from matplotlib.axes import Axes
    if not isinstance(ax, Axes):
        raise ValueError(f"ax must be a matplotlib Axes, got {ax!r}")
    return ax


def _renamed(ax, axes, function: str):
    """``ax``, or ``axes`` (the deprecated alias) with a DeprecationWarning."""
    if axes is None:
        return ax
    if ax is not None:
        raise ValueError(f"{function}: give ax (or its deprecated alias axes), not both")
    warnings.warn(f"{function}: axes= is deprecated, use ax= (the same Axes)",
                  DeprecationWarning, stacklevel=3)
    return axes


def _as_dict(responses) -> dict:
    if isinstance(responses, Mapping):
        return dict(responses)
    if isinstance(responses, Sequence) and not hasattr(responses, "time"):
        return {f"run {i + 1}": r for i, r in enumerate(responses)}
    return {"": responses}


def _units(unit: str | None) -> str:
    """`` [unit]`` for an axis label, or nothing (no unit, or none known)."""
    return f" [{unit}]" if unit else ""


def _state_unit(response, i: int) -> str:
    """The plant's unit of state i recorded on ``response`` ('' if unknown)."""
    units = getattr(response, "state_units", None) or ()
    return str(units[i]) if i < len(units) else ""


def _common(units) -> str:
    """The one unit all of ``units`` share, or '' (none, or several)."""
    found = set(units or ())
    return found.pop() if len(found) == 1 else ""


@overload
def plot_tracking(responses: Responses, *, output_unit: str | None = ...,
                  input_unit: str | None = ..., linestyles: Sequence[str] | None = ...,
                  title: str | None = ..., ax: None = ..., axes: None = ...) -> Figure: ...
@overload
def plot_tracking(responses: Responses, *, output_unit: str | None = ...,
                  input_unit: str | None = ..., linestyles: Sequence[str] | None = ...,
                  title: str | None = ..., ax: Sequence[Axes] | np.ndarray,
                  axes: None = ...) -> list[Axes]: ...
@overload
def plot_tracking(responses: Responses, *, output_unit: str | None = ...,
                  input_unit: str | None = ..., linestyles: Sequence[str] | None = ...,
                  title: str | None = ..., ax: None = ...,
                  axes: Sequence[Axes] | np.ndarray) -> list[Axes]: ...
def plot_tracking(responses: Responses, *, output_unit: str | None = None,
                  input_unit: str | None = None, linestyles: Sequence[str] | None = None,
                  title: str | None = None, ax: Sequence[Axes] | np.ndarray | None = None,
                  axes: Sequence[Axes] | np.ndarray | None = None) -> Figure | list[Axes]:
    """Output against reference, control input and tracking error (Figures 1-2).

    Parameters
    ----------
    responses : TimeResponseData, sequence or dict label -> TimeResponseData
        Closed-loop responses (e.g. rho = 1 and rho = 0.3), from
        :func:`adaptive_hinf.simulate` or :meth:`adaptive_hinf.scenario.Scenario.simulate`.
        A dict's keys label the runs in the legends, a sequence's runs are
        labelled ``'run 1'``, ``'run 2'``, ...
    output_unit : str, optional
        Unit of the output ``x1`` and of the error ``e = x1 - yr`` on the axis
        labels; default the plant's (``state_units[0]`` recorded on the
        first response: ``'rad'`` for the cart-pendulum), ``''`` for none.
    input_unit : str, optional
        Unit of the control input u; default the plant's (``'N'`` for the
        cart-pendulum), ``''`` for none.
    linestyles : sequence of str, optional
        Line styles of the runs in turn; default solid for a single run, else
        the paper's dotted, solid, dashed, dash-dot.
    title : str, optional
        Figure title (default none).
    ax : sequence of 3 matplotlib.axes.Axes, optional
        Draw on these axes (output, control input, error) instead of a new
        figure.
    axes : sequence of 3 matplotlib.axes.Axes, optional
        Deprecated alias of ``ax``.

    Returns
    -------
    matplotlib.figure.Figure or list of matplotlib.axes.Axes
        What it drew on: a new figure with three stacked axes, (a) output,
        (b) control input, (c) tracking error; or the given ``ax`` as a list.

    Raises
    ------
    ValueError
        If ``ax`` is not 3 matplotlib Axes, both ``ax`` and ``axes`` are
        given, or a response is not a closed loop of this toolbox (no
        ``yr[0]`` or ``u`` output).

    Warns
    -----
    DeprecationWarning
        When ``axes=`` is used.

    See Also
    --------
    adaptive_hinf.plotting.plot_control : the control input alone (Fig. 5).
    adaptive_hinf.plotting.plot_synchronization : every state against the drive.
    adaptive_hinf.tracking_error : the error drawn in panel (c).
    adaptive_hinf.plotting.plot_error_envelope : the error over many runs.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(2, 1.0)
    >>> fig = ah.plotting.plot_tracking({"rho = 1": s.simulate(T=0.5)})
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['(a) output y = x1 [rad]', '(b) control input u [N]', '(c) tracking error e [rad]']
    >>> fig.axes[0].lines[0].get_linestyle()      # a single run: solid
    '-'
    """
    ax = _renamed(ax, axes, "plot_tracking")
    runs = _as_dict(responses)
    first = next(iter(runs.values()))
    if output_unit is None:
        output_unit = _state_unit(first, 0)
    if input_unit is None:
        input_unit = getattr(first, "input_unit", None) or ""
    if linestyles is None:
        linestyles = ("-",) if len(runs) == 1 else _PAPER_STYLES
    if ax is None:
        fig, (ax_y, ax_u, ax_e) = plt.subplots(3, 1, sharex=True, figsize=(_WIDTH, 7.5),
                                               layout="constrained")
    else:
        ax_y, ax_u, ax_e = given = _given_axes(ax, 3, "ax")
        fig = ax_y.figure
    for i, (label, r) in enumerate(runs.items()):
        ls = linestyles[i % len(linestyles)]
        t = np.asarray(r.time)
        suffix = f" ({label})" if label else ""
        ax_y.plot(t, output_signal(r, r.output_labels[0]), ls, label=f"y{suffix}")
        ax_u.plot(t, output_signal(r, "u"), ls, label=label or None)
        ax_e.plot(t, tracking_error(r, (0,))[0], ls, label=label or None)
    ax_y.plot(np.asarray(first.time), output_signal(first, "yr[0]"), color="0.5", lw=0.8,
              label="reference y_r")
    ax_y.set_ylabel(f"(a) output y = x1{_units(output_unit)}")
    ax_u.set_ylabel(f"(b) control input u{_units(input_unit)}")
    ax_e.set_ylabel(f"(c) tracking error e{_units(output_unit)}")
    ax_e.set_xlabel("time t [s]")
    ax_y.legend(loc="upper right", fontsize="small")
    if any(runs):
        ax_u.legend(loc="upper right", fontsize="small")
    for a in (ax_y, ax_u, ax_e):
        a.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig if ax is None else given


@overload
def plot_synchronization(response: ct.TimeResponseData, *, title: str | None = ...,
                         ax: None = ..., axes: None = ...) -> Figure: ...
@overload
def plot_synchronization(response: ct.TimeResponseData, *, title: str | None = ...,
                         ax: Sequence[Axes] | np.ndarray, axes: None = ...) -> list[Axes]: ...
@overload
def plot_synchronization(response: ct.TimeResponseData, *, title: str | None = ...,
                         ax: None = ..., axes: Sequence[Axes] | np.ndarray) -> list[Axes]: ...
def plot_synchronization(response: ct.TimeResponseData, *, title: str | None = None,
                         ax: Sequence[Axes] | np.ndarray | None = None,
                         axes: Sequence[Axes] | np.ndarray | None = None
                         ) -> Figure | list[Axes]:
    """Drive (dotted) against response (solid) states, one axis each (Figure 3).

    The drive is the reference ``yr[i]`` (the drive system's state ``x_i``),
    the response the plant's state ``y_i``; each axis is labelled with the
    plant's unit of that state when known.

    Parameters
    ----------
    response : control.TimeResponseData
        A closed-loop response (typically of a Theorem 2 synchronisation,
        e.g. ``ah.paper.scenario("genesio_tesi").simulate()``).
    title : str, optional
        Figure title (default none).
    ax : sequence of n matplotlib.axes.Axes, optional
        Draw on these axes, one per state, instead of a new figure.
    axes : sequence of n matplotlib.axes.Axes, optional
        Deprecated alias of ``ax``.

    Returns
    -------
    matplotlib.figure.Figure or list of matplotlib.axes.Axes
        What it drew on: a new figure with n stacked axes, or the given
        ``ax`` as a list.

    Raises
    ------
    ValueError
        If ``ax`` is not n matplotlib Axes, both ``ax`` and ``axes`` are
        given, or the response has no reference outputs ``yr[i]``.

    Warns
    -----
    DeprecationWarning
        When ``axes=`` is used.

    See Also
    --------
    adaptive_hinf.plotting.plot_synchronization_errors : their differences (Fig. 4).
    adaptive_hinf.plotting.plot_control : the control input (Fig. 5).
    adaptive_hinf.paper.genesio_tesi_scenario : the synchronisation of Sect. 4.2.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> fig = ah.plotting.plot_synchronization(
    ...     ah.paper.scenario("genesio_tesi").simulate(T=0.5))
    >>> len(fig.axes), fig.axes[0].get_ylabel()
    (3, '(a) x1, y1 [1]')
    """
    ax = _renamed(ax, axes, "plot_synchronization")
    e_labels = [lab for lab in response.output_labels if lab.startswith("yr[")]
    n = len(e_labels) - 1
    if n < 1:
        raise ValueError("response has no reference outputs yr[0..n]: not a closed loop "
                         "of this toolbox")
    if ax is None:
        fig, new_axes = plt.subplots(n, 1, sharex=True, figsize=(_WIDTH, 2.3 * n + 0.6),
                                     layout="constrained")
        drawn = list(np.atleast_1d(new_axes))
    else:
        drawn = _given_axes(ax, n, "ax")
        fig = drawn[0].figure
    t = np.asarray(response.time)
    for i, a in enumerate(drawn):
        a.plot(t, output_signal(response, f"yr[{i}]"), ":", label=f"drive x{i + 1}")
        a.plot(t, np.asarray(response.outputs)[i], "-", label=f"response y{i + 1}")
        a.set_ylabel(f"({'abcdefgh'[i % 8]}) x{i + 1}, y{i + 1}"
                     f"{_units(_state_unit(response, i))}")
        a.legend(loc="upper right", fontsize="small")
        a.grid(True, alpha=0.3)
    drawn[-1].set_xlabel("time t [s]")
    if title:
        fig.suptitle(title)
    return fig if ax is None else drawn


@overload
def plot_synchronization_errors(response: ct.TimeResponseData, *, title: str | None = ...,
                                ax: None = ...) -> Figure: ...
@overload
def plot_synchronization_errors(response: ct.TimeResponseData, *, title: str | None = ...,
                                ax: Axes) -> Axes: ...
def plot_synchronization_errors(response: ct.TimeResponseData, *, title: str | None = None,
                                ax: Axes | None = None) -> Figure | Axes:
    """Synchronisation errors ``y_i - x_i`` on one axis (Figure 4).

    The components take the paper's line styles (dotted, dash-dot, solid,
    dashed); a single component is drawn solid.  The axis shows the plant's
    unit when all the components share it.

    Parameters
    ----------
    response : control.TimeResponseData
        A closed-loop response of this toolbox.
    title : str, optional
        Figure title (default none).
    ax : matplotlib.axes.Axes, optional
        Draw on this axes instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure or matplotlib.axes.Axes
        What it drew on: the new figure, or ``ax``.

    Raises
    ------
    ValueError
        If ``ax`` is not a matplotlib Axes, or the response is not a closed
        loop of this toolbox.

    See Also
    --------
    adaptive_hinf.plotting.plot_synchronization : the states themselves (Fig. 3).
    adaptive_hinf.tracking_error : the errors drawn.
    adaptive_hinf.plotting.plot_error_envelope : the error over many runs.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> fig = ah.plotting.plot_synchronization_errors(
    ...     ah.paper.scenario("genesio_tesi").simulate(T=0.5))
    >>> fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()
    ('time t [s]', 'tracking error E [1]')
    """
    e = tracking_error(response)
    t = np.asarray(response.time)
    given = ax
    if ax is None:
        fig, ax = plt.subplots(figsize=(_WIDTH, 3.2), layout="constrained")
    else:
        fig = _given_ax(ax).figure
    styles = ("-",) if len(e) == 1 else (":", "-.", "-", "--")
    for i, (row, ls) in enumerate(zip(e, styles, strict=False)):
        ax.plot(t, row, ls, label=f"y{i + 1} - x{i + 1}")
    unit = _common(_state_unit(response, i) for i in range(len(e)))
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(f"tracking error E{_units(unit)}")
    ax.legend(loc="upper right", fontsize="small")
    ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig if given is None else ax


@overload
def plot_control(response: ct.TimeResponseData, *, input_unit: str | None = ...,
                 title: str | None = ..., ax: None = ...) -> Figure: ...
@overload
def plot_control(response: ct.TimeResponseData, *, input_unit: str | None = ...,
                 title: str | None = ..., ax: Axes) -> Axes: ...
def plot_control(response: ct.TimeResponseData, *, input_unit: str | None = None,
                 title: str | None = None, ax: Axes | None = None) -> Figure | Axes:
    """Control input u(t) (Figure 5), one solid line.

    Parameters
    ----------
    response : control.TimeResponseData
        A closed-loop response of this toolbox (with an output ``u``).
    input_unit : str, optional
        Unit of u on the axis label; default the plant's (``input_unit``
        recorded on the response: ``'N'`` for the cart-pendulum), ``''`` for
        none.
    title : str, optional
        Figure title (default none).
    ax : matplotlib.axes.Axes, optional
        Draw on this axes instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure or matplotlib.axes.Axes
        What it drew on: the new figure, or ``ax``.

    Raises
    ------
    ValueError
        If ``ax`` is not a matplotlib Axes, or the response has no output ``u``.

    See Also
    --------
    adaptive_hinf.plotting.plot_tracking : the input with output and error.
    adaptive_hinf.tracking_metrics : its peak ``max_abs_u``.
    adaptive_hinf.saturation : an actuator limiting it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> resp = ah.paper.scenario("cart_pendulum_case1_rho1").simulate(T=0.5)
    >>> fig = ah.plotting.plot_control(resp)
    >>> fig.axes[0].get_ylabel(), fig.axes[0].lines[0].get_linestyle()
    ('control input u [N]', '-')
    >>> ah.plotting.plot_control(resp, input_unit="").axes[0].get_ylabel()
    'control input u'
    """
    if input_unit is None:
        input_unit = getattr(response, "input_unit", None) or ""
    given = ax
    if ax is None:
        fig, ax = plt.subplots(figsize=(_WIDTH, 3.2), layout="constrained")
    else:
        fig = _given_ax(ax).figure
    ax.plot(np.asarray(response.time), output_signal(response, "u"), "-")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(f"control input u{_units(input_unit)}")
    ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig if given is None else ax


# --- sweeps (adaptive_hinf.sweep) -------------------------------------------------------

def _sweep_result(result):
    # a SweepResult (or a subclass), known by its class's name and module: the plots sit
    # below the sweeps and do not import them
    if not any(c.__name__ == "SweepResult" and c.__module__ == "adaptive_hinf.sweep"
               for c in type(result).__mro__):
        raise ValueError(f"result must be a sweep.SweepResult, got {type(result).__name__}")
    return result


def plot_error_envelope(result: SweepResult, *,
                        quantiles: ArrayLike = (0.05, 0.25, 0.75, 0.95),
                        component: int | None = None, unit: str | None = None,
                        log: bool = True,
                        label: str | None = None, color: ColorType | None = None,
                        ax: Axes | None = None) -> Axes:
    """Envelope of the tracking error over the runs of a sweep.

    The median over the runs that succeeded of ``|e(t)|`` (one component) or
    ``||E(t)||`` (all components), with bands between pairs of quantiles.

    Parameters
    ----------
    result : adaptive_hinf.sweep.SweepResult
        From :func:`adaptive_hinf.sweep.monte_carlo` or
        :func:`adaptive_hinf.sweep.grid`; the failed runs are left out.
    quantiles : sequence of float, optional
        An even number of quantiles in [0, 1], paired from the outside in:
        the default ``(0.05, 0.25, 0.75, 0.95)`` shades the 5-95 % and the
        25-75 % bands.
    component : int, optional
        One component (an index into ``result.errors``' components) of E
        (default: the norm over all of them).
    unit : str, optional
        Unit of the error for the axis label; default the plant's
        (``result.error_units``: ``'rad'`` for the cart-pendulum; for the
        norm, the unit the components share, if they share one); ``''`` for
        none.
    log : bool, optional
        Logarithmic error axis (default True).
    label : str, optional
        Legend label of the median (default ``'median of N runs'``).
    color : color, optional
        Matplotlib colour of the median and the bands (default the next of
        the axes' cycle).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on: the median as a solid line, the bands shaded.

    Raises
    ------
    ValueError
        If ``result`` is not a :class:`~adaptive_hinf.sweep.SweepResult`,
        ``quantiles`` is not an even number of values in [0, 1], or
        ``component`` is not an index of E's components.

    See Also
    --------
    adaptive_hinf.plotting.plot_metric_histograms : the metrics of the same runs.
    adaptive_hinf.sweep.monte_carlo : the sweep whose runs it summarises.
    adaptive_hinf.plotting.plot_tracking : the error of single runs.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> res = ah.sweep.monte_carlo("cart_pendulum_case1_rho0.3", 3, seed=0, T=0.5,
    ...                            progress=False)
    >>> ax = ah.plotting.plot_error_envelope(res)
    >>> ax.get_xlabel(), ax.get_ylabel(), ax.lines[0].get_linestyle()
    ('time t [s]', '|e| [rad]', '-')
    """
    result = _sweep_result(result)
    qs = np.asarray(quantiles, dtype=float) if not isinstance(quantiles, str) else None
    if qs is None or qs.ndim != 1 or qs.size % 2 or not np.all((qs >= 0) & (qs <= 1)):
        raise ValueError(f"quantiles must be an even number of values in [0, 1], got "
                         f"{quantiles!r}")
    errs = result.errors
    ok = np.array([bool(r["success"]) for r in result.records], dtype=bool)
    ncomp = errs.shape[1]
    units = tuple(result.error_units or ())
    if component is None:
        mag = np.sqrt(np.sum(errs[ok] ** 2, axis=1))
        ylab = "|e|" if ncomp == 1 else "||E||"
    else:
        check_integer(component, "component", 0, ncomp - 1)
        mag = np.abs(errs[ok, component])
        ylab = f"|e{component + 1}|"
    if unit is None:
        unit = _common(units) if component is None else (
            units[component] if component < len(units) else "")
    if ax is None:
        _, ax = plt.subplots(figsize=(_WIDTH, 3.2), layout="constrained")
    t = result.time
    if mag.shape[0]:
        line, = ax.plot(t, np.median(mag, axis=0), "-", color=color,
                        label=label or f"median of {mag.shape[0]} runs")
        q = np.sort(qs)
        for k in range(q.size // 2):
            lo, hi = np.quantile(mag, [q[k], q[-1 - k]], axis=0)
            ax.fill_between(t, lo, hi, color=line.get_color(), alpha=0.15 + 0.15 * k, lw=0,
                            label=f"{100 * q[k]:g}-{100 * q[-1 - k]:g} %")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(ylab + _units(unit))
    if log and mag.shape[0] and np.any(mag > 0):
        ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    if mag.shape[0]:
        ax.legend(loc="upper right", fontsize="small")
    return ax


_METRIC_LABELS = {"max_abs_error_last_5s": "max |e| over the last 5 s",
                  "rms_error": "rms error", "alpha_hat_final": "alpha_hat(T)",
                  "max_abs_u": "max |u|", "rhs_evaluations": "rhs evaluations",
                  "wall_time_s": "wall time [s]"}


def plot_metric_histograms(result: SweepResult,
                           metrics: str | Sequence[str] = ("max_abs_error_last_5s",
                                                           "rms_error", "max_abs_u",
                                                           "alpha_hat_final"), *,
                           bins: int = 30, log: bool = True,
                           units: Mapping[str, str] | None = None,
                           ax: Axes | Sequence[Axes] | np.ndarray | None = None
                           ) -> np.ndarray:
    """Histograms of the metrics over the runs of a sweep that succeeded.

    Runs inside the set the bounds were designed for and runs outside it
    (``outside_design_set``) are stacked in two colours; the title of each
    axis counts the failed runs.

    Parameters
    ----------
    result : adaptive_hinf.sweep.SweepResult
        From :func:`adaptive_hinf.sweep.monte_carlo` or
        :func:`adaptive_hinf.sweep.grid`.
    metrics : str or sequence of str, optional
        Fields of the records (default the late error, the rms error, the
        largest control and the final estimate).
    bins : int, optional
        Number of bins, >= 1; default 30.
    log : bool, optional
        Logarithmic bins and axis for positive metrics spanning more than a
        decade (default True).
    units : dict, optional
        ``{metric: unit}`` for the axis labels, over the defaults: the
        plant's units (``result.error_units`` for the errors, when the
        components share one; ``result.input_unit`` for ``max_abs_u``).
        ``''`` shows none.
    ax : matplotlib.axes.Axes or sequence or array of them, optional
        One axes per metric, in the order of ``metrics`` (an array row by row);
        default: a new figure, two a row.

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
        The axes drawn on, one per metric, in the order of ``metrics``.

    Raises
    ------
    ValueError
        If ``result`` is not a :class:`~adaptive_hinf.sweep.SweepResult`,
        ``metrics`` is empty or names no field of the records, ``bins`` is
        not an integer >= 1, or ``ax`` does not hold one axes per metric.

    See Also
    --------
    adaptive_hinf.plotting.plot_error_envelope : the errors of the same runs.
    adaptive_hinf.sweep.SweepResult.summary : the same metrics as quantiles.
    adaptive_hinf.sweep.METRICS : the metrics of every record.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> res = ah.sweep.monte_carlo("cart_pendulum_case1_rho0.3", 3, seed=0, T=0.5,
    ...                            progress=False)
    >>> axes = ah.plotting.plot_metric_histograms(res, ["rms_error", "max_abs_u"])
    >>> [a.get_xlabel() for a in axes], axes[0].get_ylabel()
    (['rms error [rad]', 'max |u| [N]'], 'runs')
    """
    result = _sweep_result(result)
    if isinstance(metrics, str):
        metrics = [metrics]
    metrics = list(metrics)
    if not metrics:
        raise ValueError("metrics must name at least one field of the records")
    check_integer(bins, "bins", 1)
    common = _common(result.error_units)
    units = {"max_abs_error_last_5s": common, "rms_error": common,
             "max_abs_u": result.input_unit or "", **dict(units or {})}
    if ax is None:
        cols = min(len(metrics), _HISTOGRAMS_PER_ROW)
        rows = -(-len(metrics) // cols)
        fig, grid = plt.subplots(rows, cols, figsize=(_WIDTH / _HISTOGRAMS_PER_ROW * cols,
                                                      2.8 * rows),
                                 layout="constrained", squeeze=False)
        for spare in grid.flat[len(metrics):]:
            fig.delaxes(spare)
        axes = grid.ravel()[:len(metrics)]
    else:
        axes = np.ravel(np.asarray(ax, dtype=object))
        if axes.size != len(metrics):
            raise ValueError(f"ax must hold one axes per metric ({len(metrics)}), got "
                             f"{axes.size}")
    ok = result.column("success").astype(bool) if len(result) else np.zeros(0, bool)
    out = result.column("outside_design_set").astype(bool) if len(result) else ok
    for a, m in zip(axes, metrics, strict=True):
        v = result.column(m).astype(float)
        good = ok & np.isfinite(v)
        vals = v[good]
        use_log = bool(log and vals.size and np.all(vals > 0) and vals.max() > 10 * vals.min())
        if vals.size:
            lo, hi = vals.min(), vals.max()
            if use_log:
                edges = np.geomspace(lo, hi if hi > lo else lo * 1.01, bins + 1)
            else:
                edges = np.linspace(lo, hi if hi > lo else lo + 1.0, bins + 1)
            a.hist([v[good & ~out], v[good & out]], bins=edges, stacked=True,
                   color=["C0", "C1"], label=["inside the design set",
                                              "outside the design set"])
            if use_log:
                from matplotlib.ticker import NullFormatter

                a.set_xscale("log")
                a.xaxis.set_minor_formatter(NullFormatter())
        unit = units.get(m, "")
        a.set_xlabel(_METRIC_LABELS.get(m, m) + (f" [{unit}]" if unit else ""))
        a.set_ylabel("runs")
        failed = int(np.sum(~ok))
        a.set_title(f"{int(good.sum())} runs" + (f", {failed} failed" if failed else ""),
                    fontsize="small")
        a.grid(True, alpha=0.3)
    if ok.any() and out[ok].any():
        axes[0].legend(fontsize="small")
    return axes


def plot_grid_heatmap(result: SweepResult, metric: str, x: str, y: str, *,
                      where: Mapping[str, Any] | None = None, log: bool = True,
                      unit: str | None = None, annotate: bool = True, cmap: str = "viridis",
                      ax: Axes | None = None) -> Axes:
    """Heat map of one metric of a :func:`~adaptive_hinf.sweep.grid` over two
    design values.

    Infeasible combinations are drawn grey and marked "infeasible", failed
    runs grey and marked "failed".

    Parameters
    ----------
    result : adaptive_hinf.sweep.SweepResult
        From :func:`adaptive_hinf.sweep.grid`.
    metric : str
        A field of the records, e.g. ``'max_abs_error_last_5s'``.
    x, y : str
        Two gridded names (columns and rows of the map).
    where : dict, optional
        Values of the other gridded names, selecting one slice.
    log : bool, optional
        Logarithmic colour scale for a positive metric (default True).
    unit : str, optional
        Unit of the metric for the colour bar; default the plant's for the
        errors and ``max_abs_u`` (as :func:`plot_metric_histograms`), ``''``
        for none.
    annotate : bool, optional
        Write the value in each cell (default True).
    cmap : str, optional
        Matplotlib colour map, default ``'viridis'``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on (``x`` as columns, ``y`` as rows), with a colour bar.

    Raises
    ------
    ValueError
        If ``result`` is not a :class:`~adaptive_hinf.sweep.SweepResult`;
        ``x`` or ``y`` is not a gridded name, or both are the same; ``where``
        names another name, or other gridded names are left unfixed; no record
        matches ``where``; or ``metric`` is not a field of the records.

    See Also
    --------
    adaptive_hinf.sweep.grid : the sweep it draws.
    adaptive_hinf.plotting.plot_metric_histograms : the metrics' distributions.
    adaptive_hinf.comparison.compare : a grid over controllers and conditions.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> res = ah.sweep.grid("cart_pendulum_case1_rho1",
    ...                     {"rho": [0.3, 1.0], "gamma": [0.5, 2.0]}, T=0.5, progress=False)
    >>> ax = ah.plotting.plot_grid_heatmap(res, "max_abs_u", x="rho", y="gamma")
    >>> ax.get_xlabel(), ax.get_ylabel(), ax.figure.axes[-1].get_ylabel()
    ('rho', 'gamma', 'max |u| [N]')
    """
    from matplotlib.colors import LogNorm, Normalize

    result = _sweep_result(result)
    names = list(result.parameters)
    for nm, what in ((x, "x"), (y, "y")):
        if nm not in names:
            raise ValueError(f"{what} = {nm!r} is not a gridded name; the grid varies {names}")
    if x == y:
        raise ValueError(f"x and y must be two different gridded names, got {x!r} twice")
    where = dict(where or {})
    for nm in where:
        if nm not in names or nm in (x, y):
            raise ValueError(f"where names {nm!r}, not one of the other gridded names "
                             f"{[n for n in names if n not in (x, y)]}")
    rest = [n for n in names if n not in (x, y) and n not in where]
    if rest:
        raise ValueError(f"the grid also varies {rest}: fix them with where={{name: value}}")
    recs = [r for r in result.records if all(r[k] == v for k, v in where.items())]
    if not recs:
        raise ValueError(f"no records with {where}")
    if metric not in recs[0]:
        raise ValueError(f"metric {metric!r} is not a field of the records")
    xs = list(dict.fromkeys(_key(r[x]) for r in recs))
    ys = list(dict.fromkeys(_key(r[y]) for r in recs))
    Z = np.full((len(ys), len(xs)), np.nan)
    status = np.full((len(ys), len(xs)), "", dtype=object)
    for r in recs:
        i, j = ys.index(_key(r[y])), xs.index(_key(r[x]))
        if not r["feasible"]:
            status[i, j] = "infeasible"
        elif not r["success"]:
            status[i, j] = "failed"
        else:
            Z[i, j] = float(r[metric])
    if unit is None:
        common = _common(result.error_units)
        unit = {"max_abs_error_last_5s": common, "rms_error": common,
                "max_abs_u": result.input_unit or ""}.get(metric, "")
    if ax is None:
        _, ax = plt.subplots(figsize=(min(1.1 * len(xs) + 2.5, _WIDTH), 0.6 * len(ys) + 1.8),
                             layout="constrained")
    finite = Z[np.isfinite(Z)]
    use_log = log and finite.size and np.all(finite > 0)
    norm = (LogNorm(finite.min(), finite.max()) if use_log and finite.min() < finite.max()
            else Normalize(*(finite.min(), finite.max()) if finite.size else (0, 1)))
    ax.set_facecolor("0.85")
    mesh = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5,
                         np.ma.masked_invalid(Z), cmap=cmap, norm=norm)
    ax.figure.colorbar(mesh, ax=ax, label=_METRIC_LABELS.get(metric, metric) + _units(unit))
    for i in range(len(ys)):
        for j in range(len(xs)):
            if status[i, j]:
                ax.text(j, i, status[i, j], ha="center", va="center", fontsize="x-small",
                        color="0.3")
            elif annotate:
                ax.text(j, i, f"{Z[i, j]:.3g}", ha="center", va="center", fontsize="x-small",
                        color="w" if norm(Z[i, j]) < 0.6 else "k")
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs])
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    return ax


def _key(value):
    return tuple(value) if isinstance(value, list) else value


def _label(value) -> str:
    if isinstance(value, tuple):
        return "(" + ", ".join(_label(v) for v in value) + ")"
    if isinstance(value, complex):
        return f"{value.real:g}{value.imag:+g}j"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


