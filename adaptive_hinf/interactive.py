"""An interactive tuner: sliders on a design, the loop simulated again at each change.

:func:`tuner` (the ``interactive`` extra: ipywidgets) shows the tracking, the
error, the control and ``alpha_hat`` of a design with sliders for rho, gamma,
the poles, the weights of Q and the smoothing terms.  Each change builds the
design again with the toolbox's design functions
(:func:`adaptive_hinf.assistant.design_from`: K by pole placement, P from (6)
with its margin), simulates it (on the compiled integrator when numba is
there: a few hundredths of a second a run) and prints its report
(:func:`adaptive_hinf.design.design_report`); a button keeps the design.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from .assistant import AutoDesign, as_design, design_from, design_report, design_values
from .scenario import Scenario
from .simulate import tracking_error

__all__ = ["tuner", "Tuner"]


def _ipywidgets() -> Any:
    try:
        import ipywidgets
    except ImportError:
        raise ImportError("the tuner needs ipywidgets: pip install "
                          "'adaptive_hinf[interactive]'") from None
    return ipywidgets


def _values(source: AutoDesign | Scenario) -> dict:
    """The design values a tuner starts from, and the scenario they come from."""
    scenario = source.scenario if isinstance(source, AutoDesign) else source
    if not isinstance(scenario, Scenario):
        raise ValueError(f"the tuner takes an AutoDesign or a Scenario, got "
                         f"{type(source).__name__}")
    v = design_values(scenario)
    n = v["n"]
    return {**v, "scenario": scenario,
            "Q": np.diag(np.eye(n) if v["Q"] is None else v["Q"]).copy(),
            "rho": v["rho"] if v["rho"] is not None else 0.5,
            "gamma": v["gamma"] if v["gamma"] is not None else 1.0,
            "delta1": v["delta"][0], "delta2": v["delta"][1],
            "sigma1": v["sigma"][0], "sigma2": v["sigma"][1]}


class Tuner:
    """Sliders on a design, and its run (made by :func:`tuner`).

    Building it builds the design at the sliders' starting values, simulates
    it and draws it (into the widget's output area, which a notebook shows);
    each change of a slider does so again.  A change that cannot be built or
    simulated leaves the last run shown and says why in ``message``.

    Parameters
    ----------
    source : AutoDesign or Scenario
        A design of :func:`~adaptive_hinf.design.autodesign`, or a scenario
        whose controller is of Theorem 1 or 2; its K (as poles), Q, rho,
        gamma and smoothing terms are where the sliders start.

    Attributes
    ----------
    widget : ipywidgets.VBox
        What the notebook shows.
    sliders : dict
        The sliders by name: ``'pole_scale'``, ``'gamma'``, ``'rho'``
        (Theorem 1), ``'q0'`` ... ``'q{n-1}'``, ``'delta1'``, ``'delta2'``,
        ``'sigma1'``, ``'sigma2'``.
    scenario : Scenario
        The design at the sliders' values.
    response : control.TimeResponseData
        Its run.
    report : DesignReport
        Its report.
    message : str
        Why the last change could not be built or simulated ('' when it could).
    lines : dict
        The plotted lines (``'y'``, ``'yr'``, ``'e'``, ``'u'``, ``'alpha_hat'``).
    chosen : AutoDesign or None
        The design kept by the button.
    figure : matplotlib.figure.Figure
        The figure drawn (tracking, error, control, adaptation; t in s).
    axes : numpy.ndarray
        Its 2 x 2 axes.

    Raises
    ------
    ImportError
        Without ipywidgets (the ``interactive`` extra).
    ValueError
        For a source that is not an ``AutoDesign`` or a ``Scenario``, or
        whose controller is not of Theorem 1 or 2; and whatever the first
        build or run raises (a design that :func:`~adaptive_hinf.assistant.design_from`
        refuses).

    See Also
    --------
    adaptive_hinf.interactive.tuner : makes one.
    adaptive_hinf.assistant.design_from : builds the design at each change.
    adaptive_hinf.assistant.design_report : the report it prints.

    Examples
    --------
    The tuner draws into a notebook, so its use is shown, not run here:

    >>> import adaptive_hinf as ah
    >>> t = ah.interactive.Tuner(ah.gallery.scenario("mass_spring_damper"))  # doctest: +SKIP
    >>> sorted(t.sliders)                                                   # doctest: +SKIP
    ['delta1', 'delta2', 'gamma', 'pole_scale', 'q0', 'q1', 'rho', 'sigma1', 'sigma2']
    >>> t.sliders["rho"].value = 0.3          # the loop runs again         # doctest: +SKIP
    >>> t.message, t.values()["rho"]                                        # doctest: +SKIP
    ('', 0.3)

    A source that is not a design is refused before anything is drawn:

    >>> ah.interactive.Tuner(42)
    Traceback (most recent call last):
    ...
    ValueError: the tuner takes an AutoDesign or a Scenario, got int
    """

    def __init__(self, source: AutoDesign | Scenario) -> None:
        w = _ipywidgets()
        v = _values(source)
        base = v["scenario"]
        self._base = v
        self._pieces = base.blocks
        self._integrator = self._choose_integrator()
        self.chosen: AutoDesign | None = None
        self.message = ""
        sliders: dict[str, Any] = {
            "pole_scale": w.FloatLogSlider(value=1.0, base=10, min=-1, max=1, step=0.02,
                                           description="poles x", readout_format=".3g"),
            "gamma": w.FloatLogSlider(value=v["gamma"], base=10, min=-2, max=2, step=0.02,
                                      description="gamma", readout_format=".3g"),
        }
        if v["theorem"] == 1:
            sliders["rho"] = w.FloatLogSlider(value=float(v["rho"]), base=10, min=-2, max=1,
                                              step=0.02, description="rho",
                                              readout_format=".3g")
        for i, q in enumerate(v["Q"]):
            lq = math.log10(q)
            sliders[f"q{i}"] = w.FloatLogSlider(value=q, base=10, min=lq - 3, max=lq + 3,
                                                step=0.05, description=f"Q[{i},{i}]",
                                                readout_format=".3g")
        for name in ("delta1", "delta2"):
            sliders[name] = w.FloatLogSlider(value=v[name], base=10, min=-3, max=1,
                                             step=0.02, description=name,
                                             readout_format=".3g")
        for name in ("sigma1", "sigma2"):
            sliders[name] = w.FloatSlider(value=v[name], min=0.0, max=2.0, step=0.01,
                                          description=name, readout_format=".3g")
        self.sliders = sliders
        self._text = w.HTML()
        self._plot = w.Output()
        keep = w.Button(description="keep this design")
        keep.on_click(lambda _b: self._keep())
        self.figure, axes = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True,
                                         constrained_layout=True)
        plt.close(self.figure)          # shown in the widget, not by pyplot
        self.axes = axes
        self.lines: dict[str, Any] = {}
        self.widget = w.VBox([w.HBox([w.VBox(list(sliders.values())), keep]),
                              self._plot, self._text])
        self._draw(first=True)
        for s in sliders.values():
            s.observe(lambda _change: self._draw(), names="value")

    @staticmethod
    def _choose_integrator() -> str | None:
        from ._compiled import numba_available

        return "compiled" if numba_available() else None

    def values(self) -> dict:
        """The design values at the sliders.

        Returns
        -------
        dict
            ``'poles'`` (list of complex: the starting poles times the
            ``'pole_scale'`` slider), ``'Q'`` (list of float: the diagonal of
            Q), ``'rho'`` (float, or None for Theorem 2), ``'gamma'`` (float),
            ``'delta'`` and ``'sigma'`` (tuples of two floats).

        See Also
        --------
        Tuner.build : The scenario at these values.
        Tuner.design : The design at these values.

        Examples
        --------
        The tuner draws into a notebook, so its use is shown, not run here:

        >>> import adaptive_hinf as ah
        >>> t = ah.interactive.tuner(ah.gallery.scenario("mass_spring_damper"))  # doctest: +SKIP
        >>> t.sliders["gamma"].value = 4.0                                      # doctest: +SKIP
        >>> v = t.values()                                                      # doctest: +SKIP
        >>> v["gamma"], v["rho"], v["Q"]                                        # doctest: +SKIP
        (4.0, 0.5, [10.0, 10.0])
        """
        v, s = self._base, self.sliders
        return {"poles": [complex(p) * s["pole_scale"].value for p in v["poles"]],
                "Q": [s[f"q{i}"].value for i in range(v["n"])],
                "rho": s["rho"].value if "rho" in s else None,
                "gamma": s["gamma"].value,
                "delta": (s["delta1"].value, s["delta2"].value),
                "sigma": (s["sigma1"].value, s["sigma2"].value)}

    def build(self) -> Scenario:
        """The scenario at the sliders' values, built afresh.

        Each change of a slider calls it (and simulates the result).

        Returns
        -------
        Scenario
            Of :func:`~adaptive_hinf.assistant.design_from` at
            :meth:`values`, with the source's plant, bounds, reference,
            disturbance, initial state, horizon and name.

        Raises
        ------
        ValueError
            As :func:`~adaptive_hinf.assistant.design_from`, for values it
            refuses (e.g. a rho for which (6) has no solution).

        See Also
        --------
        Tuner.values : The values it builds from.
        Tuner.design : The design shown, as an ``AutoDesign``.

        Examples
        --------
        The tuner draws into a notebook, so its use is shown, not run here:

        >>> import adaptive_hinf as ah
        >>> t = ah.interactive.tuner(ah.gallery.scenario("mass_spring_damper"))  # doctest: +SKIP
        >>> t.sliders["gamma"].value = 4.0                                      # doctest: +SKIP
        >>> s = t.build()                                                       # doctest: +SKIP
        >>> s.name, s.design["gamma"]                                           # doctest: +SKIP
        ('mass_spring_damper', 4.0)
        """
        v, b = self._base, self._pieces
        base = v["scenario"]
        vals = self.values()
        poles = [p.real if abs(p.imag) < 1e-12 else p for p in vals["poles"]]
        return design_from(b["plant"], b["controller"].bounds, b["reference"], poles=poles,
                           Q=vals["Q"], rho=vals["rho"], gamma=vals["gamma"],
                           delta=vals["delta"], sigma=vals["sigma"],
                           disturbance=b.get("disturbance"),
                           x0=base.initial_state[:v["n"]], T=base.T, theorem=v["theorem"],
                           name=base.name)

    def _draw(self, first: bool = False) -> None:
        try:
            scenario = self.build()
            options: dict[str, Any] = ({} if self._integrator is None
                                       else {"integrator": self._integrator})
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                response = scenario.simulate(**options)
            report = design_report(scenario, response)
        except Exception as exc:   # noqa: BLE001 - shown to the user, the sliders stay
            self.message = f"{type(exc).__name__}: {exc}"
            self._text.value = f"<pre>{self.message}</pre>"
            if first:
                raise
            return
        self.message = ""
        self.scenario, self.response, self.report = scenario, response, report
        self._plot_response(response, scenario)
        self._text.value = "<pre>" + str(report) + "</pre>"

    def _plot_response(self, r, scenario: Scenario) -> None:
        t = np.asarray(r.time)
        out = dict(zip(r.output_labels, np.asarray(r.outputs), strict=True))
        y = out[r.output_labels[0]]
        series = {"y": (0, y), "yr": (0, out["yr[0]"]),
                  "e": (1, tracking_error(r, scenario.error_components)[0]),
                  "u": (2, out["u"]), "alpha_hat": (3, out["alpha_hat"])}
        ax = self.axes.ravel()
        if not self.lines:
            labels = {"y": "y", "yr": "reference", "e": "e = y - yr", "u": "u",
                      "alpha_hat": "alpha_hat"}
            for key, (k, data) in series.items():
                (self.lines[key],) = ax[k].plot(t, data, lw=1.2, label=labels[key],
                                                ls="--" if key == "yr" else "-")
            for k, title in enumerate(("tracking", "error", "control", "adaptation")):
                ax[k].set_title(title)
                ax[k].grid(alpha=0.3)
            ax[0].legend(loc="upper right")
            ax[0].set_ylabel("y")
            ax[1].set_ylabel("e")
            ax[2].set_ylabel("u")
            ax[3].set_ylabel(r"$\hat\alpha$")
            ax[2].set_xlabel("t [s]")
            ax[3].set_xlabel("t [s]")
        else:
            for key, (_k, data) in series.items():
                self.lines[key].set_data(t, data)
            for a in ax:
                a.relim()
                a.autoscale_view()
        from IPython.display import display

        with self._plot:
            self._plot.clear_output(wait=True)
            display(self.figure)

    def _keep(self) -> AutoDesign:
        self.chosen = as_design(self.scenario, self.report)
        return self.chosen

    def design(self) -> AutoDesign:
        """The design shown, as :func:`~adaptive_hinf.design.autodesign` returns one.

        The design of the last change that could be built and simulated (that
        at the sliders' values when ``message`` is empty); the button does
        the same.

        Returns
        -------
        adaptive_hinf.assistant.AutoDesign
            The design, with its report; also kept in ``chosen``.

        See Also
        --------
        Tuner.build : The scenario at the sliders' values.
        Tuner.values : The values at the sliders.

        Examples
        --------
        The tuner draws into a notebook, so its use is shown, not run here:

        >>> import adaptive_hinf as ah
        >>> t = ah.interactive.tuner(ah.gallery.scenario("mass_spring_damper"))  # doctest: +SKIP
        >>> t.sliders["gamma"].value = 4.0                                      # doctest: +SKIP
        >>> d = t.design()                                                      # doctest: +SKIP
        >>> d.gamma, d is t.chosen                                              # doctest: +SKIP
        (4.0, True)
        """
        return self._keep()

    def _ipython_display_(self) -> None:
        from IPython.display import display

        display(self.widget)


def tuner(source: AutoDesign | Scenario) -> Tuner:
    """A widget to tune a design by hand, re-simulating it at each change.

    Parameters
    ----------
    source : AutoDesign or Scenario
        A design of :func:`~adaptive_hinf.design.autodesign`, or a scenario
        whose controller is of Theorem 1 or 2 (its K, Q, rho, gamma and
        smoothing terms are where the sliders start).

    Returns
    -------
    Tuner
        Shown by a notebook; ``.sliders`` set its values from code,
        ``.design()`` (or the button) gives the design back.

    Raises
    ------
    ImportError
        Without ipywidgets (the ``interactive`` extra).
    ValueError
        For a source that is not a design of Theorem 1 or 2.

    See Also
    --------
    adaptive_hinf.interactive.Tuner : the object returned.
    adaptive_hinf.assistant.autodesign : a design to start from.
    adaptive_hinf.assistant.design_from : builds the design at each change.

    Examples
    --------
    The tuner draws into a notebook, so its use is shown, not run here:

    >>> import adaptive_hinf as ah
    >>> t = ah.interactive.tuner(ah.gallery.scenario("mass_spring_damper"))  # doctest: +SKIP
    >>> t.sliders["gamma"].value = 4.0          # the loop runs again   # doctest: +SKIP
    >>> t.design().gamma                                                 # doctest: +SKIP
    4.0

    A source that is not a design is refused before anything is drawn:

    >>> ah.interactive.tuner("mass_spring_damper")
    Traceback (most recent call last):
    ...
    ValueError: the tuner takes an AutoDesign or a Scenario, got str
    """
    return Tuner(source)
