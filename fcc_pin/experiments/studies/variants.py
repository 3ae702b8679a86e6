"""Studies that vary one setting: the integrator, TDE's acceleration source, θ(0).

Each runs TDC and FCC in every friction scenario of
:data:`~fcc_pin.experiments.studies.common.SCENARIO_LEVELS` under every value of the
setting, everything else at the base configuration, and sorts FCC's claims into
robust / failing / depending on the setting.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig
from fcc_pin.experiments.metrics import improvement
from fcc_pin.experiments.studies.common import (
    N_JOINTS,
    PAPER_IMPROVEMENT,
    SCENARIO_LEVELS,
    fcc_base,
    run_status,
    scenario_variant,
    stable,
    yes,
)
from fcc_pin.experiments.studies.runner import Runner, RunOutcome
from fcc_pin.experiments.studies.study import Study

__all__ = ["VARIANTS", "Variant", "build", "plan", "variant_findings", "verdict"]


@dataclass(frozen=True)
class Variant:
    """A setting the paper leaves open and the values a study tries.

    Attributes:
        config_key: Key path of the setting, ``section__key`` as :func:`fcc_pin.config.replace`
            takes it.
        title: Heading for the report.
        values: The values tried.
        question: What the paper leaves open and why it matters.
        noun: What the setting is called in the findings.
    """

    config_key: str
    title: str
    values: tuple[str, ...]
    question: str
    noun: str


VARIANTS: dict[str, Variant] = {
    "integrator": Variant(
        "plant__integrator",
        "Integrator of the plant",
        ("semi-implicit-euler", "rk4", "sticking"),
        "The paper does not say how it integrates the plant. Coulomb friction makes the "
        "dynamics discontinuous at θ̇ = 0, so the integrator decides what happens at each "
        "velocity reversal: semi-implicit Euler and RK4 use sgn(0) = 0 and chatter "
        "through zero, `sticking` solves set-valued friction and lets a joint stop.",
        "integrator",
    ),
    "acceleration": Variant(
        "sensing__acceleration",
        "Source of TDE's acceleration θ̈(t − L)",
        ("ideal", "end-of-period", "finite-difference"),
        "TDE needs the last period's acceleration. A simulation can hand the controller "
        "the plant's exact mean acceleration over the last period, (θ̇_k − θ̇_{k−1})/L "
        "(`ideal`, the default: it makes u_{k−1} − M̄·θ̈_{k−1} the period's exact mean of "
        "u − M̄·θ̈), or its acceleration at the end of the period (`end-of-period`: exact "
        "under `sticking`, but the explicit integrators take sgn() of a velocity that "
        "chatters through zero there, so it does not converge with the sub-step); a robot "
        "has to difference sampled positions, (θ_k − 2θ_{k−1} + θ_{k−2})/L² "
        "(`finite-difference`).",
        "acceleration source",
    ),
    "initial": Variant(
        "initial__mode",
        "Initial state of the arm",
        ("reference", "rest"),
        "The paper does not give θ(0) or θ̇(0). `reference` starts on the trajectory "
        "(θ̇(0) = θ̇_d(0) = π rad/s); `rest` starts at θ_d(0) with θ̇(0) = 0, so the "
        "controllers first have to catch up.",
        "initial state",
    ),
}
"""Study key → the setting it varies."""

COLUMNS = [
    "variant",
    "scenario",
    "TDC Var j1 (rad²)",
    "TDC Var j2 (rad²)",
    "FCC Var j1 (rad²)",
    "FCC Var j2 (rad²)",
    "ΔVar% j1",
    "ΔVar% j2",
    "paper ΔVar% j1",
    "paper ΔVar% j2",
    "status TDC / FCC",
]

Grid = Mapping[str, Mapping[str, Sequence[float]]]
"""value → scenario → one number per joint."""


def plan(runner: Runner, base: RunConfig, key: str) -> dict[str, Any]:
    """Register the runs of variant study ``key`` (a key of :data:`VARIANTS`)."""
    variant = VARIANTS[key]
    fcc = fcc_base(base)
    section, name = variant.config_key.split("__")
    default = getattr(getattr(base, section), name)
    result: dict[str, Any] = {
        "key": key,
        "values": list(variant.values),
        "default": default,
        "runs": {},
    }
    for value in variant.values:
        change = {variant.config_key: value}
        for scenario in SCENARIO_LEVELS:
            result["runs"][(value, scenario, "tdc")] = runner.add(
                scenario_variant(base, scenario, "tdc", **change), f"{key} {value} {scenario} tdc"
            )
            result["runs"][(value, scenario, "fcc")] = runner.add(
                scenario_variant(fcc, scenario, "fcc", **change), f"{key} {value} {scenario} fcc"
            )
    return result


def _row(value: str, default: Any, scenario: str, tdc: RunOutcome, fcc: RunOutcome) -> dict:
    """One table row: TDC's and FCC's Var (rad²), ΔVar% and the paper's, statuses."""
    status_t, _ = run_status(tdc, None)
    status_f, _ = run_status(fcc, tdc)
    nan2 = [math.nan, math.nan]
    tv = list(tdc.metrics.Var) if tdc.metrics else nan2
    fv = list(fcc.metrics.Var) if fcc.metrics else nan2
    gain = improvement(tv, fv).tolist() if tdc.metrics and fcc.metrics else nan2
    paper = PAPER_IMPROVEMENT.get(scenario, nan2)
    return {
        "variant": value + (" (default)" if value == default else ""),
        "scenario": scenario,
        "TDC Var j1 (rad²)": tv[0],
        "TDC Var j2 (rad²)": tv[1],
        "FCC Var j1 (rad²)": fv[0],
        "FCC Var j2 (rad²)": fv[1],
        "ΔVar% j1": gain[0],
        "ΔVar% j2": gain[1],
        "paper ΔVar% j1": paper[0],
        "paper ΔVar% j2": paper[1],
        "status TDC / FCC": f"{status_t} / {status_f}",
    }


