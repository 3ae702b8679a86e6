"""What the paper leaves open, measured: small simulation studies for the report.

The paper does not state its adaptation rate η, its membership functions, its
integrator, how TDE gets θ̈(t − L), or the arm's initial state. Each study here runs
a small set of simulations around the base configuration and returns a table (a list
of dict rows), computed findings (sentences produced from the numbers only) and
boolean checks, and can draw one figure:

``eta``           FCC's variance improvement over TDC vs η on a log grid from 0 to
                  beyond the onset of instability, for a few membership spans s_max
``integrator``    semi-implicit Euler / RK4 / sticking (set-valued Coulomb friction)
``acceleration``  TDE acceleration from the plant (ideal) or from finite differences
``initial``       start on the reference or at rest

A run counts as *unstable* when it diverges (:class:`~fcc_pin.errors.SimulationDivergedError`),
when a command is clipped at the effort limit inside the metrics window, or when its
chattering mean|Δu| exceeds :data:`CHATTER_LIMIT` × TDC's in the same setting.
Clipping only during the initial transient is reported but is not instability.

All runs of all studies are submitted at once (longest first) to one executor, by
default a 2-process spawn pool; duplicated configurations are simulated once. The
full set is about 60 runs of 20 s and takes ≈ 20 s of wall time on two cores.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig, apply_overrides, config_from_dict, config_to_dict
from fcc_pin.errors import SimulationDivergedError
from fcc_pin.metrics import Metrics, compute_metrics, improvement, window_slice

__all__ = [
    "CHATTER_LIMIT",
    "STUDY_KEYS",
    "InlineExecutor",
    "RunOutcome",
    "Studies",
    "Study",
    "run_studies",
]

CHATTER_LIMIT = 20.0
"""A run whose mean|Δu| exceeds this multiple of TDC's (any joint) counts as unstable."""

STUDY_KEYS: tuple[str, ...] = ("eta", "integrator", "acceleration", "initial")
"""The studies :func:`run_studies` runs by default, in report order."""

SCENARIO_LEVELS: dict[str, float] = {"none": 0.0, "normal": 50.0, "significant": 100.0}
"""Scenario → Fv = Fc (the same as :data:`fcc_pin.reproduce.SCENARIOS`)."""

PAPER_IMPROVEMENT: dict[str, list[float]] = {
    "none": [86.198, 71.286],
    "normal": [96.105, 96.376],
    "significant": [97.885, 97.712],
}
"""The paper's FCC variance improvements (%) per scenario and joint."""

ETA_GRID: tuple[float, ...] = (0.0, 300.0, 1000.0, 3000.0, 1e4, 3e4)
"""η grid of the full study (1/s²); the base config's η is added."""
ETA_GRID_QUICK: tuple[float, ...] = (0.0, 300.0, 3000.0, 3e4)
SPANS: tuple[float, ...] = (0.02, 0.2, 1.0)
"""Membership spans s_max of the full η study (rad/s)."""
SPANS_QUICK: tuple[float, ...] = (0.02, 0.2)
ETA_SCENARIOS: tuple[str, ...] = ("normal",)
"""Scenarios of the η study."""

_VARIANTS: dict[str, tuple[str, str, tuple[str, ...], str, str]] = {
    # key: (config key, title, values, question, noun)
    "integrator": (
        "plant.integrator",
        "Integrator of the plant",
        ("semi-implicit-euler", "rk4", "sticking"),
        "The paper does not say how it integrates the plant. Coulomb friction makes the "
        "dynamics discontinuous at θ̇ = 0, so the integrator decides what happens at each "
        "velocity reversal: semi-implicit Euler and RK4 use sgn(0) = 0 and chatter "
        "through zero, `sticking` solves set-valued friction and lets a joint stop.",
        "integrator",
    ),
    "acceleration": (
        "sensing.acceleration",
        "Source of TDE's acceleration θ̈(t − L)",
        ("ideal", "finite-difference"),
        "TDE needs the last period's acceleration. A simulation can hand the controller "
        "the plant's true θ̈ (`ideal`); a robot has to difference sampled positions, "
        "(θ_k − 2θ_{k−1} + θ_{k−2})/L² (`finite-difference`).",
        "acceleration source",
    ),
    "initial": (
        "initial.mode",
        "Initial state of the arm",
        ("reference", "rest"),
        "The paper does not give θ(0) or θ̇(0). `reference` starts on the trajectory "
        "(θ̇(0) = θ̇_d(0) = π rad/s); `rest` starts at θ_d(0) with θ̇(0) = 0, so the "
        "controllers first have to catch up.",
        "initial state",
    ),
}


