"""Plant physics: forward dynamics vs the closed form, energy, integrators, sticking."""

import numpy as np
import pinocchio as pin
import pytest

from fcc_pin.model.closed_form import coriolis_vector, gravity_corrected, mass_matrix
from fcc_pin.model.paper_arm import PaperArmParams
from fcc_pin.plant.friction import JointFriction
from fcc_pin.plant.plant import INTEGRATORS, Plant

TABLE1 = PaperArmParams()


def make_plant(robot, integrator, fv=0.0, fc=0.0, substeps=10, period=1e-3):
    friction = JointFriction.viscous_coulomb(np.full(2, fv), np.full(2, fc))
    return Plant(robot, friction, integrator, period, substeps)


def test_forward_dynamics_equals_corrected_closed_form_with_friction(paper_robot):
    rng = np.random.default_rng(1)
    plant = make_plant(paper_robot, "semi-implicit-euler", fv=50.0, fc=50.0)
    for _ in range(200):
        q, dq, u = rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2), rng.uniform(-300, 300, 2)
        plant.reset(q, dq)
        M = mass_matrix(TABLE1, q)
        rhs = u - coriolis_vector(TABLE1, q, dq) - gravity_corrected(TABLE1, q)
        rhs -= 50.0 * dq + 50.0 * np.sign(dq)
        expected = np.linalg.solve(M, rhs)
        # M has condition number ~1e2: round-off of a few 1e-13 relative
        np.testing.assert_allclose(plant.forward_dynamics(u), expected, rtol=1e-9, atol=1e-9)


def total_energy(plant):
    kinetic, potential = plant.energy()
    return kinetic + potential


def test_rk4_conserves_energy_without_friction_or_torque(paper_robot):
    # 2 s of free swinging; RK4's energy error is O(h^4·T) with h = 1e-4 s: ~1e-12 relative.
    # (The first-order schemes' O(h) error is checked by its convergence order below.)
    plant = make_plant(paper_robot, "rk4")
    plant.reset(np.array([0.3, -0.5]), np.array([1.0, 2.0]))
    e0 = total_energy(plant)
    zero = np.zeros(2)
    drift = 0.0
    for _ in range(2000):
        plant.advance(zero)
        drift = max(drift, abs(total_energy(plant) - e0))
    assert drift / (abs(e0) + 1.0) < 1e-9


def test_semi_implicit_energy_error_shrinks_linearly_with_step(paper_robot):
    errors = []
    for substeps in (5, 10, 20):
        plant = make_plant(paper_robot, "semi-implicit-euler", substeps=substeps)
        plant.reset(np.array([0.3, -0.5]), np.array([1.0, 2.0]))
        e0 = total_energy(plant)
        worst = 0.0
        for _ in range(1000):
            plant.advance(np.zeros(2))
            worst = max(worst, abs(total_energy(plant) - e0))
        errors.append(worst)
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 2.0, rtol=0.25)  # first order: halving h halves it


@pytest.mark.slow
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_friction_never_adds_energy(paper_robot, integrator):
    # With zero motor torque, friction's power −F(q̇)·q̇ ≤ 0. Compare each period with a
    # frictionless twin advanced from the same state: their energy changes differ by the
    # friction work −∫F·q̇ dt ≤ 0 plus what the discrete step adds at second order. Per
    # sub-step h (velocity change −h·M⁻¹F, position change −h²·M⁻¹F) that is at most
    # h²·(½|F|²/λ_min(M) + |q̈|·|F| + |G|·|F|/λ_min(M)), with |F| ≤ |Fv·q̇| + Fc per joint
    # at the period's start, q̈ the frictionless acceleration and G the gravity torque;
    # n sub-steps per period. (Measured: the excess stays ≤ 4 % of this bound.)
    fv = fc = 5.0
    plant = make_plant(paper_robot, integrator, fv=fv, fc=fc)
    twin = make_plant(paper_robot, integrator)
    plant.reset(np.array([0.3, -0.5]), np.array([2.0, 3.0]))
    start = total_energy(plant)
    h, n = plant.h, plant.substeps
    zero = np.zeros(2)
    losses = []
    for _ in range(3000):
        q, dq = plant.q.copy(), plant.dq.copy()
        before = total_energy(plant)
        twin.reset(q, dq)
        acc = np.linalg.norm(twin.forward_dynamics(zero))
        twin.advance(zero)
        gain_twin = total_energy(twin) - before
        force = np.linalg.norm(np.abs(fv * dq) + fc)
        gravity = np.linalg.norm(pin.computeGeneralizedGravity(twin.model, twin.data, q))
        lam = np.linalg.eigvalsh(paper_robot.mass_matrix(q))[0]
        slack = n * h**2 * (0.5 * force**2 / lam + acc * force + gravity * force / lam)
        plant.advance(zero)
        gain = total_energy(plant) - before
        assert gain <= gain_twin + slack
        losses.append(-gain)
    # And it really dissipates: every period loses energy here (measured ≥ 4.6e-6 J), in
    # total more than 1 J.
    assert min(losses) > 0.0
    assert total_energy(plant) < start - 1.0


