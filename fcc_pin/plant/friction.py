"""Joint friction: eq. 41 and what lies beyond it.

The paper's law (eq. 41) is F_i = Fv_i·q̇_i + Fc_i·sgn(q̇_i), with sgn(0) = 0. Two
extensions a real drive needs are available per joint:

- **Stribeck / static friction** (``model = "static"`` with fs > fc): the Coulomb level
  becomes g(q̇) = Fc + (Fs − Fc)·exp(−(q̇/vs)²), so breaking away costs Fs and sliding
  costs less (stick–slip; integrate it with the ``sticking`` integrator, which treats
  |F| ≤ Fs at rest as set-valued).
- **LuGre** (``model = "lugre"``): a bristle state z with ż = q̇ − σ0·|q̇|·z/g(q̇) and
  F = σ0·z + σ1·ż + Fv·q̇ (Canudas de Wit et al., 1995). z is advanced exactly for
  the velocity held over a sub-step (an exponential step, stable for any h).
- **Cogging** (any model): a position-dependent torque A·sin(N·q + φ) with N cycles per
  revolution, added to the friction torque (it is conservative, not dissipative).
- **Sigmoid** (any model, off while φ1 = 0): Gaz et al.'s (RA-L 2019) identified law of
  the Franka Panda, τ = φ1/(1 + e^(−φ2(q̇ + φ3))) − φ1/(1 + e^(−φ2·φ3)): smooth, zero at
  q̇ = 0, asymmetric through φ3, saturating near ±φ1. Single-valued, so every integrator
  (``sticking`` too) takes it explicitly in the drive torque, like cogging.
  ``plant.friction.preset`` sets tables of it (:mod:`fcc_pin.plant.friction_presets`).

All parameters live in one contiguous matrix (one row per joint, columns ``FV`` …)
read by the compiled kernels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from fcc_pin.errors import ConfigError
from fcc_pin.vectors import per_joint

FV, FC, FS, VS, COG_A, COG_N, COG_PHI, SIGMA0, SIGMA1, PHI1, PHI2, PHI3 = range(12)
N_PARAMS = 12
FRICTION_MODELS = ("static", "lugre")


@dataclass(frozen=True)
class JointFriction:
    """Friction parameters of every joint.

    Attributes:
        params: Matrix ``(n, N_PARAMS)``: Fv (N·m·s/rad), Fc (N·m), Fs (N·m), vs (rad/s),
            cogging amplitude (N·m), cycles per revolution, phase (rad), σ0 (N·m/rad),
            σ1 (N·m·s/rad), sigmoid φ1 (N·m), φ2 (s/rad), φ3 (rad/s).
        model: ``"static"`` or ``"lugre"``.
    """

    params: np.ndarray
    model: str = "static"

    @classmethod
    def from_config(
        cls,
        config: object,
        n_joints: int,
        effort_limit: np.ndarray | None = None,
        velocity_limit: np.ndarray | None = None,
        robot_name: str = "",
    ) -> JointFriction:
        """Build from a :class:`~fcc_pin.config.FrictionConfig` for ``n_joints`` joints.

        Args:
            config: The friction config (its ``preset`` applied first).
            n_joints: Number of joints.
            effort_limit: Effort limits (N·m), needed when ``config.scale == "effort"``.
            velocity_limit: Velocity limits (rad/s), same.
            robot_name: The robot, for the message refusing a preset of another arm.

        Raises:
            ConfigError: When a static level is below the Coulomb level, effort scaling
                is asked for on joints without finite limits, or a preset is unknown or
                made for another number of joints.
        """
        from fcc_pin.plant.friction_presets import apply_preset

        config = apply_preset(config, n_joints, robot_name)
        scale = {key: np.ones(n_joints) for key in ("fc", "fs", "cogging_amplitude", "fv")}
        if getattr(config, "scale", "absolute") == "effort":
            effort = np.full(n_joints, np.inf) if effort_limit is None else effort_limit
            speed = np.full(n_joints, np.inf) if velocity_limit is None else velocity_limit
            if not (np.all(np.isfinite(effort)) and np.all(np.isfinite(speed))):
                raise ConfigError(
                    'plant.friction.scale = "effort": expected finite effort and velocity '
                    f"limits on every joint (effort {effort.tolist()}, velocity "
                    f"{speed.tolist()}); give absolute values instead"
                )
            for key in ("fc", "fs", "cogging_amplitude"):
                scale[key] = np.asarray(effort, dtype=float)
            scale["fv"] = np.asarray(effort, dtype=float) / np.asarray(speed, dtype=float)

        def get(key: str) -> np.ndarray:
            values = per_joint(getattr(config, key), n_joints, f"plant.friction.{key}")
            return values * scale[key] if key in scale else values

        fc = get("fc")
        fs = fc.copy() if config.fs is None else get("fs")  # type: ignore[attr-defined]
        if np.any(fs < fc):
            j = int(np.argmax(fs < fc))
            raise ConfigError(
                f"plant.friction.fs = {fs[j]:g} on joint {j + 1}: expected a static level "
                f">= the Coulomb level plant.friction.fc = {fc[j]:g} N·m"
            )
        columns = [
            get("fv"), fc, fs, get("vs"), get("cogging_amplitude"), get("cogging_cycles"),
            get("cogging_phase"), get("sigma0"), get("sigma1"), get("phi1"), get("phi2"),
            get("phi3"),
        ]  # fmt: skip
        params = np.ascontiguousarray(np.stack(columns, axis=1))
        return cls(params=params, model=config.model)  # type: ignore[attr-defined]

    @classmethod
    def viscous_coulomb(cls, fv: np.ndarray, fc: np.ndarray) -> JointFriction:
        """Eq. 41 with the given coefficients (N·m·s/rad, N·m)."""
        fv, fc = np.asarray(fv, dtype=float), np.asarray(fc, dtype=float)
        params = np.zeros((fv.shape[0], N_PARAMS))
        params[:, FV], params[:, FC], params[:, FS], params[:, VS] = fv, fc, fc, 1.0
        params[:, PHI2] = 1.0
        return cls(params=params)

    @classmethod
    def none(cls, n_joints: int) -> JointFriction:
        """No friction on ``n_joints`` joints."""
        return cls.viscous_coulomb(np.zeros(n_joints), np.zeros(n_joints))

    @property
    def fv(self) -> np.ndarray:
        """Viscous coefficients (N·m·s/rad)."""
        return self.params[:, FV]

    @property
    def fc(self) -> np.ndarray:
        """Coulomb levels (N·m)."""
        return self.params[:, FC]

    def torque(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Single-valued friction torque (N·m) of the ``static`` model at (q, q̇)."""
        out = np.empty(self.params.shape[0])
        for i in range(out.shape[0]):
            out[i] = friction_torque(float(q[i]), float(dq[i]), self.params, i)
        return out


