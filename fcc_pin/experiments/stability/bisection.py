"""Boundary searches that evaluate several candidates per round (K-section).

A :class:`Search` looks for the boundary of a stability predicate along one quantity
(L, η, an M̄ scale, a delay). Continuous quantities are searched on a log scale,
integers (delays) on the integers. Each round a search proposes up to ``k`` candidates;
:func:`run_searches` evaluates the candidates of *every* unfinished search in one batch
(one call of ``evaluate``), so a round costs one batch of simulations, not one run.

A round first *brackets* the boundary by stepping away from the known point by
``factor``, ``factor²`` … ``factorᵏ`` (1, 2 … k for integers), the step doubling in each
further round that fails to bracket, then *K-sections* the bracket with ``k`` points
evenly spaced in log x: the bracket shrinks by k + 1 per round, so the number of rounds
is about log(bracket/tolerance)/log(k + 1).

Orientation: ``stable_below = True`` means stable for x below the boundary (L, η, the
upper M̄ limit, the delay: find the largest stable x); ``False`` means stable above it
(the lower M̄ limit: find the smallest stable x). If the predicate is not monotone the
search follows the first crossing from the start point and records ``monotone = False``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["ETA_RANGE", "Boundary", "Search", "run_searches"]

ETA_RANGE = (1.0, 1e8)
"""Search range of η (1/s²), shared by the boundary and the region searches."""


@dataclass(frozen=True)
class Boundary:
    """Where one search ended.

    Attributes:
        stable: The stable value closest to the boundary (``None``: none found in range).
        unstable: The unstable value closest to the boundary (``None``: none in range).
        evaluations: Predicate evaluations spent.
        rounds: Rounds (batches) taken.
        monotone: False when a stable value was seen beyond an unstable one.
        limited: ``"lower"``/``"upper"`` when the search stopped at that end of its
            range without finding the boundary, else ``""``.
    """

    stable: float | None
    unstable: float | None
    evaluations: int
    rounds: int
    monotone: bool
    limited: str = ""

    def to_json(self) -> dict[str, Any]:
        """Plain dict for JSON."""
        return {
            "stable": self.stable,
            "unstable": self.unstable,
            "evaluations": self.evaluations,
            "rounds": self.rounds,
            "monotone": self.monotone,
            "limited": self.limited,
        }


@dataclass
class Search:
    """One boundary search; ``start`` is evaluated in the first round.

    Attributes:
        key: Identifier of the search (e.g. ``"tdc/L_max"``).
        start: Starting value (> 0; ≥ 0 for integers).
        stable_below: Orientation (see the module docstring).
        lower: Smallest value the search may try.
        upper: Largest value the search may try.
        factor: Bracketing step (> 1) for continuous searches.
        rtol: Stop when unstable/stable (or its inverse) ≤ 1 + rtol.
        integer: Search the integers (stop when the two are neighbours).
        payload: Anything the evaluator needs (base config, controller …).
    """

    key: str
    start: float
    stable_below: bool = True
    lower: float = 0.0
    upper: float = math.inf
    factor: float = 2.0
    rtol: float = 0.05
    integer: bool = False
    payload: Any = None
    stable: float | None = None
    unstable: float | None = None
    evaluations: int = 0
    rounds: int = 0
    monotone: bool = True
    seen: dict[float, bool] = field(default_factory=dict)
    _expansions: int = 0

    def __post_init__(self) -> None:
        if not self.lower <= self.start <= self.upper:
            raise ValueError(f"{self.key}: start {self.start} outside [{self.lower}, {self.upper}]")
        if not self.integer and (self.start <= 0 or self.lower <= 0 or self.factor <= 1):
            raise ValueError(f"{self.key}: a log-scale search needs positive values, factor > 1")

    # -- the search in "u" coordinates, where stable means small u -------------------
    def _u(self, x: float) -> float:
        v = float(x) if self.integer else (math.log(x) if x > 0 else -math.inf)
        return v if self.stable_below else -v

    def _x(self, u: float) -> float:
        v = u if self.stable_below else -u
        x = float(round(v)) if self.integer else math.exp(v)
        for end in (self.lower, self.upper):  # snap round-off onto the range's ends
            if math.isfinite(end) and abs(x - end) <= 1e-12 * max(abs(end), 1.0):
                x = float(end)
        return min(max(x, self.lower), self.upper)

    def _range(self) -> tuple[float, float]:
        a, b = self._u(self.lower), self._u(self.upper)
        return min(a, b), max(a, b)

    @property
    def limited(self) -> str:
        """``"lower"``/``"upper"`` when the range end was reached without a crossing."""
        u_lo, u_hi = self._range()
        if self.unstable is None and self.stable is not None and self._u(self.stable) >= u_hi:
            return "upper" if self.stable_below else "lower"
        if self.stable is None and self.unstable is not None and self._u(self.unstable) <= u_lo:
            return "lower" if self.stable_below else "upper"
        return ""

    @property
    def done(self) -> bool:
        """Whether the boundary is located to the tolerance or the range is exhausted."""
        if self.limited:
            return True
        if self.stable is None or self.unstable is None:
            return False
        if self.integer:
            return abs(self.unstable - self.stable) <= 1
        return abs(math.log(self.unstable / self.stable)) <= math.log1p(self.rtol)

    def candidates(self, k: int) -> list[float]:
        """Up to ``k`` new values to evaluate this round (empty when done)."""
        if not self.seen:
            return [float(self.start)]
        if self.done:
            return []
        # outward steps double every round they fail to bracket: far boundaries are
        # reached in O(log) rounds even with k = 1
        unit = (1.0 if self.integer else math.log(self.factor)) * 2.0**self._expansions
        steps = [unit * (j + 1) for j in range(k)]
        if self.unstable is None:  # step outwards from the stable side
            us = [self._u(self.stable) + d for d in steps]  # type: ignore[arg-type]
        elif self.stable is None:  # step back from the unstable side
            us = [self._u(self.unstable) - d for d in steps]
        else:
            a, b = self._u(self.stable), self._u(self.unstable)
            us = [a + (b - a) * (j + 1) / (k + 1) for j in range(k)]
        out: list[float] = []
        for x in (self._x(u) for u in us):
            if x not in self.seen and x not in out:
                out.append(x)
        return out

    def update(self, xs: Sequence[float], verdicts: Sequence[bool]) -> None:
        """Record the verdicts (True = stable) of values proposed by :meth:`candidates`.

        The bracket is the first crossing met walking away from the start value.
        """
        self.rounds += 1
        for x, ok in zip(xs, verdicts, strict=True):
            self.evaluations += 1
            self.seen[float(x)] = bool(ok)
        start = float(self.start)
        if start not in self.seen:
            return
        order = sorted(self.seen, key=self._u)
        if self.seen[start]:
            walk = [x for x in order if self._u(x) >= self._u(start)]
        else:
            walk = [x for x in reversed(order) if self._u(x) <= self._u(start)]
        first = self.seen[start]
        edge, other = start, None
        for x in walk:
            if self.seen[x] == first:
                edge = x
            else:
                other = x
                break
        self.stable, self.unstable = (edge, other) if first else (other, edge)
        stable_u = [self._u(x) for x in order if self.seen[x]]
        unstable_u = [self._u(x) for x in order if not self.seen[x]]
        if stable_u and unstable_u and max(stable_u) > min(unstable_u):
            self.monotone = False
        if (self.stable is None or self.unstable is None) and len(self.seen) > 1:
            self._expansions += 1

    def boundary(self) -> Boundary:
        """The result so far."""
        return Boundary(
            stable=self.stable,
            unstable=self.unstable,
            evaluations=self.evaluations,
            rounds=self.rounds,
            monotone=self.monotone,
            limited=self.limited,
        )


Evaluate = Callable[[list[tuple[Search, float]]], list[bool]]
"""``evaluate(points)``: stable (True) or not for each (search, value), in one batch."""


def run_searches(
    searches: Sequence[Search],
    evaluate: Evaluate,
    k: int = 3,
    max_rounds: int = 30,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Boundary]:
    """Advance every search a round at a time, all candidates of a round in one batch.

    Args:
        searches: The searches (their keys must be unique).
        evaluate: The batch predicate.
        k: Candidates per search and round.
        max_rounds: Safety stop (rounds).
        progress: Called with a one-line message after each round.

    Returns:
        Key → :class:`Boundary`.
    """
    if k < 1:
        raise ValueError(f"k = {k}: expected at least one candidate per round")
    for round_ in range(1, max_rounds + 1):
        points = [(s, x) for s in searches for x in s.candidates(k)]
        if not points:
            break
        verdicts = evaluate(points)
        for s in searches:
            mine = [(x, v) for (t, x), v in zip(points, verdicts, strict=True) if t is s]
            if mine:
                s.update([x for x, _ in mine], [v for _, v in mine])
        if progress is not None:
            left = sum(not s.done for s in searches)
            progress(f"round {round_}: {len(points)} runs, {left} searches left")
    return {s.key: s.boundary() for s in searches}
