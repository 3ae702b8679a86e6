"""Our reproduction criteria: checks we set ourselves, not claims of the paper.

The paper compares three controllers (TDC, NTSM, FCC) and never ran IVF, FLS, CTC or a
tuned FCC. These criteria are ours and are kept apart from
:mod:`~fcc_pin.experiments.analysis.claims`; the report's summary counts only the paper's
claims. The paper's improvement percentages are claims of the paper (its §4.1–4.3
sentences), judged there within ±:data:`CLOSE_PP` percentage points.
"""

from __future__ import annotations

from collections.abc import Mapping

from fcc_pin.experiments.analysis.claims import FRICTION_SCENARIOS, best_in_all
from fcc_pin.experiments.analysis.comparison import orderings
from fcc_pin.experiments.analysis.findings import CLOSE_PP, Criterion
from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.text import controller_label, controller_order, label_list, yes_no

__all__ = ["CLOSE_PP", "criteria_table"]

_ByScenario = Mapping[str, Mapping[str, Metrics]]


def _row(criterion: str, measured: str, holds: bool | None) -> Criterion:
    return Criterion(criterion, measured, holds)


def criteria_table(reproduction: Reproduction) -> tuple[Criterion, ...]:
    """Our reproduction criteria, each with what we measured and a verdict.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.

    Returns:
        The criteria (``holds`` ``None``: not testable).
    """
    metrics = reproduction.metrics
    return (
        *_fcc_best_of_all(metrics),
        *_tuned_fcc(metrics),
    )


def _fcc_best_of_all(metrics: _ByScenario) -> list[Criterion]:
    """Under friction FCC (defaults) is best in MAV, RMS and Var among all controllers run."""
    verdicts, parts = [], []
    for s in FRICTION_SCENARIOS:
        if s not in metrics:
            continue
        names = list(metrics[s])
        v = best_in_all(metrics[s], names, "fcc")
        verdicts.append(v)
        parts.append(f"`{s}` ({label_list(controller_order(names))}): {yes_no(v)}")
    holds = None if not verdicts or None in verdicts else all(verdicts)
    return [
        _row(
            "Under friction FCC (its defaults) is best in MAV, RMS and Var on every joint "
            "among all controllers we run",
            "; ".join(parts) or "no friction scenario run",
            holds,
        )
    ]


def _tuned_fcc(metrics: _ByScenario) -> list[Criterion]:
    """FCC tuned with the baselines' protocol has the lowest mean RMS and Var under friction."""
    parts, verdicts = [], []
    for s in FRICTION_SCENARIOS:
        by = metrics.get(s, {})
        if "fcc-tuned" not in by:
            continue
        for field in ("RMS", "Var"):
            best = orderings(by, field)[0]
            verdicts.append(best == "fcc-tuned")
            parts.append(f"`{s}` lowest mean {field}: {controller_label(best)}")
    if not verdicts:
        return []
    return [
        _row(
            "Under friction FCC tuned with the baselines' protocol (`fcc-tuned`) has the lowest "
            "mean RMS and Var of all controllers we run",
            "; ".join(parts),
            all(verdicts),
        )
    ]
