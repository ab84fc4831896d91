"""The conventions the plotting pages promise: ``ax=`` everywhere, the plant's
units on the axes by default, a single run drawn solid."""

import warnings

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

import adaptive_hinf as ah  # noqa: E402
from adaptive_hinf import plotting  # noqa: E402

T = 0.5


@pytest.fixture(scope="module")
def cart():
    return ah.paper.scenario("cart_pendulum_case1_rho1").simulate(T=T)


@pytest.fixture(scope="module")
def levitation():
    # a plant whose units are neither the cart's rad nor N: m and A^2
    return ah.gallery.scenario("magnetic_levitation").simulate(T=T)


@pytest.fixture(scope="module")
def gyro():
    return ah.gallery.scenario("chaotic_gyro").simulate(T=T)


@pytest.fixture(scope="module")
def sweep_result():
    return ah.sweep.grid(ah.gallery.scenario("magnetic_levitation"),
                         {"gamma": [0.5, 1.0], "rho": [0.5, 1.0]}, T=T, progress=False)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


# --- ax= draws on the given Axes --------------------------------------------------------

def test_plot_tracking_takes_ax_and_draws_there(cart):
    fig, axs = plt.subplots(3, 1)
    got = plotting.plot_tracking(cart, ax=axs)
    assert got == list(axs)
    assert all(len(a.lines) >= 1 for a in axs)
    assert len(fig.axes) == 3                      # no new axes


def test_plot_tracking_axes_is_a_deprecated_alias(cart):
    _, axs = plt.subplots(3, 1)
    with pytest.warns(DeprecationWarning, match="ax="):
        got = plotting.plot_tracking(cart, axes=axs)
    assert got == list(axs) and len(axs[0].lines) >= 1
    with pytest.raises(ValueError, match="not both"):
        plotting.plot_tracking(cart, ax=axs, axes=axs)


def test_plot_synchronization_takes_ax_and_keeps_axes_as_alias(gyro):
    fig, axs = plt.subplots(2, 1)
    assert plotting.plot_synchronization(gyro, ax=axs) == list(axs)
    assert [len(a.lines) for a in axs] == [2, 2] and len(fig.axes) == 2
    _, others = plt.subplots(2, 1)
    with pytest.warns(DeprecationWarning):
        assert plotting.plot_synchronization(gyro, axes=others) == list(others)


@pytest.mark.parametrize("function", [plotting.plot_synchronization_errors,
                                      plotting.plot_control])
def test_single_axes_functions_draw_on_ax(function, gyro):
    fig, ax = plt.subplots()
    assert function(gyro, ax=ax) is ax
    assert len(ax.lines) >= 1 and len(fig.axes) == 1


def test_sweep_plots_draw_on_ax(sweep_result):
    fig, ax = plt.subplots()
    assert plotting.plot_error_envelope(sweep_result, ax=ax) is ax
    assert len(ax.lines) == 1
    _, (a1, a2) = plt.subplots(1, 2)
    got = plotting.plot_metric_histograms(sweep_result, ["rms_error", "max_abs_u"],
                                          ax=[a1, a2])
    assert list(got) == [a1, a2] and a1.patches and a2.patches
    fig3, a3 = plt.subplots()
    assert plotting.plot_grid_heatmap(sweep_result, "rms_error", "gamma", "rho", ax=a3) is a3
    assert a3.collections


def test_every_plotting_function_takes_ax():
    import inspect

    for name in plotting.__all__:
        assert "ax" in inspect.signature(getattr(plotting, name)).parameters, name


# --- units default to the plant's -------------------------------------------------------

def test_responses_carry_the_plants_units(cart, levitation):
    assert (cart.state_units, cart.input_unit) == (("rad", "rad/s"), "N")
    assert (levitation.state_units, levitation.input_unit) == (("m", "m/s"), "A^2")


def test_plot_tracking_labels_the_plants_units(levitation):
    fig = plotting.plot_tracking(levitation)
    y, u, e = (a.get_ylabel() for a in fig.axes)
    assert y.endswith("[m]") and e.endswith("[m]") and u.endswith("[A^2]")
    assert "rad" not in y + e and "[N]" not in u


def test_given_units_win_and_empty_shows_none(levitation):
    fig = plotting.plot_tracking(levitation, output_unit="mm", input_unit="")
    y, u, _ = (a.get_ylabel() for a in fig.axes)
    assert y.endswith("[mm]") and u == "(b) control input u"


def test_plot_control_and_synchronization_label_the_plants_units(gyro):
    fam = ah.FAMILIES["chaotic_gyro"]
    ax = plotting.plot_control(gyro, ax=plt.subplots()[1])
    assert ax.get_ylabel() == f"control input u [{fam.input_unit}]"
    axs = plotting.plot_synchronization(gyro, ax=plt.subplots(2, 1)[1])
    assert [a.get_ylabel() for a in axs] == [f"(a) x1, y1 [{fam.state_units[0]}]",
                                             f"(b) x2, y2 [{fam.state_units[1]}]"]


def test_a_response_without_units_gets_none(levitation):
    import copy

    bare = copy.copy(levitation)
    bare.state_units, bare.input_unit = None, None
    y, u, _ = (a.get_ylabel() for a in plotting.plot_tracking(bare).axes)
    assert y == "(a) output y = x1" and u == "(b) control input u"


def test_sweep_plots_label_the_plants_units(sweep_result):
    assert sweep_result.error_units == ("m",) and sweep_result.input_unit == "A^2"
    ax = plotting.plot_error_envelope(sweep_result)
    assert ax.get_ylabel() == "|e| [m]"
    a1, a2 = plotting.plot_metric_histograms(sweep_result, ["rms_error", "max_abs_u"])
    assert a1.get_xlabel() == "rms error [m]" and a2.get_xlabel() == "max |u| [A^2]"
    ax = plotting.plot_grid_heatmap(sweep_result, "max_abs_u", "gamma", "rho")
    assert ax.figure.axes[-1].get_ylabel() == "max |u| [A^2]"


# --- a single run is solid ---------------------------------------------------------------

def test_a_single_run_is_drawn_solid(levitation):
    for responses in (levitation, {"only": levitation}, [levitation]):
        fig = plotting.plot_tracking(responses)
        for a in fig.axes:
            assert a.lines[0].get_linestyle() == "-"
        plt.close(fig)


def test_several_runs_keep_the_papers_styles(cart):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = plotting.plot_tracking({"a": cart, "b": cart})
    assert [ln.get_linestyle() for ln in fig.axes[1].lines] == [":", "-"]


def test_single_lines_of_the_other_plots_are_solid(gyro, sweep_result):
    assert plotting.plot_control(gyro).axes[0].lines[0].get_linestyle() == "-"
    sync = plotting.plot_synchronization(gyro).axes[0]
    assert [ln.get_linestyle() for ln in sync.lines] == [":", "-"]    # drive, response
    env = plotting.plot_error_envelope(sweep_result)
    assert env.lines[0].get_linestyle() == "-"
