"""Local workers: a batch whose worker dies is retried run by run; only the culprit fails."""

from __future__ import annotations

import os

from fcc_pin import load_config
from fcc_pin.config import replace
from fcc_pin.runs.local import LocalPool
from fcc_pin.runs.outcome import RunOutcome
from fcc_pin.runs.worker import run_batch

BASE = ["sim.duration=1.5", "sim.max_velocity=10"]


def die_on_eta_777(configs, keep_results=False):
    """A worker task that kills its process on η = 777 (as a crash in C would)."""
    if any(c.controller.eta == 777.0 for c in configs):
        os._exit(3)
    return run_batch(configs, keep_results)


class _Sink:
    def __init__(self, n: int) -> None:
        self.outcomes: list[RunOutcome | None] = [None] * n

    def finish(self, indices, outcomes):  # noqa: ANN001, ANN201
        for i, o in zip(indices, outcomes, strict=True):
            self.outcomes[i] = o

    def fail(self, indices, text):  # noqa: ANN001, ANN201
        for i in indices:
            self.outcomes[i] = RunOutcome(None, status="error", error=text)


def test_a_dying_worker_fails_only_its_run_and_the_pool_keeps_working():
    base = load_config(None, BASE)
    etas = (100.0, 200.0, 777.0, 300.0, 400.0)
    configs = [replace(base, controller__eta=e) for e in etas]
    sink = _Sink(len(configs))
    pool = LocalPool(2)
    try:
        pool.run_batches(configs, [[0, 1], [2, 3], [4]], sink, die_on_eta_777, (False,))
        statuses = [o.status for o in sink.outcomes]
        assert statuses == ["ok", "ok", "error", "ok", "ok"]
        assert "worker failed: BrokenProcessPool" in sink.outcomes[2].error
        expected = run_batch([configs[i] for i in (0, 1, 3, 4)])
        assert [sink.outcomes[i].metrics for i in (0, 1, 3, 4)] == [o.metrics for o in expected]
        again = _Sink(1)  # the broken pool was replaced: the same object runs on
        pool.run_batches(configs, [[0]], again, run_batch)
        assert again.outcomes[0].metrics == expected[0].metrics
    finally:
        pool.close()
