"""The paper's two definitions of "Var", both readings shown, and which one its numbers fit.

§4 defines the indices as "the maximum value, mean value, and standard deviation of the
tracking error ... marked as MAV, RMS, and Var"; Remark 4 says "variance" and bases
every improvement on it. We compute Var as the population variance (rad²), as Remark 4
says. :func:`var_definition_section` shows FCC's improvement over TDC under both
readings and tests the readings against the paper's own numbers: its Remark-4 variances
and its FCC maximum error of ≈ 0.01 rad (§4.1).

The test is Samuelson's inequality: for any N samples, max|e − ē| ≤ σ·√(N − 1). The
paper has at most 20,000 samples (§4.4), so if its Var were a standard deviation σ, no
error in the window could stray more than σ·√19,999 from its mean.
"""

from __future__ import annotations

import math

import numpy as np

from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.report.format import num, pct, table

__all__ = ["PAPER_SAMPLES", "samuelson_bound", "std_improvement", "var_definition_section"]

PAPER_SAMPLES = 20_000
"""The paper's sample count (§4.4), an upper bound on the samples of its metrics window."""


def std_improvement(var_tdc: float, var_x: float) -> float:
    """Improvement (%) of the standard deviations: (σ_TDC − σ_X)/σ_TDC·100."""
    return (1.0 - math.sqrt(var_x / var_tdc)) * 100.0


def samuelson_bound(sigma: float, n: int = PAPER_SAMPLES) -> float:
    """The largest possible max|e − ē| (rad) of ``n`` samples with standard deviation σ."""
    return sigma * math.sqrt(n - 1)


def _readings_table(reproduction: Reproduction) -> str:
    """FCC's improvement over TDC per scenario and joint: paper, ours as Var and as σ."""
    rows = []
    for s, by in reproduction.metrics.items():
        if "fcc" not in by or "tdc" not in by:
            continue
        paper = PAPER["improvement_var_pct"].get(s, [])
        for j, (vt, vf) in enumerate(zip(by["tdc"].Var, by["fcc"].Var, strict=True)):
            rows.append((
                f"`{s}`", str(j + 1), pct(paper[j]) if j < len(paper) else "—",
                pct((vt - vf) / vt * 100.0), pct(std_improvement(vt, vf)),
            ))  # fmt: skip
    return table(
        ("scenario", "joint", "paper (%)", "ours, Var = variance (%)", "ours, Var = std. dev. (%)"),
        rows,
    )


def _argument(reproduction: Reproduction) -> list[str]:
    """The test of both readings against the paper's numbers, with ours for scale."""
    var_tdc, var_fcc = PAPER["var"]["none"]["tdc"][0], PAPER["var"]["none"]["fcc"][0]
    max_fcc = PAPER["fcc_max_error_rad"]["none"][0]
    sd_as_var = math.sqrt(var_fcc)
    bound = samuelson_bound(var_fcc)
    lines = [
        f"- *Read as variance (rad²)*: the paper's FCC σ on joint 1 without friction is "
        f"√{var_fcc:g} = {num(sd_as_var)} rad and TDC's √{var_tdc:g} = "
        f"{num(math.sqrt(var_tdc))} rad; its FCC maximum error ≈ {max_fcc:g} rad is "
        f"{max_fcc / sd_as_var:.2f} σ.",
        f"- *Read as standard deviation (rad)*: σ = {var_fcc:g} rad, and the maximum error "
        f"would be {max_fcc / var_fcc:.0f} σ. With at most {PAPER_SAMPLES:,} samples, "
        f"Samuelson's inequality allows max|e − ē| ≤ σ·√{PAPER_SAMPLES - 1:,} = {num(bound)} rad, "
        f"so a {max_fcc:g}-rad error inside the metrics window would need a near-constant "
        f"offset |ē| ≥ {num(max_fcc - bound)} rad, which the paper never mentions and "
        "its asymptotic-tracking theorem (eq. 27) excludes.",
    ]
    fcc = reproduction.metrics.get("none", {}).get("fcc")
    if fcc is not None:
        sd = math.sqrt(fcc.Var[0])
        whole = reproduction.results["none"]["fcc"]
        lines.append(
            f"- *Ours for scale* (FCC, `none`, joint 1): σ = {num(sd)} rad; the MAV over the "
            f"window is {fcc.MAV[0] / sd:.2f} σ, the maximum over the whole run (the start "
            f"transient) {float(np.max(np.abs(whole.error[:, 0]))) / sd:.1f} σ."
        )
    lines.append(
        "- *Verdict*: the paper's numbers are consistent with Var = variance (rad²), the "
        "reading of Remark 4 (which also says all improvements are variance ratios: "
        f"(1.3575e-4 − 1.875e-5)/1.3575e-4 = "
        f"{(var_tdc - var_fcc) / var_tdc * 100:.3f} %), and inconsistent with the §4 wording "
        "unless its 0.01-rad maximum lies outside the metrics window. We therefore compute "
        "Var as the variance; the standard-deviation column shows what the other reading "
        "would give."
    )
    return lines


def var_definition_section(reproduction: Reproduction) -> list[str]:
    """The subsection on the two definitions of Var (Markdown lines).

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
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
        _readings_table(reproduction),
        "",
        "Which reading do the paper's own numbers support?",
        "",
        *_argument(reproduction),
        "",
    ]
