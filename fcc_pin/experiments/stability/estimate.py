"""How many runs the stability searches will take, for the time estimate up front.

A continuous search evaluates its start, brackets the boundary in one round of ``k``
outward steps ``factor¹ … factorᵏ`` (a crossing lies between two neighbours, a bracket of
log(factor)), then K-sections it: the bracket shrinks by k + 1 per round down to
log(1 + rtol). An integer search (a delay) is done once it is bracketed. Boundaries far
from the start take more bracketing rounds (the step doubles each time), runs that
diverge stop early, and the cache saves repeats: the count is the typical case, not a
bound.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from fcc_pin.config import RunConfig
from fcc_pin.experiments.stability.bisection import Search
from fcc_pin.experiments.stability.simulated import Point, point_config

__all__ = ["expected_runs", "expected_configs"]


def expected_runs(search: Search, k: int) -> int:
    """Runs one search typically takes: 1 + k (bracketing) + k per K-section round.

    Args:
        search: The search (its factor, rtol and integer flag).
        k: Candidates per round (≥ 1).
    """
    if search.integer:
        return 1 + k
    bracket, tolerance = math.log(search.factor), math.log1p(search.rtol)
    rounds = max(0, math.ceil(math.log(bracket / tolerance) / math.log(k + 1)))
    return 1 + k + rounds * k


def expected_configs(
    bases: dict[str, RunConfig],
    searches: Sequence[Search],
    k: int,
    fixed_step: bool,
    extra: Sequence[tuple[Point, int]] = (),
) -> list[RunConfig]:
    """One config per expected run: each search's start point, repeated.

    Args:
        bases: ``"tdc"``/``"fcc"`` → nominal config.
        searches: The simulated searches.
        k: Candidates per round.
        fixed_step: See :func:`~fcc_pin.experiments.stability.simulated.point_config`.
        extra: (point, runs) of further work priced at that point (the (η, L) grid).
    """
    configs: list[RunConfig] = []
    for search in searches:
        point: Any = search.payload(search.start)
        configs += [point_config(bases, point, fixed_step)] * expected_runs(search, k)
    for point, runs in extra:
        configs += [point_config(bases, point, fixed_step)] * runs
    return configs
