"""Section 6.4 and the summary's lines: the three verdicts rendered as judged."""

from types import SimpleNamespace

from fcc_pin.experiments.analysis.fair_verdicts import fair_verdicts
from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.tuning.evaluation import ConditionRuns, Evaluated
from fcc_pin.experiments.tuning.verdicts import VerdictData
from fcc_pin.report.verdicts_section import verdicts_section, verdicts_summary
from fcc_pin.runs import RunOutcome

TRIO = ("tdc", "ntsm", "fcc")
BEST_NORMAL = "`normal`: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every joint"
BEST_SIGNIFICANT = BEST_NORMAL.replace("`normal`", "`significant`")


def _metrics(v):
    return Metrics(MAV=list(v), RMS=list(v), Var=list(v), max_u=[0.0, 0.0],
                   mean_du=[0.5, 0.25], window=(8.0, 20.0))  # fmt: skip


BEST = {"tdc": _metrics([3, 3]), "ntsm": _metrics([2, 2]), "fcc": _metrics([1, 1])}
WORST = {**BEST, "fcc": _metrics([4, 1])}  # FCC loses joint 1 to both


def _condition(name, normal, significant):
    runs = ConditionRuns(name, {n: ({} if name == "paper" else {"mbar": 0.1}) for n in TRIO})
    for scenario, by in (("normal", normal), ("significant", significant)):
        for n, m in by.items():
            runs.runs[("reference", scenario, n)] = Evaluated(RunOutcome(m, saturation=(0, 3)))
    return runs


def _findings():
    runs = {"paper": _condition("paper", BEST, WORST),
            "tuned-ideal": _condition("tuned-ideal", WORST, WORST),
            "tuned-realistic": _condition("tuned-realistic", WORST, BEST)}  # fmt: skip
    notes = {"paper": {"fcc": {"params": {"eta": 2000.0, "s_max": 0.2}}},
             "tuned-ideal": {"fcc": {"feasible": True, "feasible_candidates": 4,
                                     "candidates": 40, "tuning_score": 1.5,
                                     "tuning_du_ratio": 3.0, "why": ""}}}  # fmt: skip
    data = fair_verdicts(VerdictData(runs, "abc", notes), ())
    return SimpleNamespace(verdicts=data, verdicts_missing="")


def _table_rows(text):
    """The first table's rows by claim (the evidence table repeats the claims)."""
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 7 and cells[2] not in rows:
            rows[cells[2]] = cells
    return rows


def test_the_table_shows_each_verdict_and_what_changes_it():
    findings = _findings()
    text = "\n".join(verdicts_section(findings))
    rows = _table_rows(text)
    # normal: holds with the paper's parameters, fails under both tunings: tuning
    assert rows[BEST_NORMAL][3:] == ["**yes**", "**no**", "**no**", "tuning"]
    # significant: fails, fails, holds: sensing
    assert rows[BEST_SIGNIFICANT][3:] == ["**no**", "**no**", "**yes**", "sensing"]
    assert "eta = 2000 s_max = 0.2 (the paper's setting of these verdicts" in text
    assert "4/40" in text and "mbar = 0.1" in text
    # the evaluation runs: mean RMS over joints · mean|Δu| per joint · clipped samples
    assert "2.5 · 0.5, 0.25 · 3" in text  # FCC's WORST: RMS (4 + 1) / 2
    assert "`fcc-tuned`" in text and "are not this protocol's" in text


def test_the_summary_counts_and_names_the_claims_whose_verdict_changes():
    findings = _findings()
    data = findings.verdicts
    lines = verdicts_summary(findings)
    counts = [sum(bool(r.holds[k]) for r in data.rows if r.holds[k] is not None) for k in range(3)]
    tested = [sum(r.holds[k] is not None for r in data.rows) for k in range(3)]
    for label, c, t in zip(data.labels, counts, tested, strict=True):
        assert f"{label}: {c}/{t}" in lines[0]
    changes = {r.claim: r.change(data.conditions) for r in data.rows}
    assert changes[BEST_NORMAL] == "tuning" and changes[BEST_SIGNIFICANT] == "sensing"
    # numbered "–" here (no claims table given): both named in the second line
    assert "with tuning (paper's parameters → equal tuning, ideal sensing): –" in lines[1]
    assert "with sensing (equal tuning, ideal → realistic): –" in lines[1]


def test_without_verdicts_the_report_says_why_in_one_line():
    why = "tuned.json: protocol_version = 1, expected 2; rerun `fcc-pin tune`"
    missing = SimpleNamespace(verdicts=None, verdicts_missing=why)
    assert verdicts_summary(missing) == [
        f"- Three verdicts per controller-comparison claim: not available ({why})."
    ]
    section = verdicts_section(missing)
    assert any(why in line and "--retune" in line for line in section)
