"""Does a benchmark's leaderboard move with the sub-step or the integrator?

Usage: ``python scripts/benchmark_convergence.py [--quick] [--cache DIR] [--workers N]
[selection flags]``. Takes the selection's tuned parameters from the cache (run
``fcc-pin benchmark`` with the same selection and cache first; ``--budget 0`` uses the
defaults), runs its evaluation at the default ``sim.substeps`` (10), at twice that, and
under ``rk4`` with the default sub-steps, and prints per variant: the largest and the
median relative change of a cell's normalised error (cells above a floor of 1e-7, so a
converged hold's round-off does not count), how many cells changed rank, and whether
the order of the overall standings changed, and the cells that moved most. Nothing is
written.
"""

from __future__ import annotations

import argparse
import math
import warnings
from pathlib import Path

import numpy as np

from fcc_pin.benchmark import select
from fcc_pin.benchmark.axes import ARMS
from fcc_pin.benchmark.rank import cells, rank_cells, standings
from fcc_pin.benchmark.score import score_run
from fcc_pin.benchmark.suite import evaluation_configs
from fcc_pin.benchmark.tune import DEFAULT_CACHE, cached_params
from fcc_pin.errors import FccPinWarning
from fcc_pin.model.robot import load_robot
from fcc_pin.runs import Session

FLOOR = 1e-7
"""Normalised errors below this are round-off (a converged hold); not compared."""
WORST = 8
"""Cells with the largest changes, printed per variant."""
VARIANTS = {"substeps x2": {"sim__substeps": 20}, "rk4": {"plant__integrator": "rk4"}}


def ranked(labels, outcomes, robots):  # noqa: ANN001, ANN201
    """Cells (with ranks) of one evaluation."""
    memo: dict = {}
    scores = [score_run(o, lab, robots[lab["arm"]], memo)
              for o, lab in zip(outcomes, labels, strict=True)]  # fmt: skip
    return rank_cells(cells(scores))


def main() -> None:
    """Run the evaluation three ways and compare."""
    p = argparse.ArgumentParser()
    p.add_argument("--cache", default=str(DEFAULT_CACHE))
    p.add_argument("--workers", type=int, default=None)
    for flag in ("controllers", "arms", "tasks", "friction", "sensing"):
        p.add_argument(f"--{flag}")
    p.add_argument("--seeds", type=int)
    p.add_argument("--budget", type=int)
    p.add_argument("--quick", action="store_true")
    a = p.parse_args()
    sel = select(controllers=a.controllers, arms=a.arms, tasks=a.tasks, friction=a.friction,
                 sensing=a.sensing, seeds=a.seeds, budget=a.budget, quick=a.quick)  # fmt: skip
    arms = {x: ARMS[x] for x in sel.arms}
    params = cached_params(arms, sel.sensing, sel.controllers, sel.budget, sel.quick,
                           Path(a.cache))  # fmt: skip
    if params is None:
        raise SystemExit(f"--cache {a.cache}: the selection's tuning is not cached; run "
                         "fcc-pin benchmark with the same selection and cache first")  # fmt: skip
    warnings.simplefilter("ignore", FccPinWarning)
    robots = {x: load_robot(x) for x in sel.arms}
    labels, configs = evaluation_configs(sel, params, robots)
    with Session(a.workers) as session:
        base = ranked(labels, session.run(configs), robots)
        print(f"{len(configs)} runs, {len(base)} cells; default: sticking, 10 sub-steps")
        order = [s.controller for s in standings(base)]
        for name, change in VARIANTS.items():
            other = ranked(labels, session.run([c.with_(**change) for c in configs]), robots)
            pairs = [(abs(o.nerr - b.nerr) / b.nerr, b, o) for b, o in zip(base, other, strict=True)
                     if b.nerr > FLOOR and math.isfinite(o.nerr)]  # fmt: skip
            rel = [r for r, _, _ in pairs]
            moved = sum(b.rank != o.rank for b, o in zip(base, other, strict=True))
            same = [s.controller for s in standings(other)] == order
            print(f"{name}: normalised error moves by at most {max(rel):.2%} "
                  f"(median {np.median(rel):.2e}) over {len(rel)} cells; {moved} of "
                  f"{len(base)} cells change rank; standings order "
                  f"{'unchanged' if same else 'CHANGED'}")  # fmt: skip
            for sensing in sel.sensing:
                part = [r for r, b, _ in pairs if b.sensing == sensing]
                if part:
                    print(f"  {sensing} sensing: at most {max(part):.2%}, median "
                          f"{np.median(part):.2e}, over {len(part)} cells")  # fmt: skip
            for r, b, o in sorted(pairs, key=lambda t: -t[0])[:WORST]:
                print(f"  {b.controller} {'/'.join(b.row)}: {b.nerr:.3g} -> {o.nerr:.3g} "
                      f"({r:+.1%}), rank {b.rank:g} -> {o.rank:g}")  # fmt: skip


if __name__ == "__main__":
    main()
