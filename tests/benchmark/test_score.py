"""Scoring math: normalised error, chattering above the ideal torque, failures kept."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fcc_pin.benchmark.score import ideal_torque_variation, reference_range, score_run
from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.model.robot import load_robot
from fcc_pin.runs import Metrics, RunOutcome

LABELS = {"controller": "tdc", "arm": "paper-2dof", "task": "sine", "friction": "none",
          "sensing": "ideal", "seed": 0}  # fmt: skip


@pytest.fixture(scope="module")
def arm():
    return load_robot("paper-2dof")


def test_reference_range_of_a_sine_is_twice_the_amplitude(arm):
    config = RunConfig().with_(trajectory__amplitude=(2.0, 0.5), sim__duration=4.0)
    assert np.allclose(reference_range(config, 2), [4.0, 1.0], atol=1e-4)


def test_a_hold_has_no_ideal_torque_variation(arm):
    target = (1.0, 0.5)
    config = RunConfig().with_(trajectory__kind="quintic", trajectory__segment_time=(2.0, 4.0),
                               trajectory__waypoints=((0.0, 0.0), target, target),
                               sim__duration=6.0)  # fmt: skip
    hold = ideal_torque_variation(config, arm, (3.0, 5.0))
    move = ideal_torque_variation(config, arm, (0.0, 2.0))
    assert np.all(hold == 0.0) and np.all(move > 0.0)


def test_ideal_variation_of_a_slow_sine_matches_its_derivative(arm):
    # no friction, paper arm: τ* smooth, so mean|Δτ*| ≈ L · mean|dτ*/dt| over a period
    config = RunConfig().with_(trajectory__amplitude=0.1, sim__duration=4.0)
    var = ideal_torque_variation(config, arm, (0.0, 4.0))
    L = config.sim.period
    t = np.arange(0.0, 4.0, 1e-4)
    import pinocchio as pin

    from fcc_pin.loop.trajectory import make_trajectory

    q, dq, ddq = make_trajectory(config.trajectory, 2).evaluate(t)
    data = arm.model.createData()
    tau = np.array([pin.rnea(arm.model, data, q[k], dq[k], ddq[k]) for k in range(len(t))])
    rate = np.mean(np.abs(np.diff(tau, axis=0)), axis=0) / 1e-4
    assert np.allclose(var, rate * L, rtol=2e-3)


def outcome(config, rms, du, max_u=(10.0, 10.0), saturation=(0, 3)):
    m = Metrics(MAV=[2 * r for r in rms], RMS=list(rms), Var=[r * r for r in rms],
                max_u=list(max_u), mean_du=list(du), window=(12.0, 16.0))  # fmt: skip
    return RunOutcome(m, saturation=saturation, status="ok", config=config_to_dict(config))


def test_score_numbers(arm):
    config = RunConfig().with_(trajectory__amplitude=2.0, sim__duration=16.0)
    ideal = ideal_torque_variation(config, arm, (12.0, 16.0))
    o = outcome(config, rms=(1e-3, 3e-3), du=tuple(ideal + [1.0, 3.0]), max_u=(500.0, 1000.0))
    sc = score_run(o, LABELS, arm, {})
    assert math.isclose(sc.nerr, 2e-3 / 4.0, rel_tol=1e-4)  # mean RMS / mean range (4 rad)
    assert math.isclose(sc.chatter, 2.0, rel_tol=1e-9)  # mean excess over τ*
    assert math.isclose(sc.chatter_rel, 2.0 / 2000.0, rel_tol=1e-9)
    assert sc.peak == 0.5 and sc.clipped == 3 and sc.ok


def test_chattering_below_the_ideal_counts_as_zero(arm):
    config = RunConfig().with_(sim__duration=16.0)
    sc = score_run(outcome(config, (1e-3, 1e-3), (0.0, 0.0)), LABELS, arm)
    assert sc.chatter == 0.0


def test_a_failed_run_is_kept_with_its_message(arm):
    o = RunOutcome(None, saturation=(5, 0), status="diverged", diverged_at=1.5,
                   message="diverged at t = 1.5 s", config={})  # fmt: skip
    sc = score_run(o, LABELS, arm)
    assert not sc.ok and sc.status == "diverged" and "1.5" in sc.error and sc.clipped == 5
    assert sc.to_json()["nerr"] is None
