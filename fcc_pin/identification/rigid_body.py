"""Rigid-body parameters from a log: base parameters and a physically consistent estimate.

RNEA is linear in the ten inertial parameters of every link (Pinocchio's order: m, m·c,
then the tensor about the joint frame's origin Ixx, Ixy, Iyy, Ixz, Iyz, Izz):
τ = Y(q, q̇, q̈)·π with Y from ``pinocchio.computeJointTorqueRegressor``. Only some
combinations of π move the joints — the *base parameters*: a QR decomposition with
column pivoting of the stacked regressor gives their number r (rank at relative
tolerance :data:`RANK_TOLERANCE`) and the map π_b = π_I + K·π_D (I the r independent
columns, D the others, K = R11⁻¹R12).

The estimate is *physically consistent by construction*: each link's 4×4 pseudo-inertia
J = [[½tr(I)·1 − I, m·c], [(m·c)ᵀ, m]] is written J = UᵀU with U upper triangular and
its diagonal as exponentials (the log-Cholesky parametrization of Rucker & Wensing,
RA-L 2022), so J ≻ 0 — positive mass, positive-definite tensor and the triangle
inequalities — for any parameter value. The fit minimises ‖Y·π(θ) − (τ − τ_f)‖² plus a
small pull λ‖θ − θ₀‖² (λ = :data:`PRIOR_WEIGHT` per sample) towards the configured
model's θ₀, which fixes the directions the log cannot see, by SciPy's ``least_squares``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from scipy.linalg import qr
from scipy.optimize import least_squares

RANK_TOLERANCE = 1e-8
"""|R_ii| / |R_00| below this counts as a dependent column."""
PRIOR_WEIGHT = 1e-3
"""Weight of the pull towards the configured model's parameters (relative to one sample)."""
_UPPER = np.triu_indices(4)
_DIAGONAL = [k for k, (i, j) in enumerate(zip(*_UPPER, strict=True)) if i == j]


