"""Our numbers next to the paper's: every published number, FCC's gains, orderings."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from fcc_pin.experiments.analysis.findings import PAPER_TRIO, PaperNumber
from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.text import controller_label, is_finite, mean, num

__all__ = [
    "PAPER_TRIO",
    "fcc_gains",
    "flatten_paper",
    "orderings",
    "paper_comparison",
    "paper_mean_of_scenarios",
]

_Compared = tuple[str, float | None, str]
"""``(quantity, ours, note)`` of one published number."""


def flatten_paper(paper: Mapping[str, Any], prefix: str = "") -> list[tuple[str, float]]:
    """Every published number of ``paper`` as ``(dotted key, value)``; ``None`` is skipped.

    List entries are per joint and become ``j1``, ``j2``, …; e.g.
    ``improvement_var_pct.none.j1``, ``var.none.tdc.j1``, ``average_improvement_pct.abstract``.
    """
    out: list[tuple[str, float]] = []
    for key, value in paper.items():
        path = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out += flatten_paper(value, path + ".")
        elif isinstance(value, (list, tuple)):
            out += [(f"{path}.j{j + 1}", float(v)) for j, v in enumerate(value) if v is not None]
        elif value is not None:
            out.append((path, float(value)))
    return out


def fcc_gains(reproduction: Reproduction) -> dict[str, list[float]]:
    """FCC's variance improvement over TDC (%, per joint) for every scenario that ran both."""
    return {s: g["fcc"] for s, g in reproduction.improvements().items() if "fcc" in g}


def paper_mean_of_scenarios(paper: Mapping[str, Any]) -> list[float]:
    """Per joint, the mean of the paper's own per-scenario variance improvements (%)."""
    per = paper["improvement_var_pct"]
    return [float(np.mean([per[s][j] for s in per])) for j in range(len(next(iter(per.values()))))]


def orderings(metrics: Mapping[str, Metrics], field: str = "RMS") -> list[str]:
    """Controllers sorted by the mean over joints of ``field`` (best, i.e. smallest, first)."""
    return sorted(metrics, key=lambda n: mean(getattr(metrics[n], field)))


def paper_comparison(
    reproduction: Reproduction, paper: Mapping[str, Any] | None = None
) -> tuple[PaperNumber, ...]:
    """One :class:`~.findings.PaperNumber` per number the paper publishes.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
        paper: Published numbers (default :data:`fcc_pin.experiments.paper.PAPER`).

    Returns:
        In :func:`flatten_paper` order; ``ours`` is ``None`` when we did not run what the
        number needs.
    """
    paper = PAPER if paper is None else paper
    gains = fcc_gains(reproduction)
    rows = []
    for key, value in flatten_paper(paper):
        quantity, ours, note = _compare(reproduction, paper, gains, key)
        ratio = ours / value if ours is not None and is_finite(ours) and value != 0 else None
        rows.append(PaperNumber(key, quantity, value, ours, ratio, note))
    return tuple(rows)


def _compare(
    reproduction: Reproduction,
    paper: Mapping[str, Any],
    gains: Mapping[str, list[float]],
    key: str,
) -> _Compared:
    """What the published number ``key`` measures, our value of it and a note."""
    parts = key.split(".")
    j = int(parts[-1][1:]) - 1 if parts[-1].startswith("j") else None
    if parts[0] == "improvement_var_pct" and j is not None:
        return _improvement(parts[1], j, gains)
    if parts[0] == "var" and j is not None:
        return _variance(reproduction, parts[1], parts[2], j)
    if parts[0] == "fcc_max_error_rad" and j is not None:
        return _max_error(reproduction, parts[1], j)
    if parts[:2] == ["average_improvement_pct", "joint"] and j is not None:
        return _joint_average(paper, gains, j)
    if parts == ["average_improvement_pct", "abstract"]:
        return _abstract_average(paper, gains)
    return key, None, "not computed by this report"


def _improvement(scenario: str, j: int, gains: Mapping[str, list[float]]) -> _Compared:
    """FCC's variance improvement over TDC (%) in ``scenario`` on joint ``j``."""
    ours = gains[scenario][j] if scenario in gains else None
    return f"FCC variance improvement over TDC, `{scenario}`, joint {j + 1} (%)", ours, ""


def _variance(reproduction: Reproduction, scenario: str, name: str, j: int) -> _Compared:
    """Error variance (rad²) of controller ``name`` in ``scenario`` on joint ``j``."""
    by = reproduction.metrics.get(scenario, {})
    ours = by[name].Var[j] if name in by else None
    return f"Var of {controller_label(name)}, `{scenario}`, joint {j + 1} (rad²)", ours, ""


def _max_error(reproduction: Reproduction, scenario: str, j: int) -> _Compared:
    """FCC's largest |e| (rad) over the whole run in ``scenario`` on joint ``j``."""
    quantity = f"FCC maximum error, `{scenario}`, joint {j + 1} (rad)"
    result = reproduction.results.get(scenario, {}).get("fcc")
    if result is None:
        return quantity, None, ""
    mav = reproduction.metrics[scenario]["fcc"].MAV[j]
    note = f"max over the whole run; over the metrics window (MAV): {num(mav)}"
    return quantity, float(np.max(np.abs(result.error[:, j]))), note


def _joint_average(paper: Mapping[str, Any], gains: Mapping[str, list[float]], j: int) -> _Compared:
    """FCC's improvement (%) on joint ``j`` averaged over the scenarios."""
    quantity = f"FCC improvement averaged over the scenarios, joint {j + 1} (%)"
    if not gains:
        return quantity, None, ""
    own = paper_mean_of_scenarios(paper)[j]
    note = (
        f"mean over {len(gains)} scenario(s); the mean of the paper's own "
        f"per-scenario numbers is {own:.4f}"
    )
    return quantity, mean([g[j] for g in gains.values()]), note


def _abstract_average(paper: Mapping[str, Any], gains: Mapping[str, list[float]]) -> _Compared:
    """FCC's improvement (%) averaged over scenarios and joints (the abstract's number)."""
    quantity = "FCC improvement averaged over scenarios and joints, abstract (%)"
    if not gains:
        return quantity, None, ""
    own = mean(paper_mean_of_scenarios(paper))
    note = (
        f"the mean of the paper's own per-scenario numbers is {own:.4f}; the mean "
        f"of its two joint averages is "
        f"{mean(paper['average_improvement_pct']['joint']):.4f}"
    )
    return quantity, mean([x for g in gains.values() for x in g]), note
