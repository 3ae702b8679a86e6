"""fcc-pin: friction compensation control (TDE + adaptive fuzzy logic) with Pinocchio.

The controller of Sun, Liang and Wan (Actuators 2023, 12, 184) on any fixed-base
URDF arm, simulated exactly with Pinocchio.

Typical use::

    import fcc_pin
    config = fcc_pin.load_config().with_(plant__friction__fv=50.0, plant__friction__fc=50.0)
    result = fcc_pin.simulate(config)
    print(fcc_pin.compute_metrics(result).RMS)
    reproduction = fcc_pin.reproduce(out="results")   # the paper's Section 4, with report
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from fcc_pin.config import (
    RunConfig,
    config_from_dict,
    config_hash,
    config_to_dict,
    load_config,
    replace,
)
from fcc_pin.controllers.configs import ControllerConfig
from fcc_pin.errors import (
    ConfigError,
    FccPinError,
    FccPinWarning,
    OutputExistsError,
    RobotLoadError,
    SimulationDivergedError,
)
from fcc_pin.lazy import lazy_exports
from fcc_pin.version import __version__  # noqa: F401 - re-exported

if TYPE_CHECKING:  # what __getattr__ below imports on first use (the loop, numba, …)
    from fcc_pin.controllers import CONTROLLERS, Controller
    from fcc_pin.loop.batch import simulate_batch
    from fcc_pin.loop.result import Result
    from fcc_pin.loop.simulation import simulate
    from fcc_pin.model.robot import Robot, load_robot, load_robot_from_config
    from fcc_pin.pipeline import reproduce
    from fcc_pin.runs.metrics import Metrics, compute_metrics, improvement

# `import fcc_pin` (and the command line, before it prints a time estimate) loads only
# the configs and the errors; the rest is imported on first use.
__getattr__, __dir__ = lazy_exports(__name__, {
    "CONTROLLERS": "fcc_pin.controllers",
    "Controller": "fcc_pin.controllers",
    "simulate_batch": "fcc_pin.loop.batch",
    "Result": "fcc_pin.loop.result",
    "simulate": "fcc_pin.loop.simulation",
    "Robot": "fcc_pin.model.robot",
    "load_robot": "fcc_pin.model.robot",
    "load_robot_from_config": "fcc_pin.model.robot",
    "reproduce": "fcc_pin.pipeline",
    "Metrics": "fcc_pin.runs.metrics",
    "compute_metrics": "fcc_pin.runs.metrics",
    "improvement": "fcc_pin.runs.metrics",
})  # fmt: skip


def make_controller(
    config: ControllerConfig | str,
    n_joints: int,
    period: float,
    model: Any = None,
    **params: Any,
) -> Controller:
    """A controller for anyone's loop: ``u = ctrl.step(q, dq, q_des, dq_des, ddq_des)``.

    Args:
        config: A controller name (``"fcc"``, ``"tdc"``, ``"fls"``, ``"ivf"``, ``"ntsm"``,
            ``"ctc"``) or its parameter object.
        n_joints: Number of controlled joints.
        period: Control period L (s).
        model: The robot's ``pinocchio.Model`` for the model-based ``ctc``.
        **params: With a name, the ``controller.*`` keys, e.g. ``mbar=0.15, eta=2000``
            (scalars apply to every joint, or one value per joint). ``mbar`` must be a
            number: ``"auto"`` needs a robot (:func:`fcc_pin.model.mbar.default_mbar`).

    Raises:
        ConfigError: One line naming the key, the value and what was expected.
    """
    if isinstance(config, str):
        config = config_from_dict({"controller": {"name": config, **params}}).controller
    elif params:
        raise ConfigError(
            f"make_controller: keys {', '.join(sorted(params))} given with a config object; "
            "expected make_controller(name, n_joints, period, **keys) or a config alone"
        )
    from fcc_pin.controllers import make_controller as _make_controller

    return _make_controller(config, n_joints, period, model=model)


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
    "config_hash",
    "config_to_dict",
    "improvement",
    "load_config",
    "load_robot",
    "load_robot_from_config",
    "make_controller",
    "replace",
    "reproduce",
    "simulate",
    "simulate_batch",
]
