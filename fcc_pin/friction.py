"""Joint friction of eq. 41: F_i = Fv_i·q̇_i + Fc_i·sgn(q̇_i), with sgn(0) = 0.

The smooth integrators use this single-valued law; the ``sticking`` integrator treats
the Coulomb part as set-valued (F_c,i ∈ Fc_i·Sgn(q̇_i), any value in [−Fc_i, Fc_i] at
rest) so joints can truly stick.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from fcc_pin.vectors import per_joint


@dataclass(frozen=True)
class JointFriction:
    """Viscous + Coulomb friction per joint.

    Attributes:
        fv: Viscous coefficients (N·m·s/rad).
        fc: Coulomb levels (N·m).
    """

    fv: np.ndarray
    fc: np.ndarray

    @classmethod
    def from_config(cls, config: object, n_joints: int) -> JointFriction:
        """Build from a :class:`~fcc_pin.config.FrictionConfig` for ``n_joints`` joints."""
        return cls(
            fv=per_joint(config.fv, n_joints, "plant.friction.fv"),  # type: ignore[attr-defined]
            fc=per_joint(config.fc, n_joints, "plant.friction.fc"),  # type: ignore[attr-defined]
        )

    @classmethod
    def none(cls, n_joints: int) -> JointFriction:
        """No friction on ``n_joints`` joints."""
        return cls(fv=np.zeros(n_joints), fc=np.zeros(n_joints))

    def torque(self, dq: np.ndarray) -> np.ndarray:
        """Friction torque F(q̇) (N·m) opposing motion, for velocities ``dq`` (rad/s)."""
        dq = np.asarray(dq, dtype=float)
        return self.fv * dq + self.fc * np.sign(dq)


@numba.njit(cache=True)
def friction_torque(dq: float, fv: float, fc: float) -> float:
    """Eq. 41 for one joint (N·m), sgn(0) = 0."""
    if dq > 0.0:
        return fv * dq + fc
    if dq < 0.0:
        return fv * dq - fc
    return 0.0