def build(plan_: dict[str, Any], outcomes: Mapping[str, RunOutcome]) -> Study:
    """The variant study of ``plan_`` from the runs' outcomes."""
    variant = VARIANTS[plan_["key"]]
    rows: list[dict[str, Any]] = []
    gains: dict[str, dict[str, list[float]]] = {}
    tdc_var: dict[str, dict[str, list[float]]] = {}
    statuses: dict[str, dict[str, str]] = {}
    for value in plan_["values"]:
        gains[value], tdc_var[value], statuses[value] = {}, {}, {}
        for scenario in SCENARIO_LEVELS:
            tdc = outcomes[plan_["runs"][(value, scenario, "tdc")]]
            fcc = outcomes[plan_["runs"][(value, scenario, "fcc")]]
            row = _row(value, plan_["default"], scenario, tdc, fcc)
            rows.append(row)
            gains[value][scenario] = [row["ΔVar% j1"], row["ΔVar% j2"]]
            tdc_var[value][scenario] = [row["TDC Var j1 (rad²)"], row["TDC Var j2 (rad²)"]]
            statuses[value][scenario] = row["status TDC / FCC"]
    findings, checks = variant_findings(variant.noun, plan_["values"], gains, tdc_var, statuses)
    return Study(
        key=plan_["key"],
        title=variant.title,
        question=variant.question,
        columns=list(COLUMNS),
        rows=rows,
        findings=findings,
        checks=checks,
        data={
            "values": plan_["values"],
            "default": plan_["default"],
            "gains": gains,
            "tdc_var": tdc_var,
        },
    )


def variant_findings(
    noun: str,
    values: Sequence[str],
    gains: Grid,
    tdc_var: Grid,
    statuses: Mapping[str, Mapping[str, str]],
) -> tuple[list[str], dict[str, bool | None]]:
    """Robustness sentences for a study that varies one setting (computed from the data).

    Args:
        noun: What the setting is called.
        values: The values tried.
        gains: FCC's variance improvement over TDC (%).
        tdc_var: TDC's variance (rad²).
        statuses: ``"<TDC status> / <FCC status>"`` per value and scenario.

    Returns:
        The findings (ending with a verdict) and the checks behind them.
    """
    findings: list[str] = []
    checks: dict[str, bool | None] = {}
    per_setting: dict[str, list[str]] = {}
    findings.append(_beats(noun, values, gains, checks, per_setting))
    findings += _growth(noun, values, gains, checks, per_setting)
    findings += _spreads(noun, values, gains, tdc_var, checks)
    findings.append(_above_paper(noun, values, gains))
    findings += _stability(values, statuses, checks)
    findings.append(verdict(noun, values, per_setting))
    return findings, checks


def _beats(
    noun: str,
    values: Sequence[str],
    gains: Grid,
    checks: dict[str, bool | None],
    per_setting: dict[str, list[str]],
) -> str:
    """Whether FCC beats TDC on both joints in every scenario, per setting."""
    scenarios = list(SCENARIO_LEVELS)
    beats = {v: [s for s in scenarios if all(g > 0 for g in gains[v][s])] for v in values}
    all_beat = all(len(beats[v]) == len(scenarios) for v in values)
    checks["fcc_beats_tdc_everywhere"] = all_beat
    per_setting["FCC beats TDC in every scenario"] = [
        v for v in values if len(beats[v]) == len(scenarios)
    ]
    detail = "; ".join(f"{v}: {len(beats[v])}/{len(scenarios)} scenarios" for v in values)
    return (
        f"FCC beats TDC (lower Var on both joints) in every scenario under every {noun} "
        f"tested: {yes(all_beat)} ({detail})."
    )


