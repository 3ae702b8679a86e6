"""The paper's claims about its Section 4, each checked against what we measured.

:func:`claims_table` assembles one small check per claim (or group of claims, e.g. one per
joint). Every check returns the rows it can state: a claim whose data was not run is
either stated as not testable (``holds`` is ``None``) or left out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.reproduce import PAPER, Reproduction
from fcc_pin.loop.result import Result
from fcc_pin.report.comparison import PAPER_TRIO, fcc_gains, orderings
from fcc_pin.report.format import label_list, mean, num, pct, yes_no
from fcc_pin.report.labels import controller_label, controller_order

__all__ = ["CLOSE_PP", "FRICTION_SCENARIOS", "SMOOTH_LIMIT", "claims_table"]

FRICTION_SCENARIOS: tuple[str, ...] = ("normal", "significant")
"""The scenarios with friction."""

SMOOTH_LIMIT = 2.0
"""A control input counts as "smooth like TDC's" when mean|Δu| ≤ this × TDC's."""

CLOSE_PP = 5.0
"""Our improvement is "close to the paper's" within this many percentage points."""

Claim = dict[str, Any]
"""A row: ``claim``, ``where`` (paper section), ``measured`` (text) and ``holds``."""

_ByScenario = Mapping[str, Mapping[str, Metrics]]


def claims_table(reproduction: Reproduction) -> list[Claim]:
    """The paper's claims about Section 4, each with what we measured and a verdict.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.

    Returns:
        Rows with ``claim``, ``where`` (paper section), ``measured`` (text computed
        from the metrics) and ``holds`` (``True``/``False``, ``None`` when not testable).
    """
    metrics = reproduction.metrics
    gains = fcc_gains(reproduction)
    return [
        *_no_friction_claim(metrics),
        *_fcc_best_claims(metrics),
        *_tuned_fcc_claim(metrics),
        *_ordering_claim(metrics),
        *_tdc_worst_claim(metrics),
        *_growth_claims(gains),
        *_percentages_claim(gains),
        *_smooth_input_claim(metrics),
        *_boxplot_claims(reproduction.results.get("significant", {})),
    ]


def _row(claim: str, where: str, measured: str, holds: bool | None) -> Claim:
    """One row of the claims table."""
    return {"claim": claim, "where": where, "measured": measured, "holds": holds}


def _no_friction_claim(metrics: _ByScenario) -> list[Claim]:
    """Section 4.1: without friction FCC's errors are smaller than TDC's (every index, joint)."""
    claim = "Without friction FCC's tracking errors are smaller than TDC's"
    by = metrics.get("none", {})
    if "fcc" not in by or "tdc" not in by:
        return [_row(claim, "4.1", "scenario `none` with TDC and FCC not run", None)]
    smaller = {
        f: all(a < b for a, b in zip(getattr(by["fcc"], f), getattr(by["tdc"], f), strict=True))
        for f in ("MAV", "RMS", "Var")
    }
    measured = "smaller on every joint in " + ", ".join(
        f"{f}: {yes_no(v)}" for f, v in smaller.items()
    )
    return [_row(claim, "4.1", measured, all(smaller.values()))]


def _best_in_all(by: Mapping[str, Metrics], names: Sequence[str], who: str) -> bool | None:
    """Whether ``who`` has the smallest MAV, RMS and Var on every joint among ``names``."""
    names = [n for n in names if n in by]
    if who not in names or len(names) < 2:
        return None
    for field in ("MAV", "RMS", "Var"):
        values = np.array([getattr(by[n], field) for n in names], dtype=float)
        mine = values[names.index(who)]
        if np.any(mine > values.min(axis=0)):
            return False
    return True


def _fcc_best_claims(metrics: _ByScenario) -> list[Claim]:
    """Sections 4.2-4.3: under friction FCC is best, among the paper's and among all run."""
    rows = []
    for label, pool in (("the paper's controllers run", PAPER_TRIO), ("all controllers run", None)):
        verdicts, parts = [], []
        for s in FRICTION_SCENARIOS:
            if s not in metrics:
                continue
            names = list(metrics[s]) if pool is None else [n for n in pool if n in metrics[s]]
            v = _best_in_all(metrics[s], names, "fcc")
            verdicts.append(v)
            parts.append(f"`{s}` ({label_list(controller_order(names))}): {yes_no(v)}")
        holds = None if not verdicts or None in verdicts else all(verdicts)
        rows.append(
            _row(
                f"Under friction FCC is best in MAV, RMS and Var on every joint ({label})",
                "4.2, 4.3",
                "; ".join(parts) or "no friction scenario run",
                holds,
            )
        )
    return rows


