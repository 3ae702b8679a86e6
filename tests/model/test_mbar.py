"""The TDE stability condition (eq. 12): bounds on M̄ from Pinocchio's M(θ)."""

import numpy as np
import pytest

from fcc_pin import load_config, load_robot
from fcc_pin.loop.trajectory import make_trajectory
from fcc_pin.model.mbar import (
    check_mbar,
    default_mbar,
    eq12_eigenvalues,
    mass_matrices,
    mbar_bounds,
    random_configurations,
)

PANDA_FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]
ARMS = {
    "ur5": ((), [0, -1.57, 1.57, -1.57, -1.57, 0]),
    "panda": (PANDA_FINGERS, [0, -0.785, 0, -2.356, 0, 1.571, 0.785]),
}


@pytest.fixture(scope="module")
def arms():
    out = {}
    for name, (locked, offset) in ARMS.items():
        robot = load_robot(name, locked_joints=locked)
        config = load_config(None, ["trajectory.amplitude=0.3", f"trajectory.offset={offset}"])
        out[name] = robot, make_trajectory(config.trajectory, robot.n_joints)
    return out


def eq12_holds(M, mbar):
    """Brute force, independently of the module: eigenvalues of M⁻¹M̄ by a general solver."""
    A = np.linalg.solve(M, np.broadcast_to(np.diag(mbar), M.shape))
    lam = np.linalg.eigvals(A)
    return bool(np.all(np.abs(lam - 1.0) < 1.0)), lam


def brute_force_bound(M, shape):
    """Largest c with |eig(M⁻¹·c·D − I)| < 1 at every M, by bisection."""
    lo, hi = 0.0, 100.0
    for _ in range(60):
        c = 0.5 * (lo + hi)
        lo, hi = (c, hi) if eq12_holds(M, c * shape)[0] else (lo, c)
    return lo


def test_paper_arm_bound_is_twice_the_smallest_inertia_eigenvalue(paper_robot):
    traj = make_trajectory(load_config().trajectory, 2)
    bounds = mbar_bounds(paper_robot, traj, 20.0)
    t = np.linspace(0.0, 4.0, 4001)  # one period, a grid of its own
    M = np.stack([paper_robot.mass_matrix(q) for q in traj.evaluate(t)[0]])
    lam_min = np.linalg.eigvalsh(M)[:, 0].min()
    assert bounds.reference_scalar_bound == pytest.approx(2 * lam_min, rel=1e-9)
    assert bounds.reference_scalar_bound == pytest.approx(brute_force_bound(M, np.ones(2)),
                                                          rel=1e-9)
    assert bounds.scalar_bound == pytest.approx(0.2918, abs=1e-4)  # DESIGN §4: ≈ 0.29
    assert bounds.reference_diagonal_bound == pytest.approx(brute_force_bound(M, bounds.shape),
                                                            rel=1e-6)
    # The paper's M̄ = 0.15 is inside, 0.5 is not.
    assert eq12_holds(M, np.full(2, 0.15))[0] and not eq12_holds(M, np.full(2, 0.5))[0]
    assert check_mbar(paper_robot, traj, 0.15, 20.0) is None
    message = check_mbar(paper_robot, traj, 0.5, 20.0)
    worst = np.abs(eq12_holds(M, np.full(2, 0.5))[1]).max()
    assert message is not None and "controller.mbar = [0.5, 0.5]" in message
    assert "eq. 12" in message and "0.2918 kg·m²" in message and f"{worst:.4g}" in message
    assert check_mbar(paper_robot, traj, [0.2, 0.28], 20.0) is None
    assert check_mbar(paper_robot, traj, 0.295, 20.0) is not None
    assert "positive" in check_mbar(paper_robot, traj, [0.1, -0.1], 20.0)
    # The recommended values lie half-way: M⁻¹M̄'s eigenvalues reach exactly 1.
    assert bounds.recommended_scalar == pytest.approx(lam_min, rel=1e-9)
    rec = default_mbar(paper_robot, traj, 20.0)
    assert np.abs(eq12_holds(M, rec)[1]).max() == pytest.approx(1.0, abs=1e-6)


def test_the_shape_bound_is_sharp(arms):
    robot, traj = arms["ur5"]
    b = mbar_bounds(robot, traj, 6.0, n_random=500)
    assert b.diagonal_bound <= b.reference_diagonal_bound
    M = mass_matrices(robot, b.diagonal_worst_q)
    assert eq12_holds(M, 0.999 * b.diagonal_bound * b.shape)[0]
    assert not eq12_holds(M, 1.001 * b.diagonal_bound * b.shape)[0]
    M = mass_matrices(robot, b.scalar_worst_q)
    assert eq12_holds(M, np.full(6, 0.999 * b.scalar_bound))[0]
    assert not eq12_holds(M, np.full(6, 1.001 * b.scalar_bound))[0]
    identity = mbar_bounds(robot, traj, 6.0, n_random=500, shape="identity")
    assert identity.diagonal_bound == pytest.approx(identity.scalar_bound)
    assert "tightest at θ" in b.summary() and "default_mbar" in b.summary()


def test_eq12_eigenvalues_are_those_of_the_generalised_problem():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(50, 4, 4))
    M = A @ np.swapaxes(A, 1, 2) + 0.1 * np.eye(4)
    mbar = rng.uniform(0.1, 2.0, 4)
    lam = eq12_eigenvalues(M, mbar)
    direct = np.sort(np.linalg.eigvals(np.linalg.solve(M, np.diag(mbar))).real, axis=1)
    np.testing.assert_allclose(lam, direct, rtol=1e-8)


@pytest.mark.parametrize("name", list(ARMS))
def test_recommended_mbar_satisfies_eq12_on_real_arms(arms, name):
    robot, traj = arms[name]
    bounds = mbar_bounds(robot, traj, 6.0)  # its cost is timed in benchmarks/, not here
    # Range-wide value: fresh random configurations (another seed) all satisfy eq. 12.
    M = mass_matrices(robot, random_configurations(robot, 3000, seed=123))
    ok, lam = eq12_holds(M, bounds.recommended)
    assert ok and np.abs(lam).max() < 1.5  # margin 0.5: ≤ 1 on the examined set
    # default_mbar: along the reference (a finer, shifted grid) and near it.
    rec = default_mbar(robot, traj, 6.0)
    np.testing.assert_allclose(rec, bounds.recommended_reference)
    t = np.linspace(0.0, 6.0, 6007) + 1e-4
    q = traj.evaluate(t)[0]
    jitter = np.random.default_rng(0).uniform(-0.05, 0.05, q.shape)
    ok, lam = eq12_holds(mass_matrices(robot, q), rec)
    assert ok and np.abs(lam).max() < 1.01  # margin 0.5: ≤ 1 on the examined grid
    ok, lam = eq12_holds(mass_matrices(robot, q + jitter), rec)
    assert ok  # ±0.05 rad off the reference (10× the tracking error): max 1.20 measured
    assert check_mbar(robot, traj, rec, 6.0) is None
    # A scalar M̄ of the paper's size is far outside eq. 12 on these arms.
    message = check_mbar(robot, traj, 0.15, 6.0)
    assert message is not None and f"{bounds.reference_scalar_bound:.4g} kg·m²" in message


def test_bounds_without_a_reference_use_random_configurations(paper_robot):
    b = mbar_bounds(paper_robot, None, n_random=1000)
    assert b.n_reference == 0 and b.reference_diagonal_bound is None
    assert b.scalar_bound == pytest.approx(0.2918, abs=1e-3)
    with pytest.raises(ValueError):
        mbar_bounds(paper_robot, None, n_random=0)
