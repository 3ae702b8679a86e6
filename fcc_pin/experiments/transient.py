"""The transient and the convergence of the paper's three controllers (§4.3, §5).

The paper claims FCC is best "in both transient and steady-state aspects" (§4.3) and has
"fast convergence" and a "faster convergence rate" than TDC (§4.3, §5), but it measures
only the last three cycles of runs whose start it never states. :func:`run_transients`
runs TDC, NTSM and FCC in each friction scenario from three starts:

- ``reference``: on the reference, the default (reuses the reproduction's runs);
- ``rest``: θ(0) = θ_d(0) with θ̇(0) = 0 (the reference starts at θ̇_d(0) = π rad/s);
- ``offset``: θ(0) = θ_d(0) + :data:`OFFSET_RAD` on every joint, θ̇(0) = θ̇_d(0).

:func:`transient_metrics` measures, per joint (definitions are ours; the paper gives none):

- the peak |e| over the first reference cycle (rad);
- the settling time: the time after which |e| stays within :data:`BAND_RAD`
  (∞ when |e| still leaves the band in the last reference cycle);
- the convergence time: the time after which e stays within
  :data:`CONVERGENCE_FRACTION` of its largest deviation from the run's own periodic
  steady state, the last reference cycle (∞ when that happens only in the last cycle);
- the RMS of e over each full reference cycle (rad), whose decay shows the rate.
"""

from __future__ import annotations

import math
from collections.abc import Container, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig
from fcc_pin.experiments.paper import SCENARIOS, scenario_config
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.loop.result import Result
from fcc_pin.loop.trajectory import make_trajectory
from fcc_pin.model.robot import load_robot_from_config
from fcc_pin.runs import Session

__all__ = [
    "BAND_RAD",
    "CONVERGENCE_FRACTION",
    "OFFSET_RAD",
    "STARTS",
    "TRANSIENT_CONTROLLERS",
    "TransientMetrics",
    "Transients",
    "cycle_length",
    "run_transients",
    "transient_metrics",
]

STARTS: tuple[str, ...] = ("reference", "rest", "offset")
"""The initial states compared (see the module docstring)."""

OFFSET_RAD = 0.1
"""Initial position error of the ``offset`` start (rad, every joint)."""

BAND_RAD = 0.01
"""Settling band on |e| (rad): 0.5 % of the paper's 2-rad amplitude, its FCC max error."""

CONVERGENCE_FRACTION = 0.02
"""Convergence: the deviation from the periodic steady state stays below this fraction
of its maximum (the classic 2 % criterion)."""

TRANSIENT_CONTROLLERS: tuple[str, ...] = ("tdc", "ntsm", "fcc")
"""The paper's three controllers."""


@dataclass(frozen=True)
class TransientMetrics:
    """The transient of one run, per joint.

    Attributes:
        peak_first_cycle: max |e| over the first reference cycle (rad).
        settling_time: Time after which |e| ≤ :data:`BAND_RAD` (s; ``inf``: not settled).
        convergence_time: Time after which |e − e_ss| ≤ :data:`CONVERGENCE_FRACTION`·max
            |e − e_ss|, e_ss the last cycle's error at the same phase (s; ``inf``: not
            converged before the last cycle).
        cycle_rms: RMS of e over each full reference cycle (rad), shape ``(cycles, n)``.
        period: The reference period (s).
    """

    peak_first_cycle: np.ndarray
    settling_time: np.ndarray
    convergence_time: np.ndarray
    cycle_rms: np.ndarray
    period: float


@dataclass
class Transients:
    """The transient runs and their metrics, keyed by ``(start, scenario, controller)``.

    Attributes:
        base: The shared configuration.
        results: The runs (the ``reference`` start is the reproduction's, when given).
        metrics: :class:`TransientMetrics` of every run.
    """

    base: RunConfig
    results: dict[tuple[str, str, str], Result] = field(default_factory=dict)
    metrics: dict[tuple[str, str, str], TransientMetrics] = field(default_factory=dict)

    def starts(self) -> list[str]:
        """The starts run, in :data:`STARTS` order."""
        have = {k[0] for k in self.metrics}
        return [s for s in STARTS if s in have]

    def scenarios(self) -> list[str]:
        """The scenarios run, in :data:`~fcc_pin.experiments.paper.SCENARIOS` order."""
        have = {k[1] for k in self.metrics}
        return [s for s in SCENARIOS if s in have]

    def last_cycle_rms(self, scenario: str, name: str) -> dict[str, float]:
        """``name``'s RMS over the last whole reference period per start (rad, mean of joints).

        Starts whose run is shorter than one period have no such cycle and are left out.
        """
        out = {}
        for st in self.starts():
            m = self.metrics.get((st, scenario, name))
            if m is not None and len(m.cycle_rms):
                out[st] = float(m.cycle_rms[-1].mean())
        return out

    def to_json(self) -> dict[str, object]:
        """The metrics as a JSON document (``inf`` as ``null``)."""

        def clean(x: np.ndarray) -> list:
            return [None if not math.isfinite(v) else float(v) for v in np.ravel(x)]

        return {
            f"{start}/{scenario}/{name}": {
                "peak_first_cycle_rad": clean(m.peak_first_cycle),
                "settling_time_s": clean(m.settling_time),
                "convergence_time_s": clean(m.convergence_time),
                "cycle_rms_rad": [clean(row) for row in m.cycle_rms],
            }
            for (start, scenario, name), m in self.metrics.items()
        }


