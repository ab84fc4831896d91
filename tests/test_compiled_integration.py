"""The whole integration compiled (``integrator='compiled'``) and ensembles of
runs in one compiled call (``sweep``'s ``engine='ensemble'``): the same
trajectories as the other integrators to their accuracy, as accurate as
``odeint`` against Radau, the same stop messages, records equal to single runs,
failed runs inside an ensemble, resume after a kill, and the fallback without
numba."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import adaptive_hinf as ah
from adaptive_hinf import sweep
from adaptive_hinf._fused import fuse

COMPILED_RTOL = ah.config.defaults["simulate.compiled_rtol"]
ODEINT_RTOL = ah.config.defaults["simulate.odeint_rtol"]

pytest.importorskip("numba", reason="the fast extra (numba) is not installed")

CART = "cart_pendulum_case1_rho1"


def _loops():
    out = [(name, ah.paper.SCENARIOS[name]) for name in ah.paper.SCENARIOS]
    out += [(f"gallery:{name}", lambda name=name: ah.gallery.scenario(name))
            for name in ah.gallery.SCENARIOS]
    return out


def _records(res):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in res.records]


# --- single runs ------------------------------------------------------------------------

@pytest.mark.parametrize("name, make", _loops(), ids=[n for n, _ in _loops()])
def test_compiled_run_is_the_odeint_run_to_the_integrators_accuracy(name, make):
    """Over 5 s of every paper scenario and gallery task.  Tolerance: both
    runs are within about 1e-5 of Radau at rtol 1e-10 over the full horizons
    (``python benchmarks/bench_compiled.py``: 2e-4 for Genesio-Tesi over 60 s),
    so 100 x ODEINT_RTOL relative to the largest state, 2e-5, bounds their
    difference over 5 s with room for another processor's rounding."""
    s = make()
    odeint = ah.simulate(s.system, 5.0, s.initial_state)
    compiled = ah.simulate(s.system, 5.0, s.initial_state, integrator="compiled")
    assert compiled.integrator == "compiled" and compiled.solver == "BDF"
    assert compiled.states.shape == odeint.states.shape
    np.testing.assert_array_equal(compiled.time, odeint.time)
    scale = 1.0 + np.abs(odeint.states).max()
    assert np.abs(compiled.states - odeint.states).max() <= 100 * ODEINT_RTOL * scale
    # the outputs are the loop's at the compiled states (the Python fused
    # outputs there: compiled arithmetic rounds otherwise in the last bits,
    # which the high-gain terms of u amplify by up to 1e4)
    fused, _ = fuse(s.system)
    python_y = fused.outputs_all(compiled.time, compiled.states.T)
    assert np.abs(compiled.outputs - python_y).max() <= 1e-9 * (1.0 + np.abs(python_y).max())
    # the samples are the integrator's: the first is the initial state itself
    np.testing.assert_array_equal(compiled.states[:, 0], s.initial_state)


@pytest.mark.parametrize("name, T", [(CART, 20.0), ("genesio_tesi", 20.0),
                                     ("gallery:duffing_holmes", 20.0)])
def test_compiled_is_as_accurate_as_odeint_against_radau(name, T):
    """The issue's criterion, on three loops over 20 s (the benchmark checks
    every loop over its full horizon).  Measured margins on these three: the
    compiled error is 10 to 21 times below odeint's over their full horizons
    (``bench_compiled.py``; Genesio-Tesi's is 60 s, here 20 s), so a processor
    rounding otherwise does not turn the comparison."""
    s = dict(_loops())[name]()
    tp = np.linspace(0.0, T, 2001)
    fused, _ = fuse(s.system)
    ref = solve_ivp(fused.rhs, (0.0, T), s.initial_state, method="Radau", t_eval=tp,
                    rtol=1e-10, atol=1e-12).y
    e_odeint = np.abs(ah.simulate(s.system, tp, s.initial_state).states - ref).max()
    e_compiled = np.abs(ah.simulate(s.system, tp, s.initial_state,
                                    integrator="compiled").states - ref).max()
    assert e_compiled <= e_odeint, (e_compiled, e_odeint)


