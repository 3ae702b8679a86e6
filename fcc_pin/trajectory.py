"""Desired joint trajectories with exact derivatives."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcc_pin.vectors import per_joint


@dataclass(frozen=True)
class SineTrajectory:
    """q_d(t) = offset + amplitude·sin(2π·frequency·t + phase), per joint.

    The paper's reference is amplitude 2 rad, frequency 0.25 Hz (0.5π rad/s) on both
    joints.

    Attributes:
        amplitude: Amplitude per joint (rad).
        frequency: Frequency per joint (Hz), > 0.
        offset: Offset per joint (rad).
        phase: Phase per joint (rad).
    """

    amplitude: np.ndarray
    frequency: np.ndarray
    offset: np.ndarray
    phase: np.ndarray

    @classmethod
    def from_config(cls, config: object, n_joints: int) -> SineTrajectory:
        """Build from a :class:`~fcc_pin.config.TrajectoryConfig` for ``n_joints`` joints."""
        return cls(
            amplitude=per_joint(config.amplitude, n_joints, "trajectory.amplitude"),  # type: ignore[attr-defined]
            frequency=per_joint(config.frequency, n_joints, "trajectory.frequency"),  # type: ignore[attr-defined]
            offset=per_joint(config.offset, n_joints, "trajectory.offset"),  # type: ignore[attr-defined]
            phase=per_joint(config.phase, n_joints, "trajectory.phase"),  # type: ignore[attr-defined]
        )

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.amplitude.shape[0])

    @property
    def period(self) -> float:
        """The reference's repetition period (s): that of its slowest joint."""
        return float(1.0 / self.frequency.min())

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired position (rad), velocity (rad/s) and acceleration (rad/s²).

        Args:
            t: Time(s) (s), shape ``S``.

        Returns:
            Three arrays of shape ``S + (n_joints,)``.
        """
        t = np.asarray(t, dtype=float)[..., None]
        w = 2.0 * np.pi * self.frequency
        angle = w * t + self.phase
        sin, cos = np.sin(angle), np.cos(angle)
        q = self.offset + self.amplitude * sin
        dq = self.amplitude * w * cos
        ddq = -self.amplitude * w * w * sin
        return q, dq, ddq


def make_trajectory(config: object, n_joints: int) -> SineTrajectory:
    """Build the trajectory a :class:`~fcc_pin.config.TrajectoryConfig` describes."""
    return SineTrajectory.from_config(config, n_joints)