def cycle_length(result: Result) -> int:
    """Samples per reference period (at least one)."""
    period = make_trajectory(result.config.trajectory, result.n_joints).period
    return max(1, int(round(period / result.config.sim.period)))


def _stays_within(outside: np.ndarray, t: np.ndarray, limit: int) -> np.ndarray:
    """Per column, the time after the last ``True`` of ``outside`` (0 if none, s).

    ``inf`` when the last ``True`` is at or after sample ``limit``.
    """
    out = np.zeros(outside.shape[1])
    dt = t[1] - t[0] if t.shape[0] > 1 else 0.0
    for j in range(outside.shape[1]):
        idx = np.flatnonzero(outside[:, j])
        if idx.size == 0:
            continue
        out[j] = math.inf if idx[-1] >= limit else float(t[idx[-1]] + dt)
    return out


def transient_metrics(result: Result) -> TransientMetrics:
    """Peak error of the first cycle, settling and convergence times, per-cycle RMS.

    Args:
        result: One run (at least two reference cycles long for the times to be finite).

    Returns:
        The :class:`TransientMetrics` (definitions in the module docstring).
    """
    e, t = result.error, result.t
    n_samples, p = e.shape[0], cycle_length(result)
    cycles = n_samples // p
    peak = np.max(np.abs(e[: min(p, n_samples)]), axis=0)
    last_start = n_samples - p if cycles >= 1 else 0
    settling = _stays_within(np.abs(e) > BAND_RAD, t, last_start)
    if cycles >= 2:
        phase = (np.arange(last_start) - last_start) % p
        deviation = np.abs(e[:last_start] - e[last_start + phase])
        threshold = CONVERGENCE_FRACTION * deviation.max(axis=0)
        convergence = _stays_within(deviation > threshold, t, last_start - 1)
    else:
        convergence = np.full(e.shape[1], math.inf)
    rms = np.array(
        [np.sqrt(np.mean(e[c * p : (c + 1) * p] ** 2, axis=0)) for c in range(cycles)]
    ).reshape(cycles, e.shape[1])
    return TransientMetrics(peak, settling, convergence, rms, p * result.config.sim.period)


def _start_config(base: RunConfig, start: str, scenario: str, name: str) -> RunConfig:
    """The configuration of one transient run."""
    config = scenario_config(base, scenario, name)
    if start == "reference":
        return config
    if start == "rest":
        changes: dict[str, Any] = {"initial__mode": "rest"}
    elif start == "offset":
        robot = load_robot_from_config(base.robot)
        q0 = make_trajectory(base.trajectory, robot.n_joints, robot.home).evaluate(0.0)[0]
        q0 = np.asarray(q0, dtype=float).ravel() + OFFSET_RAD
        changes = {"initial__mode": "reference", "initial__q": q0.tolist()}
    else:
        raise ValueError(f"start {start!r}: expected one of {', '.join(STARTS)}")
    return config.with_(**changes)


def transient_configs(
    base: RunConfig,
    scenarios: Sequence[str] = tuple(SCENARIOS),
    controllers: Sequence[str] = TRANSIENT_CONTROLLERS,
    starts: Sequence[str] = STARTS,
    reused: Container[tuple[str, str]] = (),
) -> dict[tuple[str, str, str], RunConfig]:
    """The runs to simulate, keyed (start, scenario, controller).

    The ``reference`` start of a (scenario, controller) in ``reused`` is the
    reproduction's own run and is left out.
    """
    return {
        (start, scenario, name): _start_config(base, start, scenario, name)
        for start in starts
        for scenario in scenarios
        for name in controllers
        if not (start == "reference" and (scenario, name) in reused)
    }


def transients_from(
    base: RunConfig,
    results: Mapping[tuple[str, str, str], Result],
    reproduction: Reproduction | None = None,
    scenarios: Sequence[str] = tuple(SCENARIOS),
    controllers: Sequence[str] = TRANSIENT_CONTROLLERS,
    starts: Sequence[str] = STARTS,
) -> Transients:
    """The :class:`Transients` from the runs of :func:`transient_configs` (+ reused ones)."""
    have = reproduction.results if reproduction is not None else {}
    out = Transients(base=base)
    for start in starts:
        for scenario in scenarios:
            for name in controllers:
                key = (start, scenario, name)
                reused = start == "reference" and name in have.get(scenario, {})
                out.results[key] = have[scenario][name] if reused else results[key]
    out.metrics = {k: transient_metrics(r) for k, r in out.results.items()}
    return out


def run_transients(
    base: RunConfig,
    scenarios: Sequence[str] = tuple(SCENARIOS),
    controllers: Sequence[str] = TRANSIENT_CONTROLLERS,
    starts: Sequence[str] = STARTS,
    session: Session | None = None,
    reproduction: Reproduction | None = None,
) -> Transients:
    """Run the paper's controllers from each start and measure their transients.

    Args:
        base: The shared configuration (e.g. the reproduction's).
        scenarios: Friction scenarios.
        controllers: Controller names.
        starts: A subset of :data:`STARTS`.
        session: Runs the simulations (e.g. on worker processes; ``None``: here).
        reproduction: Its runs are reused for the ``reference`` start when present.

    Returns:
        The :class:`Transients`.
    """
    have = reproduction.results if reproduction is not None else {}
    reused = {(sc, n) for sc, by in have.items() for n in by}
    configs = transient_configs(base, scenarios, controllers, starts, reused)
    results = (Session(workers=1) if session is None else session).results(configs)
    return transients_from(base, results, reproduction, scenarios, controllers, starts)
