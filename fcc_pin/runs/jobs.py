"""Generic jobs: module-level functions run on a session's workers, longest first.

Figures, animations and the writing of runs are independent pieces of output work;
:func:`submit_jobs` starts them on whatever runs a session's simulations (or here), so
nothing outside the run layer needs a pool of its own.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = ["Job", "Submit", "submit_jobs"]

Submit = Callable[..., Any]
"""``submit(fn, *args)`` → a future with ``result()`` and ``cancel()``."""


@dataclass(frozen=True)
class Job:
    """One independent piece of work that a worker can run.

    Attributes:
        fn: A module-level function (a pool pickles it by name).
        args: Its arguments; they are pickled to the worker, so pass only what it needs.
        cost: Estimated CPU time (s); only the order of submission depends on it.
    """

    fn: Callable[..., Any]
    args: tuple[Any, ...] = ()
    cost: float = 1.0


def submit_jobs(jobs: Sequence[Job], submit: Submit | None) -> Callable[[], list[Any]]:
    """Start independent jobs; the returned function waits for them and gives their results.

    With ``submit`` the jobs are submitted longest first (by :attr:`Job.cost`), so the
    workers finish at about the same time; without it they run here, in order, when the
    returned function is called.

    Args:
        jobs: The jobs.
        submit: Starts one job on a worker, or ``None`` to run them in this process.

    Returns:
        A function returning the jobs' results in the order of ``jobs``; it raises the
        first failed job's exception after cancelling the jobs not yet started.
    """
    if submit is None:
        return lambda: [job.fn(*job.args) for job in jobs]
    order = sorted(range(len(jobs)), key=lambda i: -jobs[i].cost)
    futures = {i: submit(jobs[i].fn, *jobs[i].args) for i in order}

    def finish() -> list[Any]:
        try:
            return [futures[i].result() for i in range(len(jobs))]
        except BaseException:
            for future in futures.values():
                future.cancel()
            raise

    return finish
