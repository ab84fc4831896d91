"""Long horizons, the smoothing floor and the strict law, singular states."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_hinf as ah


@pytest.mark.parametrize("name", list(ah.paper.SCENARIOS))
def test_1000_s_finishes_with_finite_states(name):
    # Measured: every scenario finishes 1000 s in 1-6 s on a 2-core machine
    # (python -c "import adaptive_hinf as ah; ah.paper.scenario(NAME).simulate(T=1000)").
    r = ah.paper.scenario(name).simulate(T=1000.0)
    assert r.time[-1] == 1000.0
    assert np.isfinite(r.states).all() and np.isfinite(np.asarray(r.outputs)).all()


def test_floor_does_not_touch_the_papers_horizon():
    # e^{-0.1 t} >= 1e-3 up to t = 69 s, so on [0, 20] the default equals the strict law.
    default = ah.paper.cart_pendulum_scenario(1, 0.3).simulate()
    strict = ah.paper.cart_pendulum_scenario(1, 0.3, strict=True).simulate()
    np.testing.assert_array_equal(default.states, strict.states)


def test_floor_keeps_the_smoothing_terms_above_it():
    ctrl = ah.paper.cart_pendulum_scenario(1, 1.0).blocks["controller"]
    assert ctrl.smoothing(10.0) == pytest.approx((0.5 * np.exp(-1.0),) * 2, rel=1e-15)
    assert ctrl.smoothing(500.0) == pytest.approx((0.5e-3, 0.5e-3), rel=1e-15)
    strict = ah.paper.cart_pendulum_scenario(1, 1.0, strict=True).blocks["controller"]
    assert strict.smoothing(500.0)[0] == pytest.approx(0.5 * np.exp(-50.0), rel=1e-12)


def test_strict_law_stops_with_time_cause_and_remedy():
    # Measured: the strict cart case 1, rho = 1 run stops at t = 104 s on one processor,
    # 116 s on another (LSODA; where it stops follows the last bits of the arithmetic).
    s = ah.paper.cart_pendulum_scenario(1, 1.0, strict=True)
    with pytest.warns(UserWarning), pytest.raises(ah.SimulationError) as err:
        s.simulate(T=300.0)
    msg = str(err.value)
    t_stop = float(msg.split("stopped at t = ")[1].split(" s")[0])
    assert 69.0 < t_stop < 300.0
    assert "smoothing terms" in msg and "remedy" in msg and "smoothing_floor" in msg
    assert "plant_x[0]" in msg


def test_vanished_smoothing_does_not_divide_zero_by_zero():
    # Strict law, s = 0 exactly (E = 0), t so large that e^{-sigma t} underflows to 0.
    ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2], [[20, 2], [2, 6]],
                              r=1.0, strict=True)
    y = ctrl.output(1e5, [], [0.1, 0.2, 0.1, 0.2, 0.0, 1.0])
    assert np.all(np.isfinite(y)) and y[0] == 0.0


def test_singular_state_is_refused_with_b_time_and_state():
    # |x1| >= pi/2: cos x1 < 0, so b(X) = 3 cos x1 / (8 l m_max) < 0.
    s = ah.paper.cart_pendulum_scenario(1, 1.0)
    with pytest.raises(ah.SimulationError) as err:
        s.simulate(X0=[1.6, 0.0])
    msg = str(err.value)
    assert "b(X)" in msg and "t = 0 s" in msg and "1.6" in msg


def test_grinding_solver_is_stopped_by_the_evaluation_budget():
    # Measured: the strict Genesio-Tesi law does not make LSODA fail; it grinds
    # (2 million evaluations reach only t = 117 s).  The budget stops it with the cause.
    s = ah.paper.genesio_tesi_scenario(strict=True)
    with pytest.raises(ah.SimulationError) as err:
        s.simulate(T=150.0, max_evaluations=300_000)
    msg = str(err.value)
    assert "budget of 300000" in msg and "smoothing terms" in msg
    assert "max_evaluations" in msg and "t = " in msg


def test_budget_is_checked():
    s = ah.paper.cart_pendulum_scenario(1, 1.0)
    for bad in (0, -5, 1.5, True):
        with pytest.raises(ValueError, match="max_evaluations"):
            s.simulate(T=1.0, max_evaluations=bad)
