"""Fair tuning of the baseline controllers (ntsm, ivf, fls; ctc for reference).

Protocol (the same for every baseline):

* Plant: paper-2dof, 20 s, θ_d = 2 sin(0.5πt) on both joints, the `sticking`
  integrator (exact set-valued Coulomb friction), 10 sub-steps, L = 1 ms, ideal
  acceleration sensing (the exact mean over the last period), start on the reference.
* Scenarios: the paper's three, fv = fc ∈ {0, 50, 100} on both joints.
* Shared TDE gains fixed at the paper's values for every TDE controller:
  M̄ = 0.15 (and k1 = 10, k2 = 70 where the law has them); only each controller's
  third-element parameters are searched, over the grids below.
* Criterion: mean over joints and scenarios of the RMS error over the last three
  reference cycles (t ∈ [8, 20) s, the project's metrics window).
* Constraints: no divergence (SimulationDivergedError or non-finite state) and no
  extra chattering: mean|Δu| ≤ 2 × TDC's, for every joint in every scenario.
* NTSM has five parameters, so its search has two stages: (γ, α, K1) with K2 = 0,
  then (K2, ρ) around the three best feasible stage-1 points.
* CTC is not tuned (it shares k1, k2 with TDC); it is listed, with ε = model_error,
  to show what a perfect rigid-body model buys and what friction costs.

Run: ``PYTHONPATH=. python scripts/tune_baselines.py [--processes 2] [--quick]
[--json out.json] [--set KEY=VALUE ...] [--scheduler tcp://HOST:PORT]``. It prints one
table per controller (best first) and a summary; a full run is 750 simulations, ~4.5
min on 2 processes. The runs go through the run layer
(:class:`fcc_pin.runs.Session`, one held for both rounds) in two rounds (everything that does not
depend on a winner, then NTSM's stage 2 and the TDC reference at k2 + κ*), on local
processes or, with ``--scheduler``, a Dask cluster.

Caveat: the winners sit at the chattering bound with high gains (NTSM K1 = 1e4, FLS
κ = 1500) that are tuned for ideal sensing; with differentiated encoder signals or a
one-sample delay they chatter (as does FCC). ``--set sensing.delay=1`` reruns the
search under such a case.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig, load_config
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.runs import RunOutcome, Session

SCENARIOS = (0.0, 50.0, 100.0)
"""fv = fc (N·m·s/rad and N·m) of the paper's three friction scenarios."""

BASE = [
    "robot.name=paper-2dof",
    "sim.duration=20.0",
    "sim.period=0.001",
    "sim.substeps=10",
    "plant.integrator=sticking",
    "sensing.acceleration=ideal",
    "initial.mode=reference",
    "metrics.window_periods=3",
]
CHATTER_FACTOR = 2.0
"""Allowed mean|Δu| relative to TDC's, per joint and scenario."""

GRIDS: dict[str, dict[str, Sequence[float]]] = {
    "ivf": {"Gamma": (0.5, 1, 2, 3, 5, 7, 8, 9, 10, 12, 15, 20, 30)},
    "fls": {
        "kappa": (30, 100, 300, 1000, 1500, 2000, 3000),
        "s_max": (0.01, 0.03, 0.1, 0.3, 1.0),
    },
    "ntsm": {  # stage 1; stage 2 adds K2 x rho around the best three
        "gamma": (1.1, 1.3, 1.5, 1.7),
        "alpha": (0.001, 0.003, 0.01, 0.03, 0.1, 0.3),
        "K1": (300, 1000, 3000, 10000, 30000),
        "K2": (0.0,),
        "rho": (0.5,),
    },
}
NTSM_STAGE2 = {"K2": (30, 100, 300, 1000, 3000, 10000), "rho": (0.3, 0.5, 0.7, 0.9)}
QUICK = {
    "ivf": {"Gamma": (2, 10, 20)},
    "fls": {"kappa": (300, 1000), "s_max": (0.1, 1.0)},
    "ntsm": {"gamma": (1.1, 1.5), "alpha": (0.001, 0.3), "K1": (3000, 10000),
             "K2": (0.0,), "rho": (0.5,)},
}  # fmt: skip
QUICK_STAGE2 = {"K2": (100, 1000), "rho": (0.5,)}

Job = tuple[str, dict[str, float]]
"""A controller name and its parameter set."""


