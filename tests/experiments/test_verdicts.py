"""Three verdicts per claim: each predicate recomputed independently from metrics."""

import math

import numpy as np
import pytest

from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.paper import default_base_config, scenario_config
from fcc_pin.experiments.transient import TransientMetrics
from fcc_pin.experiments.tuning import Case, TuningProtocol, TuningResult
from fcc_pin.experiments.tuning.evaluation import (
    ConditionRuns,
    Evaluated,
    box_stats,
    evaluation_configs,
)
from fcc_pin.experiments.tuning.protocol import Candidate, TunedController
from fcc_pin.experiments.tuning.verdicts import CLAIMS, best_in_all, judge_claims
from fcc_pin.runs import RunOutcome

TRIO = ("tdc", "ntsm", "fcc")


def metrics(mav, rms, var):
    return Metrics(MAV=list(mav), RMS=list(rms), Var=list(var), max_u=[0.0, 0.0],
                   mean_du=[0.0, 0.0], window=(8.0, 20.0))  # fmt: skip


def transient(peak, settling):
    return TransientMetrics(np.array(peak, float), np.array(settling, float),
                            np.zeros(2), np.zeros((1, 2)), 4.0)  # fmt: skip


def box(iqr, spread):
    pairs = zip(iqr, spread, strict=True)
    return tuple({"iqr": a, "whisker_range": b, "outliers": 0} for a, b in pairs)


def condition(name, by_scenario, transients=None, boxes=None):
    runs = ConditionRuns(name, {n: {} for n in TRIO})
    for scenario, by in by_scenario.items():
        for n, m in by.items():
            b = boxes.get(n, ()) if boxes and scenario == "significant" else ()
            runs.runs[("reference", scenario, n)] = Evaluated(RunOutcome(m), None, b)
    for (start, n), t in (transients or {}).items():
        zero = RunOutcome(metrics([0] * 2, [0] * 2, [0] * 2))
        runs.runs[(start, "significant", n)] = Evaluated(zero, t)
    return runs


GOOD = {"tdc": metrics([3, 3], [2, 2], [4, 4]), "ntsm": metrics([2, 2], [1.5, 1.5], [2, 2]),
        "fcc": metrics([1, 1], [1, 1], [1, 1])}  # fmt: skip
# FCC loses one index on one joint to NTSM: RMS of joint 2.
MIXED = {**GOOD, "fcc": metrics([1, 1], [1, 1.6], [1, 1])}


def test_best_in_all_is_every_index_on_every_joint():
    assert best_in_all(GOOD, TRIO, "fcc") is True
    assert best_in_all(MIXED, TRIO, "fcc") is False
    tie = {**GOOD, "ntsm": GOOD["fcc"]}
    assert best_in_all(tie, TRIO, "fcc") is True  # a tie is not beaten
    assert best_in_all({"fcc": GOOD["fcc"]}, TRIO, "fcc") is None


def test_claims_7_8_9_recomputed_from_the_metrics():
    paper = condition("paper", {"normal": GOOD, "significant": MIXED})
    tuned = condition("tuned-ideal", {"normal": MIXED, "significant": MIXED})
    real = condition("tuned-realistic", {"normal": MIXED, "significant": GOOD})
    got = {c.number: c for c in judge_claims({"paper": paper, "tuned-ideal": tuned,
                                              "tuned-realistic": real})}  # fmt: skip
    assert [v.holds for v in got[7].verdicts] == [True, False, False]
    assert [v.holds for v in got[8].verdicts] == [False, False, True]
    assert got[7].change() == "tuning" and got[8].change() == "sensing"
    # claim 9: FCC/NTSM ratios per index and joint, < 1 everywhere to hold
    v9 = got[9].verdicts
    assert v9[0].holds is True and v9[1].holds is False
    ratios = v9[1].numbers["fcc_over_ntsm"]
    assert ratios["RMS"] == pytest.approx([1 / 1.5, 1.6 / 1.5]) and ratios["Var"] == [0.5, 0.5]
    assert got[9].change() == "tuning"
    # without transient or box data claims 13 and 22 are not testable, not failed
    assert all(v.holds is None for v in got[13].verdicts + got[22].verdicts)
    assert set(CLAIMS) == {7, 8, 9, 13, 22}


def test_claim_13_peak_from_rest_and_settling_from_rest_and_offset():
    peak = {"tdc": [0.3, 0.2], "ntsm": [0.2, 0.1], "fcc": [0.1, 0.1]}
    settle = {"tdc": [2.0, 2.0], "ntsm": [1.0, 1.5], "fcc": [0.5, 1.0]}
    ts = {(st, n): transient(peak[n], settle[n]) for st in ("rest", "offset") for n in TRIO}
    ok = judge_claims({"paper": condition("paper", {}, ts)})
    v = next(c for c in ok if c.number == 13).verdicts[0]
    assert v.holds is True and v.numbers["peak_first_cycle_rest"]["fcc"] == [0.1, 0.1]
    never = dict(ts)
    never[("offset", "fcc")] = transient(peak["fcc"], [0.5, math.inf])  # never settles
    bad = judge_claims({"paper": condition("paper", {}, never)})
    assert next(c for c in bad if c.number == 13).verdicts[0].holds is False


