"""Output jobs: submitted longest first, results in order, the first failure raised."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import pytest

from fcc_pin.experiments.reproduce import Job, run_jobs, start_jobs


class _Recorder(ThreadPoolExecutor):
    """One thread, so jobs run in the order submitted; remembers that order."""

    def __init__(self) -> None:
        super().__init__(1)
        self.order: list[object] = []

    def submit(self, fn, /, *args, **kwargs):  # noqa: ANN001, ANN201
        self.order.append(args[0])
        return super().submit(fn, *args, **kwargs)


def _fail(x: object) -> object:
    if x == "bad":
        raise ValueError(x)
    return x


def test_jobs_start_longest_first_and_return_in_order() -> None:
    jobs = [Job(_fail, ("a",), 0.1), Job(_fail, ("b",), 2.0), Job(_fail, ("c",), 1.0)]
    with _Recorder() as executor:
        assert run_jobs(jobs, executor) == ["a", "b", "c"]
        assert executor.order == ["b", "c", "a"]
    assert run_jobs(jobs) == ["a", "b", "c"]
    with _Recorder() as executor, pytest.raises(ValueError, match="bad"):
        run_jobs([Job(_fail, ("bad",), 5.0), *jobs], executor)


def test_nothing_runs_before_the_results_are_asked_for_without_an_executor() -> None:
    ran: list[object] = []
    finish = start_jobs([Job(ran.append, ("x",))])
    assert ran == []
    assert finish() == [None] and ran == ["x"]
