"""The sweep's table: one row per point, and the metric a figure colours.

Columns of ``sweep.csv``: ``index``, one per swept key, ``seed``, ``status``,
``message``, then per joint k (1-based, in the robot's joint order) ``RMS_jk``,
``MAV_jk`` (rad), ``Var_jk`` (rad²), ``max_u_jk`` (N·m), ``mean_du_jk`` (N·m per
sample), ``saturation_jk`` and ``window_saturation_jk`` (samples), then
``diverged_at`` (s) and ``wall_time`` (s). Floats are written with ``repr`` so they
read back bit for bit.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

from fcc_pin.config import RunConfig
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.sweep.spec import SEED_KEY, Point, SweepSpec
from fcc_pin.runs.outcome import RunOutcome

__all__ = [
    "METRICS",
    "METRIC_UNITS",
    "check_metric",
    "metric_base",
    "metric_label",
    "metric_value",
    "table_columns",
    "table_rows",
]

METRICS = ("RMS", "MAV", "Var", "max_u", "mean_du")
"""Per-joint metrics of :class:`~fcc_pin.experiments.metrics.Metrics`."""

METRIC_UNITS = {"RMS": "rad", "MAV": "rad", "Var": "rad²", "max_u": "N·m", "mean_du": "N·m"}

_METRIC = re.compile(r"^(RMS|MAV|Var|max_u|mean_du)(?:_(j[1-9][0-9]*|max|mean))?$")


def check_metric(text: str) -> str:
    """Check a ``--metric``: ``NAME`` (mean over joints), ``NAME_jK`` or ``NAME_max``.

    Raises:
        ConfigError: For anything else.
    """
    if _METRIC.match(text) is None:
        raise ConfigError(
            f"--metric {text!r}: expected one of {', '.join(METRICS)}, alone (mean over "
            "joints) or with _j<k> (joint k) or _max (worst joint), e.g. RMS_j1"
        )
    return text


def metric_value(outcome: RunOutcome | None, metric: str) -> float:
    """The value of ``metric`` (see :func:`check_metric`) for one outcome; NaN if none."""
    match = _METRIC.match(check_metric(metric))
    assert match is not None
    if outcome is None or outcome.metrics is None:
        return math.nan
    values = [float(v) for v in getattr(outcome.metrics, match.group(1))]
    which = match.group(2) or "mean"
    if which == "mean":
        return sum(values) / len(values) if values else math.nan
    if which == "max":
        return max(values) if values else math.nan
    joint = int(which[1:]) - 1
    return values[joint] if joint < len(values) else math.nan


def metric_base(metric: str) -> str:
    """The per-joint metric a ``--metric`` reads, e.g. ``"RMS"`` of ``"RMS_j2"``."""
    match = _METRIC.match(check_metric(metric))
    assert match is not None
    return match.group(1)


def metric_label(metric: str) -> str:
    """Axis label of ``metric`` with its unit, e.g. ``"mean RMS over joints (rad)"``."""
    match = _METRIC.match(check_metric(metric))
    assert match is not None
    name, which = match.group(1), match.group(2) or "mean"
    unit = METRIC_UNITS[name]
    where = {"mean": "mean over joints", "max": "worst joint"}.get(which, f"joint {which[1:]}")
    return f"{name}, {where} ({unit})"


def _joints(outcomes: Mapping[int, RunOutcome]) -> int:
    counts = [len(o.metrics.RMS) for o in outcomes.values() if o.metrics is not None]
    counts += [len(o.saturation) for o in outcomes.values()]
    return max(counts, default=0)


def table_columns(spec: SweepSpec, n_joints: int) -> list[str]:
    """The CSV header for ``spec`` and ``n_joints`` joints."""
    columns = ["index", *spec.keys, "seed", "status", "message"]
    for name in (*METRICS, "saturation", "window_saturation"):
        columns += [f"{name}_j{k + 1}" for k in range(n_joints)]
    return [*columns, "diverged_at", "wall_time"]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (int, str)):
        return str(value)
    return json.dumps(value)


def _per_joint(values: Sequence[Any], n: int) -> list[str]:
    return [_cell(values[k]) if k < len(values) else "" for k in range(n)]


def _base_seed(point: Point) -> Any:
    """``sim.seed`` of a point's config (its dict's, for a point no config accepts)."""
    if isinstance(point.config, RunConfig):
        return point.config.sim.seed
    return point.config.get("sim", {}).get("seed", 0)


def table_rows(
    spec: SweepSpec, points: Sequence[Point], outcomes: Mapping[int, RunOutcome]
) -> tuple[list[str], list[list[str]]]:
    """The header and rows of ``sweep.csv``; a point without an outcome is ``pending``.

    Args:
        spec: The sweep.
        points: All its points.
        outcomes: Point index → outcome, for the finished points.

    Returns:
        (header, rows of strings).
    """
    n = _joints(outcomes)
    rows = []
    for point in points:
        outcome = outcomes.get(point.index)
        seed = point.values.get(SEED_KEY, _base_seed(point))
        row = [str(point.index), *(_cell(point.values.get(k)) for k in spec.keys), _cell(seed)]
        if outcome is None:
            rows.append([*row, "pending", "", *([""] * (len(METRICS) + 2) * n), "", ""])
            continue
        row += [str(outcome.status), outcome.text]
        for name in METRICS:
            row += _per_joint(getattr(outcome.metrics, name) if outcome.metrics else [], n)
        row += _per_joint(outcome.saturation, n) + _per_joint(outcome.window_saturation, n)
        rows.append([*row, _cell(outcome.diverged_at), _cell(outcome.wall_time)])
    return table_columns(spec, n), rows
