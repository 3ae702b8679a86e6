"""The report's discussion: sentences computed from the measured numbers only.

Every sentence is conditional on the data: when a comparison goes the other way the
sentence says so. :func:`discussion` strings together one small function per topic.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fcc_pin.experiments.analysis.comparison import (
    fcc_gains,
    orderings,
    paper_mean_of_scenarios,
)
from fcc_pin.experiments.analysis.findings import PAPER_TRIO
from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.loop.result import Result
from fcc_pin.text import controller_label, controller_order, mean, num

__all__ = ["discussion"]

_ByScenario = Mapping[str, Mapping[str, Metrics]]


def discussion(reproduction: Reproduction) -> tuple[str, ...]:
    """Sentences computed from the measured numbers only (one per bullet of the report).

    Every sentence is conditional on the data: when a comparison goes the other way
    the sentence says so.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.

    Returns:
        The sentences, the two on FCC's lowest mean RMS and Var first (the summary
        repeats them).
    """
    metrics = reproduction.metrics
    gains = fcc_gains(reproduction)
    return (
        *_lowest_counts(metrics),
        *_spread_per_scenario(metrics),
        *_improvement_sentences(gains),
        *_absolute_variance_sentences(metrics),
        *_paper_average_sentence(),
        *_chattering_sentence(metrics),
        *_other_controller_sentences(metrics),
        *_missing_sentence(metrics),
        _clipping_sentence(reproduction.results),
    )


def _lowest_counts(metrics: _ByScenario) -> list[str]:
    """In how many scenarios FCC has the lowest mean RMS (resp. Var), and who has it else."""
    out = []
    for field in ("RMS", "Var"):
        lowest = {s: orderings(metrics[s], field)[0] for s in metrics}
        wins = [s for s in metrics if lowest[s] == "fcc"]
        ran = [s for s in metrics if "fcc" in metrics[s]]
        text = (
            f"FCC has the lowest mean {field} over the joints in {len(wins)}/{len(ran)} "
            f"scenarios{' (' + ', '.join(wins) + ')' if wins else ''}"
        )
        others = [s for s in ran if s not in wins]
        if others:
            text += "; " + "; ".join(
                f"in `{s}` the lowest is {controller_label(lowest[s])}'s" for s in others
            )
        out.append(text + ".")
    return out


def _spread_per_scenario(metrics: _ByScenario) -> list[str]:
    """Per scenario: the lowest and highest mean RMS (rad) and their ratio."""
    out = []
    for s, by in metrics.items():
        order = orderings(by, "RMS")
        best, worst = order[0], order[-1]
        out.append(
            f"`{s}`: lowest mean RMS: {controller_label(best)} "
            f"({num(mean(by[best].RMS))} rad); highest: {controller_label(worst)} "
            f"({num(mean(by[worst].RMS))} rad); ratio "
            f"{num(mean(by[worst].RMS) / mean(by[best].RMS), 3)}×."
        )
    return out


def _improvement_sentences(gains: Mapping[str, list[float]]) -> list[str]:
    """FCC's variance improvement (%): its range against the paper's, growth per joint."""
    if not gains:
        return []
    paper = PAPER["improvement_var_pct"]
    ours = [x for g in gains.values() for x in g]
    ref = [p for s in gains for p in paper.get(s, []) if p is not None]
    bigger = sum(
        1
        for s in gains
        for j, x in enumerate(gains[s])
        if j < len(paper.get(s, [])) and x > paper[s][j]
    )
    beats = [s for s in gains if all(x > 0 for x in gains[s])]
    out = [
        f"FCC's variance improvement over TDC ranges from {min(ours):.2f} % to "
        f"{max(ours):.2f} % (the paper's: {min(ref):.2f} % to {max(ref):.2f} %); FCC "
        f"lowers TDC's variance on every joint in {len(beats)}/{len(gains)} scenarios, "
        f"and our improvement is larger than the paper's in {bigger}/{len(ours)} "
        "(scenario, joint) cases."
    ]
    order = [s for s in ("none", "normal", "significant") if s in gains]
    for j in range(len(next(iter(gains.values())))):
        seq = [gains[s][j] for s in order]
        if len(seq) >= 2:
            grows = all(b > a for a, b in zip(seq, seq[1:], strict=False))
            out.append(
                f"Joint {j + 1}: the improvement "
                f"{'grows' if grows else 'does not grow'} monotonically with friction "
                f"({', '.join(f'{x:.3f} %' for x in seq)} for {', '.join(order)})."
            )
    return out


def _absolute_variance_sentences(metrics: _ByScenario) -> list[str]:
    """Without friction: our joint-1 variance (rad²) against the paper's, per controller."""
    out = []
    for name, values in PAPER["var"].get("none", {}).items():
        m = metrics.get("none", {}).get(name)
        if m is not None and values and values[0] is not None:
            r = m.Var[0] / values[0]
            out.append(
                f"Without friction {controller_label(name)}'s joint-1 variance is "
                f"{num(m.Var[0])} rad², {num(r, 3)}× the paper's {values[0]:.5g} rad²: our "
                f"absolute errors are {'smaller' if r < 1 else 'larger'} than the paper's."
            )
    return out


