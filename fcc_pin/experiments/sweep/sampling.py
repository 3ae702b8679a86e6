"""Seeded draws of a sweep's random and Latin-hypercube keys (numpy only)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["SampleRange", "draw_columns", "latin_hypercube"]


@dataclass(frozen=True)
class SampleRange:
    """One ``--random`` or ``--lhs`` option: a key and its range.

    Attributes:
        key: Dotted config key.
        lo: Lower end (the key's unit).
        hi: Upper end, > ``lo``.
        log: Whether values are spread evenly in log space (both ends > 0).
        text: The option as given, ``key=…``, for error messages (``""`` for a range
            that no option gave, e.g. a tuning search space).
    """

    key: str
    lo: float
    hi: float
    log: bool
    text: str = ""


def latin_hypercube(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` values in [0, 1), exactly one in each stratum [k/n, (k+1)/n), shuffled.

    Args:
        rng: The generator (one permutation and ``n`` uniforms are drawn).
        n: Number of samples (and strata).
    """
    return (rng.permutation(n) + rng.random(n)) / n


def _scale(unit: np.ndarray, r: SampleRange) -> np.ndarray:
    """Map [0, 1) onto [lo, hi), linearly or in log space."""
    if r.log:
        return np.exp(math.log(r.lo) + unit * (math.log(r.hi) - math.log(r.lo)))
    return r.lo + unit * (r.hi - r.lo)


def draw_columns(
    random: Sequence[SampleRange], lhs: Sequence[SampleRange], n: int, seed: int
) -> dict[str, np.ndarray]:
    """Draw ``n`` values per key, reproducibly from ``seed``.

    The uniform keys are drawn first, one column after another, then the Latin-hypercube
    keys (each its own permutation of the ``n`` strata, so every key has exactly one
    sample per stratum of its range, in log space for a ``log:`` range).

    Args:
        random: Keys drawn uniformly.
        lhs: Keys drawn as a Latin hypercube.
        n: Samples per key.
        seed: Seed of :func:`numpy.random.default_rng`.

    Returns:
        Key → array of ``n`` values (the key's unit).
    """
    rng = np.random.default_rng(seed)
    columns: dict[str, np.ndarray] = {}
    for r in random:
        columns[r.key] = _scale(rng.random(n), r)
    for r in lhs:
        columns[r.key] = _scale(latin_hypercube(rng, n), r)
    return columns
