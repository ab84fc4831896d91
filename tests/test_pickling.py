"""Blocks, loops, scenarios and responses pickle with the standard pickle, and
the unpickled object simulates to the same trajectory.

The trajectories are compared with ``np.array_equal``, not to a tolerance:
an unpickled block runs the same generated code (compiled again from the
same templates) on the same constants, and an unpickled python-control
system the same matrix products, in the same order, so that every
floating-point operation, and with it every step the solver takes, is the
same.  Any difference, even in the last bit, would mean that pickling lost
or changed something.
"""

from __future__ import annotations

import copy
import copyreg
import pickle
import warnings

import control as ct
import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf import baselines as bl
from adaptive_hinf import observers as ob
from adaptive_hinf._codegen import BlockFunctions, ScalarFunction

# --- a user's functions, at module level so that pickle saves them by name ------------


def ref_fun(t):
    return [0.1 * np.sin(t), 0.1 * np.cos(t), -0.1 * np.sin(t)]


def dist_fun(t):
    return 0.5 * np.cos(2.0 * t)


def noise_fun(t):
    return np.array([1e-3 * np.sin(50.0 * t), 1e-3 * np.cos(40.0 * t)])


def drive_f(X, t):
    return -X[0] - 0.2 * X[1]


def plant_f(X, t):
    return -np.sin(X[0]) - 0.1 * X[1]


def plant_g(X, t):
    return 2.0 + 0.1 * np.cos(t)


def lag_update(t, x, u, params):
    return np.array([-20.0 * x[0] + 20.0 * u[0]])


def lag_output(t, x, u, params):
    return np.array([x[0]])


def static_gain(t, x, u, params):
    return np.array([1.0 * u[0]])


# --- helpers ---------------------------------------------------------------------------

def round_trip(obj):
    return pickle.loads(pickle.dumps(obj))


def same_array(a, b) -> bool:
    return bool(np.array_equal(a, b))


def assert_same_run(loop, x0, T: float = 0.5) -> None:
    """The loop and its unpickled copy simulate to the same trajectory, through
    the fused right-hand side of ``ah.simulate`` and through python-control's
    own evaluation (``ct.input_output_response``, which calls each block's
    ``updfcn``/``outfcn``)."""
    copy_ = round_trip(loop)
    assert type(copy_) is type(loop)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a, b = ah.simulate(loop, T, x0), ah.simulate(copy_, T, x0)
        assert same_array(a.states, b.states) and same_array(a.outputs, b.outputs)
        if loop.isctime():
            t = np.linspace(0.0, min(T, 0.2), 11)
            a = ct.input_output_response(loop, t, 0, x0)
            b = ct.input_output_response(copy_, t, 0, x0)
            assert same_array(a.states, b.states) and same_array(a.outputs, b.outputs)


@pytest.fixture(scope="module")
def cart():
    return ah.paper.cart_pendulum_scenario(1, 0.3)


@pytest.fixture(scope="module")
def gt():
    return ah.paper.genesio_tesi_scenario("lyapunov")


# --- every block factory, alone and in a loop ----------------------------------------

