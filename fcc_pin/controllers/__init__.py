"""Controllers and their registry.

``CONTROLLERS`` maps a controller's name (``controller.name`` in a config) to its
:class:`~fcc_pin.controllers.base.ControllerSpec`. Model-free controllers are built
from (config, n_joints, period); model-based ones (``spec.model_based``, e.g. ``ctc``)
also need the robot's rigid-body model, passed as ``make_controller(..., model=...)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fcc_pin.controllers.base import (
    OBS_ROWS,
    Controller,
    ControllerConfig,
    ControllerSpec,
)
from fcc_pin.controllers.ctc import CTC, CTCConfig
from fcc_pin.controllers.fcc import FCC, FCCConfig
from fcc_pin.controllers.fls import FLS, FLSConfig
from fcc_pin.controllers.ivf import IVF, IVFConfig
from fcc_pin.controllers.ntsm import NTSM, NTSMConfig
from fcc_pin.controllers.tdc import TDC, TDCConfig
from fcc_pin.errors import ConfigError

if TYPE_CHECKING:
    import pinocchio as pin

CONTROLLERS: dict[str, ControllerSpec] = {
    "tdc": ControllerSpec(TDCConfig, TDC, "time-delay control, eq. 11"),
    "fcc": ControllerSpec(FCCConfig, FCC, "TDE + adaptive fuzzy logic system, eqs. 16-26"),
    "ntsm": ControllerSpec(NTSMConfig, NTSM, "TDE + nonsingular terminal sliding mode (Jin 2009)"),
    "ivf": ControllerSpec(IVFConfig, IVF, "TDE + ideal velocity feedback (Jin 2008)"),
    "fls": ControllerSpec(FLSConfig, FLS, "TDE + fixed fuzzy logic system (Bae), FCC with eta = 0"),
    "ctc": ControllerSpec(
        CTCConfig, CTC, "computed torque on a rigid-body model copy (no friction)", model_based=True
    ),
}


def make_controller(
    config: ControllerConfig, n_joints: int, period: float, model: pin.Model | None = None
) -> Controller:
    """Instantiate the controller named by ``config.name``.

    Args:
        config: The controller's parameters.
        n_joints: Number of controlled joints.
        period: Control period L (s).
        model: Rigid-body model for model-based controllers (``spec.model_based``);
            the controller copies it. Ignored by model-free controllers.

    Raises:
        ConfigError: When a model-based controller gets no ``model``.
    """
    spec = CONTROLLERS[config.name]
    if spec.model_based:
        if model is None:
            raise ConfigError(
                f'controller.name = "{config.name}" is model-based and needs the robot\'s '
                "pinocchio model: make_controller(config, n_joints, period, model=robot.model)"
            )
        return spec.controller(config, n_joints, period, model=model)
    return spec.controller(config, n_joints, period)


__all__ = [
    "CONTROLLERS",
    "CTC",
    "CTCConfig",
    "FCC",
    "FCCConfig",
    "FLS",
    "FLSConfig",
    "IVF",
    "IVFConfig",
    "NTSM",
    "NTSMConfig",
    "OBS_ROWS",
    "TDC",
    "TDCConfig",
    "Controller",
    "ControllerConfig",
    "ControllerSpec",
    "make_controller",
]
