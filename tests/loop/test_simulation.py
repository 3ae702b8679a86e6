"""The sampled-data loop: reproducibility, the hold, TDE's inputs, sensing, divergence, I/O.

Each behaviour is checked by what defines it: the zero-order hold by replaying the
logged torques through a fresh plant, TDE by recomputing eq. 11 from the logs, the
finite-difference acceleration by its formula, divergence by the exact sample and joint.
"""

import numpy as np
import pytest

from fcc_pin import Result, SimulationDivergedError, load_config, simulate
from fcc_pin.controllers.tdc import TDC, TDCConfig
from fcc_pin.errors import FccPinWarning
from fcc_pin.loop.simulation import CHECK_EVERY
from fcc_pin.plant.friction import JointFriction
from fcc_pin.plant.plant import Plant

L = 1e-3
EPS = np.finfo(float).eps


def short(*overrides, duration=1.0):
    return load_config(None, [f"sim.duration={duration}", *overrides])


def test_same_config_gives_bit_identical_runs(paper_robot):
    config = short("plant.friction.fv=50", "plant.friction.fc=50")
    a, b = simulate(config, robot=paper_robot), simulate(config, robot=paper_robot)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.u, b.u)


def test_default_start_is_on_the_reference_and_rest_start_is_at_rest(paper_robot):
    on = simulate(short(), robot=paper_robot)
    np.testing.assert_array_equal(on.q[0], on.q_des[0])
    np.testing.assert_array_equal(on.dq[0], on.dq_des[0])
    rest = simulate(short("initial.mode=rest"), robot=paper_robot)
    np.testing.assert_array_equal(rest.q[0], rest.q_des[0])
    np.testing.assert_array_equal(rest.dq[0], [0.0, 0.0])
    explicit = simulate(short("initial.q=[0.5, -0.5]", "initial.dq=0"), robot=paper_robot)
    np.testing.assert_array_equal(explicit.q[0], [0.5, -0.5])
    np.testing.assert_array_equal(explicit.dq[0], [0.0, 0.0])


def test_samples_and_reference_follow_the_papers_trajectory(paper_robot):
    r = simulate(short(duration=0.5), robot=paper_robot)
    assert r.t.shape == (500,) and r.q.shape == (500, 2)
    np.testing.assert_array_equal(r.t, np.arange(500) * L)
    # sin/cos of O(1) arguments: a few ulps of the amplitude (2 rad, π rad/s)
    np.testing.assert_allclose(r.q_des[:, 0], 2 * np.sin(0.5 * np.pi * r.t), atol=8 * EPS)
    np.testing.assert_allclose(r.dq_des[:, 1], np.pi * np.cos(0.5 * np.pi * r.t),
                               atol=16 * EPS)  # fmt: skip


# ------------------------------------------------------------------ the zero-order hold


def plant_of(result, robot):
    """A fresh plant built from the result's config, as the loop builds it."""
    c = result.config
    n = robot.n_joints
    friction = JointFriction.from_config(c.plant.friction, n, robot.effort_limit,
                                         robot.velocity_limit)  # fmt: skip
    return Plant(robot, friction, c.plant.integrator, c.sim.period, c.sim.substeps)


@pytest.mark.filterwarnings("ignore:plant.integrator = 'semi-implicit-euler'")
@pytest.mark.parametrize("integrator", ["sticking", "semi-implicit-euler"])
def test_replaying_the_applied_torques_reproduces_the_run_bit_for_bit(paper_robot, integrator):
    # The loop holds u_k over [t_k, t_k+1): a fresh plant fed result.u period by period
    # from the same start must land on every logged state exactly (same arithmetic).
    r = simulate(short("plant.friction.fv=50", "plant.friction.fc=50",
                       f"plant.integrator={integrator}", duration=0.5), robot=paper_robot)
    plant = plant_of(r, paper_robot)
    plant.reset(r.q[0], r.dq[0])
    for k in range(r.t.shape[0]):
        assert np.array_equal(plant.q, r.q[k]) and np.array_equal(plant.dq, r.dq[k]), k
        plant.advance(r.u[k])


