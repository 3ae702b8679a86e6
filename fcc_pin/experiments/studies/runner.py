"""Running the studies' simulations: executors, compact outcomes, deduplicating runner."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from concurrent.futures import Executor, Future
from typing import Any

from fcc_pin.config import RunConfig, config_hash, config_to_dict
from fcc_pin.experiments.sweep.outcome import RunOutcome  # re-exported for the studies

__all__ = ["InlineExecutor", "RunOutcome", "Runner", "job_cost"]

class InlineExecutor(Executor):
    """An :class:`~concurrent.futures.Executor` that runs each task at submission.

    Useful on one core, under a debugger, or where spawning processes is not allowed.
    """

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        """Run ``fn(*args, **kwargs)`` now and return its completed future."""
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - delivered through the future
            future.set_exception(exc)
        return future


def job_cost(config: RunConfig | Mapping[str, Any]) -> float:
    """Relative cost of a job (the sweep engine's ``run_cost``, rescaled).

    A 20-s semi-implicit-Euler run at 10 sub-steps costs 20.
    """
    from fcc_pin.experiments.sweep.engine import PERIOD_OVERHEAD, run_cost

    data = config_to_dict(config) if isinstance(config, RunConfig) else config
    return run_cost(data) * 1e-3 / (PERIOD_OVERHEAD + 10.0)


class Runner:
    """Collects configurations, deduplicates them and runs them on one executor.

    Attributes:
        jobs: Job key (:func:`~fcc_pin.config.config_hash` of the config) → config.
        labels: Job key → the label of the first study that asked for it.
        outcomes: Job key → outcome, filled by :meth:`run`.
    """

    def __init__(self) -> None:
        self.jobs: dict[str, RunConfig] = {}
        self.labels: dict[str, str] = {}
        self.outcomes: dict[str, RunOutcome] = {}

    def add(self, config: RunConfig, label: str) -> str:
        """Register a configuration (once per distinct config) and return its job key."""
        key = config_hash(config)
        if key not in self.jobs:
            self.jobs[key] = config
            self.labels[key] = label
        return key

    def run(self, executor: Executor, progress: Callable[[str], None] | None) -> None:
        """Run every job on ``executor`` in batches of the sweep engine.

        :func:`~fcc_pin.experiments.sweep.engine.run_points` cuts the jobs into batches
        of similar runs, the most expensive first, and each batch runs in lockstep in one
        worker; every outcome is bit for bit the run's alone.

        Args:
            executor: Where the batches run (its ``_max_workers``, when it has one, sets
                how finely the jobs are cut).
            progress: Called with a one-line message after each finished batch.

        Raises:
            RuntimeError: When a run fails other than by diverging (a study built a
                config that is not valid: a bug, never a result).
        """
        from fcc_pin.experiments.sweep.engine import run_points

        keys = list(self.jobs)

        def finished(batch: list[int], outcomes: list[RunOutcome]) -> None:
            for i, outcome in zip(batch, outcomes, strict=True):
                self.outcomes[keys[i]] = outcome
            if progress is not None:
                diverged = sum(o.diverged for o in outcomes)
                first = self.labels[keys[batch[0]]]
                progress(f"[{len(self.outcomes)}/{len(keys)}] study runs: a batch of "
                         f"{len(batch)} ({first} …), {diverged} diverged")  # fmt: skip

        outcomes = run_points([self.jobs[k] for k in keys], executor=executor, on_batch=finished)
        for key, outcome in zip(keys, outcomes, strict=True):
            if outcome.status == "error":
                raise RuntimeError(f"study run {self.labels[key]}: {outcome.error}")
