"""Model-free controllers and their registry.

``CONTROLLERS`` maps a controller's name (``controller.name`` in a config) to its
:class:`~fcc_pin.controllers.base.ControllerSpec`.
"""

from __future__ import annotations

from fcc_pin.controllers.base import (
    OBS_ROWS,
    Controller,
    ControllerConfig,
    ControllerSpec,
)
from fcc_pin.controllers.fcc import FCC, FCCConfig
from fcc_pin.controllers.tdc import TDC, TDCConfig

CONTROLLERS: dict[str, ControllerSpec] = {
    "tdc": ControllerSpec(TDCConfig, TDC, "time-delay control, eq. 11"),
    "fcc": ControllerSpec(FCCConfig, FCC, "TDE + adaptive fuzzy logic system, eqs. 16-26"),
}


def make_controller(config: ControllerConfig, n_joints: int, period: float) -> Controller:
    """Instantiate the controller named by ``config.name``."""
    return CONTROLLERS[config.name].controller(config, n_joints, period)


__all__ = [
    "CONTROLLERS",
    "OBS_ROWS",
    "Controller",
    "ControllerConfig",
    "ControllerSpec",
    "FCC",
    "FCCConfig",
    "TDC",
    "TDCConfig",
    "make_controller",
]
