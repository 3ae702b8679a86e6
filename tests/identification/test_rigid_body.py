"""identify --rigid-body: the stock panda's wrong link 7 is corrected from a twin log."""

import warnings

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import fcc_pin
from fcc_pin.identification.fit import identify
from fcc_pin.identification.log import read_log
from fcc_pin.identification.replay import estimate_motion
from fcc_pin.identification.rigid_body import (
    _from_theta,
    _to_theta,
    base_parameters,
    is_consistent,
    model_parameters,
    regressor,
)


@settings(max_examples=50, deadline=None)
@given(theta=st.lists(st.floats(-2, 2), min_size=10, max_size=10))
def test_every_log_cholesky_point_is_a_rigid_body_and_round_trips(theta):
    pi = _from_theta(np.array(theta))
    assert is_consistent(pi)
    np.testing.assert_allclose(_from_theta(_to_theta(pi)), pi, rtol=1e-9, atol=1e-12)


def test_the_regressor_is_rnea_and_the_stock_panda_is_corrected(twin_log):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        stock = fcc_pin.load_robot("panda")
    twin = twin_log["robot"]
    log = read_log(twin_log["paths"]["clean"], 7)
    motion = estimate_motion(log, 21)
    Y = regressor(stock, motion.q, motion.dq, motion.ddq)
    # Y·π is RNEA for any π: the twin's π on the stock regressor gives the twin's torque
    from fcc_pin.identification.replay import rigid_body_torque

    np.testing.assert_allclose((Y @ model_parameters(twin)).reshape(log.tau.shape),
                               rigid_body_torque(twin, motion), atol=1e-9)  # fmt: skip
    base = base_parameters(Y)
    truth = base.of(model_parameters(twin))
    assert np.abs(base.of(model_parameters(stock)) - truth).max() > 0.25  # the hand
    _, result, _ = identify(log, stock, "sigmoid", rigid_body=True)
    body = result.extra["rigid_body"]
    pi = np.array(body["dynamic_parameters"]).ravel()
    assert body["physically_consistent"] and is_consistent(pi)
    assert body["base_parameters"] == base.rank == 43
    # measured 1.1e-3 (kg·m, kg·m²): the filter's error, as for the friction
    assert np.abs(base.of(pi) - truth).max() < 5e-3
    assert np.all(result.ratio < 0.02)  # the stock model alone: 0.15-0.45
