"""One simulated log of the twin (known sigmoid friction), shared by the identification tests."""

import warnings

import numpy as np
import pytest

import fcc_pin
from fcc_pin.experiments.simulated_log import simulated_log
from fcc_pin.identification.log import write_log

TWIN = ["robot.name=panda-gaz", "plant.friction.preset=gaz2019", "controller.name=tdc",
        "plant.integrator=rk4", "sim.duration=3"]  # fmt: skip
"""A smooth law, so rk4 (4th order) makes the plant truth to the replay's precision."""

NOISE = {"q": 1e-5, "dq": 1e-3, "tau": 0.02}
"""Log noise (rad, rad/s, N·m): a 19-bit encoder's step, a filtered velocity, a torque sensor."""


@pytest.fixture(scope="session")
def twin_log(tmp_path_factory):
    """Raw samples, the midpoint log (clean, noisy, without dq) and its config and robot."""
    config = fcc_pin.load_config(None, TWIN)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t, q, dq, tau = simulated_log(config, stamp="start")
    period = config.sim.period
    mid = (t[:-1] + 0.5 * period, 0.5 * (q[:-1] + q[1:]), 0.5 * (dq[:-1] + dq[1:]), tau[:-1])
    rng = np.random.default_rng(7)
    noisy = (mid[0], *(x + NOISE[k] * rng.standard_normal(x.shape)
                       for k, x in zip(("q", "dq", "tau"), mid[1:], strict=True)))  # fmt: skip
    folder = tmp_path_factory.mktemp("logs")
    paths = {
        "clean": write_log(folder / "clean.csv", *mid),
        "noisy": write_log(folder / "noisy.csv", *noisy),
        "no_dq": write_log(folder / "no_dq.csv", mid[0], mid[1], None, mid[3]),
    }
    return {"config": config, "robot": fcc_pin.load_robot("panda-gaz"), "raw": (t, q, dq, tau),
            "mid": mid, "paths": paths, "period": period}  # fmt: skip
