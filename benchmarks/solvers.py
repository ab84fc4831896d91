"""Compare scipy's solve_ivp methods on the paper's scenarios.

For each scenario and method: right-hand-side evaluations, wall time (median
of --repeat runs), and the largest state deviation from a tight Radau
reference (rtol 1e-10, atol 1e-12) over the 2001 output samples.  Methods
that need more than --max-evals evaluations are stopped and reported as such.

    python benchmarks/solvers.py [--repeat 3] [--max-evals 2000000]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

import adaptive_hinf as ah
from adaptive_hinf._fused import fuse

DEFAULT_RTOL = ah.config.defaults["simulate.rtol"]
DEFAULT_ATOL = ah.config.defaults["simulate.atol"]

METHODS = ["LSODA", "BDF", "Radau", "RK45", "DOP853", "RK23"]


class TooMany(Exception):
    pass


def run(s, method, rtol, atol, max_evals):
    fused, _ = fuse(s.system)     # the right-hand side ah.simulate integrates
    inner = fused.rhs
    count = 0

    def rhs(t, x):
        nonlocal count
        count += 1
        if count > max_evals:
            raise TooMany
        return inner(t, x)

    t_eval = np.linspace(0.0, s.T, 2001)
    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, s.T), s.initial_state, method=method, t_eval=t_eval,
                    rtol=rtol, atol=atol)
    return sol, count, time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--max-evals", type=int, default=2_000_000)
    ap.add_argument("--scenario", action="append")
    args = ap.parse_args()
    names = args.scenario or list(ah.paper.SCENARIOS)
    print(f"{'scenario':28s} {'method':7s} {'rhs evals':>10s} {'median s':>9s} "
          f"{'max |x - x_ref|':>16s}")
    for name in names:
        s = ah.paper.scenario(name)
        ref, _, _ = run(s, "Radau", 1e-10, 1e-12, 10 ** 9)
        for method in METHODS:
            times, evals, err = [], None, None
            try:
                for _ in range(args.repeat):
                    sol, evals, wall = run(s, method, DEFAULT_RTOL, DEFAULT_ATOL,
                                           args.max_evals)
                    times.append(wall)
                err = float(np.abs(sol.y - ref.y).max()) if sol.success else float("nan")
                print(f"{name:28s} {method:7s} {evals:10d} {statistics.median(times):9.3f} "
                      f"{err:16.3e}", flush=True)
            except TooMany:
                print(f"{name:28s} {method:7s} {'>' + str(args.max_evals):>10s} "
                      f"{'-':>9s} {'(stopped)':>16s}", flush=True)


if __name__ == "__main__":
    main()
