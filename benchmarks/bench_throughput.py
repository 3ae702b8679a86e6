"""Throughput of a sweep: run by run or batched, in one process, on every core, on Dask.

A 200-point sweep of FCC on the paper's arm — η ∈ 20 log-spaced values from 10 to
2·10⁴ × Fc = Fv ∈ 10 values from 0 to 100 (N·m, N·m·s/rad) — with the paper's 20-s
reference (20 000 control steps at L = 1 ms, 10 sub-steps each), timed five ways:

(a) run by run in one process (``fcc_pin.simulate``, the robot loaded once);
(b) run by run on every core (``Session().jobs``: one run per job, no batching);
(c) batched in one process (``Session(workers=1).run``: lockstep batches);
(d) batched on every core (``Session().run``: one batch per worker at a time);
(e) batched on a 2-worker Dask ``LocalCluster`` (``Session(client=…).run``).

Every mode must give the same table: (c)–(e) bit for bit among themselves, and
(a)/(b) to round-off (Pinocchio's batched calls differ from its single ones in the
last bits; see ``fcc_pin.loop.batch``). The script checks this and prints simulated
control steps per second, runs of 20 s per minute and the ratios the issue sets as
targets: (d)/(a) ≥ 4, (d)/(b) ≥ 2, (e) within 15 % of (d). Time it on a quiet machine.

Usage: ``python benchmarks/bench_throughput.py [--points 200] [--duration 20]
[--integrator sticking] [--modes abcde]``.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np

from fcc_pin import load_config, load_robot_from_config, simulate
from fcc_pin.config import RunConfig, config_from_dict, config_to_dict
from fcc_pin.errors import FccPinError
from fcc_pin.runs import Job, Session, outcome_from


def sweep_configs(points: int, duration: float, integrator: str) -> list[RunConfig]:
    """η × friction grid of about ``points`` FCC runs (20 × 10 for 200)."""
    n_eta = max(1, int(round(np.sqrt(2.0 * points))))
    n_fc = max(1, points // n_eta)
    configs = []
    base = load_config().with_(sim__duration=duration, plant__integrator=integrator)
    for eta in np.geomspace(10.0, 2e4, n_eta).tolist():
        for fc in np.linspace(0.0, 100.0, n_fc).tolist():
            configs.append(base.with_(controller__eta=eta, plant__friction__fc=fc,
                                      plant__friction__fv=fc))  # fmt: skip
    return configs


_ROBOT = None


def _single(data: dict) -> object:
    """One run, alone, in a worker process (mode b)."""
    global _ROBOT
    config = config_from_dict(data)
    if _ROBOT is None:
        _ROBOT = load_robot_from_config(config.robot)
    try:
        return outcome_from(simulate(config, robot=_ROBOT), data)
    except FccPinError as exc:
        return outcome_from(exc, data)


def run_mode(mode: str, configs: list[RunConfig]) -> tuple[float, list]:
    """Wall time (s) and outcomes of one mode."""
    datas = [config_to_dict(c) for c in configs]
    if mode == "a":
        robot = load_robot_from_config(configs[0].robot)
        start = time.perf_counter()
        outcomes = []
        for config, data in zip(configs, datas, strict=True):
            try:
                outcomes.append(outcome_from(simulate(config, robot=robot), data))
            except FccPinError as exc:
                outcomes.append(outcome_from(exc, data))
        return time.perf_counter() - start, outcomes
    if mode == "b":
        start = time.perf_counter()
        with Session() as session:  # one job per run: no batching
            outcomes = session.jobs([Job(_single, (data,)) for data in datas])
        return time.perf_counter() - start, outcomes
    if mode == "c":
        start = time.perf_counter()
        outcomes = Session(workers=1).run(datas)
        return time.perf_counter() - start, outcomes
    if mode == "d":
        start = time.perf_counter()
        with Session() as session:
            outcomes = session.run(datas)
        return time.perf_counter() - start, outcomes
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=os.cpu_count(), threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:  # fmt: skip
        client.run(lambda: None)  # workers are up before the clock starts
        start = time.perf_counter()
        outcomes = Session(client=client).run(datas)
        return time.perf_counter() - start, outcomes


def _table(outcomes: list) -> np.ndarray:
    rows = []
    for o in outcomes:
        rows.append(o.metrics.Var + o.metrics.RMS if o.metrics is not None else [np.nan] * 4)
    return np.array(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200)
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--integrator", default="sticking")
    parser.add_argument("--modes", default="abcde")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    configs = sweep_configs(args.points, args.duration, args.integrator)
    steps = sum(c.n_steps for c in configs)
    print(f"{len(configs)} runs of {args.duration:g} s ({steps} control steps), "
          f"{args.integrator}, {os.cpu_count()} cores")  # fmt: skip
    labels = {"a": "run by run, one process", "b": "run by run, every core",
              "c": "batched, one process", "d": "batched, every core",
              "e": "batched, Dask LocalCluster"}  # fmt: skip
    walls, tables = {}, {}
    for mode in args.modes:
        wall, outcomes = run_mode(mode, configs)
        walls[mode], tables[mode] = wall, _table(outcomes)
        print(f"({mode}) {labels[mode]:<28} {wall:8.1f} s {steps / wall:12.0f} steps/s "
              f"{len(configs) / wall * 60 * args.duration / 20.0:8.1f} runs of 20 s/min",
              flush=True)  # fmt: skip
    batched = [m for m in "cde" if m in tables]
    for m in batched[1:]:
        same = np.array_equal(tables[m], tables[batched[0]], equal_nan=True)
        print(f"table ({m}) == ({batched[0]}) bit for bit: {same}")
    for m in "ab":
        if m in tables and batched:
            ref = tables[batched[0]]
            rel = np.nanmax(np.abs(tables[m] - ref) / np.abs(ref))
            print(f"table ({m}) vs ({batched[0]}): max relative difference {rel:.1e}")
    for num, den, target in (("d", "a", "≥ 4"), ("d", "b", "≥ 2"), ("e", "d", "≥ 0.87")):
        if num in walls and den in walls:
            print(f"speed ({num})/({den}) = {walls[den] / walls[num]:.2f} (target {target})")


if __name__ == "__main__":
    main()
