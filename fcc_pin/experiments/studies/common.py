"""Shared constants and small helpers of the studies: scenarios, run status, formatting."""

from __future__ import annotations

import math
from typing import Any

from fcc_pin.config import RunConfig
from fcc_pin.experiments.instability import CHATTER_LIMIT
from fcc_pin.experiments.paper import PAPER, SCENARIOS
from fcc_pin.runs import RunOutcome
from fcc_pin.text import stable

__all__ = [
    "CHATTER_LIMIT",
    "N_JOINTS",
    "PAPER_IMPROVEMENT",
    "SCENARIO_LEVELS",
    "fcc_base",
    "fmt",
    "run_status",
    "scenario_variant",
    "study_base",
    "stable",
    "yes",
]

SCENARIO_LEVELS: dict[str, float] = SCENARIOS
"""Scenario → Fv = Fc (:data:`fcc_pin.experiments.paper.SCENARIOS`)."""

PAPER_IMPROVEMENT: dict[str, list[float]] = PAPER["improvement_var_pct"]
"""The paper's FCC variance improvements (%) per scenario and joint."""

N_JOINTS = 2
"""Joints of the paper's arm (every study table has one column per joint)."""


def scenario_variant(
    base: RunConfig, scenario: str, controller: str, **changes: Any
) -> RunConfig:
    """``base`` in a friction scenario with a controller, plus further changes.

    Args:
        base: The studies' base (see :func:`study_base`).
        scenario: A key of :data:`SCENARIO_LEVELS`; sets Fv = Fc.
        controller: Controller name; switching controller takes its defaults for the
            keys the base's controller does not share.
        **changes: Further typed changes (:func:`fcc_pin.config.replace`), applied last.

    Returns:
        The config (equal settings give equal configs and hashes, so the runner can
        deduplicate them).
    """
    level = SCENARIO_LEVELS[scenario]
    return base.with_(controller__name=controller, plant__friction__fv=level,
                      plant__friction__fc=level, **changes)  # fmt: skip


def study_base(base: RunConfig, quick: bool) -> RunConfig:
    """The config every study varies; ``quick`` shortens runs to 4 s.

    In quick mode the metrics use the last half reference period (2 s) of the 4-s run.
    """
    if quick:
        return base.with_(sim__duration=4.0, metrics__window_periods=0.5)
    # studies compare TDC and FCC; FCC's own parameters come from the base when it is FCC
    return base


def fcc_base(base: RunConfig) -> RunConfig:
    """``base`` with the FCC controller (its own section kept when it already is FCC)."""
    return base.with_(controller__name="fcc")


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
