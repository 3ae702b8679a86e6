"""Running a whole sweep into its directory, resumably: :func:`run_sweep`."""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fcc_pin.config import RunConfig
from fcc_pin.experiments.sweep.spec import Point, SweepSpec, expand
from fcc_pin.experiments.sweep.store import SweepStore, sweep_header
from fcc_pin.runs import STATUSES, RunOutcome, Session, check_options
from fcc_pin.runs.estimate import announce_runs

__all__ = ["SweepRun", "run_sweep"]


@dataclass
class SweepRun:
    """A finished (or interrupted) sweep.

    Attributes:
        spec: The sweep.
        base: Its base configuration.
        points: All its points.
        outcomes: Point index → outcome, for every finished point.
        out: Its directory.
        simulated: Points run by this call.
        skipped: Points found finished in the directory and not rerun.
        wall_time: Seconds this call took.
    """

    spec: SweepSpec
    base: RunConfig
    points: list[Point]
    outcomes: dict[int, RunOutcome]
    out: Path
    simulated: int
    skipped: int
    wall_time: float

    def counts(self) -> dict[str, int]:
        """Points per status (``ok``, ``diverged``, ``error``, ``pending``)."""
        seen = Counter(o.status for o in self.outcomes.values())
        counts = {s: seen.get(s, 0) for s in STATUSES}
        counts["pending"] = len(self.points) - len(self.outcomes)
        return counts

    def summary(self) -> str:
        """One line: points per status, what ran now, wall time and throughput."""
        c = self.counts()
        rate = 60.0 * self.simulated / self.wall_time if self.wall_time > 0 else 0.0
        pending = f", {c['pending']} pending" if c["pending"] else ""
        return (
            f"sweep: {len(self.points)} points ({c['ok']} ok, {c['diverged']} diverged, "
            f"{c['error']} error{pending}); ran {self.simulated}, {self.skipped} already done; "
            f"{self.wall_time:.1f} s, {rate:.0f} runs/min → {self.out}/"
        )


def run_sweep(
    spec: SweepSpec,
    base: RunConfig,
    out: str | Path,
    *,
    force: bool = False,
    workers: int | None = None,
    client: Any = None,
    scheduler: str | None = None,
    batch_size: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> SweepRun:
    """Run the points of ``spec`` not yet in ``out`` and write its table.

    Results are appended to ``out/results.jsonl`` batch by batch, and ``sweep.csv`` is
    rewritten at the end — also when interrupted, with the unfinished points
    ``pending``.

    Args:
        spec: The sweep.
        base: The base configuration.
        out: The output directory (see :class:`~fcc_pin.experiments.sweep.store.SweepStore`).
        force: Start over even if ``out`` holds another sweep.
        workers: Local worker processes (``None``: one per core).
        client: A ``distributed.Client`` to run on.
        scheduler: A Dask scheduler address ``tcp://host:port`` to run on.
        batch_size: Most runs per batch (``None``: automatic).
        progress: ``progress(done, total)`` over the points run now.
        on_start: ``on_start(to_run, already_done)`` once the directory is read.

    Returns:
        The sweep with every outcome.

    Raises:
        ConfigError: For a directory of another sweep, a bad scheduler address or one
            that does not answer, bad ``workers``/``batch_size``.
    """
    started = time.perf_counter()
    check_options(workers=workers, client=client, scheduler=scheduler, batch_size=batch_size)
    points = expand(spec, base)
    with Session(workers, client=client, scheduler=scheduler) as session:
        store = SweepStore.open(out, sweep_header(spec, base, points), force=force)
        outcomes = store.load()
        todo = [p for p in points if p.index not in outcomes]
        if on_start is not None:
            on_start(len(todo), len(outcomes))
        announce_runs("sweep", [p.config for p in todo], session)

        def on_batch(indices: list[int], batch: list[RunOutcome]) -> None:
            pairs = [(todo[i].index, o) for i, o in zip(indices, batch, strict=True)]
            store.append(pairs)
            outcomes.update(pairs)

        try:
            session.run(
                [p.config for p in todo],
                batch_size=batch_size,
                progress=progress,
                on_batch=on_batch,
            )
        finally:
            store.write_csv(spec, points, outcomes)
    return SweepRun(
        spec=spec,
        base=base,
        points=points,
        outcomes=outcomes,
        out=Path(out),
        simulated=len(outcomes) - (len(points) - len(todo)),
        skipped=len(points) - len(todo),
        wall_time=time.perf_counter() - started,
    )
