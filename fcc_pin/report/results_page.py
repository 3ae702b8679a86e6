"""The results page of the documentation and the README's headline, rendered from Findings.

``fcc-pin reproduce`` writes ``results.md`` beside ``report.md``; ``docs/results.md`` and
the block between ``<!-- results-start -->`` and ``<!-- results-end -->`` in the README are
copies of what it writes (``python scripts/update_results.py results/`` updates both), and
a test fails when the committed copies differ from what the current code produces. Nothing
here depends on the machine: no wall times, only numbers that are bit for bit the same on
every run of the same config.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fcc_pin.experiments.analysis.findings import PAPER, Findings
from fcc_pin.report.format import table
from fcc_pin.report.sections import metrics_rows
from fcc_pin.text import controller_label, num, yes_no

__all__ = ["README_END", "README_START", "headline", "readme_block", "results_page"]

README_START = "<!-- results-start -->"
"""The line after which the README's generated headline starts."""

README_END = "<!-- results-end -->"
"""The line before which the README's generated headline ends."""


def _fmt_pair(values: Sequence[float], digits: int = 1) -> str:
    return " / ".join(f"{v:.{digits}f}" for v in values)


def headline(findings: Findings) -> list[str]:
    """One-line results, each computed from ``findings`` (Markdown bullets).

    1. FCC's variance improvement over TDC per scenario, ours against the paper's;
    2. how many of the paper's testable claims hold;
    3. the best controller per friction scenario by mean RMS, FCC's rank, and FCC
       against TDC by RMS on every joint (all with the paper's parameters);
    4. the controller comparisons judged three times (paper's parameters / equal tuning,
       ideal / equal tuning, realistic), when the findings carry them;
    5. the model check's finding about the paper's closed form.
    """
    rep = findings.reproduction
    lines = []
    gains = findings.improvements
    paper = PAPER["improvement_var_pct"]
    parts = []
    for scenario, by in gains.items():
        if "fcc" in by:
            ref = paper.get(scenario)
            tail = f" (paper {_fmt_pair(ref)})" if ref else ""
            parts.append(f"`{scenario}` {_fmt_pair(by['fcc'])} %{tail}")
    lines.append("- FCC's variance improvement over TDC (Remark 4), joint 1 / joint 2: "
                 + "; ".join(parts) + ".")  # fmt: skip
    tested = findings.tested_claims
    lines.append(f"- {findings.holding_claims} of the paper's {len(tested)} testable claims "
                 "hold in our measurements; each is quoted and judged in the report.")  # fmt: skip
    best = []
    for scenario, by in rep.metrics.items():
        ranked = sorted(by, key=lambda n: float(np.mean(by[n].RMS)))
        rank = ranked.index("fcc") + 1 if "fcc" in ranked else None
        best.append(f"`{scenario}` {controller_label(ranked[0])}"
                    + (f" (FCC {rank} of {len(ranked)})" if rank else ""))  # fmt: skip
    ratios = [
        float(np.max(np.asarray(by["fcc"].RMS) / np.asarray(by["tdc"].RMS)))
        for by in rep.metrics.values()
        if "fcc" in by and "tdc" in by
    ]
    central = (f"; FCC's RMS is at most {max(ratios):.3f}× TDC's on every joint in every "
               "scenario (the paper's central claim holds there)" if ratios else "")  # fmt: skip
    lines.append("- Lowest mean RMS with the paper's parameters (FCC as published with our "
                 "default η = 2000; the baselines at defaults tuned for RMS on these cases), "
                 "ideal sensing: " + "; ".join(best) + central + ".")  # fmt: skip
    lines += _verdicts_line(findings)
    check = findings.model_check
    if check is not None:
        lines.append(f"- The paper's closed form (eqs. 38–41) against Pinocchio: "
                     f"{_model_check_line(check)}.")  # fmt: skip
    return lines


def _verdicts_line(findings: Findings) -> list[str]:
    """The three verdicts in one line: how many comparisons hold, and FCC against NTSM."""
    data = findings.verdicts
    if data is None:
        return []
    counts = []
    for k, label in enumerate(data.labels):
        tested = [r.holds[k] for r in data.rows if r.holds[k] is not None]
        counts.append(f"{label} {sum(bool(h) for h in tested)}/{len(tested)}")
    line = ("- The claims comparing controllers, judged three times by the same code (report "
            "§6.4): " + "; ".join(counts) + " hold")  # fmt: skip
    ntsm = next((r for r in data.rows if r.claim.startswith("`normal`: FCC tracks better than "
                                                             "NTSM")), None)  # fmt: skip
    if ntsm is not None:
        line += "; `normal`, FCC better than NTSM: " + " / ".join(
            yes_no(h).strip("*") for h in ntsm.holds)
    return [line + "."]


