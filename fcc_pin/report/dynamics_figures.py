"""Figures of the transient, the convergence and the TDE error (pyplot-free PNGs).

- ``transient_<start>.png``: |e| over the first two reference cycles from that start,
  every scenario (columns) and joint (rows), log scale, with the settling band;
- ``convergence.png``: the RMS of e per reference cycle, per start and scenario;
- ``tde_error.png``: δ of eq. 14 for TDC and FCC, FCC's f and its residual δ − f
  around a velocity reversal under significant friction.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from fcc_pin.experiments.analysis.findings import BAND_RAD, TdeFigure, Transients
from fcc_pin.report.labels import controller_order, controller_style, scenario_title
from fcc_pin.report.plotting import block_max, figure_legend, new_figure, save_figure

__all__ = [
    "figure_convergence",
    "figure_tde_error",
    "figure_transient",
    "write_tde_error_figure",
    "write_transient_figures",
]


def figure_transient(
    transients: Transients, start: str, samples: Mapping[tuple[str, str, str], int]
) -> Figure:
    """Max |e| per 10 ms over the first two cycles from ``start`` (log), band dashed.

    Args:
        transients: The transient runs.
        start: The start drawn.
        samples: Per run, the logged samples of its first two reference cycles
            (``Findings.transient_samples``).
    """
    scenarios = transients.scenarios()
    names = controller_order({k[2] for k in transients.results})
    n = next(iter(transients.results.values())).n_joints
    fig = new_figure(4.0 * len(scenarios) + 1, 2.4 * n + 1.2, bottom=0.95, hspace=0.45)
    axes = fig.subplots(n, len(scenarios), squeeze=False, sharey=True)
    for c, scenario in enumerate(scenarios):
        for name in names:
            r = transients.results.get((start, scenario, name))
            if r is None:
                continue
            keep = slice(0, samples[(start, scenario, name)])
            st = controller_style(name, names)
            for j in range(n):
                tb, yb = block_max(r.t[keep], np.abs(r.error[keep, j]), 800)
                axes[j, c].plot(tb, np.maximum(yb, 1e-9), color=st["color"], ls=st["ls"],
                                lw=1.0, label=st["label"])  # fmt: skip
        for j in range(n):
            ax = axes[j, c]
            ax.axhline(BAND_RAD, color="k", ls="--", lw=0.8)
            ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
            ax.set_xlabel("time t (s)")
            if c == 0:
                ax.set_ylabel(f"joint {j + 1}: max |e| per 10 ms (rad)")
        axes[0, c].set_title(scenario_title(scenario), fontsize=10)
    fig.suptitle(f"Transient from the `{start}` start (dashed: settling band {BAND_RAD:g} rad)")
    figure_legend(fig, axes[0, 0], ncol=len(names))
    return fig


def figure_convergence(transients: Transients) -> Figure:
    """RMS of e per reference cycle (mean over joints, log), one panel per start."""
    starts = transients.starts()
    names = controller_order({k[2] for k in transients.results})
    markers = {"none": "o", "normal": "s", "significant": "^"}
    fig = new_figure(4.2 * len(starts) + 1, 4.8, bottom=1.5)
    axes = fig.subplots(1, len(starts), squeeze=False, sharey=True)[0]
    for ax, start in zip(axes, starts, strict=True):
        for scenario in transients.scenarios():
            for name in names:
                m = transients.metrics.get((start, scenario, name))
                if m is None:
                    continue
                st = controller_style(name, names)
                cycles = np.arange(1, m.cycle_rms.shape[0] + 1)
                ax.plot(cycles, m.cycle_rms.mean(axis=1), color=st["color"], ls=st["ls"],
                        marker=markers.get(scenario, "."), ms=4, lw=1.0,
                        label=f"{st['label']}, {scenario}")  # fmt: skip
        ax.set_yscale("log")
        ax.set_xlabel("reference cycle")
        ax.set_title(f"start `{start}`", fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("RMS of e over the cycle, mean of joints (rad)")
    fig.suptitle("Convergence: error per reference cycle")
    figure_legend(fig, axes[0], ncol=len(names))
    return fig


def figure_tde_error(series: TdeFigure) -> Figure:
    """δ (TDC, FCC), f and δ − f (FCC) on joint 1 around the last velocity reversal.

    Args:
        series: ``Findings.tde_figure``.
    """
    tdc, fcc, centre, scenario = series.tdc, series.fcc, series.centre, series.scenario
    keep = (tdc.t >= centre - 0.15) & (tdc.t <= centre + 0.25)
    fig = new_figure(10, 4.4, bottom=1.0)
    ax = fig.subplots()
    styles = (
        (tdc.t, tdc.delta, "TDC: δ", controller_style("tdc", ["tdc"])["color"], "-"),
        (fcc.t, fcc.delta, "FCC: δ", controller_style("fcc", ["fcc"])["color"], "-"),
        (fcc.t, fcc.f, "FCC: f", "#555555", "--"),
        (fcc.t, fcc.residual, "FCC: δ − f", "#2ca02c", "-"),
    )
    for t, y, label, color, ls in styles:
        ax.plot(t[keep], y[keep, 0], color=color, ls=ls, lw=1.0, label=label)
    ax.axvline(centre, color="k", lw=0.6, ls=":")
    ax.set_xlabel("time t (s); dotted: θ̇_d changes sign")
    ax.set_ylabel("joint 1 (rad/s²)")
    ax.grid(True, alpha=0.3)
    fig.suptitle(f"TDE error δ (eq. 14) and FCC's compensation f — {scenario_title(scenario)}")
    figure_legend(fig, ax, ncol=4)
    return fig


def write_transient_figures(
    transients: Transients,
    samples: Mapping[tuple[str, str, str], int],
    directory: str | os.PathLike[str],
) -> list[Path]:
    """Write ``transient_<start>.png`` per start and ``convergence.png`` (none without runs).

    Args:
        transients: The transient runs.
        samples: ``Findings.transient_samples``.
        directory: Output directory (created if missing).

    Returns:
        The PNG paths written.
    """
    directory = Path(directory)
    if not transients.results:
        return []
    paths = [
        save_figure(
            figure_transient(transients, start, samples), directory / f"transient_{start}.png"
        )
        for start in transients.starts()
    ]
    return paths + [save_figure(figure_convergence(transients), directory / "convergence.png")]


def write_tde_error_figure(
    series: TdeFigure | None, directory: str | os.PathLike[str]
) -> list[Path]:
    """Write ``tde_error.png`` when TDC and FCC ran under significant friction.

    Args:
        series: ``Findings.tde_figure``; ``None`` writes nothing.
        directory: Output directory (created if missing).

    Returns:
        The PNG path written, or none.
    """
    if series is None:
        return []
    return [save_figure(figure_tde_error(series), Path(directory) / "tde_error.png")]
