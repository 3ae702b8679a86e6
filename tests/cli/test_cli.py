"""The command line as a user runs it: reproduce, simulate (--json, --save, --html, --view)."""

import base64
import io
import json
import os
import re
import select
import signal
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest
import umsgpack

from fcc_pin import Result, compute_metrics, load_config, simulate
from fcc_pin.cli import main
from fcc_pin.experiments.paper import PAPER

SHORT = ["--set", "sim.duration=4", "--set", "metrics.window_periods=0.5"]


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "res"
    capture = pytest.MonkeyPatch()  # capsys is function-scoped; the run is shared
    buffer = io.StringIO()
    capture.setattr(sys, "stdout", buffer)
    try:
        code = main(["reproduce", "--out", str(out), "--no-studies", *SHORT])
    finally:
        capture.undo()
    assert code == 0
    return out, json.loads((out / "results.json").read_text()), buffer.getvalue()


@pytest.mark.slow
def test_reproduce_writes_results_json_in_the_documented_shape(reproduced):
    out, doc, _ = reproduced
    assert set(doc["scenarios"]) == {"none", "normal", "significant"}
    for scenario in doc["scenarios"].values():
        for ctrl in ("tdc", "fcc"):
            for key in ("MAV", "RMS", "Var", "max_u", "mean_du"):
                assert len(scenario[ctrl][key]) == 2
    assert doc["config"]["sim"]["duration"] == 4.0
    assert doc["scenario_friction"]["normal"] == {"fv": 50.0, "fc": 50.0}
    run = out / "runs" / "normal" / "fcc"
    assert (run / "timeseries.npz").is_file()
    cfg = json.loads((run / "config.json").read_text())["config"]
    assert (cfg["plant"]["friction"]["fv"], cfg["plant"]["friction"]["fc"]) == (50.0, 50.0)


@pytest.mark.slow
def test_results_json_improvements_are_remark_4_of_its_own_variances(reproduced):
    _, doc, _ = reproduced
    for scenario, by in doc["scenarios"].items():
        tdc = np.array(by["tdc"]["Var"])
        gains = doc["improvement_var_pct"][scenario]
        assert set(gains) == set(by) - {"tdc"}
        for name, values in gains.items():
            expected = (tdc - np.array(by[name]["Var"])) / tdc * 100.0
            np.testing.assert_allclose(values, expected, rtol=1e-12)


@pytest.mark.slow
def test_results_json_metrics_obey_their_identities_and_window(reproduced):
    _, doc, _ = reproduced
    for by in doc["scenarios"].values():
        for m in by.values():
            mav, rms, v = (np.array(m[k]) for k in ("MAV", "RMS", "Var"))
            assert np.all(mav >= rms) and np.all(rms**2 >= v * (1 - 1e-12))
            assert m["window"] == pytest.approx([2.0, 3.999])  # last half of a 4-s period


@pytest.mark.slow
def test_results_json_metrics_are_those_of_the_saved_time_series(reproduced):
    out, doc, _ = reproduced
    for scenario, by in doc["scenarios"].items():
        for name, m in by.items():
            result = Result.load(out / "runs" / scenario / name)
            again = compute_metrics(result).to_dict()
            for key in ("MAV", "RMS", "Var", "max_u", "mean_du"):
                np.testing.assert_allclose(m[key], again[key], rtol=1e-12, err_msg=key)


@pytest.mark.slow
def test_reproduce_table_prints_our_improvement_beside_the_papers(reproduced):
    _, doc, table = reproduced
    for scenario, paper in PAPER["improvement_var_pct"].items():
        ours = doc["improvement_var_pct"][scenario]["fcc"]
        (row,) = [line for line in table.splitlines()
                  if re.match(rf"{scenario}\s+fcc\s", line)]  # fmt: skip
        for j in range(2):
            assert f"{ours[j]:9.3f} {f'({paper[j]:.3f})':>8}" in row, row


def test_reproduce_refuses_an_existing_directory_and_leaves_nothing(tmp_path, capsys):
    out = tmp_path / "res"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert main(["reproduce", "--out", str(out), *SHORT]) == 2
    err = capsys.readouterr().err
    assert f"{out}" in err and "already exists and is not empty" in err and "--force" in err
    assert [p.name for p in tmp_path.iterdir()] == ["res"]
    assert (out / "keep.txt").read_text() == "mine"


