"""The reproduction report: ``report.md`` and the same content as ``report.html``.

:func:`write_report` turns a :class:`~fcc_pin.reproduce.Reproduction`, optional
:class:`~fcc_pin.studies.Studies` and a :class:`~fcc_pin.model_check.ModelCheckReport`
into a Markdown report with

- the setup and every choice the paper leaves open (read from the configs);
- the paper's errata found by the model check;
- per-scenario metric tables and figures;
- every number the paper publishes (:data:`fcc_pin.reproduce.PAPER`) next to ours;
- the controllers' orderings and whether the paper's claims hold;
- a discussion in which every sentence is computed from the measured numbers;
- the studies of what the paper leaves open, with their figures and findings.

The HTML file is rendered from the Markdown by :func:`markdown_to_html`, a minimal
converter for exactly the constructs used here (headings, paragraphs, bullet lists,
tables, images, fenced code, inline code, bold and links), so there is no dependency.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin import __version__
from fcc_pin.config import config_to_dict
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.metrics import Metrics
from fcc_pin.plots import caption_for, controller_label, controller_order, scenario_title

__all__ = [
    "PAPER_TRIO",
    "claims_table",
    "discussion",
    "flatten_paper",
    "markdown_to_html",
    "orderings",
    "paper_comparison",
    "render_markdown",
    "write_report",
]

PAPER_TRIO: tuple[str, ...] = ("tdc", "ntsm", "fcc")
"""The controllers the paper compares."""

FRICTION_SCENARIOS: tuple[str, ...] = ("normal", "significant")
"""The scenarios with friction."""

SMOOTH_LIMIT = 2.0
"""A control input counts as "smooth like TDC's" when mean|Δu| ≤ this × TDC's."""

CLOSE_PP = 5.0
"""Our improvement is "close to the paper's" within this many percentage points."""


# ----------------------------------------------------------------------------- formatting


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(float(x))


def _g(x: Any, digits: int = 4) -> str:
    """A number for a table: n/a, plain for moderate magnitudes, else scientific."""
    if x is None or (isinstance(x, (float, np.floating)) and not math.isfinite(float(x))):
        return "n/a"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if not isinstance(x, (float, np.floating)):
        return str(x)
    x = float(x)
    if x == 0:
        return "0"
    if x.is_integer() and abs(x) < 1e7:
        return str(int(x))
    if 1e-2 <= abs(x) < 1e5:
        return f"{x:.{digits}g}"
    return f"{x:.3e}"


def _pct(x: Any) -> str:
    return f"{float(x):.3f}" if _finite(x) else "n/a"


