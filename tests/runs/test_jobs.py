"""Jobs: submitted longest first, results in order, the first failure raised."""

from __future__ import annotations

from concurrent.futures import Future

import pytest

from fcc_pin.runs import Job, Session, run_jobs, start_jobs
from fcc_pin.runs.jobs import submit_jobs


class _Recorder:
    """A ``submit`` that runs each job at once and remembers the order of submission."""

    def __init__(self) -> None:
        self.order: list[object] = []

    def __call__(self, fn, *args):  # noqa: ANN001, ANN204
        self.order.append(args[0])
        future: Future = Future()
        try:
            future.set_result(fn(*args))
        except Exception as exc:  # noqa: BLE001 - delivered through the future
            future.set_exception(exc)
        return future


def _fail(x: object) -> object:
    if x == "bad":
        raise ValueError(x)
    return x


def _square(x: float) -> float:
    return x * x


def test_jobs_start_longest_first_and_return_in_order() -> None:
    jobs = [Job(_fail, ("a",), 0.1), Job(_fail, ("b",), 2.0), Job(_fail, ("c",), 1.0)]
    submit = _Recorder()
    assert submit_jobs(jobs, submit)() == ["a", "b", "c"]
    assert submit.order == ["b", "c", "a"]
    assert run_jobs(jobs) == ["a", "b", "c"]
    with pytest.raises(ValueError, match="bad"):
        submit_jobs([Job(_fail, ("bad",), 5.0), *jobs], _Recorder())()


def test_nothing_runs_before_the_results_are_asked_for_in_this_process() -> None:
    ran: list[object] = []
    finish = start_jobs([Job(ran.append, ("x",))])
    assert ran == []
    assert finish() == [None] and ran == ["x"]
    finish = Session(workers=1).start([Job(ran.append, ("y",))])
    assert ran == ["x"]
    assert finish() == [None] and ran == ["x", "y"]


def test_jobs_run_on_the_sessions_worker_processes() -> None:
    jobs = [Job(_square, (float(x),), cost=float(x)) for x in range(5)]
    with Session(2) as session:
        assert session.jobs(jobs) == [0.0, 1.0, 4.0, 9.0, 16.0]
        with pytest.raises(ValueError, match="bad"):
            session.jobs([Job(_fail, ("bad",))])
        assert session.jobs(jobs[:2]) == [0.0, 1.0]  # the pool survives a failed job
