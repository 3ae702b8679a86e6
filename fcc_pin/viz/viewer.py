"""The :class:`Viewer` (a meshcat client plus the server it owns) and how to get one.

* :func:`start_server` starts a private loopback server (:mod:`fcc_pin.viz.server`)
  and connects a viewer to it.
* :func:`default_viewer` is the module's shared viewer, restarted when it died.
* :func:`_offline_viewer` has no server: its scene lives in this process, for
  exports.
"""

from __future__ import annotations

import contextlib
import html
import io
import os
import subprocess
import threading
import time
from collections.abc import Iterator
from typing import IO, TYPE_CHECKING, Any

from fcc_pin.viz.errors import ViewerServerError
from fcc_pin.viz.recorder import _SceneRecorder
from fcc_pin.viz.server import (
    _check_ports,
    _count_browsers,
    _import_meshcat,
    _parse_handshake,
    _read_handshake,
    _read_log,
    _spawn,
    _startup_error,
    _stop,
    _track,
    _untrack,
)

if TYPE_CHECKING:
    import meshcat

__all__ = ["REQUEST_TIMEOUT_S", "Viewer", "default_viewer", "start_server"]

REQUEST_TIMEOUT_S = 60.0
"""A meshcat request that gets no answer within this time raises :class:`ViewerServerError`."""

_DEFAULT: Viewer | None = None
_DEFAULT_LOCK = threading.Lock()


def _iframe_html(height: int, src: str | None = None, srcdoc: str | None = None) -> str:
    """A resizable ``<div>`` of ``height`` px holding an iframe of ``src`` or ``srcdoc``."""
    attribute = f'src="{html.escape(src)}"' if src is not None else ""
    if srcdoc is not None:
        attribute = f'srcdoc="{html.escape(srcdoc, quote=True)}"'
    return (
        f'<div style="height: {int(height)}px; width: 100%; overflow-x: auto; '
        f'overflow-y: hidden; resize: both"><iframe {attribute} '
        'style="width: 100%; height: 100%; border: none"></iframe></div>'
    )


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
        log: IO[bytes] | None = None,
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
        return _read_log(self._log)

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

    def _connect(self, zmq_url: str, url: str) -> None:
        """Point the meshcat client at a server that answered on ``zmq_url``."""
        meshcat = _import_meshcat()

        self.zmq_url, self.url = zmq_url, url
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL
            self.visualizer = meshcat.Visualizer(zmq_url=zmq_url)
        self.visualizer.window.web_url = url
        self._configure_socket()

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
            return _count_browsers(self.visualizer.window.zmq_socket)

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
    def _cell_html(self, height: int = 400, static: bool = False) -> str:
        """The iframe (``height`` px) of the live page, or of a snapshot when ``static``."""
        if static or not self.is_live:
            return _iframe_html(height, srcdoc=self.static_html())
        return _iframe_html(height, src=self.url)

    def jupyter_cell(self, height: int = 400) -> Any:
        """Return an ``IPython.display.HTML`` iframe (``height`` px) of the live page.

        The live page is only reachable from the same machine; an offline or closed
        viewer gives the snapshot of :meth:`render_static`.
        """
        from IPython.display import HTML

        return HTML(self._cell_html(height))

    def render_static(self, height: int = 400) -> Any:
        """Return an ``IPython.display.HTML`` snapshot (``height`` px) that needs no server."""
        from IPython.display import HTML

        return HTML(self._cell_html(height, static=True))

    def _repr_html_(self) -> str:
        return self._cell_html(400)

    # -- lifetime ----------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect and stop the server subprocess (idempotent)."""
        global _DEFAULT
        if self._closed:
            return
        self._closed = True
        _untrack(self)
        with _DEFAULT_LOCK:
            if _DEFAULT is self:
                _DEFAULT = None
        socket = getattr(self.visualizer.window, "zmq_socket", None)
        if socket is not None:
            with contextlib.suppress(Exception):
                socket.close(linger=0)
        if self.process is not None and os.getpid() == self._owner_pid:
            _stop(self.process)
        if self._log is not None:
            with contextlib.suppress(Exception):
                self._log.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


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
        VisualizationError: A port is not an integer in 1..65535.
    """
    meshcat = _import_meshcat()
    _check_ports(port=port, zmq_port=zmq_port)
    proc, log = _spawn(port, zmq_port)
    viewer = Viewer(meshcat.Visualizer(window=_SceneRecorder()), process=proc, log=log)
    _track(viewer)  # from here on, close() at exit even if the rest fails
    urls = _parse_handshake(_read_handshake(proc, timeout))
    if urls is None:
        error = _startup_error(proc.poll(), viewer.server_log(), timeout)
        viewer.close()
        raise error
    viewer._connect(*urls)
    return viewer


def default_viewer() -> Viewer:
    """Return the module's shared viewer, started on first use and restarted if it died."""
    global _DEFAULT
    with _DEFAULT_LOCK:
        current = _DEFAULT
    if current is not None and current.is_live:
        return current
    if current is not None:
        current.close()
    viewer = start_server()
    with _DEFAULT_LOCK:
        _DEFAULT = viewer
    return viewer


def _offline_viewer() -> Viewer:
    """Make a viewer without server whose scene is kept in this process (for exports)."""
    meshcat = _import_meshcat()

    return Viewer(meshcat.Visualizer(window=_SceneRecorder()))
