"""The linearised sampled-data TDE loop: closed-loop matrix and spectral radius.

At a frozen posture θ the arm is M(θ)·q̈ = u + w, with w = −(C q̇ + G + F) the slowly
varying term that TDE cancels; it enters the loop as an exogenous input and drops out
of the homogeneous (stability) problem. Under the zero-order hold over one period L the
plant is exact:

    q_{k+1} = q_k + L·q̇_k + (L²/2)·M⁻¹u_k,    q̇_{k+1} = q̇_k + L·M⁻¹u_k.

The controller is modelled as implemented (:mod:`fcc_pin.controllers.tdc`,
:mod:`fcc_pin.loop.sensing`): with the reference set to zero (it is an input too),

    u_k = u_{k−1} − M̄·a_k + M̄·(−K_D·q̇ᵐ_{k−d} − K_P·qᵐ_{k−d}),

where qᵐ_j = q_j, q̇ᵐ_j is the sampled velocity q̇_j (``sensor``) or (q_j − q_{j−1})/L
(``backward-difference``), and a_k the TDE acceleration of sample k − d: the period mean
(q̇_j − q̇_{j−1})/L (``ideal``; for this plant ``end-of-period`` is the same M⁻¹u_{j−1}),
or (q_j − 2q_{j−1} + q_{j−2})/L² (``finite-difference``), optionally through the
first-order filter a ← a + α·(aᵐ − a). The applied torque u_{k−1} is *not* delayed (the
controller knows what it sent), so with d > 0 TDE subtracts M̄·M⁻¹u_{k−1−d} from u_{k−1}.
Quantisation, noise and saturation are not modelled (they are not linear).

The state at sample k is the history needed by these formulas,
z_k = (q_k … q_{k−d−2}, q̇_k … q̇_{k−d−1}, u_{k−1}, a_{k−1}), of n·(2d + 7) entries, and
z_{k+1} = A(M)·z_k. The loop is asymptotically stable at θ iff ρ(A(M(θ))) < 1.
As L → 0 the fast TDE mode tends to eig(I − M̄M⁻¹): eq. 12's condition 0 < λ(M⁻¹M̄) < 2
(for d = 0); the slow modes tend to the images e^{−k1·L}, e^{−k2·L} of the desired
error dynamics (s + k1)(s + k2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from fcc_pin.errors import ConfigError
from fcc_pin.vectors import per_joint

__all__ = ["LoopModel", "closed_loop_matrices", "loop_model", "spectral_radius", "state_size"]


@dataclass(frozen=True)
class LoopModel:
    """The controller and sensor of the linearised loop (everything but M).

    Attributes:
        mbar: Diagonal of M̄ (kg·m²), shape ``(n,)``.
        kd: K_D = k1 + k2 (1/s), shape ``(n,)``.
        kp: K_P = k1·k2 (1/s²), shape ``(n,)``.
        period: Control period L (s).
        delay: Measurement delay d (samples).
        acceleration: ``"ideal"``, ``"end-of-period"`` or ``"finite-difference"``.
        velocity: ``"sensor"`` or ``"backward-difference"``.
        alpha: Coefficient α of the acceleration filter (1: no filter).
    """

    mbar: np.ndarray
    kd: np.ndarray
    kp: np.ndarray
    period: float
    delay: int = 0
    acceleration: str = "ideal"
    velocity: str = "sensor"
    alpha: float = 1.0

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.mbar.shape[0])

    def with_(self, **changes: object) -> LoopModel:
        """A copy with some fields changed (``period``, ``delay``, ``mbar`` …)."""
        return replace(self, **changes)  # type: ignore[arg-type]


def loop_model(config: object, n_joints: int) -> LoopModel:
    """The :class:`LoopModel` of a *resolved* run config (numeric ``controller.mbar``).

    Args:
        config: A :class:`~fcc_pin.config.RunConfig` whose M̄ is resolved
            (:func:`fcc_pin.loop.simulation.resolve`).
        n_joints: Number of joints of the robot.

    Raises:
        ConfigError: When the controller has no TDE gains or M̄ is still ``"auto"``.
    """
    ctrl = config.controller  # type: ignore[attr-defined]
    if not all(hasattr(ctrl, key) for key in ("mbar", "k1", "k2")):
        raise ConfigError(
            f"controller.name = {ctrl.name!r}: the linear loop model needs a TDE controller "
            "with mbar, k1 and k2 (tdc or fcc)"
        )
    if isinstance(ctrl.mbar, str):
        raise ConfigError('controller.mbar = "auto": resolve the config for its robot first')
    k1 = per_joint(ctrl.k1, n_joints, "controller.k1")
    k2 = per_joint(ctrl.k2, n_joints, "controller.k2")
    sensing, period = config.sensing, float(config.sim.period)  # type: ignore[attr-defined]
    cutoff = float(sensing.acceleration_filter)
    alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff * period) if cutoff else 1.0
    return LoopModel(
        mbar=per_joint(ctrl.mbar, n_joints, "controller.mbar"),
        kd=k1 + k2,
        kp=k1 * k2,
        period=period,
        delay=int(sensing.delay),
        acceleration=str(sensing.acceleration),
        velocity=str(sensing.velocity),
        alpha=alpha,
    )


def state_size(model: LoopModel) -> int:
    """Length n·(2d + 7) of the loop's state vector z_k."""
    return model.n * (2 * model.delay + 7)


