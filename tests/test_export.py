"""The exported C controller is the simulation's: compiled with the machine's C
compiler, loaded through ctypes and run in the loop with the toolbox's sampled
plant, it gives the control sequence of :func:`adaptive_hinf.sampled_closed_loop`.

The criterion is ``max |u_C - u_sim| <= 1e-12 max |u_sim|`` over every sample.
Found (``python benchmarks/bench_export.py`` prints it for every loop, over
1.5 s): 0 (the same bits) on the paper's scenarios, four gallery tasks, the
observer loop and the baselines; 2.7e-17 on the flexible joint and 1.4e-15 on
the chaotic gyro, whose regressor's squared norm numpy sums in another order
than the C.  The
generated code does what the fused Python code does in the same order, and
``-std=c99`` forbids contracting ``a * b + c`` into a fused multiply-add; the
criterion leaves room for a libm whose last bit differs from the one Python uses.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
import warnings

import control as ct
import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf.export import ExportError

CC = ah.export.c_compiler()
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler ($CC, cc, gcc or clang) "
                              "on this machine: the generated code cannot be compiled")

RELATIVE = 1e-12


def _scenario_output_feedback(epsilon=ah.observers.DEFAULT_EPSILON):
    """The cart of Case 1, rho = 0.3, the angle alone measured, a high-gain
    observer, and a saturation (before the hold) and a lag (after it)."""
    base = ah.paper.cart_pendulum_scenario(1, 0.3)
    angle = ct.ss([], [], [], [[1, 0]], inputs=2, outputs=["y[0]"], name="sensor")
    obs = ah.observers.high_gain_observer(2, epsilon, limits=[1.0, 2.0])
    blocks = {**base.blocks, "sensor": angle, "observer": obs,
              "actuator": [ah.saturation(3.5), ct.tf([50.0], [1.0, 50.0], name="lag")]}
    loop = ah.closed_loop(**blocks)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "observer": [0.05, 0.0]})
    return ah.scenario.Scenario("output_feedback", loop, x0, 2.0, (0,), blocks)


def _scenario_own_plant():
    """A plant of one's own from expressions (sympy), with its bounds."""
    sp = pytest.importorskip("sympy")
    X, t = ah.state_symbols(2)
    plant = ah.control_affine_plant(-sp.sin(X[0]) - 0.1 * X[1] * (1 + 0.2 * sp.sin(t)),
                                    2 + sp.cos(X[0]) ** 2, n=2)
    bounds = ah.UncertaintyBounds(sp.Abs(sp.sin(X[0])), [X[1]], 2, n_params=1)
    K = [2.0, 2.0]
    A = np.array([[0.0, 1.0], [-2.0, -2.0]])
    P = ct.lyap(A.T, np.eye(2))
    blocks = {"plant": plant, "reference": ah.sinusoid_reference(0.5, 1.0, 2),
              "disturbance": ah.sinusoid_disturbance(0.2, 3.0),
              "controller": ah.adaptive_controller(bounds, K, P),
              "adaptation": ah.adaptation_law(0.5)}
    loop = ah.closed_loop(**blocks)
    x0 = ah.initial_state(loop, {"plant": [0.3, 0.0]})
    return ah.scenario.Scenario("own_arm", loop, x0, 2.0, (0,), blocks)


def _run(scenario, dt, T, tmp_path, float_type="double"):
    """The C controller's commands against the plant, and the simulation's."""
    paths = ah.export.c_controller(scenario, dt, tmp_path / float_type,
                                   float_type=float_type)
    ctl = ah.export.build(paths, flags=(*ah.export.C_FLAGS, "-Werror"))
    loop, x0 = ah.export.sampled_loop(scenario, dt)
    r = ah.simulate(loop, dt * np.arange(int(round(T / dt)) + 1), x0)
    out = dict(zip(r.output_labels, np.asarray(r.outputs), strict=True))
    sim = out.get("u_held", out["u"])
    c = ah.export.run_against_plant(scenario, ctl, dt, T)
    return c, sim, out


