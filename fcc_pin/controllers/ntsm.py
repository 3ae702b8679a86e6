"""TDE with nonsingular terminal sliding mode (TDE-NTSM, after Jin et al., IEEE TIE 2009).

Control law (DESIGN §4; our reconstruction, the original's exact form was not
checked), with e = q_d − q and sig(x)^p = |x|^p·sgn(x):

    s = e + α·sig(ė)^γ,                                    1 < γ < 2
    u = Ĥ + M̄·(q̈_d + (αγ)⁻¹·sig(ė)^(2−γ) + K1·s + K2·sig(s)^ρ),   0 < ρ < 1

Sign derivation (why every term enters with "+" for e = q_d − q):

1. Plant (eq. 2) and TDE (eq. 9): u = M̄·q̈ + H̄ and Ĥ = H̄_{t−L}. With u = Ĥ + M̄·w
   the closed loop is q̈ = w − δ, where δ = M̄⁻¹(H̄ − Ĥ) is the TDE error (eq. 14).
   Write w = q̈_d + v; then ë = q̈_d − q̈ = −v + δ.
2. d/dt sig(ė)^γ = γ·|ė|^(γ−1)·ë for γ > 1 (differentiable at ė = 0), so
   ṡ = ė + αγ·|ė|^(γ−1)·ë = ė + αγ·|ė|^(γ−1)·(δ − v).
3. Choosing v = (αγ)⁻¹·|ė|^(1−γ)·ė + K1·s + K2·sig(s)^ρ
   = (αγ)⁻¹·sig(ė)^(2−γ) + K1·s + K2·sig(s)^ρ cancels the ė term exactly:
   ṡ = αγ·|ė|^(γ−1)·(δ − K1·s − K2·sig(s)^ρ).
4. With V = s²/2, V̇ = αγ·|ė|^(γ−1)·s·(δ − K1·s − K2·sig(s)^ρ) ≤ 0 whenever
   K1·|s| + K2·|s|^ρ ≥ |δ| (α, γ, K1, K2 > 0), so s is driven to a band of width set
   by |δ|. The factor |ė|^(γ−1) vanishes at ė = 0, but there ë = δ − K1·s − K2·sig(s)^ρ
   ≠ 0 outside the band, so ė = 0 is crossed, not an attractor (Feng et al.'s
   nonsingularity argument). On s = 0 the error obeys e = −α·sig(ė)^γ, i.e.
   ė = −sig(e/α)^(1/γ), which reaches e = 0 in finite time.

With e = θ − θ_d instead, v would flip sign; the "+" form above is only right for the
paper's e = q_d − q (eq. 5).

Numerics: the equivalent term needs |ė|^(1−γ)·ė; it is evaluated as
sig(ė)^(2−γ) with the positive exponent 2 − γ, so no 0^negative ever occurs; sig(0)
is exactly 0 (no pow call). Its local gain (2−γ)(αγ)⁻¹|ė|^(1−γ) is unbounded at
ė = 0, which in sampled data gives a small limit cycle in ė (amplitude where that
gain times L is O(1)) — the chattering the paper blames on TSM; it shrinks with
larger α or γ closer to 1. K2·sig(s)^ρ has the same property at s = 0: even a
rounding-level s ~ 1e-17 gives K2·|s|^ρ ~ 1e-8 rad/s² for ρ = 0.6.

Units: s is in rad, so α is in rad^(1−γ)·s^γ, K1 in 1/s² and K2 in rad^(1−ρ)/s².
"""

from __future__ import annotations

import numba
import numpy as np

from fcc_pin.controllers.base import DDQ_D, DQ, DQ_D, Q_D, Controller, Q
from fcc_pin.controllers.configs import NTSMConfig
from fcc_pin.controllers.tde import tde_estimate
from fcc_pin.errors import ConfigError
from fcc_pin.vectors import per_joint


@numba.njit(cache=True)
def signed_power(x: float, p: float) -> float:
    """Return |x|^p·sgn(x), written sig(x)^p, for p > 0 (exactly 0 at x = 0)."""
    if x > 0.0:
        return x**p
    if x < 0.0:
        return -((-x) ** p)
    return 0.0


@numba.njit(cache=True)
def _ntsm_law(obs, mbar, alpha, gamma, inv_ag, eq_exp, k1, k2, rho, row, log, out):  # noqa: ANN001, ANN202, E501
    for i in range(out.shape[0]):
        e = obs[Q_D, i] - obs[Q, i]
        de = obs[DQ_D, i] - obs[DQ, i]
        s = e + alpha[i] * signed_power(de, gamma[i])
        v = inv_ag[i] * signed_power(de, eq_exp[i]) + k1[i] * s + k2[i] * signed_power(s, rho[i])
        out[i] = tde_estimate(obs, mbar, i) + mbar[i] * (obs[DDQ_D, i] + v)
        if 0 <= row < log.shape[1]:
            log[0, row, i] = s


@numba.njit(cache=True)
def _ntsm_batch(obs, mbar, alpha, gamma, inv_ag, eq_exp, k1, k2, rho, row, log, out, active):  # noqa: ANN001, ANN202, E501
    for b in range(obs.shape[0]):
        if active[b]:
            _ntsm_law(obs[b], mbar[b], alpha[b], gamma[b], inv_ag[b], eq_exp[b], k1[b], k2[b],
                      rho[b], row, log[b], out[b])  # fmt: skip


class NTSM(Controller):
    """TDE with a nonsingular terminal sliding-mode third element."""

    name = "ntsm"
    trace_names = ("s",)
    batch_law = _ntsm_batch

    def __init__(self, config: NTSMConfig, n_joints: int, period: float) -> None:
        super().__init__(config, n_joints, period)
        self.mbar = per_joint(config.mbar, n_joints, "controller.mbar")
        self.alpha = per_joint(config.alpha, n_joints, "controller.alpha")
        self.gamma = per_joint(config.gamma, n_joints, "controller.gamma")
        self.k1 = per_joint(config.K1, n_joints, "controller.K1")
        self.k2 = per_joint(config.K2, n_joints, "controller.K2")
        self.rho = per_joint(config.rho, n_joints, "controller.rho")
        if np.any(self.gamma >= 2.0) or np.any(self.gamma <= 1.0):
            raise ConfigError(
                f"controller.gamma = {config.gamma!r}: expected 1 < γ < 2 "
                "(γ = 2 makes the equivalent term sgn(ė))"
            )
        if np.any(self.rho >= 1.0) or np.any(self.rho <= 0.0):
            raise ConfigError(f"controller.rho = {config.rho!r}: expected 0 < ρ < 1")
        self.inv_ag = 1.0 / (self.alpha * self.gamma)
        self.eq_exp = 2.0 - self.gamma

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write u_k (N·m) into ``out``."""
        _ntsm_law(
            obs, self.mbar, self.alpha, self.gamma, self.inv_ag, self.eq_exp,
            self.k1, self.k2, self.rho, row, self.log, out,
        )  # fmt: skip

    def batch_arguments(self) -> tuple[np.ndarray, ...]:
        """The law's per-joint parameters for :attr:`batch_law`."""
        return (self.mbar, self.alpha, self.gamma, self.inv_ag, self.eq_exp, self.k1, self.k2,
                self.rho)  # fmt: skip
