"""Compiled per-sample kernels of the batched loop: sensing, saturation, divergence flags.

Each kernel loops over the runs of a batch and calls, for every active run, the very
kernel the single-run loop calls (:mod:`fcc_pin.loop.sensing`,
:func:`fcc_pin.loop.simulation.apply_torque`), on that run's slices of the stacked
arrays, so a batched run computes exactly what it computes alone.
"""

from __future__ import annotations

import math

import numba

from fcc_pin.loop.sensing import _sample_finite_difference, _sample_ideal, _sample_realistic
from fcc_pin.loop.simulation import apply_torque
from fcc_pin.plant.integrators import Q, V


@numba.njit(cache=True)
def sample_ideal_batch(row, work, acc_row, ref, obs, q_log, dq_log, active):  # noqa: ANN001, ANN201
    """Ideal sensing of every active run (state and acceleration from the plant)."""
    n = obs.shape[2]
    for b in range(obs.shape[0]):
        if active[b]:
            _sample_ideal(row, work[b, Q, :n], work[b, V, :n], work[b, acc_row, :n], ref[b],
                          obs[b], q_log[b], dq_log[b])  # fmt: skip


@numba.njit(cache=True)
def sample_finite_difference_batch(row, work, history, inv_period_sq, ref, obs, q_log, dq_log,
                                   active):  # noqa: ANN001, ANN201  # fmt: skip
    """Exact samples with q̈ from second differences, for every active run."""
    n = obs.shape[2]
    for b in range(obs.shape[0]):
        if active[b]:
            q, dq = work[b, Q, :n], work[b, V, :n]
            _sample_finite_difference(row, q, dq, history[b], inv_period_sq, ref[b], obs[b],
                                      q_log[b], dq_log[b])  # fmt: skip


@numba.njit(cache=True)
def sample_realistic_batch(k, row, work, acc_row, ref, obs, q_log, dq_log, noise_q, noise_dq,
                           count, fd, bd, history, inv_period, inv_period_sq, buffer, delay,
                           filt, alpha, active):  # noqa: ANN001, ANN201  # fmt: skip
    """Quantised, noisy, delayed, filtered sensing of every active run.

    ``buffer`` has as many slots as the longest delay of the batch plus one; a run with a
    shorter delay reads the sample written ``delay`` periods ago all the same.
    """
    n = obs.shape[2]
    for b in range(obs.shape[0]):
        if active[b]:
            _sample_realistic(
                k, row, work[b, Q, :n], work[b, V, :n], work[b, acc_row, :n], ref[b], obs[b],
                q_log[b], dq_log[b], noise_q[b], noise_dq[b], count[b], fd[b], bd[b],
                history[b], inv_period, inv_period_sq, buffer[b], delay[b], filt[b], alpha[b],
            )  # fmt: skip


@numba.njit(cache=True)
def apply_torque_batch(row, command, limit, obs, applied, u_cmd_log, u_log, saturated, active):  # noqa: ANN001, ANN201, E501
    """Clip every active run's command to its effort limits and log both."""
    for b in range(obs.shape[0]):
        if active[b]:
            apply_torque(row, command[b], limit[b], obs[b], applied[b], u_cmd_log[b], u_log[b],
                         saturated[b])  # fmt: skip


@numba.njit(cache=True)
def flag_bad_runs(q_log, dq_log, u_log, start, stop, max_velocity, active, flags):  # noqa: ANN001, ANN201
    """Set ``flags[b] = 1`` for each active run with a non-finite or runaway logged row.

    ``max_velocity`` holds each run's ``sim.max_velocity`` (rad/s).

    Rows ``start … stop − 1`` are checked, as by
    :func:`fcc_pin.loop.simulation.check_block`. Returns the number of flagged runs.
    """
    flagged = 0
    for b in range(q_log.shape[0]):
        flags[b] = 0
        if not active[b]:
            continue
        for r in range(start, stop):
            for i in range(q_log.shape[2]):
                v = dq_log[b, r, i]
                if (not math.isfinite(q_log[b, r, i]) or not math.isfinite(v)
                        or not math.isfinite(u_log[b, r, i]) or abs(v) > max_velocity[b]):
                    flags[b] = 1
            if flags[b]:
                flagged += 1
                break
    return flagged