def job_configs(job: Job) -> list[RunConfig]:
    """The runs of one parameter set: one config per friction scenario."""
    name, params = job
    configs = []
    for f in SCENARIOS:
        overrides = [*BASE, f"controller.name={name}", f"plant.friction.fv={f}",
                     f"plant.friction.fc={f}"]  # fmt: skip
        overrides += [f"controller.{k}={v}" for k, v in params.items()]
        configs.append(load_config(None, overrides))  # M̄ = "auto" is 0.15 on this arm
    return configs


def scenario_row(friction: float, outcome: RunOutcome) -> dict[str, Any]:
    """One scenario's entry: metrics, or why the run has none."""
    if outcome.status == "diverged":
        return {"friction": friction, "diverged": f"t = {outcome.diverged_at:.3f} s"}
    if outcome.metrics is None:
        return {"friction": friction, "diverged": f"error: {outcome.error}"}
    m = outcome.metrics
    finite = all(math.isfinite(x) for x in m.RMS + m.mean_du)
    return {
        "friction": friction, "diverged": "" if finite else "non-finite", "RMS": m.RMS,
        "MAV": m.MAV, "mean_du": m.mean_du, "max_u": m.max_u,
        "saturated": int(np.sum(outcome.saturation)),
    }  # fmt: skip


def evaluate_all(jobs: list[Job], session: Session) -> list[dict[str, Any]]:
    """Run every job in every scenario with one :meth:`Session.run` call; input order.

    Args:
        jobs: The parameter sets.
        session: Where the runs go (local processes or a Dask scheduler).
    """
    configs = [c for job in jobs for c in job_configs(job)]
    outcomes = session.run(configs)
    n = len(SCENARIOS)
    return [
        {"controller": name, "params": params,
         "scenarios": [scenario_row(f, o) for f, o in
                       zip(SCENARIOS, outcomes[k * n : (k + 1) * n], strict=True)]}
        for k, (name, params) in enumerate(jobs)
    ]  # fmt: skip


def judge(entry: dict[str, Any], reference: dict[str, Any]) -> dict[str, Any]:
    """Add the criterion, the chattering ratio and feasibility to an evaluated entry."""
    rows = entry["scenarios"]
    if any(r["diverged"] for r in rows):
        entry.update(score=math.inf, du_ratio=math.inf, feasible=False, why="diverged")
        return entry
    ratios = [
        du / ref_du
        for r, ref in zip(rows, reference["scenarios"], strict=True)
        for du, ref_du in zip(r["mean_du"], ref["mean_du"], strict=True)
    ]
    entry["score"] = float(np.mean([r["RMS"] for r in rows]))
    entry["du_ratio"] = float(max(ratios))
    entry["feasible"] = entry["du_ratio"] <= CHATTER_FACTOR
    entry["why"] = "" if entry["feasible"] else f"chatter {entry['du_ratio']:.1f}x"
    return entry


def grid(space: dict[str, Sequence[float]]) -> list[dict[str, float]]:
    """All combinations of a parameter grid."""
    keys = list(space)
    return [dict(zip(keys, values, strict=True)) for values in itertools.product(*space.values())]


def fmt_params(params: dict[str, float]) -> str:
    """Compact 'k=v' rendering of a parameter set."""
    return " ".join(f"{k}={v:g}" for k, v in params.items()) or "(defaults)"


def print_table(title: str, entries: list[dict[str, Any]], limit: int | None = None) -> None:
    """Print entries best first: criterion, per-scenario mean RMS, chattering ratio."""
    entries = sorted(entries, key=lambda e: (not e["feasible"], e["score"]))
    print(f"\n== {title} ({len(entries)} points; feasible first, then by criterion)")
    head = f"{'parameters':44s} {'meanRMS':>9s} " + " ".join(
        f"{'RMS f=' + format(f, 'g'):>10s}" for f in SCENARIOS
    )
    print(head + f" {'du/TDC':>7s}  status")
    for e in entries[:limit]:
        if math.isinf(e["score"]):
            cells = " ".join(f"{'-':>10s}" for _ in SCENARIOS)
            print(f"{fmt_params(e['params']):44s} {'-':>9s} {cells} {'-':>7s}  {e['why']}")
            continue
        cells = " ".join(f"{np.mean(r['RMS']):10.3e}" for r in e["scenarios"])
        status = "ok" if e["feasible"] else e["why"]
        params = fmt_params(e["params"])
        print(f"{params:44s} {e['score']:9.3e} {cells} {e['du_ratio']:7.2f}  {status}")
    if limit is not None and len(entries) > limit:
        print(f"... {len(entries) - limit} more")


