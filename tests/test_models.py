"""One model written once: plant families, time laws, the forms of a user's plant,
and the compiled path of every loop the toolbox builds."""

import math
import pickle
import warnings

import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf._compiled import numba_available

ODEINT_RTOL = ah.config.defaults["simulate.odeint_rtol"]
RNG = np.random.default_rng(19)
TIMES = np.concatenate([[0.0], 40.0 * RNG.random(200)])
needs_numba = pytest.mark.skipif(not numba_available(), reason="numba (the fast extra) "
                                 "is not installed")


# --- time laws ---------------------------------------------------------------------

def test_a_time_law_is_its_expression_on_floats_and_arrays():
    law = ah.TimeLaw("mean + amplitude * sin(frequency * t)", mean=1.0, amplitude=0.1,
                     frequency=2.0)
    for t in TIMES:      # the same operations as the hand-written formula
        assert law(float(t)) == 1.0 + 0.1 * math.sin(2.0 * t)
    np.testing.assert_allclose(law(TIMES), 1.0 + 0.1 * np.sin(2.0 * TIMES), rtol=1e-15)
    assert isinstance(law(1.0), float) and law(TIMES).shape == TIMES.shape


def test_a_constant_law_broadcasts_over_an_array():
    assert np.array_equal(ah.TimeLaw("2.5")(np.zeros(3)), [2.5, 2.5, 2.5])


@pytest.mark.parametrize("expression, coefficients, words", [
    ("a * sin(t)", {}, "['a']"),
    ("np.sin(t)", {}, "calls np.sin"),
    ("np.pi * t", {}, "Attribute"),
    ("print(t)", {}, "print"),
    ("t +", {}, "not an expression"),
    ("t * 2.0", {"t": 1.0}, "reserved"),
    ("k * t", {"k": math.nan}, "coefficient 'k'"),
])
def test_a_bad_law_is_refused_naming_the_culprit(expression, coefficients, words):
    with pytest.raises(ValueError, match=words.replace("[", r"\[").replace("]", r"\]")):
        ah.TimeLaw(expression, **coefficients)


def test_a_law_pickles_to_an_equal_law():
    law = ah.sinusoid_law(1.2, 0.7, 3.0, 0.4)
    back = pickle.loads(pickle.dumps(law))
    assert back == law and back(1.7) == law(1.7) and hash(back) == hash(law)


def test_the_quarter_turn_laws_round_as_the_papers_closed_forms():
    """2 + 2 cos t equals 2 (1 + cos t) to the bit (doubling is exact), and the
    phase pi is -sin: the paper's Genesio-Tesi theta exactly."""
    a, b, c = (ah.sinusoid_law(0.0, 6.0, 1.0), ah.sinusoid_law(2.0, 2.0, 1.0, math.pi / 2),
               ah.sinusoid_law(1.2, 1.0, 1.0, math.pi))
    for t in TIMES:
        assert a(float(t)) == 6.0 * math.sin(t)
        assert b(float(t)) == 2.0 * (1.0 + math.cos(t))
        assert c(float(t)) == 1.2 - math.sin(t)
    general = ah.sinusoid_law(0.5, 2.0, 3.0, 0.25)
    assert all(general(float(t)) == 0.5 + 2.0 * math.sin(3.0 * t + 0.25) for t in TIMES)


def test_a_function_that_carries_its_law_is_that_law():
    plant = ah.cart_pendulum(cart_mass=ah.paper_cart_mass)
    assert plant.parameters["cart_mass"] is ah.plants.PAPER_CART_MASS
    assert ah.paper_cart_mass(0.3) == ah.plants.PAPER_CART_MASS(0.3)


# --- a family ----------------------------------------------------------------------

def _arm(**values):
    """A pendulum arm with a payload that swings: not one of the toolbox's plants."""
    family = ah.PlantFamily(
        "payload_arm", 2,
        parameters=[ah.Parameter("inertia", 0.05, "kg m^2", positive=True),
                    ah.Parameter("moment", ah.TimeLaw("0.2 + 0.05 * sin(t)"), "kg m"),
                    ah.Parameter("friction", 0.1, "N m s", positive=True, allow_zero=True)],
        body="""
            f = (-moment * 9.81 * sin(X[0]) - friction * X[1]) / inertia
            g = 1.0 / inertia""",
        theta=_arm_theta, stops=(("not fabs(X[0]) < 3.0", _arm_message),))
    return family, family.plant(**values)


