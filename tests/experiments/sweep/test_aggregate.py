"""A sweep's figure data (``sweep_findings``) from synthetic outcomes: no simulation."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcc_pin import load_config
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.analysis.findings import SweepFindings
from fcc_pin.experiments.sweep import SweepRun, build_spec, expand
from fcc_pin.experiments.sweep.aggregate import sweep_findings
from fcc_pin.runs import RunOutcome
from fcc_pin.runs.metrics import Metrics

BASE = load_config(None, ["sim.duration=1"])


def _outcome(rms: list[float], clipped: int = 0) -> RunOutcome:
    """A finished run whose RMS is ``rms`` (rad) per joint and MAV twice that."""
    n = len(rms)
    metrics = Metrics(MAV=[2 * r for r in rms], RMS=list(rms), Var=[r * r for r in rms],
                      max_u=[1.0] * n, mean_du=[0.1] * n, window=(0.5, 1.0))  # fmt: skip
    return RunOutcome(metrics, saturation=(clipped,) * n, window_saturation=(clipped,) * n)


def _run(spec, outcomes) -> SweepRun:
    points = expand(spec, BASE)
    return SweepRun(spec, BASE, points, dict(outcomes), Path("unused"), 0, 0, 0.0)


def test_one_key_gives_lines_with_the_unit_and_a_log_scale():
    spec = build_spec(BASE, grid=["controller.eta=log:100:1e4:3"])
    run = _run(spec, {i: _outcome([0.01 * (i + 1), 0.02 * (i + 1)]) for i in range(3)})
    data = sweep_findings(run, "RMS_j2")
    assert isinstance(data, SweepFindings)
    assert data.layout == "lines" and data.keys == ("controller.eta",)
    assert data.key_labels == ("controller.eta (1/s²)",) and data.key_scales == ("log",)
    assert data.metric_label == "RMS, joint 2 (rad)"
    assert data.joint_label == "RMS, per joint (rad)" and data.base_name == "RMS"
    np.testing.assert_array_equal(data.metric, [0.02, 0.04, 0.06])
    np.testing.assert_array_equal(data.per_joint, [[0.01, 0.02], [0.02, 0.04], [0.03, 0.06]])
    assert data.unstable.tolist() == [False, False, False] and data.seeds == 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        data.layout = "scatter"  # type: ignore[misc]


def test_two_grid_keys_give_a_heat_map_and_lists_scale_by_their_span():
    spec = build_spec(BASE, grid=["controller.eta=100,2000", "plant.friction.fc=0:50:3"])
    data = sweep_findings(_run(spec, {}), "RMS")
    assert data.layout == "heatmap"
    assert data.key_labels == ("controller.eta (1/s²)", "plant.friction.fc (N·m)")
    assert data.key_scales == ("auto", "linear")
    assert data.values == tuple((eta, fc) for eta in (100, 2000) for fc in (0.0, 25.0, 50.0))
    # nothing finished: every point pending, hence unstable, with no metric
    assert data.unstable.all() and np.isnan(data.metric).all() and data.per_joint.shape == (6, 1)


def test_samples_give_a_scatter_with_the_ranges_scales():
    spec = build_spec(BASE, lhs=["controller.eta=log:100:1e4", "plant.friction.fc=0:50"],
                      samples=3)  # fmt: skip
    data = sweep_findings(_run(spec, {}), "MAV_max")
    assert data.layout == "scatter" and data.key_scales == ("log", "linear")
    assert data.metric_label.startswith("MAV") and "worst joint" in data.metric_label


def test_nothing_to_draw_without_points():
    spec = build_spec(BASE, grid=["controller.eta=100,2000"])
    empty = SweepRun(spec, BASE, [], {}, Path("unused"), 0, 0, 0.0)
    data = sweep_findings(empty, "RMS")
    assert data.layout is None and data.values == () and data.per_joint.shape == (0, 1)


def test_a_bad_metric_is_a_config_error():
    spec = build_spec(BASE, grid=["controller.eta=100,2000"])
    with pytest.raises(ConfigError, match="RMSE"):
        sweep_findings(_run(spec, {}), "RMSE")


@settings(max_examples=25, deadline=None)
@given(
    rms=st.lists(st.floats(1e-6, 1.0), min_size=3, max_size=3),
    failed=st.sets(st.integers(0, 2), max_size=3),
    clipped=st.sets(st.integers(0, 2), max_size=3),
)
def test_seeds_average_the_finished_runs_and_any_bad_seed_marks_the_point(rms, failed, clipped):
    spec = build_spec(BASE, grid=["controller.eta=100"], seeds=3)
    diverged = RunOutcome(None, diverged_at=0.1, message="diverged")
    outcomes = {i: diverged if i in failed else _outcome([r], clipped=int(i in clipped))
                for i, r in enumerate(rms)}  # fmt: skip
    data = sweep_findings(_run(spec, outcomes), "RMS")
    finished = [r for i, r in enumerate(rms) if i not in failed]
    expected = float(np.mean(finished)) if finished else math.nan
    assert data.seeds == 3 and data.values == ((100,),)
    np.testing.assert_allclose(data.metric, [expected], rtol=1e-15)  # NaN == NaN here
    assert data.unstable.tolist() == [bool(failed) or bool(clipped - failed)]
