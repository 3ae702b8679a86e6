"""The wall time of typed runs, calibrated on this machine before anything is compiled.

:func:`estimate_seconds` loads each distinct robot once, times bare ``pinocchio.aba``
calls on it (:func:`fcc_pin.progress.aba_seconds`, ≈ 1 ms) and prices the runs with
the cost model of :mod:`fcc_pin.progress` — alone, or in lockstep batches shared by the
workers (cut into the session's batches), each with its share of a core on a busy
machine. It allocates no run and
compiles nothing, so it can be printed before a run of days starts.
"""

from __future__ import annotations

import json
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
    periods,
    seconds_of,
    share_now,
)
from fcc_pin.runs.plan import plan_batches, section

__all__ = [
    "KEPT_ABA",
    "LAW_ABA",
    "announce_runs",
    "estimate_seconds",
    "parallel_workers",
    "stepping_sizes",
]

LAW_ABA: dict[str, float] = {"ctc": 1.0, "ctc-oracle": 10.0}
"""Per control period, what a model-based law adds, in bare ``aba`` calls of the run's
model: its law is called run by run in Python (RNEA on its model copy; the oracle also
evaluates the friction law twice), while the plant still steps with its batch.

Measured in the full benchmark's evaluation (loop time per period over the run's
``aba``, against the TDE laws' 15–16 on the same arms): ``ctc`` 0.1–1.3 more, the
oracle 8.2–10.6 more on the 6- and 7-DoF arms (17 on the paper's 2-DoF arm, whose
``aba`` is cheap: there the estimate of the oracle's runs is low by about a third)."""

KEPT_ABA = 7.1
"""Per control period of a run whose full result a session keeps and returns, in bare
``aba`` calls: the reference, M̄, the metrics and the result sent back.

Measured: ``reproduce(workers=1)``'s runs took 25.7 s of CPU where the cost model prices
their loops at 17.6 s (``aba`` 1.32 µs): 0.19 s more per 20-s run.
"""


def parallel_workers(workers: int | None) -> int:
    """Workers that really run at once: ``workers`` (``None``: every core), ≤ the cores."""
    cores = os.cpu_count() or 1
    return max(1, min(cores, cores if workers is None else workers))


def _stepping_group(data: Any) -> tuple[str, ...] | None:
    """The part of the batch engine's group key a config dict shows; ``None``: alone.

    A run with another engine or a payload change steps alone; the others step with the
    runs of their planned batch that share the sensing, the friction law and the
    controller (:func:`fcc_pin.loop.batch.group_key`).
    """
    plant = section(data, "plant")
    payload = section(plant, "payload")
    if str(plant.get("engine", "pinocchio")) != "pinocchio" or float(payload.get("mass") or 0) > 0:
        return None
    friction = section(plant, "friction")
    return (json.dumps(section(data, "sensing"), sort_keys=True, default=str),
            str(friction.get("model", "static")), str(friction.get("preset", "")),
            str(section(data, "controller").get("name", "fcc")))  # fmt: skip


def stepping_sizes(datas: Sequence[Any], batches: Sequence[Sequence[int]]) -> list[int]:
    """Per run, how many runs step together with it inside its planned batch (1: alone)."""
    sizes = [1] * len(datas)
    for batch in batches:
        groups: dict[tuple[str, ...], list[int]] = {}
        for i in batch:
            key = _stepping_group(datas[i])
            if key is not None:
                groups.setdefault(key, []).append(i)
        for members in groups.values():
            for i in members:
                sizes[i] = len(members)
    return sizes


def estimate_seconds(
    configs: Sequence[RunConfig],
    workers: int | None = 1,
    robot: Any = None,
    *,
    local: bool = True,
    extra_aba: float = 0.0,
    kept: bool = False,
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
        extra_aba: Further work of the command after the runs (``reproduce``'s figures),
            in bare ``aba`` calls of the first config's robot; not sped up by the workers
            (measured: the figures' wall time is their CPU time over the share of a core).
        kept: The session keeps every run's full result (:data:`KEPT_ABA`).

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
    laws = [periods(d) * LAW_ABA.get(str(section(d, "controller").get("name", "")), 0.0) * f
            for d, f in zip(datas, floor_of, strict=True)]  # fmt: skip
    if len(configs) == 1:
        return (seconds_of(datas[0], floor_of[0]) + laws[0] + extra) / cpu_share(1, alone)
    parallel = max(1, workers or 1) if not local else parallel_workers(workers)
    sizes = stepping_sizes(datas, plan_batches(datas, parallel))  # the session's batches
    runs = many_seconds(datas, floor_of, parallel, sizes=sizes) + sum(laws) / parallel
    if kept:
        kept_s = (periods(d) * KEPT_ABA * f for d, f in zip(datas, floor_of, strict=True))
        runs += sum(kept_s) / parallel
    if not local:
        return runs + extra
    processes = (os.cpu_count() or 1) if workers is None else workers
    start = WORKER_START if processes > 1 else 0.0  # one worker runs in this process
    return (start + runs + extra) / cpu_share(parallel, alone)


def announce_runs(what: str, configs: Sequence[RunConfig], session: Any = None,
                  workers: int | None = 1, robot: Any = None, extra_aba: float = 0.0,
                  kept: bool = False) -> float | None:  # fmt: skip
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
        extra_aba: Further work after the runs (see :func:`estimate_seconds`).
        kept: The runs' full results are kept (see :func:`estimate_seconds`).

    Returns:
        The estimate (s), or ``None`` when nothing was estimated.
    """
    if not pending() or not configs:
        return None
    local = session is None or session.kind != "dask"
    parallel = workers if session is None else session.capacity()
    seconds = estimate_seconds(configs, parallel, robot, local=local, extra_aba=extra_aba,
                               kept=kept)  # fmt: skip
    announce(what, seconds)
    return seconds
