"""The time-delay estimation (TDE) element shared by every TDE-based controller.

TDE replaces the unknown dynamics H̄ of eq. 3 by its value one period ago (eq. 9):
Ĥ_k = u_{k−1} − M̄·q̈_{k−1}, with u_{k−1} the torque actually applied and M̄ a
constant diagonal matrix. The desired error dynamics are injected through M̄ (eq. 7),
so every TDE controller has the form u_k = Ĥ_k + M̄·(q̈_d + K_D·ė + K_P·e + third term).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from fcc_pin.controllers.base import DDQ, DDQ_D, DQ, DQ_D, Q_D, Q, U
from fcc_pin.controllers.configs import TdeConfig
from fcc_pin.errors import ConfigError
from fcc_pin.vectors import per_joint


@dataclass(frozen=True)
class TdeGains:
    """Per-joint arrays of the TDE gains: M̄, k1, K_D = k1 + k2, K_P = k1·k2."""

    mbar: np.ndarray
    k1: np.ndarray
    kd: np.ndarray
    kp: np.ndarray

    @classmethod
    def from_config(cls, config: TdeConfig, n_joints: int) -> TdeGains:
        """Expand scalar-or-vector gains of ``config`` to arrays of ``n_joints``."""
        if config.mbar == "auto":
            raise ConfigError(
                'controller.mbar = "auto" must be resolved for a robot first: '
                "fcc_pin.simulate does it, or use fcc_pin.model.mbar.default_mbar"
            )
        mbar = per_joint(config.mbar, n_joints, "controller.mbar")
        k1 = per_joint(config.k1, n_joints, "controller.k1")
        k2 = per_joint(config.k2, n_joints, "controller.k2")
        return cls(mbar=mbar, k1=k1, kd=k1 + k2, kp=k1 * k2)


@numba.njit(cache=True)
def tde_estimate(obs: np.ndarray, mbar: np.ndarray, i: int) -> float:
    """Ĥ_i = u_{k−1,i} − M̄_i·q̈_{k−1,i} (N·m), eq. 9 with the applied torque."""
    return obs[U, i] - mbar[i] * obs[DDQ, i]


@numba.njit(cache=True)
def desired_error_dynamics(obs: np.ndarray, kd: np.ndarray, kp: np.ndarray, i: int) -> float:
    """q̈_d + K_D·ė + K_P·e for joint ``i`` (rad/s²), the injection term of eq. 8."""
    e = obs[Q_D, i] - obs[Q, i]
    de = obs[DQ_D, i] - obs[DQ, i]
    return obs[DDQ_D, i] + kd[i] * de + kp[i] * e
