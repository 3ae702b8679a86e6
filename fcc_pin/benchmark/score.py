"""Per-run scores of the benchmark, comparable across arms and tasks.

For a run with metrics (RMS, MAV, Var, max|u|, mean|Δu| per joint over its metrics
window, see :mod:`fcc_pin.runs.metrics`):

- **normalised error** ``nerr`` = mean over joints of RMS_j divided by the mean over
  joints of the reference's range max q_d,j − min q_d,j over the whole run (rad/rad):
  the tracking error as a fraction of the motion the task asks for. The range is taken
  over the run, not the window, so a hold (a constant reference in its window) is
  normalised by the move that led to it.
- **chattering** ``chatter`` = mean over joints of max(0, TV(u_j) − TV(τ*_j)) / samples
  (N·m per sample) over the window: the total variation of the command in excess of
  that of the ideal inverse-dynamics torque τ* = RNEA(q_d, q̇_d, q̈_d) + F(q_d, q̇_d)
  along the (resolved) task, sampled at the control period. TV(u)/samples is the run's
  mean|Δu| metric. ``chatter_rel`` divides it by the mean effort limit (1/sample).
- **peak effort** ``peak`` = max over joints of max|u_j| / effort limit_j.
- **clipped** = samples clipped at the effort limit (whole run, all joints).
- a diverged or failed run keeps its row with ``status`` and ``error``, and no numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from fcc_pin.config import config_from_dict
from fcc_pin.loop.trajectory import make_trajectory
from fcc_pin.plant.friction import JointFriction
from fcc_pin.runs import RunOutcome

__all__ = ["Score", "ideal_torque_variation", "reference_range", "score_run"]


@dataclass(frozen=True)
class Score:
    """The scores of one benchmark run (see the module for the definitions)."""

    controller: str
    arm: str
    task: str
    friction: str
    sensing: str
    seed: int
    status: str
    nerr: float = math.nan
    rms: float = math.nan
    mav: float = math.nan
    var: float = math.nan
    chatter: float = math.nan
    chatter_rel: float = math.nan
    mean_du: float = math.nan
    peak: float = math.nan
    clipped: int = 0
    error: str = ""

    @property
    def ok(self) -> bool:
        """Whether the run finished with metrics."""
        return self.status == "ok" and math.isfinite(self.nerr)

    def to_json(self) -> dict[str, Any]:
        """Plain dict (non-finite numbers as ``None``)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in asdict(self).items()}  # fmt: skip


def reference_range(config: Any, n_joints: int) -> np.ndarray:
    """Max − min of the resolved reference over the run, per joint (rad)."""
    trajectory = make_trajectory(config.trajectory, n_joints)
    t = np.arange(0.0, config.sim.duration, config.sim.period)
    q, _, _ = trajectory.evaluate(t)
    return np.ptp(q, axis=0)


def ideal_torque_variation(config: Any, robot: Any, window: tuple[float, float]) -> np.ndarray:
    """Mean |Δτ*_j| per sample over ``window`` (N·m), τ* = RNEA + F along the reference.

    Args:
        config: The run's resolved :class:`~fcc_pin.config.RunConfig`.
        robot: Its loaded robot.
        window: (start, stop) of the metrics window (s).
    """
    import pinocchio as pin

    n = robot.n_joints
    trajectory = make_trajectory(config.trajectory, n)
    t = np.arange(window[0], window[1] + 0.5 * config.sim.period, config.sim.period)
    q, dq, ddq = trajectory.evaluate(t)
    friction = JointFriction.from_config(config.plant.friction, n, robot.effort_limit,
                                         robot.velocity_limit, robot.name)  # fmt: skip
    model = robot.model
    data = model.createData()
    tau = np.empty((t.shape[0], n))
    for k in range(t.shape[0]):
        tau[k] = pin.rnea(model, data, q[k], dq[k], ddq[k]) + friction.torque(q[k], dq[k])
    if tau.shape[0] < 2:
        return np.zeros(n)
    return np.mean(np.abs(np.diff(tau, axis=0)), axis=0)


def score_run(
    outcome: RunOutcome,
    labels: Mapping[str, Any],
    robot: Any,
    cache: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> Score:
    """Score one outcome.

    Args:
        outcome: The run's outcome (its ``config`` is the resolved config).
        labels: ``controller``, ``arm``, ``task``, ``friction``, ``sensing``, ``seed``.
        robot: The arm's loaded robot (limits, model).
        cache: Reused (range, τ* variation) per reference, keyed by its config text.
    """
    head = {k: labels[k] for k in ("controller", "arm", "task", "friction", "sensing", "seed")}
    if outcome.metrics is None:
        return Score(**head, status=str(outcome.status), clipped=int(sum(outcome.saturation)),
                     error=outcome.text)  # fmt: skip
    m = outcome.metrics
    config = config_from_dict(outcome.config)
    key = repr((outcome.config.get("trajectory"), outcome.config.get("plant"),
                outcome.config.get("sim", {}).get("duration"), m.window))  # fmt: skip
    if cache is not None and key in cache:
        span, ideal = cache[key]
    else:
        span = reference_range(config, robot.n_joints)
        ideal = ideal_torque_variation(config, robot, m.window)
        if cache is not None:
            cache[key] = (span, ideal)
    rms, du = np.asarray(m.RMS), np.asarray(m.mean_du)
    effort = np.asarray(robot.effort_limit, dtype=float)
    chatter = float(np.mean(np.maximum(du - ideal, 0.0)))
    scale = float(np.mean(span))
    return Score(
        **head, status="ok",
        nerr=float(np.mean(rms)) / scale if scale > 0 else math.nan,
        rms=float(np.mean(rms)), mav=float(np.max(m.MAV)), var=float(np.mean(m.Var)),
        chatter=chatter, chatter_rel=chatter / float(np.mean(effort)),
        mean_du=float(np.mean(du)), peak=float(np.max(np.asarray(m.max_u) / effort)),
        clipped=int(sum(outcome.saturation)),
    )  # fmt: skip
