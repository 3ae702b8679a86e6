"""The one place that runs many simulations: a :class:`Session` and its executors.

A session runs configs in this process, on local spawn workers or on a Dask cluster (a
``distributed.Client`` or a ``tcp://`` scheduler address), and is meant to be held
across calls: its worker processes start once (~1.5 s each) and keep their robots.

:meth:`Session.run` deduplicates the configs by :func:`~fcc_pin.runs.plan.config_hash`
(identical runs are computed once and their outcome fanned back out), cuts the rest
into batches of similar runs (:func:`~fcc_pin.runs.plan.plan_batches`), longest first,
and runs every batch in lockstep on :func:`~fcc_pin.loop.batch.simulate_batch`, so
every outcome is bit for bit the run's alone, wherever it ran. A failure of any kind (a
bad config, a robot that does not load, an exception, a divergence, a worker that dies)
is the outcome of its run; it never aborts the others. :meth:`Session.start` runs
arbitrary module-level functions (:class:`~fcc_pin.runs.jobs.Job`) on the same workers.

Example::

    from fcc_pin.runs import Session

    with Session(workers=2) as session:
        outcomes = session.run(configs)            # metrics, status, config
        results = session.results({"a": config})   # full time series, raises on failure
"""

from __future__ import annotations

import copy
import dataclasses
import os
from collections.abc import Callable, Hashable, Mapping, Sequence
from typing import Any, TypeVar

from fcc_pin.config import RunConfig, config_from_dict, config_to_dict
from fcc_pin.errors import ConfigError
from fcc_pin.loop.result import Result
from fcc_pin.runs.cluster import check_scheduler, connect, dask_threads, run_dask
from fcc_pin.runs.jobs import Job, Submit, submit_jobs
from fcc_pin.runs.local import LocalPool
from fcc_pin.runs.outcome import RunOutcome, outcome_from
from fcc_pin.runs.plan import config_hash, plan_batches
from fcc_pin.runs.worker import run_batch

__all__ = ["BatchFn", "ProgressFn", "Session", "check_options", "run_jobs", "start_jobs"]

K = TypeVar("K", bound=Hashable)

ProgressFn = Callable[[int, int], None]
"""``progress(done, total)``: runs finished so far and in all."""

BatchFn = Callable[[list[int], list[RunOutcome]], None]
"""``on_batch(indices, outcomes)``: finished runs, as indices into the input list."""


def check_options(
    *,
    workers: int | None = None,
    client: Any = None,
    scheduler: str | None = None,
    batch_size: int | None = None,
) -> None:
    """Check a session's options before anything runs.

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


class _Collector:
    """Outcomes by input index: fans each distinct run's outcome out to its duplicates."""

    def __init__(
        self,
        records: list[dict[str, Any]],
        members: list[list[int]],
        progress: ProgressFn | None,
        on_batch: BatchFn | None,
    ) -> None:
        self.records = records
        self.members = members
        self.outcomes: list[RunOutcome | None] = [None] * len(records)
        self.done = 0
        self.progress = progress
        self.on_batch = on_batch

    def emit(self, indices: list[int], outcomes: list[RunOutcome]) -> None:
        """Record outcomes of input indices and fire the callbacks."""
        for i, outcome in zip(indices, outcomes, strict=True):
            self.outcomes[i] = outcome
        self.done += len(indices)
        if self.on_batch is not None:
            self.on_batch(list(indices), list(outcomes))
        if self.progress is not None:
            self.progress(self.done, len(self.outcomes))

    def finish(self, indices: list[int], outcomes: list[RunOutcome]) -> None:
        """Record a finished batch of distinct runs (indices into :attr:`members`)."""
        if len(outcomes) != len(indices):
            raise RuntimeError(f"a batch of {len(indices)} runs returned {len(outcomes)}")
        inputs: list[int] = []
        fanned: list[RunOutcome] = []
        for u, outcome in zip(indices, outcomes, strict=True):
            for i in self.members[u]:
                inputs.append(i)
                # a failure keeps the config as its caller gave it
                record = self.records[i]
                fanned.append(
                    outcome if outcome.ok else dataclasses.replace(outcome, config=record)
                )
        self.emit(inputs, fanned)

    def fail(self, indices: list[int], text: str) -> None:
        """Record every distinct run of a batch as an error with message ``text``."""
        self.finish(indices, [RunOutcome(None, status="error", error=text) for _ in indices])