def _relative(c, sim):
    return float(np.max(np.abs(c["u"] - sim)) / np.max(np.abs(sim)))


CASES = {
    **{name: (name, 1e-3) for name in ah.paper.SCENARIOS},
    **{name: (name, 1e-3) for name in ah.gallery.SCENARIOS if name != "magnetic_levitation"},
    # the maglev's linear term B^T P B / (2 r) = 1167 1/s asks for dt <= 0.86 ms
    "magnetic_levitation": ("magnetic_levitation", 5e-4),
}


@needs_cc
@pytest.mark.parametrize("key", list(CASES))
def test_the_c_controller_is_the_sampled_loops(key, tmp_path):
    scenario, dt = CASES[key]
    c, sim, _ = _run(scenario, dt, 1.5, tmp_path)
    assert np.all(np.isfinite(c["u"]))
    assert _relative(c, sim) <= RELATIVE


@needs_cc
def test_a_loop_with_a_high_gain_observer_saturation_and_lag(tmp_path):
    """The observer (5e-4 s: 2000 1/s) at 0.2 ms, RK4 in 4 steps a period; the
    saturation before the hold, the lag after it."""
    s = _scenario_output_feedback()
    c, sim, out = _run(s, 2e-4, 1.0, tmp_path)
    assert _relative(c, sim) <= RELATIVE
    # the command is the saturated one: the saturation binds at the start
    assert np.max(np.abs(sim)) == pytest.approx(3.5)
    assert np.max(np.abs(out["u_cmd"])) > 3.5
    header = (tmp_path / "double" / "ahctl.h").read_text()
    assert "#define AHCTL_NY 1" in header and "observer_xhat[0]" in header


@needs_cc
def test_a_plant_of_ones_own_from_expressions(tmp_path):
    c, sim, _ = _run(_scenario_own_plant(), 1e-3, 2.0, tmp_path)
    assert _relative(c, sim) <= RELATIVE


@needs_cc
@pytest.mark.parametrize("plant, controller", [
    (p, c) for p, cs in ah.comparison.CONTROLLERS.items() for c in cs
    if c != "certainty_equivalence"])