def _cell(text: Any) -> str:
    """Escape a table cell (pipes, newlines)."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    lines = [
        "| " + " | ".join(_cell(h) for h in header) + " |",
        "|" + "|".join("---" for _ in header) + "|",
    ]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _yes(flag: bool | None) -> str:
    return "not testable" if flag is None else ("**yes**" if flag else "**no**")


def _labels(names: Iterable[str]) -> str:
    return ", ".join(controller_label(n) for n in names)


def _mean(values: Sequence[float]) -> float:
    arr = np.asarray(values, dtype=float)
    return float(np.mean(arr)) if arr.size else math.nan


def _joint_cols(prefix: str, n: int) -> list[str]:
    return [f"{prefix} j{j + 1}" for j in range(n)]


# ----------------------------------------------------------------------------- analysis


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


def _fcc_gains(reproduction: Any) -> dict[str, list[float]]:
    return {s: g["fcc"] for s, g in reproduction.improvements().items() if "fcc" in g}


def _paper_mean_of_scenarios(paper: Mapping[str, Any]) -> list[float]:
    per = paper["improvement_var_pct"]
    return [float(np.mean([per[s][j] for s in per])) for j in range(len(next(iter(per.values()))))]


def paper_comparison(reproduction: Any, paper: Mapping[str, Any] | None = None) -> list[dict]:
    """One row per number the paper publishes: key, quantity, paper, ours, ratio, note.

    Args:
        reproduction: A :class:`~fcc_pin.reproduce.Reproduction`.
        paper: Published numbers (default :data:`fcc_pin.reproduce.PAPER`).

    Returns:
        Rows with ``key`` (dotted, see :func:`flatten_paper`), ``quantity``, ``paper``,
        ``ours`` (``None`` when we did not run what it needs), ``ratio`` (ours/paper)
        and ``note``.
    """
    from fcc_pin.reproduce import PAPER

    paper = PAPER if paper is None else paper
    gains = _fcc_gains(reproduction)
    metrics = reproduction.metrics
    rows = []
    for key, value in flatten_paper(paper):
        parts = key.split(".")
        ours: float | None = None
        note = ""
        quantity = key
        j = int(parts[-1][1:]) - 1 if parts[-1].startswith("j") else None
        if parts[0] == "improvement_var_pct" and j is not None:
            scenario = parts[1]
            quantity = f"FCC variance improvement over TDC, `{scenario}`, joint {j + 1} (%)"
            if scenario in gains:
                ours = gains[scenario][j]
        elif parts[0] == "var" and j is not None:
            scenario, name = parts[1], parts[2]
            quantity = f"Var of {controller_label(name)}, `{scenario}`, joint {j + 1} (rad²)"
            if name in metrics.get(scenario, {}):
                ours = metrics[scenario][name].Var[j]
        elif parts[0] == "fcc_max_error_rad" and j is not None:
            scenario = parts[1]
            quantity = f"FCC maximum error, `{scenario}`, joint {j + 1} (rad)"
            result = reproduction.results.get(scenario, {}).get("fcc")
            if result is not None:
                ours = float(np.max(np.abs(result.error[:, j])))
                mav = metrics[scenario]["fcc"].MAV[j]
                note = f"max over the whole run; over the metrics window (MAV): {_g(mav)}"
        elif parts[:2] == ["average_improvement_pct", "joint"] and j is not None:
            quantity = f"FCC improvement averaged over the scenarios, joint {j + 1} (%)"
            if gains:
                ours = _mean([g[j] for g in gains.values()])
                own = _paper_mean_of_scenarios(paper)[j]
                note = (
                    f"mean over {len(gains)} scenario(s); the mean of the paper's own "
                    f"per-scenario numbers is {own:.4f}"
                )
        elif parts == ["average_improvement_pct", "abstract"]:
            quantity = "FCC improvement averaged over scenarios and joints, abstract (%)"
            if gains:
                ours = _mean([x for g in gains.values() for x in g])
                own = _mean(_paper_mean_of_scenarios(paper))
                note = (
                    f"the mean of the paper's own per-scenario numbers is {own:.4f}; the mean "
                    f"of its two joint averages is "
                    f"{_mean(paper['average_improvement_pct']['joint']):.4f}"
                )
        else:
            note = "not computed by this report"
        ratio = ours / value if ours is not None and _finite(ours) and value != 0 else None
        rows.append(
            {
                "key": key,
                "quantity": quantity,
                "paper": value,
                "ours": ours,
                "ratio": ratio,
                "note": note,
            }
        )
    return rows


def orderings(metrics: Mapping[str, Metrics], field: str = "RMS") -> list[str]:
    """Controllers sorted by the mean over joints of ``field`` (best, i.e. smallest, first)."""
    return sorted(metrics, key=lambda n: _mean(getattr(metrics[n], field)))


def _best_in_all(by: Mapping[str, Metrics], names: Sequence[str], who: str) -> bool | None:
    """Whether ``who`` has the smallest MAV, RMS and Var on every joint among ``names``."""
    names = [n for n in names if n in by]
    if who not in names or len(names) < 2:
        return None
    for field in ("MAV", "RMS", "Var"):
        values = np.array([getattr(by[n], field) for n in names], dtype=float)
        mine = values[names.index(who)]
        if np.any(mine > values.min(axis=0)):
            return False
    return True


def _box_stats(error: np.ndarray) -> dict[str, float]:
    q1, med, q3 = np.percentile(error, [25, 50, 75])
    iqr = q3 - q1
    lo, hi = q1 - 1.5 * iqr, q3 + 1.5 * iqr
    inside = error[(error >= lo) & (error <= hi)]
    return {
        "q1": float(q1),
        "median": float(med),
        "q3": float(q3),
        "iqr": float(iqr),
        "mean": float(np.mean(error)),
        "whisker_range": float(inside.max() - inside.min()) if inside.size else 0.0,
        "outliers": int(error.size - inside.size),
    }


def claims_table(reproduction: Any) -> list[dict[str, Any]]:
    """The paper's claims about Section 4, each with what we measured and a verdict.

    Returns:
        Rows with ``claim``, ``where`` (paper section), ``measured`` (text computed
        from the metrics) and ``holds`` (``True``/``False``, ``None`` when not testable).
    """
    from fcc_pin.reproduce import PAPER

    metrics = reproduction.metrics
    gains = _fcc_gains(reproduction)
    rows: list[dict[str, Any]] = []

    def add(claim: str, where: str, measured: str, holds: bool | None) -> None:
        rows.append({"claim": claim, "where": where, "measured": measured, "holds": holds})

    # 1. no friction: FCC smaller errors than TDC
    by = metrics.get("none", {})
    if "fcc" in by and "tdc" in by:
        smaller = {
            f: all(a < b for a, b in zip(getattr(by["fcc"], f), getattr(by["tdc"], f), strict=True))
            for f in ("MAV", "RMS", "Var")
        }
        add(
            "Without friction FCC's tracking errors are smaller than TDC's",
            "4.1",
            "smaller on every joint in " + ", ".join(f"{f}: {_yes(v)}" for f, v in smaller.items()),
            all(smaller.values()),
        )
    else:
        add(
            "Without friction FCC's tracking errors are smaller than TDC's",
            "4.1",
            "scenario `none` with TDC and FCC not run",
            None,
        )

    # 2. FCC best under friction, among the paper's controllers and among all run
    for label, pool in (("the paper's controllers run", PAPER_TRIO), ("all controllers run", None)):
        verdicts, parts = [], []
        for s in FRICTION_SCENARIOS:
            if s not in metrics:
                continue
            names = list(metrics[s]) if pool is None else [n for n in pool if n in metrics[s]]
            v = _best_in_all(metrics[s], names, "fcc")
            verdicts.append(v)
            parts.append(f"`{s}` ({_labels(controller_order(names))}): {_yes(v)}")
        holds = None if not verdicts or None in verdicts else all(verdicts)
        add(
            f"Under friction FCC is best in MAV, RMS and Var on every joint ({label})",
            "4.2, 4.3",
            "; ".join(parts) or "no friction scenario run",
            holds,
        )

    # 2b. FCC tuned with the baselines' protocol: lowest mean RMS and Var under friction
    parts, verdicts = [], []
    for s in FRICTION_SCENARIOS:
        by = metrics.get(s, {})
        if "fcc-tuned" not in by:
            continue
        for field in ("RMS", "Var"):
            best = orderings(by, field)[0]
            verdicts.append(best == "fcc-tuned")
            parts.append(f"`{s}` lowest mean {field}: {controller_label(best)}")
    if verdicts:
        add(
            "Under friction FCC, tuned with the same protocol as the baselines, has the lowest "
            "mean RMS and Var of all controllers run",
            "4.2, 4.3",
            "; ".join(parts),
            all(verdicts),
        )

    # 3. ordering FCC < NTSM < TDC under friction (mean RMS and mean Var)
    parts, verdicts = [], []
    for s in FRICTION_SCENARIOS:
        by = metrics.get(s, {})
        if not all(n in by for n in PAPER_TRIO):
            continue
        for field in ("RMS", "Var"):
            order = [n for n in orderings(by, field) if n in PAPER_TRIO]
            ok = order == ["fcc", "ntsm", "tdc"]
            verdicts.append(ok)
            parts.append(f"`{s}` by {field}: {' < '.join(controller_label(n) for n in order)}")
    add(
        "Under friction the ordering is FCC < NTSM < TDC (smaller error first)",
        "4.2, 4.3",
        "; ".join(parts) if parts else "NTSM, TDC and FCC not all run under friction",
        all(verdicts) if verdicts else None,
    )

    # 4. TDC worst under significant friction
    by = metrics.get("significant", {})
    trio = [n for n in PAPER_TRIO if n in by]
    if "tdc" in trio and len(trio) >= 2:
        worst = {
            f: max(trio, key=lambda n, f=f: _mean(getattr(by[n], f))) for f in ("MAV", "RMS", "Var")
        }
        add(
            "Under significant friction TDC is the worst of the paper's controllers",
            "4.3",
            "worst by mean "
            + ", ".join(f"{f}: {controller_label(w)}" for f, w in worst.items())
            + f" (among {_labels(trio)})",
            all(w == "tdc" for w in worst.values()),
        )
    else:
        add(
            "Under significant friction TDC is the worst of the paper's controllers",
            "4.3",
            "not enough of the paper's controllers run",
            None,
        )

    # 5. improvement grows with friction, per joint
    order = [s for s in ("none", "normal", "significant") if s in gains]
    n = len(next(iter(gains.values()))) if gains else 0
    for j in range(n):
        seq = [gains[s][j] for s in order]
        ok = len(seq) >= 2 and all(b > a for a, b in zip(seq, seq[1:], strict=False))
        add(
            f"FCC's improvement over TDC grows with friction, joint {j + 1}",
            "4.3, 5",
            " < ".join(f"{_pct(x)} (`{s}`)" for x, s in zip(seq, order, strict=True))
            if ok
            else ", ".join(f"`{s}`: {_pct(x)}" for x, s in zip(seq, order, strict=True)),
            ok if len(seq) >= 2 else None,
        )

    # 6. improvement percentages themselves
    close, total, diffs = 0, 0, []
    for s, ref in PAPER["improvement_var_pct"].items():
        for j, p in enumerate(ref):
            if s in gains and p is not None:
                total += 1
                d = gains[s][j] - p
                diffs.append(d)
                close += abs(d) <= CLOSE_PP
    if total:
        add(
            f"The improvement percentages (ours within ±{CLOSE_PP:g} percentage points)",
            "4.1–4.3",
            f"{close}/{total} within; ours − paper from {min(diffs):+.2f} to {max(diffs):+.2f} pp",
            close == total,
        )

    # 7. smooth control input (no jitter): FCC's mean|Δu| relative to TDC's
    parts, ratios = [], []
    for s, by in metrics.items():
        if "fcc" in by and "tdc" in by:
            r = max(
                a / b for a, b in zip(by["fcc"].mean_du, by["tdc"].mean_du, strict=True) if b > 0
            )
            ratios.append(r)
            parts.append(f"`{s}`: {r:.2f}×")
    add(
        f"FCC's control input is smooth (mean|Δu| within {SMOOTH_LIMIT:g}× TDC's)",
        "4.1, 4.2",
        "worst joint's mean|Δu| relative to TDC: " + ", ".join(parts) if parts else "n/a",
        all(r <= SMOOTH_LIMIT for r in ratios) if ratios else None,
    )

    # 8. box plot (all samples, significant friction)
    results = reproduction.results.get("significant", {})
    trio = [n for n in PAPER_TRIO if n in results]
    if "fcc" in trio and len(trio) >= 2:
        stats = {
            n: [_box_stats(results[n].error[:, j]) for j in range(results[n].n_joints)]
            for n in trio
        }
        iqr = {n: _mean([b["iqr"] for b in stats[n]]) for n in trio}
        spread = {n: _mean([b["whisker_range"] for b in stats[n]]) for n in trio}
        smallest = min(trio, key=iqr.get) == "fcc" and min(trio, key=spread.get) == "fcc"
        add(
            "Fig. 14: FCC's error distribution is the tightest (smallest box and whiskers)",
            "4.4",
            "mean IQR over joints: "
            + ", ".join(f"{controller_label(n)} {_g(iqr[n])} rad" for n in trio),
            smallest,
        )
        if "tdc" in trio:
            largest = max(trio, key=spread.get) == "tdc"
            add(
                "Fig. 14: TDC's error distribution is the widest",
                "4.4",
                "mean whisker range over joints: "
                + ", ".join(f"{controller_label(n)} {_g(spread[n])} rad" for n in trio),
                largest,
            )
        outliers = [b["outliers"] for b in stats["fcc"]]
        add(
            "Fig. 14: FCC's errors have no outliers (beyond 1.5·IQR)",
            "4.4",
            f"FCC outliers per joint: {', '.join(str(o) for o in outliers)} of "
            f"{results['fcc'].t.shape[0]} samples",
            all(o == 0 for o in outliers),
        )
    return rows


def discussion(reproduction: Any) -> list[str]:
    """Sentences computed from the measured numbers only (Markdown, one per bullet).

    Every sentence is conditional on the data: when a comparison goes the other way
    the sentence says so.
    """
    from fcc_pin.reproduce import PAPER

    metrics = reproduction.metrics
    scenarios = list(metrics)
    out: list[str] = []

    for field in ("RMS", "Var"):
        lowest = {s: orderings(metrics[s], field)[0] for s in scenarios}
        wins = [s for s in scenarios if lowest[s] == "fcc"]
        ran = [s for s in scenarios if "fcc" in metrics[s]]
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
    for s in scenarios:
        order = orderings(metrics[s], "RMS")
        best, worst = order[0], order[-1]
        out.append(
            f"`{s}`: lowest mean RMS: {controller_label(best)} "
            f"({_g(_mean(metrics[s][best].RMS))} rad); highest: {controller_label(worst)} "
            f"({_g(_mean(metrics[s][worst].RMS))} rad); ratio "
            f"{_g(_mean(metrics[s][worst].RMS) / _mean(metrics[s][best].RMS), 3)}×."
        )

    gains = _fcc_gains(reproduction)
    if gains:
        ours = [x for g in gains.values() for x in g]
        ref = [p for s in gains for p in PAPER["improvement_var_pct"].get(s, []) if p is not None]
        bigger = sum(
            1
            for s in gains
            for j, x in enumerate(gains[s])
            if j < len(PAPER["improvement_var_pct"].get(s, []))
            and x > PAPER["improvement_var_pct"][s][j]
        )
        beats = [s for s in gains if all(x > 0 for x in gains[s])]
        out.append(
            f"FCC's variance improvement over TDC ranges from {min(ours):.2f} % to "
            f"{max(ours):.2f} % (the paper's: {min(ref):.2f} % to {max(ref):.2f} %); FCC "
            f"lowers TDC's variance on every joint in {len(beats)}/{len(gains)} scenarios, "
            f"and our improvement is larger than the paper's in {bigger}/{len(ours)} "
            "(scenario, joint) cases."
        )
        n = len(next(iter(gains.values())))
        order = [s for s in ("none", "normal", "significant") if s in gains]
        for j in range(n):
            seq = [gains[s][j] for s in order]
            if len(seq) >= 2:
                grows = all(b > a for a, b in zip(seq, seq[1:], strict=False))
                out.append(
                    f"Joint {j + 1}: the improvement "
                    f"{'grows' if grows else 'does not grow'} monotonically with friction "
                    f"({', '.join(f'{x:.3f} %' for x in seq)} for {', '.join(order)})."
                )
    paper_var = PAPER["var"].get("none", {})
    for name, values in paper_var.items():
        m = metrics.get("none", {}).get(name)
        if m is not None and values and values[0] is not None:
            r = m.Var[0] / values[0]
            out.append(
                f"Without friction {controller_label(name)}'s joint-1 variance is "
                f"{_g(m.Var[0])} rad², {_g(r, 3)}× the paper's {values[0]:.5g} rad²: our "
                f"absolute errors are {'smaller' if r < 1 else 'larger'} than the paper's."
            )
    own = _paper_mean_of_scenarios(PAPER)
    stated = PAPER["average_improvement_pct"]["joint"]
    if any(abs(a - b) > 0.01 for a, b in zip(own, stated, strict=True)):
        out.append(
            "The paper's conclusion averages ("
            + ", ".join(f"{x:g} %" for x in stated)
            + ") are not the means of its own per-scenario improvements ("
            + ", ".join(f"{x:.4f} %" for x in own)
            + "); the abstract's "
            + f"{PAPER['average_improvement_pct']['abstract']:g} % is the mean of the former "
            + f"({_mean(stated):.4f} %)."
        )
    ratios = []
    for by in metrics.values():
        if "fcc" in by and "tdc" in by:
            ratios += [
                a / b for a, b in zip(by["fcc"].mean_du, by["tdc"].mean_du, strict=True) if b > 0
            ]
    if ratios:
        out.append(
            f"FCC's chattering measure mean|Δu| is {min(ratios):.2f}× to {max(ratios):.2f}× "
            "TDC's over the scenarios and joints."
        )
    others = [
        n
        for n in controller_order(n for by in metrics.values() for n in by)
        if n not in ("tdc", "fcc")
    ]
    for name in others:
        ran = [s for s in scenarios if name in metrics[s] and "tdc" in metrics[s]]
        better = [s for s in ran if _mean(metrics[s][name].RMS) < _mean(metrics[s]["tdc"].RMS)]
        beats_fcc = [
            s
            for s in ran
            if "fcc" in metrics[s] and _mean(metrics[s][name].RMS) < _mean(metrics[s]["fcc"].RMS)
        ]
        if ran:
            out.append(
                f"{controller_label(name)} has a lower mean RMS than TDC in {len(better)}/"
                f"{len(ran)} scenarios and than FCC in {len(beats_fcc)}/{len(ran)}."
            )
    missing = [
        f"{controller_label(n)} in `{s}`"
        for s in scenarios
        for n in PAPER_TRIO
        if n not in metrics[s]
    ]
    if missing:
        out.append(f"Not run (or diverged and left out): {', '.join(missing)}.")
    clipped = [
        f"{controller_label(n)} in `{s}` ({int(np.sum(r.saturation_count))} samples)"
        for s, by in reproduction.results.items()
        for n, r in by.items()
        if r.saturation_count is not None and np.sum(r.saturation_count) > 0
    ]
    out.append(
        "Runs clipped at the effort limit: " + ", ".join(clipped) + "."
        if clipped
        else "No run was clipped at the effort limit."
    )
    return out


# ----------------------------------------------------------------------------- sections


def _setup_section(reproduction: Any) -> list[str]:
    from fcc_pin.fuzzy import uniform_partition
    from fcc_pin.reproduce import SCENARIOS
    from fcc_pin.robot import load_robot_from_config
    from fcc_pin.trajectory import make_trajectory

    base = reproduction.base
    fcc_cfg = next(
        (by["fcc"].config.controller for by in reproduction.results.values() if "fcc" in by),
        CONTROLLERS["fcc"].config(),
    )
    tdc_cfg = next(
        (by["tdc"].config.controller for by in reproduction.results.values() if "tdc" in by),
        CONTROLLERS["tdc"].config(),
    )
    try:
        robot = load_robot_from_config(base.robot)
        limits = ", ".join(_g(x) for x in robot.effort_limit) + " N·m"
        n = robot.n_joints
        robot_name = robot.name
    except Exception as exc:  # noqa: BLE001 - the report must still be written
        limits, n, robot_name = f"n/a ({exc})", 2, base.robot.name
    ref_period = make_trajectory(base.trajectory, n).period
    sim = base.sim
    try:
        part = uniform_partition(
            n, fcc_cfg.n_sets, np.broadcast_to(fcc_cfg.s_max, (n,)), fcc_cfg.width
        )
        centres = ", ".join(_g(c, 3) for c in part.centres[0])
        widths = _g(part.widths[0, 0], 3)
    except Exception:  # noqa: BLE001
        centres, widths = "n/a", "n/a"
    kd = np.asarray(tdc_cfg.k1, dtype=float) + np.asarray(tdc_cfg.k2, dtype=float)
    kp = np.asarray(tdc_cfg.k1, dtype=float) * np.asarray(tdc_cfg.k2, dtype=float)
    first_run = next(iter(next(iter(reproduction.results.values())).values()), None)
    tr = first_run.config.trajectory if first_run is not None else base.trajectory  # resolved
    init = base.initial
    init_text = {
        "reference": "on the reference: θ(0) = θ_d(0), θ̇(0) = θ̇_d(0)",
        "rest": "at rest: θ(0) = θ_d(0), θ̇(0) = 0",
    }.get(init.mode, init.mode)
    if init.q is not None or init.dq is not None:
        init_text += f" (explicit q = {init.q}, q̇ = {init.dq})"
    rows = [
        (
            "arm",
            "Table 1, eqs. 38–41",
            f"`{robot_name}` (URDF, dynamics from Pinocchio)",
            "the model check below compares the two",
        ),
        (
            "reference",
            "θ_d = 2·sin(0.5πt) rad, both joints",
            f"{tr.offset} + {tr.amplitude}·sin(2π·{tr.frequency}·t + {tr.phase}) rad "
            f"(period {_g(ref_period)} s)",
            "",
        ),
        (
            "friction scenarios (Fv = Fc)",
            "0, 50, 100",
            ", ".join(f"`{k}` {_g(v)}" for k, v in SCENARIOS.items()),
            "N·m·s/rad and N·m",
        ),
        (
            "duration, samples",
            "20 s, 20 000 samples",
            f"{_g(sim.duration)} s, {base.n_steps} samples",
            "",
        ),
        (
            "control period L",
            "not stated",
            f"{_g(sim.period * 1e3)} ms, zero-order hold",
            "20 000 samples over 20 s",
        ),
        (
            "integration sub-steps",
            "not stated",
            f"{sim.substeps} per period (h = {_g(sim.period / sim.substeps * 1e3)} ms)",
            "",
        ),
        ("integrator", "not stated", f"`{base.plant.integrator}`", "study below"),
        (
            "TDE acceleration θ̈(t − L)",
            "not stated",
            f"`{base.sensing.acceleration}`",
            "study below",
        ),
        ("history at t = 0", "not stated", "u(−L) = 0, θ̈(−L) = 0", ""),
        ("initial state", "not stated", init_text, "study below"),
        (
            "M̄, k1, k2",
            "0.15, 10, 70",
            f"{fcc_cfg.mbar}, {fcc_cfg.k1}, {fcc_cfg.k2}",
            "the paper's values",
        ),
        (
            "TDC gains",
            "not stated",
            f"K_D = k1 + k2 = {_g(float(np.mean(kd)))}, K_P = k1·k2 = {_g(float(np.mean(kp)))}",
            "the same linear error dynamics as FCC",
        ),
        (
            "fuzzy sets",
            "five rules, shapes not stated",
            f"{fcc_cfg.n_sets} Gaussian sets, centres {centres} rad/s, width {widths} rad/s",
            f"s_max = {fcc_cfg.s_max} rad/s, width = {fcc_cfg.width} × spacing",
        ),
        ("adaptation rate η", "not stated", f"{fcc_cfg.eta} 1/s²", "study below"),
        ("θ(0)", "not stated", f"{fcc_cfg.theta0}", "θ(0) = 0 with η = 0 is exactly TDC"),
        ("effort limits", "not stated", limits, "commands beyond are clipped and counted"),
        (
            "metrics window",
            "last three cycles",
            f"last {_g(base.metrics.window_periods)} reference periods "
            f"({_g(base.metrics.window_periods * ref_period)} s)",
            "MAV, RMS, Var of e = θ_d − θ",
        ),
        ("runaway guard", "—", f"|θ̇| > {_g(sim.max_velocity)} rad/s stops a run", ""),
        *_extra_setup_rows(base, fcc_cfg),
    ]
    lines = [
        "## 1. Setup and the choices the paper leaves open",
        "",
        "Every value below is read from the configurations the runs used.",
        "",
        _table(("what", "paper", "ours", "note"), rows),
        "",
        "### Controllers and their parameters",
        "",
    ]
    names = controller_order(n for by in reproduction.results.values() for n in by)
    crow = []
    for name in names:
        result = next(by[name] for by in reproduction.results.values() if name in by)
        params = {k: v for k, v in config_to_dict(result.config.controller).items() if k != "name"}
        from fcc_pin.reproduce import VARIANTS

        if name in VARIANTS:
            base_name, changes = VARIANTS[name]
            summary = f"{base_name.upper()} tuned like the baselines ({', '.join(changes)})"
        else:
            summary = CONTROLLERS[name].summary if name in CONTROLLERS else ""
        crow.append(
            (controller_label(name), summary, ", ".join(f"{k} = {v}" for k, v in params.items()))
        )
    lines += [_table(("controller", "what", "parameters"), crow), ""]
    return lines


def _extra_setup_rows(base: Any, fcc_cfg: Any) -> list[tuple[str, str, str, str]]:
    """Rows for the model extensions beyond the paper (read defensively from the config)."""
    rows = []
    friction = base.plant.friction
    model = getattr(friction, "model", "static")
    extra = []
    if getattr(friction, "fs", None) is not None:
        extra.append(f"Stribeck fs = {friction.fs}, vs = {friction.vs}")
    if np.any(np.asarray(getattr(friction, "cogging_amplitude", 0.0), dtype=float) != 0):
        extra.append(f"cogging {friction.cogging_amplitude} N·m")
    text = "eq. 41, sgn(0) = 0" if model == "static" and not extra else f"`{model}`"
    rows.append(
        (
            "friction model",
            "eq. 41",
            text + (f" ({'; '.join(extra)})" if extra else ""),
            "only Fv and Fc vary between scenarios",
        )
    )
    sensing = base.sensing
    if getattr(sensing, "is_ideal", True):
        measured = "exact sampled θ, θ̇ (no noise, quantisation or delay)"
    else:
        parts = [f"velocity `{getattr(sensing, 'velocity', '?')}`"]
        noise = getattr(sensing, "noise", None)
        if noise is not None:
            parts.append(f"noise σ_θ = {noise.position}, σ_θ̇ = {noise.velocity}")
        parts += [
            f"quantisation {getattr(sensing, 'quantization', 0)} counts/rev",
            f"delay {getattr(sensing, 'delay', 0)} samples",
            f"acceleration filter {getattr(sensing, 'acceleration_filter', 0)} Hz",
        ]
        measured = ", ".join(parts)
    rows.append(("measurements", "not stated", measured, ""))
    disturbance = getattr(base.plant, "disturbance", None)
    kind = getattr(disturbance, "kind", "none")
    tau = np.asarray(getattr(base.plant, "external_torque", 0.0), dtype=float)
    rows.append(
        (
            "external disturbance τ_d",
            "eq. 1, not used in Section 4",
            "none"
            if kind == "none" and not np.any(tau)
            else f"`{kind}`, constant {base.plant.external_torque} N·m",
            "",
        )
    )
    leakage = getattr(fcc_cfg, "leakage", 0.0)
    theta_max = getattr(fcc_cfg, "theta_max", None)
    rows.append(
        (
            "adaptation safeguards",
            "none (eq. 26)",
            "none (eq. 26 as printed)"
            if not leakage and theta_max is None
            else f"leakage {leakage}, |θ| ≤ {theta_max}",
            "",
        )
    )
    return rows


def _model_check_section(report: Any) -> list[str]:
    lines = ["## 2. The paper's model checked against Pinocchio (errata)", ""]
    if report is None:
        return [*lines, "Not run.", ""]
    p = report.params
    lines += [
        f"`fcc_pin.model_check.check_model()` compared eqs. 38–40 with Pinocchio over "
        f"{report.n_states} random states (seed {report.seed}, tolerance {report.tol:g}). "
        f"Arm: l1 = {p.l1:g}, l2 = {p.l2:g}, lc1 = {p.lc1:g}, lce = {p.lce:g}, I1 = {p.I1:g}, "
        f"Ie = {p.Ie:g}, m1 = {p.m1:g}, me = {p.me:g}, δe = {p.delta_e:g}.",
        "",
        _table(
            ("quantity", "max |Δ|", "verdict"), [(q, f"{d:.3e}", v) for q, d, v in report.rows()]
        ),
        "",
    ]
    errata = [q for q, _d, v in report.rows() if "erratum" in v]
    unexpected = [q for q, _d, v in report.rows() if "unexpected" in v]
    lines.append(
        f"{len(errata)} quantities differ as the errata predict; "
        f"{'none' if not unexpected else len(unexpected)} differ unexpectedly"
        f"{': ' + '; '.join(unexpected) if unexpected else ''}. The printed G is off by "
        f"A·cos θ1 with A = m1(l1² − lc1²)·g/l1 = {report.gravity_error_amplitude:.4f} N·m "
        f"(least-squares coefficient over the samples: {report.gravity_error_coefficient:+.4f} "
        "N·m): eq. 40's e1 should read m1·l1·lc1 − I1 − m1·lc1². Eq. 39's C gives the right "
        "C·θ̇ but is not the Christoffel matrix (Ṁ − 2C is not skew-symmetric for it)."
    )
    lines += [
        "",
        "Further errata the code follows (DESIGN.md §3): eq. 11 drops a θ̈ (TDE uses "
        "u(t − L) − M̄·θ̈(t − L), as in eq. 9); the proof writes k1 where k2 is meant; "
        "l2 never enters the dynamics.",
        "",
    ]
    return lines


def _metrics_rows(reproduction: Any, scenario: str) -> tuple[list[str], list[list[str]]]:
    by = reproduction.metrics[scenario]
    names = controller_order(by)
    n = len(by[names[0]].RMS)
    gains = reproduction.improvements().get(scenario, {})
    header = (
        ["controller"]
        + _joint_cols("MAV (rad)", n)
        + _joint_cols("RMS (rad)", n)
        + _joint_cols("Var (rad²)", n)
        + _joint_cols("ΔVar% vs TDC", n)
        + _joint_cols("max|u| (N·m)", n)
        + _joint_cols("mean|Δu| (N·m)", n)
        + ["clipped"]
    )
    rows = []
    for name in names:
        m = by[name]
        g = gains.get(name, [math.nan] * n) if name != "tdc" else ["—"] * n
        r = reproduction.results.get(scenario, {}).get(name)
        clipped = (
            int(np.sum(r.saturation_count))
            if r is not None and r.saturation_count is not None
            else 0
        )
        rows.append(
            [controller_label(name)]
            + [_g(x) for x in m.MAV]
            + [_g(x) for x in m.RMS]
            + [_g(x) for x in m.Var]
            + [x if isinstance(x, str) else _pct(x) for x in g]
            + [_g(x) for x in m.max_u]
            + [_g(x, 3) for x in m.mean_du]
            + [str(clipped)]
        )
    return header, rows


def _img(path: Path, directory: Path, alt: str) -> str:
    rel = os.path.relpath(path, directory).replace(os.sep, "/")
    return f"![{alt}]({rel})"


def _study_section(studies: Any, figures: Mapping[str, Path], directory: Path) -> list[str]:
    lines = ["## 7. What the paper leaves open, measured", ""]
    if studies is None:
        return [*lines, "Studies not run.", ""]
    lines += [
        f"{studies.n_runs} distinct simulations"
        f"{' (quick variant: short runs)' if studies.quick else ''}, "
        f"{studies.wall_time:.1f} s wall time ({studies.cpu_time:.1f} s of simulation loops). "
        "Each study varies one choice around the base configuration and runs TDC and FCC.",
        "",
    ]
    beats = {
        st.title: st.checks.get(
            "fcc_beats_tdc_everywhere", st.checks.get("fcc_beats_tdc_at_every_stable_eta")
        )
        for st in studies
    }
    known = [v for v in beats.values() if v is not None]
    if known:
        lines += [
            "FCC beats TDC under every setting of every study (every scenario, every stable "
            f"η): {_yes(all(known))}"
            + (
                ""
                if all(known)
                else f" (fails in: {', '.join(t for t, v in beats.items() if v is False)})"
            )
            + ".",
            "",
        ]
    summary = []
    for study in studies:
        for name, flag in study.checks.items():
            summary.append((study.title, name.replace("_", " "), _yes(flag)))
    if summary:
        lines += [
            "### Robustness at a glance",
            "",
            _table(("study", "check", "holds"), summary),
            "",
        ]
    for i, study in enumerate(studies, start=1):
        lines += [f"### 7.{i} {study.title}", "", study.question, ""]
        rows = [[_study_cell(r.get(c)) for c in study.columns] for r in study.rows]
        lines += [_table(study.columns, rows), ""]
        fig = figures.get(study.figure_name)
        if fig is not None:
            lines += [_img(fig, directory, f"Study: {study.title}"), ""]
        lines += [f"- {f}" for f in study.findings] + [""]
    return lines


def _study_cell(x: Any) -> str:
    if isinstance(x, float):
        return _g(x)
    return "n/a" if x is None else str(x)


# ----------------------------------------------------------------------------- document


def render_markdown(
    reproduction: Any,
    studies: Any = None,
    model_check_report: Any = None,
    directory: str | os.PathLike[str] = ".",
    figures: Sequence[str | os.PathLike[str]] = (),
    timings: Mapping[str, float] | None = None,
) -> str:
    """The report as Markdown text (figure links relative to ``directory``).

    Args:
        reproduction: A :class:`~fcc_pin.reproduce.Reproduction`.
        studies: Optional :class:`~fcc_pin.studies.Studies`.
        model_check_report: Optional :class:`~fcc_pin.model_check.ModelCheckReport`.
        directory: Where the report will be written (for relative figure paths).
        figures: PNG paths written by :mod:`fcc_pin.plots` / ``Studies.write_figures``.
        timings: Optional extra wall times to state, label → seconds.
    """
    from fcc_pin.reproduce import SCENARIOS

    directory = Path(directory)
    by_name = {Path(f).name: Path(f) for f in figures}
    metrics = reproduction.metrics
    n_runs = sum(len(by) for by in reproduction.results.values())
    loop = sum(r.wall_time for by in reproduction.results.values() for r in by.values())
    lines = [
        "# Reproduction of Sun, Liang & Wan (2023), *Actuators* 12, 184 — Section 4",
        "",
        f"Generated by fcc-pin {__version__}: {n_runs} runs of the paper's scenarios "
        f"({', '.join(f'`{s}`' for s in metrics)}) with "
        f"{_labels(controller_order(n for by in metrics.values() for n in by))}; "
        f"simulation loops took {loop:.1f} s in total."
        + (" " + "; ".join(f"{k}: {v:.1f} s" for k, v in timings.items()) + "." if timings else ""),
        "",
        "## Summary",
        "",
    ]
    claims = claims_table(reproduction)
    tested = [c for c in claims if c["holds"] is not None]
    lines += [
        f"- {sum(1 for c in tested if c['holds'])}/{len(tested)} testable claims of the paper "
        "hold in our measurements (section 5).",
    ]
    disc = discussion(reproduction)
    lines += [f"- {d}" for d in disc[:2]] + [""]
    lines += _setup_section(reproduction)
    lines += _model_check_section(model_check_report)

    lines += ["## 3. Results per scenario", ""]
    window = next(iter(next(iter(metrics.values())).values())).window if metrics else (0, 0)
    lines += [
        f"Metrics over the metrics window ({window[0]:.1f}–{window[1]:.1f} s); ΔVar% is Remark "
        "4's (Var_TDC − Var)/Var_TDC; mean|Δu| is the mean of |u_k − u_{k−1}| (chattering); "
        "clipped counts samples clipped at the effort limit.",
        "",
    ]
    for scenario in metrics:
        level = SCENARIOS.get(scenario)
        title = scenario_title(scenario)
        if level is not None and "Fv" not in title:
            title += f" (Fv = Fc = {level:g})"
        lines += [f"### `{scenario}`: {title}", ""]
        header, rows = _metrics_rows(reproduction, scenario)
        lines += [_table(header, rows), ""]
        for kind in ("tracking", "error", "control", "metrics", "boxplot"):
            fig = by_name.get(f"{scenario}_{kind}.png")
            if fig is not None:
                lines += [_img(fig, directory, caption_for(fig)), ""]
    for name in ("improvement_vs_paper.png", "rms_vs_friction.png"):
        if name in by_name:
            lines += [_img(by_name[name], directory, caption_for(by_name[name])), ""]

    lines += [
        "## 4. Every number the paper publishes, next to ours",
        "",
        "Keys follow `fcc_pin.reproduce.PAPER`; ratio = ours / paper.",
        "",
    ]
    comp = paper_comparison(reproduction)
    lines += [
        _table(
            ("key", "quantity", "paper", "ours", "ours / paper", "note"),
            [
                (
                    f"`{r['key']}`",
                    r["quantity"],
                    f"{r['paper']:.6g}",
                    _g(r["ours"], 6),
                    _g(r["ratio"], 4),
                    r["note"],
                )
                for r in comp
            ],
        ),
        "",
    ]

    lines += ["## 5. Orderings and the paper's claims", "", "### Ordering per scenario", ""]
    lines += [
        _table(
            ("scenario", "by mean RMS over joints (best first)", "by mean Var (best first)"),
            [
                (
                    f"`{s}`",
                    " < ".join(controller_label(n) for n in orderings(metrics[s], "RMS")),
                    " < ".join(controller_label(n) for n in orderings(metrics[s], "Var")),
                )
                for s in metrics
            ],
        ),
        "",
        "### The paper's claims",
        "",
        _table(
            ("claim", "section", "measured", "holds"),
            [(c["claim"], c["where"], c["measured"], _yes(c["holds"])) for c in claims],
        ),
        "",
    ]

    lines += ["## 6. Discussion (computed from the measured numbers)", ""]
    lines += [f"- {d}" for d in disc] + [""]

    lines += _study_section(studies, by_name, directory)

    lines += [
        "## Appendix: base configuration",
        "",
        "```json",
        json.dumps(config_to_dict(reproduction.base), indent=2, ensure_ascii=False),
        "```",
        "",
    ]
    return "\n".join(lines)


def write_report(
    reproduction: Any,
    studies: Any = None,
    model_check_report: Any = None,
    directory: str | os.PathLike[str] = ".",
    figures: Sequence[str | os.PathLike[str]] | None = None,
    *,
    embed_images: bool = False,
    timings: Mapping[str, float] | None = None,
) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``directory``.

    Args:
        reproduction: A :class:`~fcc_pin.reproduce.Reproduction`.
        studies: Optional :class:`~fcc_pin.studies.Studies` (section 7).
        model_check_report: Optional :class:`~fcc_pin.model_check.ModelCheckReport`
            (section 2); ``None`` leaves the section as "Not run".
        directory: Output directory (created if missing).
        figures: PNGs to embed, e.g. from :func:`fcc_pin.plots.write_all_figures`.
            ``None`` writes all figures (and the studies') into ``directory/figures``.
            Study figures missing from a given list are written there too.
        embed_images: Put the PNGs into the HTML as base64 data (a self-contained
            file) instead of relative links.
        timings: Extra wall times (label → s) to state in the report's header.

    Returns:
        ``(report.md, report.html)`` paths.
    """
    from fcc_pin.plots import write_all_figures

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    if figures is None:
        paths = write_all_figures(reproduction, directory / "figures", studies=studies)
    else:
        paths = [Path(f) for f in figures]
        if studies is not None:
            have = {p.name for p in paths}
            if any(s.figure_name not in have for s in studies):
                paths += [
                    p for p in studies.write_figures(directory / "figures") if p.name not in have
                ]
    text = render_markdown(reproduction, studies, model_check_report, directory, paths, timings)
    md_path = directory / "report.md"
    md_path.write_text(text, encoding="utf-8")
    body = markdown_to_html(text, base=directory if embed_images else None)
    html_path = directory / "report.html"
    html_path.write_text(_html_page(body), encoding="utf-8")
    return md_path, html_path


