"""Figures of the studies: one per study, chosen by :func:`study_figure` from its key.

The studies (:mod:`fcc_pin.experiments.studies`) compute; this module draws them and
:func:`write_study_figures` saves them, so arrows point from experiments to report only.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.experiments.analysis.findings import (
    N_JOINTS,
    PAPER_IMPROVEMENT,
    SCENARIO_LEVELS,
    Study,
)
from fcc_pin.text import stable

__all__ = [
    "convergence_figure",
    "eta_figure",
    "study_figure",
    "variant_figure",
    "write_study_figure",
    "write_study_figures",
]

COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e")


def study_figure(study: Study) -> Any:
    """The study's figure (:class:`matplotlib.figure.Figure`), or ``None`` when empty."""
    if not study.rows:
        return None
    if study.key == "eta":
        return eta_figure(study)
    if study.key == "convergence":
        return convergence_figure(study)
    return variant_figure(study)


def _eta_curves(study: Study, left: Any, right: Any) -> None:
    """ΔVar% and Var_FCC/Var_TDC against η, one line per span and joint; × for unstable η."""
    spans = study.data["spans"]
    for scenario in dict.fromkeys(r["scenario"] for r in study.rows):
        for i, span in enumerate(spans):
            rows = [
                r for r in study.rows if r["scenario"] == scenario and r["s_max (rad/s)"] == span
            ]
            eta = np.array([r["η (1/s²)"] for r in rows])
            ok = np.array([stable(r["status"]) for r in rows])
            color = COLORS[i % len(COLORS)]
            for j, ls in ((0, "-"), (1, ":")):
                g = np.array([r[f"ΔVar% j{j + 1}"] for r in rows], dtype=float)
                ratio = 1.0 - g / 100.0
                label = f"s_max = {span:g}, joint {j + 1}"
                left.plot(eta[ok], g[ok], ls=ls, marker="o", ms=3, color=color, label=label)
                right.plot(eta[ok], ratio[ok], ls=ls, marker="o", ms=3, color=color, label=label)
            bad = eta[~ok]
            if bad.size:
                left.plot(bad, np.full(bad.size, 102.0 + 3.0 * i), "x", color=color, ms=7, mew=2)


def eta_figure(study: Study) -> Any:
    """ΔVar% and the variance ratio against η (symlog), per membership span."""
    from fcc_pin.report.plotting import new_figure

    fig = new_figure(11, 4.4, bottom=1.05, wspace=0.25)
    left, right = fig.subplots(1, 2)
    _eta_curves(study, left, right)
    default = study.data.get("default_eta")
    for ax in (left, right):
        ax.set_xscale("symlog", linthresh=100.0)
        ax.set_xlabel("adaptation rate η (1/s²), symlog (η = 0 is TDC)")
        ax.grid(True, alpha=0.3)
        if isinstance(default, (int, float)):
            ax.axvline(default, color="0.4", ls="--", lw=1)
    left.set_ylabel("FCC variance improvement over TDC (%)")
    left.set_ylim(min(-5.0, left.get_ylim()[0]), 110)
    left.set_title("ΔVar% (× above 100: unstable η)", fontsize=10, loc="left")
    right.set_yscale("log")
    right.set_ylabel("Var_FCC / Var_TDC, log scale")
    right.set_title("variance ratio (dashed line: default η)", fontsize=10, loc="left")
    handles, labels = left.get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        loc="lower center",
        ncol=min(len(labels), 6),
        frameon=False,
        fontsize=8,
    )
    fig.suptitle(
        f"{study.title} — scenario {', '.join(dict.fromkeys(r['scenario'] for r in study.rows))}"
    )
    return fig


def variant_figure(study: Study) -> Any:
    """Var_FCC/Var_TDC and TDC's Var per scenario and joint, one bar per setting."""
    from fcc_pin.report.plotting import new_figure

    values = study.data["values"]
    scenarios = list(SCENARIO_LEVELS)
    fig = new_figure(11, 4.4, bottom=1.05, wspace=0.25)
    left, right = fig.subplots(1, 2)
    x = np.arange(len(scenarios) * N_JOINTS)
    labels = [f"{s}\njoint {j + 1}" for s in scenarios for j in range(N_JOINTS)]
    labels = [label.replace("significant", "signif.") for label in labels]
    width = 0.8 / len(values)
    for i, v in enumerate(values):
        offset = (i - (len(values) - 1) / 2) * width
        ratio = [
            1.0 - study.data["gains"][v][s][j] / 100.0 for s in scenarios for j in range(N_JOINTS)
        ]
        tv = [study.data["tdc_var"][v][s][j] for s in scenarios for j in range(N_JOINTS)]
        tag = v + (" (default)" if v == study.data["default"] else "")
        color = COLORS[i % len(COLORS)]
        left.bar(
            x + offset, np.where(np.array(ratio) > 0, ratio, np.nan), width, color=color, label=tag
        )
        right.bar(x + offset, tv, width, color=color, label=tag)
    paper = [1.0 - PAPER_IMPROVEMENT[s][j] / 100.0 for s in scenarios for j in range(N_JOINTS)]
    left.plot(x, paper, "k_", ms=18, mew=2, label="paper")
    left.set_yscale("log")
    left.set_ylabel("Var_FCC / Var_TDC = 1 − ΔVar%/100 (log)")
    right.set_yscale("log")
    right.set_ylabel("TDC variance (rad²), log scale")
    for ax in (left, right):
        ax.set_xticks(x, labels)
        ax.grid(True, axis="y", alpha=0.3)
    left.set_title("FCC relative to TDC (lower is better)", fontsize=10, loc="left")
    right.set_title("TDC's absolute level", fontsize=10, loc="left")
    handles, names = left.get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=len(names), frameon=False)
    fig.suptitle(study.title)
    return fig


