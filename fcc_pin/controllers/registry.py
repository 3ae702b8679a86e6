"""The registry of controllers: ``controller.name`` → its spec, and building one.

Imported on first use through :mod:`fcc_pin.controllers` (it imports every
controller's numba kernels).
"""

from __future__ import annotations

import numbers
from typing import TYPE_CHECKING

from fcc_pin.controllers.base import Controller, ControllerConfig, ControllerSpec
from fcc_pin.controllers.configs import (
    CTCConfig,
    FCCConfig,
    FLSConfig,
    IVFConfig,
    NTSMConfig,
    TDCConfig,
)
from fcc_pin.controllers.ctc import CTC
from fcc_pin.controllers.fcc import FCC
from fcc_pin.controllers.fls import FLS
from fcc_pin.controllers.ivf import IVF
from fcc_pin.controllers.ntsm import NTSM
from fcc_pin.controllers.tdc import TDC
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
"""The registry: ``controller.name`` → its config class, controller class and description."""


def make_controller(
    config: ControllerConfig,
    n_joints: int,
    period: float,
    model: pin.Model | None = None,
) -> Controller:
    """Instantiate the controller of a parameter object.

    ``fcc_pin.make_controller`` also takes a name and ``controller.*`` keys.

    Args:
        config: The controller's parameters.
        n_joints: Number of controlled joints.
        period: Control period L (s).
        model: Rigid-body model for model-based controllers (``spec.model_based``);
            the controller copies it. Ignored by model-free controllers.

    Raises:
        ConfigError: For non-positive sizes, or when a model-based controller gets no
            ``model``.
    """
    if isinstance(n_joints, bool) or not isinstance(n_joints, numbers.Integral) or n_joints < 1:
        raise ConfigError(f"n_joints = {n_joints!r}: expected an integer >= 1")
    if isinstance(period, bool) or not isinstance(period, numbers.Real) or not period > 0:
        raise ConfigError(f"period = {period!r}: expected a control period > 0 (s)")
    n_joints, period = int(n_joints), float(period)
    spec = CONTROLLERS[config.name]
    if spec.model_based:
        if model is None:
            raise ConfigError(
                f'controller.name = "{config.name}" is model-based and needs the robot\'s '
                "pinocchio model: make_controller(config, n_joints, period, model=robot.model)"
            )
        return spec.controller(config, n_joints, period, model=model)
    return spec.controller(config, n_joints, period)


__all__ = ["CONTROLLERS", "make_controller"]
