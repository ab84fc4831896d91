"""Trajectories of every paper scenario and gallery task, for a before/after comparison.

A change that should not move any trajectory (a rewrite of a plant, of a block's
template, of the fuser) is checked by simulating every scenario of the
reproduction and every gallery task on both Python paths (``solve_ivp`` and
``odeint``) before and after it, and comparing the states and outputs to the bit::

    python tests/snapshot_trajectories.py before.npz          # on the old code
    python tests/snapshot_trajectories.py after.npz           # on the new code
    python tests/snapshot_trajectories.py --compare before.npz after.npz

The comparison prints every array that differs (with its largest difference) and
exits with status 1 if any does.  Both snapshots must come from the same machine
and the same numpy/scipy: the last bits follow the processor and the libraries.
"""

import argparse
import sys
import warnings

import numpy as np

import adaptive_hinf as ah


def snapshot(path: str) -> None:
    out = {}
    names = ([("paper", n) for n in ah.paper.SCENARIOS]
             + [("gallery", n) for n in ah.gallery.SCENARIOS])
    for kind, n in names:
        s = ah.paper.scenario(n) if kind == "paper" else ah.gallery.scenario(n)
        for integrator in ("solve_ivp", "odeint"):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = s.simulate(integrator=integrator)
            out[f"{n}|{integrator}|x"] = r.states
            out[f"{n}|{integrator}|y"] = r.outputs
            print(n, integrator, r.states.shape, flush=True)
    np.savez(path, **out)


def compare(before: str, after: str) -> int:
    a, b = np.load(before), np.load(after)
    differ = []
    for key in a.files:
        if key not in b.files:
            differ.append(f"{key}: missing")
        elif a[key].shape != b[key].shape:
            differ.append(f"{key}: shape {a[key].shape} -> {b[key].shape}")
        elif not np.array_equal(a[key], b[key]):
            differ.append(f"{key}: largest difference {np.max(np.abs(a[key] - b[key])):.3e}")
    print(f"{len(a.files)} arrays compared, {len(differ)} differ")
    for line in differ:
        print("  " + line)
    return 1 if differ else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+", help="OUT.npz, or BEFORE.npz AFTER.npz with --compare")
    ap.add_argument("--compare", action="store_true")
    args = ap.parse_args()
    if args.compare:
        if len(args.paths) != 2:
            ap.error("--compare takes two snapshots")
        return compare(*args.paths)
    if len(args.paths) != 1:
        ap.error("give one output file")
    snapshot(args.paths[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