def _blocks(cart, gt):
    """name -> (block, a state, an input) of every block factory."""
    model = ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3)
    P = [[20, 2], [2, 6]]
    return {
        "sinusoid_reference": (ah.sinusoid_reference(0.12, 1.0, 2), [], []),
        "function_reference": (ah.function_reference(ref_fun, 2), [], []),
        "drive_reference": (ah.drive_reference(drive_f, 2), [0.1, 0.2], []),
        "genesio_tesi_drive": (ah.genesio_tesi_drive(), [0.1, -0.2, 0.3], []),
        "sinusoid_disturbance": (ah.sinusoid_disturbance(2.0, 5.0, decay=0.5), [], []),
        "function_disturbance": (ah.function_disturbance(dist_fun), [], []),
        "zero_disturbance": (ah.zero_disturbance(), [], []),
        "random_disturbance": (ah.random_disturbance(1.0, 5.0, seed=3), [], []),
        "chirp_disturbance": (ah.chirp_disturbance(2.0, 1.0, 3.0, 10.0), [], []),
        "high_gain_observer": (ob.high_gain_observer(2, 0.01, limits=[1.0, 5.0]),
                               [0.5, 50.0], [0.1, 0.2]),
        "luenberger_observer": (ob.luenberger_observer(2, [-20.0, -30.0]), [0.5, 1.0],
                                [0.1, 0.2]),
        "saturation": (ah.saturation(10.0), [], [25.0]),
        "noisy_sensor": (ah.noisy_sensor(2, noise_fun), [], [1.0, 2.0]),
        "sinusoidal_noise_sensor": (ah.noisy_sensor(2, ah.sinusoidal_noise(0.01, 2)), [],
                                    [1.0, 2.0]),
        "rate_limiter": (ah.rate_limiter(20.0), [0.0], [5.0]),
        "adaptation_law": (ah.adaptation_law(0.5, leakage=0.1, alpha_max=3.0), [1.0], [2.0]),
        "hinf_controller": (cart.blocks["controller"], [], [0.1, 0.2, 0.0, 0.1, 0.0, 0.3]),
        "adaptive_controller": (gt.blocks["controller"], [],
                                [0.1, 0.2, 0.3, 0.0, 0.1, 0.0, 0.2, 0.3]),
        "sampled_controller": (ah.sampled_controller(cart.blocks["controller"], 0.01), [],
                               [0.1, 0.2, 0.0, 0.1, 0.0, 0.3]),
        "sampled_adaptation_law": (ah.sampled_adaptation_law(ah.adaptation_law(0.5), 0.01),
                                   [1.0], [2.0]),
        "certainty_equivalence_cart": (bl.certainty_equivalence_controller(
            bl.cart_pendulum_regressor(), P, kd=5.0, gamma=0.5), [0.1, 0.2],
            [0.1, 0.2, 0.0, 0.1, 0.0, 0.3]),
        "certainty_equivalence_gt": (bl.certainty_equivalence_controller(
            bl.genesio_tesi_regressor(), np.eye(3) * 2.0 + 0.1, kd=5.0, gamma=0.5),
            [0.1, 0.2, 0.3], [0.1, 0.2, 0.3, 0.0, 0.1, 0.0, 0.2, 0.3]),
        "sliding_mode": (bl.sliding_mode_controller(
            ah.cart_pendulum_bounds(), P, alpha=0.5, disturbance_bound=2.0,
            boundary_layer=0.5), [], [0.1, 0.2, 0.0, 0.1, 0.0, 0.3]),
        "feedback_linearizing": (bl.feedback_linearizing_controller(model, [2, 2]), [],
                                 [0.1, 0.2, 0.0, 0.1, 1.0, 0.0]),
        "linear_hinf": (bl.linear_hinf_controller(model, [2, 2], rho=0.3), [],
                        [0.1, 0.2, 0.0, 0.1, 1.0, 0.0]),
        "frozen_adaptation": (bl.frozen_adaptation(), [1.5], [2.0]),
    }


BLOCKS = ["sinusoid_reference", "function_reference", "drive_reference",
          "genesio_tesi_drive", "sinusoid_disturbance", "function_disturbance",
          "zero_disturbance", "random_disturbance", "chirp_disturbance", "high_gain_observer",
          "luenberger_observer", "saturation", "noisy_sensor", "sinusoidal_noise_sensor",
          "rate_limiter", "adaptation_law", "hinf_controller", "adaptive_controller",
          "sampled_controller", "sampled_adaptation_law", "certainty_equivalence_cart",
          "certainty_equivalence_gt", "sliding_mode", "feedback_linearizing", "linear_hinf",
          "frozen_adaptation"]


