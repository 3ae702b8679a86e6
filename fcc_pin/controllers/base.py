"""The model-free controller interface.

A controller sees, at each sample k, exactly what a real joint controller sees: one
*observation* matrix ``obs`` of shape ``(OBS_ROWS, n)`` whose rows are

========== ===================================================================
``Q``      sampled joint positions q_k (rad)
``DQ``     sampled joint velocities q̇_k (rad/s)
``DDQ``    acceleration q̈_{k−1} of the last period, as sensed (rad/s²)
``U``      torque u_{k−1} actually applied in the last period, after saturation (N·m)
``Q_D``    desired position q_d(t_k) (rad)
``DQ_D``   desired velocity q̇_d(t_k) (rad/s)
``DDQ_D``  desired acceleration q̈_d(t_k) (rad/s²)
========== ===================================================================

and writes its torque command into ``out``. It never receives the plant or its
model; model-based baselines are given an explicit model copy at construction.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

Q, DQ, DDQ, U, Q_D, DQ_D, DDQ_D = range(7)
OBS_ROWS = 7


@dataclass
class ControllerConfig:
    """Base of every controller's typed parameter set.

    Attributes:
        name: Registry name of the controller.
    """

    name: str = ""


class Controller(abc.ABC):
    """A sampled-data joint controller.

    Subclasses implement :meth:`compute` (called once per control period, the hot
    path: keep it allocation-free) and may log internal signals per sample.

    Args:
        config: The controller's parameters.
        n_joints: Number of controlled joints.
        period: Control period L (s).
    """

    name: ClassVar[str] = ""

    def __init__(self, config: ControllerConfig, n_joints: int, period: float) -> None:
        self.config = config
        self.n_joints = n_joints
        self.period = period

    def start(self, n_steps: int) -> None:
        """Prepare for a run of ``n_steps`` samples (reset state, allocate logs)."""

    @abc.abstractmethod
    def compute(self, k: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write the torque command u_k (N·m) for sample ``k`` into ``out``."""

    def traces(self) -> dict[str, np.ndarray]:
        """Internal signals logged during the run, each of shape ``(n_steps, ...)``."""
        return {}

    def state(self) -> dict[str, Any]:
        """Final internal state (e.g. adapted parameters), JSON-serialisable."""
        return {}


@dataclass(frozen=True)
class ControllerSpec:
    """Registry entry: a controller's config type, implementation and summary."""

    config: type[ControllerConfig]
    controller: type[Controller]
    summary: str
    model_based: bool = False
