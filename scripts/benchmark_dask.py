"""Run ``fcc-pin benchmark`` on a local Dask ``LocalCluster`` and time it.

Usage: ``python scripts/benchmark_dask.py OUT [--workers 2] [--cache DIR] [selection flags]``,
e.g. ``--arms paper-2dof,ur5 --tasks sine,hold --seeds 2 --budget 3 --quick``. Writes the
benchmark files into OUT plus ``run.json`` (selection, wall time, runs, runs per minute),
prints the same and the discussion. The tuning and every finished evaluation run are
cached in ``--cache`` (default ``OUT/cache``), so an interrupted run resumes there.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from distributed import Client, LocalCluster

from fcc_pin import progress as bars
from fcc_pin.benchmark import select
from fcc_pin.benchmark.command import benchmark


def main() -> None:
    """Parse, start the cluster, run, report."""
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--cache", default=None)
    for flag in ("controllers", "arms", "tasks", "friction", "sensing"):
        p.add_argument(f"--{flag}")
    p.add_argument("--seeds", type=int)
    p.add_argument("--budget", type=int)
    p.add_argument("--quick", action="store_true")
    a = p.parse_args()
    sel = select(controllers=a.controllers, arms=a.arms, tasks=a.tasks, friction=a.friction,
                 sensing=a.sensing, seeds=a.seeds, budget=a.budget, quick=a.quick)  # fmt: skip
    out = Path(a.out)
    cache = Path(a.cache) if a.cache else out / "cache"
    n_eval = len(sel.rows()) * len(sel.controllers)
    print(f"benchmark on a {a.workers}-worker LocalCluster: {n_eval} evaluation runs, "
          f"{len(sel.controllers)} controllers, budget {sel.budget}; cache {cache}",
          flush=True)  # fmt: skip
    started = time.perf_counter()
    bars.configure(enabled=True)  # the estimate line, and a tqdm bar on a terminal
    bar = bars.bar(0, unit="run", desc="benchmark")
    with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True) as cluster, \
            Client(cluster) as client, bar:  # fmt: skip
        result, sentences, _ = benchmark(sel, out, client=client, cache=cache, progress=bar)
    wall = time.perf_counter() - started
    runs = result.timings["tuning_runs"] + result.timings["evaluation_runs"]
    record = {"selection": sel.to_json(), "workers": a.workers, "wall_s": wall, "runs": runs,
              "runs_per_min": 60 * runs / wall, "timings": result.timings}  # fmt: skip
    (out / "run.json").write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    print(f"{int(runs)} runs ({int(result.timings['tuning_runs'])} tuning) in {wall:.0f} s: "
          f"{60 * runs / wall:.0f} runs/min; timings {result.timings}")  # fmt: skip
    print(*sentences, sep="\n")


if __name__ == "__main__":
    main()
