"""The smoothing record and the recipe recorded from a factory's call."""

import dataclasses
import inspect
import pickle

import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf.scenario import scenario_factory


def test_smoothing_record_gives_the_same_block_as_the_keywords():
    b = ah.cart_pendulum_bounds()
    kw = {"delta1": 0.3, "sigma1": 0.2, "delta2": 0.7, "sigma2": 0.0,
          "smoothing_floor": 0.01}
    by_keywords = ah.hinf_controller(b, [2, 2], [[20, 2], [2, 6]], r=0.09, **kw)
    by_record = ah.hinf_controller(b, [2, 2], [[20, 2], [2, 6]], r=0.09,
                                   smoothing=ah.Smoothing(**kw))
    assert by_record.params == by_keywords.params
    # the values the block's parameters hold are the ones given (written in here)
    assert by_record.params["controller.delta2"] == 0.7
    assert by_record.params["controller.smoothing_floor"] == 0.01


def test_strict_sets_the_floor_to_zero_and_keeps_the_value_given():
    sm = ah.Smoothing(smoothing_floor=0.05, strict=True)
    assert sm.floor == 0.0 and sm.smoothing_floor == 0.05
    P = ah.design.solve_lyapunov(ah.design.closed_loop_matrix([2, 2, 2]), np.eye(3))
    ctrl = ah.adaptive_controller(ah.genesio_tesi_bounds(), [2, 2, 2], P, smoothing=sm)
    assert ctrl.params["controller.smoothing_floor"] == 0.0


def test_smoothing_values_are_plain_floats_and_it_pickles():
    sm = ah.Smoothing(delta1=np.float64(2.0), sigma1=1, strict=np.bool_(False))
    assert type(sm.delta1) is float and type(sm.sigma1) is float and sm.strict is False
    assert pickle.loads(pickle.dumps(sm)) == sm


@pytest.mark.parametrize("build", [
    lambda: ah.paper.cart_pendulum_scenario(case=2, rho=0.3, delta1=0.4),
    lambda: ah.paper.genesio_tesi_scenario(sigma2=0.3),
    lambda: ah.gallery.scenario("van_der_pol", delta2=0.4, strict=True),
    lambda: ah.gallery.scenario("chaotic_gyro", sigma1=0.5),
])
def test_scenarios_hold_the_smoothing_they_were_given(build):
    s = build()
    sm = s.recipe[1]["smoothing"]              # the record the call built
    assert s.design["smoothing"] == sm and isinstance(sm, ah.Smoothing)
    assert s.design["delta"] == (sm.delta1, sm.delta2)
    ctrl = s.blocks["controller"]
    assert ctrl.params["controller.delta1"] == sm.delta1
    assert ctrl.params["controller.sigma2"] == sm.sigma2
    assert ctrl.params["controller.smoothing_floor"] == (0.0 if sm.strict
                                                         else sm.smoothing_floor)


def test_a_field_given_by_name_changes_only_that_field():
    s = ah.paper.cart_pendulum_scenario(case=2, rho=0.3, delta1=0.4)
    assert s.recipe[1]["smoothing"] == ah.Smoothing(delta1=0.4)     # the paper's others
    g = ah.gallery.scenario("van_der_pol", delta2=0.4, strict=True, rho=0.3)
    default = inspect.signature(ah.gallery.van_der_pol_task).parameters
    assert g.recipe[1]["smoothing"] == dataclasses.replace(
        default["smoothing"].default, delta2=0.4, strict=True)
    assert g.recipe[1]["design"] == dataclasses.replace(default["design"].default, rho=0.3)
    # dotted names, and a field changing the record given rather than the default
    h = g.rebuild(**{"smoothing.delta1": 0.7}, sigma1=0.0)
    assert h.recipe[1]["smoothing"] == dataclasses.replace(
        g.recipe[1]["smoothing"], delta1=0.7, sigma1=0.0)
    assert h.design["r"] == pytest.approx(0.09)


def test_records_refuse_bad_fields_naming_them():
    with pytest.raises(ValueError, match="delta1"):
        ah.gallery.scenario("duffing_holmes", delta1=-1.0)
    with pytest.raises(ValueError, match="rho"):
        ah.gallery.scenario("duffing_holmes", **{"design.rho": 0.0})
    with pytest.raises(ValueError, match="smoothing must be a Smoothing"):
        ah.paper.cart_pendulum_scenario(smoothing=0.5)
    with pytest.raises(TypeError):
        ah.paper.cart_pendulum_scenario(no_such_keyword=1.0)
    with pytest.raises(TypeError, match="smoothing: Smoothing has no field 'delta9'"):
        ah.paper.cart_pendulum_scenario(smoothing={"delta9": 1.0})
    # a dict of some fields: the others from the default
    s = ah.paper.genesio_tesi_scenario(smoothing={"sigma1": 0.3})
    assert s.recipe[1]["smoothing"] == ah.Smoothing(delta1=2.0, sigma1=0.3, delta2=2.0)


@pytest.mark.parametrize("factory, changed", [
    (ah.paper.cart_pendulum_scenario, {"rho": 0.3, "initial_state": np.array([0.1, 0.0])}),
    (ah.paper.genesio_tesi_scenario, {"W": 2 * np.eye(3), "gamma": np.float64(0.3)}),
    (ah.gallery.flexible_joint_task, {"x0": np.array([0.2, 0.0, 0.2, 0.0])}),
    (ah.comparison.comparison_scenario, {"plant": "genesio_tesi", "controller": "theorem2"}),
])
def test_recipe_is_the_call_with_its_defaults(factory, changed):
    s = factory(**changed)
    name, kwargs = s.recipe
    assert name == f"{factory.__module__}:{factory.__name__}"
    params = inspect.signature(factory).parameters
    assert list(kwargs) == list(params)           # every argument, in order
    for key, p in params.items():
        want = changed.get(key, p.default)
        want = want.tolist() if isinstance(want, np.ndarray) else want
        assert kwargs[key] == want and not isinstance(kwargs[key], (np.ndarray, np.generic))
    again = s.rebuild()
    assert again.recipe == s.recipe
    np.testing.assert_array_equal(again.initial_state, s.initial_state)
    assert pickle.loads(pickle.dumps(s.recipe)) == s.recipe


def _own_factory(gain=1.0, *, T=5.0):
    return ah.gallery.scenario("mass_spring_damper", gamma=gain, T=T)


def test_a_factory_of_ones_own_records_its_recipe():
    own = scenario_factory(_own_factory)
    s = own(2.0)
    assert s.recipe == (f"{__name__}:_own_factory", {"gain": 2.0, "T": 5.0})
    assert own.__name__ == "_own_factory" and own.__doc__ == _own_factory.__doc__
    with pytest.raises(TypeError, match="gamma"):
        own(gamma=1.0)
