"""Time-delay control (TDC), eq. 11: u = Ĥ + M̄·(q̈_d + K_D·ė + K_P·e)."""

from __future__ import annotations

import numba
import numpy as np

from fcc_pin.controllers.base import Controller
from fcc_pin.controllers.configs import TDCConfig
from fcc_pin.controllers.tde import TdeGains, desired_error_dynamics, tde_estimate


@numba.njit(cache=True)
def _tdc_law(obs, mbar, kd, kp, out):  # noqa: ANN001, ANN202 - numba kernel
    for i in range(out.shape[0]):
        out[i] = tde_estimate(obs, mbar, i) + mbar[i] * desired_error_dynamics(obs, kd, kp, i)


@numba.njit(cache=True)
def _tdc_batch(obs, mbar, kd, kp, row, log, out, active):  # noqa: ANN001, ANN202, ARG001
    for b in range(obs.shape[0]):
        if active[b]:
            _tdc_law(obs[b], mbar[b], kd[b], kp[b], out[b])


class TDC(Controller):
    """Time-delay control with linear error dynamics (the paper's baseline)."""

    name = "tdc"
    batch_law = _tdc_batch

    def __init__(self, config: TDCConfig, n_joints: int, period: float) -> None:
        super().__init__(config, n_joints, period)
        self.gains = TdeGains.from_config(config, n_joints)

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write u_k = Ĥ_k + M̄(q̈_d + K_D ė + K_P e) (N·m) into ``out``."""
        g = self.gains
        _tdc_law(obs, g.mbar, g.kd, g.kp, out)

    def batch_arguments(self) -> tuple[np.ndarray, ...]:
        """M̄, K_D and K_P (per joint) for :attr:`batch_law`."""
        g = self.gains
        return g.mbar, g.kd, g.kp
