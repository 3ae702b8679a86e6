"""The paper's evaluation cases run under three conditions, reduced to what claims need.

The conditions of issue 19:

- ``paper``: the paper's parameters (FCC as published, η = 2000; the baselines at their
  defaults, tuned by ``benchmarks/tune_baselines.py``), ideal sensing — what
  ``fcc-pin reproduce`` runs;
- ``tuned-ideal``: every controller at its parameters from the equal-budget protocol
  tuned under ideal sensing, judged under ideal sensing;
- ``tuned-realistic``: the same, tuned and judged under the ``realistic`` preset.

Each condition runs TDC, NTSM, FCC, IVF, FLS and CTC in the paper's three scenarios
(starting on the reference) plus TDC, NTSM and FCC from rest and from an offset under
significant friction (the transient claim). Every run is reduced to an
:class:`Evaluated` (metrics, clipping, transient metrics, box-plot statistics) as its
batch finishes, and a run that diverges is recorded, not raised.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig
from fcc_pin.experiments.paper import SCENARIOS, default_base_config
from fcc_pin.experiments.reproduce import reproduction_configs
from fcc_pin.experiments.transient import TransientMetrics, transient_configs, transient_metrics
from fcc_pin.experiments.tuning.protocol import TuningResult
from fcc_pin.runs import RunOutcome, Session
from fcc_pin.runs.estimate import announce_runs

__all__ = [
    "CONDITIONS",
    "CONDITION_LABELS",
    "EVALUATED",
    "TRIO",
    "WHISKER_IQR",
    "ConditionRuns",
    "Evaluated",
    "box_stats",
    "condition_parameters",
    "evaluation_configs",
    "run_conditions",
]

CONDITIONS: tuple[str, ...] = ("paper", "tuned-ideal", "tuned-realistic")
"""The three verdict conditions, in table order."""

CONDITION_LABELS: dict[str, str] = {
    "paper": "paper's parameters, ideal sensing",
    "tuned-ideal": "equal tuning, ideal sensing",
    "tuned-realistic": "equal tuning, realistic sensing",
}

CONDITION_SENSING: dict[str, str] = {
    "paper": "ideal", "tuned-ideal": "ideal", "tuned-realistic": "realistic",
}  # fmt: skip

EVALUATED: tuple[str, ...] = ("tdc", "ntsm", "fcc", "ivf", "fls", "ctc")
"""Controllers run in the three scenarios."""

TRIO: tuple[str, ...] = ("tdc", "ntsm", "fcc")
"""The paper's controllers (also run from rest and offset)."""

TRANSIENT_STARTS: tuple[str, ...] = ("rest", "offset")

WHISKER_IQR = 1.5
"""Box-plot whiskers reach this many IQRs beyond the box (the common rule; the paper
states none)."""


def box_stats(error: np.ndarray) -> dict[str, float]:
    """Box-plot statistics of one joint's errors (rad).

    Returns:
        ``iqr`` (rad), ``whisker_range`` (rad: the span of the samples within
        :data:`WHISKER_IQR` IQRs of the box) and ``outliers`` (samples beyond).
    """
    q1, q3 = np.percentile(error, [25, 75])
    iqr = q3 - q1
    inside = error[(error >= q1 - WHISKER_IQR * iqr) & (error <= q3 + WHISKER_IQR * iqr)]
    spread = float(inside.max() - inside.min()) if inside.size else 0.0
    return {"iqr": float(iqr), "whisker_range": spread, "outliers": int(error.size - inside.size)}


@dataclass(frozen=True)
class Evaluated:
    """What the claims need of one run.

    Attributes:
        outcome: Metrics (last three cycles), clipping and status.
        transient: Transient metrics (``None`` for a run without a result).
        box: Per-joint :func:`box_stats` over the whole run (``()`` without a result).
    """

    outcome: RunOutcome
    transient: TransientMetrics | None = None
    box: tuple[dict[str, float], ...] = ()


def evaluate(outcome: RunOutcome) -> Evaluated:
    """Reduce one finished run (its outcome holding the result) to what the claims need."""
    result = outcome.result
    compact = dataclasses.replace(outcome, result=None)
    if not outcome.ok or result is None:
        return Evaluated(compact)
    box = tuple(box_stats(result.error[:, j]) for j in range(result.n_joints))
    return Evaluated(compact, transient_metrics(result), box)


