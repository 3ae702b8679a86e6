"""Three verdicts per controller-comparison claim, judged by the claims table's own code.

The evaluation runs of :mod:`fcc_pin.experiments.tuning.verdicts` (the paper's cases
under the paper's parameters, equal tuning with ideal sensing and equal tuning with
realistic sensing) are turned back into what the claim functions of
:mod:`~fcc_pin.experiments.analysis.claims`, ``boxplot_claims`` and ``dynamics_claims``
read — metrics per scenario, the box statistics of the significant-friction runs, the
transients from each start and the TDE error — and every claim that compares
controllers is judged on each condition exactly as section 6.2 judges it. The rows are
numbered as in the claims table by matching the claim's words and quote.

The comparative claims: FCC against TDC without friction; FCC against TDC and against
NTSM under friction; FCC best of the three (normal, significant); TDC worst of the three;
FCC's best transient; FCC's improvement growing with friction; the Fig. 14 comparisons
(TDC widest, NTSM tighter than TDC, FCC's box lowest, FCC smallest and most even on each
joint); FCC's TDE error δ below TDC's; FCC converging faster from each start. The
numbers the paper prints for its own runs (ΔVar %, Remark 4, the averages), the
outliers and the input-smoothness claims are about one controller or one setup and are
judged once, in section 6.2.
"""

from __future__ import annotations

import string
from collections.abc import Sequence

import numpy as np

from fcc_pin.experiments.analysis.boxplot_claims import boxplot_claims_from_stats
from fcc_pin.experiments.analysis.claims import (
    _fcc_beats_ntsm_claim,
    _fcc_best_claims,
    _growth_claims,
    _no_friction_claim,
    _tdc_worst_claim,
    _under_friction_claims,
)
from fcc_pin.experiments.analysis.comparison import fcc_gains
from fcc_pin.experiments.analysis.dynamics_claims import dynamics_claims, transient_claims
from fcc_pin.experiments.analysis.findings import (
    PAPER_TRIO,
    Claim,
    FairVerdict,
    FairVerdicts,
    TdeStatistics,
    claim_sentences,
)
from fcc_pin.experiments.paper import SCENARIOS, default_base_config
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.experiments.transient import Transients
from fcc_pin.experiments.tuning.evaluation import ConditionRuns
from fcc_pin.experiments.tuning.verdicts import VerdictData

__all__ = ["claim_numbers", "condition_claims", "fair_verdicts"]

_BOX_ROWS = (0, 2, 4)
"""Of ``boxplot_claims``' first six rows, the comparisons (the others count outliers)."""


def claim_numbers(claims: Sequence[Claim]) -> dict[tuple[str, str], str]:
    """``(claim, quote)`` → its number in the claims table (``"13"``, ``"7b"``)."""
    out = {}
    for sentence in claim_sentences(tuple(claims)):
        many = len(sentence.parts) > 1
        for i, part in enumerate(sentence.parts):
            label = (
                f"{sentence.number}{string.ascii_lowercase[i]}" if many else str(sentence.number)
            )
            out[(part.claim, part.quote)] = label
    return out


def _tde(runs: ConditionRuns) -> dict[tuple[str, str], TdeStatistics]:
    out = {}
    for (start, scenario, name), e in runs.runs.items():
        if start == "reference" and e.tde:
            t = {k: np.asarray(v, dtype=float) for k, v in e.tde.items()}
            out[(scenario, name)] = TdeStatistics(
                t["rms_delta"], t["max_delta"], t["rms_f"], t["rms_residual"], t["cancelled"],
                t["corr"],
            )  # fmt: skip
    return out


def condition_claims(runs: ConditionRuns) -> list[Claim]:
    """The comparative claims judged on one condition's runs (claims-table wording)."""
    base = default_base_config()
    metrics = {s: runs.metrics(s) for s in SCENARIOS}
    metrics = {s: by for s, by in metrics.items() if by}
    gains = fcc_gains(Reproduction(base, metrics))
    transients = Transients(base)
    for (start, scenario, name), e in runs.runs.items():
        if name in PAPER_TRIO and e.transient is not None:
            transients.metrics[(start, scenario, name)] = e.transient
    box = {n: runs.get("reference", "significant", n) for n in PAPER_TRIO}
    box_rows: list[Claim] = []
    if all(e is not None and e.box for e in box.values()):
        stats = {n: [dict(b) for b in e.box] for n, e in box.items()}  # type: ignore[union-attr]
        rows = boxplot_claims_from_stats(stats, int(stats["fcc"][0].get("samples", 0)))
        box_rows = [rows[i] for i in _BOX_ROWS] + rows[6:]
    best_normal, best_significant = _fcc_best_claims(metrics)
    return [
        *_no_friction_claim(metrics),
        *_under_friction_claims(metrics),
        *_fcc_beats_ntsm_claim(metrics),
        best_normal,
        *_tdc_worst_claim(metrics),
        best_significant,
        *transient_claims(transients if transients.metrics else None),
        *_growth_claims(gains),
        *box_rows,
        *dynamics_claims(_tde(runs), list(metrics), transients if transients.metrics else None),
    ]


def _run_rows(data: VerdictData) -> tuple[tuple, ...]:
    rows = []
    for condition, runs in data.runs.items():
        for (start, scenario, name), e in runs.runs.items():
            if start != "reference":
                continue
            m = e.outcome.metrics
            rows.append((condition, scenario, name,
                         None if m is None else float(np.mean(m.RMS)),
                         () if m is None else tuple(float(x) for x in m.mean_du),
                         int(sum(e.outcome.saturation)), e.outcome.status))  # fmt: skip
    return tuple(rows)


def _parameter_rows(data: VerdictData) -> tuple[tuple, ...]:
    rows = []
    for condition, runs in data.runs.items():
        notes = data.tuning_notes.get(condition, {})
        for name, params in runs.params.items():
            note = dict(notes.get(name, {}))
            shown = dict(params) or dict(note.pop("params", {}))
            rows.append((condition, name, shown, note))
    return tuple(rows)


def fair_verdicts(data: VerdictData, claims: Sequence[Claim]) -> FairVerdicts:
    """The three verdicts of every comparative claim, numbered as in ``claims``.

    Args:
        data: The evaluation runs of the conditions.
        claims: The claims table (its numbering is used; a claim missing from it is
            numbered ``"–"``).
    """
    numbers = claim_numbers(claims)
    conditions = tuple(data.runs)
    judged = {c: {(x.claim, x.quote): x for x in condition_claims(r)}
              for c, r in data.runs.items()}  # fmt: skip
    keys = list(dict.fromkeys(k for by in judged.values() for k in by))
    rows = []
    for key in keys:
        per = [judged[c].get(key) for c in conditions]
        known = next(p for p in per if p is not None)
        rows.append(FairVerdict(
            numbers.get(key, "–"), known.where, known.claim,
            tuple(None if p is None else p.holds for p in per),
            tuple("no result (a run it needs diverged)" if p is None else p.measured
                  for p in per),
        ))  # fmt: skip
    return FairVerdicts(
        conditions, tuple(data.labels[c] for c in conditions), tuple(rows),
        _parameter_rows(data), _run_rows(data), dict(data.protocol),
        None if data.delay is None else data.delay.to_json(), data.config_hash,
    )  # fmt: skip
