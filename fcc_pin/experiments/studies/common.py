"""Shared constants and small helpers of the studies: scenarios, run status, formatting."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from fcc_pin.config import RunConfig, apply_overrides, config_from_dict, config_to_dict
from fcc_pin.experiments.studies.runner import RunOutcome
from fcc_pin.text import stable

__all__ = [
    "CHATTER_LIMIT",
    "N_JOINTS",
    "PAPER_IMPROVEMENT",
    "SCENARIO_LEVELS",
    "base_dict",
    "fcc_base",
    "fmt",
    "run_status",
    "scenario_data",
    "stable",
    "yes",
]

CHATTER_LIMIT = 20.0
"""A run whose mean|Δu| exceeds this multiple of TDC's (any joint) counts as unstable."""

SCENARIO_LEVELS: dict[str, float] = {"none": 0.0, "normal": 50.0, "significant": 100.0}
"""Scenario → Fv = Fc (the same as :data:`fcc_pin.experiments.reproduce.SCENARIOS`)."""

PAPER_IMPROVEMENT: dict[str, list[float]] = {
    "none": [86.198, 71.286],
    "normal": [96.105, 96.376],
    "significant": [97.885, 97.712],
}
"""The paper's FCC variance improvements (%) per scenario and joint."""

N_JOINTS = 2
"""Joints of the paper's arm (every study table has one column per joint)."""


def scenario_data(
    base: dict[str, Any], scenario: str, controller: str, changes: Sequence[str] = ()
) -> dict[str, Any]:
    """The validated config dict of ``base`` in a friction scenario with a controller.

    Args:
        base: A config dict (see :func:`base_dict`).
        scenario: A key of :data:`SCENARIO_LEVELS`; sets Fv = Fc.
        controller: Controller name; switching controller expands its defaults.
        changes: Further ``section.key=value`` overrides, applied last.

    Returns:
        The normalised config dict (equal settings give equal dicts, so the runner can
        deduplicate them).
    """
    level = SCENARIO_LEVELS[scenario]
    data = base
    if data["controller"]["name"] != controller:
        data = apply_overrides(data, [f"controller.name={controller}"])
    data = apply_overrides(
        data, [f"plant.friction.fv={level}", f"plant.friction.fc={level}", *changes]
    )
    return config_to_dict(config_from_dict(data))  # validated and normalised


def base_dict(base: RunConfig, quick: bool) -> dict[str, Any]:
    """The config dict every study varies; ``quick`` shortens runs to 4 s.

    In quick mode the metrics use the last half reference period (2 s) of the 4-s run.
    """
    data = config_to_dict(base)
    if quick:
        data = apply_overrides(data, ["sim.duration=4", "metrics.window_periods=0.5"])
    # studies compare TDC and FCC; FCC's own parameters come from the base when it is FCC
    return data


def fcc_base(base: dict[str, Any]) -> dict[str, Any]:
    """``base`` with the FCC controller (its own section kept when it already is FCC)."""
    if base["controller"]["name"] == "fcc":
        return base
    return apply_overrides(base, ["controller.name=fcc"])


def fmt(x: float | None, spec: str = ".3g") -> str:
    """``x`` formatted with ``spec``, ``"n/a"`` for ``None`` and non-finite values."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return format(x, spec)


def run_status(outcome: RunOutcome, tdc: RunOutcome | None) -> tuple[str, float]:
    """(status, chattering ratio vs TDC) of a run.

    Args:
        outcome: The run.
        tdc: TDC's run in the same setting (``None``: no chattering ratio).

    Returns:
        ``"diverged at … s"``, ``"saturates"`` (clipped inside the metrics window),
        ``"chatters"`` (mean|Δu| above :data:`CHATTER_LIMIT` × TDC's), ``"stable
        (clipped until … s)"`` or ``"stable"``; and the largest per-joint ratio of
        mean|Δu| to TDC's (NaN when unknown).
    """
    if outcome.diverged:
        return f"diverged at {outcome.diverged_at:.2f} s", math.nan
    ratio = math.nan
    if tdc is not None and tdc.metrics is not None:
        ratios = [
            a / b
            for a, b in zip(outcome.metrics.mean_du, tdc.metrics.mean_du, strict=True)
            if b > 0
        ]
        ratio = max(ratios) if ratios else math.nan
    if any(outcome.window_saturation):
        return "saturates", ratio
    if math.isfinite(ratio) and ratio > CHATTER_LIMIT:
        return "chatters", ratio
    if outcome.last_saturation is not None:
        return f"stable (clipped until {outcome.last_saturation:.3f} s)", ratio
    return "stable", ratio


def yes(flag: bool | None) -> str:
    """``"yes"``, ``"no"`` or ``"not testable"`` (``None``)."""
    return "not testable" if flag is None else ("yes" if flag else "no")
