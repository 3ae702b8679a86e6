"""Many plants of one robot advanced together: one batched Pinocchio call per sub-step.

A :class:`BatchPlant` takes B :class:`~fcc_pin.plant.plant.Plant` objects of the same
robot, integrator, period and sub-steps (their friction, external torque, disturbance
table and state may all differ) and advances them one control period at a time:

- ``semi-implicit-euler`` (also with LuGre): one ``pinocchio.abaInParallel`` over the B
  states per sub-step, then one compiled kernel; ``rk4``: one per stage. A single
  :class:`~fcc_pin.plant.plant.Plant` runs the same batched ABA over one column.
- ``sticking``: Pinocchio has no batched CRBA, so each run's ``crba`` and
  ``nonLinearEffects`` are called from Python into its own ``Data`` (the kernel reads
  ``data.M`` and ``data.nle`` in place), then one compiled kernel runs every run's
  sticking sub-step. Measured alternatives: M from n + 1 batched RNEA columns
  (M·e_i = RNEA(q, q̇, e_i) − RNEA(q, q̇, 0)) costs 1.1 µs per run and sub-step on the
  paper's arm against 0.9 µs for CRBA + NLE, and 7 µs against 1.9 µs on UR5; M⁻¹ from
  n + 1 batched ABA columns costs more still (0.66 µs per column on the paper's arm).

The friction laws (Coulomb, Stribeck, LuGre, cogging, sigmoid) are the compiled functions
of :mod:`fcc_pin.plant.friction`, inlined into these kernels. numba's cache keys a kernel
on *this* file only, not on the functions it calls from other files: a change of a law
in ``friction.py`` or ``integrators.py`` must also touch this file (or clear
``__pycache__``), or a stale cached kernel keeps the old law.

Each run's arithmetic is exactly the single plant's, on its own slice of the stacked
arrays, so a run's trajectory is bit for bit the same alone, in any batch, at any
batch size and with any number of threads. Runs whose ``active`` flag is 0 are skipped.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np
import pinocchio as pin
from numba import types
from numba.extending import intrinsic

from fcc_pin.plant import integrators as kern
from fcc_pin.plant.friction import friction_torque, lugre_advance, lugre_torque
from fcc_pin.plant.plant import Plant

BATCHED_INTEGRATORS: tuple[str, ...] = ("sticking", "semi-implicit-euler", "rk4")
"""Integrators with a batched path."""


def unbatchable_reason(plant: Plant) -> str | None:
    """Why ``plant`` cannot join a batch (``None`` when it can)."""
    if not isinstance(plant, Plant):
        return f"engine {type(plant).__name__} has no batched path"
    if plant.integrator not in BATCHED_INTEGRATORS:
        return f"integrator {plant.integrator!r} has no batched path"
    if plant.payload is not None:
        return "a payload change edits the run's own model"
    if plant.integrator != "sticking" and plant.acceleration_definition == "end-of-period":
        return "end-of-period acceleration of an explicit integrator needs one more ABA"
    return None


def batch_key(plant: Plant) -> tuple:
    """Plants with equal keys can share a batch."""
    return (plant.integrator, plant.period, plant.substeps, plant.friction.model,
            plant.acceleration_definition)  # fmt: skip


@intrinsic
def _as_pointer(typingctx, address):  # noqa: ANN001, ANN202, ARG001
    """The ``float64*`` at integer ``address`` (compiled code only)."""
    signature = types.CPointer(types.float64)(types.intp)

    def codegen(context, builder, sig, args):  # noqa: ANN001, ANN202, ARG001
        return builder.inttoptr(args[0], context.get_value_type(sig.return_type))

    return signature, codegen


@numba.njit(cache=True)
def _sticking_batch(work, addresses, p, ext, u, j, active):  # noqa: ANN001, ANN202
    """Sub-step ``j`` of every active run from its ``data.M`` and ``data.nle`` in place.

    ``addresses[b]`` holds the addresses of run b's Pinocchio ``data.M`` (n × n,
    column-major) and ``data.nle`` (n): views of them cost no copy and, unlike a typed
    list of arrays, nothing to unbox per call.
    """
    n = u.shape[1]
    for b in range(work.shape[0]):
        if not active[b]:
            continue
        for i in range(n):
            work[b, kern.DRIVE, i] = u[b, i] + ext[b, j, i]
        M = numba.farray(_as_pointer(addresses[b, 0]), (n, n))
        effects = numba.carray(_as_pointer(addresses[b, 1]), (n,))
        kern.sticking_substep(work[b], M, effects, p[b])


@numba.njit(cache=True)
def _drive_batch(work, p, ext, u, j, lugre, cols_q, cols_v, tau, active):  # noqa: ANN001, ANN202
    """τ = u + ext_j − F(q, q̇) of every active run, and its state into the ABA columns."""
    n = tau.shape[1]
    for b in range(work.shape[0]):
        if not active[b]:
            continue
        for i in range(n):
            q, v = work[b, kern.Q, i], work[b, kern.V, i]
            if lugre:
                f = lugre_torque(q, v, work[b, kern.LUGRE_Z, i], p[b], i)
            else:
                f = friction_torque(q, v, p[b], i)
            tau[b, i] = u[b, i] + ext[b, j, i] - f
            cols_q[b, i] = q
            cols_v[b, i] = v


@numba.njit(cache=True)
def _semi_implicit_batch(work, acc, h, p, lugre, active):  # noqa: ANN001, ANN202
    """q̇ ← q̇ + h·q̈, q ← q + h·q̇ (and LuGre's z exactly over h) for every active run."""
    n = acc.shape[1]
    for b in range(work.shape[0]):
        if not active[b]:
            continue
        for i in range(n):
            work[b, kern.V, i] += h * acc[b, i]
            work[b, kern.Q, i] += h * work[b, kern.V, i]
            if lugre:
                z = work[b, kern.LUGRE_Z, i]
                work[b, kern.LUGRE_Z, i] = lugre_advance(work[b, kern.V, i], z, h, p[b], i)


@numba.njit(cache=True)
def _rk4_stage_batch(stage, work, acc, h, qs, vs, qacc, vacc, u, ext, j, p, tau, cols_q, cols_v,
                     active):  # noqa: ANN001, ANN202  # fmt: skip
    """RK4 stage ``stage`` (0: first, 1: second, 2: third, 3: combine) of every active run.

    Stages 0–2 leave the next stage's state in the ABA columns.
    """
    n = acc.shape[1]
    for b in range(work.shape[0]):
        if not active[b]:
            continue
        q, v, e = work[b, kern.Q, :n], work[b, kern.V, :n], ext[b, j]
        if stage == 0:
            kern.rk4_first_stage(q, v, acc[b], 0.5 * h, qs[b], vs[b], qacc[b], vacc[b], u[b], e,
                                 p[b], tau[b])  # fmt: skip
        elif stage < 3:
            c = 0.5 * h if stage == 1 else h
            kern.rk4_next_stage(q, v, acc[b], c, qs[b], vs[b], qacc[b], vacc[b], u[b], e, p[b],
                                tau[b])  # fmt: skip
        else:
            kern.rk4_final(q, v, acc[b], h, vs[b], qacc[b], vacc[b], u[b], e, p[b], tau[b])
            continue
        for i in range(n):
            cols_q[b, i] = qs[b, i]
            cols_v[b, i] = vs[b, i]


@numba.njit(cache=True)
def _period_start(work, active):  # noqa: ANN001, ANN202
    """Remember q̇ at the start of the period (row ``V0``) of every active run."""
    for b in range(work.shape[0]):
        if active[b]:
            for i in range(work.shape[2]):
                work[b, kern.V0, i] = work[b, kern.V, i]


@numba.njit(cache=True)
def _period_mean(work, inv_period, n, active):  # noqa: ANN001, ANN202
    """(q̇_end − q̇_start)·(1/L) into row ``MEAN_ACC`` of every active run."""
    for b in range(work.shape[0]):
        if active[b]:
            for i in range(n):
                work[b, kern.MEAN_ACC, i] = (work[b, kern.V, i] - work[b, kern.V0, i]) * inv_period


def _data_addresses(data: pin.Data, n: int) -> tuple[int, int]:
    """Addresses of ``data.M`` and ``data.nle``, which CRBA and NLE update in place.

    The plant keeps ``data`` alive for as long as the addresses are used.
    """
    M, effects = data.M, data.nle
    if M.shape != (n, n) or not M.flags.f_contiguous or not effects.flags.c_contiguous:
        raise ValueError("Pinocchio's data.M / data.nle are not contiguous n × n / n arrays")
    return M.ctypes.data, effects.ctypes.data


class BatchPlant:
    """B plants of one robot, advanced together.

    Args:
        plants: The plants, reset to their initial states; they must share the robot
            model and :func:`batch_key`, and :func:`unbatchable_reason` must be ``None``
            for each.
        threads: Threads of Pinocchio's batched calls.

    Attributes:
        work: Stacked work arrays ``(B, rows, cols)`` (see
            :func:`~fcc_pin.plant.integrators.sticking_work`): rows ``Q``/``V`` hold each
            run's state (rad, rad/s).
        q: ``(B, n)`` view of the positions (rad).
        dq: ``(B, n)`` view of the velocities (rad/s).
        acceleration: ``(B, n)`` view: each run's acceleration of the last period by its
            plant's definition (rad/s²).
        k: Periods advanced.
    """

    def __init__(self, plants: Sequence[Plant], threads: int = 1) -> None:
        first = plants[0]
        for plant in plants:
            reason = unbatchable_reason(plant)
            if reason is not None:
                raise ValueError(f"plant cannot join a batch: {reason}")
            if batch_key(plant) != batch_key(first):
                raise ValueError("plants of one batch must share integrator, period, sub-steps")
        n, size = first.robot.n_joints, len(plants)
        self.n, self.size, self.threads = n, size, int(threads)
        self.substeps, self.h, self.period = first.substeps, first.h, first.period
        self.sticking = first.integrator == "sticking"
        self.rk4 = first.integrator == "rk4"
        self._rk4 = tuple(np.zeros((size, n)) for _ in range(4))  # qs, vs, Σq̇, Σq̈
        self.lugre = first.friction.model == "lugre"
        self.work = np.ascontiguousarray(np.stack([plant._work for plant in plants]))
        self.p = np.ascontiguousarray(np.stack([plant._p for plant in plants]))
        self.ext = np.empty((size, self.substeps, n))
        self._tables: list[tuple[int, np.ndarray]] = []
        for b, plant in enumerate(plants):
            if plant._table is None:
                self.ext[b] = plant._ext[None, :]
            else:
                self._tables.append((b, plant._table))
        self.q, self.dq = self.work[:, kern.Q, :n], self.work[:, kern.V, :n]
        row = kern.MEAN_ACC
        if self.sticking and first.acceleration_definition == "end-of-period":
            row = kern.LAST_ACC
        self.acceleration_row = row
        self.acceleration = self.work[:, row, :n]
        self._pool = pin.ModelPool(first.model, max(1, self.threads))
        self._cols_q = np.empty((size, 1, n))
        self._cols_v = np.empty((size, 1, n))
        self._cols_out = np.zeros((size, 1, n))  # q̈
        self._cols_in = np.zeros((size, 1, n))  # τ
        columns = (self._cols_q, self._cols_v, self._cols_in, self._cols_out)
        self._pin_args = tuple(a.reshape(size, n).T for a in columns)
        self._columns = tuple(a[:, 0] for a in columns)  # (B, n) views: q, q̇, τ, q̈
        self._models = [plant.model for plant in plants]
        self._datas = [plant.data for plant in plants]
        self._addresses = np.array([_data_addresses(d, n) for d in self._datas], dtype=np.intp)
        self._states = [(self.q[b], self.dq[b]) for b in range(size)]
        self._running = list(range(size))
        self.k = 0

    def stop(self, b: int) -> None:
        """Stop advancing run ``b`` (set ``active[b] = 0`` in the array passed to advance)."""
        if b in self._running:
            self._running.remove(b)

    def advance(self, u: np.ndarray, active: np.ndarray) -> None:
        """Integrate one control period of every active run holding torques ``u`` (B, n).

        ``active[b]`` must be 0 exactly for the runs given to :meth:`stop`.
        """
        for b, table in self._tables:
            self.ext[b] = table[self.k]
        work, p, ext, threads, pool = self.work, self.p, self.ext, self.threads, self._pool
        if self.sticking:
            crba, nle, step = pin.crba, pin.nonLinearEffects, _sticking_batch
            models, datas, states = self._models, self._datas, self._states
            for j in range(self.substeps):
                for b in self._running:
                    q, v = states[b]
                    crba(models[b], datas[b], q)
                    nle(models[b], datas[b], q, v)
                step(work, self._addresses, p, ext, u, j, active)
        elif self.rk4:
            self._advance_rk4(u, active)
        else:
            q_in, v_in, a_in, out = self._pin_args
            aba, drive, step = pin.abaInParallel, _drive_batch, _semi_implicit_batch
            (cq, cv, tau, acc), h, lugre = self._columns, self.h, self.lugre
            _period_start(work, active)
            for j in range(self.substeps):
                drive(work, p, ext, u, j, lugre, cq, cv, tau, active)
                aba(threads, pool, q_in, v_in, a_in, out)
                step(work, acc, h, p, lugre, active)
            _period_mean(work, 1.0 / self.period, self.n, active)
        self.k += 1

    def _advance_rk4(self, u: np.ndarray, active: np.ndarray) -> None:
        work, p, ext, threads, pool, h = self.work, self.p, self.ext, self.threads, self._pool, \
            self.h  # fmt: skip
        q_in, v_in, a_in, out = self._pin_args
        cq, cv, tau, acc = self._columns
        qs, vs, qacc, vacc = self._rk4
        aba, stage = pin.abaInParallel, _rk4_stage_batch
        _period_start(work, active)
        for j in range(self.substeps):
            _drive_batch(work, p, ext, u, j, False, cq, cv, tau, active)
            for s in range(4):
                aba(threads, pool, q_in, v_in, a_in, out)
                stage(s, work, acc, h, qs, vs, qacc, vacc, u, ext, j, p, tau, cq, cv, active)
        _period_mean(work, 1.0 / self.period, self.n, active)
