"""The paper's claims that state a number: its six ΔVar % values, Remark 4, the averages.

A published percentage is reproduced when ours is within ±:data:`CLOSE_PP` percentage
points (our tolerance: the paper sets none); a published variance when ours is within a
factor :data:`VAR_FACTOR` (ours too). The paper's own arithmetic is checked and reported
apart: where its numbers do not follow from each other the row says by how much.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from fcc_pin.experiments.analysis.comparison import paper_mean_of_scenarios
from fcc_pin.experiments.analysis.findings import CLOSE_PP, Claim
from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.text import mean, num, pct

__all__ = [
    "VAR_FACTOR",
    "abstract_claim",
    "average_claims",
    "improvement_claims",
    "paper_improvement",
    "remark4_claims",
]

VAR_FACTOR = 2.0
"""A published variance is reproduced when ours is within this factor of it (ours)."""

_IMPROVEMENT_QUOTES: dict[str, tuple[str, str]] = {
    "none": (
        "4.1",
        "The variance data in Figure 5 shows that the TDC controller’s tracking performance on "
        "joint 1 and joint 2 improved by 86.198% and 71.286%, respectively, after adding AFLS.",
    ),
    "normal": (
        "4.2",
        "Based on the variance shown in Figure 9, it is evident that the addition of AFLS "
        "improved the performance of TDC by 96.105% and 96.376% in joint 1 and joint 2, "
        "respectively.",
    ),
    "significant": (
        "4.3",
        "Specifically, according to the variance shown in Figure 9, the addition of AFLS "
        "improves TDC performance by 97.885% and 97.712% for joint 1 and joint 2, respectively.",
    ),
}
"""Scenario → (section, the sentence stating FCC's two ΔVar % values)."""


def paper_improvement(var_tdc: float, var_fcc: float) -> float:
    """Remark 4's improvement (%): (Var_TDC − Var_FCC)/Var_TDC·100."""
    return (var_tdc - var_fcc) / var_tdc * 100.0


def _close(ours: float, paper: float) -> bool:
    """Ours within ±:data:`CLOSE_PP` percentage points of the paper's."""
    return abs(ours - paper) <= CLOSE_PP


def improvement_claims(gains: Mapping[str, list[float]]) -> dict[str, list[Claim]]:
    """Per scenario, the sentence's two ΔVar % values, one row per joint.

    Args:
        gains: FCC's variance improvement over TDC (%, per joint) per scenario.

    Returns:
        Scenario → its rows (for the claims table to place in the paper's order).
    """
    out: dict[str, list[Claim]] = {}
    for s, (where, quote) in _IMPROVEMENT_QUOTES.items():
        rows = []
        for j, p in enumerate(PAPER["improvement_var_pct"][s]):
            claim = (f"`{s}`: FCC improves TDC's variance by {p:g} % on joint {j + 1} "
                     f"(ours within ±{CLOSE_PP:g} pp)")  # fmt: skip
            if s == "significant":
                claim += "; the paper's “Figure 9” here means Fig. 13, §4.3's own indices"
            if s not in gains:
                rows.append(Claim(claim, where, quote, "TDC and FCC not both run", None))
                continue
            ours = gains[s][j]
            rows.append(Claim(claim, where, quote,
                              f"ours {pct(ours)} %, {ours - p:+.2f} pp from the paper's",
                              _close(ours, p)))  # fmt: skip
        out[s] = rows
    return out


def remark4_claims(reproduction: Reproduction) -> list[Claim]:
    """Remark 4: the variances of TDC and FCC on joint 1 without friction, and their ratio."""
    quote = (
        "As a result of this calculation, it is determined that the performance of joint 1 "
        "has been enhanced by 86.198%."
    )
    var_tdc, var_fcc = PAPER["var"]["none"]["tdc"][0], PAPER["var"]["none"]["fcc"][0]
    stated = PAPER["improvement_var_pct"]["none"][0]
    by = reproduction.metrics.get("none", {})
    rows = []
    for name, label, paper in (("tdc", "TDC", var_tdc), ("fcc", "FCC", var_fcc)):
        claim = (f"Remark 4: {label}'s variance on joint 1 without friction is {paper:g} rad² "
                 f"(ours within a factor {VAR_FACTOR:g})")  # fmt: skip
        if name not in by:
            rows.append(Claim(claim, "4.1", quote, f"{label} in `none` not run", None))
            continue
        ours = by[name].Var[0]
        ratio = ours / paper
        rows.append(Claim(claim, "4.1", quote, f"ours {num(ours)} rad², {ratio:.3g}× the paper's",
                          1 / VAR_FACTOR <= ratio <= VAR_FACTOR))  # fmt: skip
    computed = paper_improvement(var_tdc, var_fcc)
    needed = var_tdc * (1 - stated / 100)
    digits = len(f"{var_fcc:e}".split("e")[0].rstrip("0").replace(".", ""))
    unit = 10.0 ** (math.floor(math.log10(var_fcc)) - digits + 1)
    printed = round(needed / unit) * unit
    steps = round(abs(printed - var_fcc) / unit)
    rows.append(Claim(
        f"Remark 4: {stated:g} % follows from the two printed variances (to one unit in "
        "their last printed digit)", "4.1", quote,
        f"the printed {var_tdc:g} and {var_fcc:g} rad² give {computed:.3f} %; {stated:g} % "
        f"needs Var_FCC = {needed:.5g} rad², printed {printed:.{digits - 1}e}: "
        f"{steps} unit(s) of {unit:g} in the last printed digit from the paper's "
        f"{var_fcc:g}, a rounding of the printed variance, not an error of the paper",
        steps <= 1,
    ))  # fmt: skip
    return rows


def average_claims(gains: Mapping[str, list[float]]) -> list[Claim]:
    """§5: FCC's improvement averaged over the scenarios, per joint (93.0623 %, 88.125 %)."""
    quote = (
        "Specifically, the addition of AFLS improves the performance of TDC by an average of "
        "93.0623% and 88.125% for joint 1 and joint 2, respectively."
    )
    own = paper_mean_of_scenarios(PAPER)
    rows = []
    for j, p in enumerate(PAPER["average_improvement_pct"]["joint"]):
        claim = (f"FCC improves TDC's variance by {p:g} % on average over the scenarios, joint "
                 f"{j + 1} (ours within ±{CLOSE_PP:g} pp)")  # fmt: skip
        if not gains:
            rows.append(Claim(claim, "5", quote, "TDC and FCC not run", None))
            continue
        ours = mean([g[j] for g in gains.values()])
        rows.append(Claim(claim, "5", quote,
                          f"ours {pct(ours)} % over {len(gains)} scenario(s), {ours - p:+.2f} pp; "
                          f"the mean of the paper's own three values is {own[j]:.4f} %, "
                          f"{own[j] - p:+.4f} pp from its stated average",
                          _close(ours, p)))  # fmt: skip
    return rows


def abstract_claim(gains: Mapping[str, list[float]]) -> list[Claim]:
    """The abstract: FCC's improvement averaged over scenarios and joints (90.59 %)."""
    quote = (
        "the addition of the adaptive fuzzy logic system improving time delay estimation's "
        "performance by an average of 90.59%"
    )
    p = PAPER["average_improvement_pct"]["abstract"]
    claim = (f"FCC improves TDC's variance by {p:g} % on average over scenarios and joints "
             f"(ours within ±{CLOSE_PP:g} pp)")  # fmt: skip
    if not gains:
        return [Claim(claim, "abstract", quote, "TDC and FCC not run", None)]
    ours = mean([x for g in gains.values() for x in g])
    joint = PAPER["average_improvement_pct"]["joint"]
    return [Claim(
        claim, "abstract", quote,
        f"ours {pct(ours)} %, {ours - p:+.2f} pp; the paper's 90.59 % is the mean of its §5 "
        f"joint averages ({mean(joint):.4f} %), not of its six per-scenario values "
        f"({mean(paper_mean_of_scenarios(PAPER)):.4f} %)",
        _close(ours, p),
    )]  # fmt: skip
