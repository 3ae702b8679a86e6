"""The convergence study: whether Var still moves with the sub-step or the integrator.

A simulated number only counts when it no longer changes with the plant's sub-step
h = L/n or its integrator. For TDC and FCC (FCC with the base config's settings) in
the friction scenarios ``normal`` (Fv = Fc = 50) and ``significant`` (Fv = Fc = 100),
this study measures the tracking-error variance Var per joint
(:func:`~fcc_pin.experiments.metrics.compute_metrics` ``.Var``, rad²) against
``sim.substeps`` ∈ :data:`SUBSTEPS` for each ``plant.integrator`` ∈ :data:`INTEGRATORS`,
everything else at the base configuration (2 × 2 × 5 × 3 = 60 runs of 20 s).

The *converged value* Var* is ``sticking`` at 100 sub-steps: it is the only
integrator that solves set-valued Coulomb friction exactly. Each row gives
(Var − Var*)/Var* in %; the findings give the spread of the three integrators at 100
sub-steps (max/min − 1 per joint), the base config's distance from Var* and the change
of ``sticking`` from 10 to 100 sub-steps.

``quick=True`` runs TDC only, in ``normal`` only, at sub-steps :data:`SUBSTEPS_QUICK`
= (5, 10, 100) for the three integrators (9 runs), with the quick studies' 4-s runs and
metrics over the last 2 s (see :func:`~fcc_pin.experiments.studies.common.base_dict`).
In either mode the base config's own sub-step count is added for its integrator when
it is not on the grid.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from fcc_pin.config import RunConfig
from fcc_pin.experiments.studies.common import (
    N_JOINTS,
    fcc_base,
    run_status,
    scenario_variant,
    yes,
)
from fcc_pin.experiments.studies.runner import Runner, RunOutcome
from fcc_pin.experiments.studies.study import Study

__all__ = [
    "AGREE_TOL",
    "COLUMNS",
    "CONTROLLERS",
    "DEFAULT_TOL",
    "INTEGRATORS",
    "REFERENCE",
    "SCENARIOS",
    "STICKING_TOL",
    "SUBSTEPS",
    "SUBSTEPS_QUICK",
    "build",
    "plan",
]

INTEGRATORS: tuple[str, ...] = ("semi-implicit-euler", "rk4", "sticking")
"""The plant integrators compared."""
SUBSTEPS: tuple[int, ...] = (5, 10, 20, 50, 100)
"""Sub-steps per control period of the full study (h = L/n)."""
SUBSTEPS_QUICK: tuple[int, ...] = (5, 10, 100)
"""Sub-steps of the quick study."""
CONTROLLERS: tuple[str, ...] = ("tdc", "fcc")
"""Controllers of the full study (quick: TDC only)."""
SCENARIOS: tuple[str, ...] = ("normal", "significant")
"""Friction scenarios of the full study (quick: ``normal`` only)."""
REFERENCE: tuple[str, int] = ("sticking", 100)
"""(integrator, sub-steps) of the converged value Var*."""
AGREE_TOL = 0.05
"""The integrators agree at 100 sub-steps when max/min − 1 ≤ this, per joint."""
DEFAULT_TOL = 0.10
"""The base config counts as converged when |Var − Var*|/Var* ≤ this, per joint."""
STICKING_TOL = 0.02
"""``sticking`` counts as converged when |Var(10) − Var(100)|/Var(100) < this."""

TITLE = "Convergence in the sub-step and the integrator"
QUESTION = (
    "A simulated number only counts when it no longer moves with the plant's sub-step "
    "h = L/n or its integrator. Var (rad², per joint, over the metrics window) against "
    "the sub-steps n per control period for each integrator; the converged value Var* "
    f"is `{REFERENCE[0]}` at {REFERENCE[1]} sub-steps, the only integrator that solves "
    "set-valued Coulomb friction exactly. (Var−Var*)/Var* is the relative distance."
)
COLUMNS = [
    "controller",
    "scenario",
    "integrator",
    "substeps",
    "h (µs)",
    "Var j1 (rad²)",
    "Var j2 (rad²)",
    "(Var−Var*)/Var* j1 (%)",
    "(Var−Var*)/Var* j2 (%)",
    "status",
    "note",
]
VAR_COLUMNS = ("Var j1 (rad²)", "Var j2 (rad²)")
REL_COLUMNS = ("(Var−Var*)/Var* j1 (%)", "(Var−Var*)/Var* j2 (%)")

Group = tuple[str, str]
"""(controller, scenario)."""


def plan(runner: Runner, base: RunConfig, quick: bool) -> dict[str, Any]:
    """Register the convergence study's runs with ``runner``.

    Args:
        runner: Collects the runs.
        base: The base config (already shortened in quick mode).
        quick: TDC only, ``normal`` only, :data:`SUBSTEPS_QUICK`.

    Returns:
        The plan :func:`build` reads.
    """
    controllers = CONTROLLERS[:1] if quick else CONTROLLERS
    scenarios = SCENARIOS[:1] if quick else SCENARIOS
    grid = SUBSTEPS_QUICK if quick else SUBSTEPS
    base_integrator = str(base.plant.integrator)
    base_substeps = int(base.sim.substeps)
    substeps = {
        i: sorted({*grid, base_substeps} if i == base_integrator else set(grid))
        for i in INTEGRATORS
    }
    fcc = fcc_base(base)
    runs: dict[tuple[str, str, str, int], str] = {}
    for controller in controllers:
        source = fcc if controller == "fcc" else base
        for scenario in scenarios:
            for integrator in INTEGRATORS:
                for n in substeps[integrator]:
                    config = scenario_variant(
                        source, scenario, controller, plant__integrator=integrator,
                        sim__substeps=n,
                    )  # fmt: skip
                    label = f"convergence {controller} {scenario} {integrator} n={n}"
                    runs[(controller, scenario, integrator, n)] = runner.add(config, label)
    return {
        "controllers": list(controllers),
        "scenarios": list(scenarios),
        "integrators": list(INTEGRATORS),
        "substeps": substeps,
        "period": float(base.sim.period),
        "base": (base_integrator, base_substeps),
        "runs": runs,
    }


def _relative(var: Sequence[float], ref: Sequence[float]) -> list[float]:
    """(Var − Var*)/Var* in % per joint (NaN where either is missing or Var* ≤ 0)."""
    out = []
    for v, r in zip(var, ref, strict=True):
        ok = math.isfinite(v) and math.isfinite(r) and r > 0
        out.append(100.0 * (v - r) / r if ok else math.nan)
    return out


def _spread(values: Sequence[Sequence[float]]) -> list[float]:
    """max/min − 1 in % per joint across ``values`` (NaN if any is missing or ≤ 0)."""
    out = []
    for j in range(N_JOINTS):
        col = [v[j] for v in values]
        ok = col and all(math.isfinite(x) and x > 0 for x in col)
        out.append(100.0 * (max(col) / min(col) - 1.0) if ok else math.nan)
    return out


def _rows(plan_: dict[str, Any], outcomes: Mapping[str, RunOutcome]) -> list[dict[str, Any]]:
    """The table: one row per (controller, scenario, integrator, sub-steps)."""
    rows: list[dict[str, Any]] = []
    nan2 = [math.nan] * N_JOINTS
    for controller in plan_["controllers"]:
        for scenario in plan_["scenarios"]:
            ref_out = outcomes[plan_["runs"][(controller, scenario, *REFERENCE)]]
            ref = list(ref_out.metrics.Var) if ref_out.metrics else nan2
            for integrator in plan_["integrators"]:
                for n in plan_["substeps"][integrator]:
                    out = outcomes[plan_["runs"][(controller, scenario, integrator, n)]]
                    var = list(out.metrics.Var) if out.metrics else nan2
                    rel = _relative(var, ref)
                    notes = []
                    if (integrator, n) == REFERENCE:
                        notes.append("converged value Var*")
                    if (integrator, n) == tuple(plan_["base"]):
                        notes.append("base config")
                    rows.append(
                        {
                            "controller": controller,
                            "scenario": scenario,
                            "integrator": integrator,
                            "substeps": n,
                            "h (µs)": 1e6 * plan_["period"] / n,
                            VAR_COLUMNS[0]: var[0],
                            VAR_COLUMNS[1]: var[1],
                            REL_COLUMNS[0]: rel[0],
                            REL_COLUMNS[1]: rel[1],
                            "status": run_status(out, None)[0],
                            "note": ", ".join(notes),
                        }
                    )
    return rows


def _lookup(rows: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str, str, int], Mapping]:
    return {(r["controller"], r["scenario"], r["integrator"], r["substeps"]): r for r in rows}


def _pair(values: Sequence[float]) -> str:
    """Per-joint percentages as ``a / b %``."""
    return " / ".join("n/a" if not math.isfinite(v) else f"{v:+.2f}" for v in values) + " %"


def _within(values: Sequence[float], tol_pct: float, strict: bool = False) -> bool:
    """Whether every value is finite and |value| ≤ ``tol_pct`` (< when ``strict``)."""
    return all(
        math.isfinite(v) and (abs(v) < tol_pct if strict else abs(v) <= tol_pct) for v in values
    )


def build(plan_: dict[str, Any], outcomes: Mapping[str, RunOutcome]) -> Study:
    """The convergence study from its plan and the runs' outcomes."""
    rows = _rows(plan_, outcomes)
    by = _lookup(rows)
    groups: list[Group] = [(c, s) for c in plan_["controllers"] for s in plan_["scenarios"]]
    converged = {f"{c}/{s}": [by[(c, s, *REFERENCE)][k] for k in VAR_COLUMNS] for c, s in groups}
    spreads = {
        f"{c}/{s}": _spread(
            [[by[(c, s, i, REFERENCE[1])][k] for k in VAR_COLUMNS] for i in plan_["integrators"]]
        )
        for c, s in groups
    }
    testable = all(math.isfinite(v) and v > 0 for vals in converged.values() for v in vals)
    checks: dict[str, bool | None] = {}
    findings = [
        _agreement(spreads, testable, checks),
        _base_distance(plan_, by, groups, testable, checks),
        _sticking_change(by, groups, testable, checks),
        *_needed_substeps(plan_, by, groups),
    ]
    base_integrator, base_substeps = plan_["base"]
    return Study(
        key="convergence",
        title=TITLE,
        question=QUESTION,
        columns=list(COLUMNS),
        rows=rows,
        findings=findings,
        checks=checks,
        data={
            "controllers": plan_["controllers"],
            "scenarios": plan_["scenarios"],
            "integrators": plan_["integrators"],
            "substeps": plan_["substeps"],
            "reference": {"integrator": REFERENCE[0], "substeps": REFERENCE[1]},
            "base": {"integrator": base_integrator, "substeps": base_substeps},
            "converged": converged,
            "spread_at_reference_pct": spreads,
            "tolerances": {"agree": AGREE_TOL, "default": DEFAULT_TOL, "sticking": STICKING_TOL},
        },
    )


