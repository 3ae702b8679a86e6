"""MuJoCo as a second plant: same arm, same loop, same conclusions as Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from fcc_pin import ConfigError, compute_metrics, load_config, make_controller, simulate

mujoco = pytest.importorskip("mujoco")

from fcc_pin.plant.friction import JointFriction  # noqa: E402
from fcc_pin.plant.mujoco_plant import MujocoPlant  # noqa: E402

from compare_engines import compare_engines  # noqa: E402

pytestmark = pytest.mark.mujoco

L = 1e-3


@pytest.fixture(scope="module")
def mj_plant(paper_robot):  # noqa: ANN001, ANN201
    friction = JointFriction.viscous_coulomb(np.full(2, 50.0), np.full(2, 50.0))
    return MujocoPlant(paper_robot.source, paper_robot.joint_names, friction, L, 10, np.zeros(2))


def test_mujoco_reads_the_same_inertias_axes_and_gravity_as_pinocchio(paper_robot, mj_plant):
    model, data = paper_robot.model, paper_robot.model.createData()
    rng = np.random.default_rng(0)
    for _ in range(50):
        q, v = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5, 5, 2)
        np.testing.assert_allclose(mj_plant.mass_matrix(q), pin.crba(model, data, q),
                                   rtol=0, atol=1e-12)  # fmt: skip
        np.testing.assert_allclose(mj_plant.bias(q, np.zeros(2)),
                                   pin.computeGeneralizedGravity(model, data, q), atol=1e-12)
        np.testing.assert_allclose(mj_plant.bias(q, v), pin.nonLinearEffects(model, data, q, v),
                                   atol=1e-11)  # fmt: skip


def test_friction_config_becomes_damping_and_frictionloss(mj_plant):
    np.testing.assert_array_equal(mj_plant.model.dof_damping, [50.0, 50.0])
    np.testing.assert_array_equal(mj_plant.model.dof_frictionloss, [50.0, 50.0])
    assert mj_plant.model.opt.timestep == pytest.approx(L / 10)
    band = mj_plant.friction_band()
    assert np.all(band["v_sat"] > 0) and np.all(band["impedance"] < 1)


def test_streaming_fcc_in_a_plain_mujoco_loop_is_simulate_with_engine_mujoco(paper_robot):
    config = load_config(None, ["plant.engine=mujoco", "plant.friction.fv=50",
                                "plant.friction.fc=50", "sim.duration=2", "controller.mbar=0.15"])
    result = simulate(config, robot=paper_robot)
    m = mujoco.MjModel.from_xml_path(paper_robot.source)
    m.opt.timestep, m.jnt_limited[:] = L / 10, 0
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    m.dof_damping[:], m.dof_frictionloss[:] = 50.0, 50.0
    d = mujoco.MjData(m)
    t = np.arange(config.n_steps) * L
    q_des, dq_des, ddq_des = 2 * np.sin(0.5 * np.pi * t), np.pi * np.cos(0.5 * np.pi * t), \
        -0.5 * np.pi**2 * np.sin(0.5 * np.pi * t)  # fmt: skip
    d.qpos[:], d.qvel[:] = q_des[0], dq_des[0]
    mujoco.mj_forward(m, d)
    fcc = make_controller("fcc", 2, L, mbar=0.15)
    us = np.empty((config.n_steps, 2))
    v_prev = d.qvel.copy()
    ddq = np.zeros(2)
    for k in range(config.n_steps):
        ref = np.full(2, q_des[k]), np.full(2, dq_des[k]), np.full(2, ddq_des[k])
        us[k] = fcc.step(d.qpos, d.qvel, *ref, ddq=ddq)
        d.qfrc_applied[:] = us[k]
        mujoco.mj_step(m, d, nstep=10)
        ddq = (d.qvel - v_prev) / L
        v_prev = d.qvel.copy()
    # The same physics and law; the reference is evaluated by a different expression,
    # so agreement is to round-off amplified by the loop, not bit for bit.
    np.testing.assert_allclose(us, result.u, rtol=0, atol=1e-6 * np.abs(result.u).max())


@pytest.fixture(scope="module")
def engine_rows():  # noqa: ANN201
    return {(r.scenario, r.controller): r for r in compare_engines(duration=16.0)}


@pytest.mark.slow
def test_without_friction_the_engines_agree_to_round_off(engine_rows):
    for name in ("tdc", "fcc"):
        r = engine_rows["none", name]
        np.testing.assert_allclose(r.rms["mujoco"], r.rms["pinocchio"], rtol=1e-9)


@pytest.mark.slow
def test_engines_differ_by_less_than_the_friction_attributable_error(engine_rows):
    for (scenario, _), r in engine_rows.items():
        if scenario != "none":
            assert np.all(np.abs(r.difference) <= r.tolerance), (scenario, r)


@pytest.mark.slow
def test_every_conclusion_has_the_same_sign_on_both_engines(engine_rows):
    for engine in ("pinocchio", "mujoco"):
        var = {key: r.var[engine] for key, r in engine_rows.items()}
        gain = {s: 1 - var[s, "fcc"] / var[s, "tdc"] for s in ("none", "normal", "significant")}
        assert all(np.all(g > 0.9) for g in gain.values())  # FCC beats TDC everywhere
        assert gain["none"][0] < gain["normal"][0] < gain["significant"][0]  # grows (j1)
        assert np.all(var["none", "tdc"] < var["normal", "tdc"])  # friction hurts TDC
        assert np.all(var["normal", "tdc"] < var["significant", "tdc"])


@pytest.mark.parametrize("override, key", [
    ("plant.friction.model=lugre", "plant.friction.model"),
    ("plant.friction.fs=80", "plant.friction.fs"),
    ("plant.friction.cogging_amplitude=1", "plant.friction.cogging_amplitude"),
    ("plant.disturbance.kind=step", "plant.disturbance.kind"),
    ("plant.payload.mass=1", "plant.payload.mass"),
])  # fmt: skip
def test_what_mujoco_does_not_model_is_refused_with_its_key(paper_robot, override, key):
    overrides = ["plant.engine=mujoco", "plant.friction.fc=50", override, "sim.duration=0.1",
                 "controller.mbar=0.15"]  # fmt: skip
    if key == "plant.friction.model":
        overrides.append("plant.integrator=semi-implicit-euler")
    with pytest.raises(ConfigError, match=f"^{key} = .*plant.engine = \"mujoco\""):
        simulate(load_config(None, overrides), robot=paper_robot)


def test_metrics_report_and_saving_work_unchanged_on_mujoco(paper_robot, tmp_path):
    config = load_config(None, ["plant.engine=mujoco", "sim.duration=1", "controller.mbar=0.15"])
    result = simulate(config, robot=paper_robot)
    loaded = type(result).load(result.save(tmp_path / "mj"))
    assert loaded.config.plant.engine == "mujoco"
    assert compute_metrics(loaded) == compute_metrics(result)
