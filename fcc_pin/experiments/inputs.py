"""Whether a control input is smooth and constrained, against the ideal torque.

The paper says FCC's input has "no jitter" (§4.1), is "both smooth and limited" (§4.2),
that all three controllers' inputs remain "smooth and constrained" (§4.3) and that NTSM
achieves high-precision tracking "while also avoiding control jitter" (§4.1). It defines
none of these. We compare each run's torque with the jitter-free torque that tracks the
reference exactly, the inverse dynamics along it plus eq. 41's friction at the desired velocity:

    u*(t) = RNEA(θ_d, θ̇_d, θ̈_d) + Fv·θ̇_d + Fc·sgn(θ̇_d)   (N·m).

- ``tv_ratio`` = Σ|u_k − u_{k−1}| / Σ|u*_k − u*_{k−1}| over the window (total
  variation); 1 means no more motion in u than the task needs, jitter raises it.
- ``peak_ratio`` = max|u| / max|u*|: how far the peak exceeds what the task needs.
- ``clipped``: samples clipped at the effort limit.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from fcc_pin.loop.result import Result
from fcc_pin.model.robot import Robot, load_robot_from_config

__all__ = ["ideal_torque", "input_smoothness"]


def ideal_torque(result: Result, robot: Robot | None = None) -> np.ndarray:
    """u* of the module docstring at every sample (N·m), shape ``(N, n)``.

    Args:
        result: A run with the static friction model of eq. 41 in absolute units.
        robot: The run's robot (loaded from ``result.config.robot`` when ``None``).

    Raises:
        ValueError: For LuGre, Stribeck, cogging or effort-scaled friction.
    """
    fr = result.config.plant.friction
    stribeck = fr.fs is not None and np.any(np.asarray(fr.fs) != np.asarray(fr.fc))
    cogging = np.any(np.asarray(getattr(fr, "cogging_amplitude", 0.0), dtype=float) != 0)
    if fr.model != "static" or fr.scale != "absolute" or stribeck or cogging:
        raise ValueError("ideal_torque covers eq. 41's friction in absolute units only")
    robot = load_robot_from_config(result.config.robot) if robot is None else robot
    model = robot.model
    data = model.createData()
    tau = np.array(
        [pin.rnea(model, data, q, dq, ddq) for q, dq, ddq in
         zip(result.q_des, result.dq_des, result.ddq_des, strict=True)]
    )  # fmt: skip
    n = result.n_joints
    fv = np.broadcast_to(np.asarray(fr.fv, dtype=float), (n,))
    fc = np.broadcast_to(np.asarray(fr.fc, dtype=float), (n,))
    return tau + fv * result.dq_des + fc * np.sign(result.dq_des)


def input_smoothness(
    result: Result, window: slice, robot: Robot | None = None
) -> dict[str, np.ndarray]:
    """``tv_ratio``, ``peak_ratio`` and ``clipped`` per joint over ``window``.

    Args:
        result: As for :func:`ideal_torque`.
        window: Samples to use, e.g. :func:`fcc_pin.experiments.metrics.window_slice`.
        robot: The run's robot (loaded when ``None``).

    Returns:
        Arrays per joint (ratios dimensionless; ``clipped`` a count over the whole run).
    """
    ideal = ideal_torque(result, robot)[window]
    u = result.u[window]
    tv = np.sum(np.abs(np.diff(u, axis=0)), axis=0)
    tv_ideal = np.sum(np.abs(np.diff(ideal, axis=0)), axis=0)
    clipped = (
        np.zeros(result.n_joints, dtype=int)
        if result.saturation_count is None or np.size(result.saturation_count) == 0
        else np.asarray(result.saturation_count, dtype=int)
    )
    return {
        "tv_ratio": tv / tv_ideal,
        "peak_ratio": np.max(np.abs(u), axis=0) / np.max(np.abs(ideal), axis=0),
        "clipped": clipped,
    }
