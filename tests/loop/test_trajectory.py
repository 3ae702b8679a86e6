"""References: sine and quintic, exact derivatives, config keys and the limit check."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcc_pin import ConfigError, config_to_dict, load_config, load_robot
from fcc_pin.loop.trajectory import (
    LIMIT_MARGIN,
    QuinticTrajectory,
    SineTrajectory,
    check_limits,
    make_checked_trajectory,
    make_trajectory,
)

PANDA_FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]
H = 1e-4  # finite-difference step (s)


def quintic(waypoints, segment_time):
    return QuinticTrajectory(np.asarray(waypoints, float), np.asarray(segment_time, float))


def sine(amplitude, frequency, offset=0.0, phase=0.0, n=None):
    n = n or len(np.atleast_1d(amplitude))
    v = [np.broadcast_to(np.asarray(x, float), (n,)).copy()
         for x in (amplitude, frequency, offset, phase)]
    return SineTrajectory(*v)


def central_difference(f, t, h=H):
    return (f(t + h) - f(t - h)) / (2 * h)


def quintic_derivative_bounds(traj):
    """Per-joint sup |q'''| and sup |q''''| (the minimum-jerk profile: 60, 360)."""
    delta = np.abs(np.diff(traj.waypoints, axis=0))
    T = traj.segment_time[:, None]
    return (60 * delta / T**3).max(0), (360 * delta / T**4).max(0)


def assert_quintic_is_exact(traj, t):
    q, dq, ddq = traj.evaluate(t)
    jerk, snap = quintic_derivative_bounds(traj)
    scale = np.abs(traj.waypoints).max() + 1.0
    roundoff = 1e-15 * scale / H
    # q is C² with bounded q''': |FD − q'| ≤ h²/6·sup|q'''| (integral remainder).
    fd_dq = central_difference(lambda s: traj.evaluate(s)[0], t)
    assert np.all(np.abs(fd_dq - dq) <= 1.01 * H**2 / 6 * jerk + 10 * roundoff)
    # q̈ from FD of q̇: O(h²) away from waypoints, ≤ h/2·sup|q'''| across one (jerk jumps).
    fd_ddq = central_difference(lambda s: traj.evaluate(s)[1], t)
    near = np.min(np.abs(t[:, None] - traj.knots[None, :]), axis=1) < H
    bound = np.where(near[:, None], 0.5 * H * jerk, H**2 / 6 * snap)
    vscale = (np.abs(dq).max() + 1.0) * 1e-15 / H
    assert np.all(np.abs(fd_ddq - ddq) <= 1.01 * bound + 10 * vscale)
    return q, dq, ddq


# ------------------------------------------------------------------------- sine


def test_sine_derivatives_are_exact_per_joint():
    traj = sine([2.0, 0.5, -1.0], [0.25, 1.0, 0.1], [0.0, 0.3, -0.2], [0.0, 1.0, 2.0])
    t = np.linspace(0.0, 10.0, 2001)
    q, dq, ddq = traj.evaluate(t)
    assert q.shape == dq.shape == ddq.shape == (2001, 3)
    w = 2 * np.pi * traj.frequency
    angle = w * t[:, None] + traj.phase
    np.testing.assert_allclose(q, traj.offset + traj.amplitude * np.sin(angle), atol=1e-15)
    np.testing.assert_allclose(dq, traj.amplitude * w * np.cos(angle), atol=1e-14)
    np.testing.assert_allclose(ddq, -traj.amplitude * w**2 * np.sin(angle), atol=1e-13)
    for order, d in enumerate([dq, ddq]):
        fd = central_difference(lambda s, k=order: traj.evaluate(s)[k], t)
        bound = np.abs(traj.amplitude) * w ** (3 + order) * H**2 / 6
        assert np.all(np.abs(fd - d) <= 1.01 * bound + 1e-9)
    assert traj.period == pytest.approx(10.0)  # the slowest joint
    assert traj.evaluate(1.0)[0].shape == (3,)


def test_sine_is_the_default_and_the_papers():
    traj = make_trajectory(load_config().trajectory, 2)
    assert isinstance(traj, SineTrajectory) and traj.period == 4.0
    t = np.linspace(0, 4, 9)
    np.testing.assert_allclose(traj.evaluate(t)[0][:, 1], 2 * np.sin(0.5 * np.pi * t))


