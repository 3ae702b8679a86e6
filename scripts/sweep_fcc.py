"""Sweep FCC's adaptation rate η and membership span s_max on the paper's scenarios.

The paper gives M̄, k1 and k2 but not η, the fuzzy sets or θ(0). This script runs
the three friction scenarios for a grid of (η, s_max) and prints, per pair, the
variance improvement over TDC (Remark 4) per joint and scenario, the mean and worst
RMS error and the chattering measure mean|Δu| relative to TDC's (the worst joint and
scenario), so FCC can be tuned with the same protocol as the baselines in
``scripts/tune_baselines.py`` (lowest mean RMS subject to mean|Δu| ≤ 2× TDC's and
no divergence). It justifies the defaults of ``FCCConfig``.
Usage: ``python scripts/sweep_fcc.py [--quick] [--fine] [--workers N]
[--scheduler tcp://HOST:PORT] [--set KEY=VALUE ...]``. The runs go through the sweep
engine (:class:`fcc_pin.runs.Session`): local processes or a Dask
cluster; ``--set sim.duration=2`` makes a quick smoke run.
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np

from fcc_pin import improvement
from fcc_pin.config import RunConfig, override_changes
from fcc_pin.experiments.paper import SCENARIOS, default_base_config, scenario_config
from fcc_pin.runs import Session

ETAS = (0.0, 100.0, 300.0, 1000.0, 2000.0, 5000.0, 10000.0, 30000.0, 100000.0)
SPANS = (0.02, 0.05, 0.1, 0.2, 0.5, 1.0)
FINE_ETAS = (2000.0, 3000.0, 5000.0, 7000.0, 10000.0, 15000.0)
FINE_SPANS = (0.1, 0.2, 0.5, 1.0, 2.0)


def _config(job: tuple[str, str, float, float], overrides: list[str]) -> RunConfig:
    scenario, name, eta, s_max = job
    base = default_base_config().with_(**override_changes(overrides))
    config = scenario_config(base, scenario, name)
    if name == "fcc":
        config = config.with_(controller__eta=eta, controller__s_max=s_max)
    return config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="coarser grid")
    parser.add_argument("--fine", action="store_true", help="the grid around the optimum")
    parser.add_argument("--workers", type=int, default=2, help="local processes (default 2)")
    parser.add_argument("--scheduler", help="run on this Dask scheduler (tcp://host:port)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override for every run, e.g. sim.duration=2",
    )
    args = parser.parse_args()
    etas = FINE_ETAS if args.fine else (ETAS[::2] if args.quick else ETAS)
    spans = FINE_SPANS if args.fine else (SPANS[::2] if args.quick else SPANS)
    jobs = [(s, "tdc", 0.0, 0.0) for s in SCENARIOS]
    jobs += [(s, "fcc", e, w) for s, e, w in itertools.product(SCENARIOS, etas, spans)]
    with Session(args.workers, scheduler=args.scheduler) as session:
        outcomes = session.run([_config(job, args.set) for job in jobs])
    out = {(s, e, w): o for (s, _name, e, w), o in zip(jobs, outcomes, strict=True)}
    tdc = {s: out[(s, 0.0, 0.0)].metrics for s in SCENARIOS}
    print(
        f"{'eta':>8} {'s_max':>6}  "
        + "  ".join(f"{s + ' ΔVar% j1/j2':>22}" for s in SCENARIOS)
        + f"  {'mean ΔVar%':>10} {'mean RMS':>10} {'worst RMS':>10} {'Δu/TDC':>7}"
    )
    for eta, s_max in itertools.product(etas, spans):
        cells, gains, rms, chatter = [], [], [], []
        for s in SCENARIOS:
            m = out[(s, eta, s_max)].metrics
            if m is None:  # diverged, or failed (the status says which)
                cells.append(f"{out[(s, eta, s_max)].status:>22}")
                gains.append(np.nan)
                continue
            g = improvement(tdc[s].Var, m.Var)
            gains.extend(g)
            rms.extend(m.RMS)
            chatter.append(float(np.max(np.divide(m.mean_du, tdc[s].mean_du))))
            cells.append(f"{g[0]:10.2f} /{g[1]:10.2f}")
        worst = max(rms) if len(rms) == 2 * len(SCENARIOS) else np.nan
        mean = np.mean(rms) if len(rms) == 2 * len(SCENARIOS) else np.nan
        print(
            f"{eta:8g} {s_max:6g}  "
            + "  ".join(cells)
            + f"  {np.mean(gains):10.2f} {mean:10.3e} {worst:10.3e}"
            + f" {max(chatter, default=np.nan):7.2f}"
        )


if __name__ == "__main__":
    main()
