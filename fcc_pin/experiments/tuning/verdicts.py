"""Three verdicts per controller-comparison claim (issue 19).

The conditions: paper's parameters / equal tuning under ideal sensing / equal tuning
under realistic sensing.

Claims are numbered as in the report's claims table (``fcc_pin.report.claims``) at the
time of writing; the predicates are the report's readings, restated on the reduced
runs of :mod:`~fcc_pin.experiments.tuning.evaluation`:

- 7 (§4.2) ``normal``: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every
  joint;
- 8 (§4.3) ``significant``: the same;
- 9 (§4.2) ``normal``: FCC tracks better than NTSM (MAV, RMS and Var on every joint);
- 13 (§4.3) ``significant``: FCC has the best transient of the three — smallest
  first-cycle peak |e| from rest and shortest settling into |e| ≤ 0.01 rad from rest
  and from an offset, every joint;
- 22 (§4.4, Fig. 14) ``significant``: FCC's box is the lowest and its whiskers the
  shortest (means over joints of the IQR and of the whisker range, over the last three
  reference cycles, the window of the paper's indices; whiskers at 1.5·IQR, our rule).

A verdict is ``None`` (not testable) when a run it needs has no metrics (diverged).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.errors import ConfigError
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning.cache import DEFAULT_PATH
from fcc_pin.experiments.tuning.delay import DelayStability, delay_stability
from fcc_pin.experiments.tuning.evaluation import (
    CONDITION_LABELS,
    CONDITIONS,
    TRIO,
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
from fcc_pin.runs.metrics import Metrics

__all__ = [
    "CLAIMS",
    "INDICES",
    "ClaimVerdicts",
    "Verdict",
    "VerdictData",
    "best_in_all",
    "VERDICTS_PATH",
    "format_verdicts",
    "judge_claims",
    "load_verdicts",
    "run_verdicts",
    "save_verdicts",
]

INDICES: tuple[str, ...] = ("MAV", "RMS", "Var")


@dataclass(frozen=True)
class Verdict:
    """One claim judged under one condition.

    Attributes:
        condition: A key of :data:`~fcc_pin.experiments.tuning.evaluation.CONDITIONS`.
        holds: ``True``/``False``, or ``None`` when not testable.
        measured: The numbers behind it, as text.
        numbers: The same numbers, as data.
    """

    condition: str
    holds: bool | None
    measured: str
    numbers: dict[str, Any]


@dataclass(frozen=True)
class ClaimVerdicts:
    """A claim's three verdicts.

    Attributes:
        number: The claim's row in the report's claims table.
        claim: The claim in our words.
        where: The paper's section.
        verdicts: One :class:`Verdict` per condition, in condition order.
    """

    number: int
    claim: str
    where: str
    verdicts: tuple[Verdict, ...]

    def holds(self, condition: str) -> bool | None:
        """The verdict under ``condition``."""
        return next(v.holds for v in self.verdicts if v.condition == condition)

    def change(self) -> str:
        """Which verdict changes: ``"none"``, ``"tuning"``, ``"sensing"`` or both."""
        have = {v.condition for v in self.verdicts}
        parts = []
        if {"paper", "tuned-ideal"} <= have and self.holds("paper") != self.holds("tuned-ideal"):
            parts.append("tuning")
        if {"tuned-ideal", "tuned-realistic"} <= have and (
            self.holds("tuned-ideal") != self.holds("tuned-realistic")
        ):
            parts.append("sensing")
        return " and ".join(parts) or "none"


def best_in_all(by: Mapping[str, Metrics], names: Sequence[str], who: str) -> bool | None:
    """Whether ``who`` has the smallest MAV, RMS and Var on every joint among ``names``.

    ``None`` when ``who`` or a second controller has no metrics.
    """
    names = [n for n in names if n in by]
    if who not in names or len(names) < 2:
        return None
    for index in INDICES:
        values = np.array([getattr(by[n], index) for n in names], dtype=float)
        if np.any(values[names.index(who)] > values.min(axis=0)):
            return False
    return True


def _fmt(values: Sequence[float]) -> str:
    return ", ".join(f"{x:.3g}" for x in values)


def _best_of_trio(runs: ConditionRuns, scenario: str) -> Verdict:
    by = runs.metrics(scenario)
    numbers = {n: {i: list(getattr(by[n], i)) for i in INDICES} for n in TRIO if n in by}
    holds = best_in_all(by, TRIO, "fcc") if all(n in by for n in TRIO) else None
    measured = "; ".join(
        f"{n.upper()} RMS {_fmt(numbers[n]['RMS'])}, Var {_fmt(numbers[n]['Var'])}"
        for n in numbers
    )
    return Verdict(runs.condition, holds, measured or "no runs", numbers)


def _claim_7(runs: ConditionRuns) -> Verdict:
    return _best_of_trio(runs, "normal")


def _claim_8(runs: ConditionRuns) -> Verdict:
    return _best_of_trio(runs, "significant")


def _claim_9(runs: ConditionRuns) -> Verdict:
    by = runs.metrics("normal")
    if "fcc" not in by or "ntsm" not in by:
        return Verdict(runs.condition, None, "FCC or NTSM has no metrics", {})
    ratios = {i: [a / b if b > 0 else math.inf for a, b in
                  zip(getattr(by["fcc"], i), getattr(by["ntsm"], i), strict=True)]
              for i in INDICES}  # fmt: skip
    holds = all(r < 1 for rs in ratios.values() for r in rs)
    measured = "FCC/NTSM " + "; ".join(f"{i} {_fmt(r)}" for i, r in ratios.items())
    return Verdict(runs.condition, holds, measured, {"fcc_over_ntsm": ratios})


def _claim_13(runs: ConditionRuns) -> Verdict:
    got = {(st, n): runs.get(st, "significant", n) for st in ("rest", "offset") for n in TRIO}
    if any(e is None or e.transient is None for e in got.values()):
        return Verdict(runs.condition, None, "a transient run has no result", {})
    peak = {n: got[("rest", n)].transient.peak_first_cycle.tolist() for n in TRIO}  # type: ignore[union-attr]
    settle = {st: {n: got[(st, n)].transient.settling_time.tolist() for n in TRIO}  # type: ignore[union-attr]
              for st in ("rest", "offset")}  # fmt: skip
    ok = all(np.all(np.array(peak["fcc"]) <= np.array(peak[n])) for n in TRIO)
    for st in settle:
        ok &= all(np.all(np.array(settle[st]["fcc"]) <= np.array(settle[st][n])) for n in TRIO)
    measured = "rest peak " + "; ".join(f"{n.upper()} {_fmt(peak[n])}" for n in TRIO) + " rad"
    for st, by in settle.items():
        measured += f" · {st} settling " + "; ".join(f"{n.upper()} {_fmt(by[n])}" for n in TRIO)
    numbers = {"peak_first_cycle_rest": peak, "settling_time": settle}
    return Verdict(runs.condition, bool(ok), measured + " s", numbers)


def _claim_22(runs: ConditionRuns) -> Verdict:
    got = {n: runs.get("reference", "significant", n) for n in TRIO}
    if any(e is None or not e.box for e in got.values()):
        return Verdict(runs.condition, None, "a significant-friction run has no result", {})
    iqr = {n: float(np.mean([b["iqr"] for b in got[n].box])) for n in TRIO}  # type: ignore[union-attr]
    spread = {n: float(np.mean([b["whisker_range"] for b in got[n].box])) for n in TRIO}  # type: ignore[union-attr]
    holds = min(iqr, key=iqr.get) == "fcc" and min(spread, key=spread.get) == "fcc"  # type: ignore[arg-type]
    measured = (
        "mean IQR " + ", ".join(f"{n.upper()} {v:.3g}" for n, v in iqr.items())
        + " rad; mean whisker range "
        + ", ".join(f"{n.upper()} {v:.3g}" for n, v in spread.items()) + " rad"
    )  # fmt: skip
    numbers = {"mean_iqr": iqr, "mean_whisker_range": spread}
    return Verdict(runs.condition, holds, measured, numbers)


Predicate = Callable[[ConditionRuns], Verdict]

CLAIMS: dict[int, tuple[str, str, Predicate]] = {
    7: ("`normal`: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every joint",
        "4.2", _claim_7),
    8: ("`significant`: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every joint",
        "4.3", _claim_8),
    9: ("`normal`: FCC tracks better than NTSM (MAV, RMS and Var on every joint)", "4.2",
        _claim_9),
    13: ("`significant`: FCC has the best transient of the three (first-cycle peak from rest, "
         "settling into 0.01 rad from rest and offset)", "4.3", _claim_13),
    22: ("Fig. 14: FCC's box is the lowest and its whiskers the shortest (mean over joints)",
         "4.4", _claim_22),
}  # fmt: skip
"""Claim number → (claim, section, predicate)."""


def judge_claims(runs: Mapping[str, ConditionRuns]) -> list[ClaimVerdicts]:
    """Every claim of :data:`CLAIMS` judged under every condition in ``runs``."""
    order = [c for c in CONDITIONS if c in runs]
    return [
        ClaimVerdicts(number, claim, where, tuple(predicate(runs[c]) for c in order))
        for number, (claim, where, predicate) in CLAIMS.items()
    ]


@dataclass
class VerdictData:
    """The verdicts and what they rest on.

    Attributes:
        claims: One :class:`ClaimVerdicts` per claim.
        runs: Condition → its reduced runs (parameters included).
        config_hash: The tuning result's configuration hash (``""`` without one).
        tuning_notes: ``tuning_notes[condition][controller]``: feasibility, candidates,
            tuning score and chattering ratio of the chosen parameters.
        stored_runs: :meth:`run_table` as read back from JSON.
        protocol: The tuning protocol's rules as data (version, budget, cases, bounds,
            mean|Δu*| per case).
        delay: The delayed TDE loop at the paper's M̄ (:mod:`.delay`); ``None`` if absent.
    """

    claims: list[ClaimVerdicts]
    runs: dict[str, ConditionRuns]
    config_hash: str = ""
    tuning_notes: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    stored_runs: list[dict[str, Any]] = field(default_factory=list)
    protocol: dict[str, Any] = field(default_factory=dict)
    delay: DelayStability | None = None

    def run_table(self) -> list[dict[str, Any]]:
        """One row per evaluation run (empty for verdicts read from JSON).

        Each row: condition, start, scenario, controller, status, RMS (rad) and
        mean|Δu| (N·m/sample) per joint, clipped samples over the whole run.
        """
        rows = []
        for condition, runs in self.runs.items():
            for (start, scenario, name), e in runs.runs.items():
                m = e.outcome.metrics
                rows.append({
                    "condition": condition, "start": start, "scenario": scenario,
                    "controller": name, "status": e.outcome.status,
                    "RMS": None if m is None else list(m.RMS),
                    "mean_du": None if m is None else list(m.mean_du),
                    "clipped": int(sum(e.outcome.saturation)),
                })  # fmt: skip
        return rows

    def to_json(self) -> dict[str, Any]:
        """Plain dict: every claim's verdicts with their numbers, and the parameters."""
        return {
            "config_hash": self.config_hash,
            "conditions": {c: CONDITION_LABELS[c] for c in self.runs},
            "parameters": {c: r.params for c, r in self.runs.items()},
            "tuning_notes": self.tuning_notes,
            "protocol": self.protocol,
            "delay": None if self.delay is None else self.delay.to_json(),
            "runs": self.run_table() or self.stored_runs,
            "claims": [
                {"number": c.number, "claim": c.claim, "where": c.where, "change": c.change(),
                 "verdicts": [{"condition": v.condition, "holds": v.holds,
                               "measured": v.measured, "numbers": v.numbers}
                              for v in c.verdicts]}
                for c in self.claims
            ],
        }  # fmt: skip

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> VerdictData:
        """Rebuild from :meth:`to_json` (the runs keep only their parameters)."""
        claims = [
            ClaimVerdicts(c["number"], c["claim"], c["where"], tuple(
                Verdict(v["condition"], v["holds"], v["measured"], v["numbers"])
                for v in c["verdicts"]))
            for c in data["claims"]
        ]  # fmt: skip
        runs = {c: ConditionRuns(c, {n: dict(p) for n, p in params.items()})
                for c, params in data["parameters"].items()}  # fmt: skip
        delay = data.get("delay")
        out = cls(claims, runs, str(data.get("config_hash", "")),
                  dict(data.get("tuning_notes", {})), list(data.get("runs", [])),
                  dict(data.get("protocol", {})),
                  None if delay is None else DelayStability.from_json(delay))  # fmt: skip
        return out

    def summary(self) -> list[str]:
        """One sentence per claim whose verdict changes with tuning or sensing."""
        return [f"Claim {c.number} changes with {c.change()}." for c in self.claims
                if c.change() != "none"]  # fmt: skip


