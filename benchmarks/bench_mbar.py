"""Time the eq. 12 bound on M̄ (``mbar_bounds``) on real arms.

``tests/model/test_mbar.py`` checks what the bounds *are*; how long they take is measured
here, not asserted in a test. Measured 2026-12-15 on the 2-core machine: 0.03–0.05 s
per arm (2000 reference + 2000 random configurations).

Usage: ``python benchmarks/bench_mbar.py [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import time

from fcc_pin import load_config, load_robot
from fcc_pin.loop.trajectory import make_trajectory
from fcc_pin.model.mbar import mbar_bounds

ARMS = {
    "ur5": ((), [0, -1.57, 1.57, -1.57, -1.57, 0]),
    "panda": (("panda_finger_joint1", "panda_finger_joint2"),
              [0, -0.785, 0, -2.356, 0, 1.571, 0.785]),
}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    for name, (locked, offset) in ARMS.items():
        robot = load_robot(name, locked_joints=locked)
        config = load_config(None, ["trajectory.amplitude=0.3", f"trajectory.offset={offset}"])
        trajectory = make_trajectory(config.trajectory, robot.n_joints)
        times = []
        for _ in range(args.repeat):
            started = time.perf_counter()
            mbar_bounds(robot, trajectory, 6.0)
            times.append(time.perf_counter() - started)
        print(f"{name:<6} mbar_bounds: best {min(times):.3f} s, median "
              f"{sorted(times)[len(times) // 2]:.3f} s over {args.repeat}")  # fmt: skip


if __name__ == "__main__":
    main()
