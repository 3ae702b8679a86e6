"""Continuous joints as unbounded angles: the model rebuilt with revolute joints.

Pinocchio models a URDF ``continuous`` joint as ``JointModelRUB*`` (revolute unbounded):
its configuration is the unit vector (cos θ, sin θ), nq = 2 for nv = 1. A revolute joint
``JointModelR*`` about the same axis computes exactly the same rigid-body motion from the
angle θ itself (its joint transform is built from cos θ and sin θ). Replacing each
unbounded joint by a revolute one with no position limit therefore keeps the dynamics
identical while making nq = nv: the plant integrates θ with the same sub-step kernels as
any other joint (no manifold step, no extra call on the hot path), the controllers,
references and metrics see an angle, and the viewer can display q as it is.

The angle is *unbounded* (a multi-turn encoder's reading): it is not wrapped into
(−π, π] during a run, so q, the reference q_d and the error q_d − q stay continuous
through ±π and never jump by 2π, in the controller, the metrics and the viewer alike.
Only where an angle is read from a (cos θ, sin θ) configuration — the home posture — is
it taken in (−π, π] (:func:`angle_configuration`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

_AXES = {"JointModelRUBX": "RX", "JointModelRUBY": "RY", "JointModelRUBZ": "RZ"}

_PER_DOF = (
    "armature",
    "damping",
    "friction",
    "effortLimit",
    "velocityLimit",
    "lowerEffortLimit",
    "upperEffortLimit",
    "lowerVelocityLimit",
    "upperVelocityLimit",
    "lowerDryFrictionLimit",
    "upperDryFrictionLimit",
    "rotorInertia",
    "rotorGearRatio",
)
"""Model arrays indexed by velocity (nv entries), copied unchanged."""


def is_unbounded(joint: pin.JointModel) -> bool:
    """True for a continuous (revolute unbounded, nq = 2, nv = 1) joint model."""
    return joint.shortname() in _AXES or joint.shortname() == "JointModelRevoluteUnboundedUnaligned"


def _revolute(joint: pin.JointModel) -> pin.JointModel:
    name = joint.shortname()
    if name in _AXES:
        return getattr(pin, f"JointModel{_AXES[name]}")()
    axis = np.asarray(joint.extract().axis, dtype=float)  # RevoluteUnboundedUnaligned
    return pin.JointModelRevoluteUnaligned(axis)


def angle_configuration(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Map a configuration of ``model`` (nq entries) to one angle per DoF (nv entries).

    An unbounded joint's (cos θ, sin θ) becomes θ = atan2(sin θ, cos θ) in (−π, π]; any
    other 1-DoF joint keeps its value. Joints with nq ≠ nv other than those are copied
    as their first nv entries (callers only use this on 1-DoF chains).
    """
    q = np.asarray(q, dtype=float)
    out = np.zeros(model.nv)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if is_unbounded(joint):
            c, s = q[joint.idx_q], q[joint.idx_q + 1]
            out[joint.idx_v] = float(np.arctan2(s, c))
        else:
            out[joint.idx_v : joint.idx_v + joint.nv] = q[joint.idx_q : joint.idx_q + joint.nv]
    return out


def with_revolute_angles(model: pin.Model) -> tuple[pin.Model, np.ndarray]:
    """Rebuild ``model`` with every unbounded joint replaced by an unlimited revolute one.

    Joint, frame and body indices are preserved (so a geometry model built for ``model``
    stays valid), as are placements, inertias, gravity and every per-DoF array (effort,
    velocity, friction, damping, armature …). The revolute joints get the position
    limits (−inf, +inf).

    Args:
        model: A Pinocchio model.

    Returns:
        The model (``model`` itself when it has no unbounded joint) and a boolean mask
        over the velocity indices, True for the joints that were continuous.
    """
    continuous = np.zeros(model.nv, dtype=bool)
    if not any(is_unbounded(model.joints[j]) for j in range(1, model.njoints)):
        return model, continuous
    new = pin.Model()
    new.name = model.name
    new.gravity = model.gravity
    lower, upper = [], []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if is_unbounded(joint):
            joint_new = _revolute(joint)
            continuous[joint.idx_v] = True
            lower.append([-np.inf])
            upper.append([np.inf])
        else:
            joint_new = joint
            lower.append(model.lowerPositionLimit[joint.idx_q : joint.idx_q + joint.nq])
            upper.append(model.upperPositionLimit[joint.idx_q : joint.idx_q + joint.nq])
        jid = new.addJoint(
            model.parents[j], joint_new, model.jointPlacements[j], model.names[j]
        )
        new.inertias[jid] = model.inertias[j].copy()
    for name in _PER_DOF:
        if hasattr(model, name) and np.size(getattr(model, name)) == model.nv:
            setattr(new, name, np.array(getattr(model, name), dtype=float))
    new.lowerPositionLimit = np.concatenate(lower) if lower else np.zeros(0)
    new.upperPositionLimit = np.concatenate(upper) if upper else np.zeros(0)
    for f in list(model.frames)[1:]:  # frame 0 is the universe, already in ``new``
        new.addFrame(
            pin.Frame(f.name, f.parentJoint, f.parentFrame, f.placement, f.type, f.inertia),
            False,  # the inertias were copied per joint already
        )
    return new, continuous

