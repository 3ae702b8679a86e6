"""Fixtures of the benchmark tests: a small synthetic result (no simulation)."""

from __future__ import annotations

import math

import pytest

from fcc_pin.benchmark import select
from fcc_pin.benchmark.rank import cells, rank_cells, standings
from fcc_pin.benchmark.score import Score
from fcc_pin.benchmark.suite import BenchmarkResult
from fcc_pin.runs import RunOutcome

NERR = {"tdc": 4e-3, "fcc": 1e-3, "ctc-oracle": 2e-4}
"""Per-controller normalised error of the synthetic result (× (1 + seed/10))."""


@pytest.fixture()
def synthetic() -> BenchmarkResult:
    sel = select(controllers=list(NERR), arms="paper-2dof", tasks="sine,hold",
                 friction="none", sensing="ideal,realistic", seeds=2)  # fmt: skip
    labels, outcomes, scores = [], [], []
    for arm, task, friction, sensing, seed in sel.rows():
        for c in sel.controllers:
            lab = {"controller": c, "arm": arm, "task": task, "friction": friction,
                   "sensing": sensing, "seed": seed}  # fmt: skip
            failed = c == "fcc" and task == "hold" and sensing == "realistic"
            labels.append(lab)
            outcomes.append(
                RunOutcome(None, status="diverged", message="diverged at t = 1 s")
                if failed else RunOutcome(None, status="error", error="synthetic")
            )  # fmt: skip
            scores.append(Score(**lab, status="diverged" if failed else "ok",
                                nerr=math.nan if failed else NERR[c] * (1 + seed / 10),
                                chatter=30.0 if c == "fcc" else 0.1,
                                chatter_rel=0.015 if c == "fcc" else 5e-5))  # fmt: skip
    ranked = rank_cells(cells(scores))
    return BenchmarkResult(sel, {}, {}, labels, outcomes, scores, ranked, standings(ranked),
                           {"tuning_runs": 0.0})  # fmt: skip
