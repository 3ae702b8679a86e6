"""What one run keeps in memory: the log decimation and the estimate checked before a run.

The loop runs in chunks of :data:`CHUNK` samples. Per sample it keeps only every
``sim.log_every``-th row of the time series (q, q̇, u, u_cmd, the reference and the
controller's traces), plus every sample of the metrics window. Inputs drawn up front
for the whole run stay per sample: measurement noise (non-ideal sensing) and the
τ_d table of a time-varying disturbance.
"""

from __future__ import annotations

import math
import os

from fcc_pin.config import RunConfig
from fcc_pin.errors import ConfigError

CHUNK = 4096
"""Samples per chunk of the loop (its buffers hold this many rows)."""

LOG_BUDGET = 256 * 1024**2
"""Bytes of time series that ``sim.log_every = "auto"`` keeps at most."""

MEMORY_FRACTION = 0.5
"""A run may keep at most this fraction of the machine's memory."""

SERIES_PER_JOINT = 7
"""Logged values per row and joint: q, q̇, q_d, q̇_d, q̈_d, u, u_cmd."""

TRACES_PER_JOINT = 2
"""Controller traces per row and joint at most (FCC's f and s)."""


def physical_memory_bytes() -> int:
    """Physical memory of this machine (bytes); 0 when the OS does not say."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return 0


def row_bytes(n_joints: int) -> int:
    """Bytes of one logged row: the series and traces of every joint, plus t."""
    return 8 * ((SERIES_PER_JOINT + TRACES_PER_JOINT) * n_joints + 1)


def resolve_log_every(config: RunConfig, n_joints: int) -> int:
    """The decimation of the time series: ``sim.log_every``, or the one ``"auto"`` means.

    ``"auto"`` is 1 while every row fits in :data:`LOG_BUDGET`, else the smallest
    decimation that fits.
    """
    if config.sim.log_every != "auto":
        return int(config.sim.log_every)
    full = config.n_steps * row_bytes(n_joints)
    return max(1, math.ceil(full / LOG_BUDGET))


def logged_rows(n_steps: int, log_every: int) -> int:
    """Rows kept of ``n_steps`` samples: samples 0, E, 2E, … ."""
    return -(-n_steps // log_every)


def run_memory_bytes(config: RunConfig, n_joints: int, window_samples: int = 0) -> int:
    """Bytes one run keeps: logged rows, the metrics window, chunk buffers and inputs.

    Args:
        config: The run (``sim.log_every`` may be ``"auto"``).
        n_joints: Number of joints.
        window_samples: Samples of the metrics window kept in full when decimated.
    """
    every = resolve_log_every(config, n_joints)
    rows = logged_rows(config.n_steps, every)
    if every > 1:
        rows += window_samples
    need = rows * row_bytes(n_joints) + 2 * CHUNK * row_bytes(n_joints)
    per_sample = 0
    if not config.sensing.is_ideal:
        per_sample += 2 * n_joints  # noise drawn up front
    if config.plant.disturbance.kind != "none":
        per_sample += config.sim.substeps * n_joints
    return need + 8 * config.n_steps * per_sample


def check_run_memory(config: RunConfig, n_joints: int, window_samples: int = 0) -> None:
    """Refuse a run that could not fit in memory, before allocating anything.

    Raises:
        ConfigError: Naming ``sim.duration``, the estimate, the machine's memory and
            the longest duration that fits.
    """
    total = physical_memory_bytes()
    need = run_memory_bytes(config, n_joints, window_samples)
    if total <= 0 or need <= MEMORY_FRACTION * total:
        return
    gib = 1024.0**3
    longest = config.sim.duration * MEMORY_FRACTION * total / need
    raise ConfigError(
        f"sim.duration = {config.sim.duration:g} s: the run would keep ≈ {need / gib:.3g} GiB "
        f"({config.n_steps:.3g} samples × {n_joints} joints, sim.log_every = "
        f"{resolve_log_every(config, n_joints)}), more than {MEMORY_FRACTION:.0%} of this "
        f"machine's {total / gib:.3g} GiB; expected sim.duration <= {longest:.3g} s at "
        f"sim.period = {config.sim.period:g} s, or a larger sim.log_every (noise and "
        "time-varying disturbances are drawn for every sample)"
    )
