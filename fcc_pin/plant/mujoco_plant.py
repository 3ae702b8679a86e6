"""MuJoCo as a second plant: the same URDF, stepped at our sub-step under our torque hold.

The arm is loaded with ``mujoco.MjModel.from_xml_path`` from the URDF the Pinocchio
model came from, so both engines share the masses, inertias and axes (M(q), g(q) and
C(q, q̇)q̇ agree to round-off; ``tests/plant/test_mujoco_plant.py`` checks it). Our friction
config maps onto MuJoCo's joint parameters:

- viscous friction Fv → ``dof_damping`` (exact: MuJoCo's Euler step integrates it
  implicitly);
- Coulomb friction Fc → ``dof_frictionloss``, a *soft* constraint: while
  |q̇| < v_sat its force is −d·(a₀ + b·q̇)/A (A = (M⁻¹)_ii, a₀ the unconstrained
  acceleration, b = 2/(d_max·τ_ref), d the solver's impedance); beyond v_sat it is
  exactly ∓Fc. Our ``sticking`` integrator solves the set-valued law exactly instead.
  the README's "MuJoCo as a second plant" derives what this costs in RMS.

Joint limits, contacts and MuJoCo's own actuators are off: the torque enters as
``qfrc_applied``, like the motor torque of our plant. What MuJoCo does not model here
(Stribeck, LuGre, cogging, the sigmoid law, disturbances, payload changes, locked or
continuous joints) is refused with a :class:`~fcc_pin.errors.ConfigError`.
"""

from __future__ import annotations

import numpy as np

from fcc_pin.errors import ConfigError
from fcc_pin.model.robot import Robot
from fcc_pin.plant.friction import COG_A, FC, FS, PHI1, JointFriction

INTEGRATORS = {"sticking": "EULER", "semi-implicit-euler": "EULER", "rk4": "RK4"}
"""MuJoCo's integrator for each ``plant.integrator``: friction is MuJoCo's constraint
in every case, so the default ``sticking`` means MuJoCo's semi-implicit Euler."""


def _import_mujoco():  # noqa: ANN202
    try:
        import mujoco
    except ImportError as error:  # pragma: no cover - depends on the install
        raise ConfigError(
            'plant.engine = "mujoco": the mujoco package is not installed; expected '
            "pip install 'fcc-pin[mujoco]'"
        ) from error
    return mujoco


def _refuse(key: str, value: object, why: str) -> None:
    raise ConfigError(f'{key} = {value!r}: plant.engine = "mujoco" {why}')


