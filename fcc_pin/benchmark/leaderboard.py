"""The benchmark's files: leaderboards (csv, md, html), cells, results.jsonl, figures.

``leaderboard.csv`` (one line per controller), ``cells.csv`` (controller × row over
seeds), ``results.jsonl`` (every run with its labels, score and resolved config),
``tuning.json``, ``leaderboard.md``, ``leaderboard.html`` and three PNG figures.

``leaderboard.html`` holds a sortable table (click a header; a few lines of inline
JavaScript, no network) and three figures as files next to it: a controller × task heat
map of normalised error (geometric mean over arms, friction laws and sensings),
per-task bars with the seed spread, and chattering against error per controller and
sensing. With more than one sensing preset the standings of each preset's rows alone
follow the overall table: which law is best depends on the sensing it is judged under.
"""

from __future__ import annotations

import csv
import html
import json
import math
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.benchmark.rank import Cell, Standing, standings_by_sensing
from fcc_pin.benchmark.suite import BenchmarkResult

__all__ = ["FIGURES", "task_matrix", "write_leaderboard"]

FIGURES = ("heatmap.png", "task_bars.png", "chatter_vs_error.png")
COLUMNS = ("controller", "mean_rank", "win_rate", "nerr", "spread", "chatter", "chatter_rel",
           "failures", "rows", "firsts")  # fmt: skip
HEADERS = ("controller", "mean rank", "win rate vs TDC", "norm. error (geo-mean)",
           "seed spread (CV)", "chattering (N·m/sample)", "chattering / effort",
           "failed runs", "rows", "firsts")  # fmt: skip


def _num(x: float, digits: int = 3) -> str:
    if isinstance(x, int):
        return str(x)
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def _finite(x: Any) -> Any:
    return None if isinstance(x, float) and not math.isfinite(x) else x


SENSING_HEADERS = ("controller", "mean rank", "win rate vs TDC", "norm. error (geo-mean)",
                   "chattering (N·m/sample)", "firsts")  # fmt: skip


def _sensing_cells(s: Standing) -> list[str]:
    return [s.controller, _num(s.mean_rank), _num(s.win_rate), _num(s.nerr), _num(s.chatter),
            str(s.firsts)]  # fmt: skip


def _sensing_lines(result: BenchmarkResult) -> list[str]:
    split = standings_by_sensing(result.cells, result.selection.sensing)
    if len(split) < 2:
        return []
    lines = []
    for sensing, ranked in split.items():
        rows = ranked[0].rows if ranked else 0
        lines += ["", f"Under {sensing} sensing alone ({rows} rows):", "",
                  "| " + " | ".join(SENSING_HEADERS) + " |", "|" + "---|" * len(SENSING_HEADERS)]
        lines += ["| " + " | ".join(_sensing_cells(s)) + " |" for s in ranked]
    return lines


def task_matrix(
    cells: Sequence[Cell], field: str = "nerr", geometric: bool = True
) -> tuple[list[str], list[str], np.ndarray]:
    """Controllers × tasks: mean of ``field`` over finished cells (``nan``: none).

    Args:
        cells: The ranked cells.
        field: A numeric :class:`~fcc_pin.benchmark.rank.Cell` attribute.
        geometric: Geometric mean over the cells with a positive value (errors spanning
            decades); else the arithmetic mean over finite values (chattering, often 0).
    """
    controllers = list(dict.fromkeys(c.controller for c in cells))
    tasks = list(dict.fromkeys(c.task for c in cells))
    groups: dict[tuple[str, str], list[float]] = defaultdict(list)
    for c in cells:
        v = getattr(c, field)
        if math.isfinite(v) and (v > 0 or not geometric):
            groups[(c.controller, c.task)].append(v)
    m = np.full((len(controllers), len(tasks)), np.nan)
    for i, ctrl in enumerate(controllers):
        for j, task in enumerate(tasks):
            vals = groups.get((ctrl, task))
            if vals:
                m[i, j] = float(np.exp(np.mean(np.log(vals))) if geometric else np.mean(vals))
    return controllers, tasks, m


def _matrix_lines(title: str, cells: Sequence[Cell], field: str, geometric: bool) -> list[str]:
    controllers, tasks, m = task_matrix(cells, field, geometric)
    lines = ["", title, "", "| controller | " + " | ".join(tasks) + " |",
             "|" + "---|" * (len(tasks) + 1)]  # fmt: skip
    return lines + [f"| {c} | " + " | ".join(_num(v) for v in m[i]) + " |"
                    for i, c in enumerate(controllers)]  # fmt: skip