# ----------------------------------------------------------------------------- running


class InlineExecutor(Executor):
    """An :class:`~concurrent.futures.Executor` that runs each task at submission.

    Useful on one core, under a debugger, or where spawning processes is not allowed.
    """

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        """Run ``fn(*args, **kwargs)`` now and return its completed future."""
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - delivered through the future
            future.set_exception(exc)
        return future


@dataclass(frozen=True)
class RunOutcome:
    """Compact outcome of one study run (no time series).

    Attributes:
        metrics: Metrics over the metrics window, ``None`` when the run diverged.
        saturation: Samples clipped at the effort limit, per joint (whole run).
        window_saturation: Samples clipped inside the metrics window, per joint.
        last_saturation: Time (s) of the last clipped sample, or ``None``.
        diverged_at: Time (s) at which the run diverged, or ``None``.
        message: The divergence message, or ``""``.
        wall_time: Seconds the simulation loop took.
    """

    metrics: Metrics | None
    saturation: tuple[int, ...] = ()
    window_saturation: tuple[int, ...] = ()
    last_saturation: float | None = None
    diverged_at: float | None = None
    message: str = ""
    wall_time: float = 0.0

    @property
    def diverged(self) -> bool:
        """Whether the run stopped with :class:`~fcc_pin.errors.SimulationDivergedError`."""
        return self.metrics is None


_WORKER_ROBOTS: dict[str, Any] = {}


def _run_job(data: dict[str, Any]) -> RunOutcome:
    """Simulate one configuration (a config dict) in a worker; never raises on divergence."""
    from fcc_pin.robot import load_robot_from_config
    from fcc_pin.simulation import simulate

    config = config_from_dict(data)
    key = json.dumps(config_to_dict(config.robot), sort_keys=True)
    if key not in _WORKER_ROBOTS:
        _WORKER_ROBOTS[key] = load_robot_from_config(config.robot)
    started = time.perf_counter()
    try:
        result = simulate(config, robot=_WORKER_ROBOTS[key])
    except SimulationDivergedError as exc:
        return RunOutcome(
            None,
            diverged_at=float(exc.time),
            message=str(exc),
            wall_time=time.perf_counter() - started,
        )
    clipped = result.u_cmd != result.u
    window = window_slice(result)
    hits = np.flatnonzero(clipped.any(axis=1))
    return RunOutcome(
        compute_metrics(result),
        saturation=tuple(int(x) for x in clipped.sum(axis=0)),
        window_saturation=tuple(int(x) for x in clipped[window].sum(axis=0)),
        last_saturation=float(result.t[hits[-1]]) if hits.size else None,
        wall_time=result.wall_time,
    )


def _job_cost(data: Mapping[str, Any]) -> float:
    """Relative cost of a job (for scheduling the longest first)."""
    integrator = data.get("plant", {}).get("integrator", "semi-implicit-euler")
    factor = {"rk4": 3.7, "sticking": 1.2}.get(integrator, 1.0)
    return factor * float(data.get("sim", {}).get("duration", 20.0))


