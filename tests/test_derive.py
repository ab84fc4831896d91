"""Bounds derived from a model (``bounds.derive``) and the interval arithmetic
behind them (``adaptive_hinf._interval``).

The expected values are hand derivations written out here (the paper's (27)
for the cart-pendulum, the mass-spring-damper's ``sup |f|``, Genesio-Tesi's
coefficient ranges) or direct evaluations of the plants' own ``f`` and ``g``
at parameter points; the tolerances are round-off (1e-9 relative) unless a
comment says otherwise.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import adaptive_hinf as ah

sp = pytest.importorskip("sympy", reason="sympy is not installed (the symbolic extra)")

from adaptive_hinf._codegen import ScalarFunction  # noqa: E402
from adaptive_hinf._interval import NoEnclosure, enclose, sign_over  # noqa: E402
from adaptive_hinf.bounds import derive  # noqa: E402

CART_BOX = [(-1.5, 1.5), (-5.0, 5.0)]
RTOL = 1e-9


def _states(box, n=400, seed=3):
    b = np.asarray(box, dtype=float)
    rng = np.random.default_rng(seed)
    corners = np.array(np.meshgrid(*b, indexing="ij")).reshape(len(b), -1).T
    return np.concatenate([b[:, 0] + (b[:, 1] - b[:, 0]) * rng.random((n, len(b))), corners])


def _total(bounds, alpha, X):
    """L(X) + alpha ||phi(X)||: what the controllers bound |f| by."""
    return float(bounds.L(X)) + alpha * float(np.linalg.norm(bounds.phi(X)))


# --- the cart-pendulum against (27) -------------------------------------------

@pytest.fixture(scope="module")
def cart():
    return derive(ah.cart_pendulum(), box=CART_BOX, T=20.0)


def test_cart_envelope_is_the_sup_of_f_over_the_mass_ranges(cart):
    """The envelope form claims L + phi = sup over the mass box of |f|
    (exact by monotonicity): checked against the plant's own f on a 21 x 21
    grid of masses (the box's vertices are on the grid, so the two agree to
    round-off; the grid cannot exceed the envelope)."""
    assert cart.form == "envelope" and cart.alpha == 1.0
    (mc_lo, mc_hi), (mp_lo, mp_hi) = cart.ranges["cart_mass"], cart.ranges["pole_mass"]
    fam = ah.FAMILIES["cart_pendulum"]
    plants = [fam.plant(cart_mass=mc, pole_mass=mp) for mc in np.linspace(mc_lo, mc_hi, 21)
              for mp in np.linspace(mp_lo, mp_hi, 21)]
    for X in _states(CART_BOX, n=60):
        sup = max(abs(float(p.f(X, 0.0))) for p in plants)
        assert _total(cart.bounds, cart.alpha, X) == pytest.approx(sup, rel=RTOL, abs=1e-12)
        low = min(float(p.g(X, 0.0)) for p in plants)
        assert float(cart.bounds.b(X)) == pytest.approx(low, rel=RTOL)


def test_cart_no_looser_than_27(cart):
    """Against (27) with alpha = max eta(t) of the paper's masses (where (27)
    is valid: eta cos^2 x1 < 1) and the paper's b(X) with m_max = 1.1 (valid:
    m_c + m_p <= 2 m_max for these masses): the derived |f| bound is nowhere
    larger and the derived b nowhere smaller."""
    ell, grav = 0.3, 9.8
    ts = np.linspace(0.0, 20.0, 20001)
    eta_max = float(np.max(ah.paper_pole_mass(ts) / (ah.paper_pole_mass(ts)
                                                     + ah.paper_cart_mass(ts))))
    worst = 0.0
    for x1, x2 in _states(CART_BOX):
        s, c = math.sin(x1), math.cos(x1)
        L27 = 3 * grav / (4 * ell) * abs(s) + 0.75 * x2 * x2 * abs(s * c)
        phi27 = 2.25 * abs(s) * c * c * (grav / ell + x2 * x2 * abs(c))
        b27 = 3 * c / (8 * ell * 1.1)
        mine = _total(cart.bounds, cart.alpha, [x1, x2])
        assert mine <= (L27 + eta_max * phi27) * (1 + RTOL) + 1e-12
        assert float(cart.bounds.b([x1, x2])) >= b27 * (1 - RTOL)
        worst = max(worst, mine / (L27 + eta_max * phi27 + 1e-300))
    assert worst < 1.0      # measured 0.994 (median 0.67): tighter everywhere sampled


def test_cart_steps_say_how(cart):
    steps = {s.quantity: s for s in cart.steps}
    assert steps["range of cart_mass"].rigor == "exact"       # 1 + 0.1 sin 2t
    assert steps["range of cart_mass"].result == "[0.9, 1.1] kg"
    # the pole mass's law is a rational function of t: an enclosure on
    # subintervals, within 1 % above the range sampled on 200,001 points
    lo, hi = cart.ranges["pole_mass"]
    t = np.linspace(0.0, 20.0, 200001)
    m = ah.paper_pole_mass(t)
    assert lo <= m.min() and hi >= m.max() and hi - lo <= 1.01 * (m.max() - m.min())
    assert steps["f(X, t)"].rigor == "exact" and "monotone" in steps["f(X, t)"].method
    assert steps["b(X)"].rigor == "exact"
    assert cart.rigor in ("exact", "rigorous")
    assert "b(X)" in str(cart) and "pole_mass" in cart.table()


def test_cart_audit_accepts(cart):
    assert cart.audit(n_states=150, n_times=41).holds


# --- hand derivations of gallery plants ----------------------------------------

def test_mass_spring_damper_is_the_hand_sup():
    """m x'' + c x' + k x + k3 x^3 = u with m(t) = 1 + 0.25 (1 + tanh(t - 10)),
    whose range on [0, 20] s is [m_lo, m_hi] (tanh is monotone): by hand,
    f = -(2 x2 + 20 x1 + 5 x1^3) / m, one regressor h = x2 + 10 x1 + 2.5 x1^3
    with coefficient -2/m, so alpha = (2/m_lo - 2/m_hi)/2, sup |f| = 2 |h| / m_lo,
    b = 1 / m_hi."""
    m_lo, m_hi = 1.0 + 0.25 * (1.0 + math.tanh(-10.0)), 1.0 + 0.25 * (1.0 + math.tanh(10.0))
    d = derive(ah.mass_spring_damper(), box=[(-1.0, 1.0), (-3.0, 3.0)])
    assert d.form == "regressor" and d.bounds.n_params == 1
    assert d.ranges["mass"] == pytest.approx((m_lo, m_hi), rel=1e-12)
    assert d.alpha == pytest.approx(1.0 / m_lo - 1.0 / m_hi, rel=RTOL)
    for x1, x2 in _states([(-1.0, 1.0), (-3.0, 3.0)], n=100):
        hand = abs(2.0 * x2 + 20.0 * x1 + 5.0 * x1 ** 3) / m_lo
        assert _total(d.bounds, d.alpha, [x1, x2]) == pytest.approx(hand, rel=RTOL, abs=1e-12)
        assert float(d.bounds.b([x1, x2])) == pytest.approx(1.0 / m_hi, rel=RTOL)


def test_genesio_tesi_coefficients_by_hand():
    """a = 6 sin t in [-6, 6], b = 2 (1 + cos t) in [0, 4], c = 1.2 - sin t in
    [0.2, 2.2] over [0, 20] s: midpoints (0, 2, 1.2), half-widths (6, 2, 1)."""
    d = derive(ah.FAMILIES["genesio_tesi"], box=[(-3.0, 3.0)] * 3)
    assert d.ranges["a"] == pytest.approx((-6.0, 6.0), abs=1e-12)
    assert d.ranges["b"] == pytest.approx((0.0, 4.0), abs=1e-12)
    assert d.ranges["c"] == pytest.approx((0.2, 2.2), abs=1e-12)
    assert d.alpha == pytest.approx(math.sqrt(41.0), rel=RTOL)
    X = [0.7, -1.1, 2.0]
    assert float(d.bounds.L(X)) == pytest.approx(abs(0.49 - 2.0 * -1.1 - 1.2 * 2.0), rel=RTOL)
    assert sorted(np.abs(d.bounds.phi(X))) == pytest.approx(sorted(np.abs(X)), rel=RTOL)
    th = d.theta(1.0)       # coefficient - midpoint, in the regressors' order
    assert np.linalg.norm(th) <= d.alpha
    assert sorted(np.abs(th)) == pytest.approx(sorted([6 * math.sin(1.0), 2 * math.cos(1.0),
                                                       math.sin(1.0)]), rel=RTOL)


@pytest.mark.parametrize("task", list(ah.gallery.SCENARIOS))
def test_gallery_derived_bounds_pass_the_audit(task):
    sc = ah.gallery.scenario(task)
    d = derive(sc.blocks["plant"], box=sc.design["box"], T=sc.T)
    result = d.audit(n_states=120, n_times=31)
    assert result.holds, result
    # and they are nowhere looser than the task's hand bounds (measured: at
    # most 0.997 of them on the sampled states)
    hand, theta = sc.design["bounds"], sc.design["theta"]
    alpha = max(float(np.linalg.norm(theta(t))) for t in np.linspace(0.0, sc.T, 601))
    for X in _states(sc.design["box"], n=80):
        assert _total(d.bounds, d.alpha, X) <= _total(hand, alpha, X) * (1 + 1e-6) + 1e-9
        assert float(d.bounds.b(X)) >= float(hand.b(X)) * (1 - 1e-9)


# --- rigour levels and what is caught -------------------------------------------

def _pendulum(**defaults):
    return ah.PlantFamily(
        "derive_test_pendulum", 2,
        parameters=[ah.Parameter("k", defaults.get("k", 2.0)),
                    ah.Parameter("gain", defaults.get("gain", 1.0), positive=True)],
        body="f = -sin(k * X[0])\ng = gain")


def test_given_range_and_a_callable_law():
    fam = _pendulum(gain=lambda t: 1.0 + 0.1 * math.sin(t))
    d = derive(fam, {"k": (1.5, 2.5)}, box=[(-1.0, 1.0), (-1.0, 1.0)], T=10.0)
    steps = {s.quantity: s for s in d.steps}
    assert steps["range of k"].rigor == "given"
    assert steps["range of gain"].rigor == "sampled"      # a plain function of t
    lo, hi = d.ranges["gain"]
    assert lo < 0.9 and hi > 1.1                              # widened by the margin
    # sin(k x1) is not monotone in k for |x1| <= 1: the envelope is sampled
    assert d.form == "envelope" and steps["f(X, t)"].rigor == "sampled"
    assert d.rigor == "sampled"
    assert d.audit(n_states=200, n_times=21).holds


def test_a_wrong_derivation_is_caught_by_the_audit():
    """Bounds derived for masses in [1, 1.5] do not hold for a plant of mass
    0.8: the audit finds Assumption 2 violated."""
    d = derive(ah.mass_spring_damper(), box=[(-1.0, 1.0), (-3.0, 3.0)])
    light = ah.mass_spring_damper(mass=0.8)
    result = d.audit(light, n_states=100, n_times=11)
    assert not result.holds
    assert not result.checks["Assumption 2"].holds


def test_value_outside_its_range_is_refused():
    with pytest.raises(ValueError, match=r"cart_mass = 1\.05\d* kg at t = .* s leaves "
                       r"its range \[0\.9, 1\.05\]"):
        derive(ah.cart_pendulum(), {"cart_mass": (0.9, 1.05)}, box=CART_BOX)


def test_b_not_positive_on_the_box_is_refused():
    with pytest.raises(ValueError, match=r"b\(X\) = .* <= 0 at X = .*narrow the box"):
        derive(ah.cart_pendulum(), box=[(-2.0, 2.0), (-1.0, 1.0)])


@pytest.mark.parametrize("call, message", [
    (lambda: derive(ah.cart_pendulum(), {"mass": (1, 2)}, box=CART_BOX),
     r"has no parameter 'mass'; its parameters are \['length'"),
    (lambda: derive(ah.cart_pendulum(), {"length": (0.4, 0.2)}, box=CART_BOX),
     r"range of length must have low <= high"),
    (lambda: derive(ah.cart_pendulum(), {"length": 0.3}, box=CART_BOX),
     r"range of length must be \(low, high\)"),
    (lambda: derive(ah.cart_pendulum(), box=[(-1, 1)]), r"box must be 2 finite"),
    (lambda: derive(ah.cart_pendulum(), box=CART_BOX, form="tight"), r"form must be"),
    (lambda: derive(ah.cart_pendulum(), box=CART_BOX, grid=1), r"grid must be an integer"),
    (lambda: derive(ah.cart_pendulum(), box=CART_BOX, margin=-0.1), r"margin"),
    (lambda: derive(ah.cart_pendulum(), box=CART_BOX, T=0.0), r"T"),
    (lambda: derive(ah.cart_pendulum(), box=CART_BOX, form="regressor"),
     r"not affine in the uncertain quantities"),
    (lambda: derive(_pendulum(), box=[(-1, 1), (-1, 1)]),
     r"nothing in derive_test_pendulum is uncertain; give ranges="),
    (lambda: derive(ah.FAMILIES["magnetic_levitation"], {"compensation": (0.005, 0.02)},
                    box=[(-0.08, -0.03), (-0.2, 0.2)]),
     r"branches on an uncertain quantity"),
    (lambda: derive(ah.control_affine_plant(lambda X, t: 0.0, lambda X, t: 1.0, 2),
                    box=[(-1, 1), (-1, 1)]),
     r"model must be a PlantFamily or a plant built from one"),
])
def test_bad_input_is_refused_by_name(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_derived_bounds_pickle_and_compile(cart):
    """Pickled (for process pools) and written as a template, like the
    toolbox's own bounds: a loop with them runs on the compiled path."""
    again = pickle.loads(pickle.dumps(cart))
    X = [0.4, -1.3]
    assert again.bounds.evaluate(X) == cart.bounds.evaluate(X)
    assert np.array_equal(again.theta(3.0), cart.theta(3.0))
    gt = derive(ah.FAMILIES["genesio_tesi"], box=[(-3.0, 3.0)] * 3)
    assert np.array_equal(pickle.loads(pickle.dumps(gt.theta))(2.0), gt.theta(2.0))
    assert isinstance(cart.bounds.evaluate, ScalarFunction)     # a template, inlined


