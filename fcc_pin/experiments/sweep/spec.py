"""Sweep specifications: grids, random and Latin-hypercube samples, seed replicates.

A :class:`SweepSpec` is what the ``sweep`` command's options say:

- ``--grid key=v1,v2,…`` (values read like ``--set`` values, as TOML), ``--grid
  key=a:b:n`` (n evenly spaced values, both ends included) or ``--grid key=log:a:b:n``
  (geometric). Several grids give their Cartesian product, the first key slowest.
- ``--random key=lo:hi`` (or ``log:lo:hi``) and ``--lhs key=lo:hi``: ``--samples N``
  values per key drawn with ``--sample-seed S``, uniform (in log space for ``log:``) or
  as a Latin hypercube (one sample in each of the N equal strata of every key). The N
  samples are crossed with the grid.
- ``--seeds N``: every point is replicated with ``sim.seed`` = 0, …, N − 1.

:func:`expand` turns a spec and a base config into the sweep's points. The options'
dotted keys are the command line's; each is read once into a typed change
(:func:`change_key`: ``plant.friction.fc`` → ``plant__friction__fc``) and the points are
built with :func:`fcc_pin.config.replace`.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from fcc_pin.config import (
    RunConfig,
    config_from_dict,
    config_to_dict,
    merge_changes,
    parse_value,
)
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.sweep.sampling import SampleRange, draw_columns

__all__ = [
    "GridAxis",
    "Point",
    "SampleRange",
    "SweepSpec",
    "build_spec",
    "change_key",
    "expand",
    "key_unit",
    "parse_grid",
    "parse_range",
    "split_values",
]

SEED_KEY = "sim.seed"

MAX_POINTS = 10_000_000
"""Most points a sweep may have (its list is kept in memory and in ``sweep.json``)."""


@dataclass(frozen=True)
class GridAxis:
    """One ``--grid`` option.

    Attributes:
        key: Dotted config key.
        values: The values, in order (numbers, strings, lists …, as TOML reads them).
        kind: ``"list"`` (given one by one), ``"linear"`` (``a:b:n``) or ``"log"``.
        text: The option as given, ``key=…``.
    """

    key: str
    values: tuple[Any, ...]
    kind: Literal["list", "linear", "log"]
    text: str


@dataclass(frozen=True)
class SweepSpec:
    """A whole sweep specification (see the module docstring).

    Attributes:
        grid: The grid axes, the first one varying slowest.
        random: Keys sampled uniformly.
        lhs: Keys sampled as a Latin hypercube.
        samples: Number of random/LHS samples, or ``None`` without any.
        sample_seed: Seed of the random and LHS draws.
        seeds: Replicates per point with ``sim.seed`` = 0 … N − 1, or ``None`` to keep
            the base config's seed.
    """

    grid: tuple[GridAxis, ...] = ()
    random: tuple[SampleRange, ...] = ()
    lhs: tuple[SampleRange, ...] = ()
    samples: int | None = None
    sample_seed: int = 0
    seeds: int | None = None

    @property
    def keys(self) -> tuple[str, ...]:
        """The swept keys (grid, then random, then LHS), without ``sim.seed``."""
        return tuple(a.key for a in self.grid) + tuple(r.key for r in self.random + self.lhs)

    @property
    def sampled(self) -> bool:
        """Whether the points come from random or LHS draws."""
        return bool(self.random or self.lhs)

    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable dict; :meth:`from_json` reads it back."""
        return {
            "grid": [dataclasses.asdict(a) | {"values": list(a.values)} for a in self.grid],
            "random": [dataclasses.asdict(r) for r in self.random],
            "lhs": [dataclasses.asdict(r) for r in self.lhs],
            "samples": self.samples,
            "sample_seed": self.sample_seed,
            "seeds": self.seeds,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SweepSpec:
        """Rebuild a spec written by :meth:`to_json`."""
        return cls(
            grid=tuple(GridAxis(**(a | {"values": tuple(a["values"])})) for a in data["grid"]),
            random=tuple(SampleRange(**r) for r in data["random"]),
            lhs=tuple(SampleRange(**r) for r in data["lhs"]),
            samples=data["samples"],
            sample_seed=data["sample_seed"],
            seeds=data["seeds"],
        )


@dataclass(frozen=True)
class Point:
    """One point of a sweep.

    Attributes:
        index: Position in the sweep (0-based).
        values: Swept key → value, plus ``sim.seed`` with ``--seeds``.
        config: The base config with ``values`` applied; for a combination that no
            config accepts, its unchecked config dict (the engine runs it as an error
            point).
    """

    index: int
    values: dict[str, Any]
    config: RunConfig | dict[str, Any] = field(repr=False)


def split_values(text: str) -> list[str]:
    """Split ``v1,v2,…`` at the commas outside brackets, braces and quotes."""
    parts, depth, quote, start = [], 0, "", 0
    for i, char in enumerate(text):
        if quote:
            quote = "" if char == quote else quote
        elif char in "\"'":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts]


