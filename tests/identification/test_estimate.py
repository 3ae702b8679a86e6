"""The time estimate of replay/identify: counted from the log's size, priced per value/sample.

No wall clock: ``aba`` and the share of a core are fixed where estimates are compared.
"""

import numpy as np
import pytest

import fcc_pin.identification.estimate as estimate
from fcc_pin import progress
from fcc_pin.identification.fit import identify
from fcc_pin.identification.log import read_log

FLOOR = 1e-6


@pytest.fixture
def fixed(monkeypatch):
    monkeypatch.setattr(estimate, "aba_seconds", lambda model: FLOOR)
    monkeypatch.setattr(estimate, "share_now", lambda model: 1.0)
    monkeypatch.setattr(progress.os, "getloadavg", lambda: (0.0, 0.0, 0.0))


def test_the_log_is_counted_without_parsing(twin_log, tmp_path):
    for name, path in twin_log["paths"].items():
        log = read_log(path, 7)
        columns = 1 + (2 if name == "no_dq" else 3) * 7  # t, q, [dq], tau
        assert estimate.log_size(path) == (log.t.shape[0], columns)
    assert estimate.log_size(tmp_path / "missing.csv") == (0, 0)


def test_the_estimate_is_the_log_size_times_the_measured_costs(twin_log, fixed):
    path, robot = twin_log["paths"]["clean"], twin_log["robot"]
    rows, columns = estimate.log_size(path)
    read = rows * columns * estimate.LOG_VALUE_ABA * FLOOR
    assert estimate.log_seconds(path, robot) == pytest.approx(
        read + rows * 7 * estimate.REPLAY_ABA * FLOOR
    )
    for law, cost in estimate.FIT_ABA.items():
        fit = rows * 7 * cost * FLOOR
        assert estimate.log_seconds(path, robot, law) == pytest.approx(read + fit)
        rigid = rows * 7 * estimate.RIGID_BODY_ABA * FLOOR
        assert estimate.log_seconds(path, robot, law, True) == pytest.approx(read + fit + rigid)
    # stribeck's iterations cost most, viscous-coulomb (a linear fit) least
    assert estimate.FIT_ABA["viscous-coulomb"] < estimate.FIT_ABA["sigmoid"]
    assert estimate.FIT_ABA["sigmoid"] < estimate.FIT_ABA["stribeck"]


@pytest.mark.parametrize("rigid_body", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_identify_reports_each_joints_fit(twin_log, rigid_body):
    log = read_log(twin_log["paths"]["clean"], 7)
    calls = []
    fit, _, _ = identify(log, twin_log["robot"], "viscous-coulomb", rigid_body=rigid_body,
                         progress=lambda done, total: calls.append((done, total)))  # fmt: skip
    total = 14 if rigid_body else 7
    assert calls == [(k, total) for k in range(1, total + 1)]
    plain, _, _ = identify(log, twin_log["robot"], "viscous-coulomb", rigid_body=rigid_body)
    for name in fit.values:  # reporting changes nothing
        np.testing.assert_array_equal(fit.values[name], plain.values[name])
