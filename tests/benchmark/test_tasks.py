"""The five tasks: valid configs on every arm, fitted to the limits, windows as stated."""

from __future__ import annotations

import numpy as np
import pytest

from fcc_pin.benchmark.tasks import OFFSET_RAD, TASKS, initial_offset, task_changes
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


@pytest.mark.parametrize("arm", ["paper-2dof", "z1"])
def test_seeds_start_off_the_reference_within_the_offset_and_the_limits(arm, robots):
    robot = robots[arm]
    starts = [np.array(initial_offset(seed, robot)["initial__q"]) for seed in range(3)]
    home = np.asarray(robot.home)
    for q0 in starts:
        assert np.all(np.abs(q0 - home) <= OFFSET_RAD + 1e-15)
        inside = np.minimum(robot.lower + 1e-3, home) - 1e-15
        assert np.all(q0 >= inside) and np.all(q0 <= np.maximum(robot.upper - 1e-3, home) + 1e-15)
    assert not np.array_equal(starts[0], starts[1])  # seeds differ
    assert np.array_equal(starts[2], np.array(initial_offset(2, robot)["initial__q"]))
    # every task starts at home: the offset is the start's distance from the reference
    config = RunConfig().with_(robot__name=arm, **task_changes("sine", arm, robot))
    q_ref, _, _ = resolve_run(config, robot).trajectory.evaluate(np.zeros(1))
    np.testing.assert_allclose(q_ref[0], home, atol=1e-12)
