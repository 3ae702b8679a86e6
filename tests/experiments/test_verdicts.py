"""Three verdicts per claim: the evaluation runs, their cache, and each verdict recomputed."""

import math

import numpy as np
import pytest

from fcc_pin.errors import ConfigError
from fcc_pin.experiments.analysis.fair_verdicts import claim_numbers, fair_verdicts
from fcc_pin.experiments.analysis.findings import Claim
from fcc_pin.experiments.boxstats import box_stats
from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.paper import default_base_config, scenario_config
from fcc_pin.experiments.transient import TransientMetrics
from fcc_pin.experiments.tuning import Case, TuningProtocol, TuningResult
from fcc_pin.experiments.tuning.evaluation import ConditionRuns, Evaluated, evaluation_configs
from fcc_pin.experiments.tuning.protocol import Candidate, TunedController
from fcc_pin.experiments.tuning.verdicts import VerdictData, load_verdicts, save_verdicts
from fcc_pin.runs import RunOutcome

TRIO = ("tdc", "ntsm", "fcc")
CONDITIONS = ("paper", "tuned-ideal", "tuned-realistic")


def metrics(mav, rms, var):
    return Metrics(MAV=list(mav), RMS=list(rms), Var=list(var), max_u=[0.0, 0.0],
                   mean_du=[0.0, 0.0], window=(8.0, 20.0))  # fmt: skip


def transient(peak, settling, convergence=(1.0, 1.0)):
    return TransientMetrics(np.array(peak, float), np.array(settling, float),
                            np.array(convergence, float), np.ones((5, 2)), 4.0)  # fmt: skip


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


def _rows(data):
    judged = fair_verdicts(data, ())
    return judged, {r.claim: r for r in judged.rows}


def _best(by):
    """FCC smallest MAV, RMS and Var on every joint among the three (recomputed here)."""
    return all(np.all(np.array(getattr(by["fcc"], i)) <= np.min(
        [getattr(by[n], i) for n in TRIO], axis=0)) for i in ("MAV", "RMS", "Var"))  # fmt: skip


def test_the_comparative_claims_are_judged_as_the_claims_table_judges_them():
    by = {"paper": {"none": GOOD, "normal": GOOD, "significant": MIXED},
          "tuned-ideal": {"none": MIXED, "normal": MIXED, "significant": MIXED},
          "tuned-realistic": {"none": GOOD, "normal": MIXED, "significant": GOOD}}  # fmt: skip
    data = VerdictData({c: condition(c, by[c]) for c in CONDITIONS}, "h")
    judged, rows = _rows(data)
    assert judged.conditions == CONDITIONS
    for s, label in (("normal", "`normal`"), ("significant", "`significant`")):
        row = rows[f"{label}: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every joint"]
        assert row.holds == tuple(_best(by[c][s]) for c in CONDITIONS)
    assert rows["`normal`: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every "
                "joint"].change(CONDITIONS) == "tuning"  # fmt: skip
    beats = rows["`normal`: FCC tracks better than NTSM (MAV, RMS and Var on every joint)"]
    ratio = [np.array(getattr(by[c]["normal"]["fcc"], i)) / getattr(by[c]["normal"]["ntsm"], i)
             for c in CONDITIONS for i in ("MAV", "RMS", "Var")]  # fmt: skip
    expect = tuple(all(np.all(r < 1) for r in ratio[3 * k : 3 * k + 3]) for k in range(3))
    assert beats.holds == expect == (True, False, False)
    # FCC's variance improvement over TDC grows with friction, per joint: recomputed
    for j in range(2):
        row = rows[f"FCC's variance improvement over TDC grows with friction, joint {j + 1}"]
        for k, c in enumerate(CONDITIONS):
            g = [100 * (1 - by[c][s]["fcc"].Var[j] / by[c][s]["tdc"].Var[j])
                 for s in ("none", "normal", "significant")]  # fmt: skip
            assert row.holds[k] == (g[0] < g[1] < g[2])
    # without transient runs, box statistics or TDE data those claims are not testable
    for claim, row in rows.items():
        if "transient" in claim or "converges" in claim or "TDE error" in claim:
            assert row.holds == (None, None, None), claim
    assert not any(c.startswith("Fig. 14") for c in rows)


