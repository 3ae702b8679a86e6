"""The TDE stability condition (eq. 12) for a constant diagonal M̄, from Pinocchio's M(θ).

TDE is stable when |eig(M(θ)⁻¹M̄ − I)| < 1 along the motion (eq. 12). For M and a
diagonal M̄ both symmetric positive definite, M⁻¹M̄ is similar to the symmetric
M̄^{1/2}M⁻¹M̄^{1/2}: its eigenvalues λ are real and positive, so eq. 12 is simply

    0 < λ < 2  for every eigenvalue λ of M(θ)⁻¹M̄,  i.e.  M̄ ≺ 2·M(θ).

The λ are the eigenvalues of the generalised problem M̄x = λMx. Writing M̄ = c·D for a
chosen diagonal *shape* D > 0, they are c·μ with μ the eigenvalues of Dx = μMx, i.e.
μ = 1/eig(D^{-1/2} M D^{-1/2}). Over the configurations θ the condition becomes

    c < c* = 2 / max_θ μ_max(θ) = 2 · min_θ λ_min(D^{-1/2} M(θ) D^{-1/2}).

For the scalar case D = I this is c* = 2·min_θ λ_min(M(θ)) (≈ 0.29 kg·m² for the
paper's arm, whose smallest inertia eigenvalue is 0.1459 kg·m²).

:func:`mbar_bounds` evaluates c* for D = I and for a diagonal shape (by default the
mean diagonal of M along the reference, a Jacobi scaling that gives every joint the
same ratio M̄_ii/M_ii), over densely sampled reference configurations and over random
configurations in the joint ranges. :func:`default_mbar` is the recommended
``margin·c*·D`` along the reference, and :func:`check_mbar` warns when a user's M̄
violates eq. 12 somewhere along the reference.

Mass matrices come from ``pin.crba`` (one call per configuration); the eigenvalue work
is batched, so a 7-DOF arm takes a few tens of milliseconds.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from fcc_pin.vectors import per_joint

DEFAULT_MARGIN = 0.5
"""Recommended M̄ = margin·c*·D: with 0.5 the eigenvalues of M⁻¹M̄ stay ≤ 1 (M̄ ≼ M),
half-way to the stability boundary 2."""

DEFAULT_RANDOM = 2000
"""Random configurations examined by :func:`mbar_bounds` besides the reference."""

MIN_SAMPLES = 2000
"""Fewest reference samples; more are taken for long runs (200 per fastest period)."""

MAX_SAMPLES = 20000
"""Most reference samples."""

SAMPLES_PER_TIME_SCALE = 200
"""Reference samples per fastest period (sine) or shortest segment (quintic)."""


def mass_matrices(robot: object, q: np.ndarray) -> np.ndarray:
    """M(θ) for a batch of configurations (kg·m²), symmetric, shape ``(K, n, n)``."""
    model = robot.model  # type: ignore[attr-defined]
    data = model.createData()
    q = np.ascontiguousarray(np.atleast_2d(np.asarray(q, dtype=float)))
    out = np.empty((q.shape[0], model.nv, model.nv))
    crba = pin.crba
    for k in range(q.shape[0]):
        out[k] = crba(model, data, q[k])  # upper triangle is filled
    upper = np.triu(out)
    return upper + np.swapaxes(np.triu(out, 1), 1, 2)


def random_configurations(robot: object, n: int, seed: int = 0) -> np.ndarray:
    """``n`` configurations uniform in the joint ranges (±π where a joint is unbounded)."""
    lower = np.asarray(robot.lower, dtype=float)  # type: ignore[attr-defined]
    upper = np.asarray(robot.upper, dtype=float)  # type: ignore[attr-defined]
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=(int(n), lower.shape[0]))


def reference_times(
    trajectory: object, duration: float | None = None, n_samples: int | None = None
) -> np.ndarray:
    """Sample times (s) that cover the reference densely over [0, duration].

    ``duration = None`` covers one period (sine) or the whole motion (quintic);
    ``n_samples = None`` takes 200 per fastest period / shortest segment, at least
    :data:`MIN_SAMPLES` and at most :data:`MAX_SAMPLES`. Quintic waypoint times are
    always included.
    """
    span = float(trajectory.period if duration is None else duration)  # type: ignore[attr-defined]
    if n_samples is None:
        scale = float(getattr(trajectory, "time_scale", span) or span)
        wanted = int(np.ceil(SAMPLES_PER_TIME_SCALE * span / scale)) if scale > 0 else 0
        n_samples = int(np.clip(wanted, MIN_SAMPLES, MAX_SAMPLES))
    t = np.linspace(0.0, span, max(int(n_samples), 2))
    knots = getattr(trajectory, "knots", None)
    if knots is not None:
        t = np.union1d(t, knots[knots <= span])
    return t


def _scaled_min_eigenvalues(M: np.ndarray, shape: np.ndarray) -> np.ndarray:
    """λ_min(D^{-1/2} M D^{-1/2}) per configuration (= 1/μ_max of Dx = μMx)."""
    s = 1.0 / np.sqrt(shape)
    return np.linalg.eigvalsh(s[:, None] * M * s[None, :])[:, 0]


def eq12_eigenvalues(M: np.ndarray, mbar: np.ndarray) -> np.ndarray:
    """Eigenvalues of M(θ)⁻¹M̄ for a batch of M and a positive diagonal M̄.

    Args:
        M: Mass matrices, shape ``(K, n, n)``.
        mbar: Diagonal of M̄, shape ``(n,)``, > 0.

    Returns:
        Sorted eigenvalues, shape ``(K, n)``; eq. 12 holds where all lie in (0, 2).
    """
    s = 1.0 / np.sqrt(np.asarray(mbar, dtype=float))
    lam = np.linalg.eigvalsh(s[:, None] * M * s[None, :])  # of M̄^{-1/2} M M̄^{-1/2}
    return 1.0 / lam[:, ::-1]


@dataclass(frozen=True)
class MbarBounds:
    """Admissible constant diagonal M̄ for eq. 12 (kg·m²), from Pinocchio's M(θ).

    "All" below means the reference samples together with the random configurations in
    the joint ranges; "reference" means the reference samples alone.

    Attributes:
        shape: The diagonal shape D of M̄ = c·D (kg·m²); by default the mean diagonal of
            M along the reference (over the random configurations without one).
        margin: Fraction of the bound used by the recommended values.
        scalar_bound: M̄ = c·I satisfies eq. 12 at every configuration examined iff
            c < this (= 2·min λ_min(M)).
        scalar_worst_q: Configuration where the scalar bound is tightest (rad).
        diagonal_bound: M̄ = c·D satisfies eq. 12 at every configuration iff c < this.
        diagonal_worst_q: Configuration where the diagonal bound is tightest (rad).
        recommended: margin·diagonal_bound·D, safe over the whole joint range (kg·m²).
        recommended_scalar: margin·scalar_bound (kg·m²).
        reference_scalar_bound: As ``scalar_bound`` over the reference only (or ``None``).
        reference_diagonal_bound: As ``diagonal_bound`` over the reference only.
        reference_worst_time: Time (s) where the reference diagonal bound is tightest.
        recommended_reference: margin·reference_diagonal_bound·D (kg·m²), what
            :func:`default_mbar` returns.
        n_reference: Reference configurations examined.
        n_random: Random configurations examined.
    """

    shape: np.ndarray
    margin: float
    scalar_bound: float
    scalar_worst_q: np.ndarray
    diagonal_bound: float
    diagonal_worst_q: np.ndarray
    recommended: np.ndarray
    recommended_scalar: float
    reference_scalar_bound: float | None
    reference_diagonal_bound: float | None
    reference_worst_time: float | None
    recommended_reference: np.ndarray | None
    n_reference: int
    n_random: int

    def summary(self) -> str:
        """Human-readable multi-line report."""

        def vec(x: np.ndarray) -> str:
            return "[" + ", ".join(f"{v:.4g}" for v in x) + "]"

        lines = [
            "TDE stability, eq. 12: every eigenvalue of M(θ)⁻¹M̄ in (0, 2)",
            f"  configurations: {self.n_reference} along the reference, {self.n_random} random",
            f"  scalar M̄ = c·I:    c < {self.scalar_bound:.4g} kg·m² (2·min λ_min(M)), "
            f"tightest at θ = {vec(self.scalar_worst_q)} rad",
            f"  diagonal M̄ = c·D:  c < {self.diagonal_bound:.4g}, D = {vec(self.shape)} kg·m², "
            f"tightest at θ = {vec(self.diagonal_worst_q)} rad",
            f"  recommended (×{self.margin:g}, whole joint range): {vec(self.recommended)} kg·m²",
        ]
        if self.reference_diagonal_bound is not None:
            lines += [
                f"  along the reference: scalar c < {self.reference_scalar_bound:.4g} kg·m², "
                f"diagonal c < {self.reference_diagonal_bound:.4g} "
                f"(tightest at t = {self.reference_worst_time:.4g} s)",
                f"  recommended along the reference (default_mbar): "
                f"{vec(self.recommended_reference)} kg·m²",
            ]
        return "\n".join(lines)


def mbar_bounds(
    robot: object,
    trajectory: object | None = None,
    duration: float | None = None,
    n_samples: int | None = None,
    *,
    n_random: int = DEFAULT_RANDOM,
    margin: float = DEFAULT_MARGIN,
    shape: np.ndarray | str = "auto",
    seed: int = 0,
) -> MbarBounds:
    """Bounds of eq. 12 for a constant diagonal M̄, along a reference and over the range.

    Args:
        robot: A :class:`~fcc_pin.model.robot.Robot`.
        trajectory: The reference (``evaluate``, ``period``); ``None`` examines random
            configurations only.
        duration: Length of the run (s); ``None`` covers one period / the whole motion.
        n_samples: Reference samples (``None``: see :func:`reference_times`).
        n_random: Random configurations in the joint ranges (±π where unbounded).
        margin: Fraction of the bound in the recommended values, in (0, 1].
        shape: Diagonal shape D of M̄ = c·D: ``"auto"`` (mean diagonal of M along the
            reference, or over the random configurations), ``"identity"``, or an array
            of n positive values.
        seed: Seed of the random configurations.

    Returns:
        The bounds, the configurations where they are tightest and recommended values.
    """
    if not 0.0 < margin <= 1.0:
        raise ValueError(f"margin = {margin!r}: expected a value in (0, 1]")
    n = int(robot.model.nv)  # type: ignore[attr-defined]
    t_ref = q_ref = None
    if trajectory is not None:
        t_ref = reference_times(trajectory, duration, n_samples)
        q_ref = trajectory.evaluate(t_ref)[0]  # type: ignore[attr-defined]
    q_rand = random_configurations(robot, n_random, seed) if n_random > 0 else np.empty((0, n))
    q_all = q_rand if q_ref is None else np.concatenate([q_ref, q_rand])
    if q_all.shape[0] == 0:
        raise ValueError("mbar_bounds: no configuration to examine (no trajectory, n_random = 0)")
    M = mass_matrices(robot, q_all)
    n_ref = 0 if q_ref is None else q_ref.shape[0]

    if isinstance(shape, str):
        if shape == "identity":
            D = np.ones(n)
        elif shape == "auto":
            basis = M[:n_ref] if n_ref else M
            D = np.diagonal(basis, axis1=1, axis2=2).mean(axis=0)
        else:
            raise ValueError(f"shape = {shape!r}: expected 'auto', 'identity' or an array")
    else:
        D = per_joint(shape, n, "shape")
    if not np.all(D > 0):
        raise ValueError(f"shape = {D.tolist()}: expected positive values")

    lam_scalar = np.linalg.eigvalsh(M)[:, 0]
    lam_shape = _scaled_min_eigenvalues(M, D)
    k_s, k_d = int(np.argmin(lam_scalar)), int(np.argmin(lam_shape))
    scalar_bound, diagonal_bound = 2.0 * lam_scalar[k_s], 2.0 * lam_shape[k_d]

    ref_scalar = ref_diag = ref_time = rec_ref = None
    if n_ref:
        ref_scalar = float(2.0 * lam_scalar[:n_ref].min())
        k_r = int(np.argmin(lam_shape[:n_ref]))
        ref_diag = float(2.0 * lam_shape[k_r])
        ref_time = float(t_ref[k_r])  # type: ignore[index]
        rec_ref = margin * ref_diag * D

    return MbarBounds(
        shape=D,
        margin=float(margin),
        scalar_bound=float(scalar_bound),
        scalar_worst_q=q_all[k_s].copy(),
        diagonal_bound=float(diagonal_bound),
        diagonal_worst_q=q_all[k_d].copy(),
        recommended=margin * diagonal_bound * D,
        recommended_scalar=float(margin * scalar_bound),
        reference_scalar_bound=ref_scalar,
        reference_diagonal_bound=ref_diag,
        reference_worst_time=ref_time,
        recommended_reference=rec_ref,
        n_reference=n_ref,
        n_random=int(q_rand.shape[0]),
    )


def default_mbar(
    robot: object,
    trajectory: object,
    duration: float | None = None,
    *,
    margin: float = DEFAULT_MARGIN,
    n_samples: int | None = None,
) -> np.ndarray:
    """The per-joint diagonal M̄ (kg·m²) to use for ``controller.mbar = "auto"``.

    M̄ = margin·c*·D with D the mean diagonal of M(θ) along the reference (every joint
    gets the same fraction of its own inertia) and c* the eq. 12 bound for that shape
    along the reference: with the default margin 0.5 every eigenvalue of M(θ)⁻¹M̄ along
    the reference is ≤ 1, half-way to the stability boundary 2.

    The bound is taken along the reference, not over the whole joint range: a diagonal
    M̄ must be tiny wherever two joint axes line up (Panda joints 1 and 3 at q2 = 0), so
    a range-wide M̄ tracks far worse on motions that never go there. Use
    ``mbar_bounds(...).recommended`` for a value that is safe everywhere.
    """
    bounds = mbar_bounds(robot, trajectory, duration, n_samples, n_random=0, margin=margin)
    return bounds.recommended_reference  # type: ignore[return-value]


def check_mbar(
    robot: object,
    trajectory: object,
    mbar: object,
    duration: float | None = None,
    n_samples: int | None = None,
) -> str | None:
    """Warn when a diagonal M̄ violates eq. 12 somewhere along the reference.

    Args:
        robot: A :class:`~fcc_pin.model.robot.Robot`.
        trajectory: The reference.
        mbar: Diagonal of M̄, a scalar or one value per joint (kg·m²).
        duration: Length of the run (s); ``None`` covers one period / the whole motion.
        n_samples: Reference samples (``None``: see :func:`reference_times`).

    Returns:
        ``None`` when every eigenvalue of M(θ)⁻¹M̄ lies in (0, 2) along the reference;
        otherwise a one-line warning naming the worst eigenvalue, where it occurs and
        the computed bounds.
    """
    n = int(robot.model.nv)  # type: ignore[attr-defined]
    m = per_joint(mbar, n, "controller.mbar")  # type: ignore[arg-type]
    shown = json.dumps([float(f"{v:.6g}") for v in m])
    if not np.all(m > 0):
        return (
            f"controller.mbar = {shown}: M̄ must be positive for the TDE stability condition "
            "(eq. 12) to hold"
        )
    t = reference_times(trajectory, duration, n_samples)
    q = trajectory.evaluate(t)[0]  # type: ignore[attr-defined]
    M = mass_matrices(robot, q)
    lam_m = _scaled_min_eigenvalues(M, m)  # 1/λ_max(M⁻¹M̄) per sample
    k = int(np.argmin(lam_m))
    worst = 1.0 / lam_m[k]
    if worst < 2.0:
        return None
    scale = 2.0 * lam_m[k]  # M̄ is admissible when multiplied by less than this
    scalar_bound = 2.0 * float(np.linalg.eigvalsh(M)[:, 0].min())
    theta = "[" + ", ".join(f"{v:.4g}" for v in q[k]) + "]"
    return (
        f"controller.mbar = {shown} violates the TDE stability condition "
        f"|eig(M(θ)⁻¹M̄ − I)| < 1 (eq. 12) along the reference: the largest eigenvalue of "
        f"M(θ)⁻¹M̄ reaches {worst:.4g} (must stay < 2) at t = {t[k]:.4g} s, θ = {theta} rad. "
        f"Bound: this M̄ times less than {scale:.4g} "
        f"(M̄ < {json.dumps([float(f'{v:.4g}') for v in scale * m])} kg·m²); a scalar M̄ must "
        f'be < {scalar_bound:.4g} kg·m² (2·min λ_min(M)). controller.mbar = "auto" picks '
        "a safe per-joint value"
    )
