"""The sampled-data loop: sense → control → saturate → hold → integrate.

At each sample t_k = k·L the sensor fills the controller's observation, the
controller computes u_k, u_k is clipped to the effort limits (the controller is told
the *applied* torque next period) and held over [t_k, t_{k+1}) while the plant
integrates it in sub-steps. Every 64 samples the logged state is checked; a
non-finite or runaway state stops the run with :class:`SimulationDivergedError`.
"""

from __future__ import annotations

import os
import time
import warnings

import numba
import numpy as np

from fcc_pin.config import InitialConfig, RunConfig, replace
from fcc_pin.controllers import OBS_ROWS, Controller, make_controller
from fcc_pin.controllers.base import U
from fcc_pin.errors import ConfigError, FccPinWarning, SimulationDivergedError
from fcc_pin.loop.result import Result
from fcc_pin.loop.sensing import Sensor
from fcc_pin.loop.trajectory import make_checked_trajectory
from fcc_pin.model.mbar import check_mbar, default_mbar
from fcc_pin.model.robot import PAPER_ARM, Robot, load_robot_from_config
from fcc_pin.plant.disturbance import disturbance_table, payload_change
from fcc_pin.plant.friction import JointFriction
from fcc_pin.plant.plant import Plant
from fcc_pin.vectors import per_joint

CHECK_EVERY = 64
"""Samples between two divergence checks."""

PAPER_MBAR = 0.15
"""The paper's M̄ (kg·m²), what ``controller.mbar = "auto"`` means on its arm."""


def resolve(config: RunConfig, robot: Robot) -> tuple[RunConfig, object]:
    """Fix everything that depends on the robot, so the result's config is explicit.

    Builds the reference and checks it against the robot's limits (scaling it under
    ``trajectory.limit_policy = "scale"``), writes the resolved reference back, resolves
    ``controller.mbar = "auto"`` and warns when a given M̄ violates eq. 12.

    Returns:
        The resolved config and the trajectory.

    Raises:
        ConfigError: When the reference leaves the limits under ``"refuse"``.
    """
    trajectory, messages = make_checked_trajectory(config.trajectory, robot, config.sim.duration)
    for message in messages:
        warnings.warn(f"reference adjusted to the robot's limits: {message}", FccPinWarning,
                      stacklevel=3)  # fmt: skip
    changes = {f"trajectory.{k}": v for k, v in trajectory.to_config().items()}
    mbar = getattr(config.controller, "mbar", None)
    if mbar == "auto":
        if robot.name == PAPER_ARM and config.robot.urdf is None:
            changes["controller.mbar"] = PAPER_MBAR
        else:
            auto = default_mbar(robot, trajectory, config.sim.duration)
            changes["controller.mbar"] = auto.tolist()
    elif mbar is not None:
        warning = check_mbar(robot, trajectory, mbar, config.sim.duration)
        if warning:
            warnings.warn(warning, FccPinWarning, stacklevel=3)
    return replace(config, **changes), trajectory


@numba.njit(cache=True)
def _apply_torque(k, command, limit, obs, applied, u_cmd_log, u_log, saturated):  # noqa: ANN001, ANN202, E501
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
        u_cmd_log[k, i] = c
        u_log[k, i] = u


MEMORY_FRACTION = 0.5
"""A run may keep per-sample arrays of at most this fraction of the machine's memory."""


