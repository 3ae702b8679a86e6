"""The subsection on the paper's two definitions of "Var", rendered from the findings.

It leads with the paper's text (every sentence that reads Var says variance); the side
argument from the paper's numbers (Samuelson's inequality) is shown with the reason it
does not decide. The numbers are computed by
:mod:`fcc_pin.experiments.analysis.var_readings`.
"""

from __future__ import annotations

import math

from fcc_pin.experiments.analysis.findings import VarArgument, VarReading
from fcc_pin.report.format import num, pct, table

__all__ = ["var_definition_section"]


def _readings_table(readings: tuple[VarReading, ...]) -> str:
    """FCC's improvement over TDC per scenario and joint: paper, ours as Var and as σ."""
    rows = [
        (f"`{r.scenario}`", str(r.joint), "—" if r.paper_pct is None else pct(r.paper_pct),
         pct(r.as_variance_pct), pct(r.as_std_pct))
        for r in readings
    ]  # fmt: skip
    return table(
        ("scenario", "joint", "paper (%)", "ours, Var = variance (%)", "ours, Var = std. dev. (%)"),
        rows,
    )


def _argument(a: VarArgument) -> list[str]:
    """The side argument from the paper's numbers, and why it does not decide."""
    lines = [
        f"- *Read as variance (rad²)*: the paper's FCC σ on joint 1 without friction is "
        f"√{a.var_fcc:g} = {num(a.sd_fcc)} rad and TDC's √{a.var_tdc:g} = "
        f"{num(a.sd_tdc)} rad; its FCC maximum error ≈ {a.max_fcc:g} rad is "
        f"{a.max_in_sd_as_variance:.2f} σ.",
        f"- *Read as standard deviation (rad)*: σ = {a.var_fcc:g} rad, and the maximum error "
        f"would be {a.max_in_sd_as_std:.0f} σ. Samuelson's inequality bounds the samples of "
        f"one window (at most {a.samples:,}): max|e − ē| ≤ σ·√{a.samples - 1:,} = "
        f"{num(a.bound)} rad. That excludes this reading only if the {a.max_fcc:g}-rad "
        "maximum lies inside the metrics window; the paper's error figures (Figs. 3, 7, 11) "
        "draw whole runs, and a maximum in the start transient is not bound by it.",
    ]
    if a.ours_sd is not None:
        lines.append(
            f"- *Ours* (FCC, `none`, joint 1, started on the reference): σ = {num(a.ours_sd)} "
            f"rad; the MAV over the window is {a.ours_mav_in_sd:.2f} σ, the maximum over the "
            f"whole run (in the start transient) {a.ours_max_in_sd:.1f} σ."
        )
    if a.rest_max_over_rms is not None:
        lo, hi = a.rest_max_over_rms
        root = math.sqrt(a.samples - 1)
        verdict = (
            "above" if lo > root else f"up to {hi / root:.1f}× beyond" if hi > root else "below"
        )
        lines.append(
            f"- FCC started at rest reaches {lo:.0f}–{hi:.0f}× its last-cycle RMS in the start "
            f"transient (every scenario and joint), {verdict} the √{a.samples - 1:,} ≈ "
            f"{root:.0f} the bound allows inside a window"
            + (": with the paper's initial state unstated, its maximum says nothing about "
               "its window's σ." if hi > root else ".")
        )  # fmt: skip
    lines.append(
        "- *Verdict*: the numbers decide nothing; the text does. Every sentence that uses "
        "Var says variance, and Remark 4's example is a variance ratio "
        f"((1.3575e-4 − 1.875e-5)/1.3575e-4 = {a.paper_improvement_pct:.3f} %, the stated "
        "86.198 % to one unit in the printed variance's last digit). We compute Var as the "
        "variance; the standard-deviation column shows what the §4 wording would give."
    )
    return lines


def var_definition_section(readings: tuple[VarReading, ...], argument: VarArgument) -> list[str]:
    """The subsection on the two definitions of Var (Markdown lines).

    Args:
        readings: FCC's improvement under both readings (``Findings.var_readings``).
        argument: The paper's numbers against both readings (``Findings.var_argument``).
    """
    return [
        '### What "Var" means: the paper\'s text says variance',
        "",
        "Every sentence of the paper that reads its Var says variance: §4.1 “The variance "
        "data in Figure 5 shows that the TDC controller’s tracking performance on joint 1 and "
        "joint 2 improved by 86.198% and 71.286%”; §4.2 “Based on the variance shown in "
        "Figure 9, it is evident that the addition of AFLS improved the performance of TDC by "
        "96.105% and 96.376%”; §4.3 “according to the variance shown in Figure 9” (the paper "
        "writes Figure 9; §4.3's indices are in Fig. 13); Remark 4 “this study analyzes its "
        "errors by calculating variance” and “all performance improvement ratios in this "
        "study are based on variance calculations”. Only §4's definition differs: “the "
        "maximum value, mean value, and standard deviation of the tracking error as "
        "performance indicators, marked as MAV, RMS, and Var”. The report's Var is the "
        "population variance (rad²). FCC's improvement over TDC under both readings:",
        "",
        _readings_table(readings),
        "",
        "Can the paper's own numbers decide between the readings?",
        "",
        *_argument(argument),
        "",
    ]
