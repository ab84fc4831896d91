"""python-control's own blocks in a loop: fused to python-control's trajectory;
closed loops with dynamic actuators, sensors and observers; plots."""

from __future__ import annotations

import warnings

import control as ct
import matplotlib
import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf._fused import fuse

matplotlib.use("Agg")

SETTINGS = dict(rtol=1e-6, atol=1e-9)
OUTS = ["plant.x[0]", "plant.x[1]", "controller.u", "adaptation.alpha_hat"]


def _control(system, tp, x0, params=None):
    return ct.input_output_response(system, tp, 0, x0, params=params,
                                    solve_ivp_method="LSODA", solve_ivp_kwargs=SETTINGS)


def _hand_loop(chain, *, extra=(), sensor_conns=None):
    """The paper's Case 1, rho = 0.3 loop wired by hand with ct.interconnect,
    ``chain`` (1-in/1-out blocks) between controller.u and plant.u."""
    b = ah.paper.cart_pendulum_scenario(1, 0.3).blocks
    blocks = [b["plant"], b["reference"], b["disturbance"], b["controller"], *chain,
              b["adaptation"], *extra]
    conns = [["plant.d", "disturbance.d"], ["controller.alpha_hat", "adaptation.alpha_hat"],
             ["adaptation.phi_s_norm", "controller.phi_s_norm"]]
    conns += [[f"controller.yr[{k}]", f"reference.yr[{k}]"] for k in range(3)]
    src = "controller.u"
    for blk in chain:
        conns.append([f"{blk.name}.{blk.input_labels[0]}", src])
        src = f"{blk.name}.{blk.output_labels[0]}"
    conns.append(["plant.u", src])
    conns += sensor_conns or [[f"controller.x[{i}]", f"plant.x[{i}]"] for i in range(2)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")            # unused controller.s
        loop = ct.interconnect(blocks, connections=conns, inplist=[], outlist=OUTS,
                               name="hand_loop")
    return loop, ah.initial_state(loop, {"plant": [0.05, 0.0]})


def _dead_zone(name="deadzone"):
    """A foreign static block with a parameter of its own (python-control's
    merged dictionary: the key is plain 'width')."""
    def out(t, x, u, params):
        w = params["width"]
        v = u[0]
        return np.array([0.0 if abs(v) < w else v - np.sign(v) * w])
    return ct.nlsys(None, out, inputs=["v"], outputs=["w"], params={"width": 0.05},
                    name=name)


def _offset_sensor():
    """summing_junction adding a constant offset (from a foreign source) to x1."""
    sj = ct.summing_junction(inputs=["a", "b"], output="y", name="sj")
    offset = ct.nlsys(None, lambda t, x, u, p: np.array([0.01]), inputs=[], outputs=["o"],
                      name="offset")
    conns = [["sj.a", "plant.x[0]"], ["sj.b", "offset.o"], ["controller.x[0]", "sj.y"],
             ["controller.x[1]", "plant.x[1]"]]
    return [sj, offset], conns


def _check_same(loop, x0, T, exact=True, params=None):
    tp = np.linspace(0.0, T, int(100 * T) + 1)
    fused, why = fuse(loop)
    assert why is None, why
    with warnings.catch_warnings():
        warnings.simplefilter("error")             # no fallback warning
        ours = ah.simulate(loop, tp, x0, params=params, **SETTINGS, integrator="solve_ivp")
    theirs = _control(loop, tp, x0, params=params)
    if exact:
        np.testing.assert_array_equal(ours.states, theirs.states)
        np.testing.assert_array_equal(ours.outputs, theirs.outputs)
    else:   # the stated bound where the order of the sums may differ
        scale = np.abs(theirs.states).max()
        assert np.abs(ours.states - theirs.states).max() <= 1e-9 * scale
    return ours, fused


def test_tf_lag_is_fused_to_the_last_bit():
    loop, x0 = _hand_loop([ct.tf([50], [1, 50], name="lag")])
    assert isinstance(loop.syslist[4], ct.StateSpace)    # interconnect converted it
    _, fused = _check_same(loop, x0, 3.0)
    assert "(50.0 * xs_2)" in fused.source               # the lag's C, hoisted literally


def test_second_order_statespace_block_is_fused():
    # Several nonzero entries per row of A: evaluated as python-control does, A @ x + B @ u.
    w, z = 300.0, 0.7
    loop, x0 = _hand_loop([ct.ss(ct.tf([w * w], [1, 2 * z * w, w * w]), name="act2")])
    _, fused = _check_same(loop, x0, 0.5)
    assert "k_A @ b4_X" in fused.source          # the matrix product itself


def test_statespace_block_with_a_multi_term_output_row_is_fused():
    # C with two non-unit entries and D = 0: the output is C @ x as python-control
    # computes it, before the block's inputs are known (no feed-through).
    w, z = 300.0, 0.7
    act = ct.ss(ct.tf([2 * w, w * w], [1, 2 * z * w, w * w]), name="act3")
    C = np.asarray(act.C)
    assert np.count_nonzero(C) == 2 and not np.asarray(act.D).any()
    loop, x0 = _hand_loop([act])
    _, fused = _check_same(loop, x0, 0.3)
    assert "k_C @ b4_X" in fused.source


def test_summing_junction_and_foreign_source_are_fused():
    extra, conns = _offset_sensor()
    loop, x0 = _hand_loop([ct.tf([50], [1, 50], name="lag")], extra=extra,
                          sensor_conns=conns)
    _check_same(loop, x0, 3.0)


def test_foreign_dead_zone_with_its_params_is_fused():
    extra, conns = _offset_sensor()
    loop, x0 = _hand_loop([_dead_zone(), ct.tf([50], [1, 50], name="lag")], extra=extra,
                          sensor_conns=conns)
    ours, fused = _check_same(loop, x0, 3.0)
    assert fused.source.split("def _outputs")[0].count("k_out(") == 2   # dead zone, offset
    # An override of the foreign block's parameter reaches its function, as in
    # python-control.
    wide, _ = _check_same(loop, x0, 3.0, params={"width": 0.5})
    assert np.abs(wide.states - ours.states).max() > 1e-4


def test_foreign_dynamic_blocks_are_fused():
    # A lag written as a plain nlsys without output function (no feed-through),
    # and one with an output function (taken to have feed-through).
    lag1 = ct.nlsys(lambda t, x, u, p: -500.0 * x + 500.0 * u, None, inputs=["v"],
                    outputs=["w"], states=["z"], name="lag1")
    lag2 = ct.nlsys(lambda t, x, u, p: -800.0 * x + u, lambda t, x, u, p: 800.0 * x,
                    inputs=["v"], outputs=["w"], states=["z"], name="lag2")
    loop, x0 = _hand_loop([lag1, lag2])
    _check_same(loop, x0, 3.0)


def test_nested_interconnection_is_fused():
    sat_lag = ct.interconnect(
        [ah.saturation(3.5, name="sat"), ct.tf([50], [1, 50], name="lag", inputs="v",
                                               outputs="w")],
        connections=[["lag.v", "sat.u"]], inplist=["sat.u_cmd"], outlist=["lag.w"],
        inputs=["u_cmd"], outputs=["u"], name="sat_lag")
    loop, x0 = _hand_loop([sat_lag])
    _check_same(loop, x0, 2.0)


def test_discrete_statespace_block_is_fused():
    # alpha[k+1] = alpha[k] + gamma dt w[k], with w from a discrete ss filter of alpha.
    law = ah.sampled_adaptation_law(ah.adaptation_law(0.5), 0.1)
    filt = ct.ss([[0.9]], [[0.1]], [[1.0]], [[0.5]], dt=0.1, inputs=["a"], outputs=["w"],
                 states=["z"], name="filt")
    loop = ct.interconnect([law, filt], connections=[["adaptation.phi_s_norm", "filt.w"],
                                                      ["filt.a", "adaptation.alpha_hat"]],
                           inplist=[], outlist=["adaptation.alpha_hat", "filt.w"])
    assert fuse(loop)[1] is None
    tp = np.arange(0.0, 5.0001, 0.1)
    ours = ah.simulate(loop, tp, [1.0, 0.2])
    theirs = ct.input_output_response(loop, tp, 0, [1.0, 0.2])
    assert ours.solver == "discrete-time"
    np.testing.assert_array_equal(ours.states, theirs.states)


def _gain_ring(make):
    law = ah.adaptation_law(0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ct.interconnect([law, make("g1", 1.0), make("g2", 0.0)], connections=[
            ["g1.a", "g2.b"], ["g2.a", "g1.b"], ["adaptation.phi_s_norm", "g1.b"]],
            inplist=[], outlist=["adaptation.alpha_hat"])


def test_algebraic_loop_of_linear_blocks_falls_back_and_says_why():
    # b1 = 0.5 b2 + (nothing), b2 = 0.5 b1: two static ct.ss gains reading each other.
    ring = _gain_ring(lambda name, c: ct.ss([], [], [], [[0.5]], inputs=["a"],
                                            outputs=["b"], name=name))
    fused, why = fuse(ring)
    assert fused is None and "algebraic loop" in why and "g1" in why
    with pytest.warns(UserWarning, match="algebraic loop"):
        ah.simulate(ring, 1.0, [1.0])


def test_true_algebraic_loop_of_foreign_blocks_is_python_controls():
    # g1 = 0.5 a + 1, g2 = 0.5 a: g1's output reads its input, so the check of
    # its early evaluation fails and every call is python-control's own, which
    # does not converge within its n + 1 passes and says so.
    ring = _gain_ring(lambda name, c: ct.nlsys(
        None, lambda t, x, u, p, c=c: 0.5 * u + c, inputs=["a"], outputs=["b"], name=name))
    fused, why = fuse(ring)
    assert why is None and "_fb_rhs(" in fused.source
    with pytest.raises(RuntimeError, match="algebraic loop detected"):
        ct.input_output_response(ring, [0.0, 1.0], 0, [1.0])
    with pytest.raises(RuntimeError, match="algebraic loop detected"), \
            pytest.warns(UserWarning, match=r"\['g1'\] in a cycle of feed-through blocks"):
        ah.simulate(ring, 1.0, [1.0])


def test_foreign_observer_with_an_output_function_is_fused():
    # A user's observer: outputs its state through an output function, which
    # python-control must take to have feed-through: a cycle controller ->
    # observer.u -> observer -> controller, resolved by the early evaluation.
    h1, h2 = 2 / 5e-4, 1 / 5e-4 ** 2

    def upd(t, x, u, p):
        r = u[0] - x[0]
        return np.array([x[1] + h1 * r, h2 * r])

    obs = ct.nlsys(upd, lambda t, x, u, p: np.clip(x, [-1.0, -2.0], [1.0, 2.0]),
                   inputs=["y[0]", "u"], outputs=["xhat[0]", "xhat[1]"],
                   states=["xhat[0]", "xhat[1]"], name="observer")
    loop = ah.closed_loop(**_blocks(), sensor=ct.ss([], [], [], [[1, 0]], **ANGLE),
                          observer=obs)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "observer": [0.05, 0.0]})
    ours, fused = _check_same(loop, x0, 2.0)      # no fallback warning, to the bit
    assert "_fb_rhs(" in fused.source
    # the same loop with the toolbox's observer gives the same trajectory up to
    # the rounding of the gains' arithmetic
    ref = _output_feedback(T=2.0)
    assert np.abs(ref.states[:, ::10] - ours.states).max() < 1e-6


