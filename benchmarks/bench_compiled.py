"""The whole integration compiled (``integrator='compiled'``) against scipy's
``odeint`` on the compiled right-hand side (``integrator='numba'``), side by
side in one process.

Section 1, one run of every paper scenario and gallery task over its horizon
(2001 samples), whole ``simulate`` calls, the median of ``--repeat``
interleaved runs of

(n0) ``integrator='numba'`` as before the compiled integration existed: the
     loop fused and its module written at every call (the cache of compiled
     loops emptied before each call);
(n)  ``integrator='numba'`` with that cache (the loop compiled once);
(c)  ``integrator='compiled'``;

their ratios n0/c and n/c, the evaluations of the right-hand side, and the
largest state error of the ``odeint`` path at its defaults (``simulate``'s
default, ``integrator='odeint'``: the same LSODA as (n)) and of (c) against
Radau at rtol 1e-10, atol 1e-12 on the same fused right-hand side.

Section 2: the 1000 s horizon of every paper scenario on (c) and (n) (median
of ``--repeat-long`` runs).

Section 3 (skip with ``--no-ensemble``): Monte-Carlo sweeps of the
cart-pendulum (Case 1, rho = 1, T = 20 s, the default perturbation table):
``sweep.monte_carlo(..., workers=2)`` as before (``engine='pool'``) on
``--mc-pool`` runs, against ``engine='ensemble'`` on ``--mc-runs`` runs (each
run's values written into one compiled loop, and every run built by its
factory), per-run times and their ratios, the part of the compiled
integration, and the peak memory (tracemalloc, this process) of the ensemble
sweep.  Then the floor that no integrator making as many evaluations could
beat: the ensemble's runs integrated again (the runs that reached the horizon)
side by side with the loop's right-hand side alone, called as many times as
each run's integration called it and at as many new times (one per step
tried), over all cores, with nothing else between the calls; and the same
integration on one core, beside the part of an ensemble run spent in Python
(on one core, however many the machine has).

Section 4 (skip with ``--no-gallery``): the gallery's tasks whose factories
declare loop constants (:func:`adaptive_hinf.scenario.loop_keywords`), a
Monte-Carlo of ``--gallery-runs`` runs on ``engine='ensemble'`` drawing every
loop constant (each component uniform within a quarter of the largest of the
default's components around the default), each run's values written into
one compiled loop against every run built by its factory (best of 3 each,
interleaved).

    python benchmarks/bench_compiled.py [--repeat 7] [--repeat-long 3]
        [--mc-runs 1000] [--mc-pool 1000] [--gallery-runs 256] [--no-single]
        [--no-long] [--no-ensemble] [--no-gallery] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import tracemalloc
import warnings

import numpy as np
from scipy.integrate import solve_ivp

import adaptive_hinf as ah
from adaptive_hinf._compiled import CompiledLoop, numba_available
from adaptive_hinf._errors import K_BUDGET, K_COUNT
from adaptive_hinf._fused import fuse

SIM = sys.modules["adaptive_hinf.simulate"]


def loops(only):
    out = {name: ah.paper.SCENARIOS[name]() for name in ah.paper.SCENARIOS}
    out.update({f"gallery: {name}": ah.gallery.scenario(name) for name in ah.gallery.SCENARIOS})
    if only:
        out = {k: v for k, v in out.items() if any(o in k for o in only)}
    return out


def radau(s, tp):
    fused, _ = fuse(s.system)
    sol = solve_ivp(fused.rhs, (tp[0], tp[-1]), s.initial_state, method="Radau", t_eval=tp,
                    rtol=1e-10, atol=1e-12)
    return sol.y


def timed(fn):
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def single_runs(repeat, only):
    print("1. One run, whole simulate calls: median wall time [ms] of "
          f"{repeat} interleaved runs")
    print(f"{'loop':34s} {'(n0)':>7s} {'(n)':>7s} {'(c)':>7s} {'n0/c':>5s} {'n/c':>5s} "
          f"{'evals n':>8s} {'evals c':>8s} {'err odeint':>10s} {'err c':>9s}")
    worst = []
    for label, s in loops(only).items():
        tp = np.linspace(0.0, s.T, 2001)
        x0 = s.initial_state
        ah.simulate(s.system, tp, x0, integrator="numba")        # compile beforehand
        ah.simulate(s.system, tp, x0, integrator="compiled")
        def before(s=s, tp=tp, x0=x0):
            SIM._LOOPS.clear()
            SIM._STRUCTURES.clear()
            return ah.simulate(s.system, tp, x0, integrator="numba")

        ways = {
            "n0": before,
            "n": lambda s=s, tp=tp, x0=x0: ah.simulate(s.system, tp, x0, integrator="numba"),
            "c": lambda s=s, tp=tp, x0=x0: ah.simulate(s.system, tp, x0, integrator="compiled"),
        }
        times: dict = {k: [] for k in ways}
        last = {}
        for _ in range(repeat):
            for key, fn in ways.items():
                dt, last[key] = timed(fn)
                times[key].append(dt)
        med = {k: statistics.median(v) for k, v in times.items()}
        ref = radau(s, tp)
        default = ah.simulate(s.system, tp, x0)
        e_default = float(np.abs(default.states - ref).max())
        e_c = float(np.abs(last["c"].states - ref).max())
        worst.append((label, med["n0"] / med["c"], med["n"] / med["c"], e_c <= e_default))
        print(f"{label:34s} {med['n0'] * 1e3:7.2f} {med['n'] * 1e3:7.2f} {med['c'] * 1e3:7.2f} "
              f"{med['n0'] / med['c']:5.1f} {med['n'] / med['c']:5.1f} "
              f"{last['n'].rhs_evaluations:8d} {last['c'].rhs_evaluations:8d} "
              f"{e_default:10.2e} {e_c:9.2e}{'' if e_c <= e_default else '  (c) less accurate'}",
              flush=True)
    r0 = [w[1] for w in worst]
    r1 = [w[2] for w in worst]
    print(f"smallest n0/c {min(r0):.1f} ({worst[int(np.argmin(r0))][0]}), smallest n/c "
          f"{min(r1):.1f} ({worst[int(np.argmin(r1))][0]}); (c) as accurate as odeint on "
          f"{sum(w[3] for w in worst)} of {len(worst)}")


def long_horizons(repeat):
    print(f"\n2. 1000 s horizons of the paper scenarios: median of {repeat} runs [s]")
    print(f"{'scenario':34s} {'(n)':>8s} {'(c)':>8s} {'n/c':>5s} {'evals c':>8s}")
    for name in ah.paper.SCENARIOS:
        s = ah.paper.SCENARIOS[name]()
        ah.simulate(s.system, 1.0, s.initial_state, integrator="compiled")
        ah.simulate(s.system, 1.0, s.initial_state, integrator="numba")
        tn, tc = [], []
        for _ in range(repeat):
            dt, _r = timed(lambda s=s: ah.simulate(s.system, 1000.0, s.initial_state,
                                                   integrator="numba"))
            tn.append(dt)
            dt, rc = timed(lambda s=s: ah.simulate(s.system, 1000.0, s.initial_state,
                                                   integrator="compiled"))
            tc.append(dt)
        mn, mc = statistics.median(tn), statistics.median(tc)
        print(f"{name:34s} {mn:8.3f} {mc:8.3f} {mn / mc:5.1f} {rc.rhs_evaluations:8d}",
              flush=True)


def ensemble(runs, pool_runs):
    print("\n3. Monte-Carlo of cart_pendulum_case1_rho1 (T = 20 s, default perturbations)")
    from adaptive_hinf.sweep import _ensemble

    s = ah.paper.SCENARIOS["cart_pendulum_case1_rho1"]()
    ah.sweep.monte_carlo(s, 4, seed=0, progress=False, engine="ensemble")   # compile
    dt_pool, pool = timed(lambda: ah.sweep.monte_carlo(s, pool_runs, seed=0, workers=2,
                                                      progress=False, engine="pool"))

    def ens():
        return ah.sweep.monte_carlo(s, runs, seed=0, progress=False, engine="ensemble")

    tracemalloc.start()
    dt_ens, res = timed(ens)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    dt_ens = min(dt_ens, timed(ens)[0])
    floor = evaluations_floor(s, runs)
    derive = _ensemble.derive
    _ensemble.derive = lambda tasks, names: None       # every run built by the factory
    try:
        dt_built = min(timed(ens)[0], timed(ens)[0])
    finally:
        _ensemble.derive = derive
    per_pool, per_ens, per_built = dt_pool / pool_runs, dt_ens / runs, dt_built / runs
    integration = float(np.mean([r["wall_time_s"] for r in res.records]))
    evals = float(np.mean([r["rhs_evaluations"] for r in res.records]))
    print(f"pool (workers=2), {pool_runs} runs: {dt_pool:.2f} s, {per_pool * 1e3:.2f} ms/run")
    print(f"ensemble, {runs} runs, each run's values written into one compiled loop: "
          f"{dt_ens:.2f} s (best of 2), {per_ens * 1e3:.2f} ms/run; ratio "
          f"{per_pool / per_ens:.1f}; peak traced memory {peak / 2**20:.0f} MiB")
    print(f"ensemble, {runs} runs, every run built by its factory: {dt_built:.2f} s (best "
          f"of 2), {per_built * 1e3:.2f} ms/run; ratio {per_pool / per_built:.1f}")
    print(f"of which the compiled integration over all cores: {integration * 1e3:.2f} ms/run "
          f"({evals:.0f} evaluations a run on average): ratio {per_pool / integration:.1f} "
          "if nothing else took time")
    same = [i for i in range(min(pool_runs, runs))
            if res.records[i]["success"] == pool.records[i]["success"]]
    print(f"records with the same outcome in both: {len(same)} of {min(pool_runs, runs)}")
    n_ok, t_int, t_rhs, t_one, cores = floor
    print(f"the {n_ok} runs that reached the horizon integrated again (best of 3): "
          f"{t_int * 1e3:.2f} ms/run; the right-hand side alone, as many evaluations at "
          f"as many new times, over all cores: {t_rhs * 1e3:.2f} ms/run "
          f"({t_rhs / t_int:.0%} of the integration): ratio {per_pool / t_rhs:.1f} at "
          "most, with no solver and no Python")
    print(f"the same integration on one core: {t_one * 1e3:.2f} ms/run ({t_one / t_int:.2f} "
          f"times the {cores} cores' time); the rest of an ensemble run, "
          f"in Python on one core however many there are: {(per_ens - integration) * 1e3:.2f} "
          "ms/run")


def gallery_ensembles(runs):
    print(f"\n4. Monte-Carlo of the gallery's tasks with loop constants ({runs} runs, "
          "loop constants drawn, engine='ensemble'): ms/run, best of 3")
    from adaptive_hinf.sweep import _ensemble

    print(f"{'task':22s} {'keywords':28s} {'written':>8s} {'built':>8s} {'ratio':>6s}")
    derive = _ensemble.derive
    for name in ah.gallery.SCENARIOS:
        s = ah.gallery.scenario(name)
        keywords = ah.scenario.loop_keywords(ah.sweep._runs.load_factory(s.recipe[0]))
        if not keywords:
            continue
        base = s.recipe[1]
        perturb = {}
        for key in keywords:           # within a quarter of the default's largest component
            value = np.asarray(base[key], dtype=float)
            w = 0.25 * np.abs(value).max()
            perturb[key] = ah.sweep.Uniform((value - w).tolist(), (value + w).tolist())

        def study(s=s, perturb=perturb):
            return ah.sweep.monte_carlo(s, runs, seed=0, perturb=perturb,
                                        progress=False, engine="ensemble")
        study()                                            # compile
        written, built = [], []
        try:
            for _ in range(3):
                _ensemble.derive = derive
                written.append(timed(study)[0] / runs)
                _ensemble.derive = lambda tasks, names: None
                built.append(timed(study)[0] / runs)
        finally:
            _ensemble.derive = derive
        print(f"{name:22s} {', '.join(perturb):28s} {min(written) * 1e3:8.2f} "
              f"{min(built) * 1e3:8.2f} {min(built) / min(written):6.1f}")


def _evaluations_kernel():
    from numba import njit, prange

    @njit(parallel=True)
    def evaluate(deriv, ts, xs, ks, counts, tries):
        nt, n = xs.shape[1], xs.shape[2]
        for r in prange(xs.shape[0]):
            e, a = counts[r], max(tries[r], 1)
            dx = np.empty(n)
            x = np.empty(n)
            for j in range(e):
                m = j * a // e                   # the step tried this evaluation belongs to
                i = m * (nt - 1) // a
                for c in range(n):
                    x[c] = xs[r, i, c]
                deriv(ts[0] + (ts[nt - 1] - ts[0]) * m / a, x, ks[r], dx)

    return evaluate


def evaluations_floor(s, runs):
    """The ensemble's runs (captured from one sweep) integrated again, the
    right-hand side alone as often, and the integration on one core, the best
    of 3 interleaved calls of each: (runs compared, seconds a run for each,
    the cores)."""
    import numba

    captured = []
    integrate_many = CompiledLoop.integrate_many

    def capture(self, ts, x0s, ks, rtol, atol, max_step=np.inf):
        captured.append((self, ts.copy(), x0s.copy(), ks.copy(), rtol, atol))
        return integrate_many(self, ts, x0s, ks, rtol, atol, max_step)

    CompiledLoop.integrate_many = capture
    try:
        ah.sweep.monte_carlo(s, runs, seed=0, progress=False, engine="ensemble")
    finally:
        CompiledLoop.integrate_many = integrate_many
    evaluate = _evaluations_kernel()
    threads = numba.get_num_threads()

    def on_one_core(loop, ts, x0s, ks, rtol, atol):
        numba.set_num_threads(1)
        try:
            loop.integrate_many(ts, x0s, ks.copy(), rtol, atol)
        finally:
            numba.set_num_threads(threads)

    n_ok, t_int, t_rhs, t_one = 0, 0.0, 0.0, 0.0
    for loop, ts, x0s, ks, rtol, atol in captured:
        k_run = ks.copy()
        xs, infos, _ = loop.integrate_many(ts, x0s, k_run, rtol, atol)
        ok = infos[:, 0] == 0.0
        counts = (k_run[ok, K_COUNT] - ks[ok, K_COUNT]).astype(np.int64)
        tries = (infos[ok, 1] + infos[ok, 4]).astype(np.int64)
        k_rhs = ks[ok].copy()
        k_rhs[:, K_BUDGET] = np.inf
        args = (loop.module._deriv_fn, ts, np.ascontiguousarray(xs[ok]), k_rhs, counts, tries)
        evaluate(*args)                          # compile (not timed)
        best = [np.inf] * 3                      # all cores, the rhs alone, one core
        for _ in range(3):                       # interleaved, the best of 3 of each
            for i, (fn, fn_args) in enumerate((
                    (loop.integrate_many, (ts, x0s, ks.copy(), rtol, atol)),
                    (evaluate, args),
                    (on_one_core, (loop, ts, x0s, ks, rtol, atol)))):
                start = time.perf_counter()
                fn(*fn_args)
                best[i] = min(best[i], time.perf_counter() - start)
        n_ok += int(ok.sum())
        t_int += best[0] * ok.mean()             # the share of the runs compared
        t_rhs += best[1]
        t_one += best[2] * ok.mean()
    runs_ok = max(n_ok, 1)
    return n_ok, t_int / runs_ok, t_rhs / runs_ok, t_one / runs_ok, threads


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--repeat-long", type=int, default=3)
    ap.add_argument("--mc-runs", type=int, default=1000)
    ap.add_argument("--mc-pool", type=int, default=1000)
    ap.add_argument("--gallery-runs", type=int, default=256)
    ap.add_argument("--no-ensemble", action="store_true")
    ap.add_argument("--no-gallery", action="store_true")
    ap.add_argument("--no-long", action="store_true")
    ap.add_argument("--no-single", action="store_true")
    ap.add_argument("--only", nargs="*", default=[])
    args = ap.parse_args()
    if not numba_available():
        raise SystemExit("numba is not installed: pip install 'adaptive_hinf[fast]'")
    warnings.simplefilter("ignore")
    if not args.no_single:
        single_runs(args.repeat, args.only)
    if not args.no_long:
        long_horizons(args.repeat_long)
    if not args.no_ensemble:
        ensemble(args.mc_runs, args.mc_pool)
    if not args.no_gallery:
        gallery_ensembles(args.gallery_runs)


if __name__ == "__main__":
    main()
