"""An in-process meshcat window: the scene tree without a server, for HTML export."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from fcc_pin.viz.errors import ViewerServerError
from fcc_pin.viz.server import _import_meshcat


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
