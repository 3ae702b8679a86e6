"""Figures of a sweep (``fcc-pin sweep``): heat map, lines or scatter of one metric.

:func:`sweep_figure` picks the figure from the sweep's shape:

- one swept key: the metric per joint against it (log axes when the values span
  decades), unstable points marked ✕ on the top edge;
- two grid keys: a heat map of the metric (log colour scale), unstable cells grey with
  a red ✕;
- more keys, or random/LHS samples: a scatter of the first two keys coloured by the
  metric (log scale), unstable points as red ✕.

A point is *unstable* when it diverged or failed, or when it clipped a torque at the
effort limit inside the metrics window (the studies' definition: a loop held only by
saturation is not a stable one). With ``--seeds`` the metric is the mean over the seeds
of a point, and the point is unstable when any seed is. Figures are written atomically.
"""

from __future__ import annotations

import io
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter

from fcc_pin.experiments.sweep.run import SweepRun
from fcc_pin.experiments.sweep.spec import SEED_KEY, key_unit
from fcc_pin.experiments.sweep.store import atomic_write
from fcc_pin.experiments.sweep.table import (
    check_metric,
    metric_base,
    metric_label,
    metric_value,
)
from fcc_pin.report.plotting import DPI, new_figure, spans_decades

__all__ = ["SweepPoints", "aggregate", "sweep_figure", "write_sweep_figures"]

UNSTABLE_LABEL = "unstable (diverged, error, or clipped in the metrics window)"

UNSTABLE = {"marker": "x", "color": "#d62728", "s": 46, "linewidths": 2.0, "zorder": 5}
JOINT_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf")


@dataclass(frozen=True)
class SweepPoints:
    """The sweep's points with the seeds aggregated.

    Attributes:
        keys: The swept keys (without ``sim.seed``).
        values: One tuple of key values per point.
        metric: The metric per point: mean over its seeds that finished (NaN if none).
        per_joint: The metric's base name per joint, shape ``(points, joints)``, mean
            over the finished seeds.
        unstable: Whether any seed of the point diverged, failed (or is pending) or
            clipped a torque inside the metrics window.
        seeds: Seeds per point.
    """

    keys: tuple[str, ...]
    values: list[tuple[Any, ...]]
    metric: np.ndarray
    per_joint: np.ndarray
    unstable: np.ndarray
    seeds: int


def _hashable(value: Any) -> Any:
    return json.dumps(value, sort_keys=True) if isinstance(value, (list, dict)) else value


def aggregate(run: SweepRun, metric: str) -> SweepPoints:
    """Group ``run``'s points over ``sim.seed`` (when replicated) and average the metric.

    Args:
        run: The sweep.
        metric: A ``--metric`` (see :func:`~fcc_pin.experiments.sweep.table.check_metric`).
    """
    check_metric(metric)
    keys = tuple(k for k in run.spec.keys if k != SEED_KEY)
    base_name = metric_base(metric)
    n_joints = max(
        (len(o.metrics.RMS) for o in run.outcomes.values() if o.metrics is not None), default=1
    )
    groups: dict[tuple[Any, ...], list[int]] = {}
    for point in run.points:
        groups.setdefault(tuple(_hashable(point.values[k]) for k in keys), []).append(point.index)
    values, means, joints, unstable = [], [], [], []
    for members in groups.values():
        outcomes = [run.outcomes.get(i) for i in members]
        finished = [o for o in outcomes if o is not None and o.ok]
        values.append(tuple(run.points[members[0]].values[k] for k in keys))
        clipped = any(sum(o.window_saturation) > 0 for o in finished)
        unstable.append(len(finished) < len(members) or clipped)
        means.append(_mean([metric_value(o, metric) for o in finished]))
        joints.append(
            [
                _mean([metric_value(o, f"{base_name}_j{j + 1}") for o in finished])
                for j in range(n_joints)
            ]
        )
    return SweepPoints(
        keys=keys,
        values=values,
        metric=np.array(means, dtype=float),
        per_joint=np.array(joints, dtype=float).reshape(len(values), n_joints),
        unstable=np.array(unstable, dtype=bool),
        seeds=run.spec.seeds or 1,
    )


