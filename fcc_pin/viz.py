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
"""

from __future__ import annotations

import atexit
import contextlib
import io
import json
import os
import selectors
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from fcc_pin.errors import FccPinError

if TYPE_CHECKING:
    import meshcat

    from fcc_pin.robot import Robot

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

LOOPBACK = "127.0.0.1"
"""The only address the meshcat server listens on."""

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

REQUEST_TIMEOUT_S = 60.0
"""A meshcat request that gets no answer within this time raises :class:`ViewerServerError`."""


class VisualizationError(FccPinError, ValueError):
    """Bad input to a visualisation function (array shape, robot without geometry …)."""


class ViewerServerError(FccPinError, RuntimeError):
    """The meshcat server could not be started or stopped answering."""


# --------------------------------------------------------------------------------------
# The server
# --------------------------------------------------------------------------------------

# Run in the server subprocess as ``python -u -c _SERVER_SCRIPT PARENT_PID HOST ZMQ WEB``.
# It must not import fcc_pin (slow, and it may not be importable in the child's cwd).
_SERVER_SCRIPT = r"""
import os, sys, threading, time

parent_pid, host = int(sys.argv[1]), sys.argv[2]
zmq_port, web_port = int(sys.argv[3]), int(sys.argv[4])

def _watch_pipe():
    # The parent holds the write end of our stdin; the kernel closes it whenever
    # the parent dies (even by SIGKILL), so read() returns b"" (EOF) and we exit.
    try:
        while os.read(0, 4096):
            pass
    except OSError:
        pass
    os._exit(0)

def _watch_parent():
    # Backup for the pipe: a fork of the parent may keep the pipe open, but once
    # the parent itself is gone we are re-parented and getppid() changes.
    while os.getppid() == parent_pid:
        time.sleep(0.2)
    os._exit(0)

for _target in (_watch_pipe, _watch_parent):
    threading.Thread(target=_target, daemon=True).start()

from meshcat.servers import zmqserver

class LoopbackBridge(zmqserver.ZMQWebSocketBridge):
    def handle_zmq(self, frames):
        # A non-blocking "how many browsers?" (meshcat's "wait" never answers without one,
        # and a REP socket that has not answered cannot take the next request).
        if frames[0] == b"fcc_pin_clients":
            self.zmq_socket.send(str(len(self.websocket_pool)).encode())
        else:
            super().handle_zmq(frames)

    # meshcat 0.3.2 calls app.listen(port), i.e. on every interface; force our host.
    def make_app(self):
        app = super().make_app()
        listen = app.listen
        def listen_on_host(port, address=None, **kwargs):
            return listen(port, address=self.host, **kwargs)
        app.listen = listen_on_host
        return app

bridge = LoopbackBridge(
    zmq_url=None if zmq_port == 0 else "tcp://%s:%d" % (host, zmq_port),
    host=host,
    port=None if web_port == 0 else web_port,
)
print("zmq_url=%s web_url=%s" % (bridge.zmq_url, bridge.web_url), flush=True)
os.dup2(2, 1)  # later prints go to the log; nobody reads our stdout pipe any more
try:
    bridge.run()
except KeyboardInterrupt:
    pass
"""

_CLIENTS_COMMAND = b"fcc_pin_clients"
"""Request understood by our server: the number of connected browser pages."""

_LIVE: set[Viewer] = set()
_LIVE_LOCK = threading.Lock()
_DEFAULT: Viewer | None = None


@atexit.register
def _close_all() -> None:
    with _LIVE_LOCK:
        viewers = list(_LIVE)
    for viewer in viewers:
        viewer.close()


def _import_meshcat() -> Any:
    """Import meshcat, silencing its import of the deprecated ``zmq.eventloop.ioloop``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat
        import meshcat.animation
        import meshcat.geometry
        import meshcat.servers.zmqserver
    return meshcat


