"""What the controller measures: sampled positions, velocities and the TDE acceleration.

At each sample the sensor writes the measured rows of the observation matrix (see
:mod:`fcc_pin.controllers.base`) and the desired-trajectory rows, and logs the true
state. The TDE acceleration q̈_{k−1} comes either from the plant (``ideal``) or from
second differences of sampled positions (``finite-difference``), which is what a real
robot has. Before the first samples there is no history: the sensor assumes constant
velocity before t = 0, so both sources report zero acceleration at k = 0.
"""

from __future__ import annotations

import numba
import numpy as np

from fcc_pin.controllers.base import DDQ, DQ, Q_D, Q

ACCELERATION_SOURCES = ("ideal", "finite-difference")


@numba.njit(cache=True)
def _sample_ideal(k, q, dq, acc, ref, obs, q_log, dq_log):  # noqa: ANN001, ANN202
    n = q.shape[0]
    for i in range(n):
        obs[Q, i] = q[i]
        obs[DQ, i] = dq[i]
        obs[DDQ, i] = acc[i]
        q_log[k, i] = q[i]
        dq_log[k, i] = dq[i]
        for r in range(3):
            obs[Q_D + r, i] = ref[k, r, i]


@numba.njit(cache=True)
def _sample_finite_difference(k, q, dq, history, inv_period_sq, ref, obs, q_log, dq_log):  # noqa: ANN001, ANN202, E501
    n = q.shape[0]
    for i in range(n):
        obs[Q, i] = q[i]
        obs[DQ, i] = dq[i]
        obs[DDQ, i] = (q[i] - 2.0 * history[0, i] + history[1, i]) * inv_period_sq
        history[1, i] = history[0, i]
        history[0, i] = q[i]
        q_log[k, i] = q[i]
        dq_log[k, i] = dq[i]
        for r in range(3):
            obs[Q_D + r, i] = ref[k, r, i]


class Sensor:
    """Sampled-data measurement of the arm.

    Args:
        acceleration: ``"ideal"`` or ``"finite-difference"``.
        n_joints: Number of joints.
        period: Sampling period L (s).
    """

    def __init__(self, acceleration: str, n_joints: int, period: float) -> None:
        self.acceleration = acceleration
        self.period = float(period)
        self._history = np.zeros((2, n_joints))
        self._inv_period_sq = 1.0 / self.period**2

    def start(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Seed the position history as if the arm moved at constant velocity before t = 0."""
        self._history[0] = q0 - self.period * dq0
        self._history[1] = q0 - 2.0 * self.period * dq0

    def sample(
        self,
        k: int,
        q: np.ndarray,
        dq: np.ndarray,
        acceleration: np.ndarray,
        reference: np.ndarray,
        obs: np.ndarray,
        q_log: np.ndarray,
        dq_log: np.ndarray,
    ) -> None:
        """Fill the observation of sample ``k`` and log the true state.

        Args:
            k: Sample index.
            q: True positions (rad).
            dq: True velocities (rad/s).
            acceleration: Plant's true acceleration at the end of the last period (rad/s²).
            reference: Desired (q, q̇, q̈) of all samples, shape ``(N, 3, n)``.
            obs: Observation matrix to fill.
            q_log: Position log, shape ``(N, n)``.
            dq_log: Velocity log, shape ``(N, n)``.
        """
        if self.acceleration == "ideal":
            _sample_ideal(k, q, dq, acceleration, reference, obs, q_log, dq_log)
        else:
            _sample_finite_difference(
                k, q, dq, self._history, self._inv_period_sq, reference, obs, q_log, dq_log
            )
