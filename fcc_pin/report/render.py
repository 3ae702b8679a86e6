"""The report's figures as jobs for a process pool.

:func:`figure_jobs` cuts :func:`~fcc_pin.report.figures.write_all_figures` into
independent :class:`~fcc_pin.runs.Job` s, each given only the runs it
draws (a pool pickles a job's arguments to its worker): one scenario's time-series
figures get that scenario's runs, its metrics figure and the cross-scenario figures only
the metrics, the TDE-error figure its two runs.
:meth:`fcc_pin.runs.Session.start` runs them on its workers, longest first, so
the workers finish together (the command line adds the HTML animations to the same
batch). Each PNG is drawn by the same code as in the serial writers: the files are the same.

This module imports no matplotlib (the jobs import it in the worker that runs them), so
a process that only dispatches, like the command line's, never loads it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.report.labels import FIGURE_KINDS, METRICS_ONLY_KINDS
from fcc_pin.runs import Job, Session, run_jobs

if TYPE_CHECKING:
    from fcc_pin.experiments.studies import Studies
    from fcc_pin.experiments.studies.study import Study
    from fcc_pin.experiments.transient import Transients

__all__ = ["figure_jobs", "render_figures"]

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
    reproduction: Reproduction, scenario: str, directory: Path, kinds: tuple[str, ...]
) -> list[Path]:
    from fcc_pin.report.figures import write_scenario_figures

    return write_scenario_figures(reproduction, scenario, directory, kinds)


def _summary_figures(reproduction: Reproduction, directory: Path) -> list[Path]:
    from fcc_pin.report.figures import write_summary_figures

    return write_summary_figures(reproduction, directory)


def _study_figure(study: Study, directory: Path) -> list[Path]:
    from fcc_pin.report.study_figures import write_study_figure

    path = write_study_figure(study, directory)
    return [] if path is None else [path]


def _transient_figures(transients: Transients, directory: Path) -> list[Path]:
    from fcc_pin.report.dynamics_figures import write_transient_figures

    return write_transient_figures(transients, directory)


def _tde_error_figure(reproduction: Reproduction, directory: Path) -> list[Path]:
    from fcc_pin.report.dynamics_figures import write_tde_error_figure

    return write_tde_error_figure(reproduction, directory)


# ----------------------------------------------------------------------------- dispatch


def _scenario_jobs(reproduction: Reproduction, scenario: str, directory: Path) -> list[Job]:
    """One scenario's figures, cut where a kind needs only the metrics (in kind order)."""
    metrics = {s: m for s, m in reproduction.metrics.items() if s == scenario}
    runs = {scenario: reproduction.results[scenario]}
    groups: list[tuple[str, ...]] = []
    for kind in FIGURE_KINDS:
        if groups and (kind in METRICS_ONLY_KINDS) == (groups[-1][0] in METRICS_ONLY_KINDS):
            groups[-1] += (kind,)
        else:
            groups.append((kind,))
    jobs = []
    for kinds in groups:
        part = Reproduction(
            base=reproduction.base,
            metrics=metrics,
            results={} if kinds[0] in METRICS_ONLY_KINDS else runs,
        )
        cost = _COST_PER_SCENARIO_FIGURE * len(kinds)
        jobs.append(Job(_scenario_figures, (part, scenario, directory, kinds), cost))
    return jobs


def figure_jobs(
    reproduction: Reproduction,
    directory: str | os.PathLike[str],
    studies: Studies | None = None,
    transients: Transients | None = None,
) -> list[Job]:
    """The jobs of :func:`~fcc_pin.report.figures.write_all_figures`, in its order.

    Each job returns a list of PNG paths; their concatenation is what
    :func:`~fcc_pin.report.figures.write_all_figures` returns.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
        directory: Output directory, e.g. ``<out>/figures``.
        studies: Optional studies (one ``study_<key>.png`` each).
        transients: Optional transients (``transient_<start>.png``, ``convergence.png``).
    """
    directory = Path(directory)
    jobs: list[Job] = []
    for scenario in reproduction.results:
        jobs += _scenario_jobs(reproduction, scenario, directory)
    summary = Reproduction(base=reproduction.base, metrics=reproduction.metrics)
    jobs.append(Job(_summary_figures, (summary, directory), cost=_COST_SUMMARY))
    if studies is not None:
        jobs += [Job(_study_figure, (s, directory), _COST_STUDY) for s in studies.studies.values()]
    if transients is not None:
        jobs.append(Job(_transient_figures, (transients, directory), cost=_COST_TRANSIENTS))
    jobs.append(Job(_tde_error_figure, (_tde_error_runs(reproduction), directory), _COST_TDE_ERROR))
    return jobs


def _tde_error_runs(reproduction: Reproduction) -> Reproduction:
    """The runs :func:`~fcc_pin.report.dynamics_figures.figure_tde_error` draws.

    TDC and FCC under significant friction (its default scenario), not every run.
    """
    by = reproduction.results.get("significant", {})
    runs = {name: by[name] for name in ("tdc", "fcc") if name in by}
    return Reproduction(base=reproduction.base, results={"significant": runs} if runs else {})


def render_figures(
    reproduction: Reproduction,
    directory: str | os.PathLike[str],
    studies: Studies | None = None,
    transients: Transients | None = None,
    session: Session | None = None,
) -> list[Path]:
    """Write every figure (see :func:`figure_jobs`), on a session's workers when given.

    Returns:
        All PNG paths written, in :func:`~fcc_pin.report.figures.write_all_figures` order.
    """
    jobs = figure_jobs(reproduction, directory, studies, transients)
    return [path for paths in run_jobs(jobs, session) for path in paths]