def _verdicts_section(findings: Findings) -> list[str]:
    """The three verdicts of every controller comparison, numbered as in the report."""
    data = findings.verdicts
    if data is None:
        return []
    rows = [(r.number, r.claim, r.where, *(yes_no(h) for h in r.holds),
             r.change(data.conditions)) for r in data.rows]  # fmt: skip
    return [
        "## Three verdicts per comparison",
        "",
        "Every claim that compares controllers, judged with the paper's parameters and with "
        "every compared controller tuned by one protocol under ideal and under realistic "
        "sensing (the report's §6.4 gives the protocol, the tuned parameters and the runs).",
        "",
        table(("#", "claim", "section", *data.labels, "changes with"), rows),
        "",
    ]


def _model_check_line(check: object) -> str:
    rows = list(check.rows())  # type: ignore[attr-defined]
    errata = [q for q, _d, verdict in rows if "erratum" in verdict]
    unexpected = [q for q, _d, verdict in rows if "unexpected" in verdict]
    text = (f"{len(rows) - len(errata) - len(unexpected)} of {len(rows)} quantities agree, "
            f"{len(errata)} differ as the paper's errata predict (gravity, eq. 40, off by "
            f"{check.gravity_error_amplitude:.4f} N·m·cos θ1)")  # type: ignore[attr-defined]
    return text + (f", {len(unexpected)} unexpectedly" if unexpected else "")


def readme_block(findings: Findings) -> str:
    """The README's generated block, markers included."""
    return "\n".join([README_START, *headline(findings), README_END])


def results_page(findings: Findings) -> str:
    """``results.md``: the headline, every scenario's metrics, the claims and our criteria."""
    rep = findings.reproduction
    base = rep.base
    lines = [
        "# Results",
        "",
        "Generated by `fcc-pin reproduce` with the default configuration — do not edit; run "
        "`python scripts/update_results.py results/` after `fcc-pin reproduce` to refresh "
        "this page and the README's headline (a test checks both are current).",
        "",
        f"The paper's arm, reference 2·sin(0.5πt) rad, {base.sim.duration:g} s at "
        f"L = {base.sim.period * 1e3:g} ms, integrator `{base.plant.integrator}` with "
        f"{base.sim.substeps} sub-steps, sensing: "
        f"{'ideal' if base.sensing.is_ideal else 'as configured'}; metrics over the last "
        f"{base.metrics.window_periods:g} reference periods. These settings give converged "
        "numbers: the report's sub-step check and [Simulation semantics](simulation.md) "
        "show how far they move with the sub-step and the integrator.",
        "",
        "## Headline",
        "",
        *headline(findings),
        "",
    ]
    for scenario in rep.metrics:
        header, rows = metrics_rows(findings, scenario)
        lines += [f"## Scenario `{scenario}`", "", table(header, rows), ""]
    verdicts = [(c.claim, c.where, c.measured, yes_no(c.holds)) for c in findings.claims]
    ours = [(c.criterion, c.measured, yes_no(c.holds)) for c in findings.criteria]
    numbers = [(f"`{r.key}`", r.quantity, f"{r.paper:.6g}", num(r.ours, 6), num(r.ratio, 4))
               for r in findings.comparison]  # fmt: skip
    lines += [
        "## The paper's claims",
        "",
        f"{findings.holding_claims} of {len(findings.tested_claims)} testable claims hold. "
        "The report quotes each one and says how it was judged.",
        "",
        table(("claim", "section", "measured", "holds"), verdicts),
        "",
        *_verdicts_section(findings),
        "## Our reproduction criteria (not the paper's claims)",
        "",
        table(("criterion", "measured", "holds"), ours),
        "",
        "## Every number the paper publishes, next to ours",
        "",
        table(("key", "quantity", "paper", "ours", "ours / paper"), numbers),
        "",
    ]
    return "\n".join(lines)
