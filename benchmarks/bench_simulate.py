"""Cost of one closed-loop simulation, several ways, side by side in one process.

For each paper scenario:

(a) ``control.input_output_response`` with python-control's default solver (RK45);
(b) the same with the toolbox's solver choice (LSODA, rtol 1e-6, atol 1e-9);
(z) ``simulate``'s default path before the compiled loop (the target's
    baseline): the fused right-hand side calling the blocks' functions
    (``fuse(..., inline=False)``) under ``solve_ivp`` (LSODA, rtol 1e-6, atol
    1e-9), the outputs one sample at a time;
(c) ``adaptive_hinf.simulate(..., integrator='solve_ivp')``: the fused
    right-hand side under ``solve_ivp`` (LSODA, rtol 1e-6, atol 1e-9), which is
    python-control's trajectory to the last bit;
(e) ``adaptive_hinf.simulate`` by default: the same fused right-hand side under
    scipy's ``odeint`` (the same LSODA, its stepping loop compiled), at rtol 2e-7,
    atol 1e-9, where its state error against a Radau reference is no larger
    than (c)'s (``--accuracy`` prints both);
(d) a right-hand side fused by hand in this file with plain ``math`` scalars,
    integrated by ``scipy.integrate.solve_ivp`` as (c), plus the same outputs
    recomputed at the 2001 samples.

Times are whole calls (integration plus outputs at the samples); the median of
``--repeat`` runs is reported, and the ratios z/e, c/e, c/d, a/c, b/c are ratios of
medians measured in the same process.  Then a 1000 s horizon with (e), and the
peak memory (tracemalloc) of one (e) run.

    python benchmarks/bench_simulate.py [--repeat 5] [--repeat-default 5] [--accuracy]

``--repeat-default`` sets the repeats of (a) alone, whose Genesio-Tesi runs need
millions of evaluations: (a) stops after ``--max-default-evals`` and its time
and ratio are then reported as lower bounds (">").  ``--accuracy`` adds, per
scenario, the largest state error of (c) and (e) against Radau at rtol 1e-10,
atol 1e-12 on the same fused right-hand side.

A last section (alone with ``--composition-only``) measures loops wired by hand
with ``control.interconnect`` from the toolbox's blocks and python-control's own,
on the cart-pendulum of Case 1, rho = 0.3, 20 s: a ``ct.tf`` actuator lag 50/(s+50);
the same with a ``ct.summing_junction`` adding a sensor offset (a constant 0.01 rad
made by a ``ct.ss`` block with one state) to the measured angle; and the same with
a foreign ``ct.nlsys`` dead zone (width 0.05 N) before the lag.  Each is simulated
by ``ah.simulate`` (the ``solve_ivp`` path) and by ``control.input_output_response``
with the same solver settings (medians of ``--repeat`` interleaved runs), and the
cost of one evaluation of the fused right-hand side is timed (``timeit``: one call
at each of 200 states of the trajectory, median of 9 rounds interleaved over the
loops) against the toolbox-only loop's.

A section on the plants of one's own (alone with ``--own-plants-only``): a
pendulum arm with a changing payload written as plain module-level Python
``f(X, t)``, ``g(X, t)`` and bounds (the plant of notebook 08, section 6), and
every gallery task, each run by ``simulate`` on its Python right-hand side
(``integrator='odeint'``), on its compiled right-hand side under ``odeint``
(``integrator='numba'``) and with the whole integration compiled
(``integrator='compiled'``), compiled beforehand (the compile time is reported
apart), medians of ``--repeat`` interleaved runs and their ratios.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import tempfile
import time
import tracemalloc

import control as ct
import numpy as np
from scipy.integrate import solve_ivp

import adaptive_hinf as ah
from adaptive_hinf._compiled import numba_available

DEFAULT_METHOD = ah.config.defaults["simulate.method"]
SETTINGS = dict(rtol=ah.config.defaults["simulate.rtol"], atol=ah.config.defaults["simulate.atol"])
NUMBA = numba_available()


# --- (d) hand-fused right-hand sides, written from the paper's equations ----

def hand_cart(s):
    """Cart-pendulum, Theorem 1: returns rhs(t, x) and outputs(t, x)."""
    d = s.design
    K0, K1 = d["K"]
    p0, p1 = d["P"][1]                    # B^T P = last row of P
    ur_gain = 1.0 / (2.0 * d["r"])
    gamma = d["gamma"]
    d1, d2 = d["delta"]
    s1, s2 = d["sigma"]
    ell, G, mmax = 0.3, 9.8, 1.1
    decay = -s.blocks["disturbance"].params["disturbance.decay"]
    w_r = math.pi / 3.0

    def loop(t, x1, x2, a):
        sn, cs = math.sin(x1), math.cos(x1)
        mc = 1.0 + 0.1 * math.sin(2.0 * t)
        mp = 0.15 + (t * t + 2.0 * t + 0.1) / (t ** 3 + 1.5 * t * t + 3.0 * t + 1.0)
        eta = mp / (mc + mp)
        den = ell * (4.0 / 3.0 - eta * cs * cs)
        f = (G * sn - eta * ell * x2 * x2 * sn * cs) / den
        g = cs / ((mc + mp) * den)
        sr, cr = math.sin(w_r * t), math.cos(w_r * t)
        yr, yr1, yr2 = 0.12 * sr, 0.12 * w_r * cr, -0.12 * w_r * w_r * sr
        dist = 2.0 * math.exp(decay * t) * math.sin(5.0 * t)
        e1, e2 = x1 - yr, x2 - yr1
        sv = p0 * e1 + p1 * e2
        L = 0.75 * G / ell * abs(sn) + 0.75 * x2 * x2 * abs(sn * cs)
        phi = 2.25 * abs(sn) * cs * cs * (G / ell + x2 * x2 * abs(cs))
        M = L - yr2 + K0 * e1 + K1 * e2
        um = M * M * sv / (abs(M * sv) + d1 * math.exp(-s1 * t))
        w = abs(phi) * abs(sv)
        ua = a * a * phi * phi * sv / (w * a + d2 * math.exp(-s2 * t))
        b = 3.0 * cs / (8.0 * ell * mmax)
        u = -(um + ua + ur_gain * sv) / b
        return f, g, u, dist, w, sv, (yr, yr1, yr2)

    def rhs(t, x):
        x1, x2, a = x
        f, g, u, dist, w, _, _ = loop(t, x1, x2, a)
        return np.array([x2, f + g * u + dist, gamma * w])

    def outputs(t, x):
        x1, x2, a = x
        _, _, u, dist, w, sv, yr = loop(t, x1, x2, a)
        return np.array([x1, x2, *yr, dist, u, sv, w, a])

    return rhs, outputs


def hand_genesio_tesi(s):
    """Genesio-Tesi, Theorem 2: returns rhs(t, x) and outputs(t, x)."""
    d = s.design
    K0, K1, K2 = d["K"]
    p0, p1, p2 = d["P"][2]
    gamma = d["gamma"]
    d1, d2 = d["delta"]
    s1, s2 = d["sigma"]

    def loop(t, y1, y2, y3, x1, x2, x3, a):
        st = math.sin(t)
        f = -6.0 * st * y1 - 2.0 * (1.0 + math.cos(t)) * y2 - (1.2 - st) * y3 + y1 * y1
        x3dot = -6.0 * x1 - 2.92 * x2 - 1.2 * x3 + x1 * x1
        dist = 0.5 * math.sin(2.0 * t)
        e1, e2, e3 = y1 - x1, y2 - x2, y3 - x3
        sv = p0 * e1 + p1 * e2 + p2 * e3
        M = y1 * y1 - x3dot + K0 * e1 + K1 * e2 + K2 * e3
        um = M * M * sv / (abs(M * sv) + d1 * math.exp(-s1 * t))
        pp = y1 * y1 + y2 * y2 + y3 * y3 + 1.0
        w = math.sqrt(pp) * abs(sv)
        ua = a * a * pp * sv / (w * a + d2 * math.exp(-s2 * t))
        u = -(um + ua)
        return f, x3dot, u, dist, w, sv

    def rhs(t, x):
        y1, y2, y3, x1, x2, x3, a = x
        f, x3dot, u, dist, w, _ = loop(t, y1, y2, y3, x1, x2, x3, a)
        return np.array([y2, y3, f + u + dist, x2, x3, x3dot, gamma * w])

    def outputs(t, x):
        y1, y2, y3, x1, x2, x3, a = x
        _, x3dot, u, dist, w, sv = loop(t, y1, y2, y3, x1, x2, x3, a)
        return np.array([y1, y2, y3, x1, x2, x3, x3dot, dist, u, sv, w, a])

    return rhs, outputs


def run_hand(s, T):
    rhs, outputs = (hand_cart if s.name.startswith("cart") else hand_genesio_tesi)(s)
    tp = np.linspace(0.0, T, 2001)
    count = 0

    def counted(t, x):
        nonlocal count
        count += 1
        return rhs(t, x)

    sol = solve_ivp(counted, (0.0, T), s.initial_state, method=DEFAULT_METHOD, t_eval=tp,
                    **SETTINGS)
    y = np.array([outputs(t, sol.y[:, i]) for i, t in enumerate(sol.t)]).T
    return sol.y, y, count


# --- (a), (b), (c) ----------------------------------------------------------

class TooManyEvaluations(Exception):
    pass


def run_control(s, T, method, max_evals=None):
    system = s.system
    original = system._rhs
    count = 0

    def counted(t, x, u):
        nonlocal count
        count += 1
        if max_evals is not None and count > max_evals:
            raise TooManyEvaluations(count)
        return original(t, x, u)

    system._rhs = counted
    try:
        tp = np.linspace(0.0, T, 2001)
        kw = {} if method is None else dict(solve_ivp_method=method, solve_ivp_kwargs=SETTINGS)
        r = ct.input_output_response(system, tp, 0, s.initial_state, **kw)
    finally:
        del system._rhs
    return r.states, np.asarray(r.outputs), count


def run_toolbox(s, T, integrator="solve_ivp"):
    r = ah.simulate(s.system, np.linspace(0.0, T, 2001), s.initial_state,
                    integrator=integrator)
    return r.states, np.asarray(r.outputs), r.rhs_evaluations


def run_before(s, T):
    """``simulate``'s default path before the compiled loop: the blocks' functions
    called from the fused rhs (not written out), ``solve_ivp`` (LSODA, rtol 1e-6,
    atol 1e-9), then the outputs one sample at a time."""
    from adaptive_hinf._fused import fuse
    fused, _ = fuse(s.system, inline=False)
    tp = np.linspace(0.0, T, 2001)
    sol = solve_ivp(fused.rhs, (0.0, T), s.initial_state, method=DEFAULT_METHOD, t_eval=tp,
                    **SETTINGS)
    y = np.empty((s.system.noutputs, tp.size))
    for i, t in enumerate(sol.t):
        y[:, i] = fused.outputs(t, sol.y[:, i])
    return sol.y, y, fused.counter.count


def radau_reference(s, T):
    """States at 2001 samples by Radau, rtol 1e-10, atol 1e-12, on the fused rhs."""
    from adaptive_hinf._fused import fuse
    fused, _ = fuse(s.system)
    sol = solve_ivp(fused.rhs, (0.0, T), s.initial_state, method="Radau",
                    t_eval=np.linspace(0.0, T, 2001), rtol=1e-10, atol=1e-12)
    return sol.y


def _ways():
    """(key, label, runner(s, T)) of the ways timed side by side, (a) apart."""
    ways = [("z", "(z) before", run_before),
            ("c", "(c) solve_ivp", lambda s, T: run_toolbox(s, T, "solve_ivp")),
            ("e", "(e) odeint", lambda s, T: run_toolbox(s, T, "odeint"))]
    if NUMBA:
        ways.append(("f", "(f) numba", lambda s, T: run_toolbox(s, T, "numba")))
    ways += [("b", "(b) ct LSODA", lambda s, T: run_control(s, T, DEFAULT_METHOD)),
             ("d", "(d) hand-fused", run_hand)]
    return ways


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--repeat-default", type=int, default=5,
                    help="repeats of (a), python-control's default solver")
    ap.add_argument("--max-default-evals", type=int, default=2_000_000,
                    help="stop (a) after this many evaluations and report a lower bound")
    ap.add_argument("--scenario", action="append", choices=list(ah.paper.SCENARIOS))
    ap.add_argument("--long", type=float, default=1000.0, help="long horizon (s)")
    ap.add_argument("--accuracy", action="store_true",
                    help="also the state errors of (c) and (e) against Radau at rtol 1e-10")
    ap.add_argument("--composition-only", action="store_true",
                    help="run the section on python-control blocks in the loop alone")
    ap.add_argument("--keep-cache", action="store_true",
                    help="use the compiled loops already cached (default: a fresh cache)")
    ap.add_argument("--no-composition", action="store_true",
                    help="leave out the section on python-control blocks in the loop")
    ap.add_argument("--own-plants-only", action="store_true",
                    help="run the section on a user's plant and the gallery tasks alone")
    args = ap.parse_args()
    names = args.scenario or list(ah.paper.SCENARIOS)
    if args.composition_only:
        composition(args.repeat)
        return
    if args.own_plants_only:
        own_plants(args.repeat, args.keep_cache)
        return

    ways = _ways()
    if NUMBA and not args.keep_cache:
        # a fresh cache: the compile column is what a first run pays
        os.environ["ADAPTIVE_HINF_CACHE"] = tempfile.mkdtemp(prefix="ah_bench_cache_")
    print("Median wall time [s] of whole calls (integration + outputs at 2001 samples), "
          "right-hand-side evaluations in brackets")
    print(f"{'scenario':28s} {'(a) ct RK45':>18s} "
          + " ".join(f"{label:>16s}" for _, label, _ in ways)
          + (f" {'compile':>8s} {'z/f':>6s} {'c/f':>6s}" if NUMBA else "")
          + f" {'z/e':>6s} {'c/e':>6s} {'c/d':>6s} {'a/c':>7s} {'b/c':>6s} {'max|c-b|':>9s} "
          f"{'max|e-c|':>9s}")
    errors = {}
    for name in names:
        s = ah.paper.scenario(name)
        T = s.T
        # interleave the ways so that machine load hits them alike
        runs: dict = {key: [] for key, _, _ in ways}
        compile_s = 0.0
        if NUMBA:   # the one-time cost, apart from the timed runs
            compile_s = ah.simulate(s.system, s.T, s.initial_state,
                                    integrator="numba").compile_time_s
        for _ in range(args.repeat):
            for key, _, fn in ways:
                start = time.perf_counter()
                res = fn(s, T)
                runs[key].append((time.perf_counter() - start, res))
        ta, capped = [], False
        for _ in range(args.repeat_default):
            start = time.perf_counter()
            try:
                res = run_control(s, T, None, args.max_default_evals)
            except TooManyEvaluations:
                res, capped = (None, None, args.max_default_evals), True
            ta.append((time.perf_counter() - start, res))
            if capped:
                break
        runs["a"] = ta or [(math.nan, (None, None, 0))]   # --repeat-default 0: no (a)
        med = {k: statistics.median(t for t, _ in v) for k, v in runs.items()}
        last = {k: v[-1][1] for k, v in runs.items()}
        gt = ">" if capped else " "
        diff_cb = float(np.abs(last["c"][0] - last["b"][0]).max())
        diff_ec = float(np.abs(last["e"][0] - last["c"][0]).max())
        cells = " ".join(f"{med[k]:6.3f} [{last[k][2]:7d}]" for k, _, _ in ways)
        fcols = (f" {compile_s:8.2f} {med['z'] / med['f']:6.2f} {med['c'] / med['f']:6.2f}"
                 if NUMBA else "")
        print(f"{name:28s}{gt}{med['a']:7.1f} [{gt}{last['a'][2]:7d}] {cells}{fcols} "
              f"{med['z'] / med['e']:6.2f} {med['c'] / med['e']:6.2f} "
              f"{med['c'] / med['d']:6.2f} "
              f"{gt}{med['a'] / med['c']:6.0f} {med['b'] / med['c']:6.1f} "
              f"{diff_cb:9.1e} {diff_ec:9.1e}", flush=True)
        if args.accuracy:
            ref = radau_reference(s, T)
            errors[name] = {k: float(np.abs(last[k][0] - ref).max())
                            for k in ("c", "e", "f") if k in last}

    if args.accuracy:
        print("\nLargest state error against Radau (rtol 1e-10, atol 1e-12) over the 2001 "
              "samples")
        print(f"{'scenario':28s} {'(c) solve_ivp':>14s} {'(e) odeint':>12s} {'e <= c':>7s}"
              + (f" {'(f) numba':>12s} {'f <= c':>7s}" if NUMBA else ""))
        for name, err in errors.items():
            print(f"{name:28s} {err['c']:14.2e} {err['e']:12.2e} "
                  f"{'yes' if err['e'] <= err['c'] else 'NO':>7s}"
                  + (f" {err['f']:12.2e} {'yes' if err['f'] <= err['c'] else 'NO':>7s}"
                     if NUMBA else ""))

    long_ways = ["odeint"] + (["numba"] if NUMBA else [])
    print(f"\nLong horizon T = {args.long:g} s with {' and '.join(long_ways)} (compiled "
          "beforehand): wall time of the whole call, and peak memory traced (tracemalloc) "
          "in a second run")
    for name in names:
        s = ah.paper.scenario(name)
        tp = np.linspace(0.0, args.long, 2001)
        for integ in long_ways:
            start = time.perf_counter()
            try:
                r = ah.simulate(s.system, tp, s.initial_state, integrator=integ)
                status = f"finished, {r.rhs_evaluations} rhs evaluations"
            except ah.SimulationError as err:
                status = f"stopped: {str(err).split(';')[0]}"
            wall = time.perf_counter() - start
            tracemalloc.start()
            try:   # the same run again, for its peak memory alone
                ah.simulate(s.system, tp, s.initial_state, integrator=integ)
            except ah.SimulationError:
                pass
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
            print(f"{name:28s} {integ:7s} {wall:7.2f} s  peak {peak / 2 ** 20:6.1f} MiB  "
                  f"{status}", flush=True)
    if not args.no_composition:
        print()
        composition(args.repeat)
    if NUMBA:
        print()
        own_plants(args.repeat, keep_cache=True)


# --- a plant of one's own, and the gallery, compiled against the Python path ---

# numba compiles what the functions read: floats at module level, not a dict
ARM_INERTIA, ARM_MOMENT, ARM_REACH, ARM_FRICTION, GRAVITY = 0.02, 0.05, 0.4, 0.05, 9.81
ARM_I_NOM = ARM_INERTIA + 0.5 * ARM_REACH ** 2
ARM_I_MAX = ARM_INERTIA + 0.6 * ARM_REACH ** 2
ARM_THETA0 = (-(ARM_MOMENT + 0.5 * ARM_REACH) * GRAVITY / ARM_I_NOM, -ARM_FRICTION / ARM_I_NOM)


def arm_payload(t):
    return 0.5 + 0.1 * math.sin(0.5 * t)


def arm_f(X, t):
    inertia = ARM_INERTIA + arm_payload(t) * ARM_REACH * ARM_REACH
    torque = (ARM_MOMENT + arm_payload(t) * ARM_REACH) * GRAVITY
    return -(torque * math.sin(X[0]) + ARM_FRICTION * X[1]) / inertia


def arm_g(X, t):
    return 1.0 / (ARM_INERTIA + arm_payload(t) * ARM_REACH * ARM_REACH)


def arm_L(X):
    return abs(ARM_THETA0[0] * math.sin(X[0]) + ARM_THETA0[1] * X[1])


def arm_phi(X):
    return np.array([math.sin(X[0]), X[1]])


def arm_b(X):
    return 1.0 / ARM_I_MAX


def arm_scenario():
    """The pendulum arm of notebook 08, section 6, as a loop of plain Python functions."""
    K = ah.design.hurwitz_gain(2, [-2.0, -3.0])
    A, (_, B) = ah.design.closed_loop_matrix(K), ah.design.companion(2)
    P = ah.design.solve_riccati_inequality(A, B, 100.0 * np.eye(2), 0.5, 0.25)
    loop = ah.closed_loop(
        plant=ah.control_affine_plant(arm_f, arm_g, n=2),
        reference=ah.sinusoid_reference(0.8, 0.5, 2),
        disturbance=ah.sinusoid_disturbance(0.5, 3.0),
        controller=ah.hinf_controller(ah.UncertaintyBounds(arm_L, arm_phi, arm_b, 2), K, P,
                                      r=0.25),
        adaptation=ah.adaptation_law(1.0))
    return loop, ah.initial_state(loop, {"plant": [0.2, 0.0]}), 20.0


def own_plants(repeat, keep_cache=False):
    """A user's plant and every gallery task: Python path against compiled."""
    if not keep_cache:
        os.environ["ADAPTIVE_HINF_CACHE"] = tempfile.mkdtemp(prefix="ah_bench_cache_")
    loops = {"own plant (plain Python)": arm_scenario()}
    for name in ah.gallery.SCENARIOS:
        s = ah.gallery.scenario(name)
        loops[f"gallery: {name}"] = (s.system, s.initial_state, s.T)
    print("A plant of one's own and the gallery tasks: median wall time [s] of whole calls "
          f"over {repeat} interleaved runs, Python right-hand side (odeint) against the "
          "compiled right-hand side under odeint (numba) and the whole integration compiled "
          "(compiled)")
    print(f"{'loop':34s} {'compile':>8s} {'python':>8s} {'numba':>8s} {'compiled':>8s} "
          f"{'p/numba':>7s} {'p/comp':>7s} {'max|diff|':>9s}")
    for label, (system, x0, T) in loops.items():
        tp = np.linspace(0.0, T, 2001)
        first = ah.simulate(system, tp, x0, integrator="numba")
        if first.integrator != "numba":
            print(f"{label:34s} not compiled")
            continue
        first_c = ah.simulate(system, tp, x0, integrator="compiled")
        times: dict = {"odeint": [], "numba": [], "compiled": []}
        last = {}
        for _ in range(repeat):
            for integ in times:
                start = time.perf_counter()
                last[integ] = ah.simulate(system, tp, x0, integrator=integ)
                times[integ].append(time.perf_counter() - start)
        med = {k: statistics.median(v) for k, v in times.items()}
        diff = float(max(np.abs(last[k].states - last["odeint"].states).max()
                         for k in ("numba", "compiled")))
        print(f"{label:34s} {first.compile_time_s + first_c.compile_time_s:8.2f} "
              f"{med['odeint']:8.3f} {med['numba']:8.3f} {med['compiled']:8.3f} "
              f"{med['odeint'] / med['numba']:7.1f} {med['odeint'] / med['compiled']:7.1f} "
              f"{diff:9.1e}", flush=True)


