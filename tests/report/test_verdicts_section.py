"""Section 6.4 and the summary's line: the three verdicts rendered as computed."""

from types import SimpleNamespace

from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.tuning.evaluation import ConditionRuns, Evaluated
from fcc_pin.experiments.tuning.verdicts import VerdictData, judge_claims
from fcc_pin.report.verdicts_section import verdicts_section, verdicts_summary
from fcc_pin.runs import RunOutcome

TRIO = ("tdc", "ntsm", "fcc")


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


def _data():
    runs = {"paper": _condition("paper", BEST, WORST),
            "tuned-ideal": _condition("tuned-ideal", WORST, WORST),
            "tuned-realistic": _condition("tuned-realistic", WORST, BEST)}  # fmt: skip
    notes = {"paper": {"fcc": {"params": {"eta": 2000.0, "s_max": 0.2}}},
             "tuned-ideal": {"fcc": {"feasible": True, "feasible_candidates": 4,
                                     "candidates": 20, "tuning_score": 1e-3,
                                     "tuning_du_ratio": 3.0, "why": ""}}}  # fmt: skip
    return VerdictData(judge_claims(runs), runs, "abc", notes)


def test_the_table_shows_each_verdict_and_what_changes_it():
    data = _data()
    text = "\n".join(verdicts_section(SimpleNamespace(verdicts=data, verdicts_missing="")))
    rows = {}  # the first table's rows (the evidence table repeats the claim numbers)
    for line in text.splitlines():
        if line.startswith(("| 7 ", "| 8 ", "| 9 ")):
            rows.setdefault(line.split(" | ")[0].strip("| "), line)
    # claim 7 (normal): holds with the paper's parameters, fails under both tunings
    assert rows["7"].count("**yes**") == 1 and rows["7"].count("**no**") == 2
    assert rows["7"].endswith("| tuning |")
    # claim 8 (significant): fails, fails, holds: changes with sensing
    assert rows["8"].index("**no**") < rows["8"].index("**yes**")
    assert rows["8"].endswith("| sensing |")
    assert "eta = 2000 s_max = 0.2 (the paper's setting)" in text
    assert "4/20" in text and "mbar = 0.1" in text
    # the evaluation runs: mean RMS over joints · mean|Δu| per joint · clipped samples
    assert "2.5 · 0.5, 0.25 · 3" in text  # FCC's WORST: RMS (4 + 1) / 2
    assert "`fcc-tuned`" in text and "not tuned by this protocol" in text


def test_the_summary_names_the_claims_whose_verdict_changes():
    data = _data()
    line = verdicts_summary(SimpleNamespace(verdicts=data, verdicts_missing=""))
    changes = {c.number: c.change() for c in data.claims}
    assert changes[7] == "tuning" and changes[8] == "sensing"
    assert len(line) == 1 and "7 changes with tuning" in line[0]
    assert "8 changes with sensing" in line[0]
    steady = [n for n, c in changes.items() if c == "none"]
    assert f"{', '.join(map(str, steady))} keep their verdict" in line[0]


def test_without_verdicts_the_report_says_why_in_one_line():
    why = "tuned.json: protocol_version = 1, expected 2; rerun `fcc-pin tune`"
    missing = SimpleNamespace(verdicts=None, verdicts_missing=why)
    assert verdicts_summary(missing) == [
        f"- Three verdicts per controller-comparison claim: not available ({why})."
    ]
    section = verdicts_section(missing)
    assert any(why in line and "--retune" in line for line in section)


def test_the_shipped_verdicts_render_every_claim_under_every_condition():
    from fcc_pin.experiments.tuning import load_tuning
    from fcc_pin.experiments.tuning.verdicts import load_verdicts

    data = load_verdicts(tuning=load_tuning())
    text = "\n".join(verdicts_section(SimpleNamespace(verdicts=data, verdicts_missing="")))
    for claim in data.claims:
        row = next(line for line in text.splitlines() if line.startswith(f"| {claim.number} |"))
        cells = [c.strip() for c in row.strip("|").split("|")]
        expected = [{True: "**yes**", False: "**no**", None: "not testable"}[v.holds]
                    for v in claim.verdicts]  # fmt: skip
        assert cells[3:6] == expected and cells[6] == claim.change()
    assert data.delay is not None and f"{data.delay.rho_delayed:.3g}" in text
