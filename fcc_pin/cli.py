"""Command line: ``fcc-pin reproduce | simulate | check-model``."""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from collections.abc import Sequence

from fcc_pin import __version__
from fcc_pin.config import config_to_dict, load_config
from fcc_pin.errors import FccPinError


def _progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.reproduce import (
        format_table,
        process_pool,
        run_reproduction,
        staged_output,
        write_reproduction,
    )
    from fcc_pin.experiments.studies import run_studies
    from fcc_pin.experiments.transient import run_transients
    from fcc_pin.model.check import check_model
    from fcc_pin.report import write_report
    from fcc_pin.report.figures import write_all_figures
    from fcc_pin.viz.export import write_animations

    base = load_config(args.config, args.set)
    with staged_output(args.out, args.force) as staging:
        started = time.perf_counter()
        timings: dict[str, float] = {}
        _progress(f"reproducing Sun, Liang & Wan (2023), Section 4 → {args.out}/")
        with process_pool(args.jobs) as pool:
            reproduction = run_reproduction(base, progress=_progress, executor=pool)
            timings["reproduction (s)"] = time.perf_counter() - started
            _progress("measuring the transients (TDC, NTSM, FCC from rest and from an offset)")
            mark = time.perf_counter()
            transients = run_transients(base, executor=pool, reproduction=reproduction)
            timings["transients (s)"] = time.perf_counter() - mark
            studies = None
            if not args.no_studies:
                _progress("measuring what the paper leaves open (η, integrator, q̈ source, start)")
                mark = time.perf_counter()
                studies = run_studies(base, executor=pool, progress=_progress, quick=args.quick)
                timings["studies (s)"] = time.perf_counter() - mark
        mark = time.perf_counter()
        write_reproduction(reproduction, staging)
        figures = write_all_figures(
            reproduction, staging / "figures", studies=studies, transients=transients
        )
        (staging / "transients.json").write_text(json.dumps(transients.to_json(), indent=2) + "\n")
        if studies is not None:
            (staging / "studies.json").write_text(json.dumps(studies.to_json(), indent=2) + "\n")
        write_animations(reproduction, staging)
        timings["figures and animations (s)"] = time.perf_counter() - mark
        timings["total (s)"] = time.perf_counter() - started
        write_report(
            reproduction,
            studies,
            check_model(),
            staging,
            figures,
            timings=timings,
            transients=transients,
        )
        _progress(f"wrote {len(figures)} figures, report.md/html, one HTML animation per scenario")
    print(format_table(reproduction))
    print(
        f"\nwrote {args.out}/report.html, report.md, results.json, figures/, animations/ and "
        f"runs/ in {time.perf_counter() - started:.1f} s"
    )
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.metrics import compute_metrics
    from fcc_pin.loop.simulation import simulate

    config = load_config(args.config, args.set)
    result = simulate(config)
    metrics = compute_metrics(result)
    if args.save:
        result.save(args.save)
    if args.html:
        from fcc_pin.viz import export_result_html

        export_result_html(result, args.html, time_scale=args.time_scale)
        _progress(f"wrote {args.html} (open it in a browser; it plays offline)")
    if args.json:
        payload = {
            "metrics": metrics.to_dict(),
            "info": result.info(),
            "config": config_to_dict(result.config),  # resolved: M̄, reference, log_every
        }
        print(json.dumps(payload, indent=2))
        return 0
    print(
        f"{result.robot_name}: {config.controller.name}, {config.plant.integrator}, "
        f"L = {config.sim.period:g} s × {config.sim.substeps} sub-steps, "
        f"{result.t.shape[0]} samples in {result.wall_time:.2f} s"
    )
    print(f"window {metrics.window[0]:.3f}–{metrics.window[1]:.3f} s")
    print(f"{'joint':<20}{'MAV (rad)':>12}{'RMS (rad)':>12}{'Var (rad²)':>12}"
          f"{'max|u| (N·m)':>14}{'mean|Δu|':>10}{'saturated':>10}")  # fmt: skip
    for j, name in enumerate(result.joint_names):
        print(
            f"{name:<20}{metrics.MAV[j]:12.3e}{metrics.RMS[j]:12.3e}{metrics.Var[j]:12.3e}"
            f"{metrics.max_u[j]:14.2f}{metrics.mean_du[j]:10.3f}"
            f"{int(result.saturation_count[j]):10d}"
        )
    if args.save:
        print(f"saved {args.save}/timeseries.npz and config.json")
    if args.view:
        _view_live(result, args.time_scale)
    return 0


