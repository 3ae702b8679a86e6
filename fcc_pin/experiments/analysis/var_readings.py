"""The paper's two definitions of "Var": FCC's improvement under both, and which one fits.

§4 defines the indices as "the maximum value, mean value, and standard deviation of the
tracking error ... marked as MAV, RMS, and Var"; Remark 4 says "variance" and bases
every improvement on it. We compute Var as the population variance (rad²), as Remark 4
says. :func:`var_readings` gives FCC's improvement over TDC under both readings;
:func:`var_argument` tests the readings against the paper's own numbers: its Remark-4
variances and its FCC maximum error of ≈ 0.01 rad (§4.1).

The test is Samuelson's inequality: for any N samples, max|e − ē| ≤ σ·√(N − 1). The
paper has at most 20,000 samples (§4.4), so if its Var were a standard deviation σ, no
error in the window could stray more than σ·√19,999 from its mean.
"""

from __future__ import annotations

import math

import numpy as np

from fcc_pin.experiments.analysis.findings import PAPER_SAMPLES, VarArgument, VarReading
from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction

__all__ = ["samuelson_bound", "std_improvement", "var_argument", "var_readings"]


def std_improvement(var_tdc: float, var_x: float) -> float:
    """Improvement (%) of the standard deviations: (σ_TDC − σ_X)/σ_TDC·100."""
    return (1.0 - math.sqrt(var_x / var_tdc)) * 100.0


def samuelson_bound(sigma: float, n: int = PAPER_SAMPLES) -> float:
    """The largest possible max|e − ē| (rad) of ``n`` samples with standard deviation σ."""
    return sigma * math.sqrt(n - 1)


def var_readings(reproduction: Reproduction) -> tuple[VarReading, ...]:
    """FCC's improvement over TDC per scenario and joint: the paper's, ours as Var and as σ."""
    rows = []
    for s, by in reproduction.metrics.items():
        if "fcc" not in by or "tdc" not in by:
            continue
        paper = PAPER["improvement_var_pct"].get(s, [])
        for j, (vt, vf) in enumerate(zip(by["tdc"].Var, by["fcc"].Var, strict=True)):
            published = (math.nan if paper[j] is None else paper[j]) if j < len(paper) else None
            rows.append(VarReading(
                s, j + 1, published,
                (vt - vf) / vt * 100.0, std_improvement(vt, vf),
            ))  # fmt: skip
    return tuple(rows)


def var_argument(reproduction: Reproduction) -> VarArgument:
    """The paper's joint-1 numbers without friction against both readings, ours for scale."""
    var_tdc, var_fcc = PAPER["var"]["none"]["tdc"][0], PAPER["var"]["none"]["fcc"][0]
    max_fcc = PAPER["fcc_max_error_rad"]["none"][0]
    sd_as_var = math.sqrt(var_fcc)
    bound = samuelson_bound(var_fcc)
    ours: dict[str, float] = {}
    fcc = reproduction.metrics.get("none", {}).get("fcc")
    whole = reproduction.results.get("none", {}).get("fcc")
    if fcc is not None and whole is not None:
        sd = math.sqrt(fcc.Var[0])
        ours = {
            "ours_sd": sd,
            "ours_mav_in_sd": fcc.MAV[0] / sd,
            "ours_max_in_sd": float(np.max(np.abs(whole.error[:, 0]))) / sd,
        }
    return VarArgument(
        var_tdc=var_tdc,
        var_fcc=var_fcc,
        max_fcc=max_fcc,
        sd_tdc=math.sqrt(var_tdc),
        sd_fcc=sd_as_var,
        max_in_sd_as_variance=max_fcc / sd_as_var,
        max_in_sd_as_std=max_fcc / var_fcc,
        samples=PAPER_SAMPLES,
        bound=bound,
        offset_needed=max_fcc - bound,
        paper_improvement_pct=(var_tdc - var_fcc) / var_tdc * 100,
        **ours,
    )
