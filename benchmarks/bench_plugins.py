"""Cost per control period of a controller plugin against the built-in TDC, in one process.

A throw-away distribution (a ``.dist-info`` with an entry point, in a temporary
directory put on ``sys.path``) registers two joint PD plugins: ``bench-jit`` (a
compiled :class:`~fcc_pin.controllers.Controller` subclass with a batched law) and
``bench-py`` (a plain Python class with ``step``). The script then times

- the law alone: ``ctrl.compute(row, obs, out)`` per call, ``--calls`` calls, median
  and 99th percentile (µs), the timer's own cost subtracted;
- the closed loop: :func:`fcc_pin.simulate` on the paper's arm, loop wall time per
  sample (µs), best of ``--repeats`` runs of ``--duration`` s;
- the batch engine: :func:`fcc_pin.loop.batch.simulate_batch` of ``--batch`` runs,
  loop wall time per run and sample (µs).

Usage: ``python benchmarks/bench_plugins.py [--calls 100000] [--duration 5] [--batch 16]``.
Timings only; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

from fcc_pin import RunConfig, simulate
from fcc_pin.controllers import OBS_ROWS, make_controller, reload_plugins
from fcc_pin.loop.batch import simulate_batch

SOURCE = textwrap.dedent("""
    from dataclasses import dataclass
    from typing import Literal

    import numba

    from fcc_pin.controllers import Controller, ControllerConfig


    @dataclass(frozen=True)
    class JitPDConfig(ControllerConfig):
        name: Literal["bench-jit"] = "bench-jit"
        kp: float = 400.0
        kd: float = 40.0


    @numba.njit(cache=True)
    def _law(obs, kp, kd, out):
        for i in range(out.shape[0]):
            out[i] = kp * (obs[4, i] - obs[0, i]) + kd * (obs[5, i] - obs[1, i])


    @numba.njit(cache=True)
    def _batch(obs, kp, kd, row, log, out, active):
        for b in range(obs.shape[0]):
            if active[b]:
                _law(obs[b], kp[b], kd[b], out[b])


    class JitPD(Controller):
        config_class = JitPDConfig
        batch_law = _batch

        def compute(self, row, obs, out):
            _law(obs, self.config.kp, self.config.kd, out)

        def batch_arguments(self):
            return self.config.kp, self.config.kd


    class PyPD:
        def __init__(self, n_joints, period, kp=400.0, kd=40.0):
            self.kp, self.kd = kp, kd

        def step(self, q, dq, q_des, dq_des, ddq_des):
            return self.kp * (q_des - q) + self.kd * (dq_des - dq)
""")


def install(root: Path) -> None:
    """Write the benchmark's plugin distribution into ``root`` and register it."""
    (root / "fccpin_bench_plugins.py").write_text(SOURCE)
    info = root / "fccpin_bench_plugins-0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fccpin-bench-plugins\nVersion: 0")
    (info / "entry_points.txt").write_text(
        "[fcc_pin.controllers]\n"
        "bench-jit = fccpin_bench_plugins:JitPD\n"
        "bench-py = fccpin_bench_plugins:PyPD\n"
    )
    sys.path.insert(0, str(root))
    reload_plugins()


def law_us(name: str, calls: int) -> tuple[float, float]:
    """Median and 99th percentile (µs) of one ``compute`` call of controller ``name``."""
    config = RunConfig().with_(controller__name=name).controller
    if name == "tdc":
        config = RunConfig().with_(controller__name="tdc", controller__mbar=0.15).controller
    ctrl = make_controller(config, 2, 1e-3)
    ctrl.reset()
    obs = np.random.default_rng(0).normal(scale=0.1, size=(OBS_ROWS, 2))
    out = np.zeros(2)
    clock, compute = time.perf_counter_ns, ctrl.compute
    for _ in range(1000):  # warm-up (compilation, caches)
        compute(0, obs, out)
    times = np.empty(calls, dtype=np.int64)
    for k in range(calls):
        start = clock()
        compute(0, obs, out)
        times[k] = clock() - start
    empty = np.empty(calls, dtype=np.int64)
    for k in range(calls):
        start = clock()
        empty[k] = clock() - start
    net = times - np.median(empty)
    return float(np.median(net)) / 1e3, float(np.percentile(net, 99)) / 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--calls", type=int, default=100_000)
    parser.add_argument("--duration", type=float, default=5.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batch", type=int, default=16)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        install(Path(tmp))
        base = RunConfig().with_(sim__duration=args.duration, plant__friction__fc=5.0,
                                 plant__friction__fv=5.0)  # fmt: skip
        n_steps = base.n_steps
        print(f"{'controller':<11}{'law µs':>9}{'p99 µs':>9}{'simulate µs/sample':>20}"
              f"{'batch µs/run/sample':>21}")  # fmt: skip
        for name in ("tdc", "bench-jit", "bench-py"):
            median, p99 = law_us(name, args.calls)
            config = base.with_(controller__name=name)
            simulate(config.with_(sim__duration=0.05))  # compile and load once
            loop = min(simulate(config).wall_time for _ in range(args.repeats)) / n_steps
            configs = [config.with_(sim__seed=s) for s in range(args.batch)]
            # each result's wall_time is the batch's loop time divided by its runs
            batch = min(simulate_batch(configs)[0].wall_time for _ in range(args.repeats)) / n_steps
            print(f"{name:<11}{median:>9.2f}{p99:>9.2f}{loop * 1e6:>20.2f}{batch * 1e6:>21.2f}")


if __name__ == "__main__":
    main()