def _paper_average_sentence() -> list[str]:
    """The paper's conclusion averages (%) against the means of its own numbers."""
    own = paper_mean_of_scenarios(PAPER)
    stated = PAPER["average_improvement_pct"]["joint"]
    if not any(abs(a - b) > 0.01 for a, b in zip(own, stated, strict=True)):
        return []
    return [
        "The paper's conclusion averages ("
        + ", ".join(f"{x:g} %" for x in stated)
        + ") are not the means of its own per-scenario improvements ("
        + ", ".join(f"{x:.4f} %" for x in own)
        + "); the abstract's "
        + f"{PAPER['average_improvement_pct']['abstract']:g} % is the mean of the former "
        + f"({mean(stated):.4f} %)."
    ]


def _chattering_sentence(metrics: _ByScenario) -> list[str]:
    """The range of FCC's mean|Δu| relative to TDC's over scenarios and joints."""
    ratios = []
    for by in metrics.values():
        if "fcc" in by and "tdc" in by:
            ratios += [
                a / b for a, b in zip(by["fcc"].mean_du, by["tdc"].mean_du, strict=True) if b > 0
            ]
    if not ratios:
        return []
    return [
        f"FCC's chattering measure mean|Δu| is {min(ratios):.2f}× to {max(ratios):.2f}× "
        "TDC's over the scenarios and joints."
    ]


def _other_controller_sentences(metrics: _ByScenario) -> list[str]:
    """For every controller but TDC and FCC: how often its mean RMS beats theirs."""
    others = [
        n
        for n in controller_order(n for by in metrics.values() for n in by)
        if n not in ("tdc", "fcc")
    ]
    out = []
    for name in others:
        ran = [s for s in metrics if name in metrics[s] and "tdc" in metrics[s]]
        rms = {s: mean(metrics[s][name].RMS) for s in ran}
        better = [s for s in ran if rms[s] < mean(metrics[s]["tdc"].RMS)]
        beats_fcc = [s for s in ran if "fcc" in metrics[s] and rms[s] < mean(metrics[s]["fcc"].RMS)]
        if ran:
            out.append(
                f"{controller_label(name)} has a lower mean RMS than TDC in {len(better)}/"
                f"{len(ran)} scenarios and than FCC in {len(beats_fcc)}/{len(ran)}."
            )
    return out


def _missing_sentence(metrics: _ByScenario) -> list[str]:
    """The paper's controllers that did not run (or diverged) in some scenario."""
    missing = [
        f"{controller_label(n)} in `{s}`"
        for s in metrics
        for n in PAPER_TRIO
        if n not in metrics[s]
    ]
    return [f"Not run (or diverged and left out): {', '.join(missing)}."] if missing else []


def _clipping_sentence(results: Mapping[str, Mapping[str, Result]]) -> str:
    """Which runs were clipped at the effort limit, and for how many samples."""
    clipped = [
        f"{controller_label(n)} in `{s}` ({int(np.sum(r.saturation_count))} samples)"
        for s, by in results.items()
        for n, r in by.items()
        if r.saturation_count is not None and np.sum(r.saturation_count) > 0
    ]
    if not clipped:
        return "No run was clipped at the effort limit."
    return "Runs clipped at the effort limit: " + ", ".join(clipped) + "."