def physical_memory_bytes() -> int:
    """Physical memory of this machine (bytes); 0 when the OS does not say."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return 0


def run_memory_bytes(config: RunConfig, n_joints: int) -> int:
    """Bytes of the per-sample arrays one run keeps (logs, reference, noise, τ_d table).

    Per sample and joint: the reference (q_d, q̇_d, q̈_d) and its stacked copy (6), the
    logs of q, q̇, u and the command (4), up to two controller traces (2), two noise draws
    when sensing is not ideal, and one τ_d value per sub-step with a disturbance; plus
    the time axis.
    """
    per_joint = 12
    if not config.sensing.is_ideal:
        per_joint += 2
    if config.plant.disturbance.kind != "none":
        per_joint += config.sim.substeps
    return 8 * config.n_steps * (per_joint * n_joints + 1)


def check_run_memory(config: RunConfig, n_joints: int) -> None:
    """Refuse a run whose logs could not fit in memory, before allocating anything.

    Raises:
        ConfigError: Naming ``sim.duration``, the estimate, the machine's memory and
            the longest duration that fits.
    """
    total = physical_memory_bytes()
    need = run_memory_bytes(config, n_joints)
    if total <= 0 or need <= MEMORY_FRACTION * total:
        return
    gib = 1024.0**3
    longest = config.sim.duration * MEMORY_FRACTION * total / need
    raise ConfigError(
        f"sim.duration = {config.sim.duration:g} s: the run would keep ≈ {need / gib:.3g} GiB "
        f"of per-sample logs ({config.n_steps:.3g} samples × {n_joints} joints), more than "
        f"{MEMORY_FRACTION:.0%} of this machine's {total / gib:.3g} GiB; expected "
        f"sim.duration <= {longest:.3g} s at sim.period = {config.sim.period:g} s "
        "(or a longer sim.period)"
    )


def _warn_explicit_integrator(config: RunConfig, plant: Plant) -> None:
    """Say once what an explicit-sign integrator does with Coulomb friction."""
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


def _check_block(
    result_q: np.ndarray, result_dq: np.ndarray, u: np.ndarray, start: int, stop: int,
    period: float, max_velocity: float, joint_names: tuple[str, ...],
) -> None:  # fmt: skip
    q, dq, uu = result_q[start:stop], result_dq[start:stop], u[start:stop]
    bad_state = ~(np.isfinite(q) & np.isfinite(dq) & np.isfinite(uu))
    runaway = np.abs(dq) > max_velocity
    bad = bad_state | runaway
    if not bad.any():
        return
    k, j = np.argwhere(bad)[0]
    t = (start + k) * period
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


def simulate(
    config: RunConfig,
    *,
    robot: Robot | None = None,
    controller: Controller | None = None,
) -> Result:
    """Run one closed-loop simulation.

    Args:
        config: The run configuration.
        robot: A robot already loaded for ``config.robot`` (saves reloading in sweeps).
        controller: A controller instance to use instead of ``config.controller``'s.

    Returns:
        The result, carrying ``config``.

    Raises:
        ConfigError: For values that only the robot can check (vector lengths …).
        SimulationDivergedError: When the state becomes non-finite or runs away.
    """
    robot = robot if robot is not None else load_robot_from_config(config.robot)
    check_run_memory(config, robot.n_joints)
    config, trajectory = resolve(config, robot)
    n, period, n_steps = robot.n_joints, config.sim.period, config.n_steps
    if n_steps < 3:
        raise ConfigError(
            f"sim.duration = {config.sim.duration:g} s: expected at least 3 periods of "
            f"sim.period = {period:g} s"
        )
    t = np.arange(n_steps) * period
    q_des, dq_des, ddq_des = trajectory.evaluate(t)
    reference = np.ascontiguousarray(np.stack([q_des, dq_des, ddq_des], axis=1))
    plant = Plant(
        robot,
        JointFriction.from_config(
            config.plant.friction, n, robot.effort_limit, robot.velocity_limit
        ),
        config.plant.integrator,
        period,
        config.sim.substeps,
        per_joint(config.plant.external_torque, n, "plant.external_torque"),
        disturbance_table(config.plant.disturbance, n, n_steps, period, config.sim.substeps),
        payload_change(config.plant.payload, robot),
        acceleration_definition=(
            "end-of-period" if config.sensing.acceleration == "end-of-period" else "period-mean"
        ),
    )
    _warn_explicit_integrator(config, plant)
    q0, dq0 = initial_state(config.initial, q_des[0], dq_des[0])
    plant.reset(q0, dq0)
    if controller is None:  # model-based baselines get a copy; model-free ones ignore it
        controller = make_controller(config.controller, n, period, model=robot.model.copy())
    controller.start(n_steps)
    sensor = Sensor(config.sensing, n, period, n_steps, config.sim.seed)
    sensor.start(q0, dq0)

    obs = np.zeros((OBS_ROWS, n))
    command, applied = np.zeros(n), np.zeros(n)
    q_log, dq_log = np.empty((n_steps, n)), np.empty((n_steps, n))
    u_cmd_log, u_log = np.empty((n_steps, n)), np.empty((n_steps, n))
    saturated = np.zeros(n, dtype=np.int64)
    limit = np.ascontiguousarray(robot.effort_limit, dtype=float)
    max_velocity = config.sim.max_velocity
    sample, compute, advance = sensor.sample, controller.compute, plant.advance

    started = time.perf_counter()
    checked = 0
    for k in range(n_steps):
        sample(k, plant.q, plant.dq, plant.acceleration, reference, obs, q_log, dq_log)
        compute(k, obs, command)
        _apply_torque(k, command, limit, obs, applied, u_cmd_log, u_log, saturated)
        advance(applied)
        if k - checked == CHECK_EVERY - 1:
            _check_block(q_log, dq_log, u_log, checked, k + 1, period, max_velocity,
                         robot.joint_names)  # fmt: skip
            checked = k + 1
    _check_block(q_log, dq_log, u_log, checked, n_steps, period, max_velocity, robot.joint_names)
    wall = time.perf_counter() - started

    return Result(
        config=config,
        robot_name=robot.name,
        joint_names=robot.joint_names,
        t=t,
        q=q_log,
        dq=dq_log,
        q_des=q_des,
        dq_des=dq_des,
        ddq_des=ddq_des,
        u=u_log,
        u_cmd=u_cmd_log,
        traces=controller.traces(),
        controller_state=controller.state(),
        saturation_count=saturated,
        wall_time=wall,
    )
