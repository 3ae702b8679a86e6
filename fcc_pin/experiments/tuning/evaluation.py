"""The paper's evaluation cases run under three conditions, reduced to what claims need.

The conditions of issue 19:

- ``paper``: the paper's parameters (FCC as published, η = 2000; the baselines at their
  defaults, tuned by ``benchmarks/tune_baselines.py``), ideal sensing — what
  ``fcc-pin reproduce`` runs;
- ``tuned-ideal``: every controller at its parameters from the equal-budget protocol
  tuned under ideal sensing, judged under ideal sensing;
- ``tuned-realistic``: the same, tuned and judged under the ``realistic`` preset.

Each condition runs TDC, NTSM, FCC, IVF, FLS and CTC in the paper's three scenarios
(starting on the reference) plus TDC, NTSM and FCC from rest and from an offset in each
scenario (the transient and convergence claims). Every run is reduced to an
:class:`Evaluated` (metrics, clipping, transient metrics, box-plot statistics over the
metrics window, and for a TDE controller under ideal sensing the TDE error δ of eq. 14)
as its batch finishes, and a run that diverges is recorded, not raised. The reduced runs
round-trip through JSON (``fcc_pin/data/verdicts.json``), so the report judges the
claims on them with its own claim functions without rerunning anything.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig
from fcc_pin.experiments.boxstats import box_stats
from fcc_pin.experiments.paper import SCENARIOS, default_base_config
from fcc_pin.experiments.reproduce import reproduction_configs
from fcc_pin.experiments.tde_error import tde_error_stats
from fcc_pin.experiments.transient import TransientMetrics, transient_configs, transient_metrics
from fcc_pin.experiments.tuning.protocol import TuningResult
from fcc_pin.runs import RunOutcome, Session
from fcc_pin.runs.metrics import window_slice

__all__ = [
    "CONDITIONS",
    "CONDITION_LABELS",
    "EVALUATED",
    "TRIO",
    "ConditionRuns",
    "Evaluated",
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


def _floats(values: Any) -> list[float | None]:
    return [None if not math.isfinite(float(v)) else float(v) for v in np.ravel(values)]


def _array(values: Any) -> np.ndarray:
    return np.array([math.inf if v is None else float(v) for v in values], dtype=float)


def transient_to_json(m: TransientMetrics) -> dict[str, Any]:
    """A :class:`~fcc_pin.experiments.transient.TransientMetrics` as a plain dict."""
    return {
        "peak_first_cycle": _floats(m.peak_first_cycle),
        "settling_time": _floats(m.settling_time),
        "convergence_time": _floats(m.convergence_time),
        "cycle_rms": [_floats(row) for row in m.cycle_rms],
        "period": float(m.period),
    }


def transient_from_json(data: Mapping[str, Any]) -> TransientMetrics:
    """Rebuild :func:`transient_to_json`'s dict (``None`` → ``inf``)."""
    rows = [_array(r) for r in data["cycle_rms"]]
    return TransientMetrics(
        _array(data["peak_first_cycle"]), _array(data["settling_time"]),
        _array(data["convergence_time"]), np.array(rows) if rows else np.zeros((0, 0)),
        float(data["period"]),
    )  # fmt: skip


@dataclass(frozen=True)
class Evaluated:
    """What the claims need of one run.

    Attributes:
        outcome: Metrics (last three cycles), clipping and status.
        transient: Transient metrics (``None`` for a run without a result).
        box: Per-joint :func:`~fcc_pin.experiments.boxstats.box_stats` over the metrics
            window, the last three reference cycles the paper's indices and Fig. 14 use,
            with the window's ``samples`` (``()`` without a result).
        tde: For TDC, NTSM and FCC under ideal sensing, the TDE statistics of
            :func:`~fcc_pin.experiments.tde_error.tde_error_stats` over the metrics window
            (key → per-joint values, rad/s² or dimensionless); ``{}`` otherwise (δ of eq.
            14 needs the period-mean acceleration, which only ideal sensing measures).
    """

    outcome: RunOutcome
    transient: TransientMetrics | None = None
    box: tuple[dict[str, float], ...] = ()
    tde: dict[str, list[float]] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """A plain dict (non-finite floats as ``None``)."""
        return {"outcome": self.outcome.to_json(),
                "transient": None if self.transient is None else transient_to_json(self.transient),
                "box": [dict(b) for b in self.box],
                "tde": {k: _floats(v) for k, v in self.tde.items()}}  # fmt: skip

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Evaluated:
        """Rebuild :meth:`to_json`'s dict."""
        t = data.get("transient")
        return cls(
            RunOutcome.from_json(data["outcome"]),
            None if t is None else transient_from_json(t),
            tuple(dict(b) for b in data.get("box", ())),
            {k: [math.nan if x is None else float(x) for x in v]
             for k, v in data.get("tde", {}).items()},
        )  # fmt: skip


def evaluate(outcome: RunOutcome) -> Evaluated:
    """Reduce one finished run (its outcome holding the result) to what the claims need."""
    result = outcome.result
    compact = dataclasses.replace(outcome, result=None)
    if not outcome.ok or result is None:
        return Evaluated(compact)
    window = window_slice(result)
    error = result.error[window]
    box = tuple({**box_stats(error[:, j]), "samples": error.shape[0]}
                for j in range(result.n_joints))  # fmt: skip
    tde: dict[str, list[float]] = {}
    if result.config.controller.name in TRIO and result.config.sensing.is_ideal:
        stats = tde_error_stats(result, float(result.t[window.start]))
        tde = {k: np.asarray(v, dtype=float).tolist() for k, v in stats.items()}
    return Evaluated(compact, transient_metrics(result), box, tde)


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
                starts = transient_configs(own, tuple(SCENARIOS), (name,), TRANSIENT_STARTS)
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

    def to_json(self) -> dict[str, Any]:
        """A plain dict; run keys as ``"start/scenario/controller"``."""
        return {"condition": self.condition, "params": self.params,
                "runs": {"/".join(k): e.to_json() for k, e in self.runs.items()}}  # fmt: skip

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ConditionRuns:
        """Rebuild :meth:`to_json`'s dict."""
        runs = {tuple(k.split("/")): Evaluated.from_json(v) for k, v in data["runs"].items()}
        return cls(str(data["condition"]), {n: dict(p) for n, p in data["params"].items()},
                   runs)  # type: ignore[arg-type]  # fmt: skip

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
    runner.run([configs[k] for k in keys], keep_results=True, on_batch=collect)
    out = {c: ConditionRuns(c, condition_parameters(tuning, c)) for c in conditions}
    for (condition, start, scenario, name), e in done.items():
        out[condition].runs[(start, scenario, name)] = e
    return out
