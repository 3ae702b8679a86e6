"""The paper's claims about its box plots (§4.4, Fig. 14), each checked on our runs.

Fig. 14 shows the errors of the significant-friction runs ("using 20,000 samples", §4.4).
We draw and judge it over the metrics window, the last three cycles the paper uses for
all its indices (:func:`~fcc_pin.experiments.metrics.window_slice`), not over every
sample: the start transient would dominate the whiskers and the outliers. The paper
draws "outliers ... outside the upper and lower limits" without saying where the limits
are; we use the common rule (also MATLAB's default): whiskers reach the most extreme
samples within 1.5·IQR of the box, outliers are the samples beyond. The box height is
the IQR, "the distance between the upper and lower limits" the whisker range. "Smaller
and more evenly distributed ... in each joint" is judged per joint: the smallest IQR
and whisker range, and the most symmetric box (the smallest |quartile skewness|
(Q3 + Q1 − 2·Q2)/(Q3 − Q1)). All these readings are ours.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from fcc_pin.experiments.analysis.findings import PAPER_TRIO, Claim
from fcc_pin.experiments.boxstats import WHISKER_IQR, box_stats
from fcc_pin.experiments.metrics import window_slice
from fcc_pin.loop.result import Result
from fcc_pin.text import controller_label, mean, num

__all__ = ["WHISKER_IQR", "box_errors", "box_stats", "boxplot_claims", "boxplot_claims_from_stats"]

_Q = "4.4"


def box_errors(result: Result) -> np.ndarray:
    """The errors Fig. 14 is drawn and judged on: the metrics window's (rad, samples × joints)."""
    return result.error[window_slice(result)]


def _row(claim: str, quote: str, measured: str, holds: bool | None) -> Claim:
    return Claim(claim, _Q, quote, measured, holds)


def _per_joint(stats: Mapping[str, list[dict[str, float]]], key: str, fmt=num) -> str:  # noqa: ANN001
    """``"TDC 1.2e-3, 1.1e-3; NTSM …"``: one statistic per controller and joint."""
    return "; ".join(
        f"{controller_label(n)} {', '.join(fmt(b[key]) for b in st)}" for n, st in stats.items()
    )


def boxplot_claims(results: Mapping[str, Result]) -> list[Claim]:
    """The Fig. 14 claims on the significant-friction runs (metrics window).

    Args:
        results: Controller → result of the ``significant`` scenario.

    Returns:
        The claims; none when TDC, NTSM and FCC were not all run.
    """
    if not all(n in results for n in PAPER_TRIO):
        return []
    errors = {n: box_errors(results[n]) for n in PAPER_TRIO}
    stats = {n: [box_stats(e[:, j]) for j in range(e.shape[1])]
             for n, e in errors.items()}  # fmt: skip
    return boxplot_claims_from_stats(stats, errors["fcc"].shape[0])


def boxplot_claims_from_stats(
    stats: Mapping[str, Sequence[Mapping[str, float]]], n_samples: int
) -> list[Claim]:
    """The Fig. 14 claims from the box statistics of TDC, NTSM and FCC.

    Args:
        stats: Controller → per joint :func:`box_stats` over the metrics window.
        n_samples: Samples in that window (stated with the outliers).
    """
    iqr = {n: mean([b["iqr"] for b in st]) for n, st in stats.items()}
    spread = {n: mean([b["whisker_range"] for b in st]) for n, st in stats.items()}
    out = {n: [b["outliers"] for b in st] for n, st in stats.items()}
    outliers = (f"outliers per joint (of the window's {n_samples} samples, our 1.5·IQR rule): "
                + _per_joint(stats, "outliers"))  # fmt: skip
    tdc_q = (
        "the TDC algorithm has the largest error distribution, with the greatest distance "
        "between the upper and lower limits, but there are no outliers."
    )
    ntsm_q = (
        "The error distribution of the NTSM algorithm is relatively stable, with a lower height "
        "of the box and a smaller distance between the upper and lower limits, except for an "
        "outlier in NTSM 2."
    )
    fcc_q = (
        "The error distribution of the FCC algorithm is the most stable, with the lowest average "
        "height of the box and the smallest distance between the upper and lower limits, and "
        "there are no outliers."
    )
    ntsm_tighter = all(
        a["iqr"] < b["iqr"] and a["whisker_range"] < b["whisker_range"]
        for a, b in zip(stats["ntsm"], stats["tdc"], strict=True)
    )
    return [
        _row("Fig. 14: TDC's distribution is the widest (greatest whisker range)", tdc_q,
             "whisker range per joint (rad): " + _per_joint(stats, "whisker_range"),
             max(spread, key=spread.get) == "tdc"),
        _row("Fig. 14: TDC's errors have no outliers", tdc_q, outliers,
             all(o == 0 for o in out["tdc"])),
        _row("Fig. 14: NTSM's box and whiskers are smaller than TDC's (both joints)", ntsm_q,
             "IQR per joint (rad): " + _per_joint(stats, "iqr"), ntsm_tighter),
        _row("Fig. 14: NTSM has outliers on joint 2 only", ntsm_q, outliers,
             out["ntsm"][0] == 0 and all(o > 0 for o in out["ntsm"][1:])),
        _row("Fig. 14: FCC's box is the lowest and its whiskers the shortest (mean over joints)",
             fcc_q,
             "mean IQR: " + ", ".join(f"{controller_label(n)} {num(v)}" for n, v in iqr.items())
             + " rad; mean whisker range: "
             + ", ".join(f"{controller_label(n)} {num(v)}" for n, v in spread.items()) + " rad",
             min(iqr, key=iqr.get) == "fcc" and min(spread, key=spread.get) == "fcc"),
        _row("Fig. 14: FCC's errors have no outliers", fcc_q, outliers,
             all(o == 0 for o in out["fcc"])),
        *_each_joint_rows(stats),
    ]  # fmt: skip


def _each_joint_rows(stats: Mapping[str, list[dict[str, float]]]) -> list[Claim]:
    """§4.4: "smaller and more evenly distributed kinematic errors in each joint", per joint.

    Smaller: the smallest IQR and whisker range of the three on that joint; more evenly
    distributed: the smallest |quartile skewness| on that joint.
    """
    quote = (
        "The box plot indicates that the FCC algorithm has smaller and more evenly distributed "
        "kinematic errors in each joint of the robotic arm, indicating superior tracking "
        "performance."
    )
    rows = []
    for j in range(len(stats["fcc"])):
        at = {n: st[j] for n, st in stats.items()}
        smaller = all(at["fcc"][k] <= min(b[k] for b in at.values())
                      for k in ("iqr", "whisker_range"))  # fmt: skip
        even = abs(at["fcc"]["skew"]) <= min(abs(b["skew"]) for b in at.values())
        measured = (
            "IQR "
            + ", ".join(f"{controller_label(n)} {num(b['iqr'])}" for n, b in at.items())
            + " rad; whisker range "
            + ", ".join(f"{controller_label(n)} {num(b['whisker_range'])}" for n, b in at.items())
            + " rad; |quartile skewness| "
            + ", ".join(f"{controller_label(n)} {abs(b['skew']):.3f}" for n, b in at.items())
            + f": smaller {'yes' if smaller else 'no'}, more evenly {'yes' if even else 'no'}"
        )
        rows.append(_row(f"Fig. 14, joint {j + 1}: FCC's errors are the smallest (IQR and "
                         "whisker range) and the most evenly distributed (most symmetric box)",
                         quote, measured, smaller and even))  # fmt: skip
    return rows
