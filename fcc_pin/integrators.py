"""Allocation-free kernels of the sub-step integrators (compiled with numba).

Each kernel works in place on the plant state and, where the next step needs it,
also writes the *drive torque* τ = u + τ_ext − F(q̇) for the new velocity, so that a
sub-step costs one Pinocchio call plus one kernel call. Pinocchio itself is called by
:mod:`fcc_pin.plant`; nothing here knows the robot.
"""

from __future__ import annotations

import numba
import numpy as np

from fcc_pin.friction import (
    FS,
    FV,
    cogging_torque,
    coulomb_level,
    friction_torque,
    lugre_advance,
    lugre_torque,
)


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


@numba.njit(cache=True)
def _solve_free(A, rhs, level, state, v, L):  # noqa: ANN001, ANN202
    """Solve A_FF·v_F = rhs_F − Fc_F·σ_F for the sliding joints (σ ≠ 0), v_S = 0.

    Cholesky factorisation of the SPD sub-block into ``L`` (n × n work array).
    """
    n = v.shape[0]
    idx = np.empty(n, dtype=np.int64)
    m = 0
    for i in range(n):
        v[i] = 0.0
        if state[i] != 0:
            idx[m] = i
            m += 1
    for a in range(m):
        for b in range(a + 1):
            s = A[idx[a], idx[b]]
            for c in range(b):
                s -= L[a, c] * L[b, c]
            if a == b:
                L[a, a] = np.sqrt(s)
            else:
                L[a, b] = s / L[b, b]
    y = np.empty(m)
    for a in range(m):
        i = idx[a]
        s = rhs[i] - level[i] * state[i]
        for c in range(a):
            s -= L[a, c] * y[c]
        y[a] = s / L[a, a]
    for a in range(m - 1, -1, -1):
        s = y[a]
        for c in range(a + 1, m):
            s -= L[c, a] * v[idx[c]]
        v[idx[a]] = s / L[a, a]


@numba.njit(cache=True)
def sticking_step(q, v, M, b, h, u, ext, p, A, rhs, acc, L, state, level, max_iter):  # noqa: ANN001, ANN201, E501
    """Velocity-level step with set-valued Coulomb friction (joints can stick).

    Solves (M/h + diag(Fv))·v⁺ = M·v/h + u + τ_ext − b − τ_cog(q) − λ with
    λ_i ∈ g_i·Sgn(v⁺_i), the optimality condition of the strictly convex
    ½v⁺ᵀAv⁺ − rhsᵀv⁺ + Σ g_i|v⁺_i|, exactly, by an active-set iteration over which
    joints stick (v⁺_i = 0, |λ_i| ≤ g_i) and which slide (λ_i = g_i·sgn v⁺_i),
    starting from the joints' current motion. The level g_i is the static level Fs_i
    for a joint at rest (breakaway) and the Stribeck level g(q̇_i) at the current
    speed for a sliding one (equal to Fc_i without a Stribeck effect). Then
    q ← q + h·v⁺. ``M`` may hold only its upper triangle (as Pinocchio's CRBA leaves
    it). Writes (v⁺ − v)/h into ``acc``.

    Returns:
        The number of active-set iterations (−1 if it did not settle, which the
        convexity of the problem rules out up to round-off).
    """
    n = v.shape[0]
    inv_h = 1.0 / h
    for i in range(n):
        for j in range(n):
            mij = M[i, j] if i <= j else M[j, i]
            A[i, j] = mij * inv_h
        A[i, i] += p[i, FV]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += A[i, j] * v[j]
        rhs[i] = s - p[i, FV] * v[i] + u[i] + ext[i] - b[i] - cogging_torque(q[i], p, i)
        level[i] = p[i, FS] if v[i] == 0.0 else coulomb_level(v[i], p, i)
        acc[i] = v[i]
        if v[i] > 0.0:
            state[i] = 1
        elif v[i] < 0.0:
            state[i] = -1
        else:
            state[i] = 0
    used = -1
    for it in range(1, max_iter + 1):
        _solve_free(A, rhs, level, state, v, L)
        worst, worst_i, worst_state = 0.0, -1, 0
        for i in range(n):
            if state[i] != 0:
                if v[i] * state[i] < 0.0:  # slid the wrong way: it must stick
                    violation = -v[i] * state[i] * A[i, i]
                    if violation > worst:
                        worst, worst_i, worst_state = violation, i, 0
            else:
                lam = rhs[i]
                for j in range(n):
                    lam -= A[i, j] * v[j]
                excess = abs(lam) - level[i]
                if excess > 1e-12 * (1.0 + level[i]) and excess > worst:
                    worst, worst_i, worst_state = excess, i, (1 if lam > 0.0 else -1)
        if worst_i < 0:
            used = it
            break
        state[worst_i] = worst_state
    for i in range(n):
        acc[i] = (v[i] - acc[i]) * inv_h
        q[i] += h * v[i]
    return used
