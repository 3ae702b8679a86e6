"""Long runs in bounded memory: decimated logs, exact metrics over the full-rate window."""

from __future__ import annotations

import numpy as np
import pytest

from fcc_pin import ConfigError, Result, compute_metrics, load_config, simulate
from fcc_pin.loop.memory import (
    CHUNK,
    LOG_BUDGET,
    logged_rows,
    resolve_log_every,
    row_bytes,
    run_memory_bytes,
)

# 30 s: 30 000 samples, several chunks; the window is the last 3 × 4 s = 12 000 samples.
LONG = ["sim.duration=30", "plant.friction.fv=50", "plant.friction.fc=50",
        "controller.mbar=0.15"]  # fmt: skip


@pytest.fixture(scope="module")
def full(paper_robot):  # noqa: ANN001, ANN201
    return simulate(load_config(None, [*LONG, "sim.log_every=1"]), robot=paper_robot)


@pytest.fixture(scope="module")
def decimated(paper_robot):  # noqa: ANN001, ANN201
    return simulate(load_config(None, [*LONG, "sim.log_every=7"]), robot=paper_robot)


@pytest.mark.slow
def test_a_decimated_run_keeps_every_seventh_sample_of_the_same_run(full, decimated):
    assert full.config.n_steps > 3 * CHUNK and decimated.log_every == 7
    for name in ("t", "q", "dq", "q_des", "dq_des", "ddq_des", "u", "u_cmd"):
        np.testing.assert_array_equal(getattr(decimated, name), getattr(full, name)[::7])
    for key, trace in full.traces.items():
        np.testing.assert_array_equal(decimated.traces[key], trace[::7])
    assert decimated.controller_state == full.controller_state
    np.testing.assert_array_equal(decimated.saturation_count, full.saturation_count)


@pytest.mark.slow
def test_metrics_of_a_decimated_run_are_those_of_the_fully_logged_run(full, decimated):
    assert full.tail is None and decimated.tail["t"].shape[0] == 12_000
    assert compute_metrics(decimated) == compute_metrics(full)
    assert compute_metrics(decimated, 1.5) == compute_metrics(full, 1.5)
    with pytest.raises(ConfigError, match="kept only its last 12000 samples"):
        compute_metrics(decimated, 4)
    np.testing.assert_array_equal(decimated.tail["trace_f"], full.traces["f"][-12_000:])


@pytest.mark.slow
def test_a_decimated_result_saves_and_loads_with_its_window_and_config(decimated, tmp_path):
    loaded = Result.load(decimated.save(tmp_path / "run"))
    assert loaded.log_every == 7 and loaded.config.sim.log_every == 7
    assert compute_metrics(loaded) == compute_metrics(decimated)
    np.testing.assert_array_equal(loaded.q, decimated.q)


def test_auto_decimation_keeps_a_three_hour_run_within_the_log_budget():
    short = load_config(None, ["sim.duration=20"])
    assert resolve_log_every(short, 2) == 1 and short.sim.log_every == "auto"
    long = load_config(None, ["sim.duration=10800"])  # 10.8 M samples
    every = resolve_log_every(long, 2)
    assert every > 1
    assert logged_rows(long.n_steps, every) * row_bytes(2) <= LOG_BUDGET
    assert logged_rows(long.n_steps, every - 1) * row_bytes(2) > LOG_BUDGET  # the smallest
    assert run_memory_bytes(long, 2, 12_000) < 0.5 * 1024**3


def test_the_resolved_decimation_is_saved_beside_the_data(paper_robot):
    result = simulate(load_config(None, ["sim.duration=0.1", "controller.mbar=0.15"]),
                      robot=paper_robot)  # fmt: skip
    assert result.config.sim.log_every == 1 and result.tail is None


def test_inputs_drawn_per_sample_still_count_and_an_impossible_run_is_refused():
    noisy = load_config(None, ["sim.duration=1e7", "sensing.noise.position=1e-5"])
    with pytest.raises(ConfigError, match=r"^sim\.duration = 1e\+07 s: the run would keep"):
        simulate(noisy)