def _view_live(result: object, time_scale: float) -> None:
    """Serve the animation on 127.0.0.1 until Ctrl-C."""
    from fcc_pin.viz import play, start_server

    with start_server() as viewer:
        play(result, viewer=viewer, time_scale=time_scale, repetitions=1000)
        print(f"meshcat: open {viewer.url} (this machine only); Ctrl-C to stop", flush=True)
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            print("\nviewer stopped")


def _cmd_robustness(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.reproduce import process_pool, staged_output
    from fcc_pin.experiments.robustness import format_table, run_robustness, write_robustness
    from fcc_pin.report.robustness_figures import write_robustness_figures

    base = load_config(args.config, args.set)
    with staged_output(args.out, args.force) as staging:
        started = time.perf_counter()
        _progress(f"robustness study (normal friction + one change per case) → {args.out}/")
        with process_pool(args.jobs) as pool:
            study = run_robustness(base, executor=pool, progress=_progress)
        write_robustness(study, staging)
        write_robustness_figures(study, staging)
    print(format_table(study))
    print(f"\nwrote {args.out}/robustness.json, table.txt and figures in "
          f"{time.perf_counter() - started:.1f} s")  # fmt: skip
    return 0


def _cmd_check_model(args: argparse.Namespace) -> int:
    from fcc_pin.model.check import check_model

    report = check_model(n_states=args.states, seed=args.seed)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(report.format_table())
    return 0 if report.as_expected else 1


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``fcc-pin``."""
    parser = argparse.ArgumentParser(
        prog="fcc-pin",
        description="Friction compensation control (TDE + adaptive fuzzy logic) with Pinocchio.",
    )
    parser.add_argument("--version", action="version", version=f"fcc-pin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    def config_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("--config", metavar="FILE", help="TOML (or JSON) run configuration")
        p.add_argument(
            "--set",
            metavar="KEY=VALUE",
            action="append",
            default=[],
            help="override a config key, e.g. --set controller.eta=500 (repeatable)",
        )

    rep = sub.add_parser("reproduce", help="run the paper's three friction scenarios")
    config_args(rep)
    rep.add_argument("--out", default="results", metavar="DIR", help="output directory")
    rep.add_argument("--force", action="store_true", help="replace an existing --out")
    rep.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    rep.add_argument("--no-studies", action="store_true", help="skip the open-choice studies")
    rep.add_argument("--quick", action="store_true", help="shorter open-choice studies")
    rep.set_defaults(func=_cmd_reproduce)

    rob = sub.add_parser("robustness", help="TDC/NTSM/FCC under sensors, friction, disturbances")
    config_args(rob)
    rob.add_argument("--out", default="robustness", metavar="DIR", help="output directory")
    rob.add_argument("--force", action="store_true", help="replace an existing --out")
    rob.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    rob.set_defaults(func=_cmd_robustness)

    sim = sub.add_parser("simulate", help="run one simulation and print its metrics")
    config_args(sim)
    sim.add_argument("--json", action="store_true", help="print metrics + config as JSON")
    sim.add_argument("--save", metavar="DIR", help="save time series and config into DIR")
    sim.add_argument("--view", action="store_true", help="animate in the browser (meshcat)")
    sim.add_argument("--html", metavar="FILE", help="export the animation as offline HTML")
    sim.add_argument(
        "--time-scale", type=float, default=1.0, help="animation speed (0.5 = half speed)"
    )
    sim.set_defaults(func=_cmd_simulate)

    chk = sub.add_parser("check-model", help="closed form (eqs. 38-41) vs Pinocchio")
    chk.add_argument("--states", type=int, default=1000, help="random states (default 1000)")
    chk.add_argument("--seed", type=int, default=0, help="random seed")
    chk.add_argument("--json", action="store_true", help="print the report as JSON")
    chk.set_defaults(func=_cmd_check_model)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
    print(f"fcc-pin: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``fcc-pin`` console script."""
    args = build_parser().parse_args(argv)
    warnings.showwarning = _show_warning
    try:
        return int(args.func(args))
    except FccPinError as exc:
        print(f"fcc-pin: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fcc-pin: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
