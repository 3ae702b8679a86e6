"""The typed nested replace (``cfg.with_`` / ``replace``), its boundary helpers and the hash.

The reference for ``with_`` is what ``replace`` did before it: every change written as a
``--set`` string (``json.dumps`` of the value) and pushed through the dict round trip
``config_to_dict → apply_overrides → config_from_dict``. The property tests draw keys
from every leaf of every section (and every controller's parameters, so unknown keys
come up) and values of every kind, valid or not.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import string
import subprocess
import sys
import types
import typing
from pathlib import Path

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import fcc_pin
from fcc_pin import ConfigError
from fcc_pin.config import (
    RunConfig,
    apply_overrides,
    config_from_dict,
    config_hash,
    config_to_dict,
    load_config,
    merge_changes,
    override_changes,
    replace,
)
from fcc_pin.config_values import field_types
from fcc_pin.controllers import CONTROLLERS

REPO = Path(__file__).resolve().parents[2]


def round_trip(config: RunConfig, changes: list[tuple[str, object]]) -> RunConfig:
    """The old ``replace``: dotted ``--set`` strings through the dict form."""
    overrides = [
        f"{key.replace('__', '.')}={'none' if value is None else json.dumps(value)}"
        for key, value in changes
    ]
    return config_from_dict(apply_overrides(config_to_dict(config), overrides))


def leaves(cls: type, prefix: str = "") -> dict[str, typing.Any]:
    """Key path → annotation of every leaf field of dataclass ``cls``."""
    out: dict[str, typing.Any] = {}
    for name, tp in field_types(cls).items():
        path = f"{prefix}__{name}" if prefix else name
        if dataclasses.is_dataclass(tp) and name != "controller":
            out.update(leaves(tp, path))
        elif name != "controller":
            out[path] = tp
    return out


LEAVES = leaves(RunConfig)
for spec in CONTROLLERS.values():
    for cname, ctp in field_types(spec.config).items():
        LEAVES.setdefault(f"controller__{cname}", ctp)
BOGUS = ["bogus", "sim__bogus", "plant__friction__fvv", "controller__etaa"]
KEYS = sorted(LEAVES) + BOGUS
BASES = {name: load_config(None, [f"controller.name={name}"]) for name in ("fcc", "tdc", "ntsm")}


def optional(key: str) -> bool:
    tp = LEAVES.get(key)
    return typing.get_origin(tp) in (typing.Union, types.UnionType) and type(None) in (
        typing.get_args(tp)
    )


words = st.text(alphabet=string.ascii_letters + "-_", max_size=8)
literals = st.sampled_from(
    ["sine", "quintic", "scale", "refuse", "static", "lugre", "effort", "absolute", "step",
     "impulse", "sticking", "rk4", "semi-implicit-euler", "mujoco", "ideal", "end-of-period",
     "finite-difference", "backward-difference", "rest", "reference", "auto", "none", *CONTROLLERS]
)  # fmt: skip
finite = st.floats(-1e6, 1e6, allow_nan=False)
values = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 100), finite, literals, words,
    st.lists(finite, max_size=3), st.lists(st.lists(finite, max_size=2), max_size=2),
    st.lists(words, max_size=2), st.sampled_from([float("nan"), float("inf")]),
)  # fmt: skip


def valid(tp: typing.Any) -> st.SearchStrategy:
    """Values that an annotation usually accepts (bounds aside: 0.01 … 50 passes them)."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is typing.Literal:
        return st.sampled_from(args)
    if origin in (typing.Union, types.UnionType):
        return st.one_of([valid(a) for a in args])
    if origin is tuple:
        return st.lists(valid(args[0]), min_size=1, max_size=2)
    if tp is float:
        return st.floats(0.01, 50.0)
    if tp is int:
        return st.integers(1, 20)
    if tp is type(None):
        return st.none()
    return words


def change(key: str) -> st.SearchStrategy:
    if key == "controller__name":
        return st.tuples(st.just(key), st.one_of(st.sampled_from(sorted(CONTROLLERS)), values))
    good = valid(LEAVES[key]) if key in LEAVES else values
    return st.tuples(st.just(key), st.integers(0, 3).flatmap(lambda i: good if i else values))


