"""Does aligning TDE's torque with its delayed acceleration stabilise TDC? (issue 19)

Under ``sensing.preset = realistic`` (one sample of delay, q̈ by second differences) TDC
at the paper's gains (M̄ = 0.15 kg·m², k1 = 10, k2 = 70 1/s) clips at the effort limit in
the paper's frictionless case. The loop pairs the torque it applied last, u_{k−1}, with
the acceleration of its newest reading, which the torques u_{k−2} and u_{k−3} produced.
This script runs the case three times with a TDC that pairs, instead of u_{k−1}:

- ``applied``: u_{k−1} (what the controllers do, eq. 9 with the applied torque);
- ``delayed``: u_{k−2}, the torque of the delayed reading's sample;
- ``averaged``: (u_{k−2} + u_{k−3})/2, the torques the second difference averages,

and prints the clipped samples, the RMS error (rad) over the last three cycles and
mean|Δu| (N·m per sample). Measured (2026-12-22): at M̄ = 0.15, 301, 856 and 2260
samples clipped; at M̄ = 0.25 the two aligned pairings clip none and ``applied`` clips
2178. Aligning does not rescue the paper's M̄: the delayed TDE loop itself is the
problem (``fcc_pin.experiments.tuning.delay``). About 10 s.

    PYTHONPATH=. python scripts/tde_pairing.py [MBAR ...]
"""

from __future__ import annotations

import sys
import warnings

import numpy as np

from fcc_pin.controllers.base import DDQ, U
from fcc_pin.controllers.tdc import TDC, TDCConfig
from fcc_pin.controllers.tde import desired_error_dynamics
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning.cases import EVALUATION_CASES
from fcc_pin.experiments.tuning.protocol import tuning_config
from fcc_pin.loop.simulation import simulate
from fcc_pin.runs.metrics import window_slice

PAIRINGS = ("applied", "delayed", "averaged")


class PairedTDC(TDC):
    """TDC whose TDE term uses the torque of one of :data:`PAIRINGS`."""

    def __init__(self, config: TDCConfig, n_joints: int, period: float, pairing: str) -> None:
        super().__init__(config, n_joints, period)
        self.pairing = pairing

    def reset(self) -> None:
        super().reset()
        self.history = np.zeros((3, self.gains.mbar.shape[0]))  # u_{k-1}, u_{k-2}, u_{k-3}

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        h = self.history
        h[2], h[1], h[0] = h[1], h[0], obs[U]
        u_old = {"applied": h[0], "delayed": h[1], "averaged": 0.5 * (h[1] + h[2])}[self.pairing]
        g = self.gains
        for i in range(out.shape[0]):
            out[i] = (u_old[i] - g.mbar[i] * obs[DDQ, i]
                      + g.mbar[i] * desired_error_dynamics(obs, g.kd, g.kp, i))  # fmt: skip


def main(mbars: list[float]) -> None:
    warnings.simplefilter("ignore")
    base, case = default_base_config(), EVALUATION_CASES[0]
    for mbar in mbars:
        for pairing in PAIRINGS:
            config = tuning_config(base, "realistic", case, "tdc", {"mbar": mbar})
            controller = PairedTDC(TDCConfig(mbar=mbar), 2, config.sim.period, pairing)
            r = simulate(config, controller=controller)
            w = window_slice(r)
            rms = np.sqrt(np.mean(r.error[w] ** 2, axis=0))
            du = np.abs(np.diff(r.u[w], axis=0)).mean(axis=0)
            clipped = int(r.saturation_count.sum())
            print(f"M̄ = {mbar:g}  {pairing:<9} clipped {clipped:5d}  RMS {rms[0]:.3g}, "
                  f"{rms[1]:.3g} rad  mean|Δu| {du[0]:.3g}, {du[1]:.3g}")  # fmt: skip


if __name__ == "__main__":
    main([float(x) for x in sys.argv[1:]] or [0.15, 0.25])