# ----------------------------------------------------------------------------- markdown → HTML

_CSS = """
body { font-family: system-ui, sans-serif; max-width: 72rem; margin: 2rem auto;
       padding: 0 1rem; line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 0.5rem 0 1rem; font-size: 0.85rem; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.5rem; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
.table { overflow-x: auto; }
code { background: #f4f4f4; padding: 0 0.2rem; border-radius: 3px; }
pre { background: #f4f4f4; padding: 0.75rem; overflow-x: auto; font-size: 0.8rem; }
pre code { background: none; padding: 0; }
figure { margin: 1rem 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.85rem; color: #555; }
"""


def _html_page(body: str) -> str:
    title = re.search(r"<h1[^>]*>(.*?)</h1>", body)
    plain = html.escape(html.unescape(re.sub(r"<[^>]+>", "", title.group(1)))) if title else ""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{plain}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n{body}\n</body>\n</html>\n"
    )


_INLINE_CODE = re.compile(r"`([^`]+)`")
_BOLD = re.compile(r"\*\*(.+?)\*\*")
_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")
_ITALIC = re.compile(r"(?<![\w*])\*([^*\s](?:[^*]*[^*\s])?)\*(?![\w*])")
_IMAGE = re.compile(r"^!\[([^\]]*)\]\(([^)\s]+)\)$")
_SPLIT_CELLS = re.compile(r"(?<!\\)\|")


