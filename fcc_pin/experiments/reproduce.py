"""The paper's experiments (Section 4): three friction scenarios × controllers.

:func:`run_reproduction` simulates every (scenario, controller) pair of
:mod:`~fcc_pin.experiments.paper` on the paper's arm; a :class:`Reproduction` holds
their MAV/RMS/Var over the last three reference cycles and the variance improvement
over TDC (Remark 4); :func:`write_reproduction` writes them into an output directory.
The whole command (with the transients, figures and report) is :func:`fcc_pin.reproduce`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.experiments.paper import (
    CONTROLLER_ORDER,
    PAPER,
    SCENARIOS,
    default_base_config,
    scenario_config,
)
from fcc_pin.loop.result import Result
from fcc_pin.runs import Job, RunOutcome, Session, run_jobs
from fcc_pin.runs.metrics import Metrics, compute_metrics, improvement

__all__ = [
    "Reproduction",
    "format_table",
    "reproduction_configs",
    "reproduction_from",
    "run_progress",
    "run_reproduction",
    "write_reproduction",
]

@dataclass
class Reproduction:
    """Metrics of every (scenario, controller) run plus the base config.

    Attributes:
        base: Configuration shared by all runs (friction and controller vary).
        metrics: ``metrics[scenario][controller]``.
        results: The runs' results, same keys (kept in memory for plots).
    """

    base: RunConfig
    metrics: dict[str, dict[str, Metrics]] = field(default_factory=dict)
    results: dict[str, dict[str, Result]] = field(default_factory=dict)

    def improvements(self, baseline: str = "tdc") -> dict[str, dict[str, list[float]]]:
        """Variance improvement (%) of every controller over ``baseline`` per scenario."""
        out: dict[str, dict[str, list[float]]] = {}
        for scenario, by_ctrl in self.metrics.items():
            if baseline not in by_ctrl:
                continue
            base_var = by_ctrl[baseline].Var
            out[scenario] = {
                name: improvement(base_var, m.Var).tolist()
                for name, m in by_ctrl.items()
                if name != baseline
            }
        return out

    def to_json(self) -> dict[str, Any]:
        """The ``results.json`` document."""
        return {
            "scenarios": {
                scenario: {name: m.to_dict() for name, m in by_ctrl.items()}
                for scenario, by_ctrl in self.metrics.items()
            },
            "improvement_var_pct": self.improvements(),
            "paper": PAPER,
            "config": config_to_dict(self.base),
            "scenario_friction": {name: {"fv": f, "fc": f} for name, f in SCENARIOS.items()},
        }


def reproduction_configs(
    base: RunConfig,
    scenarios: Sequence[str] = tuple(SCENARIOS),
    controllers: Sequence[str] = CONTROLLER_ORDER,
) -> dict[tuple[str, str], RunConfig]:
    """The reproduction's runs, keyed (scenario, controller label)."""
    return {
        (scenario, name): scenario_config(base, scenario, name)
        for scenario in scenarios
        for name in controllers
    }


def reproduction_from(base: RunConfig, results: Mapping[tuple[str, str], Result]) -> Reproduction:
    """The reproduction from its runs' results (keys as :func:`reproduction_configs`)."""
    reproduction = Reproduction(base=base)
    for (scenario, name), result in results.items():
        reproduction.metrics.setdefault(scenario, {})[name] = compute_metrics(result)
        reproduction.results.setdefault(scenario, {})[name] = result
    return reproduction


def run_progress(
    progress: Callable[[str], None] | None, total: int
) -> Callable[[Any, RunOutcome], None]:
    """A :meth:`~fcc_pin.runs.Session.results` callback: one line per finished run."""
    done = 0

    def report(key: Any, outcome: RunOutcome) -> None:
        nonlocal done
        done += 1
        if progress is not None and outcome.metrics is not None:
            rms = outcome.metrics.RMS
            label = " ".join(f"{part:<11}" for part in (key if isinstance(key, tuple) else (key,)))
            progress(f"[{done}/{total}] {label} RMS = {', '.join(f'{x:.3e}' for x in rms)} rad")

    return report


