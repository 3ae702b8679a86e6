"""Running many points: batches of similar configs on local processes or a Dask cluster.

:func:`run_points` is the one entry point. It cuts the configurations into batches of
similar runs (same robot, integrator, sub-steps, duration and controller), sends each
batch to a worker, which loads each robot once and calls
:func:`~fcc_pin.loop.batch.simulate_batch`, and returns one :class:`RunOutcome` per
configuration in input order. A point that fails — a bad config, a robot that does not
load, an unexpected exception, a worker process that dies — is recorded with its
error; it never aborts the others.
"""

from __future__ import annotations

import copy
import math
import multiprocessing
import os
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    Executor,
    Future,
    ProcessPoolExecutor,
    as_completed,
    wait,
)
from concurrent.futures.process import BrokenProcessPool
from itertools import groupby
from typing import Any

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.sweep.cluster import check_scheduler, connect, dask_threads, run_dask
from fcc_pin.experiments.sweep.outcome import RunOutcome, error_message
from fcc_pin.experiments.sweep.worker import robot_key, run_batch, section

__all__ = [
    "INTEGRATOR_COST",
    "MAX_BATCH",
    "check_options",
    "default_batch_size",
    "plan_batches",
    "run_cost",
    "run_points",
    "similarity_key",
]

MAX_BATCH = 64
"""Largest default batch (runs)."""

BATCHES_PER_WORKER = 4
"""Default batches per worker, so that the last ones balance the load."""

ProgressFn = Callable[[int, int], None]
"""``progress(done, total)``: points finished so far and in all."""

BatchFn = Callable[[list[int], list[RunOutcome]], None]
"""``on_batch(indices, outcomes)``: a finished batch, indices into the input list."""


def _as_dict(config: RunConfig | Mapping[str, Any]) -> dict[str, Any]:
    if isinstance(config, RunConfig):
        return config_to_dict(config)
    return copy.deepcopy(dict(config))


def similarity_key(data: Mapping[str, Any]) -> tuple[str, ...]:
    """What makes two runs batch well together, as a sortable tuple of strings.

    Args:
        data: A config dict (missing keys take the defaults).

    Returns:
        (robot section as JSON, plant engine, integrator, sub-steps, period (s),
        duration (s), controller name).
    """
    plant, sim = section(data, "plant"), section(data, "sim")
    return (
        robot_key(data),
        str(plant.get("engine", "pinocchio")),
        str(plant.get("integrator", "sticking")),
        str(sim.get("substeps", 10)),
        str(sim.get("period", 1e-3)),
        str(sim.get("duration", 20.0)),
        str(section(data, "controller").get("name", "fcc")),
    )


INTEGRATOR_COST: dict[str, float] = {"semi-implicit-euler": 1.0, "rk4": 3.7, "sticking": 1.2}
"""Loop time per sub-step relative to semi-implicit Euler (measured at 10 sub-steps)."""

PERIOD_OVERHEAD = 2.0
"""Per-period cost of the controller and sensing, in semi-implicit-Euler sub-steps."""


def run_cost(data: Mapping[str, Any]) -> float:
    """Relative cost of a run, for scheduling the longest batches first.

    Proportional to the control periods times the work per period: a fixed
    :data:`PERIOD_OVERHEAD` plus the sub-steps weighted by :data:`INTEGRATOR_COST`
    (0 for a config whose numbers cannot be read).
    """
    plant, sim = section(data, "plant"), section(data, "sim")
    factor = INTEGRATOR_COST.get(str(plant.get("integrator", "sticking")), 1.0)
    try:
        steps = float(sim.get("duration", 20.0)) / float(sim.get("period", 1e-3))
        return steps * (PERIOD_OVERHEAD + factor * float(sim.get("substeps", 10)))
    except (TypeError, ValueError, ZeroDivisionError):
        return 0.0


def default_batch_size(n_points: int, workers: int) -> int:
    """Runs per batch: every worker gets :data:`BATCHES_PER_WORKER` batches, ≤ 64 runs each."""
    per_worker = math.ceil(n_points / (BATCHES_PER_WORKER * max(1, workers)))
    return max(1, min(MAX_BATCH, per_worker))


