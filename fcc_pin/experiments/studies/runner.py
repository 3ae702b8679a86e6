"""Running the studies' simulations: executors, compact outcomes, deduplicating runner."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor, Future, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcc_pin.config import config_from_dict, config_to_dict
from fcc_pin.errors import SimulationDivergedError
from fcc_pin.experiments.metrics import Metrics, compute_metrics, window_slice

__all__ = ["InlineExecutor", "RunOutcome", "Runner", "job_cost", "run_job"]

INTEGRATOR_COST: dict[str, float] = {"semi-implicit-euler": 1.0, "rk4": 3.7, "sticking": 1.2}
"""Loop time per sub-step relative to semi-implicit Euler (measured at 10 sub-steps)."""

PERIOD_OVERHEAD = 2.0
"""Per-period cost of the controller and sensing, in semi-implicit-Euler sub-steps."""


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


def run_job(data: dict[str, Any]) -> RunOutcome:
    """Simulate one configuration (a config dict) in a worker; never raises on divergence.

    The robot model is loaded once per worker process and robot section.
    """
    from fcc_pin.loop.simulation import simulate
    from fcc_pin.model.robot import load_robot_from_config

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


def job_cost(data: Mapping[str, Any]) -> float:
    """Relative cost of a job, for scheduling the longest first.

    Proportional to the simulated duration (s) times the work per period: a fixed
    :data:`PERIOD_OVERHEAD` plus the sub-steps weighted by :data:`INTEGRATOR_COST`.
    A 20-s semi-implicit-Euler run at 10 sub-steps costs 20.
    """
    integrator = data.get("plant", {}).get("integrator", "semi-implicit-euler")
    factor = INTEGRATOR_COST.get(integrator, 1.0)
    sim = data.get("sim", {})
    substeps = float(sim.get("substeps", 10))
    per_period = (PERIOD_OVERHEAD + factor * substeps) / (PERIOD_OVERHEAD + 10.0)
    return per_period * float(sim.get("duration", 20.0))


class Runner:
    """Collects configurations, deduplicates them and runs them on one executor.

    Attributes:
        jobs: Job key (the sorted JSON of the config dict) → config dict.
        labels: Job key → the label of the first study that asked for it.
        outcomes: Job key → outcome, filled by :meth:`run`.
    """

    def __init__(self) -> None:
        self.jobs: dict[str, dict[str, Any]] = {}
        self.labels: dict[str, str] = {}
        self.outcomes: dict[str, RunOutcome] = {}

    def add(self, data: dict[str, Any], label: str) -> str:
        """Register a configuration (once per distinct dict) and return its job key."""
        key = json.dumps(data, sort_keys=True)
        if key not in self.jobs:
            self.jobs[key] = data
            self.labels[key] = label
        return key

    def run(self, executor: Executor, progress: Callable[[str], None] | None) -> None:
        """Run every job on ``executor``, the most expensive first (see :func:`job_cost`).

        Args:
            executor: Where the jobs run.
            progress: Called with a one-line message after each finished run.
        """
        order = sorted(self.jobs, key=lambda k: -job_cost(self.jobs[k]))
        futures = {executor.submit(run_job, self.jobs[k]): k for k in order}
        for done, future in enumerate(as_completed(futures), start=1):
            key = futures[future]
            outcome = future.result()
            self.outcomes[key] = outcome
            if progress is not None:
                state = "diverged" if outcome.diverged else f"{outcome.wall_time:.2f} s"
                progress(f"[{done}/{len(futures)}] study run {self.labels[key]} ({state})")