def test_claim_22_means_over_joints_of_iqr_and_whiskers():
    boxes = {"tdc": box([3, 3], [9, 9]), "ntsm": box([1, 2.9], [2, 4]), "fcc": box([2, 1], [3, 2])}
    runs = condition("paper", {"significant": GOOD}, boxes=boxes)
    v = next(c for c in judge_claims({"paper": runs}) if c.number == 22).verdicts[0]
    # mean IQR: TDC 3, NTSM 1.95, FCC 1.5; mean whiskers: TDC 9, NTSM 3, FCC 2.5
    assert v.numbers["mean_iqr"] == {"tdc": 3.0, "ntsm": 1.95, "fcc": 1.5}
    assert v.holds is True
    boxes["ntsm"] = box([1, 1.9], [2, 4])  # NTSM's mean IQR 1.45 < FCC's 1.5
    runs = condition("paper", {"significant": GOOD}, boxes=boxes)
    again = next(c for c in judge_claims({"paper": runs}) if c.number == 22)
    assert again.verdicts[0].holds is False


def test_box_stats_by_hand():
    e = np.arange(101, dtype=float)  # quartiles 25, 75: IQR 50, whiskers [−50, 150]
    assert box_stats(e) == {"iqr": 50.0, "whisker_range": 100.0, "outliers": 0}
    s = box_stats(np.append(e, 1000.0))
    assert s["outliers"] == 1 and s["whisker_range"] == 100.0


def _tuning(params):
    protocol = TuningProtocol(budget=1, sensings=("ideal", "realistic"), controllers=("fcc",),
                              cases=(Case(0.0, 0.8, 0.4, 10.0, 1),))  # fmt: skip
    result = TuningResult(protocol, "h")
    for s, p in params.items():
        cand = Candidate(p, (1.0,), 1.0, 1.0, (0,), True)
        result.tuned[s] = {"fcc": TunedController("fcc", s, p, True, (cand,))}
    return result


def test_the_evaluation_runs_are_reproduces_and_the_tuned_ones_differ_only_as_tuned():
    tuning = _tuning({"ideal": {"eta": 300.0, "s_max": 1.0}, "realistic": {"eta": 150.0,
                                                                           "s_max": 0.5}})
    configs = evaluation_configs(tuning, controllers=("tdc", "fcc"))
    base = default_base_config()
    for s in ("none", "normal", "significant"):
        for n in ("tdc", "fcc"):
            assert configs[("paper", "reference", s, n)] == scenario_config(base, s, n)
    ideal = configs[("tuned-ideal", "reference", "normal", "fcc")]
    assert (ideal.controller.eta, ideal.controller.s_max) == (300.0, 1.0)
    assert ideal.sensing == base.sensing and ideal.plant.friction.fc == 50.0
    real = configs[("tuned-realistic", "reference", "normal", "fcc")]
    assert real.controller.eta == 150.0 and real.sensing.delay == 1
    assert real.sensing.quantization == 524288
    # TDC was not tuned in this result: its defaults, under each condition's sensing
    assert configs[("tuned-realistic", "reference", "none", "tdc")].controller.k2 == 70.0
    rest = configs[("tuned-ideal", "rest", "significant", "fcc")]
    assert rest.initial.mode == "rest" and rest.controller.eta == 300.0
    assert ("tuned-ideal", "rest", "significant", "tdc") in configs
    assert len(configs) == 3 * (2 * 3 + 2 * 2)


def test_verdicts_round_trip_through_json_and_refuse_another_tuning(tmp_path):
    from fcc_pin.errors import ConfigError
    from fcc_pin.experiments.tuning.verdicts import VerdictData, load_verdicts, save_verdicts

    runs = {"paper": condition("paper", {"normal": GOOD, "significant": MIXED})}
    data = VerdictData(judge_claims(runs), runs, "abc")
    path = save_verdicts(data, tmp_path / "v.json")
    back = load_verdicts(path)
    assert [c.holds("paper") for c in back.claims] == [c.holds("paper") for c in data.claims]
    assert back.claims[2].verdicts[0].numbers == data.claims[2].verdicts[0].numbers
    assert back.runs["paper"].params == data.runs["paper"].params
    other = _tuning({"ideal": {"eta": 1.0, "s_max": 1.0}})
    with pytest.raises(ConfigError, match="config_hash = 'abc', expected 'h'"):
        load_verdicts(path, other)


