"""Run the benchmark: tune every row per (arm, sensing), evaluate, score and rank.

Everything runs on one run-layer :class:`~fcc_pin.runs.Session` (in this process, local
workers or a Dask cluster), so the tables are bit-identical wherever they ran: the
tuning in one call, the evaluation in one call, every failure a recorded outcome.

Resumable: with a cache directory, every finished evaluation run is appended, as its
outcome's JSON keyed by :func:`~fcc_pin.runs.config_hash` of its typed config, to
``runs-<fcc-pin version>.jsonl`` there as its batch finishes; a rerun (after an
interruption, or of an overlapping selection) runs only the configs not in that file.
Runs that ended in an ``"error"`` (a plugin's exception, say) are not kept, so they run
again.
"""

from __future__ import annotations

import json
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fcc_pin.benchmark.axes import ARMS, Selection, friction_changes
from fcc_pin.benchmark.rank import Cell, Standing, cells, rank_cells, standings
from fcc_pin.benchmark.score import Score, score_run
from fcc_pin.benchmark.tasks import initial_offset, task_changes
from fcc_pin.benchmark.tune import (
    DEFAULT_CACHE,
    ArmMbar,
    cached_params,
    priced_tuning_configs,
    row_changes,
    tune_suite,
)
from fcc_pin.config import RunConfig
from fcc_pin.errors import FccPinWarning
from fcc_pin.model.robot import Robot, load_robot
from fcc_pin.progress import pending
from fcc_pin.runs import RunOutcome, Session, config_hash
from fcc_pin.runs.estimate import announce_runs
from fcc_pin.version import __version__

__all__ = ["BenchmarkResult", "evaluation_configs", "run_benchmark"]

ProgressFn = Callable[[int, int], None]


@dataclass
class BenchmarkResult:
    """Everything a benchmark produced.

    Attributes:
        selection: What ran.
        params: ``params[(arm, sensing)][controller]``: the parameters evaluated.
        tuning: The tuning record per ``"arm/sensing"``.
        labels: Per evaluation run: controller, arm, task, friction, sensing, seed.
        outcomes: Per evaluation run, its outcome (resolved config inside).
        scores: Per evaluation run, its :class:`~fcc_pin.benchmark.score.Score`.
        cells: Ranked cells (controller × row over seeds).
        standings: The leaderboard, best mean rank first.
        timings: Seconds of ``tuning``, ``evaluation``, ``scoring`` and run counts.
    """

    selection: Selection
    params: dict[tuple[str, str], dict[str, dict[str, float]]]
    tuning: dict[str, Any]
    labels: list[dict[str, Any]]
    outcomes: list[RunOutcome]
    scores: list[Score]
    cells: list[Cell]
    standings: list[Standing]
    timings: dict[str, float] = field(default_factory=dict)


Planned = tuple[list[dict[str, Any]], list[RunConfig]]
"""The labels and typed configs of a benchmark's evaluation runs."""


def evaluation_configs(
    selection: Selection,
    params: dict[tuple[str, str], dict[str, dict[str, float]]],
    robots: Mapping[str, Robot] | None = None,
) -> Planned:
    """The labels and typed configs of every evaluation run of ``selection``.

    ``robots``: the selection's arms already loaded, by name (else loaded here).
    """
    base = RunConfig()
    robots = robots if robots is not None else {a: load_robot(a) for a in selection.arms}
    arm_mbar = ArmMbar({base.with_(**ARMS[a]).robot: robots[a] for a in selection.arms})
    labels, configs = [], []
    for arm, task, friction, sensing, seed in selection.rows():
        task_cfg = task_changes(task, arm, robots[arm], selection.quick)
        for controller in selection.controllers:
            labels.append({"controller": controller, "arm": arm, "task": task,
                           "friction": friction, "sensing": sensing, "seed": seed})  # fmt: skip
            chosen = params[(arm, sensing)][controller]
            configs.append(arm_mbar.configure(base.with_(
                **ARMS[arm], **task_cfg, **friction_changes(friction), sensing__preset=sensing,
                sim__seed=seed, **initial_offset(seed, robots[arm]),
                **row_changes(controller, chosen),
            ), chosen))  # fmt: skip
    return labels, configs


def store_path(cache: Path) -> Path:
    """The run store of ``cache``: ``runs-<fcc-pin version>.jsonl``."""
    return cache / f"runs-{__version__}.jsonl"


def _records(path: Path) -> list[tuple[str, dict[str, Any]]]:
    """(config hash, outcome JSON) of every whole line of the run store ``path``."""
    if not path.is_file():
        return []
    records = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            record = json.loads(line)
        except json.JSONDecodeError:  # a line cut short by an interruption
            continue
        records.append((record["key"], record["outcome"]))
    return records


def stored_keys(cache: Path | None) -> set[str]:
    """The config hashes of the runs stored in ``cache`` (none without a cache)."""
    return set() if cache is None else {key for key, _ in _records(store_path(cache))}