class _Runner:
    """Collects configurations, deduplicates them and runs them on one executor."""

    def __init__(self) -> None:
        self.jobs: dict[str, dict[str, Any]] = {}
        self.labels: dict[str, str] = {}
        self.outcomes: dict[str, RunOutcome] = {}

    def add(self, data: dict[str, Any], label: str) -> str:
        key = json.dumps(data, sort_keys=True)
        if key not in self.jobs:
            self.jobs[key] = data
            self.labels[key] = label
        return key

    def run(self, executor: Executor, progress: Callable[[str], None] | None) -> None:
        order = sorted(self.jobs, key=lambda k: -_job_cost(self.jobs[k]))
        futures = {executor.submit(_run_job, self.jobs[k]): k for k in order}
        for done, future in enumerate(as_completed(futures), start=1):
            key = futures[future]
            outcome = future.result()
            self.outcomes[key] = outcome
            if progress is not None:
                state = "diverged" if outcome.diverged else f"{outcome.wall_time:.2f} s"
                progress(f"[{done}/{len(futures)}] study run {self.labels[key]} ({state})")


# ----------------------------------------------------------------------------- results


@dataclass
class Study:
    """One study: its question, table, findings and checks.

    Attributes:
        key: Short name (``eta``, ``integrator``, ``acceleration``, ``initial``).
        title: Heading for the report.
        question: What the paper leaves open and why it matters.
        columns: Column names of ``rows``, in display order.
        rows: The table, one dict per row (numbers are floats, ``None`` when missing).
        findings: Sentences computed from the rows (no other source).
        checks: Named yes/no results behind the findings (``None``: not testable).
        data: Extra structured results (e.g. per-span onsets) for plotting and JSON.
    """

    key: str
    title: str
    question: str
    columns: list[str]
    rows: list[dict[str, Any]]
    findings: list[str] = field(default_factory=list)
    checks: dict[str, bool | None] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def figure_name(self) -> str:
        """File name of the study's figure."""
        return f"study_{self.key}.png"

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable form (NaN becomes ``None``)."""
        return _clean(
            {
                "key": self.key,
                "title": self.title,
                "question": self.question,
                "columns": self.columns,
                "rows": self.rows,
                "findings": self.findings,
                "checks": self.checks,
                "data": self.data,
            }
        )


@dataclass
class Studies:
    """All studies of one :func:`run_studies` call.

    Attributes:
        studies: Key → study, in report order.
        base: The base configuration every run varies.
        quick: Whether the short test variant was run.
        n_runs: Distinct simulations run.
        wall_time: Wall-clock seconds of all runs together.
        cpu_time: Sum of the simulations' loop times (s).
    """

    studies: dict[str, Study]
    base: RunConfig
    quick: bool
    n_runs: int
    wall_time: float
    cpu_time: float

    def __iter__(self):  # noqa: ANN204, D105
        return iter(self.studies.values())

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable summary of every study."""
        return {
            "quick": self.quick,
            "n_runs": self.n_runs,
            "wall_time_s": self.wall_time,
            "cpu_time_s": self.cpu_time,
            "studies": {k: s.to_json() for k, s in self.studies.items()},
        }

    def write_figures(self, directory: str | os.PathLike[str]) -> list[Path]:
        """Write ``study_<key>.png`` for every study into ``directory``.

        Returns:
            The PNG paths.
        """
        from fcc_pin.plots import save_figure

        directory = Path(directory)
        paths = []
        for study in self.studies.values():
            fig = study_figure(study)
            if fig is not None:
                paths.append(save_figure(fig, directory / study.figure_name))
        return paths