def best(entries: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The feasible entry with the lowest criterion."""
    feasible = [e for e in entries if e["feasible"]]
    return min(feasible, key=lambda e: e["score"]) if feasible else None


def main(argv: Sequence[str] | None = None) -> None:
    """Run the search and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="tiny grids (smoke test)")
    parser.add_argument("--json", help="write every evaluated point to this file")
    parser.add_argument("--top", type=int, default=15, help="rows per table")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="extra config override for every run (e.g. sensing.delay=1)",
    )
    parser.add_argument("--scheduler", help="run on this Dask scheduler (tcp://host:port)")
    args = parser.parse_args(argv)
    BASE.extend(args.set)
    grids, stage2 = (QUICK, QUICK_STAGE2) if args.quick else (GRIDS, NTSM_STAGE2)
    session = Session(args.processes, scheduler=args.scheduler).open()

    started = time.perf_counter()
    # Round 1: everything that does not depend on a winner, in one sweep.
    ctc_jobs: list[Job] = [("ctc", {"model_error": eps}) for eps in (0.0, 0.1, -0.1)]
    groups: dict[str, list[Job]] = {"tdc": [("tdc", {})], "fcc": [("fcc", {})]}
    groups.update({name: [(name, p) for p in grid(grids[name])] for name in ("ivf", "fls", "ntsm")})
    groups["ctc"] = ctc_jobs
    flat = evaluate_all([job for jobs in groups.values() for job in jobs], session)
    raw: dict[str, list[dict[str, Any]]] = {}
    for name, jobs in groups.items():
        raw[name], flat = flat[: len(jobs)], flat[len(jobs) :]
    reference = raw["tdc"][0]
    ref_judged = judge(dict(reference), reference)
    everything: dict[str, list[dict[str, Any]]] = {"tdc": [ref_judged]}
    for name in ("fcc", "ivf", "fls", "ntsm"):
        everything[name] = [judge(e, reference) for e in raw[name]]
    # Round 2: NTSM's (K2, ρ) around the three best feasible stage-1 points, and what the
    # winning FLS gain does as a plain TDC gain (k2 + κ).
    seeds = sorted((e for e in everything["ntsm"] if e["feasible"]), key=lambda e: e["score"])
    stage2_jobs: list[Job] = [
        ("ntsm", {**seed["params"], **extra}) for seed in seeds[:3] for extra in grid(stage2)
    ]
    fls_best = best(everything["fls"])
    tdc_jobs: list[Job] = [] if fls_best is None else [
        ("tdc", {"k2": 70.0 + fls_best["params"]["kappa"]})
    ]  # fmt: skip
    second = evaluate_all(stage2_jobs + tdc_jobs, session) if stage2_jobs or tdc_jobs else []
    session.close()
    everything["ntsm"] += [judge(e, reference) for e in second[: len(stage2_jobs)]]
    everything["ctc"] = [judge(e, reference) for e in raw["ctc"]]
    if tdc_jobs:
        everything["tdc (k2 = 70 + kappa*)"] = [judge(second[-1], reference)]

    print(f"TDC reference (paper gains): {fmt_params({})}")
    for r in reference["scenarios"]:
        if r["diverged"]:
            print(f"  f={r['friction']:g}: no metrics ({r['diverged']})")
            continue
        print(
            f"  f={r['friction']:g}: RMS {np.round(r['RMS'], 6)} rad, "
            f"mean|du| {np.round(r['mean_du'], 4)} N·m/sample"
        )
    for name, entries in everything.items():
        print_table(name, entries, limit=args.top)

    print("\n== chosen (feasible minimum of the criterion)")
    for name, entries in everything.items():
        choices = [best(entries)] if name in GRIDS else entries
        for choice in choices:
            if choice is None:
                print(f"{name:24s} no feasible point")
                continue
            summary = CONTROLLERS[choice["controller"]].summary
            print(
                f"{name:24s} {fmt_params(choice['params']):36s} mean RMS {choice['score']:.3e}"
                f" rad (×{choice['score'] / ref_judged['score']:.3f} of TDC), du/TDC ≤ "
                f"{choice['du_ratio']:.2f}  [{summary}]"
            )
    print(f"\n{sum(len(v) for v in everything.values()) * len(SCENARIOS)} runs in "
          f"{time.perf_counter() - started:.0f} s")  # fmt: skip
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(everything, fh, indent=1, default=float)


if __name__ == "__main__":
    main()
