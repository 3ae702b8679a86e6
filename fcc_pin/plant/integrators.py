"""Allocation-free kernels of the sub-step integrators (compiled with numba).

Each kernel works in place on the plant state and, where the next step needs it,
also writes the *drive torque* τ = u + τ_ext − F(q̇) for the new velocity, so that a
sub-step costs one Pinocchio call plus one kernel call. Pinocchio itself is called by
:mod:`fcc_pin.plant.plant`; nothing here knows the robot.
"""

from __future__ import annotations

import numba
import numpy as np

from fcc_pin.plant.friction import (
    FS,
    FV,
    PHI1,
    cogging_torque,
    coulomb_level,
    friction_torque,
    lugre_advance,
    lugre_torque,
    sigmoid_torque,
)

STICKING_MAX_ITERATIONS = 64
"""Cap on the active-set iterations of one ``sticking`` sub-step (n + 1 usually suffice)."""


@numba.njit(cache=True)
def drive_torque(q, v, u, ext, p, tau):  # noqa: ANN001, ANN201
    """τ = u + τ_ext − F(q, v) (N·m), written into ``tau``."""
    for i in range(v.shape[0]):
        tau[i] = u[i] + ext[i] - friction_torque(q[i], v[i], p, i)


@numba.njit(cache=True)
def semi_implicit_euler_step(q, v, a, h, u, ext, p, tau):  # noqa: ANN001, ANN201
    """Advance q̇ ← q̇ + h·q̈, then q ← q + h·q̇ (new q̇), and write τ for the new state."""
    for i in range(v.shape[0]):
        v[i] += h * a[i]
        q[i] += h * v[i]
        tau[i] = u[i] + ext[i] - friction_torque(q[i], v[i], p, i)


@numba.njit(cache=True)
def lugre_drive_torque(q, v, z, u, ext, p, tau):  # noqa: ANN001, ANN201
    """τ = u + τ_ext − F_LuGre(q, v, z) (N·m), written into ``tau``."""
    for i in range(v.shape[0]):
        tau[i] = u[i] + ext[i] - lugre_torque(q[i], v[i], z[i], p, i)


@numba.njit(cache=True)
def semi_implicit_euler_lugre_step(q, v, z, a, h, u, ext, p, tau):  # noqa: ANN001, ANN201
    """Semi-implicit Euler with the LuGre bristle state advanced exactly over h."""
    for i in range(v.shape[0]):
        v[i] += h * a[i]
        q[i] += h * v[i]
        z[i] = lugre_advance(v[i], z[i], h, p, i)
        tau[i] = u[i] + ext[i] - lugre_torque(q[i], v[i], z[i], p, i)


@numba.njit(cache=True)
def rk4_first_stage(q, v, a, c, qs, vs, qacc, vacc, u, ext, p, tau):  # noqa: ANN001, ANN201
    """Stage 2 input from k1 = (v, a): qs = q + c·v, vs = v + c·a; start the sums."""
    for i in range(v.shape[0]):
        qacc[i] = v[i]
        vacc[i] = a[i]
        qs[i] = q[i] + c * v[i]
        vs[i] = v[i] + c * a[i]
        tau[i] = u[i] + ext[i] - friction_torque(qs[i], vs[i], p, i)


@numba.njit(cache=True)
def rk4_next_stage(q, v, a, c, qs, vs, qacc, vacc, u, ext, p, tau):  # noqa: ANN001, ANN201
    """Next stage input from k = (vs, a) (weight 2): qs = q + c·vs, vs = v + c·a."""
    for i in range(v.shape[0]):
        qacc[i] += 2.0 * vs[i]
        vacc[i] += 2.0 * a[i]
        qs[i] = q[i] + c * vs[i]
        vs[i] = v[i] + c * a[i]
        tau[i] = u[i] + ext[i] - friction_torque(qs[i], vs[i], p, i)


@numba.njit(cache=True)
def rk4_final(q, v, a, h, vs, qacc, vacc, u, ext, p, tau):  # noqa: ANN001, ANN201
    """Combine the four stages (k4 = (vs, a)) and write τ for the new velocity."""
    w = h / 6.0
    for i in range(v.shape[0]):
        q[i] += w * (qacc[i] + vs[i])
        v[i] += w * (vacc[i] + a[i])
        tau[i] = u[i] + ext[i] - friction_torque(q[i], v[i], p, i)


