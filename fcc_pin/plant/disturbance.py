"""External torque profiles τ_d(t) and the payload change, from the plant config."""

from __future__ import annotations

import numpy as np

from fcc_pin.errors import ConfigError
from fcc_pin.model.robot import Robot
from fcc_pin.plant.plant import PayloadChange
from fcc_pin.vectors import per_joint


def disturbance_profile(config: object, t: np.ndarray, n_joints: int) -> np.ndarray:
    """τ_d at times ``t`` (N·m), shape ``t.shape + (n_joints,)``.

    Args:
        config: A :class:`~fcc_pin.config.DisturbanceConfig`.
        t: Times (s).
        n_joints: Number of joints.
    """
    kind = config.kind  # type: ignore[attr-defined]
    amplitude = per_joint(config.amplitude, n_joints, "plant.disturbance.amplitude")  # type: ignore[attr-defined]
    start = config.start  # type: ignore[attr-defined]
    t = np.asarray(t, dtype=float)[..., None]
    on = t >= start
    if kind == "none":
        return np.zeros(t.shape[:-1] + (n_joints,))
    if kind == "step":
        return np.where(on, amplitude, 0.0)
    if kind == "sine":
        phase = 2.0 * np.pi * config.frequency * (t - start)  # type: ignore[attr-defined]
        return np.where(on, amplitude * np.sin(phase), 0.0)
    if kind == "impulse":
        return np.where(on & (t < start + config.width), amplitude, 0.0)  # type: ignore[attr-defined]
    raise ConfigError(f"plant.disturbance.kind = {kind!r}: unknown")  # pragma: no cover


def disturbance_table(
    config: object, n_joints: int, n_steps: int, period: float, substeps: int
) -> np.ndarray | None:
    """τ_d at the start of every sub-step, shape ``(n_steps, substeps, n)``, or ``None``.

    Held constant over each sub-step (h = period/substeps), so a pulse shorter than h
    is not resolved: use more sub-steps for short impulses.
    """
    if config.kind == "none":  # type: ignore[attr-defined]
        return None
    h = period / substeps
    t = np.arange(n_steps)[:, None] * period + np.arange(substeps)[None, :] * h
    return disturbance_profile(config, t, n_joints)


def payload_change(config: object, robot: Robot) -> PayloadChange | None:
    """The payload change a :class:`~fcc_pin.config.PayloadConfig` describes, or ``None``.

    The default position is the end-effector frame's origin, expressed in the last
    joint's frame.
    """
    if config.mass <= 0.0:  # type: ignore[attr-defined]
        return None
    if config.position is None:  # type: ignore[attr-defined]
        model = robot.model
        frame = model.frames[model.getFrameId(robot.end_effector_frame)]
        position = np.zeros(3)
        if frame.parentJoint == model.njoints - 1:
            position = np.array(frame.placement.translation)
    else:
        position = per_joint(config.position, 3, "plant.payload.position", "coordinate")  # type: ignore[attr-defined]
    return PayloadChange(time=config.time, mass=config.mass, position=position)  # type: ignore[attr-defined]
