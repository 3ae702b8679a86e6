"""The tracking metrics, re-exported: they live in :mod:`fcc_pin.runs.metrics`.

A run's outcome carries its metrics, so the metrics sit in the run layer, below
``experiments`` (every import points one way); this module keeps the old import path.
"""

from fcc_pin.runs.metrics import (
    Metrics,
    compute_metrics,
    error_metrics,
    improvement,
    window_series,
    window_slice,
)

__all__ = [
    "Metrics",
    "compute_metrics",
    "error_metrics",
    "improvement",
    "window_series",
    "window_slice",
]
