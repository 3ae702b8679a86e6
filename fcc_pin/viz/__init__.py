"""Meshcat visualisation: the arm at a configuration, animated runs, offline HTML.

* :func:`start_server` starts a private meshcat server that listens on
  ``127.0.0.1`` only and dies with the Python process that started it (at normal
  exit, and also when that process is killed with SIGKILL).
* :func:`show` draws a robot at a configuration; :func:`animate` / :func:`play`
  play a run: the actual arm, the desired configuration as a translucent ghost and
  the end-effector trail.
* :func:`export_html` / :func:`export_result_html` write one self-contained HTML
  file that plays the animation offline (no server, no network).
* :func:`inline` / :func:`display_inline` show a viewer inside a notebook cell.

Angles are in rad, times in s, lengths in m.

The modules, each importing only those above it:

* :mod:`~fcc_pin.viz.errors`: :class:`VisualizationError`, :class:`ViewerServerError`.
* :mod:`~fcc_pin.viz.server`: the loopback server subprocess and its script.
* :mod:`~fcc_pin.viz.recorder`: an in-process scene tree standing in for a server.
* :mod:`~fcc_pin.viz.viewer`: :class:`Viewer`, :func:`start_server`,
  :func:`default_viewer`.
* :mod:`~fcc_pin.viz.inputs`: checks of user arrays, colours and results.
* :mod:`~fcc_pin.viz.drawing` / :mod:`~fcc_pin.viz.camera`: the arm, trails, camera.
* :mod:`~fcc_pin.viz.scene`: :func:`show`, :func:`animate`, :func:`play`.
* :mod:`~fcc_pin.viz.export`: HTML files and notebook cells.
* ``__main__``: ``python -m fcc_pin.viz [ROBOT]``.
"""

from __future__ import annotations

# ``X as X``: re-exported on purpose; the constants and the two private helpers (used by
# the tests) were importable from ``fcc_pin.viz`` before it was split into modules.
from fcc_pin.viz.drawing import DESIRED_TRAIL_COLOR as DESIRED_TRAIL_COLOR
from fcc_pin.viz.drawing import GHOST_COLOR as GHOST_COLOR
from fcc_pin.viz.drawing import MAX_TRAIL_POINTS as MAX_TRAIL_POINTS
from fcc_pin.viz.drawing import ROOT as ROOT
from fcc_pin.viz.drawing import TRAIL_COLOR as TRAIL_COLOR
from fcc_pin.viz.errors import ViewerServerError, VisualizationError
from fcc_pin.viz.export import display_inline, export_html, export_result_html, inline, scene_html
from fcc_pin.viz.scene import _frame_indices as _frame_indices
from fcc_pin.viz.scene import animate, play, show
from fcc_pin.viz.server import LOOPBACK
from fcc_pin.viz.viewer import REQUEST_TIMEOUT_S as REQUEST_TIMEOUT_S
from fcc_pin.viz.viewer import Viewer, default_viewer, start_server
from fcc_pin.viz.viewer import _offline_viewer as _offline_viewer

__all__ = [
    "LOOPBACK",
    "ViewerServerError",
    "VisualizationError",
    "Viewer",
    "start_server",
    "default_viewer",
    "show",
    "animate",
    "play",
    "export_html",
    "export_result_html",
    "scene_html",
    "inline",
    "display_inline",
]