def condition_parameters(
    tuning: TuningResult | None, condition: str, controllers: Sequence[str] = EVALUATED
) -> dict[str, dict[str, float]]:
    """Controller → parameters (``{}``: its defaults) under ``condition``.

    Raises:
        ConfigError: When a tuned condition asks for a pair ``tuning`` does not hold.
    """
    if condition == "paper":
        return {c: {} for c in controllers}
    sensing = CONDITION_SENSING[condition]
    assert tuning is not None, "a tuned condition needs a tuning result"
    return {c: ({} if c not in tuning.protocol.controllers else tuning.params(sensing, c))
            for c in controllers}  # fmt: skip


def evaluation_configs(
    tuning: TuningResult | None,
    base: RunConfig | None = None,
    conditions: Sequence[str] = CONDITIONS,
    controllers: Sequence[str] = EVALUATED,
) -> dict[tuple[str, str, str, str], RunConfig]:
    """Every evaluation run, keyed (condition, start, scenario, controller)."""
    base = default_base_config() if base is None else base
    out: dict[tuple[str, str, str, str], RunConfig] = {}
    for condition in conditions:
        params = condition_parameters(tuning, condition, controllers)
        for name in controllers:
            gains = {f"controller__{k}": float(v) for k, v in params[name].items()}
            own = base.with_(sensing={"preset": CONDITION_SENSING[condition]},
                             controller__name=name, **gains)  # fmt: skip
            for (scenario, _), config in reproduction_configs(own, tuple(SCENARIOS),
                                                              (name,)).items():  # fmt: skip
                out[(condition, "reference", scenario, name)] = config
            if name in TRIO:
                starts = transient_configs(own, ("significant",), (name,), TRANSIENT_STARTS)
                for (start, scenario, _), config in starts.items():
                    out[(condition, start, scenario, name)] = config
    return out


@dataclass
class ConditionRuns:
    """The evaluated runs of one condition.

    Attributes:
        condition: A key of :data:`CONDITIONS`.
        params: Controller → its parameters (``{}``: defaults).
        runs: ``(start, scenario, controller)`` → :class:`Evaluated`.
    """

    condition: str
    params: dict[str, dict[str, float]]
    runs: dict[tuple[str, str, str], Evaluated] = field(default_factory=dict)

    def metrics(self, scenario: str) -> dict[str, Any]:
        """Controller → metrics of the scenario's runs from the reference start.

        Runs without metrics (diverged) are left out.
        """
        return {
            n: e.outcome.metrics
            for (st, s, n), e in self.runs.items()
            if st == "reference" and s == scenario and e.outcome.metrics is not None
        }

    def get(self, start: str, scenario: str, controller: str) -> Evaluated | None:
        """One run, or ``None`` when it was not run."""
        return self.runs.get((start, scenario, controller))


def run_conditions(
    tuning: TuningResult | None,
    base: RunConfig | None = None,
    conditions: Sequence[str] = CONDITIONS,
    session: Session | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, ConditionRuns]:
    """Run every condition's evaluation (in lockstep batches, on a session's workers).

    Args:
        tuning: The tuned parameters (``None`` only for ``conditions = ("paper",)``).
        base: Shared configuration (default: the paper's setup).
        conditions: Which conditions.
        session: A run-layer session (``None``: run here, in this process).
        progress: ``progress(done, total)`` in runs.

    Returns:
        Condition → :class:`ConditionRuns`.
    """
    configs = evaluation_configs(tuning, base, conditions)
    keys = list(configs)
    done: dict[tuple[str, str, str, str], Evaluated] = {}

    def collect(indices: list[int], outcomes: list[RunOutcome]) -> None:
        for i, outcome in zip(indices, outcomes, strict=True):
            done[keys[i]] = evaluate(outcome)  # the time series are dropped here
        if progress is not None:
            progress(len(done), len(keys))

    runner = Session(workers=1) if session is None else session
    announce_runs("verdicts", [configs[k] for k in keys], runner)
    runner.run([configs[k] for k in keys], keep_results=True, on_batch=collect)
    out = {c: ConditionRuns(c, condition_parameters(tuning, c)) for c in conditions}
    for (condition, start, scenario, name), e in done.items():
        out[condition].runs[(start, scenario, name)] = e
    return out


