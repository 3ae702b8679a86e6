"""The one outcome type: statuses from results or errors, JSON round trip, raising."""

from __future__ import annotations

import math

import pytest

from fcc_pin.errors import ConfigError, FccPinError, SimulationDivergedError
from fcc_pin.runs import Metrics, RunOutcome, outcome_from


def _metrics() -> Metrics:
    return Metrics(MAV=[1e-3, math.nan], RMS=[5e-4, 2e-4], Var=[1e-7, 4e-8],
                   max_u=[10.0, 5.0], mean_du=[0.1, 0.05], window=(14.0, 20.0))  # fmt: skip


def test_the_status_follows_from_what_is_set_and_an_unknown_one_is_refused():
    assert RunOutcome(_metrics()).status == "ok"
    assert RunOutcome(None, error="bad").status == "error"
    assert RunOutcome(None, diverged_at=0.5).status == "diverged"
    with pytest.raises(ValueError, match="status = 'maybe'"):
        RunOutcome(None, status="maybe")


def test_errors_become_one_line_outcomes_that_keep_their_input_config():
    data = {"controller": {"eta": 1.0}}
    diverged = outcome_from(SimulationDivergedError("ran\naway", 0.25, 1), data)
    assert (diverged.status, diverged.diverged_at) == ("diverged", 0.25)
    assert diverged.message == "ran away" and diverged.config == data
    ours = outcome_from(ConfigError("sim.period = -1: expected > 0"), data)
    assert ours.error == "sim.period = -1: expected > 0" and ours.config == data
    try:
        raise KeyError("x")
    except KeyError as exc:
        theirs = outcome_from(exc, None)
    assert theirs.error.startswith("KeyError: 'x' (at ") and "test_outcome.py" in theirs.error
    assert theirs.config == {}


def test_raise_failure_raises_what_simulate_would_and_nothing_for_a_finished_run():
    RunOutcome(_metrics()).raise_failure()
    with pytest.raises(SimulationDivergedError, match="ran away") as caught:
        RunOutcome(None, diverged_at=0.25, message="ran away").raise_failure()
    assert caught.value.time == 0.25
    with pytest.raises(FccPinError, match="worker failed: BrokenProcessPool"):
        RunOutcome(None, error="worker failed: BrokenProcessPool").raise_failure()


def test_json_has_no_non_finite_numbers_and_reads_back_equal():
    outcome = RunOutcome(_metrics(), saturation=(3, 0), window_saturation=(1, 0),
                         last_saturation=15.5, wall_time=0.8)  # fmt: skip
    data = outcome.to_json()
    assert data["metrics"]["MAV"] == [1e-3, None] and "result" not in data
    back = RunOutcome.from_json(data)
    assert math.isnan(back.metrics.MAV[1])
    assert back.metrics.RMS == outcome.metrics.RMS and back.saturation == (3, 0)
    assert (back.status, back.last_saturation, back.wall_time) == ("ok", 15.5, 0.8)
