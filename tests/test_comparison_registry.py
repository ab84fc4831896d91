"""The comparison's registries: a plant and a baseline added from outside the package.

The plant is the gallery's mass-spring-damper with its mass varying as
``m(t) = 1.25 + a sin(omega t)`` (inside the bounds' [1, 1.5] kg for a <= 0.25), the
baseline feedback linearisation on the nominal mass with the gain ``scale * K``.  The
runs of the comparison are checked against a simulation of the same loop written here
with scipy alone.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import adaptive_hinf as ah
from adaptive_hinf import comparison

M0 = 1.25                     # the nominal mass (kg), the middle of the bounds' [1, 1.5]
C, K_SPRING, K3 = 2.0, 20.0, 5.0
T = 3.0


def msd_scenario(omega: float, amplitude: float, pole_mass_scale: float) -> ah.scenario.Scenario:
    """Theorem 1 of the gallery's task on a mass ``M0 + amplitude sin(omega t)``."""
    task = ah.gallery.mass_spring_damper_task(T=T)
    blocks = {**task.blocks,
              "plant": ah.mass_spring_damper(mass=ah.sinusoid_law(M0, amplitude, omega))}
    system = ah.closed_loop(**blocks)
    return ah.scenario.Scenario(name="msd", system=system,
                             initial_state=ah.initial_state(system, {"plant": [0.05, 0.0]}),
                             T=task.T, error_components=task.error_components, blocks=blocks,
                             design=task.design)


def msd_mass_check(kw: dict, T: float) -> str:
    a = kw["amplitude"]
    return "" if a <= M0 - 1.0 else f"m(t) leaves [1, 1.5] kg (amplitude {a:g})"


def msd_amplitude(amplitude: float) -> None:
    if not amplitude < M0:
        raise ValueError(f"amplitude must be < {M0} kg (the mass stays positive), "
                         f"got {amplitude!r}")


def scaled_fl(plant, base, gain):
    """Feedback linearisation on the plant's nominal model with the gain ``gain * K``."""
    K = gain * np.asarray(base.design["K"])
    return ah.baselines.feedback_linearizing_controller(plant.nominal(), K), None


@pytest.fixture
def registered():
    plant = comparison.register_plant(comparison.ComparisonPlant(
        "msd", "the mass-spring-damper", "theorem1_msd", msd_scenario, omega=1.0,
        amplitude=0.2,
        disturbances={"periodic": lambda base, seed: base.blocks["disturbance"],
                      "random": lambda base, seed: ah.random_disturbance(0.3, 3.0, seed=seed),
                      "chirp": lambda base, seed: ah.chirp_disturbance(0.5, 0.5, 5.0, T)},
        initial_state={"plant": [0.05, 0.0]}, check_amplitude=msd_amplitude,
        nominal=lambda: ah.mass_spring_damper(mass=M0), design_set=msd_mass_check))
    baseline = comparison.register_baseline(comparison.ComparisonBaseline(
        "scaled_fl", scaled_fl, requires=("nominal",), knob="scale",
        tuned_gains={"msd": 1.0}, tuned_limits={"msd": 50.0}))
    yield plant, baseline
    comparison.unregister_baseline("scaled_fl")
    comparison.unregister_plant("msd")