# --- closed_loop with actuator=, sensor=, observer= ----------------------------------------

def _blocks():
    return ah.paper.cart_pendulum_scenario(1, 0.3).blocks


ANGLE = dict(inputs=2, outputs=["y[0]"], name="sensor")


@pytest.mark.parametrize("kind", ["tf", "rate_limiter", "saturation_then_lag"])
def test_closed_loop_with_dynamic_actuators(kind):
    act = {"tf": ct.tf([50], [1, 50], name="lag"),
           "rate_limiter": ah.rate_limiter(200.0),
           "saturation_then_lag": [ah.saturation(3.5, name="sat"),
                                   ct.tf([50], [1, 50], name="lag")]}[kind]
    loop = ah.closed_loop(**_blocks(), actuator=act)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0]})
    text = str(loop)
    assert "plant.u" in text and "controller.u" in text
    if kind == "saturation_then_lag":
        assert "lag.u[0] <- sat.u" in text and "sat.u_cmd <- controller.u" in text
    ours, _ = _check_same(loop, x0, 2.0)
    assert "u_cmd" in ours.output_labels
    if kind == "saturation_then_lag":
        assert np.abs(ours.outputs[list(ours.output_labels).index("u_cmd")]).max() > 0
    state_labels = loop.state_labels
    new = [lab for lab in state_labels if not lab.startswith(("plant", "adaptation"))]
    assert new == (["rate_limiter_u"] if kind == "rate_limiter" else ["lag_x[0]"])


