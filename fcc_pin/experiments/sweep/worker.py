"""The worker side of a sweep: one batch of config dicts → one outcome each.

:func:`run_batch` is what a local worker process or a Dask worker runs. It loads each
robot once per process and never raises an ``Exception``: every failure becomes the
outcome of the run it belongs to.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from itertools import groupby
from typing import Any

from fcc_pin.config import RobotConfig, RunConfig, config_from_dict
from fcc_pin.experiments.sweep.outcome import RunOutcome, outcome_from

__all__ = ["robot_key", "run_batch", "section", "worker_robot"]


def section(data: Mapping[str, Any], name: str) -> Mapping[str, Any]:
    """The sub-table ``name`` of a config dict (empty when missing or not a table)."""
    value = data.get(name, {})
    return value if isinstance(value, Mapping) else {}


def robot_key(data: Mapping[str, Any]) -> str:
    """The robot section of a config dict as sorted JSON: runs with equal keys share a robot."""
    return json.dumps(section(data, "robot"), sort_keys=True, default=str)


_ROBOTS: dict[RobotConfig, Any] = {}


def worker_robot(config: RunConfig) -> Any:
    """The robot of ``config.robot``, loaded once per process (workers reuse it)."""
    from fcc_pin.model.robot import load_robot_from_config

    if config.robot not in _ROBOTS:  # a frozen section: equal sections, one robot
        _ROBOTS[config.robot] = load_robot_from_config(config.robot)
    return _ROBOTS[config.robot]


def run_batch(datas: Sequence[Mapping[str, Any]]) -> list[RunOutcome]:
    """Simulate a batch of config dicts (a worker's task); never raises an ``Exception``.

    Each robot is loaded once per worker process. Runs sharing a robot go to one
    :func:`~fcc_pin.loop.batch.simulate_batch` call; should that call raise, its runs
    are repeated one by one so the error is charged to the run that caused it.

    Args:
        datas: Config dicts.

    Returns:
        One outcome per dict, in order.
    """
    from fcc_pin.loop.batch import simulate_batch

    outcomes: list[RunOutcome | None] = [None] * len(datas)
    valid: list[tuple[int, RunConfig]] = []
    for i, data in enumerate(datas):
        try:
            valid.append((i, config_from_dict(data)))
        except Exception as exc:  # noqa: BLE001 - recorded as the point's error
            outcomes[i] = outcome_from(exc, data)
    valid.sort(key=lambda item: robot_key(datas[item[0]]))
    for _key, group_iter in groupby(valid, key=lambda item: robot_key(datas[item[0]])):
        group = list(group_iter)
        try:
            robot = worker_robot(group[0][1])
        except Exception as exc:  # noqa: BLE001
            for i, _config in group:
                outcomes[i] = outcome_from(exc, datas[i])
            continue
        configs = [config for _i, config in group]
        try:
            results: list[Any] = list(simulate_batch(configs, robot=robot))
        except Exception:  # noqa: BLE001 - isolate the run that raised
            results = []
            for config in configs:
                try:
                    results += simulate_batch([config], robot=robot)
                except Exception as exc:  # noqa: BLE001
                    results.append(exc)
        for (i, _config), result in zip(group, results, strict=True):
            outcomes[i] = outcome_from(result, datas[i])
    return [o for o in outcomes if o is not None]