def test_every_block_is_listed(cart, gt):
    assert sorted(_blocks(cart, gt)) == sorted(BLOCKS)


@pytest.mark.parametrize("name", BLOCKS)
def test_block_round_trip(name, cart, gt):
    block, x, u = _blocks(cart, gt)[name]
    again = round_trip(block)
    assert type(again) is type(block)
    assert (again.name, again.input_labels, again.output_labels, again.state_labels,
            again.params, again.dt) == (block.name, block.input_labels, block.output_labels,
                                        block.state_labels, block.params, block.dt)
    for t in (0.0, 0.7, 3.1):
        assert same_array(again.output(t, x, u), block.output(t, x, u))
        if block.nstates:
            assert same_array(again.dynamics(t, x, u), block.dynamics(t, x, u))
    # and again: an unpickled block pickles too
    assert same_array(round_trip(again).output(0.3, x, u), block.output(0.3, x, u))


def test_unpickled_block_compiles_again(cart):
    """The compiled functions are not saved (pickle cannot save code); the
    first call after unpickling compiles them from the templates."""
    block = ah.adaptation_law(0.5)
    block.dynamics(0.0, [1.0], [2.0])
    fns = block.updfcn.__self__
    assert isinstance(fns, BlockFunctions) and fns._upd is not None
    copy_ = round_trip(block)
    again = copy_.updfcn.__self__
    assert again is copy_.outfcn.__self__       # one compilation for both functions
    assert again._out_code is None and again._upd is None
    assert same_array(copy_.dynamics(0.0, [1.0], [2.0]), block.dynamics(0.0, [1.0], [2.0]))
    assert again._upd is not None


def test_scalar_function_round_trip():
    f = ScalarFunction("f", ("X", "t"), ("y",), "y = X[0] * t + sin(X[1])")
    g = round_trip(f)
    assert (g.name, g.params, g.results, g.body, g.source) == (f.name, f.params, f.results,
                                                               f.body, f.source)
    assert g([0.3, 0.4], 2.0) == f([0.3, 0.4], 2.0)


def _loops(cart, gt):
    B, G = cart.blocks, gt.blocks
    sensor = ct.ss([], [], [], [[1, 0]], inputs=2, outputs=["y[0]"], name="sensor")
    P = [[20, 2], [2, 6]]
    model = ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3)
    x_cart = {"plant": [0.05, 0.0]}
    loops = {
        "paper_cart": (cart.system, cart.initial_state),
        "paper_genesio_tesi": (gt.system, gt.initial_state),
    }

    def add(name, blocks, values=x_cart, **kw):
        loop = ah.closed_loop(*blocks, **kw)
        loops[name] = (loop, ah.initial_state(loop, values))

    add("saturation_rate_limiter_noise",
        (B["plant"], ah.function_reference(ref_fun, 2), B["controller"],
         ah.adaptation_law(0.5, leakage=0.1, alpha_max=3.0),
         ah.random_disturbance(1.0, 5.0, seed=3)),
        actuator=[ah.saturation(8.0), ah.rate_limiter(200.0)],
        sensor=ah.noisy_sensor(2, ah.sinusoidal_noise(0.001, 2)))
    add("drive_chirp_tf_lag",
        (B["plant"], ah.drive_reference(drive_f, 2), B["controller"], B["adaptation"],
         ah.chirp_disturbance(1.0, 0.5, 5.0, 2.0)),
        {"plant": [0.05, 0.0], "reference": [0.1, 0.0]},
        actuator=ct.tf([50], [1, 50], name="lag"), sensor=ah.noisy_sensor(2, noise_fun))
    add("high_gain_observer",
        (B["plant"], B["reference"], B["controller"], B["adaptation"],
         ah.function_disturbance(dist_fun)),
        {"plant": [0.05, 0.0], "observer": [0.05, 0.0]},
        sensor=sensor, observer=ob.high_gain_observer(2, 0.01, limits=[1.0, 5.0]))
    add("luenberger_observer",
        (B["plant"], B["reference"], B["controller"], B["adaptation"], ah.zero_disturbance()),
        {"plant": [0.05, 0.0], "observer": [0.05, 0.0]},
        sensor=sensor, observer=ob.luenberger_observer(2, [-20.0, -30.0], limits=[1.0, 9.0]))
    for name, ctrl in (
            ("certainty_equivalence", bl.certainty_equivalence_controller(
                bl.cart_pendulum_regressor(), P, kd=5.0, gamma=0.5)),
            ("sliding_mode", bl.sliding_mode_controller(
                ah.cart_pendulum_bounds(), P, alpha=0.5, disturbance_bound=2.0,
                boundary_layer=0.5)),
            ("feedback_linearizing", bl.feedback_linearizing_controller(model, [2, 2])),
            ("linear_hinf", bl.linear_hinf_controller(model, [2, 2], rho=0.3))):
        add(name, (B["plant"], B["reference"], ctrl, bl.frozen_adaptation(),
                   B["disturbance"]))
    add("certainty_equivalence_gt",
        (G["plant"], G["reference"], bl.certainty_equivalence_controller(
            bl.genesio_tesi_regressor(), np.eye(3) * 2.0 + 0.1, kd=5.0, gamma=0.5),
         bl.frozen_adaptation(), G["disturbance"]),
        {"plant": gt.initial_state[:3], "reference": gt.initial_state[3:6]})
    loop = ah.sampled_closed_loop(**B, dt=0.01)
    loops["sampled"] = (loop, ah.initial_state(loop, {"sampled_plant": [0.05, 0.0]}))
    return loops