def run_reproduction(
    base: RunConfig | None = None,
    scenarios: Sequence[str] = tuple(SCENARIOS),
    controllers: Sequence[str] = CONTROLLER_ORDER,
    progress: Callable[[str], None] | None = None,
    session: Session | None = None,
) -> Reproduction:
    """Simulate every (scenario, controller) pair (in lockstep batches).

    Args:
        base: Shared configuration (defaults: the paper's setup).
        scenarios: Scenario names (``none``, ``normal``, ``significant``).
        controllers: Controller names; each runs with its own default gains.
        progress: Called with a one-line message after each run.
        session: Runs the batches (e.g. on worker processes); ``None``: here.

    Returns:
        The reproduction.

    Raises:
        FccPinError: A run's failure (divergence, bad config), as ``simulate`` raises it.
    """
    base = default_base_config() if base is None else base
    configs = reproduction_configs(base, scenarios, controllers)
    session = Session(workers=1) if session is None else session
    results = session.results(configs, run_progress(progress, len(configs)))
    return reproduction_from(base, results)


def format_table(reproduction: Reproduction) -> str:
    """Plain-text table of MAV/RMS/Var per joint and the Var improvement vs the paper's."""
    gains = reproduction.improvements()
    head = (
        f"{'scenario':<12}{'ctrl':<10}{'MAV j1':>11}{'MAV j2':>11}{'RMS j1':>11}{'RMS j2':>11}"
        f"{'Var j1':>11}{'Var j2':>11}   {'ΔVar% j1 (paper)':>18} {'ΔVar% j2 (paper)':>18}"
    )
    lines = [
        "Tracking over the last 3 reference cycles (rad, rad²); ΔVar% = improvement over TDC",
        head,
        "-" * len(head),
    ]
    for scenario, by_ctrl in reproduction.metrics.items():
        paper = PAPER["improvement_var_pct"].get(scenario)
        for name, m in by_ctrl.items():
            cells = [f"{x:11.3e}" for x in (*m.MAV[:2], *m.RMS[:2], *m.Var[:2])]
            row = f"{scenario:<12}{name:<10}{''.join(cells)}"
            if name in gains.get(scenario, {}):
                ours = gains[scenario][name]
                ref = paper if (name == "fcc" and paper) else [None, None]
                parts = []
                for j in range(min(2, len(ours))):
                    tail = f"({ref[j]:.3f})" if ref[j] is not None else ""
                    parts.append(f"{ours[j]:9.3f} {tail:>8}")
                row += "   " + " ".join(f"{p:>18}" for p in parts)
            lines.append(row)
    return "\n".join(lines)


def _write_run(result: Result, run_dir: Path) -> None:
    """Write one run's ``timeseries.npz`` and ``config.json`` into ``run_dir`` (a job)."""
    result.write_into(run_dir)


def write_reproduction(
    reproduction: Reproduction, directory: Path, session: Session | None = None
) -> None:
    """Write ``results.json``, ``table.txt`` and every run's time series + config.

    Args:
        reproduction: The reproduction.
        directory: An existing directory; the runs go into ``runs/<scenario>/<controller>/``.
        session: Writes the runs on its workers (one job per run, each compressing its
            own ``timeseries.npz``); ``None`` writes them here. The files are the same.
    """
    (directory / "results.json").write_text(json.dumps(reproduction.to_json(), indent=2) + "\n")
    (directory / "table.txt").write_text(format_table(reproduction) + "\n")
    (directory / "config.json").write_text(
        json.dumps(config_to_dict(reproduction.base), indent=2) + "\n"
    )
    jobs = []
    for scenario, by_ctrl in reproduction.results.items():
        for name, result in by_ctrl.items():
            run_dir = directory / "runs" / scenario / name
            run_dir.mkdir(parents=True)
            jobs.append(Job(_write_run, (result, run_dir), cost=0.07))
    run_jobs(jobs, session)