# --- python-control's blocks in the loop ------------------------------------

def _dead_zone(t, x, u, params):
    w = params["width"]
    v = u[0]
    return np.array([0.0 if abs(v) < w else v - math.copysign(w, v)])


def composition_loops():
    """name -> (system, initial state): the toolbox-only loop and three loops
    with python-control blocks, Case 1, rho = 0.3."""
    import warnings
    s = ah.paper.cart_pendulum_scenario(1, 0.3)
    b = s.blocks
    loops = {"toolbox blocks only": (s.system, s.initial_state)}
    base = [b["plant"], b["reference"], b["disturbance"], b["controller"], b["adaptation"]]
    common = ([["plant.d", "disturbance.d"], ["controller.alpha_hat", "adaptation.alpha_hat"],
               ["adaptation.phi_s_norm", "controller.phi_s_norm"]]
              + [[f"controller.yr[{k}]", f"reference.yr[{k}]"] for k in range(3)])
    direct = [[f"controller.x[{i}]", f"plant.x[{i}]"] for i in range(2)]
    offset = [["sj.a", "plant.x[0]"], ["sj.b", "offset.o"], ["controller.x[0]", "sj.y"],
              ["controller.x[1]", "plant.x[1]"]]

    def lag():
        return ct.tf([50], [1, 50], name="lag", inputs="v", outputs="w")

    def offset_blocks():
        return [ct.summing_junction(inputs=["a", "b"], output="y", name="sj"),
                ct.ss([[0.0]], [[0.0]], [[1.0]], [[0.0]], inputs=["unused"], outputs=["o"],
                      states=["c"],
                      name="offset")]

    specs = {
        "ct.tf lag": ([lag()], [["lag.v", "controller.u"], ["plant.u", "lag.w"]] + direct),
        "lag + summing_junction offset": (
            [lag(), *offset_blocks()],
            [["lag.v", "controller.u"], ["plant.u", "lag.w"]] + offset),
        "lag + offset + foreign dead zone": (
            [lag(), *offset_blocks(),
             ct.nlsys(None, _dead_zone, inputs=["v"], outputs=["w"],
                      params={"width": 0.05}, name="deadzone")],
            [["deadzone.v", "controller.u"], ["lag.v", "deadzone.w"], ["plant.u", "lag.w"]]
            + offset),
    }
    for name, (extra, conns) in specs.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # controller.s unused
            loop = ct.interconnect(base + extra, connections=common + conns, inplist=[],
                                   outlist=["plant.x[0]", "plant.x[1]", "controller.u",
                                            "reference.yr[0]", "adaptation.alpha_hat"],
                                   name=name.replace(" ", "_").replace(".", "_")
                                   .replace("+", "and"))
        x0 = {"plant": [0.05, 0.0]} | ({"offset": 0.01} if "offset" in loop.syslist_index else {})
        loops[name] = (loop, ah.initial_state(loop, x0))
    return loops


