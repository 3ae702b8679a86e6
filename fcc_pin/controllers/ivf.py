"""TDE with ideal velocity feedback (TDE-IVF, after Jin et al., IEEE TIE 2008).

    σ = ė + K_D·e + K_P·∫e dt
    u = Ĥ + M̄·(q̈_d + K_D·ė + K_P·e + Γ·σ),      K_D = k1 + k2, K_P = k1·k2

Why "+Γ·σ" for e = q_d − q: with u = Ĥ + M̄·w the TDE closed loop is q̈ = w − δ
(δ = M̄⁻¹(H̄ − Ĥ), eq. 14), so ë = q̈_d − w + δ and

    σ̇ = ë + K_D·ė + K_P·e = δ − Γ·σ.

σ is the TDE error seen through the ideal error dynamics (σ ≡ 0 when eq. 6 holds),
and the feedback Γ > 0 makes it a first-order low-pass of δ. In Laplace terms
(zero initial conditions) e = s·δ / ((s + Γ)(s² + K_D s + K_P)): compared with TDC
(e = δ/(s² + K_D s + K_P), eq. 15) errors at frequencies ω ≪ Γ shrink by ≈ ω/Γ and a
constant δ leaves no steady error. Γ = 0 is TDC exactly (and bit for bit here).

Discretisation: the integral is a backward rectangle at the control period,
I_k = I_{k−1} + L·e_k with I_{−1} = 0, so σ_k = ė_k + K_D·e_k + K_P·I_k uses the
current sample. Expanded, the law is a PID on e with gains K_P + Γ·K_D, K_D + Γ and
Γ·K_P, so the sampled-data stability limit bounds Γ (roughly (K_D + Γ)·L ≲ 1–2).
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

from fcc_pin.controllers.base import DQ, DQ_D, Q_D, Controller, Q
from fcc_pin.controllers.configs import IVFConfig
from fcc_pin.controllers.tde import TdeGains, desired_error_dynamics, tde_estimate
from fcc_pin.vectors import per_joint


@numba.njit(cache=True)
def _ivf_law(obs, mbar, kd, kp, gain, period, integral, row, log, out):  # noqa: ANN001, ANN202
    for i in range(out.shape[0]):
        e = obs[Q_D, i] - obs[Q, i]
        de = obs[DQ_D, i] - obs[DQ, i]
        integral[i] += period * e
        sigma = de + kd[i] * e + kp[i] * integral[i]
        out[i] = tde_estimate(obs, mbar, i) + mbar[i] * (
            desired_error_dynamics(obs, kd, kp, i) + gain[i] * sigma
        )
        if 0 <= row < log.shape[1]:
            log[0, row, i] = sigma


@numba.njit(cache=True)
def _ivf_batch(obs, mbar, kd, kp, gain, period, integral, row, log, out, active):  # noqa: ANN001, ANN202, E501
    for b in range(obs.shape[0]):
        if active[b]:
            _ivf_law(obs[b], mbar[b], kd[b], kp[b], gain[b], period[b], integral[b], row, log[b],
                     out[b])  # fmt: skip


class IVF(Controller):
    """TDE with ideal velocity feedback of σ = ė + K_D e + K_P ∫e."""

    name = "ivf"
    trace_names = ("sigma",)
    batch_law = _ivf_batch

    def __init__(self, config: IVFConfig, n_joints: int, period: float) -> None:
        super().__init__(config, n_joints, period)
        self.gains = TdeGains.from_config(config, n_joints)
        self.gain = per_joint(config.Gamma, n_joints, "controller.Gamma")
        self.integral = np.zeros(n_joints)

    def _reset_state(self) -> None:
        """Reset ∫e to zero."""
        self.integral[:] = 0.0

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write u_k (N·m) into ``out`` and advance ∫e by L·e_k."""
        g = self.gains
        _ivf_law(
            obs, g.mbar, g.kd, g.kp, self.gain, self.period, self.integral, row, self.log, out
        )

    def batch_arguments(self) -> tuple[Any, ...]:
        """Gains, L (s) and ∫e (updated) for :attr:`batch_law`."""
        g = self.gains
        return (g.mbar, g.kd, g.kp, self.gain, self.period, self.integral)

    def state(self) -> dict[str, Any]:
        """Return the final error integral ∫e (rad·s), one entry per joint."""
        return {"integral": self.integral.tolist()}
