"""The plant library and the gallery's tasks.

* every plant against a right-hand side written here from the cited model
  (not from the toolbox's code), and for the transformed plants (magnetic
  levitation, flexible-joint arm) against the physical model itself;
* every bound audited over its task's operating box, and a deliberately
  wrong one caught;
* every task's tracking claim (max |e| over the last 5 s at most 5% of the
  reference's amplitude on the default horizon) and its certificates;
* the fourth-order flexible-joint arm end to end.
"""

from __future__ import annotations

import math
import pickle

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import adaptive_hinf as ah
from adaptive_hinf import gallery

RNG = np.random.default_rng(12)


def _dyn(plant, X, t, u, d=0.0):
    """The block's own state derivative (its template), at (t, X, [u, d])."""
    return np.asarray(plant.dynamics(t, np.asarray(X, float), np.array([u, d])), float)


def _states(box, k=40):
    box = np.asarray(box, float)
    return box[:, 0] + (box[:, 1] - box[:, 0]) * RNG.random((k, box.shape[0]))


# --- plants against the cited models -------------------------------------------------

def test_mass_spring_damper_is_khalils_cart_with_a_hardening_spring():
    """m(t) x'' + c x' + k x + k3 x^3 = F with c = 2, k = 20, k3 = 5 and
    m(t) = 1 + 0.25 (1 + tanh(t - 10))."""
    plant = ah.mass_spring_damper()
    for X in _states([(-0.5, 0.5), (-1.5, 1.5)]):
        t, F, d = 20 * RNG.random(), RNG.normal(), RNG.normal()
        m = 1.0 + 0.25 * (1.0 + math.tanh(t - 10.0))
        acc = (F - 2.0 * X[1] - 20.0 * X[0] - 5.0 * X[0] ** 3) / m + d
        np.testing.assert_allclose(_dyn(plant, X, t, F, d), [X[1], acc], rtol=1e-12, atol=1e-12)


def test_van_der_pol_is_the_1926_oscillator_with_an_input():
    """x'' - mu(t) (1 - x^2) x' + x = u with mu(t) = 1 + 0.3 sin 0.2t."""
    plant = ah.van_der_pol()
    for X in _states([(-3, 3), (-4, 4)]):
        t, u = 20 * RNG.random(), RNG.normal()
        mu = 1.0 + 0.3 * math.sin(0.2 * t)
        acc = mu * (1.0 - X[0] ** 2) * X[1] - X[0] + u
        np.testing.assert_allclose(_dyn(plant, X, t, u), [X[1], acc], rtol=1e-12, atol=1e-12)


def test_duffing_holmes_is_holmes_oscillator():
    """x'' = x - 0.25 x' - x^3 + 0.3 cos t + u (Holmes 1979; Chang and Yan's values)."""
    plant = ah.duffing_holmes()
    for X in _states([(-2, 2), (-2, 2)]):
        t, u = 20 * RNG.random(), RNG.normal()
        acc = X[0] - 0.25 * X[1] - X[0] ** 3 + 0.3 * math.cos(t) + u
        np.testing.assert_allclose(_dyn(plant, X, t, u), [X[1], acc], rtol=1e-12, atol=1e-12)


def test_duffing_holmes_is_chaotic_without_control():
    """Two starts 1e-8 apart separate more than a thousandfold within 100 s (a
    positive Lyapunov exponent; a stable periodic orbit would keep them together)."""
    plant = ah.duffing_holmes()

    def rhs(t, x):
        return [x[1], plant.f(x, t)]

    a = solve_ivp(rhs, (0, 100), [1.0, 0.0], rtol=1e-10, atol=1e-12, t_eval=[100.0]).y[:, -1]
    b = solve_ivp(rhs, (0, 100), [1.0 + 1e-8, 0.0], rtol=1e-10, atol=1e-12,
                  t_eval=[100.0]).y[:, -1]
    assert np.abs(a - b).max() > 1e-5


