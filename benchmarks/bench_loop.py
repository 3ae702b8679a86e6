"""Time the paper's 20-s run per integrator against the bare Pinocchio calls it needs.

For each integrator this runs FCC in the ``normal`` friction scenario (20 000 control
steps, 10 sub-steps) and, in the same process, times exactly the Pinocchio dynamics
calls such a run makes (``aba`` per sub-step and stage, plus one per period for the
end-of-period acceleration; ``crba`` + ``nonLinearEffects`` for ``sticking``).
Prints µs per control step and the ratio loop/bare.
Usage: ``python benchmarks/bench_loop.py [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from fcc_pin import load_robot, simulate
from fcc_pin.config import replace
from fcc_pin.reproduce import default_base_config, scenario_config

CALLS = {  # Pinocchio calls per control step for 10 sub-steps
    "semi-implicit-euler": {"aba": 10 + 1},
    "rk4": {"aba": 4 * 10 + 1},
    "sticking": {"crba": 10, "nonLinearEffects": 10},
}


def bare_cost(robot, calls: dict[str, int], n_steps: int) -> float:
    """Seconds for the Pinocchio calls of ``n_steps`` control steps, nothing else."""
    model, data = robot.model, robot.model.createData()
    q, v, tau = np.full(robot.n_joints, 0.3), np.full(robot.n_joints, 0.5), np.ones(robot.n_joints)
    start = time.perf_counter()
    for name, count in calls.items():
        if name == "aba":
            for _ in range(count * n_steps):
                pin.aba(model, data, q, v, tau)
        elif name == "crba":
            for _ in range(count * n_steps):
                pin.crba(model, data, q)
        else:
            for _ in range(count * n_steps):
                pin.nonLinearEffects(model, data, q, v)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    args = parser.parse_args()
    base = scenario_config(default_base_config(), "normal", "fcc")
    robot = load_robot()
    print(f"{'integrator':<22}{'loop µs/step':>14}{'bare µs/step':>14}{'ratio':>8}")
    for integrator, calls in CALLS.items():
        config = replace(base, **{"plant.integrator": integrator})
        simulate(replace(config, **{"sim.duration": 0.1}), robot=robot)  # warm the JIT cache
        loop = min(simulate(config, robot=robot).wall_time for _ in range(args.repeat))
        bare = min(bare_cost(robot, calls, config.n_steps) for _ in range(args.repeat))
        n = config.n_steps
        print(f"{integrator:<22}{loop / n * 1e6:14.2f}{bare / n * 1e6:14.2f}{loop / bare:8.2f}")


if __name__ == "__main__":
    main()
