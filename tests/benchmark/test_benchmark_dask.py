"""The benchmark on a Dask LocalCluster gives the tables it gives in this process, bit for bit."""

from __future__ import annotations

import pytest

from fcc_pin.benchmark import select
from fcc_pin.benchmark.suite import run_benchmark
from fcc_pin.runs import Session

pytestmark = [pytest.mark.dask, pytest.mark.slow]


def test_local_and_dask_leaderboards_are_bit_identical():
    from distributed import Client, LocalCluster

    sel = select(controllers="tdc,fcc,ctc-oracle", arms="paper-2dof", tasks="sine,hold",
                 friction="vc-high", sensing="ideal", seeds=2, budget=2, quick=True)  # fmt: skip
    with Session(1) as session:
        local = run_benchmark(sel, session=session, cache=None)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster, \
            Client(cluster) as client, Session(client=client) as session:  # fmt: skip
        dask = run_benchmark(sel, session=session, cache=None)
    assert local.params == dask.params  # the same tuning choices
    assert local.scores == dask.scores and local.cells == dask.cells  # every float equal
    assert local.standings == dask.standings
    assert [o.metrics for o in local.outcomes] == [o.metrics for o in dask.outcomes]
