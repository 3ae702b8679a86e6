"""The claims as the paper writes them: counted per sentence, its numbers, Remark 4, Remark 1.

Each verdict is derived again from hand-made metrics with the formula the row states.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fcc_pin.config import load_config
from fcc_pin.experiments.analysis.claims import claims_table
from fcc_pin.experiments.analysis.findings import (
    CLOSE_PP,
    PAPER,
    Claim,
    Metrics,
    Reproduction,
    claim_sentences,
)
from fcc_pin.experiments.analysis.number_claims import (
    abstract_claim,
    average_claims,
    improvement_claims,
    paper_improvement,
    remark4_claims,
)

BASE = load_config(None, [])


def _scaled(k: float) -> Metrics:
    """Errors k times a common shape (rad; Var scales with k²)."""
    return Metrics(MAV=[1e-3 * k, 5e-4 * k], RMS=[4e-4 * k, 2e-4 * k],
                   Var=[1.6e-7 * k**2, 4e-8 * k**2], max_u=[1.0, 1.0], mean_du=[0.1, 0.1],
                   window=(8.0, 20.0))  # fmt: skip


def _rep(factors: dict[str, dict[str, float]]) -> Reproduction:
    return Reproduction(base=BASE, metrics={s: {n: _scaled(k) for n, k in by.items()}
                                            for s, by in factors.items()})  # fmt: skip


verdicts = st.sampled_from([True, False, None])


@given(st.lists(st.tuples(st.integers(0, 3), verdicts), max_size=12))
def test_sentences_group_consecutive_rows_of_one_quote(rows: list[tuple[int, bool | None]]) -> None:
    claims = tuple(Claim(f"c{i}", "4.4", f"quote {q}", "", v) for i, (q, v) in enumerate(rows))
    sentences = claim_sentences(claims)
    # every row is in exactly one sentence, in order; numbers run 1, 2, …
    assert [c for s in sentences for c in s.parts] == list(claims)
    assert [s.number for s in sentences] == list(range(1, len(sentences) + 1))
    for a, b in zip(sentences, sentences[1:], strict=False):
        assert a.quote != b.quote  # neighbours never share a quote: they would be merged
    for s in sentences:
        tested = [c.holds for c in s.parts if c.holds is not None]
        assert s.holds is (all(tested) if tested else None)


def test_the_table_counts_one_claim_per_quoted_sentence() -> None:
    claims = claims_table(_rep({"none": {"tdc": 3.0, "ntsm": 2.0, "fcc": 1.0}}),
                          smoothness={}, tde={})  # fmt: skip
    sentences = claim_sentences(claims)
    quotes = [s.quote for s in sentences]
    assert len(set(quotes)) == len(quotes)  # each quoted sentence appears once
    # the omitted claims of issue 19 are in: abstract, Remark 1, Remark 4, Fig. 6, §5
    wheres = {s.where for s in sentences}
    assert {"abstract", "2.2", "4.1", "4.2", "4.3", "5"} <= wheres
    by_quote = {s.quote: s for s in sentences}
    assert len(by_quote[PAPER_SENTENCE_5].parts) == 2  # TDE error + convergence (not run)
    assert any("high efficiency" in q for q in quotes)


PAPER_SENTENCE_5 = (
    "Compared to existing TDC methods, the proposed method effectively suppresses TDE errors "
    "and provides a faster convergence rate."
)


def test_improvement_claims_within_close_pp() -> None:
    paper = PAPER["improvement_var_pct"]
    gains = {s: [p[0] + CLOSE_PP, p[1] - CLOSE_PP - 0.01] for s, p in paper.items()}
    rows = improvement_claims(gains)
    for s in paper:
        assert [c.holds for c in rows[s]] == [True, False]
    assert "Fig. 13" in rows["significant"][0].claim  # the paper's "Figure 9" in §4.3
    assert improvement_claims({})["none"][0].holds is None


def test_remark4_rows_and_its_arithmetic() -> None:
    # ours: TDC Var 1.6e-7·k², FCC 1.6e-7 on joint 1; k² = 1.3575e-4/1.6e-7 hits the paper's
    k = math.sqrt(1.3575e-4 / 1.6e-7)
    rows = remark4_claims(_rep({"none": {"tdc": k, "fcc": 1.0}}))
    tdc, fcc, arithmetic = rows
    assert tdc.holds is True  # ratio 1
    assert fcc.holds is False  # 1.6e-7 / 1.875e-5 ≈ 0.0085, beyond a factor 2
    # the printed variances give 86.188 %; 86.198 % needs 1.8736e-5, printed 1.874e-5:
    # one unit of 1e-8 in the last digit from the paper's 1.875e-5
    assert paper_improvement(1.3575e-4, 1.875e-5) == pytest.approx(86.188, abs=5e-4)
    assert 1.3575e-4 * (1 - 0.86198) == pytest.approx(1.8736e-5, abs=5e-10)
    assert arithmetic.holds is True
    assert "give 86.188 %" in arithmetic.measured and "1.874e-05" in arithmetic.measured


def test_averages_and_the_abstract() -> None:
    gains = {"none": [90.0, 85.0], "normal": [95.0, 90.0], "significant": [96.0, 92.0]}
    j1, j2 = average_claims(gains)
    # ours: joint 1 (90 + 95 + 96)/3 = 93.667 vs 93.0623; joint 2 89.0 vs 88.125
    assert j1.holds is True and "+0.60 pp" in j1.measured
    assert j2.holds is True and "+0.88 pp" in j2.measured
    assert "93.3960 %" in j1.measured  # the paper's own three values do not average to it
    (a,) = abstract_claim(gains)
    ours = sum(sum(g) for g in gains.values()) / 6
    assert a.holds is (abs(ours - 90.59) <= CLOSE_PP)
    assert "90.5936 %" in a.measured and "90.9270 %" in a.measured


def test_remark1_and_friction_sentence() -> None:
    rep = _rep({"none": {"tdc": 3.0, "ntsm": 2.0, "fcc": 1.0},
                "normal": {"tdc": 6.0, "ntsm": 0.5, "fcc": 1.0},
                "significant": {"tdc": 9.0, "ntsm": 0.5, "fcc": 1.0}})  # fmt: skip
    claims = claims_table(rep, smoothness={}, tde={})
    worse = next(c for c in claims if c.where == "2.2")
    assert worse.holds is True  # TDC's factor 3 < 6 < 9: every index grows
    vs = [c for c in claims if c.claim.startswith("Under friction (`normal`, `significant`)")]
    assert [c.holds for c in vs] == [True, False]  # beats TDC, not NTSM (0.5 < 1)
    flat = _rep({s: {"tdc": 3.0, "fcc": 1.0} for s in ("none", "normal", "significant")})
    worse = next(c for c in claims_table(flat, smoothness={}, tde={}) if c.where == "2.2")
    assert worse.holds is False  # equal errors at every friction level do not grow
