"""The benchmark's oracle: computed torque with the plant's exact model *and* friction law.

    a = q̈_d + K_D·ė + K_P·e,     v⁺ = q̇ + ½·L·a
    u = RNEA_model(q, q̇, a) + F_even(q, v⁺) + F_odd(q, v⁺)·min(1, |v⁺| / v_reg)

The rigid-body model is an explicit copy (as for :mod:`~fcc_pin.controllers.ctc`) and
the friction law ``F`` is an explicit *copy* of the plant's friction law (a
``torque(q, dq) -> N·m`` object such as :class:`fcc_pin.plant.friction.JointFriction`),
handed over by whoever builds the controller (:func:`fcc_pin.simulate` passes
``copy.deepcopy`` of the run's law); the controller never sees the plant object and
imports nothing from ``plant``. A payload change of the plant (``plant.payload``: a
point mass attached to the last link at a time) is handed over the same way, as its
time, mass and position; with ``payload = "known"`` the oracle adds the same point mass
to its own copy from the period in which the plant attaches it, so its model is the
plant's at every sample. Everything is evaluated at the *sensed* q and q̇, so the
oracle pays what its sensing costs.

Why at v⁺, the mean velocity over the coming period under the commanded acceleration
(exact to first order for viscous friction), and not at the sensed q̇: Coulomb friction
is set-valued at rest, and F(q, 0) = 0 (sgn 0 = 0) supplies no breakaway torque, so at
every velocity reversal and at the start of a move the PD term has to build up F_c
first — an error of about F_c / (M·K_P), which made the "exact" law lose to TDE-based
laws on the reversal task (measured on the paper's arm, ``vc-high``, ideal sensing:
RMS 0.052 rad at the sensed q̇ against about 10⁻⁵ rad at v⁺).
At v⁺ the law gives the friction of the motion the controller is commanding, so from
rest it breaks away at once. F_even, F_odd are the parts even and odd in the velocity
(F(q, ±v⁺) averaged, halved difference); the odd one (Coulomb, Stribeck, viscous) is
faded out linearly below ``v_reg`` so that a converged hold, where the sign of v⁺ is
round-off, does not flip ±F_c from one sample to the next. ``friction_at = "sensed"``
gives the plain F(q, q̇) for comparison. For LuGre the single-valued law is the
steady-state map Fv·q̇ + g(q̇)·sgn(q̇) (the bristle state is not measurable).

With ideal sensing and a single-valued law the remaining error is the zero-order hold's:
O(L), as for CTC without friction (see :mod:`~fcc_pin.controllers.ctc`). What it cannot
cancel is a Stribeck law's negative slope at low speed (dF/dq̇ down to
−√2·e^(−½)·(F_s − F_c)/v_s): held over one period it is an instability faster than the
control loop, which high-gain robust laws ride better.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import pinocchio as pin

from fcc_pin.controllers.base import DQ, Controller, Q
from fcc_pin.controllers.configs import OracleConfig
from fcc_pin.controllers.ctc import _ctc_acceleration, model_copy_and_gains
from fcc_pin.errors import ConfigError

__all__ = ["FrictionLaw", "Oracle", "OracleConfig", "PayloadChange"]


class FrictionLaw(Protocol):
    """What the oracle needs of a friction law: its single-valued torque (N·m)."""

    def torque(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Friction torque (N·m) at positions ``q`` (rad) and velocities ``dq`` (rad/s)."""
        ...


class PayloadChange(Protocol):
    """What the oracle needs of a payload change: a point mass on the last link."""

    time: float
    """When it is attached (s)."""
    mass: float
    """Its mass (kg)."""
    position: np.ndarray
    """Its position in the last joint's frame (m)."""


class Oracle(Controller):
    """Computed torque plus exact friction feed-back on copies of the plant's laws.

    Args:
        config: The oracle's gains.
        n_joints: Number of controlled joints (must equal ``model.nv``).
        period: Control period L (s).
        model: The rigid-body model to copy (required).
        friction: A copy of the plant's friction law (required).
        payload: The plant's payload change, if it has one (used when
            ``config.payload = "known"``).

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
        payload: PayloadChange | None = None,
    ) -> None:
        super().__init__(config, n_joints, period)
        if model is None or friction is None:
            raise ConfigError(
                'controller.name = "ctc-oracle" needs the robot\'s pinocchio model and a copy '
                "of the plant's friction law: make_controller(..., model=..., friction=...)"
            )
        self.kd, self.kp, self.model = model_copy_and_gains("ctc-oracle", config, n_joints,
                                                            model, 0.0)  # fmt: skip
        self.data = self.model.createData()
        self.friction: FrictionLaw = friction
        self.mode, self.v_reg = config.friction_at, float(config.v_reg)
        self._acc = np.zeros(n_joints)
        self._unloaded = self._loaded = (self.model, self.data)
        self._payload_step = -1  # the period it is attached in; -1: never
        if payload is not None and config.payload == "known" and payload.mass > 0.0:
            loaded = self.model.copy()
            last = loaded.njoints - 1
            loaded.inertias[last] = loaded.inertias[last] + pin.Inertia(
                float(payload.mass), np.asarray(payload.position, dtype=float),
                np.zeros((3, 3)))  # fmt: skip
            self._loaded = (loaded, loaded.createData())
            # the plant attaches it at the start of this period (fcc_pin.plant.plant)
            self._payload_step = int(np.ceil(payload.time / self.period - 1e-9))
        self._periods = 0

    def _reset_state(self) -> None:
        self.model, self.data = self._unloaded
        self._periods = 0

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write u_k = RNEA(q, q̇, a) + F̂(q, q̇ + ½L·a) (N·m) into ``out`` (module doc)."""
        if self._periods == self._payload_step:
            self.model, self.data = self._loaded
        self._periods += 1
        _ctc_acceleration(obs, self.kd, self.kp, self._acc)
        q, dq = obs[Q], obs[DQ]
        out[:] = pin.rnea(self.model, self.data, q, dq, self._acc)
        if self.mode == "sensed":
            out += self.friction.torque(q, dq)
            return
        v = dq + 0.5 * self.period * self._acc  # mean velocity over the coming period
        ahead, behind = self.friction.torque(q, v), self.friction.torque(q, -v)
        odd = 0.5 * (ahead - behind)
        out += 0.5 * (ahead + behind) + odd * np.minimum(1.0, np.abs(v) / self.v_reg)
