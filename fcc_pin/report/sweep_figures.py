"""Figures of a sweep (``fcc-pin sweep``): heat map, lines or scatter of one metric.

:func:`sweep_figure` draws a :class:`~fcc_pin.experiments.analysis.findings.SweepFindings`
(the points with the seeds aggregated, computed by
:func:`~fcc_pin.experiments.sweep.aggregate.sweep_findings`) in the layout it names:

- one swept key: the metric per joint against it (log axes when the values span
  decades), unstable points marked ✕ on the top edge;
- two grid keys: a heat map of the metric (log colour scale), unstable cells grey with
  a red ✕;
- more keys, or random/LHS samples: a scatter of the first two keys coloured by the
  metric (log scale), unstable points as red ✕.

A point is *unstable* when it diverged or failed, or when it clipped a torque at the
effort limit inside the metrics window. With ``--seeds`` the metric is the mean over the
seeds of a point, and the point is unstable when any seed is. Figures are written
atomically.
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter

from fcc_pin.atomic import atomic_write
from fcc_pin.experiments.analysis.findings import SweepFindings
from fcc_pin.report.plotting import DPI, new_figure, spans_decades

__all__ = ["sweep_figure", "write_sweep_figures"]

UNSTABLE_LABEL = "unstable (diverged, error, or clipped in the metrics window)"

UNSTABLE = {"marker": "x", "color": "#d62728", "s": 46, "linewidths": 2.0, "zorder": 5}
JOINT_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf")


def _hashable(value: Any) -> Any:
    """A list or dict value as its JSON text, to find it among the axis levels."""
    return json.dumps(value, sort_keys=True) if isinstance(value, (list, dict)) else value


def _levels(values: Sequence[Any]) -> dict[Any, Any]:
    """Distinct values in order of first appearance: hashable form → value."""
    levels: dict[Any, Any] = {}
    for value in values:
        levels.setdefault(_hashable(value), value)
    return levels


def _is_log(data: SweepFindings, index: int, values: np.ndarray) -> bool:
    """Log axis for key ``index``: its scale, or (``auto``) values spanning decades."""
    scale = data.key_scales[index]
    return scale == "log" or (scale == "auto" and spans_decades(values))


def _colorbar(fig: Figure, mappable: Any, ax: Axes, label: str) -> None:
    """A colour bar with a few plain tick labels (1, 2, 5 per decade on a log scale)."""
    bar = fig.colorbar(mappable, ax=ax, pad=0.03, label=label)
    if isinstance(mappable.norm, LogNorm):
        bar.ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        bar.ax.yaxis.set_major_formatter(FormatStrFormatter("%.2g"))
        bar.ax.yaxis.set_minor_formatter(NullFormatter())


def _numeric(values: Sequence[Any]) -> np.ndarray | None:
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=float)
    return None


def _tick(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.3g}"
    return value if isinstance(value, str) else json.dumps(value)


def _norm(values: np.ndarray) -> Normalize:
    good = values[np.isfinite(values) & (values > 0)]
    if good.size == 0:
        return Normalize(0.0, 1.0)
    lo, hi = float(good.min()), float(good.max())
    return LogNorm(lo, hi if hi > lo else lo * 10.0)


def _title(data: SweepFindings, what: str) -> str:
    seeds = f", mean over {data.seeds} seeds" if data.seeds > 1 else ""
    bad = int(data.unstable.sum())
    return f"{what}: {len(data.values)} points{seeds}, {bad} unstable (✕)"


def _fit_x(ax: Axes, x: np.ndarray) -> None:
    """X limits around every point, stable or not (4 % margins, in log space if log)."""
    lo, hi = float(np.min(x)), float(np.max(x))
    if not hi > lo:
        return
    if ax.get_xscale() == "log":
        pad = (hi / lo) ** 0.04
        ax.set_xlim(lo / pad, hi * pad)
    else:
        pad = 0.04 * (hi - lo)
        ax.set_xlim(lo - pad, hi + pad)


def _lines(data: SweepFindings) -> Figure:
    fig = new_figure(7.0, 4.2, bottom=0.9)
    ax: Axes = fig.add_subplot(1, 1, 1)
    raw = [v[0] for v in data.values]
    x = _numeric(raw)
    if x is None:
        x = np.arange(len(raw), dtype=float)
        ax.set_xticks(x, [_tick(v) for v in raw], rotation=30, ha="right")
    elif _is_log(data, 0, x):
        ax.set_xscale("log")
    order = np.argsort(x, kind="stable")
    for j in range(data.per_joint.shape[1]):
        y = data.per_joint[order, j]
        ax.plot(
            x[order],
            y,
            marker="o",
            ms=4,
            color=JOINT_COLORS[j % len(JOINT_COLORS)],
            label=f"joint {j + 1}",
        )
    if spans_decades(data.per_joint.ravel()):
        ax.set_yscale("log")
    if data.unstable.any():
        ax.scatter(
            x[data.unstable],
            np.ones(int(data.unstable.sum())),
            transform=ax.get_xaxis_transform(),
            clip_on=False,
            label=UNSTABLE_LABEL,
            **UNSTABLE,
        )
    _fit_x(ax, x)
    ax.set_xlabel(data.key_labels[0])
    ax.set_ylabel(data.joint_label)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(_title(data, f"{data.base_name} per joint"), fontsize=10)
    return fig


def _heatmap(data: SweepFindings) -> Figure:
    # the first grid key (slowest) on the y axis
    xs = _levels([v[1] for v in data.values])
    ys = _levels([v[0] for v in data.values])
    grid = np.full((len(ys), len(xs)), np.nan)
    bad = np.zeros_like(grid, dtype=bool)
    for value, m, u in zip(data.values, data.metric, data.unstable, strict=True):
        i, j = list(ys).index(_hashable(value[0])), list(xs).index(_hashable(value[1]))
        grid[i, j], bad[i, j] = m, u
    fig = new_figure(7.5, 5.0, left=1.1, bottom=1.0, right=1.0)
    ax: Axes = fig.add_subplot(1, 1, 1)
    norm = _norm(grid[~bad])
    shown = np.ma.masked_where(bad | ~np.isfinite(grid) | (grid <= 0), grid)
    ax.set_facecolor("#bdbdbd")
    image = ax.imshow(shown, origin="lower", aspect="auto", cmap="viridis", norm=norm)
    _colorbar(fig, image, ax, data.metric_label)
    rows, cols = np.nonzero(bad)
    if rows.size:
        ax.scatter(cols, rows, label=UNSTABLE_LABEL, **UNSTABLE)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, frameon=False)
    ax.set_xticks(np.arange(len(xs)), [_tick(v) for v in xs.values()])
    ax.set_yticks(np.arange(len(ys)), [_tick(v) for v in ys.values()])
    ax.tick_params(axis="x", labelrotation=30)
    ax.set_xlabel(data.key_labels[1])
    ax.set_ylabel(data.key_labels[0])
    ax.set_title(_title(data, data.metric_label), fontsize=10)
    return fig


def _axis_values(data: SweepFindings, index: int, ax: Axes, which: str) -> np.ndarray:
    values = [v[index] for v in data.values]
    x = _numeric(values)
    if x is not None:
        if _is_log(data, index, x):
            (ax.set_xscale if which == "x" else ax.set_yscale)("log")
        return x
    levels = list(_levels(values).items())
    (ax.set_xticks if which == "x" else ax.set_yticks)(
        np.arange(len(levels)), [_tick(v) for _h, v in levels]
    )
    order = [h for h, _v in levels]
    return np.array([order.index(_hashable(v)) for v in values], dtype=float)


def _scatter(data: SweepFindings) -> Figure:
    fig = new_figure(7.5, 5.0, left=1.1, bottom=1.0, right=1.0)
    ax: Axes = fig.add_subplot(1, 1, 1)
    x = _axis_values(data, 0, ax, "x")
    y = _axis_values(data, 1, ax, "y")
    good = ~data.unstable & np.isfinite(data.metric) & (data.metric > 0)
    norm = _norm(data.metric[good])
    dots = ax.scatter(
        x[good], y[good], c=data.metric[good], cmap="viridis", norm=norm, s=28, edgecolors="none"
    )
    _colorbar(fig, dots, ax, data.metric_label)
    if data.unstable.any():
        ax.scatter(x[data.unstable], y[data.unstable], label=UNSTABLE_LABEL, **UNSTABLE)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, frameon=False)
    ax.set_xlabel(data.key_labels[0])
    ax.set_ylabel(data.key_labels[1])
    more = f" (first 2 of {len(data.keys)} keys)" if len(data.keys) > 2 else ""
    ax.set_title(_title(data, data.metric_label) + more, fontsize=10)
    return fig


def sweep_figure(data: SweepFindings) -> Figure | None:
    """The sweep's figure in ``data.layout`` (see the module docstring), ``None`` if empty."""
    if data.layout == "lines":
        return _lines(data)
    if data.layout == "heatmap":
        return _heatmap(data)
    if data.layout == "scatter":
        return _scatter(data)
    return None


def write_sweep_figures(data: SweepFindings, directory: str | os.PathLike[str]) -> list[Path]:
    """Write ``sweep_<metric>.png`` into ``directory`` atomically.

    Returns:
        The paths written (empty when the sweep has nothing to draw).
    """
    fig = sweep_figure(data)
    if fig is None:
        return []
    path = Path(directory) / f"sweep_{data.metric_name}.png"
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    fig.clear()
    atomic_write(path, buffer.getvalue())
    return [path]