LOOPS = ["paper_cart", "paper_genesio_tesi", "saturation_rate_limiter_noise",
         "drive_chirp_tf_lag", "high_gain_observer", "luenberger_observer",
         "certainty_equivalence", "sliding_mode", "feedback_linearizing", "linear_hinf",
         "certainty_equivalence_gt", "sampled"]


@pytest.mark.parametrize("name", LOOPS)
def test_closed_loop_round_trip(name, cart, gt):
    loop, x0 = _loops(cart, gt)[name]
    assert_same_run(loop, x0)


def test_sampled_plant_round_trip(cart):
    B = cart.blocks
    sp = ah.sampled_plant(B["plant"], B["reference"], B["disturbance"], 0.01)
    again = round_trip(sp)
    x, u = [0.05, 0.0], [0.3]
    assert same_array(again.dynamics(0.0, x, u), sp.dynamics(0.0, x, u))
    assert same_array(again.output(0.0, x, u), sp.output(0.0, x, u))


# --- python-control's own blocks ------------------------------------------------------

def test_python_control_blocks_in_interconnect():
    """ct.ss, ct.tf (a StateSpace inside interconnect) and ct.nlsys of
    module-level functions, static and dynamic, and ct.nlsys of a StateSpace."""
    plant = ct.ss([[0, 1], [-2, -0.5]], [[0], [1]], [[1, 0]], [[0]], inputs="u",
                  outputs="y", name="plant")
    filt = ct.tf([5], [1, 5], inputs="e", outputs="v", name="filter")
    lag = ct.nlsys(lag_update, lag_output, inputs="v", outputs="w", states=1, name="lag")
    gain = ct.nlsys(None, static_gain, inputs="w", outputs="u", name="gain")
    conv = ct.nlsys(ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), inputs="y", outputs="z",
                    name="conv")
    err = ct.summing_junction(inputs=["r", "-y"], output="e", name="sum")
    loop = ct.interconnect([plant, filt, lag, gain, conv, err], inplist=["r"], inputs="r",
                           outlist=["y", "u", "z"], outputs=["y", "u", "z"], name="loop")
    again = round_trip(loop)
    t = np.linspace(0, 2, 41)
    x0 = np.full(loop.nstates, 0.1)
    a = ct.input_output_response(loop, t, np.sin(t), x0)
    b = ct.input_output_response(again, t, np.sin(t), x0)
    assert same_array(a.states, b.states) and same_array(a.outputs, b.outputs)
    for block in (plant, filt, lag, gain, conv, err):
        assert type(round_trip(block)) is type(block)
    # the StateSpace's functions are the copy's own, not the original's
    ss = round_trip(plant)
    assert ss.updfcn.system is ss and ss.outfcn.system is ss
    assert same_array(ss.updfcn(0, [1.0, 2.0], [3.0], {}),
                      plant.updfcn(0, [1.0, 2.0], [3.0], {}))


