"""Every manipulator of example-robot-data with defaults alone (issue 9).

Continuous joints are unbounded angles (identical dynamics, a reference through ±π
tracks without a 2π jump), grippers are locked, a free-flyer under an arm is welded,
``robot.tip`` picks one chain of a tree, and the default reference respects the effort
limits. The parametrised run is FCC with defaults for 3 s (sticking, L = 1 ms, 10
sub-steps), metrics over its last second.
"""

import warnings

import numpy as np
import pinocchio as pin
import pytest

import fcc_pin
from fcc_pin import compute_metrics, load_config, load_robot
from fcc_pin.errors import FccPinWarning, RobotLoadError
from fcc_pin.loop.reference import make_run_reference
from fcc_pin.model.continuous import angle_configuration, with_revolute_angles
from fcc_pin.plant.friction import JointFriction

from erd_arms import ERD_ARMS, arm_changes

DURATION = 3.0
_TIAGO = ("FCC with defaults saturates arm_5_joint (3 N·m) and/or arm_2_joint (39 N·m) "
          "for 14–36 samples in 3 s while tracking to < 3e-4 rad RMS; TDC and "
          "tiago_no_hand do not saturate: open")
KNOWN_FAILURES: dict[str, str] = {"tiago": _TIAGO, "tiago_dual": _TIAGO, "tiago_pro": _TIAGO}
"""Arms that do not meet the bar with defaults, with the measured reason."""


def _load(name, **kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = load_robot(name, **kwargs)
    notes = [str(w.message) for w in caught if issubclass(w.category, FccPinWarning)]
    return robot, [n for n in notes if "inertia" not in n and "principal moments" not in n]


def test_continuous_joints_have_the_same_dynamics_as_cos_sin():
    import example_robot_data as erd

    full = erd.load("kinova").model
    model, continuous = with_revolute_angles(full)
    assert model.nq == model.nv == 6 and continuous.tolist() == [1, 0, 0, 1, 0, 1]
    assert np.all(np.isinf(model.lowerPositionLimit[continuous]))
    rng = np.random.default_rng(1)
    d_full, d_new = full.createData(), model.createData()
    for _ in range(5):
        q_full = pin.randomConfiguration(full, -np.ones(full.nq), np.ones(full.nq))
        theta = angle_configuration(full, q_full)
        v, tau = rng.normal(size=6), rng.normal(size=6)
        np.testing.assert_allclose(pin.aba(model, d_new, theta, v, tau),
                                   pin.aba(full, d_full, q_full, v, tau), atol=1e-9)
        np.testing.assert_allclose(pin.crba(model, d_new, theta), pin.crba(full, d_full, q_full),
                                   atol=1e-12)  # fmt: skip
        pin.framesForwardKinematics(model, d_new, theta)  # what the viewer draws
        pin.framesForwardKinematics(full, d_full, q_full)
        for f in range(full.nframes):
            np.testing.assert_allclose(d_new.oMf[f].homogeneous, d_full.oMf[f].homogeneous,
                                       atol=1e-12)  # fmt: skip


def test_viewer_plays_a_continuous_joint_through_pi(tmp_path):
    from fcc_pin import viz

    robot, _ = _load("double_pendulum_continuous")
    t = np.linspace(0.0, 1.0, 11)
    q = np.stack([np.linspace(2.5, 4.0, 11), np.zeros(11)], axis=1)  # crosses +π
    path = viz.export_html(robot, t, q, q, path=tmp_path / "continuous.html")
    assert path.stat().st_size > 100_000


def test_reference_through_pi_tracks_without_a_2pi_jump():
    robot, notes = _load("double_pendulum_continuous")
    assert robot.continuous == (True, True) and notes == []
    config = load_config(None, [
        "robot.name=double_pendulum_continuous", "trajectory.offset=[3.0, -3.0]",
        "trajectory.amplitude=0.5", "sim.duration=4", "metrics.window_periods=0.25",
    ])  # fmt: skip
    result = fcc_pin.simulate(config, robot=robot)
    assert result.q_des[:, 0].max() > np.pi and result.q_des[:, 1].min() < -np.pi
    assert np.abs(np.diff(result.q, axis=0)).max() < 0.01  # continuous: no 2π jump
    assert np.abs(result.error).max() < 1e-2
    beyond = result.q_des[:, 0] > np.pi + 0.2
    assert np.all(result.q[beyond, 0] > np.pi)  # an unbounded angle, not wrapped back
    assert result.saturation_count.sum() == 0


def test_panda_locks_its_fingers_with_one_warning():
    robot, notes = _load("panda")
    assert robot.n_joints == 7 and robot.joint_names[-1] == "panda_joint7"
    assert len(notes) == 1
    assert "panda_finger_joint1, panda_finger_joint2" in notes[0]
    assert "robot.locked_joints" in notes[0]


@pytest.mark.slow
def test_baxter_tip_picks_one_arm_and_without_a_tip_lists_candidates():
    robot, notes = _load("baxter", tip="left_w2")
    assert robot.n_joints == 7 and all(n.startswith("left_") for n in robot.joint_names)
    assert len(notes) == 1 and "head_pan" in notes[0]
    ee = robot.model.frames[robot.model.getFrameId(robot.end_effector_frame)]
    assert ee.parentJoint == robot.model.njoints - 1  # the trail follows the left hand
    with pytest.raises(RobotLoadError, match=r"candidates: 'left_w2' \(7 joints\), 'right_w2' "
                                             r"\(7 joints\), 'head_pan' \(1 joint\)"):
        load_robot("baxter")
    robot, _ = _load("baxter", tip="left_gripper")  # a frame moved by left_w2
    assert robot.joint_names[-1] == "left_w2"


def test_so100_free_flyer_is_welded():
    robot, notes = _load("so100")
    assert robot.n_joints == 6 and "root_joint" not in robot.joint_names
    assert len(notes) == 1 and "welded" in notes[0] and "root_joint" in notes[0]


@pytest.mark.slow
def test_humanoid_without_a_tip_is_refused_and_with_one_welded():
    with pytest.raises(RobotLoadError, match="has a floating base .* set robot.tip"):
        load_robot("talos")
    robot, notes = _load("talos", tip="arm_left_7_joint")
    assert robot.joint_names[0] == "torso_1_joint" and robot.n_joints == 9
    assert any("welded" in n for n in notes)


def test_paper_reference_is_untouched_by_the_effort_check():
    robot = load_robot()
    assert robot.effort_limit.tolist() == [2000.0, 2000.0]
    config = load_config(None, ["plant.friction.fv=100", "plant.friction.fc=100"])
    friction = JointFriction.from_config(config.plant.friction, 2)
    trajectory, messages = make_run_reference(config.trajectory, robot, 20.0, friction)
    assert messages == []
    assert trajectory.amplitude.tolist() == [2.0, 2.0]
    assert trajectory.frequency.tolist() == [0.25, 0.25]


@pytest.mark.slow
@pytest.mark.parametrize("name", [
    pytest.param(n, marks=pytest.mark.xfail(reason=KNOWN_FAILURES[n], strict=True))
    if n in KNOWN_FAILURES else n
    for n in ERD_ARMS
])  # fmt: skip
def test_fcc_tracks_every_arm_with_defaults(name):
    config = load_config().with_(**arm_changes(name), sim__duration=DURATION,
                                 metrics__window_periods=0.25)  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FccPinWarning)
        result = fcc_pin.simulate(config)  # raises if the loop diverges
    assert result.t[-1] >= DURATION - 2e-3
    assert result.saturation_count.sum() == 0
    assert max(compute_metrics(result).RMS) < 1e-2
