"""Locking joints: the reduced Pinocchio model with some joints fixed at given positions.

Used by :func:`fcc_pin.model.robot.load_robot` for ``robot.locked_joints``, for the side
branches and chains that :mod:`fcc_pin.model.chains` locks at home, and to weld a
floating base at its home pose.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from fcc_pin.errors import RobotLoadError
from fcc_pin.model.continuous import is_unbounded


def check_locked(model: pin.Model, locked: Sequence[str], positions: Sequence[float]) -> None:
    """Refuse unknown or multi-DoF ``robot.locked_joints`` and a wrong number of positions."""
    names = list(model.names)
    for joint in locked:
        if joint not in names:
            close = difflib.get_close_matches(joint, names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise RobotLoadError(f"robot.locked_joints: no joint named {joint!r}{hint}")
        if model.joints[model.getJointId(joint)].nv != 1:
            raise RobotLoadError(
                f"robot.locked_joints: joint {joint!r} is "
                f"{model.joints[model.getJointId(joint)].shortname()}: expected a 1-DoF joint "
                "(a floating base is welded by setting robot.tip)"
            )
    if positions and len(positions) != len(locked):
        raise RobotLoadError(
            f"robot.locked_positions has {len(positions)} values: expected one per locked "
            f"joint ({len(locked)})"
        )


def lock_joints(
    model: pin.Model,
    visual: pin.GeometryModel | None,
    locked: Sequence[str],
    q_ref: np.ndarray,
) -> tuple[pin.Model, pin.GeometryModel | None]:
    """Remove ``locked`` joints (and a welded base), fixed at ``q_ref`` (full model's q)."""
    if not locked:
        return model, visual
    ids = sorted(model.getJointId(joint) for joint in locked)
    # Pinocchio's reduction looks frames up by name and fails when a body frame shares
    # its name with a joint frame (so100's "gripper"): rename such body frames meanwhile.
    model = model.copy()
    counts: dict[str, int] = {}
    for frame in model.frames:
        counts[frame.name] = counts.get(frame.name, 0) + 1
    renamed = {}
    for i, frame in enumerate(model.frames):
        if counts[frame.name] > 1 and frame.type == pin.FrameType.BODY:
            renamed[f"{frame.name}{_RENAMED}"] = frame.name
            frame.name = f"{frame.name}{_RENAMED}"
            model.frames[i] = frame
    if visual is None:
        reduced, reduced_visual = pin.buildReducedModel(model, ids, q_ref), None
    else:
        reduced, (reduced_visual,) = pin.buildReducedModel(model, [visual], ids, q_ref)
    for i, frame in enumerate(reduced.frames):
        if frame.name in renamed:
            frame.name = renamed[frame.name]
            reduced.frames[i] = frame
    return reduced, reduced_visual


_RENAMED = "#fcc-pin-body"
"""Temporary suffix of a body frame renamed during a reduction (see :func:`lock_joints`)."""


def reference_configuration(
    model: pin.Model,
    q_home: np.ndarray | None,
    locked: Sequence[str],
    positions: Sequence[float],
) -> np.ndarray:
    """Full-model configuration at which joints are locked and a base is welded.

    The home posture (example-robot-data's q0, else Pinocchio's neutral one), with the
    user's ``locked_joints`` at ``locked_positions`` (zero when empty); a continuous
    joint's angle θ becomes (cos θ, sin θ).
    """
    q_ref = pin.neutral(model)
    if q_home is not None and q_home.shape == q_ref.shape:
        q_ref = np.array(q_home, dtype=float)
    for name, value in zip(locked, positions or [0.0] * len(locked), strict=True):
        joint = model.joints[model.getJointId(name)]
        if is_unbounded(joint):
            q_ref[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
        else:
            q_ref[joint.idx_q] = value
    return q_ref

