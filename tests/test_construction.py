"""Mistakes refused when a block is built, with a message naming the quantity.

``hinf_controller`` refuses a P for which (6) cannot hold (for any rho and
Q > 0, or for the rho and Q given); both controllers refuse a K and a P of
different orders blaming both, and bounds that fail at a test state other than
by a domain error, or whose phi does not have ``n_params`` entries;
``closed_loop`` blames the block whose order differs from the controller's.
Each refusal is matched on the words that name the quantity; next to it, the
correct design that still builds, and ``check=False`` / ``validate=False``
that build a P failing (6) on purpose.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf import design

K2 = [2.0, 2.0]                                   # Sect. 4.1: A = [[0, 1], [-2, -2]]
CART_P = np.array([[20.0, 2.0], [2.0, 6.0]])      # the P printed in Sect. 4.1
Q2 = 2.0 * np.eye(2)
A2 = np.array([[0.0, 1.0], [-2.0, -2.0]])
B2 = np.array([[0.0], [1.0]])


def _bounds(L=lambda X: X[0] ** 2, phi=lambda X: np.array([X[1]]), b=lambda X: 1.0,
            n_params=1, **kw):
    return ah.UncertaintyBounds(L=L, phi=phi, b=b, n_params=n_params, **kw)


def _largest_eig_of_S(P, r):
    """The largest eigenvalue of S(P) = A^T P + P A - P B B^T P / r, written out."""
    S = A2.T @ P + P @ A2 - P @ B2 @ B2.T @ P / r
    return float(np.linalg.eigvalsh(S).max())


# --- (6): refused when it cannot hold -------------------------------------------------

def test_a_P_for_which_6_cannot_hold_for_any_rho_and_Q_is_refused():
    """P = I, r = 0.09: S = [[0, -1], [-1, -c]] with c = 4 + 1/r has the eigenvalue
    (sqrt(c^2 + 4) - c)/2 > 0, so (6) fails for every rho and Q > 0."""
    c = 4.0 + 1.0 / 0.09
    lam = (math.sqrt(c * c + 4.0) - c) / 2.0
    assert _largest_eig_of_S(np.eye(2), 0.09) == pytest.approx(lam, rel=1e-12)
    with pytest.raises(ValueError, match=r"P fails \(6\) for every rho and Q > 0 with "
                       r"r = 0\.09") as exc:
        ah.hinf_controller(ah.cart_pendulum_bounds(), K2, np.eye(2), r=0.09)
    msg = str(exc.value)
    assert f"{lam:.6g} >= 0" in msg and "A^T P + P A - P B B^T P / r" in msg
    assert "solve_riccati_inequality" in msg and "check=False" in msg


def test_with_rho_and_Q_given_a_P_failing_6_for_them_is_refused_with_the_checks_reason():
    """The printed P meets (6) for r = rho^2 but not for rho = 0.3, r = 1 (the doctest
    of check_riccati_inequality): refused with check_riccati_inequality's reason."""
    reason = design.check_riccati_inequality(CART_P, A2, B2, Q2, 0.3, 1.0).reason
    with pytest.raises(ValueError, match=r"P fails \(6\) for rho = 0\.3, r = 1 and the "
                       r"given Q") as exc:
        ah.hinf_controller(ah.cart_pendulum_bounds(), K2, CART_P, r=1.0, rho=0.3, Q=Q2)
    assert reason and reason in str(exc.value)


def test_with_rho_alone_or_Q_alone_the_P_is_checked_for_the_other_free():
    bounds = ah.cart_pendulum_bounds()
    with pytest.raises(ValueError, match=r"P fails \(6\) for every Q > 0 with rho = 0\.3, "
                       r"r = 1: A\^T P \+ P A \+ \(1/rho\^2 - 1/r\) P B B\^T P"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0, rho=0.3)
    # A^T P + P A + Q - P B B^T P / r: Q = 60 I exceeds what this P leaves (10.59)
    assert -_largest_eig_of_S(CART_P, 1.0) == pytest.approx(10.5906, abs=1e-4)
    with pytest.raises(ValueError, match=r"P fails \(6\) for every rho with the given Q "
                       r"and r = 1"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0, Q=60.0 * np.eye(2))
    ah.hinf_controller(bounds, K2, CART_P, r=1.0, Q=10.0 * np.eye(2))
    ah.hinf_controller(bounds, K2, CART_P, r=1.0, rho=1.0)


def test_rho_and_Q_are_checked_values():
    bounds = ah.cart_pendulum_bounds()
    with pytest.raises(ValueError, match=r"\brho\b"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0, rho=-1.0)
    with pytest.raises(ValueError, match=r"\bQ\b.*positive definite"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0, Q=-np.eye(2))
    with pytest.raises(ValueError, match=r"\bQ\b must be \(2, 2\)"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0, Q=np.eye(3))