def test_simulate_json_prints_metrics_and_the_resolved_config(capsys):
    code = main(["simulate", "--json", "--set", "sim.duration=1",
                 "--set", "controller.name=tdc", "--set", "plant.friction.fc=[5, 10]"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["config"]["controller"]["name"] == "tdc"
    assert doc["config"]["plant"]["friction"]["fc"] == [5.0, 10.0]
    assert doc["config"]["controller"]["mbar"] == 0.15  # "auto", resolved on the paper's arm
    assert doc["config"]["sim"]["log_every"] == 1  # "auto", resolved
    assert len(doc["metrics"]["RMS"]) == 2 and doc["info"]["samples"] == 1000


def test_simulate_save_writes_a_loadable_run_with_its_metrics(tmp_path, capsys):
    target = tmp_path / "run"
    code = main(["simulate", "--save", str(target), "--set", "sim.duration=0.5",
                 "--set", "controller.name=tdc"])  # fmt: skip
    assert code == 0
    stdout = capsys.readouterr().out
    assert f"saved {target}/timeseries.npz and config.json" in stdout
    result = Result.load(target)
    assert result.config.controller.name == "tdc" and result.t.shape == (500,)
    m = compute_metrics(result)
    (row,) = [line for line in stdout.splitlines() if line.startswith("joint1 ")]
    assert f"{m.MAV[0]:12.3e}{m.RMS[0]:12.3e}{m.Var[0]:12.3e}" in row


def _commands(html):
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(blob)) for blob in blobs]


def test_simulate_html_writes_an_offline_animation_of_the_run(tmp_path, capsys):
    path = tmp_path / "anim.html"
    code = main(["simulate", "--html", str(path), "--time-scale", "0.5",
                 "--set", "sim.duration=0.5"])  # fmt: skip
    assert code == 0
    assert f"wrote {path}" in capsys.readouterr().err
    html = path.read_text(encoding="utf-8")
    assert html.lstrip().startswith("<!DOCTYPE html>") and "new MeshCat.Viewer" in html
    (anim,) = [c for c in _commands(html) if c["type"] == "set_animation"]
    clip = {a["path"]: a["clip"] for a in anim["animations"]}[
        "/meshcat/fcc_pin/robot/visuals/link1_0"]
    assert clip["fps"] == pytest.approx(30 * 0.5)
    keys = {track["name"]: track["keys"] for track in clip["tracks"]}
    last = keys[".position"][-1]["time"] / clip["fps"]
    assert last == pytest.approx(0.499 / 0.5, abs=1.0 / 30)  # 0.5 s played at half speed


@pytest.mark.slow
def test_simulate_view_serves_meshcat_on_loopback_until_interrupted():
    proc = subprocess.Popen(
        [sys.executable, "-m", "fcc_pin.cli", "simulate", "--view", "--set", "sim.duration=0.3"],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        url, lines, deadline = None, [], time.monotonic() + 120
        while url is None and time.monotonic() < deadline and proc.poll() is None:
            ready, _, _ = select.select([proc.stdout], [], [], 1.0)
            if ready:
                line = proc.stdout.readline()
                lines.append(line)
                found = re.search(r"meshcat: open (http://127\.0\.0\.1:\d+/static/)", line)
                url = found.group(1) if found else None
        assert url is not None, (lines, proc.poll())
        with urllib.request.urlopen(url, timeout=10) as response:
            assert response.status == 200 and b"MeshCat" in response.read()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 0, err
        assert "viewer stopped" in out
        with pytest.raises(OSError):  # the server went with it
            urllib.request.urlopen(url, timeout=5)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.mark.parametrize(
    "args, message",
    [
        (["simulate", "--set", "sim.period=-1"], "sim.period = -1.0: expected a value > 0"),
        (["simulate", "--set", "robot.name=ur55"], "robot.name = 'ur55'"),
        (["simulate", "--set", "controller.nme=1"], "did you mean controller.name?"),
    ],
)
def test_bad_input_is_one_line_on_stderr_with_exit_code_2(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("fcc-pin: error: ") and message in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_check_model_shows_the_errata():
    proc = subprocess.run([sys.executable, "-m", "fcc_pin.cli", "check-model"],
                          capture_output=True, text=True, check=False)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "DIFFERS (erratum)" in proc.stdout and "7.357" in proc.stdout


@pytest.mark.slow
def test_reproduce_checks_its_own_numbers_at_half_the_substep(reproduced):
    out, doc, _ = reproduced
    check = json.loads((out / "substep_check.json").read_text())
    assert check["substeps"] == 10 and len(check["rows"]) == 4
    for row in check["rows"]:
        scenario, ctrl = row["scenario"], row["controller"]
        assert row["var_n"] == doc["scenarios"][scenario][ctrl]["Var"]  # the reported runs
        change = [100 * (f - c) / f for f, c in zip(row["var_2n"], row["var_n"], strict=True)]
        assert row["change_pct"] == pytest.approx(change, rel=1e-12)
        assert row["estimated_distance_pct"] == pytest.approx([-2 * c for c in change])
    # The 20-sub-step runs are simulate()'s, bit for bit.
    row = check["rows"][1]
    config = load_config(None, [*SHORT[1::2], f"controller.name={row['controller']}",
                                f"plant.friction.fv={doc['scenario_friction'][row['scenario']]['fv']}",
                                f"plant.friction.fc={doc['scenario_friction'][row['scenario']]['fc']}",
                                "sim.substeps=20"])  # fmt: skip
    assert compute_metrics(simulate(config)).Var == row["var_2n"]
    report = (out / "report.md").read_text()
    assert "Convergence check of this report's numbers" in report
    assert "`fcc-pin reproduce --studies` runs them" in report