def test_the_box_plot_and_transient_claims_on_the_stored_statistics():
    rng = np.random.default_rng(0)
    scale = {"tdc": 3.0, "ntsm": 1.0, "fcc": 0.5}
    boxes = {n: tuple({**box_stats(s * rng.standard_normal(1200)), "samples": 1200}
                      for _ in range(2)) for n, s in scale.items()}  # fmt: skip
    peak = {"tdc": [0.3, 0.2], "ntsm": [0.2, 0.1], "fcc": [0.1, 0.1]}
    settle = {"tdc": [2.0, 2.0], "ntsm": [1.0, 1.5], "fcc": [0.5, 1.0]}
    ts = {(st, n): transient(peak[n], settle[n]) for st in ("rest", "offset") for n in TRIO}
    never = {**ts, ("offset", "fcc"): transient(peak["fcc"], [0.5, math.inf])}
    runs = {
        "paper": condition("paper", {"significant": GOOD}, ts, boxes),
        "tuned-ideal": condition("tuned-ideal", {"significant": GOOD}, never, boxes),
    }
    _, rows = _rows(VerdictData(runs, "h"))
    low = rows["Fig. 14: FCC's box is the lowest and its whiskers the shortest (mean over joints)"]
    iqr = {n: np.mean([b["iqr"] for b in boxes[n]]) for n in TRIO}
    spread = {n: np.mean([b["whisker_range"] for b in boxes[n]]) for n in TRIO}
    assert (
        low.holds == (min(iqr, key=iqr.get) == "fcc" and min(spread, key=spread.get) == "fcc",) * 2
    )
    assert rows["Fig. 14: TDC's distribution is the widest (greatest whisker range)"].holds[0]
    best = next(r for c, r in rows.items() if "best transient" in c)
    assert best.holds == (True, False)  # FCC never settles from the offset on joint 2
    assert "no result" not in best.measured[0]


def test_claim_numbers_follow_the_claims_tables_sentences():
    q1, q2 = "One sentence.", "Another sentence."
    claims = [Claim("a", "4.1", q1, "", True), Claim("b", "4.2", q2, "", True),
              Claim("c", "4.2", q2, "", False), Claim("d", "4.3", q1, "", None)]  # fmt: skip
    assert claim_numbers(claims) == {("a", q1): "1", ("b", q2): "2a", ("c", q2): "2b",
                                     ("d", q1): "3"}  # fmt: skip


def _tuning(params):
    protocol = TuningProtocol(budget=1, sensings=("ideal", "realistic"), controllers=("fcc",),
                              cases=(Case(0.0, 0.8, 0.4, 10.0, 1),))  # fmt: skip
    result = TuningResult(protocol, "h")
    for s, p in params.items():
        cand = Candidate(p, (1.0,), 1.0, 1.0, (0,), True)
        result.tuned[s] = {"fcc": TunedController("fcc", s, p, True, (cand,))}
    return result


def test_the_evaluation_runs_are_reproduces_and_the_tuned_ones_differ_only_as_tuned():
    tuning = _tuning(
        {"ideal": {"eta": 300.0, "s_max": 1.0}, "realistic": {"eta": 150.0, "s_max": 0.5}}
    )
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
    rest = configs[("tuned-ideal", "rest", "none", "fcc")]
    assert rest.initial.mode == "rest" and rest.controller.eta == 300.0
    # 3 conditions × 2 controllers × (3 scenarios from the reference + 3 × 2 other starts)
    assert len(configs) == 3 * 2 * (3 + 3 * 2)


