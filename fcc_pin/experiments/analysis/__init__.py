"""Analysis: the runs' results turned into :class:`~.findings.Findings`, before rendering.

:func:`analyse` takes what the experiments return (the reproduction, transients, studies,
sub-step check, model check, timings) and computes every number, verdict and sentence the
report shows; :mod:`fcc_pin.report` only renders a :class:`Findings` into figures,
Markdown and HTML. Nothing here formats Markdown or HTML or imports matplotlib.

========================================================= ===================================
:mod:`~fcc_pin.experiments.analysis.findings`             the types (the report's only import)
:mod:`~fcc_pin.experiments.analysis.statistics`           input smoothness, TDE statistics
:mod:`~fcc_pin.experiments.analysis.comparison`           published numbers, gains, orderings
:mod:`~fcc_pin.experiments.analysis.boxplot_claims`       the paper's Fig. 14 claims checked
:mod:`~fcc_pin.experiments.analysis.dynamics_claims`      transient, TDE-error, input claims
:mod:`~fcc_pin.experiments.analysis.number_claims`        its ΔVar %, Remark 4, the averages
:mod:`~fcc_pin.experiments.analysis.claims`               the paper's claims, in its order
                                                          (one per quoted sentence)
:mod:`~fcc_pin.experiments.analysis.criteria`             our reproduction criteria
:mod:`~fcc_pin.experiments.analysis.var_readings`         Var as variance or std. deviation
:mod:`~fcc_pin.experiments.analysis.discussion`           sentences computed from the numbers
:mod:`~fcc_pin.experiments.analysis.sentences`            transient, TDE and input sentences
:mod:`~fcc_pin.experiments.analysis.analyse`              :func:`analyse`
========================================================= ===================================
"""

from fcc_pin.experiments.analysis.analyse import analyse
from fcc_pin.experiments.analysis.claims import claims_table
from fcc_pin.experiments.analysis.comparison import flatten_paper, orderings, paper_comparison
from fcc_pin.experiments.analysis.criteria import criteria_table
from fcc_pin.experiments.analysis.discussion import discussion
from fcc_pin.experiments.analysis.findings import (
    Claim,
    ClaimSentence,
    Criterion,
    Findings,
    PaperNumber,
    claim_sentences,
)

__all__ = [
    "Claim",
    "ClaimSentence",
    "Criterion",
    "Findings",
    "PaperNumber",
    "analyse",
    "claim_sentences",
    "claims_table",
    "criteria_table",
    "discussion",
    "flatten_paper",
    "orderings",
    "paper_comparison",
]
