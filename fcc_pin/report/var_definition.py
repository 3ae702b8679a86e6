"""The subsection on the paper's two definitions of "Var", rendered from the findings.

The numbers (FCC's improvement under both readings, the test of the readings against
the paper's own numbers by Samuelson's inequality) are computed by
:mod:`fcc_pin.experiments.analysis.var_readings`.
"""

from __future__ import annotations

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
    """The test of both readings against the paper's numbers, with ours for scale."""
    lines = [
        f"- *Read as variance (rad²)*: the paper's FCC σ on joint 1 without friction is "
        f"√{a.var_fcc:g} = {num(a.sd_fcc)} rad and TDC's √{a.var_tdc:g} = "
        f"{num(a.sd_tdc)} rad; its FCC maximum error ≈ {a.max_fcc:g} rad is "
        f"{a.max_in_sd_as_variance:.2f} σ.",
        f"- *Read as standard deviation (rad)*: σ = {a.var_fcc:g} rad, and the maximum error "
        f"would be {a.max_in_sd_as_std:.0f} σ. With at most {a.samples:,} samples, "
        f"Samuelson's inequality allows max|e − ē| ≤ σ·√{a.samples - 1:,} = {num(a.bound)} rad, "
        f"so a {a.max_fcc:g}-rad error inside the metrics window would need a near-constant "
        f"offset |ē| ≥ {num(a.offset_needed)} rad, which the paper never mentions and "
        "its asymptotic-tracking theorem (eq. 27) excludes.",
    ]
    if a.ours_sd is not None:
        lines.append(
            f"- *Ours for scale* (FCC, `none`, joint 1): σ = {num(a.ours_sd)} rad; the MAV over "
            f"the window is {a.ours_mav_in_sd:.2f} σ, the maximum over the whole run (the start "
            f"transient) {a.ours_max_in_sd:.1f} σ."
        )
    lines.append(
        "- *Verdict*: the paper's numbers are consistent with Var = variance (rad²), the "
        "reading of Remark 4 (which also says all improvements are variance ratios: "
        f"(1.3575e-4 − 1.875e-5)/1.3575e-4 = "
        f"{a.paper_improvement_pct:.3f} %), and inconsistent with the §4 wording "
        "unless its 0.01-rad maximum lies outside the metrics window. We therefore compute "
        "Var as the variance; the standard-deviation column shows what the other reading "
        "would give."
    )
    return lines


def var_definition_section(readings: tuple[VarReading, ...], argument: VarArgument) -> list[str]:
    """The subsection on the two definitions of Var (Markdown lines).

    Args:
        readings: FCC's improvement under both readings (``Findings.var_readings``).
        argument: The paper's numbers against both readings (``Findings.var_argument``).
    """
    return [
        '### What "Var" means: the paper defines it twice',
        "",
        '§4: "the maximum value, mean value, and standard deviation of the tracking error as '
        'performance indicators, marked as MAV, RMS, and Var". Remark 4: "this study analyzes '
        "its errors by calculating variance ... all performance improvement ratios in this "
        "study are based on variance calculations\". The report's Var is the population "
        "variance (rad²). FCC's improvement over TDC under both readings:",
        "",
        _readings_table(readings),
        "",
        "Which reading do the paper's own numbers support?",
        "",
        *_argument(argument),
        "",
    ]