def plan_batches(
    datas: Sequence[Mapping[str, Any]], workers: int, batch_size: int | None = None
) -> list[list[int]]:
    """Cut the points into batches of similar runs, the most expensive batch first.

    Points are sorted by :func:`similarity_key` (then by index); each group of equal
    keys is cut into near-equal batches of at most ``batch_size`` runs.

    Args:
        datas: Config dicts.
        workers: Workers that will run the batches (sets the default size).
        batch_size: Most runs per batch; ``None`` → :func:`default_batch_size`.

    Returns:
        Lists of indices into ``datas``; every index occurs exactly once.

    Raises:
        ConfigError: When ``batch_size`` < 1.
    """
    if batch_size is None:
        batch_size = default_batch_size(len(datas), workers)
    elif batch_size < 1:
        raise ConfigError(f"--batch-size = {batch_size}: expected an integer >= 1")
    keys = [similarity_key(d) for d in datas]
    order = sorted(range(len(datas)), key=lambda i: (keys[i], i))
    batches: list[list[int]] = []
    for _key, members_iter in groupby(order, key=keys.__getitem__):
        members = list(members_iter)
        size = math.ceil(len(members) / math.ceil(len(members) / batch_size))
        batches += [members[j : j + size] for j in range(0, len(members), size)]
    costs = [sum(run_cost(datas[i]) for i in b) for b in batches]
    ranked = sorted(range(len(batches)), key=lambda b: -costs[b])
    return [batches[b] for b in ranked]


class _Collector:
    """Outcomes by input index, with the callbacks fired as batches finish."""

    def __init__(self, total: int, progress: ProgressFn | None, on_batch: BatchFn | None):
        self.outcomes: list[RunOutcome | None] = [None] * total
        self.done = 0
        self.progress = progress
        self.on_batch = on_batch

    def finish(self, indices: list[int], outcomes: list[RunOutcome]) -> None:
        if len(outcomes) != len(indices):
            raise RuntimeError(f"a batch of {len(indices)} runs returned {len(outcomes)}")
        for i, outcome in zip(indices, outcomes, strict=True):
            self.outcomes[i] = outcome
        self.done += len(indices)
        if self.on_batch is not None:
            self.on_batch(list(indices), list(outcomes))
        if self.progress is not None:
            self.progress(self.done, len(self.outcomes))

    def fail(self, indices: list[int], datas: Sequence[Mapping[str, Any]], text: str) -> None:
        self.finish(indices, [RunOutcome(None, error=text, config=dict(datas[i])) for i in indices])


def _run_local(
    datas: list[dict[str, Any]],
    batches: list[list[int]],
    workers: int,
    sink: _Collector,
    task: Callable[[list[dict[str, Any]]], list[RunOutcome]] = run_batch,
) -> None:
    """Run the batches on ``workers`` spawned processes, one batch per worker at a time.

    A batch whose worker dies is split into single runs, each then run alone; a single
    run whose worker dies alone is recorded as an error.

    Args:
        datas: Config dicts.
        batches: Indices into ``datas``.
        workers: Processes.
        sink: Where finished batches go.
        task: What a worker runs on a batch (a module-level function, for pickling).
    """
    context = multiprocessing.get_context("spawn")
    queue: deque[list[int]] = deque(batches)
    alone: deque[list[int]] = deque()
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    running: dict[Future, tuple[list[int], bool]] = {}

    def collect(future: Future) -> bool:
        """Record a finished future; whether it broke the pool."""
        batch, isolated = running.pop(future)
        try:
            outcomes = future.result()
        except Exception as exc:  # noqa: BLE001 - a dead worker or a lost result
            if isolated:
                sink.fail(batch, datas, f"worker failed: {error_message(exc)}")
            else:
                alone.extend([i] for i in batch)
            return isinstance(exc, BrokenProcessPool)
        sink.finish(batch, outcomes)
        return False

    try:
        while queue or alone or running:
            if alone and not running:
                batch = alone.popleft()
                running[pool.submit(task, [datas[i] for i in batch])] = (batch, True)
            while not alone and queue and len(running) < workers:
                batch = queue.popleft()
                running[pool.submit(task, [datas[i] for i in batch])] = (batch, False)
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            broken = [collect(future) for future in done]
            if any(broken):
                rest, _ = wait(running)  # a broken pool fails every unfinished future
                for future in rest:
                    collect(future)
                pool.shutdown(wait=True, cancel_futures=True)
                pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def check_options(
    *,
    workers: int | None = None,
    client: Any = None,
    scheduler: str | None = None,
    batch_size: int | None = None,
) -> None:
    """Check :func:`run_points`' options before anything runs.

    Raises:
        ConfigError: For ``workers`` or ``batch_size`` < 1, both ``client`` and
            ``scheduler``, or a scheduler address that is not ``tcp://host:port``.
    """
    if client is not None and scheduler is not None:
        raise ConfigError("--scheduler: give a Dask client or a scheduler address, not both")
    if scheduler is not None:
        check_scheduler(scheduler)
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers = {workers}: expected an integer >= 1")
    if batch_size is not None and batch_size < 1:
        raise ConfigError(f"--batch-size = {batch_size}: expected an integer >= 1")


