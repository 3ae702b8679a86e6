"""Planning: similarity batches, longest first, and the stable hash of a typed config."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcc_pin import config_to_dict, load_config
from fcc_pin.config import replace
from fcc_pin.errors import ConfigError
from fcc_pin.runs import config_hash, plan_batches, run_cost, similarity_key
from fcc_pin.runs.plan import default_batch_size


def test_batches_group_similar_runs_and_cover_every_point():
    base = load_config(None, [])
    configs = []
    for integrator in ("sticking", "rk4"):
        for eta in range(10):
            configs.append(replace(base, plant__integrator=integrator, controller__eta=eta))
    datas = [config_to_dict(c) for c in configs]
    batches = plan_batches(datas, workers=2, batch_size=4)
    assert sorted(i for b in batches for i in b) == list(range(20))
    assert all(len(b) <= 4 for b in batches)
    for b in batches:
        assert len({similarity_key(datas[i]) for i in b}) == 1
    assert default_batch_size(10_000, 2) == 64
    assert default_batch_size(40, 2) == 5
    with pytest.raises(ConfigError, match="--batch-size = 0: expected an integer >= 1"):
        plan_batches(datas, workers=2, batch_size=0)


def test_the_most_expensive_batch_goes_first():
    base = load_config(None, [])
    short = config_to_dict(replace(base, sim__duration=1.0))
    long_rk4 = config_to_dict(replace(base, plant__integrator="rk4", sim__substeps=50))
    long_euler = config_to_dict(replace(base, plant__integrator="semi-implicit-euler"))
    datas = [short, long_euler, long_rk4]
    batches = plan_batches(datas, workers=3, batch_size=1)
    assert batches == [[2], [1], [0]]
    # 20 000 periods × (2 + 5.0 × 50) and (2 + 1.0 × 10); 1 000 × (2 + 0.7 × 10)
    assert run_cost(long_rk4) == pytest.approx(20_000 * (2 + 5.0 * 50))
    assert run_cost(long_euler) == pytest.approx(20_000 * 12.0)
    assert run_cost(short) == pytest.approx(1_000 * 9.0)
    assert run_cost({"sim": {"period": 0.0}}) == 0.0


@settings(max_examples=25, deadline=None)
@given(eta=st.floats(0.0, 1e5), fc=st.floats(0.0, 100.0))
def test_equal_typed_configs_have_equal_hashes_and_a_change_changes_it(eta, fc):
    base = load_config(None, [])
    a = replace(base, controller__eta=eta, plant__friction__fc=fc)
    b = replace(replace(base, plant__friction__fc=fc), controller__eta=eta)
    assert config_hash(a) == config_hash(b)
    other = replace(a, controller__eta=eta + 1.0)
    assert config_hash(other) != config_hash(a)


def test_the_hash_is_the_same_in_another_process_with_another_hash_seed():
    config = load_config(None, ["controller.eta=1234.5", "plant.friction.fv=50"])
    code = (
        "from fcc_pin import load_config\nfrom fcc_pin.runs import config_hash\n"
        "print(config_hash(load_config(None, ['controller.eta=1234.5', "
        "'plant.friction.fv=50'])))"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)  # fmt: skip
    assert out.stdout.strip() == config_hash(config)
    assert len(config_hash(config)) == 64
