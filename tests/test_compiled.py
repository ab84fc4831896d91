"""The compiled right-hand side (``integrator='numba'``): a user's plain Python
functions given to numba, the note when numba cannot compile one, declared
stops, and the blocks that are not compiled, named."""

from __future__ import annotations

import math
import re

import control as ct
import numpy as np
import pytest
import scipy.special

import adaptive_hinf as ah
from adaptive_hinf._codegen import BlockCode, make_block
from adaptive_hinf._fused import fuse

numba = pytest.importorskip("numba", reason="the fast extra (numba) is not installed")
from adaptive_hinf._compiled import compile_loop, jit_function  # noqa: E402


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    """A private cache of generated modules (numba's disk cache beside them)."""
    monkeypatch.setenv("ADAPTIVE_HINF_CACHE", str(tmp_path))
    return tmp_path


# --- a user's plant, bounds, reference and disturbance as plain module-level Python --

def pendulum_f(X, t):
    """A damped pendulum whose length varies in time."""
    ell = 1.0 + 0.2 * math.sin(0.5 * t)
    return -9.8 / ell * math.sin(X[0]) - 0.3 * X[1]


def pendulum_g(X, t):
    return 2.0 + 0.5 * math.cos(X[0])


def bound_L(X):
    return 9.8 / 0.8 * abs(math.sin(X[0]))


def bound_phi(X):
    return np.array([X[1]])


def bound_b(X):
    return 1.5


def reference(t):
    return np.array([0.2 * math.sin(t), 0.2 * math.cos(t), -0.2 * math.sin(t)])


def disturbance(t):
    return 0.3 * math.sin(3.0 * t)


def _user_loop(f=pendulum_f, phi=bound_phi):
    s = ah.paper.cart_pendulum_scenario(2, 0.3)
    # evaluate defaults to UncertaintyBounds' Python closure combining L, phi, b
    bounds = ah.UncertaintyBounds(bound_L, phi, bound_b, 1)
    ctrl = ah.hinf_controller(bounds, s.design["K"], s.design["P"], r=s.design["r"])
    loop = ah.closed_loop(plant=ah.control_affine_plant(f, pendulum_g, 2),
                          reference=ah.function_reference(reference, 2),
                          disturbance=ah.function_disturbance(disturbance),
                          controller=ctrl, adaptation=s.blocks["adaptation"])
    return loop, s.initial_state


def test_users_plain_python_loop_is_compiled_and_matches_the_python_path():
    """f, g, L, phi, b, the bounds' default evaluate, the reference's and the
    disturbance's fun: all plain Python, all compiled.

    Tolerance: the compiled code runs the same operations in the same order,
    but numba's math functions may round differently in the last bit, and
    LSODA (rtol 2e-7, atol 1e-9) turns such a difference into other step
    sizes, so the trajectories may then differ by the solver's error (about
    1e-7 on these states of size 0.2); 1e-6 leaves room.  Measured: 0.0 (the
    same bits).
    """
    loop, x0 = _user_loop()
    fast = ah.simulate(loop, 10.0, x0, integrator="numba")
    slow = ah.simulate(loop, 10.0, x0, integrator="odeint")
    assert fast.integrator == "numba" and slow.integrator == "odeint"
    assert not hasattr(fast, "note")
    np.testing.assert_allclose(fast.states, slow.states, rtol=0, atol=1e-6)
    np.testing.assert_allclose(np.asarray(fast.outputs), np.asarray(slow.outputs),
                               rtol=0, atol=1e-6)
    again = ah.simulate(loop, 10.0, x0, integrator="numba")
    assert again.compile_time_s == 0.0          # compiled once in this process
    np.testing.assert_array_equal(again.states, fast.states)
    # the user's functions are left as they were
    assert pendulum_f.__globals__ is globals() and not hasattr(pendulum_f, "py_func")


def f_with_erf(X, t):
    """numba does not know scipy.special."""
    return -scipy.special.erf(X[0]) - 0.3 * X[1]


def erf_of(x):
    return scipy.special.erf(x)


def phi_calling_erf(X):
    return np.array([erf_of(X[1])])


@pytest.fixture
def no_numba_scipy():
    try:
        import numba_scipy  # noqa: F401
    except ImportError:
        return
    pytest.skip("numba-scipy teaches numba scipy.special")


@pytest.mark.parametrize("case, note", [
    ("f", r"block 'plant': numba cannot compile its f, the Python function f_with_erf: "
          r"Unknown attribute 'erf' of type Module\(<module 'scipy\.special'"),
    ("phi", r"block 'controller': numba cannot compile the Python function erf_of that its "
            r"eval \(partial\(_combined\)\) calls: Unknown "
            r"attribute 'erf' of type Module\(<module 'scipy\.special'"),
])
def test_a_function_numba_cannot_compile_gives_a_note_and_the_python_run(case, note,
                                                                         no_numba_scipy):
    loop, x0 = (_user_loop(f=f_with_erf) if case == "f"
                else _user_loop(phi=phi_calling_erf))
    with pytest.warns(UserWarning, match=r"^simulate: right-hand side not compiled \("
                      + note + r".*\); odeint on the Python one$"):
        r = ah.simulate(loop, 2.0, x0, integrator="numba")
    assert r.integrator == "odeint"
    assert len(r.note.splitlines()) == 1
    # the run is the Python path's, to the bit
    python = ah.simulate(loop, 2.0, x0, integrator="odeint")
    np.testing.assert_array_equal(r.states, python.states)


# --- declared stops -----------------------------------------------------------------

