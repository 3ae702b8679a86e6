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


def test_error_is_the_zoh_floor_proportional_to_the_period():
    # viscous friction is single-valued: the oracle cancels model and friction exactly,
    # so what is left is the zero-order hold's O(L) error (see controllers/ctc.py)
    oracle = BASE.with_(controller__name="ctc-oracle")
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