def test_rate_limiter_alone():
    rl = ah.rate_limiter(20.0, time_constant=0.05, name="rl")
    # (u_cmd - u) / tau inside the limit, clipped to +-rate outside it.
    np.testing.assert_array_equal(rl.dynamics(0.0, [1.0], [1.5]), [10.0])
    np.testing.assert_array_equal(rl.dynamics(0.0, [1.0], [3.0]), [20.0])
    np.testing.assert_array_equal(rl.dynamics(0.0, [1.0], [-3.0]), [-20.0])
    np.testing.assert_array_equal(rl.output(0.0, [0.7], [5.0]), [0.7])
    assert rl.params == {"rl.rate": 20.0, "rl.time_constant": 0.05}


def test_rate_limiter_limits_the_rate():
    # 50 N/s: measured to be reached and still to track (10 and 20 N/s lose
    # the pendulum: b(X) <= 0 within 11 s).
    loop = ah.closed_loop(**_blocks(), actuator=ah.rate_limiter(50.0))
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0]})
    r = ah.simulate(loop, 20.0, x0)
    u = r.outputs[list(r.output_labels).index("u")]
    rate = np.diff(u) / np.diff(r.time)
    assert np.abs(rate).max() <= 50.0 * (1 + 1e-9)
    assert np.abs(rate).max() > 45.0        # the limit is reached
    assert ah.tracking_metrics(r, [0])["max_abs_error_last_5s"] < 5e-3


