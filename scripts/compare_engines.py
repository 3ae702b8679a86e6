"""Pinocchio against MuJoCo on the paper's three scenarios, for TDC and FCC.

Both engines simulate the same URDF with the same sub-step, torque hold, sensing and
controllers; they differ only in the friction law's treatment near zero velocity
(exact set-valued Coulomb in our ``sticking`` integrator, a soft friction-loss
constraint in MuJoCo) and in their integrators. The tolerance on every RMS is the
friction-attributable part of our engine's error (see the README, "MuJoCo as a second plant"):

    |RMS_mujoco − RMS_pinocchio| ≤ RMS_F = sqrt(RMS_pinocchio(F)² − RMS_pinocchio(0)²)

because without friction the engines agree to round-off, and with friction the laws
differ exactly where all of the friction-driven tracking error is excited (at the
velocity reversals).

Usage: ``python scripts/compare_engines.py`` prints the table (the README's, about
1 min); ``tests/plant/test_mujoco_plant.py`` checks its conclusions on 16-s runs (tests import
it through pytest's ``pythonpath = ["scripts"]``). Nothing in the package uses it.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from fcc_pin.experiments.paper import SCENARIOS, default_base_config, scenario_config
from fcc_pin.runs import Session
from fcc_pin.runs.metrics import improvement

ENGINES = ("pinocchio", "mujoco")
CONTROLLERS = ("tdc", "fcc")


@dataclass(frozen=True)
class EngineRow:
    """One scenario and controller on both engines (per joint, rad).

    Attributes:
        scenario: ``none``, ``normal`` or ``significant``.
        controller: ``tdc`` or ``fcc``.
        rms: RMS error per engine.
        var: Variance per engine (rad²).
        tolerance: RMS_F per joint, the allowed |RMS_mujoco − RMS_pinocchio| (rad).
    """

    scenario: str
    controller: str
    rms: dict[str, np.ndarray]
    var: dict[str, np.ndarray]
    tolerance: np.ndarray

    @property
    def difference(self) -> np.ndarray:
        """RMS_mujoco − RMS_pinocchio per joint (rad)."""
        return self.rms["mujoco"] - self.rms["pinocchio"]


def compare_engines(
    duration: float | None = None, session: Session | None = None
) -> list[EngineRow]:
    """Run TDC and FCC on both engines in the three scenarios.

    Args:
        duration: Simulated time (s); ``None`` is the paper's 20 s.
        session: Where the runs go; ``None`` runs them in this process.

    Raises:
        FccPinError: A run's failure, as ``simulate`` raises it.
    """
    base = default_base_config()
    if duration is not None:
        base = base.with_(sim__duration=duration)
    configs = {
        (engine, scenario, name): scenario_config(base, scenario, name).with_(plant__engine=engine)
        for engine in ENGINES
        for scenario in SCENARIOS
        for name in CONTROLLERS
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        outcomes = (Session(workers=1) if session is None else session).run_keyed(configs)
    metrics = {}
    for key, outcome in outcomes.items():
        outcome.raise_failure()
        metrics[key] = outcome.metrics
    rows = []
    for scenario in SCENARIOS:
        for name in CONTROLLERS:
            rms = {e: np.array(metrics[e, scenario, name].RMS) for e in ENGINES}
            var = {e: np.array(metrics[e, scenario, name].Var) for e in ENGINES}
            frictionless = np.array(metrics["pinocchio", "none", name].RMS)
            tolerance = np.sqrt(np.maximum(rms["pinocchio"] ** 2 - frictionless**2, 0.0))
            rows.append(EngineRow(scenario, name, rms, var, tolerance))
    return rows


def format_engine_table(rows: list[EngineRow]) -> str:
    """A Markdown table: RMS per engine and joint, the difference, its tolerance, ΔVar."""
    lines = [
        "| scenario | ctrl | RMS j1 pin / mj (rad) | RMS j2 pin / mj (rad) | "
        "abs(Δ)/RMS_F j1 | abs(Δ)/RMS_F j2 | ΔVar% j1 / j2, pin | ΔVar% j1 / j2, mj |",
        "|---|---|---|---|---|---|---|---|",
    ]
    tdc = {r.scenario: r for r in rows if r.controller == "tdc"}
    for r in rows:
        ratio = np.abs(r.difference) / np.where(r.tolerance > 0, r.tolerance, np.nan)
        cells = [f"{r.rms['pinocchio'][j]:.3e} / {r.rms['mujoco'][j]:.3e}" for j in range(2)]
        ratios = ["≈ 0 (round-off)" if np.isnan(x) else f"{x:.2f}" for x in ratio]
        if r.controller == "tdc":
            gains = ["—", "—"]
        else:
            gains = [" / ".join(f"{g:.2f}" for g in improvement(tdc[r.scenario].var[e], r.var[e]))
                     for e in ENGINES]  # fmt: skip
        lines.append(f"| {r.scenario} | {r.controller} | {cells[0]} | {cells[1]} | "
                     f"{ratios[0]} | {ratios[1]} | {gains[0]} | {gains[1]} |")  # fmt: skip
    return "\n".join(lines)


if __name__ == "__main__":
    print(format_engine_table(compare_engines()))
