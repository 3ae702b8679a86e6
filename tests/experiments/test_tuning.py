"""The tuning protocol: refusals, equal budgets, distinct cases, judging, the cache."""

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcc_pin import simulate
from fcc_pin.cli import main
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.inputs import ideal_torque
from fcc_pin.experiments.metrics import Metrics, compute_metrics, window_slice
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning import (
    EVALUATION_CASES,
    SEARCH_SPACES,
    TUNING_CASES,
    Case,
    TuningProtocol,
    candidates,
    judge,
    load_tuning,
    run_tuning,
    save_tuning,
    tuning_config,
)
from fcc_pin.experiments.tuning.bounds import (
    CLIP_FRACTION,
    CaseReference,
    du_bound,
    normalised_score,
    sensing_noise,
)
from fcc_pin.experiments.tuning.protocol import (
    CHATTER_FACTOR,
    PROTOCOL_VERSION,
    choose,
    clip_limit,
    config_hash,
    controller_defaults,
    priced_configs,
)
from fcc_pin.experiments.tuning.space import (
    ERROR_DYNAMICS,
    MBAR_RANGE,
    REFINE_WIDTH,
    local_candidates,
    stage_sizes,
)
from fcc_pin.runs import RunOutcome


def test_budget_zero_is_refused_in_one_line(capsys):
    with pytest.raises(ConfigError, match=r"tuning budget = 0: expected an integer >= 1"):
        TuningProtocol(budget=0)
    with pytest.raises(ConfigError):
        candidates("fcc", 0, 0, controller_defaults("fcc"))
    assert main(["tune", "--budget", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "budget = 0" in err


@pytest.mark.parametrize("duration", [20.0, 5.0])
def test_a_tuning_case_equal_to_an_evaluation_case_is_refused(duration):
    same = Case(friction=50.0, amplitude=2.0, frequency=0.25, duration=duration, seed=0)
    with pytest.raises(ConfigError, match="equals evaluation case normal") as err:
        TuningProtocol(cases=(TUNING_CASES[0], same))
    assert "\n" not in str(err.value) and "tuning case 1" in str(err.value)


def test_no_tuning_case_and_unknown_names_are_refused():
    with pytest.raises(ConfigError, match="at least one"):
        TuningProtocol(cases=())
    with pytest.raises(ConfigError, match="--sensing 'noisy'"):
        TuningProtocol(sensings=("noisy",))
    with pytest.raises(ConfigError, match="--controllers 'ctc'"):
        TuningProtocol(controllers=("ctc",))


def test_the_default_tuning_cases_differ_from_the_papers():
    tuning = {c.key() for c in TUNING_CASES}
    paper = {c.key() for c in EVALUATION_CASES}
    assert not tuning & paper
    assert {c.friction for c in EVALUATION_CASES} == {0.0, 50.0, 100.0}
    assert all(c.seed != 0 and c.amplitude != 2.0 and c.frequency != 0.25 for c in TUNING_CASES)
    # The tuning reference is inside the effort policy: it is not rescaled.
    config = tuning_config(default_base_config(), "ideal", TUNING_CASES[2], "fcc", {})
    assert config.trajectory.amplitude == 0.8 and config.trajectory.frequency == 0.4


@settings(max_examples=25, deadline=None)
@given(budget=st.integers(1, 40), seed=st.integers(0, 2**31))
def test_every_controller_gets_the_same_budget_inside_its_ranges(budget, seed):
    for name, space in SEARCH_SPACES.items():
        sets = candidates(name, budget, seed, controller_defaults(name))
        assert len(sets) == budget
        assert sets[0] == controller_defaults(name)
        assert sets == candidates(name, budget, seed, controller_defaults(name))
        for r in space:
            draws = np.array([s[r.key] for s in sets[1:]])
            lo, hi = (math.log(r.lo), math.log(r.hi)) if r.log else (r.lo, r.hi)
            unit = ((np.log(draws) if r.log else draws) - lo) / (hi - lo)
            # one draw per stratum of the Latin hypercube (values rounded to 4 digits)
            strata = np.floor(np.clip(unit, 0, 1 - 1e-12) * (budget - 1)).astype(int)
            assert len(set(strata.tolist())) >= max(0, budget - 1) - 2, (name, r.key)
            assert np.all(draws >= r.lo * (1 - 1e-3)) and np.all(draws <= r.hi * (1 + 1e-3))


def test_the_defaults_lie_inside_the_declared_ranges():
    for name, space in SEARCH_SPACES.items():
        d = controller_defaults(name)
        assert all(r.lo <= d[r.key] <= r.hi for r in space), name


def _outcome(rms, du, clipped=(0, 0)):
    m = Metrics(MAV=list(rms), RMS=list(rms), Var=list(rms), max_u=[1.0, 1.0], mean_du=list(du),
                window=(0.0, 1.0))  # fmt: skip
    return RunOutcome(m, saturation=tuple(clipped))


def _ref(rms, du, noise=(0.0, 0.0), limit=5):
    return CaseReference(tuple(rms), tuple(du), {"ideal": (0.0, 0.0), "realistic": tuple(noise)},
                         limit)  # fmt: skip


def test_judge_scores_the_normalised_rms_under_the_chattering_and_clipping_bounds():
    # two cases: reference RMS per joint, mean|du*| per joint, realistic noise mean|ã|
    refs = [_ref((1e-3, 2e-3), (0.5, 0.25), (10.0, 20.0), 5),
            _ref((1e-2, 1e-2), (1.0, 0.5), (10.0, 20.0), 2)]  # fmt: skip
    ok = judge({"eta": 1.0, "mbar": 0.1}, [_outcome((1e-3, 1e-3), (1.5, 0.75), (2, 3)),
                                          _outcome((2e-2, 4e-2), (1.17, 0.15), (1, 1))],
               refs, "ideal", 3.0)  # fmt: skip
    assert ok.feasible and ok.why == ""
    # geometric mean of RMS / reference RMS over cases and joints: (1 · 0.5 · 2 · 4)^(1/4)
    assert ok.score == pytest.approx(4.0**0.25, rel=1e-12)
    assert ok.rms == pytest.approx((1e-3, 3e-2))
    assert ok.du_ratio == pytest.approx(3.0)  # 1.5/0.5 and 0.75/0.25 in case 1: at the bound
    assert ok.clipped == (5, 2) and ok.violation == pytest.approx(1.0)
    # the same torques under realistic sensing: the bound adds M̄·mean|ã| = 1 and 2 N·m
    noisy = judge({"mbar": 0.1}, [_outcome((1e-3, 1e-3), (4.5, 6.75)), _outcome((1e-2,) * 2,
                                                                               (3.0, 1.5))],
                  refs, "realistic", 3.0)  # fmt: skip
    assert noisy.feasible and noisy.du_ratio == pytest.approx(3.0)  # 4.5/1.5, 6.75/2.25
    assert du_bound(refs[0], "realistic", 0.1, 3.0) == pytest.approx((4.5, 6.75))
    assert du_bound(refs[0], "ideal", 0.1, 3.0) == pytest.approx((1.5, 0.75))
    base = _outcome((1e-3, 1e-3), (1.0, 0.5))
    chatter = judge({}, [_outcome((1e-3, 1e-3), (1.0, 0.78)), base], refs, "ideal", 3.0)
    assert not chatter.feasible and "chatter 3.12x" in chatter.why
    assert chatter.violation == pytest.approx(3.12 / 3.0)
    clips = judge({}, [base, _outcome((1e-3, 1e-3), (1.0, 0.5), (2, 1))], refs, "ideal", 3.0)
    assert not clips.feasible and "clips 3 samples" in clips.why
    assert clips.violation == pytest.approx(1.5)  # 3 of 2 allowed
    gone = judge({}, [RunOutcome(None, diverged_at=0.5, status="diverged"), base], refs, "ideal")
    assert gone.score == math.inf and not gone.feasible and gone.why == "diverged"
    pick = choose("fcc", "ideal", [chatter, ok, clips])
    assert pick.params == {"eta": 1.0, "mbar": 0.1} and pick.feasible
    fallback = choose("fcc", "ideal", [gone, clips, chatter])
    assert not fallback.feasible and fallback.params == chatter.params  # least violation


def test_the_noise_floor_uses_the_m_bar_each_case_ran_with():
    # realistic noise mean|ã| = (10, 20) rad/s²; mean|Δu*| = (0.5, 0.25) N·m per sample
    refs = [_ref((1e-3, 2e-3), (0.5, 0.25), (10.0, 20.0))] * 2
    torques = [_outcome((1e-3, 1e-3), (4.5, 6.75))] * 2
    # with the paper's 0.15 kg·m² (no M̄ in params): bound 3·(0.5 + 1.5) = 6, 3·(0.25 + 3)
    default = judge({}, torques, refs, "realistic", 3.0)
    assert default.du_ratio == pytest.approx(max(4.5 / 2.0, 6.75 / 3.25))
    # per-case, per-joint floors (the M̄ each run used): (0.1, 0.1) → 3·(0.5+1), 3·(0.25+2)
    tight = judge({}, torques, refs, "realistic", 3.0, floors=[(0.1, 0.1), (0.1, 0.1)])
    assert tight.du_ratio == pytest.approx(3.0) and tight.feasible
    # a smaller floor in one case only makes that case violate: 4.5 / (0.5 + 0.05·10)
    mixed = judge({}, torques, refs, "realistic", 3.0, floors=[(0.1, 0.1), (0.05, 0.1)])
    assert mixed.du_ratio == pytest.approx(4.5 / 1.0) and not mixed.feasible
    assert "chatter 4.50x" in mixed.why


def test_no_case_outweighs_another_in_the_score():
    refs = [_ref((1e-4, 1e-4), (1.0, 1.0)), _ref((1e-1, 1e-1), (1.0, 1.0))]
    # halving the error of the small-error case counts as much as halving the large one's
    a = normalised_score([(0.5e-4, 0.5e-4), (1e-1, 1e-1)], refs)
    b = normalised_score([(1e-4, 1e-4), (0.5e-1, 0.5e-1)], refs)
    assert a == pytest.approx(b, rel=1e-12) == pytest.approx(0.5**0.5, rel=1e-12)
    assert normalised_score([(math.nan, 1.0), (1.0, 1.0)], refs) == math.inf


def test_the_bounds_are_the_tasks_not_a_controllers():
    assert CHATTER_FACTOR == 3.0 and CLIP_FRACTION == 0.005
    # 0.5 % of a 10-s case at 1 kHz: 50 samples; a 0.4-s case: 2
    assert clip_limit(TUNING_CASES[0], 1e-3) == 50
    assert clip_limit(Case(0.0, 0.8, 0.4, 0.4, 1), 1e-3) == 2
    # every compared controller searches M̄ over one range holding the paper's 0.15
    assert all(space[-1] == MBAR_RANGE for space in SEARCH_SPACES.values())
    for name in ("tdc", "fcc", "ivf", "fls"):  # the laws with error dynamics (s+k1)(s+k2)
        assert set(ERROR_DYNAMICS) <= set(SEARCH_SPACES[name])
    assert not {"k1", "k2"} & {r.key for r in SEARCH_SPACES["ntsm"]}
    assert all(controller_defaults(n)["mbar"] == 0.15 for n in SEARCH_SPACES)


def test_the_sensing_noise_floor_is_the_second_difference_of_the_read_out_error():
    base = default_base_config()
    assert sensing_noise(tuning_config(base, "ideal", TUNING_CASES[0], "tdc", {})) == (0.0, 0.0)
    # Gaussian read-out noise σ alone (no quantisation): ã = (n_k − 2n_{k−1} + n_{k−2})/L²
    # has σ·√6/L², and mean|ã| = √(2/π)·σ·√6/L²; 10 s at 1 kHz: 1e4 samples, so the mean
    # of |ã| is within a few % (its relative standard error is ≈ 0.75/√1e4 · √6 ≈ 2 %).
    config = tuning_config(base, "realistic", TUNING_CASES[0], "tdc", {}).with_(
        sensing__quantization=0
    )
    sigma, period = config.sensing.noise.position, config.sim.period
    expected = math.sqrt(2 / math.pi) * sigma * math.sqrt(6) / period**2
    assert sensing_noise(config) == pytest.approx((expected, expected), rel=0.06)


def test_stage_two_draws_inside_a_box_around_the_first_stage_choice():
    assert stage_sizes(40) == (20, 5, 5, 5, 5) and stage_sizes(7) == (4, 1, 1, 1)
    assert stage_sizes(11) == (6, 2, 1, 1, 1) and stage_sizes(1) == (1,)
    assert all(sum(stage_sizes(b)) == b for b in range(1, 60))
    centre = {"k1": 1.0, "k2": 100.0, "mbar": 0.1}  # k1 at the bottom of its range
    sets = local_candidates("tdc", 8, 0, centre)
    assert len(sets) == 8 and sets == local_candidates("tdc", 8, 0, centre)
    for r in SEARCH_SPACES["tdc"]:
        f = np.log if r.log else (lambda x: x)
        width = REFINE_WIDTH * (f(r.hi) - f(r.lo))
        values = f(np.array([p[r.key] for p in sets]))
        assert values.max() - values.min() <= width * (1 + 1e-3)
        assert values.min() >= f(r.lo) - 1e-3 and values.max() <= f(r.hi) + 1e-3
        # the box holds the centre (shifted inside the range when the centre is near an end)
        lo = max(f(centre[r.key]) - width / 2, f(r.lo))
        assert values.min() >= min(lo, f(r.hi) - width) - 1e-3


TINY = tuple(Case(friction=f, amplitude=0.8, frequency=0.4, duration=0.4, seed=1) for f in (0, 80))


def test_the_estimate_prices_every_run_of_the_staged_protocol():
    """References and stage 1 as they will run; each later round's run as a stage-1 run."""
    base = default_base_config()
    protocol = TuningProtocol(budget=7, sensings=("ideal",), controllers=("ivf", "tdc"), cases=TINY)
    priced = priced_configs(protocol, base)
    assert len(priced) == protocol.n_runs() == (2 * 7 + 1) * len(TINY)
    first = stage_sizes(7)[0]
    stage1 = [tuning_config(base, "ideal", case, c, p) for c in ("ivf", "tdc")
              for p in candidates(c, first, protocol.seed, controller_defaults(c))
              for case in TINY]  # fmt: skip
    refs = [tuning_config(base, "ideal", case, "tdc", {}) for case in TINY]
    assert priced[: len(refs) + len(stage1)] == refs + stage1
    assert all(c in stage1 for c in priced[len(refs) + len(stage1) :])


def test_run_tuning_spends_the_same_budget_and_scores_what_simulate_measures(tmp_path):
    protocol = TuningProtocol(budget=3, sensings=("ideal",), controllers=("ivf", "tdc"), cases=TINY)
    result = run_tuning(protocol, workers=1)
    assert protocol.n_runs() == (1 * 2 * 3 + 1) * 2  # and one reference run per case
    for name in ("ivf", "tdc"):
        tuned = result.tuned["ideal"][name]
        assert len(tuned.candidates) == 3  # 2 global (defaults first) + 1 local
        assert tuned.candidates[0].params == controller_defaults(name)
        feasible = [c for c in tuned.candidates if c.feasible]
        if feasible:
            assert tuned.params == min(feasible, key=lambda c: c.score).params
    # The reference of each case is TDC at the paper's gains: recompute its RMS and
    # mean|Δu*| alone with simulate (batch ≡ simulate), then one candidate's score.
    refs = []
    for i, case in enumerate(TINY):
        run = simulate(tuning_config(default_base_config(), "ideal", case, "tdc", {}))
        ideal = np.abs(np.diff(ideal_torque(run)[window_slice(run)], axis=0)).mean(axis=0)
        assert result.references[i].ideal_du == pytest.approx(tuple(ideal), rel=1e-12)
        refs.append(np.array(compute_metrics(run).RMS))
        assert result.references[i].rms == pytest.approx(tuple(refs[-1]), rel=1e-12)
    cand = result.tuned["ideal"]["ivf"].candidates[1]
    logs = [np.log(np.array(compute_metrics(simulate(tuning_config(
                default_base_config(), "ideal", case, "ivf", cand.params))).RMS) / ref)
            for case, ref in zip(TINY, refs, strict=True)]  # fmt: skip
    assert cand.score == pytest.approx(float(np.exp(np.mean(logs))), rel=1e-9)
    assert result.tuned["ideal"]["tdc"].candidates[0].score == pytest.approx(1.0, rel=1e-12)
    path = save_tuning(result, tmp_path / "tuned.json")
    back = load_tuning(path)
    assert back.tuned == result.tuned and back.config_hash == result.config_hash
    assert back.references == result.references
    assert back.params("ideal", "ivf") == result.params("ideal", "ivf")
    with pytest.raises(ConfigError, match="no tuned parameters for 'fcc'"):
        back.params("ideal", "fcc")


def test_a_stale_or_broken_cache_is_refused(tmp_path):
    protocol = TuningProtocol(budget=1, sensings=("ideal",), controllers=("ivf",), cases=TINY)
    doc = {"protocol_version": PROTOCOL_VERSION,
           "config_hash": config_hash(protocol, default_base_config()),
           "protocol": protocol.to_json(), "tuned": {}}  # fmt: skip
    path = tmp_path / "t.json"
    path.write_text(json.dumps(doc))
    assert load_tuning(path).tuned == {}
    for key, value, message in [("config_hash", "0" * 16, "config_hash"),
                                ("protocol_version", 1, "protocol_version = 1")]:  # fmt: skip
        path.write_text(json.dumps({**doc, key: value}))
        with pytest.raises(ConfigError, match=message) as err:
            load_tuning(path)
        assert "fcc-pin tune" in str(err.value) and "\n" not in str(err.value)
    path.write_text("{")
    with pytest.raises(ConfigError, match="not valid JSON"):
        load_tuning(path)
    with pytest.raises(ConfigError, match="cannot be read"):
        load_tuning(tmp_path / "missing.json")
    changed = dataclasses.replace(protocol, budget=2)
    assert config_hash(changed, default_base_config()) != doc["config_hash"]


def test_verdicts_without_a_tuning_file_is_a_one_line_error(tmp_path, capsys):
    assert main(["verdicts", "--tuned", str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "none.json" in err and "fcc-pin tune" in err


def test_the_hash_follows_the_keys_the_result_depends_on():
    from fcc_pin.config import replace

    protocol = TuningProtocol(budget=1, sensings=("ideal",), controllers=("ivf",), cases=TINY)
    base = default_base_config()
    h = config_hash(protocol, base)
    assert config_hash(protocol, replace(base, sim__substeps=20)) != h
    assert config_hash(protocol, replace(base, plant__integrator="rk4")) != h
    # keys the protocol sets itself do not matter
    assert config_hash(protocol, replace(base, sensing__delay=3, sim__seed=9)) == h


def test_a_joint_the_reference_does_not_move_counts_as_a_ratio_of_one():
    from fcc_pin.experiments.tuning.bounds import RMS_FLOOR, CaseReference, normalised_score

    ref = CaseReference(rms=(2e-3, 0.0), ideal_du=(0.0, 0.0))
    # joint 2 is still for both: (value/base on joint 1) ** (1/2) · 1 ** (1/2)
    assert math.isclose(normalised_score([(8e-3, 0.0)], [ref]), 2.0, rel_tol=1e-12)
    assert math.isclose(normalised_score([(8e-3, RMS_FLOOR / 2)], [ref]), 2.0, rel_tol=1e-12)
    assert normalised_score([(8e-3, math.nan)], [ref]) == math.inf