@numba.njit(cache=True)
def coulomb_level(dq: float, p: np.ndarray, i: int) -> float:
    """g(q̇) = Fc + (Fs − Fc)·exp(−(q̇/vs)²) (N·m); Fc when there is no Stribeck effect."""
    level = p[i, FC]
    extra = p[i, FS] - p[i, FC]
    if extra > 0.0:
        r = dq / p[i, VS]
        level += extra * math.exp(-r * r)
    return level


@numba.njit(cache=True)
def cogging_torque(q: float, p: np.ndarray, i: int) -> float:
    """A·sin(N·q + φ) (N·m), the position-dependent part."""
    if p[i, COG_A] == 0.0:
        return 0.0
    return p[i, COG_A] * math.sin(p[i, COG_N] * q + p[i, COG_PHI])


@numba.njit(cache=True)
def sigmoid_torque(dq: float, p: np.ndarray, i: int) -> float:
    """φ1/(1 + e^(−φ2(q̇ + φ3))) − φ1/(1 + e^(−φ2·φ3)) (N·m): Gaz et al.'s law."""
    phi1, phi2, phi3 = p[i, PHI1], p[i, PHI2], p[i, PHI3]
    return phi1 / (1.0 + math.exp(-phi2 * (dq + phi3))) - phi1 / (1.0 + math.exp(-phi2 * phi3))


@numba.njit(cache=True)
def friction_torque(q: float, dq: float, p: np.ndarray, i: int) -> float:
    """Single-valued friction of joint ``i`` (N·m): Fv·q̇ + g(q̇)·sgn(q̇) + cogging + sigmoid."""
    f = p[i, FV] * dq + cogging_torque(q, p, i)
    if dq > 0.0:
        f += coulomb_level(dq, p, i)
    elif dq < 0.0:
        f -= coulomb_level(dq, p, i)
    if p[i, PHI1] != 0.0:
        f += sigmoid_torque(dq, p, i)
    return f


@numba.njit(cache=True)
def lugre_torque(q: float, dq: float, z: float, p: np.ndarray, i: int) -> float:
    """LuGre friction F = σ0·z + σ1·ż + Fv·q̇ (+ cogging) at bristle state ``z`` (N·m)."""
    g = coulomb_level(dq, p, i)
    zdot = dq - p[i, SIGMA0] * abs(dq) * z / g if g > 0.0 else 0.0
    f = p[i, SIGMA0] * z + p[i, SIGMA1] * zdot + p[i, FV] * dq + cogging_torque(q, p, i)
    if p[i, PHI1] != 0.0:
        f += sigmoid_torque(dq, p, i)
    return f


@numba.njit(cache=True)
def lugre_advance(dq: float, z: float, h: float, p: np.ndarray, i: int) -> float:
    """Exact step of ż = q̇ − a·z, a = σ0|q̇|/g(q̇), over h with q̇ held (returns new z)."""
    g = coulomb_level(dq, p, i)
    if g <= 0.0:
        return 0.0
    a = p[i, SIGMA0] * abs(dq) / g
    if a * h < 1e-12:
        return z + h * dq
    z_ss = dq / a
    return z_ss + (z - z_ss) * math.exp(-a * h)