def test_autodesign_takes_derived_bounds():
    """The derived bounds of the mass-spring-damper drive the assistant as the
    hand bounds do (a short search at a reduced horizon)."""
    task = ah.gallery.scenario("mass_spring_damper")
    b = task.blocks
    d = derive(b["plant"], box=task.design["box"], T=10.0)
    design = ah.design.autodesign(b["plant"], d, b["reference"], disturbance=b["disturbance"],
                                  u_max=5.0, T=10.0, pole_scales=(2.0,),
                                  q_scales=(10.0, 100.0))
    assert design.report.effort_met
    assert design.scenario.design["bounds"] is d.bounds


# --- interval arithmetic --------------------------------------------------------

X1, X2 = sp.symbols("x1 x2", real=True)
EXPRESSIONS = [
    sp.sin(X1) * X2 ** 2 - sp.cos(3 * X1) / (2 + X2 ** 2),
    sp.exp(-X1) * sp.tanh(X2) + sp.Abs(X1 - X2) ** 3,
    sp.sqrt(1 + X1 ** 2) * sp.atan(X2) - sp.log(2 + sp.cos(X1)),
    sp.Max(X1, X2 ** 2) - sp.Min(sp.sin(X1), X2),
    X1 ** -2 + sp.cosh(X2) * sp.tan(X1 / 4),
]


