"""The sampled-data loop: sense → control → saturate → hold → integrate.

At each sample t_k = k·L the sensor fills the controller's observation, the
controller computes u_k, u_k is clipped to the effort limits (the controller is told
the *applied* torque next period) and held over [t_k, t_{k+1}) while the plant
integrates it in sub-steps. Every 64 samples the logged state is checked; a
non-finite or runaway state stops the run with :class:`SimulationDivergedError`.
"""

from __future__ import annotations

import copy
import functools
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np

from fcc_pin.config import InitialConfig, RunConfig
from fcc_pin.controllers import Controller, make_controller
from fcc_pin.controllers.base import U
from fcc_pin.errors import ConfigError, FccPinWarning, SimulationDivergedError
from fcc_pin.loop.memory import CHUNK, check_run_memory, resolve_log_every
from fcc_pin.loop.recorder import Recorder
from fcc_pin.loop.reference import make_run_reference
from fcc_pin.loop.result import Result, window_samples
from fcc_pin.loop.sensing import Sensor
from fcc_pin.loop.trajectory import Trajectory
from fcc_pin.model.mbar import check_mbar, default_mbar
from fcc_pin.model.robot import PAPER_ARM, Robot, load_robot_from_config
from fcc_pin.plant.disturbance import disturbance_table, payload_change
from fcc_pin.plant.friction import JointFriction
from fcc_pin.plant.friction_presets import preset_changes
from fcc_pin.plant.plant import Plant
from fcc_pin.vectors import Vector, per_joint

CHECK_EVERY = 64
"""Samples between two divergence checks."""

PAPER_MBAR = 0.15
"""The paper's M̄ (kg·m²), what ``controller.mbar = "auto"`` means on its arm."""


@dataclass(frozen=True, eq=False)
class ResolvedRun:
    """A config made explicit for its robot, each piece built once (see :func:`resolve_run`).

    Attributes:
        config: The config as given.
        robot: The robot.
        friction: The plant's friction law, built from ``config.plant.friction``.
        trajectory: The reference, within the robot's limits (possibly scaled).
        mbar: The controller's M̄ (kg·m², scalar or per joint) with ``"auto"`` resolved;
            ``None`` for a controller without one.
        window: Samples of the metrics window.
        log_every: Decimation of the kept time series (``sim.log_every`` resolved).
    """

    config: RunConfig
    robot: Robot
    friction: JointFriction
    trajectory: Trajectory
    mbar: Vector | None
    window: int
    log_every: int

    @functools.cached_property
    def result_config(self) -> RunConfig:
        """The config a result records: the reference, M̄ and ``sim.log_every`` explicit."""
        return _explicit(self.config, self.robot, self.trajectory, self.mbar).with_(
            sim__log_every=self.log_every
        )


def _resolve_reference(
    config: RunConfig, robot: Robot
) -> tuple[JointFriction, Trajectory, Vector | None]:
    """The friction law, the reference within the limits and the resolved M̄ (or ``None``).

    Warns when the reference was adjusted or a given M̄ violates eq. 12.
    """
    friction = JointFriction.from_config(
        config.plant.friction, robot.n_joints, robot.effort_limit, robot.velocity_limit,
        robot.name,
    )
    trajectory, messages = make_run_reference(
        config.trajectory, robot, config.sim.duration, friction
    )
    for message in messages:
        warnings.warn(f"reference adjusted to the robot's limits: {message}", FccPinWarning,
                      stacklevel=4)  # fmt: skip
    mbar = getattr(config.controller, "mbar", None)
    if mbar == "auto":
        if robot.name == PAPER_ARM and config.robot.urdf is None:
            mbar = PAPER_MBAR
        else:
            mbar = default_mbar(robot, trajectory, config.sim.duration).tolist()
    elif mbar is not None:
        warning = check_mbar(robot, trajectory, mbar, config.sim.duration)
        if warning:
            warnings.warn(warning, FccPinWarning, stacklevel=4)
    return friction, trajectory, mbar


def _explicit(
    config: RunConfig, robot: Robot, trajectory: Trajectory, mbar: Vector | None
) -> RunConfig:
    """``config`` with the resolved reference, friction preset values and M̄ written in."""
    changes = {f"trajectory__{k}": v for k, v in trajectory.to_config().items()}
    changes.update(preset_changes(config.plant.friction, robot.n_joints, robot.name))
    if mbar is not None:
        changes["controller__mbar"] = mbar
    return config.with_(**changes)


