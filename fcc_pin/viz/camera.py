"""Aiming meshcat's default camera so that the whole arm or motion is in view (m)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from fcc_pin.model.robot import Robot
    from fcc_pin.viz.viewer import Viewer


def _key_points(robot: Robot, configurations: np.ndarray) -> np.ndarray:
    """Joint origins and end effector (m) over a set of configurations, shape ``(M, 3)``."""
    model = robot.model
    data = model.createData()
    frame = model.getFrameId(robot.end_effector_frame)
    points = [np.zeros(3)]
    for qk in configurations:
        pin.forwardKinematics(model, data, qk)
        points.extend(data.oMi[j].translation.copy() for j in range(1, model.njoints))
        points.append(pin.updateFramePlacement(model, data, frame).translation.copy())
    return np.array(points)


def _view_direction(points: np.ndarray) -> np.ndarray:
    """Unit vector from the origin towards the camera for viewing ``points`` (m).

    A planar motion is seen face on (a horizontal plane from above at an angle, a
    vertical one from the side where +x points to the right), anything else from the
    front right and above.
    """
    spread = points - points.mean(axis=0)
    eigval, eigvec = np.linalg.eigh(spread.T @ spread)
    direction = np.array([1.0, -1.2, 0.8])  # a generic 3-D view from the front right
    if eigval[-1] > 0 and eigval[0] < 1e-6 * eigval[-1]:  # planar motion: face the plane
        normal = eigvec[:, 0]
        if abs(normal[2]) > 0.9:  # a horizontal plane: look down on it at an angle
            direction = np.array([0.0, -0.8, 1.0])
        else:  # a vertical plane: from the side where +x points to the right
            key = normal[1] if abs(normal[1]) > 1e-9 else -normal[0]
            direction = -normal if key > 0 else normal
    return direction / np.linalg.norm(direction)


def _set_camera(viewer: Viewer, points: np.ndarray, margin: float = 0.15) -> None:
    """Place meshcat's default camera so that all ``points`` (m) are in view.

    The orbit controls of meshcat 0.3.2 always look at the world origin (the arm's
    base), so only the camera position is chosen: on :func:`_view_direction`, from
    just far enough away.

    Args:
        viewer: The viewer.
        points: Points to keep in view (m), shape ``(M, 3)``.
        margin: Extra room around the points (m), for the links' thickness.
    """
    direction = _view_direction(points)
    # Screen axes of a camera on `direction` looking at the origin with z up.
    right = np.cross(-direction, [0.0, 0.0, 1.0])
    right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-9 else np.eye(3)[0]
    up = np.cross(right, -direction)
    depth = points @ direction  # towards the camera
    extent = np.maximum(np.abs(points @ right), np.abs(points @ up)) + margin
    # 75° vertical field of view; the horizontal one is at least as wide on landscape pages.
    distance = float(np.max(depth + margin + extent / np.tan(np.deg2rad(75.0 / 2))))
    x, y, z = direction * max(distance, 0.5)
    viewer["/Cameras/default"].set_transform(np.eye(4))
    # The camera lives in a frame rotated +90° about x: local (x, z, -y) is world (x, y, z).
    viewer["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])