# Rows of the ``sticking`` work array (one array, so that a sub-step's kernel call
# unboxes four arguments, not a dozen: the call overhead is the hot path's largest cost).
Q, V, DRIVE, RHS, LEVEL, LAST_ACC, V0, MEAN_ACC, LUGRE_Z, STATE, Y, INDEX, HEADER = range(13)
"""Row indices of the work array; rows ``A_ROW`` … hold A, then its Cholesky factor."""
A_ROW = 13
H, SUBSTEPS, LUGRE, SUBSTEP = range(4)
"""Columns of the work array's header row: sub-step h (s), sub-steps per period, LuGre
flag (1.0/0.0) and the index of the next sub-step in the period."""


@numba.njit(cache=True)
def _solve_free(w, n):  # noqa: ANN001, ANN202
    """Solve A_FF·v_F = rhs_F − Fc_F·σ_F for the sliding joints (σ ≠ 0), v_S = 0.

    Works on the rows of the ``sticking`` work array ``w`` (indexed directly: a view
    costs as much as the arithmetic of a 2-DoF solve): A in rows ``A_ROW`` …, its
    Cholesky factor of the SPD sliding sub-block below it, ``Y`` and ``INDEX`` (joint
    indices as floats) as scratch, so the solve allocates nothing.
    """
    a_row, l_row = A_ROW, A_ROW + n
    m = 0
    for i in range(n):
        w[V, i] = 0.0
        if w[STATE, i] != 0:
            w[INDEX, m] = i
            m += 1
    for a in range(m):
        ia = int(w[INDEX, a])
        for b in range(a + 1):
            s = w[a_row + ia, int(w[INDEX, b])]
            for c in range(b):
                s -= w[l_row + a, c] * w[l_row + b, c]
            if a == b:
                w[l_row + a, a] = np.sqrt(s)
            else:
                w[l_row + a, b] = s / w[l_row + b, b]
    for a in range(m):
        i = int(w[INDEX, a])
        s = w[RHS, i] - w[LEVEL, i] * w[STATE, i]
        for c in range(a):
            s -= w[l_row + a, c] * w[Y, c]
        w[Y, a] = s / w[l_row + a, a]
    for a in range(m - 1, -1, -1):
        s = w[Y, a]
        for c in range(a + 1, m):
            s -= w[l_row + c, a] * w[V, int(w[INDEX, c])]
        w[V, int(w[INDEX, a])] = s / w[l_row + a, a]


def sticking_work(n_joints: int, h: float, substeps: int, lugre: bool) -> np.ndarray:
    """Allocate the ``sticking`` work array ``(A_ROW + 2n, max(n, 4))`` for ``n`` joints."""
    work = np.zeros((A_ROW + 2 * n_joints, max(n_joints, 4)))
    work[HEADER, H] = h
    work[HEADER, SUBSTEPS] = substeps
    work[HEADER, LUGRE] = 1.0 if lugre else 0.0
    return work


@numba.njit(cache=True)
def _settle_active_set(w, n, max_iter):  # noqa: ANN001, ANN202
    """Active-set iteration: which joints stick and which slide (returns iterations)."""
    a_row = A_ROW
    for it in range(1, max_iter + 1):
        _solve_free(w, n)
        worst, worst_i, worst_state = 0.0, -1, 0.0
        for i in range(n):
            state, v = w[STATE, i], w[V, i]
            if state != 0:
                if v * state < 0.0:  # slid the wrong way: it must stick
                    violation = -v * state * w[a_row + i, i]
                    if violation > worst:
                        worst, worst_i, worst_state = violation, i, 0.0
            else:
                lam = w[RHS, i]
                for j in range(n):
                    lam -= w[a_row + i, j] * w[V, j]
                level = w[LEVEL, i]
                excess = abs(lam) - level
                if excess > 1e-12 * (1.0 + level) and excess > worst:
                    worst, worst_i, worst_state = excess, i, (1.0 if lam > 0.0 else -1.0)
        if worst_i < 0:
            return it
        w[STATE, worst_i] = worst_state
    return -1