def independent(amplitude: float, omega: float, scale: float, K: np.ndarray,
                t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The loop of ``scaled_fl`` on the plant, in plain numpy: returns X(t), u(t)."""
    def law(tk, X):
        yr = np.array([0.2 * math.sin(tk), 0.2 * math.cos(tk)])
        yr2 = -0.2 * math.sin(tk)
        E = X - yr
        f0 = -(C * X[1] + K_SPRING * X[0] + K3 * X[0] ** 3) / M0
        return (yr2 - f0 - scale * float(K @ E)) * M0

    def rhs(tk, X):
        m = M0 + amplitude * math.sin(omega * tk)
        u = law(tk, X)
        d = 0.5 * math.sin(3.0 * tk)
        return [X[1], -(C * X[1] + K_SPRING * X[0] + K3 * X[0] ** 3) / m + u / m + d]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.05, 0.0], t_eval=t, rtol=1e-10, atol=1e-12)
    assert sol.success
    u = np.array([law(tk, X) for tk, X in zip(sol.t, sol.y.T, strict=True)])
    return sol.y, u


def test_registered_entries_join_the_views(registered):
    assert comparison.CONTROLLERS["msd"] == ("theorem1_msd", "theorem1_msd_frozen",
                                              "feedback_linearizing", "linear_hinf",
                                              "scaled_fl")
    assert comparison.CONTROLLERS["cart_pendulum"][-1] == "scaled_fl"
    assert "scaled_fl" not in comparison.CONTROLLERS["genesio_tesi"]   # no nominal model
    assert comparison.TUNING_KNOBS["scaled_fl"] == "scale"
    assert comparison.TUNED_GAINS[("msd", "scaled_fl")] == 1.0
    assert comparison.TUNED_LIMITS[("msd", "scaled_fl")] == 50.0
    assert ("cart_pendulum", "scaled_fl") not in comparison.TUNED_GAINS


def test_comparison_scenario_on_registered_entries(registered):
    s = comparison.comparison_scenario("msd", "scaled_fl", amplitude=0.1, omega=2.0)
    assert s.name == "msd_scaled_fl" and s.T == T
    assert s.design["gain"] == 1.0 and s.design["knob"] == "scale"
    assert s.design["u_max"] == 50.0                           # its tuned limit
    np.testing.assert_array_equal(s.blocks["controller"].design["K"], s.design["K"])
    assert s.recipe == ("adaptive_hinf.comparison:comparison_scenario", s.recipe[1])
    again = pickle.loads(pickle.dumps(s))
    np.testing.assert_array_equal(again.initial_state, s.initial_state)
    # the plant's theorem, frozen: the gallery task's controller and alpha_hat' = 0
    fr = comparison.comparison_scenario("msd", "theorem1_msd_frozen")
    assert fr.blocks["controller"] is not None and fr.design["rho"] == 0.5
    assert fr.blocks["adaptation"].dynamics(0.0, [1.0], [3.0])[0] == 0.0
    # the toolbox's own baseline on the new plant, without a tuned gain of its own
    with pytest.raises(ValueError, match="no tuned value"):
        comparison.comparison_scenario("msd", "linear_hinf")
    assert comparison.comparison_scenario("msd", "linear_hinf", gain=0.3).design["gain"] == 0.3
    with pytest.raises(ValueError, match="no tuned value"):
        comparison.comparison_scenario("cart_pendulum", "scaled_fl")
    with pytest.raises(ValueError, match="variation"):
        comparison.comparison_scenario("msd", "scaled_fl", variation="random")
    with pytest.raises(ValueError, match="amplitude"):
        comparison.comparison_scenario("msd", "scaled_fl", amplitude=2.0)
    with pytest.raises(ValueError, match="pole_mass_scale"):
        comparison.comparison_scenario("msd", "scaled_fl", pole_mass_scale=2.0)


def test_compare_on_registered_entries_matches_an_independent_simulation(registered):
    res = comparison.compare("msd", controllers=["theorem1_msd", "feedback_linearizing",
                                                 "scaled_fl"],
                             omega=[2.0], disturbance=["periodic"], amplitude=[0.1, 0.3],
                             T=T, gains={"scaled_fl": 2.0})
    rows = {(r["controller"], r["amplitude"]): r for r in res.rows()}
    assert len(res) == 6 and all(r["success"] for r in rows.values())
    # the bounds' set: the theorem rests on it, feedback linearisation does not
    assert rows[("theorem1_msd", 0.3)]["outside_design_set"]
    assert not rows[("theorem1_msd", 0.1)]["outside_design_set"]
    assert not rows[("scaled_fl", 0.3)]["outside_design_set"]
    assert rows[("scaled_fl", 0.1)]["u_max"] == 50.0
    assert rows[("feedback_linearizing", 0.1)]["u_max"] == math.inf
    K = np.asarray(ah.gallery.mass_spring_damper_task().design["K"])
    t = np.linspace(0.0, T, 2001)
    for scale, name in ((1.0, "feedback_linearizing"), (2.0, "scaled_fl")):
        for a in (0.1, 0.3):
            X, u = independent(a, 2.0, scale, K, t)
            e = X[0] - 0.2 * np.sin(t)
            row = rows[(name, a)]
            assert row["max_abs_u"] == pytest.approx(np.abs(u).max(), rel=1e-4)
            assert row["max_abs_error_last_5s"] == pytest.approx(np.abs(e).max(), rel=1e-3)
            assert row["rms_error"] < row["max_abs_error_last_5s"]
    # the doubled gain tracks better: the independent runs say so too
    assert rows[("scaled_fl", 0.1)]["rms_error"] < rows[("feedback_linearizing", 0.1)]["rms_error"]


def test_unregistered_entries_are_gone(registered):
    comparison.unregister_baseline("scaled_fl")
    assert "scaled_fl" not in comparison.CONTROLLERS["msd"]
    with pytest.raises(ValueError, match="controller"):
        comparison.comparison_scenario("msd", "scaled_fl")
    comparison.register_baseline(registered[1])           # for the fixture's teardown
    assert comparison.CONTROLLERS["msd"][-1] == "scaled_fl"