def _arm_theta(values, t):
    return np.array([ah.models.value_at(values["moment"], t)])


def _arm_message(t, X):
    return f"the arm swung past 3 rad (x1 = {X[0]:.3g}) at t = {t:.3g} s"


def _moment(t):
    return 0.2 + 0.05 * math.sin(t)


def test_a_family_plant_is_its_equations():
    """x'' = (-M(t) 9.81 sin x1 - c x2)/I + u/I + d, written out independently."""
    _, plant = _arm()
    for _ in range(50):
        X, t, u, d = RNG.normal(size=2), 10 * RNG.random(), RNG.normal(), RNG.normal()
        M = 0.2 + 0.05 * math.sin(t)
        acc = (-M * 9.81 * math.sin(X[0]) - 0.1 * X[1]) / 0.05 + u / 0.05 + d
        np.testing.assert_allclose(plant.dynamics(t, X, [u, d]), [X[1], acc], rtol=1e-13)
        assert plant.theta(t)[0] == M


def test_a_law_a_function_and_a_number_are_the_same_model():
    """The template follows the kind of each value: a law written in, a function
    called, a number a constant; the same operations, so the same bits."""
    _, by_law = _arm()
    _, by_function = _arm(moment=_moment)
    _, by_number = _arm(moment=0.2)
    for _ in range(20):
        X, t = RNG.normal(size=2), 10 * RNG.random()
        assert by_law.f(X, t) == by_function.f(X, t)
        assert by_number.f(X, t) == (-0.2 * 9.81 * math.sin(X[0]) - 0.1 * X[1]) / 0.05


def test_a_family_refuses_what_it_cannot_be():
    with pytest.raises(ValueError, match="must assign f and g"):
        ah.PlantFamily("bad", 1, parameters=(), body="f = 0.0")
    with pytest.raises(ValueError, match="distinct"):
        ah.PlantFamily("bad", 1, parameters=[ah.Parameter("k", 1.0), ah.Parameter("k", 2.0)],
                       body="f = k\ng = 1.0")
    with pytest.raises(ValueError, match=r"no parameter\(s\) \['mass'\]"):
        _arm(mass=1.0)
    with pytest.raises(ValueError, match="inertia"):
        _arm(inertia=-1.0)
    with pytest.raises(ValueError, match="parameter name 't'"):
        ah.Parameter("t", 1.0)


def test_a_family_stop_ends_the_simulation_with_its_message():
    family, plant = _arm()
    with pytest.raises(ah.SimulationError, match="swung past 3 rad"):
        plant.f([3.5, 0.0], 1.0)
    loop = ah.closed_loop(plant=plant, reference=ah.sinusoid_reference(0.1, 1.0, 2),
                          disturbance=ah.zero_disturbance(),
                          controller=ah.adaptive_controller(_arm_bounds(), [2.0, 2.0],
                                                            _lyapunov([2.0, 2.0])),
                          adaptation=ah.adaptation_law(0.5))
    x0 = ah.initial_state(loop, {"plant": [2.999, 200.0]})     # thrown past the stop
    with pytest.raises(ah.SimulationError, match="swung past 3 rad"):
        ah.simulate(loop, 1.0, x0, integrator="solve_ivp")


def _lyapunov(K):
    return ah.design.solve_lyapunov(ah.design.closed_loop_matrix(K), np.eye(len(K)))


def _arm_bounds():
    return ah.bounds.template_bounds("arm", 1, """
        L = 2.0 * fabs(X[1])
        phi0 = 9.81 * fabs(sin(X[0])) / 0.05
        b = 20.0""")


def test_the_toolboxs_families_give_their_theta():
    t = np.linspace(0.0, 20.0, 41)
    cart = ah.cart_pendulum()
    mp, mc = ah.paper_pole_mass(t), ah.paper_cart_mass(t)
    np.testing.assert_allclose([cart.theta(tk)[0] for tk in t], mp / (mc + mp), rtol=1e-14)
    gt = ah.genesio_tesi()
    np.testing.assert_allclose(np.array([gt.theta(tk) for tk in t]).T,
                               ah.paper_genesio_tesi_theta(t), rtol=1e-14, atol=1e-15)
    msd = ah.mass_spring_damper()
    assert msd.theta(20.0)[0] == -1.0 / ah.mass_spring_damper_load(20.0)
    arm = ah.flexible_joint(payload_swing=0.0)            # the mean payload: no deviation
    np.testing.assert_allclose(arm.theta(3.0), 0.0, atol=1e-9)


