"""Replay a measured log through a model: τ̂ = RNEA(q, q̇, q̈) + τ_f(q̇) + τ_d per sample.

q is taken as logged; q̇ and q̈ are the value and slope of the zero-phase local fit of
the logged velocity (:func:`~fcc_pin.identification.filtering.local_polynomial`; without
``dq`` columns, q̇ is the slope of the fit of q and q̈ the slope of the fit of that q̇).
τ_f is the configured friction law at q̇ (single-valued: sgn(0) = 0, so a joint at rest
carries no Coulomb torque in the prediction) and τ_d the constant
``plant.external_torque``. Per joint the replay reports the RMS of the measured torque,
the RMS of the residual τ − τ̂ and their ratio.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from fcc_pin.identification.filtering import local_polynomial
from fcc_pin.identification.log import Log
from fcc_pin.model.robot import Robot
from fcc_pin.plant.friction import JointFriction
from fcc_pin.vectors import per_joint


@dataclass(frozen=True)
class Motion:
    """The log's motion as the model sees it: q (rad), q̇ (rad/s), q̈ (rad/s²), each (N, n)."""

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def estimate_motion(log: Log, window: int) -> Motion:
    """q̇ and q̈ of the log by the zero-phase local fit (see the module docstring)."""
    if log.dq is not None:
        dq, ddq = local_polynomial(log.t, log.dq, window)
    else:
        _, dq = local_polynomial(log.t, log.q, window)
        _, ddq = local_polynomial(log.t, dq, window)
    return Motion(log.t, log.q, dq, ddq)


def rigid_body_torque(robot: Robot, motion: Motion) -> np.ndarray:
    """RNEA(q, q̇, q̈) (N·m) at every sample, shape (N, n)."""
    model = robot.model
    data = model.createData()
    out = np.empty_like(motion.q)
    for k in range(out.shape[0]):
        out[k] = pin.rnea(model, data, motion.q[k], motion.dq[k], motion.ddq[k])
    return out


def friction_torque(friction: JointFriction, motion: Motion) -> np.ndarray:
    """τ_f(q, q̇) (N·m) of the single-valued law at every sample, shape (N, n)."""
    return np.array([friction.torque(q, dq) for q, dq in zip(motion.q, motion.dq, strict=True)])


def rms(x: np.ndarray) -> np.ndarray:
    """Root mean square per column."""
    return np.sqrt(np.mean(np.square(x), axis=0))


@dataclass(frozen=True)
class ReplayResult:
    """Measured against predicted torque per joint.

    Attributes:
        joints: Joint names.
        t: Times (s).
        measured: Logged torque (N·m), (N, n).
        predicted: Model torque (N·m), (N, n).
        extra: Other JSON entries (identify adds its parameters).
    """

    joints: tuple[str, ...]
    t: np.ndarray
    measured: np.ndarray
    predicted: np.ndarray
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def residual(self) -> np.ndarray:
        """τ − τ̂ (N·m)."""
        return self.measured - self.predicted

    @property
    def rms_measured(self) -> np.ndarray:
        """RMS of the measured torque per joint (N·m)."""
        return rms(self.measured)

    @property
    def rms_residual(self) -> np.ndarray:
        """RMS of the residual per joint (N·m)."""
        return rms(self.residual)

    @property
    def ratio(self) -> np.ndarray:
        """RMS residual / RMS measured per joint (inf for a joint that logged only zeros)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.rms_measured > 0, self.rms_residual / self.rms_measured, np.inf)

    def to_json(self) -> dict[str, Any]:
        """``{"joints", "rms_measured", "rms_residual", "ratio"}`` plus :attr:`extra`."""
        return {"joints": list(self.joints), "rms_measured": self.rms_measured.tolist(),
                "rms_residual": self.rms_residual.tolist(), "ratio": self.ratio.tolist(),
                **self.extra}  # fmt: skip

    def format_table(self) -> str:
        """One line per joint: RMS measured, RMS residual (N·m), ratio."""
        lines = [f"{'joint':<16}{'RMS τ (N·m)':>14}{'RMS τ−τ̂ (N·m)':>16}{'ratio':>10}"]
        for j, name in enumerate(self.joints):
            lines.append(f"{name:<16}{self.rms_measured[j]:14.4g}{self.rms_residual[j]:16.4g}"
                         f"{self.ratio[j]:10.4f}")  # fmt: skip
        return "\n".join(lines)


def replay(log: Log, robot: Robot, friction_config: object, external_torque: object = 0.0,
           window: int = 21) -> ReplayResult:  # fmt: skip
    """Predict the log's torque with ``robot`` and its friction.

    Args:
        log: The validated log.
        robot: The configured robot (``log.n_joints`` joints).
        friction_config: A :class:`~fcc_pin.config.FrictionConfig` (its preset applied).
        external_torque: Constant τ_d per joint (N·m), added to the prediction.
        window: Samples of the local fit (odd).
    """
    motion = estimate_motion(log, window)
    n = robot.n_joints
    friction = JointFriction.from_config(friction_config, n, robot.effort_limit,
                                         robot.velocity_limit, robot.name)  # fmt: skip
    offset = per_joint(external_torque, n, "plant.external_torque")  # type: ignore[arg-type]
    predicted = rigid_body_torque(robot, motion) + friction_torque(friction, motion) + offset
    return ReplayResult(robot.joint_names, log.t, log.tau, predicted)


def write_replay_outputs(result: ReplayResult, out: str | Path, name: str = "replay") -> list[Path]:
    """Write the replay's figure and prediction table into ``out``.

    ``<name>.png``: measured vs predicted torque and the residual, per joint;
    ``<name>_prediction.csv``: t, tau_hat_i, residual_i.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    n = len(result.joints)
    fig, axes = plt.subplots(n, 2, figsize=(11, 1.9 * n + 0.6), sharex=True, squeeze=False)
    for j, joint in enumerate(result.joints):
        ax, bx = axes[j]
        ax.plot(result.t, result.measured[:, j], lw=0.8, label="measured τ")
        ax.plot(result.t, result.predicted[:, j], lw=0.8, ls="--", label="predicted τ̂")
        ax.set_ylabel(f"{joint}\nN·m", fontsize=8)
        bx.plot(result.t, result.residual[:, j], lw=0.6, color="C3")
        bx.set_title(f"residual τ − τ̂: RMS {result.rms_residual[j]:.3g} N·m "
                     f"(ratio {result.ratio[j]:.3g})", fontsize=8)  # fmt: skip
    axes[0, 0].legend(fontsize=7, loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.tight_layout()
    figure = out / f"{name}.png"
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    table = out / f"{name}_prediction.csv"
    with open(table, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(["t", *(f"tau_hat_{i}" for i in range(1, n + 1)),
                         *(f"residual_{i}" for i in range(1, n + 1))])  # fmt: skip
        for k in range(result.t.shape[0]):
            writer.writerow([repr(float(result.t[k])),
                             *(repr(float(x)) for x in result.predicted[k]),
                             *(repr(float(x)) for x in result.residual[k])])  # fmt: skip
    return [figure, table]
