"""Box-plot statistics of a tracking error, as the report reads the paper's Fig. 14.

The paper draws "outliers ... outside the upper and lower limits" without saying where
the limits are; we use the common rule (also MATLAB's default): whiskers reach the most
extreme samples within :data:`WHISKER_IQR` IQRs of the box, outliers are the samples
beyond. Shared by the report's claims (:mod:`fcc_pin.experiments.analysis.boxplot_claims`)
and the three-verdict evaluation (:mod:`fcc_pin.experiments.tuning.evaluation`), so both
judge Fig. 14 on the same numbers.
"""

from __future__ import annotations

import numpy as np

__all__ = ["WHISKER_IQR", "box_stats"]

WHISKER_IQR = 1.5
"""Whiskers reach this many IQRs beyond the box (our rule; the paper states none)."""


def box_stats(error: np.ndarray) -> dict[str, float]:
    """Box-plot statistics of ``error`` (rad): quartiles, IQR, whisker range, outliers.

    Returns:
        ``q1``, ``median``, ``q3``, ``iqr``, ``mean``, ``whisker_range`` (rad),
        ``outliers`` (samples beyond the whiskers) and ``skew`` (quartile skewness
        (Q3 + Q1 − 2·Q2)/(Q3 − Q1), dimensionless).
    """
    q1, med, q3 = np.percentile(error, [25, 50, 75])
    iqr = q3 - q1
    lo, hi = q1 - WHISKER_IQR * iqr, q3 + WHISKER_IQR * iqr
    inside = error[(error >= lo) & (error <= hi)]
    return {
        "q1": float(q1),
        "median": float(med),
        "q3": float(q3),
        "iqr": float(iqr),
        "mean": float(np.mean(error)),
        "whisker_range": float(inside.max() - inside.min()) if inside.size else 0.0,
        "outliers": int(error.size - inside.size),
        "skew": float((q3 + q1 - 2 * med) / iqr) if iqr > 0 else 0.0,
    }
