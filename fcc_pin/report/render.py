"""The report's figures: the one entry point, as jobs for a process pool or drawn here.

:func:`figure_jobs` cuts the report's figures into independent :class:`FigureJob` s
(function, arguments, cost: what a run layer's job needs), each given only the part of the
:class:`~fcc_pin.experiments.analysis.findings.Findings` it draws (a pool pickles a
job's arguments to its worker): one scenario's time-series figures get that scenario's
runs and metrics-window starts, its metrics figure and the cross-scenario figures only
the metrics and FCC's gains, the TDE-error figure its series. The command line starts
them on its pool, longest first, so the workers finish together (it adds the HTML
animations to the same batch); :func:`write_figures` runs them here, in order. Each PNG
is drawn by the same code either way: the files are the same.

This module imports no matplotlib (the jobs import it in the worker that runs them), so
a process that only dispatches, like the command line's, never loads it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

from fcc_pin.experiments.analysis.findings import (
    Findings,
    Metrics,
    Reproduction,
    Study,
    TdeFigure,
    Transients,
)
from fcc_pin.report.labels import FIGURE_KINDS, METRICS_ONLY_KINDS

__all__ = ["FigureJob", "figure_jobs", "write_figures"]


class FigureJob(NamedTuple):
    """Some of the report's figures, drawn by one call: ``fn(*args)`` → PNG paths.

    Attributes:
        fn: A module-level function (a pool pickles it by name).
        args: Its arguments, only what it draws (they are pickled to a worker).
        cost: Estimated CPU time (s); a pool submits the longest first.
    """

    fn: Callable[..., list[Path]]
    args: tuple[Any, ...]
    cost: float

# Estimated CPU seconds per job on the paper's 20-s runs: they order the submission only.
_COST_PER_SCENARIO_FIGURE = 0.3
_COST_SUMMARY = 0.4
_COST_STUDY = 0.3
_COST_TRANSIENTS = 1.5
_COST_TDE_ERROR = 0.1


# ----------------------------------------------------------------------------- jobs
# Module-level functions: a pool pickles them by name. Each imports matplotlib's users
# when it runs, in the worker.


def _scenario_figures(
    reproduction: Reproduction,
    scenario: str,
    directory: Path,
    kinds: tuple[str, ...],
    window_starts: Mapping[str, float],
) -> list[Path]:
    from fcc_pin.report.figures import write_scenario_figures

    return write_scenario_figures(reproduction, scenario, directory, window_starts, kinds)


def _summary_figures(
    metrics: Mapping[str, Mapping[str, Metrics]],
    gains: Mapping[str, Sequence[float]],
    directory: Path,
) -> list[Path]:
    from fcc_pin.report.figures import write_summary_figures

    return write_summary_figures(metrics, gains, directory)


def _study_figure(study: Study, directory: Path) -> list[Path]:
    from fcc_pin.report.study_figures import write_study_figure

    path = write_study_figure(study, directory)
    return [] if path is None else [path]


def _transient_figures(
    transients: Transients, samples: Mapping[tuple[str, str, str], int], directory: Path
) -> list[Path]:
    from fcc_pin.report.dynamics_figures import write_transient_figures

    return write_transient_figures(transients, samples, directory)


def _tde_error_figure(series: TdeFigure | None, directory: Path) -> list[Path]:
    from fcc_pin.report.dynamics_figures import write_tde_error_figure

    return write_tde_error_figure(series, directory)


# ----------------------------------------------------------------------------- dispatch


def _scenario_jobs(findings: Findings, scenario: str, directory: Path) -> list[FigureJob]:
    """One scenario's figures, cut where a kind needs only the metrics (in kind order)."""
    reproduction = findings.reproduction
    metrics = {s: m for s, m in reproduction.metrics.items() if s == scenario}
    runs = {scenario: reproduction.results[scenario]}
    starts = {n: findings.window_starts[(scenario, n)] for n in runs[scenario]}
    groups: list[tuple[str, ...]] = []
    for kind in FIGURE_KINDS:
        if groups and (kind in METRICS_ONLY_KINDS) == (groups[-1][0] in METRICS_ONLY_KINDS):
            groups[-1] += (kind,)
        else:
            groups.append((kind,))
    jobs = []
    for kinds in groups:
        only_metrics = kinds[0] in METRICS_ONLY_KINDS
        part = Reproduction(
            base=reproduction.base, metrics=metrics, results={} if only_metrics else runs
        )
        cost = _COST_PER_SCENARIO_FIGURE * len(kinds)
        args = (part, scenario, directory, kinds, {} if only_metrics else starts)
        jobs.append(FigureJob(_scenario_figures, args, cost))
    return jobs


def figure_jobs(findings: Findings, directory: str | os.PathLike[str]) -> list[FigureJob]:
    """Every figure of the report as a job, in the report's order.

    Per scenario in :data:`~fcc_pin.report.labels.FIGURE_KINDS` order, the cross-scenario
    ones, one ``study_<key>.png`` per study, ``transient_<start>.png`` and
    ``convergence.png`` when the transients ran, and ``tde_error.png`` when TDC and FCC
    ran under significant friction. Each job returns a list of PNG paths.

    Args:
        findings: What to draw, from :func:`~fcc_pin.experiments.analysis.analyse`.
        directory: Output directory, e.g. ``<out>/figures``.
    """
    directory = Path(directory)
    reproduction = findings.reproduction
    jobs: list[FigureJob] = []
    for scenario in reproduction.results:
        jobs += _scenario_jobs(findings, scenario, directory)
    summary = (reproduction.metrics, findings.gains, directory)
    jobs.append(FigureJob(_summary_figures, summary, _COST_SUMMARY))
    if findings.studies is not None:
        jobs += [FigureJob(_study_figure, (s, directory), _COST_STUDY)
                 for s in findings.studies.studies.values()]  # fmt: skip
    if findings.transients is not None:
        args = (findings.transients, findings.transient_samples, directory)
        jobs.append(FigureJob(_transient_figures, args, cost=_COST_TRANSIENTS))
    jobs.append(FigureJob(_tde_error_figure, (findings.tde_figure, directory), _COST_TDE_ERROR))
    return jobs


def write_figures(findings: Findings, directory: str | os.PathLike[str]) -> list[Path]:
    """Write every figure of the report (see :func:`figure_jobs`) here, in order.

    Args:
        findings: What to draw.
        directory: Output directory (created if missing), e.g. ``<out>/figures``.

    Returns:
        All PNG paths written, in :func:`figure_jobs` order.
    """
    return [path for job in figure_jobs(findings, directory) for path in job.fn(*job.args)]
