"""The run's reference: the configured one, fitted to every limit of the robot.

:func:`make_run_reference` is what a simulation uses. In order:

1. the position and velocity limits (:func:`fcc_pin.loop.trajectory.check_limits`);
2. for the default offset (the home posture) only, under ``limit_policy = "scale"``: a
   home that gravity alone makes too heavy to hold within the effort allowance
   (:func:`fcc_pin.loop.effort.heavy_offset`) or whose joint axes line up
   (:func:`fcc_pin.loop.conditioning.ill_conditioned_offset`) is replaced by a nearby
   posture, and step 1 is redone about it;
3. the effort limits (:func:`fcc_pin.loop.effort.check_effort`);
4. under ``"scale"``, the distance to aligned joint axes along the motion
   (:func:`fcc_pin.loop.conditioning.check_conditioning`).

Every adjustment returns a one-line message. The paper's arm and reference pass every
step unchanged.
"""

from __future__ import annotations

from dataclasses import replace

from fcc_pin.loop.conditioning import check_conditioning, ill_conditioned_offset
from fcc_pin.loop.effort import check_effort, heavy_offset
from fcc_pin.loop.trajectory import Trajectory, check_limits, make_trajectory
from fcc_pin.plant.friction import JointFriction


def make_run_reference(
    config: object, robot: object, duration: float | None, friction: JointFriction
) -> tuple[Trajectory, list[str]]:
    """Build the reference of ``config`` for ``robot`` within its limits (see the module).

    Args:
        config: A :class:`~fcc_pin.config.TrajectoryConfig`.
        robot: A :class:`~fcc_pin.model.robot.Robot`.
        duration: Length of the run (s); ``None`` checks a whole period / motion.
        friction: The plant's friction (its torque is part of the effort check).

    Returns:
        The reference and the messages of every adjustment.

    Raises:
        ConfigError: When it leaves a limit under ``"refuse"`` or cannot be fitted.
    """
    policy = getattr(config, "limit_policy", "refuse")
    names = getattr(robot, "joint_names", None)

    def limited(trajectory: Trajectory) -> tuple[Trajectory, list[str]]:
        return check_limits(
            trajectory, robot.lower, robot.upper, robot.velocity_limit, duration, policy,  # type: ignore[attr-defined]
            joint_names=names,
        )  # fmt: skip

    trajectory, messages = limited(make_trajectory(config, robot.n_joints, robot.home))  # type: ignore[attr-defined]
    if policy == "scale" and getattr(config, "offset", None) is None:
        moves = []
        for find in (
            lambda traj: heavy_offset(traj, robot, friction),
            lambda traj: ill_conditioned_offset(traj, robot),
        ):
            moved = find(trajectory)
            if moved is not None:
                fresh = replace(make_trajectory(config, robot.n_joints), offset=moved[0])  # type: ignore[attr-defined]
                trajectory, messages = limited(fresh)
                moves.append(moved[1])
        messages = [*moves, *messages]
    trajectory, more = check_effort(
        trajectory, robot.model, robot.effort_limit, friction, duration, policy, names  # type: ignore[attr-defined]
    )
    trajectory, most = check_conditioning(trajectory, robot, policy)
    return trajectory, [*messages, *more, *most]
