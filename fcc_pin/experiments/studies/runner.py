"""Collecting the studies' simulations and running them on one session."""

from __future__ import annotations

from collections.abc import Callable

from fcc_pin.config import RunConfig, config_hash
from fcc_pin.progress import bar
from fcc_pin.runs import RunOutcome, Session
from fcc_pin.runs.estimate import announce_runs

__all__ = ["RunOutcome", "Runner"]


class Runner:
    """Collects the studies' configurations and runs them on one session.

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

    def run(self, session: Session, progress: Callable[[str], None] | None) -> None:
        """Run every job on ``session`` (batches of similar runs, longest first).

        Every outcome is bit for bit the run's alone; configurations that are equal once
        typed run once (:meth:`~fcc_pin.runs.Session.run`).

        Args:
            session: Where the batches run.
            progress: Called with a one-line message after each finished batch.

        Raises:
            RuntimeError: When a run fails other than by diverging (a study built a
                config that is not valid: a bug, never a result).
        """
        keys = list(self.jobs)
        announce_runs("studies", [self.jobs[k] for k in keys], session)
        update = bar(len(keys), unit="run", desc="studies")

        def finished(batch: list[int], outcomes: list[RunOutcome]) -> None:
            for i, outcome in zip(batch, outcomes, strict=True):
                self.outcomes[keys[i]] = outcome
            update(len(self.outcomes), len(keys))
            if progress is not None:
                diverged = sum(o.diverged for o in outcomes)
                first = self.labels[keys[batch[0]]]
                progress(f"[{len(self.outcomes)}/{len(keys)}] study runs: a batch of "
                         f"{len(batch)} ({first} …), {diverged} diverged")  # fmt: skip

        with update:
            outcomes = session.run([self.jobs[k] for k in keys], on_batch=finished)
        for key, outcome in zip(keys, outcomes, strict=True):
            if outcome.status == "error":
                raise RuntimeError(f"study run {self.labels[key]}: {outcome.error}")