@pytest.mark.parametrize("expr", EXPRESSIONS, ids=range(len(EXPRESSIONS)))
def test_enclosure_contains_every_sampled_value(expr):
    box = {X1: (0.5, 3.0), X2: (-2.0, 1.5)}
    lo, hi = enclose(expr, box)
    fn = sp.lambdify([X1, X2], expr, "numpy")
    g1, g2 = np.meshgrid(np.linspace(*box[X1], 301), np.linspace(*box[X2], 301))
    vals = fn(g1, g2)
    assert lo <= vals.min() + 1e-12 and hi >= vals.max() - 1e-12


def test_enclosure_is_exact_for_single_occurrences():
    """sin over an interval with a peak inside; a monotone function; an even
    power across 0 (by hand)."""
    assert enclose(sp.sin(X1), {X1: (0.0, 2.0)}) == (0.0, 1.0)
    assert enclose(sp.exp(X1), {X1: (0.0, 1.0)}) == (1.0, math.e)
    assert enclose(X1 ** 2, {X1: (-2.0, 1.0)}) == (0.0, 4.0)
    assert enclose(sp.cos(X1), {X1: (0.0, 7.0)}) == (-1.0, 1.0)


def test_enclosure_refuses_what_it_cannot_bound():
    for expr, box in ((1 / X1, {X1: (-1.0, 1.0)}), (sp.log(X1), {X1: (-1.0, 1.0)}),
                      (sp.tan(X1), {X1: (1.0, 2.0)}), (sp.gamma(X1), {X1: (1.0, 2.0)}),
                      (X1 + X2, {X1: (0.0, 1.0)})):
        with pytest.raises(NoEnclosure):
            enclose(expr, box)


def test_sign_over_holds_the_fixed_symbols_apart():
    m = sp.Symbol("m", real=True)
    box = {X1: (-1.0, 1.0), m: (0.5, 2.0)}
    # at each x1 the sign of sin(x1) / m^2 does not depend on m
    assert sign_over(sp.sin(X1) / m ** 2, box, fixed=frozenset({X1})) is not None
    # x1 - m changes sign with m at x1 = 1: not shown
    assert sign_over(X1 - m, box, fixed=frozenset({X1})) is None
    assert sign_over(-m, box) == -1
