"""Command line: ``python -m adaptive_hinf reproduce --out DIR``,
``python -m adaptive_hinf sweep --scenario NAME -n N --seed S --out DIR``,
``python -m adaptive_hinf tune [--actuator-lag W] [--out DIR]``,
``python -m adaptive_hinf export-c --scenario NAME --dt DT --out DIR``."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from . import __version__
from . import comparison as cmp
from .config import INTEGRATORS
from .paper import SCENARIOS, scenario

_FIELDS = ("T", "max_abs_error_last_5s", "rms_error", "alpha_hat_final", "max_abs_u",
           "rhs_evaluations", "wall_time_s")


def _table(results: dict) -> str:
    head = (f"{'scenario':28s} {'T [s]':>6s} {'max|e| last 5s':>15s} {'rms e':>10s} "
            f"{'alpha_hat(T)':>12s} {'max|u|':>9s} {'rhs evals':>10s} {'wall [s]':>9s}")
    lines = [head, "-" * len(head)]
    for name, m in results.items():
        lines.append(f"{name:28s} {m['T']:6.0f} {m['max_abs_error_last_5s']:15.3e} "
                     f"{m['rms_error']:10.3e} {m['alpha_hat_final']:12.4f} "
                     f"{m['max_abs_u']:9.3f} {m['rhs_evaluations']:10d} "
                     f"{m['wall_time_s']:9.2f}")
    return "\n".join(lines)


def _figures(responses: dict, out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plotting

    written = []

    def save(fig, fname):
        path = out / fname
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)

    for case, fig_no in ((1, 1), (2, 2)):
        runs = {f"rho = {rho}": responses[f"cart_pendulum_case{case}_rho{rho}"]
                for rho in ("1", "0.3") if f"cart_pendulum_case{case}_rho{rho}" in responses}
        if runs:
            d = "2 sin 5t" if case == 1 else "2 exp(-0.5t) sin 5t"
            save(plotting.plot_tracking(runs, title=f"Cart-pendulum, Theorem 1, "
                                        f"case {case}: d = {d}"),
                 f"fig{fig_no}_cart_pendulum_case{case}.png")
    for name, tag in (("genesio_tesi", "designed P"), ("genesio_tesi_paper_P", "printed P")):
        if name in responses:
            r = responses[name]
            suffix = "" if name == "genesio_tesi" else "_paper_P"
            save(plotting.plot_synchronization(
                r, title=f"Genesio-Tesi, Theorem 2 ({tag}): drive (dotted) and response (solid)"),
                f"fig3_genesio_tesi_states{suffix}.png")
            save(plotting.plot_synchronization_errors(
                r, title=f"Genesio-Tesi ({tag}): synchronisation errors"),
                f"fig4_genesio_tesi_errors{suffix}.png")
            save(plotting.plot_control(r, title=f"Genesio-Tesi ({tag}): control input"),
                 f"fig5_genesio_tesi_control{suffix}.png")
    return written


def reproduce(out: str | os.PathLike, names=None, plots: bool = True,
              gallery: bool = False) -> dict:
    """Run the paper's scenarios, write ``metrics.json`` (and figures) to ``out``.

    With ``gallery=True`` the tasks of :mod:`adaptive_hinf.gallery` run too,
    into ``metrics.json``'s ``'gallery'`` entry.

    Returns the metrics, ``{name: {field: value}}``.
    """
    names = list(SCENARIOS) if not names else list(names)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results, responses = {}, {}
    for name in names:
        s = scenario(name)
        r = s.simulate()
        responses[name] = r
        m = s.metrics(r)
        results[name] = {k: m[k] for k in _FIELDS}
    payload = {"adaptive_hinf": __version__, "samples": 2001, "scenarios": results}
    if gallery:
        gal, gal_responses = _run_gallery()
        payload["gallery"] = gal
    (out / "metrics.json").write_text(json.dumps(payload, indent=2) + "\n")
    print(_table(results))
    if gallery:
        print("\nPlant gallery (adaptive_hinf.gallery):")
        print(_gallery_table(gal))
    print(f"\nwrote {out / 'metrics.json'}")
    if plots:
        for path in _figures(responses, out):
            print(f"wrote {path}")
        if gallery:
            for path in _gallery_figures(gal_responses, out):
                print(f"wrote {path}")
    if gallery:
        return {**results, **{f"gallery/{k}": v for k, v in gal.items()}}
    return results


def _run_gallery() -> tuple[dict, dict]:
    """Every gallery task at its defaults: metrics (with the tracking claim's
    ratio and the certificates' verdicts) and responses."""
    from . import certificates
    from . import gallery as gal

    results, responses = {}, {}
    for name in gal.SCENARIOS:
        s = gal.scenario(name)
        r = s.simulate()
        m = s.metrics(r)
        entry = {k: m[k] for k in _FIELDS}
        amp = s.design["amplitude"]
        entry["reference_amplitude"] = amp
        entry["error_over_amplitude"] = m["max_abs_error_last_5s"] / amp
        entry["tracks"] = bool(entry["error_over_amplitude"] <= 0.05)
        report = certificates.check(s, r)
        entry["certificates"] = {c.label: bool(c.holds) for c in
                                 (*report.preconditions.values(), *report.values())}
        entry["corrected_certificates_hold"] = all(
            c.holds for lab, c in report.items() if lab.endswith("corrected"))
        results[name] = entry
        responses[name] = (s, r)
    return results, responses


def _gallery_table(results: dict) -> str:
    head = (f"{'task':22s} {'T [s]':>6s} {'max|e| last 5s':>15s} {'/ amplitude':>11s} "
            f"{'max|u|':>10s} {'alpha_hat(T)':>12s} {'corrected':>9s} {'rhs evals':>10s} "
            f"{'wall [s]':>9s}")
    lines = [head, "-" * len(head)]
    for name, m in results.items():
        lines.append(f"{name:22s} {m['T']:6.0f} {m['max_abs_error_last_5s']:15.3e} "
                     f"{m['error_over_amplitude']:11.4f} {m['max_abs_u']:10.4g} "
                     f"{m['alpha_hat_final']:12.4g} "
                     f"{'hold' if m['corrected_certificates_hold'] else 'FAIL':>9s} "
                     f"{m['rhs_evaluations']:10d} {m['wall_time_s']:9.2f}")
    return "\n".join(lines)


def _gallery_figures(responses: dict, out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plotting

    written = []
    for name, (s, r) in responses.items():
        yu, uu = s.design["units"]
        if len(s.error_components) > 1:     # the whole state tracked: drive against response
            fig = plotting.plot_synchronization(r, title=f"{s.description}: drive (dotted) "
                                                "and response (solid)")
        else:
            fig = plotting.plot_tracking({"": r}, output_unit=yu, input_unit=uu,
                                         title=s.description)
        path = out / f"gallery_{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def sweep(scenario_name: str, n: int, seed: int, out: str | os.PathLike, *,
          workers: int | None = None, T: float | None = None, resume: bool = False,
          plots: bool = True, progress: bool = True, integrator: str | None = None):
    """Monte-Carlo sweep of one scenario (:func:`adaptive_hinf.sweep.monte_carlo`
    with the default perturbations): writes ``out/sweep.jsonl`` (the records as
    they finish; ``resume=True`` continues it), ``out/sweep.csv`` and the
    figures ``out/sweep_error_envelope.png`` and ``out/sweep_histograms.png``.
    ``integrator='compiled'`` without ``workers`` runs it as an ensemble.

    Returns the :class:`~adaptive_hinf.sweep.SweepResult`.
    """
    from . import sweep as _sweep

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    res = _sweep.monte_carlo(scenario_name, n, seed, workers=workers, T=T,
                             out=out / "sweep.jsonl", resume=resume, progress=progress,
                             integrator=integrator)
    csv = res.to_csv(out / "sweep.csv")
    summ = res.summary((0.05, 0.5, 0.95))
    c = summ["counts"]
    print(f"{scenario_name}: {c['runs']} runs, {c['succeeded']} succeeded, {c['failed']} "
          f"failed, {c['infeasible']} could not be built, {c['outside_design_set']} drawn "
          "outside the set the bounds were designed for")
    print(f"{'metric':24s} {'5 %':>11s} {'median':>11s} {'95 %':>11s}")
    for m in _sweep.METRICS:
        q = summ[m]
        print(f"{m:24s} {q[0.05]:11.4g} {q[0.5]:11.4g} {q[0.95]:11.4g}")
    print(f"\nwrote {out / 'sweep.jsonl'}\nwrote {csv}")
    if plots:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.figure import Figure

        from . import plotting

        unit = "rad" if scenario_name.startswith("cart") else ""
        ax = plotting.plot_error_envelope(res, unit=unit)
        ax.set_title(f"{scenario_name}: tracking error over {c['succeeded']} runs")
        fig = ax.figure
        assert isinstance(fig, Figure)      # drawn on a new figure, not a subfigure
        fig.savefig(out / "sweep_error_envelope.png", dpi=120)
        plt.close(fig)
        units = ({"max_abs_error_last_5s": "rad", "rms_error": "rad", "max_abs_u": "N"}
                 if unit else None)
        axes = plotting.plot_metric_histograms(res, units=units)
        axes[0].figure.savefig(out / "sweep_histograms.png", dpi=120)
        plt.close(axes[0].figure)
        for f in ("sweep_error_envelope.png", "sweep_histograms.png"):
            print(f"wrote {out / f}")
    return res


def tune(out: str | os.PathLike | None = None, *, actuator_lag: float | None = None,
         pairs=None, grid=None) -> dict:
    """The baselines' tuning rule at full size (:func:`adaptive_hinf.comparison.tune` on
    :data:`~adaptive_hinf.comparison.TUNING_GRID`), every tuned baseline: prints the gain
    the rule chooses beside the stored one (:data:`~adaptive_hinf.comparison.TUNED_GAINS`,
    or :data:`~adaptive_hinf.comparison.TUNED_GAINS_LAGGED` behind ``actuator_lag``) and
    the stored gain's late error over the grid's best, and writes ``out/tuning.json``.

    The test suite re-derives the tuning on a reduced grid; this is the full run (about
    a minute behind the actuator).  ``pairs`` (``(plant, controller)`` keys of the
    stored gains) and ``grid`` (values that hold the stored gains) make it smaller.
    Returns ``{(plant, controller): result of tune}``.
    """
    stored = cmp.TUNED_GAINS if actuator_lag is None else cmp.TUNED_GAINS_LAGGED
    pairs = list(stored) if pairs is None else [tuple(p) for p in pairs]
    grid = cmp.TUNING_GRID if grid is None else tuple(grid)
    print(f"tuning rule on {len(grid)} values from {grid[0]:g} to {grid[-1]:g}, "
          + ("ideal actuator" if actuator_lag is None else
             f"behind 1/(1 + s/{actuator_lag:g})"))
    print(f"{'plant':14s} {'controller':22s} {'knob':15s} {'chosen':>9s} {'stored':>9s} "
          f"{'late error':>11s} {'stored/best':>11s} {'max|u|':>8s} {'budget':>8s} saturated")
    results = {}
    for plant, controller in pairs:
        gain = stored[(plant, controller)]
        res = cmp.tune(plant, controller, grid=grid, actuator_lag=actuator_lag)
        runs = {g: e for g, _, e in (res["tried_saturated"] or res["tried"])}
        ratio = runs[gain] / res["max_abs_error_last_5s"]
        print(f"{plant:14s} {controller:22s} {cmp.TUNING_KNOBS[controller]:15s} "
              f"{res['gain']:9.3g} {gain:9.3g} {res['max_abs_error_last_5s']:11.4g} "
              f"{ratio:11.4g} {res['max_abs_u']:8.4g} {res['target']:8.4g} "
              f"{'yes' if res['u_max'] is not None else 'no'}")
        results[(plant, controller)] = res
    if out is not None:
        path = Path(out)
        path.mkdir(parents=True, exist_ok=True)
        payload = {"actuator_lag": actuator_lag, "grid": list(grid),
                   "runs": [{"plant": p, "controller": c, "stored": stored[(p, c)], **r}
                            for (p, c), r in results.items()]}
        (path / "tuning.json").write_text(json.dumps(payload, indent=2) + "\n")
        print(f"\nwrote {path / 'tuning.json'}")
    return results


def export_c(scenario_name: str, dt: float, out: str | os.PathLike, *, name: str = "ahctl",
             float_type: str = "double", overwrite: bool = False) -> tuple[Path, Path]:
    """Write the scenario's sampled controller as C (:func:`adaptive_hinf.export.c_controller`)
    and print the paths and the check of the sample period."""
    from . import export

    paths = export.c_controller(scenario_name, dt, out, name=name, float_type=float_type,
                                overwrite=overwrite)
    limit, why = export.sample_period_limit(export.as_scenario(scenario_name))
    print(f"{scenario_name}: the controller at dt = {dt:g} s in {float_type} "
          f"(dt <= {limit:.3g} s: {why})")
    for p in paths:
        print(f"wrote {p}")
    return paths


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m adaptive_hinf",
        description="Robust adaptive tracking control of uncertain control-affine systems.")
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="run the paper's scenarios (Sect. 4)")
    rep.add_argument("--out", required=True, help="directory for metrics.json and figures")
    rep.add_argument("--scenario", action="append", choices=list(SCENARIOS),
                     help="run only this scenario (repeatable); default all six")
    rep.add_argument("--no-plots", action="store_true", help="skip the figures")
    rep.add_argument("--gallery", action="store_true",
                     help="also run every task of the plant gallery (adaptive_hinf.gallery)")
    swp = sub.add_parser("sweep", help="Monte-Carlo runs of one scenario with its "
                         "uncertain quantities drawn afresh (adaptive_hinf.sweep)")
    swp.add_argument("--scenario", required=True, choices=list(SCENARIOS))
    swp.add_argument("-n", type=int, required=True, help="number of runs")
    swp.add_argument("--seed", type=int, required=True, help="seed of the draws")
    swp.add_argument("--workers", type=int, default=None,
                     help="worker processes (default: run in this process)")
    swp.add_argument("--T", type=float, default=None, help="horizon [s] (default the "
                     "scenario's)")
    swp.add_argument("--integrator", default=None,
                     choices=[i for i in INTEGRATORS if i != "auto"],
                     help="every run's integrator (default simulate's); 'compiled' "
                     "without --workers runs the sweep as one compiled ensemble (the "
                     "fast extra)")
    swp.add_argument("--out", required=True,
                     help="directory for sweep.jsonl, sweep.csv and the figures")
    swp.add_argument("--resume", action="store_true",
                     help="continue the sweep in DIR/sweep.jsonl (only the missing runs)")
    swp.add_argument("--no-plots", action="store_true", help="skip the figures")
    swp.add_argument("--no-progress", action="store_true", help="no progress bar")
    tun = sub.add_parser("tune", help="the baselines' tuning rule at full size "
                         "(adaptive_hinf.comparison.tune), chosen against stored gains")
    tun.add_argument("--actuator-lag", type=float, default=None,
                     help="tune behind a first-order actuator of this corner frequency "
                     "[rad/s] (the stored TUNED_GAINS_LAGGED: 20)")
    tun.add_argument("--out", default=None, help="directory for tuning.json")
    exc_ = sub.add_parser("export-c", help="the sampled controller of a scenario as C99 "
                          "(adaptive_hinf.export.c_controller)")
    exc_.add_argument("--scenario", required=True,
                      help="a scenario of paper.SCENARIOS or gallery.SCENARIOS")
    exc_.add_argument("--dt", type=float, required=True, help="sample period [s]")
    exc_.add_argument("--out", required=True, help="directory for NAME.h and NAME.c")
    exc_.add_argument("--name", default="ahctl", help="prefix of the files and functions")
    exc_.add_argument("--float", dest="float_type", default="double",
                      choices=["double", "float"], help="the controller's arithmetic")
    exc_.add_argument("--overwrite", action="store_true", help="replace existing files")
    args = parser.parse_args(argv)
    if args.command == "reproduce":
        reproduce(args.out, args.scenario, plots=not args.no_plots, gallery=args.gallery)
    elif args.command == "tune":
        try:
            tune(args.out, actuator_lag=args.actuator_lag)
        except ValueError as exc:
            parser.error(str(exc))
    elif args.command == "export-c":
        try:
            export_c(args.scenario, args.dt, args.out, name=args.name,
                     float_type=args.float_type, overwrite=args.overwrite)
        except ValueError as exc:
            parser.error(str(exc))
    elif args.command == "sweep":
        try:
            sweep(args.scenario, args.n, args.seed, args.out, workers=args.workers, T=args.T,
                  resume=args.resume, plots=not args.no_plots,
                  progress=not args.no_progress, integrator=args.integrator)
        except ValueError as exc:
            parser.error(str(exc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