def test_the_shipped_tuning_and_verdicts_are_current_and_recompute():
    from fcc_pin.experiments.tuning import load_tuning
    from fcc_pin.experiments.tuning.verdicts import load_verdicts

    tuning = load_tuning()  # refuses a stale file (protocol version, config hash)
    p = tuning.protocol
    assert p.budget >= 1 and set(p.sensings) == {"ideal", "realistic"}
    for by in tuning.tuned.values():
        assert set(by) == set(p.controllers)
        for t in by.values():
            assert len(t.candidates) == p.budget  # the same budget for everyone
            feasible = [c for c in t.candidates if c.feasible]
            assert t.feasible == bool(feasible)
            if feasible:  # the chosen one is the feasible minimum of the criterion
                assert t.chosen.score == min(c.score for c in feasible)
                assert t.chosen.du_ratio <= p.chatter_factor
    data = load_verdicts(tuning=tuning)
    runs = {(r["condition"], r["start"], r["scenario"], r["controller"]): r
            for r in data.stored_runs}  # fmt: skip
    for claim in data.claims:
        for v in claim.verdicts:
            assert data.runs[v.condition].params == {
                n: ({} if v.condition == "paper" or n not in p.controllers
                    else tuning.params(v.condition.split("-")[1], n))
                for n in data.runs[v.condition].params
            }  # fmt: skip
            if claim.number in (7, 8):  # FCC best of the three on every index and joint
                scenario = "normal" if claim.number == 7 else "significant"
                values = v.numbers
                best = all(np.all(np.array(values["fcc"][i]) <= np.min(
                    [values[n][i] for n in TRIO], axis=0)) for i in ("MAV", "RMS", "Var"))
                assert v.holds == best
                for n in TRIO:
                    assert values[n]["RMS"] == runs[(v.condition, "reference", scenario, n)]["RMS"]
            if claim.number == 9:
                fcc = runs[(v.condition, "reference", "normal", "fcc")]["RMS"]
                ntsm = runs[(v.condition, "reference", "normal", "ntsm")]["RMS"]
                ratio = v.numbers["fcc_over_ntsm"]["RMS"]
                assert ratio == pytest.approx([a / b for a, b in zip(fcc, ntsm, strict=True)])
                ratios = [r for rs in v.numbers["fcc_over_ntsm"].values() for r in rs]
                assert v.holds == all(r < 1 for r in ratios)


def test_the_box_plots_are_over_the_last_three_cycles():
    from fcc_pin.experiments.metrics import window_slice
    from fcc_pin.experiments.tuning.evaluation import evaluate
    from fcc_pin.runs import Session

    config = default_base_config().with_(trajectory__frequency=1.0, sim__duration=4.0,
                                         controller__name="tdc")  # fmt: skip
    with Session(workers=1) as session:
        outcome = session.run([config], keep_results=True)[0]
    result = outcome.result
    window = window_slice(result)
    assert 0 < window.start < result.t.shape[0]  # 3 of the run's 4 cycles
    got = evaluate(outcome)
    assert got.outcome.result is None  # the time series are dropped
    for j in range(2):
        assert got.box[j] == box_stats(result.error[window, j])
        assert got.box[j] != box_stats(result.error[:, j])  # the start transient is out


def test_the_delayed_tde_loop_is_unstable_at_the_papers_mbar_and_not_below():
    from scipy.optimize import brentq

    from fcc_pin.experiments.tuning.delay import delay_stability
    from fcc_pin.model.mbar import mass_matrices
    from fcc_pin.model.robot import load_robot_from_config

    paper = delay_stability(samples=40)
    m = mass_matrices(load_robot_from_config(default_base_config().robot),
                      np.array([paper.posture]))[0]  # fmt: skip
    lam = np.linalg.eigvals(np.linalg.solve(m, 0.15 * np.eye(2))).real.max()
    assert paper.lambda_max == pytest.approx(lam, rel=1e-12) and paper.posture == (0.0, 0.0)
    assert paper.rho_undelayed < 1.0 < paper.rho_delayed and 0 < paper.unstable_fraction < 1
    # a smaller M̄ fails the other way at the paper's k1, k2 (a slow mode, without delay
    # too); smaller error-dynamics gains open the window
    small = delay_stability(mbar=0.05, samples=40)
    assert small.lambda_max == pytest.approx(lam / 3, rel=1e-12)
    assert small.rho_undelayed > 1.0 and small.rho_delayed > 1.0
    slow = delay_stability(mbar=0.08, samples=40, k1=3.0, k2=20.0)
    assert slow.rho_undelayed < 1.0 and slow.rho_delayed < 1.0
    # The pure TDE loop u_k = u_{k-1} - r (u_{k-2} + u_{k-3}) / 2 is stable for r < 2√2 − 2;
    # pairing u_{k-2} instead has the root z = −1 for every r.
    def radius(r):
        return np.abs(np.roots([1.0, -1.0, r / 2, r / 2])).max()

    assert brentq(lambda r: radius(r) - 1.0, 0.5, 1.5) == pytest.approx(2 * 2**0.5 - 2)
    for r in (0.1, 0.5, 1.0, 1.5):
        assert np.min(np.abs(np.roots([1.0, 0.0, r / 2 - 1.0, r / 2]) + 1.0)) < 1e-9