def test_verdict_runs_round_trip_through_json_and_refuse_another_tuning(tmp_path):
    ts = {("rest", n): transient([0.1, 0.2], [0.5, math.inf]) for n in TRIO}
    boxes = {n: tuple({**box_stats(np.arange(10.0)), "samples": 10} for _ in range(2))
             for n in TRIO}  # fmt: skip
    runs = {"paper": condition("paper", {"normal": GOOD, "significant": MIXED}, ts, boxes)}
    tde = {k: [1.0, 2.0] for k in ("rms_delta", "max_delta", "rms_f", "rms_residual", "corr")}
    tde["cancelled"] = [math.nan, 0.5]
    key = ("reference", "normal", "fcc")
    runs["paper"].runs[key] = Evaluated(runs["paper"].runs[key].outcome, None, (), tde)
    data = VerdictData(runs, "abc", {"paper": {"fcc": {"params": {"eta": 2000.0}}}})
    back = load_verdicts(save_verdicts(data, tmp_path / "v.json"))
    assert back.config_hash == "abc" and back.tuning_notes == data.tuning_notes
    for k, e in data.runs["paper"].runs.items():
        got = back.runs["paper"].runs[k]
        assert got.outcome.metrics == e.outcome.metrics and got.box == e.box
        if e.transient is not None:
            assert np.array_equal(got.transient.settling_time, e.transient.settling_time)
    got = back.runs["paper"].runs[key].tde
    assert got["rms_delta"] == [1.0, 2.0] and math.isnan(got["cancelled"][0])
    assert [r.holds for r in fair_verdicts(back, ()).rows] == [
        r.holds for r in fair_verdicts(data, ()).rows]  # fmt: skip
    other = _tuning({"ideal": {"eta": 1.0, "s_max": 1.0}})
    with pytest.raises(ConfigError, match="config_hash = 'abc', expected 'h'"):
        load_verdicts(tmp_path / "v.json", other)
    (tmp_path / "old.json").write_text('{"config_hash": "abc"}')
    with pytest.raises(ConfigError, match="version = None, expected 2"):
        load_verdicts(tmp_path / "old.json")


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
    n = result.t.shape[0] - window.start
    for j in range(2):
        assert got.box[j] == {**box_stats(result.error[window, j]), "samples": n}
        assert got.box[j]["iqr"] != box_stats(result.error[:, j])["iqr"]  # no start transient
    # TDC under ideal sensing carries δ of eq. 14 over the same window
    assert len(got.tde["rms_delta"]) == 2 and all(x > 0 for x in got.tde["rms_delta"])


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


def test_the_shipped_tuning_and_verdict_runs_are_current_and_recompute():
    from fcc_pin import compute_metrics, simulate
    from fcc_pin.experiments.tuning import load_tuning

    tuning = load_tuning()  # refuses a stale file (protocol version, config hash)
    p = tuning.protocol
    assert set(p.sensings) == {"ideal", "realistic"} and p.budget >= 20
    for by in tuning.tuned.values():
        assert set(by) == set(p.controllers)
        for t in by.values():
            assert len(t.candidates) == p.budget  # the same budget for everyone
            feasible = [c for c in t.candidates if c.feasible]
            assert t.feasible == bool(feasible)
            if feasible:  # the chosen one is the feasible minimum of the criterion
                assert t.chosen.score == min(c.score for c in feasible)
                assert t.chosen.du_ratio <= p.chatter_factor
            else:  # else the least infeasible
                assert t.chosen.violation == min(c.violation for c in t.candidates)
    data = load_verdicts(tuning=tuning)
    for condition, runs in data.runs.items():
        for name, params in runs.params.items():
            tuned = condition != "paper" and name in p.controllers
            sensing = condition.split("-")[-1]
            assert params == (tuning.params(sensing, name) if tuned else {})
    # every best-of-three verdict recomputed from the stored metrics alone
    _, rows = _rows(data)
    for s in ("normal", "significant"):
        row = rows[f"`{s}`: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every joint"]
        for k, c in enumerate(data.runs):
            by = data.runs[c].metrics(s)
            assert row.holds[k] == (_best(by) if all(n in by for n in TRIO) else None)
    # the stored runs are what the simulation gives today (paper's and tuned, realistic)
    configs = evaluation_configs(tuning, controllers=("fcc",))
    for key in (("paper", "reference", "normal", "fcc"),
                ("tuned-realistic", "reference", "normal", "fcc")):  # fmt: skip
        stored = data.runs[key[0]].get(*key[1:]).outcome.metrics
        fresh = compute_metrics(simulate(configs[key]))
        assert fresh.RMS == pytest.approx(stored.RMS, rel=1e-9)
        assert fresh.mean_du == pytest.approx(stored.mean_du, rel=1e-9)