def test_the_condition_is_exactly_some_rho_and_Q():
    """The derivation of the check: S(P) < 0 is necessary for (6), and with
    S(P) <= -mu I the pair Q = mu/2 I, rho^2 >= 2 ||P B||^2 / mu satisfies (6) (here
    4 ||P B||^2 / mu, which leaves -mu/4 to spare, clear of rounding).  On
    random symmetric positive-definite P (seeded): where S(P) < 0 that pair passes
    check_riccati_inequality; where not, no rho on a wide grid passes with a small Q."""
    rng = np.random.default_rng(20240)
    seen = {True: 0, False: 0}
    for _ in range(200):
        G = rng.normal(size=(2, 2)) * rng.choice([0.3, 3.0])
        P = G @ G.T + 0.05 * np.eye(2)
        r = float(rng.choice([0.09, 1.0, 10.0]))
        lam = _largest_eig_of_S(P, r)
        ok = lam < 0
        seen[ok] += 1
        if ok:
            mu = -lam
            rho = math.sqrt(4.0 * float(np.linalg.norm(P @ B2) ** 2) / mu)
            assert design.check_riccati_inequality(P, A2, B2, mu / 2 * np.eye(2), rho, r,
                                                   tol=0.0).holds
            ah.hinf_controller(ah.cart_pendulum_bounds(), K2, P, r=r)
        else:
            for rho in np.geomspace(1e-3, 1e6, 19):
                assert not design.check_riccati_inequality(P, A2, B2, 1e-9 * np.eye(2), rho,
                                                           r, tol=0.0).holds
            with pytest.raises(ValueError, match=r"P fails \(6\) for every rho"):
                ah.hinf_controller(ah.cart_pendulum_bounds(), K2, P, r=r)
    assert min(seen.values()) > 20          # both sides of the condition were drawn


def test_check_false_builds_a_P_failing_6_and_validate_false_checks_nothing():
    bounds = ah.cart_pendulum_bounds()
    ctrl = ah.hinf_controller(bounds, K2, np.eye(2), r=0.09, check=False)
    np.testing.assert_array_equal(ctrl.P, np.eye(2))
    ah.hinf_controller(bounds, K2, CART_P, r=1.0, rho=0.3, Q=Q2, check=False)
    # validate=False: any P, not even symmetric positive definite, and no (6)
    ah.hinf_controller(bounds, K2, -np.eye(2), r=0.09, validate=False)
    with pytest.raises(ValueError, match="positive definite"):      # validate, check=False
        ah.hinf_controller(bounds, K2, -np.eye(2), r=0.09, check=False)
    with pytest.raises(ValueError, match="check must be True or False"):
        ah.hinf_controller(bounds, K2, CART_P, r=0.09, check="no")


@pytest.mark.parametrize("rho, r", [(1.0, 1.0), (0.3, 0.09), (0.3, 0.05), (0.3, 0.1)],
                         ids=["r=rho^2", "paper", "c<0", "c>0"])
def test_a_correct_design_still_builds_and_keeps_rho_and_Q(rho, r):
    P = design.solve_riccati_inequality(A2, B2, Q2, rho, r)
    ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), K2, P, r=r, rho=rho, Q=Q2)
    assert ctrl.rho == rho
    np.testing.assert_array_equal(ctrl.Q, Q2)
    if r == rho * rho:        # the printed P too, for both of the paper's levels
        ah.hinf_controller(ah.cart_pendulum_bounds(), K2, CART_P, r=r, rho=rho, Q=Q2)


def test_the_certificates_read_rho_and_Q_from_the_controller():
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), K2, CART_P, r=0.09, rho=0.3, Q=Q2)
    loop = ah.closed_loop(**dict(s.blocks, controller=ctrl))
    r = ah.simulate(loop, np.linspace(0.0, 0.5, 101), ah.initial_state(loop, {"plant": [0.05,
                                                                                       0.0]}))
    rep = ah.certificates.check(loop, r)                  # no rho, no Q: the controller's
    assert "Q given" in rep.preconditions["(6)"].note and rep.preconditions["(6)"].holds
    assert ah.certificates.check(loop, r, rho=0.3, Q=Q2)["(16)"].worst_margin == \
        rep["(16)"].worst_margin
    bare = ah.hinf_controller(ah.cart_pendulum_bounds(), K2, CART_P, r=0.09)
    loop = ah.closed_loop(**dict(s.blocks, controller=bare))
    with pytest.raises(ValueError, match="rho="):
        ah.certificates.check(loop, r)