def _distances(
    by: Mapping[tuple[str, str, str, int], Mapping],
    groups: Sequence[Group],
    integrator: str,
    n: int,
) -> dict[str, list[float]]:
    """(Var − Var*)/Var* (%) per joint at (``integrator``, ``n``), keyed "controller/scenario"."""
    return {f"{c}/{s}": [by[(c, s, integrator, n)][k] for k in REL_COLUMNS] for c, s in groups}


def _agreement(
    spreads: Mapping[str, Sequence[float]], testable: bool, checks: dict[str, bool | None]
) -> str:
    """Whether the integrators agree at the reference sub-steps; sets the check."""
    ok = testable and all(_within(v, 100 * AGREE_TOL) for v in spreads.values())
    checks["integrators_agree_at_100"] = ok if testable else None
    detail = "; ".join(f"{g}: {_pair(v).replace('+', '')}" for g, v in spreads.items())
    return (
        f"At {REFERENCE[1]} sub-steps the {len(INTEGRATORS)} integrators agree within "
        f"{100 * AGREE_TOL:g} % on every joint: {yes(checks['integrators_agree_at_100'])} "
        f"(spread max/min − 1, j1 / j2: {detail})."
    )


def _base_distance(
    plan_: dict[str, Any],
    by: Mapping[tuple[str, str, str, int], Mapping],
    groups: Sequence[Group],
    testable: bool,
    checks: dict[str, bool | None],
) -> str:
    """How far the base config's integrator and sub-steps are from Var*; sets the check."""
    integrator, n = plan_["base"]
    dist = _distances(by, groups, integrator, n)
    ok = all(_within(v, 100 * DEFAULT_TOL) for v in dist.values())
    checks["default_within_10pct"] = ok if testable else None
    detail = "; ".join(f"{g}: {_pair(v)}" for g, v in dist.items())
    return (
        f"The base config (`{integrator}`, {n} sub-steps) is off the converged value by "
        f"(Var−Var*)/Var*, j1 / j2: {detail}; within {100 * DEFAULT_TOL:g} % on every "
        f"joint: {yes(checks['default_within_10pct'])}."
    )


