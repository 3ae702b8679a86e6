"""fcc-pin replay: a simulated log of the twin replays to the filter's error."""

import csv
import json

import numpy as np

from fcc_pin.cli import main
from fcc_pin.identification.log import read_log, write_log
from fcc_pin.identification.replay import estimate_motion, replay

ARGS = ["--set", "robot.name=panda-gaz", "--set", "plant.friction.preset=gaz2019"]


def filter_error_torque(twin_log, motion):
    """M(q)·(q̈_filter − q̈_true), q̈_true the plant's exact mean over each hold period."""
    raw_dq, robot = twin_log["raw"][2], twin_log["robot"]
    error = motion.ddq - np.diff(raw_dq, axis=0) / twin_log["period"]
    return np.array([robot.mass_matrix(q) @ e for q, e in zip(motion.q, error, strict=True)])


def rms(x):
    return np.sqrt(np.mean(np.square(x), axis=0))


def test_a_noise_free_log_replays_to_the_filters_error(twin_log):
    robot, config = twin_log["robot"], twin_log["config"]
    log = read_log(twin_log["paths"]["clean"], 7, robot.name)
    result = replay(log, robot, config.plant.friction, window=21)
    expected = filter_error_torque(twin_log, estimate_motion(log, 21))
    # with q̇ exact and the model the plant's, τ − τ̂ = −M(q)·(q̈ error) + O(q̇ error):
    # measured within 6 % per joint; 10 % allowed
    assert np.all(rms(result.residual + expected) <= 0.1 * rms(expected))
    assert np.all(result.rms_residual <= 1.1 * rms(expected))
    assert np.all(result.ratio < 1e-3)  # 1.6e-4 … 8e-4 measured


def test_a_log_without_velocity_and_a_log_with_uneven_steps_replay(twin_log, tmp_path):
    robot, config = twin_log["robot"], twin_log["config"]
    t, q, dq, tau = twin_log["mid"]
    no_dq = replay(read_log(twin_log["paths"]["no_dq"], 7), robot, config.plant.friction)
    keep = np.arange(t.shape[0]) % 3 != 1  # steps of L and 2L
    uneven = write_log(tmp_path / "uneven.csv", t[keep], q[keep], dq[keep], tau[keep])
    sparse = replay(read_log(uneven, 7), robot, config.plant.friction)
    # differentiating q twice, or over a window twice as long in time, costs the filter
    # more (its error grows with the window's span): measured ≤ 5.7e-3 and ≤ 3.2e-3
    assert np.all(no_dq.ratio < 1e-2) and np.all(sparse.ratio < 1e-2)


def test_cli_json_and_out(twin_log, tmp_path, capsys):
    path = str(twin_log["paths"]["clean"])
    assert main(["replay", "--log", path, *ARGS, "--json", "--out", str(tmp_path / "o")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"joints", "rms_measured", "rms_residual", "ratio"}
    assert data["joints"] == [f"panda_joint{i}" for i in range(1, 8)]
    np.testing.assert_allclose(np.array(data["rms_residual"]) / data["rms_measured"],
                               data["ratio"], rtol=1e-12)  # fmt: skip
    assert (tmp_path / "o" / "replay.png").stat().st_size > 10_000
    with open(tmp_path / "o" / "replay_prediction.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:2] == ["t", "tau_hat_1"] and rows[0][-1] == "residual_7"
    residual = np.array([[float(x) for x in r[8:]] for r in rows[1:]])
    np.testing.assert_allclose(rms(residual), data["rms_residual"], rtol=1e-12)
    assert main(["replay", "--log", path, *ARGS]) == 0
    text = capsys.readouterr().out
    assert text.startswith("panda-gaz: replay of") and text.count("panda_joint") == 7


def test_the_stock_panda_replays_the_twin_worse(twin_log):
    import warnings

    import fcc_pin

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        stock = fcc_pin.load_robot("panda")
    log = read_log(twin_log["paths"]["clean"], 7)
    twin = replay(log, twin_log["robot"], twin_log["config"].plant.friction)
    other = replay(log, stock, twin_log["config"].plant.friction)
    # the stock URDF carries the hand (0.73 kg) on link 7 and c1z = −0.048 m
    assert np.all(other.ratio > 10 * twin.ratio)
