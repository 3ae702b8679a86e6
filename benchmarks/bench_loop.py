"""Time the closed loop per integrator against the bare Pinocchio calls it needs.

For each robot and integrator this runs FCC for a 20-s reference (20 000 control steps
at L = 1 ms, 10 sub-steps) with Coulomb + viscous friction, and, in the same process,
times exactly the Pinocchio dynamics calls such a run makes:

- ``sticking`` (the default): ``crba`` + ``nonLinearEffects`` per sub-step;
- ``semi-implicit-euler``: one ``aba`` per sub-step;
- ``rk4``: four ``aba`` per sub-step.

It prints µs per control step, the bare Pinocchio cost of that integrator and the loop's
ratio to it, and the *aba floor*: one bare ``aba`` per sub-step, the cheapest forward
dynamics any sub-stepped loop over Pinocchio can have. The paper's arm runs the paper's
``normal`` scenario (Fv = Fc = 50); UR5 and Panda (fingers locked) get friction scaled
to their effort limits (Fc = 2 % of the limit) and M̄ from eq. 12.

Usage: ``python benchmarks/bench_loop.py [--repeat 3] [--robots paper-2dof,ur5,panda]``.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
import pinocchio as pin

from fcc_pin import load_robot_from_config, simulate
from fcc_pin.experiments.paper import default_base_config, scenario_config

CALLS = {  # Pinocchio calls per sub-step
    "sticking": {"crba": 1, "nonLinearEffects": 1},
    "semi-implicit-euler": {"aba": 1},
    "rk4": {"aba": 4},
}
EFFORT_FRICTION = {"plant__friction__scale": "effort", "plant__friction__fc": 0.02,
                   "plant__friction__fv": 0.02}  # fmt: skip
ROBOT_SETTINGS = {
    "paper-2dof": {},
    "ur5": EFFORT_FRICTION,
    "panda": {**EFFORT_FRICTION,
              "robot__locked_joints": ("panda_finger_joint1", "panda_finger_joint2")},
}  # fmt: skip


def bare_cost(robot, calls: dict[str, int], n_calls: int) -> float:
    """Seconds for ``n_calls`` sub-steps' Pinocchio calls, nothing else."""
    model, data = robot.model, robot.model.createData()
    n = robot.n_joints
    q, v, tau = np.full(n, 0.3), np.full(n, 0.5), np.ones(n)
    functions = {
        "aba": lambda: pin.aba(model, data, q, v, tau),
        "crba": lambda: pin.crba(model, data, q),
        "nonLinearEffects": lambda: pin.nonLinearEffects(model, data, q, v),
    }
    start = time.perf_counter()
    for name, count in calls.items():
        call = functions[name]
        for _ in range(count * n_calls):
            call()
    return time.perf_counter() - start


def robot_config(name: str):
    """FCC with friction on ``name`` (see the module docstring)."""
    base = scenario_config(default_base_config(), "normal", "fcc")
    if name == "paper-2dof":
        return base
    return base.with_(robot__name=name, controller__mbar="auto", **ROBOT_SETTINGS[name])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    parser.add_argument("--robots", default="paper-2dof,ur5,panda")
    parser.add_argument("--integrators", default=",".join(CALLS))
    args = parser.parse_args()
    warnings.simplefilter("ignore")  # explicit-integrator and M̄ notices
    header = ("robot", "integrator", "loop µs/step", "bare µs/step", "ratio", "aba floor",
              "loop/floor")  # fmt: skip
    print(f"{header[0]:<12}{header[1]:<21}" + "".join(f"{h:>13}" for h in header[2:]))
    for name in args.robots.split(","):
        config = robot_config(name)
        robot = load_robot_from_config(config.robot)
        for integrator in args.integrators.split(","):
            run = config.with_(plant__integrator=integrator)
            simulate(run.with_(sim__duration=0.1), robot=robot)  # warm the JIT cache
            loop = min(simulate(run, robot=robot).wall_time for _ in range(args.repeat))
            n_sub = run.n_steps * run.sim.substeps
            bare = min(bare_cost(robot, CALLS[integrator], n_sub) for _ in range(args.repeat))
            floor = min(bare_cost(robot, {"aba": 1}, n_sub) for _ in range(args.repeat))
            per = 1e6 / run.n_steps
            print(f"{name:<12}{integrator:<21}{loop * per:13.2f}{bare * per:13.2f}"
                  f"{loop / bare:13.2f}{floor * per:13.2f}{loop / floor:13.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