def test_sensor_of_the_angle_alone_needs_an_observer():
    sensor = ct.ss([], [], [], [[1, 0]], **ANGLE)
    with pytest.raises(ValueError, match="observer"):
        ah.closed_loop(**_blocks(), sensor=sensor)


def test_closed_loop_with_sensor_and_observer_wires_every_signal():
    sensor = ct.ss([], [], [], [[1, 0]], **ANGLE)
    obs = ah.observers.high_gain_observer(2, limits=[1.0, 2.0])
    loop = ah.closed_loop(**_blocks(), actuator=ct.tf([50], [1, 50], name="lag"),
                          sensor=sensor, observer=obs)
    text = str(loop)
    for cxn in ("sensor.u[0] <- plant.x[0]", "observer.y[0] <- sensor.y[0]",
                "observer.u <- controller.u", "controller.x[1] <- observer.xhat[1]",
                "lag.u[0] <- controller.u", "plant.u <- lag.y[0]"):
        assert cxn in text, cxn
    assert loop.state_labels == ["plant_x[0]", "plant_x[1]", "observer_xhat[0]",
                                 "observer_xhat[1]", "lag_x[0]", "adaptation_alpha_hat"]
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "observer": [0.05, 0.0]})
    np.testing.assert_array_equal(x0, [0.05, 0.0, 0.05, 0.0, 0.0, 0.0])
    ours, _ = _check_same(loop, x0, 1.0)
    for lab in ("ym[0]", "xhat[0]", "xhat[1]", "u_cmd"):
        assert lab in ours.output_labels


