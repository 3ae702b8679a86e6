"""Per-call cost of the streaming controller API from Python: ``u = ctrl.step(...)``.

Each controller runs ``--calls`` samples on random data (positions, velocities and the
reference drawn once; the TDE memory is live), every call timed alone with
``time.perf_counter_ns``. It prints the median and the 99th percentile in µs, for 2 and
7 joints, with the acceleration from second differences (the default) and given by
the caller (``ddq=``). The timer's own cost (one empty timed region) is subtracted.

Usage: ``python benchmarks/bench_streaming.py [--calls 100000] [--controllers fcc,tdc]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import fcc_pin

PARAMS = {"ctc": {}, "ntsm": {"mbar": 0.15}}


def per_call_ns(step, inputs: list[tuple[np.ndarray, ...]], calls: int, **kwargs) -> np.ndarray:  # noqa: ANN001
    """Nanoseconds of each of ``calls`` timed calls of ``step``."""
    clock = time.perf_counter_ns
    times = np.empty(calls, dtype=np.int64)
    m = len(inputs)
    for k in range(calls):
        args = inputs[k % m]
        start = clock()
        step(*args, **kwargs)
        times[k] = clock() - start
    return times


def timer_ns(calls: int) -> float:
    """Median cost of an empty timed region (ns)."""
    clock = time.perf_counter_ns
    times = np.empty(calls, dtype=np.int64)
    for k in range(calls):
        start = clock()
        times[k] = clock() - start
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--calls", type=int, default=100_000)
    parser.add_argument("--controllers", default="fcc,tdc,fls,ivf,ntsm")
    parser.add_argument("--joints", default="2,7")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    overhead = timer_ns(args.calls)
    print(f"{'controller':<12}{'joints':>7}{'q̈ source':>18}{'median µs':>12}{'p99 µs':>10}")
    for n in (int(j) for j in args.joints.split(",")):
        inputs = [tuple(rng.normal(scale=0.1, size=n) for _ in range(5)) for _ in range(64)]
        ddq = rng.normal(size=n)
        for name in args.controllers.split(","):
            params = PARAMS.get(name, {"mbar": 0.15})
            ctrl = fcc_pin.make_controller(name, n, 1e-3, **params)
            for source, kwargs in (("differences", {}), ("caller (ddq=)", {"ddq": ddq})):
                ctrl.reset()
                per_call_ns(ctrl.step, inputs, 2000, **kwargs)  # compile and warm up
                ctrl.reset()
                t = (per_call_ns(ctrl.step, inputs, args.calls, **kwargs) - overhead) / 1e3
                print(f"{name:<12}{n:>7}{source:>18}{np.median(t):>12.2f}"
                      f"{np.percentile(t, 99):>10.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
