"""The simulated arm: Pinocchio forward dynamics + friction + disturbances, sub-stepped.

The plant owns the true state (q, q̇). :meth:`Plant.advance` holds a torque constant
over one control period L (zero-order hold) and integrates it in ``substeps`` steps
of h = L/substeps with the chosen integrator:

- ``sticking`` (default): velocity-level step with set-valued Coulomb/static friction,
  so a joint whose net torque stays inside its friction band stays exactly at rest. It
  is the only scheme that treats Coulomb friction exactly; it needs M (CRBA) and the
  non-linear effects per sub-step.
- ``semi-implicit-euler``: q̈ = ABA(q, q̇, τ), q̇ ← q̇ + h·q̈, q ← q + h·q̇.
- ``rk4``: classical Runge–Kutta on (q, q̇) with the single-valued friction law.

The two explicit schemes use sgn(0) = 0: at a velocity reversal under Coulomb friction
a joint that should stick chatters through zero with an acceleration of ±Fc/M for any
h. Their trajectories still converge as h → 0, but any *pointwise* acceleration taken
from them does not.

What the plant reports as its acceleration (the ``ideal`` TDE source of the sensor):

- ``period-mean`` (default): the mean acceleration over the last control period,
  (q̇_k − q̇_{k−1})/L. Since the torque u_{k−1} was held over that period, the TDE
  estimate u_{k−1} − M̄·(q̇_k − q̇_{k−1})/L is exactly the period's mean of u − M̄·q̈. It
  depends on the velocity samples only, so it converges with h under every integrator.
- ``end-of-period``: the acceleration at t_k⁻ under u_{k−1}: ABA at the end state for
  the explicit schemes (takes sgn of a chattering velocity with Coulomb friction: it does
  not converge as h → 0), the mean over the last sub-step for ``sticking`` (exact as
  h → 0, a stuck joint reports 0).

Pinocchio's ``aba`` ignores ``model.friction``/``model.damping``; friction is added
here. The plant has its own copy of the model: a payload change mid-run edits that
copy only, so no controller can see it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin

from fcc_pin.errors import ConfigError
from fcc_pin.model.robot import Robot
from fcc_pin.plant import integrators as kern
from fcc_pin.plant.friction import JointFriction

Integrator = Literal["sticking", "semi-implicit-euler", "rk4"]
INTEGRATORS: tuple[str, ...] = ("sticking", "semi-implicit-euler", "rk4")
DEFAULT_INTEGRATOR = "sticking"

AccelerationDefinition = Literal["period-mean", "end-of-period"]
ACCELERATION_DEFINITIONS: tuple[str, ...] = ("period-mean", "end-of-period")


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
        acceleration_definition: ``"period-mean"`` or ``"end-of-period"`` (see the
            module docstring).

    Attributes:
        acceleration: The last period's acceleration (rad/s²) by ``acceleration_definition``;
            the same array object for the plant's life, updated in place.
        k: Number of periods advanced since :meth:`reset`.
    """

    def __init__(
        self,
        robot: Robot,
        friction: JointFriction,
        integrator: Integrator = DEFAULT_INTEGRATOR,
        period: float = 1e-3,
        substeps: int = 10,
        external_torque: np.ndarray | None = None,
        disturbance: np.ndarray | None = None,
        payload: PayloadChange | None = None,
        acceleration_definition: AccelerationDefinition = "period-mean",
    ) -> None:
        if integrator not in INTEGRATORS:
            raise ConfigError(
                f"plant.integrator = {integrator!r}: expected one of {', '.join(INTEGRATORS)}"
            )
        if friction.model == "lugre" and integrator == "rk4":
            raise ConfigError(
                f"plant.integrator = {integrator!r}: the LuGre friction model is integrated "
                'with "sticking" or "semi-implicit-euler" (its bristle state is advanced '
                "exactly per sub-step, which RK4's stages cannot do)"
            )
        if acceleration_definition not in ACCELERATION_DEFINITIONS:
            raise ConfigError(
                f"acceleration definition = {acceleration_definition!r}: expected one of "
                f"{', '.join(ACCELERATION_DEFINITIONS)}"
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
        self.acceleration_definition = acceleration_definition
        self._end_of_period = acceleration_definition == "end-of-period"
        self._lugre = friction.model == "lugre"
        self._sticking = integrator == "sticking"
        # One work array holds the state, the drive torque and every kernel's scratch rows,
        # so that the sticking sub-step's compiled kernel takes four arguments.
        self._work = kern.sticking_work(n, self.h, self.substeps, self._lugre)
        self.q, self.dq = self._work[kern.Q, :n], self._work[kern.V, :n]
        self.lugre_z = self._work[kern.LUGRE_Z, :n]
        self._v0 = self._work[kern.V0, :n]
        self._drive = self._work[kern.DRIVE, :n]
        self.k = 0
        self.iterations = 0
        # ABA runs as Pinocchio's batched ABA over one column, exactly as a batch of plants
        # runs it (fcc_pin.plant.batch): its last bits differ from ``pin.aba``'s.
        self._pool = pin.ModelPool(self.model, 1)
        self._columns = np.zeros((4, n))  # τ, q̈ and the RK4 stage state qs, q̇s
        self._tau, self._qs, self._vs = self._columns[0], self._columns[2], self._columns[3]
        self._qacc, self._vacc = np.zeros(n), np.zeros(n)
        state = (self._work[kern.Q : kern.Q + 1, :n], self._work[kern.V : kern.V + 1, :n])
        tau, acc, stage = self._columns[0:1], self._columns[1:2], (
            self._columns[2:3], self._columns[3:4])  # fmt: skip
        self._aba_state = (state[0].T, state[1].T, tau.T, acc.T)
        self._aba_stage = (stage[0].T, stage[1].T, tau.T, acc.T)
        self._acc = self._columns[1]
        if integrator == "sticking":
            row = kern.LAST_ACC if self._end_of_period else kern.MEAN_ACC
            self.acceleration = self._work[row, :n]
            self._advance = self._advance_sticking
        else:
            self.acceleration = np.zeros(n)
            self._advance = {
                "semi-implicit-euler": (
                    self._advance_lugre if self._lugre else self._advance_semi_implicit_euler
                ),
                "rk4": self._advance_rk4,
            }[integrator]

    def reset(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Set the state (rad, rad/s), clear acceleration and bristles, remove the payload."""
        self._work[: kern.HEADER] = 0.0
        self._work[kern.HEADER, kern.SUBSTEP] = 0.0
        self.acceleration[:] = 0.0
        self.q[:] = q
        self.dq[:] = dq
        self.k = 0
        if self.payload is not None:
            self.model.inertias[self.model.njoints - 1] = self._base_inertia.copy()
            self._pool = pin.ModelPool(self.model, 1)

    def advance(self, u: np.ndarray) -> None:
        """Integrate one control period holding motor torque ``u`` (N·m)."""
        if self.k == self._payload_step:
            payload = self.payload
            added = pin.Inertia(payload.mass, payload.position, np.zeros((3, 3)))
            self.model.inertias[self.model.njoints - 1] = self._base_inertia + added
            self._pool = pin.ModelPool(self.model, 1)  # the pool holds its own model copy
        ext = self._ext if self._table is None else self._table[self.k]
        if self._sticking:
            self._advance(u, ext)
        else:
            self._v0[:] = self.dq
            self._advance(u, ext)
            if self._end_of_period:
                self.acceleration[:] = self.forward_dynamics(u, ext if ext.ndim == 1 else ext[-1])
            else:
                np.subtract(self.dq, self._v0, out=self.acceleration)
                self.acceleration *= 1.0 / self.period
        self.k += 1

    def drive_torque(self, u: np.ndarray, ext: np.ndarray | None = None) -> np.ndarray:
        """τ = u − τ_d − F(q, q̇) (N·m) at the current state: what accelerates the body.

        Args:
            u: Motor torque (N·m).
            ext: The kernels' external-torque term (−τ_d, N·m); the constant one when
                omitted.
        """
        ext = self._ext if ext is None else ext
        tau = np.empty_like(self.q)
        if self._lugre:
            kern.lugre_drive_torque(self.q, self.dq, self.lugre_z, u, ext, self._p, tau)
        else:
            kern.drive_torque(self.q, self.dq, u, ext, self._p, tau)
        return tau

    def forward_dynamics(self, u: np.ndarray, ext: np.ndarray | None = None) -> np.ndarray:
        """q̈ (rad/s²) at the current state under motor torque ``u`` (single-valued friction)."""
        return pin.aba(self.model, self.data, self.q, self.dq, self.drive_torque(u, ext)).copy()

    def _aba(self, args: tuple[np.ndarray, ...]) -> np.ndarray:
        """q̈ (rad/s²) by Pinocchio's batched ABA over the one column ``args``."""
        pin.abaInParallel(1, self._pool, *args)
        return self._acc

    def _advance_semi_implicit_euler(self, u: np.ndarray, ext: np.ndarray) -> None:
        q, v, tau, h, p, state = self.q, self.dq, self._tau, self.h, self._p, self._aba_state
        aba, step = self._aba, kern.semi_implicit_euler_step
        if ext.ndim == 1:
            kern.drive_torque(q, v, u, ext, p, tau)
            for _ in range(self.substeps):
                step(q, v, aba(state), h, u, ext, p, tau)
        else:
            for j in range(self.substeps):
                kern.drive_torque(q, v, u, ext[j], p, tau)
                step(q, v, aba(state), h, u, ext[j], p, tau)

    def _advance_lugre(self, u: np.ndarray, ext: np.ndarray) -> None:
        q, v, tau, h, p, state = self.q, self.dq, self._tau, self.h, self._p, self._aba_state
        z, aba, step = self.lugre_z, self._aba, kern.semi_implicit_euler_lugre_step
        for j in range(self.substeps):
            e = ext if ext.ndim == 1 else ext[j]
            kern.lugre_drive_torque(q, v, z, u, e, p, tau)
            step(q, v, z, aba(state), h, u, e, p, tau)

    def _advance_rk4(self, u: np.ndarray, ext: np.ndarray) -> None:
        q, v, tau, h, p = self.q, self.dq, self._tau, self.h, self._p
        qs, vs, qacc, vacc = self._qs, self._vs, self._qacc, self._vacc
        aba, state, stage, half = self._aba, self._aba_state, self._aba_stage, 0.5 * h
        for j in range(self.substeps):
            e = ext if ext.ndim == 1 else ext[j]
            kern.drive_torque(q, v, u, e, p, tau)
            kern.rk4_first_stage(q, v, aba(state), half, qs, vs, qacc, vacc, u, e, p, tau)
            kern.rk4_next_stage(q, v, aba(stage), half, qs, vs, qacc, vacc, u, e, p, tau)
            kern.rk4_next_stage(q, v, aba(stage), h, qs, vs, qacc, vacc, u, e, p, tau)
            kern.rk4_final(q, v, aba(stage), h, vs, qacc, vacc, u, e, p, tau)

    def _advance_sticking(self, u: np.ndarray, ext: np.ndarray) -> None:
        m, d, q, v, work, p, drive = (
            self.model, self.data, self.q, self.dq, self._work, self._p, self._drive
        )  # fmt: skip
        crba, nle, step = pin.crba, pin.nonLinearEffects, kern.sticking_substep
        iterations = 0
        if ext.ndim == 1:
            np.add(u, ext, out=drive)
            for _ in range(self.substeps):
                iterations = step(work, crba(m, d, q), nle(m, d, q, v), p)
        else:
            for j in range(self.substeps):
                np.add(u, ext[j], out=drive)
                iterations = step(work, crba(m, d, q), nle(m, d, q, v), p)
        self.iterations = iterations

    def energy(self) -> tuple[float, float]:
        """Kinetic and potential energy (J) of the current state (Pinocchio)."""
        kinetic = pin.computeKineticEnergy(self.model, self.data, self.q, self.dq)
        potential = pin.computePotentialEnergy(self.model, self.data, self.q)
        return float(kinetic), float(potential)
