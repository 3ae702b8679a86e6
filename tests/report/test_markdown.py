"""The report renders a Findings value and computes nothing: what it says is what it is given."""

from __future__ import annotations

import dataclasses

import pytest

from fcc_pin.config import load_config
from fcc_pin.experiments.analysis import analyse
from fcc_pin.experiments.analysis.findings import Claim, Criterion, Metrics, Reproduction
from fcc_pin.report.markdown import render_markdown


def _metrics(k: float) -> Metrics:
    return Metrics(MAV=[1e-3 * k, 5e-4 * k], RMS=[4e-4 * k, 2e-4 * k],
                   Var=[1.6e-7 * k**2, 4e-8 * k**2], max_u=[1.0, 1.0], mean_du=[0.1, 0.1],
                   window=(14.0, 20.0))  # fmt: skip


@pytest.fixture(scope="module")
def findings():
    """Findings of metrics only (no runs): every claim needing a time series is untested."""
    rep = Reproduction(
        base=load_config(None, []),
        metrics={
            s: {"tdc": _metrics(k), "fcc": _metrics(1.0)}
            for s, k in (("none", 3.0), ("normal", 6.0))
        },  # fmt: skip
    )
    return analyse(rep, timings={"total (s)": 1.5})


def test_claims_and_criteria_are_rendered_as_given(findings) -> None:
    mine = Claim("A claim of ours", "9.9", "the paper's words", "measured: 42 things", False)
    crit = Criterion("A criterion", "7 of 7", True)
    text = render_markdown(dataclasses.replace(findings, claims=(mine,), criteria=(crit,)))
    assert (
        "| **1** | A claim of ours | 9.9 | “the paper's words” | measured: 42 things | **no** |"
    ) in text
    assert "| A criterion | 7 of 7 | **yes** |" in text
    # the summary counts the given verdicts: 0 of 1 claim, 1 of 1 criterion
    assert (
        "- 0/1 testable claims of the paper hold in our measurements (section 6.2; one "
        "claim per quoted sentence, holding when every tested sub-part holds; 0/1 tested "
        "sub-parts hold)."
    ) in text
    assert "- 1/1 of our own reproduction criteria hold" in text


def test_sub_parts_are_listed_under_their_sentence(findings) -> None:
    a = Claim("joint 1", "4.4", "one sentence", "ok", True)
    b = Claim("joint 2", "4.4", "one sentence", "not ok", False)
    c = Claim("other", "5", "another sentence", "untested", None)
    text = render_markdown(dataclasses.replace(findings, claims=(a, b, c)))
    # two sentences: the first has two sub-parts and fails (one part fails); the second
    # is untested; the sub-parts count apart
    assert "| **1** |  | 4.4 | “one sentence” | 2 sub-parts below | **no** |" in text
    assert "| 1a | joint 1 |  |  | ok | **yes** |" in text
    assert "| 1b | joint 2 |  |  | not ok | **no** |" in text
    assert "| **2** | other | 5 | “another sentence” | untested | not testable |" in text
    assert (
        "- 0/1 testable claims of the paper hold in our measurements (section 6.2; one "
        "claim per quoted sentence, holding when every tested sub-part holds; 1/2 tested "
        "sub-parts hold); 1 could not be tested with the runs made."
    ) in text


def test_summary_and_header_follow_the_findings(findings) -> None:
    text = render_markdown(findings)
    tested = [c for c in findings.claims if c.holds is not None]
    held = sum(1 for c in tested if c.holds)
    sentences = findings.sentences
    verdicts = [s.holds for s in sentences if s.holds is not None]
    untested = len(sentences) - len(verdicts)
    assert untested > 0  # no runs: the time-series claims cannot be tested
    assert (
        f"- {sum(verdicts)}/{len(verdicts)} testable claims of the paper hold in our "
        "measurements (section 6.2; one claim per quoted sentence, holding when every "
        f"tested sub-part holds; {held}/{len(tested)} tested sub-parts hold); {untested} "
        "could not be tested with the runs made."
    ) in text
    # the summary's comparison of controllers is labelled as the paper's parameters'
    headline = f"{findings.discussion[0]} {findings.discussion[1]}"
    assert "- With the paper's parameters (FCC as published with our default η = 2000" in text
    assert f"not an equal-tuning comparison, see section 6.4): {headline}" in text
    assert "simulation loops took 0.0 s in total. total (s): 1.5 s." in text
    assert "0 runs of the paper's scenarios (`none`, `normal`)" in text


def test_sentences_come_from_the_findings(findings) -> None:
    changed = dataclasses.replace(findings, discussion=("First.", "Second.", "Third."),
                                  input_sentence="Inputs: as given.")  # fmt: skip
    text = render_markdown(changed)
    section = text.split("## 7. Discussion (computed from the measured numbers)\n\n")[1]
    label, bullets = section.split(":\n\n", 1)
    # every comparison there is on the paper's parameters, and says so
    assert label.startswith("With the paper's parameters (FCC as published")
    assert "not an equal-tuning comparison, see section 6.4)" in label
    assert bullets.startswith("- First.\n- Second.\n- Third.\n")
    assert "- Inputs: as given." in text
