"""The η study: FCC's variance improvement over TDC against its adaptation rate η.

η runs on a log grid from 0 (FCC = TDC when θ(0) = 0) to beyond the onset of
instability, for a few membership spans s_max, in the scenarios of
:data:`ETA_SCENARIOS`. Quick mode uses :data:`ETA_GRID_QUICK` and :data:`SPANS_QUICK`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig
from fcc_pin.experiments.metrics import improvement
from fcc_pin.experiments.studies.common import (
    CHATTER_LIMIT,
    fcc_base,
    fmt,
    run_status,
    scenario_variant,
    stable,
    yes,
)
from fcc_pin.experiments.studies.runner import Runner, RunOutcome
from fcc_pin.experiments.studies.study import Study

__all__ = ["ETA_GRID", "ETA_GRID_QUICK", "ETA_SCENARIOS", "SPANS", "SPANS_QUICK", "build", "plan"]

ETA_GRID: tuple[float, ...] = (0.0, 300.0, 1000.0, 3000.0, 1e4, 3e4)
"""η grid of the full study (1/s²); the base config's η is added."""
ETA_GRID_QUICK: tuple[float, ...] = (0.0, 300.0, 3000.0, 3e4)
"""η grid of the quick study (1/s²); the base config's η is added."""
SPANS: tuple[float, ...] = (0.02, 0.2, 1.0)
"""Membership spans s_max of the full η study (rad/s); the base config's is added."""
SPANS_QUICK: tuple[float, ...] = (0.02, 0.2)
"""Membership spans s_max of the quick η study (rad/s)."""
ETA_SCENARIOS: tuple[str, ...] = ("normal",)
"""Scenarios of the η study."""

TITLE = "FCC's adaptation rate η and membership span s_max"
QUESTION = (
    "The paper gives M̄, k1 and k2 but not η, the membership functions or θ(0). "
    "η = 0 with θ(0) = 0 is exactly TDC; too large an η destabilises the loop. "
    "Unstable means: diverged, clipped at the effort limit in the metrics window, or "
    f"mean|Δu| above {CHATTER_LIMIT:g}× TDC's."
)
COLUMNS = [
    "scenario",
    "s_max (rad/s)",
    "η (1/s²)",
    "status",
    "ΔVar% j1",
    "ΔVar% j2",
    "RMS j1 (rad)",
    "RMS j2 (rad)",
    "mean|Δu| / TDC",
]


def plan(runner: Runner, base: RunConfig, quick: bool) -> dict[str, Any]:
    """Register the η study's runs with ``runner``.

    Args:
        runner: Collects the runs.
        base: The base config.
        quick: Use the coarse grids.

    Returns:
        The plan :func:`build` reads: grids, defaults and job keys.
    """
    fcc = fcc_base(base)
    default_eta = fcc.controller.eta  # type: ignore[attr-defined]
    default_span = fcc.controller.s_max  # type: ignore[attr-defined]
    grid = set(ETA_GRID_QUICK if quick else ETA_GRID)
    if isinstance(default_eta, (int, float)):
        grid.add(float(default_eta))
    etas = sorted(grid)
    spans = list(SPANS_QUICK if quick else SPANS)
    if isinstance(default_span, (int, float)) and float(default_span) not in spans:
        spans = sorted([*spans, float(default_span)])
    result: dict[str, Any] = {
        "etas": etas,
        "spans": spans,
        "scenarios": list(ETA_SCENARIOS),
        "default_eta": default_eta,
        "default_span": default_span,
        "tdc": {},
        "fcc": {},
    }
    # with η = 0 and θ(0) = 0 FCC is TDC whatever the sets: run that point once
    shared_zero = getattr(fcc.controller, "theta0", 0.0) in (0, 0.0)
    for scenario in ETA_SCENARIOS:
        result["tdc"][scenario] = runner.add(
            scenario_variant(base, scenario, "tdc"), f"eta {scenario} tdc"
        )
        for span in spans:
            for eta in etas:
                run_span = spans[0] if (eta == 0 and shared_zero) else span
                config = scenario_variant(fcc, scenario, "fcc", controller__eta=eta,
                                          controller__s_max=run_span)  # fmt: skip
                result["fcc"][(scenario, span, eta)] = runner.add(
                    config, f"eta {scenario} s_max={span:g} eta={eta:g}"
                )
    return result


@dataclass
class _Sweep:
    """One (scenario, s_max) sweep over η: its rows and where it turns unstable."""

    rows: list[dict[str, Any]] = field(default_factory=list)
    last_stable: float | None = None
    first_unstable: float | None = None
    gains: list[list[float]] = field(default_factory=list)  # ΔVar% at stable η > 0