class _SceneRecorder:
    """A meshcat window without a server: keeps the scene tree in this process.

    It runs meshcat's own server-side handler (``ZMQWebSocketBridge.handle_zmq``) on
    an in-process scene tree, so :meth:`get_scene` returns exactly the page that a
    real server's ``static_html()`` would.
    """

    web_url = None

    def __init__(self) -> None:
        _import_meshcat()
        from meshcat.servers.tree import SceneTree

        self._reply = b""
        self._bridge = SimpleNamespace(
            tree=SceneTree(),
            websocket_pool=set(),
            zmq_socket=SimpleNamespace(send=self._store_reply),
            forward_to_websockets=lambda frames: None,
        )

    def _store_reply(self, data: bytes) -> None:
        self._reply = data

    def _handle(self, frames: list[bytes]) -> bytes:
        from meshcat.servers.zmqserver import ZMQWebSocketBridge

        ZMQWebSocketBridge.handle_zmq(self._bridge, frames)
        return self._reply

    def send(self, command: Any) -> None:
        """Apply one meshcat command (anything with ``lower()``) to the scene tree."""
        import umsgpack

        data = command.lower()
        reply = self._handle(
            [data["type"].encode("utf-8"), data["path"].encode("utf-8"), umsgpack.packb(data)]
        )
        if reply != b"ok":  # pragma: no cover - meshcat's handler only fails on bad frames
            raise ViewerServerError(f"meshcat rejected a {data['type']} command: {reply!r}")

    def get_scene(self) -> str:
        """Return the self-contained HTML page of the current scene."""
        return self._handle([b"get_scene"]).decode("utf-8")


