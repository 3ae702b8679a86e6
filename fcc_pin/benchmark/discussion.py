"""What the leaderboard says, as sentences (computed here; the writers only render them).

Besides the ranking, two checks the benchmark owes (issue 21):

- :func:`hold_study`: FCC on the hold task of the paper's arm without friction, ideal
  sensing (DESIGN §10: quintic (0, 0) → (1, 0.5) rad in 2 s, then hold, 12 s), over a
  range of η and with bounded adaptation (σ-modification ``leakage``, projection
  ``theta_max``), to say below which η the chattering disappears and what the variants
  cost.
- whether the oracle is first, or within the seed spread of the first, on every
  ideal-sensing row (:func:`oracle_check`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fcc_pin.benchmark.rank import Cell, standings_by_sensing
from fcc_pin.benchmark.suite import BenchmarkResult
from fcc_pin.benchmark.tasks import task_changes
from fcc_pin.config import RunConfig
from fcc_pin.model.robot import load_robot
from fcc_pin.runs import Session

__all__ = [
    "HOLD_ETAS",
    "MISS_CAUSES",
    "HoldPoint",
    "discussion",
    "free_below",
    "hold_sentences",
    "hold_study",
    "miss_causes",
    "oracle_check",
    "sensing_sentences",
]

HOLD_ETAS: tuple[float, ...] = (2000.0, 1000.0, 500.0, 300.0, 250.0, 200.0, 100.0, 50.0,
                                 20.0, 10.0)  # fmt: skip
HOLD_VARIANTS: tuple[tuple[str, dict[str, float]], ...] = (
    ("leakage 1/s", {"controller__leakage": 1.0}),
    ("leakage 100/s", {"controller__leakage": 100.0}),
    ("theta_max 0.5", {"controller__theta_max": 0.5}),
    ("theta_max 5", {"controller__theta_max": 5.0}),
)
TDC_FACTOR = 2.0
"""A hold within this factor of TDC's mean|Δu| counts as TDC-like."""
CHATTER_FREE = 1.0
"""mean|Δu| (N·m per sample) below which a hold counts as free of chattering: 1/63 of
FCC's at η = 2000 (63 N·m), 65 × TDC's (0.015 N·m) on the paper's arm."""


def free_below(points: Sequence[HoldPoint], bound: float) -> float | None:
    """The largest η at and below which FCC's hold stays under ``bound``.

    Returns:
        The largest studied η such that at it and at every smaller η studied
        max_j mean|Δu_j| < ``bound`` (N·m per sample); ``None`` if not even the smallest.
    """
    best = None
    for p in sorted(points, key=lambda p: p.eta):
        if not max(p.mean_du) < bound:
            break
        best = p.eta
    return best


@dataclass(frozen=True)
class HoldPoint:
    """FCC on the hold task at one setting: mean|Δu|, max|u| and RMS over the hold."""

    label: str
    eta: float
    mean_du: tuple[float, ...]
    max_u: tuple[float, ...]
    rms: float


def hold_study(session: Session | None = None) -> list[HoldPoint]:
    """Run FCC (and TDC) on the paper arm's hold task, no friction, ideal sensing."""
    robot = load_robot("paper-2dof")
    base = RunConfig().with_(**task_changes("hold", "paper-2dof", robot), sensing__preset="ideal")
    keyed: dict[str, tuple[float, RunConfig]] = {
        "tdc": (math.nan, base.with_(controller__name="tdc")),
    }
    for eta in HOLD_ETAS:
        keyed[f"eta {eta:g}"] = (eta, base.with_(controller__name="fcc", controller__eta=eta))
    for label, changes in HOLD_VARIANTS:
        keyed[f"eta 2000, {label}"] = (2000.0, base.with_(controller__name="fcc", **changes))
    own = session or Session(1)
    outcomes = own.run([c for _, c in keyed.values()])
    points = []
    for (label, (eta, _)), o in zip(keyed.items(), outcomes, strict=True):
        if o.metrics is None:
            points.append(HoldPoint(label, eta, (math.nan,), (math.nan,), math.nan))
            continue
        m = o.metrics
        points.append(HoldPoint(label, eta, tuple(m.mean_du), tuple(m.max_u),
                                float(sum(m.RMS) / len(m.RMS))))  # fmt: skip
    return points