ROTOR_URDF = """<?xml version="1.0"?>
<robot name="rotor">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.5"/></inertial>
  </link>
  <joint name="joint1" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.3" upper="6.3" effort="1000" velocity="100"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def rotor_urdf(tmp_path_factory):
    path = tmp_path_factory.mktemp("rotor") / "rotor.urdf"
    path.write_text(ROTOR_URDF)
    return path


@pytest.mark.slow
@pytest.mark.parametrize("period", [1e-3, 5e-4])
def test_exact_model_error_on_a_constant_inertia_rotor_is_the_zoh_floor(rotor_urdf, period):
    # A rotor about the vertical axis: M = I constant, no gravity, no Coriolis, so CTC's
    # model is exact and the plant's acceleration over [t_k, t_k+1) is v_k =
    # q̈_d(t_k) + K_D ė_k + K_P e_k exactly. The only mismatch is the hold:
    # ë + K_D ė + K_P e is forced by q̈_d(t) − q̈_d(t_k), whose mean over a period is
    # (L/2)·q⃛_d + O(L²). The error filter 1/((s + 10)(s + 70)) has a non-negative impulse
    # response of area 1/K_P, so |e| ≤ (L/2)·max|q⃛_d|/K_P; at ω = π/2 rad/s its gain is
    # 0.988/K_P, so the bound is also reached to within 2 % once the start-up decays.
    # RK4 keeps the sub-step error (O(h⁴)) far below it. Averaging the held torque,
    # ½(u_k + u_{k−1}), would add another (L/2)·q⃛_d of forcing and double the error.
    config = load_config(None, [f"robot.urdf={rotor_urdf}", "controller.name=ctc",
                                "plant.integrator=rk4", f"sim.period={period}",
                                "sim.duration=6"])  # fmt: skip
    r = simulate(config)
    jerk = 2.0 * (0.5 * np.pi) ** 3  # max|q⃛_d| of 2·sin(πt/2)
    bound = 0.5 * period * jerk / 700.0
    worst = np.abs(r.error).max()
    assert 0.9 * bound <= worst <= bound, worst / bound  # measured 0.974 / 0.981
    steady = np.abs(r.error[r.t > 2.0]).max()  # start-up (time constant 0.1 s) decayed
    assert steady == pytest.approx(0.988 * bound, rel=0.02)


# ------------------------------------------------------------- TDE under saturation


@pytest.fixture(scope="module")
def saturated_tdc(paper_robot):
    # M̄ = 5 is far outside the TDE stability bound: the command explodes into the limit.
    with pytest.warns(FccPinWarning, match=r"a scalar M̄ must be < 0.2918 kg·m²"):
        return simulate(short("controller.name=tdc", "controller.mbar=5", duration=0.5),
                        robot=paper_robot)  # fmt: skip


def eq11_command(r, mbar, acceleration):
    """u_k = u_{k−1} − M̄·q̈_{k−1} + M̄·(q̈_d + K_D·ė + K_P·e) from the logs (eq. 11)."""
    kd, kp = 80.0, 700.0
    e, de = r.q_des - r.q, r.dq_des - r.dq
    u_prev = np.vstack([np.zeros((1, r.n_joints)), r.u[:-1]])  # nothing applied before t = 0
    inject = r.ddq_des + kd * de + kp * e
    expected = u_prev - mbar * acceleration + mbar * inject
    # Round-off: a few ulps of the largest term of the sum.
    scale = np.abs(u_prev) + mbar * np.abs(acceleration) + mbar * (
        np.abs(r.ddq_des) + kd * np.abs(de) + kp * np.abs(e))  # fmt: skip
    return expected, 16 * EPS * scale


def ideal_acceleration(r):
    """The ``ideal`` TDE source: (q̇_k − q̇_{k−1})/L, zero at k = 0."""
    return np.vstack([np.zeros((1, r.n_joints)), np.diff(r.dq, axis=0) / r.config.sim.period])


def test_torque_saturates_at_the_effort_limit(saturated_tdc, paper_robot):
    r = saturated_tdc
    limit = paper_robot.effort_limit
    assert np.all(np.abs(r.u) <= limit)
    clipped = np.abs(r.u_cmd) > limit
    assert clipped.sum() > 100  # the test is about saturation: it must happen, often
    np.testing.assert_array_equal(r.saturation_count, clipped.sum(axis=0))
    np.testing.assert_array_equal(
        r.u[clipped], np.sign(r.u_cmd[clipped]) * np.broadcast_to(limit, r.u.shape)[clipped])
    np.testing.assert_array_equal(r.u[~clipped], r.u_cmd[~clipped])


def test_tde_sees_the_applied_not_the_commanded_torque(saturated_tdc):
    # Eq. 11 recomputed from the logs with the *applied* u_{k−1} matches every command;
    # with the commanded u_{k−1} it misses the samples after a clipped one by the clipped
    # amount (≥ 1 N·m here), far beyond round-off.
    r = saturated_tdc
    acc = ideal_acceleration(r)
    expected, tol = eq11_command(r, 5.0, acc)
    np.testing.assert_array_less(np.abs(r.u_cmd - expected), tol + 1e-300)
    clipped_before = np.vstack([np.zeros((1, 2), bool), (r.u_cmd != r.u)[:-1]])
    assert clipped_before.sum() > 100
    u_cmd_prev = np.vstack([np.zeros((1, 2)), r.u_cmd[:-1]])
    wrong = expected - np.vstack([np.zeros((1, 2)), r.u[:-1]]) + u_cmd_prev
    assert np.all(np.abs(r.u_cmd - wrong)[clipped_before] > 1.0)


def test_tdc_command_follows_eq_11_with_the_period_mean_acceleration(paper_robot):
    # Unsaturated, with friction: the ``ideal`` source is (q̇_k − q̇_{k−1})/L exactly.
    r = simulate(short("controller.name=tdc", "plant.friction.fv=50", "plant.friction.fc=50",
                       duration=0.3), robot=paper_robot)  # fmt: skip
    assert r.saturation_count.sum() == 0
    expected, tol = eq11_command(r, 0.15, ideal_acceleration(r))
    np.testing.assert_array_less(np.abs(r.u_cmd - expected), tol + 1e-300)


# ------------------------------------------------------------------------- sensing


def fd_acceleration(r):
    """(q_k − 2q_{k−1} + q_{k−2})/L² with the constant-velocity history before t = 0."""
    q0, dq0, period = r.q[0], r.dq[0], r.config.sim.period
    history = np.vstack([q0 - 2 * period * dq0, q0 - period * dq0, r.q])
    return (history[2:] - 2.0 * history[1:-1] + history[:-2]) * (1.0 / period**2)


def test_finite_difference_acceleration_is_the_second_difference_of_positions(paper_robot):
    # Through the whole loop: TDC's commands recomputed by eq. 11 with the second
    # difference of the logged positions. Round-off of the difference: ~4 ulps of |q| / L²
    # (≈ 2e-9 rad/s² here), times M̄; the tolerance below is that plus eq. 11's sum.
    r = simulate(short("controller.name=tdc", "plant.friction.fv=50", "plant.friction.fc=50",
                       "sensing.acceleration=finite-difference", duration=0.3),
                 robot=paper_robot)  # fmt: skip
    acc = fd_acceleration(r)
    expected, tol = eq11_command(r, 0.15, acc)
    tol = tol + 0.15 * 8 * EPS * (np.abs(r.q).max() + 1.0) / L**2
    np.testing.assert_array_less(np.abs(r.u_cmd - expected), tol)
    assert np.abs(acc[0]).max() < 8 * EPS * (np.abs(r.q[0]).max() + 1.0) / L**2  # 0 at k = 0
    # and it is not the plant's period-mean acceleration (a genuinely different source)
    assert np.abs(acc[1:] - ideal_acceleration(r)[1:]).max() > 1e-3


def test_finite_difference_acceleration_tracks_about_as_well_as_ideal(paper_robot):
    # Both are exact descriptions of the last period (the FD one of positions, the ideal one
    # of velocities); with L = 1 ms they differ by O(L·q⃛), so TDC tracks within 10 %.
    ideal = simulate(short("plant.friction.fv=50", "plant.friction.fc=50", duration=4.0),
                     robot=paper_robot)
    fd = simulate(short("plant.friction.fv=50", "plant.friction.fc=50",
                        "sensing.acceleration=finite-difference", duration=4.0),
                  robot=paper_robot)
    rms_ideal = np.sqrt(np.mean(ideal.error[2000:] ** 2))
    rms_fd = np.sqrt(np.mean(fd.error[2000:] ** 2))
    assert not np.array_equal(ideal.q, fd.q)
    assert rms_fd / rms_ideal == pytest.approx(1.0, abs=0.1)  # measured 1.016


# ---------------------------------------------------------------------- divergence


class NanAt(TDC):
    """TDC that commands NaN on one joint at one sample (a controlled blow-up)."""

    def __init__(self, sample, joint):
        super().__init__(TDCConfig(mbar=0.15), 2, L)
        self.sample, self.joint, self.calls = sample, joint, 0

    def compute(self, *args):
        super().compute(*args)
        if self.calls == self.sample:  # one call per sample, from k = 0 (a fresh instance)
            args[-1][self.joint] = np.nan
        self.calls += 1


DIVERGE = ("controller.name=tdc", "controller.mbar=0.15")
TAIL = ("; the loop is unstable for these gains, M̄ or period")


@pytest.fixture(scope="module")
def clean_tdc(paper_robot):
    return simulate(short(*DIVERGE, duration=0.3), robot=paper_robot)


@pytest.mark.parametrize("sample, joint", [(5, 0), (CHECK_EVERY - 1, 1), (CHECK_EVERY, 0),
                                           (150, 1), (299, 0)])  # fmt: skip
def test_a_non_finite_torque_stops_the_run_at_its_exact_sample_and_joint(
    paper_robot, clean_tdc, sample, joint
):
    # 300 samples: blocks [0, 64), [64, 128), … and a last partial block [256, 300).
    with pytest.raises(SimulationDivergedError) as info:
        simulate(short(*DIVERGE, duration=0.3), robot=paper_robot,
                 controller=NanAt(sample, joint))  # fmt: skip
    assert info.value.time == sample * L and info.value.joint == joint
    q, dq = clean_tdc.q[sample, joint], clean_tdc.dq[sample, joint]
    name = paper_robot.joint_names[joint]
    assert str(info.value) == (
        f"simulation diverged at t = {sample * L:.4f} s: joint {joint + 1} ({name}) became "
        f"non-finite (q = {q:.6g} rad, q̇ = {dq:.6g} rad/s, u = nan N·m){TAIL}"
    )


@pytest.fixture(scope="module")
def rest_start(paper_robot):
    # From rest the joints accelerate onto the reference; joint 1's reference is twice as
    # fast as joint 2's in one case and half as fast in the other.
    return {
        amp: simulate(short(*DIVERGE, "initial.mode=rest", f"trajectory.amplitude={amp}",
                            duration=0.3), robot=paper_robot)
        for amp in ("[2, 1]", "[1, 2]")
    }  # fmt: skip


def first_exceed(r, threshold):
    k, j = np.argwhere(np.abs(r.dq) > threshold)[0]
    return int(k), int(j)


@pytest.mark.parametrize("amp, target", [("[2, 1]", 20), ("[1, 2]", 20), ("[2, 1]", 100),
                                         ("[1, 2]", 100)])  # fmt: skip
def test_a_runaway_stops_at_the_first_sample_above_max_velocity(
    paper_robot, rest_start, amp, target
):
    # The threshold is the top speed of samples < target: the first sample above it is
    # the first new top speed at or after target (row-major: the lower joint first).
    r = rest_start[amp]
    speed = np.abs(r.dq)
    threshold = float(speed[:target].max())
    k, j = first_exceed(r, threshold)
    assert target <= k < target + 5 and j == (0 if amp == "[2, 1]" else 1)
    assert (k < CHECK_EVERY) == (target < CHECK_EVERY)  # before / after the first check
    with pytest.raises(SimulationDivergedError) as info:
        simulate(short(*DIVERGE, "initial.mode=rest", f"trajectory.amplitude={amp}",
                       f"sim.max_velocity={threshold!r}", duration=0.3), robot=paper_robot)
    assert info.value.time == k * L and info.value.joint == j
    name = paper_robot.joint_names[j]
    assert str(info.value) == (
        f"simulation diverged at t = {k * L:.4f} s: joint {j + 1} ({name}) ran away "
        f"(|q̇| = {abs(r.dq[k, j]):.4g} rad/s > sim.max_velocity = {threshold:g}){TAIL}"
    )


def test_max_velocity_is_a_strict_bound_and_a_run_below_it_completes(paper_robot, rest_start):
    r = rest_start["[2, 1]"]
    top = float(np.abs(r.dq).max())
    # Exactly the run's top speed is allowed (|q̇| > max_velocity is the runaway) …
    ok = simulate(short(*DIVERGE, "initial.mode=rest", "trajectory.amplitude=[2, 1]",
                        f"sim.max_velocity={top!r}", duration=0.3), robot=paper_robot)
    np.testing.assert_array_equal(ok.q, r.q)
    # … one ulp below it is not.
    below = float(np.nextafter(top, 0.0))
    with pytest.raises(SimulationDivergedError) as info:
        simulate(short(*DIVERGE, "initial.mode=rest", "trajectory.amplitude=[2, 1]",
                       f"sim.max_velocity={below!r}", duration=0.3), robot=paper_robot)
    k, j = first_exceed(r, below)
    assert (info.value.time, info.value.joint) == (k * L, j)
    assert "ran away" in str(info.value)


def test_unstable_gains_diverge_with_a_warning_first():
    # double_pendulum has no effort limits, so an M̄ far outside eq. 12 blows up.
    config = short("robot.name=double_pendulum", "controller.name=tdc", "controller.mbar=5",
                   "trajectory.amplitude=0.5", duration=5.0)
    with pytest.warns(FccPinWarning, match="violates the TDE stability condition"):
        with pytest.raises(SimulationDivergedError) as info:
            simulate(config)
    message = str(info.value)
    assert message.startswith(f"simulation diverged at t = {info.value.time:.4f} s: joint "
                              f"{info.value.joint + 1} (")  # fmt: skip
    assert message.endswith(TAIL) and ("ran away" in message or "non-finite" in message)


# ----------------------------------------------------------------------------- I/O


def test_result_saves_and_loads_with_its_config(tmp_path, paper_robot):
    r = simulate(short(duration=0.2), robot=paper_robot)
    target = r.save(tmp_path / "run")
    assert sorted(p.name for p in target.iterdir()) == ["config.json", "timeseries.npz"]
    back = Result.load(target)
    assert back.config == r.config
    for name in ("t", "q", "dq", "q_des", "dq_des", "ddq_des", "u", "u_cmd"):
        np.testing.assert_array_equal(getattr(back, name), getattr(r, name))
    np.testing.assert_array_equal(back.traces["f"], r.traces["f"])
    np.testing.assert_array_equal(back.saturation_count, r.saturation_count)
    assert not list(tmp_path.glob(".run.*"))  # no staging leftovers
