"""The registry of controllers: ``controller.name`` → its spec, and building one.

Imported on first use through :mod:`fcc_pin.controllers` (it imports every
controller's numba kernels). The built-ins come first; controllers of other packages
join through entry points in group ``fcc_pin.controllers``
(:mod:`fcc_pin.controllers.plugins`, docs/plugins.md), loaded on the first look-up of
another name or listing.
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
    OracleConfig,
    TDCConfig,
)
from fcc_pin.controllers.ctc import CTC
from fcc_pin.controllers.fcc import FCC
from fcc_pin.controllers.fls import FLS
from fcc_pin.controllers.ivf import IVF
from fcc_pin.controllers.ntsm import NTSM
from fcc_pin.controllers.oracle import Oracle
from fcc_pin.controllers.plugins import ControllerRegistry
from fcc_pin.controllers.tdc import TDC
from fcc_pin.errors import ConfigError

if TYPE_CHECKING:
    import pinocchio as pin

_BUILTINS: dict[str, ControllerSpec] = {
    "tdc": ControllerSpec(TDCConfig, TDC, "time-delay control, eq. 11"),
    "fcc": ControllerSpec(FCCConfig, FCC, "TDE + adaptive fuzzy logic system, eqs. 16-26"),
    "ntsm": ControllerSpec(NTSMConfig, NTSM, "TDE + nonsingular terminal sliding mode (Jin 2009)"),
    "ivf": ControllerSpec(IVFConfig, IVF, "TDE + ideal velocity feedback (Jin 2008)"),
    "fls": ControllerSpec(FLSConfig, FLS, "TDE + fixed fuzzy logic system (Bae), FCC with eta = 0"),
    "ctc": ControllerSpec(
        CTCConfig, CTC, "computed torque on a rigid-body model copy (no friction)", model_based=True
    ),
    "ctc-oracle": ControllerSpec(
        OracleConfig,
        Oracle,
        "computed torque + exact friction law on copies (benchmark oracle)",
        model_based=True,
        friction_based=True,
    ),
}

CONTROLLERS: ControllerRegistry = ControllerRegistry(_BUILTINS)
"""The registry: ``controller.name`` → its config class, controller class and description.

A read-only mapping: the built-ins above, then the plugins of entry point group
``fcc_pin.controllers`` (loaded on the first look-up of another name or listing)."""


def registered() -> dict[str, ControllerSpec]:
    """Every registered controller, plugins included: name → spec, built-ins first.

    Plugins are discovered on the first call in a process (and in each worker process
    on its first use). A plugin that failed to load is listed too: its runs fail with
    its message (:func:`plugin_errors`). Read it at call time, not at import time.
    """
    return dict(CONTROLLERS)


def plugin_errors() -> dict[str, str]:
    """Plugin name → one-line reason it was refused (a name collision) or cannot run."""
    return CONTROLLERS.errors


def reload_plugins() -> dict[str, ControllerSpec]:
    """Read the entry points again (after installing a plugin in a running process).

    Returns:
        The plugins now registered (name → spec).
    """
    CONTROLLERS.load(reload=True)
    return CONTROLLERS.plugins


def make_controller(
    config: ControllerConfig,
    n_joints: int,
    period: float,
    model: pin.Model | None = None,
    friction: object = None,
    payload: object = None,
) -> Controller:
    """Instantiate the controller of a parameter object.

    ``fcc_pin.make_controller`` also takes a name and ``controller.*`` keys.

    Args:
        config: The controller's parameters.
        n_joints: Number of controlled joints.
        period: Control period L (s).
        model: Rigid-body model for model-based controllers (``spec.model_based``);
            the controller copies it. Ignored by model-free controllers.
        friction: A copy of the plant's friction law for controllers with
            ``spec.friction_based`` (the oracle); ignored by the others.
        payload: The plant's payload change (time, mass, position), for the same
            controllers; ignored by the others.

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
        if spec.friction_based:
            return spec.controller(config, n_joints, period, model=model, friction=friction,
                                   payload=payload)  # fmt: skip
        return spec.controller(config, n_joints, period, model=model)
    return spec.controller(config, n_joints, period)


__all__ = ["CONTROLLERS", "make_controller", "plugin_errors", "registered", "reload_plugins"]
