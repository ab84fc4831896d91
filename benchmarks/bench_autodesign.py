"""The design assistant against the hand designs of the plant gallery.

For each Theorem 1 task of :mod:`adaptive_hinf.gallery` (and the Theorem 2
gyros), :func:`adaptive_hinf.design.autodesign` is given only the task's plant,
bounds, reference, disturbance and initial state, and ``u_max`` equal to the
hand design's peak ``|u|``; the table compares the late errors (``max |e|``
over the last 5 s of T = 20 s, both on the compiled integrator) and says
whether the assistant's is within 1.25 times the hand design's, with the time
the assistant took (its first compile of each loop structure included), and
the longest sample period a sampled implementation of its design passes
(:func:`adaptive_hinf.export.sample_period_limit`: the search is free to choose
fast designs unless ``dt=`` is given).

Run: ``python benchmarks/bench_autodesign.py [--only NAME ...]``.
"""

from __future__ import annotations

import argparse
import time
import warnings

import adaptive_hinf as ah

CRITERION = 1.25


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=None)
    args = parser.parse_args()
    names = args.only or list(ah.gallery.SCENARIOS)
    print(f"| task | theorem | hand late error | hand peak u | assistant late error | "
          f"assistant peak u | ratio | <= {CRITERION} | sampled: dt <= (s) | designs | time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        task = ah.gallery.scenario(name)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            hand = task.metrics(task.simulate(integrator="compiled"))
        b = task.blocks
        n = b["controller"].order
        theorem = b["controller"].theorem
        start = time.perf_counter()
        d = ah.design.autodesign(b["plant"], task.design["bounds"], b["reference"],
                                 disturbance=b["disturbance"], u_max=hand["max_abs_u"],
                                 x0=task.initial_state[:n], T=task.T, theorem=theorem,
                                 name=name)
        took = time.perf_counter() - start
        ratio = d.report.late_error / hand["max_abs_error_last_5s"]
        print(f"| {name} | {theorem} | {hand['max_abs_error_last_5s']:.4g} | "
              f"{hand['max_abs_u']:.4g} | {d.report.late_error:.4g} | {d.report.peak_u:.4g} | "
              f"{ratio:.3g} | {'yes' if ratio <= CRITERION else 'NO'} | "
              f"{d.report.sample_period:.2g} | {d.report.candidates} | {took:.1f} |",
              flush=True)


if __name__ == "__main__":
    main()