def test_linear_ic_system_round_trip():
    sys1 = ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs="u", outputs="y", name="a")
    sys2 = ct.tf([2], [1, 3], inputs="y", outputs="z", name="b")
    lin = ct.interconnect([sys1, sys2], inplist="u", outlist="z", name="lin")
    assert isinstance(lin, ct.StateSpace)
    again = round_trip(lin)
    assert type(again) is type(lin)
    t = np.linspace(0, 1, 11)
    assert same_array(ct.input_output_response(lin, t, 1.0).outputs,
                      ct.input_output_response(again, t, 1.0).outputs)


def test_deepcopy_and_copy_take_any_function():
    """The reducer serves copy.deepcopy too (python-control's ``copy()``): a block
    with a lambda still copies, and the copy's functions are the copy's."""
    ref = ah.function_reference(lambda t: [t, 1.0, 0.0], 2)
    dup = copy.deepcopy(ref)
    assert same_array(dup.output(0.5, [], []), ref.output(0.5, [], []))
    dup = ref.copy(name="other")
    assert dup.name == "other"
    raw = ct.nlsys(lambda t, x, u, params: -x, None, states=1, inputs=0, outputs=1,
                   name="raw")
    assert same_array(copy.deepcopy(raw).dynamics(0.0, [2.0], []), [-2.0])
    loop = ct.interconnect([ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs="u",
                                  outputs="y", name="p")], inplist="u", outlist="y",
                           name="one")
    dup = copy.deepcopy(loop)
    assert dup.updfcn.system is dup


def test_every_system_class_is_registered():
    """Every python-control and toolbox system class (copyreg dispatches on the
    exact class) pickles with the reducer, unless it pickles itself."""
    todo, seen = [ct.NonlinearIOSystem], []
    while todo:
        cls = todo.pop()
        seen.append(cls)
        todo.extend(cls.__subclasses__())
    mine = [c for c in seen if c.__module__.split(".")[0] in ("control", "adaptive_hinf")
            and not any(name in vars(k) for k in c.__mro__ if k is not object
                        for name in ("__reduce__", "__reduce_ex__", "__getstate__"))]
    missing = [c.__qualname__ for c in mine if c not in copyreg.dispatch_table]
    assert not missing
    for cls in (ah.TrackingController, bl.BaselineController, ah.ControlAffinePlant,
                ah.TransformedPlant, ct.StateSpace, ct.InterconnectedSystem):
        assert cls in copyreg.dispatch_table or cls not in mine


# --- responses --------------------------------------------------------------------------

def test_simulate_response_round_trip(cart):
    resp = ah.simulate(cart.system, 0.5, cart.initial_state)
    again = round_trip(resp)
    assert isinstance(again, ct.TimeResponseData)
    for attr in ("t", "y", "x", "u"):
        assert same_array(getattr(again, attr), getattr(resp, attr))
    for attr in ("integrator", "solver", "rhs_evaluations", "compile_time_s", "output_labels",
                 "state_labels", "sysname", "params"):
        assert getattr(again, attr) == getattr(resp, attr)
    assert same_array(ah.tracking_error(again), ah.tracking_error(resp))