def run_verdicts(
    tuning: TuningResult,
    *,
    session: Session | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> VerdictData:
    """Run the paper's cases under the three conditions and judge every claim.

    Args:
        tuning: The tuned parameters (e.g. :func:`~fcc_pin.experiments.tuning.load_tuning`).
        session: A run-layer session (``None``: run here, in this process).
        progress: ``progress(done, total)`` in runs.
    """
    runs = run_conditions(tuning, session=session, progress=progress)
    notes = {
        f"tuned-{sensing}": {
            name: {"feasible": t.feasible,
                   "feasible_candidates": sum(c.feasible for c in t.candidates),
                   "candidates": len(t.candidates), "tuning_score": t.chosen.score,
                   "tuning_du_ratio": t.chosen.du_ratio, "why": t.chosen.why}
            for name, t in by.items()
        }
        for sensing, by in tuning.tuned.items()
    }  # fmt: skip
    notes["paper"] = {name: {"params": controller_defaults(name)} for name in runs["paper"].params
                      if name in SEARCH_SPACES}  # fmt: skip
    p = tuning.protocol
    period = float(default_base_config().sim.period)
    protocol = {
        "version": PROTOCOL_VERSION, "budget": p.budget, "seed": p.seed,
        "chatter_factor": p.chatter_factor, "clip_fraction": CLIP_FRACTION,
        "cases": [c.label() for c in p.cases],
        "clip_limits": [clip_limit(c, period) for c in p.cases],
        "ideal_du": tuning.ideal_du, "runs": p.n_runs(), "wall_time_s": tuning.wall_time,
    }  # fmt: skip
    return VerdictData(judge_claims(runs), runs, tuning.config_hash, notes, [], protocol,
                       delay_stability())  # fmt: skip


VERDICTS_PATH = DEFAULT_PATH.with_name("verdicts.json")
"""The verdicts shipped in the package data, next to the tuned parameters."""


def save_verdicts(data: VerdictData, path: str | Path = VERDICTS_PATH) -> Path:
    """Write the verdicts as JSON (directories created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data.to_json(), indent=1, default=float) + "\n", encoding="utf-8")
    return path


def load_verdicts(
    path: str | Path = VERDICTS_PATH, tuning: TuningResult | None = None
) -> VerdictData:
    """Read verdicts written by :func:`save_verdicts`.

    Args:
        path: The file.
        tuning: When given, the verdicts must come from it (same configuration hash).

    Raises:
        ConfigError: For a missing or bad file, or verdicts of another tuning.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"verdicts {str(path)!r}: cannot be read ({exc.strerror}); "
                          "run `fcc-pin verdicts`") from None  # fmt: skip
    except json.JSONDecodeError as exc:
        raise ConfigError(f"verdicts {str(path)!r}: not valid JSON ({exc})") from None
    if tuning is not None and data.get("config_hash") != tuning.config_hash:
        raise ConfigError(
            f"verdicts {str(path)!r}: config_hash = {data.get('config_hash')!r}, expected "
            f"{tuning.config_hash!r} (the tuning changed); rerun `fcc-pin verdicts`"
        )
    return VerdictData.from_json(data)


def format_verdicts(data: VerdictData) -> str:
    """The three-verdict table, the parameters of each condition and the summary."""
    mark = {True: "holds", False: "fails", None: "n/a"}
    lines = ["claim  " + " | ".join(f"{CONDITION_LABELS[c]:<32}" for c in data.runs)]
    for c in data.claims:
        lines.append(f"{c.number:>5}  " + " | ".join(f"{mark[v.holds]:<32}" for v in c.verdicts)
                     + f"  changes with: {c.change()}")  # fmt: skip
        lines += [f"         {v.condition}: {v.measured}" for v in c.verdicts]
    lines.append("parameters (tuned ones: feasible candidates of the budget on the tuning cases):")
    for condition, runs in data.runs.items():
        for name, params in runs.params.items():
            text = " ".join(f"{k}={v:.4g}" for k, v in params.items()) or "defaults"
            note = data.tuning_notes.get(condition, {}).get(name)
            if note:
                text += f"  [{note['feasible_candidates']}/{note['candidates']} feasible"
                text += "]" if note["feasible"] else f"; none: closest, {note['why']}]"
            lines.append(f"  {condition:<16}{name:<6}{text}")
    lines += data.summary() or ["No verdict changes with tuning or sensing."]
    return "\n".join(lines)