@st.composite
def changes_strategy(draw: st.DrawFn) -> dict[str, object]:
    """1–3 changes; often a controller switch first, then keys of the new controller."""
    changes: dict[str, object] = {}
    kind = draw(st.integers(0, 9))  # 0–3 no switch, 4–8 a controller, 9 a bad name
    name = None if kind < 4 else draw(st.sampled_from(sorted(CONTROLLERS)) if kind < 9 else values)
    if kind >= 4:
        changes["controller__name"] = name
    own = sorted(f"controller__{k}" for k in field_types(CONTROLLERS[name].config)) if (
        isinstance(name, str) and name in CONTROLLERS) else KEYS  # fmt: skip
    for _ in range(draw(st.integers(0 if changes else 1, 2))):
        key, value = draw(st.one_of(st.sampled_from(KEYS), st.sampled_from(own)).flatmap(change))
        changes[key] = value
    return changes


def ordered(changes: dict[str, object]) -> list[tuple[str, object]]:
    """The controller switch first: a switch drops the keys set before it (both ways)."""
    return sorted(changes.items(), key=lambda kv: kv[0] != "controller__name")


def outcome(build: typing.Callable[[], RunConfig]) -> RunConfig | ConfigError:
    try:
        return build()
    except ConfigError as exc:
        return exc


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(sorted(BASES)), changes_strategy())
def test_with_is_the_dotted_round_trip(base_name, changes):
    base = BASES[base_name]
    items = ordered(changes)
    # Python None is a value only for optional keys (the old strings sent "none" instead)
    assume(all(v is not None or optional(k) for k, v in items))
    new = outcome(lambda: base.with_(**dict(items)))
    if any(isinstance(v, float) and not math.isfinite(v) for _, v in items):
        # the old strings read json's NaN/Infinity as words: a str field took them
        assert isinstance(new, ConfigError) and "\n" not in str(new)
        return
    old = outcome(lambda: round_trip(base, items))
    if isinstance(old, ConfigError):
        assert isinstance(new, ConfigError), (items, old)
        if len(items) == 1:  # one change: the very same message
            assert str(new) == str(old)
        assert "\n" not in str(new)
    else:
        assert not isinstance(new, ConfigError), (items, new)
        assert new == old
        assert json.dumps(config_to_dict(new)) == json.dumps(config_to_dict(old))  # same types
        assert config_hash(new) == config_hash(old)


@settings(max_examples=200, deadline=None)
@given(changes_strategy())
def test_merge_changes_is_apply_overrides_with_typed_values(changes):
    items = ordered(changes)
    assume(all(v is not None for _, v in items))
    assume(not any(isinstance(v, float) and not math.isfinite(v) for _, v in items))
    data = config_to_dict(BASES["fcc"])
    overrides = [f"{k.replace('__', '.')}={json.dumps(v)}" for k, v in items]
    assert merge_changes(data, dict(items)) == apply_overrides(data, overrides)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(sorted(LEAVES)), st.one_of(finite, literals)),
                min_size=1, max_size=3))  # fmt: skip
def test_override_changes_reads_set_strings_as_load_config_does(pairs):
    overrides = [f"{k.replace('__', '.')}={json.dumps(v)}" for k, v in pairs]
    overrides.sort(key=lambda text: not text.startswith("controller.name="))
    old = outcome(lambda: load_config(None, overrides))
    new = outcome(lambda: load_config().with_(**override_changes(overrides)))
    assert isinstance(new, ConfigError) == isinstance(old, ConfigError)
    if not isinstance(old, ConfigError):
        assert new == old


def test_with_and_replace_are_one_operation_and_leave_the_original_alone():
    base = load_config()
    a = base.with_(plant__friction__fv=50.0, controller__eta=100.0)
    b = fcc_pin.replace(base, plant__friction__fv=50.0, controller__eta=100.0)
    assert a == b == replace(base, plant__friction__fv=50, controller__eta=100)
    assert (a.plant.friction.fv, a.controller.eta) == (50.0, 100.0)
    assert (base.plant.friction.fv, base.controller.eta) == (0.0, 2000.0)
    assert a.robot is base.robot and a.sim is base.sim  # untouched sections are shared
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.sim.duration = 1.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.controller.eta = 1.0  # type: ignore[misc]


def test_values_are_converted_as_toml_input_is():
    c = load_config().with_(
        plant__friction__fv=[1, 2], sim__substeps=20.0, trajectory__waypoints=[[0, 0], [1, 2]],
        plant__friction__fs="none", controller__mbar=[0.1, 0.2],
    )  # fmt: skip
    assert c.plant.friction.fv == (1.0, 2.0) and type(c.plant.friction.fv[0]) is float
    assert c.sim.substeps == 20 and type(c.sim.substeps) is int
    assert c.trajectory.waypoints == ((0.0, 0.0), (1.0, 2.0))
    assert c.plant.friction.fs is None and c.controller.mbar == (0.1, 0.2)


