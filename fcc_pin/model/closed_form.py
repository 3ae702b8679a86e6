"""The paper's closed-form model of its 2-DOF arm (Sun, Liang & Wan 2023, eqs. 38–41).

Notation as in the paper: θ = (θ1, θ2) are the joint angles from the horizontal
(rad), θ̇ the joint velocities (rad/s), and

- α = I1 + m1·lc1² + Ie + me·lce² + me·l1²  (kg·m²)
- β = Ie + me·lce²  (kg·m²)
- δ = me·l1·lce·cos δe,  η = me·l1·lce·sin δe  (kg·m²)
- e1 = m1·l1·lc1 − I1 − m1·l1² as printed, or m1·l1·lc1 − I1 − m1·lc1² corrected  (kg·m²)
- e2 = g/l1  (1/s²)

What is correct and what is not (see DESIGN.md §3 and :mod:`fcc_pin.model.check`):

- :func:`mass_matrix` (eq. 38) is correct as printed.
- :func:`coriolis_matrix_printed` (eq. 39) gives the correct product C(θ, θ̇)·θ̇,
  but the matrix is not the Christoffel one, so Ṁ − 2C is not skew-symmetric for
  it. No Christoffel-consistent closed form is offered here: use Pinocchio's
  ``computeCoriolisMatrix`` where the matrix itself matters.
- :func:`gravity_printed` (eq. 40 with the printed e1) is wrong on joint 1 by
  −m1·(l1² − lc1²)·(g/l1)·cos θ1; :func:`gravity_corrected` is right.
- :func:`friction` is eq. 41.

The sign convention of δe is that of :mod:`fcc_pin.model.paper_arm` (link 2's centre of
mass at angle θ1 + θ2 − δe from the horizontal), under which eqs. 38 and 40 hold
as printed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fcc_pin.model.paper_arm import PaperArmParams

__all__ = [
    "PaperCoefficients",
    "coefficients",
    "mass_matrix",
    "mass_matrix_dot",
    "coriolis_matrix_printed",
    "coriolis_vector",
    "gravity_printed",
    "gravity_corrected",
    "gravity_printed_error",
    "friction",
]


@dataclass(frozen=True)
class PaperCoefficients:
    """The lumped coefficients of eqs. 38–40.

    Attributes:
        alpha: α = I1 + m1·lc1² + Ie + me·lce² + me·l1² (kg·m²).
        beta: β = Ie + me·lce² (kg·m²).
        delta: δ = me·l1·lce·cos δe (kg·m²).
        eta: η = me·l1·lce·sin δe (kg·m²).
        e1_printed: e1 as printed, m1·l1·lc1 − I1 − m1·l1² (kg·m²).
        e1_corrected: e1 corrected, m1·l1·lc1 − I1 − m1·lc1² (kg·m²).
        e2: e2 = g/l1 (1/s²).
    """

    alpha: float
    beta: float
    delta: float
    eta: float
    e1_printed: float
    e1_corrected: float
    e2: float


def coefficients(params: PaperArmParams | None = None) -> PaperCoefficients:
    """Compute α, β, δ, η, e1 (printed and corrected) and e2.

    Args:
        params: Arm parameters; Table 1 when omitted.

    Returns:
        The coefficients (SI units, see :class:`PaperCoefficients`).
    """
    p = PaperArmParams() if params is None else params
    return PaperCoefficients(
        alpha=p.I1 + p.m1 * p.lc1**2 + p.Ie + p.me * p.lce**2 + p.me * p.l1**2,
        beta=p.Ie + p.me * p.lce**2,
        delta=p.me * p.l1 * p.lce * float(np.cos(p.delta_e)),
        eta=p.me * p.l1 * p.lce * float(np.sin(p.delta_e)),
        e1_printed=p.m1 * p.l1 * p.lc1 - p.I1 - p.m1 * p.l1**2,
        e1_corrected=p.m1 * p.l1 * p.lc1 - p.I1 - p.m1 * p.lc1**2,
        e2=p.g / p.l1,
    )


def _pair(x: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = np.asarray(x, dtype=float)
    if arr.shape != (2,):
        raise ValueError(f"{name} must have shape (2,), got {arr.shape}")
    return arr


def mass_matrix(params: PaperArmParams, theta: ArrayLike) -> NDArray[np.float64]:
    """Inertia matrix M(θ), eq. 38 (correct as printed).

    Args:
        params: Arm parameters.
        theta: Joint angles θ (rad), shape (2,).

    Returns:
        M(θ) (kg·m²), shape (2, 2), symmetric positive definite.
    """
    c = coefficients(params)
    th = _pair(theta, "theta")
    c2, s2 = np.cos(th[1]), np.sin(th[1])
    m12 = c.beta + c.delta * c2 + c.eta * s2
    return np.array([[c.alpha + 2 * c.delta * c2 + 2 * c.eta * s2, m12], [m12, c.beta]])


def mass_matrix_dot(
    params: PaperArmParams, theta: ArrayLike, theta_dot: ArrayLike
) -> NDArray[np.float64]:
    """Time derivative Ṁ = (∂M/∂θ2)·θ̇2 of eq. 38.

    With h = −δ sin θ2 + η cos θ2, Ṁ = [[2h, h], [h, 0]]·θ̇2.

    Args:
        params: Arm parameters.
        theta: Joint angles θ (rad), shape (2,).
        theta_dot: Joint velocities θ̇ (rad/s), shape (2,).

    Returns:
        Ṁ (kg·m²/s), shape (2, 2).
    """
    c = coefficients(params)
    th = _pair(theta, "theta")
    thd = _pair(theta_dot, "theta_dot")
    h = -c.delta * np.sin(th[1]) + c.eta * np.cos(th[1])
    return np.array([[2 * h, h], [h, 0.0]]) * thd[1]


def coriolis_matrix_printed(
    params: PaperArmParams, theta: ArrayLike, theta_dot: ArrayLike
) -> NDArray[np.float64]:
    """Coriolis/centrifugal matrix C(θ, θ̇) exactly as printed in eq. 39.

    Its product C·θ̇ is correct, but the matrix is not the Christoffel one, so
    Ṁ − 2C is not skew-symmetric (only θ̇ᵀ(Ṁ − 2C)θ̇ = 0 holds).

    Args:
        params: Arm parameters.
        theta: Joint angles θ (rad), shape (2,).
        theta_dot: Joint velocities θ̇ (rad/s), shape (2,).

    Returns:
        C (kg·m²/s), shape (2, 2); C·θ̇ is in N·m.
    """
    c = coefficients(params)
    th = _pair(theta, "theta")
    thd = _pair(theta_dot, "theta_dot")
    h = -c.delta * np.sin(th[1]) + c.eta * np.cos(th[1])
    return np.array([[2 * h * thd[1], h * thd[1]], [-h * thd[0], 0.0]])


def coriolis_vector(
    params: PaperArmParams, theta: ArrayLike, theta_dot: ArrayLike
) -> NDArray[np.float64]:
    """Coriolis/centrifugal torques C(θ, θ̇)·θ̇ from eq. 39 (correct).

    Args:
        params: Arm parameters.
        theta: Joint angles θ (rad), shape (2,).
        theta_dot: Joint velocities θ̇ (rad/s), shape (2,).

    Returns:
        C(θ, θ̇)·θ̇ (N·m), shape (2,).
    """
    return coriolis_matrix_printed(params, theta, theta_dot) @ _pair(theta_dot, "theta_dot")


def _gravity(params: PaperArmParams, theta: ArrayLike, e1: float) -> NDArray[np.float64]:
    c = coefficients(params)
    th = _pair(theta, "theta")
    t12 = th[0] + th[1]
    g2 = c.delta * c.e2 * np.cos(t12) + c.eta * c.e2 * np.sin(t12)
    g1 = g2 + (c.alpha - c.beta + e1) * c.e2 * np.cos(th[0])
    return np.array([g1, g2])


def gravity_printed(params: PaperArmParams, theta: ArrayLike) -> NDArray[np.float64]:
    """Gravity torques G(θ), eq. 40 with the printed e1 = m1·l1·lc1 − I1 − m1·l1² (wrong).

    Args:
        params: Arm parameters.
        theta: Joint angles θ (rad), shape (2,).

    Returns:
        G(θ) (N·m), shape (2,). Joint 1 is off by −m1·(l1² − lc1²)·(g/l1)·cos θ1.
    """
    return _gravity(params, theta, coefficients(params).e1_printed)


def gravity_corrected(params: PaperArmParams, theta: ArrayLike) -> NDArray[np.float64]:
    """Gravity torques G(θ), eq. 40 with the corrected e1 = m1·l1·lc1 − I1 − m1·lc1².

    The cos θ1 coefficient is then (m1·lc1 + me·l1)·g, as the potential energy requires.

    Args:
        params: Arm parameters.
        theta: Joint angles θ (rad), shape (2,).

    Returns:
        G(θ) (N·m), shape (2,).
    """
    return _gravity(params, theta, coefficients(params).e1_corrected)


def gravity_printed_error(params: PaperArmParams, theta: ArrayLike) -> NDArray[np.float64]:
    """Return the error of the printed eq. 40, G_printed − G_true.

    G_printed − G_true = [−m1·(l1² − lc1²)·(g/l1)·cos θ1, 0]: the printed cos θ1
    coefficient is too small by m1·(l1² − lc1²)·g/l1.

    Args:
        params: Arm parameters.
        theta: Joint angles θ (rad), shape (2,).

    Returns:
        The error (N·m), shape (2,).
    """
    th = _pair(theta, "theta")
    p = params
    return np.array([-p.m1 * (p.l1**2 - p.lc1**2) * p.g / p.l1 * np.cos(th[0]), 0.0])


def friction(
    theta_dot: ArrayLike, viscous: ArrayLike = 0.0, coulomb: ArrayLike = 0.0
) -> NDArray[np.float64]:
    """Joint friction torques, eq. 41: F_i = Fv_i·θ̇_i + Fc_i·sgn(θ̇_i), with sgn(0) = 0.

    Args:
        theta_dot: Joint velocities θ̇ (rad/s), any shape.
        viscous: Viscous coefficients Fv (N·m·s/rad), scalar or broadcastable to θ̇.
        coulomb: Coulomb levels Fc (N·m), scalar or broadcastable to θ̇.

    Returns:
        F (N·m), with the broadcast shape of the inputs.
    """
    thd = np.asarray(theta_dot, dtype=float)
    return np.asarray(viscous, dtype=float) * thd + np.asarray(coulomb, dtype=float) * np.sign(thd)
