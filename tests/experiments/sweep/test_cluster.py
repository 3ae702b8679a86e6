"""Sweeps on a Dask cluster give the same table as locally (loopback addresses only)."""

import csv

import pytest
from distributed import Client, LocalCluster

from fcc_pin import load_config
from fcc_pin.cli import main
from fcc_pin.experiments.sweep import build_spec, expand, run_sweep
from fcc_pin.runs import Session

pytestmark = [pytest.mark.dask, pytest.mark.slow]

BASE = ["sim.duration=1.5", "sim.max_velocity=10"]
GRID = ["controller.eta=100,2000,1e9", "plant.friction.fc=0,50"]
METRIC_COLUMNS = [f"{m}_j{j}" for m in ("RMS", "MAV", "Var", "max_u", "mean_du") for j in (1, 2)]


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as local_cluster:
        yield local_cluster


def test_a_local_cluster_gives_the_same_table_as_local_processes(cluster, tmp_path):
    base = load_config(None, BASE)
    spec = build_spec(base, grid=GRID)
    local = run_sweep(spec, base, tmp_path / "local", workers=1)
    with Client(cluster) as client:
        remote = run_sweep(spec, base, tmp_path / "dask", client=client, batch_size=2)
    assert remote.counts() == local.counts() == {
        "ok": 4, "diverged": 2, "error": 0, "pending": 0
    }  # fmt: skip
    rows_local = read_csv(tmp_path / "local" / "sweep.csv")
    rows_dask = read_csv(tmp_path / "dask" / "sweep.csv")
    for a, b in zip(rows_local, rows_dask, strict=True):
        assert {k: a[k] for k in METRIC_COLUMNS} == {k: b[k] for k in METRIC_COLUMNS}
        assert (a["index"], a["status"], a["message"]) == (b["index"], b["status"], b["message"])


def test_the_cli_runs_on_a_scheduler_address(cluster, tmp_path, capsys):
    address = cluster.scheduler_address
    assert address.startswith("tcp://127.0.0.1:")
    argv = ["sweep", "--out", str(tmp_path / "cli"), "--scheduler", address]
    for item in BASE:
        argv += ["--set", item]
    for item in GRID:
        argv += ["--grid", item]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert f"on {address}" in captured.err
    assert "6 points (4 ok, 2 diverged, 0 error); ran 6" in captured.out
    rows = read_csv(tmp_path / "cli" / "sweep.csv")
    base = load_config(None, BASE)
    spec = build_spec(base, grid=GRID)
    alone = Session(workers=1).run([p.config for p in expand(spec, base)])
    for row, outcome in zip(rows, alone, strict=True):
        assert row["status"] == outcome.status
        if outcome.ok:
            assert [float(row["RMS_j1"]), float(row["RMS_j2"])] == outcome.metrics.RMS


def test_a_failing_point_on_the_cluster_is_recorded_not_raised(cluster):
    base = load_config(None, BASE)
    with Client(cluster) as client:
        outcomes = Session(client=client).run(
            [base, {"controller": {"etaa": 1.0}}, {"sim": {"duration": -1.0}}]
        )
    assert [o.status for o in outcomes] == ["ok", "error", "error"]
    assert "did you mean controller.eta?" in outcomes[1].error
    assert outcomes[2].error == "sim.duration = -1.0: expected a value > 0.0 s"
