"""Stability boundaries of the TDE loop: simulated by K-section, predicted from the linear model.

Entry point: :func:`run_stability` (``fcc-pin stability``); the linear sampled-data
model is :mod:`.linear`, its predictions :mod:`.predict`, the search :mod:`.bisection`,
the simulated criterion :mod:`.simulated`. See ``docs/stability.md``.
"""

from fcc_pin.experiments.stability.bisection import Boundary, Search, run_searches
from fcc_pin.experiments.stability.boundaries import (
    StabilityReport,
    StabilitySettings,
    run_stability,
    settings_from,
)
from fcc_pin.experiments.stability.linear import LoopModel, loop_model, spectral_radius
from fcc_pin.experiments.stability.table import format_table

__all__ = [
    "Boundary",
    "LoopModel",
    "Search",
    "StabilityReport",
    "StabilitySettings",
    "format_table",
    "loop_model",
    "run_searches",
    "run_stability",
    "settings_from",
    "spectral_radius",
]
