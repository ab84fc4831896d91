"""The exported C controller (``adaptive_hinf.export``) against the Python sampled
controller it is written from: the cost of one sample, the size of the code,
and how closely its commands follow the simulation's, side by side in one process.

Loops: the 6 paper scenarios and the 6 gallery tasks at dt = 1 ms (the magnetic
levitation at 0.5 ms, its linear term asks for dt <= 0.86 ms), and an
output-feedback loop (the cart of Case 1, rho = 0.3, the angle alone measured,
a high-gain observer, a saturation before the hold and a lag after it, as in
``tests/test_export.py``) at 0.2 ms.  For each loop, one row:

C us     ``NAME_step`` (``double`` build) timed in C: a harness ``bench.c``
         including the generated header, compiled with the same compiler and
         ``export.C_FLAGS`` (plus -O2) together with the generated ``NAME.c``
         (two translation units, no link-time optimisation: the call is a real
         call), run as a subprocess.  It replays the first samples (at most
         1000) of a recorded trajectory of the sampled loop (y and yr as static
         tables, cycled; t = k dt), in ``--c-batches`` batches of ``--steps``
         steps, ``NAME_init`` at the start of each batch (so t restarts), timed
         with ``clock_gettime(CLOCK_MONOTONIC)``; the median per step over the
         batches.  ``C f32 us``: the same for the ``float`` build.
Py us    One step of the Python sampled controller on the same inputs: the fused
         pair (``_fused.fuse`` of the sub-interconnection the exporter writes,
         ``export._side``) ``outputs(t, x, u)`` then ``rhs(t, x, u)`` (the next
         state; it evaluates the law again, as the simulation does), the input
         vectors built beforehand, ``time.perf_counter`` around batches of
         ``--steps`` steps (``--py-batches`` of them, the garbage collector off,
         as ``timeit`` does), the median per step.
ctypes   ``CController.step`` (``export.build``): the C step called from Python,
         ctypes and its argument conversion included (not the C cost).
Py/C     ratios of the medians above, measured in the same run.
code     ``NAME.o`` compiled with ``-c`` and ``C_FLAGS`` (double build):
         ``.text*`` the sum of the ``.text`` sections (``size -A``), ``text``
         Berkeley ``size``'s text column (code plus read-only data: the default
         parameters, ``.eh_frame``); the file size of the ``.o`` when binutils'
         ``size`` is not on the PATH (the header says so).
err      ``max |u_C - u_sim| / max |u_sim|`` over T = 1.5 s:
         ``export.run_against_plant`` (the C controller in the loop with the
         toolbox's sampled plant) against ``simulate`` of ``export.sampled_loop``
         (``u_held`` when the loop has an actuator, else ``u``); for the
         ``double`` and the ``float`` builds.

Every timing is repeated ``--repeat`` times, C and Python interleaved, and the
median of the repeats' medians is printed.  The harness also sums the commands
of its first batch: the script checks the sum against the Python step's.

    python benchmarks/bench_export.py [--repeat 3] [--steps 1000] [--c-batches 200]
        [--py-batches 20] [--quick] [--only NAME ...]

``--quick`` (a smoke test): 3 loops, fewer batches, one repeat.  Without a C
compiler ($CC, cc, gcc or clang) the script prints why and stops.
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path
from string import Template

import control as ct
import numpy as np

import adaptive_hinf as ah
from adaptive_hinf._fused import fuse

T_ERR = 1.5           # horizon of the comparison of the commands [s]
MAX_TABLE = 1000      # samples of the recorded trajectory written into the harness

HARNESS = Template(r"""#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "${name}.h"

#define NS $ns
static const double Y[NS][$ny] = {
$ytab
};
static const double R[NS][$nr] = {
$rtab
};
static const double DT = $dt;

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *) a, y = *(const double *) b;
    return (x > y) - (x < y);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double) ts.tv_sec + 1e-9 * (double) ts.tv_nsec;
}