def _convergence_panel(study: Study, ax: Any, controller: str, scenario: str, j: int) -> None:
    """Var of joint ``j`` against sub-steps, one line per integrator, Var* dashed."""
    column = f"Var j{j + 1} (rad²)"
    for i, integrator in enumerate(study.data["integrators"]):
        key = (controller, scenario, integrator)
        rows = [r for r in study.rows if (r["controller"], r["scenario"], r["integrator"]) == key]
        n = np.array([r["substeps"] for r in rows], dtype=float)
        var = np.array([r[column] for r in rows], dtype=float)
        ax.plot(n, var, marker="o", ms=4, color=COLORS[i % len(COLORS)], label=integrator)
    ref = study.data["converged"][f"{controller}/{scenario}"][j]
    tol = study.data["tolerances"]["agree"]
    if ref is not None and np.isfinite(ref) and ref > 0:
        ax.axhline(ref, color="k", ls="--", lw=1, label="converged value Var*")
        limits = ax.get_ylim()  # the data's; the band must not set the scale
        band = (ref * (1 - tol), ref * (1 + tol))
        ax.axhspan(*band, color="0.9", zorder=0, label=f"Var* ± {tol:.0%}")
        ax.set_ylim(limits)
        pct = ax.secondary_yaxis(
            "right", functions=(lambda v: 100.0 * (v / ref - 1.0), lambda p: ref * (1 + p / 100.0))
        )
        pct.set_ylabel("(Var−Var*)/Var* (%)", fontsize=8)
    base = study.data["base"]
    ax.axvline(base["substeps"], color="0.5", ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_title(f"{controller.upper()}, {scenario}, joint {j + 1}", fontsize=10, loc="right")
    ax.grid(True, which="both", alpha=0.3)


def convergence_figure(study: Study) -> Any:
    """Var against sub-steps (log x) per (controller, scenario) × joint, per integrator."""
    from fcc_pin.report.plotting import new_figure

    groups = [(c, s) for c in study.data["controllers"] for s in study.data["scenarios"]]
    fig = new_figure(
        11, 1.4 + 2.9 * len(groups), right=0.8, top=0.85, bottom=1.05, wspace=0.45, hspace=0.6
    )
    axes = fig.subplots(len(groups), N_JOINTS, squeeze=False)
    ticks = sorted({n for grid in study.data["substeps"].values() for n in grid})
    for row, (controller, scenario) in enumerate(groups):
        for j in range(N_JOINTS):
            ax = axes[row][j]
            _convergence_panel(study, ax, controller, scenario, j)
            ax.set_xticks(ticks, [str(n) for n in ticks])
            ax.minorticks_off()
            if j == 0:
                ax.set_ylabel("Var (rad²)")
            if row == len(groups) - 1:
                ax.set_xlabel("sub-steps n per period (h = L/n), log")
    handles, names = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=len(names), frameon=False, fontsize=9)
    base = study.data["base"]
    fig.suptitle(
        f"{study.title} (dotted line: base config, {base['integrator']}, "
        f"{base['substeps']} sub-steps)"
    )
    return fig


def write_study_figures(studies: Any, directory: str | os.PathLike[str]) -> list[Path]:
    """Write ``study_<key>.png`` for every study of ``studies`` into ``directory``.

    Args:
        studies: A :class:`~fcc_pin.experiments.studies.Studies`.
        directory: Destination directory (created if needed).

    Returns:
        The PNG paths.
    """
    paths = [write_study_figure(study, directory) for study in studies.studies.values()]
    return [path for path in paths if path is not None]


def write_study_figure(study: Study, directory: str | os.PathLike[str]) -> Path | None:
    """Write ``study.figure_name`` into ``directory`` (created if needed).

    Returns:
        The PNG path, or ``None`` when the study has no figure (no rows).
    """
    from fcc_pin.report.plotting import save_figure

    fig = study_figure(study)
    return None if fig is None else save_figure(fig, Path(directory) / study.figure_name)
