"""The five tasks: valid configs on every arm, fitted to the limits, windows as stated."""

from __future__ import annotations

import numpy as np
import pytest

from fcc_pin.benchmark.tasks import TASKS, task_changes
from fcc_pin.config import RunConfig
from fcc_pin.errors import ConfigError
from fcc_pin.loop.simulation import resolve_run
from fcc_pin.model.robot import load_robot


@pytest.fixture(scope="module")
def robots():
    return {a: load_robot(a) for a in ("paper-2dof", "z1")}


@pytest.mark.parametrize("task", list(TASKS))
@pytest.mark.parametrize("arm", ["paper-2dof", "z1"])
def test_every_task_resolves_within_the_arms_limits(task, arm, robots):
    robot = robots[arm]
    config = RunConfig().with_(robot__name=arm, **task_changes(task, arm, robot))
    resolved = resolve_run(config, robot)
    t = np.arange(0.0, config.sim.duration, 0.01)
    q, dq, _ = resolved.trajectory.evaluate(t)
    assert np.all(q >= robot.lower - 1e-9) and np.all(q <= robot.upper + 1e-9)
    assert np.all(np.abs(dq) <= robot.velocity_limit + 1e-9)
    start = config.sim.duration - resolved.window * config.sim.period  # window: samples
    assert 0.0 < start < config.sim.duration


def test_hold_is_the_design_move_on_the_paper_arm_and_scored_on_the_hold(robots):
    changes = task_changes("hold", "paper-2dof", robots["paper-2dof"])
    assert changes["trajectory__waypoints"][1] == (1.0, 0.5)
    config = RunConfig().with_(**changes)
    resolved = resolve_run(config, robots["paper-2dof"])
    start = config.sim.duration - resolved.window * config.sim.period
    assert start == pytest.approx(6.0, abs=2e-3)  # the last half: the move ends at 2 s


def test_quick_halves_the_run(robots):
    full = task_changes("sine", "paper-2dof", robots["paper-2dof"])
    quick = task_changes("sine", "paper-2dof", robots["paper-2dof"], quick=True)
    assert quick["sim__duration"] == full["sim__duration"] / 2


def test_payload_is_attached_mid_run(robots):
    c = task_changes("payload", "paper-2dof", robots["paper-2dof"])
    assert c["plant__payload__time"] == c["sim__duration"] / 2 and c["plant__payload__mass"] > 0


def test_unknown_task(robots):
    with pytest.raises(ConfigError, match="expected some of sine"):
        task_changes("walk", "paper-2dof", robots["paper-2dof"])
