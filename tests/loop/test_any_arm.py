"""FCC and TDC on arms other than the paper's: UR5 and Panda, M̄ from eq. 12.

Each arm follows a sine of 0.3 rad at 0.25 Hz on every joint about a safe configuration
(UR5: shoulder lifted, elbow bent; Panda: its "ready" pose, away from the q2 = 0
alignment of joints 1 and 3), for 6 s without friction, with the per-joint diagonal
M̄ = default_mbar(...) passed through the config (``controller.mbar=[...]``).

Measured (L = 1 ms, semi-implicit Euler, ideal acceleration):

=====  ====  ==================  ===================  =====================
arm    ctrl  max |e| whole run   max |e| last 4 s     max RMS last 4 s
=====  ====  ==================  ===================  =====================
UR5    TDC   8.7e-4 rad          5.1e-5 rad           3.2e-5 rad
UR5    FCC   8.0e-4 rad          1.3e-5 rad           7.1e-6 rad
Panda  TDC   4.8e-3 rad          9.9e-5 rad           7.4e-5 rad
Panda  FCC   4.4e-3 rad          1.6e-5 rad           1.1e-5 rad
=====  ====  ==================  ===================  =====================

The whole-run maximum is the start-up transient (t ≈ 0.03–0.04 s): the TDE history
u_{−1} = 0 leaves gravity uncompensated for the first period. The bounds asserted
below leave a factor of about 2 on that transient and 5 on the steady state.
"""

import json

import numpy as np
import pytest

import fcc_pin
from fcc_pin import compute_metrics, load_config, load_robot
from fcc_pin.loop.trajectory import make_checked_trajectory
from fcc_pin.model.mbar import check_mbar, default_mbar

pytestmark = pytest.mark.slow

DURATION = 6.0
ARMS = {
    "ur5": ([], [0.0, -1.57, 1.57, -1.57, -1.57, 0.0]),
    "panda": (["panda_finger_joint1", "panda_finger_joint2"],
              [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]),
}


def overrides(name):
    locked, offset = ARMS[name]
    return [
        f"robot.name={name}",
        f"robot.locked_joints={json.dumps(locked)}",
        "trajectory.amplitude=0.3",
        "trajectory.frequency=0.25",
        f"trajectory.offset={json.dumps(offset)}",
        f"sim.duration={DURATION}",
        "metrics.window_periods=1",  # the last 4 s: after the start-up transient
    ]


@pytest.fixture(scope="module", params=list(ARMS))
def arm(request):
    name = request.param
    locked, _ = ARMS[name]
    robot = load_robot(name, locked_joints=locked)
    config = load_config(None, overrides(name))
    trajectory, messages = make_checked_trajectory(config.trajectory, robot, DURATION)
    assert messages == []  # the reference is inside the position and velocity limits
    mbar = default_mbar(robot, trajectory, DURATION)
    assert check_mbar(robot, trajectory, mbar, DURATION) is None
    runs = {}
    for controller in ("tdc", "fcc"):
        config = load_config(None, [*overrides(name), f"controller.name={controller}",
                                    f"controller.mbar={json.dumps(mbar.tolist())}"])
        runs[controller] = fcc_pin.simulate(config)  # raises if the loop diverges
    return name, robot, runs


@pytest.mark.parametrize("controller", ["tdc", "fcc"])
def test_tracks_with_small_bounded_error(arm, controller):
    name, robot, runs = arm
    result = runs[controller]
    error = np.abs(result.q_des - result.q)
    assert np.all(np.isfinite(result.q)) and np.all(np.isfinite(result.u))
    assert result.saturation_count.sum() == 0
    assert np.abs(result.dq).max() < 1.0  # the reference peaks at 0.47 rad/s
    assert error.max() < 1e-2  # start-up transient: 0.9e-3 (UR5), 4.8e-3 (Panda) measured
    metrics = compute_metrics(result)  # the last 4 s
    assert metrics.window[0] >= 1.9
    assert max(metrics.MAV) < 5e-4  # ≤ 1e-4 measured
    assert max(metrics.RMS) < 2e-4  # ≤ 7.4e-5 measured


def test_fcc_beats_tdc_after_the_transient(arm):
    name, robot, runs = arm
    tdc, fcc = (compute_metrics(runs[c]) for c in ("tdc", "fcc"))
    # Measured 3–6× lower RMS on the worst joint; assert a clear factor of 2.
    assert max(fcc.RMS) < 0.5 * max(tdc.RMS)
