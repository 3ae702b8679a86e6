"""Robustness study: FCC's advantage under sensors, richer friction and disturbances.

Every case starts from the paper's ``normal`` scenario (Fv = Fc = 50 on both joints)
and changes one thing the paper does not test. Each case runs TDC, NTSM and FCC (the
paper's three) with their default gains; the table reports the error metrics, the
chattering measure mean|Δu| and whether the torque saturated.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig, config_to_dict, override_changes
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.experiments.metrics import Metrics, compute_metrics, improvement
from fcc_pin.experiments.paper import default_base_config, scenario_config
from fcc_pin.progress import bar
from fcc_pin.runs import RunOutcome, Session
from fcc_pin.runs.estimate import announce_runs

CASES: dict[str, tuple[str, tuple[str, ...]]] = {
    "paper (normal friction)": ("eq. 41, Fv = Fc = 50, ideal sensing", ()),
    "position + velocity noise": (
        "σ_q = 1e-5 rad, σ_q̇ = 1e-3 rad/s",
        ("sensing.noise.position=1e-5", "sensing.noise.velocity=1e-3"),
    ),
    "encoder 2^20, differentiated": (
        "2^20 counts/rev; q̇ and q̈ by differences of positions",
        ("sensing.quantization=1048576", "sensing.velocity=backward-difference",
         "sensing.acceleration=finite-difference"),
    ),
    "encoder 2^16, differentiated, 50 Hz filter": (
        "2^16 counts/rev; differences; 50 Hz low-pass on q̈",
        ("sensing.quantization=65536", "sensing.velocity=backward-difference",
         "sensing.acceleration=finite-difference", "sensing.acceleration_filter=50"),
    ),
    "one-sample delay": ("measurements one period late", ("sensing.delay=1",)),
    "Stribeck (Fs = 1.5 Fc), sticking": (
        "static level 75 N·m, vs = 0.05 rad/s; set-valued integrator",
        ("plant.friction.fs=75", "plant.integrator=sticking"),
    ),
    "LuGre": ("σ0 = 1e5, σ1 = 10, Fs = 1.5 Fc", ("plant.friction.model=lugre",
                                                "plant.friction.fs=75")),
    "cogging 10 N·m": ("10·sin(50 q) N·m on both joints",
                       ("plant.friction.cogging_amplitude=10",)),
    "step disturbance": ("τ_d = 30 N·m from t = 10 s",
                         ("plant.disturbance.kind=step", "plant.disturbance.amplitude=30",
                          "plant.disturbance.start=10")),
    "sine disturbance": ("τ_d = 30·sin(2π·2 t) N·m",
                         ("plant.disturbance.kind=sine", "plant.disturbance.amplitude=30",
                          "plant.disturbance.frequency=2")),
    "impulse disturbance": ("300 N·m for 10 ms at t = 10 s",
                            ("plant.disturbance.kind=impulse", "plant.disturbance.amplitude=300",
                             "plant.disturbance.start=10", "plant.disturbance.width=0.01")),
    "payload +2 kg at 10 s": ("point mass at the end effector, unknown to the controller",
                              ("plant.payload.mass=2", "plant.payload.time=10")),
}  # fmt: skip
"""Case name → (description, config overrides on top of the ``normal`` scenario).

The overrides are written as ``--set`` strings, the form ``robustness.json`` and the
report show; :data:`CASE_CHANGES` holds them as typed changes.
"""

CASE_CHANGES: dict[str, dict[str, Any]] = {
    case: override_changes(overrides) for case, (_, overrides) in CASES.items()
}
"""Case name → the typed changes (:func:`fcc_pin.config.replace`) of its overrides."""

CONTROLLERS_STUDIED: tuple[str, ...] = ("tdc", "ntsm", "fcc")


@dataclass
class Robustness:
    """Metrics per case and controller.

    Attributes:
        base: The shared base configuration.
        metrics: ``metrics[case][controller]``.
        saturated: ``saturated[case][controller]``: samples with a clipped torque.
    """

    base: RunConfig
    metrics: dict[str, dict[str, Metrics]] = field(default_factory=dict)
    saturated: dict[str, dict[str, int]] = field(default_factory=dict)

    def fcc_gain(self) -> dict[str, list[float]]:
        """FCC's variance improvement over TDC (%) per case and joint."""
        return {
            case: improvement(by["tdc"].Var, by["fcc"].Var).tolist()
            for case, by in self.metrics.items()
            if "tdc" in by and "fcc" in by
        }

    def to_json(self) -> dict[str, Any]:
        """The ``robustness.json`` document."""
        return {
            "cases": {
                case: {
                    "description": CASES[case][0],
                    "overrides": list(CASES[case][1]),
                    "controllers": {
                        name: {**m.to_dict(), "saturated_samples": self.saturated[case][name]}
                        for name, m in by.items()
                    },
                }
                for case, by in self.metrics.items()
            },
            "fcc_improvement_var_pct": self.fcc_gain(),
            "config": config_to_dict(self.base),
        }