def _tuned_fcc_claim(metrics: _ByScenario) -> list[Claim]:
    """FCC tuned with the baselines' protocol: lowest mean RMS and Var under friction."""
    parts, verdicts = [], []
    for s in FRICTION_SCENARIOS:
        by = metrics.get(s, {})
        if "fcc-tuned" not in by:
            continue
        for field in ("RMS", "Var"):
            best = orderings(by, field)[0]
            verdicts.append(best == "fcc-tuned")
            parts.append(f"`{s}` lowest mean {field}: {controller_label(best)}")
    if not verdicts:
        return []
    claim = (
        "Under friction FCC, tuned with the same protocol as the baselines, has the lowest "
        "mean RMS and Var of all controllers run"
    )
    return [_row(claim, "4.2, 4.3", "; ".join(parts), all(verdicts))]


def _ordering_claim(metrics: _ByScenario) -> list[Claim]:
    """Sections 4.2-4.3: under friction FCC < NTSM < TDC by mean RMS and by mean Var."""
    parts, verdicts = [], []
    for s in FRICTION_SCENARIOS:
        by = metrics.get(s, {})
        if not all(n in by for n in PAPER_TRIO):
            continue
        for field in ("RMS", "Var"):
            order = [n for n in orderings(by, field) if n in PAPER_TRIO]
            verdicts.append(order == ["fcc", "ntsm", "tdc"])
            parts.append(f"`{s}` by {field}: {' < '.join(controller_label(n) for n in order)}")
    return [
        _row(
            "Under friction the ordering is FCC < NTSM < TDC (smaller error first)",
            "4.2, 4.3",
            "; ".join(parts) if parts else "NTSM, TDC and FCC not all run under friction",
            all(verdicts) if verdicts else None,
        )
    ]


def _tdc_worst_claim(metrics: _ByScenario) -> list[Claim]:
    """Section 4.3: under significant friction TDC is the worst of the paper's controllers."""
    claim = "Under significant friction TDC is the worst of the paper's controllers"
    by = metrics.get("significant", {})
    trio = [n for n in PAPER_TRIO if n in by]
    if "tdc" not in trio or len(trio) < 2:
        return [_row(claim, "4.3", "not enough of the paper's controllers run", None)]
    worst = {
        f: max(trio, key=lambda n, f=f: mean(getattr(by[n], f))) for f in ("MAV", "RMS", "Var")
    }
    measured = (
        "worst by mean "
        + ", ".join(f"{f}: {controller_label(w)}" for f, w in worst.items())
        + f" (among {label_list(trio)})"
    )
    return [_row(claim, "4.3", measured, all(w == "tdc" for w in worst.values()))]


def _growth_claims(gains: Mapping[str, list[float]]) -> list[Claim]:
    """Sections 4.3 and 5: FCC's improvement over TDC grows with friction, one row per joint."""
    order = [s for s in ("none", "normal", "significant") if s in gains]
    n = len(next(iter(gains.values()))) if gains else 0
    rows = []
    for j in range(n):
        seq = [gains[s][j] for s in order]
        ok = len(seq) >= 2 and all(b > a for a, b in zip(seq, seq[1:], strict=False))
        measured = (
            " < ".join(f"{pct(x)} (`{s}`)" for x, s in zip(seq, order, strict=True))
            if ok
            else ", ".join(f"`{s}`: {pct(x)}" for x, s in zip(seq, order, strict=True))
        )
        rows.append(
            _row(
                f"FCC's improvement over TDC grows with friction, joint {j + 1}",
                "4.3, 5",
                measured,
                ok if len(seq) >= 2 else None,
            )
        )
    return rows


