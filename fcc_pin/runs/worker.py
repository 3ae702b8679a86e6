"""The worker side of the run layer: one batch of configs → one outcome each.

:func:`run_batch` is what this process, a local worker process or a Dask worker runs.
It loads each robot once per process (:func:`worker_robot`) and never raises an
``Exception``: every failure becomes the outcome of the run it belongs to.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from itertools import groupby
from typing import Any

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.runs.outcome import RunOutcome, outcome_from

__all__ = ["robot_key", "run_batch", "worker_robot"]


def robot_key(config: RunConfig) -> str:
    """The robot section of ``config`` as sorted JSON: runs with equal keys share a robot."""
    return json.dumps(config_to_dict(config.robot), sort_keys=True, default=str)


_ROBOTS: dict[str, Any] = {}


def worker_robot(config: RunConfig) -> Any:
    """The robot of ``config.robot``, loaded once per process (workers reuse it)."""
    from fcc_pin.model.robot import load_robot_from_config

    key = robot_key(config)
    if key not in _ROBOTS:
        _ROBOTS[key] = load_robot_from_config(config.robot)
    return _ROBOTS[key]


def run_batch(configs: Sequence[RunConfig], keep_results: bool = False) -> list[RunOutcome]:
    """Simulate a batch of configs (a worker's task); never raises an ``Exception``.

    Each robot is loaded once per worker process. Runs sharing a robot go to one
    :func:`~fcc_pin.loop.batch.simulate_batch` call, so every result is bit for bit the
    run's alone; should that call raise, its runs are repeated one by one so the error
    is charged to the run that caused it.

    Args:
        configs: The runs.
        keep_results: Return each finished run's full result (time series) in its
            outcome, not only the metrics.

    Returns:
        One outcome per config, in order.
    """
    from fcc_pin.loop.batch import simulate_batch

    outcomes: list[RunOutcome | None] = [None] * len(configs)
    keys = [robot_key(c) for c in configs]
    order = sorted(range(len(configs)), key=keys.__getitem__)
    for _key, group_iter in groupby(order, key=keys.__getitem__):
        group = list(group_iter)
        members = [configs[i] for i in group]
        try:
            robot = worker_robot(members[0])
        except Exception as exc:  # noqa: BLE001 - recorded as the runs' error
            for i in group:
                outcomes[i] = outcome_from(exc, configs[i])
            continue
        try:
            results: list[Any] = list(simulate_batch(members, robot=robot))
        except Exception:  # noqa: BLE001 - isolate the run that raised
            results = []
            for config in members:
                try:
                    results += simulate_batch([config], robot=robot)
                except Exception as exc:  # noqa: BLE001
                    results.append(exc)
        for i, result in zip(group, results, strict=True):
            outcomes[i] = outcome_from(result, configs[i], keep_result=keep_results)
    return [o for o in outcomes if o is not None]
