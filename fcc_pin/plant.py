"""The simulated arm: Pinocchio forward dynamics + friction + disturbances, sub-stepped.

The plant owns the true state (q, q̇). :meth:`Plant.advance` holds a torque constant
over one control period L (zero-order hold) and integrates it in ``substeps`` steps
of h = L/substeps with the chosen integrator:

- ``semi-implicit-euler``: q̈ = ABA(q, q̇, τ), q̇ ← q̇ + h·q̈, q ← q + h·q̇.
- ``rk4``: classical Runge–Kutta on (q, q̇) with the single-valued friction law.
- ``sticking``: velocity-level step with set-valued Coulomb/static friction, so a joint
  whose net torque stays inside its friction band stays exactly at rest.

Pinocchio's ``aba`` ignores ``model.friction``/``model.damping``; friction is added
here. The plant has its own copy of the model: a payload change mid-run edits that
copy only, so no controller can see it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin

from fcc_pin import integrators as kern
from fcc_pin.errors import ConfigError
from fcc_pin.friction import JointFriction
from fcc_pin.robot import Robot

Integrator = Literal["semi-implicit-euler", "rk4", "sticking"]
INTEGRATORS: tuple[str, ...] = ("semi-implicit-euler", "rk4", "sticking")

STICKING_MAX_ITERATIONS = 64
"""Cap on the active-set iterations of one ``sticking`` sub-step (n + 1 usually suffice)."""


@dataclass(frozen=True)
class PayloadChange:
    """A point mass added to the last link at a given time (the controller is not told).

    Attributes:
        time: When the payload is attached (s).
        mass: Added mass (kg).
        position: Its position in the last joint's frame (m).
    """

    time: float
    mass: float
    position: np.ndarray


class Plant:
    """The arm's true dynamics, advanced one control period at a time.

    Args:
        robot: The robot (its Pinocchio model is copied, never shared with controllers).
        friction: Joint friction.
        integrator: Integration scheme name.
        period: Control period L (s).
        substeps: Sub-steps per period.
        external_torque: Constant external joint torque τ_d (N·m). Sign as in eq. 1: it
            *opposes* the motor like friction (M q̈ + … + τ_d = u).
        disturbance: Time-varying τ_d per sub-step, shape ``(n_steps, substeps, n)``
            (N·m), added to ``external_torque``.
        payload: Optional payload change.

    Attributes:
        q: Joint positions (rad), updated in place.
        dq: Joint velocities (rad/s), updated in place.
        acceleration: True acceleration (rad/s²) at the end of the last period under
            the torque of that period (``sticking``: the mean over its last sub-step,
            since a stuck joint has no pointwise acceleration).
        k: Number of periods advanced since :meth:`reset`.
    """

    def __init__(
        self,
        robot: Robot,
        friction: JointFriction,
        integrator: Integrator = "semi-implicit-euler",
        period: float = 1e-3,
        substeps: int = 10,
        external_torque: np.ndarray | None = None,
        disturbance: np.ndarray | None = None,
        payload: PayloadChange | None = None,
    ) -> None:
        if integrator not in INTEGRATORS:
            raise ConfigError(
                f"plant.integrator = {integrator!r}: expected one of {', '.join(INTEGRATORS)}"
            )
        if friction.model == "lugre" and integrator != "semi-implicit-euler":
            raise ConfigError(
                f"plant.integrator = {integrator!r}: the LuGre friction model is integrated "
                'with "semi-implicit-euler" only (it is already smooth; no sticking needed)'
            )
        n = robot.n_joints
        self.robot = robot
        self.model = robot.model.copy()
        self.data = self.model.createData()
        self.friction = friction
        self.integrator = integrator
        self.period = float(period)
        self.substeps = int(substeps)
        self.h = self.period / self.substeps
        ext = np.zeros(n) if external_torque is None else np.asarray(external_torque, float)
        self._ext = np.ascontiguousarray(-ext)  # the kernels add it on the motor side
        self._table = None
        if disturbance is not None:
            self._table = np.ascontiguousarray(self._ext[None, None, :] - disturbance)
        self._p = np.ascontiguousarray(friction.params, dtype=float)
        self.payload = payload
        self._payload_step = (  # the period at whose start the payload is attached
            -1 if payload is None else int(np.ceil(payload.time / self.period - 1e-9))
        )
        self._base_inertia = self.model.inertias[self.model.njoints - 1].copy()
        self.q = np.zeros(n)
        self.dq = np.zeros(n)
        self.acceleration = np.zeros(n)
        self.lugre_z = np.zeros(n)
        self.k = 0
        self.iterations = 0
        self._tau = np.zeros(n)
        self._qs, self._vs = np.zeros(n), np.zeros(n)
        self._qacc, self._vacc = np.zeros(n), np.zeros(n)
        self._A, self._rhs, self._level = np.zeros((n, n)), np.zeros(n), np.zeros(n)
        self._L = np.zeros((n, n))
        self._state = np.zeros(n, dtype=np.int64)
        if friction.model == "lugre":
            self._advance = self._advance_lugre
        else:
            self._advance = {
                "semi-implicit-euler": self._advance_semi_implicit_euler,
                "rk4": self._advance_rk4,
                "sticking": self._advance_sticking,
            }[integrator]

    def reset(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Set the state (rad, rad/s), clear acceleration and bristles, remove the payload."""
        self.q[:] = q
        self.dq[:] = dq
        self.acceleration[:] = 0.0
        self.lugre_z[:] = 0.0
        self.k = 0
        self.model.inertias[self.model.njoints - 1] = self._base_inertia.copy()

    def advance(self, u: np.ndarray) -> None:
        """Integrate one control period holding motor torque ``u`` (N·m)."""
        if self.k == self._payload_step:
            payload = self.payload
            added = pin.Inertia(payload.mass, payload.position, np.zeros((3, 3)))
            self.model.inertias[self.model.njoints - 1] = self._base_inertia + added
        self._advance(u, self._ext if self._table is None else self._table[self.k])
        self.k += 1

    def drive_torque(self, u: np.ndarray) -> np.ndarray:
        """τ = u − τ_d − F(q, q̇) (N·m) at the current state: what accelerates the body."""
        tau = np.empty_like(self.q)
        if self.friction.model == "lugre":
            kern.lugre_drive_torque(self.q, self.dq, self.lugre_z, u, self._ext, self._p, tau)
        else:
            kern.drive_torque(self.q, self.dq, u, self._ext, self._p, tau)
        return tau

    def forward_dynamics(self, u: np.ndarray) -> np.ndarray:
        """q̈ (rad/s²) at the current state under motor torque ``u`` (single-valued friction)."""
        return pin.aba(self.model, self.data, self.q, self.dq, self.drive_torque(u)).copy()

    def _advance_semi_implicit_euler(self, u: np.ndarray, ext: np.ndarray) -> None:
        m, d, q, v, tau, h, p = self.model, self.data, self.q, self.dq, self._tau, self.h, self._p
        aba, step = pin.aba, kern.semi_implicit_euler_step
        if ext.ndim == 1:
            kern.drive_torque(q, v, u, ext, p, tau)
            for _ in range(self.substeps):
                step(q, v, aba(m, d, q, v, tau), h, u, ext, p, tau)
        else:
            for j in range(self.substeps):
                kern.drive_torque(q, v, u, ext[j], p, tau)
                a = aba(m, d, q, v, tau)
                step(q, v, a, h, u, ext[j], p, tau)
            ext = ext[-1]
        self.acceleration = aba(m, d, q, v, tau)

    def _advance_lugre(self, u: np.ndarray, ext: np.ndarray) -> None:
        m, d, q, v, tau, h, p = self.model, self.data, self.q, self.dq, self._tau, self.h, self._p
        z, aba, step = self.lugre_z, pin.aba, kern.semi_implicit_euler_lugre_step
        for j in range(self.substeps):
            e = ext if ext.ndim == 1 else ext[j]
            kern.lugre_drive_torque(q, v, z, u, e, p, tau)
            step(q, v, z, aba(m, d, q, v, tau), h, u, e, p, tau)
        self.acceleration = aba(m, d, q, v, tau)

    def _advance_rk4(self, u: np.ndarray, ext: np.ndarray) -> None:
        m, d, q, v, tau, h, p = self.model, self.data, self.q, self.dq, self._tau, self.h, self._p
        qs, vs, qacc, vacc = self._qs, self._vs, self._qacc, self._vacc
        aba, half = pin.aba, 0.5 * h
        for j in range(self.substeps):
            e = ext if ext.ndim == 1 else ext[j]
            kern.drive_torque(q, v, u, e, p, tau)
            a = aba(m, d, q, v, tau)
            kern.rk4_first_stage(q, v, a, half, qs, vs, qacc, vacc, u, e, p, tau)
            a = aba(m, d, qs, vs, tau)
            kern.rk4_next_stage(q, v, a, half, qs, vs, qacc, vacc, u, e, p, tau)
            a = aba(m, d, qs, vs, tau)
            kern.rk4_next_stage(q, v, a, h, qs, vs, qacc, vacc, u, e, p, tau)
            a = aba(m, d, qs, vs, tau)
            kern.rk4_final(q, v, a, h, vs, qacc, vacc, u, e, p, tau)
        self.acceleration = aba(m, d, q, v, tau)

    def _advance_sticking(self, u: np.ndarray, ext: np.ndarray) -> None:
        m, d, q, v, h, p = self.model, self.data, self.q, self.dq, self.h, self._p
        A, rhs, level, work, state = self._A, self._rhs, self._level, self._L, self._state
        acc = self.acceleration
        crba, nle, step = pin.crba, pin.nonLinearEffects, kern.sticking_step
        for j in range(self.substeps):
            e = ext if ext.ndim == 1 else ext[j]
            M = crba(m, d, q)
            b = nle(m, d, q, v)
            self.iterations = step(
                q, v, M, b, h, u, e, p, A, rhs, acc, work, state, level,
                STICKING_MAX_ITERATIONS,
            )  # fmt: skip

    def energy(self) -> tuple[float, float]:
        """Kinetic and potential energy (J) of the current state (Pinocchio)."""
        kinetic = pin.computeKineticEnergy(self.model, self.data, self.q, self.dq)
        potential = pin.computePotentialEnergy(self.model, self.data, self.q)
        return float(kinetic), float(potential)
