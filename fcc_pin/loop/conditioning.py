"""The default reference kept away from aligned joint axes, where TDE with a diagonal M̄ lags.

With M̄ = c·D diagonal (D the mean diagonal of M along the reference,
:func:`fcc_pin.model.mbar.default_mbar`), eq. 12 bounds c by twice the smallest
eigenvalue λ_min of the normalised inertia D^{-1/2}·M(θ)·D^{-1/2} along the motion. Where
two joint axes line up (Panda's joints 1 and 3 at q2 = 0, Kinova's wrist joints 4 and 6
at q5 = π) that eigenvalue drops towards zero, M̄ must shrink with it, and the time-delay
estimate then converges at a rate of about c per period in the well-conditioned
directions: it lags, and FCC or TDC with defaults oscillate and saturate.

Measured with defaults (FCC, 4 s, sticking, L = 1 ms): the arms whose default reference
keeps λ_min ≥ 0.029 track to ≤ 1.7e-3 rad worst RMS without saturation; Kinova
(λ_min = 0.017 at q5 → π) and panda_collision (0.018: its home has q2 = 0) saturate.
Under ``trajectory.limit_policy = "scale"`` :func:`check_conditioning` therefore keeps
λ_min ≥ :data:`CONDITION_FLOOR`: a default offset (the home posture) below it is moved to
a nearby posture that is better conditioned, and the amplitudes are scaled by one common
factor until the whole reference is above it.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from fcc_pin.loop.trajectory import SineTrajectory, Trajectory
from fcc_pin.model.mbar import mass_matrices

CONDITION_FLOOR = 0.025
"""Smallest λ_min(D^{-1/2} M D^{-1/2}) that the default reference may reach."""

_GRID = 400
"""Samples of one period on which the reference is examined."""

_BISECTIONS = 16
"""Bisection steps on the amplitude factor."""


def normalised_min_eigenvalues(
    robot: object, q: np.ndarray, shape: np.ndarray | None = None
) -> np.ndarray:
    """λ_min of D^{-1/2}·M(q)·D^{-1/2} for each configuration (row) of ``q``.

    Args:
        robot: The robot (its ``model``).
        q: Configurations (rad), shape ``(K, n)``.
        shape: The diagonal D (kg·m²); ``None`` is the mean diagonal of M over ``q``.
    """
    M = mass_matrices(robot, q)
    D = np.diagonal(M, axis1=1, axis2=2).mean(axis=0) if shape is None else shape
    scale = 1.0 / np.sqrt(D)
    return np.linalg.eigvalsh(M * scale[None, :, None] * scale[None, None, :])[:, 0]


def _along(robot: object, trajectory: Trajectory) -> float:
    t = np.linspace(0.0, trajectory.period, _GRID)
    return float(normalised_min_eigenvalues(robot, trajectory.evaluate(t)[0]).min())


def better_conditioned_posture(
    robot: object, start: np.ndarray, floor: float = 2.0 * CONDITION_FLOOR
) -> np.ndarray | None:
    """A posture near ``start`` (rad) whose λ_min (D = its own diagonal) is ≥ ``floor``.

    Projected gradient ascent on λ_min with finite differences, steps of at most 0.1 rad,
    kept 5 % inside the position limits. Returns ``None`` when 60 steps do not reach it.
    """
    lower, upper = np.asarray(robot.lower, float), np.asarray(robot.upper, float)  # type: ignore[attr-defined]
    span = np.where(np.isfinite(upper - lower), upper - lower, 0.0)
    lo = np.where(np.isfinite(lower), lower + 0.05 * span, -np.inf)
    hi = np.where(np.isfinite(upper), upper - 0.05 * span, np.inf)

    def value(q: np.ndarray) -> float:
        M = mass_matrices(robot, q[None])[0]
        s = 1.0 / np.sqrt(np.diag(M))
        return float(np.linalg.eigvalsh(M * s[:, None] * s[None, :])[0])

    q = np.clip(np.array(start, dtype=float), lo, hi)
    for _ in range(60):
        current = value(q)
        if current >= floor:
            return q
        grad = np.array([
            (value(np.clip(q + 1e-4 * e, lo, hi)) - current) / 1e-4 for e in np.eye(q.shape[0])
        ])  # fmt: skip
        if not np.any(grad):
            return None
        q = np.clip(q + 0.1 * grad / np.abs(grad).max(), lo, hi)
    return None


def check_conditioning(
    trajectory: Trajectory, robot: object, policy: str = "scale"
) -> tuple[Trajectory, list[str]]:
    """Scale a sine reference until λ_min along it stays ≥ :data:`CONDITION_FLOOR`.

    Only under ``policy = "scale"`` and for a sine (a quintic or a refused policy is
    returned unchanged: this is a choice of defaults, not a limit).

    Returns:
        The reference and one message per adjustment.
    """
    if policy != "scale" or not isinstance(trajectory, SineTrajectory):
        return trajectory, []
    worst = _along(robot, trajectory)
    if worst >= CONDITION_FLOOR:
        return trajectory, []
    lo, hi = 0.0, 1.0
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        trial = replace(trajectory, amplitude=trajectory.amplitude * mid)
        if _along(robot, trial) >= CONDITION_FLOOR:
            lo = mid
        else:
            hi = mid
    return replace(trajectory, amplitude=trajectory.amplitude * lo), [
        f"trajectory.amplitude × {lo:.4g} on every joint: the reference came within "
        f"λ_min = {worst:.3g} of aligned joint axes (normalised inertia), where TDE with a "
        f"diagonal M̄ lags; scaled to keep λ_min ≥ {CONDITION_FLOOR:g}"
    ]


def ill_conditioned_offset(trajectory: Trajectory, robot: object) -> tuple[np.ndarray, str] | None:
    """A better default offset when the home posture itself has aligned joint axes.

    Returns:
        ``None`` when λ_min at the offset is ≥ :data:`CONDITION_FLOOR` (or the reference
        is not a sine, or no better posture was found); else the new offset (rad) and a
        one-line message.
    """
    if not isinstance(trajectory, SineTrajectory):
        return None
    here = float(normalised_min_eigenvalues(robot, trajectory.offset[None])[0])
    if here >= CONDITION_FLOOR:
        return None
    q = better_conditioned_posture(robot, trajectory.offset)
    if q is None:
        return None
    shown = "[" + ", ".join(f"{v:.4g}" for v in q) + "]"
    return q, (
        f"trajectory.offset moved from the home posture to {shown} rad: at home two joint "
        f"axes line up (normalised inertia λ_min = {here:.3g} < {CONDITION_FLOOR:g}), where "
        "TDE with a diagonal M̄ lags (set trajectory.offset to choose)"
    )
