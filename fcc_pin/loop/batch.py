"""Many runs of one robot in lockstep: the batch engine behind sweeps and studies.

:func:`simulate_batch` takes any list of configurations and returns, in the same
order, each run's :class:`~fcc_pin.loop.result.Result` or the error that
:func:`~fcc_pin.loop.simulation.simulate` would raise for it (never raising it).

Runs that share the robot, the integrator, period, sub-steps, duration, controller
type and sensing kind step together: per control period one compiled kernel senses
all of them, one runs every controller's law (:attr:`Controller.batch_law`), one
saturates, and per sub-step one batched Pinocchio call plus one kernel advance every
plant (:class:`~fcc_pin.plant.batch.BatchPlant`). Every setting that is a number —
gains, η, s_max, M̄, friction, external torque, disturbances, noise seed, delay,
initial state, reference — may differ between the runs of a batch. A run that
diverges is stopped and reported at the same sample as alone; the others go on.

Every run computes exactly what it computes alone — the same Pinocchio calls (the
single plant, too, runs ABA as Pinocchio's batched ABA over one column) and the same
compiled kernels on its own slice of the stacked arrays — so its result is bit for bit
that of :func:`simulate`, whatever else shares its batch, the batch size or the
threads. This matters beyond tidiness: near and past a stability boundary a run is
chaotic, and any round-off difference grows to percent-level differences in Var.
Runs without a batched path (MuJoCo, a payload change) run alone; a model-based
controller (``ctc``) steps with the batch but its law is called run by run.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from fcc_pin.config import RobotConfig, RunConfig
from fcc_pin.controllers.base import OBS_ROWS
from fcc_pin.errors import FccPinError, SimulationDivergedError
from fcc_pin.loop import batch_kernels as bk
from fcc_pin.loop.memory import CHUNK
from fcc_pin.loop.recorder import SERIES
from fcc_pin.loop.result import Result
from fcc_pin.loop.simulation import (
    CHECK_EVERY,
    PreparedRun,
    check_block,
    finish_run,
    prepare_run,
    reference_chunk,
    run_prepared,
)
from fcc_pin.model.robot import Robot, load_robot_from_config
from fcc_pin.plant.batch import BatchPlant, batch_key, unbatchable_reason

Outcome = Result | FccPinError
"""What one run of a batch gives: its result, or the error it stopped with."""

MAX_BATCH = 64
"""Runs stepped together at most (each keeps its logs in memory until the batch ends)."""


def _stack(values: Sequence[Any]) -> np.ndarray:
    if isinstance(values[0], np.ndarray):
        return np.ascontiguousarray(np.stack(values))
    return np.asarray(values, dtype=float)


def group_key(run: PreparedRun) -> tuple | None:
    """Runs with equal keys step together; ``None`` for a run without a batched path."""
    if unbatchable_reason(run.plant) is not None:
        return None
    controller, sensor = run.controller, run.sensor
    shapes = tuple(np.shape(a) for a in controller.batch_arguments())
    kind = "ideal" if sensor.ideal else "realistic"
    if sensor.ideal and sensor.acceleration == "finite-difference":
        kind = "finite-difference"
    return (id(run.robot), batch_key(run.plant), run.n_steps, type(controller), shapes,
            controller.log.shape, kind)  # fmt: skip


class _Sensing:
    """The stacked sensor state of a batch and the kernel call of one sample."""

    def __init__(self, runs: Sequence[PreparedRun], kind: str, plant: BatchPlant) -> None:
        sensors = [run.sensor for run in runs]
        self.kind, self.plant = kind, plant
        self.acc_row = int(plant.acceleration_row)
        self.history = _stack([s._history for s in sensors])
        self.inv_period = 1.0 / sensors[0].period
        self.inv_period_sq = sensors[0]._inv_period_sq
        if kind == "realistic":
            self.noise_q = _stack([s._noise_q for s in sensors])
            self.noise_dq = _stack([s._noise_dq for s in sensors])
            self.count = _stack([s._count for s in sensors])
            self.fd = np.array([s.acceleration == "finite-difference" for s in sensors])
            self.bd = np.array([bool(s._bd) for s in sensors])
            self.delay = np.array([s._delay for s in sensors], dtype=np.int64)
            slots = int(self.delay.max()) + 1
            n = plant.n
            self.buffer = np.zeros((len(runs), slots, 3, n))
            self.filtered = _stack([s._filtered for s in sensors])
            self.alpha = _stack([s._alpha for s in sensors])

    def sample(self, k: int, row: int, ref: np.ndarray, obs: np.ndarray, q_log: np.ndarray,
               dq_log: np.ndarray, active: np.ndarray) -> None:  # fmt: skip
        """Fill every active run's observation of sample ``k`` (chunk row ``row``)."""
        work = self.plant.work
        if self.kind == "ideal":
            bk.sample_ideal_batch(row, work, self.acc_row, ref, obs, q_log, dq_log, active)
        elif self.kind == "finite-difference":
            bk.sample_finite_difference_batch(row, work, self.history, self.inv_period_sq, ref,
                                              obs, q_log, dq_log, active)  # fmt: skip
        else:
            bk.sample_realistic_batch(
                k, row, work, self.acc_row, ref, obs, q_log, dq_log, self.noise_q,
                self.noise_dq, self.count, self.fd, self.bd, self.history, self.inv_period,
                self.inv_period_sq, self.buffer, self.delay, self.filtered, self.alpha, active,
            )  # fmt: skip


