"""A plant, a controller with its certificate and a comparison entry added from this
test module (outside the package), run through the gallery, ``certificates.check``,
a sweep and ``compare``: the extension points used as a user would.

The plant is a pendulum whose viscous damping drifts,

    x1' = x2,   x2' = -(g/l) sin x1 - c(t) x2 + u / J + d,

``c(t) = C0 + a sin(omega t)``, known only to lie in ``[C_LOW, C_HIGH]``; g/l and J
are known.  Its bounds are derived from the family's model (``bounds.derive``).  The
controller added is a feedback-linearising PD law on the nominal damping, whose
certificate is the Lyapunov identity of the nominal error dynamics; its value is
checked against the same quantity computed here from the response alone.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
import scipy.linalg

import adaptive_hinf as ah
from adaptive_hinf import certificates, comparison

G_L = 19.62          # g / l (1/s^2)
J = 0.25             # the pendulum's inertia (kg m^2)
C0, C_LOW, C_HIGH = 0.4, 0.2, 0.6
AMPLITUDE = 0.3      # the reference's amplitude (rad)
T = 3.0

FAMILY = ah.PlantFamily(
    "ext_pendulum", 2,
    parameters=(ah.Parameter("damping", C0, "1/s", positive=True, allow_zero=True),
                ah.Parameter("inertia", J, "kg m^2", positive=True)),
    body=f"f = -{G_L!r} * sin(X[0]) - damping * X[1]\ng = 1.0 / inertia",
    state_units=("rad", "rad/s"), input_unit="N m", reference_amplitude=AMPLITUDE,
    description="a pendulum whose damping drifts")

BOX = [(-1.0, 1.0), (-3.0, 3.0)]
DERIVED = ah.bounds.derive(FAMILY, {"damping": (C_LOW, C_HIGH)}, box=BOX)
BOUNDS = DERIVED.bounds

K_PD = np.array([4.0, 4.0])
A_PD = np.array([[0.0, 1.0], [-K_PD[0], -K_PD[1]]])
P_PD = scipy.linalg.solve_continuous_lyapunov(A_PD.T, -np.eye(2))   # A^T P + P A = -I


def ext_pendulum_task(*, damping_amplitude: float = 0.1, damping_frequency: float = 0.5,
                      rho: float = 0.5, gamma: float = 2.0,
                      x0: tuple[float, float] = (0.1, 0.0), T: float = T) -> ah.scenario.Scenario:
    """Theorem 1 on the pendulum tracking ``0.3 sin t`` rad."""
    recipe = (f"{__name__}:ext_pendulum_task", dict(locals()))
    plant = FAMILY.plant(damping=ah.sinusoid_law(C0, damping_amplitude, damping_frequency))
    K = ah.design.hurwitz_gain(2, [-2.0, -3.0])
    A = ah.design.closed_loop_matrix(K)
    _, B = ah.design.companion(2)
    Q, r = 100.0 * np.eye(2), rho * rho
    P = ah.design.solve_riccati_inequality(A, B, Q, rho, r)
    blocks = {"plant": plant, "reference": ah.sinusoid_reference(AMPLITUDE, 1.0, 2),
              "disturbance": ah.sinusoid_disturbance(0.2, 3.0),
              "controller": ah.hinf_controller(BOUNDS, K, P, r=r, delta1=0.05, delta2=0.05),
              "adaptation": ah.adaptation_law(gamma)}
    system = ah.closed_loop(**blocks)
    return ah.scenario.Scenario(
        "ext_pendulum", system, ah.initial_state(system, {"plant": list(x0)}), float(T), (0,),
        blocks, design={"K": K, "P": P, "Q": Q, "rho": rho, "r": r, "gamma": gamma,
                        "bounds": BOUNDS, "theta": plant.theta},
        description="the pendulum, Theorem 1", recipe=recipe)


def ext_design_set(kwargs: dict, T: float, response=None) -> str:
    """Why the damping leaves [C_LOW, C_HIGH], or ''."""
    a = abs(kwargs["damping_amplitude"])
    return "" if C0 - a >= C_LOW and C0 + a <= C_HIGH else f"the damping's amplitude {a:g}"


def pd_block(plant, name="controller"):
    """The feedback-linearising PD law on the nominal damping C0, with a ``kind``."""
    def law(t, x, u, params):
        X = np.asarray(u[:2])
        E = X - np.asarray(u[2:4])
        f0 = -G_L * math.sin(X[0]) - C0 * X[1]
        return [(u[4] - K_PD @ E - f0) * J, float(P_PD[-1] @ E), 0.0]
    block = ct.nlsys(None, law, inputs=["x[0]", "x[1]", "yr[0]", "yr[1]", "yr[2]",
                                        "alpha_hat"],
                     outputs=["u", "s", "phi_s_norm"], name=name)
    block.kind, block.order, block.tracking_controller = "ext_pd", 2, True
    return block


def pd_certificate(run):
    """dV/dt = -1/2 E^T E + s w for V = 1/2 E^T P E, w = the model error and d."""
    s = P_PD[-1] @ run.E
    Vdot = np.einsum("it,ij,jt->t", run.E, P_PD, run.Edot)
    w = run.Edot[1] - (A_PD @ run.E)[1]
    rhs = -0.5 * np.einsum("it,it->t", run.E, run.E) + s * w
    return {"Lyapunov identity": certificates.Certificate.from_sides(
        "Lyapunov identity", "dV/dt = -1/2 E^T E + s w", run.t, Vdot, rhs,
        1e-6 * (1.0 + np.abs(Vdot)))}


def ext_comparison_scenario(omega: float, amplitude: float, pole_mass_scale: float):
    return ext_pendulum_task(damping_amplitude=amplitude, damping_frequency=omega)


@pytest.fixture
def extension():
    """Every registry the test adds to, restored afterwards."""
    ah.register_family(FAMILY)
    ah.gallery.SCENARIOS["ext_pendulum"] = ext_pendulum_task
    certificates.register("ext_pd", pd_certificate, design="the PD design")
    ah.sweep.register_family(f"{__name__}:ext_pendulum_task",
                             {"damping_amplitude": ah.sweep.Uniform(0.0, 0.25),
                              "x0": ah.sweep.Uniform([-0.2, -0.2], [0.2, 0.2])},
                             design_set=ext_design_set)
    comparison.register_plant(comparison.ComparisonPlant(
        "ext_pendulum", "the pendulum", "theorem1_ext", ext_comparison_scenario, omega=0.5,
        amplitude=0.1,
        disturbances={"periodic": lambda base, seed: base.blocks["disturbance"],
                      "random": lambda base, seed: ah.random_disturbance(0.2, 3.0, seed=seed),
                      "chirp": lambda base, seed: ah.chirp_disturbance(0.2, 0.5, 5.0, T)},
        initial_state={"plant": [0.1, 0.0]}, nominal=lambda: FAMILY.plant(damping=C0),
        design_set=lambda kw, T: ext_design_set({"damping_amplitude": kw["amplitude"]}, T)))
    yield
    comparison.unregister_plant("ext_pendulum")
    ah.sweep.unregister_family(f"{__name__}:ext_pendulum_task")
    certificates.unregister("ext_pd")
    del ah.gallery.SCENARIOS["ext_pendulum"]
    ah.unregister_family("ext_pendulum")


def test_the_plant_is_its_equations_and_its_bounds_hold(extension):
    plant = ah.FAMILIES["ext_pendulum"].plant(damping=0.5)
    for X in ([0.3, -1.0], [-0.8, 2.0]):
        assert plant.f(X, 0.0) == pytest.approx(-G_L * math.sin(X[0]) - 0.5 * X[1], rel=1e-14)
        assert plant.g(X, 0.0) == pytest.approx(1.0 / J, rel=1e-14)
    assert ah.bounds.audit(plant, BOUNDS, BOX, alpha=DERIVED.alpha).holds


def test_the_gallery_runs_the_task(extension):
    s = ah.gallery.scenario("ext_pendulum")
    r = s.simulate(T=6.0)
    e = ah.tracking_error(r, [0])[0]
    # tracks 0.3 sin t: |e| over the last 2 s was 0.0118 rad (4 % of the amplitude,
    # measured with ext_pendulum_task().simulate(T=6.0) of this module); the
    # bound leaves a factor 2.5 for the solver and the processor
    late = np.abs(e[r.time > 4.0]).max()
    assert late < 0.03, late
    assert s.metrics(r)["max_abs_u"] < 5.0


def test_certificates_of_the_theorem_and_of_the_added_kind(extension):
    s = ah.gallery.scenario("ext_pendulum")
    report = certificates.check(s, s.simulate())
    assert report.theorem == 1 and report.kind == "hinf"
    assert report.preconditions["(6)"].holds
    # the added kind: the PD law on the same plant, reference and disturbance
    b = s.blocks
    loop = ah.closed_loop(b["plant"], b["reference"], pd_block(b["plant"]),
                          ah.adaptation_law(0.5), disturbance=b["disturbance"])
    r = ah.simulate(loop, np.linspace(0.0, T, 301), ah.initial_state(loop, {"plant": [0.1, 0.0]}))
    pd = certificates.check(loop, r)
    assert pd.kind == "ext_pd" and list(pd) == ["Lyapunov identity"]
    assert pd["Lyapunov identity"].holds
    # independently: E from the states and the reference, E' from the plant's equations
    t = r.time
    X = np.asarray(r.states)[:2]
    yr = np.array([[AMPLITUDE * math.sin(tk), AMPLITUDE * math.cos(tk)] for tk in t]).T
    E = X - yr
    c = C0 + 0.1 * np.sin(0.5 * t)                      # the task's default damping law
    d = 0.2 * np.sin(3.0 * t)
    u = np.asarray(r.outputs)[list(r.output_labels).index("u")]
    x2dot = -G_L * np.sin(X[0]) - c * X[1] + u / J + d
    Edot = np.vstack([X[1] - yr[1], x2dot + AMPLITUDE * np.sin(t)])
    Vdot = np.einsum("it,ij,jt->t", E, P_PD, Edot)
    np.testing.assert_allclose(pd["Lyapunov identity"].lhs, Vdot, rtol=1e-6, atol=1e-9)


def test_a_sweep_of_the_task_gives_the_single_runs(extension):
    base = ext_pendulum_task()
    res = ah.sweep.monte_carlo(base, 3, seed=5, T=2.0, progress=False)
    assert res.parameters == ("damping_amplitude", "x0")
    rows = res.rows()
    for rec, row in zip(res.records, rows, strict=True):
        assert rec["success"], rec["message"]
        kw = {"damping_amplitude": row["damping_amplitude"],
              "x0": (row["x0[0]"], row["x0[1]"])}
        single = ext_pendulum_task(**kw)
        m = single.metrics(single.simulate(T=2.0))
        assert rec["rms_error"] == pytest.approx(m["rms_error"], rel=1e-12)
        assert rec["outside_design_set"] == bool(ext_design_set(kw, 2.0))


def test_compare_runs_the_added_plant(extension):
    res = comparison.compare("ext_pendulum", controllers=["theorem1_ext", "feedback_linearizing"],
                             omega=[0.5], disturbance=["periodic"], amplitude=[0.1], T=T)
    rows = {r["controller"]: r for r in res.rows()}
    assert set(rows) == {"theorem1_ext", "feedback_linearizing"}
    for name, row in rows.items():
        s = comparison.comparison_scenario("ext_pendulum", name, omega=0.5, amplitude=0.1)
        m = s.metrics(s.simulate(T=T))
        assert row["rms_error"] == pytest.approx(m["rms_error"], rel=1e-9), name