def _growth(
    noun: str,
    values: Sequence[str],
    gains: Grid,
    checks: dict[str, bool | None],
    per_setting: dict[str, list[str]],
) -> list[str]:
    """Per joint: under which settings the improvement grows with friction."""
    findings = []
    for j in range(N_JOINTS):
        grows = []
        for v in values:
            seq = np.array([gains[v][s][j] for s in SCENARIO_LEVELS], dtype=float)
            if np.all(np.isfinite(seq)) and np.all(np.diff(seq) > 0):
                grows.append(v)
        checks[f"improvement_grows_with_friction_j{j + 1}"] = len(grows) == len(values)
        per_setting[f"the improvement grows with friction on joint {j + 1}"] = grows
        if len(grows) == len(values):
            holds = f"every {noun} tested"
        else:
            holds = f"{len(grows)} of the {len(values)} settings of the {noun}"
            holds += f" ({', '.join(grows)})" if grows else ""
        findings.append(
            f"Joint {j + 1}: FCC's improvement grows with friction (none < normal < "
            f"significant) under {holds}."
        )
    return findings


def _spreads(
    noun: str,
    values: Sequence[str],
    gains: Grid,
    tdc_var: Grid,
    checks: dict[str, bool | None],
) -> list[str]:
    """How much the improvement (pp) and TDC's variance (×) change between settings."""
    findings = []
    ranges = []
    for s in SCENARIO_LEVELS:
        vals = np.array([gains[v][s] for v in values], dtype=float)
        if np.all(np.isfinite(vals)):
            ranges.append((s, float(np.max(vals.max(axis=0) - vals.min(axis=0)))))
    if ranges:
        worst = max(ranges, key=lambda x: x[1])
        checks["improvement_spread_below_5pp"] = worst[1] < 5.0
        findings.append(
            f"Across the {len(values)} settings of the {noun} FCC's improvement changes by at "
            f"most {worst[1]:.2f} percentage points (largest in `{worst[0]}`)."
        )
    spread = []
    for s in SCENARIO_LEVELS:
        vals = np.array([tdc_var[v][s] for v in values], dtype=float)
        if np.all(np.isfinite(vals)) and np.all(vals > 0):
            spread.append((s, float(np.max(vals.max(axis=0) / vals.min(axis=0)))))
    if spread:
        worst = max(spread, key=lambda x: x[1])
        factor = worst[1]
        checks["tdc_var_within_2x"] = factor <= 2.0
        level = "strongly" if factor > 2 else ("mildly" if factor > 1.1 else "hardly")
        findings.append(
            f"TDC's variance differs between settings by up to {100 * (factor - 1):.1f} % "
            f"(in `{worst[0]}`): absolute error levels depend {level} on the {noun}."
        )
    return findings


def _above_paper(noun: str, values: Sequence[str], gains: Grid) -> str:
    """In how many (setting, scenario, joint) cases our improvement exceeds the paper's."""
    above = [
        (v, s, j)
        for v in values
        for s in SCENARIO_LEVELS
        for j in range(N_JOINTS)
        if math.isfinite(gains[v][s][j]) and gains[v][s][j] > PAPER_IMPROVEMENT[s][j]
    ]
    total = len(values) * len(SCENARIO_LEVELS) * N_JOINTS
    return (
        f"Our improvement exceeds the paper's in {len(above)}/{total} ({noun}, scenario, "
        "joint) cases."
    )


def _stability(
    values: Sequence[str],
    statuses: Mapping[str, Mapping[str, str]],
    checks: dict[str, bool | None],
) -> list[str]:
    """Runs that are not stable, and runs clipped only during the initial transient."""
    unstable = [
        f"{v}/{s}"
        for v in values
        for s in SCENARIO_LEVELS
        if not all(stable(x.strip()) for x in statuses[v][s].split(" / "))
    ]
    clipped = [f"{v}/{s}" for v in values for s in SCENARIO_LEVELS if "clipped" in statuses[v][s]]
    checks["all_runs_stable"] = not unstable
    findings = []
    if unstable:
        findings.append(f"Runs not stable: {', '.join(unstable)}.")
    if clipped:
        findings.append(
            f"Runs clipped at the effort limit only during the initial transient: "
            f"{', '.join(clipped)}."
        )
    return findings


def verdict(noun: str, values: Sequence[str], per_setting: Mapping[str, Sequence[str]]) -> str:
    """One sentence sorting claims into robust / failing / depending on the setting."""
    robust = [c for c, ok in per_setting.items() if len(ok) == len(values)]
    failing = [c for c, ok in per_setting.items() if not ok]
    depends = [
        f"{c} (only under {', '.join(ok)})"
        for c, ok in per_setting.items()
        if 0 < len(ok) < len(values)
    ]
    parts = []
    if robust:
        parts.append(f"Robust to the {noun} (holds under every setting): {'; '.join(robust)}")
    if depends:
        parts.append(f"Depends on the {noun}: {'; '.join(depends)}")
    if failing:
        parts.append(f"Fails under every setting: {'; '.join(failing)}")
    return "Verdict: " + ". ".join(parts) + "."
