"""The command line as a user runs it."""

import json
import subprocess
import sys

import pytest

from fcc_pin.cli import main

SHORT = ["--set", "sim.duration=4", "--set", "metrics.window_periods=0.5"]


def test_reproduce_writes_results_json_in_the_documented_shape(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["reproduce", "--out", str(out), *SHORT]) == 0
    doc = json.loads((out / "results.json").read_text())
    assert set(doc["scenarios"]) == {"none", "normal", "significant"}
    for scenario in doc["scenarios"].values():
        for ctrl in ("tdc", "fcc"):
            for key in ("MAV", "RMS", "Var"):
                assert len(scenario[ctrl][key]) == 2
    assert doc["config"]["sim"]["duration"] == 4.0
    run = out / "runs" / "normal" / "fcc"
    assert (run / "timeseries.npz").is_file()
    cfg = json.loads((run / "config.json").read_text())["config"]
    assert (cfg["plant"]["friction"]["fv"], cfg["plant"]["friction"]["fc"]) == (50.0, 50.0)
    table = capsys.readouterr().out
    assert "(96.105)" in table and "significant" in table


def test_reproduce_refuses_an_existing_directory_and_leaves_nothing(tmp_path, capsys):
    out = tmp_path / "res"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert main(["reproduce", "--out", str(out), *SHORT]) == 2
    assert "already exists" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["res"]
    assert (out / "keep.txt").read_text() == "mine"


def test_simulate_json_prints_metrics_and_the_resolved_config(capsys):
    code = main(["simulate", "--json", "--set", "sim.duration=1",
                 "--set", "controller.name=tdc", "--set", "plant.friction.fc=[5, 10]"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["config"]["controller"]["name"] == "tdc"
    assert doc["config"]["plant"]["friction"]["fc"] == [5.0, 10.0]
    assert len(doc["metrics"]["RMS"]) == 2


@pytest.mark.parametrize(
    "args, message",
    [
        (["simulate", "--set", "sim.period=-1"], "sim.period = -1.0: expected a value > 0"),
        (["simulate", "--set", "robot.name=ur55"], "did you mean 'ur5'"),
        (["simulate", "--set", "controller.nme=1"], "did you mean controller.name?"),
    ],
)
def test_bad_input_is_one_line_on_stderr_with_exit_code_2(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_check_model_shows_the_errata():
    proc = subprocess.run([sys.executable, "-m", "fcc_pin.cli", "check-model"],
                          capture_output=True, text=True, check=False)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "DIFFERS (erratum)" in proc.stdout and "7.357" in proc.stdout