def test_a_whole_section_may_be_given_as_a_mapping_or_its_dataclass():
    base = load_config()
    friction = base.with_(plant__friction={"fv": 5, "fc": 7}).plant.friction
    assert (friction.fv, friction.fc, friction.model) == (5.0, 7.0, "static")
    assert base.with_(plant__friction=friction).plant.friction == friction
    tdc = base.with_(controller={"name": "tdc", "k1": 3})
    assert type(tdc.controller) is CONTROLLERS["tdc"].config and tdc.controller.k1 == 3.0


def test_switching_the_controller_keeps_shared_keys_and_takes_the_new_defaults():
    fcc = load_config().with_(controller__mbar=0.2, controller__k1=12.0, controller__eta=5.0)
    tdc = fcc.with_(controller__name="tdc")
    assert type(tdc.controller) is CONTROLLERS["tdc"].config
    assert (tdc.controller.mbar, tdc.controller.k1, tdc.controller.k2) == (0.2, 12.0, 70.0)
    back = tdc.with_(controller__name="fcc")
    assert back.controller.eta == CONTROLLERS["fcc"].config().eta  # dropped on the way
    assert fcc.with_(controller__name="fcc") == fcc  # the same name changes nothing


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"plant__friction__fv": -1}, "plant.friction.fv = -1.0: expected a value >= 0"),
        ({"sim__period": "fast"}, 'sim.period = "fast": expected a number'),
        ({"sim__duration": float("inf")}, "sim.duration = inf: expected a finite number"),
        ({"plant__friction__fvv": 1.0},
         "unknown key plant.friction.fvv; did you mean plant.friction.fv? (known keys of "
         "plant.friction: model, scale,"),
        ({"controller__name": "tdx"}, 'controller.name = "tdx": expected one of "tdc"'),
        ({"sim__period__x": 1.0}, "sim.period.x: sim.period is a value, not a table"),
        ({"plant.friction.fv": 1.0}, "plant.friction.fv: expected a key path joined by __"),
        ({"plant____fv": 1.0}, "plant____fv: expected a key path joined by __"),
        ({"trajectory__kind": "sin"}, 'trajectory.kind = "sin": expected one of "sine", '
         '"quintic" (did you mean "sine"?)'),
    ],
)  # fmt: skip
def test_bad_changes_are_one_line_config_errors_naming_the_dotted_key(changes, message):
    with pytest.raises(ConfigError) as info:
        load_config().with_(**changes)
    assert "\n" not in str(info.value)
    assert str(info.value).startswith(message)


def test_a_change_after_an_unknown_key_for_the_new_controller_is_refused():
    with pytest.raises(ConfigError, match=r"^unknown key controller\.eta"):
        load_config().with_(controller__name="tdc", controller__eta=1.0)


def as_floats(value: object) -> object:
    """Every non-bool number of a JSON value as a float."""
    if isinstance(value, dict):
        return {k: as_floats(v) for k, v in value.items()}
    if isinstance(value, list):
        return [as_floats(v) for v in value]
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def test_the_hash_is_the_sha256_of_the_canonical_json():
    c = load_config().with_(plant__friction__fv=[50, 20], sim__seed=3)
    text = json.dumps(as_floats(config_to_dict(c)), sort_keys=True, separators=(",", ":"))
    assert '"seed":3.0' in text and '"fv":[50.0,20.0]' in text
    assert config_hash(c) == hashlib.sha256(text.encode()).hexdigest()


def test_equal_configs_hash_alike_and_different_ones_do_not():
    c = load_config()
    same = dataclasses.replace(c, sim=dataclasses.replace(c.sim, duration=20, substeps=10.0))
    assert same == c and config_hash(same) == config_hash(c)
    assert config_hash(config_from_dict(config_to_dict(c))) == config_hash(c)
    variants = [c.with_(controller__eta=e) for e in (100.0, 100.0 + 1e-12, 101.0)]
    variants += [c.with_(controller__name="tdc"), c.with_(plant__friction__fv=[0.0, 0.0])]
    assert len({config_hash(v) for v in [c, *variants]}) == 1 + len(variants)


def test_the_hash_is_the_same_in_another_process():
    c = load_config().with_(controller__eta=123.456, trajectory__amplitude=[1.5, 0.25])
    code = (
        "from fcc_pin.config import load_config, config_hash;"
        "print(config_hash(load_config().with_(controller__eta=123.456,"
        " trajectory__amplitude=[1.5, 0.25])))"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345", "PYTHONPATH": str(REPO)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True, cwd=REPO)  # fmt: skip
    assert out.stdout.strip() == config_hash(c)
