"""Checks and conversions of what users pass to the viewer functions.

Every function raises :class:`~fcc_pin.viz.errors.VisualizationError` with a message
that names the argument, its bad value or shape, and what was expected.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from fcc_pin.viz.errors import VisualizationError

if TYPE_CHECKING:
    from fcc_pin.model.robot import Robot


def _check_robot(robot: Robot) -> pin.GeometryModel:
    """Return the visual model of ``robot``, checking that it has something to draw."""
    if not hasattr(robot, "model") or not isinstance(robot.model, pin.Model):
        raise VisualizationError(
            f"robot = {type(robot).__name__}: expected an fcc_pin.model.robot.Robot "
            "(from load_robot)"
        )
    visual = getattr(robot, "visual_model", None)
    name = getattr(robot, "name", "?")
    if visual is None or len(visual.geometryObjects) == 0:
        raise VisualizationError(
            f"robot {name!r} has no visual model (visual_model is "
            f"{'None' if visual is None else 'empty'}): nothing to draw; give its URDF "
            "<visual> elements"
        )
    return visual


def _array(name: str, value: Any) -> np.ndarray:
    """``value`` as a float array; ``name`` is the argument named in the error."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise VisualizationError(
            f"{name} = {type(value).__name__}: cannot be read as an array of numbers"
        ) from None


def _as_configuration(robot: Robot, q: Any, name: str = "q") -> np.ndarray:
    """One configuration (rad or m), shape ``(nq,)``; ``None`` is the neutral one."""
    nq = robot.model.nq
    if q is None:
        return pin.neutral(robot.model)
    arr = _array(name, q)
    if arr.shape != (nq,):
        raise VisualizationError(
            f"{name} has shape {arr.shape}: expected ({nq},), one position per joint of "
            f"robot {robot.name!r}"
        )
    if not np.all(np.isfinite(arr)):
        raise VisualizationError(f"{name} = {arr.tolist()}: positions must be finite")
    return arr


def _as_times(t: Any) -> np.ndarray:
    """Sample times (s), shape ``(N,)`` with ``N >= 1``, finite and non-decreasing."""
    arr = _array("t", t)
    if arr.ndim != 1 or arr.shape[0] < 1:
        raise VisualizationError(f"t has shape {arr.shape}: expected (N,) with N >= 1 samples")
    if not np.all(np.isfinite(arr)):
        k = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise VisualizationError(f"t[{k}] = {arr[k]}: times must be finite")
    steps = np.diff(arr)
    if np.any(steps < 0):
        k = int(np.flatnonzero(steps < 0)[0]) + 1
        raise VisualizationError(
            f"t must be non-decreasing: t[{k}] = {arr[k]:g} s < t[{k - 1}] = {arr[k - 1]:g} s"
        )
    return arr


def _as_trajectory(robot: Robot, t: np.ndarray, q: Any, name: str) -> np.ndarray:
    """Joint positions (rad or m) at the times ``t`` (s), shape ``(len(t), nq)``, finite."""
    nq = robot.model.nq
    arr = _array(name, q)
    expected = (t.shape[0], nq)
    if arr.shape != expected:
        raise VisualizationError(
            f"{name} has shape {arr.shape}: expected {expected} = (len(t), robot.model.nq) "
            f"for robot {robot.name!r}"
        )
    bad = ~np.isfinite(arr)
    if np.any(bad):
        k, j = (int(i) for i in np.argwhere(bad)[0])
        raise VisualizationError(
            f"{name}[{k}, {j}] = {arr[k, j]} at t = {t[k]:g} s: positions must be finite"
        )
    return arr


def _positive(name: str, value: float) -> float:
    """``value`` as a positive finite float."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise VisualizationError(f"{name} = {value!r}: expected a positive number") from None
    if not (np.isfinite(number) and number > 0):
        raise VisualizationError(f"{name} = {value!r}: expected a positive finite number")
    return number


def _as_rgba(name: str, color: Sequence[float] | None) -> np.ndarray | None:
    """RGB or RGBA in [0, 1] as RGBA (opaque when no alpha is given); ``None`` stays."""
    if color is None:
        return None
    try:
        arr = np.asarray(color, dtype=float)
    except (TypeError, ValueError):
        arr = np.array([np.nan])
    if arr.shape == (3,):
        arr = np.append(arr, 1.0)
    if arr.shape != (4,) or not np.all((arr >= 0) & (arr <= 1)):
        shown = [float(c) for c in color] if isinstance(color, Sequence) else color
        raise VisualizationError(f"{name} = {shown!r}: expected RGB or RGBA values in [0, 1]")
    return arr


def _as_opacity(name: str, value: float) -> float:
    """An opacity in (0, 1] (1 is opaque)."""
    if not 0.0 < float(value) <= 1.0:
        raise VisualizationError(f"{name} = {value!r}: expected a value in (0, 1]")
    return float(value)


def _check_repetitions(repetitions: int) -> None:
    """Raise unless ``repetitions`` (how often an animation plays) is an integer >= 1."""
    if not (isinstance(repetitions, int) and repetitions >= 1):
        raise VisualizationError(f"repetitions = {repetitions!r}: expected an integer >= 1")


def _result_series(result: Any) -> tuple[Any, Any, Any]:
    """``(t, q, q_des)`` of a simulation result; ``q_des`` is ``None`` when it has none."""
    missing = [name for name in ("t", "q") if not hasattr(result, name)]
    if missing:
        raise VisualizationError(
            f"result = {type(result).__name__}: has no attribute {', '.join(missing)}; "
            "expected a simulation result with t, q (and q_des)"
        )
    return result.t, result.q, getattr(result, "q_des", None)


def _result_robot(result: Any, robot: Robot | None) -> Robot:
    """``robot``, or else the arm loaded from ``result.config.robot``."""
    if robot is not None:
        return robot
    config = getattr(getattr(result, "config", None), "robot", None)
    if config is None:
        raise VisualizationError(
            f"result = {type(result).__name__}: has no config.robot to load the robot "
            "from; pass robot="
        )
    from fcc_pin.model.robot import load_robot_from_config

    return load_robot_from_config(config)