def test_chaotic_gyro_is_chens_symmetric_gyro():
    """x'' + 100 (1 - cos x)^2 / sin^3 x - sin x + 0.5 x' + 0.05 x'^3 = 35.5 sin 2t + u,
    evaluated with the printed quotient (away from x = 0, where it is 0/0)."""
    plant = ah.chaotic_gyro()
    for X in _states([(-2.5, -0.1), (-8, 8)]) .tolist() + _states([(0.1, 2.5), (-8, 8)]).tolist():
        t, u = 30 * RNG.random(), RNG.normal()
        x, v = X
        acc = (-100.0 * (1 - math.cos(x)) ** 2 / math.sin(x) ** 3 + math.sin(x) - 0.5 * v
               - 0.05 * v ** 3 + 35.5 * math.sin(2 * t) + u)
        np.testing.assert_allclose(_dyn(plant, X, t, u), [v, acc], rtol=1e-10, atol=1e-10)
    assert _dyn(plant, [0.0, 0.0], 0.0, 0.0)[1] == 0.0          # the 0/0 removed


def test_chaotic_gyro_stops_at_its_singularity():
    with pytest.raises(ah.SimulationError, match="pi"):
        ah.chaotic_gyro().f([math.pi, 0.0], 0.0)


def L0_PROFILE(t):
    return 0.01 * (1.0 - 0.1 * (1.0 - math.exp(-t / 5.0)))


