"""The reproduction's own convergence check: whether its numbers move when h is halved.

Every run of ``fcc-pin reproduce`` reports numbers at the base sub-step count n
(``sim.substeps``, default 10). This check reruns TDC and FCC in the friction
scenarios (where Coulomb friction makes the plant stiff) at 2n sub-steps and reports
the change of Var per joint, (Var(2n) − Var(n))/Var(2n). The integrators are first
order in h (measured by the full convergence study, ``--studies``), so the base
config's distance from the converged value is about twice that change: the column
"estimated distance" is −2·change, i.e. Var(n) − Var* ≈ 2·(Var(n) − Var(2n)).

The full study (:mod:`fcc_pin.experiments.studies.convergence`: three integrators,
5–100 sub-steps, against ``sticking`` at 100) measures it directly; it takes minutes,
this check a second.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from fcc_pin.config import RunConfig
from fcc_pin.experiments.metrics import compute_metrics
from fcc_pin.experiments.paper import scenario_config
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.experiments.studies.convergence import DEFAULT_TOL
from fcc_pin.loop.result import Result

__all__ = ["CHECK_CONTROLLERS", "CHECK_SCENARIOS", "SubstepCheck", "build", "plan"]

CHECK_CONTROLLERS: tuple[str, ...] = ("tdc", "fcc")
"""The paper's baseline and its controller."""
CHECK_SCENARIOS: tuple[str, ...] = ("normal", "significant")
"""The friction scenarios (Coulomb friction is where the sub-step matters)."""
TOLERANCE_PCT = 100.0 * DEFAULT_TOL
"""The check holds when every estimated distance is within this (%), the full study's bar."""


@dataclass
class SubstepCheck:
    """Var at n and 2n sub-steps per (scenario, controller) and what it implies.

    Attributes:
        substeps: The base sub-step count n.
        integrator: The base integrator.
        rows: One dict per (scenario, controller): ``var_n``, ``var_2n`` (rad², per
            joint), ``change_pct`` and ``estimated_distance_pct`` (per joint).
        holds: Whether every estimated distance is within :data:`TOLERANCE_PCT`.
    """

    substeps: int
    integrator: str
    rows: list[dict[str, Any]] = field(default_factory=list)
    holds: bool = False

    def findings(self) -> list[str]:
        """Sentences computed from the rows."""
        parts = []
        for row in self.rows:
            dist = " / ".join(f"{v:+.2f}" for v in row["estimated_distance_pct"])
            parts.append(f"{row['controller'].upper()} `{row['scenario']}`: {dist} %")
        verdict = "yes" if self.holds else "no"
        return [
            f"Halving the sub-step ({self.substeps} → {2 * self.substeps} sub-steps, "
            f"`{self.integrator}`) moves Var by the changes in the table; at first order the "
            f"reported numbers are off the converged value by about twice that, j1 / j2: "
            f"{'; '.join(parts)}. Within {TOLERANCE_PCT:g} % on every joint: {verdict}."
        ]

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {"substeps": self.substeps, "integrator": self.integrator, "rows": self.rows,
                "holds": self.holds, "tolerance_pct": TOLERANCE_PCT,
                "findings": self.findings()}  # fmt: skip


def plan(base: RunConfig) -> dict[tuple[str, str], RunConfig]:
    """The runs at twice the base sub-steps, keyed (scenario, controller)."""
    doubled = 2 * int(base.sim.substeps)
    return {
        (scenario, name): scenario_config(base, scenario, name).with_(sim__substeps=doubled)
        for scenario in CHECK_SCENARIOS
        for name in CHECK_CONTROLLERS
    }


def _change(fine: float, coarse: float) -> float:
    ok = math.isfinite(fine) and math.isfinite(coarse) and fine > 0
    return 100.0 * (fine - coarse) / fine if ok else math.nan


def build(
    base: RunConfig, reproduction: Reproduction, fine: dict[tuple[str, str], Result]
) -> SubstepCheck:
    """The check from the reproduction's runs (n sub-steps) and the 2n-sub-step runs."""
    check = SubstepCheck(substeps=int(base.sim.substeps), integrator=base.plant.integrator)
    for (scenario, name), result in fine.items():
        var_n = list(reproduction.metrics[scenario][name].Var)
        var_2n = list(compute_metrics(result).Var)
        change = [_change(f, c) for f, c in zip(var_2n, var_n, strict=True)]
        check.rows.append({
            "scenario": scenario, "controller": name, "var_n": var_n, "var_2n": var_2n,
            "change_pct": change, "estimated_distance_pct": [-2.0 * c for c in change],
        })  # fmt: skip
    check.holds = all(
        math.isfinite(v) and abs(v) <= TOLERANCE_PCT
        for row in check.rows
        for v in row["estimated_distance_pct"]
    )
    return check