@settings(max_examples=60, deadline=None)
@given(
    amplitude=st.floats(-3, 3), frequency=st.floats(0.05, 3), phase=st.floats(-7, 7),
    duration=st.floats(0.01, 20),
)
def test_sine_extremes_over_a_run_are_exact(amplitude, frequency, phase, duration):
    traj = sine([amplitude], [frequency], [0.1], [phase])
    lo, hi, speed = traj.extremes(duration)
    t = np.linspace(0, duration, 20001)
    q, dq, _ = traj.evaluate(t)
    w = 2 * np.pi * frequency
    grid = abs(amplitude) * (w * duration / 20000) ** 2  # sampling can miss a peak by this
    assert lo[0] <= q.min() + 1e-12 and q.min() <= lo[0] + grid + 1e-12
    assert hi[0] >= q.max() - 1e-12 and q.max() >= hi[0] - grid - 1e-12
    assert speed[0] >= np.abs(dq).max() - 1e-12
    assert np.abs(dq).max() >= speed[0] - grid * w - 1e-12


# ---------------------------------------------------------------------- quintic


def test_quintic_hits_waypoints_at_rest_and_holds():
    traj = quintic([[0.0, 1.0], [1.0, 1.0], [-0.5, 2.0]], [1.0, 2.0])
    np.testing.assert_allclose(traj.knots, [0.0, 1.0, 3.0])
    assert traj.period == traj.duration == 3.0 and traj.n_joints == 2
    q, dq, ddq = traj.evaluate(np.array([-1.0, 0.0, 1.0, 3.0, 10.0]))
    np.testing.assert_allclose(q, [[0, 1], [0, 1], [1, 1], [-0.5, 2], [-0.5, 2]], atol=1e-15)
    np.testing.assert_array_equal(dq, 0.0)
    np.testing.assert_array_equal(ddq, 0.0)
    # Midpoint of a segment: half-way, peak speed 1.875·Δ/T, zero acceleration.
    q, dq, ddq = traj.evaluate(2.0)
    np.testing.assert_allclose(q, [0.25, 1.5])
    np.testing.assert_allclose(dq, 1.875 * np.array([-1.5, 1.0]) / 2.0)
    np.testing.assert_allclose(ddq, 0.0, atol=1e-15)


def test_quintic_derivatives_match_finite_differences_and_are_continuous():
    traj = quintic([[0.0, 0.0, 1.0], [1.0, -2.0, 1.0], [0.2, 0.5, 0.0], [0.3, 0.5, -1.0]],
                   [0.5, 1.0, 2.0])
    t = np.concatenate([np.linspace(-0.5, 4.0, 4001), traj.knots, traj.knots + 0.5 * H])
    assert_quintic_is_exact(traj, t)
    for knot in traj.knots:
        before = np.stack(traj.evaluate(knot - 1e-9))
        after = np.stack(traj.evaluate(knot + 1e-9))
        np.testing.assert_allclose(before, after, atol=1e-6)  # q, q̇, q̈ continuous


def test_quintic_config_keys_and_messages():
    c = load_config(None, ["trajectory.kind=quintic",
                           "trajectory.waypoints=[[0, 0.5], 1, [0.2, 0]]",
                           "trajectory.segment_time=[1, 2]"])
    assert c.trajectory.waypoints == ((0.0, 0.5), 1.0, (0.2, 0.0))
    traj = make_trajectory(c.trajectory, 2)
    np.testing.assert_array_equal(traj.waypoints, [[0, 0.5], [1, 1], [0.2, 0]])
    np.testing.assert_array_equal(traj.segment_time, [1, 2])
    assert json.loads(json.dumps(config_to_dict(c)))["trajectory"]["waypoints"][1] == 1.0
    scalar = make_trajectory(load_config(None, ["trajectory.kind=quintic",
                                                "trajectory.waypoints=[0, 1]"]).trajectory, 3)
    np.testing.assert_array_equal(scalar.segment_time, [1.0])  # default 1 s per segment

    def error(*overrides, n=2):
        with pytest.raises(ConfigError) as info:
            make_trajectory(load_config(None, list(overrides)).trajectory, n)
        return str(info.value)

    assert "at least 2 waypoints" in error("trajectory.kind=quintic",
                                           "trajectory.waypoints=[[0, 1]]")
    assert "trajectory.waypoints[1]" in error("trajectory.kind=quintic",
                                              "trajectory.waypoints=[[0, 1], [1, 2, 3]]")
    assert "trajectory.segment_time" in error("trajectory.kind=quintic",
                                              "trajectory.waypoints=[0, 1, 2]",
                                              "trajectory.segment_time=[1, 2, 3]")
    assert 'trajectory.kind = "quintic"' in error("trajectory.waypoints=[0, 1]")
    with pytest.raises(ConfigError, match="trajectory.segment_time\\[0\\] = -1.0"):
        load_config(None, ["trajectory.segment_time=[-1]"])
    with pytest.raises(ConfigError, match="did you mean \"scale\""):
        load_config(None, ["trajectory.limit_policy=scal"])