def case_config(base: RunConfig, case: str, controller: str) -> RunConfig:
    """``base`` in the ``normal`` scenario with the case's overrides and ``controller``."""
    return scenario_config(base, "normal", controller).with_(**CASE_CHANGES[case])


def run_robustness(
    base: RunConfig | None = None,
    cases: Sequence[str] = tuple(CASES),
    controllers: Sequence[str] | None = None,
    session: Session | None = None,
    progress: Callable[[str], None] | None = None,
) -> Robustness:
    """Run every (case, controller) pair.

    Args:
        base: Base configuration (default: the paper's setup).
        cases: Case names from :data:`CASES`.
        controllers: Controller names (default: TDC, NTSM and FCC, those registered).
        session: Runs the simulations (e.g. on worker processes; ``None``: here).
        progress: Called with a one-line message after each run.
    """
    base = default_base_config() if base is None else base
    names = [c for c in (controllers or CONTROLLERS_STUDIED) if c in CONTROLLERS]
    configs = {(case, name): case_config(base, case, name) for case in cases for name in names}
    done = 0
    session = Session(workers=1) if session is None else session
    announce_runs("robustness", list(configs.values()), session)
    update = bar(len(configs), unit="run", desc="robustness")

    def report(key: tuple[str, str], outcome: RunOutcome) -> None:
        nonlocal done
        done += 1
        update(done, len(configs))
        if progress is not None and outcome.metrics is not None:
            rms = ", ".join(f"{x:.2e}" for x in outcome.metrics.RMS)
            progress(f"[{done}/{len(configs)}] {key[0]:<44} {key[1]:<5} RMS = {rms} rad")

    study = Robustness(base=base)
    with update:
        results = session.results(configs, report)
    for (case, name), result in results.items():
        study.metrics.setdefault(case, {})[name] = compute_metrics(result)
        study.saturated.setdefault(case, {})[name] = int(np.sum(result.saturation_count))
    return study


def format_table(study: Robustness) -> str:
    """Plain-text table: RMS per joint, mean|Δu|, saturation, FCC's ΔVar% over TDC."""
    gains = study.fcc_gain()
    head = (
        f"{'case':<44}{'ctrl':<6}{'RMS j1':>10}{'RMS j2':>10}{'MAV j1':>10}{'MAV j2':>10}"
        f"{'mean|Δu|':>10}{'sat':>7}   {'FCC ΔVar% j1/j2':>18}"
    )
    lines = ["Robustness (normal friction + one change); errors over the last 3 cycles (rad)",
             head, "-" * len(head)]  # fmt: skip
    for case, by in study.metrics.items():
        for name, m in by.items():
            row = (
                f"{case:<44}{name:<6}{m.RMS[0]:10.2e}{m.RMS[1]:10.2e}{m.MAV[0]:10.2e}"
                f"{m.MAV[1]:10.2e}{np.mean(m.mean_du):10.3f}{study.saturated[case][name]:7d}"
            )
            if name == "fcc" and case in gains:
                row += f"   {gains[case][0]:8.1f} /{gains[case][1]:7.1f}"
            lines.append(row)
    return "\n".join(lines)


def write_robustness(study: Robustness, directory: Path) -> list[Path]:
    """Write ``robustness.json`` and ``table.txt`` into ``directory``.

    The figures are drawn by :func:`fcc_pin.report.robustness_figures.write_robustness_figures`.
    """
    (directory / "robustness.json").write_text(json.dumps(study.to_json(), indent=2) + "\n")
    (directory / "table.txt").write_text(format_table(study) + "\n")
    return [directory / "robustness.json", directory / "table.txt"]
