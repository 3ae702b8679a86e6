"""Scenes without a server: offline HTML files and notebook cells.

* :func:`scene_html` / :func:`export_html` / :func:`export_result_html` build one
  self-contained HTML page that plays an animated run offline (no server, no
  network).
* :func:`inline` / :func:`display_inline` show a viewer inside a notebook cell.
* :func:`write_animations` writes the reproduction's pages, in a worker process when
  given a :class:`~fcc_pin.runs.Session`.

Angles are in rad, times in s, lengths in m.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fcc_pin.runs import Job, Session
from fcc_pin.viz.errors import VisualizationError
from fcc_pin.viz.inputs import _result_robot, _result_series
from fcc_pin.viz.scene import _draw_scene
from fcc_pin.viz.viewer import Viewer, _offline_viewer, default_viewer

if TYPE_CHECKING:
    from fcc_pin.model.robot import Robot

__all__ = [
    "animation_targets",
    "display_inline",
    "export_html",
    "export_result_html",
    "export_results_html",
    "inline",
    "scene_html",
    "write_animations",
]


def scene_html(
    robot: Robot,
    t: Any,
    q: Any,
    q_des: Any = None,
    **kwargs: Any,
) -> str:
    """Build the self-contained HTML page of an animated run, without any server.

    Args:
        robot: The arm.
        t: Sample times (s), shape ``(N,)``.
        q: Joint positions (rad or m), shape ``(N, nq)``.
        q_des: Desired positions or ``None``.
        **kwargs: As for :func:`~fcc_pin.viz.scene.animate` (``time_scale``, ``fps``,
            ``trail``, ``color``, ``ghost_opacity``, ``camera``, ``repetitions``).

    Returns:
        The page (meshcat's ``static_html()``), a few MB of text.
    """
    viewer = _offline_viewer()
    _draw_scene(viewer, robot, t, q, q_des, **kwargs)
    return viewer.static_html()


def _write_atomically(path: Path, text: str) -> None:
    """Write ``text`` to a temporary sibling of ``path``, then rename it into place.

    An existing file keeps its permission bits; a new one gets ``0o644``. On any
    error the temporary file is removed and ``path`` is left as it was.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def export_html(
    robot: Robot,
    t: Any,
    q: Any,
    q_des: Any = None,
    path: str | os.PathLike[str] = "animation.html",
    **kwargs: Any,
) -> Path:
    """Write an HTML file that plays the run offline (no server, no network).

    The file is written to a temporary sibling and renamed into place, so an
    interrupted export leaves no half-written file.

    Args:
        robot: The arm; needs a visual model.
        t: Sample times (s), shape ``(N,)``.
        q: Joint positions (rad or m), shape ``(N, robot.model.nq)``.
        q_des: Desired positions, same shape, or ``None``.
        path: Output file; missing parent directories are created.
        **kwargs: As for :func:`~fcc_pin.viz.scene.animate` (``time_scale``, ``fps``,
            ``trail``, ``color``, ``ghost_opacity``, ``camera``, ``repetitions``).

    Returns:
        The path written.

    Raises:
        VisualizationError: Bad shapes or values, robot without visual model.
    """
    target = Path(path).expanduser()
    if target.is_dir():
        raise VisualizationError(f"path = {str(target)!r}: is a directory; expected a file name")
    html = scene_html(robot, t, q, q_des, **kwargs)
    _write_atomically(target, html)
    return target


def export_result_html(
    result: Any,
    path: str | os.PathLike[str],
    robot: Robot | None = None,
    **kwargs: Any,
) -> Path:
    """Write the offline HTML animation of a simulation result.

    Args:
        result: Anything with ``t``, ``q`` (and ``q_des``, ``config``).
        path: Output file.
        robot: The arm; ``None`` loads it from ``result.config.robot``.
        **kwargs: As for :func:`export_html`.

    Returns:
        The path written.
    """
    t, q, q_des = _result_series(result)
    return export_html(_result_robot(result, robot), t, q, q_des, path=path, **kwargs)


def inline(viewer: Viewer | None = None, height: int = 400, static: bool = False) -> Any:
    """Make an ``IPython.display.HTML`` object showing the viewer in a notebook cell.

    Args:
        viewer: The viewer; ``None`` uses :func:`~fcc_pin.viz.viewer.default_viewer`.
        height: Cell height (px).
        static: Embed a snapshot of the scene (animations included) instead of the
            live page. Use it when the notebook's browser runs on another machine:
            the live server only listens on ``127.0.0.1``.

    Returns:
        The HTML object; make it the last expression of the cell.
    """
    from IPython.display import HTML

    viewer = default_viewer() if viewer is None else viewer
    return HTML(viewer._cell_html(height, static=static))


def display_inline(viewer: Viewer | None = None, height: int = 400, static: bool = False) -> Viewer:
    """Display the viewer in the current notebook cell now; see :func:`inline`.

    Returns:
        The viewer.
    """
    from IPython.display import display

    viewer = default_viewer() if viewer is None else viewer
    display(inline(viewer, height=height, static=static))
    return viewer


def animation_targets(
    reproduction: Any, directory: Path, controller: str = "fcc"
) -> list[tuple[Any, Path]]:
    """The runs :func:`write_animations` animates and their pages, one per scenario.

    Creates ``directory/animations``.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
        directory: Output directory; the pages go into its ``animations/``.
        controller: Whose run to animate (the first one when absent).

    Returns:
        ``(result, path)`` per scenario, ``path`` being ``<scenario>_<controller>.html``.
    """
    (directory / "animations").mkdir(exist_ok=True)
    targets = []
    for scenario, by_ctrl in reproduction.results.items():
        name = controller if controller in by_ctrl else next(iter(by_ctrl))
        targets.append((by_ctrl[name], directory / "animations" / f"{scenario}_{name}.html"))
    return targets


def export_results_html(targets: Sequence[tuple[Any, Path]]) -> list[Path]:
    """:func:`export_result_html` for every ``(result, path)``, in one process.

    One call (one pool job) for all the pages pays the viewer's imports once.

    Returns:
        The paths written.
    """
    return [export_result_html(result, path) for result, path in targets]


def write_animations(
    reproduction: Any,
    directory: Path,
    controller: str = "fcc",
    session: Session | None = None,
) -> list[Path]:
    """One offline HTML animation per scenario (``controller``'s run, desired as ghost).

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
        directory: Output directory; the pages go into its ``animations/``.
        controller: Whose run to animate (the first one when absent).
        session: Writes the pages in one of its worker processes (one job), which
            leaves this process free; ``None`` writes them here. The pages are the same.

    Returns:
        The HTML paths.
    """
    targets = animation_targets(reproduction, directory, controller)
    if session is None:
        return export_results_html(targets)
    return session.jobs([Job(export_results_html, (targets,))])[0]