def composition(repeat):
    import timeit

    from adaptive_hinf._fused import fuse
    T = 20.0
    tp = np.linspace(0.0, T, 2001)
    print("Loops with python-control blocks (cart-pendulum, Case 1, rho = 0.3, 20 s): median "
          "wall time [s] of whole calls, ah.simulate's rhs evaluations in brackets (the same "
          "solver settings, LSODA rtol 1e-6 atol 1e-9); cost of one fused rhs evaluation [us] "
          "and its ratio to the toolbox-only loop's")
    print(f"{'loop':34s} {'ct.input_output_response':>26s} {'ah.simulate':>18s} "
          f"{'speed-up':>9s} {'max|diff|':>10s} {'rhs [us]':>9s} {'rhs ratio':>9s}")
    rows = []
    for name, (loop, x0) in composition_loops().items():
        tc, ts = [], []
        for _ in range(repeat):
            start = time.perf_counter()
            rs = ah.simulate(loop, tp, x0, integrator="solve_ivp")
            ts.append(time.perf_counter() - start)
            start = time.perf_counter()
            rc = ct.input_output_response(loop, tp, 0, x0, solve_ivp_method=DEFAULT_METHOD,
                                          solve_ivp_kwargs=SETTINGS)
            tc.append(time.perf_counter() - start)
        fused, _ = fuse(loop)
        # one call at each of 200 states of the trajectory (every branch of the law)
        pts = [(float(rs.time[k]), rs.states[:, k].copy()) for k in range(0, tp.size, 10)]
        rows.append((name, statistics.median(tc), statistics.median(ts), rs.rhs_evaluations,
                     float(np.abs(rs.states - rc.states).max()), fused.rhs, pts))
    # the rhs costs in interleaved rounds, so that machine load hits every loop alike
    number, costs = 50, [[] for _ in rows]
    for _ in range(9):
        for k, row in enumerate(rows):
            rhs, pts = row[5], row[6]

            def sweep(rhs=rhs, pts=pts):
                for t, x in pts:
                    rhs(t, x)

            costs[k].append(timeit.Timer(sweep).timeit(number) / (number * len(pts)) * 1e6)
    base_cost = statistics.median(costs[0])
    for (name, mc, ms, nev, diff, _, _), cs in zip(rows, costs, strict=True):
        cost = statistics.median(cs)
        print(f"{name:34s} {mc:26.2f} {ms:9.3f} [{nev:6d}] "
              f"{mc / ms:8.1f}x {diff:10.1e} {cost:9.2f} {cost / base_cost:9.2f}", flush=True)

if __name__ == "__main__":
    main()
