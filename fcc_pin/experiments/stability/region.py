"""FCC's stable region in the (η, L) plane: a coarse grid of runs and the bisected boundary.

The grid spans η from a thirtieth to three times the simulated η_max (at the nominal
s_max) and L from half the nominal period to 1.3 × the larger simulated L_max of TDC and
FCC. For every grid L the boundary η_max(L) is bisected with the same criterion
(:mod:`.simulated`); where even small η are unstable (beyond TDC's own L_max) the
boundary is absent. Every run of a round, grid and searches, goes in one batch.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcc_pin.experiments.stability.bisection import ETA_RANGE, Boundary, Search, run_searches
from fcc_pin.experiments.stability.simulated import Evaluator, Point

__all__ = ["GRID_ETAS", "GRID_PERIODS", "Region", "run_region"]

GRID_PERIODS = 6
"""Control periods of the grid (the nominal one included)."""
GRID_ETAS = 6
"""Adaptation rates of the grid."""
REGION_RTOL = 0.1
"""Tolerance of the boundary's searches (at least the settings' one)."""


@dataclass(frozen=True)
class Region:
    """The (η, L) grid of FCC at one s_max.

    Attributes:
        s_max: Membership span (rad/s).
        periods: Grid control periods L (s), ascending.
        etas: Grid adaptation rates η (1/s²), ascending.
        stable: ``stable[i][j]`` for ``periods[i]``, ``etas[j]``.
        reasons: The criterion's reason per grid point (``"stable"``, ``"chatters"`` …).
        boundary: Bisected η_max at each grid L, ``None`` where none was found.
        boundary_notes: Why a boundary is missing (``""`` when found).
        nominal: (η, L) of the nominal point.
        tdc_L_max: TDC's simulated L_max (s), the η → 0 limit, or ``None``.
        fcc_L_max: FCC's simulated L_max (s) at the nominal η, or ``None``.
    """

    s_max: float
    periods: list[float]
    etas: list[float]
    stable: list[list[bool]]
    reasons: list[list[str]]
    boundary: list[float | None]
    boundary_notes: list[str]
    nominal: tuple[float, float]
    tdc_L_max: float | None
    fcc_L_max: float | None

    def to_json(self) -> dict[str, Any]:
        """Plain dict for JSON."""
        return {
            "s_max": self.s_max,
            "periods": self.periods,
            "etas": self.etas,
            "stable": self.stable,
            "reasons": self.reasons,
            "boundary_eta_max": self.boundary,
            "boundary_notes": self.boundary_notes,
            "nominal": list(self.nominal),
            "tdc_L_max": self.tdc_L_max,
            "fcc_L_max": self.fcc_L_max,
        }


def _stable_end(boundary: Boundary | None) -> float | None:
    if boundary is None or boundary.limited or boundary.stable is None:
        return None
    return boundary.stable


def run_region(
    setup: Any,
    settings: Any,
    evaluator: Evaluator,
    simulated: Mapping[str, Boundary],
    progress: Callable[[str], None] | None = None,
) -> Region:
    """Run the grid and the boundary searches (see the module docstring).

    Args:
        setup: The :class:`~.boundaries.Setup`.
        settings: The :class:`~.boundaries.StabilitySettings`.
        evaluator: The evaluator of the simulated searches (its cache is reused).
        simulated: The simulated boundaries (keys as in :func:`~.boundaries.run_stability`).
        progress: Called with one-line messages.
    """
    nominal = setup.nominal
    L0 = float(nominal["period"])
    s0 = float(np.atleast_1d(nominal["s_max"])[0])
    eta0 = float(np.atleast_1d(nominal["eta"])[0])
    tdc_L = _stable_end(simulated.get("tdc/L_max"))
    fcc_L = _stable_end(simulated.get("fcc/L_max"))
    eta_max = _stable_end(simulated.get(f"fcc/eta_max/{s0:g}"))
    centre = eta_max or (eta0 if eta0 > 0 else 1000.0)
    top = 1.3 * max(x for x in (tdc_L, fcc_L, L0) if x is not None)
    periods = sorted({*np.geomspace(0.5 * L0, top, GRID_PERIODS - 1).tolist(), L0})
    etas = np.geomspace(centre / 30.0, 3.0 * centre, GRID_ETAS).tolist()
    grid = [Point("fcc", period=L, eta=e, s_max=s0) for L in periods for e in etas]
    verdicts = evaluator.verdicts(grid)
    if progress is not None:
        progress(f"(η, L) grid: {len(grid)} runs, {sum(not ok for ok, _ in verdicts)} unstable")
    rtol = max(settings.rtol, REGION_RTOL)
    start = min(max(centre, ETA_RANGE[0]), ETA_RANGE[1])
    searches = [
        Search(f"eta_max@{L:g}", start, True, *ETA_RANGE, factor=4.0, rtol=rtol,
               payload=lambda x, L=L: Point("fcc", period=L, eta=x, s_max=s0))
        for L in periods
    ]  # fmt: skip
    found = run_searches(searches, evaluator, k=settings.k, progress=progress)
    boundary: list[float | None] = []
    notes: list[str] = []
    for L in periods:
        b = found[f"eta_max@{L:g}"]
        value = _stable_end(b)
        boundary.append(value)
        if value is not None:
            notes.append("")
        elif b.limited and b.stable is not None:
            notes.append(f"stable up to η = {b.stable:g}")
        else:
            notes.append("unstable for every η tried")
    m = len(etas)
    return Region(
        s_max=s0,
        periods=[float(x) for x in periods],
        etas=[float(x) for x in etas],
        stable=[[bool(verdicts[i * m + j][0]) for j in range(m)] for i in range(len(periods))],
        reasons=[[verdicts[i * m + j][1] for j in range(m)] for i in range(len(periods))],
        boundary=boundary,
        boundary_notes=notes,
        nominal=(eta0, L0),
        tdc_L_max=tdc_L,
        fcc_L_max=fcc_L,
    )
