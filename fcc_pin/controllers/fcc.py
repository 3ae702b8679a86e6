"""Friction compensation controller (FCC) of Sun, Liang and Wan (2023), eqs. 16–26.

u = Ĥ + M̄·(q̈_d + (k1 + k2)·ė + k1·k2·e + f),  s = ė + k1·e,
f_i = θ_iᵀψ(s_i) (adaptive fuzzy logic system), θ̇_i = η_i·s_i·ψ(s_i) (eq. 26),
discretised with the control period: θ_{k+1} = θ_k + L·η·s_k·ψ(s_k).

Eq. 26 has no leakage or bound, so with measurement noise θ can drift without limit.
Two standard, opt-in remedies keep it bounded: σ-modification (``leakage`` σ,
θ̇ = η·s·ψ − σ·θ) and projection onto the box |θ_m| ≤ ``theta_max`` (clipping after
each step; with θ* inside the box it never increases the Lyapunov function of eq. 28).

With η = 0 and θ(0) = 0 it is TDC bit for bit. With η = 0 and θ(0) set to rule
outputs it is a fixed fuzzy TDE controller (TDE-FLS).

The paper leaves the sets, η and θ(0) open; our defaults (five sets NB…PB with
centres ±s_max·{0, ½, 1}) and their justification are in the README.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

from fcc_pin.controllers.base import DQ, DQ_D, Q_D, Controller, Q
from fcc_pin.controllers.configs import FCCConfig
from fcc_pin.controllers.fuzzy import FuzzyPartition, basis_into, uniform_partition
from fcc_pin.controllers.tde import TdeGains, desired_error_dynamics, tde_estimate
from fcc_pin.vectors import per_joint


@numba.njit(cache=True)
def _fcc_law(obs, gains, bound, period, sets, theta, psi, row, log, out):  # noqa: ANN001, ANN202
    mbar, k1, kd, kp, eta, leak = gains[0], gains[1], gains[2], gains[3], gains[4], gains[5]
    for i in range(out.shape[0]):
        e = obs[Q_D, i] - obs[Q, i]
        s = (obs[DQ_D, i] - obs[DQ, i]) + k1[i] * e
        basis_into(s, sets[0, i], sets[1, i], psi[i])
        f = 0.0
        for j in range(psi.shape[1]):
            f += theta[i, j] * psi[i, j]
        out[i] = tde_estimate(obs, mbar, i) + mbar[i] * (
            desired_error_dynamics(obs, kd, kp, i) + f
        )
        gain = period * eta[i] * s
        decay = 1.0 - period * leak[i]
        for j in range(psi.shape[1]):
            value = decay * theta[i, j] + gain * psi[i, j]
            if value > bound:
                value = bound
            elif value < -bound:
                value = -bound
            theta[i, j] = value
        if 0 <= row < log.shape[1]:
            log[0, row, i] = f
            log[1, row, i] = s
            for j in range(log.shape[0] - 2):  # θ after the update, when logged
                log[2 + j, row, i] = theta[i, j]


@numba.njit(cache=True)
def _fcc_batch(obs, packed, bound, period, sets, theta, psi, row, log, out, active):  # noqa: ANN001, ANN202, E501
    for b in range(obs.shape[0]):
        if active[b]:
            _fcc_law(obs[b], packed[b], bound[b], period[b], sets[b], theta[b], psi[b], row,
                     log[b], out[b])  # fmt: skip


class FCC(Controller):
    """TDE + adaptive fuzzy logic system (the paper's controller)."""

    name = "fcc"
    trace_names = ("f", "s")
    batch_law = _fcc_batch

    def __init__(self, config: FCCConfig, n_joints: int, period: float) -> None:
        super().__init__(config, n_joints, period)
        self.gains = TdeGains.from_config(config, n_joints)
        self.eta = per_joint(config.eta, n_joints, "controller.eta")
        s_max = per_joint(config.s_max, n_joints, "controller.s_max")
        self.partition: FuzzyPartition = uniform_partition(
            n_joints, config.n_sets, s_max, config.width
        )
        self.theta0 = per_joint(config.theta0, config.n_sets, "controller.theta0", "fuzzy set")
        self.leakage = per_joint(config.leakage, n_joints, "controller.leakage")
        self.theta_max = np.inf if config.theta_max is None else float(config.theta_max)
        self.theta = np.empty((n_joints, config.n_sets))
        self._psi = np.empty((n_joints, config.n_sets))
        g, p = self.gains, self.partition  # packed for the kernel (fewer arguments to pass)
        self._packed = np.ascontiguousarray(
            np.stack([g.mbar, g.k1, g.kd, g.kp, self.eta, self.leakage])
        )
        self._sets = np.ascontiguousarray(np.stack([p.centres, p.widths]))
        self._log_theta = False
        self.reset()

    def _reset_state(self) -> None:
        """Reset θ to θ(0)."""
        self.theta[:] = self.theta0[None, :]

    def log_channels(self) -> int:
        """Channels: f and s, plus one per fuzzy set for θ when :meth:`enable_log` asks."""
        return 2 + (self.theta.shape[1] if getattr(self, "_log_theta", False) else 0)

    def enable_log(self, capacity: int, theta: bool = False) -> None:
        """Keep f, s (and θ after each update if ``theta``) of the last ``capacity`` samples."""
        self._log_theta = bool(theta)
        super().enable_log(capacity)

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write u_k (N·m) into ``out`` and advance θ by one adaptation step."""
        _fcc_law(obs, self._packed, self.theta_max, self.period, self._sets, self.theta,
                 self._psi, row, self.log, out)  # fmt: skip

    def batch_arguments(self) -> tuple[Any, ...]:
        """Gains, θ bound (rad/s²), L (s), sets, θ (updated) and scratch for :attr:`batch_law`."""
        return (self._packed, self.theta_max, self.period, self._sets, self.theta, self._psi)

    def traces(self) -> dict[str, np.ndarray]:
        """Logged fuzzy output f (rad/s²), sliding variable s (rad/s) and, if asked, θ.

        θ (rad/s²) has shape ``(samples, n_joints, n_sets)``.
        """
        traces = super().traces()
        if self._log_theta:
            traces["theta"] = np.moveaxis(self.ordered_log()[2:], 0, -1)
        return traces

    def state(self) -> dict[str, Any]:
        """Final adapted rule outputs θ (rad/s²), one row per joint."""
        return {"theta": self.theta.tolist()}