def _inline(text: str) -> str:
    """Escape ``text`` and render inline code, bold and links."""
    codes: list[str] = []

    def stash(match: re.Match[str]) -> str:
        codes.append(f"<code>{html.escape(match.group(1), quote=False)}</code>")
        return f"\x00{len(codes) - 1}\x00"

    text = _INLINE_CODE.sub(stash, text)
    text = html.escape(text, quote=False)
    text = _BOLD.sub(r"<strong>\1</strong>", text)
    text = _ITALIC.sub(r"<em>\1</em>", text)
    text = _LINK.sub(lambda m: f'<a href="{html.escape(m.group(2))}">{m.group(1)}</a>', text)
    return re.sub("\x00(\\d+)\x00", lambda m: codes[int(m.group(1))], text)


def _slug(text: str) -> str:
    plain = html.unescape(re.sub(r"<[^>]+>", "", text))
    slug = re.sub(r"[^\w\s-]", "", plain).strip().lower()
    return re.sub(r"[\s]+", "-", slug)


def _cells(line: str) -> list[str]:
    inner = line.strip()
    inner = inner[1:] if inner.startswith("|") else inner
    inner = inner[:-1] if inner.endswith("|") and not inner.endswith("\\|") else inner
    return [c.strip().replace("\\|", "|") for c in _SPLIT_CELLS.split(inner)]


