"""The any-arm table of docs/any-arm.md: every example-robot-data manipulator, defaults alone.

For each robot of :data:`erd_arms.ERD_ARMS` (``scripts/erd_arms.py``) it loads the robot (noting
whether it loads as is, with a gripper locked, with its free-flyer welded, or only
with ``robot.tip``), then runs FCC and TDC with every other setting at its default
(20 s, sticking integrator, L = 1 ms, 10 sub-steps, no friction, ideal sensing, metrics
over the last three 4-s periods) and prints a Markdown table of the worst-joint RMS,
the saturated samples and the reference adjustments.

Run: ``.venv/bin/python scripts/any_arm_table.py [--duration S] [NAME ...]``
(about 3 min on 2 cores for the whole table).
"""

from __future__ import annotations

import argparse
import time
import warnings

import fcc_pin
from fcc_pin import compute_metrics, load_config, load_robot
from fcc_pin.errors import FccPinWarning

from erd_arms import ERD_ARMS, arm_changes


def how_it_loads(name: str) -> tuple[str, object]:
    """("as is" | "auto-locked" | "welded" | "needs robot.tip …", robot) with defaults."""
    tip = ERD_ARMS[name]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", FccPinWarning)
        robot = load_robot(name, tip=tip)
    notes = [str(w.message) for w in caught]
    kinds = []
    if tip:
        kinds.append(f"needs `robot.tip={tip}`")
    if any("welded" in n for n in notes):
        kinds.append("welded")
    if not tip and any("locked at home" in n for n in notes):
        kinds.append("auto-locked")
    return ", ".join(kinds) or "as is", robot


def adjustments(messages: list[str]) -> str:
    """A short summary of the reference adjustments (warnings of ``resolve``)."""
    kinds = []
    if any("trajectory.offset moved" in m and "gravity" in m for m in messages):
        kinds.append("offset (gravity)")
    if any("trajectory.offset moved" in m and "line up" in m for m in messages):
        kinds.append("offset (aligned axes)")
    if any("limits: trajectory.amplitude of" in m for m in messages):
        kinds.append("pos/vel")
    if any("effort limit" in m and "× " in m for m in messages):
        kinds.append("effort")
    if any("aligned joint axes" in m and "× " in m for m in messages):
        kinds.append("aligned axes")
    return ", ".join(kinds) or "none"


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(ERD_ARMS))
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    print(
        "| robot | loads | controlled joints | continuous | reference scaled for "
        "| FCC worst RMS (rad) | TDC worst RMS (rad) | saturated samples FCC / TDC |"
    )
    print("|---|---|---|---|---|---|---|---|")
    started = time.perf_counter()
    for name in args.names:
        loads, robot = how_it_loads(name)
        joints = f"{robot.n_joints}: `{robot.joint_names[0]}` … `{robot.joint_names[-1]}`"
        rms, sat, messages = {}, {}, []
        for controller in ("fcc", "tdc"):
            config = load_config().with_(**arm_changes(name), controller__name=controller,
                                         sim__duration=args.duration)  # fmt: skip
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", FccPinWarning)
                try:
                    result = fcc_pin.simulate(config, robot=robot)
                except fcc_pin.SimulationDivergedError as exc:
                    rms[controller], sat[controller] = f"diverged ({exc})", "—"
                    continue
            messages = [str(w.message) for w in caught]
            rms[controller] = f"{max(compute_metrics(result).RMS):.2e}"
            sat[controller] = str(int(result.saturation_count.sum()))
        print(
            f"| {name} | {loads} | {joints} | {sum(robot.continuous)} | "
            f"{adjustments(messages)} | {rms['fcc']} | {rms['tdc']} | "
            f"{sat['fcc']} / {sat['tdc']} |",
            flush=True,
        )
    print(f"\n({len(args.names)} robots, {time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
