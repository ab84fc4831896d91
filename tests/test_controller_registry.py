"""The registries of controller kinds: a certificate registered from outside the
package (:func:`adaptive_hinf.certificates.register`) and a law of the form (7)
registered from outside (:func:`adaptive_hinf.controllers.register_law`).

The outside kind is a feedback-linearising PD law on the gallery's
mass-spring-damper, ``u = (yr'' - f(X, t) - K^T E) / g(X, t)`` with the plant's
own f and g, so that ``E' = A E + B d`` exactly, ``A = Lambda - B K^T``.  Its
certificate, ``dV/dt = -1/2 E^T E + s d`` for ``V = 1/2 E^T P E``,
``A^T P + P A = -I``, ``s = B^T P E``, is checked against the same quantities
computed here from the response alone (E from the states and the reference
block's output, E' from ``A E + B d``, not from the loop's right-hand side).
"""

from __future__ import annotations

import types

import control as ct
import numpy as np
import pytest
import scipy.linalg

import adaptive_hinf as ah
from adaptive_hinf import certificates, controllers

K_PD = np.array([4.0, 4.0])
A_PD = np.array([[0.0, 1.0], [-K_PD[0], -K_PD[1]]])
P_PD = scipy.linalg.solve_continuous_lyapunov(A_PD.T, -np.eye(2))   # A^T P + P A = -I


@pytest.fixture(autouse=True)
def registries():
    """Both registries restored after each test, whatever it registered or removed."""
    kinds = certificates.registered()
    laws = controllers.tracking_laws()
    yield
    for kind in certificates.registered():
        certificates.unregister(kind)
    for kind, e in kinds.items():
        certificates.register(kind, e.certificate, options=e.options, requires=e.requires,
                              design=e.design, absorbs=e.absorbs)
    for kind in controllers.tracking_laws():
        controllers.unregister_law(kind)
    for law in laws.values():
        controllers.register_law(law)
    assert list(certificates.registered()) == list(kinds)
    assert list(controllers.tracking_laws()) == list(laws)


def pd_block(plant, kind="exact_pd", name="controller"):
    """The PD law as a plain nlsys with the controllers' signals and a ``kind``."""
    def law(t, x, u, params):
        X = np.asarray(u[:2])
        E = X - np.asarray(u[2:4])
        v = u[4] - K_PD @ E
        s = float(P_PD[-1] @ E)
        return [(v - float(plant.f(X, t))) / float(plant.g(X, t)), s, 0.0]
    block = ct.nlsys(None, law, inputs=["x[0]", "x[1]", "yr[0]", "yr[1]", "yr[2]",
                                        "alpha_hat"],
                     outputs=["u", "s", "phi_s_norm"], name=name)
    block.kind, block.order, block.tracking_controller = kind, 2, True
    return block


def pd_certificate(run, *, rho):
    """The certificate of the PD kind, from the run's own E and dE/dt."""
    s = P_PD[-1] @ run.E
    Vdot = np.einsum("it,ij,jt->t", run.E, P_PD, run.Edot)
    eTe = np.einsum("it,it->t", run.E, run.E)
    report = certificates.CertificateReport({
        "dissipation": certificates.Certificate.from_sides(
            "dissipation", "dV/dt <= -1/2 E^T E + s d", run.t, Vdot,
            -0.5 * eTe + s * run.d, 1e-6 * (1.0 + np.abs(Vdot)))})
    report.signals = {"Vdot": Vdot, "s": s}
    report.alpha, report.alpha_source = float("nan"), "none"
    report.preconditions = {"rho unused": certificates.Certificate.from_sides(
        "rho unused", "rho is None", run.t[:1], [0.0 if rho is None else 1.0], [0.0])}
    return report