def test_tolerances_are_the_compiled_defaults_and_can_be_given():
    s = ah.paper.SCENARIOS[CART]()
    loose = ah.simulate(s.system, 5.0, s.initial_state, integrator="compiled", rtol=1e-6)
    default = ah.simulate(s.system, 5.0, s.initial_state, integrator="compiled",
                          rtol=COMPILED_RTOL)
    again = ah.simulate(s.system, 5.0, s.initial_state, integrator="compiled")
    np.testing.assert_array_equal(default.states, again.states)
    assert loose.rhs_evaluations < default.rhs_evaluations
    with pytest.raises(ValueError, match="rtol must be a real number"):
        ah.simulate(s.system, 5.0, s.initial_state, integrator="compiled", rtol="fast")
    with pytest.raises(ValueError, match="compiled BDF without options"):
        ah.simulate(s.system, 5.0, s.initial_state, integrator="compiled", method="Radau")


def test_a_loop_is_compiled_once_per_structure_and_gets_its_own_constants():
    """Another build of the scenario, or other parameter values, reuse the
    compiled module with their own constants: the trajectory is the one a
    fresh compilation gives, to the bit."""
    sim = sys.modules["adaptive_hinf.simulate"]
    a = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
    b = ah.paper.cart_pendulum_scenario(case=1, rho=1.0, cart_mass_amplitude=0.2)
    ah.simulate(a.system, 2.0, a.initial_state, integrator="compiled")
    params = {"adaptation.gamma": 2.0}
    reused = [ah.simulate(b.system, 2.0, b.initial_state, integrator="compiled"),
              ah.simulate(a.system, 2.0, a.initial_state, integrator="compiled",
                          params=params)]
    assert all(r.compile_time_s == 0.0 for r in reused)
    sim._LOOPS.clear()
    sim._STRUCTURES.clear()
    fresh = [ah.simulate(b.system, 2.0, b.initial_state, integrator="compiled")]
    sim._LOOPS.clear()
    sim._STRUCTURES.clear()
    fresh.append(ah.simulate(a.system, 2.0, a.initial_state, integrator="compiled",
                             params=params))
    for r, f in zip(reused, fresh, strict=True):
        np.testing.assert_array_equal(r.states, f.states)
    # and they are not the nominal run
    nominal = ah.simulate(a.system, 2.0, a.initial_state, integrator="compiled")
    assert np.abs(nominal.states - reused[0].states).max() > 1e-6
    assert np.abs(nominal.states - reused[1].states).max() > 1e-6


def test_stops_and_the_budget_give_the_python_paths_messages():
    """b(X) <= 0 (the pole past pi/2) and the budget: the SimulationError of
    the odeint path, at the time and state where each integrator met it."""
    s = ah.paper.SCENARIOS[CART]()
    x0 = s.initial_state.copy()
    x0[:2] = (1.55, 10.0)
    msgs = []
    for integrator in ("compiled", "numba"):
        with pytest.raises(ah.SimulationError) as err:
            ah.simulate(s.system, 3.0, x0, integrator=integrator)
        msgs.append(str(err.value))
    numbers = re.compile(r"-?\d+(?:\.\d*)?(?:e[+-]?\d+)?")
    assert numbers.sub("#", msgs[0]) == numbers.sub("#", msgs[1]) and "b(X)" in msgs[0]
    with pytest.raises(ah.SimulationError, match="budget of 300 right-hand-side"):
        ah.simulate(s.system, 3.0, s.initial_state, integrator="compiled",
                    max_evaluations=300)


def test_without_numba_compiled_falls_back_to_odeint_with_a_note(monkeypatch):
    import adaptive_hinf._compiled as compiled_module

    monkeypatch.setattr(compiled_module, "numba_available", lambda: False)
    sim = sys.modules["adaptive_hinf.simulate"]
    monkeypatch.setattr(sim, "_LOOPS", type(sim._LOOPS)())
    monkeypatch.setattr(sim, "_STRUCTURES", {})
    s = ah.paper.SCENARIOS[CART]()
    with pytest.warns(UserWarning, match=r"not compiled \(numba is not installed"):
        r = ah.simulate(s.system, 1.0, s.initial_state, integrator="compiled")
    assert r.integrator == "odeint" and "numba is not installed" in r.note
    np.testing.assert_array_equal(r.states, ah.simulate(s.system, 1.0, s.initial_state).states)
    with pytest.warns(UserWarning, match="engine='ensemble' runs the simulations one by one"):
        res = sweep.monte_carlo(CART, 2, seed=0, T=1.0, progress=False, engine="ensemble")
    assert res.counts()["succeeded"] == 2
    assert all("numba is not installed" in r["warnings"] for r in res.records)


