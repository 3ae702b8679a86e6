"""The figure of ``fcc-pin stability``: FCC's stable region in the (η, L) plane.

:func:`region_figure` draws a :class:`~fcc_pin.experiments.analysis.findings.Region`
(computed by the stability analysis): the coarse grid of runs (stable ○, unstable ×
coloured by the criterion's reason), the bisected boundary η_max(L), FCC's bisected
L_max at the nominal η, TDC's L_max (the η → 0 limit) and the nominal point;
:func:`write_region_figure` saves it into a directory. The command's output directory
(its staging, the JSON and the table) is written by :func:`fcc_pin.pipeline.stability`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from fcc_pin.experiments.analysis.findings import Region

__all__ = ["FIGURE_NAME", "region_figure", "write_region_figure"]

REASON_COLORS = {"chatters": "#ff7f0e", "saturates": "#d62728", "diverged": "#7f0000"}
"""Marker colour per unstable reason."""

FIGURE_NAME = "stability_eta_L.png"
"""File name of the region figure."""


def region_figure(region: Region) -> Figure:
    """The (η, L) region figure: η in 1/s², the control period L in ms.

    Args:
        region: The coarse grid, its boundary and the L_max of TDC and FCC (s).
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


def write_region_figure(region: Region, directory: Path) -> Path:
    """Save the region figure as :data:`FIGURE_NAME` in ``directory``.

    Returns:
        The path written.
    """
    from fcc_pin.report.plotting import save_figure

    return save_figure(region_figure(region), directory / FIGURE_NAME)