def _run_group(runs: Sequence[PreparedRun], kind: str, threads: int) -> list[Outcome]:
    """Step ``runs`` (one group key) together; their outcomes in order."""
    size, first = len(runs), runs[0]
    n, period, n_steps = first.robot.n_joints, first.config.sim.period, first.n_steps
    rows = min(CHUNK, n_steps)
    plant = BatchPlant([run.plant for run in runs], threads)
    sensing = _Sensing(runs, kind, plant)
    controllers = [run.controller for run in runs]
    obs = np.zeros((size, OBS_ROWS, n))
    log = _stack([c.log for c in controllers])
    logs = {name: np.empty((size, rows, n)) for name in SERIES[1:]}
    for b, (run, c) in enumerate(zip(runs, controllers, strict=True)):
        c.obs, c.log = obs[b], log[b]
        for name, stacked in logs.items():
            run.recorder.buffers[name] = stacked[b]
    law = type(controllers[0]).batch_law
    arguments = [c.batch_arguments() for c in controllers]
    stacked_args = tuple(_stack([a[i] for a in arguments]) for i in range(len(arguments[0])))
    ref = np.empty((size, rows, 3, n))
    command, applied = np.zeros((size, n)), np.zeros((size, n))
    saturated = np.zeros((size, n), dtype=np.int64)
    limit = _stack([run.limit for run in runs])
    active, flags = np.ones(size, dtype=np.uint8), np.zeros(size, dtype=np.uint8)
    outcomes: list[Outcome | None] = [None] * size
    q_log, dq_log, u_log, u_cmd_log = logs["q"], logs["dq"], logs["u"], logs["u_cmd"]
    max_velocity = np.array([run.config.sim.max_velocity for run in runs], dtype=float)

    def check(start: int, stop: int, k0: int) -> None:
        if not bk.flag_bad_runs(q_log, dq_log, u_log, start, stop, max_velocity, active, flags):
            return
        for b in np.flatnonzero(flags):
            try:
                check_block(q_log[b], dq_log[b], u_log[b], start, stop, period, max_velocity[b],
                            runs[b].robot.joint_names, k0)  # fmt: skip
            except SimulationDivergedError as exc:
                outcomes[b] = exc
                active[b] = 0
                plant.stop(int(b))

    started = time.perf_counter()
    for k0 in range(0, n_steps, CHUNK):
        m = min(CHUNK, n_steps - k0)
        for b, run in enumerate(runs):
            if active[b]:
                ref[b, :m] = reference_chunk(run.trajectory, k0, m, period, run.recorder.buffers)
        checked = 0
        for j in range(m):
            sensing.sample(k0 + j, j, ref, obs, q_log, dq_log, active)
            if law is not None:
                law(obs, *stacked_args, j, log, command, active)
            else:
                for b in np.flatnonzero(active):
                    try:
                        controllers[b].compute(j, obs[b], command[b])
                    except FccPinError as exc:  # a plugin's failure stops its run only
                        outcomes[b] = exc
                        active[b] = 0
                        plant.stop(int(b))
                        command[b] = 0.0
            bk.apply_torque_batch(j, command, limit, obs, applied, u_cmd_log, u_log, saturated,
                                  active)  # fmt: skip
            plant.advance(applied, active)
            if j - checked == CHECK_EVERY - 1:
                check(checked, j + 1, k0)
                checked = j + 1
        check(checked, m, k0)
        for b, run in enumerate(runs):
            if active[b]:
                run.recorder.commit(k0, m, period, controllers[b].log)
        if not active.any():
            break
    wall = (time.perf_counter() - started) / size
    for b, (run, arguments_b) in enumerate(zip(runs, arguments, strict=True)):
        for i, value in enumerate(arguments_b):
            if isinstance(value, np.ndarray):
                value[...] = stacked_args[i][b]
        run.saturated[:] = saturated[b]
        if outcomes[b] is None:
            outcomes[b] = finish_run(run, wall)
    return outcomes  # type: ignore[return-value]


def simulate_batch(
    configs: Sequence[RunConfig],
    *,
    robot: Robot | None = None,
    threads: int = 1,
    max_batch: int = MAX_BATCH,
) -> list[Outcome]:
    """Run every configuration, batching those that can step together.

    Args:
        configs: The runs (any mix of robots, controllers, integrators).
        robot: A robot already loaded for every config's ``robot`` section.
        threads: Threads of Pinocchio's batched dynamics (1 when workers already use
            every core).
        max_batch: Runs stepped together at most.

    Returns:
        One outcome per config, in order: its :class:`Result` (``wall_time`` is the
        batch's loop time divided by its runs) or the :class:`FccPinError` that
        :func:`simulate` raises for it.
    """
    outcomes: list[Outcome | None] = [None] * len(configs)
    robots: dict[RobotConfig, Robot] = {}
    groups: dict[tuple, list[tuple[int, PreparedRun]]] = {}
    alone: list[tuple[int, PreparedRun]] = []
    for i, config in enumerate(configs):
        try:
            if robot is None:
                if config.robot not in robots:  # a frozen section: equal sections, one robot
                    robots[config.robot] = load_robot_from_config(config.robot)
                run = prepare_run(config, robots[config.robot])
            else:
                run = prepare_run(config, robot)
        except FccPinError as exc:
            outcomes[i] = exc
            continue
        key = group_key(run)
        (alone.append((i, run)) if key is None else groups.setdefault(key, []).append((i, run)))
    for i, run in alone:
        try:
            outcomes[i] = run_prepared(run)
        except FccPinError as exc:
            outcomes[i] = exc
    for key, members in groups.items():
        kind = key[-1]
        for start in range(0, len(members), max(1, int(max_batch))):
            part = members[start : start + max_batch]
            results = _run_group([run for _, run in part], kind, threads)
            for (i, _), outcome in zip(part, results, strict=True):
                outcomes[i] = outcome
    return outcomes  # type: ignore[return-value]