def oracle_check(cells: Sequence[Cell], oracle: str = "ctc-oracle") -> tuple[int, int, list[str]]:
    """(rows where the oracle is first or within the first's seed spread, ideal rows, misses)."""
    rows: dict[tuple[str, str, str, str], list[Cell]] = {}
    for c in cells:
        if c.sensing == "ideal":
            rows.setdefault(c.row, []).append(c)
    good, misses = 0, []
    for row, members in rows.items():
        mine = next((c for c in members if c.controller == oracle), None)
        if mine is None:
            continue
        finished = [c for c in members if math.isfinite(c.nerr)]
        if not finished or not math.isfinite(mine.nerr):
            misses.append(f"{'/'.join(row)} (oracle failed)")
            continue
        best = min(finished, key=lambda c: c.nerr)
        if mine.nerr <= best.nerr + best.spread + mine.spread:
            good += 1
        else:
            misses.append(f"{'/'.join(row)}: {best.controller} {best.nerr:.3g} < oracle "
                          f"{mine.nerr:.3g}")  # fmt: skip
    total = sum(1 for m in rows.values() if any(c.controller == oracle for c in m))
    return good, total, misses


def discussion(result: BenchmarkResult, hold: Sequence[HoldPoint] = ()) -> list[str]:
    """The discussion's sentences."""
    out = []
    st = result.standings
    if st:
        top = st[0]
        out.append(f"Best mean rank: {top.controller} ({top.mean_rank:.2f} over {top.rows} "
                   f"rows, first in {top.firsts}).")  # fmt: skip
    model_free = [s for s in st if s.controller not in ("ctc", "ctc-oracle")]
    if model_free:
        s = model_free[0]
        versus = ("" if s.controller == "tdc" or s.win_rate != s.win_rate  # TDC itself, NaN
                  else f"beats TDC in {100 * s.win_rate:.0f}% of rows, ")  # fmt: skip
        out.append(f"Best model-free controller: {s.controller} (mean rank {s.mean_rank:.2f}, "
                   f"{versus}normalised error {s.nerr:.3g}).")  # fmt: skip
    out += sensing_sentences(result)
    good, total, misses = oracle_check(result.cells)
    counts: list[dict[str, int]] = [{}, {}, {}]  # by arm, task, friction law
    for miss in misses:
        for k, label in enumerate(miss.split(" ")[0].rstrip(":").split("/")[:3]):
            counts[k][label] = counts[k].get(label, 0) + 1
    if total:
        tail = (": " + "; ".join(misses[:6]) + (" …" if len(misses) > 6 else "")) if misses else "."
        out.append(
            f"The oracle is first or within the seed spread of the first in {good} of "
            f"{total} ideal-sensing rows{tail}"
        )
        if misses:
            out.append("The oracle's misses " + "; ".join(
                f"by {what}: " + ", ".join(f"{k} {n}" for k, n in sorted(
                    c.items(), key=lambda kv: (-kv[1], kv[0])))
                for what, c in zip(("arm", "task", "friction law"), counts, strict=True))
                + ".")  # fmt: skip
            out += miss_causes(misses)
    real = [c for c in result.cells if c.controller == "ctc-oracle"]
    ideal = {c.row[:3]: c.nerr for c in real if c.sensing == "ideal"}
    ratios = [
        c.nerr / ideal[c.row[:3]] for c in real
        if c.sensing == "realistic" and ideal.get(c.row[:3], 0) > 0 and math.isfinite(c.nerr)
    ]  # fmt: skip
    if ratios:
        out.append(f"Realistic sensing multiplies even the oracle's error by "
                   f"{math.exp(sum(map(math.log, ratios)) / len(ratios)):.3g} (geometric mean "
                   f"over {len(ratios)} rows).")  # fmt: skip
    failures = [s for s in st if s.failures]
    if failures:
        out.append("Failed runs (diverged or error, kept as results): " + ", ".join(
            f"{s.controller} {s.failures}" for s in failures) + ".")  # fmt: skip
    if hold:
        out += hold_sentences(hold)
    return out


MISS_CAUSES: dict[str, str] = {
    "hold": "at rest a PD around the exact model stops within a band set by its gains and "
            "the faded Coulomb term (v_reg), while a TDE law's one-sample estimate of the "
            "rest torque acts like an integral and drives the error further down",
    "set-valued": "the oracle's friction law is single-valued at the sensed state: it cannot "
                  "cancel a Stribeck law's negative slope held over a period, nor LuGre's "
                  "bristle state, which a TDE law estimates from the last sample",
    "none": "without friction the oracle is CTC at its zero-order-hold floor, O(L), which a "
            "tuned high-gain model-free law can undercut",
    "other": "not one of the known causes above: look at the row's runs in results.jsonl",
}
"""Why the oracle loses an ideal-sensing row, by the kind of row (see docs/benchmark.md)."""


