"""Tests of fcc_pin.viz that need no browser: HTML export, errors, the loopback server."""

from __future__ import annotations

import base64
import dataclasses
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import urllib.request
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import umsgpack

from fcc_pin import viz
from fcc_pin.config import RobotConfig
from fcc_pin.errors import FccPinError
from fcc_pin.model.robot import load_robot
from fcc_pin.viz import export as viz_export

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def run():
    t = np.linspace(0.0, 2.0, 2001)
    q = np.c_[1.2 * t / 2.0, 0.5 * np.sin(np.pi * t)]
    return t, q, q + 0.1


def commands(html: str) -> list[dict]:
    """Decode the meshcat commands embedded in a static HTML page."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(blob)) for blob in blobs]


def animation_of(html: str) -> dict:
    (command,) = [c for c in commands(html) if c["type"] == "set_animation"]
    return command


# --------------------------------------------------------------------------------------
# Export
# --------------------------------------------------------------------------------------


def test_export_html_is_self_contained_and_holds_the_animation(tmp_path, arm, run):
    t, q, q_des = run
    path = viz.export_html(arm, t, q, q_des, path=tmp_path / "out" / "run.html", time_scale=0.5)
    assert path == tmp_path / "out" / "run.html"
    assert sorted(p.name for p in path.parent.iterdir()) == ["run.html"]  # no temp file left
    html = path.read_text(encoding="utf-8")
    assert html.lstrip().startswith("<!DOCTYPE html>")
    assert "new MeshCat.Viewer" in html and len(html) > 500_000  # viewer code is inlined
    # Nothing is loaded from elsewhere: no external script, stylesheet or import.
    assert not re.search(r"<script[^>]*\bsrc\s*=", html, re.I)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?(https?:)?//", html, re.I)
    assert not re.search(r"@import\s+url\(\s*[\"']?(https?:)?//", html, re.I)

    cmds = commands(html)
    objects = {c["path"] for c in cmds if c["type"] == "set_object"}
    assert any(p.startswith("/meshcat/fcc_pin/robot/visuals/link1") for p in objects)
    assert any(p.startswith("/meshcat/fcc_pin/ghost/visuals/link1") for p in objects)
    assert {"/meshcat/fcc_pin/trail", "/meshcat/fcc_pin/trail_desired"} <= objects
    ghost = [c for c in cmds if c["type"] == "set_object" and "/ghost/" in c["path"]]
    assert all(m["transparent"] and m["opacity"] == pytest.approx(0.3)
               for c in ghost for m in c["object"]["materials"])  # fmt: skip

    anim = animation_of(html)
    assert anim["options"]["play"] is True
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert "/meshcat/fcc_pin/robot/visuals/link1_0" in clips
    assert "/meshcat/fcc_pin/ghost/visuals/link1_0" in clips
    clip = clips["/meshcat/fcc_pin/robot/visuals/link1_0"]
    assert clip["fps"] == pytest.approx(30 * 0.5)
    keys = {track["name"]: track["keys"] for track in clip["tracks"]}
    assert set(keys) == {".position", ".quaternion"}
    assert len(keys[".position"]) == 61  # 2 s at 30 fps, both ends included
    last = keys[".position"][-1]["time"] / clip["fps"]
    assert last == pytest.approx(2.0 / 0.5)  # half speed: 2 s of motion play in 4 s


def test_export_without_desired_or_trail(tmp_path, arm, run):
    t, q, _ = run
    html = viz.export_html(arm, t, q, path=tmp_path / "a.html", trail=False).read_text()
    paths = {c["path"] for c in commands(html) if c["type"] == "set_object"}
    assert not any("/ghost/" in p or "trail" in p for p in paths)
    assert any("/robot/" in p for p in paths)


def test_single_sample_gives_a_still_picture(tmp_path, arm):
    html = viz.export_html(arm, [0.0], [[0.1, 0.2]], path=tmp_path / "still.html").read_text()
    assert not [c for c in commands(html) if c["type"] == "set_animation"]
    assert any(c["type"] == "set_object" for c in commands(html))


def test_export_is_atomic(tmp_path, arm, run, monkeypatch):
    t, q, _ = run
    target = tmp_path / "run.html"
    target.write_text("previous")

    def broken_fsync(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(viz_export.os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="No space left"):
        viz.export_html(arm, t, q, path=target)
    assert target.read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["run.html"]


def test_export_keeps_mode_and_refuses_a_directory(tmp_path, arm, run):
    t, q, _ = run
    target = tmp_path / "run.html"
    target.write_text("x")
    target.chmod(0o640)
    viz.export_html(arm, t, q, path=target, fps=5)
    assert target.stat().st_mode & 0o777 == 0o640
    with pytest.raises(viz.VisualizationError, match="is a directory"):
        viz.export_html(arm, t, q, path=tmp_path)


def test_export_result_html_duck_typed(tmp_path, run):
    t, q, q_des = run
    result = SimpleNamespace(t=t, q=q, q_des=q_des, config=SimpleNamespace(robot=RobotConfig()))
    path = viz.export_result_html(result, tmp_path / "r.html", fps=10)
    assert animation_of(path.read_text())["animations"]
    with pytest.raises(viz.VisualizationError, match="no attribute q"):
        viz.export_result_html(SimpleNamespace(t=t), tmp_path / "x.html")
    with pytest.raises(viz.VisualizationError, match="config.robot"):
        viz.export_result_html(SimpleNamespace(t=t, q=q), tmp_path / "x.html")


def test_erd_robot_with_colour_override(tmp_path):
    robot = load_robot("double_pendulum")
    t = np.linspace(0, 1, 11)
    q = np.c_[t, -t]
    html = viz.scene_html(robot, t, q, q, color=(1.0, 0.0, 1.0))
    robot_objects = [
        c for c in commands(html) if c["type"] == "set_object" and "/robot/" in c["path"]
    ]
    assert robot_objects
    for c in robot_objects:
        assert [m["color"] for m in c["object"]["materials"]] == [0xFF00FF]


def test_ghost_of_a_collada_robot_is_translucent():
    robot = load_robot("ur5")  # .dae meshes: the viewer would use the files' materials
    t = np.linspace(0, 1, 6)
    q = np.tile(np.linspace(0, 1, 6)[:, None], (1, robot.model.nq))
    cmds = commands(viz.scene_html(robot, t, q, q + 0.2, ghost_opacity=0.25))
    objects = {c["path"]: c["object"] for c in cmds if c["type"] == "set_object"}
    ghost = {p: o for p, o in objects.items() if "/ghost/" in p}
    actual = {p: o for p, o in objects.items() if "/robot/" in p}
    assert len(ghost) == len(actual) == len(robot.visual_model.geometryObjects)
    assert all(o["object"]["type"] == "_meshfile_object" for o in actual.values())
    for o in ghost.values():  # triangles with our own translucent material
        assert o["geometries"][0]["type"] == "BufferGeometry"
        (material,) = o["materials"]
        assert material["transparent"] and material["opacity"] == pytest.approx(0.25)


def test_frame_subsampling():
    t = np.linspace(0, 1, 1001)
    frames = viz._frame_indices(t, 10)
    assert frames.tolist() == list(range(0, 1001, 100))
    assert viz._frame_indices(np.array([0.0, 0.0]), 30).tolist() == [0]
    coarse = np.array([0.0, 0.5, 1.0])
    assert viz._frame_indices(coarse, 30).tolist() == [0, 1, 2]  # never invents samples


# --------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"q": np.zeros((5, 3))}, r"q has shape \(5, 3\): expected \(5, 2\)"),
        ({"q": np.zeros(5)}, r"q has shape \(5,\): expected \(5, 2\)"),
        ({"q_des": np.zeros((4, 2))}, r"q_des has shape \(4, 2\): expected \(5, 2\)"),
        ({"t": np.zeros((5, 1))}, r"t has shape \(5, 1\): expected \(N,\)"),
        ({"t": [0, 1, 2, 1.5, 3]}, r"t must be non-decreasing: t\[3\] = 1.5 s"),
        ({"t": [0, 1, np.nan, 3, 4]}, r"t\[2\] = nan"),
        ({"q": np.full((5, 2), np.nan)}, r"q\[0, 0\] = nan at t = 0 s"),
        ({"time_scale": 0}, r"time_scale = 0: expected a positive"),
        ({"fps": -1}, r"fps = -1: expected a positive"),
        ({"fps": "fast"}, r"fps = 'fast': expected a positive number"),
        ({"color": (1, 2, 3)}, r"color = \[1.0, 2.0, 3.0\]: expected RGB or RGBA"),
        ({"ghost_opacity": 0}, r"ghost_opacity = 0: expected a value in \(0, 1\]"),
        ({"q": [[0, 0], [0]] * 2 + [[0, 0]]}, r"q = list: cannot be read as an array"),
    ],
)
def test_bad_input_is_named(arm, kwargs, message):
    args = {"t": np.linspace(0, 1, 5), "q": np.zeros((5, 2)), "q_des": None}
    args.update(kwargs)
    with pytest.raises(viz.VisualizationError, match=message) as info:
        viz.scene_html(arm, **args)
    assert isinstance(info.value, FccPinError) and isinstance(info.value, ValueError)


def test_robot_without_visual_model(arm, tmp_path):
    bare = dataclasses.replace(arm, visual_model=None)
    with pytest.raises(viz.VisualizationError, match="'paper-2dof' has no visual model"):
        viz.export_html(bare, [0.0], [[0.0, 0.0]], path=tmp_path / "x.html")
    with pytest.raises(viz.VisualizationError, match="no visual model"):
        viz.show(bare, viewer=viz._offline_viewer())
    with pytest.raises(viz.VisualizationError, match="expected an fcc_pin.model.robot.Robot"):
        viz.show("paper-2dof")  # type: ignore[arg-type]
    assert not (tmp_path / "x.html").exists()


def test_show_checks_configuration(arm):
    offline = viz._offline_viewer()
    with pytest.raises(viz.VisualizationError, match=r"q has shape \(3,\): expected \(2,\)"):
        viz.show(arm, [0.0, 0.0, 0.0], viewer=offline)
    with pytest.raises(viz.VisualizationError, match="must be finite"):
        viz.show(arm, [0.0, np.inf], viewer=offline)
    viz.show(arm, [0.3, -0.2], viewer=offline)
    assert "/meshcat/fcc_pin/robot/visuals/link1_0" in {
        c["path"] for c in commands(offline.static_html()) if c["type"] == "set_object"
    }


# --------------------------------------------------------------------------------------
# The server
# --------------------------------------------------------------------------------------


def _socket_inodes(pid: int) -> set[str]:
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        with_target = os.readlink(fd) if fd.is_symlink() else ""
        if with_target.startswith("socket:["):
            inodes.add(with_target[8:-1])
    return inodes


def _decode_address(hex_address: str) -> tuple[str, int]:
    host, port = hex_address.split(":")
    raw = bytes.fromhex(host)
    if len(raw) == 4:  # /proc/net/tcp: one little-endian 32-bit word
        address = ".".join(str(b) for b in raw[::-1])
    else:  # /proc/net/tcp6: four little-endian 32-bit words
        words = [raw[i : i + 4][::-1] for i in range(0, 16, 4)]
        address = ":".join(b"".join(words)[i : i + 2].hex() for i in range(0, 16, 2))
    return address, int(port, 16)


def listening(pid: int | None = None) -> list[tuple[str, int]]:
    """(address, port) of the TCP sockets in LISTEN state, optionally only of ``pid``."""
    inodes = _socket_inodes(pid) if pid is not None else None
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] != "0A":  # TCP_LISTEN
                continue
            if inodes is not None and fields[9] not in inodes:
                continue
            found.append(_decode_address(fields[1]))
    return found


def process_gone(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return True
    return stat.rsplit(")", 1)[1].split()[0] in ("Z", "X")  # a zombie has let go of all


def wait_until(predicate, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


def url_port(url: str) -> int:
    return int(re.match(r"^\w+://[^:/]+:(\d+)", url).group(1))


def test_server_listens_on_loopback_only_and_stops_on_close(arm, run):
    t, q, q_des = run
    with viz.start_server() as viewer:
        pid = viewer.pid
        web, zmq_port = url_port(viewer.url), url_port(viewer.zmq_url)
        assert viewer.url == f"http://127.0.0.1:{web}/static/"
        sockets = listening(pid)
        assert {(viz.LOOPBACK, web), (viz.LOOPBACK, zmq_port)} <= set(sockets)
        assert {address for address, _ in sockets} == {"127.0.0.1"}, sockets
        # Cross-check with ss when it is installed: nothing of ours on 0.0.0.0, [::] or *.
        if shutil.which("ss"):
            ss = subprocess.run(["ss", "-ltnH"], capture_output=True, text=True).stdout
            for port in (web, zmq_port):
                local = [
                    line.split()[3]
                    for line in ss.splitlines()
                    if line.split()[3].endswith(f":{port}")
                ]
                assert local == [f"127.0.0.1:{port}"], ss
        with urllib.request.urlopen(viewer.url, timeout=10) as page:
            assert b"MeshCat" in page.read()

        viz.animate(arm, t, q, q_des, viewer=viewer, fps=10)
        html = viewer.static_html()  # the server's copy of the scene
        assert animation_of(html)["animations"]
        viz.show(arm, [0.1, 0.2], viewer=viewer)  # replaces the animation by a still arm
        assert not animation_of(viewer.static_html())["animations"]
        assert viewer.is_live
    assert viewer.closed and not viewer.is_live
    assert wait_until(lambda: process_gone(pid), 5)
    assert wait_until(lambda: not {web, zmq_port} & {port for _, port in listening()}, 5)
    viewer.close()  # idempotent
    with pytest.raises(viz.ViewerServerError, match="closed"):
        viz.show(arm, viewer=viewer)


def test_play_a_result_in_a_live_viewer(run):
    t, q, q_des = run
    result = SimpleNamespace(t=t, q=q, q_des=q_des, config=SimpleNamespace(robot=RobotConfig()))
    with viz.start_server() as viewer:
        assert viz.play(result, viewer=viewer, time_scale=0.25, fps=10) is viewer
        clip = animation_of(viewer.static_html())["animations"][0]["clip"]
        assert clip["fps"] == pytest.approx(10 * 0.25)


def test_two_servers_get_different_ports():
    with viz.start_server() as a, viz.start_server() as b:
        assert a.url != b.url and a.zmq_url != b.zmq_url
        assert {addr for addr, _ in listening(a.pid) + listening(b.pid)} == {"127.0.0.1"}


def test_default_viewer_is_shared_and_restarted():
    first = viz.default_viewer()
    try:
        assert viz.default_viewer() is first
        first.close()
        second = viz.default_viewer()
        assert second is not first and second.is_live
    finally:
        viz.default_viewer().close()


def test_inline_html(arm):
    from IPython.display import HTML

    with viz.start_server() as viewer:
        viz.show(arm, viewer=viewer)
        live = viz.inline(viewer, height=300)
        assert isinstance(live, HTML)
        assert f'src="{viewer.url}"' in live.data and "height: 300px" in live.data
        static = viewer.render_static()
        assert "srcdoc=" in static.data and "MeshCat.Viewer" in static.data
        assert viewer._repr_html_().count("<iframe") == 1
        assert viz.display_inline(viewer) is viewer


def test_wait_gives_up_and_leaves_the_server_usable(arm):
    with viz.start_server() as viewer:
        assert viewer.browsers() == 0
        started = time.monotonic()
        with pytest.raises(viz.ViewerServerError, match="no browser opened"):
            viewer.wait(timeout=0.3)
        assert time.monotonic() - started < 5
        viz.show(arm, viewer=viewer)  # the server still answers
        assert "fcc_pin/robot" in str([c["path"] for c in commands(viewer.static_html())])
    with pytest.raises(viz.ViewerServerError, match="offline"):
        viz._offline_viewer().wait(0.1)


def test_busy_port_is_reported():
    with viz.start_server() as first:
        web = url_port(first.url)
        # An explicit port that is taken: meshcat's own error comes back in the message.
        with pytest.raises(viz.ViewerServerError, match="did not start"):
            viz.start_server(port=web, timeout=20)
    with pytest.raises(viz.VisualizationError, match="port = 0"):
        viz.start_server(port=0)


CHILD = textwrap.dedent(
    """
    import os, sys, time
    sys.path.insert(0, {repo!r})
    from fcc_pin import viz
    viewer = viz.start_server()
    fork = 0
    if sys.argv[1] == "fork":
        fork = os.fork()  # a forked child inherits the pipe to the server
        if fork == 0:
            time.sleep(60)
            os._exit(0)
    print(viewer.pid, fork, viewer.url, flush=True)
    time.sleep(60)
    """
)


def _start_child(mode: str) -> tuple[subprocess.Popen, int, int, int]:
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD.format(repo=str(REPO)), mode],
        stdout=subprocess.PIPE,
        text=True,
    )
    server_pid, fork_pid, url = child.stdout.readline().split()
    return child, int(server_pid), int(fork_pid), url_port(url)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_server_dies_with_its_parent(sig):
    child, server_pid, _, web = _start_child("plain")
    try:
        assert not process_gone(server_pid)
        assert web in {port for _, port in listening(server_pid)}
        child.send_signal(sig)
        child.wait(5)
        assert wait_until(lambda: process_gone(server_pid), 5), "server outlived its parent"
        # The fd table goes with the last thread, a moment after the leader turns zombie.
        assert wait_until(lambda: web not in {port for _, port in listening()}, 5)
    finally:
        child.kill()
        child.wait()
        if not process_gone(server_pid):
            os.kill(server_pid, signal.SIGKILL)


def test_server_dies_with_its_parent_even_when_a_fork_holds_the_pipe():
    child, server_pid, fork_pid, _ = _start_child("fork")
    try:
        child.kill()
        child.wait(5)
        assert not process_gone(fork_pid)  # the pipe to the server is still open there
        assert wait_until(lambda: process_gone(server_pid), 5), "server outlived its parent"
    finally:
        for pid in (fork_pid, server_pid):
            if not process_gone(pid):
                os.kill(pid, signal.SIGKILL)