static double batch(int steps, int *failed)
{
    ${name}_state s;
    volatile double sink = 0.0;
    double sum = 0.0;
    int k;
    ${name}_init(&s, &${name}_default_params);
    for (k = 0; k < steps; ++k) {
        const int i = k % NS;
        sum += ${name}_step(&s, &${name}_default_params, (double) k * DT, Y[i], R[i]);
    }
    sink = sum;
    *failed += s.status != 0;
    return sink;
}

int main(int argc, char **argv)
{
    const int batches = argc > 1 ? atoi(argv[1]) : 200;
    const int steps = argc > 2 ? atoi(argv[2]) : 1000;
    double *per = malloc(sizeof(double) * (size_t) batches);
    double check = 0.0;
    int b, failed = 0, warm = 0;
    if (per == NULL) return 1;
    for (b = 0; b < 10; ++b) batch(steps, &warm);
    for (b = 0; b < batches; ++b) {
        const double t0 = now();
        const double sum = batch(steps, &failed);
        per[b] = (now() - t0) / steps;
        if (b == 0) check = sum;
    }
    qsort(per, (size_t) batches, sizeof(double), cmp);
    printf("%.6e %.17g %d\n", batches % 2 ? per[batches / 2]
           : 0.5 * (per[batches / 2 - 1] + per[batches / 2]), check, failed);
    free(per);
    return 0;
}
""")


def output_feedback_scenario(epsilon=ah.observers.DEFAULT_EPSILON):
    """The cart of Case 1, rho = 0.3, the angle alone measured, a high-gain
    observer, and a saturation (before the hold) and a lag (after it); as
    ``_scenario_output_feedback`` of ``tests/test_export.py``."""
    base = ah.paper.cart_pendulum_scenario(1, 0.3)
    angle = ct.ss([], [], [], [[1, 0]], inputs=2, outputs=["y[0]"], name="sensor")
    obs = ah.observers.high_gain_observer(2, epsilon, limits=[1.0, 2.0])
    blocks = {**base.blocks, "sensor": angle, "observer": obs,
              "actuator": [ah.saturation(3.5), ct.tf([50.0], [1.0, 50.0], name="lag")]}
    loop = ah.closed_loop(**blocks)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "observer": [0.05, 0.0]})
    return ah.scenario.Scenario("output_feedback", loop, x0, 2.0, (0,), blocks)


def loops(quick, only):
    """(label, scenario factory, dt) of every exported loop."""
    out = [(name, ah.paper.SCENARIOS[name], 1e-3) for name in ah.paper.SCENARIOS]
    out += [(f"gallery: {name}", lambda name=name: ah.gallery.scenario(name),
             5e-4 if name == "magnetic_levitation" else 1e-3) for name in ah.gallery.SCENARIOS]
    out.append(("output feedback (observer, sat+lag)", output_feedback_scenario, 2e-4))
    if quick:
        keep = ("cart_pendulum_case1_rho1", "gallery: magnetic_levitation", "output feedback")
        out = [row for row in out if row[0].startswith(keep)]
    if only:
        out = [row for row in out if any(o in row[0] for o in only)]
    return out


def machine(cc):
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as f:
            names = [line.split(":", 1)[1].strip() for line in f if line.startswith("model name")]
        if names:
            cpu = f"{names[0]} (x{len(names)})"
    except OSError:
        pass
    u = platform.uname()
    version = subprocess.run([cc, "--version"], capture_output=True, text=True,
                             check=False).stdout.splitlines()
    print(f"machine: {u.system} {u.release} {u.machine}; cpu: {cpu or 'unknown'}; "
          f"{os.cpu_count()} logical cores")
    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"control {ct.__version__}, adaptive_hinf {ah.__version__}")
    print(f"compiler: {cc} = {version[0] if version else '?'}; flags "
          f"{' '.join(c_flags())}")


def c_flags():
    flags = list(ah.export.C_FLAGS)
    return flags if "-O2" in flags else [*flags, "-O2"]


def compile_(cmd):
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {done.stderr.strip()[:2000]}")


def code_size(cc, source, folder):
    """(.text* bytes, Berkeley text bytes) of NAME.o, or (None, file size)
    without binutils' size."""
    obj = folder / f"{source.stem}.o"
    compile_([cc, *ah.export.C_FLAGS, "-c", str(source), "-o", str(obj)])
    if shutil.which("size") is None:
        return None, obj.stat().st_size
    sysv = subprocess.run(["size", "-A", str(obj)], capture_output=True, text=True,
                          check=True).stdout
    text = sum(int(m.group(1)) for m in re.finditer(r"^\.text\S*\s+(\d+)", sysv, re.M))
    berkeley = subprocess.run(["size", str(obj)], capture_output=True, text=True,
                              check=True).stdout.splitlines()
    return text, int(berkeley[1].split()[0])


