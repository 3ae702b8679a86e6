"""Gaz et al.'s sigmoid friction law: the formula, the presets, every integrator and the batch."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import expit

import fcc_pin
from fcc_pin.errors import ConfigError
from fcc_pin.loop.batch import simulate_batch
from fcc_pin.model.panda_gaz import GAZ2019_FRICTION
from fcc_pin.plant.friction import PHI1, PHI2, PHI3, JointFriction, friction_torque

finite = st.floats(-50, 50, allow_nan=False)


def sigmoid(dq, phi1, phi2, phi3):
    return phi1 * (expit(phi2 * (dq + phi3)) - expit(phi2 * phi3))


def params(phi1, phi2, phi3):
    friction = JointFriction.none(1)
    p = friction.params.copy()
    p[0, PHI1], p[0, PHI2], p[0, PHI3] = phi1, phi2, phi3
    return p


@settings(max_examples=200, deadline=None)
@given(dq=finite, phi1=st.floats(0.01, 5), phi2=st.floats(0.1, 50), phi3=st.floats(-0.1, 0.1))
def test_the_law_is_the_formula_zero_at_rest_monotone_and_within_phi1(dq, phi1, phi2, phi3):
    p = params(phi1, phi2, phi3)
    f = friction_torque(0.0, dq, p, 0)
    assert f == pytest.approx(sigmoid(dq, phi1, phi2, phi3), rel=1e-12, abs=1e-15)
    assert friction_torque(0.0, 0.0, p, 0) == pytest.approx(0.0, abs=1e-15)
    assert abs(f) <= phi1 * (1 + 1e-12)
    assert friction_torque(0.0, dq + 0.01, p, 0) >= f - 1e-15


def config(*extra):
    return fcc_pin.load_config(None, list(extra))


def test_gaz2019_preset_sets_table_one_and_nothing_else():
    cfg = config("robot.name=panda-gaz", "plant.friction.preset=gaz2019", "plant.friction.fv=3")
    friction = JointFriction.from_config(cfg.plant.friction, 7, robot_name="panda-gaz")
    for column, key in ((PHI1, "phi1"), (PHI2, "phi2"), (PHI3, "phi3")):
        assert friction.params[:, column].tolist() == list(GAZ2019_FRICTION[key])
    assert np.all(friction.fv == 0.0) and np.all(friction.fc == 0.0)  # the preset's keys win


def test_preset_on_an_arm_without_seven_joints_is_refused_naming_the_robot():
    with pytest.raises(ConfigError) as info:
        fcc_pin.simulate(config("plant.friction.preset=gaz2019", "sim.duration=0.01"))
    assert str(info.value) == (
        "plant.friction.preset = 'gaz2019': made for the Franka Emika Panda (robot.name = "
        "'panda-gaz'; Gaz et al. 2019, Table I) with 7 joints; robot 'paper-2dof' has 2")


def test_user_presets_from_a_toml_file(tmp_path):
    path = tmp_path / "presets.toml"
    path.write_text("[mine]\njoints = 2\nfv = [1.5, 2.5]\nphi1 = 0.5\nphi2 = 20\n")
    cfg = config(f"plant.friction.preset_file={str(path)!r}", "plant.friction.preset=mine")
    friction = JointFriction.from_config(cfg.plant.friction, 2, robot_name="paper-2dof")
    assert friction.fv.tolist() == [1.5, 2.5]
    assert friction.params[:, PHI1].tolist() == [0.5, 0.5]
    with pytest.raises(ConfigError, match=r"robot 'ur5' has 6"):
        JointFriction.from_config(cfg.plant.friction, 6, robot_name="ur5")
    path.write_text("[mine]\nfv = -1\n")
    with pytest.raises(ConfigError, match=r"\[mine\] fv = -1: expected a value >= 0"):
        JointFriction.from_config(cfg.plant.friction, 2)
    path.write_text("[mine]\nfriction = 1\n")
    with pytest.raises(ConfigError, match=r"\[mine\] friction: unknown key"):
        JointFriction.from_config(cfg.plant.friction, 2)
    with pytest.raises(ConfigError, match=r"preset = 'other': unknown; expected one of 'gaz2019'"):
        JointFriction.from_config(config("plant.friction.preset=other").plant.friction, 2)


SIGMOID = ["plant.friction.phi1=[20.0, 10.0]", "plant.friction.phi2=5",
           "plant.friction.phi3=[0.02, -0.03]", "sim.duration=1",
           "controller.name=tdc"]  # fmt: skip


def run(*extra):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fcc_pin.simulate(config(*SIGMOID, *extra))


def test_every_integrator_integrates_the_same_smooth_law():
    # a smooth law: the three schemes converge to one trajectory, sticking and
    # semi-implicit at first order in h = L/10 (the difference shrinks with h)
    ref = run("plant.integrator=rk4", "sim.substeps=20")
    gaps = {}
    for integrator in ("sticking", "semi-implicit-euler"):
        coarse = run(f"plant.integrator={integrator}", "sim.substeps=5")
        fine = run(f"plant.integrator={integrator}", "sim.substeps=20")
        gaps[integrator] = [np.max(np.abs(r.q - ref.q)) for r in (coarse, fine)]
        assert gaps[integrator][1] < 0.5 * gaps[integrator][0]  # first order: ≈ 1/4
    without = fcc_pin.simulate(config(*SIGMOID[3:], "plant.integrator=rk4", "sim.substeps=20"))
    assert np.max(np.abs(without.u - ref.u)) > 1.0  # the law acts: TDC pushes against it


def test_a_sigmoid_run_in_a_batch_is_bit_for_bit_the_run_alone():
    # one lockstep group: two sigmoid laws and none, under each of two integrators
    cfgs = [config(*SIGMOID, *extra, f"plant.integrator={i}")
            for i in ("sticking", "semi-implicit-euler")
            for extra in ([], ["plant.friction.phi1=3"], ["plant.friction.phi1=0"])]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        alone = [fcc_pin.simulate(c) for c in cfgs]
        batched = simulate_batch(cfgs)
    for a, b in zip(alone, batched, strict=True):
        assert np.array_equal(a.q, b.q) and np.array_equal(a.u, b.u)


@pytest.mark.mujoco
def test_mujoco_refuses_the_sigmoid_law_in_one_line():
    pytest.importorskip("mujoco")
    with pytest.raises(ConfigError) as info:
        fcc_pin.simulate(config(*SIGMOID, "plant.engine=mujoco"))
    assert str(info.value).startswith("plant.friction.phi1 = [20.0, 10.0]: plant.engine = "
                                      '"mujoco" has no sigmoid friction')  # fmt: skip
    assert "\n" not in str(info.value)


def test_the_resolved_config_shows_the_preset_values():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = fcc_pin.simulate(config("robot.name=panda-gaz", "plant.friction.preset=gaz2019",
                                         "sim.duration=0.01"))  # fmt: skip
    friction = result.config.plant.friction
    assert [list(getattr(friction, k)) for k in ("phi1", "phi2", "phi3")] == [
        list(GAZ2019_FRICTION[k]) for k in ("phi1", "phi2", "phi3")]
    assert friction.preset == "gaz2019"  # applying it again changes nothing


@pytest.mark.parametrize("integrator", ["sticking", "semi-implicit-euler"])
def test_the_law_adds_to_lugre_too(integrator):
    # LuGre's bristle torque plus the sigmoid: the run differs from LuGre alone, and the
    # extra torque TDC spends is the sigmoid's order (φ1 = 20 / 10 N·m)
    lugre = ["plant.friction.model=lugre", "plant.friction.fc=5", f"plant.integrator={integrator}"]
    with_law = run(*lugre)
    alone = fcc_pin.simulate(config(*SIGMOID[3:], *lugre))
    gap = np.max(np.abs(with_law.u - alone.u), axis=0)
    assert np.all(gap > 1.0) and np.all(gap < 2 * np.array([20.0, 10.0]))