class Session:
    """Where simulations and jobs run: here, on local workers or on a Dask cluster.

    Hold one across calls (``with Session() as session: ...``): the local processes
    start on first use and are kept until :meth:`close`; a Dask client made for a
    ``scheduler`` address is connected on entry (or first use) and closed with it.

    Args:
        workers: Local worker processes; ``None`` → ``os.cpu_count()``; 1 runs
            everything in this process. Ignored with ``client`` or ``scheduler``.
        client: A ``distributed.Client``: batches and jobs run on its cluster (left open).
        scheduler: Address ``tcp://host:port`` of a Dask scheduler to connect to.

    Raises:
        ConfigError: For ``workers`` < 1, both ``client`` and ``scheduler``, or a bad
            scheduler address (one that does not answer: on :meth:`open`).
    """

    def __init__(
        self, workers: int | None = None, *, client: Any = None, scheduler: str | None = None
    ) -> None:
        check_options(workers=workers, client=client, scheduler=scheduler)
        self.workers = (os.cpu_count() or 1) if workers is None else workers
        self._client = client
        self._scheduler = scheduler
        self._connection: Any = None
        self._pool = LocalPool(self.workers)

    @property
    def kind(self) -> str:
        """``"dask"``, ``"local"`` (worker processes) or ``"inline"`` (this process)."""
        if self._client is not None or self._scheduler is not None:
            return "dask"
        return "inline" if self.workers == 1 else "local"

    def open(self) -> Session:
        """Connect to the Dask scheduler now, if there is one to connect to.

        Raises:
            ConfigError: When no scheduler answers at the address within 10 s.
        """
        if self._client is None and self._scheduler is not None:
            self._connection = connect(None, self._scheduler)
            self._client = self._connection.__enter__()
        return self

    def close(self, cancel: bool = False) -> None:
        """Stop the local workers (``cancel``: drop queued work) and close an own client."""
        self._pool.close(cancel=cancel)
        if self._connection is not None:
            connection, self._connection, self._client = self._connection, None, None
            connection.__exit__(None, None, None)

    def __enter__(self) -> Session:
        return self.open()

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        self.close(cancel=exc_type is not None)

    def capacity(self) -> int:
        """Runs that can go on at once: the cluster's threads or the local workers."""
        if self.kind == "dask":
            return dask_threads(self.open()._client)
        return self.workers

    def run(
        self,
        configs: Sequence[RunConfig | Mapping[str, Any]],
        *,
        keep_results: bool = False,
        batch_size: int | None = None,
        progress: ProgressFn | None = None,
        on_batch: BatchFn | None = None,
    ) -> list[RunOutcome]:
        """Simulate every configuration and return its outcome, in input order.

        Args:
            configs: The runs, as typed configs or config dicts (a dict that is not a
                valid config gives an ``"error"`` outcome naming the key).
            keep_results: Keep each finished run's full result (time series) in
                :attr:`RunOutcome.result` (it is sent back from the worker).
            batch_size: Most runs per batch; ``None`` → automatic.
            progress: Called as ``progress(done, total)`` after each batch.
            on_batch: Called as ``on_batch(indices, outcomes)`` after each batch, with
                indices into ``configs`` (e.g. to store results as they come).

        Returns:
            One outcome per configuration; identical configurations share one run.

        Raises:
            ConfigError: For ``batch_size`` < 1, or a scheduler that does not answer.
        """
        check_options(batch_size=batch_size)
        records: list[dict[str, Any]] = []
        unique: list[RunConfig] = []
        members: list[list[int]] = []
        canon: list[dict[str, Any]] = []
        seen: dict[str, int] = {}
        invalid: list[tuple[int, RunOutcome]] = []
        for i, given in enumerate(configs):
            try:
                config = given if isinstance(given, RunConfig) else config_from_dict(given)
            except Exception as exc:  # noqa: BLE001 - recorded as the run's error
                records.append(copy.deepcopy(dict(given)))
                invalid.append((i, outcome_from(exc, records[i])))
                continue
            data = config_to_dict(config)
            records.append(data if isinstance(given, RunConfig) else copy.deepcopy(dict(given)))
            key = config_hash(config)
            if key not in seen:
                seen[key] = len(unique)
                unique.append(config)
                members.append([])
                canon.append(data)
            members[seen[key]].append(i)
        sink = _Collector(records, members, progress, on_batch)
        if invalid:
            sink.emit([i for i, _ in invalid], [o for _, o in invalid])
        if unique:
            batches = plan_batches(canon, self.capacity(), batch_size)
            self._run_batches(unique, batches, sink, (keep_results,))
        missing = [i for i, o in enumerate(sink.outcomes) if o is None]
        if missing:  # pragma: no cover - every batch is finished or failed above
            raise RuntimeError(f"{len(missing)} runs were not run")
        return [o for o in sink.outcomes if o is not None]

    def _run_batches(
        self,
        items: list[RunConfig],
        batches: list[list[int]],
        sink: _Collector,
        extra: tuple[Any, ...],
    ) -> None:
        if self.kind == "dask":
            run_dask(self.open()._client, items, batches, sink, run_batch, extra)
        elif self.kind == "inline" or (len(batches) == 1 and not self._pool.started):
            for batch in batches:  # one batch: no process to start
                sink.finish(batch, run_batch([items[i] for i in batch], *extra))
        else:
            self._pool.run_batches(items, batches, sink, run_batch, extra)

    def run_keyed(
        self,
        configs: Mapping[K, RunConfig | Mapping[str, Any]],
        *,
        keep_results: bool = False,
        on_run: Callable[[K, RunOutcome], None] | None = None,
    ) -> dict[K, RunOutcome]:
        """:meth:`run` for keyed configs: key → outcome, in the order of ``configs``.

        Args:
            configs: Key → config.
            keep_results: See :meth:`run`.
            on_run: Called with (key, outcome) as each run's batch finishes.
        """
        keys = list(configs)

        def finished(indices: list[int], outcomes: list[RunOutcome]) -> None:
            if on_run is not None:
                for i, outcome in zip(indices, outcomes, strict=True):
                    on_run(keys[i], outcome)

        outcomes = self.run([configs[k] for k in keys], keep_results=keep_results,
                            on_batch=finished)  # fmt: skip
        return dict(zip(keys, outcomes, strict=True))

    def results(
        self,
        configs: Mapping[K, RunConfig],
        on_run: Callable[[K, RunOutcome], None] | None = None,
    ) -> dict[K, Result]:
        """The full results of keyed runs, raising a failure as ``simulate`` would.

        Args:
            configs: Key → config.
            on_run: Called with (key, outcome) as each run's batch finishes.

        Returns:
            Key → result, in the order of ``configs``.

        Raises:
            FccPinError: The first failed run's error (in the order of ``configs``):
                :class:`~fcc_pin.errors.SimulationDivergedError` for a divergence.
        """
        outcomes = self.run_keyed(configs, keep_results=True, on_run=on_run)
        for outcome in outcomes.values():
            outcome.raise_failure()
        return {key: o.result for key, o in outcomes.items() if o.result is not None}

    def _submit(self) -> Submit | None:
        if self.kind == "dask":
            client = self.open()._client
            return lambda fn, *args: client.submit(fn, *args, pure=False)
        if self.kind == "inline":
            return None
        return self._pool.submit

    def start(self, jobs: Sequence[Job]) -> Callable[[], list[Any]]:
        """Start jobs on this session's workers, longest first.

        The returned function waits and returns their results in order (see
        :func:`~fcc_pin.runs.jobs.submit_jobs`). In this process (``workers=1``) the jobs
        run when the returned function is called.
        """
        return submit_jobs(jobs, self._submit())

    def jobs(self, jobs: Sequence[Job]) -> list[Any]:
        """Run jobs on this session's workers and return their results in order."""
        return self.start(jobs)()


def start_jobs(jobs: Sequence[Job], session: Session | None = None) -> Callable[[], list[Any]]:
    """:meth:`Session.start` on ``session``, or the jobs in this process when ``None``."""
    return submit_jobs(jobs, None if session is None else session._submit())


def run_jobs(jobs: Sequence[Job], session: Session | None = None) -> list[Any]:
    """Run jobs on ``session`` (or here when ``None``); their results in order."""
    return start_jobs(jobs, session)()
