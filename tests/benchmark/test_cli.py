"""``fcc-pin benchmark``: refusals (exit 2, one line) and a --quick smoke run (slow)."""

from __future__ import annotations

import csv
import json

import pytest

from fcc_pin.cli import main


@pytest.mark.parametrize(("args", "text"), [
    (["--arms", "ur5,nope"], "--arms nope: unknown; expected some of paper-2dof"),
    (["--controllers", "pid"], "--controllers pid: unknown; expected some of tdc"),
    (["--seeds", "0"], "--seeds 0: expected an integer >= 1"),
    (["--workers", "0"], "--workers = 0: expected an integer >= 1"),
])  # fmt: skip
def test_refusals(args, text, capsys, tmp_path):
    assert main(["benchmark", "--out", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and text in err[0]


@pytest.mark.slow
def test_small_run_writes_every_file_and_caches_the_tuning(tmp_path, capsys):
    out, cache = tmp_path / "out", tmp_path / "cache"
    args = ["benchmark", "--quick", "--controllers", "tdc,ctc-oracle", "--arms", "paper-2dof",
            "--tasks", "sine", "--friction", "vc-high", "--sensing", "ideal", "--budget", "2",
            "--workers", "1",
            "--out", str(out), "--cache", str(cache), "--quiet"]  # fmt: skip
    assert main(args) == 0
    rows = list(csv.DictReader(open(out / "leaderboard.csv", encoding="utf-8")))
    assert [r["controller"] for r in rows] == ["ctc-oracle", "tdc"]
    results = [json.loads(x) for x in open(out / "results.jsonl", encoding="utf-8")]
    assert len(results) == 2 and all(r["config"]["robot"]["name"] == "paper-2dof"
                                     for r in results)  # fmt: skip
    assert (out / "leaderboard.html").is_file() and len(list(cache.glob("*.json"))) == 1
    tuning = json.loads((out / "tuning.json").read_text(encoding="utf-8"))
    assert tuning["tuning"]["paper-2dof/ideal"]["cached"] is False
    assert main(args) == 0  # a rerun reads the cache and does not retune
    tuning = json.loads((out / "tuning.json").read_text(encoding="utf-8"))
    assert tuning["tuning"]["paper-2dof/ideal"]["cached"] is True
    assert tuning["timings"]["tuning_runs"] == 0