# --- ensembles ----------------------------------------------------------------------------

def test_ensemble_records_are_the_single_compiled_runs():
    """engine='ensemble' against engine='pool' with integrator='compiled' (each
    run by Scenario.simulate): the same records to the bit, the wall times
    apart; and the same as ah.simulate of the run's own scenario."""
    ens = sweep.monte_carlo(CART, 6, seed=4, T=3.0, progress=False, integrator="compiled")
    pool = sweep.monte_carlo(CART, 6, seed=4, T=3.0, progress=False, integrator="compiled",
                             engine="pool")
    assert _records(ens) == _records(pool)
    np.testing.assert_array_equal(ens.errors, pool.errors)
    grid = sweep.grid("genesio_tesi", {"gamma": [0.5, 2.0], "delta1": [0.1, 1.0]}, T=3.0,
                      progress=False, engine="ensemble")
    grid_pool = sweep.grid("genesio_tesi", {"gamma": [0.5, 2.0], "delta1": [0.1, 1.0]},
                           T=3.0, progress=False, integrator="compiled", engine="pool")
    assert _records(grid) == _records(grid_pool)
    one = ah.paper.genesio_tesi_scenario(gamma=2.0, delta1=1.0)
    m = one.metrics(one.simulate(T=3.0, integrator="compiled"))
    assert grid.records[3]["rms_error"] == m["rms_error"]
    assert grid.records[3]["rhs_evaluations"] == m["rhs_evaluations"]


def test_ensemble_records_match_the_odeint_sweep_within_tolerance():
    """The same draws integrated by odeint (the default sweep): the metrics
    within the integrators' accuracy (relative 1e-4 of the late error, whose
    runs' values are 1e-3 to 5e-2 here; the evaluations counts differ)."""
    ens = sweep.monte_carlo(CART, 4, seed=2, T=5.0, progress=False, engine="ensemble")
    ref = sweep.monte_carlo(CART, 4, seed=2, T=5.0, progress=False)
    for a, b in zip(ens.records, ref.records, strict=True):
        assert a["success"] and b["success"]
        for key in ("max_abs_error_last_5s", "rms_error", "alpha_hat_final", "max_abs_u"):
            assert a[key] == pytest.approx(b[key], rel=1e-4, abs=1e-7), key
    assert ens.integrator == "compiled" and ref.integrator is None


def test_a_failing_run_inside_an_ensemble_is_its_own_record():
    """Run 1 starts past the pole's b(X) > 0 region and run 3 is over its
    budget: each gets the message of its single simulate call, the others
    finish."""
    base = ah.paper.SCENARIOS[CART]()
    x_bad = (1.55, 10.0)
    res = sweep.grid(CART, {"initial_state": [(0.05, 0.0), x_bad, (0.1, 0.0)]}, T=3.0,
                     progress=False, engine="ensemble")
    assert [r["success"] for r in res.records] == [True, False, True]
    one = ah.paper.cart_pendulum_scenario(1, 1.0, initial_state=x_bad)
    with pytest.raises(ah.SimulationError) as err:
        one.simulate(T=3.0, integrator="compiled", max_evaluations=sweep.DEFAULT_MAX_EVALUATIONS)
    assert res.records[1]["message"] == f"SimulationError: {err.value}"
    assert np.isnan(res.errors[1]).all() and np.isfinite(res.errors[[0, 2]]).all()
    tight = sweep.monte_carlo(base, 3, seed=0, T=3.0, progress=False, engine="ensemble",
                              max_evaluations=400)
    assert all(not r["success"] and "budget of 400" in r["message"] for r in tight.records)


_KILLED = textwrap.dedent("""
    import os, signal, sys
    import adaptive_hinf as ah
    from adaptive_hinf import sweep
    from adaptive_hinf.sweep import _ensemble
    ah.config.defaults['sweep.ensemble_chunk'] = 2
    calls = []
    original = _ensemble.conclude
    def conclude(*args):
        original(*args)
        calls.append(1)
        if len(calls) == 5:       # in the third chunk, two chunks written
            os.kill(os.getpid(), signal.SIGKILL)
    _ensemble.conclude = conclude
    sweep.monte_carlo("{name}", 8, seed=5, T=2.0, progress=False, engine="ensemble",
                      out=sys.argv[1])
""")


