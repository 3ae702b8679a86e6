"""Physical consistency of any arm's links: positive-definite tensors, triangle inequalities.

``fcc-pin check-model`` on an arm other than the paper's (whose closed form it checks
instead) prints where the model came from and, per moving link of the reduced model
(what the controlled joint carries, fixed children merged), its mass, centre of mass and
the principal moments I₁ ≤ I₂ ≤ I₃ of its tensor about the centre of mass, with two
verdicts: positive definite (I₁ > 0) and the triangle inequality I₁ + I₂ ≥ I₃ (each
principal moment is a sum of two squared distances, so no rigid body violates it). The
mass matrix M(q) is also checked positive definite on seeded random postures inside the
limits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from fcc_pin.model.robot import Robot

TRIANGLE_SLACK = 1e-9
"""Absolute slack of the triangle inequality (kg·m²): round-off of the tensor's eigenvalues."""


@dataclass(frozen=True)
class LinkCheck:
    """One moving link's inertial parameters and verdicts.

    Attributes:
        joint: The joint that moves it.
        mass: Mass (kg).
        centre: Centre of mass in the joint frame (m).
        moments: Principal moments about the centre of mass, ascending (kg·m²).
        positive_definite: I₁ > 0.
        triangle: I₁ + I₂ ≥ I₃ (within :data:`TRIANGLE_SLACK`).
    """

    joint: str
    mass: float
    centre: tuple[float, float, float]
    moments: tuple[float, float, float]
    positive_definite: bool
    triangle: bool


@dataclass(frozen=True)
class InertialReport:
    """The arm's source, its links' checks and the mass-matrix check."""

    robot: str
    source: str
    links: tuple[LinkCheck, ...]
    mass_matrix_min_eigenvalue: float
    n_postures: int

    @property
    def as_expected(self) -> bool:
        """Every link physically consistent and M(q) positive definite at every posture."""
        ok = all(link.positive_definite and link.triangle for link in self.links)
        return ok and self.mass_matrix_min_eigenvalue > 0.0

    def format_table(self) -> str:
        """The report as text: source, one row per link, the M(q) line and a verdict."""
        lines = [f"{self.robot}: {self.source}",
                 f"{'joint':<16}{'mass (kg)':>11}  {'centre of mass (m)':<33}"
                 f"{'principal moments (kg·m²)':<36}PD   I1+I2>=I3"]  # fmt: skip
        for link in self.links:
            centre = " ".join(f"{c:10.3e}" for c in link.centre)
            moments = " ".join(f"{m:11.4e}" for m in link.moments)
            lines.append(
                f"{link.joint:<16}{link.mass:11.6f}  {centre:<33}{moments:<36}"
                f"{'yes' if link.positive_definite else 'NO ':<5}"
                f"{'yes' if link.triangle else 'NO'}"
            )
        lines.append(
            f"M(q) at {self.n_postures} random postures: smallest eigenvalue "
            f"{self.mass_matrix_min_eigenvalue:.4e} kg·m² "
            f"({'positive definite' if self.mass_matrix_min_eigenvalue > 0 else 'NOT PD'})"
        )
        lines.append("all checks pass" if self.as_expected else "SOME CHECKS FAIL")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "robot": self.robot,
            "source": self.source,
            "links": [link.__dict__ for link in self.links],
            "mass_matrix_min_eigenvalue": self.mass_matrix_min_eigenvalue,
            "n_postures": self.n_postures,
            "as_expected": self.as_expected,
        }


def link_check(joint: str, inertia: pin.Inertia) -> LinkCheck:
    """Check one body's inertia (Pinocchio's ``Inertia``: mass, lever, tensor about the CoM)."""
    moments = np.linalg.eigvalsh(np.asarray(inertia.inertia))
    return LinkCheck(
        joint=joint,
        mass=float(inertia.mass),
        centre=tuple(float(c) for c in inertia.lever),  # type: ignore[arg-type]
        moments=tuple(float(m) for m in moments),  # type: ignore[arg-type]
        positive_definite=bool(moments[0] > 0.0),
        triangle=bool(moments[0] + moments[1] >= moments[2] - TRIANGLE_SLACK),
    )


def check_inertials(robot: Robot, n_postures: int = 100, seed: int = 0) -> InertialReport:
    """Check every moving link of ``robot`` and M(q) at ``n_postures`` random postures.

    Args:
        robot: The loaded arm.
        n_postures: Postures sampled uniformly inside the limits (±π where unbounded).
        seed: Seed of the posture sampler.
    """
    model = robot.model
    links = tuple(link_check(model.names[j], model.inertias[j]) for j in range(1, model.njoints))
    lower = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    upper = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    rng = np.random.default_rng(seed)
    smallest = np.inf
    for _ in range(n_postures):
        M = robot.mass_matrix(rng.uniform(lower, upper))
        smallest = min(smallest, float(np.linalg.eigvalsh(M)[0]))
    return InertialReport(robot.name, robot.source, links, smallest, n_postures)