@pytest.fixture(scope="module")
def pd_run():
    s = ah.gallery.scenario("mass_spring_damper")
    b = s.blocks
    loop = ah.closed_loop(b["plant"], b["reference"], pd_block(b["plant"]),
                          ah.adaptation_law(0.5), disturbance=b["disturbance"])
    r = ah.simulate(loop, np.linspace(0.0, 4.0, 401),
                    ah.initial_state(loop, {"plant": [0.05, 0.0]}))
    return loop, r


def test_a_kind_registered_outside_gets_its_certificate(pd_run):
    loop, r = pd_run
    certificates.register("exact_pd", pd_certificate, options=("rho",), design="the PD design")
    report = certificates.check(loop, r)
    assert report.kind == "exact_pd" and report.theorem is None
    assert list(report) == ["dissipation"] and report["dissipation"].holds
    assert list(report.preconditions) == ["rho unused"]
    assert report.preconditions["rho unused"].holds
    assert certificates.check(loop, r, rho=2.0).preconditions["rho unused"].holds is False

    # independently: E from the states and the reference block, E' = A E + B d
    labels = list(r.output_labels)
    X = np.asarray(r.states)[:2]
    ref = loop.syslist[[blk.name for blk in loop.syslist].index("reference")]
    yr = np.array([np.asarray(ref.output(tk, [], []), float)[:3] for tk in r.time]).T
    d = np.asarray(r.outputs)[labels.index("d")]
    E = X - yr[:2]
    Edot = A_PD @ E + np.outer([0.0, 1.0], d)
    Vdot = np.einsum("it,ij,jt->t", E, P_PD, Edot)
    rhs = -0.5 * np.sum(E * E, axis=0) + (P_PD[-1] @ E) * d
    c = report["dissipation"]
    np.testing.assert_allclose(c.lhs, Vdot, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(c.rhs, rhs, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(report.signals["E"], E, rtol=1e-9, atol=1e-12)
    assert np.all(np.abs(c.margin) <= 1e-6 * (1.0 + np.abs(Vdot)))    # an identity
    # the loop's hypotheses added by check: state feedback, ideal actuator, d
    assert [h for h in report.hypotheses] == ["state feedback", "ideal actuator",
                                              "disturbance d"]
    assert report.outside == "" and report.samples == r.time.size


def test_the_certificate_can_fail(pd_run):
    loop, r = pd_run

    def too_strong(run):
        Vdot = np.einsum("it,ij,jt->t", run.E, P_PD, run.Edot)
        return {"decay": certificates.Certificate.from_sides(
            "decay", "dV/dt <= -E^T E", run.t, Vdot, -np.sum(run.E ** 2, axis=0))}
    certificates.register("exact_pd", too_strong)
    report = certificates.check(loop, r)
    assert not report["decay"].holds and report["decay"].worst_margin < 0


def test_a_scenario_like_object_is_read_too(pd_run):
    loop, r = pd_run
    certificates.register("exact_pd", pd_certificate, options=("rho",))
    blocks = {b.name: b for b in loop.syslist}
    scen = types.SimpleNamespace(system=loop, blocks=blocks, design={}, name="pd loop")
    report = certificates.check(scen, r)
    assert report["dissipation"].holds and report.kind == "exact_pd"


def test_an_unknown_kind_is_named_with_the_registered_ones(pd_run):
    loop, r = pd_run
    with pytest.raises(ValueError, match=r"kind 'exact_pd' of the controller 'controller' "
                                         r"\(registered: 'hinf', 'adaptive', .*'linear_hinf'\)"):
        certificates.check(loop, r)


def test_unregistering_removes_the_certificate(pd_run):
    loop, r = pd_run
    entry = certificates.register("exact_pd", pd_certificate, options=("rho",))
    assert certificates.registered()["exact_pd"] is entry
    assert certificates.unregister("exact_pd") is entry
    assert "exact_pd" not in certificates.registered()
    with pytest.raises(ValueError, match="'exact_pd'"):
        certificates.check(loop, r)
    with pytest.raises(ValueError, match="no certificate is registered for the kind 'exact_pd'"):
        certificates.unregister("exact_pd")


def test_a_theorem_kind_can_be_unregistered_and_is_restored():
    s = ah.paper.scenario("genesio_tesi")
    r = s.simulate(T=0.5)
    assert s.blocks["controller"].kind == "adaptive"
    assert certificates.check(s, r).kind == "adaptive"
    certificates.unregister("adaptive")
    with pytest.raises(ValueError, match="'adaptive'"):
        certificates.check(s, r)


def test_register_refuses_bad_entries_and_duplicates(pd_run):
    with pytest.raises(ValueError, match="registered already"):
        certificates.register("hinf", pd_certificate)
    with pytest.raises(ValueError, match="not options of check"):
        certificates.register("exact_pd", pd_certificate, options=("gamma",))
    with pytest.raises(ValueError, match="callable|function"):
        certificates.register("exact_pd", "not a function")
    with pytest.raises(ValueError, match="non-empty string"):
        certificates.register("", pd_certificate)


def test_options_the_kind_does_not_take_are_refused(pd_run):
    loop, r = pd_run
    certificates.register("exact_pd", pd_certificate, options=("rho",))
    with pytest.raises(ValueError, match=r"alpha: .*'exact_pd'.*\(its options: rho\)"):
        certificates.check(loop, r, alpha=1.0)


def test_required_blocks_and_return_values_are_checked(pd_run):
    loop, r = pd_run
    certificates.register("exact_pd", lambda run: {"x": 1.0}, requires=("observer",))
    with pytest.raises(ValueError, match="no observer block found"):
        certificates.check(loop, r)
    certificates.register("exact_pd", lambda run: {"x": 1.0}, replace=True)
    with pytest.raises(ValueError, match=r"\['x'\] not as Certificate"):
        certificates.check(loop, r)


def test_a_controller_without_kind_is_refused(pd_run):
    loop, r = pd_run
    ctrl = next(b for b in loop.syslist if b.name == "controller")
    plant = next(b for b in loop.syslist if b.name == "plant")
    scen = types.SimpleNamespace(system=loop, blocks={"plant": plant, "controller": ctrl},
                                 design={}, name="x")
    kind = ctrl.kind
    try:
        del ctrl.kind
        with pytest.raises(ValueError, match="carries no kind"):
            certificates.check(scen, r)
    finally:
        ctrl.kind = kind


# --- the registry of laws ------------------------------------------------------------

P_T1 = [[20.0, 2.0], [2.0, 6.0]]


def _gain(values):
    return {"k_kr": float(values["kr"])}


def expected_u(ctrl, t, u, *, kr=0.0, r=None):
    """(7) written out here for a law with ``u_r = kr s`` (or ``s/(2r)``)."""
    bounds, K, P = ctrl.bounds, ctrl.K, ctrl.P
    n = ctrl.order
    X, yr, a = np.asarray(u[:n]), np.asarray(u[n:2 * n + 1]), u[2 * n + 1]
    E = X - yr[:n]
    L, phi2, b = bounds.evaluate(X)
    s = float(P[-1] @ E)
    M = L - yr[n] + K @ E
    e1, e2 = ctrl.smoothing(t)
    um = M * M * s / (abs(M * s) + e1)
    ua = a * a * phi2 * s / (np.sqrt(phi2) * abs(s) * a + e2)
    ur = kr * s if r is None else s / (2 * r)
    return -(um + ua + ur) / b


def test_a_law_registered_outside_builds_a_block():
    law = controllers.register_law(controllers.TrackingLaw(
        "proportional_robust", parameters=("kr",), robust_term="_s * k_kr",
        constants=_gain))
    bounds = ah.cart_pendulum_bounds()
    P = [[20.0, 2.0], [2.0, 6.0]]
    ctrl = ah.TrackingController("proportional_robust", bounds, [2, 2], P, None,
                                 (0.5, 0.1, 0.5, 0.1), 1e-3, name="controller",
                                 parameters={"kr": 3.0})
    assert ctrl.kind == "proportional_robust" and ctrl.law is law and ctrl.theorem is None
    assert ctrl.params["controller.kr"] == 3.0
    u = [0.1, -0.2, 0.05, 0.3, -0.4, 0.7]
    for t in (0.0, 2.0):
        got = ctrl.output(t, [], u)[0]
        assert got == pytest.approx(expected_u(ctrl, t, u, kr=3.0), rel=1e-12)
    # the same law with kr = 1/(2r) is Theorem 1's
    hinf = ah.hinf_controller(bounds, [2, 2], P, r=0.25)
    same = ah.TrackingController(law, bounds, [2, 2], P, None, (0.5, 0.1, 0.5, 0.1), 1e-3,
                                 name="controller", parameters={"kr": 2.0})
    assert same.output(1.0, [], u)[0] == pytest.approx(hinf.output(1.0, [], u)[0],
                                                        rel=1e-14)
    assert hinf.output(1.0, [], u)[0] == pytest.approx(expected_u(hinf, 1.0, u, r=0.25),
                                                       rel=1e-12)
    # in a loop, its blocks have no certificate until one is registered for the kind
    sc = ah.paper.cart_pendulum_scenario(case=1, rho=0.3)
    loop = ah.closed_loop(**dict(sc.blocks, controller=ctrl))
    r = ah.simulate(loop, np.linspace(0.0, 0.2, 21),
                    ah.initial_state(loop, {"plant": [0.05, 0.0]}))
    with pytest.raises(ValueError, match="kind 'proportional_robust'"):
        certificates.check(loop, r)


def test_law_registry_errors():
    with pytest.raises(ValueError, match=r"no law of kind 'nope' is registered "
                                         r"\(registered: 'hinf', 'adaptive'\)"):
        ah.TrackingController("nope", ah.cart_pendulum_bounds(), [2, 2], P_T1, None,
                              (0.5, 0.1, 0.5, 0.1), 1e-3, name="controller")
    with pytest.raises(ValueError, match="theorem must be 1 or 2"):
        ah.TrackingController(3, ah.cart_pendulum_bounds(), [2, 2], P_T1, None,
                              (0.5, 0.1, 0.5, 0.1), 1e-3, name="controller")
    controllers.register_law(controllers.TrackingLaw("pr", parameters=("kr",),
                                                     robust_term="_s * k_kr",
                                                     constants=_gain))
    with pytest.raises(ValueError, match="the law 'pr' needs kr"):
        ah.TrackingController("pr", ah.cart_pendulum_bounds(), [2, 2], P_T1, None,
                              (0.5, 0.1, 0.5, 0.1), 1e-3, name="controller")
    with pytest.raises(ValueError, match=r"\['kq'\] are not parameters"):
        ah.TrackingController("pr", ah.cart_pendulum_bounds(), [2, 2], P_T1, None,
                              (0.5, 0.1, 0.5, 0.1), 1e-3, name="controller",
                              parameters={"kr": 1.0, "kq": 1.0})
    with pytest.raises(ValueError, match="registered already"):
        controllers.register_law(controllers.TrackingLaw("hinf"))
    with pytest.raises(ValueError, match="must be a name"):
        controllers.register_law(controllers.TrackingLaw("not a name"))
    assert controllers.unregister_law("pr").kind == "pr"
    with pytest.raises(ValueError, match="no law of kind 'pr'"):
        controllers.unregister_law("pr")


def test_the_theorems_blocks_carry_their_kind():
    b = ah.cart_pendulum_bounds()
    t1 = ah.hinf_controller(b, [2, 2], [[20, 2], [2, 6]], r=0.09)
    assert (t1.kind, t1.theorem, t1.tracking_controller) == ("hinf", 1, True)
    assert certificates.registered()["hinf"].design == "Theorem 1"
    s = ah.paper.scenario("genesio_tesi")
    assert (s.blocks["controller"].kind, s.blocks["controller"].theorem) == ("adaptive", 2)