def resolve_run(config: RunConfig, robot: Robot) -> ResolvedRun:
    """Fix everything of ``config`` that depends on the robot, so a result is explicit.

    Builds the friction law and the reference and checks the reference against the
    robot's position, velocity and effort limits
    (:func:`fcc_pin.loop.reference.make_run_reference`; scaling it under
    ``trajectory.limit_policy = "scale"``), resolves ``controller.mbar = "auto"`` and
    warns when a given M̄ violates eq. 12, checks that the run's logs fit in memory and
    resolves ``sim.log_every``.

    Raises:
        ConfigError: When the run is shorter than 3 periods, the reference leaves the
            limits under ``"refuse"``, or the run would not fit in memory.
    """
    n, period, n_steps = robot.n_joints, config.sim.period, config.n_steps
    if n_steps < 3:
        raise ConfigError(
            f"sim.duration = {config.sim.duration:g} s: expected at least 3 periods of "
            f"sim.period = {period:g} s"
        )
    friction, trajectory, mbar = _resolve_reference(config, robot)
    window = window_samples(n_steps, period, trajectory.period, config.metrics.window_periods)
    check_run_memory(config, n, window)
    return ResolvedRun(config, robot, friction, trajectory, mbar, window,
                       resolve_log_every(config, n))  # fmt: skip


def resolve(config: RunConfig, robot: Robot) -> tuple[RunConfig, Trajectory]:
    """``config`` with the reference and M̄ made explicit for ``robot``, and the reference.

    The part of :func:`resolve_run` that is a config (``sim.log_every`` left as given),
    for analyses that start from the explicit config rather than run it.

    Raises:
        ConfigError: When the reference leaves the limits under ``"refuse"``.
    """
    _, trajectory, mbar = _resolve_reference(config, robot)
    return _explicit(config, robot, trajectory, mbar), trajectory


@numba.njit(cache=True)
def apply_torque(row, command, limit, obs, applied, u_cmd_log, u_log, saturated):  # noqa: ANN001, ANN201, E501
    """Clip ``command`` to ±``limit`` (N·m) into ``applied`` and ``obs[U]``; log, count clips."""
    for i in range(command.shape[0]):
        c = command[i]
        u = c
        if c > limit[i]:
            u = limit[i]
            saturated[i] += 1
        elif c < -limit[i]:
            u = -limit[i]
            saturated[i] += 1
        applied[i] = u
        obs[U, i] = u
        u_cmd_log[row, i] = c
        u_log[row, i] = u


def _warn_explicit_integrator(config: RunConfig, plant: Plant) -> None:
    """Say once what an explicit-sign integrator does with Coulomb friction."""
    if config.plant.engine != "pinocchio":  # MuJoCo's friction loss is a constraint
        return
    if plant.integrator == "sticking" or plant.friction.model == "lugre":
        return
    if not np.any(plant.friction.fc > 0.0):
        return
    message = (
        f"plant.integrator = {plant.integrator!r} with Coulomb friction uses sgn(0) = 0: at "
        "each velocity reversal a joint that should stick chatters through zero; its "
        'trajectory converges as the sub-step shrinks, but "sticking" solves the '
        "set-valued friction exactly"
    )
    if config.sensing.acceleration == "end-of-period":
        message += (
            ', and sensing.acceleration = "end-of-period" takes sgn() of that chattering '
            "velocity, so TDE's acceleration does not converge"
        )
    warnings.warn(message, FccPinWarning, stacklevel=3)


