"""fcc-pin: friction compensation control (TDE + adaptive fuzzy logic) with Pinocchio.

The controller of Sun, Liang and Wan (Actuators 2023, 12, 184) on any fixed-base
URDF arm, simulated exactly with Pinocchio.

Typical use::

    import fcc_pin
    config = fcc_pin.load_config(overrides=["plant.friction.fv=50", "plant.friction.fc=50"])
    result = fcc_pin.simulate(config)
    print(fcc_pin.compute_metrics(result).RMS)
"""

from __future__ import annotations

__version__ = "0.1.0"

from fcc_pin.config import RunConfig, config_from_dict, config_to_dict, load_config, replace
from fcc_pin.controllers import CONTROLLERS, Controller, make_controller
from fcc_pin.errors import (
    ConfigError,
    FccPinError,
    FccPinWarning,
    OutputExistsError,
    RobotLoadError,
    SimulationDivergedError,
)
from fcc_pin.experiments.metrics import Metrics, compute_metrics, improvement
from fcc_pin.loop.result import Result
from fcc_pin.loop.simulation import simulate
from fcc_pin.model.robot import Robot, load_robot, load_robot_from_config

__all__ = [
    "CONTROLLERS",
    "ConfigError",
    "Controller",
    "FccPinError",
    "FccPinWarning",
    "Metrics",
    "OutputExistsError",
    "Result",
    "Robot",
    "RobotLoadError",
    "RunConfig",
    "SimulationDivergedError",
    "__version__",
    "compute_metrics",
    "config_from_dict",
    "config_to_dict",
    "improvement",
    "load_config",
    "load_robot",
    "load_robot_from_config",
    "make_controller",
    "replace",
    "simulate",
]
