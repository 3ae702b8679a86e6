"""The sampled-data loop: reproducibility, divergence errors, saturation, sensing, I/O."""

import numpy as np
import pytest

from fcc_pin import Result, SimulationDivergedError, load_config, simulate
from fcc_pin.errors import FccPinWarning


def short(*overrides, duration=1.0):
    return load_config(None, [f"sim.duration={duration}", *overrides])


def test_same_config_gives_bit_identical_runs(paper_robot):
    config = short("plant.friction.fv=50", "plant.friction.fc=50")
    a, b = simulate(config, robot=paper_robot), simulate(config, robot=paper_robot)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.u, b.u)


def test_default_start_is_on_the_reference_and_rest_start_is_at_rest(paper_robot):
    on = simulate(short(), robot=paper_robot)
    np.testing.assert_allclose(on.q[0], on.q_des[0])
    np.testing.assert_allclose(on.dq[0], on.dq_des[0])
    rest = simulate(short("initial.mode=rest"), robot=paper_robot)
    np.testing.assert_array_equal(rest.dq[0], [0.0, 0.0])
    explicit = simulate(short("initial.q=[0.5, -0.5]", "initial.dq=0"), robot=paper_robot)
    np.testing.assert_array_equal(explicit.q[0], [0.5, -0.5])


def test_samples_and_reference_follow_the_papers_trajectory(paper_robot):
    r = simulate(short(duration=0.5), robot=paper_robot)
    assert r.t.shape == (500,) and r.q.shape == (500, 2)
    np.testing.assert_allclose(r.q_des[:, 0], 2 * np.sin(0.5 * np.pi * r.t), atol=1e-15)
    np.testing.assert_allclose(r.dq_des[:, 1], np.pi * np.cos(0.5 * np.pi * r.t), atol=1e-14)


def test_divergence_stops_with_the_time_and_the_joint():
    # double_pendulum has no effort limits, so an M̄ far outside eq. 12 blows up.
    config = short("robot.name=double_pendulum", "controller.name=tdc", "controller.mbar=5",
                   "trajectory.amplitude=0.5", duration=5.0)
    with pytest.warns(FccPinWarning, match="violates the TDE stability condition"):
        with pytest.raises(SimulationDivergedError) as info:
            simulate(config)
    message = str(info.value)
    assert "simulation diverged at t = " in message and "joint " in message
    assert 0.0 < info.value.time < 5.0 and info.value.joint in (0, 1)


def test_torque_saturates_at_the_effort_limit_and_tde_sees_the_applied_torque(paper_robot):
    # M̄ = 5 is far outside the TDE stability bound: the command explodes into the limit.
    with pytest.warns(FccPinWarning, match=r"a scalar M̄ must be < 0.2918 kg·m²"):
        r = simulate(short("controller.name=tdc", "controller.mbar=5", duration=0.5),
                     robot=paper_robot)  # fmt: skip
    limit = paper_robot.effort_limit
    assert np.all(np.abs(r.u) <= limit)
    assert r.saturation_count.sum() > 0
    clipped = np.abs(r.u_cmd) > limit
    np.testing.assert_array_equal(r.saturation_count, clipped.sum(axis=0))
    np.testing.assert_array_equal(r.u[clipped], np.sign(r.u_cmd[clipped]) * np.broadcast_to(
        limit, r.u.shape)[clipped])


def test_finite_difference_acceleration_tracks_about_as_well_as_ideal(paper_robot):
    ideal = simulate(short("plant.friction.fv=50", "plant.friction.fc=50", duration=4.0),
                     robot=paper_robot)
    fd = simulate(short("plant.friction.fv=50", "plant.friction.fc=50",
                        "sensing.acceleration=finite-difference", duration=4.0),
                  robot=paper_robot)
    rms_ideal = np.sqrt(np.mean(ideal.error[2000:] ** 2))
    rms_fd = np.sqrt(np.mean(fd.error[2000:] ** 2))
    assert not np.array_equal(ideal.q, fd.q)
    assert 0.2 < rms_fd / rms_ideal < 5.0


def test_result_saves_and_loads_with_its_config(tmp_path, paper_robot):
    r = simulate(short(duration=0.2), robot=paper_robot)
    target = r.save(tmp_path / "run")
    assert sorted(p.name for p in target.iterdir()) == ["config.json", "timeseries.npz"]
    back = Result.load(target)
    assert back.config == r.config
    np.testing.assert_array_equal(back.q, r.q)
    np.testing.assert_array_equal(back.traces["f"], r.traces["f"])
    assert not list(tmp_path.glob(".run.*"))  # no staging leftovers
