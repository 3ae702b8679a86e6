"""Configuration: defaults, TOML, --set overrides, validation messages, round trips."""

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcc_pin import ConfigError, config_from_dict, config_to_dict, load_config, replace, simulate
from fcc_pin.config import apply_overrides, parse_override, parse_value


def test_defaults_are_the_papers_setup():
    c = load_config()
    assert (c.sim.period, c.sim.substeps, c.sim.duration, c.n_steps) == (1e-3, 10, 20.0, 20000)
    assert (c.trajectory.amplitude, c.trajectory.frequency) == (2.0, 0.25)
    assert c.controller.name == "fcc"
    assert (c.controller.mbar, c.controller.k1, c.controller.k2) == ("auto", 10.0, 70.0)
    assert c.robot.name == "paper-2dof" and c.initial.mode == "reference"


def test_toml_file_and_overrides_compose(tmp_path):
    path = tmp_path / "run.toml"
    path.write_text(
        '[controller]\nname = "tdc"\nmbar = [0.1, 0.12]\n'
        '[plant]\nintegrator = "rk4"\n[plant.friction]\nfv = 50\n'
    )
    c = load_config(path, ["plant.friction.fc=[10, 20]", "sensing.acceleration=finite-difference"])
    assert c.controller.name == "tdc" and c.controller.mbar == (0.1, 0.12)
    assert c.plant.integrator == "rk4" and c.plant.friction.fv == 50.0
    assert c.plant.friction.fc == (10.0, 20.0)
    assert c.sensing.acceleration == "finite-difference"


def test_auto_mbar_is_the_papers_value_on_its_arm_and_resolved_in_the_result(paper_robot):
    result = simulate(load_config(None, ["sim.duration=0.01"]), robot=paper_robot)
    assert result.config.controller.mbar == 0.15
    assert result.config.trajectory.offset == (0.0, 0.0)  # the home posture, made explicit


def test_saved_config_reloads_identically(tmp_path):
    c = load_config(None, ["controller.eta=123", "plant.friction.fv=[1, 2]", "initial.mode=rest"])
    path = tmp_path / "config.json"
    path.write_text(json.dumps({"config": config_to_dict(c)}))
    assert load_config(path) == c


def test_switching_controller_drops_keys_only_the_old_one_knows():
    base = config_to_dict(load_config())  # an fcc config with eta, s_max …
    c = config_from_dict(apply_overrides(base, ["controller.name=tdc"]))
    assert c.controller.name == "tdc" and not hasattr(c.controller, "eta")


@pytest.mark.parametrize(
    "override, message",
    [
        ("sim.period=-1e-3", "sim.period = -0.001: expected a value > 0"),
        ("sim.period=0", "sim.period = 0.0: expected a value > 0"),
        ("sim.substeps=0", "sim.substeps = 0: expected a value >= 1"),
        ("sim.substeps=2.5", "sim.substeps = 2.5: expected an integer"),
        ("controller.eta=nan", "controller.eta = nan: expected a finite number"),
        ("controller.mbar=0", "controller.mbar = 0.0: expected a value > 0"),
        ("controller.mbar=-0.1", "controller.mbar = -0.1: expected a value > 0"),
        ("controller.k1=[1, -2]", "controller.k1[1] = -2.0: expected a value > 0"),
        ("plant.friction.fv=-5", "plant.friction.fv = -5.0: expected a value >= 0"),
        ("plant.integrator=rk5", 'plant.integrator = "rk5": expected one of'),
        ("plant.integrator=rk5", 'did you mean "rk4"?'),
        ("controller.name=fccc", 'controller.name = "fccc": expected one of'),
        ("controller.etaa=1", "unknown key controller.etaa; did you mean controller.eta?"),
        ("sim.periode=1", "unknown key sim.periode; did you mean sim.period?"),
        ("simm.period=1", "unknown key simm"),
        ("trajectory.amplitude=abc", 'trajectory.amplitude = "abc": expected a number or a list'),
        ("sim.duration=true", "sim.duration = True: expected a number"),
    ],
)
def test_bad_values_name_the_key_the_value_and_the_expectation(override, message):
    with pytest.raises(ConfigError) as info:
        load_config(None, [override])
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_wrong_vector_length_is_reported_when_the_robot_is_known():
    config = load_config(None, ["plant.friction.fv=[1, 2, 3]", "sim.duration=0.01"])
    with pytest.raises(ConfigError, match=r"plant.friction.fv = \[1.0, 2.0, 3.0\]: expected a "
                       r"number or 2 numbers \(one per joint\), got 3"):
        simulate(config)


def test_malformed_override_and_file_are_clear(tmp_path):
    with pytest.raises(ConfigError, match="expected dotted.key=value"):
        parse_override("controller.eta")
    bad = tmp_path / "bad.toml"
    bad.write_text("[sim\nperiod = 1")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad)
    with pytest.raises(ConfigError, match="cannot be read"):
        load_config(tmp_path / "missing.toml")


def test_a_value_is_read_as_toml_and_a_bare_word_as_a_string():
    cases = {"500": 500, " 1e9 ": 1e9, "-2.5": -2.5, "[1, [2, 3]]": [1, [2, 3]], "true": True,
             '"rk4"': "rk4", "rk4": "rk4", "finite-difference": "finite-difference",
             "{a = 1}": {"a": 1}, "": ""}  # fmt: skip
    for raw, expected in cases.items():
        value = parse_value(raw)
        assert value == expected and type(value) is type(expected), raw


@settings(max_examples=60, deadline=None)
@given(raw=st.one_of(st.integers(-10**6, 10**6).map(str), st.floats(allow_nan=False).map(repr),
                     st.text("abcxyz-_ 0123456789.,[]", max_size=12)))  # fmt: skip
def test_an_override_s_value_is_parse_value_of_its_right_hand_side(raw):
    assert parse_override(f"plant.friction.fv={raw}") == ("plant.friction.fv", parse_value(raw))


def test_replace_validates_like_the_loader():
    c = replace(load_config(), controller__eta=5.0, plant__integrator="sticking")
    assert c.controller.eta == 5.0 and c.plant.integrator == "sticking"
    with pytest.raises(ConfigError, match=r"^sim.period = -1.0: expected a value > 0"):
        replace(c, sim__period=-1.0)


scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-5, 5), st.floats(allow_nan=True),
    st.text(max_size=6), st.lists(st.floats(-3, 3), max_size=3),
)  # fmt: skip
keys = st.sampled_from(
    ["sim.period", "sim.substeps", "controller.eta", "controller.name", "plant.integrator",
     "plant.friction.fv", "trajectory.amplitude", "initial.q", "sensing.acceleration",
     "robot.name", "bogus", "sim.bogus", "metrics.window_periods"]
)  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(keys, scalars, max_size=4))
def test_config_loader_fuzz_gives_a_config_or_a_config_error(entries):
    data: dict = {}
    for dotted, value in entries.items():
        node = data
        *parents, leaf = dotted.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    try:
        config = config_from_dict(data)
    except ConfigError as exc:
        assert str(exc) and "\n" not in str(exc)
    else:
        assert config_from_dict(config_to_dict(config)) == config
