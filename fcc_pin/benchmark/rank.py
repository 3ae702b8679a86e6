"""Ranking benchmark scores: per row, per controller, against TDC, over seeds.

A *cell* is one (controller, arm, task, friction, sensing) with its seeds. Its value is
the mean normalised error over the seeds (± their sample standard deviation, 0 for one
seed); a cell with any failed seed (diverged or error) has no value and ranks last.
Within each *row* (arm, task, friction, sensing) the cells are ranked by value, 1 the
best, ties sharing the mean of their ranks, failures sharing the last places. Per
controller: the mean rank over rows, the win rate against TDC (share of rows in which
its value is below TDC's; a failure never wins, TDC failing is a win for every
controller that finishes), the mean normalised error and chattering over its finished
cells, and the count of failed runs.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fcc_pin.benchmark.score import Score

__all__ = ["Cell", "Standing", "cells", "rank_cells", "standings", "standings_by_sensing"]

Row = tuple[str, str, str, str]


@dataclass(frozen=True)
class Cell:
    """One controller on one row, over its seeds.

    Attributes:
        controller, arm, task, friction, sensing: The labels.
        nerr: Mean normalised error over the seeds (``nan`` if any seed failed).
        spread: Sample standard deviation of ``nerr`` over seeds (0 for one seed).
        chatter: Mean chattering (N·m per sample) over the finished seeds.
        chatter_rel: Mean chattering / effort limit (1/sample).
        peak: Largest peak effort fraction over the seeds.
        clipped: Clipped samples summed over seeds.
        failures: Failed seeds.
        seeds: Seeds.
        rank: Rank in its row (1 best; set by :func:`rank_cells`).
    """

    controller: str
    arm: str
    task: str
    friction: str
    sensing: str
    nerr: float
    spread: float
    chatter: float
    chatter_rel: float
    peak: float
    clipped: int
    failures: int
    seeds: int
    rank: float = math.nan

    @property
    def row(self) -> Row:
        """(arm, task, friction, sensing)."""
        return (self.arm, self.task, self.friction, self.sensing)


def cells(scores: Sequence[Score]) -> list[Cell]:
    """Group scores by (controller, row) into cells, in first-seen order."""
    groups: dict[tuple[str, Row], list[Score]] = defaultdict(list)
    for s in scores:
        groups[(s.controller, (s.arm, s.task, s.friction, s.sensing))].append(s)
    out = []
    for (controller, row), group in groups.items():
        ok = [s for s in group if s.ok]
        failures = len(group) - len(ok)
        values = np.array([s.nerr for s in ok])
        nerr = float(values.mean()) if ok and not failures else math.nan
        spread = float(values.std(ddof=1)) if len(ok) > 1 and not failures else 0.0
        mean = lambda xs: float(np.mean(xs)) if xs else math.nan  # noqa: E731
        out.append(Cell(controller, *row, nerr=nerr, spread=spread,
                        chatter=mean([s.chatter for s in ok]),
                        chatter_rel=mean([s.chatter_rel for s in ok]),
                        peak=max((s.peak for s in ok), default=math.nan),
                        clipped=sum(s.clipped for s in group), failures=failures,
                        seeds=len(group)))  # fmt: skip
    return out


def rank_cells(all_cells: Sequence[Cell]) -> list[Cell]:
    """The cells with their rank in their row (ties: mean rank; failures last)."""
    from dataclasses import replace

    by_row: dict[Row, list[int]] = defaultdict(list)
    for i, c in enumerate(all_cells):
        by_row[c.row].append(i)
    ranks = [math.nan] * len(all_cells)
    for members in by_row.values():
        keyed = sorted(members, key=lambda i: (math.isnan(all_cells[i].nerr),
                                                all_cells[i].nerr if not math.isnan(all_cells[i].nerr) else 0.0))  # fmt: skip # noqa: E501
        pos = 0
        while pos < len(keyed):
            end = pos
            v = all_cells[keyed[pos]].nerr
            while end + 1 < len(keyed) and (
                all_cells[keyed[end + 1]].nerr == v
                or (math.isnan(v) and math.isnan(all_cells[keyed[end + 1]].nerr))
            ):
                end += 1
            shared = (pos + 1 + end + 1) / 2.0
            for i in keyed[pos : end + 1]:
                ranks[i] = shared
            pos = end + 1
    return [replace(c, rank=r) for c, r in zip(all_cells, ranks, strict=True)]


@dataclass(frozen=True)
class Standing:
    """One controller's line of the leaderboard.

    Attributes:
        controller: Its row name.
        mean_rank: Mean rank over its rows.
        win_rate: Share of rows where it beats TDC (``nan`` for TDC or without TDC).
        nerr: Geometric mean of its finished cells' normalised error.
        spread: Mean seed spread relative to the value (coefficient of variation).
        chatter: Mean chattering over finished cells (N·m per sample).
        chatter_rel: Mean chattering / effort limit (1/sample).
        failures: Failed runs.
        rows: Rows it was ranked in.
        firsts: Rows it ranked first in (ties count).
    """

    controller: str
    mean_rank: float
    win_rate: float
    nerr: float
    spread: float
    chatter: float
    chatter_rel: float
    failures: int
    rows: int
    firsts: int


def standings(ranked: Sequence[Cell], reference: str = "tdc") -> list[Standing]:
    """Per controller, sorted by mean rank (best first)."""
    ref = {c.row: c for c in ranked if c.controller == reference}
    by: dict[str, list[Cell]] = defaultdict(list)
    for c in ranked:
        by[c.controller].append(c)
    out = []
    for name, mine in by.items():
        finished = [c for c in mine if not math.isnan(c.nerr)]
        wins = [
            (not math.isnan(c.nerr)) and (math.isnan(ref[c.row].nerr) or c.nerr < ref[c.row].nerr)
            for c in mine if c.row in ref
        ]  # fmt: skip
        positive = [c.nerr for c in finished if c.nerr > 0]
        out.append(Standing(
            controller=name, mean_rank=float(np.mean([c.rank for c in mine])),
            win_rate=float(np.mean(wins)) if wins and name != reference else math.nan,
            nerr=float(np.exp(np.mean(np.log(positive)))) if positive else math.nan,
            spread=float(np.mean([c.spread / c.nerr for c in finished if c.nerr > 0]))
            if positive else math.nan,
            chatter=float(np.mean([c.chatter for c in finished])) if finished else math.nan,
            chatter_rel=float(np.mean([c.chatter_rel for c in finished])) if finished
            else math.nan,
            failures=sum(c.failures for c in mine), rows=len(mine),
            firsts=sum(c.rank <= 1.5 and not math.isnan(c.nerr) for c in mine),
        ))  # fmt: skip
    return sorted(out, key=lambda s: (s.mean_rank, s.controller))


def standings_by_sensing(
    ranked: Sequence[Cell], sensings: Sequence[str], reference: str = "tdc"
) -> dict[str, list[Standing]]:
    """:func:`standings` of each sensing preset's rows alone (a row's ranks are its own)."""
    return {s: standings([c for c in ranked if c.sensing == s], reference) for s in sensings}