class Viewer:
    """A meshcat viewer: a private loopback server plus the client talking to it.

    Use :func:`start_server` (or :func:`default_viewer`) to get one; close it with
    :meth:`close` or a ``with`` block. Indexing (``viewer["path"]``) gives the
    underlying :class:`meshcat.Visualizer` node.

    Attributes:
        visualizer: The meshcat client (``meshcat.Visualizer``).
        url: Page to open in a browser, e.g. ``http://127.0.0.1:7000/static/``
            (``None`` for an offline viewer).
        zmq_url: Where the client sends commands (``None`` offline).
        process: The server subprocess (``None`` offline or when not owned).
    """

    def __init__(
        self,
        visualizer: meshcat.Visualizer,
        url: str | None = None,
        zmq_url: str | None = None,
        process: subprocess.Popen[bytes] | None = None,
        log: Any = None,
    ) -> None:
        self.visualizer = visualizer
        self.url = url
        self.zmq_url = zmq_url
        self.process = process
        self._log = log
        self._owner_pid = os.getpid()
        self._closed = False
        self._has_animation = False

    # -- status ------------------------------------------------------------------------
    @property
    def pid(self) -> int | None:
        """Process id of the server subprocess, or ``None``."""
        return None if self.process is None else self.process.pid

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    @property
    def is_live(self) -> bool:
        """Whether this viewer talks to a running server (not offline, not closed)."""
        if self._closed or self.zmq_url is None:
            return False
        return self.process is None or self.process.poll() is None

    def server_log(self) -> str:
        """Return what the server subprocess printed on stderr so far."""
        if self._log is None or self._log.closed:
            return ""
        self._log.flush()
        self._log.seek(0)
        return self._log.read().decode("utf-8", "replace")

    def __repr__(self) -> str:
        state = "closed" if self._closed else ("offline" if self.url is None else self.url)
        return f"<fcc_pin.viz.Viewer {state}>"

    # -- meshcat access ----------------------------------------------------------------
    def __getitem__(self, path: str) -> meshcat.Visualizer:
        return self.visualizer[path]

    def _check_open(self) -> None:
        if self._closed:
            raise ViewerServerError("viewer: this viewer is closed; start a new one")

    @contextlib.contextmanager
    def _requests(self) -> Iterator[None]:
        """Turn a meshcat request that times out into a clear error."""
        import zmq

        self._check_open()
        try:
            yield
        except zmq.error.Again:
            alive = self.process is None or self.process.poll() is None
            self._reconnect()
            raise ViewerServerError(
                f"meshcat server at {self.zmq_url} did not answer within "
                f"{REQUEST_TIMEOUT_S:g} s (server process {'running' if alive else 'dead'})"
            ) from None

    def _configure_socket(self) -> None:
        import zmq

        socket = getattr(self.visualizer.window, "zmq_socket", None)
        if socket is not None:
            socket.setsockopt(zmq.LINGER, 0)
            socket.setsockopt(zmq.RCVTIMEO, int(REQUEST_TIMEOUT_S * 1000))
            socket.setsockopt(zmq.SNDTIMEO, int(REQUEST_TIMEOUT_S * 1000))

    def _reconnect(self) -> None:
        window = self.visualizer.window
        if hasattr(window, "connect_zmq"):
            window.zmq_socket.close(linger=0)
            window.connect_zmq()
            self._configure_socket()

    def static_html(self) -> str:
        """Return the scene as one self-contained HTML page (animations included)."""
        with self._requests():
            return self.visualizer.static_html()

    def browsers(self) -> int:
        """Return how many browser pages are connected to the server now."""
        self._check_open()
        if self.zmq_url is None:
            return 0
        with self._requests():
            socket = self.visualizer.window.zmq_socket
            socket.send(_CLIENTS_COMMAND)
            return int(socket.recv())

    def wait(self, timeout: float | None = None) -> None:
        """Block until a browser has the viewer page open.

        Unlike meshcat's own ``wait``, giving up leaves the server usable.

        Args:
            timeout: Give up after this many seconds (``None``: wait forever).

        Raises:
            ViewerServerError: On timeout or for an offline viewer.
        """
        if self.zmq_url is None:
            raise ViewerServerError("viewer.wait(): an offline viewer has no browser to wait for")
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.browsers() == 0:
            if deadline is not None and time.monotonic() >= deadline:
                raise ViewerServerError(
                    f"viewer.wait(): no browser opened {self.url} within {timeout:g} s"
                )
            time.sleep(0.05)

    def open(self) -> Viewer:
        """Open the viewer page in the default web browser."""
        import webbrowser

        self._check_open()
        if self.url is None:
            raise ViewerServerError("viewer.open(): an offline viewer has no page to open")
        webbrowser.open(self.url, new=2)
        return self

    # -- notebooks ---------------------------------------------------------------------
    def jupyter_cell(self, height: int = 400) -> Any:
        """Return an ``IPython.display.HTML`` iframe of the live page (same machine only)."""
        return inline(self, height=height)

    def render_static(self, height: int = 400) -> Any:
        """Return an ``IPython.display.HTML`` snapshot of the scene that needs no server."""
        return inline(self, height=height, static=True)

    def _repr_html_(self) -> str:
        if self.is_live:
            return _iframe_html(src=self.url, height=400)
        return _iframe_html(srcdoc=self.static_html(), height=400)

    # -- lifetime ----------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect and stop the server subprocess (idempotent)."""
        global _DEFAULT
        if self._closed:
            return
        self._closed = True
        with _LIVE_LOCK:
            _LIVE.discard(self)
            if _DEFAULT is self:
                _DEFAULT = None
        socket = getattr(self.visualizer.window, "zmq_socket", None)
        if socket is not None:
            with contextlib.suppress(Exception):
                socket.close(linger=0)
        proc = self.process
        if proc is not None and os.getpid() == self._owner_pid:
            with contextlib.suppress(Exception):
                if proc.stdin is not None:
                    proc.stdin.close()  # EOF: the server exits on its own
            if proc.poll() is None:
                proc.terminate()
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:  # pragma: no cover - terminate suffices
                proc.kill()
                proc.wait()
            for stream in (proc.stdout,):
                with contextlib.suppress(Exception):
                    if stream is not None:
                        stream.close()
        if self._log is not None:
            with contextlib.suppress(Exception):
                self._log.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _read_handshake(proc: subprocess.Popen[bytes], timeout: float) -> str:
    """Read the server's first stdout line, or ``""`` on timeout/exit."""
    assert proc.stdout is not None
    deadline = time.monotonic() + timeout
    buffer = b""
    with selectors.DefaultSelector() as selector:
        selector.register(proc.stdout, selectors.EVENT_READ)
        while b"\n" not in buffer:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not selector.select(remaining):
                return ""
            chunk = os.read(proc.stdout.fileno(), 4096)
            if not chunk:
                return ""
            buffer += chunk
    return buffer.split(b"\n", 1)[0].decode("utf-8", "replace").strip()