def test_discrete_response_round_trip(cart):
    loop = ah.sampled_closed_loop(**cart.blocks, dt=0.01)
    resp = ah.simulate(loop, 0.2, ah.initial_state(loop, {"sampled_plant": [0.05, 0.0]}))
    again = round_trip(resp)
    assert again.integrator == "discrete-time" and same_array(again.states, resp.states)


def test_input_output_response_round_trip(cart):
    resp = ct.input_output_response(cart.system, np.linspace(0, 0.1, 5), 0,
                                    cart.initial_state)
    again = round_trip(resp)
    assert same_array(again.states, resp.states) and same_array(again.outputs, resp.outputs)


# --- a function pickle cannot save -----------------------------------------------------

def _local_function():
    def fun(t):
        return [t, 1.0, 0.0]
    return fun


@pytest.mark.parametrize("make, what, name", [
    (lambda: ah.function_reference(lambda t: [t, 1.0, 0.0], 2),
     "the reference function fun", "reference"),
    (lambda: ah.function_reference(_local_function(), 2, name="ref"),
     "the reference function fun", "ref"),
    (lambda: ah.drive_reference(lambda X, t: -X[0], 2), "the drive function f", "reference"),
    (lambda: ah.function_disturbance(lambda t: 0.0), "the disturbance function fun",
     "disturbance"),
    (lambda: ah.noisy_sensor(2, lambda t: [0.0, 0.0]), "the noise function noise", "sensor"),
])
def test_unpicklable_user_function(make, what, name):
    block = make()
    with pytest.raises(pickle.PicklingError) as info:
        pickle.dumps(block)
    msg = str(info.value)
    assert f"block {name!r}" in msg and what in msg
    assert "__qualname__" in msg and ("<lambda>" in msg or "<locals>" in msg)
    assert "define it with def at module level (or give sympy expressions)" in msg
    # the same error from a loop holding the block
    with pytest.raises(pickle.PicklingError, match=what):
        pickle.dumps([block])


def test_unpicklable_function_in_a_loop(cart):
    B = cart.blocks
    loop = ah.closed_loop(B["plant"], ah.function_reference(lambda t: [0.0, 0.0, 0.0], 2),
                          B["controller"], B["adaptation"])
    with pytest.raises(pickle.PicklingError, match="reference function fun of block"):
        pickle.dumps(loop)


def test_unpicklable_regressor():
    reg = bl.Regressor(lambda X, v, sigma: (0.0, (X[0],)), 1, 2)
    ctrl = bl.certainty_equivalence_controller(reg, [[20, 2], [2, 6]], kd=5.0, gamma=0.5)
    with pytest.raises(pickle.PicklingError, match="regressor's function of block"):
        pickle.dumps(ctrl)


# --- scenarios and plants (their bounds and plants are other modules') -----------------

@pytest.mark.parametrize("make, name",
                         [(ah.paper.scenario, n) for n in sorted(ah.paper.SCENARIOS)]
                         + [(ah.gallery.scenario, n) for n in sorted(ah.gallery.SCENARIOS)])
def test_scenario_round_trip(make, name):
    """Every scenario of the reproduction and every gallery task."""
    s = make(name)
    s2 = round_trip(s)
    a, b = s.simulate(T=1.0), s2.simulate(T=1.0)
    assert same_array(a.states, b.states) and same_array(a.outputs, b.outputs)


def test_control_affine_plant_round_trip(cart):
    plant = ah.control_affine_plant(plant_f, plant_g, 2)
    again = round_trip(plant)
    assert type(again) is type(plant)
    for t, x, u in ((0.0, [0.1, 0.2], [1.0, 0.5]), (1.3, [-0.4, 0.3], [0.0, -1.0])):
        assert same_array(again.dynamics(t, x, u), plant.dynamics(t, x, u))
    B = cart.blocks
    loop = ah.closed_loop(plant, B["reference"], B["controller"], B["adaptation"],
                          B["disturbance"])
    assert_same_run(loop, ah.initial_state(loop, {"plant": [0.05, 0.0]}))
