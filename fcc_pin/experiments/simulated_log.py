"""A simulated "measured" log: run the twin with known friction and write its CSV.

The plant holds the motor torque u_k over [t_k, t_k+1) (the sampled-data loop), so the
true q̈ jumps by M⁻¹·Δu at every t_k. A row stamped t_k with u_k would be half a period
ahead of what a zero-phase filter of the velocity sees there (the mean of both sides):
the replay residual would be ≈ −Δu/2 (measured on the twin under TDC: RMS residual =
RMS(Δu)/2 to 3 digits on every joint). So by default (``stamp = "midpoint"``) row k is
stamped t_k + L/2 and holds u_k with the mean of the state at t_k and t_k+1 — what a
torque sensor averaging over the period and a state interpolated to its middle would
give; ``stamp = "start"`` writes the samples as they are. Seeded Gaussian noise can be
added to each column.

With a smooth friction law use ``plant.integrator = "rk4"`` for a log that is truth
to the replay's precision: the default ``sticking`` scheme is first order in the
sub-step, and its O(h) error (≈ 1e-3 N·m on the Panda's shoulder) biases an
identification well beyond its standard errors.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fcc_pin.config import RunConfig
from fcc_pin.errors import ConfigError
from fcc_pin.identification.log import write_log
from fcc_pin.loop.simulation import simulate


@dataclass(frozen=True)
class LogNoise:
    """Standard deviations of the noise added to the log.

    Attributes:
        q: On positions (rad).
        dq: On velocities (rad/s).
        tau: On torques (N·m).
    """

    q: float = 0.0
    dq: float = 0.0
    tau: float = 0.0


def simulated_log(
    config: RunConfig, noise: LogNoise = LogNoise(), seed: int = 0, velocity: bool = True,
    stamp: str = "midpoint",
) -> tuple[np.ndarray, ...]:
    """Simulate ``config`` and return the log's arrays ``(t, q, dq or None, tau)``.

    Args:
        config: The run (robot, friction, controller, duration …); every sample is
            kept (``sim.log_every = 1``).
        noise: Noise added to the logged columns.
        seed: Seed of the noise.
        velocity: Log the velocity columns (else ``dq`` is ``None``).
        stamp: ``"midpoint"`` or ``"start"`` (see the module docstring).
    """
    result = simulate(config.with_(sim__log_every=1))
    t, q, dq, tau = np.asarray(result.t, dtype=float), result.q, result.dq, result.u
    if stamp == "midpoint":
        t = t[:-1] + 0.5 * config.sim.period
        q, dq, tau = 0.5 * (q[:-1] + q[1:]), 0.5 * (dq[:-1] + dq[1:]), tau[:-1]
    elif stamp != "start":
        raise ConfigError(f"stamp = {stamp!r}: expected 'midpoint' or 'start'")
    rng = np.random.default_rng(seed)
    q = q + noise.q * rng.standard_normal(q.shape)
    dq = dq + noise.dq * rng.standard_normal(dq.shape)
    tau = tau + noise.tau * rng.standard_normal(tau.shape)
    return t, q, dq if velocity else None, tau


def write_simulated_log(config: RunConfig, path: str | Path, noise: LogNoise = LogNoise(),
                        seed: int = 0, velocity: bool = True,
                        stamp: str = "midpoint") -> Path:  # fmt: skip
    """Simulate ``config`` and write the log CSV to ``path`` (see :func:`simulated_log`)."""
    return write_log(path, *simulated_log(config, noise, seed, velocity, stamp))
