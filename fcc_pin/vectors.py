"""Per-joint values: a scalar for every joint or one value per joint."""

from __future__ import annotations

from typing import Any

import numpy as np

from fcc_pin.errors import ConfigError

Vector = float | tuple[float, ...]
"""A scalar applied to every joint, or one value per joint."""


def gt0(doc: str) -> dict[str, Any]:
    """Field metadata: every entry must be > 0; ``doc`` names the unit."""
    return {"gt": 0.0, "doc": doc}


def ge0(doc: str) -> dict[str, Any]:
    """Field metadata: every entry must be >= 0; ``doc`` names the unit."""
    return {"ge": 0.0, "doc": doc}


def per_joint(value: Vector | None, n: int, key: str, what: str = "joint") -> np.ndarray:
    """Expand a scalar-or-vector config value to a float array of length ``n``.

    Args:
        value: Scalar or sequence of ``n`` numbers.
        n: Number of joints.
        key: Dotted config key, for the error message.
        what: What one entry stands for, for the error message.

    Returns:
        A new float array of shape ``(n,)``.

    Raises:
        ConfigError: When a sequence does not have exactly ``n`` entries.
    """
    if value is None:
        raise ConfigError(f"{key} is not set: expected a number or {n} numbers")
    if isinstance(value, (int, float, np.integer, np.floating)):
        return np.full(n, float(value))
    if isinstance(value, str):
        raise ConfigError(
            f"{key} = {value!r}: expected a number or {n} numbers here "
            '("auto" values are resolved by fcc_pin.simulate for a given robot)'
        )
    array = np.asarray(value, dtype=float)
    if array.shape != (n,):
        raise ConfigError(
            f"{key} = {[float(x) for x in np.ravel(array)]!r}: expected a number or {n} numbers "
            f"(one per {what}), got {array.size}"
        )
    return array.copy()
