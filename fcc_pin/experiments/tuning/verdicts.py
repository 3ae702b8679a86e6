"""The evaluation runs behind the three verdicts of each controller-comparison claim.

The conditions (issue 19): *paper's parameters* / *equal tuning, ideal sensing* / *equal
tuning, realistic sensing* (:mod:`~fcc_pin.experiments.tuning.evaluation`). This module
runs them and keeps their reduced runs, the tuned parameters, the tuning protocol's
rules and the delayed-TDE analysis as :class:`VerdictData`, cached in
``fcc_pin/data/verdicts.json``. It judges nothing: the report judges every condition with
its own claim functions (:mod:`fcc_pin.experiments.analysis.fair_verdicts`), so a
verdict under tuning or realistic sensing is the claims table's verdict on other runs.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fcc_pin.errors import ConfigError
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning.cache import DEFAULT_PATH
from fcc_pin.experiments.tuning.delay import (
    DelayStability,
    delay_configs,
    delay_runs,
    delay_stability,
)
from fcc_pin.experiments.tuning.evaluation import (
    CONDITION_LABELS,
    CONDITION_SENSING,
    ConditionRuns,
    run_conditions,
)
from fcc_pin.experiments.tuning.protocol import (
    CLIP_FRACTION,
    PROTOCOL_VERSION,
    TuningResult,
    clip_limit,
    controller_defaults,
)
from fcc_pin.experiments.tuning.space import SEARCH_SPACES
from fcc_pin.runs import Session

__all__ = [
    "VERDICTS_PATH",
    "VERDICTS_VERSION",
    "VerdictData",
    "load_verdicts",
    "run_verdicts",
    "save_verdicts",
]

VERDICTS_VERSION = 2
"""Bumped when what :class:`VerdictData` stores changes (older files are refused)."""


@dataclass
class VerdictData:
    """The evaluation runs of the three conditions and what they rest on.

    Attributes:
        runs: Condition → its reduced runs (parameters included).
        config_hash: The tuning result's configuration hash (``""`` without one).
        tuning_notes: ``tuning_notes[condition][controller]``: feasibility, candidates,
            tuning score and chattering ratio of the chosen parameters (``paper``: the
            parameters of the paper's condition).
        protocol: The tuning protocol's rules as data (version, budget, cases, bounds,
            the per-case references, runs and wall time).
        delay: The delayed TDE loop at the paper's M̄ (:mod:`.delay`); ``None`` if absent.
        wall_time: Seconds the evaluation runs took.
    """

    runs: dict[str, ConditionRuns]
    config_hash: str = ""
    tuning_notes: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    protocol: dict[str, Any] = field(default_factory=dict)
    delay: DelayStability | None = None
    wall_time: float = 0.0

    @property
    def labels(self) -> dict[str, str]:
        """Condition → its label, in table order."""
        return {c: CONDITION_LABELS[c] for c in self.runs}

    @property
    def sensing(self) -> dict[str, str]:
        """Condition → its sensing preset."""
        return {c: CONDITION_SENSING[c] for c in self.runs}

    def to_json(self) -> dict[str, Any]:
        """Plain dict (every reduced run included)."""
        return {
            "version": VERDICTS_VERSION,
            "config_hash": self.config_hash,
            "conditions": self.labels,
            "tuning_notes": self.tuning_notes,
            "protocol": self.protocol,
            "delay": None if self.delay is None else self.delay.to_json(),
            "wall_time_s": round(self.wall_time, 1),
            "runs": {c: r.to_json() for c, r in self.runs.items()},
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> VerdictData:
        """Rebuild from :meth:`to_json`."""
        delay = data.get("delay")
        return cls(
            {c: ConditionRuns.from_json(r) for c, r in data["runs"].items()},
            str(data.get("config_hash", "")),
            dict(data.get("tuning_notes", {})),
            dict(data.get("protocol", {})),
            None if delay is None else DelayStability.from_json(delay),
            float(data.get("wall_time_s", 0.0)),
        )


def _notes(tuning: TuningResult, runs: Mapping[str, ConditionRuns]) -> dict[str, Any]:
    notes: dict[str, Any] = {
        f"tuned-{sensing}": {
            name: {"feasible": t.feasible,
                   "feasible_candidates": sum(c.feasible for c in t.candidates),
                   "candidates": len(t.candidates), "tuning_score": t.chosen.score,
                   "tuning_du_ratio": t.chosen.du_ratio, "why": t.chosen.why}
            for name, t in by.items()
        }
        for sensing, by in tuning.tuned.items()
    }  # fmt: skip
    if "paper" in runs:
        notes["paper"] = {n: {"params": controller_defaults(n)}
                          for n in runs["paper"].params if n in SEARCH_SPACES}  # fmt: skip
    return notes


def _protocol(tuning: TuningResult) -> dict[str, Any]:
    p = tuning.protocol
    period = float(default_base_config().sim.period)
    return {
        "version": PROTOCOL_VERSION, "budget": p.budget, "seed": p.seed,
        "chatter_factor": p.chatter_factor, "clip_fraction": CLIP_FRACTION,
        "cases": [c.label() for c in p.cases],
        "clip_limits": [clip_limit(c, period) for c in p.cases],
        "ideal_du": [list(r.ideal_du) for r in tuning.references],
        "noise_acc": [list(r.noise_acc.get("realistic", ())) for r in tuning.references],
        "reference_rms": [list(r.rms) for r in tuning.references],
        "runs": p.n_runs(), "wall_time_s": round(tuning.wall_time, 1),
    }  # fmt: skip


def run_verdicts(
    tuning: TuningResult,
    *,
    session: Session | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> VerdictData:
    """Run the paper's cases under the three conditions and keep the reduced runs.

    Args:
        tuning: The tuned parameters (e.g. :func:`~fcc_pin.experiments.tuning.load_tuning`).
        session: A run-layer session (``None``: run here, in this process).
        progress: ``progress(done, total)`` in runs.
    """
    started = time.perf_counter()
    runner = Session(workers=1) if session is None else session
    runs = run_conditions(tuning, session=runner, progress=progress)
    delay = dataclasses.replace(delay_stability(), runs=delay_runs(runner.run(delay_configs())))
    return VerdictData(runs, tuning.config_hash, _notes(tuning, runs), _protocol(tuning),
                       delay, time.perf_counter() - started)  # fmt: skip


VERDICTS_PATH = DEFAULT_PATH.with_name("verdicts.json")
"""The verdict runs shipped in the package data, next to the tuned parameters."""


def save_verdicts(data: VerdictData, path: str | Path = VERDICTS_PATH) -> Path:
    """Write the verdict runs as JSON (directories created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data.to_json(), indent=1, default=float) + "\n", encoding="utf-8")
    return path


def load_verdicts(
    path: str | Path = VERDICTS_PATH, tuning: TuningResult | None = None
) -> VerdictData:
    """Read verdict runs written by :func:`save_verdicts`.

    Args:
        path: The file.
        tuning: When given, the runs must come from it (same configuration hash).

    Raises:
        ConfigError: For a missing, bad or outdated file, or runs of another tuning.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"verdicts {str(path)!r}: cannot be read ({exc.strerror}); "
                          "run `fcc-pin verdicts`") from None  # fmt: skip
    except json.JSONDecodeError as exc:
        raise ConfigError(f"verdicts {str(path)!r}: not valid JSON ({exc})") from None
    if data.get("version") != VERDICTS_VERSION:
        raise ConfigError(
            f"verdicts {str(path)!r}: version = {data.get('version')!r}, expected "
            f"{VERDICTS_VERSION}; rerun `fcc-pin verdicts`"
        )
    if tuning is not None and data.get("config_hash") != tuning.config_hash:
        raise ConfigError(
            f"verdicts {str(path)!r}: config_hash = {data.get('config_hash')!r}, expected "
            f"{tuning.config_hash!r} (the tuning changed); rerun `fcc-pin verdicts`"
        )
    return VerdictData.from_json(data)