def test_every_shipped_design_builds():
    """The paper's scenarios (with the printed P), the gallery's tasks and the
    comparison's loops: every controller the package builds passes the checks."""
    for name in ah.paper.SCENARIOS:
        ah.paper.scenario(name)
    for name in ah.gallery.SCENARIOS:
        ah.gallery.scenario(name)
    for plant, controllers in ah.comparison.CONTROLLERS.items():
        for c in controllers:
            ah.comparison.comparison_scenario(plant, c)


# --- K and P of one order ----------------------------------------------------------

@pytest.mark.parametrize("fn", [ah.hinf_controller, ah.adaptive_controller])
def test_K_and_P_of_different_orders_blame_both(fn):
    kw = {"r": 1.0} if fn is ah.hinf_controller else {}
    with pytest.raises(ValueError, match=r"K has 3 entries but P is 2 x 2: K and P are for "
                       r"a plant of order n \(one gain per state"):
        fn(ah.cart_pendulum_bounds(), [2.0, 2.0, 2.0], CART_P, **kw)
    with pytest.raises(ValueError, match=r"K has 2 entries but P is 3 x 3"):
        fn(ah.cart_pendulum_bounds(), K2, np.eye(3), **kw)
    with pytest.raises(ValueError, match=r"K has 1 entry but P is 2 x 2"):
        fn(ah.cart_pendulum_bounds(), [2.0], CART_P, **kw)
    # each alone still blamed for its own shape
    with pytest.raises(ValueError, match=r"gain K must have shape"):
        fn(ah.cart_pendulum_bounds(), np.ones((2, 2)), CART_P, **kw)
    with pytest.raises(ValueError, match=r"\bP must be square"):
        fn(ah.cart_pendulum_bounds(), K2, np.ones((2, 3)), **kw)


def test_design_helpers_keep_their_messages_for_other_callers():
    with pytest.raises(ValueError, match=r"P must be \(3, 3\)"):
        design.square_matrix(CART_P, 3, "P")
    with pytest.raises(ValueError, match=r"gain K must have shape \(3,\)"):
        design.as_gain(K2, 3)


# --- the bounds, called at a test state ------------------------------------------------

@pytest.mark.parametrize("fn", [ah.hinf_controller, ah.adaptive_controller])
def test_bounds_for_another_order_are_refused_at_construction(fn):
    """L reads X[2]: bounds of a third-order plant given to a second-order
    controller.  Refused when built, naming the function and X's length, not from
    inside the generated simulation code."""
    kw = {"r": 1.0} if fn is ah.hinf_controller else {}
    bounds = _bounds(L=lambda X: X[2] ** 2)
    with pytest.raises(ValueError, match=r"bounds\.L\(X\) raised IndexError.*\(X the state "
                       r"vector of length n = 2"):
        fn(bounds, K2, CART_P, **kw)


def test_bounds_of_X_and_t_are_refused():
    bounds = _bounds(phi=lambda X, t: np.array([X[1]]))
    with pytest.raises(ValueError, match=r"bounds\.phi\(X\) raised TypeError.*\(X, t\)"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0)


def test_a_shape_error_inside_the_bounds_is_refused():
    """numpy's broadcasting error is a ValueError, but one about shapes: a mistake of
    signature, not a domain error."""
    bounds = _bounds(phi=lambda X: X * np.ones(3), n_params=3)
    with pytest.raises(ValueError, match=r"bounds\.phi\(X\) raised ValueError.*broadcast"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0)


def test_phi_must_have_n_params_entries():
    bounds = _bounds(phi=lambda X: np.array([X[0], X[1]]), n_params=3)
    with pytest.raises(ValueError, match=r"phi\(X\) has 2 entries but n_params = 3"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0)
    with pytest.raises(ValueError, match=r"bounds\.phi\(X\) must return a vector of "
                       r"n_params = 1"):
        ah.hinf_controller(_bounds(phi=lambda X: np.zeros((1, 1))), K2, CART_P, r=1.0)
    ah.hinf_controller(_bounds(phi=lambda X: X[1]), K2, CART_P, r=1.0)   # p = 1: a scalar


@pytest.mark.parametrize("which, bad, word", [
    ("L", lambda X: np.array([1.0]), "an array of shape (1,)"),
    ("b", lambda X: 1.0 + 0.5j, "complex"),
    ("b", lambda X: None, "NoneType"),
    ("L", lambda X: "1.0", "str")])
