"""The paper's claims about its Section 4 and 5, each quoted and checked against our data.

:func:`claims_table` assembles one small check per claim (or group of claims, e.g. one per
joint). Every claim carries the paper's section and its words, what we measured and a
verdict: ``True``/``False``, or ``None`` when the data to test it was not run. Only the
paper's own claims are here; our reproduction criteria are in
:mod:`~fcc_pin.experiments.analysis.criteria`. The claims on the transient, convergence,
TDE error and control inputs are in :mod:`~fcc_pin.experiments.analysis.dynamics_claims`;
those on the box plots of Fig. 14 in :mod:`~fcc_pin.experiments.analysis.boxplot_claims`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from fcc_pin.experiments.analysis.boxplot_claims import boxplot_claims
from fcc_pin.experiments.analysis.comparison import fcc_gains
from fcc_pin.experiments.analysis.dynamics_claims import dynamics_claims, input_claims
from fcc_pin.experiments.analysis.findings import (
    PAPER_TRIO,
    Claim,
    InputSmoothness,
    TdeStatistics,
)
from fcc_pin.experiments.analysis.statistics import input_statistics, tde_statistics
from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.text import controller_label, label_list, mean, num, pct, yes_no

if TYPE_CHECKING:
    from fcc_pin.experiments.transient import Transients

__all__ = ["FRICTION_SCENARIOS", "MAX_ERROR_FACTOR", "best_in_all", "claim_row", "claims_table"]

FRICTION_SCENARIOS: tuple[str, ...] = ("normal", "significant")
"""The scenarios with friction."""

MAX_ERROR_FACTOR = 2.0
"""The paper's "approximately 0.01 rad" holds when ours is within this factor of it."""

_ByScenario = Mapping[str, Mapping[str, Metrics]]


def claim_row(claim: str, where: str, quote: str, measured: str, holds: bool | None) -> Claim:
    """One row of a claims table.

    Args:
        claim: The claim in our words.
        where: The paper's section.
        quote: The paper's words.
        measured: What we measured (text computed from the data).
        holds: The verdict; ``None`` when not testable with the runs made.
    """
    return Claim(claim, where, quote, measured, holds)


def claims_table(
    reproduction: Reproduction,
    transients: Transients | None = None,
    smoothness: Mapping[tuple[str, str], InputSmoothness] | None = None,
    tde: Mapping[tuple[str, str], TdeStatistics] | None = None,
) -> tuple[Claim, ...]:
    """The paper's claims, each with its section, quote, our measurement and a verdict.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
        transients: Optional :class:`~fcc_pin.experiments.transient.Transients`; without
            it the transient and convergence claims are "not testable".
        smoothness: The runs' input smoothness
            (:func:`~fcc_pin.experiments.analysis.statistics.input_statistics`, computed
            when not given).
        tde: The runs' TDE statistics
            (:func:`~fcc_pin.experiments.analysis.statistics.tde_statistics`, computed
            when not given).

    Returns:
        The claims in the paper's order.
    """
    metrics = reproduction.metrics
    gains = fcc_gains(reproduction)
    smoothness = input_statistics(reproduction) if smoothness is None else smoothness
    tde = tde_statistics(reproduction) if tde is None else tde
    return (
        *_no_friction_claim(metrics),
        *_max_error_claim(reproduction),
        *input_claims(smoothness),
        *_fcc_best_claims(metrics),
        *_fcc_beats_ntsm_claim(metrics),
        *_tdc_worst_claim(metrics),
        *_growth_claims(gains),
        *dynamics_claims(tde, list(reproduction.results), transients),
        *boxplot_claims(reproduction.results.get("significant", {})),
    )


def _no_friction_claim(metrics: _ByScenario) -> list[Claim]:
    """§4.1: without friction FCC's errors are smaller than TDC's (every index and joint)."""
    claim = "Without friction FCC's tracking errors are smaller than TDC's"
    quote = (
        "Compared to the TDC algorithm with linear error dynamics, the FCC exhibits smaller "
        "tracking errors."
    )
    by = metrics.get("none", {})
    if "fcc" not in by or "tdc" not in by:
        return [claim_row(claim, "4.1", quote, "scenario `none` with TDC and FCC not run", None)]
    smaller = {
        f: all(a < b for a, b in zip(getattr(by["fcc"], f), getattr(by["tdc"], f), strict=True))
        for f in ("MAV", "RMS", "Var")
    }
    measured = "smaller on every joint in " + ", ".join(
        f"{f}: {yes_no(v)}" for f, v in smaller.items()
    )
    return [claim_row(claim, "4.1", quote, measured, all(smaller.values()))]