def table(rows):
    return ",\n".join("    {" + ", ".join(repr(float(v)) for v in row) + "}" for row in rows)


def harness(cc, paths, dt, Y, R):
    """Compile bench.c with the generated code; the path of the executable."""
    header, source = paths
    name = source.stem
    folder = source.parent
    if not (np.isfinite(Y).all() and np.isfinite(R).all()):
        raise RuntimeError("the recorded trajectory is not finite")
    (folder / "bench.c").write_text(HARNESS.substitute(
        name=name, ns=len(Y), ny=Y.shape[1], nr=R.shape[1], dt=repr(float(dt)),
        ytab=table(Y), rtab=table(R)))
    exe = folder / "bench"
    compile_([cc, *c_flags(), "-I", str(header.parent), str(folder / "bench.c"), str(source),
              "-o", str(exe), "-lm"])
    return exe


def run_harness(exe, batches, steps):
    out = subprocess.run([str(exe), str(batches), str(steps)], capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[0]), float(out[1]), int(out[2])


def python_side(scenario, dt):
    """The fused Python step of the controller side, as the exporter builds it,
    and its initial state."""
    side = ah.export._side(scenario, dt)
    sub = ct.interconnect(list(side.blocks), connections=side.connections,
                          inplist=side.measurements + side.references,
                          outlist=[side.command], check_unused=False)
    params = {k: v for k, v in scenario.params.items() if k in sub.params}
    fused, why = fuse(sub, params, inputs=True)
    if fused is None:
        raise RuntimeError(f"{scenario.name}: the controller side cannot be fused ({why})")
    full = list(scenario.system.state_labels)
    x0 = np.array([float(scenario.initial_state[full.index(lab)]) if lab in full else 0.0
                   for lab in sub.state_labels])
    return fused, x0


def py_batch(fused, x0, times, inputs, steps):
    """Seconds per step of ``steps`` Python steps, and the sum of the commands."""
    out, rhs = fused.outputs, fused.rhs
    ns = len(inputs)
    x = x0.copy()
    total = 0.0
    start = time.perf_counter()
    for k in range(steps):
        u = inputs[k % ns]
        t = times[k]
        total += out(t, x, u)[0]
        x = rhs(t, x, u)
    return (time.perf_counter() - start) / steps, float(total)


def ctypes_batch(ctl, times, ys, rs, steps):
    ns = len(ys)
    step = ctl.step
    ctl.reset()
    start = time.perf_counter()
    for k in range(steps):
        step(times[k], ys[k % ns], rs[k % ns])
    return (time.perf_counter() - start) / steps


def recorded(scenario, dt, ny, nr):
    """The sampled loop over T_ERR: the commands to compare with, and the
    controller's inputs y, yr at the samples (samples x ny, samples x nr)."""
    loop, x0 = ah.export.sampled_loop(scenario, dt)
    r = ah.simulate(loop, dt * np.arange(int(round(T_ERR / dt)) + 1), x0)
    labels = list(r.output_labels)
    out = dict(zip(labels, np.asarray(r.outputs), strict=True))
    sim = out.get("u_held", out["u"])
    n = nr - 1
    if "ym[0]" in out:
        ylab = [f"ym[{j}]" for j in range(ny)]
    elif "xm[0]" in out:
        ylab = [f"xm[{j}]" for j in range(ny)]
    else:
        ylab = labels[:n]
    Y = np.stack([out[lab] for lab in ylab], axis=1)
    R = np.stack([out[f"yr[{k}]"] for k in range(n + 1)], axis=1)
    return sim, Y, R


