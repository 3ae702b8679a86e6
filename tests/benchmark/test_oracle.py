"""The ctc-oracle: exact model and friction law; its error is the ZOH floor, O(L)."""

from __future__ import annotations

import numpy as np
import pytest

import fcc_pin
from fcc_pin.config import RunConfig
from fcc_pin.controllers import CONTROLLERS, make_controller
from fcc_pin.errors import ConfigError
from fcc_pin.model.robot import load_robot
from fcc_pin.plant.friction import JointFriction
from fcc_pin.runs import Session, compute_metrics

BASE = RunConfig().with_(sim__duration=8.0, trajectory__amplitude=1.0,
                         plant__friction__fv=30.0, sensing__preset="ideal")  # fmt: skip


def rms(config):
    return np.asarray(compute_metrics(fcc_pin.simulate(config)).RMS)


def test_registered_as_model_and_friction_based():
    spec = CONTROLLERS["ctc-oracle"]
    assert spec.model_based and spec.friction_based and spec.config().name == "ctc-oracle"


def test_needs_both_copies():
    robot = load_robot("paper-2dof")
    config = CONTROLLERS["ctc-oracle"].config()
    with pytest.raises(ConfigError, match="friction law"):
        make_controller(config, 2, 1e-3, model=robot.model)


def test_compensates_the_exact_friction_law_at_the_sensed_state():
    robot = load_robot("paper-2dof")
    friction = JointFriction.viscous_coulomb(np.array([3.0, 4.0]), np.array([5.0, 6.0]))
    oracle = make_controller(CONTROLLERS["ctc-oracle"].config(), 2, 1e-3,
                             model=robot.model, friction=friction)  # fmt: skip
    ctc = make_controller(CONTROLLERS["ctc"].config(), 2, 1e-3, model=robot.model)
    q, dq = np.array([0.3, -0.2]), np.array([0.5, -1.0])
    zeros = np.zeros(2)
    u_oracle = oracle.step(q, dq, q, dq, zeros)
    u_ctc = ctc.step(q, dq, q, dq, zeros)
    assert np.allclose(u_oracle - u_ctc, [3.0 * 0.5 + 5.0, 4.0 * -1.0 - 6.0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("mode", [{"controller__friction_at": "sensed"},
                                  {"controller__v_reg": 1e-9}])  # fmt: skip
def test_error_is_the_zoh_floor_proportional_to_the_period(mode):
    # viscous friction is single-valued: the oracle cancels model and friction exactly
    # (at the sensed q̇, or at v⁺ = q̇ + ½L·a, off by O(fv·L·a) too; v_reg → 0 so the
    # fade near q̇ = 0 does not add a period-independent term), so what is left is the
    # zero-order hold's O(L) error (see controllers/ctc.py)
    oracle = BASE.with_(controller__name="ctc-oracle", **mode)
    coarse = rms(oracle.with_(sim__period=2e-3, sim__substeps=10))
    fine = rms(oracle.with_(sim__period=1e-3, sim__substeps=20))
    ratio = fine / coarse
    assert np.all(np.abs(ratio - 0.5) < 0.1), ratio
    ctc = rms(BASE.with_(controller__name="ctc", sim__period=1e-3))
    assert np.all(fine < ctc / 50)  # CTC leaves the friction uncompensated


def test_batch_equals_simulate():
    config = BASE.with_(controller__name="ctc-oracle", sim__duration=3.0)
    (out,) = Session(1).run([config])
    assert out.metrics.RMS == compute_metrics(fcc_pin.simulate(config)).RMS


def _at_rest(mode, a0, v_reg=1e-3):
    """The oracle's friction term at rest on the reference, commanded acceleration a0."""
    robot = load_robot("paper-2dof")
    friction = JointFriction.viscous_coulomb(np.array([3.0, 4.0]), np.array([5.0, 6.0]))
    config = CONTROLLERS["ctc-oracle"].config().__class__(friction_at=mode, v_reg=v_reg)
    oracle = make_controller(config, 2, 1e-3, model=robot.model, friction=friction)
    ctc = make_controller(CONTROLLERS["ctc"].config(), 2, 1e-3, model=robot.model)
    q, zeros, acc = np.array([0.3, -0.2]), np.zeros(2), np.asarray(a0, dtype=float)
    return oracle.step(q, zeros, q, zeros, acc) - ctc.step(q, zeros, q, zeros, acc)


def test_from_rest_the_predicted_velocity_supplies_the_breakaway_torque():
    # e = ė = 0, q̇ = 0: a = q̈_d, v⁺ = ½L·a = (1, -2) mm/s ≥ v_reg → fv·v⁺ + fc·sgn(v⁺)
    extra = _at_rest("predicted", [2.0, -4.0])
    np.testing.assert_allclose(extra, [3.0 * 1e-3 + 5.0, 4.0 * -2e-3 - 6.0], rtol=0, atol=1e-9)
    # below v_reg the odd part fades linearly: v⁺ = 0.25 mm/s, v_reg = 1 mm/s → a quarter
    extra = _at_rest("predicted", [0.5, 0.5])
    np.testing.assert_allclose(extra, 0.25 * (np.array([3.0, 4.0]) * 2.5e-4 + [5.0, 6.0]),
                               rtol=0, atol=1e-9)  # fmt: skip
    # at the sensed q̇ = 0 the law gives nothing (sgn 0 = 0)
    np.testing.assert_allclose(_at_rest("sensed", [2.0, -4.0]), 0.0, atol=1e-12)


def test_on_reversals_the_oracle_reaches_the_frictionless_floor():
    """Coulomb friction compensated at v⁺: the closed loop is CTC's without friction.

    At the sensed q̇ the PD must build up F_c at each reversal, an error of order
    F_c / (M·K_P) ≈ 0.1 rad here (F_c = 100 N·m, K_P = 700 1/s²); at v⁺ what is left is
    CTC's zero-order-hold floor on the same task, plus about one sample per reversal
    where |v⁺| < v_reg fades the Coulomb term (hence 3 ×, not 1 ×).
    """
    from fcc_pin.benchmark.axes import friction_changes
    from fcc_pin.benchmark.tasks import task_changes

    robot = load_robot("paper-2dof")
    task = RunConfig().with_(**task_changes("reversal", "paper-2dof", robot, quick=True),
                             sensing__preset="ideal")  # fmt: skip
    floor = rms(task.with_(controller__name="ctc"))
    rough = task.with_(**friction_changes("vc-high"), controller__name="ctc-oracle")
    predicted = rms(rough)
    sensed = rms(rough.with_(controller__friction_at="sensed"))
    assert np.all(predicted < 3.0 * floor), (predicted, floor)
    assert np.all(sensed > 100.0 * predicted), (sensed, predicted)


def test_a_known_payload_is_added_to_the_model_copy_in_the_period_the_plant_adds_it():
    # a point mass m at p on the last link: from step k* = ceil(t/L) on, the oracle's
    # torque is RNEA of the loaded model, before it the unloaded one's
    from types import SimpleNamespace

    import pinocchio as pin

    robot = load_robot("paper-2dof")
    payload = SimpleNamespace(time=0.0025, mass=2.0, position=np.array([0.3, 0.0, 0.0]))
    friction = JointFriction.viscous_coulomb(np.zeros(2), np.zeros(2))
    oracle = make_controller(CONTROLLERS["ctc-oracle"].config(), 2, 1e-3, model=robot.model,
                             friction=friction, payload=payload)  # fmt: skip
    loaded = robot.model.copy()
    loaded.inertias[loaded.njoints - 1] += pin.Inertia(2.0, payload.position, np.zeros((3, 3)))
    q, dq, acc = np.array([0.3, -0.2]), np.zeros(2), np.array([1.0, -2.0])
    a = acc + 0.0  # q = q_d, q̇ = q̇_d: the PD terms vanish
    bare = pin.rnea(robot.model, robot.model.createData(), q, dq, a)
    heavy = pin.rnea(loaded, loaded.createData(), q, dq, a)
    assert not np.allclose(bare, heavy)
    for k in range(5):  # k* = ceil(2.5) = 3
        u = oracle.step(q, dq, q, dq, acc)
        assert np.allclose(u, heavy if k >= 3 else bare, rtol=0, atol=1e-9), k
    oracle.reset()  # a reset run starts unloaded again
    assert np.allclose(oracle.step(q, dq, q, dq, acc), bare, rtol=0, atol=1e-9)


def test_knowing_the_payload_keeps_the_oracle_at_its_zero_order_hold_floor():
    # paper's sine, 2 kg attached at 4 s, viscous friction, ideal sensing: with the
    # payload known the model stays exact and the error is the ZOH floor (measured 1.24×
    # the unloaded arm's: the heavier arm has its own); unknown, the missing
    # mass·acceleration drives an error of 260× (measured; asserted ≥ 10×)
    config = BASE.with_(controller__name="ctc-oracle", plant__payload__mass=2.0,
                        plant__payload__time=4.0)  # fmt: skip
    known = rms(config)
    unknown = rms(config.with_(controller__payload="unknown"))
    floor = rms(BASE.with_(controller__name="ctc-oracle"))
    assert np.all(known < 2.0 * floor), (known, floor)
    assert np.all(unknown > 10.0 * known), (unknown, known)