def miss_causes(misses: Sequence[str]) -> list[str]:
    """One sentence per kind of oracle miss present: how many, and the known cause."""
    kinds: dict[str, int] = {}
    for miss in misses:
        _arm, task, friction = miss.split(" ")[0].rstrip(":").split("/")[:3]
        kind = ("hold" if task == "hold" else "set-valued" if friction in ("stribeck", "lugre")
                else "none" if friction == "none" else "other")  # fmt: skip
        kinds[kind] = kinds.get(kind, 0) + 1
    names = {"hold": "On holds", "set-valued": "On Stribeck and LuGre motion",
             "none": "On frictionless motion", "other": "Elsewhere"}  # fmt: skip
    return [f"{names[k]} ({kinds[k]} of the misses): {MISS_CAUSES[k]}." for k in MISS_CAUSES
            if k in kinds]  # fmt: skip


def sensing_sentences(result: BenchmarkResult) -> list[str]:
    """The best model-free row and FCC against TDC, per sensing (with two or more)."""
    split = standings_by_sensing(result.cells, result.selection.sensing)
    if len(split) < 2:
        return []
    best = []
    fcc_rates = []
    for sensing, ranked in split.items():
        free = [s for s in ranked if s.controller not in ("ctc", "ctc-oracle")]
        if free:
            best.append(f"{sensing} {free[0].controller} (mean rank {free[0].mean_rank:.2f}, "
                        f"normalised error {free[0].nerr:.3g})")  # fmt: skip
        fcc = next((s for s in ranked if s.controller == "fcc"), None)
        if fcc is not None and fcc.win_rate == fcc.win_rate:
            fcc_rates.append(f"{100 * fcc.win_rate:.0f}% of the {sensing}-sensing rows")
    out = []
    if best:
        out.append("Best model-free controller by sensing: " + "; ".join(best) + ".")
    if len(fcc_rates) == len(split):
        out.append("Tuned FCC beats TDC in " + " and in ".join(fcc_rates) + ".")
    return out


def hold_sentences(hold: Sequence[HoldPoint]) -> list[str]:
    """What the hold study says: FCC's chattering by η, where it stops, the variants."""
    out: list[str] = []
    paper = [p for p in hold if p.label.startswith("eta ") and "," not in p.label]
    tdc = next((p for p in hold if p.label == "tdc"), None)
    if not paper or any(not math.isfinite(x) for p in paper for x in p.mean_du):
        return ["Hold study: a run of FCC failed (see results)."]
    first = paper[0]
    out.append(
        f"Hold task (paper arm, quintic move by (1, 0.5) rad then hold, no friction, ideal "
        f"sensing): FCC at η = {first.eta:g} chatters, mean|Δu| "
        f"{' / '.join(f'{x:.3g}' for x in first.mean_du)} N·m per sample and max|u| "
        f"{' / '.join(f'{x:.3g}' for x in first.max_u)} N·m on the hold (TDC: "
        + (f"{' / '.join(f'{x:.2g}' for x in tdc.mean_du)} N·m per sample)" if tdc else "—)")
        + "; by η (largest joint): "
        + ", ".join(f"{p.eta:g} → {max(p.mean_du):.3g}" for p in paper) + "."
    )  # fmt: skip
    eta = free_below(paper, CHATTER_FREE)
    if eta is not None:
        above = min((p.eta for p in paper if p.eta > eta), default=None)
        out.append(f"The chattering (mean|Δu| ≥ {CHATTER_FREE:g} N·m per sample) disappears "
                   f"below η ≈ {above:g}: measured free at η ≤ {eta:g}, not at {above:g}."
                   if above else f"No chattering at any η studied (≤ {eta:g}).")  # fmt: skip
    if tdc is not None:
        bound = TDC_FACTOR * max(tdc.mean_du)
        near = free_below(paper, bound)
        out.append(f"Within {TDC_FACTOR:g} × TDC's mean|Δu| ("
                   f"{bound:.2g} N·m per sample) only at η ≤ {near:g}; the hold RMS falls "
                   f"with η too ({first.rms:.2g} rad at η = {first.eta:g}, {tdc.rms:.2g} "
                   f"for TDC): on a hold the adaptation only adds error."
                   if near is not None else f"At no η studied within {TDC_FACTOR:g} × "
                   f"TDC's mean|Δu| ({bound:.2g} N·m per sample).")  # fmt: skip
    for p in hold:
        if "," in p.label:
            out.append(f"FCC {p.label}: mean|Δu| {max(p.mean_du):.3g} N·m per sample, max|u| "
                       f"{max(p.max_u):.3g} N·m, hold RMS {p.rms:.3g} rad.")  # fmt: skip
    return out