def _percentages_claim(gains: Mapping[str, list[float]]) -> list[Claim]:
    """Sections 4.1-4.3: our improvement percentages within ±:data:`CLOSE_PP` of the paper's."""
    close, total, diffs = 0, 0, []
    for s, ref in PAPER["improvement_var_pct"].items():
        for j, p in enumerate(ref):
            if s in gains and p is not None:
                total += 1
                d = gains[s][j] - p
                diffs.append(d)
                close += abs(d) <= CLOSE_PP
    if not total:
        return []
    return [
        _row(
            f"The improvement percentages (ours within ±{CLOSE_PP:g} percentage points)",
            "4.1–4.3",
            f"{close}/{total} within; ours − paper from {min(diffs):+.2f} to {max(diffs):+.2f} pp",
            close == total,
        )
    ]


def _smooth_input_claim(metrics: _ByScenario) -> list[Claim]:
    """Sections 4.1-4.2: FCC's control input is smooth (no jitter) compared with TDC's."""
    parts, ratios = [], []
    for s, by in metrics.items():
        if "fcc" in by and "tdc" in by:
            r = max(
                a / b for a, b in zip(by["fcc"].mean_du, by["tdc"].mean_du, strict=True) if b > 0
            )
            ratios.append(r)
            parts.append(f"`{s}`: {r:.2f}×")
    return [
        _row(
            f"FCC's control input is smooth (mean|Δu| within {SMOOTH_LIMIT:g}× TDC's)",
            "4.1, 4.2",
            "worst joint's mean|Δu| relative to TDC: " + ", ".join(parts) if parts else "n/a",
            all(r <= SMOOTH_LIMIT for r in ratios) if ratios else None,
        )
    ]


def _box_stats(error: np.ndarray) -> dict[str, float]:
    """Box-plot statistics of ``error`` (rad): quartiles, mean, whisker range, outliers.

    The whiskers reach the most extreme samples within 1.5·IQR of the box (as in Fig. 14);
    ``outliers`` counts the samples beyond them.
    """
    q1, med, q3 = np.percentile(error, [25, 50, 75])
    iqr = q3 - q1
    lo, hi = q1 - 1.5 * iqr, q3 + 1.5 * iqr
    inside = error[(error >= lo) & (error <= hi)]
    return {
        "q1": float(q1),
        "median": float(med),
        "q3": float(q3),
        "iqr": float(iqr),
        "mean": float(np.mean(error)),
        "whisker_range": float(inside.max() - inside.min()) if inside.size else 0.0,
        "outliers": int(error.size - inside.size),
    }


def _boxplot_claims(results: Mapping[str, Result]) -> list[Claim]:
    """Section 4.4, Fig. 14 (significant friction, all samples): tightest, widest, outliers."""
    trio = [n for n in PAPER_TRIO if n in results]
    if "fcc" not in trio or len(trio) < 2:
        return []
    stats = {
        n: [_box_stats(results[n].error[:, j]) for j in range(results[n].n_joints)] for n in trio
    }
    iqr = {n: mean([b["iqr"] for b in stats[n]]) for n in trio}
    spread = {n: mean([b["whisker_range"] for b in stats[n]]) for n in trio}
    smallest = min(trio, key=iqr.get) == "fcc" and min(trio, key=spread.get) == "fcc"
    rows = [
        _row(
            "Fig. 14: FCC's error distribution is the tightest (smallest box and whiskers)",
            "4.4",
            "mean IQR over joints: "
            + ", ".join(f"{controller_label(n)} {num(iqr[n])} rad" for n in trio),
            smallest,
        )
    ]
    if "tdc" in trio:
        rows.append(
            _row(
                "Fig. 14: TDC's error distribution is the widest",
                "4.4",
                "mean whisker range over joints: "
                + ", ".join(f"{controller_label(n)} {num(spread[n])} rad" for n in trio),
                max(trio, key=spread.get) == "tdc",
            )
        )
    outliers = [b["outliers"] for b in stats["fcc"]]
    rows.append(
        _row(
            "Fig. 14: FCC's errors have no outliers (beyond 1.5·IQR)",
            "4.4",
            f"FCC outliers per joint: {', '.join(str(o) for o in outliers)} of "
            f"{results['fcc'].t.shape[0]} samples",
            all(o == 0 for o in outliers),
        )
    )
    return rows
