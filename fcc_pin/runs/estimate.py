"""The wall time of typed runs, calibrated on this machine before anything is compiled.

:func:`estimate_seconds` loads each distinct robot once, times bare ``pinocchio.aba``
calls on it (:func:`fcc_pin.progress.aba_seconds`, ≈ 1 ms) and prices the runs with
the cost model of :mod:`fcc_pin.progress` — alone, or in lockstep batches shared by the
workers, each with its share of a core on a busy machine. It allocates no run and
compiles nothing, so it can be printed before a run of days starts.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.progress import (
    WORKER_START,
    aba_seconds,
    announce,
    cpu_share,
    many_seconds,
    pending,
    seconds_of,
    share_now,
)

__all__ = ["announce_runs", "estimate_seconds", "parallel_workers"]


def parallel_workers(workers: int | None) -> int:
    """Workers that really run at once: ``workers`` (``None``: every core), ≤ the cores."""
    cores = os.cpu_count() or 1
    return max(1, min(cores, cores if workers is None else workers))


def estimate_seconds(
    configs: Sequence[RunConfig],
    workers: int | None = 1,
    robot: Any = None,
    *,
    local: bool = True,
    extra_aba: float = 0.0,
) -> float:
    """Estimated wall time (s) of ``configs``: one run alone, or many in batches.

    Args:
        configs: The runs (typed configs).
        workers: Worker processes (``None``: one per core); capped at the cores.
        robot: A loaded :class:`~fcc_pin.model.robot.Robot` of the first config's robot
            (saves loading it again); other robots are loaded here.
        local: The workers are this machine's processes (capped at its cores, each
            getting :func:`~fcc_pin.progress.cpu_share` of one on a busy machine, from
            the share this process gets, :func:`~fcc_pin.progress.share_now`; their
            start-up, :data:`~fcc_pin.progress.WORKER_START`, is added when there are
            several); a Dask cluster's threads are taken as they are (already started,
            idle), at this machine's speed.
        extra_aba: Further work of the command that the workers share with the runs
            (``reproduce``'s figures), in bare ``aba`` calls of the first config's robot.

    Returns:
        Seconds; 0 for no run.
    """
    if not configs:
        return 0.0
    floors: dict[str, float] = {}
    datas, floor_of = [], []
    alone = 1.0
    for config in configs:
        data = config_to_dict(config)
        key = repr(data.get("robot"))
        if key not in floors:
            if robot is None:
                from fcc_pin.model.robot import load_robot_from_config

                robot = load_robot_from_config(config.robot)
            floors[key] = aba_seconds(robot.model)
            if len(floors) == 1 and local:
                alone = share_now(robot.model)
            robot = None
        datas.append(data)
        floor_of.append(floors[key])
    extra = extra_aba * floor_of[0]
    if len(configs) == 1:
        return (seconds_of(datas[0], floor_of[0]) + extra) / cpu_share(1, alone)
    if not local:
        threads = max(1, workers or 1)
        return many_seconds(datas, floor_of, threads) + extra / threads
    processes = (os.cpu_count() or 1) if workers is None else workers
    start = WORKER_START if processes > 1 else 0.0  # one worker runs in this process
    parallel = parallel_workers(workers)
    busy = many_seconds(datas, floor_of, parallel) + extra / parallel
    return start + busy / cpu_share(parallel, alone)


def announce_runs(what: str, configs: Sequence[RunConfig], session: Any = None,
                  workers: int | None = 1, robot: Any = None,
                  extra_aba: float = 0.0) -> float | None:  # fmt: skip
    """Print the estimate line of ``configs`` (see :func:`fcc_pin.progress.announce`).

    Nothing is computed while printing is off (a library call) or once the command's
    estimate was made (:func:`fcc_pin.progress.pending`), so this costs nothing there.

    Args:
        what: The command, e.g. ``"sweep"``.
        configs: The runs about to start.
        session: The :class:`~fcc_pin.runs.Session` that will run them (its workers, or
            its Dask cluster's threads); ``None`` → ``workers``.
        workers: Local worker processes when there is no session (``None``: every core).
        robot: The first config's loaded robot (see :func:`estimate_seconds`).
        extra_aba: Further shared work (see :func:`estimate_seconds`).

    Returns:
        The estimate (s), or ``None`` when nothing was estimated.
    """
    if not pending() or not configs:
        return None
    local = session is None or session.kind != "dask"
    parallel = workers if session is None else session.capacity()
    seconds = estimate_seconds(configs, parallel, robot, local=local, extra_aba=extra_aba)
    announce(what, seconds)
    return seconds
