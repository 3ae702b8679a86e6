"""A simulation result: time series plus the config that produced them.

A long run may be decimated (``sim.log_every`` = E > 1): its series then hold samples
0, E, 2E, …, and :attr:`Result.tail` holds every sample of the metrics window, so
metrics over that window are exactly those of a fully logged run.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig, config_from_dict, config_to_dict
from fcc_pin.errors import ConfigError

SERIES = ("t", "q", "dq", "q_des", "dq_des", "ddq_des", "u", "u_cmd")


@dataclass
class Result:
    """Time series of one run, sampled at t_k = k·L.

    Attributes:
        config: The run's full configuration.
        robot_name: Name of the simulated robot.
        joint_names: Controlled joints, in column order.
        t: Sample times (s), shape ``(N,)``.
        q: True joint positions at t_k (rad), shape ``(N, n)``.
        dq: True joint velocities at t_k (rad/s).
        q_des: Desired positions (rad).
        dq_des: Desired velocities (rad/s).
        ddq_des: Desired accelerations (rad/s²).
        u: Torque applied over [t_k, t_k+1) after saturation (N·m).
        u_cmd: Torque commanded by the controller (N·m).
        traces: Controller-internal signals per sample (e.g. FCC's ``f`` and ``s``).
        controller_state: Final controller state (e.g. FCC's θ).
        saturation_count: Samples in which each joint's command was clipped.
        wall_time: Seconds of wall-clock time the loop took.
        log_every: The series hold every this-many samples (1: all of them).
        tail: With ``log_every`` > 1, every sample of the metrics window: the
            :data:`SERIES` and ``trace_<name>`` arrays, same units; else ``None``.
    """

    config: RunConfig
    robot_name: str
    joint_names: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    q_des: np.ndarray
    dq_des: np.ndarray
    ddq_des: np.ndarray
    u: np.ndarray
    u_cmd: np.ndarray
    traces: dict[str, np.ndarray] = field(default_factory=dict)
    controller_state: dict[str, Any] = field(default_factory=dict)
    saturation_count: np.ndarray | None = None
    wall_time: float = 0.0
    log_every: int = 1
    tail: dict[str, np.ndarray] | None = None

    @property
    def error(self) -> np.ndarray:
        """Tracking error e = q_d − q (rad), shape ``(N, n)``."""
        return self.q_des - self.q

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    def info(self) -> dict[str, Any]:
        """Small JSON-serialisable summary (everything but the arrays)."""
        return {
            "robot": self.robot_name,
            "joint_names": list(self.joint_names),
            "controller": self.config.controller.name,
            "integrator": self.config.plant.integrator,
            "samples": int(self.t.shape[0]),
            "saturation_count": (
                [] if self.saturation_count is None else self.saturation_count.tolist()
            ),
            "controller_state": self.controller_state,
            "wall_time_s": self.wall_time,
            "log_every": self.log_every,
            "tail_samples": 0 if self.tail is None else int(self.tail["t"].shape[0]),
        }

    def save(self, directory: str | os.PathLike[str]) -> Path:
        """Write ``timeseries.npz`` and ``config.json`` into ``directory`` atomically.

        The files are written into a temporary sibling directory that replaces
        ``directory`` at the end, so an interrupted save leaves nothing half-written.

        Returns:
            The directory.
        """
        target = Path(directory)
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
        try:
            self.write_into(staging)
            if target.exists():
                shutil.rmtree(target)
            os.replace(staging, target)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
        return target

    def write_into(self, directory: Path) -> None:
        """Write the result's files into an existing directory (no atomicity).

        ``timeseries.npz`` is not compressed: zlib shrinks these float series only
        1.5× and costs ~65 ms per 20-s run (about 0.7 s of a reproduction's wall time).
        """
        arrays = {name: getattr(self, name) for name in SERIES}
        arrays.update({f"trace_{k}": v for k, v in self.traces.items()})
        arrays.update({f"tail_{k}": v for k, v in (self.tail or {}).items()})
        np.savez(directory / "timeseries.npz", **arrays)
        payload = {"config": config_to_dict(self.config), "info": self.info()}
        (directory / "config.json").write_text(json.dumps(payload, indent=2) + "\n")

    @classmethod
    def load(cls, directory: str | os.PathLike[str]) -> Result:
        """Read a result written by :meth:`save`."""
        directory = Path(directory)
        payload = json.loads((directory / "config.json").read_text())
        info = payload["info"]
        with np.load(directory / "timeseries.npz") as npz:
            arrays = {name: npz[name] for name in SERIES}
            traces = {k[6:]: npz[k] for k in npz.files if k.startswith("trace_")}
            tail = {k[5:]: npz[k] for k in npz.files if k.startswith("tail_")} or None
        return cls(
            config=config_from_dict(payload["config"]),
            robot_name=info["robot"],
            joint_names=tuple(info["joint_names"]),
            traces=traces,
            controller_state=info.get("controller_state", {}),
            saturation_count=np.asarray(info.get("saturation_count") or [], dtype=int),
            wall_time=float(info.get("wall_time_s", 0.0)),
            log_every=int(info.get("log_every", 1)),
            tail=tail,
            **arrays,
        )


def window_samples(
    n_steps: int, period: float, reference_period: float, periods: float
) -> int:
    """Samples in the metrics window: the last ``periods`` periods of the reference.

    A run shorter than the window is summarised over its whole length.

    Args:
        n_steps: Samples of the run.
        period: Control period L (s).
        reference_period: Period of the reference (s).
        periods: Reference periods in the window (``metrics.window_periods``).

    Raises:
        ConfigError: For a non-positive number of periods.
    """
    if not periods > 0:
        raise ConfigError(f"metrics.window_periods = {periods!r}: expected a value > 0")
    span = periods * reference_period
    return min(int(round(min(span, n_steps * period) / period)), n_steps)