def test_the_cart_design_set_is_the_familys_check():
    fam = ah.plants.CART_PENDULUM
    mc, mp = ah.paper.cart_masses(amplitude=0.2)
    why = fam.check_design_set({"cart_mass": mc, "pole_mass": mp}, 20.0, m_max=1.1)
    assert "m_c(t) reaches 1.2 kg > m_max = 1.1 kg" in why
    assert fam.check_design_set(fam.defaults(), 20.0, m_max=1.1) == ""


def test_the_gallerys_tables_are_read_from_the_families():
    for name in ah.gallery.SCENARIOS:
        fam = ah.FAMILIES[name]
        assert ah.gallery.REFERENCE_AMPLITUDE[name] == fam.reference_amplitude
        assert ah.gallery.UNITS[name] == (fam.state_units[0], fam.input_unit)
        s = ah.gallery.scenario(name)
        assert s.blocks["plant"].family is fam and s.design["theta"] is not None


# --- a user's plant in either form ---------------------------------------------------

def user_f(X, t):
    return -math.sin(X[0]) - 0.1 * X[1] * (1.0 + 0.2 * math.sin(t))


def user_g(X, t):
    return 2.0 + math.cos(X[0]) ** 2


def user_L(X):
    return abs(math.sin(X[0]))


def user_phi(X):
    return np.array([X[1]])


def user_b(X):
    return 2.0


def _user_loop(form):
    if form == "python":
        plant = ah.control_affine_plant(user_f, user_g, n=2)
        bounds = ah.UncertaintyBounds(user_L, user_phi, user_b, n_params=1)
    else:
        sp = pytest.importorskip("sympy")
        X, t = ah.state_symbols(2)
        plant = ah.control_affine_plant(-sp.sin(X[0]) - 0.1 * X[1] * (1 + 0.2 * sp.sin(t)),
                                        2 + sp.cos(X[0]) ** 2, n=2)
        bounds = ah.UncertaintyBounds(sp.Abs(sp.sin(X[0])), [X[1]], 2, n_params=1)
    K = [2.0, 2.0]
    loop = ah.closed_loop(plant=plant, reference=ah.sinusoid_reference(0.5, 1.0, 2),
                          disturbance=ah.sinusoid_disturbance(0.2, 3.0),
                          controller=ah.adaptive_controller(bounds, K, _lyapunov(K)),
                          adaptation=ah.adaptation_law(0.5))
    return loop, ah.initial_state(loop, {"plant": [0.3, 0.0]})


def test_the_expression_form_is_the_python_form():
    """sympy's common subexpressions and its printing may reorder operations:
    the right-hand sides agree to a few roundings (1e-13 relative of |dx| + 1)."""
    py, _ = _user_loop("python")
    sym, x0 = _user_loop("sympy")
    for _ in range(30):
        x, t = RNG.normal(size=x0.size), 10 * RNG.random()
        a, b = py.dynamics(t, x, []), sym.dynamics(t, x, [])
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)


@needs_numba
@pytest.mark.parametrize("form", ["python", "sympy"])
def test_a_users_plant_compiles_in_either_form(form):
    loop, x0 = _user_loop(form)
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # no "not compiled" note
        fast = ah.simulate(loop, 3.0, x0, integrator="numba")
    slow = ah.simulate(loop, 3.0, x0, integrator="odeint")
    assert fast.integrator == "numba"
    _same_run(slow, fast)


def _same_run(slow, fast):
    """The compiled and the Python right-hand side run the same LSODA: they agree to
    the bit where the arithmetic is the same; where numba evaluates an operation
    differently (a power, a library's sine) the last-bit difference can change
    LSODA's steps, and the runs then differ by as much as their own errors.  Those
    were measured (``odeint`` at rtol 1e-11 as the reference, over 2 s): at most
    5.2e-5 of a state's scale, the actuator lag's state of the output-feedback loops,
    which the saturation makes chatter (1e-6 and less elsewhere); a processor whose
    last bits differ moved the two runs 1.8e-5 apart there.  So 500 ODEINT_RTOL
    (1e-4) of each state's scale, twice that error."""
    scale = np.max(np.abs(slow.states), axis=1, keepdims=True) + 1e-12
    assert np.max(np.abs(fast.states - slow.states) / scale) <= 500 * ODEINT_RTOL