def _sticking_change(
    by: Mapping[tuple[str, str, str, int], Mapping],
    groups: Sequence[Group],
    testable: bool,
    checks: dict[str, bool | None],
) -> str:
    """The change of the reference integrator from 10 to 100 sub-steps; sets the check."""
    integrator, n_ref = REFERENCE
    if not all((c, s, integrator, 10) in by for c, s in groups):
        checks["sticking_converged_10_to_100"] = None
        return f"`{integrator}` was not run at 10 sub-steps."
    change = _distances(by, groups, integrator, 10)
    ok = all(_within(v, 100 * STICKING_TOL, strict=True) for v in change.values())
    checks["sticking_converged_10_to_100"] = ok if testable else None
    detail = "; ".join(f"{g}: {_pair(v)}" for g, v in change.items())
    return (
        f"`{integrator}` changes from 10 to {n_ref} sub-steps by (Var(10)−Var({n_ref}))/"
        f"Var({n_ref}), j1 / j2: {detail}; below {100 * STICKING_TOL:g} % on every joint: "
        f"{yes(checks['sticking_converged_10_to_100'])}."
    )


def _needed_substeps(
    plan_: dict[str, Any],
    by: Mapping[tuple[str, str, str, int], Mapping],
    groups: Sequence[Group],
) -> list[str]:
    """Per integrator: from which sub-step count on it stays within 5 % of Var*."""
    parts = []
    for integrator in plan_["integrators"]:
        grid = plan_["substeps"][integrator]
        ok = [
            all(_within(v, 100 * AGREE_TOL) for v in _distances(by, groups, integrator, n).values())
            for n in grid
        ]
        first = next((grid[i] for i in range(len(grid)) if all(ok[i:])), None)
        parts.append(
            f"`{integrator}` from {first} sub-steps on" if first else f"`{integrator}` never"
        )
    return [
        f"Within {100 * AGREE_TOL:g} % of Var* on both joints in every setting, at every "
        f"sub-step count from there up to {max(max(g) for g in plan_['substeps'].values())}: "
        f"{'; '.join(parts)}."
    ]
