"""A session: failures become outcomes, identical configs run once, every executor agrees."""

from __future__ import annotations

import numpy as np
import pytest

import fcc_pin.loop.batch as batch_module
from fcc_pin import compute_metrics, config_to_dict, load_config, simulate
from fcc_pin.config import replace
from fcc_pin.errors import ConfigError, SimulationDivergedError
from fcc_pin.runs import RunOutcome, Session

BASE = ["sim.duration=1.5", "sim.max_velocity=10"]


def counting_simulate_batch(monkeypatch):
    """Record the size of every simulate_batch call; η = 777 raises inside it."""
    calls = []
    original = batch_module.simulate_batch

    def counted(configs, **kwargs):
        calls.append(len(configs))
        if any(c.controller.eta == 777.0 for c in configs):
            raise RuntimeError("boom at eta 777")
        return original(configs, **kwargs)

    monkeypatch.setattr(batch_module, "simulate_batch", counted)
    return calls


def test_any_failure_becomes_the_runs_outcome_and_the_rest_finish(monkeypatch):
    calls = counting_simulate_batch(monkeypatch)
    base = load_config(None, BASE)
    configs = [
        replace(base, controller__eta=100.0),
        replace(base, controller__eta=777.0),  # an unexpected exception
        {"controller": {"etaa": 1.0}},  # an invalid config dict
        replace(base, controller__eta=1e9),  # diverges
        {**config_to_dict(base), "robot": {"name": "ur55"}},  # a robot that does not load
    ]
    seen = []
    outcomes = Session(workers=1).run(configs, batch_size=8,
                                      on_batch=lambda i, o: seen.extend(i))  # fmt: skip
    assert calls == [3, 1, 1, 1]  # the batch of 3, then one by one after it raised
    assert [o.status for o in outcomes] == ["ok", "error", "error", "diverged", "error"]
    assert "RuntimeError: boom at eta 777" in outcomes[1].error
    assert "unknown key controller.etaa" in outcomes[2].error
    assert outcomes[2].config == {"controller": {"etaa": 1.0}}  # a failure keeps its input
    assert "did you mean 'ur5'" in outcomes[4].error
    assert outcomes[3].diverged_at is not None and outcomes[3].metrics is None
    alone = compute_metrics(batch_module.simulate_batch([configs[0]])[0])
    assert outcomes[0].metrics == alone
    assert outcomes[0].config["controller"]["mbar"] == 0.15  # the resolved config
    assert outcomes[0].result is None  # metrics only unless asked for
    assert sorted(seen) == [0, 1, 2, 3, 4]


def test_identical_configs_run_once_and_share_the_outcome(monkeypatch):
    calls = counting_simulate_batch(monkeypatch)
    base = load_config(None, ["sim.duration=0.5"])
    a = replace(base, controller__eta=500.0)
    b = replace(base, controller__eta=900.0)
    as_dict = config_to_dict(a)  # the same run given as a dict
    seen = []
    outcomes = Session(workers=1).run([a, b, a, as_dict, b], on_batch=lambda i, o: seen.extend(i))
    assert sum(calls) == 2  # two distinct runs simulated
    assert sorted(seen) == [0, 1, 2, 3, 4]
    assert outcomes[0].metrics == outcomes[2].metrics == outcomes[3].metrics
    assert outcomes[1].metrics == outcomes[4].metrics != outcomes[0].metrics
    assert outcomes[0].metrics == compute_metrics(simulate(a))


def test_keyed_results_keep_the_series_and_raise_a_divergence_as_simulate_does():
    base = load_config(None, BASE)
    good = replace(base, controller__eta=2000.0)
    session = Session(workers=1)
    seen = []
    results = session.results({"x": good}, on_run=lambda k, o: seen.append((k, o.status)))
    reference = simulate(good)
    assert seen == [("x", "ok")]
    np.testing.assert_array_equal(results["x"].q, reference.q)  # bit for bit
    with pytest.raises(SimulationDivergedError) as caught:
        session.results({"good": good, "bad": replace(base, controller__eta=1e9)})
    with pytest.raises(SimulationDivergedError) as alone:
        simulate(replace(base, controller__eta=1e9))
    assert str(caught.value) == " ".join(str(alone.value).split())
    assert caught.value.time == alone.value.time


def test_local_workers_held_across_calls_equal_the_in_process_run():
    configs = [load_config(None, ["sim.duration=0.5", f"controller.eta={eta}"])
               for eta in (0, 800, 4000)]  # fmt: skip
    inline = Session(workers=1).run(configs, batch_size=1)
    with Session(2) as session:
        assert session.kind == "local"
        first = session.run(configs, batch_size=1)
        second = session.run(configs[::-1], batch_size=1, keep_results=True)
    for a, b, c in zip(inline, first, second[::-1], strict=True):
        assert a.metrics == b.metrics == c.metrics and a.status == b.status == "ok"
        assert a.config == b.config == c.config
    np.testing.assert_array_equal(second[0].result.q, simulate(configs[-1]).q)


def test_outcomes_round_trip_through_json_without_the_series():
    config = load_config(None, ["sim.duration=0.5"])
    (outcome,) = Session(workers=1).run([config], keep_results=True)
    assert outcome.result is not None
    data = outcome.to_json()
    assert "result" not in data
    back = RunOutcome.from_json(data)
    assert back == outcome and back.result is None
    assert back.metrics.RMS == outcome.metrics.RMS


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"workers": 0}, "--workers = 0: expected an integer >= 1"),
        ({"client": object(), "scheduler": "tcp://127.0.0.1:1"}, "not both"),
        ({"scheduler": "127.0.0.1:8786"}, "expected a Dask scheduler address tcp://host:port"),
    ],
)
def test_bad_session_options_are_one_line_config_errors(options, message):
    with pytest.raises(ConfigError, match=message):
        Session(**options)
    with pytest.raises(ConfigError, match="--batch-size = 0"):
        Session(workers=1).run([], batch_size=0)