# --- every loop the toolbox builds compiles ------------------------------------------

LOOPS = {
    **{f"gallery-{n}": (ah.gallery.scenario, (n,), {}) for n in ah.gallery.SCENARIOS},
    "cart-other-masses": (ah.paper.cart_pendulum_scenario, (2, 0.3),
                          {"cart_mass_amplitude": 0.2, "cart_mass_frequency": 3.0,
                           "pole_mass_scale": 1.5}),
    "genesio-tesi-other-theta": (ah.paper.genesio_tesi_scenario, (),
                                 {"theta_amplitude": (9.0, 2.0, 1.0),
                                  "theta_phase": (0.3, 1.0, 2.0)}),
    **{f"comparison-{p}-{c}": (ah.comparison.comparison_scenario, (p, c), {})
       for p, cs in ah.comparison.CONTROLLERS.items() for c in cs},
    "comparison-random-variation-lagged": (ah.comparison.comparison_scenario,
                                           ("cart_pendulum", "theorem1"),
                                           {"variation": "random", "actuator_lag": 20.0}),
    "output-feedback-high-gain": (lambda: _output_feedback("high_gain"), (), {}),
    "output-feedback-luenberger": (lambda: _output_feedback("luenberger"), (), {}),
}


def _output_feedback(kind):
    """The cart of Case 1, rho = 0.3, the angle alone measured, an observer, and a
    saturation and a lag between u and the plant."""
    import control as ct

    base = ah.paper.cart_pendulum_scenario(1, 0.3)
    angle = ct.ss([], [], [], [[1, 0]], inputs=2, outputs=["y[0]"], name="sensor")
    obs = (ah.observers.high_gain_observer(2, limits=[1.0, 2.0]) if kind == "high_gain"
           else ah.observers.luenberger_observer(2, [-20.0, -30.0], limits=[1.0, 2.0]))
    blocks = {**base.blocks, "sensor": angle, "observer": obs,
              "actuator": [ah.saturation(3.5), ct.tf([50.0], [1.0, 50.0], name="lag")]}
    loop = ah.closed_loop(**blocks)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "observer": [0.05, 0.0]})
    return ah.scenario.Scenario(f"output_feedback_{kind}", loop, x0, 2.0, (0,),
                             {k: v for k, v in blocks.items() if k not in ("sensor",)})


@needs_numba
@pytest.mark.parametrize("key", list(LOOPS))
def test_every_loop_compiles_and_runs_as_its_python_path(key):
    make, args, kwargs = LOOPS[key]
    s = make(*args, **kwargs)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fast = s.simulate(T=2.0, integrator="numba")
    notes = [str(w.message) for w in caught if "not compiled" in str(w.message)]
    assert fast.integrator == "numba", notes
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        slow = s.simulate(T=2.0, integrator="odeint")
    _same_run(slow, fast)


def test_the_paper_scenarios_template_follows_the_values_not_the_function():
    """A cart with other masses fuses into code with no Python call left in it
    (the masses are laws, not functions)."""
    from adaptive_hinf._fused import fuse

    s = ah.paper.cart_pendulum_scenario(cart_mass_amplitude=0.2)
    fused, why = fuse(s.system)
    assert why is None and "k_fg(" not in fused.source and "cart_mass" in fused.source


# --- a sweep over a scenario built from blocks ---------------------------------------

def _own_scenario():
    plant = ah.control_affine_plant(user_f, user_g, n=2)
    bounds = ah.UncertaintyBounds(user_L, user_phi, user_b, n_params=1)
    K = [2.0, 2.0]
    blocks = {"plant": plant, "reference": ah.sinusoid_reference(0.5, 1.0, 2),
              "disturbance": ah.sinusoid_disturbance(0.2, 3.0),
              "controller": ah.adaptive_controller(bounds, K, _lyapunov(K)),
              "adaptation": ah.adaptation_law(0.5)}
    loop = ah.closed_loop(**blocks)
    return ah.scenario.Scenario(name="own_arm", system=loop,
                             initial_state=ah.initial_state(loop, {"plant": [0.3, 0.0]}),
                             T=2.0, error_components=(0,), blocks=blocks)


