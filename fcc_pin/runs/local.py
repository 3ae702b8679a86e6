"""Local worker processes: one spawn pool kept across calls, with a lost worker's retry.

A :class:`LocalPool` starts its processes on first use and keeps them (each costs
~1.5 s to start and to load its robots), so a caller holding one pool pays that once.
:meth:`LocalPool.run_batches` keeps one batch per worker in flight; a batch whose worker
dies is split into single runs, each run then alone, and a single run whose worker
dies alone is recorded as a failure with the message of what broke.
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from fcc_pin.runs.outcome import RunOutcome, error_message

__all__ = ["BatchSink", "LocalPool"]


class BatchSink(Protocol):
    """Where finished batches go (the session's collector)."""

    def finish(self, indices: list[int], outcomes: list[RunOutcome]) -> None:
        """Record a finished batch (indices into the items run)."""

    def fail(self, indices: list[int], text: str) -> None:
        """Record every run of a batch as a failure with message ``text``."""


Task = Callable[..., list[RunOutcome]]
"""What a worker runs on a batch: ``task(items, *extra)`` → one outcome per item."""


class LocalPool:
    """``workers`` spawned processes, started on first use and kept until :meth:`close`.

    Args:
        workers: Processes (≥ 1).
    """

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._executor: ProcessPoolExecutor | None = None

    @property
    def started(self) -> bool:
        """Whether the processes have been started."""
        return self._executor is not None

    def executor(self) -> ProcessPoolExecutor:
        """The process pool (started now if needed)."""
        if self._executor is None:
            context = multiprocessing.get_context("spawn")
            self._executor = ProcessPoolExecutor(max_workers=self.workers, mp_context=context)
        return self._executor

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        """Run ``fn(*args)`` in a worker (a module-level function: it is pickled by name)."""
        return self.executor().submit(fn, *args)

    def restart(self) -> None:
        """Replace a broken pool by a fresh one (its processes start on demand)."""
        self.close(cancel=True)

    def close(self, cancel: bool = False) -> None:
        """Shut the processes down; ``cancel`` drops the tasks not yet started."""
        if self._executor is not None:
            executor, self._executor = self._executor, None
            executor.shutdown(wait=True, cancel_futures=cancel)

    def run_batches(
        self,
        items: Sequence[Any],
        batches: list[list[int]],
        sink: BatchSink,
        task: Task,
        extra: tuple[Any, ...] = (),
    ) -> None:
        """Run ``task([items[i] for i in batch], *extra)`` for every batch, retrying losses.

        Args:
            items: What the batches index (e.g. configs).
            batches: Indices into ``items``, in submission order.
            sink: Where finished and failed batches go.
            task: A module-level function.
            extra: Further arguments of every task call.
        """
        queue: deque[list[int]] = deque(batches)
        alone: deque[list[int]] = deque()
        running: dict[Future, tuple[list[int], bool]] = {}

        def submit(batch: list[int], isolated: bool) -> None:
            future = self.submit(task, [items[i] for i in batch], *extra)
            running[future] = (batch, isolated)

        def collect(future: Future) -> bool:
            """Record a finished future; whether it broke the pool."""
            batch, isolated = running.pop(future)
            try:
                outcomes = future.result()
            except Exception as exc:  # noqa: BLE001 - a dead worker or a lost result
                if isolated:
                    sink.fail(batch, f"worker failed: {error_message(exc)}")
                else:
                    alone.extend([i] for i in batch)
                return isinstance(exc, BrokenProcessPool)
            sink.finish(batch, outcomes)
            return False

        try:
            while queue or alone or running:
                if alone and not running:
                    submit(alone.popleft(), True)
                while not alone and queue and len(running) < self.workers:
                    submit(queue.popleft(), False)
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                broken = [collect(future) for future in done]
                if any(broken):
                    rest, _ = wait(running)  # a broken pool fails every unfinished future
                    for future in rest:
                        collect(future)
                    self.restart()
        except BaseException:
            for future in running:
                future.cancel()
            raise
