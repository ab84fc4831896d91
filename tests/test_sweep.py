"""Sweeps: reproducible across executors, the records of single runs, nothing lost.

Short horizons (1-3 s) and few runs keep this file fast; the notebook
``05_robustness.ipynb`` runs the full-length studies.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
import pickle
import signal

import numpy as np
import pytest

import adaptive_hinf as ah
from adaptive_hinf import sweep

CART = "cart_pendulum_case1_rho0.3"


def _records(res):
    """Records without the wall times (the one field that may differ)."""
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in res.records]


def _same(a, b):
    assert _records(a) == _records(b)
    np.testing.assert_array_equal(a.errors, b.errors)
    np.testing.assert_array_equal(a.time, b.time)


def killer_scenario(kill: bool = False, kill_marker: str = "", **kwargs):
    """The cart-pendulum scenario; its factory kills the process building it
    when ``kill`` is true, or once when the file ``kill_marker`` exists."""
    if kill_marker:
        try:
            os.rename(kill_marker, kill_marker + ".taken")   # one process wins
        except FileNotFoundError:
            pass
        else:
            os.kill(os.getpid(), signal.SIGKILL)
    if kill:
        os.kill(os.getpid(), signal.SIGKILL)
    s = ah.paper.cart_pendulum_scenario(**kwargs)
    s.recipe = (f"{__name__}:killer_scenario",
                {"kill": kill, "kill_marker": kill_marker, **s.recipe[1]})
    return s


@pytest.fixture(scope="module")
def serial_gt():
    return sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False)


# --- reproducibility ---------------------------------------------------------------

def test_same_records_serially_in_pools_of_any_size(serial_gt):
    again = sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False)
    _same(serial_gt, again)
    for size in (1, 3):
        with cf.ProcessPoolExecutor(size) as ex:
            _same(serial_gt, sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0,
                                               progress=False, executor=ex))
    _same(serial_gt, sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False,
                                       workers=2))
    other = sweep.monte_carlo("genesio_tesi", 4, seed=8, T=2.0, progress=False)
    assert _records(other) != _records(serial_gt)


def test_same_records_on_a_dask_cluster(serial_gt):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        res = sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False,
                                executor=client.get_executor())
    _same(serial_gt, res)


def test_run_i_draws_the_same_whatever_n_and_whatever_else_is_drawn():
    a = sweep.monte_carlo(CART, 2, seed=5, T=1.0, progress=False)
    b = sweep.monte_carlo(CART, 3, seed=5, T=1.0, progress=False)
    assert _records(a) == _records(b)[:2]
    # replacing one distribution leaves the others' draws unchanged
    c = sweep.monte_carlo(CART, 2, seed=5, T=1.0, progress=False,
                          perturb={"disturbance_amplitude": sweep.Uniform(7.0, 8.0)})
    for ra, rc in zip(a.records, c.records, strict=True):
        assert rc["cart_mass_frequency"] == ra["cart_mass_frequency"]
        assert rc["initial_state"] == ra["initial_state"]
        assert 7.0 <= rc["disturbance_amplitude"] <= 8.0


def test_draws_come_from_the_documented_ranges():
    res = sweep.monte_carlo(CART, 6, seed=0, T=0.5, progress=False)
    a = res.column("cart_mass_amplitude")
    assert np.all((0 <= a) & (a <= 0.25)) and np.ptp(a) > 0
    x0 = np.array([r["initial_state"] for r in res.records])
    assert np.all(np.abs(x0) <= [0.5, 1.0]) and np.all(np.ptp(x0, axis=0) > 0)
    assert set(res.parameters) == {"cart_mass_amplitude", "cart_mass_frequency",
                                   "pole_mass_scale", "disturbance_amplitude",
                                   "disturbance_frequency", "initial_state"}


# --- the records against single simulate calls ----------------------------------------

def test_records_equal_single_simulate_calls_with_the_same_draws():
    res = sweep.monte_carlo(CART, 2, seed=11, T=3.0, progress=False)
    for rec, err in zip(res.records, res.errors, strict=True):
        values = {k: rec[k] for k in res.parameters}
        s = ah.paper.cart_pendulum_scenario(case=1, rho=0.3, **values)
        # the draws reach the blocks
        assert s.blocks["disturbance"].params["disturbance.amplitude"] == \
            rec["disturbance_amplitude"]
        np.testing.assert_array_equal(s.initial_state[:2], rec["initial_state"])
        resp = ah.simulate(s.system, np.linspace(0.0, 3.0, 2001), s.initial_state)
        m = ah.tracking_metrics(resp, [0])
        for k in ("max_abs_error_last_5s", "rms_error", "alpha_hat_final", "max_abs_u",
                  "rhs_evaluations"):
            assert rec[k] == m[k], k
        e = ah.tracking_error(resp, [0])
        np.testing.assert_array_equal(err, e[:, ::10])
        assert rec["success"] and rec["feasible"] and rec["message"] == ""
    np.testing.assert_array_equal(res.time, np.linspace(0.0, 3.0, 201))


def test_fixed_values_and_none_in_perturb():
    res = sweep.monte_carlo(CART, 2, seed=1, T=1.0, progress=False, perturb={
        "cart_mass_amplitude": None, "cart_mass_frequency": None, "pole_mass_scale": None,
        "disturbance_amplitude": 0.0, "disturbance_frequency": None,
        "initial_state": None})
    assert res.parameters == ("disturbance_amplitude",)
    nominal = ah.paper.cart_pendulum_scenario(1, 0.3, disturbance_amplitude=0.0)
    m = nominal.metrics(nominal.simulate(T=1.0))
    assert [r["rms_error"] for r in res.records] == [m["rms_error"]] * 2


def test_a_draw_outside_the_design_set_is_flagged():
    """m_c(t) = 1 + 0.3 sin(2t) exceeds m_max = 1.1 (by hand: 1.3 at t = pi/4)."""
    res = sweep.monte_carlo(CART, 2, seed=1, T=2.0, progress=False, perturb={
        "cart_mass_amplitude": lambda rng: 0.3, "cart_mass_frequency": 2.0})
    for r in res.records:
        assert r["outside_design_set"]
        assert "m_c(t) reaches 1.3 kg > m_max = 1.1 kg" in r["design_set_violation"]
    inside = sweep.monte_carlo(CART, 1, seed=1, T=2.0, progress=False, perturb={
        "cart_mass_amplitude": 0.05, "pole_mass_scale": 1.0})
    assert not inside.records[0]["outside_design_set"]
    heavy_pole = sweep.monte_carlo(CART, 1, seed=1, T=2.0, progress=False, perturb={
        "cart_mass_amplitude": 0.05, "pole_mass_scale": 2.0})   # 2 * 0.627 at t = 1
    assert "m_p(t)" in heavy_pole.records[0]["design_set_violation"]


def test_a_diverging_drive_is_flagged():
    res = sweep.monte_carlo("genesio_tesi", 1, seed=0, T=3.0, progress=False, perturb={
        "drive_initial_state": (20.0, 0.0, 0.0)}, max_evaluations=20_000)
    r = res.records[0]
    assert r["outside_design_set"] and "diverges" in r["design_set_violation"]
    assert not r["success"] and "budget of 20000" in r["message"]


# --- failed runs and infeasible grid points ------------------------------------------

def test_a_failed_run_is_recorded_not_fatal():
    """x1(0) = 1.55 rad, x2(0) = 10 rad/s: the pole passes |x1| = pi/2 at once."""
    res = sweep.monte_carlo(CART, 2, seed=0, T=3.0, progress=False, perturb={
        "initial_state": (1.55, 10.0), "disturbance_amplitude": sweep.Uniform(0.0, 1.0)})
    assert [r["success"] for r in res.records] == [False, False]
    assert "SimulationError" in res.records[0]["message"]
    assert "b(X)" in res.records[0]["message"]
    assert math.isnan(res.records[0]["rms_error"]) and np.isnan(res.errors[0]).all()
    assert res.counts()["failed"] == 2
    assert math.isnan(res.summary()["rms_error"][0.5])


def test_infeasible_grid_points_are_recorded_with_the_reason():
    res = sweep.grid(CART, {"poles": [(-1 + 1j, -1 - 1j), (1.0, -2.0)],
                            "r": [0.09, 1.0]}, T=1.0, progress=False)
    feasible = [r["feasible"] for r in res.records]
    # (-1 +- 1j, r = 0.09): the paper's design; r = 1 > rho^2 = 0.09 makes (6) a
    # bounded-real condition the paper's P fails; pole +1 fails the Hurwitz test
    assert feasible == [True, False, False, False]
    assert "does not satisfy (6)" in res.records[1]["message"]
    assert "negative real part" in res.records[2]["message"]
    assert res.counts() == {"runs": 4, "succeeded": 1, "failed": 0, "infeasible": 3,
                            "outside_design_set": 0}
    gt = sweep.grid("genesio_tesi", {"K": [(2, 2, 2), (-1, 2, 2)]}, T=1.0, progress=False)
    assert [r["feasible"] for r in gt.records] == [True, False]
    assert "Hurwitz" in gt.records[1]["message"]


def test_grid_varies_each_named_design_value():
    res = sweep.grid(CART, {"rho": [0.3, 1.0], "gamma": [0.5, 5.0]}, T=3.0, progress=False)
    assert [(r["rho"], r["gamma"]) for r in res.records] == [
        (0.3, 0.5), (0.3, 5.0), (1.0, 0.5), (1.0, 5.0)]
    one = ah.paper.cart_pendulum_scenario(1, 1.0, gamma=5.0)
    m = one.metrics(one.simulate(T=3.0))
    assert res.records[3]["alpha_hat_final"] == m["alpha_hat_final"]
    # gamma scales the adaptation: larger gamma, larger alpha_hat(T)
    assert res.records[1]["alpha_hat_final"] > res.records[0]["alpha_hat_final"]


# --- nothing lost: out=, resume=, dying workers, breaking executors -------------------

def test_out_and_resume_give_the_uninterrupted_result(tmp_path, serial_gt):
    path = tmp_path / "gt.jsonl"
    first = sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False, out=path)
    _same(serial_gt, first)
    lines = path.read_text().splitlines()
    assert json.loads(lines[0])["format"] == "adaptive_hinf.sweep/1" and len(lines) == 5
    # a crash after two runs, the third record cut short
    path.write_text("\n".join(lines[:3] + [lines[3][:40]]))   # no newline at the end
    with pytest.raises(ValueError, match="resume=True"):
        sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False, out=path)
    resumed = sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False,
                                out=path, resume=True)
    _same(serial_gt, resumed)
    # the cut line was ended before appending: the file holds every record whole
    text = path.read_text().splitlines()
    assert text[3] == lines[3][:40] and len(text) == 6
    path.write_text("\n".join(text[:3] + text[4:]) + "\n")
    _same(serial_gt, sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False,
                                       out=path, resume=True))
    with pytest.raises(ValueError, match="seed"):
        sweep.monte_carlo("genesio_tesi", 4, seed=8, T=2.0, progress=False, out=path,
                          resume=True)


def test_resume_with_a_larger_n_extends_a_finished_sweep(tmp_path, serial_gt):
    path = tmp_path / "gt.jsonl"
    sweep.monte_carlo("genesio_tesi", 2, seed=7, T=2.0, progress=False, out=path)
    assert json.loads(path.read_text().splitlines()[0])["n"] == 2
    extended = sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False,
                                 out=path, resume=True)
    _same(serial_gt, extended)          # the same as 4 runs made at once
    lines = path.read_text().splitlines()
    assert json.loads(lines[0])["n"] == 4 and len(lines) == 5
    assert [json.loads(x)["run"] for x in lines[1:]] == [0, 1, 2, 3]   # 2 and 3 appended
    again = sweep.monte_carlo("genesio_tesi", 4, seed=7, T=2.0, progress=False, out=path,
                              resume=True)
    _same(serial_gt, again)
    assert path.read_text().splitlines() == lines                      # nothing ran
    with pytest.raises(ValueError, match="n = 4"):
        sweep.monte_carlo("genesio_tesi", 3, seed=7, T=2.0, progress=False, out=path,
                          resume=True)


def test_a_dying_worker_of_the_own_pool_makes_a_failed_record():
    base = killer_scenario(case=1, rho=0.3)
    res = sweep.grid(base, {"kill": [False, True, False, False]}, T=1.0, workers=2,
                     progress=False)
    assert [r["success"] for r in res.records] == [True, False, True, True]
    msg = res.records[1]["message"]
    assert "worker process" in msg and "died" in msg and "SIGKILL" in msg
    ref = sweep.grid(base, {"kill": [False]}, T=1.0, progress=False)
    assert _records(res)[0] == _records(ref)[0]
    assert _records(res)[2]["rms_error"] == _records(ref)[0]["rms_error"]


def test_a_breaking_user_executor_stops_with_records_kept(tmp_path):
    marker = tmp_path / "kill-once"
    base = killer_scenario(case=1, rho=0.3, kill_marker=str(marker))
    marker.write_text("")   # the first worker to build a scenario dies
    values = {"gamma": [0.5, 1.0, 2.0, 4.0]}
    path = tmp_path / "grid.jsonl"
    with cf.ProcessPoolExecutor(2) as ex, pytest.raises(sweep.SweepInterrupted) as info:
        sweep.grid(base, values, T=1.0, executor=ex, progress=False, out=path)
    assert "resume=True" in str(info.value) and str(path) in str(info.value)
    kept = info.value.result
    assert len(kept) < 4 and not marker.exists()
    resumed = sweep.grid(base, values, T=1.0, progress=False, out=path, resume=True)
    _same(resumed, sweep.grid(base, values, T=1.0, progress=False))
    for r in kept.records:
        assert r == resumed.records[r["run"]] | {"wall_time_s": r["wall_time_s"]}


# --- the result ----------------------------------------------------------------------

def test_to_pandas_summary_csv_and_pickle(tmp_path, serial_gt):
    df = serial_gt.to_pandas()
    assert len(df) == 4 and "theta_amplitude[2]" in df.columns
    assert df["rms_error"].tolist() == serial_gt.column("rms_error").tolist()
    s = serial_gt.summary((0.0, 0.5, 1.0))
    v = serial_gt.column("max_abs_u")
    assert s["max_abs_u"][0.0] == v.min() and s["max_abs_u"][1.0] == v.max()
    assert s["max_abs_u"][0.5] == float(np.median(v))
    p = serial_gt.to_csv(tmp_path / "x.csv")
    assert len(p.read_text().splitlines()) == 5
    assert pickle.loads(pickle.dumps(serial_gt)).records == serial_gt.records



def test_public_objects_are_named_by_the_package_and_pickle_under_it(serial_gt):
    """Defined in private modules, the public objects name ``adaptive_hinf.sweep``
    (their pages and pickles), not the module that defines them."""
    for name in sweep.__all__:
        obj = getattr(sweep, name)
        if callable(obj):
            assert obj.__module__ == "adaptive_hinf.sweep", name
    assert sweep.SweepResult.counts.__module__ == "adaptive_hinf.sweep"
    for obj in (serial_gt, sweep.Uniform([0.0, 1.0], [1.0, 2.0]), sweep.Normal(1.0, 0.1)):
        data = pickle.dumps(obj)
        assert b"adaptive_hinf.sweep._" not in data, type(obj).__name__
        back = pickle.loads(data)
        assert type(back) is type(obj)
        if isinstance(obj, sweep.SweepResult):
            _same(back, obj)
        else:
            assert back == obj

def test_progress_bar_when_asked(capsys):
    pytest.importorskip("tqdm")
    sweep.grid(CART, {"gamma": [0.5]}, T=0.5, progress=True)
    assert "1/1" in capsys.readouterr().err
    sweep.grid(CART, {"gamma": [0.5]}, T=0.5, progress=False)
    assert capsys.readouterr().err == ""


def test_factories_keep_their_keywords_in_the_recipe():
    s = ah.paper.cart_pendulum_scenario(2, 0.3, gamma=2.0, poles=(-2, -3),
                                        initial_state=(0.1, 0.2))
    again = s.rebuild()
    assert again.recipe == s.recipe and again.design["gamma"] == 2.0
    np.testing.assert_allclose(again.design["K"], [6.0, 5.0])   # (s+2)(s+3)
    g = ah.paper.genesio_tesi_scenario(theta_amplitude=(9, 2, 1), W=np.diag([1, 2, 3]))
    assert pickle.loads(pickle.dumps(g.recipe)) == g.recipe
    # theta(t) of the response: a(t) = 9 sin t at t = 1 (by hand)
    f = g.blocks["plant"].f([1.0, 0.0, 0.0], 1.0)
    assert f == pytest.approx(-9 * math.sin(1.0) + 1.0, rel=1e-14)


def test_command_line_sweep_writes_csv_and_figures(tmp_path, capsys):
    from adaptive_hinf.__main__ import main

    assert main(["sweep", "--scenario", CART, "-n", "3", "--seed", "2", "--T", "1",
                 "--workers", "2", "--out", str(tmp_path), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "3 runs, 3 succeeded" in text
    rows = (tmp_path / "sweep.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("run,cart_mass_amplitude")
    for f in ("sweep_error_envelope.png", "sweep_histograms.png", "sweep.jsonl"):
        assert (tmp_path / f).stat().st_size > 0
    same = sweep.monte_carlo(CART, 3, seed=2, T=1.0, progress=False)
    csv_rms = [float(dict(zip(rows[0].split(","), r.split(","), strict=True))["rms_error"])
               for r in rows[1:]]
    assert csv_rms == [r["rms_error"] for r in same.records]
    with pytest.raises(SystemExit):   # the sweep file exists: resume or another DIR
        main(["sweep", "--scenario", CART, "-n", "3", "--seed", "2", "--T", "1",
              "--out", str(tmp_path), "--no-progress", "--no-plots"])


def test_command_line_sweep_runs_a_compiled_ensemble(tmp_path, capsys):
    """--integrator compiled: the ensemble's records, those of the same call."""
    pytest.importorskip("numba", reason="the fast extra (numba) is not installed")
    from adaptive_hinf.__main__ import main

    assert main(["sweep", "--scenario", CART, "-n", "3", "--seed", "2", "--T", "1",
                 "--integrator", "compiled", "--out", str(tmp_path), "--no-progress",
                 "--no-plots"]) == 0
    assert "3 runs, 3 succeeded" in capsys.readouterr().out
    same = sweep.monte_carlo(CART, 3, seed=2, T=1.0, progress=False, integrator="compiled")
    header = json.loads((tmp_path / "sweep.jsonl").read_text().splitlines()[0])
    assert header["integrator"] == "compiled"
    rows = (tmp_path / "sweep.csv").read_text().splitlines()
    csv_rms = [float(dict(zip(rows[0].split(","), r.split(","), strict=True))["rms_error"])
               for r in rows[1:]]
    assert csv_rms == [r["rms_error"] for r in same.records]
    with pytest.raises(SystemExit):
        main(["sweep", "--scenario", CART, "-n", "3", "--seed", "2", "--integrator", "auto",
              "--out", str(tmp_path / "other"), "--no-progress", "--no-plots"])