@settings(max_examples=40, deadline=None)
@given(
    data=st.data(),
    n=st.integers(1, 4),
    p=st.integers(2, 5),
)
def test_random_quintics_are_exact_and_monotone(data, n, p):
    waypoints = np.array(data.draw(st.lists(st.lists(st.floats(-3, 3), min_size=n, max_size=n),
                                            min_size=p, max_size=p)))
    times = np.array(data.draw(st.lists(st.floats(0.1, 3), min_size=p - 1, max_size=p - 1)))
    traj = quintic(waypoints, times)
    q, dq, ddq = traj.evaluate(traj.knots)
    np.testing.assert_allclose(q, waypoints, atol=1e-12)
    np.testing.assert_allclose(dq, 0.0, atol=1e-12)
    np.testing.assert_allclose(ddq, 0.0, atol=1e-12)
    t = np.linspace(-0.1, traj.duration + 0.1, 3001)
    q, dq, _ = assert_quintic_is_exact(traj, t)
    lo, hi, speed = traj.extremes()
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
    np.testing.assert_allclose(lo, waypoints.min(0))
    np.testing.assert_allclose(hi, waypoints.max(0))
    assert np.all(np.abs(dq) <= speed * (1 + 1e-12) + 1e-15)
    mid = traj.evaluate(traj.knots[:-1] + 0.5 * times)[1]  # the peak speed, at mid-segment
    np.testing.assert_allclose(np.abs(mid).max(0), speed, rtol=1e-12, atol=1e-15)
    # Scaling to a tight velocity limit keeps the waypoints and lands within the limit.
    vmax = np.maximum(0.5 * speed, 1e-3)
    scaled, messages = check_limits(traj, -np.inf, np.inf, vmax, policy="scale")
    np.testing.assert_array_equal(scaled.waypoints, waypoints)
    new_speed = scaled.segment_extremes()[2]
    assert np.all(new_speed <= vmax * (1 + 1e-12))
    stretched = scaled.segment_time > times
    assert np.all(new_speed[stretched] <= (1 - LIMIT_MARGIN) * vmax * (1 + 1e-12))
    np.testing.assert_array_equal(scaled.segment_time[~stretched], times[~stretched])
    assert bool(messages) == bool(np.any(speed > vmax))


# ----------------------------------------------------------------------- limits


def test_sine_outside_the_limits_is_refused_with_joint_value_limit_and_key():
    traj = sine([0.5, 2.0], [0.25, 0.25], [0.0, 0.5])
    with pytest.raises(ConfigError) as info:
        check_limits(traj, [-1, -1], [1, 1], [10, 10], 20.0, joint_names=["a", "b"])
    msg = str(info.value)
    assert "joint 2 (b)" in msg and "reaches 2.5 rad > upper limit 1 rad" in msg
    assert "joint 1" not in msg
    assert "trajectory.amplitude" in msg and 'trajectory.limit_policy = "scale"' in msg
    with pytest.raises(ConfigError, match=r"joint 1 reaches \|q̇\| = 3.14159 rad/s > velocity "
                                          r"limit 3 rad/s"):
        check_limits(sine([2.0], [0.25]), [-5], [5], [3.0], 20.0)


def test_sine_is_scaled_about_its_offset_to_fit_with_a_margin():
    traj = sine([0.5, 2.0, 1.0], [0.25, 0.25, 1.0], [0.0, 0.5, 0.0])
    lower, upper, vmax = np.array([-1, -1, -3]), np.array([1, 1, 3]), np.array([10, 10, 2])
    scaled, messages = check_limits(traj, lower, upper, vmax, 20.0, "scale", ["a", "b", "c"])
    assert len(messages) == 2 and "joint 2 (b)" in messages[0] and "joint 3 (c)" in messages[1]
    assert "velocity" in messages[1] and "5% margin" in messages[0]
    np.testing.assert_array_equal(scaled.offset, traj.offset)
    np.testing.assert_array_equal(scaled.frequency, traj.frequency)
    assert scaled.period == traj.period
    assert scaled.amplitude[0] == 0.5  # joint 1 was within its limits
    assert scaled.amplitude[1] == pytest.approx(0.95 * 0.5)  # offset 0.5 → upper 1
    assert scaled.amplitude[2] == pytest.approx(0.95 * 2 / (2 * np.pi))
    q, dq, _ = scaled.evaluate(np.linspace(0, 20, 20001))
    assert np.all(q <= upper) and np.all(q >= lower) and np.all(np.abs(dq) <= vmax)
    again, none = check_limits(scaled, lower, upper, vmax, 20.0, "refuse")
    assert again is scaled and none == []


