"""The private meshcat server: a loopback-only subprocess that dies with its parent.

The server is meshcat's own ``ZMQWebSocketBridge`` run in a child Python process
(:data:`_SERVER_SCRIPT`), with its web server bound to :data:`LOOPBACK` instead of
every interface and one extra request (:data:`_CLIENTS_COMMAND`). The child exits
when the parent closes the child's stdin pipe, when the parent dies (even by
SIGKILL: the kernel closes the pipe) and when it is re-parented.

Everything that owns a server registers with :func:`_track` and is closed at
interpreter exit by :func:`_close_all`.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import selectors
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path
from typing import IO, Any, Protocol

from fcc_pin.viz.errors import ViewerServerError, VisualizationError

__all__ = ["LOOPBACK"]

LOOPBACK = "127.0.0.1"
"""The only address the meshcat server listens on."""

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


# --------------------------------------------------------------------------------------
# Owners of a server, closed at exit
# --------------------------------------------------------------------------------------


class _Owner(Protocol):
    """Anything holding a server process that must be released at exit."""

    def close(self) -> None:
        """Release the server (idempotent)."""


_LIVE: set[_Owner] = set()
_LIVE_LOCK = threading.Lock()


def _track(owner: _Owner) -> None:
    """Close ``owner`` at interpreter exit unless it is untracked before."""
    with _LIVE_LOCK:
        _LIVE.add(owner)


def _untrack(owner: _Owner) -> None:
    """Forget ``owner`` (no-op when it is not tracked)."""
    with _LIVE_LOCK:
        _LIVE.discard(owner)


@atexit.register
def _close_all() -> None:
    with _LIVE_LOCK:
        owners = list(_LIVE)
    for owner in owners:
        owner.close()


# --------------------------------------------------------------------------------------
# Starting and stopping the subprocess
# --------------------------------------------------------------------------------------


def _import_meshcat() -> Any:
    """Import meshcat, silencing its import of the deprecated ``zmq.eventloop.ioloop``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat
        import meshcat.animation
        import meshcat.geometry
        import meshcat.servers.zmqserver
    return meshcat


def _check_ports(**ports: int | None) -> None:
    """Raise :class:`VisualizationError` unless every port is ``None`` or in 1..65535."""
    for name, value in ports.items():
        if value is not None and not (isinstance(value, int) and 0 < value < 65536):
            raise VisualizationError(f"{name} = {value!r}: expected an integer in 1..65535")


def _spawn(port: int | None, zmq_port: int | None) -> tuple[subprocess.Popen[bytes], IO[bytes]]:
    """Start the server subprocess; it prints one handshake line on stdout.

    Args:
        port: Web (HTTP/websocket) port; ``None`` takes the first free one from 7000.
        zmq_port: ZeroMQ command port; ``None`` takes the first free one from 6000.

    Returns:
        The process (its stdin is the lifeline pipe, its stdout carries the handshake)
        and the temporary file that receives its stderr.
    """
    meshcat = _import_meshcat()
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
    return proc, log


def _read_handshake(proc: subprocess.Popen[bytes], timeout: float) -> str:
    """Read the server's first stdout line, or ``""`` on timeout/exit.

    Args:
        proc: The server subprocess.
        timeout: Seconds to wait for the line.

    Returns:
        The line, stripped.
    """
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


def _parse_handshake(line: str) -> tuple[str, str] | None:
    """Return ``(zmq_url, web_url)`` from a handshake line, or ``None`` if it has none."""
    fields = dict(part.split("=", 1) for part in line.split() if "=" in part)
    if "zmq_url" not in fields or "web_url" not in fields:
        return None
    return fields["zmq_url"], fields["web_url"]


def _startup_error(status: int | None, log: str, timeout: float) -> ViewerServerError:
    """The error for a server that gave no handshake.

    Args:
        status: The process's exit code, ``None`` while it still runs.
        log: What it printed on stderr; the last three lines go into the message.
        timeout: Seconds that were waited for the handshake.

    Returns:
        The error to raise.
    """
    detail = log.strip().splitlines()[-3:]
    why = f"exited with code {status}" if status is not None else f"no answer in {timeout:g} s"
    return ViewerServerError(
        f"meshcat server did not start ({why}): {' | '.join(detail) or 'no output'}"
    )


def _read_log(log: IO[bytes] | None) -> str:
    """Return everything written to the server's log file so far (``""`` if closed)."""
    if log is None or log.closed:
        return ""
    log.flush()
    log.seek(0)
    return log.read().decode("utf-8", "replace")


def _count_browsers(socket: Any) -> int:
    """Ask our server over its ZeroMQ ``socket`` how many browser pages are connected."""
    socket.send(_CLIENTS_COMMAND)
    return int(socket.recv())


def _stop(proc: subprocess.Popen[bytes]) -> None:
    """Stop the server subprocess: EOF on its lifeline, then SIGTERM, then SIGKILL."""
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
    with contextlib.suppress(Exception):
        if proc.stdout is not None:
            proc.stdout.close()
