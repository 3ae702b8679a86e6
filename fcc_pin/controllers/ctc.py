"""Computed-torque control (CTC) on an explicit rigid-body model copy: the model-based reference.

    u = RNEA_model(q, q̇, q̈_d + K_D·ė + K_P·e),      K_D = k1 + k2, K_P = k1·k2

The controller owns its own :class:`pinocchio.Model` copy and ``Data``; the model
knows no friction and no external torque. With an exact model and continuous-time
control the loop would be exactly ë + K_D·ė + K_P·e = 0; friction F(q̇) enters
uncompensated as ë + K_D·ė + K_P·e = M⁻¹F, which is what a perfect rigid-body model
cannot buy.

Sampled-data error with an exact frictionless model: u_k is held over [t_k, t_k + L),
while exact tracking would need u(t) = M(q)q̈_d(t) + h(q, q̇) to keep moving, so the
plant's acceleration drifts from the commanded one by ≈ M⁻¹·u̇·(t − t_k) within each
period. Averaged over a period this is a forcing d ≈ (L/2)·M⁻¹u̇ of the error
dynamics, so |e| ≈ (L/2)·|M⁻¹u̇| / |K_P − ω² + jωK_D| = O(L), the ZOH's half-period
delay — the honest floor (tests check the bound and its first-order scaling in L).

Model error: ``model_error`` = ε scales every body's mass and rotational inertia by
(1 + ε) (same centre of mass), which scales M, C and G together, so
RNEA_model = (1 + ε)·RNEA_true and the loop becomes q̈ = (1 + ε)·v + ε·M⁻¹h: ε ≠ 0
leaves gravity and Coriolis terms ε-uncompensated.

Constructed through :func:`fcc_pin.controllers.make_controller` with ``model=`` (the
registry marks it ``model_based``); :meth:`CTC.compute` calls ``pin.rnea``, which
returns a new vector each sample (the only allocation on the hot path).
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
import pinocchio as pin

from fcc_pin.controllers.base import DQ, Controller, Q
from fcc_pin.controllers.configs import CTCConfig
from fcc_pin.controllers.tde import desired_error_dynamics
from fcc_pin.errors import ConfigError
from fcc_pin.vectors import per_joint


def perturbed_model(model: pin.Model, model_error: float) -> pin.Model:
    """Return a copy of ``model`` with every body's mass and rotational inertia × (1 + ε).

    Args:
        model: The rigid-body model (left untouched).
        model_error: ε (relative, > −1).

    Returns:
        The perturbed copy (an exact copy for ε = 0).
    """
    if not model_error > -1.0:
        raise ConfigError(f"controller.model_error = {model_error!r}: expected a value > -1")
    copy = model.copy()
    if model_error != 0.0:
        scale = 1.0 + model_error
        for j in range(1, copy.njoints):
            inertia = copy.inertias[j]
            copy.inertias[j] = pin.Inertia(
                inertia.mass * scale, inertia.lever.copy(), inertia.inertia * scale
            )
    return copy


@numba.njit(cache=True)
def _ctc_acceleration(obs, kd, kp, acc):  # noqa: ANN001, ANN202
    for i in range(acc.shape[0]):
        acc[i] = desired_error_dynamics(obs, kd, kp, i)



def model_copy_and_gains(
    name: str, config: Any, n_joints: int, model: pin.Model, model_error: float
) -> tuple[np.ndarray, np.ndarray, pin.Model]:
    """Check ``model`` against ``n_joints``; return K_D, K_P (from k1, k2) and its copy.

    Shared by the computed-torque laws (``ctc`` and the benchmark's ``ctc-oracle``).

    Raises:
        ConfigError: When the model has another size or a joint with several coordinates.
    """
    if model.nv != n_joints or model.nq != n_joints:
        raise ConfigError(
            f'controller.name = "{name}": model has nq = {model.nq}, nv = {model.nv}, '
            f"expected {n_joints} joints with one coordinate each"
        )
    k1 = per_joint(config.k1, n_joints, "controller.k1")
    k2 = per_joint(config.k2, n_joints, "controller.k2")
    return k1 + k2, k1 * k2, perturbed_model(model, model_error)


class CTC(Controller):
    """Computed torque on its own rigid-body model copy (no friction knowledge).

    Args:
        config: The CTC parameters.
        n_joints: Number of controlled joints (must equal ``model.nv``).
        period: Control period L (s).
        model: The rigid-body model to copy (e.g. ``robot.model``); required.

    Raises:
        ConfigError: When ``model`` is missing or does not match ``n_joints``.
    """

    name = "ctc"

    def __init__(
        self, config: CTCConfig, n_joints: int, period: float, *, model: pin.Model | None = None
    ) -> None:
        super().__init__(config, n_joints, period)
        if model is None:
            raise ConfigError(
                'controller.name = "ctc" is model-based: it needs the robot\'s '
                "pinocchio model (make_controller(..., model=robot.model.copy()))"
            )
        self.kd, self.kp, self.model = model_copy_and_gains(
            "ctc", config, n_joints, model, config.model_error
        )
        self.data = self.model.createData()
        self._acc = np.zeros(n_joints)

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write u_k = RNEA(q, q̇, q̈_d + K_D ė + K_P e) (N·m) into ``out``."""
        _ctc_acceleration(obs, self.kd, self.kp, self._acc)
        out[:] = pin.rnea(self.model, self.data, obs[Q], obs[DQ], self._acc)