def run_resumable(
    session: Session,
    configs: list[RunConfig],
    cache: Path | None,
    progress: ProgressFn | None = None,
) -> list[RunOutcome]:
    """``session.run(configs)``, skipping the runs already stored in ``cache`` (module doc).

    Returns:
        One outcome per config, in order; stored ones read back (their ``wall_time`` is
        the original run's).
    """
    if cache is None:
        return session.run(configs, progress=progress)
    cache.mkdir(parents=True, exist_ok=True)
    path = store_path(cache)
    stored = {key: RunOutcome.from_json(outcome) for key, outcome in _records(path)}
    keys = [config_hash(c) for c in configs]
    todo = [i for i, k in enumerate(keys) if k not in stored]
    done = len(configs) - len(todo)
    torn = path.is_file() and not path.read_bytes().endswith(b"\n") and path.stat().st_size
    with open(path, "a", encoding="utf-8") as fh:
        if torn:  # end the line an interruption cut short, so the next record parses
            fh.write("\n")

        def keep(indices: list[int], outcomes: list[RunOutcome]) -> None:
            for i, outcome in zip(indices, outcomes, strict=True):
                if outcome.status != "error":
                    record = {"key": keys[todo[i]], "outcome": outcome.to_json()}
                    fh.write(json.dumps(record, default=str) + "\n")
            fh.flush()

        def moved(n: int, total: int) -> None:
            if progress is not None:
                progress(done + n, done + total)

        fresh = session.run([configs[i] for i in todo], progress=moved, on_batch=keep)
    for i, outcome in zip(todo, fresh, strict=True):
        stored[keys[i]] = outcome
    return [stored[k] for k in keys]


def priced_configs(
    selection: Selection,
    session: Session,
    cache: Path | None,
    planned: Planned | None = None,
    robots: Mapping[str, Robot] | None = None,
) -> list[RunConfig]:
    """The runs the benchmark of ``selection`` will make, for its estimate.

    The tuning's runs (none when cached) and the evaluation's: with every tuning cached
    the exact configs (``planned``, or built here) less those already in the run store,
    else every evaluation run at the rows' defaults (a run's cost does not depend on the
    tuned values).
    """
    arms = {a: ARMS[a] for a in selection.arms}
    rows, sensing = selection.controllers, selection.sensing
    tuning = priced_tuning_configs(arms, sensing, rows, selection.budget,
                                   quick=selection.quick, cache=cache)  # fmt: skip
    if planned is None:
        known = cached_params(arms, sensing, rows, selection.budget, selection.quick, cache)
        if known is None:
            defaults, _ = tune_suite(arms, sensing, rows, 0, session)
            return tuning + evaluation_configs(selection, defaults, robots)[1]
        planned = evaluation_configs(selection, known, robots)
    stored = stored_keys(cache)
    return tuning + [c for c in planned[1] if config_hash(c) not in stored]


def run_benchmark(
    selection: Selection,
    *,
    session: Session | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    cache: Path | None = DEFAULT_CACHE,
    progress: ProgressFn | None = None,
) -> BenchmarkResult:
    """Tune, evaluate, score and rank ``selection``.

    Args:
        selection: The axes (:func:`fcc_pin.benchmark.select`).
        session: A session to run on (else one is made from ``workers``/``scheduler``).
        workers: Local workers of the own session (``None``: every core).
        scheduler: ``tcp://host:port`` of a Dask scheduler for the own session.
        cache: Directory of cached tunings (``None``: always tune).
        progress: ``progress(done, total)`` over tuning and evaluation runs together.

    Returns:
        The :class:`BenchmarkResult`.
    """
    if session is None:
        with Session(workers, scheduler=scheduler) as own:
            return run_benchmark(selection, session=own, cache=cache, progress=progress)
    arms = {a: ARMS[a] for a in selection.arms}
    n_eval = len(selection.rows()) * len(selection.controllers)
    tune_total = [0]

    def tune_progress(done: int, total: int) -> None:
        tune_total[0] = total
        if progress is not None:
            progress(done, total + n_eval)

    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FccPinWarning)  # reference fits are expected
        robots = {a: load_robot(a) for a in selection.arms}
        known = cached_params(arms, selection.sensing, selection.controllers,
                              selection.budget, selection.quick, cache)  # fmt: skip
        planned = None if known is None else evaluation_configs(selection, known, robots)
        if pending():  # the command's one estimate line: tuning and evaluation runs
            announce_runs("benchmark", priced_configs(selection, session, cache, planned,
                                                      robots), session)  # fmt: skip
        params, tuning = tune_suite(arms, selection.sensing, selection.controllers,
                                    selection.budget, session, quick=selection.quick,
                                    cache=cache, progress=tune_progress)  # fmt: skip
        tuned_at = time.perf_counter()
        labels, configs = (planned if planned is not None
                           else evaluation_configs(selection, params, robots))  # fmt: skip

        def eval_progress(done: int, total: int) -> None:
            if progress is not None:
                progress(tune_total[0] + done, tune_total[0] + total)

        outcomes = run_resumable(session, configs, cache, eval_progress)
        evaluated = time.perf_counter()
        ideal_cache: dict[str, Any] = {}
        scores = [score_run(o, lab, robots[lab["arm"]], ideal_cache)
                  for o, lab in zip(outcomes, labels, strict=True)]  # fmt: skip
    ranked = rank_cells(cells(scores))
    done = time.perf_counter()
    timings = {
        "tuning_s": tuned_at - started, "evaluation_s": evaluated - tuned_at,
        "scoring_s": done - evaluated, "tuning_runs": float(tune_total[0]),
        "evaluation_runs": float(len(configs)),
    }  # fmt: skip
    return BenchmarkResult(selection, params, tuning, labels, outcomes, scores, ranked,
                           standings(ranked), timings)  # fmt: skip
