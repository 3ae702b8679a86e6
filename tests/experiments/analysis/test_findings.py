"""The analysis stage's findings, recomputed from hand-made metrics (no simulation, no report).

Every verdict and number here is derived again from the inputs with the formulas the
paper or our definitions state, independently of how the report renders them.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fcc_pin.config import load_config
from fcc_pin.experiments.analysis.claims import claims_table
from fcc_pin.experiments.analysis.comparison import fcc_gains, orderings, paper_comparison
from fcc_pin.experiments.analysis.criteria import criteria_table
from fcc_pin.experiments.analysis.findings import (
    CLOSE_PP,
    PAPER,
    PAPER_SAMPLES,
    PEAK_LIMIT,
    SMOOTH_TV_LIMIT,
    Claim,
    InputSmoothness,
    Metrics,
    Reproduction,
    TdeStatistics,
)
from fcc_pin.experiments.analysis.sentences import input_sentence, tde_sentences
from fcc_pin.experiments.analysis.var_readings import std_improvement, var_argument, var_readings

BASE = load_config(None, [])


def _metrics(mav: list[float], rms: list[float], var: list[float]) -> Metrics:
    return Metrics(MAV=mav, RMS=rms, Var=var, max_u=[1.0, 1.0], mean_du=[0.1, 0.1],
                   window=(14.0, 20.0))  # fmt: skip


def _scaled(k: float) -> Metrics:
    """Errors k times a common shape (rad; Var scales with k²)."""
    return _metrics([1e-3 * k, 5e-4 * k], [4e-4 * k, 2e-4 * k], [1.6e-7 * k**2, 4e-8 * k**2])


def _reproduction(factors: dict[str, dict[str, float]]) -> Reproduction:
    """Metrics only: ``factors[scenario][controller]`` scales the common error shape."""
    metrics = {s: {n: _scaled(k) for n, k in by.items()} for s, by in factors.items()}
    return Reproduction(base=BASE, metrics=metrics)


FCC_BEST = _reproduction({
    "none": {"tdc": 3.0, "ntsm": 2.0, "fcc": 1.0},
    "normal": {"tdc": 6.0, "ntsm": 2.0, "fcc": 1.0},
    "significant": {"tdc": 9.0, "ntsm": 2.0, "fcc": 1.0},
})  # fmt: skip


def _claim(claims: tuple[Claim, ...], prefix: str) -> Claim:
    return next(c for c in claims if c.claim.startswith(prefix))


def test_metric_claims_follow_the_orderings() -> None:
    claims = claims_table(FCC_BEST, smoothness={}, tde={})
    assert _claim(claims, "Without friction FCC's tracking errors").holds is True
    assert _claim(claims, "`normal`: FCC is the best").holds is True
    assert _claim(claims, "`significant`: FCC is the best").holds is True
    assert _claim(claims, "`normal`: FCC tracks better than NTSM").holds is True
    assert _claim(claims, "`significant`: TDC is the worst").holds is True
    # Var ∝ k²: the improvement 1 − 1/k² grows with TDC's factor 3, 6, 9 on every joint
    for j in (1, 2):
        assert _claim(claims, f"FCC's variance improvement over TDC grows with friction, joint {j}"
                      ).holds is True  # fmt: skip
    # without runs (time series) these are not testable, never guessed
    assert _claim(claims, "Without friction FCC's maximum errors").holds is None
    assert _claim(claims, "`none`: FCC's control inputs have no jitter").holds is None
    assert _claim(claims, "FCC has the best transient").holds is None
    assert _claim(claims, "FCC suppresses the TDE error").holds is None


def test_metric_claims_turn_when_ntsm_wins() -> None:
    rep = _reproduction({"normal": {"tdc": 6.0, "ntsm": 0.5, "fcc": 1.0}})
    claims = claims_table(rep, smoothness={}, tde={})
    beats = _claim(claims, "`normal`: FCC tracks better than NTSM")
    assert beats.holds is False
    assert "MAV 2.00, 2.00" in beats.measured  # FCC / NTSM = 1 / 0.5 per joint
    assert _claim(claims, "`normal`: FCC is the best").holds is False
    assert _claim(claims, "`significant`: FCC is the best").holds is None  # not run


def test_gains_comparison_and_orderings_recomputed() -> None:
    gains = fcc_gains(FCC_BEST)
    for s, k in (("none", 3.0), ("normal", 6.0), ("significant", 9.0)):
        assert gains[s] == pytest.approx([100.0 * (1 - 1 / k**2)] * 2, rel=1e-12)
        assert orderings(FCC_BEST.metrics[s], "RMS") == ["fcc", "ntsm", "tdc"]
    rows = {r.key: r for r in paper_comparison(FCC_BEST)}
    assert set(rows) >= {"improvement_var_pct.normal.j1", "var.none.tdc.j1"}
    row = rows["improvement_var_pct.normal.j2"]
    assert row.ours == pytest.approx(100.0 * (1 - 1 / 36))
    assert row.ratio == pytest.approx(row.ours / PAPER["improvement_var_pct"]["normal"][1])
    var = rows["var.none.tdc.j1"]
    assert var.ours == pytest.approx(1.6e-7 * 9) and var.paper == 1.3575e-4
    assert rows["fcc_max_error_rad.none.j1"].ours is None  # needs the run's series


def test_percentage_claims_judge_each_joint_within_tolerance() -> None:
    # TDC's factor k gives 100(1 − 1/k²) %; pick k so that `none` is within ±5 pp of the
    # paper's 86.198 / 71.286 on joint 1 only.
    k = 1 / math.sqrt(1 - 0.86198)
    rep = _reproduction({"none": {"tdc": k, "fcc": 1.0}})
    claims = claims_table(rep, smoothness={}, tde={})
    j1 = _claim(claims, "`none`: FCC improves TDC's variance by 86.198 % on joint 1")
    j2 = _claim(claims, "`none`: FCC improves TDC's variance by 71.286 % on joint 2")
    # ours 86.198 % on both joints: joint 1 is 0 pp off, joint 2 is 14.912 pp > CLOSE_PP off
    assert 86.198 - 71.286 > CLOSE_PP
    assert j1.holds is True and j2.holds is False
    assert j2.measured == "ours 86.198 %, +14.91 pp from the paper's"
    assert j1.quote == j2.quote and j1.where == "4.1"  # one sentence, two sub-parts
    # the paper's percentages are its claims now, not one of our criteria
    assert not any(c.criterion.startswith("FCC's variance") for c in criteria_table(rep))


@given(st.floats(1e-9, 1e-3), st.floats(1e-3, 1.0))
def test_std_reading_never_exceeds_the_variance_reading(var_tdc: float, share: float) -> None:
    """1 − √x ≤ 1 − x on [0, 1]: reading Var as σ shrinks every improvement."""
    var_fcc = var_tdc * share
    as_var = (var_tdc - var_fcc) / var_tdc * 100
    assert std_improvement(var_tdc, var_fcc) <= as_var + 1e-9
    assert std_improvement(var_tdc, var_fcc) == pytest.approx((1 - math.sqrt(share)) * 100)


def test_var_readings_and_the_samuelson_argument() -> None:
    rows = var_readings(FCC_BEST)
    assert [(r.scenario, r.joint) for r in rows][:2] == [("none", 1), ("none", 2)]
    none_j1 = rows[0]
    assert none_j1.paper_pct == PAPER["improvement_var_pct"]["none"][0]
    assert none_j1.as_variance_pct == pytest.approx(100 * (1 - 1 / 9))
    assert none_j1.as_std_pct == pytest.approx(100 * (1 - 1 / 3))
    a = var_argument(Reproduction(base=BASE))
    assert a.bound == pytest.approx(1.875e-5 * math.sqrt(PAPER_SAMPLES - 1))
    assert a.offset_needed == pytest.approx(0.01 - a.bound)
    assert a.sd_fcc == pytest.approx(math.sqrt(1.875e-5))
    assert a.paper_improvement_pct == pytest.approx(86.188, abs=5e-4)
    assert a.max_in_sd_as_std == pytest.approx(0.01 / 1.875e-5)
    assert a.ours_sd is None  # no run of FCC without friction


def test_input_smoothness_verdicts_and_sentence() -> None:
    ok = InputSmoothness(np.array([1.0, SMOOTH_TV_LIMIT]), np.array([1.0, PEAK_LIMIT]),
                         np.array([0, 0]))  # fmt: skip
    rough = InputSmoothness(np.array([SMOOTH_TV_LIMIT * 1.01, 1.0]), np.array([1.0, 1.0]),
                            np.array([0, 3]))  # fmt: skip
    assert ok.smooth and ok.constrained
    assert not rough.smooth and not rough.constrained
    stats = {("normal", "fcc"): ok, ("normal", "tdc"): rough}
    assert input_sentence(stats) == "Above 2×: TDC in `normal` (2.02, 1.00)."
    assert input_sentence({("normal", "fcc"): ok}).startswith("Every input stays within 2×")


def test_tde_sentences_state_the_ratio_ranges() -> None:
    def tde(rms_delta: list[float], rms_residual: list[float]) -> TdeStatistics:
        d, r = np.array(rms_delta), np.array(rms_residual)
        return TdeStatistics(d, d, d - r, r, 1 - r / d, np.ones(2))

    stats = {("normal", "tdc"): tde([2.0, 4.0], [2.0, 4.0]),
             ("normal", "fcc"): tde([3.0, 2.0], [0.5, 0.1])}  # fmt: skip
    own, residual = tde_sentences(stats, ["normal"])
    # FCC's δ / TDC's δ = 1.5, 0.5 (larger in 1 of 2); TDC's δ / FCC's residual = 4, 40
    assert own.startswith("FCC's own TDE error δ has 0.50× to 1.50× the RMS of TDC's; it is "
                          "larger in 1/2 (scenario, joint) cases.")  # fmt: skip
    assert "has 4.0× to 40.0× less RMS" in residual
    assert tde_sentences(stats, ["none"]) == ()


def test_findings_types_are_frozen() -> None:
    claim = Claim("c", "4.1", "q", "m", True)
    with pytest.raises(dataclasses.FrozenInstanceError):
        claim.holds = False  # type: ignore[misc]