def _has_bare_colon(text: str) -> bool:
    return ":" in text and not any(c in text for c in "\"'[{")


def _number(raw: str, option: str, what: str) -> float:
    value = parse_value(raw)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{option}: {what} = {raw!r}: expected a finite number")
    return float(value)


def _split_option(text: str, option: str, form: str) -> tuple[str, str]:
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key or not raw or any(not part for part in key.split(".")):
        raise ConfigError(f"{option} {text!r}: expected {form}")
    return key, raw


def parse_grid(text: str) -> GridAxis:
    """Parse one ``--grid`` option: ``key=v1,v2,…``, ``key=a:b:n`` or ``key=log:a:b:n``.

    Raises:
        ConfigError: For a malformed option, n < 1, a = b with n > 1 or a log range
            that is not > 0 (the values themselves are checked by :func:`build_spec`).
    """
    option = f"--grid {text!r}"
    key, raw = _split_option(text, "--grid", "key=v1,v2,… or key=a:b:n or key=log:a:b:n")
    if not _has_bare_colon(raw):
        items = split_values(raw)
        if "" in items:
            raise ConfigError(f"{option}: an empty value; expected key=v1,v2,…")
        return GridAxis(key, tuple(parse_value(i) for i in items), "list", text)
    parts = [p.strip() for p in raw.split(":")]
    log = parts[0] == "log"
    if log:
        parts = parts[1:]
    if len(parts) != 3:
        raise ConfigError(f"{option}: expected key=a:b:n or key=log:a:b:n")
    a, b = _number(parts[0], option, "a"), _number(parts[1], option, "b")
    n = parse_value(parts[2])
    if isinstance(n, bool) or not isinstance(n, int):
        raise ConfigError(f"{option}: n = {parts[2]!r}: expected an integer count n >= 1")
    if not 1 <= n <= MAX_POINTS:
        raise ConfigError(f"{option}: n = {n}: expected n >= 1 values (at most {MAX_POINTS})")
    if n > 1 and a == b:
        raise ConfigError(f"{option}: a = b = {a:g} with n = {n}: expected a != b")
    if log and not (a > 0 and b > 0):
        raise ConfigError(f"{option}: a log range needs a > 0 and b > 0, got {a:g} and {b:g}")
    grid = np.geomspace(a, b, n) if log else np.linspace(a, b, n)
    values = [float(v) for v in grid]
    values[0] = a
    values[-1] = b if n > 1 else a
    return GridAxis(key, tuple(values), "log" if log else "linear", text)


def parse_range(text: str, option: str = "--random") -> SampleRange:
    """Parse one ``--random``/``--lhs`` option: ``key=lo:hi`` or ``key=log:lo:hi``.

    Raises:
        ConfigError: For a malformed option, lo >= hi or a log range that is not > 0.
    """
    where = f"{option} {text!r}"
    key, raw = _split_option(text, option, "key=lo:hi or key=log:lo:hi")
    parts = [p.strip() for p in raw.split(":")]
    log = parts[0] == "log"
    if log:
        parts = parts[1:]
    if len(parts) != 2:
        raise ConfigError(f"{where}: expected key=lo:hi or key=log:lo:hi")
    lo, hi = _number(parts[0], where, "lo"), _number(parts[1], where, "hi")
    if not lo < hi:
        raise ConfigError(f"{where}: lo = {lo:g}, hi = {hi:g}: expected lo < hi")
    if log and not lo > 0:
        raise ConfigError(f"{where}: a log range needs lo > 0, got {lo:g}")
    return SampleRange(key, lo, hi, log, text)


def change_key(key: str) -> str:
    """The typed change key (:func:`fcc_pin.config.replace`) of a dotted option key."""
    return key.replace(".", "__")


def _check_value(base: RunConfig, key: str, value: Any, option: str) -> RunConfig:
    """Apply ``key = value`` to ``base``; a ConfigError names the option, key and value."""
    try:
        return base.with_(**{change_key(key): value})
    except ConfigError as exc:
        raise ConfigError(f"{option}: {exc}") from None


def _lookup(config: Any, key: str) -> Any:
    node = config
    for part in key.split("."):
        node = getattr(node, part)
    return node


