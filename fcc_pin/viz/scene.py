"""Putting a robot in a viewer: :func:`show` a configuration, :func:`animate` / :func:`play` a run.

An animated run shows the actual arm, the desired configuration as a translucent
ghost and the end-effector trails, and aims the camera at the whole motion. Angles
are in rad, times in s, lengths in m.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from fcc_pin.viz.camera import _key_points, _set_camera
from fcc_pin.viz.drawing import (
    DESIRED_TRAIL_COLOR,
    GHOST_COLOR,
    TRAIL_COLOR,
    _ArmDrawing,
    _clear,
    _draw_trail,
    _ee_positions,
)
from fcc_pin.viz.inputs import (
    _as_configuration,
    _as_opacity,
    _as_rgba,
    _as_times,
    _as_trajectory,
    _check_repetitions,
    _check_robot,
    _positive,
    _result_robot,
    _result_series,
)
from fcc_pin.viz.viewer import Viewer, default_viewer

if TYPE_CHECKING:
    from fcc_pin.model.robot import Robot

__all__ = ["animate", "play", "show"]

_Arms = list[tuple[_ArmDrawing, np.ndarray]]
"""Drawn arms, each with the joint positions (rad or m), shape ``(N, nq)``, it follows."""


def _frame_indices(t: np.ndarray, fps: float) -> np.ndarray:
    """Pick the samples nearest to a uniform grid of ``fps`` frames per second."""
    span = float(t[-1] - t[0])
    if span <= 0:
        return np.array([0])
    targets = t[0] + np.arange(int(np.floor(span * fps + 1e-9)) + 1) / fps
    if targets[-1] < t[-1] - 1e-12:
        targets = np.append(targets, t[-1])
    right = np.clip(np.searchsorted(t, targets), 1, len(t) - 1)
    left = right - 1
    nearest = np.where(targets - t[left] <= t[right] - targets, left, right)
    return np.unique(nearest)


def _draw_arms(
    viewer: Viewer,
    robot: Robot,
    q: np.ndarray,
    q_des: np.ndarray | None,
    rgba: np.ndarray | None,
    ghost_opacity: float,
    first: int,
) -> _Arms:
    """Draw the actual arm (and the ghost following ``q_des``) at sample ``first``."""
    arms = [(_ArmDrawing(viewer, robot, "robot", rgba), q)]
    if q_des is not None:
        ghost = np.array([*GHOST_COLOR, ghost_opacity])
        arms.append((_ArmDrawing(viewer, robot, "ghost", ghost), q_des))
    for arm, series in arms:
        arm.display(series[first])  # also sets the mesh scales, which stay fixed
    return arms


def _draw_trails(viewer: Viewer, robot: Robot, q: np.ndarray, q_des: np.ndarray | None) -> None:
    """Draw the end-effector paths of ``q`` (green) and ``q_des`` (white)."""
    _draw_trail(viewer, "trail", _ee_positions(robot, q), TRAIL_COLOR)
    if q_des is not None:
        _draw_trail(viewer, "trail_desired", _ee_positions(robot, q_des), DESIRED_TRAIL_COLOR)


def _aim_at_run(
    viewer: Viewer, robot: Robot, q: np.ndarray, q_des: np.ndarray | None, frames: np.ndarray
) -> None:
    """Aim the camera at the arm over the animation ``frames`` (at most ~200 of them)."""
    shown = q[frames] if q_des is None else np.vstack([q[frames], q_des[frames]])
    _set_camera(viewer, _key_points(robot, shown[:: max(1, len(shown) // 200)]))


def _set_animation(
    viewer: Viewer,
    arms: _Arms,
    t: np.ndarray,
    frames: np.ndarray,
    *,
    fps: float,
    time_scale: float,
    play: bool,
    repetitions: int,
) -> None:
    """Send the meshcat animation moving ``arms`` through the samples ``frames`` of ``t`` (s).

    Key times are in frames of 1/``fps`` s of simulated time; the clip plays
    ``fps·time_scale`` of them per second, so ``time_scale`` 0.5 is half speed.
    """
    import meshcat.animation as mca

    animation = mca.Animation(default_framerate=fps * time_scale)
    for k in frames:
        key = float(t[k] - t[frames[0]]) * fps
        with animation.at_frame(viewer.visualizer, key) as frame:
            for arm, series in arms:
                for node, placement in zip(arm.nodes, arm.placements(series[k]), strict=True):
                    frame[node].set_transform(placement)
    viewer.visualizer.set_animation(animation, play=play, repetitions=repetitions)
    viewer._has_animation = True


def _draw_scene(
    viewer: Viewer,
    robot: Robot,
    t: Any,
    q: Any,
    q_des: Any = None,
    *,
    time_scale: float = 1.0,
    fps: float = 30.0,
    trail: bool = True,
    color: Sequence[float] | None = None,
    ghost_opacity: float = 0.3,
    camera: bool = True,
    play: bool = True,
    repetitions: int = 1,
) -> dict[str, float]:
    """Draw an animated run into ``viewer``; see :func:`animate` for the arguments.

    ``play`` starts the animation as soon as a page shows it.

    Returns:
        ``frames``: how many animation frames; ``duration``: playing time (s).
    """
    _check_robot(robot)
    t_arr = _as_times(t)
    q_arr = _as_trajectory(robot, t_arr, q, "q")
    qd_arr = None if q_des is None else _as_trajectory(robot, t_arr, q_des, "q_des")
    time_scale = _positive("time_scale", time_scale)
    fps = _positive("fps", fps)
    rgba = _as_rgba("color", color)
    opacity = _as_opacity("ghost_opacity", ghost_opacity)
    _check_repetitions(repetitions)
    frames = _frame_indices(t_arr, fps)

    with viewer._requests():
        _clear(viewer)
        arms = _draw_arms(viewer, robot, q_arr, qd_arr, rgba, opacity, frames[0])
        if trail:
            _draw_trails(viewer, robot, q_arr, qd_arr)
        if camera:
            _aim_at_run(viewer, robot, q_arr, qd_arr, frames)
        if len(frames) > 1:
            _set_animation(
                viewer, arms, t_arr, frames,
                fps=fps, time_scale=time_scale, play=play, repetitions=repetitions,
            )  # fmt: skip
    duration = float(t_arr[frames[-1]] - t_arr[frames[0]]) / time_scale
    return {"frames": float(len(frames)), "duration": duration}


def show(
    robot: Robot,
    q: Any = None,
    viewer: Viewer | None = None,
    *,
    color: Sequence[float] | None = None,
    camera: bool = True,
) -> Viewer:
    """Draw ``robot`` at configuration ``q``.

    Args:
        robot: The arm (from :func:`fcc_pin.model.robot.load_robot`); needs a visual model.
        q: Joint positions (rad or m), shape ``(robot.model.nq,)``; ``None`` is the
            neutral configuration.
        viewer: Where to draw; ``None`` uses :func:`default_viewer`.
        color: RGB(A) in [0, 1] overriding every geometry's colour.
        camera: Aim the camera so the whole arm is visible.

    Returns:
        The viewer (open ``viewer.url``, or display it in a notebook).

    Raises:
        VisualizationError: Bad shape or values, robot without visual model.
    """
    _check_robot(robot)
    q_arr = _as_configuration(robot, q)
    rgba = _as_rgba("color", color)
    viewer = default_viewer() if viewer is None else viewer
    with viewer._requests():
        _clear(viewer)
        arm = _ArmDrawing(viewer, robot, "robot", rgba)
        arm.display(q_arr)
        if camera:
            _set_camera(viewer, _key_points(robot, q_arr[None, :]))
    return viewer


def animate(
    robot: Robot,
    t: Any,
    q: Any,
    q_des: Any = None,
    viewer: Viewer | None = None,
    time_scale: float = 1.0,
    fps: float = 30.0,
    trail: bool = True,
    *,
    color: Sequence[float] | None = None,
    ghost_opacity: float = 0.3,
    camera: bool = True,
    repetitions: int = 1,
) -> Viewer:
    """Play a joint trajectory as a meshcat animation.

    The actual arm follows ``q``; when ``q_des`` is given a translucent ghost follows
    it. The end-effector paths (actual green, desired white) are drawn as lines.

    Args:
        robot: The arm; needs a visual model.
        t: Sample times (s), shape ``(N,)``, non-decreasing.
        q: Actual joint positions (rad or m), shape ``(N, robot.model.nq)``.
        q_des: Desired joint positions, same shape, or ``None``.
        viewer: Where to draw; ``None`` uses :func:`default_viewer`.
        time_scale: Playback speed relative to real time (0.5 = half speed).
        fps: Animation frames per second of simulated time; samples are subsampled
            to this rate.
        trail: Draw the end-effector trail(s).
        color: RGB(A) in [0, 1] overriding the actual arm's colours.
        ghost_opacity: Opacity of the ghost, in (0, 1].
        camera: Aim the camera so the whole motion is visible.
        repetitions: How many times the animation plays.

    Returns:
        The viewer.

    Raises:
        VisualizationError: Bad shapes or values, robot without visual model.
    """
    _check_robot(robot)
    viewer = default_viewer() if viewer is None else viewer
    _draw_scene(
        viewer, robot, t, q, q_des, time_scale=time_scale, fps=fps, trail=trail,
        color=color, ghost_opacity=ghost_opacity, camera=camera, repetitions=repetitions,
    )  # fmt: skip
    return viewer


def play(
    result: Any,
    robot: Robot | None = None,
    viewer: Viewer | None = None,
    **kwargs: Any,
) -> Viewer:
    """Animate a simulation result (anything with ``t``, ``q``, ``q_des``, ``config``).

    Args:
        result: E.g. :class:`fcc_pin.loop.result.Result`.
        robot: The arm; ``None`` loads it from ``result.config.robot``.
        viewer: Where to draw; ``None`` uses :func:`default_viewer`.
        **kwargs: Passed to :func:`animate` (``time_scale``, ``fps``, ``trail`` …).

    Returns:
        The viewer.
    """
    t, q, q_des = _result_series(result)
    return animate(_result_robot(result, robot), t, q, q_des, viewer=viewer, **kwargs)
