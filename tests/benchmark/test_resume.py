"""The evaluation store: finished runs are read back, only the missing ones run."""

from __future__ import annotations

import json

from fcc_pin.benchmark.suite import run_resumable
from fcc_pin.config import RunConfig
from fcc_pin.runs import Session
from fcc_pin.version import __version__

BASE = RunConfig().with_(sim__duration=0.2, plant__friction__fc=5.0)


def test_a_rerun_reads_finished_runs_back_and_runs_only_the_new_ones(tmp_path):
    first = [BASE.with_(controller__name="tdc"), BASE.with_(controller__name="fcc")]
    calls = []

    def progress(done, total):
        calls.append((done, total))

    with Session(1) as session:
        a = run_resumable(session, first, tmp_path, progress)
        store = tmp_path / f"runs-{__version__}.jsonl"
        assert len(store.read_text().splitlines()) == 2
        with open(store, "a", encoding="utf-8") as fh:
            fh.write('{"key": "cut short by an interrupt')  # a torn last line is skipped
        calls.clear()
        more = [*first, BASE.with_(controller__name="ivf")]
        b = run_resumable(session, more, tmp_path, progress)
    assert [o.metrics for o in b[:2]] == [o.metrics for o in a]  # read back, bit for bit
    assert b[2].status == "ok" and calls[-1] == (3, 3)  # 2 read back + 1 run
    records = []
    for line in store.read_text().splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            assert line.startswith('{"key": "cut short')
    assert len({r["key"] for r in records}) == 3  # the new run's record parses


def test_the_estimate_prices_only_the_runs_a_resumed_benchmark_will_make(tmp_path):
    from fcc_pin.benchmark import select
    from fcc_pin.benchmark.suite import evaluation_configs, priced_configs
    from fcc_pin.benchmark.tune import cached_params

    sel = select(controllers="tdc,ivf", arms="paper-2dof", tasks="sine", friction="none",
                 sensing="ideal", seeds=1, budget=0, quick=True)  # fmt: skip
    params = cached_params({"paper-2dof": {}}, sel.sensing, sel.controllers, 0, True, None)
    configs = evaluation_configs(sel, params)[1]
    assert len(configs) == 2
    with Session(1) as session:
        assert priced_configs(sel, session, tmp_path) == configs  # nothing stored yet
        run_resumable(session, configs[:1], tmp_path)  # one finished run in the store
        assert priced_configs(sel, session, tmp_path) == configs[1:]
        assert priced_configs(sel, session, None) == configs  # no cache: everything
