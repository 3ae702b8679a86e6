"""Figures of the paper's Section 4, drawn from a reproduction's runs and findings.

Per scenario (paper figure numbers in brackets; Fig. 14 is the paper's box plot):

========================= =========================================================
``<scenario>_tracking``   q and q_d per joint vs t, with a zoom on the last peak
                          (Figs. 2 / 6 / 10)
``<scenario>_error``      e = q_d − q per joint vs t, linear and |e| on a log scale
                          (Figs. 3 / 7 / 11)
``<scenario>_control``    applied torque u per joint vs t, with a zoom (Figs. 4 / 8 / 12)
``<scenario>_metrics``    MAV / RMS / Var over the metrics window per joint and
                          controller (Figs. 5 / 9 / 13)
``<scenario>_boxplot``    distribution of e over the metrics window (the last three
                          cycles) per joint and controller (Fig. 14)
========================= =========================================================

and across scenarios ``improvement_vs_paper`` (FCC's variance improvement over TDC,
ours next to the paper's) and ``rms_vs_friction``.

Every figure is a :class:`matplotlib.figure.Figure` rendered by the Agg canvas: no
pyplot, no global state. Lines are decimated (min/max per pixel column) so plotting
stays fast; box plots and metrics use every sample of the metrics window.

The figure functions and writers live here; the labels, colours and captions come from
:mod:`fcc_pin.report.labels` and the matplotlib plumbing from :mod:`fcc_pin.report.plotting`
(both re-exported, so ``from fcc_pin.report.figures import new_figure`` keeps working).
Every figure of the report is written through :func:`fcc_pin.report.render.write_figures`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from fcc_pin.experiments.analysis.findings import (
    PAPER,
    SCENARIOS,
    Metrics,
    Reproduction,
    window_slice,
)
from fcc_pin.loop.result import Result
from fcc_pin.loop.trajectory import make_trajectory
from fcc_pin.report.labels import (
    CONTROLLER_STYLES,
    FIGURE_KINDS,
    KIND_TITLES,
    PAPER_FIGURES,
    caption_for,
    controller_label,
    controller_order,
    controller_style,
    scenario_title,
)
from fcc_pin.report.plotting import (
    DPI,
    LINE_POINTS,
    block_max,
    decimate_minmax,
    figure_legend,
    new_figure,
    save_figure,
    spans_decades,
)

__all__ = [
    "CONTROLLER_STYLES",
    "DPI",
    "FIGURE_KINDS",
    "LINE_POINTS",
    "PAPER_FIGURES",
    "caption_for",
    "controller_label",
    "controller_order",
    "decimate_minmax",
    "figure_boxplot",
    "figure_control",
    "figure_error",
    "figure_improvement_vs_paper",
    "figure_metrics",
    "figure_rms_vs_friction",
    "figure_tracking",
    "new_figure",
    "save_figure",
    "scenario_title",
    "write_scenario_figures",
    "write_summary_figures",
]


# ----------------------------------------------------------------------------- helpers


def _zoom_window(result: Result) -> tuple[float, float]:
    """A 0.5-s window centred on the last positive peak of joint 1's reference (s)."""
    q_d = result.q_des[:, 0]
    period = make_trajectory(result.config.trajectory, result.n_joints).period
    n_last = min(q_d.shape[0], max(3, int(round(period / result.config.sim.period))))
    k = q_d.shape[0] - n_last + int(np.argmax(q_d[-n_last:]))
    t_peak = float(result.t[k])
    half = min(0.25, 0.5 * float(result.t[-1]))
    lo = max(float(result.t[0]), t_peak - half)
    return lo, min(float(result.t[-1]), lo + 2 * half)


def _window_span(ax: Axes, result: Result, start: float) -> None:
    """Shade the metrics window from ``start`` (s) to the run's end."""
    ax.axvspan(start, result.t[-1], color="0.92", zorder=0, lw=0)


def _zorders(results: Mapping[str, Result], names: Sequence[str]) -> dict[str, float]:
    """Drawing order: the largest RMS error at the bottom, the smallest on top."""
    rms = {n: float(np.sqrt(np.mean(results[n].error ** 2))) for n in names}
    ranked = sorted(names, key=lambda n: -rms[n] if np.isfinite(rms[n]) else -np.inf)
    return {n: 2.0 + 0.1 * i for i, n in enumerate(ranked)}