def _image_src(src: str, base: Path | None) -> str:
    if base is None or re.match(r"^[a-z]+:", src):
        return src
    path = base / src
    try:
        data = base64.b64encode(path.read_bytes()).decode("ascii")
    except OSError:
        return src
    return f"data:image/png;base64,{data}"


def markdown_to_html(text: str, base: Path | None = None) -> str:
    r"""Render the Markdown subset used by the report to HTML.

    Supported: ATX headings (``#`` … ``######``), paragraphs, ``- `` bullet lists,
    pipe tables (header row + ``|---|`` separator, ``\|`` escapes a pipe in a cell),
    images on their own line (``![alt](src)`` → ``<figure>``), fenced code blocks and
    inline ``code``, ``**bold**``, ``*italic*`` and ``[links](url)``.

    Args:
        text: The Markdown.
        base: When given, images are read relative to it and embedded as base64.

    Returns:
        The HTML fragment (no ``<html>``/``<body>``).
    """
    lines = text.split("\n")
    out: list[str] = []
    i = 0
    paragraph: list[str] = []

    def flush() -> None:
        if paragraph:
            out.append(f"<p>{_inline(' '.join(paragraph))}</p>")
            paragraph.clear()

    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if stripped.startswith("```"):
            flush()
            lang = stripped[3:].strip()
            block = []
            i += 1
            while i < len(lines) and not lines[i].strip().startswith("```"):
                block.append(lines[i])
                i += 1
            cls = f' class="language-{html.escape(lang)}"' if lang else ""
            out.append(
                f"<pre><code{cls}>{html.escape(chr(10).join(block), quote=False)}</code></pre>"
            )
            i += 1
            continue
        heading = re.match(r"^(#{1,6})\s+(.*)$", stripped)
        if heading:
            flush()
            level = len(heading.group(1))
            content = _inline(heading.group(2))
            out.append(f'<h{level} id="{_slug(content)}">{content}</h{level}>')
            i += 1
            continue
        image = _IMAGE.match(stripped)
        if image:
            flush()
            alt, src = image.group(1), image.group(2)
            out.append(
                f'<figure><img src="{html.escape(_image_src(src, base))}" '
                f'alt="{html.escape(alt)}"><figcaption>{_inline(alt)}</figcaption></figure>'
            )
            i += 1
            continue
        if (
            stripped.startswith("|")
            and i + 1 < len(lines)
            and re.match(r"^\|?\s*:?-{3,}", lines[i + 1].strip())
        ):
            flush()
            header = _cells(stripped)
            i += 2
            body = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                body.append(_cells(lines[i]))
                i += 1
            rows = ["<tr>" + "".join(f"<th>{_inline(c)}</th>" for c in header) + "</tr>"]
            rows += ["<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in body]
            out.append('<div class="table"><table>\n' + "\n".join(rows) + "\n</table></div>")
            continue
        if stripped.startswith("- "):
            flush()
            items = []
            while i < len(lines) and lines[i].strip().startswith("- "):
                item = [lines[i].strip()[2:]]
                i += 1
                while (
                    i < len(lines)
                    and lines[i].startswith("  ")
                    and lines[i].strip()
                    and not lines[i].strip().startswith("- ")
                ):
                    item.append(lines[i].strip())
                    i += 1
                items.append(f"<li>{_inline(' '.join(item))}</li>")
            out.append("<ul>\n" + "\n".join(items) + "\n</ul>")
            continue
        if not stripped:
            flush()
        else:
            paragraph.append(stripped)
        i += 1
    flush()
    return "\n".join(out)