class LeaveDomain:
    """A stop constant (a callable object, which numba never sees)."""

    def __init__(self, where):
        self.where = where

    def __call__(self, t, x):
        raise ah.SimulationError(f"{self.where}: x = {x!r} left the model's domain x <= 2 "
                                 f"at t = {t:.6g} s")


def _stop_loop():
    """x' = x from x(0) = 1 (reaching 2 at t = ln 2), its state watched by the
    block's own update and by a second, static block reading it."""
    grow = BlockCode(0, 1, 1, lambda params: {"k_rate": 1.0, "k_top": 2.0,
                                              "k_leave": LeaveDomain("growth")},
                     output="y0 = x0", update="if x0 > k_top:\n    k_leave(t, x0)\n"
                     "dx0 = k_rate * x0", feedthrough=False, state_outputs=True,
                     stops=("k_leave",))
    watch = BlockCode(1, 1, 0, lambda params: {"k_top": 2.5,
                                               "k_leave": LeaveDomain("watch")},
                      output="if u0 > k_top:\n    k_leave(t, u0)\ny0 = u0",
                      stops=("k_leave",))
    blocks = [make_block(grow, "growth", inputs=[], outputs=["y"], states=["x"]),
              make_block(watch, "watch", inputs=["u"], outputs=["y"])]
    return ct.interconnect(blocks, connections=[["watch.u", "growth.y"]], inplist=[],
                           outlist=["watch.y"], name="growing")


def test_declared_stops_stop_the_compiled_run_with_the_python_message():
    loop = _stop_loop()
    fused, _ = fuse(loop)
    # the Python code calls the stop constants; the compiled one returns its stop
    assert "b0k_leave(t, xs_0)" in fused.source and "b1k_leave(t, b0_y0)" in fused.source
    compiled, why = compile_loop(fused)
    assert why is None
    module = compiled.path.read_text()
    rhs = module.split("def rhs")[1].split("def outputs_all")[0]
    assert rhs.count("return _stop(1, t, x, k)") == 2 and "leave" not in rhs
    msgs = []
    for integrator in ("numba", "odeint"):
        with pytest.raises(ah.SimulationError) as err:
            ah.simulate(loop, 1.0, [1.0], integrator=integrator)
        msgs.append(str(err.value))
    assert msgs[0] == msgs[1]
    assert re.fullmatch(r"growth: x = 2\.\d+ left the model's domain x <= 2 at t = 0\.\d+ s",
                        msgs[0]), msgs[0]
    # the outputs' stop: recorded at the first sample beyond the watch's bound
    k = compiled.fresh_constants(math.inf)
    compiled.outputs_all(np.array([0.0, 1.0, 2.0]), np.array([[1.0], [2.6], [3.0]]), k)
    assert k[2] == 1.0 and k[3] == 1.0 and k[4] == 2.6
    with pytest.raises(ah.SimulationError, match=r"^watch: x = 2\.6 left the model's "
                       r"domain x <= 2 at t = 1 s$"):
        compiled.raise_error(k, loop, fused)


# --- not compiled, said block by block ------------------------------------------------

def test_foreign_blocks_are_named_one_by_one():
    s = ah.paper.cart_pendulum_scenario(2, 1.0)

    def push(t, x, u, params):
        return np.array([0.0])

    def lag(t, x, u, params):
        return -x + u

    foreign = ct.nlsys(None, push, inputs=[], outputs=["d"], name="disturbance")
    filt = ct.nlsys(lag, None, inputs=["v"], outputs=["w"], states=["z"], name="filter")
    loop = ah.closed_loop(**dict(s.blocks, disturbance=foreign))
    loop = ct.interconnect([*loop.syslist, filt], connections=[
        *[[sig, src] for sig, src in _connections(loop)], ["filter.v", "plant.x[0]"]],
        inplist=[], outlist=[*loop.output_labels, "filter.w"], name="two_foreign")
    fused, _ = fuse(loop)
    compiled, why = compile_loop(fused)
    assert compiled is None
    parts = why.split("; ")
    assert len(parts) == 2
    assert parts[0].startswith("block 'disturbance' is a control.NonlinearIOSystem without "
                               "the toolbox's template, called through its own Python outfcn "
                               "test_foreign_blocks_are_named_one_by_one.<locals>.push with "
                               "python-control's parameter dictionary")
    assert parts[1].startswith("block 'filter' is a control.NonlinearIOSystem without the "
                               "toolbox's template, called through its own Python updfcn "
                               "test_foreign_blocks_are_named_one_by_one.<locals>.lag with")


def _connections(system):
    """The (input, output) signal pairs of an interconnection, by label."""
    cmap = np.asarray(system.connect_map)
    ins = [f"{b.name}.{lab}" for b in system.syslist for lab in b.input_labels]
    outs = [f"{b.name}.{lab}" for b in system.syslist for lab in b.output_labels]
    return [(ins[i], outs[j]) for i, j in zip(*np.nonzero(cmap), strict=True)]


# --- numba's compilation of plain Python functions -------------------------------------

GAIN = 2.0


def scaled(x):
    return GAIN * helper_square(x)


def helper_square(x):
    return x * x


def test_jit_function_is_cached_per_function_and_follows_rebound_globals(monkeypatch):
    first = jit_function(scaled)
    assert jit_function(scaled) is first                # once per function object
    assert first(3.0) == 18.0                           # helper_square compiled too
    monkeypatch.setattr(__import__(__name__), "GAIN", 3.0)
    second = jit_function(scaled)                       # numba froze GAIN = 2: again
    assert second is not first and second(3.0) == 27.0 and first(3.0) == 18.0
    assert scaled(3.0) == 27.0                          # the Python function untouched
