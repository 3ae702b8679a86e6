"""The reference against the effort limits: the torque inverse dynamics needs along it.

A reference inside the position and velocity limits can still ask for more torque than
the motors have: Panda's default sine at 95 % of its velocity limits saturates its
12 N·m wrist joints. :func:`check_effort` computes the torque that tracking the reference
exactly needs, τ(t) = RNEA(q_d, q̇_d, q̈_d) (gravity included) + F(q_d, q̇_d) (the
configured friction, single-valued), on a dense time grid over the run, and requires

- its peak to stay within :data:`EFFORT_FRACTION` of each joint's effort limit, and
- the peak of its *inertial* part RNEA(q_d, q̇_d, q̈_d) − g(q_d) (inertia and Coriolis:
  what the time-delay estimate must follow from one period to the next, the friction
  being what the compensator is for) within :data:`MOTION_FRACTION` of it.

The rest of the limit is the controller's headroom for transients (the TDE start-up,
disturbances). Measured on Panda with defaults: at 95 % of its velocity limits the
motion part reaches 16 % of the wrist's limit and FCC saturates in its transients; at
half that amplitude it tracks to 7.7e-5 rad RMS without saturating.

Under ``trajectory.limit_policy = "scale"`` a reference that needs more is slowed down
by one common factor s ∈ (0, 1], found by bisection: a sine's amplitudes are multiplied
by s (about the unchanged offset), a quintic's segment times divided by s. Under
``"refuse"`` it is an error naming the joint, the peak torque and the limit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pinocchio as pin

from fcc_pin.errors import ConfigError
from fcc_pin.loop.trajectory import QuinticTrajectory, SineTrajectory, Trajectory
from fcc_pin.plant.friction import JointFriction

EFFORT_FRACTION = 0.5
"""Largest fraction of a joint's effort limit that the inverse-dynamics torque along the
default reference may use (the controller keeps the rest for transients)."""

MOTION_FRACTION = 0.05
"""Largest fraction of a joint's effort limit for the inertial part RNEA − g(q_d) of that
torque (the paper's arm uses 4.7 % on joint 1 with its reference)."""

REST_FRACTION = 0.4
"""A rest posture found for a home that gravity alone makes too heavy needs at most this
fraction of each effort limit to hold."""

SAMPLES_PER_PERIOD = 200
"""Time-grid density of the check, per shortest period (sine) or segment (quintic)."""

MAX_SAMPLES = 4000
"""Cap on the time-grid size (the peak of a periodic reference repeats)."""

_BISECTIONS = 20
"""Bisection steps on the scale factor (resolves s to ~1e-6)."""


def _grid(trajectory: Trajectory, duration: float | None) -> np.ndarray:
    if isinstance(trajectory, SineTrajectory):
        horizon = trajectory.period if duration is None else min(duration, trajectory.period)
    else:
        horizon = trajectory.duration if duration is None else min(duration, trajectory.duration)
    n = int(min(MAX_SAMPLES, max(2, SAMPLES_PER_PERIOD * horizon / trajectory.time_scale)))
    return np.linspace(0.0, horizon, n + 1)


def peak_torque(
    model: pin.Model, friction: JointFriction, trajectory: Trajectory, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Peaks over the times ``t`` (s) of the torque that tracks the reference exactly.

    Returns:
        Per joint, max_t |RNEA(q_d, q̇_d, q̈_d) + F(q_d, q̇_d)| and the inertial part
        max_t |RNEA(q_d, q̇_d, q̈_d) − g(q_d)| (N·m).
    """
    q, dq, ddq = trajectory.evaluate(t)
    data = model.createData()
    peak, motion = np.zeros(model.nv), np.zeros(model.nv)
    for k in range(t.shape[0]):
        tau = pin.rnea(model, data, q[k], dq[k], ddq[k])
        np.maximum(peak, np.abs(tau + friction.torque(q[k], dq[k])), out=peak)
        tau -= pin.computeGeneralizedGravity(model, data, q[k])
        np.maximum(motion, np.abs(tau), out=motion)
    return peak, motion


def rest_posture(
    model: pin.Model,
    effort_limit: np.ndarray,
    start: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    fraction: float = REST_FRACTION,
) -> np.ndarray | None:
    """A posture near ``start`` that gravity lets the motors hold with ``fraction`` to spare.

    Levenberg–Marquardt on Σ_i (g_i(q)/effort_i)² from ``start`` (rad), kept 5 % inside
    the position limits (finite-difference Jacobian; n ≤ a dozen joints).

    Returns:
        The posture (rad), or ``None`` when none was found within 50 iterations.
    """
    limit = np.where(np.isfinite(effort_limit), effort_limit, np.inf)
    span = np.where(np.isfinite(upper - lower), upper - lower, 0.0)
    lo = np.where(np.isfinite(lower), lower + 0.05 * span, -np.inf)
    hi = np.where(np.isfinite(upper), upper - 0.05 * span, np.inf)
    data = model.createData()

    def residual(q: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(model, data, q) / limit

    q = np.clip(np.array(start, dtype=float), lo, hi)
    damping = 1e-3
    for _ in range(50):
        r = residual(q)
        if np.max(np.abs(r)) <= fraction:
            return q
        jac = np.empty((q.shape[0], q.shape[0]))
        for j in range(q.shape[0]):
            dq = np.zeros_like(q)
            dq[j] = 1e-6
            jac[:, j] = (residual(q + dq) - r) / 1e-6
        step = np.linalg.solve(jac.T @ jac + damping * np.eye(q.shape[0]), -jac.T @ r)
        step *= min(1.0, 0.5 / max(float(np.abs(step).max()), 1e-12))  # ≤ 0.5 rad a step
        trial = np.clip(q + step, lo, hi)
        if np.sum(residual(trial) ** 2) < np.sum(r**2):
            q, damping = trial, max(damping / 3.0, 1e-9)
        else:
            damping *= 10.0
    return q if np.max(np.abs(residual(q))) <= fraction else None


def _scaled(trajectory: Trajectory, s: float) -> Trajectory:
    if isinstance(trajectory, SineTrajectory):
        return replace(trajectory, amplitude=trajectory.amplitude * s)
    if isinstance(trajectory, QuinticTrajectory):
        return QuinticTrajectory(trajectory.waypoints, trajectory.segment_time / s)
    raise TypeError(f"unsupported trajectory {type(trajectory).__name__}")  # pragma: no cover


def _joint(i: int, names: Sequence[str] | None) -> str:
    return f"joint {i + 1} ({names[i]})" if names else f"joint {i + 1}"


def check_effort(
    trajectory: Trajectory,
    model: pin.Model,
    effort_limit: np.ndarray,
    friction: JointFriction,
    duration: float | None = None,
    policy: str = "scale",
    joint_names: Sequence[str] | None = None,
    fraction: float = EFFORT_FRACTION,
    motion_fraction: float = MOTION_FRACTION,
) -> tuple[Trajectory, list[str]]:
    """Keep the inverse-dynamics torque along a reference within ``fraction`` of the limits.

    Args:
        trajectory: The reference (already inside the position and velocity limits).
        model: The robot's Pinocchio model (gravity included).
        effort_limit: Effort limits per joint (N·m or N; inf when unbounded).
        friction: The plant's friction (its single-valued torque is added).
        duration: Length of the run (s); ``None`` checks a whole period.
        policy: ``"scale"`` (slow the reference down) or ``"refuse"``.
        joint_names: Names for the messages.
        fraction: Allowed fraction of each effort limit for the whole torque.
        motion_fraction: Allowed fraction for its motion part τ − g(q_d).

    Returns:
        The (possibly slowed) reference and one message per adjustment.

    Raises:
        ConfigError: Under ``"refuse"`` when the torque exceeds the allowance, or when
            even the reference at rest (gravity, friction) exceeds it.
    """
    effort_limit = np.asarray(effort_limit, dtype=float)
    allowed = fraction * effort_limit
    moving = motion_fraction * effort_limit
    if not np.any(np.isfinite(allowed)):
        return trajectory, []
    t = _grid(trajectory, duration)

    def fits(traj: Trajectory) -> bool:
        peak, motion = peak_torque(model, friction, traj, t)
        return bool(np.all(peak <= allowed) and np.all(motion <= moving))

    peak, motion = peak_torque(model, friction, trajectory, t)
    ratio = np.maximum(peak / allowed, motion / moving)
    if not np.any(ratio > 1.0):
        return trajectory, []
    i = int(np.argmax(ratio))
    if peak[i] / allowed[i] >= motion[i] / moving[i]:
        what = (
            f"{_joint(i, joint_names)} needs {peak[i]:.4g} N·m > {fraction:.0%} of its effort "
            f"limit {effort_limit[i]:.4g} N·m"
        )
    else:
        what = (
            f"{_joint(i, joint_names)} needs {motion[i]:.4g} N·m for inertia and Coriolis > "
            f"{motion_fraction:.0%} of its effort limit {effort_limit[i]:.4g} N·m"
        )
    if policy == "refuse":
        if np.all(peak <= allowed):  # the motion allowance only shapes defaults
            return trajectory, []
        i = int(np.argmax(peak / allowed))
        what = (
            f"{_joint(i, joint_names)} needs {peak[i]:.4g} N·m > {fraction:.0%} of its effort "
            f"limit {effort_limit[i]:.4g} N·m"
        )
        raise ConfigError(
            f"the reference asks for more torque than the motors have: {what} (inverse "
            "dynamics with gravity and friction); lower trajectory.amplitude or "
            'trajectory.frequency (or lengthen trajectory.segment_time), or set '
            'trajectory.limit_policy = "scale"'
        )
    rest, _ = peak_torque(model, friction, _scaled(trajectory, 1e-9), t)
    if np.any(rest > allowed):
        j = int(np.argmax(rest / allowed))
        raise ConfigError(
            f"the reference cannot be scaled into the effort limits: holding it still, "
            f"{_joint(j, joint_names)} needs {rest[j]:.4g} N·m > {fraction:.0%} of its "
            f"effort limit {effort_limit[j]:.4g} N·m; change trajectory.offset or "
            "trajectory.waypoints (a posture that needs less gravity torque)"
        )
    lo, hi = 0.0, 1.0
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if fits(_scaled(trajectory, mid)):
            lo = mid
        else:
            hi = mid
    scaled = _scaled(trajectory, lo)
    knob = "amplitude" if isinstance(trajectory, SineTrajectory) else "segment_time"
    how = f"× {lo:.4g}" if knob == "amplitude" else f"÷ {lo:.4g}"
    return scaled, [
        f"trajectory.{knob} {how} on every joint: {what} along the reference; scaled so "
        f"that no joint needs more than {fraction:.0%} of its effort limit "
        f"({motion_fraction:.0%} for inertia and Coriolis)"
    ]


def heavy_offset(
    trajectory: Trajectory, robot: object, friction: JointFriction
) -> tuple[np.ndarray, str] | None:
    """A better sine offset when gravity alone at the current one exceeds the allowance.

    Args:
        trajectory: A sine reference about the robot's home posture.
        robot: The :class:`~fcc_pin.model.robot.Robot` (model, limits, names).
        friction: The plant's friction.

    Returns:
        ``None`` when holding the offset needs at most :data:`EFFORT_FRACTION` of each
        effort limit (or the reference is not a sine, or no better posture was found);
        else the new offset (rad) and a one-line message.
    """
    if not isinstance(trajectory, SineTrajectory):
        return None
    model, effort = robot.model, np.asarray(robot.effort_limit, dtype=float)  # type: ignore[attr-defined]
    still = _scaled(trajectory, 1e-9)
    rest, _ = peak_torque(model, friction, still, np.zeros(1))
    allowed = EFFORT_FRACTION * effort
    if np.all(rest <= allowed):
        return None
    q = rest_posture(model, effort, trajectory.offset, robot.lower, robot.upper)  # type: ignore[attr-defined]
    if q is None:
        return None
    i = int(np.argmax(rest / allowed))
    names = getattr(robot, "joint_names", None)
    return q, (
        f"trajectory.offset moved from the home posture to {_fmt(q)} rad: holding home, "
        f"{_joint(i, names)} needs {rest[i]:.4g} N·m of gravity torque > "
        f"{EFFORT_FRACTION:.0%} of its effort limit {effort[i]:.4g} N·m (set "
        "trajectory.offset to choose)"
    )


def _fmt(values: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"