def _figures(result: BenchmarkResult, out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    controllers, tasks, m = task_matrix(result.cells)
    fig = Figure(figsize=(1.4 + 1.1 * len(tasks), 0.8 + 0.45 * len(controllers)))
    ax = fig.add_subplot()
    shown = np.log10(m)
    im = ax.imshow(shown, aspect="auto", cmap="viridis_r")
    ax.set_xticks(range(len(tasks)), tasks)
    ax.set_yticks(range(len(controllers)), controllers)
    for i in range(len(controllers)):
        for j in range(len(tasks)):
            ax.text(j, i, _num(m[i, j], 2), ha="center", va="center", fontsize=7, color="w")
    fig.colorbar(im, ax=ax, label="log10 normalised RMS error")
    ax.set_title("normalised error (geometric mean over arms, friction, sensing)")
    fig.tight_layout()
    fig.savefig(out / FIGURES[0], dpi=110)

    fig = Figure(figsize=(2.0 + 1.6 * len(tasks), 3.6))
    axes = fig.subplots(1, len(tasks), squeeze=False)[0]
    for j, task in enumerate(tasks):
        ax = axes[j]
        vals, errs = [], []
        for ctrl in controllers:
            mine = [c for c in result.cells if c.controller == ctrl and c.task == task
                    and math.isfinite(c.nerr) and c.nerr > 0]  # fmt: skip
            vals.append(float(np.exp(np.mean(np.log([c.nerr for c in mine])))) if mine else np.nan)
            errs.append(float(np.mean([c.spread for c in mine])) if mine else 0.0)
        ax.bar(range(len(controllers)), vals, yerr=errs, capsize=2, color="tab:blue")
        ax.set_yscale("log")
        ax.set_xticks(range(len(controllers)), controllers, rotation=70, fontsize=7)
        ax.set_title(task, fontsize=9)
    axes[0].set_ylabel("normalised error (bars: mean seed spread)")
    fig.tight_layout()
    fig.savefig(out / FIGURES[1], dpi=110)

    from matplotlib.ticker import NullFormatter

    fig = Figure(figsize=(6.0, 4.5))
    ax = fig.add_subplot()
    split = standings_by_sensing(result.cells, result.selection.sensing)
    markers = dict(zip(split, ("o", "s", "^", "D"), strict=False))
    colours = {s.controller: f"C{i}" for i, s in enumerate(result.standings)}
    for controller, colour in colours.items():
        points = [(st.nerr, max(st.chatter_rel, 1e-12), sensing)
                  for sensing, ranked in split.items() for st in ranked
                  if st.controller == controller and math.isfinite(st.nerr)
                  and math.isfinite(st.chatter_rel)]  # fmt: skip
        if len(points) > 1:
            ax.plot([p[0] for p in points], [p[1] for p in points], color=colour, lw=0.8)
        for x, y, sensing in points:
            ax.scatter(x, y, color=colour, marker=markers.get(sensing, "o"))
        if points:
            ax.annotate(controller, points[0][:2], fontsize=8)
    for sensing, marker in markers.items():
        ax.scatter([], [], color="k", marker=marker, label=f"{sensing} sensing")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.legend(fontsize=8)
    ax.set_xlabel("normalised error (geometric mean over the sensing's rows)")
    ax.set_ylabel("chattering / effort limit (per sample)")
    ax.set_title("chattering vs error, per sensing")
    fig.tight_layout()
    fig.savefig(out / FIGURES[2], dpi=110)
    return list(FIGURES)


def _standing_cells(s: Standing) -> list[str]:
    return [s.controller, _num(s.mean_rank), _num(s.win_rate), _num(s.nerr), _num(s.spread),
            _num(s.chatter), _num(s.chatter_rel), str(s.failures), str(s.rows),
            str(s.firsts)]  # fmt: skip


def markdown(result: BenchmarkResult, discussion: Sequence[str] = (), figures: str = "") -> str:
    """The leaderboard as Markdown (``figures``: path prefix of the PNGs, "" for none)."""
    sel = result.selection
    records = [v for v in result.tuning.values() if isinstance(v, dict)]
    cached = sum(bool(v.get("cached")) for v in records)
    read = f"; the tuning of {cached} of {len(records)} (arm, sensing) pairs read from the cache" \
        if cached else ""  # fmt: skip
    axes = "; ".join(f"{name} {', '.join(values)}" for name, values in (
        ("controllers", sel.controllers), ("arms", sel.arms), ("tasks", sel.tasks),
        ("friction", sel.friction), ("sensing", sel.sensing)))  # fmt: skip
    tuning_runs = int(result.timings.get("tuning_runs", 0))
    lines = [
        "# Friction-compensation benchmark", "",
        f"{len(result.outcomes)} evaluation runs ({tuning_runs} tuning runs{read}): {axes}; "
        f"{sel.seeds} seed(s); budget {sel.budget}{' (quick)' if sel.quick else ''}.", "",
        "| " + " | ".join(HEADERS) + " |", "|" + "---|" * len(HEADERS),
    ]  # fmt: skip
    lines += ["| " + " | ".join(_standing_cells(s)) + " |" for s in result.standings]
    lines += _sensing_lines(result)
    lines += _matrix_lines("Normalised error by task (geometric mean over arms, friction "
                           "laws, sensings):", result.cells, "nerr", True)  # fmt: skip
    lines += _matrix_lines("Chattering by task, N·m per sample (mean|Δu| in excess of the "
                           "ideal torque's; arithmetic mean over arms, friction laws, "
                           "sensings):", result.cells, "chatter", False)  # fmt: skip
    if discussion:
        lines += ["", "## Discussion", "", *[f"- {d}" for d in discussion]]
    if figures is not None and figures != "-":
        lines += [""] + [f"![{f}]({figures}{f})" for f in FIGURES]
    return "\n".join(lines) + "\n"


_SORT_JS = """
document.querySelectorAll('table.sortable th').forEach((th, i) =>
 th.addEventListener('click', () => {
  const body = th.closest('table').tBodies[0];
  const rows = Array.from(body.rows);
  const asc = th.dataset.asc !== '1'; th.dataset.asc = asc ? '1' : '0';
  const key = r => { const t = r.cells[i].textContent; const v = parseFloat(t);
                     return isNaN(v) ? (t === '—' ? Infinity : t) : v; };
  rows.sort((a, b) => { const x = key(a), y = key(b);
                        return (x < y ? -1 : x > y ? 1 : 0) * (asc ? 1 : -1); });
  rows.forEach(r => body.appendChild(r));
}));
"""


def html_page(result: BenchmarkResult, discussion: Sequence[str] = ()) -> str:
    """The leaderboard as one HTML page (figures referenced as files next to it)."""
    head = "".join(f"<th>{html.escape(h)}</th>" for h in HEADERS)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in _standing_cells(s))
                   + "</tr>" for s in result.standings)  # fmt: skip
    notes = "".join(f"<li>{html.escape(d)}</li>" for d in discussion)
    split = standings_by_sensing(result.cells, result.selection.sensing)
    sensing = "" if len(split) < 2 else "".join(
        f"<h2>Under {html.escape(name)} sensing alone</h2><table class='sortable'><thead><tr>"
        + "".join(f"<th>{html.escape(h)}</th>" for h in SENSING_HEADERS) + "</tr></thead><tbody>"
        + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in _sensing_cells(s))
                  + "</tr>" for s in ranked) + "</tbody></table>"
        for name, ranked in split.items())  # fmt: skip
    figs = "".join(f'<figure><img src="{f}" alt="{f}"></figure>' for f in FIGURES)
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>fcc-pin benchmark</title>"
        "<style>body{font-family:sans-serif;max-width:70em;margin:auto}table{border-collapse:"
        "collapse}td,th{border:1px solid #ccc;padding:2px 6px}th{cursor:pointer;background:#eee}"
        "img{max-width:100%}</style></head><body><h1>Friction-compensation benchmark</h1>"
        f"<p>{len(result.outcomes)} evaluation runs. Click a column header to sort.</p>"
        f"<table class='sortable' id='leaderboard'><thead><tr>{head}</tr></thead>"
        f"<tbody>{body}</tbody></table>{sensing}<h2>Discussion</h2><ul>{notes}</ul>{figs}"
        f"<script>{_SORT_JS}</script></body></html>\n"
    )