def test_short_runs_are_checked_over_what_they_reach():
    traj = sine([2.0], [0.25])  # reaches 2·sin(π/4) = 1.414 rad in 0.5 s
    assert check_limits(traj, [-1.5], [1.5], [10], 0.5)[1] == []
    with pytest.raises(ConfigError, match="reaches 2 rad"):
        check_limits(traj, [-1.5], [1.5], [10], 1.5)


def test_an_offset_outside_the_range_cannot_be_scaled():
    with pytest.raises(ConfigError, match="trajectory.offset puts joint 1 at 2 rad, outside"):
        check_limits(sine([0.1], [0.25], [2.0]), [-1], [1], [10], 10.0, "scale")


def test_quintic_limits_refuse_speed_and_position_and_scale_timing():
    traj = quintic([[0.0, 0.0], [1.0, -0.5], [1.0, 0.5]], [0.5, 1.0])
    # Segment 0 peaks at 1.875·1/0.5 = 3.75 rad/s on joint 1; segment 1 at 1.875 on joint 2.
    with pytest.raises(ConfigError) as info:
        check_limits(traj, [-2, -2], [2, 2], [2.0, 1.0], joint_names=["a", "b"])
    msg = str(info.value)
    assert "segment 0 (waypoint 0 → 1) reaches |q̇| = 3.75 rad/s on joint 1 (a)" in msg
    assert "segment 1" in msg and "joint 2 (b)" in msg and "trajectory.segment_time" in msg
    scaled, messages = check_limits(traj, [-2, -2], [2, 2], [2.0, 1.0], policy="scale")
    np.testing.assert_allclose(scaled.segment_time, [1.875 / 1.9, 1.875 / 0.95])
    assert len(messages) == 2 and "trajectory.segment_time[0]" in messages[0]
    dq = scaled.evaluate(np.linspace(0, scaled.duration, 10001))[1]
    assert np.all(np.abs(dq) <= [2.0, 1.0])
    with pytest.raises(ConfigError, match=r"waypoints\[1\] puts joint 1 at 1 rad, beyond its "
                                          r"upper limit 0.8 rad"):
        check_limits(traj, [-2, -2], [0.8, 2], [10, 10], policy="scale")
    # A run that ends before a waypoint is only checked up to where it gets.
    assert check_limits(traj, [-2, -2], [0.8, 2], [10, 10], duration=0.1)[1] == []
    with pytest.raises(ConfigError, match="segment 0 .* before the run ends"):
        check_limits(traj, [-2, -2], [0.8, 2], [10, 10], duration=0.4)


def test_checked_trajectories_on_real_robots():
    paper = load_robot()
    traj, messages = make_checked_trajectory(load_config().trajectory, paper, 20.0)
    assert isinstance(traj, SineTrajectory) and messages == []
    panda = load_robot("panda", locked_joints=PANDA_FINGERS)
    refuse = "trajectory.limit_policy=refuse"
    with pytest.raises(ConfigError, match=r"joint 4 \(panda_joint4\) at 0 rad, outside"):
        make_checked_trajectory(load_config(None, ["trajectory.offset=0", refuse]).trajectory,
                                panda, 20.0)  # fmt: skip
    mid = "[0, 0, 0, -1.57, 0, 1.87, 0]"
    with pytest.raises(ConfigError, match=r"joint 2 \(panda_joint2\) reaches 2 rad > upper "
                                          r"limit 1.7628 rad"):
        make_checked_trajectory(
            load_config(None, [f"trajectory.offset={mid}", refuse]).trajectory, panda, 20.0
        )
    # by default the sine oscillates about the home posture and is scaled to fit
    fitted, notes = make_checked_trajectory(load_config().trajectory, panda, 20.0)
    np.testing.assert_array_equal(fitted.offset, panda.home)
    assert notes and all("scaled" in note for note in notes)
    config = load_config(None, [f"trajectory.offset={mid}", "trajectory.limit_policy=scale"])
    scaled, messages = make_checked_trajectory(config.trajectory, panda, 20.0)
    assert len(messages) == 7 and all("panda_joint" in m for m in messages)
    q, dq, _ = scaled.evaluate(np.linspace(0, 20, 20001))
    assert np.all(q >= panda.lower) and np.all(q <= panda.upper)
    assert np.all(np.abs(dq) <= panda.velocity_limit)
    # The adjusted reference can be written back into the run's config.
    rebuilt = make_trajectory(load_config(None, [
        f"trajectory.{k}={json.dumps(v)}" for k, v in scaled.to_config().items()]).trajectory, 7)
    np.testing.assert_array_equal(rebuilt.amplitude, scaled.amplitude)
