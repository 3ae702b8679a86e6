"""The simulated arm: Pinocchio forward dynamics + friction + external torque, sub-stepped.

The plant owns the true state (q, q̇). :meth:`Plant.advance` holds a torque constant
over one control period L (zero-order hold) and integrates it in ``substeps`` steps
of h = L/substeps with the chosen integrator:

- ``semi-implicit-euler``: q̈ = ABA(q, q̇, τ), q̇ ← q̇ + h·q̈, q ← q + h·q̇ (symplectic).
- ``rk4``: classical Runge–Kutta on (q, q̇) with the single-valued friction law.
- ``sticking``: velocity-level step with set-valued Coulomb friction, so a joint whose
  net torque stays inside its Coulomb band stays exactly at rest.

Pinocchio's ``aba`` ignores ``model.friction``/``model.damping``; friction is added here.
"""

from __future__ import annotations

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


class Plant:
    """The arm's true dynamics, advanced one control period at a time.

    Args:
        robot: The robot (its Pinocchio model is used, never shared with controllers).
        friction: Joint friction.
        integrator: Integration scheme name.
        period: Control period L (s).
        substeps: Sub-steps per period.
        external_torque: Constant external joint torque τ_d (N·m), eq. 1 sign
            convention: it *opposes* the motor like friction (M q̈ + … + τ_d = u).

    Attributes:
        q: Joint positions (rad), updated in place.
        dq: Joint velocities (rad/s), updated in place.
        acceleration: True acceleration (rad/s²) at the end of the last period under
            the torque of that period (``sticking``: the mean over its last sub-step,
            since a stuck joint has no pointwise acceleration).
        iterations: Active-set iterations of the last ``sticking`` sub-step.
    """

    def __init__(
        self,
        robot: Robot,
        friction: JointFriction,
        integrator: Integrator = "semi-implicit-euler",
        period: float = 1e-3,
        substeps: int = 10,
        external_torque: np.ndarray | None = None,
    ) -> None:
        if integrator not in INTEGRATORS:
            raise ConfigError(
                f"plant.integrator = {integrator!r}: expected one of {', '.join(INTEGRATORS)}"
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
        self._ext = -ext  # the kernels add it on the motor side
        self._fv = np.ascontiguousarray(friction.fv, dtype=float)
        self._fc = np.ascontiguousarray(friction.fc, dtype=float)
        self.q = np.zeros(n)
        self.dq = np.zeros(n)
        self.acceleration = np.zeros(n)
        self.iterations = 0
        self._L = np.zeros((n, n))
        self._state = np.zeros(n, dtype=np.int64)
        self._tau = np.zeros(n)
        self._qs, self._vs = np.zeros(n), np.zeros(n)
        self._qacc, self._vacc = np.zeros(n), np.zeros(n)
        self._A, self._rhs = np.zeros((n, n)), np.zeros(n)
        self.advance = {
            "semi-implicit-euler": self._advance_semi_implicit_euler,
            "rk4": self._advance_rk4,
            "sticking": self._advance_sticking,
        }[integrator]

    def reset(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Set the state (rad, rad/s) and clear the acceleration."""
        self.q[:] = q
        self.dq[:] = dq
        self.acceleration[:] = 0.0

    def drive_torque(self, u: np.ndarray, dq: np.ndarray | None = None) -> np.ndarray:
        """τ = u − τ_d − F(q̇) (N·m): the torque that accelerates the rigid body."""
        tau = np.empty_like(self.q)
        kern.drive_torque(self.dq if dq is None else dq, u, self._ext, self._fv, self._fc, tau)
        return tau

    def forward_dynamics(self, u: np.ndarray) -> np.ndarray:
        """q̈ (rad/s²) at the current state under motor torque ``u`` (single-valued friction)."""
        return pin.aba(self.model, self.data, self.q, self.dq, self.drive_torque(u)).copy()

    def _advance_semi_implicit_euler(self, u: np.ndarray) -> None:
        m, d, q, v, tau, h = self.model, self.data, self.q, self.dq, self._tau, self.h
        ext, fv, fc = self._ext, self._fv, self._fc
        aba, step = pin.aba, kern.semi_implicit_euler_step
        kern.drive_torque(v, u, ext, fv, fc, tau)
        for _ in range(self.substeps):
            step(q, v, aba(m, d, q, v, tau), h, u, ext, fv, fc, tau)
        self.acceleration = aba(m, d, q, v, tau)

    def _advance_rk4(self, u: np.ndarray) -> None:
        m, d, q, v, tau, h = self.model, self.data, self.q, self.dq, self._tau, self.h
        ext, fv, fc = self._ext, self._fv, self._fc
        qs, vs, qacc, vacc = self._qs, self._vs, self._qacc, self._vacc
        aba, half = pin.aba, 0.5 * h
        kern.drive_torque(v, u, ext, fv, fc, tau)
        for _ in range(self.substeps):
            a = aba(m, d, q, v, tau)
            kern.rk4_first_stage(q, v, a, half, qs, vs, qacc, vacc, u, ext, fv, fc, tau)
            a = aba(m, d, qs, vs, tau)
            kern.rk4_next_stage(q, v, a, half, qs, vs, qacc, vacc, u, ext, fv, fc, tau)
            a = aba(m, d, qs, vs, tau)
            kern.rk4_next_stage(q, v, a, h, qs, vs, qacc, vacc, u, ext, fv, fc, tau)
            a = aba(m, d, qs, vs, tau)
            kern.rk4_final(q, v, a, h, vs, qacc, vacc, u, ext, fv, fc, tau)
        self.acceleration = aba(m, d, q, v, tau)

    def _advance_sticking(self, u: np.ndarray) -> None:
        m, d, q, v, h = self.model, self.data, self.q, self.dq, self.h
        ext, fv, fc, A, rhs = self._ext, self._fv, self._fc, self._A, self._rhs
        acc, work, state = self.acceleration, self._L, self._state
        crba, nle, step = pin.crba, pin.nonLinearEffects, kern.sticking_step
        for _ in range(self.substeps):
            M = crba(m, d, q)
            b = nle(m, d, q, v)
            self.iterations = step(
                q, v, M, b, h, u, ext, fv, fc, A, rhs, acc, work, state,
                STICKING_MAX_ITERATIONS,
            )  # fmt: skip

    def energy(self) -> tuple[float, float]:
        """Kinetic and potential energy (J) of the current state (Pinocchio)."""
        kinetic = pin.computeKineticEnergy(self.model, self.data, self.q, self.dq)
        potential = pin.computePotentialEnergy(self.model, self.data, self.q)
        return float(kinetic), float(potential)
