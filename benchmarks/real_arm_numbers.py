"""The numbers of docs/real-arm.md: replay and identification of a simulated twin log.

A 6-s log of the twin (panda-gaz, Gaz et al.'s sigmoid friction, TDC, rk4; every sample,
stamped at the middle of its hold period) with noise σ_q = 1e-5 rad, σ_q̇ = 1e-3 rad/s,
σ_τ = 0.02 N·m is replayed and identified with the twin and with example-robot-data's
stock ``panda`` (fingers locked). Prints Markdown tables. About a minute.
"""

import sys
import warnings

import numpy as np

import fcc_pin
from fcc_pin.experiments.simulated_log import LogNoise, write_simulated_log
from fcc_pin.identification import identify, read_log, replay
from fcc_pin.model.panda_gaz import GAZ2019_FRICTION

TWIN = ["robot.name=panda-gaz", "plant.friction.preset=gaz2019", "controller.name=tdc",
        "plant.integrator=rk4", "sim.duration=6"]  # fmt: skip


def main(path: str = "/tmp/panda_gaz_log.csv") -> None:
    warnings.simplefilter("ignore")
    config = fcc_pin.load_config(None, TWIN)
    write_simulated_log(config, path, LogNoise(1e-5, 1e-3, 0.02), seed=1)
    robots = {"panda-gaz": fcc_pin.load_robot("panda-gaz"), "panda": fcc_pin.load_robot("panda")}
    log = read_log(path, 7)
    print(f"log: {log.t.shape[0]} samples, {path}\n")
    print("| model | " + " | ".join(f"j{i}" for i in range(1, 8)) + " |")
    print("|---|" + "---|" * 7)
    for name, robot in robots.items():
        r = replay(log, robot, config.plant.friction)
        print(f"| {name}: replay ratio | " + " | ".join(f"{x:.3g}" for x in r.ratio) + " |")
    for name, robot in robots.items():
        fit, result, _ = identify(log, robot, "sigmoid")
        print(f"\nsigmoid identified with {name} (true: Table I); ratio after fit "
              + ", ".join(f"{x:.3g}" for x in result.ratio))
        print("| joint | φ1 true | φ1 ± SE | φ2 true | φ2 ± SE | φ3 true | φ3 ± SE |")
        print("|---|---|---|---|---|---|---|")
        for j in range(7):
            cells = []
            for k in ("phi1", "phi2", "phi3"):
                cells += [f"{GAZ2019_FRICTION[k][j]:.5g}",
                          f"{fit.values[k][j]:.5g} ± {fit.errors[k][j]:.2g}"]
            print(f"| {j + 1} | " + " | ".join(cells) + " |")
        z = np.max(np.abs([(fit.values[k] - np.array(GAZ2019_FRICTION[k])) / fit.errors[k]
                           for k in ("phi1", "phi2", "phi3")]))  # fmt: skip
        print(f"largest |estimate − true| / SE: {z:.2f}")


if __name__ == "__main__":
    main(*sys.argv[1:])
