"""Command line: ``fcc-pin reproduce | simulate | tune | benchmark`` and more."""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from collections.abc import Sequence

from fcc_pin import progress as _bars
from fcc_pin.config import config_to_dict, load_config
from fcc_pin.errors import FccPinError
from fcc_pin.version import __version__


def _progress(message: str) -> None:
    _bars.message(message)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.reproduce import format_table
    from fcc_pin.pipeline import reproduce

    started = time.perf_counter()
    base = load_config(args.config, args.set)
    reproduction = reproduce(
        base,
        args.out,
        studies=args.studies and not args.no_studies,
        quick=args.quick,
        force=args.force,
        workers=args.jobs or None,  # --jobs 0: every core, as before
        progress=_progress,
        retune=args.retune,
    )
    print(format_table(reproduction))
    print(
        f"\nwrote {args.out}/report.html, report.md, results.json, figures/, animations/ and "
        f"runs/ in {time.perf_counter() - started:.1f} s"
    )
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.metrics import compute_metrics
    from fcc_pin.loop.memory import check_run_memory
    from fcc_pin.model.robot import load_robot_from_config
    from fcc_pin.runs.estimate import estimate_seconds

    config = load_config(args.config, args.set)
    robot = load_robot_from_config(config.robot)
    # A run refused for memory says only that (one line); any other run prints its
    # estimate before the loop compiles or allocates anything. --write-log runs the
    # loop a second time (every sample logged).
    check_run_memory(config, robot.n_joints)
    if _bars.pending():
        runs = 2 if args.write_log else 1
        _bars.announce("simulate", runs * estimate_seconds([config], robot=robot))
    from fcc_pin.loop.simulation import simulate

    with _bars.bar(config.n_steps, unit="period", desc="simulate") as update:
        result = simulate(config, robot=robot, progress=update if update.shown else None)
    metrics = compute_metrics(result)
    if args.save:
        result.save(args.save)
    if args.write_log:
        from fcc_pin.experiments.simulated_log import LogNoise, write_simulated_log

        noise = LogNoise(*args.log_noise) if args.log_noise else LogNoise()
        write_simulated_log(config, args.write_log, noise, seed=config.sim.seed)
        _progress(f"wrote the log {args.write_log} (a second run, every sample)")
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
    from fcc_pin.experiments.robustness import format_table
    from fcc_pin.pipeline import robustness

    started = time.perf_counter()
    base = load_config(args.config, args.set)
    workers = args.jobs or None  # --jobs 0: every core, as before
    study = robustness(base, args.out, force=args.force, workers=workers, progress=_progress)
    print(format_table(study))
    print(f"\nwrote {args.out}/robustness.json, table.txt and figures in "
          f"{time.perf_counter() - started:.1f} s")  # fmt: skip
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.sweep import build_spec
    from fcc_pin.pipeline import sweep

    base = load_config(args.config, args.set)
    spec = build_spec(
        base,
        grid=args.grid,
        random=args.random,
        lhs=args.lhs,
        samples=args.samples,
        sample_seed=args.sample_seed,
        seeds=args.seeds,
    )
    bars: list[_bars.Bar] = []
    where = args.scheduler or (f"{args.workers} local workers" if args.workers else "local workers")

    def update(done: int, total: int) -> None:
        bars[0](done, total)

    def start(todo: int, done: int) -> None:
        bars.append(_bars.bar(todo, unit="run", desc="sweep", initial=done))
        _progress(
            f"sweep: {todo + done} points, {todo} to run ({done} already done) on {where} "
            f"→ {args.out}/"
        )

    try:
        run, figures = sweep(
            spec,
            base,
            args.out,
            metric=args.metric,
            force=args.force,
            workers=args.workers,
            scheduler=args.scheduler,
            batch_size=args.batch_size,
            progress=update,
            on_start=start,
        )
    finally:
        for bar in bars:
            bar.close()
    print(run.summary())
    for path in figures:
        print(f"wrote {path}")
    return 0


