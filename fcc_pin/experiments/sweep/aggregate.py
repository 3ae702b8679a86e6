"""A sweep's figure data, computed before drawing: :func:`sweep_findings`.

The figure of ``fcc-pin sweep`` (:mod:`fcc_pin.report.sweep_figures`) draws a
:class:`SweepFindings` and computes nothing: here the points are grouped over
``sim.seed`` and their metric averaged, the unstable points found, and the axes' labels
(with units), scales and the figure's layout read from the sweep's spec.

A point is *unstable* when it diverged or failed, or when it clipped a torque at the
effort limit inside the metrics window (the studies' definition: a loop held only by
saturation is not a stable one). With ``--seeds`` the metric is the mean over the seeds
of a point that finished, and the point is unstable when any seed is.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from fcc_pin.experiments.sweep.spec import SEED_KEY, SweepSpec, key_unit
from fcc_pin.experiments.sweep.table import check_metric, metric_base, metric_label, metric_value

if TYPE_CHECKING:
    from fcc_pin.experiments.sweep.run import SweepRun

__all__ = ["Layout", "Scale", "SweepFindings", "sweep_findings"]

Layout = Literal["lines", "heatmap", "scatter"]
"""The figure of a sweep: one key's lines, two grid keys' heat map, or a scatter."""

Scale = Literal["log", "linear", "auto"]
"""A key's axis: log, linear, or log when its numeric values span decades."""


@dataclass(frozen=True)
class SweepFindings:
    """What the sweep's figure shows: the points with the seeds aggregated.

    Attributes:
        metric_name: The ``--metric`` drawn (e.g. ``RMS``, ``MAV_max``).
        metric_label: Its label with unit (colour bar, titles).
        base_name: The metric's per-joint base name (``RMS`` of ``RMS_max``).
        joint_label: The label of the base metric per joint, with unit (lines' y axis).
        keys: The swept keys (without ``sim.seed``).
        key_labels: Per key, ``key (unit)`` (or the key when it has no unit).
        key_scales: Per key, its axis scale (see :data:`Scale`).
        layout: The figure the sweep's shape calls for (see :data:`Layout`); ``None``
            when there is nothing to draw (no points or no keys).
        values: One tuple of key values per point, in order of first appearance.
        metric: The metric per point, in its unit: mean over the seeds that finished
            (NaN if none), shape ``(points,)``.
        per_joint: The base metric per joint, mean over the finished seeds, shape
            ``(points, joints)``.
        unstable: Whether any seed of the point diverged, failed (or is pending) or
            clipped a torque inside the metrics window, shape ``(points,)``.
        seeds: Seeds per point.
    """

    metric_name: str
    metric_label: str
    base_name: str
    joint_label: str
    keys: tuple[str, ...]
    key_labels: tuple[str, ...]
    key_scales: tuple[Scale, ...]
    layout: Layout | None
    values: tuple[tuple[Any, ...], ...]
    metric: np.ndarray
    per_joint: np.ndarray
    unstable: np.ndarray
    seeds: int


def _hashable(value: Any) -> Any:
    return json.dumps(value, sort_keys=True) if isinstance(value, (list, dict)) else value


def _mean(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def _scale(spec: SweepSpec, key: str) -> Scale:
    """A ``log:`` grid or range is log, a list of values is log if it spans decades."""
    for axis in spec.grid:
        if axis.key == key:
            if axis.kind == "log":
                return "log"
            return "auto" if axis.kind == "list" else "linear"
    for r in spec.random + spec.lhs:
        if r.key == key:
            return "log" if r.log else "linear"
    return "auto"


def _layout(spec: SweepSpec, keys: tuple[str, ...], n_points: int) -> Layout | None:
    if not n_points or not keys:
        return None
    if len(keys) == 1:
        return "lines"
    if len(keys) == 2 and len(spec.grid) == 2 and not spec.sampled:
        return "heatmap"
    return "scatter"


def sweep_findings(run: SweepRun, metric: str = "RMS") -> SweepFindings:
    """Group ``run``'s points over ``sim.seed`` (when replicated) and average ``metric``.

    Args:
        run: The sweep.
        metric: A ``--metric`` (see :func:`~fcc_pin.experiments.sweep.table.check_metric`).

    Raises:
        ConfigError: For an unknown metric.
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
    units = [key_unit(k, run.base) for k in keys]
    return SweepFindings(
        metric_name=metric,
        metric_label=metric_label(metric),
        base_name=base_name,
        joint_label=metric_label(f"{base_name}_j1").replace("joint 1", "per joint"),
        keys=keys,
        key_labels=tuple(f"{k} ({u})" if u else k for k, u in zip(keys, units, strict=True)),
        key_scales=tuple(_scale(run.spec, k) for k in keys),
        layout=_layout(run.spec, keys, len(values)),
        values=tuple(values),
        metric=np.array(means, dtype=float),
        per_joint=np.array(joints, dtype=float).reshape(len(values), n_joints),
        unstable=np.array(unstable, dtype=bool),
        seeds=run.spec.seeds or 1,
    )