def start_server(
    port: int | None = None, zmq_port: int | None = None, timeout: float = 30.0
) -> Viewer:
    """Start a private meshcat server on ``127.0.0.1`` and connect a client to it.

    The server runs in a subprocess (meshcat's own server, with its web server bound
    to the loopback interface instead of all interfaces). It stops on
    :meth:`Viewer.close`, at interpreter exit, and also when this process dies
    abruptly: it watches a pipe whose write end only this process holds, and polls
    its parent pid.

    Args:
        port: Web (HTTP/websocket) port; ``None`` takes the first free one from 7000.
        zmq_port: ZeroMQ command port; ``None`` takes the first free one from 6000.
        timeout: Seconds to wait for the server to come up.

    Returns:
        The viewer; open :attr:`Viewer.url` in a browser.

    Raises:
        ViewerServerError: The server did not start (the message carries its log).
    """
    meshcat = _import_meshcat()

    for name, value in (("port", port), ("zmq_port", zmq_port)):
        if value is not None and not (isinstance(value, int) and 0 < value < 65536):
            raise VisualizationError(f"{name} = {value!r}: expected an integer in 1..65535")
    env = dict(os.environ)
    meshcat_root = str(Path(meshcat.__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (meshcat_root, env.get("PYTHONPATH")) if p)
    log = tempfile.TemporaryFile(prefix="fcc_pin_meshcat_")
    cmd = [sys.executable, "-u", "-c", _SERVER_SCRIPT, str(os.getpid()), LOOPBACK]
    cmd += [str(zmq_port or 0), str(port or 0)]
    proc = subprocess.Popen(
        cmd,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=log,
        env=env,
        close_fds=True,
        start_new_session=True,  # a Ctrl-C in a terminal/notebook must not kill it
    )
    viewer = Viewer(meshcat.Visualizer(window=_SceneRecorder()), process=proc, log=log)
    with _LIVE_LOCK:
        _LIVE.add(viewer)  # from here on, close() at exit even if the rest fails
    line = _read_handshake(proc, timeout)
    fields = dict(part.split("=", 1) for part in line.split() if "=" in part)
    if "zmq_url" not in fields or "web_url" not in fields:
        status = proc.poll()
        detail = viewer.server_log().strip().splitlines()[-3:]
        viewer.close()
        why = f"exited with code {status}" if status is not None else f"no answer in {timeout:g} s"
        raise ViewerServerError(
            f"meshcat server did not start ({why}): {' | '.join(detail) or 'no output'}"
        )
    viewer.zmq_url, viewer.url = fields["zmq_url"], fields["web_url"]
    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL
        viewer.visualizer = meshcat.Visualizer(zmq_url=viewer.zmq_url)
    viewer.visualizer.window.web_url = viewer.url
    viewer._configure_socket()
    return viewer


def default_viewer() -> Viewer:
    """Return the module's shared viewer, started on first use and restarted if it died."""
    global _DEFAULT
    with _LIVE_LOCK:
        current = _DEFAULT
    if current is not None and current.is_live:
        return current
    if current is not None:
        current.close()
    viewer = start_server()
    with _LIVE_LOCK:
        _DEFAULT = viewer
    return viewer


def _offline_viewer() -> Viewer:
    """Make a viewer without server whose scene is kept in this process (for exports)."""
    meshcat = _import_meshcat()

    return Viewer(meshcat.Visualizer(window=_SceneRecorder()))


# --------------------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------------------


def _check_robot(robot: Robot) -> pin.GeometryModel:
    if not hasattr(robot, "model") or not isinstance(robot.model, pin.Model):
        raise VisualizationError(
            f"robot = {type(robot).__name__}: expected an fcc_pin.robot.Robot (from load_robot)"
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


def _as_configuration(robot: Robot, q: Any, name: str = "q") -> np.ndarray:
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


def _array(name: str, value: Any) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise VisualizationError(
            f"{name} = {type(value).__name__}: cannot be read as an array of numbers"
        ) from None


def _as_times(t: Any) -> np.ndarray:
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
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise VisualizationError(f"{name} = {value!r}: expected a positive number") from None
    if not (np.isfinite(number) and number > 0):
        raise VisualizationError(f"{name} = {value!r}: expected a positive finite number")
    return number


def _as_rgba(name: str, color: Sequence[float] | None) -> np.ndarray | None:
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


# --------------------------------------------------------------------------------------
# Drawing
# --------------------------------------------------------------------------------------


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
    """One copy of the robot's visual model in the viewer, under ``fcc_pin/<name>``."""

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


def _set_camera(viewer: Viewer, points: np.ndarray, margin: float = 0.15) -> None:
    """Place meshcat's default camera so that all ``points`` (m) are in view.

    The orbit controls of meshcat 0.3.2 always look at the world origin (the arm's
    base), so only the camera position is chosen: a planar motion is seen face on,
    anything else from the front right and above, from just far enough away.

    Args:
        viewer: The viewer.
        points: Points to keep in view (m), shape ``(M, 3)``.
        margin: Extra room around the points (m), for the links' thickness.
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
    direction = direction / np.linalg.norm(direction)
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


def _clear(viewer: Viewer) -> None:
    import meshcat.animation as mca

    viewer[ROOT].delete()
    if viewer._has_animation:  # replace the old animation, which would move the new arm
        viewer.visualizer.set_animation(mca.Animation(), play=False)
        viewer._has_animation = False


def _draw_trail(viewer: Viewer, name: str, points: np.ndarray, color: int) -> None:
    import meshcat.geometry as mg

    if points.shape[0] > MAX_TRAIL_POINTS:
        keep = np.unique(np.linspace(0, points.shape[0] - 1, MAX_TRAIL_POINTS).astype(int))
        points = points[keep]
    if points.shape[0] < 2:
        return
    geometry = mg.PointsGeometry(points.T.astype(np.float32))
    viewer[f"{ROOT}/{name}"].set_object(mg.Line(geometry, mg.LineBasicMaterial(color=color)))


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
    """Draw an animated run into ``viewer``; see :func:`animate` for the arguments."""
    import meshcat.animation as mca

    _check_robot(robot)
    t_arr = _as_times(t)
    q_arr = _as_trajectory(robot, t_arr, q, "q")
    qd_arr = None if q_des is None else _as_trajectory(robot, t_arr, q_des, "q_des")
    time_scale = _positive("time_scale", time_scale)
    fps = _positive("fps", fps)
    rgba = _as_rgba("color", color)
    if not 0.0 < float(ghost_opacity) <= 1.0:
        raise VisualizationError(f"ghost_opacity = {ghost_opacity!r}: expected a value in (0, 1]")
    if not (isinstance(repetitions, int) and repetitions >= 1):
        raise VisualizationError(f"repetitions = {repetitions!r}: expected an integer >= 1")
    frames = _frame_indices(t_arr, fps)

    with viewer._requests():
        _clear(viewer)
        arms = {"robot": (_ArmDrawing(viewer, robot, "robot", rgba), q_arr)}
        if qd_arr is not None:
            ghost = np.array([*GHOST_COLOR, float(ghost_opacity)])
            arms["ghost"] = (_ArmDrawing(viewer, robot, "ghost", ghost), qd_arr)
        for arm, series in arms.values():
            arm.display(series[frames[0]])  # also sets the mesh scales, which stay fixed
        if trail:
            _draw_trail(viewer, "trail", _ee_positions(robot, q_arr), TRAIL_COLOR)
            if qd_arr is not None:
                desired = _ee_positions(robot, qd_arr)
                _draw_trail(viewer, "trail_desired", desired, DESIRED_TRAIL_COLOR)
        if camera:
            shown = q_arr[frames] if qd_arr is None else np.vstack([q_arr[frames], qd_arr[frames]])
            _set_camera(viewer, _key_points(robot, shown[:: max(1, len(shown) // 200)]))
        duration = float(t_arr[frames[-1]] - t_arr[frames[0]]) / time_scale
        if len(frames) > 1:
            # Key times are in frames of 1/fps s of simulated time; the clip plays
            # fps·time_scale of them per second, so time_scale 0.5 is half speed.
            animation = mca.Animation(default_framerate=fps * time_scale)
            for k in frames:
                key = float(t_arr[k] - t_arr[frames[0]]) * fps
                with animation.at_frame(viewer.visualizer, key) as frame:
                    for arm, series in arms.values():
                        for node, placement in zip(
                            arm.nodes, arm.placements(series[k]), strict=True
                        ):
                            frame[node].set_transform(placement)
            viewer.visualizer.set_animation(animation, play=play, repetitions=repetitions)
            viewer._has_animation = True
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
        robot: The arm (from :func:`fcc_pin.robot.load_robot`); needs a visual model.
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


def _result_series(result: Any) -> tuple[Any, Any, Any]:
    missing = [name for name in ("t", "q") if not hasattr(result, name)]
    if missing:
        raise VisualizationError(
            f"result = {type(result).__name__}: has no attribute {', '.join(missing)}; "
            "expected a simulation result with t, q (and q_des)"
        )
    return result.t, result.q, getattr(result, "q_des", None)


def _result_robot(result: Any, robot: Robot | None) -> Robot:
    if robot is not None:
        return robot
    config = getattr(getattr(result, "config", None), "robot", None)
    if config is None:
        raise VisualizationError(
            f"result = {type(result).__name__}: has no config.robot to load the robot "
            "from; pass robot="
        )
    from fcc_pin.robot import load_robot_from_config

    return load_robot_from_config(config)


def play(
    result: Any,
    robot: Robot | None = None,
    viewer: Viewer | None = None,
    **kwargs: Any,
) -> Viewer:
    """Animate a simulation result (anything with ``t``, ``q``, ``q_des``, ``config``).

    Args:
        result: E.g. :class:`fcc_pin.result.Result`.
        robot: The arm; ``None`` loads it from ``result.config.robot``.
        viewer: Where to draw; ``None`` uses :func:`default_viewer`.
        **kwargs: Passed to :func:`animate` (``time_scale``, ``fps``, ``trail`` …).

    Returns:
        The viewer.
    """
    t, q, q_des = _result_series(result)
    return animate(_result_robot(result, robot), t, q, q_des, viewer=viewer, **kwargs)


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
        **kwargs: As for :func:`animate` (``time_scale``, ``fps``, ``trail``, ``color``,
            ``ghost_opacity``, ``camera``, ``repetitions``).

    Returns:
        The page (meshcat's ``static_html()``), a few MB of text.
    """
    viewer = _offline_viewer()
    _draw_scene(viewer, robot, t, q, q_des, **kwargs)
    return viewer.static_html()


def _write_atomically(path: Path, text: str) -> None:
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
        **kwargs: As for :func:`animate` (``time_scale``, ``fps``, ``trail``, ``color``,
            ``ghost_opacity``, ``camera``, ``repetitions``).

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


# --------------------------------------------------------------------------------------
# Notebooks
# --------------------------------------------------------------------------------------


def _iframe_html(height: int, src: str | None = None, srcdoc: str | None = None) -> str:
    import html

    attribute = f'src="{html.escape(src)}"' if src is not None else ""
    if srcdoc is not None:
        attribute = f'srcdoc="{html.escape(srcdoc, quote=True)}"'
    return (
        f'<div style="height: {int(height)}px; width: 100%; overflow-x: auto; '
        f'overflow-y: hidden; resize: both"><iframe {attribute} '
        'style="width: 100%; height: 100%; border: none"></iframe></div>'
    )


def inline(viewer: Viewer | None = None, height: int = 400, static: bool = False) -> Any:
    """Make an ``IPython.display.HTML`` object showing the viewer in a notebook cell.

    Args:
        viewer: The viewer; ``None`` uses :func:`default_viewer`.
        height: Cell height (px).
        static: Embed a snapshot of the scene (animations included) instead of the
            live page. Use it when the notebook's browser runs on another machine:
            the live server only listens on ``127.0.0.1``.

    Returns:
        The HTML object; make it the last expression of the cell.
    """
    from IPython.display import HTML

    viewer = default_viewer() if viewer is None else viewer
    if static or not viewer.is_live:
        return HTML(_iframe_html(height, srcdoc=viewer.static_html()))
    return HTML(_iframe_html(height, src=viewer.url))


def display_inline(viewer: Viewer | None = None, height: int = 400, static: bool = False) -> Viewer:
    """Display the viewer in the current notebook cell now; see :func:`inline`.

    Returns:
        The viewer.
    """
    from IPython.display import display

    viewer = default_viewer() if viewer is None else viewer
    display(inline(viewer, height=height, static=static))
    return viewer


def _main(argv: Sequence[str] | None = None) -> int:  # pragma: no cover - manual use
    """``python -m fcc_pin.viz [ROBOT]``: show a robot and keep the server up."""
    from fcc_pin.robot import load_robot

    args = list(sys.argv[1:] if argv is None else argv)
    viewer = show(load_robot(args[0] if args else "paper-2dof"))
    print(json.dumps({"url": viewer.url, "pid": viewer.pid}), flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        while viewer.is_live:
            time.sleep(0.5)
    viewer.close()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(_main())
