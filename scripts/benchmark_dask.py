"""Run ``fcc-pin benchmark`` on a local Dask ``LocalCluster`` and time it.

Usage: ``python scripts/benchmark_dask.py OUT [--workers 2] [benchmark selection flags]``,
e.g. ``--arms paper-2dof,ur5 --tasks sine,hold --seeds 1 --budget 3 --quick``.
Prints the wall time and runs per minute; writes the benchmark files into OUT.
"""

from __future__ import annotations

import argparse
import time

from distributed import Client, LocalCluster

from fcc_pin.benchmark import select
from fcc_pin.benchmark.command import benchmark


def main() -> None:
    """Parse, start the cluster, run, report."""
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("--workers", type=int, default=2)
    for flag in ("controllers", "arms", "tasks", "friction", "sensing"):
        p.add_argument(f"--{flag}")
    p.add_argument("--seeds", type=int)
    p.add_argument("--budget", type=int)
    p.add_argument("--quick", action="store_true")
    a = p.parse_args()
    sel = select(controllers=a.controllers, arms=a.arms, tasks=a.tasks, friction=a.friction,
                 sensing=a.sensing, seeds=a.seeds, budget=a.budget, quick=a.quick)  # fmt: skip
    started = time.perf_counter()
    with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True) as cluster, \
            Client(cluster) as client:  # fmt: skip
        result, sentences, _ = benchmark(sel, a.out, client=client, cache=None)
    wall = time.perf_counter() - started
    runs = result.timings["tuning_runs"] + result.timings["evaluation_runs"]
    print(f"{int(runs)} runs ({int(result.timings['tuning_runs'])} tuning) in {wall:.0f} s: "
          f"{60 * runs / wall:.0f} runs/min; timings {result.timings}")  # fmt: skip
    print(*sentences, sep="\n")


if __name__ == "__main__":
    main()
