"""Trajectories of every paper scenario and gallery task, for a before/after comparison."""
import sys
import warnings

import numpy as np

import adaptive_hinf as ah

out = {}
names = [("paper", n) for n in ah.paper.SCENARIOS] + [("gallery", n) for n in ah.gallery.SCENARIOS]
for kind, n in names:
    s = ah.paper.scenario(n) if kind == "paper" else ah.gallery.scenario(n)
    for integ in ("solve_ivp", "odeint"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = s.simulate(integrator=integ)
        out[f"{n}|{integ}|x"] = r.states
        out[f"{n}|{integ}|y"] = r.outputs
        print(n, integ, r.states.shape, flush=True)
np.savez(sys.argv[1], **out)
