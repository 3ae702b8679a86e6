"""Config values checked against the dataclass annotations (the TOML/JSON boundary's rules).

:func:`convert` turns one value into a field's annotated type — a number, a per-joint
:data:`~fcc_pin.vectors.Vector`, a literal choice, a tuple or a nested section — or
raises a one-line :class:`~fcc_pin.errors.ConfigError` naming the dotted key, the value
and what was expected. :func:`build` does it for a whole section from a mapping, with
``controller`` sections built as the class its ``name`` selects. Both the loaders and
the typed replace of :mod:`fcc_pin.config` go through here, so a value is accepted or
refused with the same message whichever way it arrives.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import hashlib
import json
import math
import types
import typing
from collections.abc import Mapping, Sequence
from typing import Any, Literal, Union

import numpy as np

from fcc_pin.controllers.configs import CONFIGS, ControllerConfig
from fcc_pin.errors import ConfigError


def describe(value: Any) -> str:
    """``value`` as an error message shows it: strings quoted and escaped, else ``repr``."""
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # quoted, control characters escaped
    return repr(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def convert(value: Any, tp: Any, key: str, meta: Mapping[str, Any]) -> Any:
    """Convert ``value`` to annotation ``tp`` or raise a ConfigError naming ``key``.

    Args:
        value: The value as given (TOML/JSON scalar, list, mapping, dataclass, numpy).
        tp: The field's annotation (see :func:`field_types`).
        key: Dotted key named in errors, e.g. ``"plant.friction.fv"``.
        meta: The field's metadata (bounds ``gt``/``ge``/``le`` and the unit ``doc``).
    """
    origin = typing.get_origin(tp)
    if origin in (Union, types.UnionType):
        options = tuple(o for o in typing.get_args(tp) if o is not type(None))
        if len(options) < len(typing.get_args(tp)) and (value is None or value == "none"):
            return None
        literals = [o for o in options if typing.get_origin(o) is Literal]
        if isinstance(value, str) and literals:
            return convert(value, literals[0], key, meta)
        options = tuple(o for o in options if typing.get_origin(o) is not Literal)
        if set(options) == {float, tuple[float, ...]}:  # a Vector: scalar or per joint
            if _is_number(value):
                return convert(value, float, key, meta)
            if isinstance(value, (list, tuple, np.ndarray)):
                return convert(value, tuple[float, ...], key, meta)
            raise ConfigError(
                f"{key} = {describe(value)}: expected a number or a list of numbers "
                "(one per joint)"
            )
        errors = []
        for option in options:
            try:
                return convert(value, option, key, meta)
            except ConfigError as exc:
                errors.append(exc)
        raise errors[-1]
    if origin is Literal:
        choices = typing.get_args(tp)
        if value not in choices:
            close = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1)
            hint = f" (did you mean {describe(close[0])}?)" if close else ""
            raise ConfigError(
                f"{key} = {describe(value)}: expected one of "
                f"{', '.join(describe(c) for c in choices)}{hint}"
            )
        return value
    if origin is tuple:
        (item_tp, _ellipsis) = typing.get_args(tp)
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            if isinstance(value, np.ndarray):
                value = value.tolist()
            else:
                raise ConfigError(f"{key} = {describe(value)}: expected a list")
        return tuple(convert(v, item_tp, f"{key}[{i}]", meta) for i, v in enumerate(value))
    if tp is float:
        if not _is_number(value):
            raise ConfigError(f"{key} = {describe(value)}: expected a number")
        number = float(value)
        if not math.isfinite(number):
            raise ConfigError(f"{key} = {describe(value)}: expected a finite number")
        check_bounds(number, key, meta)
        return number
    if tp is int:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
            raise ConfigError(f"{key} = {describe(value)}: expected an integer")
        check_bounds(int(value), key, meta)
        return int(value)
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key} = {describe(value)}: expected true or false")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key} = {describe(value)}: expected a string")
        return value
    if dataclasses.is_dataclass(tp):
        return build(tp, value, key)
    raise TypeError(f"unsupported config annotation {tp!r} for {key}")  # pragma: no cover


def check_bounds(number: float, key: str, meta: Mapping[str, Any]) -> None:
    """Raise a ConfigError naming ``key`` when ``number`` is out of the field's bounds."""
    unit = f" {meta['doc']}" if "doc" in meta else ""
    if "gt" in meta and not number > meta["gt"]:
        raise ConfigError(f"{key} = {number!r}: expected a value > {meta['gt']}{unit}")
    if "ge" in meta and not number >= meta["ge"]:
        raise ConfigError(f"{key} = {number!r}: expected a value >= {meta['ge']}{unit}")
    if "le" in meta and not number <= meta["le"]:
        raise ConfigError(f"{key} = {number!r}: expected a value <= {meta['le']}{unit}")


@functools.cache
def field_types(cls: type) -> dict[str, Any]:
    """The evaluated annotation of every field of dataclass ``cls`` (cached per class)."""
    return typing.get_type_hints(cls)