@numba.njit(cache=True)
def sticking_substep(work, M, b, p):  # noqa: ANN001, ANN201
    """One velocity-level sub-step with set-valued Coulomb friction (joints can stick).

    Solves (M/h + diag(Fv))·v⁺ = M·v/h + u + τ_ext − b − τ_cog(q) − λ with
    λ_i ∈ g_i·Sgn(v⁺_i), the optimality condition of the strictly convex
    ½v⁺ᵀAv⁺ − rhsᵀv⁺ + Σ g_i|v⁺_i|, exactly, by an active-set iteration over which
    joints stick (v⁺_i = 0, |λ_i| ≤ g_i) and which slide (λ_i = g_i·sgn v⁺_i),
    starting from the joints' current motion. The level g_i is the static level Fs_i
    for a joint at rest (breakaway) and the Stribeck level g(q̇_i) at the current
    speed for a sliding one (equal to Fc_i without a Stribeck effect); the sigmoid law
    enters explicitly at the current velocity, like cogging. Then
    q ← q + h·v⁺. With the LuGre model the friction is single-valued: the bristle
    torque σ0·z + σ1·ż (+ cogging) enters explicitly, Fv·q̇ implicitly, and z is
    advanced exactly over h with v⁺ held.

    Args:
        work: The array of :func:`sticking_work`: rows ``Q``, ``V`` hold the state
            (rad, rad/s), updated in place; ``DRIVE`` the motor plus external torque
            of this sub-step (N·m); on return ``LAST_ACC`` is (v⁺ − v)/h and, after
            the period's last sub-step, ``MEAN_ACC`` the period's mean acceleration
            (v_end − v_start)/L (rad/s²).
        M: Joint-space inertia (kg·m²) at q; only its upper triangle is read (as
            Pinocchio's CRBA leaves it).
        b: Non-linear effects C(q, q̇)·q̇ + G(q) (N·m).
        p: Friction parameters (see :mod:`fcc_pin.plant.friction`).

    Returns:
        The number of active-set iterations (−1 if it did not settle, which the
        convexity of the problem rules out up to round-off).
    """
    n = M.shape[0]
    w, a_row = work, A_ROW
    h = w[HEADER, H]
    substeps = int(w[HEADER, SUBSTEPS])
    lugre = w[HEADER, LUGRE] != 0.0
    j = int(w[HEADER, SUBSTEP])
    inv_h = 1.0 / h
    if j == 0:
        for i in range(n):
            w[V0, i] = w[V, i]
    for i in range(n):
        for k in range(n):
            mik = M[i, k] if i <= k else M[k, i]
            w[a_row + i, k] = mik * inv_h
        w[a_row + i, i] += p[i, FV]
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += w[a_row + i, k] * w[V, k]
        v = w[V, i]
        s += w[DRIVE, i] - p[i, FV] * v - b[i]
        w[LAST_ACC, i] = v
        if lugre:
            w[RHS, i] = s - (lugre_torque(w[Q, i], v, w[LUGRE_Z, i], p, i) - p[i, FV] * v)
            w[LEVEL, i] = 0.0
            w[STATE, i] = 1.0
        else:
            w[RHS, i] = s - cogging_torque(w[Q, i], p, i)
            if p[i, PHI1] != 0.0:  # smooth and single-valued: explicit, like cogging
                w[RHS, i] -= sigmoid_torque(v, p, i)
            w[LEVEL, i] = p[i, FS] if v == 0.0 else coulomb_level(v, p, i)
            w[STATE, i] = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
    if lugre:
        _solve_free(w, n)
        used = 1
    else:
        used = _settle_active_set(w, n, STICKING_MAX_ITERATIONS)
    for i in range(n):
        v = w[V, i]
        w[LAST_ACC, i] = (v - w[LAST_ACC, i]) * inv_h
        w[Q, i] += h * v
        if lugre:
            w[LUGRE_Z, i] = lugre_advance(v, w[LUGRE_Z, i], h, p, i)
    if j == substeps - 1:
        inv_period = 1.0 / (h * substeps)
        for i in range(n):
            w[MEAN_ACC, i] = (w[V, i] - w[V0, i]) * inv_period
        w[HEADER, SUBSTEP] = 0.0
    else:
        w[HEADER, SUBSTEP] = j + 1
    return used