def test_integrators_agree_without_friction(paper_robot):
    finals = {}
    u = np.array([60.0, 20.0])
    for integrator in INTEGRATORS:
        plant = make_plant(paper_robot, integrator)
        plant.reset(np.array([0.2, 0.1]), np.array([0.5, -0.5]))
        for _ in range(500):
            plant.advance(u)
        finals[integrator] = np.concatenate([plant.q, plant.dq])
    # first-order schemes vs RK4 after 0.5 s with h = 1e-4: error O(h·T) ~ 1e-4
    np.testing.assert_allclose(finals["semi-implicit-euler"], finals["rk4"], atol=2e-3)
    # with no friction the velocity-level step *is* semi-implicit Euler (A = M/h)
    np.testing.assert_allclose(finals["sticking"], finals["semi-implicit-euler"], atol=1e-9)


def test_joint_stays_exactly_at_rest_inside_the_coulomb_band(paper_robot):
    # Hold the arm against gravity with a torque that misses G by less than Fc.
    q0 = np.array([0.4, -0.3])
    plant = make_plant(paper_robot, "sticking", fv=1.0, fc=20.0)
    plant.reset(q0, np.zeros(2))
    gravity = gravity_corrected(TABLE1, q0)
    u = gravity + np.array([15.0, -12.0])  # |u − G| < Fc on both joints
    for _ in range(500):
        plant.advance(u)
    np.testing.assert_array_equal(plant.q, q0)
    np.testing.assert_array_equal(plant.dq, np.zeros(2))


def test_joint_breaks_away_above_the_coulomb_band(paper_robot):
    q0 = np.array([0.4, -0.3])
    plant = make_plant(paper_robot, "sticking", fv=1.0, fc=20.0)
    plant.reset(q0, np.zeros(2))
    u = gravity_corrected(TABLE1, q0) + np.array([0.0, 25.0])
    for _ in range(50):
        plant.advance(u)
    assert plant.q[1] > q0[1] + 1e-4


def test_smooth_integrators_cannot_hold_a_joint_still(paper_robot):
    # The single-valued sgn(q̇) law chatters around q̇ = 0 instead of sticking.
    q0 = np.array([0.4, -0.3])
    plant = make_plant(paper_robot, "semi-implicit-euler", fv=1.0, fc=20.0)
    plant.reset(q0, np.zeros(2))
    u = gravity_corrected(TABLE1, q0) + np.array([15.0, -12.0])
    for _ in range(100):
        plant.advance(u)
    assert np.any(plant.dq != 0.0)


def test_external_torque_opposes_the_motor_like_eq_1(paper_robot):
    a = make_plant(paper_robot, "semi-implicit-euler")
    b = Plant(paper_robot, JointFriction.none(2), "semi-implicit-euler", 1e-3, 10,
              external_torque=np.array([10.0, -4.0]))
    for plant in (a, b):
        plant.reset(np.array([0.1, 0.2]), np.array([0.3, 0.4]))
    np.testing.assert_allclose(
        b.forward_dynamics(np.array([30.0, 10.0])),
        a.forward_dynamics(np.array([20.0, 14.0])),
        rtol=1e-12,
    )


def test_end_of_period_acceleration_is_the_true_one(paper_robot):
    friction = JointFriction.viscous_coulomb(np.full(2, 10.0), np.full(2, 10.0))
    plant = Plant(paper_robot, friction, "rk4", 1e-3, 10, acceleration_definition="end-of-period")
    plant.reset(np.array([0.1, 0.2]), np.array([0.3, 0.4]))
    u = np.array([40.0, 12.0])
    plant.advance(u)
    np.testing.assert_allclose(plant.acceleration, plant.forward_dynamics(u), rtol=1e-12)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_period_mean_acceleration_is_the_velocity_change_over_the_period(paper_robot, integrator):
    # The default definition: (q̇_k − q̇_{k−1})/L, exactly (one subtraction and one scaling
    # of O(10) rad/s values: round-off ~1e-15·10/1e-3 ≈ 1e-11 rad/s²).
    plant = make_plant(paper_robot, integrator, fv=10.0, fc=10.0)
    plant.reset(np.array([0.1, 0.2]), np.array([0.3, -0.4]))
    rng = np.random.default_rng(3)
    for _ in range(20):
        before = plant.dq.copy()
        plant.advance(rng.uniform(-60.0, 60.0, 2))
        np.testing.assert_allclose(plant.acceleration, (plant.dq - before) / 1e-3, atol=1e-9)


def test_sticking_end_of_period_acceleration_is_zero_on_a_stuck_joint(paper_robot):
    # Gravity-free joint 2 balanced inside its friction band: it must stay exactly at rest,
    # so its end-of-period acceleration is exactly 0 (not ±Fc/M chatter).
    friction = JointFriction.viscous_coulomb(np.zeros(2), np.full(2, 500.0))
    plant = Plant(paper_robot, friction, "sticking", 1e-3, 10,
                  acceleration_definition="end-of-period")  # fmt: skip
    plant.reset(np.array([0.0, 0.0]), np.zeros(2))
    for _ in range(10):
        plant.advance(np.zeros(2))
    np.testing.assert_array_equal(plant.dq, 0.0)
    np.testing.assert_array_equal(plant.acceleration, 0.0)