def _clean(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return _clean(value.item())
    if isinstance(value, np.bool_):
        return bool(value)
    return value


# ----------------------------------------------------------------------------- helpers


def _scenario_data(
    base: dict[str, Any], scenario: str, controller: str, changes: Sequence[str] = ()
) -> dict[str, Any]:
    level = SCENARIO_LEVELS[scenario]
    data = base
    if data["controller"]["name"] != controller:
        data = apply_overrides(data, [f"controller.name={controller}"])
    data = apply_overrides(
        data, [f"plant.friction.fv={level}", f"plant.friction.fc={level}", *changes]
    )
    return config_to_dict(config_from_dict(data))  # validated and normalised


def _fmt(x: float | None, spec: str = ".3g") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return format(x, spec)


def _status(outcome: RunOutcome, tdc: RunOutcome | None) -> tuple[str, float]:
    """(status, chattering ratio vs TDC) of a run."""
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


def _stable(status: str) -> bool:
    return status.startswith("stable")


def _yes(flag: bool | None) -> str:
    return "not testable" if flag is None else ("yes" if flag else "no")


def _base_dict(base: RunConfig, quick: bool) -> dict[str, Any]:
    data = config_to_dict(base)
    if quick:
        data = apply_overrides(data, ["sim.duration=4", "metrics.window_periods=0.5"])
    # studies compare TDC and FCC; FCC's own parameters come from the base when it is FCC
    return data


def _fcc_base(base: dict[str, Any]) -> dict[str, Any]:
    if base["controller"]["name"] == "fcc":
        return base
    return apply_overrides(base, ["controller.name=fcc"])


# ----------------------------------------------------------------------------- η study


def _plan_eta(runner: _Runner, base: dict[str, Any], quick: bool) -> dict[str, Any]:
    fcc = _fcc_base(base)
    default_eta = fcc["controller"]["eta"]
    default_span = fcc["controller"]["s_max"]
    grid = set(ETA_GRID_QUICK if quick else ETA_GRID)
    if isinstance(default_eta, (int, float)):
        grid.add(float(default_eta))
    etas = sorted(grid)
    spans = list(SPANS_QUICK if quick else SPANS)
    if isinstance(default_span, (int, float)) and float(default_span) not in spans:
        spans = sorted([*spans, float(default_span)])
    plan: dict[str, Any] = {
        "etas": etas,
        "spans": spans,
        "scenarios": list(ETA_SCENARIOS),
        "default_eta": default_eta,
        "default_span": default_span,
        "tdc": {},
        "fcc": {},
    }
    for scenario in ETA_SCENARIOS:
        plan["tdc"][scenario] = runner.add(
            _scenario_data(base, scenario, "tdc"), f"eta {scenario} tdc"
        )
        # with η = 0 and θ(0) = 0 FCC is TDC whatever the sets: run that point once
        shared_zero = fcc["controller"].get("theta0", 0.0) in (0, 0.0)
        for span in spans:
            for eta in etas:
                run_span = spans[0] if (eta == 0 and shared_zero) else span
                data = _scenario_data(
                    fcc,
                    scenario,
                    "fcc",
                    [f"controller.eta={eta!r}", f"controller.s_max={run_span!r}"],
                )
                plan["fcc"][(scenario, span, eta)] = runner.add(
                    data, f"eta {scenario} s_max={span:g} eta={eta:g}"
                )
    return plan


def _build_eta(plan: dict[str, Any], outcomes: Mapping[str, RunOutcome]) -> Study:
    rows: list[dict[str, Any]] = []
    onsets: dict[str, dict[str, Any]] = {}
    checks: dict[str, bool | None] = {}
    findings: list[str] = []
    default_eta = plan["default_eta"]
    monotone_all, beats_all, default_stable_all = True, True, True
    for scenario in plan["scenarios"]:
        tdc = outcomes[plan["tdc"][scenario]]
        for span in plan["spans"]:
            last_stable, first_unstable = None, None
            gains_stable: list[list[float]] = []
            for eta in plan["etas"]:
                out = outcomes[plan["fcc"][(scenario, span, eta)]]
                status, ratio = _status(out, tdc)
                gain = [math.nan, math.nan]
                rms = [math.nan, math.nan]
                if out.metrics is not None and tdc.metrics is not None:
                    gain = improvement(tdc.metrics.Var, out.metrics.Var).tolist()
                    rms = list(out.metrics.RMS)
                rows.append(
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
                if _stable(status) and first_unstable is None:
                    last_stable = eta
                    if eta > 0:
                        gains_stable.append(gain)
                elif not _stable(status) and first_unstable is None:
                    first_unstable = eta
            onsets[f"{scenario}/{span:g}"] = {
                "scenario": scenario,
                "s_max": span,
                "last_stable": last_stable,
                "first_unstable": first_unstable,
            }
            g = np.array(gains_stable, dtype=float)
            monotone = bool(g.shape[0] < 2 or np.all(np.diff(g, axis=0) >= -1e-9))
            beats = bool(g.size == 0 or np.all(g > 0))
            default_stable = any(
                _stable(r["status"])
                for r in rows
                if r["scenario"] == scenario
                and r["s_max (rad/s)"] == span
                and r["η (1/s²)"] == default_eta
            )
            monotone_all &= monotone
            beats_all &= beats
            default_stable_all &= default_stable
            if first_unstable is None:
                onset = f"no instability up to η = {plan['etas'][-1]:g}"
            elif last_stable is None:
                onset = f"unstable already at η = {first_unstable:g}"
            else:
                onset = f"onset of instability between η = {last_stable:g} and {first_unstable:g}"
            best = (
                f"; best stable ΔVar% {np.nanmax(g, axis=0)[0]:.2f} / "
                f"{np.nanmax(g, axis=0)[1]:.2f} (j1/j2)"
                if g.size
                else ""
            )
            findings.append(
                f"`{scenario}`, s_max = {span:g} rad/s: {onset}{best}; the improvement "
                f"{'rises' if monotone else 'does not rise'} monotonically with η over the "
                "stable range."
            )
            if (
                isinstance(default_eta, (int, float))
                and first_unstable is not None
                and default_eta > 0
            ):
                onsets[f"{scenario}/{span:g}"]["margin"] = first_unstable / default_eta
    checks["improvement_monotone_in_eta"] = monotone_all
    checks["fcc_beats_tdc_at_every_stable_eta"] = beats_all
    checks["default_eta_stable_for_every_span"] = default_stable_all
    findings.append(
        f"FCC beats TDC (ΔVar% > 0 on both joints) at every stable η > 0 tested: "
        f"{_yes(beats_all)}. The default η = {_fmt(default_eta, 'g')} is stable for every "
        f"s_max tested: {_yes(default_stable_all)}."
    )
    margins = [o["margin"] for o in onsets.values() if "margin" in o]
    if margins:
        findings.append(
            f"The first unstable η on the grid is {min(margins):.3g}× to {max(margins):.3g}× "
            "the default η (grid resolution: about ×3)."
        )
    spans = plan["spans"]
    first = [onsets[f"{s}/{w:g}"]["first_unstable"] for s in plan["scenarios"] for w in spans]
    known = [f for f in first if f is not None]
    if len(known) == len(first) and len(first) > 1:
        earlier = all(a <= b for a, b in zip(known, known[1:], strict=False))
        checks["narrow_span_destabilises_earlier"] = earlier
        findings.append(
            f"A narrower membership span goes unstable at a smaller or equal η: {_yes(earlier)}."
        )
    columns = [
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
    return Study(
        key="eta",
        title="FCC's adaptation rate η and membership span s_max",
        question=(
            "The paper gives M̄, k1 and k2 but not η, the membership functions or θ(0). "
            "η = 0 with θ(0) = 0 is exactly TDC; too large an η destabilises the loop. "
            "Unstable means: diverged, clipped at the effort limit in the metrics window, or "
            "mean|Δu| above "
            f"{CHATTER_LIMIT:g}× TDC's."
        ),
        columns=columns,
        rows=rows,
        findings=findings,
        checks=checks,
        data={
            "onsets": onsets,
            "etas": plan["etas"],
            "spans": spans,
            "default_eta": default_eta,
            "default_span": plan["default_span"],
        },
    )


# ----------------------------------------------------------------------------- variant studies


def _plan_variant(runner: _Runner, base: dict[str, Any], key: str) -> dict[str, Any]:
    config_key, _title, values, _question, _noun = _VARIANTS[key]
    fcc = _fcc_base(base)
    section, name = config_key.split(".")
    default = base[section][name]
    plan: dict[str, Any] = {"key": key, "values": list(values), "default": default, "runs": {}}
    for value in values:
        for scenario in SCENARIO_LEVELS:
            change = [f"{config_key}={value}"]
            plan["runs"][(value, scenario, "tdc")] = runner.add(
                _scenario_data(base, scenario, "tdc", change), f"{key} {value} {scenario} tdc"
            )
            plan["runs"][(value, scenario, "fcc")] = runner.add(
                _scenario_data(fcc, scenario, "fcc", change), f"{key} {value} {scenario} fcc"
            )
    return plan


def _build_variant(plan: dict[str, Any], outcomes: Mapping[str, RunOutcome]) -> Study:
    key = plan["key"]
    _config_key, title, _values, question, noun = _VARIANTS[key]
    rows: list[dict[str, Any]] = []
    gains: dict[str, dict[str, list[float]]] = {}
    tdc_var: dict[str, dict[str, list[float]]] = {}
    statuses: dict[str, dict[str, str]] = {}
    for value in plan["values"]:
        gains[value], tdc_var[value], statuses[value] = {}, {}, {}
        for scenario in SCENARIO_LEVELS:
            tdc = outcomes[plan["runs"][(value, scenario, "tdc")]]
            fcc = outcomes[plan["runs"][(value, scenario, "fcc")]]
            status_t, _ = _status(tdc, None)
            status_f, _ = _status(fcc, tdc)
            nan2 = [math.nan, math.nan]
            tv = list(tdc.metrics.Var) if tdc.metrics else nan2
            fv = list(fcc.metrics.Var) if fcc.metrics else nan2
            gain = improvement(tv, fv).tolist() if tdc.metrics and fcc.metrics else nan2
            gains[value][scenario], tdc_var[value][scenario] = gain, tv
            statuses[value][scenario] = f"{status_t} / {status_f}"
            paper = PAPER_IMPROVEMENT.get(scenario, nan2)
            rows.append(
                {
                    "variant": value + (" (default)" if value == plan["default"] else ""),
                    "scenario": scenario,
                    "TDC Var j1 (rad²)": tv[0],
                    "TDC Var j2 (rad²)": tv[1],
                    "FCC Var j1 (rad²)": fv[0],
                    "FCC Var j2 (rad²)": fv[1],
                    "ΔVar% j1": gain[0],
                    "ΔVar% j2": gain[1],
                    "paper ΔVar% j1": paper[0],
                    "paper ΔVar% j2": paper[1],
                    "status TDC / FCC": statuses[value][scenario],
                }
            )
    findings, checks = _variant_findings(noun, plan["values"], gains, tdc_var, statuses)
    columns = [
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
    return Study(
        key=key,
        title=title,
        question=question,
        columns=columns,
        rows=rows,
        findings=findings,
        checks=checks,
        data={
            "values": plan["values"],
            "default": plan["default"],
            "gains": gains,
            "tdc_var": tdc_var,
        },
    )


def _variant_findings(
    noun: str,
    values: Sequence[str],
    gains: Mapping[str, Mapping[str, Sequence[float]]],
    tdc_var: Mapping[str, Mapping[str, Sequence[float]]],
    statuses: Mapping[str, Mapping[str, str]],
) -> tuple[list[str], dict[str, bool | None]]:
    """Robustness sentences for a study that varies one setting (computed from the data)."""
    findings: list[str] = []
    checks: dict[str, bool | None] = {}
    scenarios = list(SCENARIO_LEVELS)
    n_joints = 2

    beats = {v: [s for s in scenarios if all(g > 0 for g in gains[v][s])] for v in values}
    all_beat = all(len(beats[v]) == len(scenarios) for v in values)
    checks["fcc_beats_tdc_everywhere"] = all_beat
    per_setting: dict[str, list[str]] = {
        "FCC beats TDC in every scenario": [v for v in values if len(beats[v]) == len(scenarios)]
    }
    detail = "; ".join(f"{v}: {len(beats[v])}/{len(scenarios)} scenarios" for v in values)
    findings.append(
        f"FCC beats TDC (lower Var on both joints) in every scenario under every {noun} "
        f"tested: {_yes(all_beat)} ({detail})."
    )

    for j in range(n_joints):
        grows = []
        for v in values:
            seq = np.array([gains[v][s][j] for s in scenarios], dtype=float)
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

    ranges = []
    for s in scenarios:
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
    for s in scenarios:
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
    above = [
        (v, s, j)
        for v in values
        for s in scenarios
        for j in range(n_joints)
        if math.isfinite(gains[v][s][j]) and gains[v][s][j] > PAPER_IMPROVEMENT[s][j]
    ]
    total = len(values) * len(scenarios) * n_joints
    findings.append(
        f"Our improvement exceeds the paper's in {len(above)}/{total} ({noun}, scenario, "
        "joint) cases."
    )
    unstable = [
        f"{v}/{s}"
        for v in values
        for s in scenarios
        if not all(_stable(x.strip()) for x in statuses[v][s].split(" / "))
    ]
    clipped = [f"{v}/{s}" for v in values for s in scenarios if "clipped" in statuses[v][s]]
    checks["all_runs_stable"] = not unstable
    if unstable:
        findings.append(f"Runs not stable: {', '.join(unstable)}.")
    if clipped:
        findings.append(
            f"Runs clipped at the effort limit only during the initial transient: "
            f"{', '.join(clipped)}."
        )
    findings.append(_verdict(noun, values, per_setting))
    return findings, checks


def _verdict(noun: str, values: Sequence[str], per_setting: Mapping[str, Sequence[str]]) -> str:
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


# ----------------------------------------------------------------------------- figures


def study_figure(study: Study) -> Any:
    """The study's figure (:class:`matplotlib.figure.Figure`), or ``None`` when empty."""
    if not study.rows:
        return None
    if study.key == "eta":
        return _eta_figure(study)
    return _variant_figure(study)


def _eta_figure(study: Study) -> Any:
    from fcc_pin.plots import new_figure

    fig = new_figure(11, 4.4, bottom=1.05, wspace=0.25)
    left, right = fig.subplots(1, 2)
    colors = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e")
    spans = study.data["spans"]
    for scenario in dict.fromkeys(r["scenario"] for r in study.rows):
        for i, span in enumerate(spans):
            rows = [
                r for r in study.rows if r["scenario"] == scenario and r["s_max (rad/s)"] == span
            ]
            eta = np.array([r["η (1/s²)"] for r in rows])
            stable = np.array([_stable(r["status"]) for r in rows])
            for j, ls in ((0, "-"), (1, ":")):
                g = np.array([r[f"ΔVar% j{j + 1}"] for r in rows], dtype=float)
                ratio = 1.0 - g / 100.0
                label = f"s_max = {span:g}, joint {j + 1}"
                color = colors[i % len(colors)]
                left.plot(eta[stable], g[stable], ls=ls, marker="o", ms=3, color=color, label=label)
                right.plot(
                    eta[stable], ratio[stable], ls=ls, marker="o", ms=3, color=color, label=label
                )
            bad = eta[~stable]
            if bad.size:
                left.plot(
                    bad,
                    np.full(bad.size, 102.0 + 3.0 * i),
                    "x",
                    color=colors[i % len(colors)],
                    ms=7,
                    mew=2,
                )
    default = study.data.get("default_eta")
    for ax in (left, right):
        ax.set_xscale("symlog", linthresh=100.0)
        ax.set_xlabel("adaptation rate η (1/s²), symlog (η = 0 is TDC)")
        ax.grid(True, alpha=0.3)
        if isinstance(default, (int, float)):
            ax.axvline(default, color="0.4", ls="--", lw=1)
    left.set_ylabel("FCC variance improvement over TDC (%)")
    left.set_ylim(min(-5.0, left.get_ylim()[0]), 110)
    left.set_title("ΔVar% (× above 100: unstable η)", fontsize=10, loc="left")
    right.set_yscale("log")
    right.set_ylabel("Var_FCC / Var_TDC, log scale")
    right.set_title("variance ratio (dashed line: default η)", fontsize=10, loc="left")
    handles, labels = left.get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        loc="lower center",
        ncol=min(len(labels), 6),
        frameon=False,
        fontsize=8,
    )
    fig.suptitle(
        f"{study.title} — scenario {', '.join(dict.fromkeys(r['scenario'] for r in study.rows))}"
    )
    return fig


def _variant_figure(study: Study) -> Any:
    from fcc_pin.plots import new_figure

    values = study.data["values"]
    scenarios = list(SCENARIO_LEVELS)
    fig = new_figure(11, 4.4, bottom=1.05, wspace=0.25)
    left, right = fig.subplots(1, 2)
    x = np.arange(len(scenarios) * 2)
    labels = [f"{s}\njoint {j + 1}" for s in scenarios for j in range(2)]
    labels = [label.replace("significant", "signif.") for label in labels]
    width = 0.8 / len(values)
    colors = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")
    for i, v in enumerate(values):
        offset = (i - (len(values) - 1) / 2) * width
        ratio = [1.0 - study.data["gains"][v][s][j] / 100.0 for s in scenarios for j in range(2)]
        tv = [study.data["tdc_var"][v][s][j] for s in scenarios for j in range(2)]
        tag = v + (" (default)" if v == study.data["default"] else "")
        left.bar(
            x + offset,
            np.where(np.array(ratio) > 0, ratio, np.nan),
            width,
            color=colors[i % len(colors)],
            label=tag,
        )
        right.bar(x + offset, tv, width, color=colors[i % len(colors)], label=tag)
    paper = [1.0 - PAPER_IMPROVEMENT[s][j] / 100.0 for s in scenarios for j in range(2)]
    left.plot(x, paper, "k_", ms=18, mew=2, label="paper")
    left.set_yscale("log")
    left.set_ylabel("Var_FCC / Var_TDC = 1 − ΔVar%/100 (log)")
    right.set_yscale("log")
    right.set_ylabel("TDC variance (rad²), log scale")
    for ax in (left, right):
        ax.set_xticks(x, labels)
        ax.grid(True, axis="y", alpha=0.3)
    left.set_title("FCC relative to TDC (lower is better)", fontsize=10, loc="left")
    right.set_title("TDC's absolute level", fontsize=10, loc="left")
    handles, names = left.get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=len(names), frameon=False)
    fig.suptitle(study.title)
    return fig


# ----------------------------------------------------------------------------- entry point


def run_studies(
    base_config: RunConfig | None = None,
    executor: Executor | None = None,
    progress: Callable[[str], None] | None = None,
    quick: bool = False,
    studies: Iterable[str] = STUDY_KEYS,
    max_workers: int = 2,
) -> Studies:
    """Run the studies of what the paper leaves open.

    Args:
        base_config: The configuration every run varies (the reproduction's base;
            default: the paper's setup). Its controller section supplies FCC's η,
            s_max and fuzzy sets when it is FCC (TDC always runs with defaults
            expanded from the shared TDE gains of the base).
        executor: Where to run the simulations. ``None`` starts a spawn
            :class:`~concurrent.futures.ProcessPoolExecutor` of ``max_workers`` and
            shuts it down afterwards; a given executor is left running. Pass
            :class:`InlineExecutor` to run everything in this process.
        progress: Called with a one-line message after each run.
        quick: Short runs (4 s, metrics over the last half reference period) and a
            coarse η grid, for tests.
        studies: Which of :data:`STUDY_KEYS` to run.
        max_workers: Pool size when ``executor`` is ``None``.

    Returns:
        The studies with their tables, findings and checks.
    """
    from fcc_pin.reproduce import default_base_config

    base_config = default_base_config() if base_config is None else base_config
    keys = [k for k in STUDY_KEYS if k in set(studies)]
    base = _base_dict(base_config, quick)
    runner = _Runner()
    plans: dict[str, dict[str, Any]] = {}
    for key in keys:
        plans[key] = (
            _plan_eta(runner, base, quick) if key == "eta" else _plan_variant(runner, base, key)
        )
    started = time.perf_counter()
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(
            max_workers=max_workers, mp_context=multiprocessing.get_context("spawn")
        )
    try:
        runner.run(executor, progress)
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    wall = time.perf_counter() - started
    built = {
        key: _build_eta(plans[key], runner.outcomes)
        if key == "eta"
        else _build_variant(plans[key], runner.outcomes)
        for key in keys
    }
    return Studies(
        studies=built,
        base=base_config,
        quick=quick,
        n_runs=len(runner.jobs),
        wall_time=wall,
        cpu_time=float(sum(o.wall_time for o in runner.outcomes.values())),
    )
