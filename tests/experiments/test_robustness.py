"""The robustness study command: every case acts inside the run, and the study's findings.

One 12-s run of ``fcc-pin robustness`` (about 30 s on 2 cores), metrics over the last half
reference period, 10–12 s: the step, impulse and payload all happen at t = 10 s, so each
lies inside the window. The findings asserted are those README.md states, with the
margins measured on this run in the comments.
"""

import json

import numpy as np
import pytest

from fcc_pin import load_config
from fcc_pin.cli import main
from fcc_pin.experiments.robustness import CASES, case_config

DURATION, WINDOW_PERIODS = 12.0, 0.5
WINDOW_START = DURATION - WINDOW_PERIODS * 4.0  # the reference period is 4 s
EVENTS = ("step disturbance", "impulse disturbance", "payload +2 kg at 10 s")
UNSTABLE_FCC = ("encoder 2^16, differentiated, 50 Hz filter", "one-sample delay")
PAPER = "paper (normal friction)"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("rob") / "rob"
    code = main(["robustness", "--out", str(out), "--set", f"sim.duration={DURATION:g}",
                 "--set", f"metrics.window_periods={WINDOW_PERIODS:g}"])  # fmt: skip
    assert code == 0
    return out, json.loads((out / "robustness.json").read_text())


def rms(doc, case, name):
    return float(np.mean(doc["cases"][case]["controllers"][name]["RMS"]))


@pytest.mark.slow
def test_robustness_writes_table_json_and_figures(study, capsys):
    out, doc = study
    assert list(doc["cases"]) == list(CASES)
    for case in doc["cases"].values():
        assert set(case["controllers"]) == {"tdc", "ntsm", "fcc"}
        for metrics in case["controllers"].values():
            assert len(metrics["RMS"]) == 2
            assert metrics["window"] == pytest.approx([WINDOW_START, DURATION - 1e-3])
    for name in ("table.txt", "robustness_rms.png", "robustness_du.png"):
        assert (out / name).stat().st_size > 1000
    assert (out / "robustness_rms.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = (out / "table.txt").read_text()
    assert "one-sample delay" in table and "FCC ΔVar%" in table


@pytest.mark.slow
def test_fcc_improvement_is_remark_4_of_the_saved_variances(study):
    _, doc = study
    for case, gains in doc["fcc_improvement_var_pct"].items():
        by = doc["cases"][case]["controllers"]
        tdc, fcc = np.array(by["tdc"]["Var"]), np.array(by["fcc"]["Var"])
        np.testing.assert_allclose(gains, (tdc - fcc) / tdc * 100.0, rtol=1e-12)


def test_every_event_happens_inside_the_run_and_the_metrics_window():
    base = load_config(None, [f"sim.duration={DURATION:g}"])
    for case in EVENTS:
        config = case_config(base, case, "fcc")
        start = config.plant.payload.time if "payload" in case else config.plant.disturbance.start
        assert WINDOW_START <= start < DURATION, (case, start)


@pytest.mark.slow
def test_every_event_case_changes_the_errors_it_claims_to(study):
    # Each event raises every controller's error in the window above the paper case's
    # (measured +4.8 % for TDC under the step, which TDE absorbs one period late, … +117 %
    # for FCC after the impulse).
    _, doc = study
    for case in (*EVENTS, "sine disturbance"):
        for name in ("tdc", "ntsm", "fcc"):
            assert rms(doc, case, name) > 1.02 * rms(doc, PAPER, name), (case, name)
    # The impulse (300 N·m for 10 ms) and the payload (+2 kg) act most on FCC: ≥ +50 %.
    for case in ("impulse disturbance", "payload +2 kg at 10 s"):
        assert rms(doc, case, "fcc") > 1.5 * rms(doc, PAPER, "fcc")


@pytest.mark.slow
def test_fcc_beats_tdc_by_over_90_percent_in_ten_of_twelve_cases(study):
    _, doc = study
    gains = doc["fcc_improvement_var_pct"]
    for case in CASES:
        if case not in UNSTABLE_FCC:
            assert min(gains[case]) > 90.0, (case, gains[case])  # measured ≥ 94.5 %


@pytest.mark.slow
def test_coarse_encoders_and_delay_destabilise_default_fcc_but_not_tdc(study):
    _, doc = study
    for case in UNSTABLE_FCC:
        by = doc["cases"][case]["controllers"]
        assert max(doc["fcc_improvement_var_pct"][case]) < 0.0  # FCC worse than TDC
        assert by["fcc"]["saturated_samples"] > 100 and by["tdc"]["saturated_samples"] == 0
        assert rms(doc, case, "fcc") > 3 * rms(doc, case, "tdc")
        assert rms(doc, case, "tdc") < 1.2 * rms(doc, PAPER, "tdc")  # TDC: measured +10 %


@pytest.mark.slow
def test_fcc_beats_ntsm_with_a_differentiated_fine_encoder(study):
    _, doc = study
    case = "encoder 2^20, differentiated"
    assert rms(doc, case, "fcc") < 0.95 * rms(doc, case, "ntsm")  # measured 0.87
    assert rms(doc, PAPER, "ntsm") < 0.5 * rms(doc, PAPER, "fcc")  # but not in the paper case


@pytest.mark.slow
def test_fcc_chatters_less_than_ntsm_wherever_neither_saturates(study):
    _, doc = study
    for case, entry in doc["cases"].items():
        by = entry["controllers"]
        if by["fcc"]["saturated_samples"] or by["ntsm"]["saturated_samples"]:
            continue
        assert np.mean(by["fcc"]["mean_du"]) < np.mean(by["ntsm"]["mean_du"]), case