def test_L_and_b_must_be_real_scalars(which, bad, word):
    bounds = _bounds(**{which: bad})
    with pytest.raises(ValueError, match=rf"bounds\.{which}\(X\) must return a real scalar") \
            as exc:
        ah.hinf_controller(bounds, K2, CART_P, r=1.0)
    assert word in str(exc.value)


def test_evaluate_must_agree_with_L_phi_b():
    bounds = _bounds(evaluate=lambda X: (X[0] ** 2, X[1] ** 2 + 1.0, 1.0))
    with pytest.raises(ValueError, match=r"bounds\.evaluate\(X\) = .* disagrees with "
                       r"\(L\(X\), \|\|phi\(X\)\|\|\^2, b\(X\)\)"):
        ah.hinf_controller(bounds, K2, CART_P, r=1.0)
    with pytest.raises(ValueError, match=r"bounds\.evaluate\(X\) must return three real "
                       r"scalars"):
        ah.hinf_controller(_bounds(evaluate=lambda X: (0.0, 1.0)), K2, CART_P, r=1.0)


def test_a_domain_error_at_the_test_state_is_not_a_mistake():
    """log(x1) fails at X = 0 (math domain error) and works at the next test state;
    a bound that raises ZeroDivisionError or SimulationError everywhere is left
    untried: all build."""
    ah.hinf_controller(_bounds(L=lambda X: abs(math.log(abs(X[0])))), K2, CART_P, r=1.0)

    def never(X):
        raise ZeroDivisionError("division by zero")

    def refuses(X):
        raise ah.SimulationError("b(X) is not defined here")

    ah.hinf_controller(_bounds(L=never), K2, CART_P, r=1.0)
    ah.adaptive_controller(_bounds(b=refuses), K2, CART_P)


def test_bounds_are_probed_with_a_state_of_the_controllers_order():
    seen = []
    bounds = _bounds(L=lambda X: seen.append(np.shape(X)) or 0.0)
    ah.hinf_controller(bounds, [2.0, 2.0, 2.0], design.solve_lyapunov(
        design.closed_loop_matrix([2.0, 2.0, 2.0]), np.eye(3)), r=1.0)
    assert seen and set(seen) == {(3,)}


# --- closed_loop: the block whose order differs -------------------------------------------

def test_closed_loop_blames_the_plant_against_the_controllers_K():
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    with pytest.raises(ValueError, match=r"the plant is of order 3 .* but the controller "
                       r"'controller' is for a plant of order 2 \(its K has 2 entries, its P "
                       r"is 2 x 2\)"):
        ah.closed_loop(**dict(s.blocks, plant=ah.genesio_tesi()))
    with pytest.raises(ValueError, match=r"reference has 4 outputs .* order 2 .* build the "
                       r"reference with n = 2"):
        ah.closed_loop(**dict(s.blocks, reference=ah.sinusoid_reference(1.0, 1.0, 3)))
    with pytest.raises(ValueError, match=r"observer has 3 outputs .* reads 2 states"):
        ah.closed_loop(**s.blocks, sensor=ct.ss([], [], [], [[1, 0]], inputs=2,
                                                outputs=["y[0]"], name="sensor"),
                       observer=ah.observers.high_gain_observer(3, limits=[1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match=r"sensor has 3 inputs but the plant is of order 2"):
        ah.closed_loop(**s.blocks, sensor=ct.ss([], [], [], np.eye(3), name="sensor"))


# --- plants: f and g called once when the block is built -------------------------------

def _f_time_first(t, X):
    return -X[0]


def _f_vector(X, t):
    return np.array([X[0], 1.0])


def _g_one(X, t):
    return 1.0


@pytest.mark.parametrize("f, words", [
    (_f_time_first, r"f\(X, t\) raised TypeError.*is it f\(t, X\)\?"),
    (_f_vector, r"f\(X, t\) must return a real scalar"),
])
def test_a_plant_with_a_wrong_f_is_refused_where_it_is_built(f, words):
    with pytest.raises(ValueError, match=words):
        ah.control_affine_plant(f, _g_one, n=2)


def test_a_plant_singular_at_the_first_test_state_is_built():
    """1/x1 at X = 0 is a domain error there, not a mistake: it is tried again at
    another state and the plant is built."""
    def f(X, t):
        return 1.0 / float(X[0])

    assert ah.control_affine_plant(f, _g_one, n=2).order == 2


def test_a_family_with_a_mistake_in_its_body_is_refused_where_its_plant_is_built():
    fam = ah.PlantFamily("typo", 1, parameters=[ah.Parameter("k", 1.0)],
                         body="f = -kk * X[0]\ng = 1.0")
    with pytest.raises(ValueError, match=r"f\(X, t\) raised NameError.*'kk'"):
        fam.plant()