def _cmd_stability(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.stability import format_table, settings_from
    from fcc_pin.pipeline import stability

    settings = settings_from(args.duration, args.rtol, args.s_max, args.workers)
    base = load_config(args.config, args.set)
    report, paths = stability(base, settings, args.out, force=args.force,
                              progress=None if args.json else _progress)  # fmt: skip
    if args.json:
        print(json.dumps(report.to_json(), indent=2))
        return 0
    print(format_table(report))
    for path in paths:
        print(f"wrote {path}")
    return 0


def _log_inputs(args: argparse.Namespace, law: str | None = None) -> tuple[object, object, object]:
    """The config, the robot and the validated log of ``replay`` / ``identify`` (``law``).

    The time estimate, from the log's size, comes before the log is read.
    """
    from fcc_pin.identification.filtering import check_window
    from fcc_pin.identification.log import read_log
    from fcc_pin.model.robot import load_robot_from_config

    config = load_config(args.config, args.set)
    window = check_window(args.window)
    if args.out:
        from fcc_pin.experiments.output import check_output

        check_output(args.out, args.force)
    robot = load_robot_from_config(config.robot)
    if _bars.pending():
        from fcc_pin.identification.estimate import log_seconds

        rigid = bool(getattr(args, "rigid_body", False))
        _bars.announce(args.command, log_seconds(args.log, robot, law, rigid))
    log = read_log(args.log, robot.n_joints, robot.name, min_samples=window)
    return config, robot, log


def _print_result(result: object, args: argparse.Namespace, table: str, paths: list) -> int:
    if args.json:
        print(json.dumps(result.to_json(), indent=2))  # type: ignore[attr-defined]
        return 0
    print(table)
    for path in paths:
        print(f"wrote {path}")
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    from fcc_pin.identification.replay import replay, write_replay_outputs

    config, robot, log = _log_inputs(args)
    result = replay(log, robot, config.plant.friction, config.plant.external_torque,
                    args.window)  # fmt: skip
    paths = write_replay_outputs(result, args.out) if args.out else []
    head = f"{robot.name}: replay of {args.log} ({log.t.shape[0]} samples, window {args.window})"
    return _print_result(result, args, f"{head}\n{result.format_table()}", paths)


def _cmd_identify(args: argparse.Namespace) -> int:
    from fcc_pin.identification.fit import identify
    from fcc_pin.identification.outputs import write_identify_outputs

    config, robot, log = _log_inputs(args, args.friction)
    fits = robot.n_joints * (2 if args.rigid_body else 1)  # friction fits, one per joint
    with _bars.bar(fits, unit="fit", desc="identify") as update:
        fit, result, dq = identify(log, robot, args.friction, args.window, args.min_speed,
                                   args.rigid_body, progress=update)  # fmt: skip
    paths = []
    if args.out:
        keys = {k: v for k, v in config_to_dict(config.robot).items() if v not in (None, "", [])}
        paths = write_identify_outputs(fit, result, dq, args.out, keys, args.log)
    table = (f"{robot.name}: {args.friction} friction identified from {args.log} "
             f"({log.t.shape[0]} samples, window {args.window})\n"
             f"{fit.format_table(robot.joint_names)}\n\nafter the fitted friction:\n"
             f"{result.format_table()}")  # fmt: skip
    body = result.extra.get("rigid_body")
    if body:
        masses = ", ".join(f"{m:.4g}" for m in body["mass"])
        table += (f"\n\nrigid body: {body['base_parameters']} base parameters, physically "
                  f"consistent: {body['physically_consistent']}; link masses (kg) {masses}")
        table += "\nRMS τ − τ_f − Y·π (N·m), configured → identified: " + ", ".join(
            f"{a:.3g} → {b:.3g}" for a, b in zip(body["rms_rigid_body_before"],
                                                 body["rms_rigid_body_after"], strict=True))
    return _print_result(result, args, table, paths)
def _cmd_tune(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.tuning import DEFAULT_PATH, TuningProtocol, run_tuning, save_tuning
    from fcc_pin.experiments.tuning.summary import format_tuning

    protocol = TuningProtocol(budget=args.budget, sensings=tuple(args.sensing.split(",")),
                              controllers=tuple(args.controllers.split(",")))  # fmt: skip
    where = args.scheduler or f"{args.workers or 'all'} local workers"
    _progress(f"tune: {protocol.n_runs()} runs ({protocol.budget} parameter sets × "
              f"{len(protocol.cases)} cases per controller and sensing) on {where}")  # fmt: skip
    with _bars.bar(protocol.n_runs(), unit="run", desc="tune") as bar:
        result = run_tuning(protocol, workers=args.workers, scheduler=args.scheduler,
                            progress=bar)  # fmt: skip
    path = save_tuning(result, args.out or DEFAULT_PATH)
    print(format_tuning(result))
    print(f"wrote {path}")
    return 0


def _cmd_verdicts(args: argparse.Namespace) -> int:
    from fcc_pin.experiments.analysis.fair_verdicts import fair_verdicts
    from fcc_pin.experiments.tuning import DEFAULT_PATH, load_tuning
    from fcc_pin.experiments.tuning.verdicts import run_verdicts, save_verdicts
    from fcc_pin.runs import Session

    tuning = load_tuning(args.tuned or DEFAULT_PATH)
    started = time.perf_counter()
    with Session(args.jobs or None) as session, _bars.bar(0, unit="run", desc="verdicts") as bar:
        data = run_verdicts(tuning, session=session, progress=bar)
    judged = fair_verdicts(data, ())
    mark = {True: "holds", False: "fails", None: "n/a"}
    print(" | ".join(judged.labels) + " | claim")
    for row in judged.rows:
        print(" | ".join(f"{mark[h]:<5}" for h in row.holds) + f" | {row.claim}")
    changed = [r.claim for r in judged.changed()]
    print(f"{len(changed)} of {len(judged.rows)} verdicts change with tuning or sensing")
    print(f"wrote {save_verdicts(data, *([args.out] if args.out else []))}")
    _progress(f"verdicts in {time.perf_counter() - started:.0f} s")
    return 0


def _cmd_benchmark(args: argparse.Namespace) -> int:
    from pathlib import Path

    from fcc_pin.benchmark import select
    from fcc_pin.benchmark.command import benchmark
    from fcc_pin.benchmark.tune import DEFAULT_CACHE
    from fcc_pin.runs import check_options

    check_options(workers=args.workers, scheduler=args.scheduler)
    selection = select(controllers=args.controllers, arms=args.arms, tasks=args.tasks,
                       friction=args.friction, sensing=args.sensing, seeds=args.seeds,
                       budget=0 if args.no_tune else args.budget, quick=args.quick)  # fmt: skip
    n = len(selection.rows()) * len(selection.controllers)
    _progress(f"benchmark: {n} evaluation runs ({len(selection.controllers)} controllers, "
              f"budget {selection.budget}) on {args.scheduler or 'local workers'}")  # fmt: skip
    with _bars.bar(0, unit="run", desc="benchmark") as bar:  # opens after the estimate
        result, sentences, paths = benchmark(
            selection, args.out, workers=args.workers, scheduler=args.scheduler,
            cache=None if args.no_cache else (Path(args.cache) if args.cache else DEFAULT_CACHE),
            progress=bar,
        )  # fmt: skip
    for s in result.standings:
        print(f"{s.controller:>12}  mean rank {s.mean_rank:5.2f}  nerr {s.nerr:.3g}  "
              f"failures {s.failures}")  # fmt: skip
    print(*sentences, sep="\n")
    print(f"wrote {len(paths)} files to {args.out} in {result.timings['wall_s']:.0f} s")
    return 0


def _cmd_check_model(args: argparse.Namespace) -> int:
    from fcc_pin.model.check import check_model

    config = load_config(args.config, args.set)
    if config.robot.urdf is not None or config.robot.name != "paper-2dof":
        from fcc_pin.model.inertial_check import check_inertials
        from fcc_pin.model.robot import load_robot_from_config

        report = check_inertials(load_robot_from_config(config.robot), seed=args.seed)
    else:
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
    rep.add_argument("--studies", action="store_true",
                     help="also run the open-choice studies (η, integrator, convergence over "
                          "5-100 sub-steps, q̈ source, start): a few minutes")  # fmt: skip
    rep.add_argument("--no-studies", action="store_true",
                     help="skip the open-choice studies (the default; kept for old scripts)")
    rep.add_argument("--quick", action="store_true", help="shorter open-choice studies")
    rep.add_argument("--retune", action="store_true",
                     help="rerun the equal-budget tuning and the three verdicts (≈ 1300 "
                          "runs, ≈ 13 min on one worker) instead of reading the package's "
                          "cache")  # fmt: skip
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
    sim.add_argument("--write-log", metavar="FILE.csv",
                     help="also write a replay/identify log of the run (t, q, dq, tau)")
    sim.add_argument("--log-noise", type=float, nargs=3, metavar=("Q", "DQ", "TAU"),
                     help="Gaussian noise of the log: rad, rad/s, N·m (seed sim.seed)")
    sim.set_defaults(func=_cmd_simulate)

    def log_args(p: argparse.ArgumentParser, name: str) -> None:
        config_args(p)
        p.add_argument("--log", required=True, metavar="FILE.csv",
                       help="CSV with t, q_1..q_n, [dq_1..dq_n], tau_1..tau_n")
        p.add_argument("--window", type=int, default=21, metavar="N",
                       help="samples of the zero-phase local cubic fit (odd, default 21)")
        p.add_argument("--json", action="store_true", help="print the result as JSON")
        p.add_argument("--out", metavar="DIR", help=f"write the {name} figure and files")
        p.add_argument("--force", action="store_true", help="write into an existing --out")

    rpl = sub.add_parser("replay", help="predict a measured log's torques with the model")
    log_args(rpl, "replay")
    rpl.set_defaults(func=_cmd_replay)

    idf = sub.add_parser("identify", help="fit a friction law to a log's τ − RNEA")
    log_args(idf, "identify")
    idf.add_argument("--friction", required=True,
                     choices=("viscous-coulomb", "stribeck", "sigmoid"), help="the law")
    idf.add_argument("--min-speed", type=float, default=0.02, metavar="RAD/S",
                     help="sign-based laws drop samples with |q̇| below it (default 0.02)")
    idf.add_argument("--rigid-body", action="store_true",
                     help="also fit every link's inertial parameters (physically consistent, "
                          "from the configured model), alternating with the friction fit")
    idf.set_defaults(func=_cmd_identify)

    swp = sub.add_parser("sweep", help="run a grid or sampled sweep of config keys, resumably")
    config_args(swp)
    swp.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=V1,V2|A:B:N|log:A:B:N",
        help="values of a key (TOML, as --set), n from a to b, or n geometric; "
        "several --grid give their product",
    )
    swp.add_argument(
        "--random",
        action="append",
        default=[],
        metavar="KEY=LO:HI",
        help="uniform samples of a key in [lo, hi) (log:LO:HI: in log space)",
    )
    swp.add_argument(
        "--lhs",
        action="append",
        default=[],
        metavar="KEY=LO:HI",
        help="Latin-hypercube samples of a key (log:LO:HI: in log space)",
    )
    swp.add_argument("--samples", type=int, default=None, help="draws for --random/--lhs")
    swp.add_argument("--sample-seed", type=int, default=0, help="seed of the draws (default 0)")
    swp.add_argument("--seeds", type=int, default=None, help="replicate with sim.seed = 0..N-1")
    swp.add_argument("--out", required=True, metavar="DIR", help="output directory (resumable)")
    swp.add_argument("--force", action="store_true", help="start over in a DIR of another sweep")
    swp.add_argument("--workers", type=int, default=None, help="local processes (default: cores)")
    swp.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler")
    swp.add_argument("--batch-size", type=int, default=None, help="runs per batch (default: auto)")
    swp.add_argument(
        "--metric",
        default="RMS",
        help="what the figure colours: RMS (mean over joints), RMS_j1, RMS_max, MAV, Var, "
        "max_u, mean_du (default RMS)",
    )
    swp.set_defaults(func=_cmd_sweep)

    stab = sub.add_parser("stability", help="largest stable η, L, delay and M̄ range of TDC/FCC")
    config_args(stab)
    stab.add_argument("--s-max", type=float, nargs="+", default=None, metavar="S",
                      help="membership spans s_max of the η search (rad/s)")  # fmt: skip
    stab.add_argument("--out", metavar="DIR", help="write stability.json, table.txt and the "
                      "(η, L) figure into DIR")  # fmt: skip
    stab.add_argument("--force", action="store_true", help="replace an existing --out")
    stab.add_argument("--json", action="store_true", help="print only the JSON")
    stab.add_argument("--workers", type=int, default=None, help="local processes (default: cores)")
    stab.add_argument("--duration", type=float, default=None, metavar="S",
                      help="simulated seconds per run (default 20)")  # fmt: skip
    stab.add_argument("--rtol", type=float, default=None, help="bracket tolerance (default 0.05)")
    stab.set_defaults(func=_cmd_stability)

    tune = sub.add_parser("tune", help="tune every compared controller alike (issue 19)")
    tune.add_argument("--budget", type=int, default=40,
                      help="parameter sets per controller and sensing (default 40)")
    tune.add_argument("--sensing", default="ideal,realistic",
                      help="sensing presets, comma-separated (default ideal,realistic)")
    tune.add_argument("--controllers", default="tdc,ntsm,fcc,ivf,fls",
                      help="controllers to tune, comma-separated (default all compared)")
    tune.add_argument("--workers", type=int, default=None, help="local processes (default: cores)")
    tune.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler")
    tune.add_argument("--out", metavar="FILE",
                      help="where to write the result (default: the package's data/tuned.json)")
    tune.set_defaults(func=_cmd_tune)

    ver = sub.add_parser("verdicts", help="three verdicts per controller-comparison claim")
    ver.add_argument("--tuned", metavar="FILE", help="tuning result (default: the package's)")
    ver.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    ver.add_argument("--out", metavar="FILE",
                     help="where to write the verdicts (default: the package's data/verdicts.json)")
    ver.set_defaults(func=_cmd_verdicts)

    bm = sub.add_parser("benchmark", help="every controller on arms, tasks, friction, sensing "
                        "(issue 21): leaderboard")  # fmt: skip
    for flag in ("controllers", "arms", "tasks", "friction", "sensing"):
        bm.add_argument(f"--{flag}", default=None, help=f"{flag}, comma-separated (default: all)")
    bm.add_argument("--seeds", type=int, default=None, help="seeds (default 3; quick 1)")
    bm.add_argument("--budget", type=int, default=None,
                    help="tuning parameter sets per controller and (arm, sensing) (default 8)")
    bm.add_argument("--no-tune", action="store_true", help="every controller at its defaults")
    bm.add_argument("--quick", action="store_true", help="2 arms, 3 tasks, 1 seed, short runs")
    bm.add_argument("--out", default="benchmark-out", metavar="DIR", help="output directory")
    bm.add_argument("--cache", metavar="DIR", help="tuning cache (default ~/.cache/fcc-pin)")
    bm.add_argument("--no-cache", action="store_true", help="always tune")
    bm.add_argument("--workers", type=int, default=None, help="local processes (default: cores)")
    bm.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler")
    bm.set_defaults(func=_cmd_benchmark)

    chk = sub.add_parser("check-model", help="closed form (eqs. 38-41) vs Pinocchio; on "
                         "another arm its source and inertial checks")  # fmt: skip
    config_args(chk)
    chk.add_argument("--states", type=int, default=1000, help="random states (default 1000)")
    chk.add_argument("--seed", type=int, default=0, help="random seed")
    chk.add_argument("--json", action="store_true", help="print the report as JSON")
    chk.set_defaults(func=_cmd_check_model)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
    print(f"fcc-pin: warning: {message}", file=sys.stderr)


def add_quiet(parser: argparse.ArgumentParser) -> None:
    """Give every command ``--quiet``: no estimate line, progress bar or status line."""
    for action in parser._subparsers._group_actions if parser._subparsers else ():  # noqa: SLF001
        for command in getattr(action, "choices", {}).values():
            command.add_argument("--quiet", action="store_true",
                                 help="no time estimate, progress bar or status line")  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``fcc-pin`` console script."""
    parser = build_parser()
    add_quiet(parser)
    args = parser.parse_args(argv)
    warnings.showwarning = _show_warning
    _bars.configure(enabled=not args.quiet)
    try:
        return int(args.func(args))
    except FccPinError as exc:
        print(f"fcc-pin: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fcc-pin: interrupted", file=sys.stderr)
        return 130
    finally:
        _bars.configure(enabled=False)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
