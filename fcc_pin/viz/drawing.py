"""What is drawn: copies of the arm's visual model and end-effector trails.

Everything lives under the meshcat node :data:`ROOT`. Lengths are in m.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from fcc_pin.viz.inputs import _check_robot

if TYPE_CHECKING:
    from fcc_pin.model.robot import Robot
    from fcc_pin.viz.viewer import Viewer

__all__ = ["DESIRED_TRAIL_COLOR", "GHOST_COLOR", "MAX_TRAIL_POINTS", "ROOT", "TRAIL_COLOR"]

ROOT = "fcc_pin"
"""Meshcat node under which everything drawn by this module lives."""

GHOST_COLOR = (0.85, 0.85, 0.85)
"""RGB (0–1) of the translucent ghost showing the desired configuration."""

TRAIL_COLOR = 0x22DD55
"""Colour (0xRRGGBB) of the actual end-effector trail."""

DESIRED_TRAIL_COLOR = 0xFFFFFF
"""Colour (0xRRGGBB) of the desired end-effector trail."""

MAX_TRAIL_POINTS = 4000
"""The trail polyline is subsampled to at most this many points."""


def _is_collada(geometry: pin.GeometryObject) -> bool:
    """Whether ``geometry`` is a .dae mesh that coal loaded as triangles."""
    try:
        import coal
    except ImportError:  # pragma: no cover - pin wheels ship coal
        return False
    return geometry.meshPath.lower().endswith(".dae") and isinstance(
        geometry.geometry, coal.BVHModelBase
    )


class _ArmDrawing:
    """One copy of the robot's visual model in the viewer, under ``fcc_pin/<name>``.

    Args:
        viewer: Where to draw.
        robot: The arm; needs a visual model.
        name: Node under :data:`ROOT`, e.g. ``"robot"`` or ``"ghost"``.
        rgba: RGBA in [0, 1] overriding every geometry's colour, or ``None``.
    """

    def __init__(self, viewer: Viewer, robot: Robot, name: str, rgba: np.ndarray | None) -> None:
        from pinocchio.visualize import MeshcatVisualizer

        visual = _check_robot(robot).copy()
        if rgba is not None:
            for geometry in visual.geometryObjects:
                geometry.meshColor = rgba
                if _is_collada(geometry):
                    # The viewer draws a .dae file with the file's own materials; send
                    # the triangles that coal loaded instead, so our colour applies.
                    # coal applied the mesh scale to those vertices already.
                    geometry.meshPath = ""
                    geometry.meshScale = np.ones(3)
        self.model = robot.model
        self.visual = visual
        self.pin_viz = MeshcatVisualizer(robot.model, None, visual)
        self.pin_viz.initViewer(viewer=viewer.visualizer)
        self.pin_viz.loadViewerModel(rootNodeName=f"{ROOT}/{name}")
        self.nodes = [
            self.pin_viz.getViewerNodeName(g, pin.GeometryType.VISUAL)
            for g in visual.geometryObjects
        ]

    def display(self, q: np.ndarray) -> None:
        """Show the arm at joint positions ``q`` (rad or m), shape ``(nq,)``."""
        self.pin_viz.display(q)

    def placements(self, q: np.ndarray) -> list[np.ndarray]:
        """Homogeneous placements (4×4, m) of each geometry at ``q``, without mesh scale."""
        viz = self.pin_viz
        pin.forwardKinematics(self.model, viz.data, q)
        pin.updateGeometryPlacements(self.model, viz.data, self.visual, viz.visual_data)
        return [viz.visual_data.oMg[i].homogeneous for i in range(len(self.nodes))]


def _ee_positions(robot: Robot, q: np.ndarray) -> np.ndarray:
    """End-effector positions (m), shape ``(N, 3)``, by forward kinematics."""
    model = robot.model
    data = model.createData()
    frame = model.getFrameId(robot.end_effector_frame)
    out = np.empty((q.shape[0], 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, qk)
        out[k] = pin.updateFramePlacement(model, data, frame).translation
    return out


def _draw_trail(viewer: Viewer, name: str, points: np.ndarray, color: int) -> None:
    """Draw ``points`` (m), shape ``(N, 3)``, as a polyline of ``color`` (0xRRGGBB)."""
    import meshcat.geometry as mg

    if points.shape[0] > MAX_TRAIL_POINTS:
        keep = np.unique(np.linspace(0, points.shape[0] - 1, MAX_TRAIL_POINTS).astype(int))
        points = points[keep]
    if points.shape[0] < 2:
        return
    geometry = mg.PointsGeometry(points.T.astype(np.float32))
    viewer[f"{ROOT}/{name}"].set_object(mg.Line(geometry, mg.LineBasicMaterial(color=color)))


def _clear(viewer: Viewer) -> None:
    """Delete everything drawn under :data:`ROOT`, and the animation if there is one."""
    import meshcat.animation as mca

    viewer[ROOT].delete()
    if viewer._has_animation:  # replace the old animation, which would move the new arm
        viewer.visualizer.set_animation(mca.Animation(), play=False)
        viewer._has_animation = False
