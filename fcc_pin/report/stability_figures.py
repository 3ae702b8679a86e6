"""The figure of ``fcc-pin stability``: FCC's stable region in the (η, L) plane.

:func:`region_figure` draws the coarse grid of runs (stable ○, unstable × coloured by
the criterion's reason), the bisected boundary η_max(L), FCC's bisected L_max at the
nominal η, TDC's L_max (the η → 0 limit) and the nominal point;
:func:`write_stability_output` writes the figure, the JSON and the table into a
directory atomically (a staging directory renamed when complete).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["check_output", "region_figure", "write_stability_output"]

REASON_COLORS = {"chatters": "#ff7f0e", "saturates": "#d62728", "diverged": "#7f0000"}
"""Marker colour per unstable reason."""

FIGURE_NAME = "stability_eta_L.png"
"""File name of the region figure."""


def region_figure(region: Any) -> Any:
    """The (η, L) region figure (:class:`matplotlib.figure.Figure`).

    Args:
        region: A :class:`~fcc_pin.experiments.stability.region.Region`.
    """
    from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter

    from fcc_pin.report.plotting import new_figure

    fig = new_figure(8.6, 4.6, left=0.9, right=2.9, top=0.5, bottom=0.7)
    ax = fig.add_subplot(1, 1, 1)
    etas = np.asarray(region.etas, dtype=float)
    periods_ms = np.asarray(region.periods, dtype=float) * 1e3
    stable = np.asarray(region.stable, dtype=bool)
    for i, L in enumerate(periods_ms):
        for j, eta in enumerate(etas):
            if stable[i, j]:
                ax.plot(eta, L, "o", mfc="none", mec="#2ca02c", ms=7, mew=1.5)
            else:
                color = REASON_COLORS.get(region.reasons[i][j], "#d62728")
                ax.plot(eta, L, "x", color=color, ms=7, mew=2)
    found = [(b, L) for b, L in zip(region.boundary, periods_ms, strict=True) if b is not None]
    if found:
        b, L = np.array(found).T
        ax.plot(b, L, "-", color="k", lw=1.5, marker="s", ms=4, label="bisected η_max(L)")
    if region.tdc_L_max is not None:
        ax.axhline(region.tdc_L_max * 1e3, color="#1f77b4", ls="--", lw=1,
                   label=f"TDC L_max (η → 0): {region.tdc_L_max * 1e3:.3g} ms")  # fmt: skip
    eta0, L0 = region.nominal
    if eta0 > 0:
        ax.plot(eta0, L0 * 1e3, "*", color="#9467bd", ms=12, label="nominal (η, L)")
        if region.fcc_L_max is not None:
            label = f"FCC L_max at nominal η: {region.fcc_L_max * 1e3:.3g} ms"
            ax.plot(eta0, region.fcc_L_max * 1e3, "^", color="k", ms=7, label=label)
    for reason, color in REASON_COLORS.items():
        if any(reason == r for row in region.reasons for r in row):
            ax.plot([], [], "x", color=color, mew=2, label=f"unstable: {reason}")
    ax.plot([], [], "o", mfc="none", mec="#2ca02c", mew=1.5, label="stable")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("adaptation rate η (1/s²)")
    ax.set_ylabel("control period L (ms)")
    ax.set_title(f"FCC stable region, s_max = {region.s_max:g} rad/s", fontsize=10)
    ax.yaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    return fig


def check_output(directory: str | os.PathLike[str], force: bool) -> None:
    """Refuse a non-empty ``directory`` without ``force`` (before any run is started).

    Raises:
        OutputExistsError: When ``directory`` exists, is not an empty directory and
            ``force`` is off.
    """
    from fcc_pin.errors import OutputExistsError

    target = Path(directory)
    if force or not target.exists():
        return
    if not target.is_dir() or any(target.iterdir()):
        raise OutputExistsError(
            f"--out {str(target)!r}: already exists and is not empty; "
            "choose another directory or pass --force to replace it"
        )


def write_stability_output(
    report: Any, directory: str | os.PathLike[str], force: bool = False
) -> list[Path]:
    """Write ``stability.json``, ``table.txt`` and the region figure atomically.

    Everything goes into a staging directory next to ``directory``, which replaces it
    only when complete; on any error nothing is left half-written.

    Args:
        report: A :class:`~fcc_pin.experiments.stability.boundaries.StabilityReport`.
        directory: Destination directory.
        force: Replace an existing non-empty ``directory``.

    Returns:
        The written paths (inside ``directory``).

    Raises:
        OutputExistsError: When ``directory`` is not empty and ``force`` is off.
    """
    from fcc_pin.experiments.output import staged_output
    from fcc_pin.experiments.stability.table import format_table
    from fcc_pin.report.plotting import save_figure

    names = ["stability.json", "table.txt"]
    with staged_output(directory, force) as staging:
        (staging / "stability.json").write_text(json.dumps(report.to_json(), indent=2) + "\n")
        (staging / "table.txt").write_text(format_table(report) + "\n")
        if report.region is not None:
            save_figure(region_figure(report.region), staging / FIGURE_NAME)
            names.append(FIGURE_NAME)
    return [Path(directory) / name for name in names]
