"""The robustness study command."""

import json

from fcc_pin.cli import main
from fcc_pin.experiments.robustness import CASES


def test_robustness_writes_table_json_and_figures(tmp_path, capsys):
    out = tmp_path / "rob"
    code = main(["robustness", "--out", str(out), "--set", "sim.duration=2",
                 "--set", "metrics.window_periods=0.25"])  # fmt: skip
    assert code == 0
    doc = json.loads((out / "robustness.json").read_text())
    assert list(doc["cases"]) == list(CASES)
    for case in doc["cases"].values():
        assert {"tdc", "fcc"} <= set(case["controllers"])
        for metrics in case["controllers"].values():
            assert len(metrics["RMS"]) == 2 and metrics["saturated_samples"] >= 0
    for name in ("table.txt", "robustness_rms.png", "robustness_du.png"):
        assert (out / name).stat().st_size > 1000
    assert (out / "robustness_rms.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = capsys.readouterr().out
    assert "one-sample delay" in table and "FCC ΔVar%" in table
