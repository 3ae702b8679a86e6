"""The sensor alone: the finite-difference acceleration and the measurement noise."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcc_pin import load_config
from fcc_pin.loop.sensing import Sensor

L = 1e-3
EPS = np.finfo(float).eps


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=12),
       st.floats(-5.0, 5.0), st.sampled_from([1e-3, 2e-3, 5e-4]))  # fmt: skip
def test_sensor_finite_difference_is_exact_for_any_positions(qs, dq0, period):
    config = load_config(None, ["sensing.acceleration=finite-difference"]).sensing
    n = len(qs)
    sensor = Sensor(config, 1, period, n)
    q = np.array(qs)[:, None]
    sensor.start(q[0], np.array([dq0]))
    history = [q[0, 0] - 2 * period * dq0, q[0, 0] - period * dq0]
    obs = np.zeros((7, 1))
    ref = np.zeros((n, 3, 1))
    q_log, dq_log = np.zeros((n, 1)), np.zeros((n, 1))
    for k in range(n):
        sensor.sample(k, q[k], np.array([dq0]), np.zeros(1), ref, obs, q_log, dq_log)
        expected = (q[k, 0] - 2.0 * history[-1] + history[-2]) * (1.0 / period**2)
        assert obs[2, 0] == pytest.approx(expected, rel=1e-12, abs=8 * EPS * 3.0 / period**2)
        assert obs[0, 0] == q[k, 0] and q_log[k, 0] == q[k, 0]
        history.append(q[k, 0])


def test_measurement_noise_has_its_configured_standard_deviation():
    # Constant true state, N = 20 000 samples × 2 joints = 40 000 draws per channel: the
    # sample standard deviation of Gaussian noise has relative standard error 1/sqrt(2N)
    # = 0.35 %; allow 5 of them (1.8 %). The sample mean is within 5·σ/sqrt(N) of 0, and
    # so is each joint's (N = 20 000).
    sigma_q, sigma_dq, n_steps = 1e-4, 2e-2, 20_000
    config = load_config(None, [f"sensing.noise.position={sigma_q}",
                                f"sensing.noise.velocity={sigma_dq}"]).sensing  # fmt: skip
    sensor = Sensor(config, 2, L, n_steps, seed=7)
    q, dq = np.array([0.3, -0.2]), np.array([0.5, 1.5])
    sensor.start(q, dq)
    obs = np.zeros((7, 2))
    ref = np.zeros((n_steps, 3, 2))
    q_log, dq_log = np.zeros((n_steps, 2)), np.zeros((n_steps, 2))
    measured = np.empty((n_steps, 2, 2))
    for k in range(n_steps):
        sensor.sample(k, q, dq, np.zeros(2), ref, obs, q_log, dq_log)
        measured[k, 0], measured[k, 1] = obs[0], obs[1]
    for channel, truth, sigma in ((0, q, sigma_q), (1, dq, sigma_dq)):
        noise = measured[:, channel] - truth
        assert np.std(noise) == pytest.approx(sigma, rel=5 / math.sqrt(2 * noise.size))
        assert abs(np.mean(noise)) < 5 * sigma / math.sqrt(noise.size)
        np.testing.assert_array_less(np.abs(noise.mean(axis=0)), 5 * sigma / math.sqrt(n_steps))
    np.testing.assert_array_equal(q_log, np.broadcast_to(q, q_log.shape))  # logs stay true
