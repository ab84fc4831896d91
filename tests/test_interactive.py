"""The interactive tuner: its sliders drive the design, its plots show the run of
the design at the sliders' values (checked against simulate, built independently
with those values)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import adaptive_hinf as ah

pytest.importorskip("ipywidgets", reason="the interactive extra (ipywidgets) is not installed")


def _run_of(scenario):
    from adaptive_hinf._compiled import numba_available

    options = {"integrator": "compiled"} if numba_available() else {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return scenario.simulate(**options)


def test_the_sliders_drive_the_plotted_run():
    task = ah.gallery.scenario("mass_spring_damper")
    t = ah.interactive.tuner(task)
    # the sliders start at the task's design
    assert t.sliders["gamma"].value == pytest.approx(2.0)
    assert t.sliders["rho"].value == pytest.approx(0.5)
    t.sliders["gamma"].value = 4.0
    t.sliders["q1"].value = 30.0
    t.sliders["pole_scale"].value = 1.5
    assert t.message == ""
    b = task.blocks
    # the same design, built here from the values the sliders hold
    own = ah.assistant.design_from(b["plant"], b["controller"].bounds, b["reference"],
                                   poles=[-3.0 * 1.5, -2.0 * 1.5], Q=[10.0, 30.0],
                                   rho=0.5, gamma=4.0, delta=(0.5, 0.5), sigma=(0.2, 0.2),
                                   disturbance=b["disturbance"], x0=[0.05, 0.0], T=20.0)
    r = _run_of(own)
    # the tuner reads the poles back from K (eigenvalues: -3 to the last bit or two), so
    # its K differs in the last bits, the adaptive integrator takes other steps, and the
    # runs agree to its tolerance (rtol 1e-8) times the growth over 20 s: 1e-5 of each
    # signal's scale (measured 1.4e-6 on alpha_hat at t = 20 s)
    for key in ("u", "alpha_hat"):
        want = np.asarray(r.outputs[list(r.output_labels).index(key)])
        np.testing.assert_allclose(t.lines[key].get_ydata(), want, rtol=0,
                                   atol=1e-5 * np.max(np.abs(want)))
    assert "verification: late error" in t._text.value
    d = t.design()
    assert d.gamma == pytest.approx(4.0) and t.chosen is d
    np.testing.assert_allclose(d.K, own.design["K"])


def test_a_change_that_cannot_be_built_keeps_the_last_run_and_says_why(monkeypatch):
    t = ah.interactive.tuner(ah.gallery.scenario("mass_spring_damper"))
    before, scenario = t.lines["u"].get_ydata().copy(), t.scenario

    def refuse(*args, **kwargs):
        raise ValueError("P fails (6) here")

    monkeypatch.setattr(ah.interactive, "design_from", refuse)
    t.sliders["gamma"].value = 3.0
    assert t.message == "ValueError: P fails (6) here" and "P fails (6) here" in t._text.value
    assert t.scenario is scenario and np.array_equal(t.lines["u"].get_ydata(), before)


def test_an_autodesign_result_and_theorem_2():
    task = ah.gallery.scenario("chaotic_gyro")
    t = ah.interactive.tuner(task)
    assert "rho" not in t.sliders and t.report.bound_11 != t.report.bound_11   # NaN
    t.sliders["delta1"].value = 0.2
    assert t.message == "" and t.design().theorem == 2


def test_bad_sources_are_refused():
    with pytest.raises(ValueError, match="AutoDesign or a Scenario"):
        ah.interactive.tuner(None)
    s = ah.comparison.comparison_scenario("cart_pendulum", "sliding_mode")
    with pytest.raises(ValueError, match="hinf_controller or adaptive_controller"):
        ah.interactive.tuner(s)