def test_resume_refuses_records_drawn_otherwise(tmp_path):
    path = tmp_path / "mc.jsonl"
    sweep.monte_carlo(CART, 2, seed=3, T=0.5, progress=False, out=path)
    with pytest.raises(ValueError, match="other values"):
        sweep.monte_carlo(CART, 2, seed=3, T=0.5, progress=False, out=path, resume=True,
                          perturb={"pole_mass_scale": sweep.Uniform(3.0, 4.0)})
    done = sweep.monte_carlo(CART, 2, seed=3, T=0.5, progress=False, out=path, resume=True)
    assert len(done) == 2 and len(path.read_text().splitlines()) == 3   # nothing re-run


def test_genesio_tesi_records_equal_single_runs_with_the_same_draws(serial_gt):
    for rec in serial_gt.records[:2]:
        s = ah.paper.genesio_tesi_scenario(**{k: rec[k] for k in serial_gt.parameters})
        np.testing.assert_array_equal(s.initial_state[3:6], rec["drive_initial_state"])
        m = s.metrics(s.simulate(T=2.0))
        assert rec["max_abs_error_last_5s"] == m["max_abs_error_last_5s"]
        assert rec["alpha_hat_final"] == m["alpha_hat_final"]


def test_a_scenario_family_without_defaults_runs_with_perturb():
    """Any factory with a recipe (here this file's): perturb names its keywords."""
    base = killer_scenario(case=2, rho=1.0)
    res = sweep.monte_carlo(base, 2, seed=0, T=1.0, progress=False,
                            perturb={"gamma": sweep.Normal(1.0, 0.2, low=0.1)})
    assert res.parameters == ("gamma",) and res.factory.endswith(":killer_scenario")
    gammas = res.column("gamma")
    assert gammas[0] != gammas[1] and np.all(gammas >= 0.1)
    assert not any(r["outside_design_set"] for r in res.records)   # no design-set check
    one = ah.paper.cart_pendulum_scenario(2, 1.0, gamma=float(gammas[1]))
    assert res.records[1]["alpha_hat_final"] == one.metrics(one.simulate(T=1.0))[
        "alpha_hat_final"]


def _no_heavy_masses(kwargs, T, response):
    return "gamma above 3" if kwargs["gamma"] > 3 else ""


def test_register_family_gives_defaults_and_a_design_set_check():
    factory = f"{__name__}:killer_scenario"
    sweep.register_family(factory, {"gamma": sweep.Uniform(1.0, 5.0)},
                          design_set=_no_heavy_masses)
    try:
        res = sweep.monte_carlo(killer_scenario(), 6, seed=0, T=0.5, progress=False)
    finally:
        sweep.unregister_family(factory)
    g = res.column("gamma")
    flags = res.column("outside_design_set").astype(bool)
    assert np.array_equal(flags, g > 3) and 0 < flags.sum() < 6
    assert all(r["design_set_violation"] == ("gamma above 3" if f else "")
               for r, f in zip(res.records, flags, strict=True))