def regressor(robot: Any, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
    """Y stacked over the samples: shape (N·n, 10·n), rows sample-major (N·m per π unit)."""
    model = robot.model
    data = model.createData()
    rows = [np.array(pin.computeJointTorqueRegressor(model, data, a, b, c))
            for a, b, c in zip(q, dq, ddq, strict=True)]  # fmt: skip
    return np.vstack(rows)


def model_parameters(robot: Any) -> np.ndarray:
    """The configured model's π (10·n)."""
    model = robot.model
    return np.concatenate([model.inertias[j].toDynamicParameters()
                           for j in range(1, model.njoints)])


def _pseudo_inertia(pi: np.ndarray) -> np.ndarray:
    m, h = pi[0], pi[1:4]
    ixx, ixy, iyy, ixz, iyz, izz = pi[4:]
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    J = np.empty((4, 4))
    J[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = h
    J[3, 3] = m
    return J


def _from_theta(theta: np.ndarray) -> np.ndarray:
    """π of one link from its 10 log-Cholesky parameters."""
    U = np.zeros((4, 4))
    U[_UPPER] = theta
    U[np.diag_indices(4)] = np.exp(np.diag(U))
    J = U.T @ U
    sigma = J[:3, :3]
    inertia = np.trace(sigma) * np.eye(3) - sigma
    return np.array([J[3, 3], *J[:3, 3], inertia[0, 0], inertia[0, 1], inertia[1, 1],
                     inertia[0, 2], inertia[1, 2], inertia[2, 2]])  # fmt: skip


def _to_theta(pi: np.ndarray) -> np.ndarray:
    U = np.linalg.cholesky(_pseudo_inertia(pi)).T  # J = UᵀU, U upper triangular
    theta = U[_UPPER].copy()
    theta[_DIAGONAL] = np.log(theta[_DIAGONAL])
    return theta


def is_consistent(pi: np.ndarray) -> bool:
    """Every link's pseudo-inertia positive definite (mass > 0, tensor PD, triangle)."""
    return all(np.linalg.eigvalsh(_pseudo_inertia(p))[0] > 0 for p in pi.reshape(-1, 10))


@dataclass(frozen=True)
class BaseParameters:
    """The identifiable combinations of π.

    Attributes:
        independent: Indices of the r independent columns of Y.
        dependent: Indices of the others.
        K: (r, 10n − r) map of the dependent parameters into the base ones.
    """

    independent: np.ndarray
    dependent: np.ndarray
    K: np.ndarray

    @property
    def rank(self) -> int:
        """Number of base parameters."""
        return int(self.independent.shape[0])

    def of(self, pi: np.ndarray) -> np.ndarray:
        """Base parameters π_b = π_I + K·π_D of a full parameter vector."""
        return pi[self.independent] + self.K @ pi[self.dependent]


def base_parameters(Y: np.ndarray) -> BaseParameters:
    """The base parameters of the stacked regressor ``Y`` (QR with column pivoting)."""
    _, R, perm = qr(Y, mode="economic", pivoting=True)
    diagonal = np.abs(np.diag(R))
    r = int(np.sum(diagonal > RANK_TOLERANCE * diagonal[0]))
    K = np.linalg.solve(R[:r, :r], R[:r, r:])
    return BaseParameters(perm[:r], perm[r:], K)


@dataclass(frozen=True)
class RigidBodyFit:
    """A physically consistent rigid-body estimate.

    Attributes:
        parameters: π (10·n), every link's pseudo-inertia positive definite.
        base: The base parameters of the log's regressor.
        rms_before: RMS of the target − Y·π₀ per joint (N·m), the configured model.
        rms_after: RMS of the target − Y·π per joint (N·m).
    """

    parameters: np.ndarray
    base: BaseParameters
    rms_before: np.ndarray
    rms_after: np.ndarray

    def to_json(self) -> dict[str, Any]:
        """JSON entries: the base-parameter count, π per link and the residuals."""
        links = self.parameters.reshape(-1, 10)
        return {"base_parameters": self.base.rank,
                "dynamic_parameters": links.tolist(),
                "mass": links[:, 0].tolist(),
                "physically_consistent": is_consistent(self.parameters),
                "rms_rigid_body_before": self.rms_before.tolist(),
                "rms_rigid_body_after": self.rms_after.tolist()}  # fmt: skip


def fit_rigid_body(robot: Any, Y: np.ndarray, target: np.ndarray) -> RigidBodyFit:
    """Fit π to ``target`` (τ − τ_f, (N, n), N·m) from the configured model's π.

    Args:
        robot: The configured robot (its π is the start and the prior).
        Y: :func:`regressor` of the log's motion.
        target: Torque the rigid body must explain (N·m), shape (N, n).
    """
    n = robot.n_joints
    pi0 = model_parameters(robot)
    theta0 = np.concatenate([_to_theta(p) for p in pi0.reshape(n, 10)])
    y = target.reshape(-1)
    weight = np.sqrt(PRIOR_WEIGHT * target.shape[0] / theta0.size)
    scale = np.sqrt(np.mean(y**2)) or 1.0
    # ‖Yπ − y‖² = ‖Rπ − Qᵀy‖² + const (Y = QR): the fit runs on 10n rows, not N·n
    Q, R = np.linalg.qr(Y)
    z = Q.T @ y

    def params(theta: np.ndarray) -> np.ndarray:
        return np.concatenate([_from_theta(t) for t in theta.reshape(n, 10)])

    def fun(theta: np.ndarray) -> np.ndarray:
        return np.concatenate([(R @ params(theta) - z) / scale, weight * (theta - theta0)])

    def jac(theta: np.ndarray) -> np.ndarray:  # R·∂π/∂θ (block diagonal), central differences
        d_pi = np.zeros((10 * n, 10 * n))
        for link, t in enumerate(theta.reshape(n, 10)):
            for k in range(10):
                step = np.zeros(10)
                step[k] = 1e-6
                column = (_from_theta(t + step) - _from_theta(t - step)) / 2e-6
                d_pi[10 * link : 10 * link + 10, 10 * link + k] = column
        return np.vstack([R @ d_pi / scale, weight * np.eye(theta.size)])

    sol = least_squares(fun, theta0, jac=jac, method="trf", max_nfev=500)
    pi = params(sol.x)
    residual = (y - Y @ pi).reshape(target.shape)
    before = (y - Y @ pi0).reshape(target.shape)
    rms = lambda x: np.sqrt(np.mean(x**2, axis=0))  # noqa: E731
    return RigidBodyFit(pi, base_parameters(Y), rms(before), rms(residual))
