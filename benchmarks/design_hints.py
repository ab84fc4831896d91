"""What the construction-time design hints see on the paper's and the gallery's loops.

For every loop of the reproduction and the gallery, the two hand designs the
gallery's note calls poor (the mass-spring-damper and the flexible joint with
Q = I) and the printed Genesio-Tesi P built directly, prints the slowest
sliding-surface root against the reference's bandwidth, |s(0)| against delta1,
the late error (max |e| over the last 5 s) as a fraction of the reference's
amplitude, and whether building the loop raised an ``ah.DesignHintWarning``::

    python benchmarks/design_hints.py

The table is why the hints are what they are: |s(0)| below
``ah.scenario.SMALL_S_RATIO * delta1`` picks out the one loop of the list whose
smoothing does the robust terms' work, while no threshold on the root's ratio
separates the loops that track from those that do not.
"""

from __future__ import annotations

import warnings

import numpy as np

import adaptive_hinf as ah


def loops():
    for name in ah.paper.SCENARIOS:
        yield name, (lambda name=name: ah.paper.scenario(name))
    for name in ah.gallery.SCENARIOS:
        yield name, (lambda name=name: ah.gallery.scenario(name))
    yield "mass_spring_damper Q = I", lambda: ah.gallery.mass_spring_damper_task(Q=1.0)
    yield "flexible_joint Q = I", lambda: ah.gallery.flexible_joint_task(Q=1.0)
    # the registered scenario silences the warnings of the printed P; built directly:
    yield "genesio_tesi printed P, direct", lambda: ah.paper.genesio_tesi_scenario(
        P="paper", validate=False)


def main() -> None:
    print(f"{'loop':30s} {'root/omega_r':>12s} {'|s(0)|/delta1':>14s} "
          f"{'late/amplitude':>15s}  hinted")
    for name, build in loops():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ah.DesignHintWarning)
            sc = build()
        hinted = any(issubclass(w.category, ah.DesignHintWarning) for w in caught)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run = sc.simulate()
            rep = ah.design.design_report(sc, run)
        yr = np.asarray(run.outputs[list(run.output_labels).index("yr[0]")], float)
        amplitude = float(np.max(np.abs(yr - yr.mean())))
        slowest = float(np.min(np.abs(np.real(rep.roots))))
        print(f"{name:30s} {slowest / rep.bandwidth:12.3f} {abs(rep.s0) / rep.delta[0]:14.4f} "
              f"{100 * rep.late_error / amplitude:14.3g}%  {'yes' if hinted else 'no'}")


if __name__ == "__main__":
    main()