def relative(c, sim):
    return float(np.max(np.abs(c - sim)) / np.max(np.abs(sim)))


def measure(label, factory, dt, cc, args, folder):
    scenario = factory()
    builds = {}
    for ft in ("double", "float"):
        paths = ah.export.c_controller(scenario, dt, folder / ft, float_type=ft)
        builds[ft] = (paths, ah.export.build(paths))
    ctl = builds["double"][1]
    sim, Y, R = recorded(scenario, dt, ctl.ny, ctl.nr)
    err = {ft: relative(ah.export.run_against_plant(scenario, c, dt, T_ERR)["u"], sim)
           for ft, (_p, c) in builds.items()}
    ns = min(MAX_TABLE, len(Y))
    Y, R = Y[:ns], R[:ns]
    exes = {ft: harness(cc, paths, dt, Y, R) for ft, (paths, _c) in builds.items()}
    text, berkeley = code_size(cc, builds["double"][0][1], folder / "double")

    fused, x0 = python_side(scenario, dt)
    steps = args.steps
    times = [float(v) for v in dt * np.arange(steps)]
    inputs = [np.concatenate([Y[i], R[i]]) for i in range(ns)]
    ys, rs = list(Y), list(R)
    # the Python step on the recorded inputs gives the recorded commands
    replay = []
    x = x0.copy()
    for k in range(ns):
        replay.append(fused.outputs(k * dt, x, inputs[k])[0])
        x = fused.rhs(k * dt, x, inputs[k])
    replay_err = relative(np.array(replay), sim[:ns])

    py_batch(fused, x0, times, inputs, min(steps, 200))          # warm up
    ctypes_batch(ctl, times, ys, rs, min(steps, 200))
    t_c, t_f, t_py, t_ct = [], [], [], []
    failed = 0
    check_c = check_py = None
    for _ in range(args.repeat):
        med, check_c, bad = run_harness(exes["double"], args.c_batches, steps)
        t_c.append(med)
        failed += bad
        med, _chk, bad = run_harness(exes["float"], args.c_batches, steps)
        t_f.append(med)
        failed += bad
        was = gc.isenabled()
        gc.disable()
        try:
            per = []
            for _b in range(args.py_batches):
                dt_step, check_py = py_batch(fused, x0, times, inputs, steps)
                per.append(dt_step)
            t_py.append(statistics.median(per))
            t_ct.append(statistics.median(ctypes_batch(ctl, times, ys, rs, steps)
                                          for _b in range(args.py_batches)))
        finally:
            if was:
                gc.enable()
    med = {k: statistics.median(v) for k, v in
           (("c", t_c), ("f", t_f), ("py", t_py), ("ct", t_ct))}
    notes = []
    if check_c != check_py and abs(check_c - check_py) > 1e-12 * max(1.0, abs(check_py)):
        notes.append(f"C and Python batch sums differ: {check_c!r} vs {check_py!r}")
    if replay_err > 1e-12:
        notes.append(f"the Python step replaying the recording is off by {replay_err:.2e}")
    if failed:
        notes.append(f"{failed} C batches ended with status != 0")
    return dict(label=label, dt=dt, nx=len(x0), ny=ctl.ny, med=med, text=text,
                berkeley=berkeley, err=err, notes=notes, exact_check=check_c == check_py)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=None,
                    help="interleaved repeats of every timing (default 3, 1 with --quick)")
    ap.add_argument("--steps", type=int, default=1000, help="steps per batch")
    ap.add_argument("--c-batches", type=int, default=None, help="default 200 (50 quick)")
    ap.add_argument("--py-batches", type=int, default=None, help="default 20 (5 quick)")
    ap.add_argument("--quick", action="store_true", help="3 loops, fewer batches")
    ap.add_argument("--only", nargs="*", default=[])
    args = ap.parse_args()
    args.repeat = args.repeat or (1 if args.quick else 3)
    args.c_batches = args.c_batches or (50 if args.quick else 200)
    args.py_batches = args.py_batches or (5 if args.quick else 20)
    cc = ah.export.c_compiler()
    if cc is None:
        print("skipped: no C compiler ($CC, cc, gcc or clang on the PATH), so the exported "
              "code cannot be compiled")
        return
    warnings.simplefilter("ignore")
    machine(cc)
    have_size = shutil.which("size") is not None
    print(f"per-step times: medians of {args.repeat} interleaved repeats of the median over "
          f"batches of {args.steps} steps ({args.c_batches} batches in C, {args.py_batches} "
          f"in Python); err over T = {T_ERR} s\n")
    size_cols = (".text* B", "text B") if have_size else ("", ".o file B")
    head = ["loop", "dt [s]", "nx", "ny", "C us", "C f32 us", "Py us", "ctypes us",
            "Py/C", "ctypes/C", *size_cols, "err double", "err float"]
    widths = [36, 6, 2, 2, 7, 8, 7, 9, 6, 8, 8, 9, 10, 9]
    if not have_size:
        head.pop(10)
        widths.pop(10)

    def line(cells):
        return "| " + " | ".join(f"{c:<{w}}" if i == 0 else f"{c:>{w}}"
                                 for i, (c, w) in enumerate(zip(cells, widths, strict=True))) + " |"

    print(line(head))
    print("|" + "|".join(("-" * (w + 1) + ":") if i else (":" + "-" * (w + 1))
                         for i, w in enumerate(widths)) + "|", flush=True)
    results = []
    with tempfile.TemporaryDirectory(prefix="bench_export_") as tmp:
        for i, (label, factory, dt) in enumerate(loops(args.quick, args.only)):
            folder = Path(tmp) / f"loop{i}"
            try:
                r = measure(label, factory, dt, cc, args, folder)
            except Exception as exc:                      # report, go on with the others
                print(f"| {label:<36} | failed: {type(exc).__name__}: {exc}"[:300], flush=True)
                continue
            results.append(r)
            m = r["med"]
            cells = [label, f"{dt:g}", r["nx"], r["ny"], f"{m['c'] * 1e6:.3f}",
                     f"{m['f'] * 1e6:.3f}", f"{m['py'] * 1e6:.2f}", f"{m['ct'] * 1e6:.2f}",
                     f"{m['py'] / m['c']:.0f}", f"{m['ct'] / m['c']:.0f}"]
            if have_size:
                cells.append(r["text"])
            cells += [r["berkeley"], f"{r['err']['double']:.1e}", f"{r['err']['float']:.1e}"]
            print(line(cells), flush=True)
    if not results:
        return
    print("\nC us, C f32 us: NAME_step in C (double, float builds); Py us: the fused Python "
          "step (outputs + rhs);\nctypes us: CController.step from Python (ctypes overhead "
          "included); Py/C, ctypes/C: ratios of the medians;")
    if have_size:
        print(".text* B: the .text sections of NAME.o (size -A); text B: Berkeley size's text "
              "(code + read-only data);")
    else:
        print(".o file B: the size of NAME.o (binutils' size not on the PATH);")
    print("err: max |u_C - u_sim| / max |u_sim| against the sampled loop's simulation.")
    ratios = [r["med"]["py"] / r["med"]["c"] for r in results]
    lo, hi = int(np.argmin(ratios)), int(np.argmax(ratios))
    print(f"\nPy/C from {ratios[lo]:.0f} ({results[lo]['label']}) to {ratios[hi]:.0f} "
          f"({results[hi]['label']}), median {statistics.median(ratios):.0f}; the double "
          f"build within 1e-12 of the simulation on "
          f"{sum(r['err']['double'] <= 1e-12 for r in results)} of {len(results)} loops")
    exact = sum(r["exact_check"] for r in results)
    print(f"sum of the commands of the first batch, C harness (double) == Python step, bit "
          f"for bit: {exact} of {len(results)} loops")
    for r in results:
        for note in r["notes"]:
            print(f"note, {r['label']}: {note}")


if __name__ == "__main__":
    sys.exit(main())
