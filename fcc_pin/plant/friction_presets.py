"""Named friction tables: ``plant.friction.preset`` and user presets from a TOML file.

A preset is a set of :class:`~fcc_pin.config.FrictionConfig` keys with one value per
joint, made for one arm (its joint count is checked). Applying it replaces the keys it
names; every other friction key keeps its configured value. Shipped:

- ``gaz2019``: the Franka Emika Panda's sigmoid friction (Gaz et al., RA-L 2019,
  supplementary Table I) — φ1, φ2, φ3 per joint, no viscous or Coulomb term; 7 joints.

User presets come from ``plant.friction.preset_file``, a TOML file with one table per
preset, e.g.::

    [my_arm]
    joints = 6                      # optional: refuse other arms
    fv = [0.1, 0.1, 0.1, 0.02, 0.02, 0.02]
    fc = 0.5

A preset in the file shadows a shipped one of the same name.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fcc_pin.errors import ConfigError
from fcc_pin.model.panda_gaz import GAZ2019_FRICTION, PANDA_GAZ

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

PRESET_KEYS = ("fv", "fc", "fs", "vs", "sigma0", "sigma1", "cogging_amplitude", "cogging_cycles",
               "cogging_phase", "phi1", "phi2", "phi3")  # fmt: skip
"""Friction keys a preset may set."""
POSITIVE = ("vs", "sigma0", "phi2")
NON_NEGATIVE = ("fv", "fc", "fs", "sigma1", "cogging_amplitude", "cogging_cycles", "phi1")


@dataclass(frozen=True)
class FrictionPreset:
    """One named table.

    Attributes:
        name: The preset's name.
        values: Friction key → one value per joint, or a scalar for every joint.
        joints: The arm's joint count (0: any).
        arm: What arm it was made for, for the refusal message.
    """

    name: str
    values: dict[str, Any]
    joints: int = 0
    arm: str = ""


PRESETS: dict[str, FrictionPreset] = {
    "gaz2019": FrictionPreset(
        "gaz2019",
        {**GAZ2019_FRICTION, "fv": 0.0, "fc": 0.0, "fs": None},
        joints=7,
        arm=f"the Franka Emika Panda (robot.name = {PANDA_GAZ!r}; Gaz et al. 2019, Table I)",
    ),
}
"""The shipped presets."""


def _number(value: Any, where: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where} = {value!r}: expected a finite number")
    if key in POSITIVE and not value > 0:
        raise ConfigError(f"{where} = {value!r}: expected a value > 0")
    if key in NON_NEGATIVE and not value >= 0:
        raise ConfigError(f"{where} = {value!r}: expected a value >= 0")
    return float(value)


def read_preset_file(path: str) -> dict[str, FrictionPreset]:
    """Read the user presets of a TOML file (see the module docstring).

    Raises:
        ConfigError: When the file is missing, not TOML, or a table has an unknown key
            or a non-numeric value (the message names file, preset and key).
    """
    where = f"plant.friction.preset_file = {path!r}"
    try:
        data = tomllib.loads(Path(path).expanduser().read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"{where}: cannot be read ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where}: not valid TOML ({exc})") from None
    presets = {}
    for name, table in data.items():
        if not isinstance(table, dict):
            raise ConfigError(f"{where}: {name} = {table!r}: expected a table [{name}] of keys")
        values: dict[str, Any] = {}
        joints = 0
        for key, value in table.items():
            at = f"{where}: [{name}] {key}"
            if key == "joints":
                if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                    raise ConfigError(f"{at} = {value!r}: expected a joint count >= 1")
                joints = value
            elif key not in PRESET_KEYS:
                raise ConfigError(f"{at}: unknown key (known: joints, {', '.join(PRESET_KEYS)})")
            elif isinstance(value, list):
                values[key] = tuple(_number(v, f"{at}[{i}]", key) for i, v in enumerate(value))
            else:
                values[key] = _number(value, at, key)
        presets[name] = FrictionPreset(name, values, joints, arm=f"[{name}] of {path!r}")
    return presets


def preset_changes(config: Any, n_joints: int, robot_name: str = "") -> dict[str, Any]:
    """The typed ``plant__friction__*`` changes ``config``'s preset makes (empty without one).

    :func:`fcc_pin.loop.simulation.resolve_run` writes them into the run's resolved config
    (:meth:`~fcc_pin.config.RunConfig.with_`), so its ``config.json`` shows the values that
    were simulated.
    """
    applied = apply_preset(config, n_joints, robot_name)
    if applied is config:
        return {}
    preset_keys = [k for k in PRESET_KEYS if getattr(applied, k) != getattr(config, k)]
    return {f"plant__friction__{k}": _plain(getattr(applied, k)) for k in preset_keys}


def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def apply_preset(config: Any, n_joints: int, robot_name: str = "") -> Any:
    """Return ``config`` (a FrictionConfig) with its ``preset``'s keys set; unchanged without one.

    Args:
        config: The friction config.
        n_joints: The robot's joint count.
        robot_name: The robot's name, for the refusal message.

    Raises:
        ConfigError: For an unknown preset, or one made for another joint count.
    """
    name = getattr(config, "preset", "")
    if not name:
        return config
    known = dict(PRESETS)
    if getattr(config, "preset_file", ""):
        known.update(read_preset_file(config.preset_file))
    if name not in known:
        raise ConfigError(
            f"plant.friction.preset = {name!r}: unknown; expected one of "
            f"{', '.join(map(repr, known))} (or a table of plant.friction.preset_file)"
        )
    preset = known[name]
    if preset.joints and preset.joints != n_joints:
        robot = f"robot {robot_name!r}" if robot_name else "this robot"
        raise ConfigError(
            f"plant.friction.preset = {name!r}: made for {preset.arm} with {preset.joints} "
            f"joints; {robot} has {n_joints}"
        )
    for key, value in preset.values.items():
        if isinstance(value, tuple) and len(value) != n_joints:
            raise ConfigError(
                f"plant.friction.preset = {name!r}: {key} has {len(value)} values; "
                f"expected {n_joints} (one per joint) or a number"
            )
    return dataclasses.replace(config, **preset.values)