def _max_error_claim(reproduction: Reproduction) -> list[Claim]:
    """§4.1: FCC's maximum errors without friction are ≈ 0.01 and 0.005 rad."""
    paper = PAPER["fcc_max_error_rad"]["none"]
    claim = (
        "Without friction FCC's maximum errors are ≈ "
        + " and ".join(f"{p:g}" for p in paper)
        + f" rad (joints 1, 2; ours within a factor {MAX_ERROR_FACTOR:g})"
    )
    quote = (
        "The FCC achieves maximum tracking errors of approximately 0.01 rad and 0.005 rad "
        "for joint 1 and joint 2, respectively."
    )
    result = reproduction.results.get("none", {}).get("fcc")
    if result is None:
        return [claim_row(claim, "4.1", quote, "FCC in `none` not run", None)]
    ours = np.max(np.abs(result.error), axis=0)[: len(paper)]
    ratios = [o / p for o, p in zip(ours, paper, strict=True)]
    mav = reproduction.metrics["none"]["fcc"].MAV
    measured = (
        "max |e| over the run: "
        + ", ".join(
            f"joint {j + 1} {num(o)} rad ({r:.2f}× the paper's)"
            for j, (o, r) in enumerate(zip(ours, ratios, strict=True))
        )
        + ", reached at t = "
        + ", ".join(f"{result.t[k]:.3f}" for k in np.argmax(np.abs(result.error), axis=0)[:2])
        + " s (over the metrics window, MAV "
        + ", ".join(num(x) for x in mav[: len(paper)])
        + " rad)"
    )
    holds = all(1 / MAX_ERROR_FACTOR <= r <= MAX_ERROR_FACTOR for r in ratios)
    return [claim_row(claim, "4.1", quote, measured, holds)]


def best_in_all(by: Mapping[str, Metrics], names: Sequence[str], who: str) -> bool | None:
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
    """§4.2 (normal) and §4.3 (significant): FCC best of the three in MAV, RMS and Var."""
    quotes = {
        "normal": (
            "4.2",
            "the FCC exhibited excellent anti-interference performance in the three "
            "indicators of MAV, RMS, and Var, which is the best among the three controllers.",
        ),
        "significant": (
            "4.3",
            "the FCC delivers the best performance in all performance indicators.",
        ),
    }
    rows = []
    for s, (where, quote) in quotes.items():
        claim = f"`{s}`: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every joint"
        by = metrics.get(s, {})
        trio = [n for n in PAPER_TRIO if n in by]
        v = best_in_all(by, trio, "fcc") if len(trio) == 3 else None
        if v is None:
            rows.append(claim_row(claim, where, quote, "TDC, NTSM and FCC not all run", None))
            continue
        best = {
            f: [controller_label(min(trio, key=lambda n, f=f, j=j: getattr(by[n], f)[j]))
                for j in range(len(by["fcc"].RMS))]
            for f in ("MAV", "RMS", "Var")
        }  # fmt: skip
        measured = "best per joint: " + "; ".join(f"{f} {', '.join(b)}" for f, b in best.items())
        rows.append(claim_row(claim, where, quote, measured, v))
    return rows


def _fcc_beats_ntsm_claim(metrics: _ByScenario) -> list[Claim]:
    """§4.2 (normal friction): FCC tracks better than NTSM (every index and joint)."""
    claim = "`normal`: FCC tracks better than NTSM (MAV, RMS and Var on every joint)"
    quote = "The AFLS compensation mechanism resulted in better tracking performance than the NTSM."
    by = metrics.get("normal", {})
    if "fcc" not in by or "ntsm" not in by:
        return [claim_row(claim, "4.2", quote, "FCC and NTSM not both run in `normal`", None)]
    ratios = {f: [a / b for a, b in zip(getattr(by["fcc"], f), getattr(by["ntsm"], f), strict=True)]
              for f in ("MAV", "RMS", "Var")}  # fmt: skip
    measured = "FCC / NTSM per joint: " + "; ".join(
        f"{f} {', '.join(f'{r:.2f}' for r in rs)}" for f, rs in ratios.items()
    )
    return [
        claim_row(claim, "4.2", quote, measured, all(r < 1 for rs in ratios.values() for r in rs))
    ]


def _tdc_worst_claim(metrics: _ByScenario) -> list[Claim]:
    """§4.3 only (significant friction): TDC is the worst of the paper's controllers."""
    claim = "`significant`: TDC is the worst of TDC, NTSM, FCC (mean MAV, RMS and Var)"
    quote = (
        "Figure 13 summarizes the performance indicators for the last three cycles, with "
        "TDC demonstrating the worst tracking performance"
    )
    by = metrics.get("significant", {})
    trio = [n for n in PAPER_TRIO if n in by]
    if "tdc" not in trio or len(trio) < 2:
        return [claim_row(claim, "4.3", quote, "not enough of the paper's controllers run", None)]
    worst = {
        f: max(trio, key=lambda n, f=f: mean(getattr(by[n], f))) for f in ("MAV", "RMS", "Var")
    }
    measured = (
        "worst by mean "
        + ", ".join(f"{f}: {controller_label(w)}" for f, w in worst.items())
        + f" (among {label_list(trio)})"
    )
    return [claim_row(claim, "4.3", quote, measured, all(w == "tdc" for w in worst.values()))]


def _growth_claims(gains: Mapping[str, list[float]]) -> list[Claim]:
    """§4.3, last paragraph: FCC's improvement over TDC grows with friction, per joint."""
    quote = "As the disturbance increased, the performance of FCC became increasingly superior"
    order = [s for s in ("none", "normal", "significant") if s in gains]
    n = len(next(iter(gains.values()))) if gains else 0
    rows = []
    for j in range(n):
        seq = [gains[s][j] for s in order]
        ok = len(seq) >= 2 and all(b > a for a, b in zip(seq, seq[1:], strict=False))
        sep = " < " if ok else ", "
        measured = "ΔVar%: " + sep.join(
            f"{pct(x)} (`{s}`)" for x, s in zip(seq, order, strict=True)
        )
        rows.append(
            claim_row(
                f"FCC's variance improvement over TDC grows with friction, joint {j + 1}",
                "4.3",
                quote,
                measured,
                ok if len(seq) >= 2 else None,
            )
        )
    return rows