@pytest.mark.parametrize("compensated", [True, False])
def test_magnetic_levitation_is_the_physical_ball(compensated):
    """m y'' = -k y' + m g - L0(t) a i^2 / (2 (a + y)^2) (y the gap, downwards),
    with m = 0.1, k = 0.001, a = 0.05, g = 9.81: the block in the elevation
    x1 = -y with u = i^2 (minus the holding current 2 m g (a + y)^2 / (Lc a))."""
    plant = ah.magnetic_levitation(compensation=0.01 if compensated else None)
    m, k, a, g = 0.1, 0.001, 0.05, 9.81
    for _ in range(40):
        y, yd, i, t = 0.02 + 0.08 * RNG.random(), RNG.normal(0, 0.2), 10 * RNG.random(), \
            20 * RNG.random()
        ydd = (-k * yd + m * g - L0_PROFILE(t) * a * i ** 2 / (2 * (a + y) ** 2)) / m
        u = i ** 2 - (2 * m * g * (a + y) ** 2 / (0.01 * a) if compensated else 0.0)
        X = [-y, -yd]
        np.testing.assert_allclose(_dyn(plant, X, t, u), [-yd, -ydd], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(plant.to_physical(X), [y, yd])
        np.testing.assert_allclose(plant.physical_input(u, X), i, rtol=1e-9)
    with pytest.raises(ValueError, match="no current"):
        plant.physical_input(-1e3, [-0.05, 0.0])


def test_a_wrong_duffing_holmes_cubic_is_caught():
    """cubic = 0.2: at X = (2, 2), |f| = |2 - 0.5 - 8 + 0.3 cos t| >= 6.2 while
    L + alpha ||phi|| = 1.6 + 1.0736 * 3 = 4.8 (with cubic = 0.5 it would be 7.2: the
    box's linear terms hide a cubic understated by half)."""
    s = gallery.scenario("duffing_holmes")
    result = ah.bounds.audit(s.blocks["plant"], ah.duffing_holmes_bounds(cubic=0.2),
                             s.design["box"], T=s.T, theta=s.design["theta"], n_states=150,
                             n_times=31)
    assert not result.checks["Assumption 2"].holds


def _spong(t, q, tau, swing=0.02):
    """Spong's elastic joint, written here: I(t) q1'' + N(t) sin q1 + k (q1 - q2) = 0,
    J q2'' - k (q1 - q2) = tau; payload M(t) = 0.1 + swing sin 0.5t at l = 0.3 m,
    I = 0.01 + M l^2, N = (0.05 + M l) 9.81, k = 1, J = 0.01."""
    M = 0.1 + swing * math.sin(0.5 * t)
    inertia = 0.01 + M * 0.09
    N = (0.05 + M * 0.3) * 9.81
    q1, w1, q2, w2 = q
    return [w1, (-N * math.sin(q1) - (q1 - q2)) / inertia, w2, (tau(t) + (q1 - q2)) / 0.01]


def test_flexible_joint_reproduces_spongs_model_in_both_coordinates():
    """The fourth-order chain (1) in Z = [q1, q1', q1'', q1'''], integrated, maps
    back (to_physical) onto the physical two-mass model integrated directly."""
    plant = ah.flexible_joint()
    def tau(t):
        return 0.05 * math.sin(3.0 * t) + 0.2

    q0 = np.array([0.3, -0.2, 0.1, 0.4])
    T = np.linspace(0.0, 4.0, 81)
    phys = solve_ivp(lambda t, q: _spong(t, q, tau), (0, 4), q0, t_eval=T,
                     rtol=1e-11, atol=1e-12).y
    z0 = plant.from_physical(q0, 0.0)
    chain = solve_ivp(lambda t, z: _dyn(plant, z, t, tau(t)), (0, 4), z0, t_eval=T,
                      rtol=1e-11, atol=1e-12).y
    np.testing.assert_allclose(plant.to_physical(chain, T), phys, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(plant.from_physical(phys, T), chain, rtol=1e-6, atol=1e-6)
    # z3 and z4 are q1'' and q1''' of the physical model
    acc = np.array([_spong(t, phys[:, k], tau)[1] for k, t in enumerate(T)])
    np.testing.assert_allclose(chain[2], acc, rtol=1e-6, atol=1e-7)


def test_flexible_joint_theta_is_the_regression_of_f():
    """f(Z, t) = phi(Z)^T theta(t), phi = [sin z1, cos z1 z2, sin z1 z2^2, cos z1 z3, z3, z4]."""
    plant, theta = ah.flexible_joint(), ah.flexible_joint_theta()
    for Z in _states([(-1, 1), (-1.5, 1.5), (-6, 6), (-25, 25)]):
        t = 20 * RNG.random()
        s, c = math.sin(Z[0]), math.cos(Z[0])
        phi = np.array([s, c * Z[1], s * Z[1] ** 2, c * Z[2], Z[2], Z[3]])
        assert plant.f(Z, t) == pytest.approx(phi @ theta(t), rel=1e-12, abs=1e-9)


def test_every_plant_block_fuses():
    """The plants are template blocks: simulate fuses every gallery loop (no
    python-control fallback warning) and gives python-control's trajectory."""
    import warnings

    for name in gallery.SCENARIOS:
        s = gallery.scenario(name)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            r = s.simulate(T=0.5, integrator="solve_ivp")   # python-control's, to the bit
        ref = ct.input_output_response(
            s.system, r.time, 0, s.initial_state, solve_ivp_method="LSODA",
            solve_ivp_kwargs={"rtol": 1e-6, "atol": 1e-9})
        np.testing.assert_array_equal(r.states, ref.states, err_msg=name)


# --- bounds ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def runs():
    """Every gallery task at its defaults, simulated once."""
    out = {}
    for name in gallery.SCENARIOS:
        s = gallery.scenario(name)
        out[name] = (s, s.simulate())
    return out


@pytest.mark.parametrize("name", list(gallery.SCENARIOS))
def test_bounds_hold_over_the_task_box_and_along_its_run(name, runs):
    s, r = runs[name]
    plant, n = s.blocks["plant"], s.blocks["plant"].order
    X = np.asarray(r.states)[:n]
    box = np.asarray(s.design["box"])
    assert np.all((X >= box[:, :1]) & (X <= box[:, 1:])), "the run leaves the audited box"
    result = ah.bounds.audit(plant, s.design["bounds"], s.design["box"], T=s.T,
                             theta=s.design["theta"], n_states=150, n_times=31,
                             states=X[:, ::50].T)
    assert result.holds, str(result)


WRONG = {
    # b(X) too large: the load makes g = 1/1.5 < 1/1.2
    "mass_spring_damper": (lambda: ah.mass_spring_damper_bounds(m_max=1.2),
                           "Assumption 1: g >= b"),
    # L(X) with the wrong natural frequency
    "van_der_pol": (lambda: ah.van_der_pol_bounds(omega=0.5), "Assumption 2"),
    # the coil's warming forgotten: L0 falls below 0.0095 H
    "magnetic_levitation": (lambda: ah.magnetic_levitation_bounds(inductance_min=0.0095),
                            "Assumption 1: g >= b"),
    # the heaviest payload understated
    "flexible_joint": (lambda: ah.flexible_joint_bounds(payload_max=0.11),
                       "Assumption 1: g >= b"),
    # the forcing forgotten
    "chaotic_gyro": (lambda: ah.chaotic_gyro_bounds(forcing_max=0.0), "Assumption 2"),
}


@pytest.mark.parametrize("name", list(WRONG))
def test_a_wrong_bound_is_caught(name, runs):
    s, _ = runs[name]
    make, check = WRONG[name]
    result = ah.bounds.audit(s.blocks["plant"], make(), s.design["box"], T=s.T,
                             theta=s.design["theta"], n_states=150, n_times=31)
    assert not result.holds
    assert not result.checks[check].holds, str(result)


def test_a_wrong_duffing_holmes_bound_is_caught(runs):
    """Bounds without the cubic: |f| exceeds L + alpha ||phi|| at the box's edge."""
    s, _ = runs["duffing_holmes"]
    no_cubic = ah.UncertaintyBounds(L=lambda X: 0.0,
                                    phi=lambda X: np.array([-X[0], -X[1], 1.0]),
                                    b=lambda X: 1.0, n_params=3)
    result = ah.bounds.audit(s.blocks["plant"], no_cubic, s.design["box"], T=s.T,
                             theta=s.design["theta"], n_states=150, n_times=31)
    assert not result.holds
    assert not result.checks["Assumption 2"].holds


def test_maglev_b_is_largest_at_the_coil_face_and_shrinks_away_from_it():
    bd = ah.magnetic_levitation_bounds()
    # L0_min a / (2 m a^2) = 0.009 / (2 * 0.1 * 0.05) at the face
    assert bd.b([0.0, 0.0]) == pytest.approx(0.9)
    with pytest.raises(ah.SimulationError, match="coil face"):
        ah.magnetic_levitation().f([0.0, 0.0], 0.0)
    # (a - x_high)^2 / (a - x_low)^2 = (0.08 / 0.13)^2 between gaps 30 and 80 mm
    assert bd.b([-0.08, 0.0]) / bd.b([-0.03, 0.0]) == pytest.approx((0.08 / 0.13) ** 2)


# --- the tasks: tracking claims and certificates ----------------------------------------

@pytest.mark.parametrize("name", list(gallery.SCENARIOS))
def test_task_tracks_within_five_percent(name, runs):
    s, r = runs[name]
    m = s.metrics(r)
    amp = s.design["amplitude"]
    assert m["max_abs_error_last_5s"] <= 0.05 * amp, (name, m["max_abs_error_last_5s"], amp)
    assert np.isfinite(m["max_abs_u"])
    if name == "chaotic_gyro":      # the amplitude is the drive's largest state, late
        t = np.asarray(r.time)
        drive = np.asarray(r.states)[2:4][:, t >= s.T - 10]
        assert np.abs(drive).max() == pytest.approx(amp, rel=0.05)
    else:
        yr = np.asarray(r.outputs)[list(r.output_labels).index("yr[0]")]
        half_range = 0.5 * (yr.max() - yr.min())
        assert half_range == pytest.approx(amp, rel=1e-3)


@pytest.mark.parametrize("name", list(gallery.SCENARIOS))
def test_task_certificates_hold(name, runs):
    s, r = runs[name]
    report = ah.certificates.check(s, r)
    assert report.theorem == (2 if name == "chaotic_gyro" else 1)
    for c in report.preconditions.values():
        assert c.holds, (name, str(c))
    for label, c in report.items():
        if label.endswith("corrected"):
            assert c.holds, (name, str(c))
    # alpha comes from the task's theta(t), not from the trajectory
    assert report.alpha_source.startswith("max ||")


def test_maglev_current_exists_along_its_run(runs):
    """The controller's u is a correction about the holding current: i^2 >= 0 throughout."""
    s, r = runs["magnetic_levitation"]
    plant = s.blocks["plant"]
    u = np.asarray(r.outputs)[list(r.output_labels).index("u")]
    X = np.asarray(r.states)[:2]
    i = plant.physical_input(u, X)
    assert np.all(np.isfinite(i)) and i.min() > 5.0          # amperes


def test_design_is_the_design_module_and_6_holds(runs):
    from adaptive_hinf import design

    for name, (s, _) in runs.items():
        n = s.blocks["plant"].order
        K = design.hurwitz_gain(n, s.design["poles"])
        np.testing.assert_allclose(s.design["K"], K)
        A = design.closed_loop_matrix(K)
        if name == "chaotic_gyro":
            np.testing.assert_allclose(A.T @ s.design["P"] + s.design["P"] @ A, -np.eye(n),
                                       atol=1e-9)
        else:
            _, B = design.companion(n)
            assert design.check_riccati_inequality(s.design["P"], A, B, s.design["Q"],
                                                   s.design["rho"], s.design["r"]).holds


def test_recipe_rebuilds_the_task_in_another_process_shape():
    s = gallery.scenario("duffing_holmes", rho=0.3, delta1=0.2)
    factory, kwargs = s.recipe
    assert factory == "adaptive_hinf.gallery:duffing_holmes_task"
    kwargs2 = pickle.loads(pickle.dumps(kwargs))
    s2 = s.rebuild()
    assert s2.design["r"] == pytest.approx(0.09) and kwargs2["smoothing"].delta1 == 0.2
    np.testing.assert_array_equal(s2.simulate(T=1.0).states, s.simulate(T=1.0).states)
    s3 = s.rebuild(poles=[-1 + 1j, -1 - 1j], r=0.05)
    np.testing.assert_allclose(s3.design["K"], [2.0, 2.0])
    assert s3.design["r"] == 0.05
    for name in gallery.SCENARIOS:
        pickle.dumps(gallery.scenario(name).recipe)


# --- n = 4 end to end ------------------------------------------------------------------

def test_flexible_joint_end_to_end(runs):
    """Design (n = 4) -> loop -> simulate -> certificates; the physical link angle
    tracks 0.5 sin t and the motor angle follows through the spring."""
    s, r = runs["flexible_joint"]
    assert s.blocks["plant"].order == 4 and s.design["K"].shape == (4,)
    assert s.system.nstates == 5
    t = np.asarray(r.time)
    q = s.blocks["plant"].to_physical(np.asarray(r.states)[:4], t)
    np.testing.assert_allclose(q[:, 0], s.design["x0_physical"], atol=1e-12)
    late = t >= s.T - 5
    assert np.abs(q[0, late] - 0.5 * np.sin(t[late])).max() < 0.025
    # the motor leads the link by the spring's deflection, which carries the gravity torque
    deflection = q[2] - q[0]
    assert np.abs(deflection[late]).max() > 0.1
    report = ah.certificates.check(s, r)
    assert report["(16) corrected"].holds and report["(11) corrected"].holds


# --- the gallery table of docs/gallery_plants.md: tests/test_readme.py (tests/readme_tables.py)

def test_reproduce_gallery_writes_every_task_beside_the_paper(tmp_path, capsys):
    """``python -m adaptive_hinf reproduce --gallery``: the gallery's tasks into
    metrics.json's 'gallery' entry, the paper's scenarios still under 'scenarios'."""
    import json

    from adaptive_hinf.__main__ import main

    assert main(["reproduce", "--out", str(tmp_path), "--no-plots", "--gallery",
                 "--scenario", "cart_pendulum_case2_rho1"]) == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert list(metrics["scenarios"]) == ["cart_pendulum_case2_rho1"]
    assert list(metrics["gallery"]) == list(gallery.SCENARIOS)
    for name, m in metrics["gallery"].items():
        assert m["tracks"] and m["corrected_certificates_hold"], name
        assert m["error_over_amplitude"] <= 0.05
    assert "Plant gallery" in capsys.readouterr().out