class MujocoPlant:
    """The arm simulated by MuJoCo, advanced one control period at a time.

    It has the interface :func:`fcc_pin.simulate` uses of
    :class:`~fcc_pin.plant.plant.Plant`: ``q``, ``dq`` and ``acceleration`` (arrays
    updated in place), :meth:`reset` and :meth:`advance`.

    Args:
        urdf: Path of the URDF (the robot's ``source``).
        joint_names: Controlled joints, in our velocity order.
        friction: Viscous and Coulomb levels per joint.
        period: Control period L (s).
        substeps: Sub-steps per period (MuJoCo's ``opt.timestep`` = L/substeps).
        external_torque: Constant external torque τ_d (N·m), sign as in eq. 1.
        integrator: MuJoCo integrator name (``"EULER"``, ``"RK4"``, ``"IMPLICITFAST"``).
        end_of_period: Report MuJoCo's q̈ of the last sub-step instead of the period mean.

    Raises:
        ConfigError: When MuJoCo's joints do not match ``joint_names``.
    """

    engine = "mujoco"

    def __init__(
        self, urdf: str, joint_names: tuple[str, ...], friction: JointFriction, period: float,
        substeps: int, external_torque: np.ndarray, integrator: str = "EULER",
        end_of_period: bool = False,
    ) -> None:  # fmt: skip
        mujoco = _import_mujoco()
        self._mujoco = mujoco
        try:
            self.model = mujoco.MjModel.from_xml_path(str(urdf))
        except ValueError as error:
            raise ConfigError(
                f"robot {urdf!r}: MuJoCo cannot load this URDF ({error}); "
                'expected a URDF whose meshes MuJoCo reads, or plant.engine = "pinocchio"'
            ) from None
        m = self.model
        names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt))
        if names != tuple(joint_names) or m.nq != m.nv or m.nv != len(joint_names):
            raise ConfigError(
                f'plant.engine = "mujoco": MuJoCo reads joints {list(names)} from {urdf!r}; '
                f"expected exactly the controlled joints {list(joint_names)}, in that order"
            )
        self.period, self.substeps = float(period), int(substeps)
        self.h = self.period / self.substeps
        m.opt.timestep = self.h
        m.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator}")
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        m.jnt_limited[:] = 0  # our plant has no joint-limit constraint either
        m.dof_damping[:] = friction.fv
        m.dof_frictionloss[:] = friction.fc
        m.dof_armature[:] = 0.0
        self.friction = friction
        self.integrator = f"mujoco-{integrator.lower()}"
        self.data = mujoco.MjData(m)
        self.q, self.dq = self.data.qpos, self.data.qvel
        self.acceleration = np.zeros(m.nv)
        self._v0 = np.zeros(m.nv)
        self._drive = np.zeros(m.nv)
        self._ext = np.ascontiguousarray(external_torque, dtype=float)
        self._end_of_period = end_of_period
        self.k = 0

    @classmethod
    def from_config(cls, config: object, robot: Robot, friction: JointFriction) -> MujocoPlant:
        """Build the MuJoCo plant of a run, refusing what it does not model.

        Args:
            config: The :class:`~fcc_pin.config.RunConfig`.
            robot: The loaded robot (its ``source`` must be a URDF file).
            friction: The run's friction levels.

        Raises:
            ConfigError: For a friction model, disturbance, payload or robot MuJoCo does
                not simulate here, or a missing ``mujoco`` package.
        """
        from fcc_pin.vectors import per_joint

        plant = config.plant  # type: ignore[attr-defined]
        if plant.friction.model != "static":
            _refuse("plant.friction.model", plant.friction.model, "models viscous + Coulomb only")
        if np.any(friction.params[:, FS] != friction.params[:, FC]):
            _refuse("plant.friction.fs", plant.friction.fs, "has no Stribeck term: expected = fc")
        if np.any(friction.params[:, COG_A] != 0.0):
            _refuse("plant.friction.cogging_amplitude", plant.friction.cogging_amplitude,
                    "has no cogging: expected 0")  # fmt: skip
        if np.any(friction.params[:, PHI1] != 0.0):
            _refuse("plant.friction.phi1", friction.params[:, PHI1].tolist(),
                    "has no sigmoid friction (a force of each sub-step's velocity needs a "
                    "per-step callback): expected 0")  # fmt: skip
        if plant.disturbance.kind != "none":
            _refuse("plant.disturbance.kind", plant.disturbance.kind, 'expected "none"')
        if plant.payload.mass != 0.0:
            _refuse("plant.payload.mass", plant.payload.mass, "expected 0 (no payload change)")
        if not str(robot.source).endswith(".urdf") or any(getattr(robot, "continuous", ())):
            _refuse("robot", robot.source, "loads a URDF file of revolute/prismatic joints")
        sim = config.sim  # type: ignore[attr-defined]
        return cls(
            robot.source, robot.joint_names, friction, sim.period, sim.substeps,
            per_joint(plant.external_torque, robot.n_joints, "plant.external_torque"),
            INTEGRATORS[plant.integrator],
            config.sensing.acceleration == "end-of-period",  # type: ignore[attr-defined]
        )  # fmt: skip

    def reset(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Set the state (rad, rad/s) and clear the acceleration."""
        mujoco = self._mujoco
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = q
        self.data.qvel[:] = dq
        mujoco.mj_forward(self.model, self.data)
        self.acceleration[:] = 0.0
        self.k = 0

    def advance(self, u: np.ndarray) -> None:
        """Integrate one control period holding motor torque ``u`` (N·m)."""
        np.subtract(u, self._ext, out=self._drive)
        self.data.qfrc_applied[:] = self._drive
        self._v0[:] = self.dq
        self._mujoco.mj_step(self.model, self.data, nstep=self.substeps)
        if self._end_of_period:
            self.acceleration[:] = self.data.qacc
        else:
            np.subtract(self.dq, self._v0, out=self.acceleration)
            self.acceleration *= 1.0 / self.period
        self.k += 1

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """MuJoCo's joint-space inertia M(q) (kg·m²) at ``q`` (the state is restored)."""
        saved = self.data.qpos.copy(), self.data.qvel.copy()
        self.data.qpos[:] = q
        self._mujoco.mj_forward(self.model, self.data)
        out = np.zeros((self.model.nv, self.model.nv))
        self._mujoco.mj_fullM(self.model, self.data, out)
        self.data.qpos[:], self.data.qvel[:] = saved
        self._mujoco.mj_forward(self.model, self.data)
        return out

    def bias(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """MuJoCo's C(q, q̇)q̇ + g(q) (N·m) at (q, q̇) (the state is restored)."""
        saved = self.data.qpos.copy(), self.data.qvel.copy()
        self.data.qpos[:], self.data.qvel[:] = q, dq
        self._mujoco.mj_forward(self.model, self.data)
        out = self.data.qfrc_bias.copy()
        self.data.qpos[:], self.data.qvel[:] = saved
        self._mujoco.mj_forward(self.model, self.data)
        return out

    def friction_band(self) -> dict[str, np.ndarray]:
        """Where MuJoCo's soft friction loss differs from exact Coulomb friction.

        Returns:
            ``impedance`` d (the solver's d at zero violation), ``b`` (1/s) of the
            reference acceleration −b·q̇ and ``v_sat`` (rad/s) at the current state:
            below it the friction force is linear in q̇, above it exactly ∓Fc.
        """
        m = self.model
        timeconst = m.dof_solref[:, 0]
        d0, dmax = m.dof_solimp[:, 0], m.dof_solimp[:, 1]
        b = 2.0 / (dmax * np.maximum(timeconst, 2.0 * self.h))
        m_inv = np.linalg.inv(self.mass_matrix(self.q.copy()))
        v_sat = self.friction.fc * np.diag(m_inv) / (d0 * b)
        return {"impedance": d0.copy(), "b": b, "v_sat": v_sat}
