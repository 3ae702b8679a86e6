"""Planning runs: a stable hash for deduplication, similarity batches, longest first.

:func:`~fcc_pin.config.config_hash` (re-exported here) names a typed config by the SHA-256
of its canonical JSON, the same in every process (no ``PYTHONHASHSEED``), so identical
runs are computed once.
:func:`plan_batches` cuts runs into batches of similar ones (same robot, engine,
integrator, sub-steps, period, duration and controller: :func:`similarity_key`), which
run in lockstep on :func:`~fcc_pin.loop.batch.simulate_batch`, the most expensive batch
(:func:`~fcc_pin.progress.run_cost`, the cost model of :mod:`fcc_pin.progress`,
re-exported here) first so that the workers finish together.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from itertools import groupby
from typing import Any

from fcc_pin.config import config_hash
from fcc_pin.errors import ConfigError
from fcc_pin.progress import INTEGRATOR_COST, PERIOD_OVERHEAD, run_cost

__all__ = [
    "BATCHES_PER_WORKER",
    "INTEGRATOR_COST",
    "MAX_BATCH",
    "PERIOD_OVERHEAD",
    "config_hash",
    "default_batch_size",
    "plan_batches",
    "run_cost",
    "section",
    "similarity_key",
]

MAX_BATCH = 64
"""Largest default batch (runs)."""

BATCHES_PER_WORKER = 4
"""Default batches per worker, so that the last ones balance the load."""


def section(data: Mapping[str, Any], name: str) -> Mapping[str, Any]:
    """The sub-table ``name`` of a config dict (empty when missing or not a table)."""
    value = data.get(name, {})
    return value if isinstance(value, Mapping) else {}


def similarity_key(data: Mapping[str, Any]) -> tuple[str, ...]:
    """What makes two runs batch well together, as a sortable tuple of strings.

    Args:
        data: A config dict (missing keys take the defaults).

    Returns:
        (robot section as JSON, plant engine, integrator, sub-steps, period (s),
        duration (s), controller name).
    """
    plant, sim = section(data, "plant"), section(data, "sim")
    return (
        json.dumps(section(data, "robot"), sort_keys=True, default=str),
        str(plant.get("engine", "pinocchio")),
        str(plant.get("integrator", "sticking")),
        str(sim.get("substeps", 10)),
        str(sim.get("period", 1e-3)),
        str(sim.get("duration", 20.0)),
        str(section(data, "controller").get("name", "fcc")),
    )


def default_batch_size(n_points: int, workers: int) -> int:
    """Runs per batch: every worker gets :data:`BATCHES_PER_WORKER` batches, ≤ 64 runs each."""
    per_worker = math.ceil(n_points / (BATCHES_PER_WORKER * max(1, workers)))
    return max(1, min(MAX_BATCH, per_worker))


def plan_batches(
    datas: Sequence[Mapping[str, Any]], workers: int, batch_size: int | None = None
) -> list[list[int]]:
    """Cut the points into batches of similar runs, the most expensive batch first.

    Points are sorted by :func:`similarity_key` (then by index); each group of equal
    keys is cut into near-equal batches of at most ``batch_size`` runs.

    Args:
        datas: Config dicts.
        workers: Workers that will run the batches (sets the default size).
        batch_size: Most runs per batch; ``None`` → :func:`default_batch_size`.

    Returns:
        Lists of indices into ``datas``; every index occurs exactly once.

    Raises:
        ConfigError: When ``batch_size`` < 1.
    """
    if batch_size is None:
        batch_size = default_batch_size(len(datas), workers)
    elif batch_size < 1:
        raise ConfigError(f"--batch-size = {batch_size}: expected an integer >= 1")
    keys = [similarity_key(d) for d in datas]
    order = sorted(range(len(datas)), key=lambda i: (keys[i], i))
    batches: list[list[int]] = []
    for _key, members_iter in groupby(order, key=keys.__getitem__):
        members = list(members_iter)
        size = math.ceil(len(members) / math.ceil(len(members) / batch_size))
        batches += [members[j : j + size] for j in range(0, len(members), size)]
    costs = [sum(run_cost(datas[i]) for i in b) for b in batches]
    ranked = sorted(range(len(batches)), key=lambda b: -costs[b])
    return [batches[b] for b in ranked]
