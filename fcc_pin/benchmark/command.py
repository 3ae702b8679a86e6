"""``fcc-pin benchmark`` as a library function: run, discuss, write the files."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from fcc_pin.benchmark.axes import Selection
from fcc_pin.benchmark.discussion import discussion, hold_study
from fcc_pin.benchmark.leaderboard import write_leaderboard
from fcc_pin.benchmark.suite import BenchmarkResult, ProgressFn, run_benchmark
from fcc_pin.benchmark.tune import DEFAULT_CACHE
from fcc_pin.experiments.stability.simulated import quiet_runs
from fcc_pin.runs import Session

__all__ = ["benchmark"]


def benchmark(
    selection: Selection,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    client: Any = None,
    cache: Path | None = DEFAULT_CACHE,
    progress: ProgressFn | None = None,
    hold: bool = True,
) -> tuple[BenchmarkResult, list[str], list[Path]]:
    """Run the benchmark of ``selection`` and write its files into ``out``.

    Args:
        selection: The axes (:func:`fcc_pin.benchmark.select`).
        out: Output directory (created; files overwritten).
        workers: Local worker processes (``None``: every core).
        scheduler: A Dask scheduler address instead.
        client: A ``distributed.Client`` instead.
        cache: Tuning cache directory (``None``: always tune).
        progress: ``progress(done, total)`` in runs.
        hold: Also run the hold study of FCC's chattering (14 short runs).

    Returns:
        The result, the discussion's sentences and the written paths.
    """
    started = time.perf_counter()
    # every task's reference is fitted to its arm by design (the resolved reference is in
    # results.jsonl): the fit's warnings are silenced here and in spawned workers
    with quiet_runs(), Session(workers, client=client, scheduler=scheduler) as session:
        result = run_benchmark(selection, session=session, cache=cache, progress=progress)
        points = hold_study(session) if hold else []
    result.timings["wall_s"] = time.perf_counter() - started
    sentences = discussion(result, points)
    return result, sentences, write_leaderboard(result, out, sentences)