def _joint_name(j: int) -> str:
    """``"joint 1"`` for ``j = 0``."""
    return f"joint {j + 1}"


# ----------------------------------------------------------------------------- figures


def figure_tracking(results: Mapping[str, Result], scenario: str) -> Figure:
    """Position tracking (paper Figs. 2/6/10): q_d and q per joint, plus a zoom.

    Args:
        results: ``reproduction.results[scenario]`` (controller → result).
        scenario: Scenario name, for the title.
    """
    names = controller_order(results)
    first = results[names[0]]
    n = first.n_joints
    order = _zorders(results, names)
    fig = new_figure(11, 2.6 * n + 0.8, left=0.75, bottom=0.95, wspace=0.18, hspace=0.55)
    axes = fig.subplots(n, 2, squeeze=False, width_ratios=(3, 1))
    z0, z1 = _zoom_window(first)
    for j in range(n):
        for col, ax in enumerate(axes[j]):
            sl = slice(None) if col == 0 else (first.t >= z0) & (first.t <= z1)
            ax.plot(
                first.t[sl],
                first.q_des[sl, j],
                color="k",
                ls="--",
                lw=1.6,
                label="desired q_d",
                zorder=5,
            )
            for name in names:
                r = results[name]
                st = controller_style(name, names)
                mask = slice(None) if col == 0 else (r.t >= z0) & (r.t <= z1)
                t, y = decimate_minmax(r.t[mask], r.q[mask, j])
                ax.plot(
                    t,
                    y,
                    color=st["color"],
                    ls=st["ls"],
                    lw=1.0,
                    label=st["label"],
                    zorder=order[name],
                )
            ax.grid(True, alpha=0.3)
            ax.set_xlabel("time t (s)")
        axes[j, 0].set_ylabel(f"{_joint_name(j)}: q (rad)")
        axes[j, 0].set_title(f"{_joint_name(j)}", fontsize=10, loc="left")
        axes[j, 1].set_title(f"zoom {z0:.2f}–{z1:.2f} s", fontsize=10, loc="left")
        axes[j, 1].ticklabel_format(axis="y", useOffset=False)
    fig.suptitle(f"{KIND_TITLES['tracking']} — {scenario_title(scenario)}")
    figure_legend(fig, axes[0, 0], ncol=len(names) + 1)
    return fig


def figure_error(
    results: Mapping[str, Result], scenario: str, window_starts: Mapping[str, float]
) -> Figure:
    """Tracking error (paper Figs. 3/7/11): e(t) linear and max|e| per block, log scale.

    Args:
        results: Controller → run of ``scenario``.
        scenario: Scenario name (the title).
        window_starts: Controller → the first logged time in its metrics window (s),
            ``Findings.window_starts``; the shaded band is the first controller's window.
    """
    names = controller_order(results)
    first = results[names[0]]
    n = first.n_joints
    order = _zorders(results, names)
    fig = new_figure(11, 2.6 * n + 0.8, left=0.8, bottom=0.95, wspace=0.25, hspace=0.55)
    axes = fig.subplots(n, 2, squeeze=False)
    for j in range(n):
        lin, log = axes[j]
        for ax in (lin, log):
            _window_span(ax, first, window_starts[names[0]])
        for name in names:
            r = results[name]
            st = controller_style(name, names)
            t, y = decimate_minmax(r.t, r.error[:, j])
            lin.plot(
                t, y, color=st["color"], ls=st["ls"], lw=0.9, label=st["label"], zorder=order[name]
            )
            tb, yb = block_max(r.t, np.abs(r.error[:, j]))
            log.plot(
                tb,
                np.maximum(yb, 1e-16),
                color=st["color"],
                ls=st["ls"],
                lw=1.0,
                label=st["label"],
                zorder=order[name],
            )
        lin.set_ylabel(f"{_joint_name(j)}: e = q_d − q (rad)")
        log.set_ylabel(
            f"{_joint_name(j)}: max |e| per {first.t[-1] / LINE_POINTS * 1e3:.0f} ms (rad)"
        )
        log.set_yscale("log")
        for ax in (lin, log):
            ax.grid(True, alpha=0.3)
            ax.set_xlabel("time t (s)")
    axes[0, 0].set_title("error (linear)", fontsize=10, loc="left")
    axes[0, 1].set_title("error envelope (log); grey: metrics window", fontsize=10, loc="left")
    fig.suptitle(f"{KIND_TITLES['error']} — {scenario_title(scenario)}")
    figure_legend(fig, axes[0, 0], ncol=len(names))
    return fig


