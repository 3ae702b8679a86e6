"""Names shown to the reader: controller labels, colours and order, scenario titles, captions.

Shared by the figures and the Markdown report; nothing here draws or imports matplotlib.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from fcc_pin.text import CONTROLLER_LABELS, controller_label, controller_order

__all__ = [
    "CONTROLLER_STYLES",
    "FIGURE_KINDS",
    "KIND_TITLES",
    "METRICS_ONLY_KINDS",
    "PAPER_FIGURES",
    "caption_for",
    "controller_label",
    "controller_order",
    "controller_style",
    "scenario_title",
]

FIGURE_KINDS: tuple[str, ...] = ("tracking", "error", "control", "metrics", "boxplot")
"""Per-scenario figures, in the paper's order."""

METRICS_ONLY_KINDS: frozenset[str] = frozenset({"metrics"})
"""Per-scenario figures drawn from the metrics alone, not the time series (a pool job
drawing one gets no runs)."""

PAPER_FIGURES: dict[str, dict[str, int]] = {
    "none": {"tracking": 2, "error": 3, "control": 4, "metrics": 5},
    "normal": {"tracking": 6, "error": 7, "control": 8, "metrics": 9},
    "significant": {"tracking": 10, "error": 11, "control": 12, "metrics": 13, "boxplot": 14},
}
"""The paper's figure number for (scenario, kind); its only box plot (Fig. 14) is the
significant-friction one."""

CONTROLLER_STYLES: dict[str, dict[str, object]] = {
    "tdc": {"label": CONTROLLER_LABELS["tdc"], "color": "#1f77b4", "ls": "-"},
    "ntsm": {"label": CONTROLLER_LABELS["ntsm"], "color": "#ff7f0e", "ls": "-"},
    "fcc": {"label": CONTROLLER_LABELS["fcc"], "color": "#d62728", "ls": "-"},
    "ivf": {"label": CONTROLLER_LABELS["ivf"], "color": "#2ca02c", "ls": "-"},
    "fls": {"label": CONTROLLER_LABELS["fls"], "color": "#9467bd", "ls": "-"},
    "ctc": {"label": CONTROLLER_LABELS["ctc"], "color": "#8c564b", "ls": "-"},
}
"""Label, colour and line style of the known controllers; others get a fallback."""

KIND_TITLES: dict[str, str] = {
    "tracking": "Position tracking",
    "error": "Tracking error",
    "control": "Control input",
    "metrics": "Performance indices over the metrics window",
    "boxplot": "Error distribution over the metrics window",
}
"""Title of each per-scenario figure kind."""

_FALLBACK_COLORS = ("#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#aec7e8", "#ffbb78")
_SCENARIO_TITLES = {
    "none": "no friction",
    "normal": "normal friction (Fv = Fc = 50)",
    "significant": "significant friction (Fv = Fc = 100)",
}


def controller_style(name: str, names: Sequence[str]) -> dict[str, object]:
    """Matplotlib style (``label``, ``color``, ``ls``) of ``name`` among ``names``.

    Args:
        name: Controller name.
        names: Every controller of the figure; unknown ones get distinct fallback
            colours (in their order here) and a dashed line.

    Returns:
        A fresh dict, safe to modify.
    """
    if name in CONTROLLER_STYLES:
        return dict(CONTROLLER_STYLES[name])
    unknown = [n for n in names if n not in CONTROLLER_STYLES]
    index = unknown.index(name) if name in unknown else 0
    return {
        "label": name.upper(),
        "color": _FALLBACK_COLORS[index % len(_FALLBACK_COLORS)],
        "ls": "--",
    }


def scenario_title(scenario: str) -> str:
    """Human title of a scenario (``"normal"`` → ``"normal friction (Fv = Fc = 50)"``)."""
    return _SCENARIO_TITLES.get(scenario, scenario)


def caption_for(path: str | os.PathLike[str]) -> str:
    """Caption of a figure written by :mod:`fcc_pin.report.figures`, from its file name.

    Args:
        path: A path such as ``figures/normal_error.png``.

    Returns:
        One sentence; the file's stem when the name is not one of ours.
    """
    stem = Path(path).stem
    if stem == "improvement_vs_paper":
        return (
            "FCC's variance improvement over TDC (Remark 4) per scenario and joint, "
            "ours vs the paper's."
        )
    if stem == "rms_vs_friction":
        return "RMS error over the metrics window vs friction level, per controller and joint."
    if stem.startswith("study_"):
        return f"Study {stem[6:]}."
    if stem.startswith("transient_"):
        return (
            f"Transient from the `{stem[10:]}` start: max |e| per 10 ms over the first two "
            "reference cycles, TDC, NTSM and FCC (dashed: the settling band)."
        )
    if stem == "convergence":
        return "RMS of e per reference cycle (mean of joints), per start, scenario and controller."
    if stem == "tde_error":
        return (
            "The TDE error δ of eq. 14 for TDC and FCC, FCC's compensation f and its residual "
            "δ − f, joint 1, around a velocity reversal under significant friction."
        )
    scenario, _, kind = stem.rpartition("_")
    if kind == "boxplot" and scenario:
        number = PAPER_FIGURES.get(scenario, {}).get(kind)
        ref = (
            f" (cf. the paper's Fig. {number}, whose caption repeats Fig. 11's “Tracking-error "
            "curves of the three controllers under significant frictional disturbance”)"
            if number
            else ""
        )
        return (
            f"{KIND_TITLES[kind]} (last three cycles), {scenario_title(scenario)}: boxes "
            "quartiles, solid line median, dashed line mean; whiskers and outliers by the "
            f"1.5·IQR rule, ours{ref}."
        )
    if kind in KIND_TITLES and scenario:
        number = PAPER_FIGURES.get(scenario, {}).get(kind)
        ref = f" (cf. the paper's Fig. {number})" if number else ""
        return f"{KIND_TITLES[kind]}, {scenario_title(scenario)}{ref}."
    return stem