def test_the_baselines_export_too(plant, controller, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = ah.comparison.comparison_scenario(plant, controller)
    c, sim, _ = _run(s, 1e-3, 1.0, tmp_path)
    assert _relative(c, sim) <= RELATIVE


def test_a_controller_calling_python_is_refused_by_name(tmp_path):
    """The certainty-equivalence baseline calls a Python regressor."""
    s = ah.comparison.comparison_scenario("genesio_tesi", "certainty_equivalence")
    with pytest.raises(ExportError, match=r"block 'controller'.*'_genesio_tesi_regressor'"):
        ah.export.c_controller(s, 1e-3, tmp_path)


def test_bounds_given_as_python_functions_are_refused_naming_them(tmp_path):
    def L(X):
        return abs(math.sin(X[0]))

    def phi(X):
        return np.array([X[1]])

    def b(X):
        return 2.0

    base = _scenario_own_plant()
    K = [2.0, 2.0]
    ctrl = ah.adaptive_controller(ah.UncertaintyBounds(L, phi, b, n_params=1), K,
                                  base.blocks["controller"].P)
    blocks = {**base.blocks, "controller": ctrl}
    loop = ah.closed_loop(**blocks)
    s = ah.scenario.Scenario("python_bounds", loop, base.initial_state, 2.0, (0,), blocks)
    with pytest.raises(ExportError, match=r"block 'controller'.*Python functions .*L.*phi.*b"):
        ah.export.c_controller(s, 1e-3, tmp_path)


@needs_cc
def test_the_float_build_and_its_deviation(tmp_path):
    """float arithmetic: its deviation from the double simulation is reported by
    the benchmark; on the cart it is 1.9e-6 of max |u| over 3 s, here bounded
    by 1e-4 (float's unit roundoff 6e-8 times the loop's amplification)."""
    c, sim, _ = _run("cart_pendulum_case1_rho0.3", 1e-3, 3.0, tmp_path, "float")
    rel = _relative(c, sim)
    assert 0.0 < rel <= 1e-4
    source = (tmp_path / "float" / "ahctl.c").read_text()
    assert "sinf(" in source and " sin(" not in source


@needs_cc
def test_b_not_positive_stops_the_c_controller_as_it_stops_the_simulation(tmp_path):
    """The cart's b(X) = 1.136 cos x1 is <= 0 at x1 = 2 rad: the C step returns NaN
    with status 1; the Python controller raises."""
    paths = ah.export.c_controller("cart_pendulum_case1_rho1", 1e-3, tmp_path)
    ctl = ah.export.build(paths)
    assert math.isfinite(ctl.step(0.0, [0.05, 0.0], [0.0, 0.1, 0.0])) and ctl.status == 0
    assert math.isnan(ctl.step(1e-3, [2.0, 0.0], [0.0, 0.1, 0.0])) and ctl.status == 1
    assert math.isnan(ctl.step(2e-3, [0.05, 0.0], [0.0, 0.1, 0.0]))     # stays stopped
    ctl.reset()
    assert ctl.status == 0
    c = ah.paper.scenario("cart_pendulum_case1_rho1").blocks["controller"]
    with pytest.raises(ah.SimulationError, match=r"b\(X\)"):
        c.output(1e-3, [], [2.0, 0.0, 0.0, 0.1, 0.0, 0.0])


def test_the_files_say_what_they_were_made_from_and_need_nothing_else(tmp_path):
    h, c = ah.export.c_controller("genesio_tesi", 1e-3, tmp_path, name="gt")
    header, source = h.read_text(), c.read_text()
    for text in (header, source):
        assert text.startswith("/*\n * gt: the sampled-data controller of scenario "
                               "'genesio_tesi'")
        assert f"adaptive_hinf {ah.__version__}" in text and "dt = 0.001" in text
        assert "K = [2, 2, 2]" in text and "gamma = 0.2" in text
    includes = re.findall(r"#include\s+(\S+)", source)
    assert includes == ["<math.h>", '"gt.h"']
    for word in ("malloc", "calloc", "free(", "static ", "printf"):
        assert word not in source
    # the only global is the const default parameters
    globals_ = [line for line in source.splitlines()
                if re.match(r"^[A-Za-z].*=", line) and "(" not in line]
    assert globals_ == ["const gt_params gt_default_params = {"]
    for sig in ("void gt_init(gt_state *s, const gt_params *p);",
                "double gt_step(gt_state *s, const gt_params *p, double t,"):
        assert sig in header


@needs_cc
def test_edited_parameters_change_the_controller_without_regenerating(tmp_path):
    """A copy of the defaults with another gamma dt (the adaptation's k_b): the
    harness compiled against the header alone."""
    h, c = ah.export.c_controller("cart_pendulum_case1_rho1", 1e-3, tmp_path)
    main = tmp_path / "main.c"
    main.write_text(
        '#include <stdio.h>\n#include "ahctl.h"\n'
        "int main(void) {\n"
        "    ahctl_params p = ahctl_default_params;  ahctl_state s;\n"
        "    double y[2] = {0.3, 0.0}, yr[3] = {0.0, 0.1, 0.0};  int k;\n"
        "    p.adaptation_b = 10.0 * ahctl_default_params.adaptation_b;\n"
        "    ahctl_init(&s, &p);\n"
        "    for (k = 0; k < 3; ++k) ahctl_step(&s, &p, k * AHCTL_DT, y, yr);\n"
        "    printf(\"%.17g\\n\", s.x[0]);\n"
        "    ahctl_init(&s, &ahctl_default_params);\n"
        "    for (k = 0; k < 3; ++k) ahctl_step(&s, &ahctl_default_params, k * AHCTL_DT, y, yr);\n"
        "    printf(\"%.17g\\n\", s.x[0]);\n    return 0;\n}\n")
    exe = tmp_path / "main"
    subprocess.run([CC, *ah.export.C_FLAGS, "-Werror", str(main), str(c), "-o", str(exe),
                    "-lm"], check=True, capture_output=True)
    edited, default = (float(v) for v in subprocess.run(
        [str(exe)], check=True, capture_output=True, text=True).stdout.split())
    assert default > 0 and edited == pytest.approx(10 * default, rel=1e-12)


# --- bad input -----------------------------------------------------------------------

@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf"), "1e-3", None, True])
def test_a_bad_sample_period_is_refused(dt, tmp_path):
    with pytest.raises(ExportError, match="dt"):
        ah.export.c_controller("cart_pendulum_case1_rho1", dt, tmp_path)


def test_a_sample_period_too_long_for_the_loop_says_the_check(tmp_path):
    with pytest.raises(ExportError, match=r"dt \* omega <= 1 .*B\^T P B / \(2 r\) = 1167.*"
                                          r"dt <= 0.000857"):
        ah.export.c_controller("magnetic_levitation", 1e-3, tmp_path)
    with pytest.raises(ExportError, match=r"observer's fastest eigenvalue 2000"):
        ah.export.c_controller(_scenario_output_feedback(), 1e-3, tmp_path)


def test_an_unknown_scenario_is_refused(tmp_path):
    with pytest.raises(ExportError, match="unknown scenario 'cart'.*cart_pendulum_case1_rho1"):
        ah.export.c_controller("cart", 1e-3, tmp_path)
    with pytest.raises(ExportError, match="scenario must be"):
        ah.export.c_controller(42, 1e-3, tmp_path)


def test_a_loop_without_a_sampled_controller_is_refused(tmp_path):
    base = ah.paper.scenario("cart_pendulum_case1_rho1")
    s = ah.scenario.Scenario("open_loop", base.system, base.initial_state, 1.0, (0,),
                          {k: v for k, v in base.blocks.items() if k != "adaptation"})
    with pytest.raises(ExportError, match="no adaptation block: there is no sampled "
                                          "controller"):
        ah.export.c_controller(s, 1e-3, tmp_path)


def test_a_folder_that_cannot_be_written_is_refused(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(ExportError, match="out_dir .* cannot be made"):
        ah.export.c_controller("genesio_tesi", 1e-3, blocker / "sub")


def test_existing_files_are_kept_without_overwrite(tmp_path):
    h, c = ah.export.c_controller("genesio_tesi", 1e-3, tmp_path)
    h.write_text("mine")
    with pytest.raises(ExportError, match="exist; pass overwrite=True"):
        ah.export.c_controller("genesio_tesi", 1e-3, tmp_path)
    assert h.read_text() == "mine"
    ah.export.c_controller("genesio_tesi", 1e-3, tmp_path, overwrite=True)
    assert h.read_text().startswith("/*")


@pytest.mark.parametrize("kw, words", [
    ({"name": "1abc"}, "name must be a C identifier"),
    ({"name": "double"}, "name must be a C identifier"),
    ({"float_type": "half"}, "float_type must be one of"),
    ({"overwrite": 1}, "overwrite must be True or False"),
])
def test_bad_options_are_refused_by_name(kw, words, tmp_path):
    with pytest.raises(ExportError, match=words):
        ah.export.c_controller("genesio_tesi", 1e-3, tmp_path, **kw)


# --- the command line ----------------------------------------------------------------

def test_the_command_line_writes_the_files(tmp_path, capsys):
    done = subprocess.run([sys.executable, "-m", "adaptive_hinf", "export-c", "--scenario",
                           "cart_pendulum_case1_rho1", "--dt", "1e-3", "--out",
                           str(tmp_path)], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "ahctl.h").is_file() and (tmp_path / "ahctl.c").is_file()
    assert "ahctl.c" in done.stdout and "dt <= 0.333 s" in done.stdout
    from adaptive_hinf.__main__ import main

    for argv, words in (
            (["--scenario", "cart_pendulum_case1_rho1", "--dt", "1e-3", "--out",
              str(tmp_path)], "overwrite"),
            (["--scenario", "genesio_tesi", "--dt", "-1", "--out", str(tmp_path / "x")],
             "dt (the sample period) must be > 0"),
            (["--scenario", "nope", "--dt", "1e-3", "--out", str(tmp_path / "x")],
             "unknown scenario 'nope'")):
        with pytest.raises(SystemExit) as stop:
            main(["export-c", *argv])
        assert stop.value.code != 0 and words in capsys.readouterr().err
    assert main(["export-c", "--scenario", "genesio_tesi", "--dt", "1e-3", "--out",
                 str(tmp_path / "f"), "--float", "float", "--name", "gt"]) == 0
    assert "arithmetic in float" in (tmp_path / "f" / "gt.c").read_text()


@needs_cc
def test_a_varied_scenario_exports_its_own_values(tmp_path):
    """Parameter overrides (Scenario.varied) reach both the C and the simulation."""
    s = ah.paper.scenario("cart_pendulum_case1_rho1").varied(
        **{"controller.delta1": 2.0, "adaptation.gamma": 2.0, "disturbance.amplitude": 3.0})
    c, sim, _ = _run(s, 1e-3, 1.0, tmp_path)
    assert _relative(c, sim) <= RELATIVE
    source = (tmp_path / "double" / "ahctl.c").read_text()
    assert ".controller_d1 = 2.0," in source and ".adaptation_b = 0.002," in source
    plain, _, _ = _run("cart_pendulum_case1_rho1", 1e-3, 1.0, tmp_path / "plain")
    assert np.max(np.abs(plain["u"] - c["u"])) > 1e-3      # the values made a difference


def test_a_foreign_observer_is_refused_by_name(tmp_path):
    """An observer written as a plain ct.nlsys (Python functions) has no template."""
    s = _scenario_output_feedback()

    def upd(t, x, u, params):
        return [x[1] + 40.0 * (u[0] - x[0]), 400.0 * (u[0] - x[0])]

    foreign = ct.nlsys(upd, lambda t, x, u, params: x, inputs=["y[0]", "u"],
                       outputs=["xhat[0]", "xhat[1]"], states=2, name="my_observer")
    blocks = {**s.blocks, "observer": foreign}
    loop = ah.closed_loop(**blocks)
    own = ah.scenario.Scenario("foreign", loop, np.zeros(loop.nstates), 1.0, (0,), blocks)
    with pytest.raises(ExportError, match=r"observer 'my_observer' is not a block of the "
                                          r"toolbox"):
        ah.export.c_controller(own, 1e-4, tmp_path)


@needs_cc
def test_leakage_and_projection_are_exported(tmp_path):
    """sigma-modification and a projection that binds (alpha_hat reaches 0.02)."""
    s = ah.paper.scenario("cart_pendulum_case1_rho1").varied(
        **{"adaptation.leakage": 0.5, "adaptation.alpha_max": 0.02})
    c, sim, out = _run(s, 1e-3, 2.0, tmp_path)
    assert _relative(c, sim) <= RELATIVE
    assert np.max(out["alpha_hat"]) == pytest.approx(0.02, abs=1e-15)
    source = (tmp_path / "double" / "ahctl.c").read_text()
    a = math.exp(-0.5 * 0.5 * 1e-3)                        # exp(-gamma leakage dt)
    assert f".adaptation_a = {a!r}," in source and ".adaptation_amax = 0.02," in source


@needs_cc
def test_a_luenberger_observer_exports_too(tmp_path):
    base = _scenario_output_feedback()
    obs = ah.observers.luenberger_observer(2, [-20.0, -30.0], limits=[1.0, 2.0])
    blocks = {**base.blocks, "observer": obs}
    loop = ah.closed_loop(**blocks)
    x0 = ah.initial_state(loop, {"plant": [0.05, 0.0], "observer": [0.05, 0.0]})
    s = ah.scenario.Scenario("luenberger", loop, x0, 1.0, (0,), blocks)
    c, sim, _ = _run(s, 1e-3, 1.0, tmp_path)
    assert _relative(c, sim) <= RELATIVE
