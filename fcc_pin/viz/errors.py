"""The two errors raised by :mod:`fcc_pin.viz`."""

from __future__ import annotations

from fcc_pin.errors import FccPinError

__all__ = ["ViewerServerError", "VisualizationError"]


class VisualizationError(FccPinError, ValueError):
    """Bad input to a visualisation function (array shape, robot without geometry …)."""


class ViewerServerError(FccPinError, RuntimeError):
    """The meshcat server could not be started or stopped answering."""