@functools.cache
def fields_of(cls: type) -> dict[str, dataclasses.Field]:
    """Name → field of dataclass ``cls`` (cached per class)."""
    return {f.name: f for f in dataclasses.fields(cls)}


def unknown_key(key: str, cls: type, prefix: str) -> ConfigError:
    """The error for a key that dataclass ``cls`` (the section at ``prefix``) does not have."""
    where = prefix or "the configuration"
    names = [f.name for f in dataclasses.fields(cls)]
    dotted = f"{prefix}.{key}" if prefix else str(key)
    close = difflib.get_close_matches(str(key), names, n=1)
    hint = f"; did you mean {prefix + '.' if prefix else ''}{close[0]}?" if close else ""
    return ConfigError(f"unknown key {dotted}{hint} (known keys of {where}: {', '.join(names)})")


def is_controller(cls: type) -> bool:
    """True for the controller section (any :class:`ControllerConfig`)."""
    return isinstance(cls, type) and issubclass(cls, ControllerConfig)


def build(cls: type, data: Any, prefix: str) -> Any:
    """Build dataclass ``cls`` from mapping ``data``; unknown keys are errors.

    Args:
        cls: The section's dataclass; for a controller section, the class is the one
            ``data["name"]`` selects (default ``"fcc"``).
        data: Mapping of the section's keys, or an instance of ``cls`` (re-checked).
        prefix: Dotted key of the section (``""`` for the whole configuration).

    Raises:
        ConfigError: For an unknown key or a value of the wrong type or range.
    """
    where = prefix or "the configuration"
    if dataclasses.is_dataclass(data) and isinstance(data, cls):
        data = config_to_dict(data)
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where} = {describe(data)}: expected a table of keys")
    if is_controller(cls):
        cls = _controller_class(data, prefix)
    if "preset" in data and hasattr(cls, "expand_preset"):  # a named setup of the section
        data = cls.expand_preset(data, prefix)
    hints = field_types(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    for key in data:
        if key not in names:
            raise unknown_key(key, cls, prefix)
    kwargs = {}
    for f in dataclasses.fields(cls):
        if f.name in data:
            dotted = f"{prefix}.{f.name}" if prefix else f.name
            kwargs[f.name] = convert(data[f.name], hints[f.name], dotted, f.metadata)
    return cls(**kwargs)


def controller_config_class(name: str) -> type[ControllerConfig] | None:
    """The parameter class of controller ``name``, or ``None`` if no controller has it.

    Built-ins come from :data:`~fcc_pin.controllers.configs.CONFIGS` without importing
    any kernel; another name is looked up in the registry, which then loads (and with it
    the plugins of entry point group ``fcc_pin.controllers``).
    """
    if name in CONFIGS:
        return CONFIGS[name]
    from fcc_pin.controllers.registry import CONTROLLERS  # compiles kernels: only here

    spec = CONTROLLERS.get(name)
    return None if spec is None else spec.config


def controller_names() -> list[str]:
    """Every registered controller's name, plugins included (loads the registry)."""
    from fcc_pin.controllers.registry import CONTROLLERS

    return list(CONTROLLERS)


def _controller_class(data: Mapping[str, Any], prefix: str) -> type:
    """The controller config class ``data["name"]`` selects, or a ConfigError naming it."""
    name = data.get("name", "fcc")
    cls = controller_config_class(name) if isinstance(name, str) else None
    if cls is None:
        names = controller_names()
        close = difflib.get_close_matches(str(name), names, n=1)
        hint = f" (did you mean {describe(close[0])}?)" if close else ""
        raise ConfigError(
            f"{prefix}.name = {describe(name)}: expected one of "
            f"{', '.join(describe(c) for c in names)}{hint}"
        )
    return cls


def config_to_dict(config: Any) -> dict[str, Any]:
    """Return a JSON-serialisable nested dict of a config dataclass (tuples become lists)."""

    def plain(value: Any) -> Any:
        if isinstance(value, tuple):
            return [plain(v) for v in value]
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        return value

    return plain(dataclasses.asdict(config))


def config_hash(config: Any) -> str:
    """Stable content hash of a config (a :class:`~fcc_pin.config.RunConfig`): SHA-256 (hex).

    The hash is of the config's canonical JSON.

    Equal configs (``==``) hash alike — a list and a tuple, ``5`` and ``5.0``, a numpy
    and a Python number give one hash — on every machine and Python version: keys
    sorted, no whitespace, numbers as floats in their shortest round-trip form.
    """
    text = json.dumps(_canonical(config), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _canonical(value: Any) -> Any:
    """``value`` as plain JSON data, every non-bool number a float."""
    if dataclasses.is_dataclass(value):
        return {f.name: _canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (tuple, list)):
        return [_canonical(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in value.items()}
    if hasattr(value, "tolist"):  # a numpy array or scalar
        return _canonical(value.tolist())
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return value