def _run_on(
    executor: Executor, datas: list[dict[str, Any]], batches: list[list[int]], sink: _Collector
) -> None:
    """Run the batches on a caller's executor (left running); a failed batch is an error."""
    futures = {executor.submit(run_batch, [datas[i] for i in b]): b for b in batches}
    try:
        for future in as_completed(futures):
            batch = futures[future]
            try:
                outcomes = future.result()
            except Exception as exc:  # noqa: BLE001 - a dead worker or a lost result
                sink.fail(batch, datas, f"worker failed: {error_message(exc)}")
            else:
                sink.finish(batch, outcomes)
    except BaseException:
        for future in futures:
            future.cancel()
        raise


def run_points(
    configs: Sequence[RunConfig | Mapping[str, Any]],
    *,
    executor: Executor | None = None,
    workers: int | None = None,
    client: Any = None,
    scheduler: str | None = None,
    batch_size: int | None = None,
    progress: ProgressFn | None = None,
    on_batch: BatchFn | None = None,
) -> list[RunOutcome]:
    """Simulate every configuration and return its outcome, in input order.

    Args:
        configs: The runs, as configs or config dicts (a dict is validated in the
            worker; an invalid one gives an ``"error"`` outcome).
        executor: An executor of the caller's (e.g. one process pool kept for many
            calls, which saves its start-up of ~1.5 s per worker); it is left running.
            Its ``_max_workers``, when it has one, sets how finely the points are cut.
        workers: Local worker processes; ``None`` → ``os.cpu_count()``; 1 runs in this
            process without a pool. Ignored with ``client`` or ``scheduler``.
        client: A ``distributed.Client``: the batches run on its cluster.
        scheduler: Address ``tcp://host:port`` of a Dask scheduler to connect to.
        batch_size: Most runs per batch; ``None`` → :func:`default_batch_size`.
        progress: Called as ``progress(done, total)`` (points) after each batch.
        on_batch: Called as ``on_batch(indices, outcomes)`` after each batch, with
            indices into ``configs`` (e.g. to store results as they come).

    Returns:
        One outcome per configuration.

    Raises:
        ConfigError: For ``workers`` or ``batch_size`` < 1, both ``client`` and
            ``scheduler``, a bad scheduler address or one that does not answer.
    """
    check_options(workers=workers, client=client, scheduler=scheduler, batch_size=batch_size)
    datas = [_as_dict(c) for c in configs]
    sink = _Collector(len(datas), progress, on_batch)
    if not datas:
        return []
    if executor is not None:
        n_workers = int(getattr(executor, "_max_workers", 1) or 1)
        _run_on(executor, datas, plan_batches(datas, n_workers, batch_size), sink)
    elif client is not None or scheduler is not None:
        with connect(client, scheduler) as dask_client:
            batches = plan_batches(datas, dask_threads(dask_client), batch_size)
            run_dask(dask_client, datas, batches, sink)
    else:
        n_workers = (os.cpu_count() or 1) if workers is None else workers
        batches = plan_batches(datas, n_workers, batch_size)
        n_workers = min(n_workers, len(batches))
        if n_workers == 1:
            for batch in batches:
                sink.finish(batch, run_batch([datas[i] for i in batch]))
        else:
            _run_local(datas, batches, n_workers, sink)
    missing = [i for i, o in enumerate(sink.outcomes) if o is None]
    if missing:  # pragma: no cover - every batch is finished or failed above
        raise RuntimeError(f"{len(missing)} points were not run")
    return [o for o in sink.outcomes if o is not None]