def _sweep(
    plan_: dict[str, Any], outcomes: Mapping[str, RunOutcome], scenario: str, span: float
) -> _Sweep:
    """Rows of one η sweep; stable/unstable up to the first unstable η."""
    tdc = outcomes[plan_["tdc"][scenario]]
    sweep = _Sweep()
    for eta in plan_["etas"]:
        out = outcomes[plan_["fcc"][(scenario, span, eta)]]
        status, ratio = run_status(out, tdc)
        gain = [math.nan, math.nan]
        rms = [math.nan, math.nan]
        if out.metrics is not None and tdc.metrics is not None:
            gain = improvement(tdc.metrics.Var, out.metrics.Var).tolist()
            rms = list(out.metrics.RMS)
        sweep.rows.append(
            {
                "scenario": scenario,
                "s_max (rad/s)": span,
                "η (1/s²)": eta,
                "status": status,
                "ΔVar% j1": gain[0],
                "ΔVar% j2": gain[1],
                "RMS j1 (rad)": rms[0],
                "RMS j2 (rad)": rms[1],
                "mean|Δu| / TDC": ratio,
            }
        )
        if sweep.first_unstable is not None:
            continue
        if stable(status):
            sweep.last_stable = eta
            if eta > 0:
                sweep.gains.append(gain)
        else:
            sweep.first_unstable = eta
    return sweep


def _sweep_sentence(scenario: str, span: float, sweep: _Sweep, monotone: bool, top: float) -> str:
    """Onset of instability, best stable improvement and monotonicity of one sweep."""
    if sweep.first_unstable is None:
        onset = f"no instability up to η = {top:g}"
    elif sweep.last_stable is None:
        onset = f"unstable already at η = {sweep.first_unstable:g}"
    else:
        onset = (
            f"onset of instability between η = {sweep.last_stable:g} and {sweep.first_unstable:g}"
        )
    g = np.array(sweep.gains, dtype=float)
    best = (
        f"; best stable ΔVar% {np.nanmax(g, axis=0)[0]:.2f} / {np.nanmax(g, axis=0)[1]:.2f} (j1/j2)"
        if g.size
        else ""
    )
    return (
        f"`{scenario}`, s_max = {span:g} rad/s: {onset}{best}; the improvement "
        f"{'rises' if monotone else 'does not rise'} monotonically with η over the "
        "stable range."
    )


def build(plan_: dict[str, Any], outcomes: Mapping[str, RunOutcome]) -> Study:
    """The η study from its plan and the runs' outcomes."""
    rows: list[dict[str, Any]] = []
    onsets: dict[str, dict[str, Any]] = {}
    findings: list[str] = []
    default_eta = plan_["default_eta"]
    monotone_all, beats_all, default_stable_all = True, True, True
    for scenario in plan_["scenarios"]:
        for span in plan_["spans"]:
            sweep = _sweep(plan_, outcomes, scenario, span)
            rows += sweep.rows
            onset = {
                "scenario": scenario,
                "s_max": span,
                "last_stable": sweep.last_stable,
                "first_unstable": sweep.first_unstable,
            }
            g = np.array(sweep.gains, dtype=float)
            monotone = bool(g.shape[0] < 2 or np.all(np.diff(g, axis=0) >= -1e-9))
            monotone_all &= monotone
            beats_all &= bool(g.size == 0 or np.all(g > 0))
            default_stable_all &= any(
                stable(r["status"]) for r in sweep.rows if r["η (1/s²)"] == default_eta
            )
            findings.append(_sweep_sentence(scenario, span, sweep, monotone, plan_["etas"][-1]))
            first = sweep.first_unstable
            if isinstance(default_eta, (int, float)) and first is not None and default_eta > 0:
                onset["margin"] = first / default_eta
            onsets[f"{scenario}/{span:g}"] = onset
    checks: dict[str, bool | None] = {
        "improvement_monotone_in_eta": monotone_all,
        "fcc_beats_tdc_at_every_stable_eta": beats_all,
        "default_eta_stable_for_every_span": default_stable_all,
    }
    findings += _summary(plan_, onsets, checks)
    return Study(
        key="eta",
        title=TITLE,
        question=QUESTION,
        columns=list(COLUMNS),
        rows=rows,
        findings=findings,
        checks=checks,
        data={
            "onsets": onsets,
            "etas": plan_["etas"],
            "spans": plan_["spans"],
            "default_eta": default_eta,
            "default_span": plan_["default_span"],
        },
    )


def _summary(
    plan_: dict[str, Any], onsets: Mapping[str, Mapping[str, Any]], checks: dict[str, bool | None]
) -> list[str]:
    """Sentences over all sweeps; adds ``narrow_span_destabilises_earlier`` to ``checks``."""
    beats_all = checks["fcc_beats_tdc_at_every_stable_eta"]
    default_stable_all = checks["default_eta_stable_for_every_span"]
    findings = [
        f"FCC beats TDC (ΔVar% > 0 on both joints) at every stable η > 0 tested: "
        f"{yes(beats_all)}. The default η = {fmt(plan_['default_eta'], 'g')} is stable for "
        f"every s_max tested: {yes(default_stable_all)}."
    ]
    margins = [o["margin"] for o in onsets.values() if "margin" in o]
    if margins:
        findings.append(
            f"The first unstable η on the grid is {min(margins):.3g}× to {max(margins):.3g}× "
            "the default η (grid resolution: about ×3)."
        )
    first = [
        onsets[f"{s}/{w:g}"]["first_unstable"] for s in plan_["scenarios"] for w in plan_["spans"]
    ]
    known = [f for f in first if f is not None]
    if len(known) == len(first) and len(first) > 1:
        earlier = all(a <= b for a, b in zip(known, known[1:], strict=False))
        checks["narrow_span_destabilises_earlier"] = earlier
        findings.append(
            f"A narrower membership span goes unstable at a smaller or equal η: {yes(earlier)}."
        )
    return findings