def write_leaderboard(result: BenchmarkResult, out: str | Path,
                      discussion: Sequence[str] = ()) -> list[Path]:  # fmt: skip
    """Write every benchmark file into ``out`` (created); returns their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "leaderboard.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for s in result.standings:
            w.writerow([getattr(s, c) for c in COLUMNS])
    fields = ("controller", "arm", "task", "friction", "sensing", "nerr", "spread", "chatter",
              "chatter_rel", "peak", "clipped", "failures", "seeds", "rank")  # fmt: skip
    with open(out / "cells.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(fields)
        for c in result.cells:
            w.writerow([getattr(c, f) for f in fields])
    with open(out / "results.jsonl", "w", encoding="utf-8") as fh:
        for lab, o, s in zip(result.labels, result.outcomes, result.scores, strict=True):
            line = {"labels": lab, "score": s.to_json(), "status": o.status, "error": o.text,
                    "config": o.config}  # fmt: skip
            fh.write(json.dumps(line, default=_finite) + "\n")
    (out / "tuning.json").write_text(json.dumps(
        {"selection": result.selection.to_json(), "tuning": result.tuning,
         "timings": result.timings}, indent=1, default=str) + "\n", encoding="utf-8")  # fmt: skip
    written = [out / n for n in ("leaderboard.csv", "cells.csv", "results.jsonl", "tuning.json")]
    written += [out / f for f in _figures(result, out)]
    (out / "leaderboard.md").write_text(markdown(result, discussion), encoding="utf-8")
    (out / "leaderboard.html").write_text(html_page(result, discussion), encoding="utf-8")
    return [*written, out / "leaderboard.md", out / "leaderboard.html"]