def figure_control(results: Mapping[str, Result], scenario: str) -> Figure:
    """Control input (paper Figs. 4/8/12): the applied torque u per joint, plus a zoom."""
    names = controller_order(results)
    first = results[names[0]]
    n = first.n_joints
    order = _zorders(results, names)
    fig = new_figure(11, 2.6 * n + 0.8, left=0.75, bottom=0.95, wspace=0.18, hspace=0.55)
    axes = fig.subplots(n, 2, squeeze=False, width_ratios=(3, 1))
    z0, z1 = _zoom_window(first)
    for j in range(n):
        for col, ax in enumerate(axes[j]):
            for name in names:
                r = results[name]
                st = controller_style(name, names)
                mask = slice(None) if col == 0 else (r.t >= z0) & (r.t <= z1)
                t, y = decimate_minmax(r.t[mask], r.u[mask, j])
                ax.plot(
                    t,
                    y,
                    color=st["color"],
                    ls=st["ls"],
                    lw=0.9,
                    label=st["label"],
                    zorder=order[name],
                )
            ax.grid(True, alpha=0.3)
            ax.set_xlabel("time t (s)")
        axes[j, 0].set_ylabel(f"{_joint_name(j)}: u (N·m)")
        axes[j, 0].set_title(_joint_name(j), fontsize=10, loc="left")
        axes[j, 1].set_title(f"zoom {z0:.2f}–{z1:.2f} s", fontsize=10, loc="left")
    fig.suptitle(f"{KIND_TITLES['control']} — {scenario_title(scenario)}")
    figure_legend(fig, axes[0, 0], ncol=len(names))
    return fig


