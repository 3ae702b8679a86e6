"""On a Dask cluster a session gives the same outcomes bit for bit (loopback only)."""

from __future__ import annotations

import pytest

distributed = pytest.importorskip("distributed")

from fcc_pin import load_config  # noqa: E402
from fcc_pin.runs import Job, Session  # noqa: E402


def _double(x: float) -> float:
    return 2.0 * x


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as local:  # fmt: skip
        yield local


def test_inline_local_and_dask_give_bit_identical_metrics(cluster):
    configs = [load_config(None, ["sim.duration=0.5", "sim.max_velocity=10",
                                  f"controller.eta={eta}"])
               for eta in (0, 800, 4000, 1e9)]  # fmt: skip
    inline = Session(workers=1).run(configs)
    with Session(2) as local:
        on_local = local.run(configs, batch_size=1)
    with distributed.Client(cluster) as client:
        session = Session(client=client)
        assert session.kind == "dask" and session.capacity() == 2
        on_dask = session.run(configs, batch_size=2)
        assert session.jobs([Job(_double, (1.5,)), Job(_double, (2.0,))]) == [3.0, 4.0]
    with Session(scheduler=cluster.scheduler_address) as by_address:
        by_scheduler = by_address.run(configs)
    for a, b, c, d in zip(inline, on_local, on_dask, by_scheduler, strict=True):
        assert a.status == b.status == c.status == d.status
        assert a.metrics == b.metrics == c.metrics == d.metrics
        assert a.text == b.text == c.text == d.text
    assert [o.status for o in inline] == ["ok", "ok", "ok", "diverged"]