def test_resume_of_an_ensemble_sweep_killed_part_way(tmp_path):
    path = tmp_path / "mc.jsonl"
    proc = subprocess.run([sys.executable, "-c", _KILLED.format(name=CART), str(path)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    lines = path.read_text().splitlines()
    assert len(lines) == 1 + 4                    # the header and two chunks of two
    resumed = sweep.monte_carlo(CART, 8, seed=5, T=2.0, progress=False, engine="ensemble",
                                out=path, resume=True)
    whole = sweep.monte_carlo(CART, 8, seed=5, T=2.0, progress=False, engine="ensemble")
    assert _records(resumed) == _records(whole)
    assert [json.loads(ln)["run"] for ln in path.read_text().splitlines()[1:]] == \
        list(range(8))
    # the file says which integrator made it: another one does not resume it
    with pytest.raises(ValueError, match="integrator"):
        sweep.monte_carlo(CART, 8, seed=5, T=2.0, progress=False, out=path, resume=True)


def test_engine_and_integrator_are_checked_by_name():
    with pytest.raises(ValueError, match="engine must be one of"):
        sweep.monte_carlo(CART, 2, seed=0, T=1.0, progress=False, engine="gpu")
    with pytest.raises(ValueError, match="integrator must be None or one of"):
        sweep.monte_carlo(CART, 2, seed=0, T=1.0, progress=False, integrator="rk4")
    with pytest.raises(ValueError, match="executor and workers are for engine='pool'"):
        sweep.monte_carlo(CART, 2, seed=0, T=1.0, progress=False, engine="ensemble",
                          workers=2)
    with pytest.raises(ValueError, match="integrates with the compiled BDF"):
        sweep.grid(CART, {"gamma": [1.0]}, T=1.0, progress=False, engine="ensemble",
                   integrator="odeint")


# --- the cache of the terms of time alone ---------------------------------------------------

def test_terms_of_time_alone_are_cached_and_nothing_else():
    """Which statements of a body _time_only caches: arithmetic of t, scalar
    constants and the math functions, assigned once, and the terms made of
    them; not a state's term, a slice, a comparison, a name assigned twice,
    an integer-valued floor, nor a term only the cached ones read."""
    from adaptive_hinf._compiled import _time_only

    body = textwrap.indent(textwrap.dedent("""
        a = sin(k[5] * t)
        b = a * k[6] + exp(-t)
        c = (b
             + 2.0 * t)
        inner = cos(t)
        d = inner * 2.0
        e = x[0] * a
        f = x[0:2]
        g = t if t > 1.0 else 0.0
        h = t
        h = h + 1.0
        m = floor(t)
        lit = 0.5
        n = lit * t
        _dx[0] = b + c + d + e + g + h + m + n
    """), "    ")
    kept, text = _time_only(body, 40)
    assert kept == ["a", "b", "c", "d"]      # inner: read only by d, inside the cache
    cached, rest = text.split("    else:\n")
    for name in ("e", "f", "g", "h", "m", "n"):
        assert f"\n    {name} = " in rest, name
    assert "k[40] = t" in cached and "if k[40] != t:" in cached
    compile(f"def deriv(t, x, k, _dx):\n{text}\n", "<test>", "exec")   # valid code


@pytest.mark.parametrize("name, make", _loops(), ids=[n for n, _ in _loops()])
def test_the_cached_derivative_is_the_uncached_one_to_the_bit(name, make):
    """The compiled deriv (its time-only terms cached in k) against the
    compiled rhs (nothing cached) at a new time, the same time with another
    state, and a time met before: the same numbers."""
    from adaptive_hinf._stiff import DERIV_SIGNATURE
    from adaptive_hinf.simulate import compiled_loop

    s = make()
    loop = compiled_loop(s.system, s.params or None, True)[0]
    loop.prepare_integrator()
    loop.module.deriv.compile(DERIV_SIGNATURE.args)
    k = loop.fresh_constants(1e9)
    rng = np.random.default_rng(7)
    x0 = np.asarray(s.initial_state, dtype=float)
    points = [(0.3, x0), (0.3, x0 + 0.01 * rng.normal(size=x0.size)), (1.7, x0), (0.3, x0)]
    for t, x in points:
        dx = np.empty(x.size)
        loop.module.deriv(t, x, k, dx)
        np.testing.assert_array_equal(dx, loop.rhs(t, x, loop.fresh_constants(1e9)))
    if loop.time_slots:
        assert k[-loop.time_slots] == 0.3   # the last time computed