def _output_feedback(T=20.0, epsilon=ah.observers.DEFAULT_EPSILON, **options):
    sensor = ct.ss([], [], [], [[1, 0]], **ANGLE)
    obs = ah.observers.high_gain_observer(2, epsilon, limits=[1.0, 2.0])
    loop = ah.closed_loop(**_blocks(), sensor=sensor, observer=obs)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "observer": [0.05, 0.0]})
    return ah.simulate(loop, T, x0, **({"integrator": "solve_ivp"} | options))


def test_output_feedback_tracks_within_twice_state_feedback():
    """Case 1, rho = 0.3, only the angle measured, high-gain observer with the
    default epsilon, integrated finely enough to resolve the loop (odeint, rtol
    1e-10): max|e| over the last 5 s within 2x of the state-feedback run's
    (2.511e-3, the table of docs/reproduction.md) and |u| below 12 N.  Where 12 N comes from:
    notebook 08 integrates the same loop at rtol 1e-11 with 1 ms samples and
    prints a peak of 10.938 N on one processor, 10.953 N on another (10.954 N at
    rtol 1e-10; 3.753 N with state feedback); at python-control's rtol 1e-6 the
    late oscillation of u is resolved on some processors and missed on others
    (peaks of 9.104 N and 3.753 N), hence the fine tolerances here."""
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    state_fb = ah.tracking_metrics(s.simulate(), [0])
    out_fb = ah.tracking_metrics(
        _output_feedback(integrator="odeint", rtol=1e-10, atol=1e-12), [0])
    assert state_fb["max_abs_error_last_5s"] == pytest.approx(2.511e-3, rel=1e-3)
    assert out_fb["max_abs_error_last_5s"] <= 2 * state_fb["max_abs_error_last_5s"]
    assert 4.0 < out_fb["max_abs_u"] <= 12.0    # the oscillation is there, and bounded


# --- plots and responses ---------------------------------------------------------------

def test_response_plots_with_python_controls_plot_and_no_input_axes():
    s = ah.paper.cart_pendulum_scenario(2, 0.3)
    r = ah.simulate(s.system, 1.0, s.initial_state)
    cp = r.plot()
    assert cp.axes.shape == (len(r.output_labels), 1)      # outputs only


def test_plots_draw_into_given_axes_and_return_them():
    import matplotlib.pyplot as plt
    s = ah.paper.cart_pendulum_scenario(2, 0.3)
    r = s.simulate(T=1.0)
    g = ah.paper.scenario("genesio_tesi").simulate(T=1.0)
    fig, axs = plt.subplots(3, 3)
    got = ah.plotting.plot_tracking(r, ax=axs[:, 0])
    assert got == list(axs[:, 0]) and axs[0, 0].get_ylabel().startswith("(a) output")
    assert ah.plotting.plot_synchronization(g, ax=axs[:, 1]) == list(axs[:, 1])
    assert len(axs[0, 1].lines) == 2
    assert ah.plotting.plot_synchronization_errors(g, ax=axs[0, 2]) is axs[0, 2]
    assert ah.plotting.plot_control(r, ax=axs[1, 2]) is axs[1, 2]
    assert axs[1, 2].get_ylabel() == "control input u [N]" and len(axs[1, 2].lines) == 1
    assert len(fig.axes) == 9                                 # no new axes made
    plt.close("all")


def test_closed_loop_with_a_luenberger_observer():
    sensor = ct.ss([], [], [], [[1, 0]], **ANGLE)
    obs = ah.observers.luenberger_observer(2, [-1500.0, -2500.0], limits=[1.0, 2.0])
    loop = ah.closed_loop(**_blocks(), sensor=sensor, observer=obs)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "observer": [0.05, 0.0]})
    ours, _ = _check_same(loop, x0, 1.0)
    xhat1 = ours.outputs[list(ours.output_labels).index("xhat[1]")]
    x1 = ours.outputs[list(ours.output_labels).index("x[1]")]
    assert np.abs(xhat1 - x1)[ours.time > 0.1].max() < 0.05     # the estimate follows
