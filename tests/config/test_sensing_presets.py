"""sensing.preset: the named presets' fields, how they combine with keys, bit-identical runs."""

import numpy as np
import pytest

from fcc_pin import simulate
from fcc_pin.config import NoiseConfig, SensingConfig, config_from_dict, load_config, replace
from fcc_pin.errors import ConfigError
from fcc_pin.presets import SENSING_PRESETS

REALISTIC_BY_HAND = [
    "sensing.acceleration=finite-difference",
    "sensing.velocity=backward-difference",
    "sensing.quantization=524288",
    "sensing.delay=1",
    "sensing.noise.position=6e-6",
]


def test_the_presets_fields():
    assert load_config(None, ["sensing.preset=ideal"]).sensing == SensingConfig()
    real = load_config(None, ["sensing.preset=realistic"]).sensing
    assert real == SensingConfig(
        acceleration="finite-difference", velocity="backward-difference",
        noise=NoiseConfig(position=6e-6, velocity=0.0), quantization=524288, delay=1,
        acceleration_filter=0.0,
    )  # fmt: skip
    assert 2**19 == real.quantization
    assert not real.is_ideal and SensingConfig().is_ideal
    assert set(SENSING_PRESETS) == {"ideal", "realistic"}


def test_keys_after_a_preset_win_and_a_preset_replaces_earlier_keys():
    overrides = ["sensing.delay=3", "sensing.preset=realistic", "sensing.noise.position=0"]
    c = load_config(None, overrides)
    assert c.sensing.delay == 1  # the preset replaced the earlier key
    assert c.sensing.noise.position == 0.0 and c.sensing.quantization == 524288
    back = replace(c, sensing__preset="ideal")
    assert back.sensing == SensingConfig()


def test_a_file_table_with_a_preset_and_keys():
    table = {"sensing": {"preset": "realistic", "delay": 2, "noise": {"velocity": 1e-3}}}
    s = config_from_dict(table).sensing
    assert (s.delay, s.noise.position, s.noise.velocity) == (2, 6e-6, 1e-3)
    assert s.acceleration == "finite-difference"


def test_an_unknown_preset_is_a_one_line_error():
    with pytest.raises(ConfigError) as err:
        load_config(None, ["sensing.preset=realistc"])
    text = str(err.value)
    assert "\n" not in text and "sensing.preset" in text and '"realistic"' in text
    with pytest.raises(ConfigError, match="sensing.preset = 3"):
        config_from_dict({"sensing": {"preset": 3}})


@pytest.mark.parametrize("controller", ["fcc", "tdc"])
def test_a_run_with_the_preset_equals_the_run_with_the_fields_by_hand(controller):
    common = ["sim.duration=0.4", "plant.friction.fv=50", "plant.friction.fc=50", "sim.seed=3",
              f"controller.name={controller}"]  # fmt: skip
    a = simulate(load_config(None, [*common, "sensing.preset=realistic"]))
    b = simulate(load_config(None, [*common, *REALISTIC_BY_HAND]))
    assert a.config == b.config
    for name in ("q", "dq", "u"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    ideal = simulate(load_config(None, common))
    assert not np.array_equal(a.u, ideal.u)  # the preset changes what the controller sees
