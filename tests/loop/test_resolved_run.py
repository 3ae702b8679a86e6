"""A run is resolved once: friction, reference, M̄ and log_every built from the config as given.

The config a result records must stay what the two dotted round trips of the old
``resolve()`` wrote (its ``config.json`` is how a run is repeated), so the reference
here is that old rewrite: the reference's keys and M̄ through ``apply_overrides``, then
``sim.log_every``.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from fcc_pin import ConfigError, FccPinWarning, simulate
from fcc_pin.config import apply_overrides, config_from_dict, config_to_dict, load_config
from fcc_pin.loop.memory import resolve_log_every
from fcc_pin.loop.reference import make_run_reference
from fcc_pin.loop.simulation import PAPER_MBAR, make_plant, prepare_run, resolve, resolve_run
from fcc_pin.plant.friction import JointFriction


def old_round_trip(config, changes: dict) -> object:  # noqa: ANN001
    overrides = [f"{k}={'none' if v is None else json.dumps(v)}" for k, v in changes.items()]
    return config_from_dict(apply_overrides(config_to_dict(config), overrides))


def old_recorded_config(config, robot):  # noqa: ANN001, ANN201
    """What ``prepare_run`` recorded before the resolved run (paper arm: M̄ auto = 0.15)."""
    friction = JointFriction.from_config(config.plant.friction, robot.n_joints,
                                         robot.effort_limit, robot.velocity_limit)  # fmt: skip
    trajectory, _ = make_run_reference(config.trajectory, robot, config.sim.duration, friction)
    changes = {f"trajectory.{k}": v for k, v in trajectory.to_config().items()}
    mbar = getattr(config.controller, "mbar", None)
    if mbar == "auto":
        changes["controller.mbar"] = PAPER_MBAR
    resolved = old_round_trip(config, changes)
    return old_round_trip(resolved, {"sim.log_every": resolve_log_every(resolved, robot.n_joints)})


CASES = {
    "fcc, M̄ auto": [],
    "tdc, M̄ given per joint": ["controller.name=tdc", "controller.mbar=[0.1, 0.12]"],
    "ntsm (no M̄)": ["controller.name=ntsm"],
    "quintic": ["trajectory.kind=quintic", "trajectory.waypoints=[[0, 0], [0.5, -0.2]]",
                "trajectory.segment_time=0.05"],
    "log_every given": ["sim.log_every=7", "plant.friction.fv=[50, 20]"],
    "offset and phase": ["trajectory.offset=[0.1, -0.1]", "trajectory.phase=0.3"],
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_result_records_the_config_the_old_rewrite_wrote(paper_robot, case):
    config = load_config(None, ["sim.duration=0.05", *CASES[case]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FccPinWarning)
        result = simulate(config, robot=paper_robot)
        expected = old_recorded_config(config, paper_robot)
    assert result.config == expected
    assert json.dumps(config_to_dict(result.config)) == json.dumps(config_to_dict(expected))
    assert isinstance(result.config.sim.log_every, int) and result.log_every == (
        result.config.sim.log_every
    )


def test_prepare_run_builds_each_piece_once_from_the_config_as_given(paper_robot):
    config = load_config(None, ["sim.duration=0.05", "plant.friction.fv=50",
                                "plant.friction.fc=[50, 20]"])  # fmt: skip
    run = prepare_run(config, paper_robot)
    assert run.config is config and run.resolved.config is config  # never rewritten
    assert run.plant.friction is run.resolved.friction  # the plant got the built law
    np.testing.assert_array_equal(run.resolved.friction.fc, [50.0, 20.0])
    assert run.resolved.mbar == PAPER_MBAR and run.resolved.result_config.controller.mbar == 0.15
    assert run.controller.gains.mbar.tolist() == [0.15, 0.15]  # the controller has M̄ resolved
    assert run.resolved.result_config is run.resolved.result_config  # built once


def test_resolve_makes_the_reference_and_mbar_explicit_but_keeps_log_every(paper_robot):
    config = load_config(None, ["sim.duration=0.05"])
    resolved, trajectory = resolve(config, paper_robot)
    run = resolve_run(config, paper_robot)
    assert resolved.sim.log_every == "auto" and resolved.controller.mbar == PAPER_MBAR
    assert resolved.trajectory.amplitude == (2.0, 2.0)
    assert resolved == run.result_config.with_(sim__log_every="auto")
    assert trajectory.to_config() == run.trajectory.to_config()


def test_make_plant_uses_the_friction_it_is_given(paper_robot):
    config = load_config(None, ["sim.duration=0.05"])
    friction = JointFriction.from_config(config.with_(plant__friction__fv=9.0).plant.friction,
                                         2, paper_robot.effort_limit, paper_robot.velocity_limit)
    plant = make_plant(config, paper_robot, friction)
    assert plant.friction is friction


def test_a_run_shorter_than_three_periods_is_refused_before_anything_is_built(paper_robot):
    with pytest.raises(ConfigError, match=r"^sim.duration = 0.002 s: expected at least 3 periods"):
        resolve_run(load_config(None, ["sim.duration=0.002"]), paper_robot)