def figure_metrics(metrics: Mapping[str, Metrics], scenario: str) -> Figure:
    """Bar charts of MAV, RMS and Var per joint and controller (paper Figs. 5/9/13).

    The y axis is logarithmic when the values of a panel span more than 30×.

    Args:
        metrics: ``reproduction.metrics[scenario]`` (controller → metrics).
        scenario: Scenario name, for the title.
    """
    names = controller_order(metrics)
    n = len(next(iter(metrics.values())).RMS)
    fig = new_figure(12, 4.2, left=0.75, right=0.1, top=0.65, bottom=0.75, wspace=0.32)
    axes = fig.subplots(1, 3)
    width = 0.8 / len(names)
    x = np.arange(n)
    window = next(iter(metrics.values())).window
    for ax, (field, unit) in zip(
        axes, (("MAV", "rad"), ("RMS", "rad"), ("Var", "rad²")), strict=True
    ):
        values = np.array([getattr(metrics[name], field) for name in names], dtype=float)
        log = spans_decades(values)
        for i, name in enumerate(names):
            st = controller_style(name, names)
            bars = ax.bar(
                x + (i - (len(names) - 1) / 2) * width,
                values[i],
                width,
                color=st["color"],
                label=st["label"],
            )
            ax.bar_label(bars, fmt="%.1e", rotation=90, fontsize=6, padding=2)
        if log:
            ax.set_yscale("log")
            positive = values[values > 0]
            if positive.size:
                ax.set_ylim(positive.min() / 3, positive.max() * 30)
        else:
            ax.set_ylim(0, np.nanmax(values) * 1.35 if np.nanmax(values) > 0 else 1)
        ax.set_xticks(x, [_joint_name(j) for j in range(n)])
        ax.set_ylabel(f"{field} ({unit})" + (", log scale" if log else ""))
        ax.set_title(field, fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(
        f"{KIND_TITLES['metrics']} ({window[0]:.1f}–{window[1]:.1f} s) — {scenario_title(scenario)}"
    )
    figure_legend(fig, axes[0], ncol=len(names))
    return fig


def figure_boxplot(results: Mapping[str, Result], scenario: str) -> Figure:
    """Box plots of e over the metrics window per joint and controller (paper Fig. 14).

    The window is the last three cycles, where the paper computes its indices; the start
    transient is left out. Left: e (rad), linear, as in the paper (whiskers: 1.5·IQR,
    our rule: the paper states none; dots: outliers).
    Right: |e| on a log scale (whiskers: 1st/99th percentiles), which keeps controllers
    whose errors differ by decades readable. Boxes: quartiles; solid line: median;
    dashed line: mean.
    """
    names = controller_order(results)
    n = results[names[0]].n_joints
    data, labels, colors = [], [], []
    for name in names:
        st = controller_style(name, names)
        for j in range(n):
            data.append(results[name].error[window_slice(results[name]), j])
            labels.append(f"{st['label']} {j + 1}")
            colors.append(st["color"])
    n_samples = data[0].shape[0]
    fig = new_figure(max(8.0, 1.1 * len(data) + 2), 4.6, bottom=0.85, wspace=0.18)
    lin, log = fig.subplots(1, 2)
    flier = {"marker": ".", "markersize": 1.5, "alpha": 0.4, "rasterized": True}
    absolute = [np.abs(d) for d in data]
    for ax, values, whis in ((lin, data, 1.5), (log, absolute, (1.0, 99.0))):
        box = ax.boxplot(
            values,
            tick_labels=labels,
            showmeans=True,
            meanline=True,
            whis=whis,
            patch_artist=True,
            flierprops=flier,
            showfliers=ax is lin,
            medianprops={"color": "k"},
            meanprops={"color": "k", "ls": "--"},
        )
        for patch, color in zip(box["boxes"], colors, strict=True):
            patch.set_facecolor(color)
            patch.set_alpha(0.55)
        for fl, color in zip(box["fliers"], colors, strict=False):
            fl.set_markeredgecolor(color)
        ax.tick_params(axis="x", labelrotation=45)
        ax.grid(True, axis="y", alpha=0.3)
    lin.set_ylabel("e = q_d − q (rad)")
    lin.set_title(
        "error (linear, as in the paper's Fig. 14; whiskers 1.5·IQR, ours)", fontsize=10, loc="left"
    )
    log.set_yscale("log")
    floor = [np.percentile(a, 1.0) for a in absolute]
    floor = [f for f in floor if f > 0]
    top = max(float(np.max(a)) for a in absolute)
    if floor and top > 0:
        log.set_ylim(min(floor) / 3, top * 3)
    log.set_ylabel("|e| (rad), log scale")
    log.set_title("|error| (log; whiskers: 1st and 99th percentiles)", fontsize=10, loc="left")
    fig.suptitle(f"{KIND_TITLES['boxplot']} ({n_samples} per box) — {scenario_title(scenario)}")
    return fig


def figure_improvement_vs_paper(
    gains: Mapping[str, Sequence[float]], paper: Mapping[str, Sequence[float]]
) -> Figure | None:
    """FCC's variance improvement over TDC per scenario and joint, ours vs the paper's.

    Args:
        gains: Ours, scenario → per-joint % (``Findings.gains``).
        paper: ``PAPER["improvement_var_pct"]`` (scenario → per-joint %).

    Returns:
        The figure, or ``None`` when no scenario has both TDC and FCC.
    """
    if not gains:
        return None
    n = len(next(iter(gains.values())))
    fig = new_figure(8, 4.2, bottom=0.7)
    ax = fig.subplots()
    labels, ours, theirs = [], [], []
    for s, gain in gains.items():
        for j in range(n):
            labels.append(f"{s}\n{_joint_name(j)}")
            ours.append(float(gain[j]))
            ref = paper.get(s, [])
            theirs.append(float(ref[j]) if j < len(ref) and ref[j] is not None else np.nan)
    x = np.arange(len(labels))
    b1 = ax.bar(x - 0.2, ours, 0.4, color=CONTROLLER_STYLES["fcc"]["color"], label="ours")
    b2 = ax.bar(x + 0.2, theirs, 0.4, color="0.55", label="paper")
    ax.bar_label(b1, fmt="%.2f", fontsize=7, padding=2)
    ax.bar_label(b2, fmt="%.2f", fontsize=7, padding=2)
    low = min(0.0, np.nanmin(ours + theirs))
    ax.set_ylim(low, 122)
    ax.set_xticks(x, labels)
    ax.set_ylabel("FCC variance improvement over TDC (%)")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(loc="upper center", ncol=2, frameon=False)
    fig.suptitle("Remark 4's improvement (Var_TDC − Var_FCC)/Var_TDC: ours vs the paper's")
    return fig


def figure_rms_vs_friction(
    metrics: Mapping[str, Mapping[str, Metrics]], friction: Mapping[str, float]
) -> Figure:
    """RMS error per joint vs the friction level Fv = Fc, one line per controller (log y).

    Args:
        metrics: ``reproduction.metrics``.
        friction: Scenario → friction level (``paper.SCENARIOS``); unknown
            scenarios are placed by their order.
    """
    scenarios = list(metrics)
    level = [friction.get(s, float(i)) for i, s in enumerate(scenarios)]
    names = controller_order(n for by in metrics.values() for n in by)
    n = len(next(iter(next(iter(metrics.values())).values())).RMS)
    fig = new_figure(10, 4.2, bottom=1.3, wspace=0.3)
    axes = fig.subplots(1, n, squeeze=False)[0]
    for j, ax in enumerate(axes):
        for name in names:
            st = controller_style(name, names)
            xs = [lv for lv, s in zip(level, scenarios, strict=True) if name in metrics[s]]
            ys = [metrics[s][name].RMS[j] for s in scenarios if name in metrics[s]]
            ax.plot(xs, ys, marker="o", color=st["color"], ls=st["ls"], label=st["label"])
        ax.set_yscale("log")
        ax.set_xmargin(0.12)
        ax.set_xticks(level, [f"{s}\n({lv:g})" for s, lv in zip(scenarios, level, strict=True)])
        ax.set_xlabel("scenario (Fv = Fc, N·m·s/rad and N·m)")
        ax.set_ylabel(f"{_joint_name(j)}: RMS error (rad), log scale")
        ax.grid(True, alpha=0.3)
    fig.suptitle("RMS tracking error over the metrics window vs friction level")
    figure_legend(fig, axes[0], ncol=len(names))
    return fig


# ----------------------------------------------------------------------------- writers

_SCENARIO_FIGURES: dict[str, Callable[[Reproduction, str, Mapping[str, float]], Figure]] = {
    "tracking": lambda rep, s, w: figure_tracking(rep.results[s], s),
    "error": lambda rep, s, w: figure_error(rep.results[s], s, w),
    "control": lambda rep, s, w: figure_control(rep.results[s], s),
    "metrics": lambda rep, s, w: figure_metrics(rep.metrics[s], s),
    "boxplot": lambda rep, s, w: figure_boxplot(rep.results[s], s),
}


def write_scenario_figures(
    reproduction: Reproduction,
    scenario: str,
    directory: str | os.PathLike[str],
    window_starts: Mapping[str, float],
    kinds: Sequence[str] = FIGURE_KINDS,
) -> list[Path]:
    """Write one scenario's figures as ``<directory>/<scenario>_<kind>.png``.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction` holding
            ``results[scenario]`` and ``metrics[scenario]`` (any set of controllers).
        scenario: Scenario name.
        directory: Output directory (created if missing).
        window_starts: Controller → the first logged time of its metrics window (s),
            shaded by the ``error`` kind (``Findings.window_starts`` of the scenario).
        kinds: Subset of :data:`FIGURE_KINDS`.

    Returns:
        The PNG paths, in ``kinds`` order.
    """
    directory = Path(directory)
    paths = []
    for kind in kinds:
        fig = _SCENARIO_FIGURES[kind](reproduction, scenario, window_starts)
        paths.append(save_figure(fig, directory / f"{scenario}_{kind}.png"))
    return paths


def write_summary_figures(
    metrics: Mapping[str, Mapping[str, Metrics]],
    gains: Mapping[str, Sequence[float]],
    directory: str | os.PathLike[str],
) -> list[Path]:
    """Write the cross-scenario figures, drawn from the metrics and FCC's gains alone.

    ``improvement_vs_paper.png`` (when TDC and FCC ran) and ``rms_vs_friction.png``.

    Args:
        metrics: ``reproduction.metrics``.
        gains: FCC's variance improvement over TDC (``Findings.gains``).
        directory: Output directory (created if missing).

    Returns:
        The PNG paths written.
    """
    directory = Path(directory)
    paths: list[Path] = []
    fig = figure_improvement_vs_paper(gains, PAPER["improvement_var_pct"])
    if fig is not None:
        paths.append(save_figure(fig, directory / "improvement_vs_paper.png"))
    fig = figure_rms_vs_friction(metrics, SCENARIOS)
    return paths + [save_figure(fig, directory / "rms_vs_friction.png")]
