"""The five benchmark tasks, as typed config changes fitted to each arm.

Every task keeps ``trajectory.limit_policy = "scale"`` (the default), so the run's
reference is fitted to the arm's position, velocity, effort and conditioning limits by
:func:`fcc_pin.loop.reference.make_run_reference`, exactly as the default reference is
(the resolved reference is written into each result's config).

=========== ===========================================================================
``sine``     the paper's reference 2·sin(0.5πt) rad on every joint (scaled to the arm)
``multisine`` one sine per joint at staggered frequencies 0.25·(1 + ½j) Hz, 1 rad:
             a band of 0.25–1.75 Hz across the joints (not a sum of sines per joint)
``hold``     a quintic point-to-point move (2 s) from home by (1, 0.5) rad on the paper's
             arm, 0.3 rad per joint elsewhere (inside the limits), then a hold; scored
             on the hold only — where FCC at η = 2000 chatters without friction
``reversal`` slow motion with frequent velocity reversals: 0.05·sin(2πt) rad (peak
             0.31 rad/s, a reversal every 0.5 s): stiction-dominated
``payload``  the paper's sine with a point mass attached to the last link mid-run
=========== ===========================================================================

Durations (s) and metric windows: full suite sine/multisine/payload 16 s (window: last
two slowest-joint periods = 8 s), hold 12 s (window the last 6 s, the hold), reversal
8 s (last 3 periods); ``quick`` halves each run and its window.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fcc_pin.errors import ConfigError

__all__ = ["OFFSET_RAD", "PAYLOAD_KG", "TASKS", "Task", "initial_offset", "task_changes"]


@dataclass(frozen=True)
class Task:
    """One task.

    Attributes:
        name: Its name.
        summary: One line for tables.
        duration: Full-suite run length (s); ``quick`` uses half.
    """

    name: str
    summary: str
    duration: float


TASKS: dict[str, Task] = {
    "sine": Task("sine", "paper's sine 2·sin(0.5πt) rad, fitted to the arm", 16.0),
    "multisine": Task("multisine", "one sine per joint, 0.25·(1+j/2) Hz", 16.0),
    "hold": Task("hold", "quintic move (2 s) then hold; scored on the hold", 12.0),
    "reversal": Task("reversal", "0.05·sin(2πt) rad: a velocity reversal every 0.5 s", 8.0),
    "payload": Task("payload", "paper's sine, point mass added mid-run", 16.0),
}
"""Task name → :class:`Task`."""

PAYLOAD_KG: dict[str, float] = {"paper-2dof": 10.0, "ur5": 3.0, "panda-gaz": 2.0}
"""Payload mass per arm (kg); others 1 kg."""

OFFSET_RAD = 0.01
"""Largest initial position offset per joint of an evaluation seed (rad)."""


def initial_offset(seed: int, robot: Any) -> dict[str, Any]:
    """The typed ``initial.q`` change of evaluation seed ``seed``: a seeded start off the reference.

    Every task's reference starts at the arm's home posture (sines have no offset and no
    phase, quintic moves start at home), so ``initial.q`` = home + δ with δ_j uniform in
    ±:data:`OFFSET_RAD` drawn from ``numpy.random.default_rng(seed)``, kept 1 mrad inside
    the joint limits; q̇(0) stays the reference's. With ideal sensing this offset is
    what the seeds change (the sensing noise is seeded by ``sim.seed`` too).
    """
    home = np.asarray(robot.home, dtype=float)
    delta = np.random.default_rng(seed).uniform(-OFFSET_RAD, OFFSET_RAD, home.shape[0])
    lower = np.asarray(robot.lower, dtype=float) + 1e-3
    upper = np.asarray(robot.upper, dtype=float) - 1e-3
    q0 = np.minimum(np.maximum(home + delta, np.minimum(lower, home)), np.maximum(upper, home))
    return {"initial__q": tuple(float(x) for x in q0)}


def _hold_target(arm: str, robot: Any) -> tuple[np.ndarray, np.ndarray]:
    home = np.asarray(robot.home, dtype=float)
    if arm == "paper-2dof":
        return home, home + np.array([1.0, 0.5])
    lower, upper = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
    margin = 0.1 * np.where(np.isfinite(upper - lower), upper - lower, 10.0)
    target = home + 0.3
    target = np.minimum(target, np.where(np.isfinite(upper), upper - margin, target))
    target = np.maximum(target, np.where(np.isfinite(lower), lower + margin, target))
    return home, target


def task_changes(task: str, arm: str, robot: Any, quick: bool = False) -> dict[str, Any]:
    """The typed changes (``cfg.with_(**changes)``) of ``task`` on ``arm``.

    Args:
        task: A key of :data:`TASKS`.
        arm: The arm's benchmark name.
        robot: The loaded :class:`~fcc_pin.model.robot.Robot` (home, limits, joints).
        quick: Half-length runs and windows.

    Raises:
        ConfigError: For an unknown task.
    """
    if task not in TASKS:
        raise ConfigError(f"--tasks {task!r}: unknown; expected some of {', '.join(TASKS)}")
    scale = 0.5 if quick else 1.0
    duration = TASKS[task].duration * scale
    n = int(robot.n_joints)
    if task in ("sine", "payload"):
        changes: dict[str, Any] = {"trajectory__kind": "sine", "trajectory__amplitude": 2.0,
                                   "trajectory__frequency": 0.25,
                                   "metrics__window_periods": 2.0 * scale}  # fmt: skip
        if task == "payload":
            changes["plant__payload__mass"] = PAYLOAD_KG.get(arm, 1.0)
            changes["plant__payload__time"] = duration / 2.0
    elif task == "multisine":
        freq = tuple(float(0.25 * (1.0 + 0.5 * j)) for j in range(n))
        changes = {"trajectory__kind": "sine", "trajectory__amplitude": 1.0,
                   "trajectory__frequency": freq,
                   "metrics__window_periods": 2.0 * scale}  # fmt: skip
    elif task == "hold":
        start, target = _hold_target(arm, robot)
        hold = duration - 2.0 - duration / 2.0
        changes = {
            "trajectory__kind": "quintic",
            "trajectory__waypoints": (tuple(map(float, start)), tuple(map(float, target)),
                                      tuple(map(float, target))),
            "trajectory__segment_time": (2.0, hold), "metrics__window_periods": 1.0,
        }  # fmt: skip
        # the motion's duration is 2 + hold = duration / 2: the window is the last half
    else:  # reversal
        changes = {"trajectory__kind": "sine", "trajectory__amplitude": 0.05,
                   "trajectory__frequency": 1.0,
                   "metrics__window_periods": 3.0 * scale}  # fmt: skip
    changes["sim__duration"] = duration
    return changes
