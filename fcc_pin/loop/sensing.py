"""What the controller measures: sampled positions, velocities and the TDE acceleration.

At each sample the sensor writes the measured rows of the observation matrix (see
:mod:`fcc_pin.controllers.base`) and the desired-trajectory rows, and logs the true
state. The TDE acceleration q̈_{k−1} comes either from the plant (``ideal``: the exact
mean acceleration over the last period, (q̇_k − q̇_{k−1})/L; ``end-of-period``: the
plant's acceleration at t_k⁻, see :mod:`fcc_pin.plant.plant`) or from second
differences of sampled positions (``finite-difference``), which is what a real robot
has. Before the first samples there is no history: the sensor assumes constant
velocity before t = 0, so both sources report zero acceleration at k = 0.

Realistic sensing composes, in this order: encoder quantisation of the position
(round to the nearest count), additive Gaussian noise (drawn up front from
``numpy.random.default_rng(seed)``, so a seed fixes the run bit for bit), the velocity
(sensor plus noise, or backward difference of measured positions), the acceleration,
a delay of d samples (the controller sees the measurement of sample k − d; before
t = d·L it sees the first one) and a first-order low-pass filter on the acceleration,
a ← a + α·(a_new − a) with α = 1 − exp(−2π·f_c·L).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numba
import numpy as np

from fcc_pin.controllers.base import DDQ, DQ, Q_D, Q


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


@numba.njit(cache=True)
def _sample_realistic(k, row, q, dq, acc, ref, obs, q_log, dq_log, noise_q, noise_dq, count, fd,
                      bd, history, inv_period, inv_period_sq, buffer, delay, filt, alpha):  # noqa: ANN001, ANN202, E501
    n = q.shape[0]
    slots = buffer.shape[0]
    write = k % slots
    read = (k - delay) % slots if k >= delay else 0
    for i in range(n):
        qm = q[i]
        if count > 0.0:
            qm = math.floor(qm / count + 0.5) * count
        qm += noise_q[k, i]
        if bd:
            dqm = (qm - history[0, i]) * inv_period
        else:
            dqm = dq[i] + noise_dq[k, i]
        if fd:
            am = (qm - 2.0 * history[0, i] + history[1, i]) * inv_period_sq
        else:
            am = acc[i]
        history[1, i] = history[0, i]
        history[0, i] = qm
        buffer[write, 0, i] = qm
        buffer[write, 1, i] = dqm
        buffer[write, 2, i] = am
        q_log[row, i] = q[i]
        dq_log[row, i] = dq[i]
        for r in range(3):
            obs[Q_D + r, i] = ref[row, r, i]
    for i in range(n):
        obs[Q, i] = buffer[read, 0, i]
        obs[DQ, i] = buffer[read, 1, i]
        a = buffer[read, 2, i]
        if k == 0:
            filt[i] = a
        else:
            filt[i] += alpha * (a - filt[i])
        obs[DDQ, i] = filt[i]


class Sensor:
    """Sampled-data measurement of the arm.

    Args:
        config: A :class:`~fcc_pin.config.SensingConfig`.
        n_joints: Number of joints.
        period: Sampling period L (s).
        n_steps: Samples of the run (noise is drawn for all of them up front).
        seed: Seed of the measurement noise.
    """

    def __init__(
        self, config: object, n_joints: int, period: float, n_steps: int = 0, seed: int = 0
    ) -> None:
        self.config = config
        self.acceleration = config.acceleration  # type: ignore[attr-defined]
        self.period = float(period)
        self.ideal = bool(config.is_ideal)  # type: ignore[attr-defined]
        self._history = np.zeros((2, n_joints))
        self._inv_period_sq = 1.0 / self.period**2
        if not self.ideal:
            rng = np.random.default_rng(seed)
            noise = config.noise  # type: ignore[attr-defined]
            shape = (max(n_steps, 1), n_joints)
            self._noise_q = noise.position * rng.standard_normal(shape)
            self._noise_dq = noise.velocity * rng.standard_normal(shape)
            counts = config.quantization  # type: ignore[attr-defined]
            self._count = 2.0 * np.pi / counts if counts > 0 else 0.0
            self._delay = int(config.delay)  # type: ignore[attr-defined]
            self._buffer = np.zeros((self._delay + 1, 3, n_joints))
            self._filtered = np.zeros(n_joints)
            cutoff = config.acceleration_filter  # type: ignore[attr-defined]
            self._alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff * self.period) if cutoff else 1.0
            self._bd = config.velocity == "backward-difference"  # type: ignore[attr-defined]

    def start(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Seed the position history as if the arm moved at constant velocity before t = 0."""
        self._history[0] = q0 - self.period * dq0
        self._history[1] = q0 - 2.0 * self.period * dq0

    def bind(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        acceleration: np.ndarray,
        reference: np.ndarray,
        obs: np.ndarray,
        q_log: np.ndarray,
        dq_log: np.ndarray,
    ) -> Callable[[int, int], None]:
        """:meth:`sample` with its arrays fixed: ``f(k, row)`` (the loop's hot path).

        The arrays must be the ones updated in place for every sample (the plant's state
        views, one chunk's reference and logs); see :meth:`sample` for their meaning.
        """
        if not self.ideal:
            fd = self.acceleration == "finite-difference"
            inv_period = 1.0 / self.period

            def realistic(k: int, row: int) -> None:
                _sample_realistic(
                    k, row, q, dq, acceleration, reference, obs, q_log, dq_log, self._noise_q,
                    self._noise_dq, self._count, fd, self._bd, self._history, inv_period,
                    self._inv_period_sq, self._buffer, self._delay, self._filtered, self._alpha,
                )  # fmt: skip

            return realistic
        if self.acceleration != "finite-difference":
            return lambda k, row: _sample_ideal(row, q, dq, acceleration, reference, obs, q_log,
                                                dq_log)  # fmt: skip
        history, inv_period_sq = self._history, self._inv_period_sq
        return lambda k, row: _sample_finite_difference(
            row, q, dq, history, inv_period_sq, reference, obs, q_log, dq_log
        )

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
        row: int = -1,
    ) -> None:
        """Fill the observation of sample ``k`` and log the true state.

        Args:
            k: Sample index.
            q: True positions (rad).
            dq: True velocities (rad/s).
            acceleration: The plant's acceleration of the last period (rad/s²), by the
                plant's definition (period mean or end of period).
            reference: Desired (q, q̇, q̈) of all samples, shape ``(N, 3, n)``.
            obs: Observation matrix to fill.
            q_log: Position log, shape ``(N, n)``.
            dq_log: Velocity log, shape ``(N, n)``.
            row: Row of ``reference``, ``q_log`` and ``dq_log`` holding sample ``k``
                (the loop passes chunks of the run); ``-1`` means ``k``.
        """
        self.bind(q, dq, acceleration, reference, obs, q_log, dq_log)(k, k if row < 0 else row)