def _layout(model: LoopModel) -> tuple[int, int, int, int]:
    """Block offsets (in blocks of n) of q-history, q̇-history, u_{k−1}, a_{k−1}; lags."""
    d = model.delay
    n_q = d + 3  # q_k … q_{k−d−2}
    n_v = d + 2  # q̇_k … q̇_{k−d−1}
    return 0, n_q, n_q + n_v, n_q + n_v + 1


def _control_rows(model: LoopModel) -> tuple[np.ndarray, np.ndarray]:
    """Rows G, Gf with u_k = G·z_k and a_k (the filtered TDE acceleration) = Gf·z_k."""
    n, d, L = model.n, model.delay, float(model.period)
    q0, v0, u0, a0 = _layout(model)
    size = state_size(model)
    eye = np.eye(n)

    def block(row: np.ndarray, index: int, value: np.ndarray) -> None:
        row[:, index * n : (index + 1) * n] += value

    meas_q = np.zeros((n, size))  # qᵐ_{k−d}
    block(meas_q, q0 + d, eye)
    meas_v = np.zeros((n, size))  # q̇ᵐ_{k−d}
    if model.velocity == "backward-difference":
        block(meas_v, q0 + d, eye / L)
        block(meas_v, q0 + d + 1, -eye / L)
    elif model.velocity == "sensor":
        block(meas_v, v0 + d, eye)
    else:
        raise ConfigError(f"sensing.velocity = {model.velocity!r}: not modelled")
    raw = np.zeros((n, size))  # aᵐ_{k−d}
    if model.acceleration == "finite-difference":
        block(raw, q0 + d, eye / L**2)
        block(raw, q0 + d + 1, -2.0 * eye / L**2)
        block(raw, q0 + d + 2, eye / L**2)
    elif model.acceleration in ("ideal", "end-of-period"):
        block(raw, v0 + d, eye / L)
        block(raw, v0 + d + 1, -eye / L)
    else:
        raise ConfigError(f"sensing.acceleration = {model.acceleration!r}: not modelled")
    acc = model.alpha * raw
    block(acc, a0, (1.0 - model.alpha) * eye)
    mbar = np.diag(model.mbar)
    control = -mbar @ acc - mbar @ (model.kd[:, None] * meas_v + model.kp[:, None] * meas_q)
    block(control, u0, eye)
    return control, acc


def closed_loop_matrices(mass: np.ndarray, model: LoopModel) -> np.ndarray:
    """A(M) with z_{k+1} = A·z_k for each frozen mass matrix.

    Args:
        mass: Mass matrices M(θ) (kg·m²), shape ``(P, n, n)`` or ``(n, n)``.
        model: The controller and sensor.

    Returns:
        The closed-loop matrices, shape ``(P, N, N)`` with N = :func:`state_size`.
    """
    mass = np.asarray(mass, dtype=float)
    if mass.ndim == 2:
        mass = mass[None]
    n, d, L = model.n, model.delay, float(model.period)
    if mass.shape[1:] != (n, n):
        raise ConfigError(f"mass matrices of shape {mass.shape[1:]}: expected ({n}, {n})")
    q0, v0, u0, a0 = _layout(model)
    size = state_size(model)
    control, acc = _control_rows(model)
    free = np.zeros((size, size))  # everything but the torque's effect on the plant
    eye = np.eye(n)

    def sl(index: int) -> slice:
        return slice(index * n, (index + 1) * n)

    free[sl(q0), sl(q0)] = eye  # q_{k+1} = q_k + L q̇_k + …
    free[sl(q0), sl(v0)] = L * eye
    free[sl(v0), sl(v0)] = eye  # q̇_{k+1} = q̇_k + …
    for j in range(1, d + 3):  # shift the histories
        free[sl(q0 + j), sl(q0 + j - 1)] = eye
    for j in range(1, d + 2):
        free[sl(v0 + j), sl(v0 + j - 1)] = eye
    free[sl(u0)] = control  # the new u_{k−1} is u_k
    free[sl(a0)] = acc  # the new a_{k−1} is a_k
    inv = np.linalg.inv(mass)  # (P, n, n)
    out = np.broadcast_to(free, (mass.shape[0], size, size)).copy()
    out[:, sl(q0)] += (0.5 * L**2) * inv @ control
    out[:, sl(v0)] += L * inv @ control
    return out


def spectral_radius(mass: np.ndarray, model: LoopModel) -> np.ndarray:
    """ρ(A(M(θ))) per frozen mass matrix; the loop is stable at θ iff ρ < 1.

    Args:
        mass: Mass matrices (kg·m²), shape ``(P, n, n)`` or ``(n, n)``.
        model: The controller and sensor.

    Returns:
        Spectral radii, shape ``(P,)``.
    """
    if not np.all(np.asarray(model.mbar) > 0) or model.period <= 0:
        raise ConfigError("the linear loop model needs M̄ > 0 and L > 0")
    return np.abs(np.linalg.eigvals(closed_loop_matrices(mass, model))).max(axis=-1)
