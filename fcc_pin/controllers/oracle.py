"""The benchmark's oracle: computed torque with the plant's exact model *and* friction law.

    u = RNEA_model(q, q̇, q̈_d + K_D·ė + K_P·e) + F(q, q̇)

The rigid-body model is an explicit copy (as for :mod:`~fcc_pin.controllers.ctc`) and
the friction law ``F`` is an explicit *copy* of the plant's friction law (a
``torque(q, dq) -> N·m`` object such as :class:`fcc_pin.plant.friction.JointFriction`),
handed over by whoever builds the controller (:func:`fcc_pin.simulate` passes
``copy.deepcopy`` of the run's law); the controller never sees the plant object and
imports nothing from ``plant``. ``F`` is evaluated at the *sensed* q and q̇, so the
oracle pays what its sensing costs. For LuGre the single-valued law is the steady-state
map Fv·q̇ + g(q̇)·sgn(q̇) (the bristle state is not measurable); for Coulomb friction the
set-valued part at q̇ = 0 is taken as 0 (sgn 0 = 0), the feedback holds the rest.

With ideal sensing the remaining error is the zero-order hold's: O(L), as for CTC
without friction (see :mod:`~fcc_pin.controllers.ctc`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np
import pinocchio as pin

from fcc_pin.controllers.base import DQ, Controller, ControllerConfig, Q
from fcc_pin.controllers.ctc import _ctc_acceleration, perturbed_model
from fcc_pin.errors import ConfigError
from fcc_pin.vectors import Vector, gt0, per_joint

__all__ = ["FrictionLaw", "Oracle", "OracleConfig"]


class FrictionLaw(Protocol):
    """What the oracle needs of a friction law: its single-valued torque (N·m)."""

    def torque(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Friction torque (N·m) at positions ``q`` (rad) and velocities ``dq`` (rad/s)."""
        ...


@dataclass(frozen=True)
class OracleConfig(ControllerConfig):
    """Oracle parameters: the error-dynamics gains of CTC (tuned like every controller).

    Attributes:
        k1: First error-dynamics gain (1/s), per joint.
        k2: Second error-dynamics gain (1/s), per joint.
    """

    name: Literal["ctc-oracle"] = "ctc-oracle"
    k1: Vector = field(default=10.0, metadata=gt0("1/s"))
    k2: Vector = field(default=70.0, metadata=gt0("1/s"))


class Oracle(Controller):
    """Computed torque plus exact friction feed-back on copies of the plant's laws.

    Args:
        config: The oracle's gains.
        n_joints: Number of controlled joints (must equal ``model.nv``).
        period: Control period L (s).
        model: The rigid-body model to copy (required).
        friction: A copy of the plant's friction law (required).

    Raises:
        ConfigError: When ``model`` or ``friction`` is missing or ``model`` does not
            match ``n_joints``.
    """

    name = "ctc-oracle"

    def __init__(
        self,
        config: OracleConfig,
        n_joints: int,
        period: float,
        *,
        model: pin.Model | None = None,
        friction: Any = None,
    ) -> None:
        super().__init__(config, n_joints, period)
        if model is None or friction is None:
            raise ConfigError(
                'controller.name = "ctc-oracle" needs the robot\'s pinocchio model and a copy '
                "of the plant's friction law: make_controller(..., model=..., friction=...)"
            )
        if model.nv != n_joints or model.nq != n_joints:
            raise ConfigError(
                f'controller.name = "ctc-oracle": model has nq = {model.nq}, nv = {model.nv}, '
                f"expected {n_joints} joints with one coordinate each"
            )
        k1 = per_joint(config.k1, n_joints, "controller.k1")
        k2 = per_joint(config.k2, n_joints, "controller.k2")
        self.kd, self.kp = k1 + k2, k1 * k2
        self.model = perturbed_model(model, 0.0)
        self.data = self.model.createData()
        self.friction: FrictionLaw = friction
        self._acc = np.zeros(n_joints)

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write u_k = RNEA(q, q̇, q̈_d + K_D ė + K_P e) + F(q, q̇) (N·m) into ``out``."""
        _ctc_acceleration(obs, self.kd, self.kp, self._acc)
        out[:] = pin.rnea(self.model, self.data, obs[Q], obs[DQ], self._acc)
        out += self.friction.torque(obs[Q], obs[DQ])