def _mean(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def _label(key: str, run: SweepRun) -> str:
    unit = key_unit(key, run.base)
    return f"{key} ({unit})" if unit else key


def _levels(values: Sequence[Any]) -> dict[Any, Any]:
    """Distinct values in order of first appearance: hashable form → value."""
    levels: dict[Any, Any] = {}
    for value in values:
        levels.setdefault(_hashable(value), value)
    return levels


def _is_log(run: SweepRun, key: str, values: np.ndarray) -> bool:
    """Log axis: a ``log:`` grid or range; a list of values spanning decades."""
    for axis in run.spec.grid:
        if axis.key == key:
            return axis.kind == "log" or (axis.kind == "list" and spans_decades(values))
    for r in run.spec.random + run.spec.lhs:
        if r.key == key:
            return r.log
    return spans_decades(values)


def _colorbar(fig: Figure, mappable: Any, ax: Axes, metric: str) -> None:
    """A colour bar with a few plain tick labels (1, 2, 5 per decade on a log scale)."""
    bar = fig.colorbar(mappable, ax=ax, pad=0.03, label=metric_label(metric))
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


def _title(run: SweepRun, data: SweepPoints, what: str) -> str:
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


def _lines(run: SweepRun, data: SweepPoints, metric: str) -> Figure:
    fig = new_figure(7.0, 4.2, bottom=0.9)
    ax: Axes = fig.add_subplot(1, 1, 1)
    key = data.keys[0]
    raw = [v[0] for v in data.values]
    x = _numeric(raw)
    if x is None:
        x = np.arange(len(raw), dtype=float)
        ax.set_xticks(x, [_tick(v) for v in raw], rotation=30, ha="right")
    elif _is_log(run, key, x):
        ax.set_xscale("log")
    order = np.argsort(x, kind="stable")
    base_name = metric_base(metric)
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
    ax.set_xlabel(_label(key, run))
    ax.set_ylabel(metric_label(f"{base_name}_j1").replace("joint 1", "per joint"))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(_title(run, data, f"{base_name} per joint"), fontsize=10)
    return fig


def _heatmap(run: SweepRun, data: SweepPoints, metric: str) -> Figure:
    kx, ky = data.keys[1], data.keys[0]  # first grid key (slowest) on the y axis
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
    _colorbar(fig, image, ax, metric)
    rows, cols = np.nonzero(bad)
    if rows.size:
        ax.scatter(cols, rows, label=UNSTABLE_LABEL, **UNSTABLE)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, frameon=False)
    ax.set_xticks(np.arange(len(xs)), [_tick(v) for v in xs.values()])
    ax.set_yticks(np.arange(len(ys)), [_tick(v) for v in ys.values()])
    ax.tick_params(axis="x", labelrotation=30)
    ax.set_xlabel(_label(kx, run))
    ax.set_ylabel(_label(ky, run))
    ax.set_title(_title(run, data, metric_label(metric)), fontsize=10)
    return fig


def _axis_values(run: SweepRun, key: str, values: list[Any], ax: Axes, which: str) -> np.ndarray:
    x = _numeric(values)
    if x is not None:
        if _is_log(run, key, x):
            (ax.set_xscale if which == "x" else ax.set_yscale)("log")
        return x
    levels = list(_levels(values).items())
    (ax.set_xticks if which == "x" else ax.set_yticks)(
        np.arange(len(levels)), [_tick(v) for _h, v in levels]
    )
    order = [h for h, _v in levels]
    return np.array([order.index(_hashable(v)) for v in values], dtype=float)


def _scatter(run: SweepRun, data: SweepPoints, metric: str) -> Figure:
    fig = new_figure(7.5, 5.0, left=1.1, bottom=1.0, right=1.0)
    ax: Axes = fig.add_subplot(1, 1, 1)
    x = _axis_values(run, data.keys[0], [v[0] for v in data.values], ax, "x")
    y = _axis_values(run, data.keys[1], [v[1] for v in data.values], ax, "y")
    good = ~data.unstable & np.isfinite(data.metric) & (data.metric > 0)
    norm = _norm(data.metric[good])
    dots = ax.scatter(
        x[good], y[good], c=data.metric[good], cmap="viridis", norm=norm, s=28, edgecolors="none"
    )
    _colorbar(fig, dots, ax, metric)
    if data.unstable.any():
        ax.scatter(
            x[data.unstable], y[data.unstable], label=UNSTABLE_LABEL, **UNSTABLE
        )
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, frameon=False)
    ax.set_xlabel(_label(data.keys[0], run))
    ax.set_ylabel(_label(data.keys[1], run))
    more = f" (first 2 of {len(data.keys)} keys)" if len(data.keys) > 2 else ""
    ax.set_title(_title(run, data, metric_label(metric)) + more, fontsize=10)
    return fig


def sweep_figure(run: SweepRun, metric: str = "RMS") -> Figure | None:
    """The sweep's figure for ``metric`` (see the module docstring), or ``None`` if empty."""
    data = aggregate(run, metric)
    if not data.values or not data.keys:
        return None
    if len(data.keys) == 1:
        return _lines(run, data, metric)
    if len(data.keys) == 2 and len(run.spec.grid) == 2 and not run.spec.sampled:
        return _heatmap(run, data, metric)
    return _scatter(run, data, metric)


def write_sweep_figures(
    run: SweepRun, directory: str | os.PathLike[str], metric: str = "RMS"
) -> list[Path]:
    """Write ``sweep_<metric>.png`` into ``directory`` atomically.

    Returns:
        The paths written (empty when the sweep has nothing to draw).
    """
    fig = sweep_figure(run, metric)
    if fig is None:
        return []
    path = Path(directory) / f"sweep_{metric}.png"
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    fig.clear()
    atomic_write(path, buffer.getvalue())
    return [path]