def test_a_scenario_built_from_blocks_sweeps_without_a_factory():
    """No recipe, no module of one's own: the scenario is pickled to the workers and
    each run varies its parameters and initial state; a run's record is that of
    the varied scenario simulated here (the same computation: equal metrics)."""
    s = _own_scenario()
    perturb = {"adaptation.gamma": ah.sweep.Uniform(0.2, 2.0),
               "initial_state": ah.sweep.Uniform([-0.2, -0.1], [0.2, 0.1])}
    serial = ah.sweep.monte_carlo(s, 3, seed=4, perturb=perturb, progress=False)
    pooled = ah.sweep.monte_carlo(s, 3, seed=4, perturb=perturb, progress=False, workers=2)
    def same(rec):          # all but the wall time, which is the machine's
        return {k: v for k, v in rec.items() if k != "wall_time_s"}
    assert [same(r) for r in serial.records] == [same(r) for r in pooled.records]
    rec = serial.records[1]
    assert rec["success"], rec["message"]
    values = {k: rec[k] for k in serial.parameters}
    here = s.varied(**values)
    m = here.metrics(here.simulate())
    assert rec["max_abs_error_last_5s"] == m["max_abs_error_last_5s"]
    with pytest.raises(ValueError, match="adaptation.gamma"):
        ah.sweep.grid(s, {"gamma": [1.0]}, progress=False)


@pytest.mark.parametrize("name", list(ah.gallery.SCENARIOS))
def test_each_familys_default_bounds_hold_for_its_plant_and_theta(name):
    """The family's own bounds, audited against its plant with the theta(t) it
    declares, over the task's operating box: Assumptions 1-2 hold."""
    s = ah.gallery.scenario(name)
    fam = ah.FAMILIES[name]
    plant = s.blocks["plant"]
    result = ah.bounds.audit(plant, fam.default_bounds(), s.design["box"], T=s.T,
                             theta=plant.theta, n_states=100, n_times=21)
    assert result.holds, str(result)
    assert fam.check_design_set(plant.parameters, s.T) == ""


def test_a_parameter_outside_its_range_leaves_the_design_set():
    fam = ah.FAMILIES["mass_spring_damper"]
    why = fam.check_design_set(fam.values(mass=ah.TimeLaw("1.25 + 0.5 * sin(t)")), 10.0)
    assert why.startswith("mass = ") and "leaves [1, 1.5] kg" in why
    with pytest.raises(ValueError, match="declares no default bounds"):
        _arm()[0].default_bounds()


def test_a_plant_with_a_function_of_t_keeps_its_stops_and_pickles():
    _, plant = _arm(moment=_moment)           # f, g evaluated in Python (a function of t)
    with pytest.raises(ah.SimulationError, match="swung past 3 rad"):
        plant.f([3.5, 0.0], 1.0)
    back = pickle.loads(pickle.dumps(plant))
    X = np.array([0.4, -0.2])
    assert back.f(X, 2.0) == plant.f(X, 2.0)
    with pytest.raises(ah.SimulationError, match="swung past 3 rad"):
        back.g([-3.5, 0.0], 1.0)


@pytest.mark.parametrize("build, what", [
    (lambda: ah.control_affine_plant(lambda X, t: -X[0], user_g, n=2), "the plant's f"),
    (lambda: ah.cart_pendulum(cart_mass=lambda t: 1.0), "the parameter cart_mass"),
])
def test_a_plant_holding_a_lambda_is_refused_by_pickle_naming_it(build, what):
    with pytest.raises(pickle.PicklingError, match=f"{what}.*lambda.*def at module level"):
        pickle.dumps(build())


def test_a_parameter_range_that_is_not_two_numbers_is_refused_by_name():
    for bad in ((1.0,), (1.0, 2.0, 3.0), ("a", 2.0), (float("nan"), 1.0), 5.0):
        with pytest.raises(ValueError, match=r"^mass: range must be \(low, high\)"):
            ah.Parameter("mass", 1.0, range=bad)


def test_a_family_reads_as_its_name_order_and_parameters():
    """What the API pages and a notebook show (not the functions it holds)."""
    text = repr(ah.FAMILIES["cart_pendulum"])
    assert text == ("PlantFamily('cart_pendulum', order=2, parameters=[length, gravity, "
                    "cart_mass, pole_mass])")
    assert "<function" not in repr(ah.FAMILIES)
