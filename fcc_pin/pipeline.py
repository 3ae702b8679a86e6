"""The commands as library functions: reproduce, robustness, sweep, stability.

:func:`reproduce`, :func:`robustness`, :func:`sweep` and :func:`stability` each write
one output directory atomically (into a staging sibling that replaces ``out`` only when
everything succeeded; a sweep's directory is resumable instead) and return what they
computed; the command line only parses its arguments, calls one of these and prints.
The analysis comes before the report here too: a sweep's figure draws the
:class:`~fcc_pin.experiments.sweep.aggregate.SweepFindings` computed from its runs, and
:func:`write_stability_output` writes the stability command's JSON and table itself,
the report adding only the (η, L) figure.

Example::

    import fcc_pin

    reproduction = fcc_pin.reproduce(out="results", workers=2)
    print(reproduction.improvements()["normal"]["fcc"])
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fcc_pin.config import RunConfig
from fcc_pin.experiments.output import staged_output
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.reproduce import (
    Reproduction,
    reproduction_configs,
    reproduction_from,
    run_progress,
    write_reproduction,
)
from fcc_pin.experiments.robustness import Robustness
from fcc_pin.runs import Job, Session

if TYPE_CHECKING:
    from fcc_pin.experiments.stability.boundaries import StabilityReport

__all__ = ["reproduce", "robustness", "stability", "sweep", "write_stability_output"]

Progress = Callable[[str], None]
"""Called with one-line progress messages."""


def reproduce(
    config: RunConfig | None = None,
    out: str | os.PathLike[str] = "results",
    studies: bool = False,
    *,
    quick: bool = False,
    force: bool = False,
    workers: int | None = None,
    progress: Progress | None = None,
    retune: bool = False,
) -> Reproduction:
    """Reproduce the paper's Section 4 into ``out``: runs, figures, animations, report.

    The paper's runs, the transients and the sub-step check run as lockstep batches in
    one submission to one :class:`~fcc_pin.runs.Session`; the same workers then draw the
    figures and animations, longest first, and write the runs, while this process checks
    the model and writes the JSON files. ``out`` then holds ``report.html``,
    ``report.md``, ``results.json``, ``table.txt``, ``config.json``,
    ``transients.json``, ``substep_check.json`` (and ``studies.json``), ``figures/``,
    ``animations/`` and ``runs/<scenario>/<controller>/``.

    Args:
        config: The base configuration (default: the paper's setup).
        out: Output directory; replaced only when everything succeeded.
        studies: Also run the open-choice studies (η, integrator, convergence, q̈
            source, start): a few minutes.
        quick: Shorter studies.
        force: Replace an existing, non-empty ``out``.
        workers: Worker processes (``None``: one per core; 1: this process only).
        progress: Called with one-line progress messages.
        retune: Rerun the equal-budget tuning (``fcc-pin tune``) and the three verdicts
            (``fcc-pin verdicts``) on this session, with a progress bar, and write both
            to the package cache; otherwise the report reads the cache (fast). Either way
            ``out`` gets a copy, ``verdicts.json``.

    Raises:
        OutputExistsError: When ``out`` is not empty and ``force`` is off.
        FccPinError: A run's failure (divergence, bad config).
    """
    from fcc_pin.experiments import substep_check
    from fcc_pin.experiments.analysis import analyse
    from fcc_pin.experiments.studies import run_studies
    from fcc_pin.experiments.transient import transient_configs, transients_from
    from fcc_pin.model.check import check_model
    from fcc_pin.report import write_report
    from fcc_pin.report.render import figure_jobs
    from fcc_pin.viz.export import animation_targets, export_results_html

    say = progress if progress is not None else (lambda _message: None)
    base = default_base_config() if config is None else config
    with staged_output(out, force) as staging:
        started = time.perf_counter()
        timings: dict[str, float] = {}
        say(f"reproducing Sun, Liang & Wan (2023), Section 4 → {out}/")
        with Session(workers) as session:
            # One submission: the paper's runs, the transients and the sub-step check run
            # as lockstep batches on every core, with no barrier between them.
            paper = reproduction_configs(base)
            starts = transient_configs(base, reused=paper)
            fine = substep_check.plan(base)
            configs = {**{("paper", *k): c for k, c in paper.items()},
                       **{("transient", *k): c for k, c in starts.items()},
                       **{("sub-step check", *k): c for k, c in fine.items()}}  # fmt: skip
            results = session.results(configs, run_progress(progress, len(configs)))
            part = {name: {k[1:]: r for k, r in results.items() if k[0] == name}
                    for name in ("paper", "transient", "sub-step check")}  # fmt: skip
            reproduction = reproduction_from(base, part["paper"])
            transients = transients_from(base, part["transient"], reproduction)
            check = substep_check.build(base, reproduction, part["sub-step check"])
            timings["paper runs, transients and sub-step check (s)"] = time.perf_counter() - started
            verdicts = _fair_verdicts(base, session, retune, say)
            if isinstance(verdicts, str):
                say(f"three verdicts: {verdicts}")
            else:
                (staging / "verdicts.json").write_text(
                    json.dumps(verdicts.to_json(), indent=1, default=float) + "\n"
                )
            found = None
            if studies:
                say("measuring what the paper leaves open (η, integrator, q̈ source, start)")
                mark = time.perf_counter()
                found = run_studies(base, session=session, progress=progress, quick=quick)
                timings["studies (s)"] = time.perf_counter() - mark
            # The workers draw the figures and the animations (one job: the viewer's
            # imports once), longest first, then write the runs; meanwhile this process
            # checks the model and writes the JSON files.
            say("drawing the figures and animations, writing the runs")
            mark = time.perf_counter()
            findings = analyse(reproduction, transients=transients, studies=found,
                               substep_check=check, verdicts=verdicts)  # fmt: skip
            jobs = [Job(*job) for job in figure_jobs(findings, staging / "figures")]
            pages = Job(export_results_html, (animation_targets(reproduction, staging),), 1.5)
            outputs = session.start([pages, *jobs])
            model_check = check_model()
            (staging / "transients.json").write_text(
                json.dumps(transients.to_json(), indent=2) + "\n"
            )
            (staging / "substep_check.json").write_text(
                json.dumps(check.to_json(), indent=2) + "\n"
            )
            if found is not None:
                (staging / "studies.json").write_text(json.dumps(found.to_json(), indent=2) + "\n")
            write_reproduction(reproduction, staging, session=session)
            figures = [path for paths in outputs()[1:] for path in paths]
            timings["figures and animations (s)"] = time.perf_counter() - mark
        timings["total (s)"] = time.perf_counter() - started
        write_report(
            dataclasses.replace(findings, model_check=model_check, timings=timings),
            staging,
            figures,
        )
        say(f"wrote {len(figures)} figures, report.md/html, one HTML animation per scenario")
    return reproduction


def _fair_verdicts(base: RunConfig, session: Session, retune: bool, say: Progress) -> Any:
    """The three-verdict data (read from the cache, or rerun), or why there is none.

    Returns:
        A :class:`~fcc_pin.experiments.tuning.verdicts.VerdictData`, or one line (str)
        saying why the report has no verdicts (a stale cache, another base setup).
    """
    from fcc_pin.errors import ConfigError
    from fcc_pin.experiments.sweep import ProgressBar
    from fcc_pin.experiments.tuning import TuningProtocol, load_tuning, run_tuning, save_tuning
    from fcc_pin.experiments.tuning.protocol import RUN_SECONDS
    from fcc_pin.experiments.tuning.verdicts import load_verdicts, run_verdicts, save_verdicts

    if not retune:
        try:
            return load_verdicts(tuning=load_tuning(base=base))
        except ConfigError as exc:
            return str(exc)
    protocol = TuningProtocol()
    mark = time.perf_counter()
    minutes = protocol.n_runs() * RUN_SECONDS / 60 / max(1, session.workers)
    say(f"retuning: {protocol.n_runs()} runs of the equal-budget protocol, "
        f"≈ {minutes:.0f} min at ≈ {RUN_SECONDS:g} s a run per worker")  # fmt: skip
    bar = ProgressBar()
    try:
        tuning = run_tuning(protocol, base, session=session, progress=bar)
    finally:
        bar.close()
    say(f"retuned in {time.perf_counter() - mark:.0f} s; running the three verdicts")
    bar = ProgressBar()
    try:
        data = run_verdicts(tuning, session=session, progress=bar)
    finally:
        bar.close()
    for path in (save_tuning(tuning), save_verdicts(data)):
        say(f"wrote {path}")
    return data


def robustness(
    config: RunConfig | None = None,
    out: str | os.PathLike[str] = "robustness",
    *,
    force: bool = False,
    workers: int | None = None,
    progress: Progress | None = None,
) -> Robustness:
    """The robustness study (normal friction + one change per case) into ``out``.

    Writes ``robustness.json``, ``table.txt`` and the figures.

    Args:
        config: The base configuration (default: the paper's setup).
        out: Output directory; replaced only when everything succeeded.
        force: Replace an existing, non-empty ``out``.
        workers: Worker processes (``None``: one per core; 1: this process only).
        progress: Called with one-line progress messages.

    Raises:
        OutputExistsError: When ``out`` is not empty and ``force`` is off.
    """
    from fcc_pin.experiments.robustness import run_robustness, write_robustness
    from fcc_pin.report.robustness_figures import write_robustness_figures

    base = default_base_config() if config is None else config
    with staged_output(out, force) as staging:
        if progress is not None:
            progress(f"robustness study (normal friction + one change per case) → {out}/")
        with Session(workers) as session:
            study = run_robustness(base, session=session, progress=progress)
        write_robustness(study, staging)
        write_robustness_figures(study, staging)
    return study


def sweep(
    spec: Any,
    config: RunConfig,
    out: str | os.PathLike[str],
    *,
    metric: str = "RMS",
    force: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    client: Any = None,
    batch_size: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> tuple[Any, list[Path]]:
    """Run a sweep into ``out`` (resumably) and draw its figure.

    Args:
        spec: A :class:`~fcc_pin.experiments.sweep.SweepSpec`.
        config: The base configuration.
        out: The sweep's directory (``sweep.csv``, ``results.jsonl``, ``figures/``).
        metric: What the figure colours (see :func:`~fcc_pin.experiments.sweep.check_metric`).
        force: Start over in a directory of another sweep.
        workers: Local worker processes (``None``: one per core).
        scheduler: A Dask scheduler address ``tcp://host:port`` to run on.
        client: A ``distributed.Client`` to run on.
        batch_size: Most runs per batch (``None``: automatic).
        progress: ``progress(done, total)`` over the points run now.
        on_start: ``on_start(to_run, already_done)`` once the directory is read.

    Returns:
        (the :class:`~fcc_pin.experiments.sweep.SweepRun`, the figure paths).

    Raises:
        ConfigError: For a bad metric, a directory of another sweep, bad options or a
            scheduler that does not answer.
    """
    from fcc_pin.experiments.sweep import check_metric, run_sweep, sweep_findings
    from fcc_pin.report.sweep_figures import write_sweep_figures

    check_metric(metric)
    run = run_sweep(spec, config, out, force=force, workers=workers, client=client,
                    scheduler=scheduler, batch_size=batch_size, progress=progress,
                    on_start=on_start)  # fmt: skip
    return run, write_sweep_figures(sweep_findings(run, metric), Path(out) / "figures")


def stability(
    config: RunConfig,
    settings: Any = None,
    out: str | os.PathLike[str] | None = None,
    *,
    force: bool = False,
    progress: Progress | None = None,
) -> tuple[Any, list[Path]]:
    """The stability boundaries of TDC and FCC, written into ``out`` when given.

    Args:
        config: The base configuration.
        settings: A :class:`~fcc_pin.experiments.stability.StabilitySettings`.
        out: Where to write ``stability.json``, ``table.txt`` and the (η, L) figure (its
            grid is only run then); ``None`` writes nothing.
        force: Replace an existing, non-empty ``out``.
        progress: Called with one-line progress messages.

    Returns:
        (the :class:`~fcc_pin.experiments.stability.boundaries.StabilityReport`, the
        paths written).

    Raises:
        OutputExistsError: When ``out`` is not empty and ``force`` is off (checked
            before any run).
    """
    from fcc_pin.experiments.output import check_output
    from fcc_pin.experiments.stability import run_stability

    if out:
        check_output(out, force)  # refuse before minutes of runs, not after
    report = run_stability(config, settings, region=bool(out), progress=progress)
    return report, (write_stability_output(report, out, force) if out else [])


def write_stability_output(
    report: StabilityReport, directory: str | os.PathLike[str], force: bool = False
) -> list[Path]:
    """Write ``stability.json``, ``table.txt`` and the region figure atomically.

    Everything goes into a staging directory next to ``directory``, which replaces it
    only when complete; on any error nothing is left half-written.

    Args:
        report: The boundaries (and, when run, the (η, L) region) to write.
        directory: Destination directory.
        force: Replace an existing non-empty ``directory``.

    Returns:
        The written paths (inside ``directory``).

    Raises:
        OutputExistsError: When ``directory`` is not empty and ``force`` is off.
    """
    from fcc_pin.experiments.stability.table import format_table
    from fcc_pin.report.stability_figures import write_region_figure

    names = ["stability.json", "table.txt"]
    with staged_output(directory, force) as staging:
        (staging / "stability.json").write_text(json.dumps(report.to_json(), indent=2) + "\n")
        (staging / "table.txt").write_text(format_table(report) + "\n")
        if report.region is not None:
            names.append(write_region_figure(report.region, staging).name)
    return [Path(directory) / name for name in names]
