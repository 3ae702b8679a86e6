"""The paper's two definitions of "Var": FCC's improvement under both, and which one fits.

§4 defines the indices as "the maximum value, mean value, and standard deviation of the
tracking error ... marked as MAV, RMS, and Var"; everywhere else the paper's text says
variance: Remark 4, and the three sentences that state the improvements ("The variance
data in Figure 5", "Based on the variance shown in Figure 9", "according to the variance
shown in Figure 9" in §4.3, meant to be Fig. 13). We compute Var as the population
variance (rad²), on that text. :func:`var_readings` gives FCC's improvement over TDC
under both readings; :func:`var_argument` holds the paper's numbers for the report's
side argument.

That side argument is Samuelson's inequality: N samples with standard deviation σ
stray at most σ·√(N − 1) from their mean. It would exclude the σ reading only if the
paper's 0.01-rad maximum lay inside its metrics window; the paper's error figures draw
whole runs, and runs started at rest reach hundreds of last-cycle RMS in their start
transient (:attr:`~.findings.VarArgument.rest_max_over_rms`), so it decides nothing.
"""

from __future__ import annotations

import math

import numpy as np

from fcc_pin.experiments.analysis.findings import (
    PAPER_SAMPLES,
    VarArgument,
    VarReading,
)
from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.experiments.transient import Transients

__all__ = [
    "rest_max_over_rms",
    "samuelson_bound",
    "std_improvement",
    "var_argument",
    "var_readings",
]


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


def rest_max_over_rms(transients: Transients | None) -> tuple[float, float] | None:
    """Smallest and largest max|e| (whole run) over the last cycle's RMS, FCC from rest.

    FCC's, as the paper's 0.01-rad maximum is FCC's; every scenario and joint; ``None``
    without such runs.
    """
    if transients is None:
        return None
    ratios = []
    for (start, _s, n), r in transients.results.items():
        m = transients.metrics.get((start, _s, n))
        if start != "rest" or n != "fcc" or m is None or m.cycle_rms.shape[0] < 1:
            continue
        last = m.cycle_rms[-1]
        peak = np.max(np.abs(r.error), axis=0)
        ratios += [float(p / q) for p, q in zip(peak, last, strict=True) if q > 0]
    return (min(ratios), max(ratios)) if ratios else None


def var_argument(reproduction: Reproduction, transients: Transients | None = None) -> VarArgument:
    """The paper's joint-1 numbers without friction against both readings, ours for scale.

    Args:
        reproduction: The paper's runs (ours for scale).
        transients: The transient runs; those from rest give
            :attr:`~.findings.VarArgument.rest_max_over_rms`.
    """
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
        rest_max_over_rms=rest_max_over_rms(transients),
    )
