"""Controllers and their registry.

``CONTROLLERS`` maps a controller's name (``controller.name`` in a config) to its
:class:`~fcc_pin.controllers.base.ControllerSpec`. Build one by name with its
``controller.*`` keys (validated by the config loader), then drive it one sample at a
time::

    ctrl = fcc_pin.make_controller("fcc", 2, 1e-3, mbar=0.15, eta=2000)
    u = ctrl.step(q, dq, q_des, dq_des, ddq_des)          # N·m

:func:`make_controller` here takes a config object. Model-based
controllers (``spec.model_based``, e.g. ``ctc``) also need the robot's rigid-body model,
passed as ``model=``.

The parameter classes (:mod:`~fcc_pin.controllers.configs`) load with the package; the
controllers, their numba kernels and the registry on first use, so typing a config
imports no kernel.

Controllers of other packages join the registry through entry points in group
``fcc_pin.controllers`` (:mod:`fcc_pin.controllers.plugins`, docs/plugins.md):
:func:`registered` lists every controller, plugins included.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fcc_pin.controllers.configs import (
    CONFIGS,
    ControllerConfig,
    CTCConfig,
    FCCConfig,
    FLSConfig,
    IVFConfig,
    NTSMConfig,
    OracleConfig,
    TDCConfig,
)
from fcc_pin.lazy import lazy_exports

if TYPE_CHECKING:  # what __getattr__ below imports on first use
    from fcc_pin.controllers.base import OBS_ROWS, Controller, ControllerSpec
    from fcc_pin.controllers.ctc import CTC
    from fcc_pin.controllers.fcc import FCC
    from fcc_pin.controllers.fls import FLS
    from fcc_pin.controllers.ivf import IVF
    from fcc_pin.controllers.ntsm import NTSM
    from fcc_pin.controllers.oracle import Oracle
    from fcc_pin.controllers.plugins import GROUP, ControllerRegistry
    from fcc_pin.controllers.python_law import PythonController
    from fcc_pin.controllers.registry import (
        CONTROLLERS,
        make_controller,
        plugin_errors,
        registered,
        reload_plugins,
    )
    from fcc_pin.controllers.tdc import TDC

__getattr__, __dir__ = lazy_exports(__name__, {
    "OBS_ROWS": "fcc_pin.controllers.base",
    "Controller": "fcc_pin.controllers.base",
    "ControllerSpec": "fcc_pin.controllers.base",
    "CTC": "fcc_pin.controllers.ctc",
    "FCC": "fcc_pin.controllers.fcc",
    "FLS": "fcc_pin.controllers.fls",
    "IVF": "fcc_pin.controllers.ivf",
    "NTSM": "fcc_pin.controllers.ntsm",
    "TDC": "fcc_pin.controllers.tdc",
    "Oracle": "fcc_pin.controllers.oracle",
    "GROUP": "fcc_pin.controllers.plugins",
    "ControllerRegistry": "fcc_pin.controllers.plugins",
    "PythonController": "fcc_pin.controllers.python_law",
    "CONTROLLERS": "fcc_pin.controllers.registry",
    "make_controller": "fcc_pin.controllers.registry",
    "plugin_errors": "fcc_pin.controllers.registry",
    "registered": "fcc_pin.controllers.registry",
    "reload_plugins": "fcc_pin.controllers.registry",
})  # fmt: skip

__all__ = [
    "CONFIGS",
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
    "Oracle",
    "OracleConfig",
    "TDC",
    "TDCConfig",
    "Controller",
    "ControllerConfig",
    "ControllerRegistry",
    "ControllerSpec",
    "GROUP",
    "PythonController",
    "make_controller",
    "plugin_errors",
    "registered",
    "reload_plugins",
]
