"""Sensors, friction beyond eq. 41, disturbances, payload change, bounded adaptation."""

import numpy as np
import pytest

from fcc_pin import load_config, simulate
from fcc_pin.config import SensingConfig, config_from_dict
from fcc_pin.controllers.base import DDQ, DQ, OBS_ROWS, Q
from fcc_pin.loop.sensing import Sensor
from fcc_pin.model.closed_form import gravity_corrected
from fcc_pin.model.paper_arm import PaperArmParams
from fcc_pin.plant.disturbance import disturbance_profile
from fcc_pin.plant.friction import JointFriction, lugre_advance, lugre_torque
from fcc_pin.plant.plant import Plant

NORMAL = ["plant.friction.fv=50", "plant.friction.fc=50"]


def run(*overrides, duration=2.0, robot=None):
    return simulate(load_config(None, [*NORMAL, f"sim.duration={duration}", *overrides]),
                    robot=robot)  # fmt: skip


def sensing(**kw):
    return config_from_dict({"sensing": kw}).sensing


def drive_sensor(config: SensingConfig, q_true, dq_true, acc_true, period=1e-3, seed=0):
    n_steps, n = q_true.shape
    sensor = Sensor(config, n, period, n_steps, seed)
    sensor.start(q_true[0], dq_true[0])
    obs = np.zeros((OBS_ROWS, n))
    ref = np.zeros((n_steps, 3, n))
    logs = np.zeros((n_steps, n)), np.zeros((n_steps, n))
    seen = np.zeros((n_steps, 3, n))
    for k in range(n_steps):
        sensor.sample(k, q_true[k], dq_true[k], acc_true[k], ref, obs, *logs)
        seen[k] = obs[[Q, DQ, DDQ]]
    return seen


def test_same_seed_same_run_other_seed_other_run(paper_robot):
    noisy = ["sensing.noise.position=1e-5", "sensing.noise.velocity=1e-3"]
    a = run(*noisy, "sim.seed=3", robot=paper_robot)
    b = run(*noisy, "sim.seed=3", robot=paper_robot)
    c = run(*noisy, "sim.seed=4", robot=paper_robot)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.u, b.u)
    assert not np.array_equal(a.q, c.q)


def test_encoder_quantisation_rounds_to_counts_and_delay_shifts_samples():
    t = np.arange(50) * 1e-3
    q = np.stack([np.sin(3 * t), 0.1 + t], axis=1)
    dq = np.stack([3 * np.cos(3 * t), np.ones_like(t)], axis=1)
    seen = drive_sensor(sensing(quantization=4096), q, dq, np.zeros_like(q))
    step = 2 * np.pi / 4096
    np.testing.assert_allclose(seen[:, 0] / step, np.round(q / step), atol=1e-9)
    assert np.all(np.abs(seen[:, 0] - q) <= step / 2 + 1e-15)
    late = drive_sensor(sensing(delay=2), q, dq, np.zeros_like(q))
    np.testing.assert_array_equal(late[2:, 0], q[:-2])
    np.testing.assert_array_equal(late[:2, 0], np.broadcast_to(q[0], (2, 2)))


def test_backward_difference_velocity_and_acceleration_filter():
    t = np.arange(400) * 1e-3
    q = np.stack([0.5 * t**2, np.sin(t)], axis=1)  # constant acceleration on joint 1
    dq = np.stack([t, np.cos(t)], axis=1)
    seen = drive_sensor(sensing(velocity="backward-difference"), q, dq, np.zeros_like(q))
    np.testing.assert_allclose(seen[1:, 1, 0], (q[1:, 0] - q[:-1, 0]) / 1e-3, rtol=1e-9)
    acc = np.zeros_like(q)
    acc[:, 0] = 1.0  # a unit step in the sensed acceleration (from k = 1)
    acc[0, 0] = 0.0
    filtered = drive_sensor(sensing(acceleration_filter=10.0), q, dq, acc)
    alpha = 1 - np.exp(-2 * np.pi * 10.0 * 1e-3)
    k = np.arange(400)
    np.testing.assert_allclose(filtered[1:, 2, 0], 1 - (1 - alpha) ** k[1:], rtol=1e-12)


def test_joint_below_breakaway_stays_at_rest_and_breaks_away_above(paper_robot):
    params = PaperArmParams()
    q0 = np.array([0.4, -0.3])
    friction = JointFriction.from_config(
        config_from_dict({"plant": {"friction": {"fc": 20.0, "fs": 30.0, "fv": 1.0}}})
        .plant.friction, 2)  # fmt: skip
    gravity = gravity_corrected(params, q0)
    for excess, moves in ((np.array([25.0, -25.0]), False), (np.array([0.0, 35.0]), True)):
        plant = Plant(paper_robot, friction, "sticking", 1e-3, 10)
        plant.reset(q0, np.zeros(2))
        for _ in range(300):
            plant.advance(gravity + excess)  # |u − G| between Fc and Fs: stiction holds
        if moves:
            assert plant.q[1] > q0[1] + 1e-3
        else:
            np.testing.assert_array_equal(plant.q, q0)