def initial_state(
    config: InitialConfig, q_des0: np.ndarray, dq_des0: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Initial (q, q̇) (rad, rad/s) from the config and the reference at t = 0."""
    n = q_des0.shape[0]
    q0 = q_des0.copy() if config.q is None else per_joint(config.q, n, "initial.q")
    if config.dq is not None:
        dq0 = per_joint(config.dq, n, "initial.dq")
    else:
        dq0 = dq_des0.copy() if config.mode == "reference" else np.zeros(n)
    return q0, dq0


def check_block(
    result_q: np.ndarray, result_dq: np.ndarray, u: np.ndarray, start: int, stop: int,
    period: float, max_velocity: float, joint_names: tuple[str, ...], offset: int = 0,
) -> None:  # fmt: skip
    """Raise :class:`SimulationDivergedError` at the first bad row of ``start … stop − 1``.

    A row is bad when q, q̇ or u is non-finite or |q̇| exceeds ``max_velocity`` (rad/s);
    ``offset`` is the sample index of row 0 (the chunk's start).
    """
    q, dq, uu = result_q[start:stop], result_dq[start:stop], u[start:stop]
    bad_state = ~(np.isfinite(q) & np.isfinite(dq) & np.isfinite(uu))
    runaway = np.abs(dq) > max_velocity
    bad = bad_state | runaway
    if not bad.any():
        return
    k, j = np.argwhere(bad)[0]
    t = (offset + start + k) * period
    name = joint_names[j]
    if bad_state[k, j]:
        what = (
            f"became non-finite (q = {q[k, j]:.6g} rad, q̇ = {dq[k, j]:.6g} rad/s, "
            f"u = {uu[k, j]:.6g} N·m)"
        )
    else:
        what = f"ran away (|q̇| = {abs(dq[k, j]):.4g} rad/s > sim.max_velocity = {max_velocity:g})"
    raise SimulationDivergedError(
        f"simulation diverged at t = {t:.4f} s: joint {j + 1} ({name}) {what}; "
        "the loop is unstable for these gains, M̄ or period",
        time=t,
        joint=int(j),
    )


def make_plant(config: RunConfig, robot: Robot, friction: JointFriction) -> Plant:
    """The plant of ``config.plant.engine`` for ``robot`` (Pinocchio or MuJoCo).

    Args:
        config: The run's config.
        robot: The robot.
        friction: The friction law built from ``config.plant.friction``
            (:attr:`ResolvedRun.friction`).

    Raises:
        ConfigError: When the MuJoCo engine is asked for an option it does not model,
            or is not installed.
    """
    n, period = robot.n_joints, config.sim.period
    if config.plant.engine == "mujoco":
        from fcc_pin.plant.mujoco_plant import MujocoPlant

        return MujocoPlant.from_config(config, robot, friction)  # type: ignore[return-value]
    return Plant(
        robot,
        friction,
        config.plant.integrator,
        period,
        config.sim.substeps,
        per_joint(config.plant.external_torque, n, "plant.external_torque"),
        disturbance_table(config.plant.disturbance, n, config.n_steps, period,
                          config.sim.substeps),  # fmt: skip
        payload_change(config.plant.payload, robot),
        acceleration_definition=(
            "end-of-period" if config.sensing.acceleration == "end-of-period" else "period-mean"
        ),
    )


@dataclass(frozen=True, eq=False)
class PreparedRun:
    """Everything one run needs before its first sample (see :func:`prepare_run`).

    Attributes:
        resolved: The config made explicit for the robot (friction, reference, M̄).
        plant: The plant, reset to the initial state.
        controller: The controller, reset, logging the last chunk's samples.
        sensor: The sensor, started at the initial state.
        recorder: The chunked logs.
        limit: Effort limits (N·m), contiguous.
        saturated: Clipped samples per joint, counted by the loop.
    """

    resolved: ResolvedRun
    plant: Plant
    controller: Controller
    sensor: Sensor
    recorder: Recorder
    limit: np.ndarray
    saturated: np.ndarray

    @property
    def config(self) -> RunConfig:
        """The config as given."""
        return self.resolved.config

    @property
    def robot(self) -> Robot:
        """The robot."""
        return self.resolved.robot

    @property
    def trajectory(self) -> Trajectory:
        """The reference."""
        return self.resolved.trajectory

    @property
    def n_steps(self) -> int:
        """Control periods of the run."""
        return self.config.n_steps


def prepare_run(
    config: RunConfig, robot: Robot | None = None, controller: Controller | None = None
) -> PreparedRun:
    """Resolve ``config`` for its robot and build the run's plant, controller and logs.

    Raises:
        ConfigError: For values that only the robot can check, or a run that would not
            fit in memory.
    """
    robot = robot if robot is not None else load_robot_from_config(config.robot)
    resolved = resolve_run(config, robot)
    n, period, n_steps = robot.n_joints, config.sim.period, config.n_steps
    plant = make_plant(config, robot, resolved.friction)
    _warn_explicit_integrator(config, plant)
    q_des0, dq_des0, _ = resolved.trajectory.evaluate(np.zeros(1))
    q0, dq0 = initial_state(config.initial, q_des0[0], dq_des0[0])
    plant.reset(q0, dq0)
    if controller is None:  # model-based baselines get a copy; model-free ones ignore it
        payload = payload_change(config.plant.payload, robot)
        controller = make_controller(resolved.result_config.controller, n, period,
                                     model=robot.model.copy(),
                                     friction=copy.deepcopy(resolved.friction),
                                     payload=payload)  # fmt: skip
    controller.reset()
    controller.enable_log(min(CHUNK, n_steps))
    sensor = Sensor(config.sensing, n, period, n_steps, config.sim.seed)
    sensor.start(q0, dq0)
    recorder = Recorder(n_steps, n, CHUNK, resolved.log_every, resolved.window,
                        controller.trace_names)  # fmt: skip
    limit = np.ascontiguousarray(robot.effort_limit, dtype=float)
    return PreparedRun(resolved, plant, controller, sensor, recorder, limit,
                       np.zeros(n, dtype=np.int64))  # fmt: skip


def finish_run(run: PreparedRun, wall_time: float) -> Result:
    """The :class:`Result` of a run whose loop has finished."""
    kept, robot, controller = run.recorder.kept, run.robot, run.controller
    return Result(
        config=run.resolved.result_config,
        robot_name=robot.name,
        joint_names=robot.joint_names,
        t=kept["t"],
        q=kept["q"],
        dq=kept["dq"],
        q_des=kept["q_des"],
        dq_des=kept["dq_des"],
        ddq_des=kept["ddq_des"],
        u=kept["u"],
        u_cmd=kept["u_cmd"],
        traces=run.recorder.traces(),
        controller_state=controller.state(),
        saturation_count=run.saturated,
        wall_time=wall_time,
        log_every=run.resolved.log_every,
        tail=run.recorder.tail_series(),
    )


def simulate(
    config: RunConfig,
    *,
    robot: Robot | None = None,
    controller: Controller | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Result:
    """Run one closed-loop simulation.

    The loop runs in chunks of :data:`~fcc_pin.loop.memory.CHUNK` samples and keeps
    every ``sim.log_every``-th sample, plus every sample of the metrics window, so long
    runs stay in bounded memory.

    Args:
        config: The run configuration.
        robot: A robot already loaded for ``config.robot`` (saves reloading in sweeps).
        controller: A controller instance to use instead of ``config.controller``'s (it
            is reset first).
        progress: Called as ``progress(done, total)`` in control periods after each
            chunk (e.g. a :func:`fcc_pin.progress.bar`); ``None`` costs nothing.

    Returns:
        The result, carrying the resolved ``config``.

    Raises:
        ConfigError: For values that only the robot can check (vector lengths …), or a
            run that would not fit in memory.
        SimulationDivergedError: When the state becomes non-finite or runs away.
    """
    return run_prepared(prepare_run(config, robot, controller), progress)


def run_prepared(run: PreparedRun, progress: Callable[[int, int], None] | None = None) -> Result:
    """Run the loop of one prepared run (see :func:`simulate`).

    Args:
        run: The prepared run.
        progress: ``progress(done, total)`` in control periods after each chunk.

    Raises:
        SimulationDivergedError: When the state becomes non-finite or runs away.
    """
    config, plant, controller, sensor = run.config, run.plant, run.controller, run.sensor
    n, period, n_steps = run.robot.n_joints, config.sim.period, run.n_steps
    buf = run.recorder.buffers
    q_log, dq_log, u_cmd_log, u_log = buf["q"], buf["dq"], buf["u_cmd"], buf["u"]
    obs = controller.obs
    command, applied = np.zeros(n), np.zeros(n)
    saturated, limit = run.saturated, run.limit
    max_velocity, names = config.sim.max_velocity, run.robot.joint_names
    compute, advance = controller.compute, plant.advance

    started = time.perf_counter()
    for k0 in range(0, n_steps, CHUNK):
        m = min(CHUNK, n_steps - k0)
        reference = reference_chunk(run.trajectory, k0, m, period, buf)
        sample = sensor.bind(plant.q, plant.dq, plant.acceleration, reference, obs, q_log, dq_log)
        checked = 0
        for j in range(m):
            sample(k0 + j, j)
            compute(j, obs, command)
            apply_torque(j, command, limit, obs, applied, u_cmd_log, u_log, saturated)
            advance(applied)
            if j - checked == CHECK_EVERY - 1:
                check_block(q_log, dq_log, u_log, checked, j + 1, period, max_velocity,
                            names, k0)  # fmt: skip
                checked = j + 1
        check_block(q_log, dq_log, u_log, checked, m, period, max_velocity, names, k0)
        run.recorder.commit(k0, m, period, controller.log)
        if progress is not None:
            progress(k0 + m, n_steps)
    return finish_run(run, time.perf_counter() - started)


def reference_chunk(
    trajectory: object, k0: int, m: int, period: float, buffers: dict[str, np.ndarray]
) -> np.ndarray:
    """q_d, q̇_d, q̈_d of samples k0 … k0 + m − 1 into ``buffers``, stacked ``(m, 3, n)``."""
    q_des, dq_des, ddq_des = trajectory.evaluate(np.arange(k0, k0 + m) * period)  # type: ignore[attr-defined]
    buffers["q_des"][:m], buffers["dq_des"][:m], buffers["ddq_des"][:m] = q_des, dq_des, ddq_des
    return np.ascontiguousarray(np.stack([q_des, dq_des, ddq_des], axis=1))