def build_spec(
    base: RunConfig,
    *,
    grid: Sequence[str] = (),
    random: Sequence[str] = (),
    lhs: Sequence[str] = (),
    samples: int | None = None,
    sample_seed: int = 0,
    seeds: int | None = None,
) -> SweepSpec:
    """Parse and check the sweep options against a base config.

    Every value of a grid and both ends of every range are applied to ``base`` and
    validated as a config, so a bad key or value fails here with the config's
    one-line message (an unknown key with its did-you-mean).

    Args:
        base: The base configuration (``--config`` plus ``--set``).
        grid: ``--grid`` options.
        random: ``--random`` options.
        lhs: ``--lhs`` options.
        samples: ``--samples``: draws of the random/LHS keys.
        sample_seed: ``--sample-seed``.
        seeds: ``--seeds``: replicates per point.

    Returns:
        The spec.

    Raises:
        ConfigError: On any invalid option or combination.
    """
    spec = SweepSpec(
        grid=tuple(parse_grid(t) for t in grid),
        random=tuple(parse_range(t, "--random") for t in random),
        lhs=tuple(parse_range(t, "--lhs") for t in lhs),
        samples=samples,
        sample_seed=sample_seed,
        seeds=seeds,
    )
    if not spec.keys:
        raise ConfigError("sweep: nothing to sweep; give at least one --grid, --random or --lhs")
    for key in spec.keys:
        if spec.keys.count(key) > 1:
            raise ConfigError(f"sweep: {key} is swept by more than one option")
    if seeds is not None:
        if seeds < 1:
            raise ConfigError(f"--seeds = {seeds}: expected an integer >= 1")
        if SEED_KEY in spec.keys:
            raise ConfigError(f"--seeds: {SEED_KEY} is also swept; give one or the other")
    if spec.sampled and (samples is None or samples < 1):
        raise ConfigError(f"--samples = {samples}: --random/--lhs need --samples N >= 1")
    if not spec.sampled and samples is not None:
        raise ConfigError(f"--samples = {samples}: only with --random or --lhs")
    total = math.prod(len(a.values) for a in spec.grid) * (samples or 1) * (seeds or 1)
    if total > MAX_POINTS:
        raise ConfigError(f"sweep: {total} points: expected at most {MAX_POINTS}")
    for axis in spec.grid:
        for value in axis.values:
            _check_value(base, axis.key, value, f"--grid {axis.text!r}")
    for option, ranges in (("--random", spec.random), ("--lhs", spec.lhs)):
        for r in ranges:
            config = _check_value(base, r.key, r.lo, f"{option} {r.text!r}")
            _check_value(base, r.key, r.hi, f"{option} {r.text!r}")
            if isinstance(_lookup(config, r.key), int):
                raise ConfigError(
                    f"{option} {r.text!r}: {r.key} takes integers, not a continuous range; "
                    "sweep it with --grid"
                )
    return spec


def draw_samples(spec: SweepSpec) -> list[dict[str, float]]:
    """The random and LHS samples of ``spec``, reproducible from ``spec.sample_seed``.

    Returns:
        ``spec.samples`` dicts of key → value (empty without random/LHS keys).
    """
    if not spec.sampled or spec.samples is None:
        return []
    columns = draw_columns(spec.random, spec.lhs, spec.samples, spec.sample_seed)
    return [{k: float(v[i]) for k, v in columns.items()} for i in range(spec.samples)]


def expand(spec: SweepSpec, base: RunConfig | Mapping[str, Any]) -> list[Point]:
    """Every point of the sweep: grid product × samples × seeds, in that nesting.

    A combination that no config accepts keeps its unchecked config dict, which the
    engine runs as an ``"error"`` point with the config's message.

    Args:
        spec: The sweep.
        base: The base configuration (or its dict).

    Returns:
        The points, indexed 0 … len − 1.

    Raises:
        ConfigError: For a base dict that is not a valid config.
    """
    base = base if isinstance(base, RunConfig) else config_from_dict(base)
    axes: list[list[list[tuple[str, Any]]]] = [[[(a.key, v)] for v in a.values] for a in spec.grid]
    axes.append([list(s.items()) for s in draw_samples(spec)] or [[]])
    axes.append([[(SEED_KEY, s)] for s in range(spec.seeds)] if spec.seeds else [[]])
    points = []
    for combo in itertools.product(*axes):
        values = dict(item for part in combo for item in part)
        changes = {change_key(k): v for k, v in values.items()}
        config: RunConfig | dict[str, Any]
        try:
            config = base.with_(**changes)
        except ConfigError:
            config = merge_changes(config_to_dict(base), changes)
        points.append(Point(len(points), values, config))
    return points


def key_unit(key: str, base: RunConfig | None = None) -> str:
    """The unit (or counted thing) of a config key from its field's metadata, or ``""``.

    Args:
        key: Dotted key, e.g. ``"plant.friction.fc"`` → ``"N·m"``.
        base: Config whose controller class resolves ``controller.*`` keys.
    """
    node: Any = base if base is not None else RunConfig()
    for part in key.split(".")[:-1]:
        node = getattr(node, part, None)
        if node is None or not dataclasses.is_dataclass(node):
            return ""
    names = {f.name: f for f in dataclasses.fields(node)}
    found = names.get(key.split(".")[-1])
    return "" if found is None else str(found.metadata.get("doc", ""))