@pytest.mark.parametrize("friction_keys", [
    {"fc": 10.0, "fs": 15.0, "vs": 0.1, "fv": 2.0},
    {"fc": 10.0, "fv": 2.0, "model": "lugre", "fs": 15.0},
])  # fmt: skip
def test_friction_dissipates_energy(paper_robot, friction_keys):
    config = config_from_dict({"plant": {"friction": friction_keys}}).plant.friction
    friction = JointFriction.from_config(config, 2)
    plant = Plant(paper_robot, friction, "semi-implicit-euler", 1e-3, 10)
    plant.reset(np.array([0.3, -0.5]), np.array([2.0, 3.0]))
    start = sum(plant.energy())
    for _ in range(3000):
        plant.advance(np.zeros(2))
    # semi-implicit Euler's own O(h) energy oscillation is < 1 % of |E| (see test_plant)
    assert sum(plant.energy()) < start - 1.0


def test_lugre_reaches_the_stribeck_curve_at_constant_speed():
    p = JointFriction.from_config(
        config_from_dict({"plant": {"friction": {"model": "lugre", "fc": 10.0, "fs": 15.0,
                                                  "vs": 0.1, "fv": 2.0}}}).plant.friction, 1
    ).params  # fmt: skip
    for speed in (0.05, 0.3, -1.0):
        z = 0.0
        for _ in range(20000):
            z = lugre_advance(speed, z, 1e-4, p, 0)
        g = 10.0 + 5.0 * np.exp(-((speed / 0.1) ** 2))
        np.testing.assert_allclose(lugre_torque(0.0, speed, z, p, 0),
                                   np.sign(speed) * g + 2.0 * speed, rtol=1e-9)  # fmt: skip


def test_disturbance_profiles():
    cfg = config_from_dict({"plant": {"disturbance": {"kind": "impulse", "amplitude": [5, -2],
                                                      "start": 1.0, "width": 0.1}}})  # fmt: skip
    t = np.array([0.99, 1.0, 1.05, 1.1, 2.0])
    np.testing.assert_array_equal(disturbance_profile(cfg.plant.disturbance, t, 2)[:, 0],
                                  [0, 5, 5, 0, 0])  # fmt: skip
    sine = config_from_dict(
        {"plant": {"disturbance": {"kind": "sine", "amplitude": 3, "frequency": 2.0, "start": 0.5}}}
    )
    np.testing.assert_allclose(disturbance_profile(sine.plant.disturbance, np.array([0.625]), 1),
                               [[3.0]])  # fmt: skip


def test_a_step_from_zero_is_a_constant_external_torque(paper_robot):
    a = run("plant.disturbance.kind=step", "plant.disturbance.amplitude=[20, -10]",
            duration=0.5, robot=paper_robot)  # fmt: skip
    b = run("plant.external_torque=[20, -10]", duration=0.5, robot=paper_robot)
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-13)


def test_payload_change_acts_on_the_plant_only(paper_robot):
    before = paper_robot.model.inertias[2].mass
    clean = run(duration=4.0, robot=paper_robot)
    loaded = run("plant.payload.mass=2", "plant.payload.time=2", duration=4.0, robot=paper_robot)
    assert paper_robot.model.inertias[2].mass == before  # the shared model is untouched
    np.testing.assert_array_equal(loaded.q[:2001], clean.q[:2001])  # identical until t = 2 s
    assert np.all(loaded.q[2001] != clean.q[2001])  # attached for the period from t = 2 s
    # holding 2 kg more at ≈ 1.2 m needs ≈ 2·9.81·1.2 ≈ 24 N·m more on joint 1 at times
    assert np.abs(loaded.u[2500:] - clean.u[2500:]).max() > 10.0


@pytest.mark.slow
def test_bounded_adaptation_over_a_long_noisy_run():
    # 300 s with noisy sensing. Without leakage eq. 26 lets θ drift (it reached
    # |θ| ≈ 1.7e5 and RMS errors of 0.1–0.3 rad after ~180 s in our measurement);
    # σ-modification keeps θ bounded by roughly η·|s ψ|max/σ.
    noisy = ["sensing.noise.position=1e-4", "sensing.noise.velocity=1e-2", "sim.duration=300"]
    bounded = simulate(load_config(None, [*NORMAL, *noisy, "controller.leakage=0.5"]))
    theta = np.abs(np.array(bounded.controller_state["theta"]))
    assert theta.max() < 100.0
    last = bounded.error[-60000:]
    assert np.sqrt(np.mean(last**2)) < 5e-3
    free = simulate(load_config(None, [*NORMAL, *noisy]))
    assert np.abs(np.array(free.controller_state["theta"])).max() > 10 * theta.max()
