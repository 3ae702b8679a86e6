"""``fcc_pin.atomic``: whole files or nothing, with the umask's mode."""

import os

import pytest

from fcc_pin.atomic import atomic_write


def test_writes_the_bytes_creating_the_parents_with_the_umask_mode(tmp_path):
    path = tmp_path / "a" / "b" / "x.bin"
    old = os.umask(0o027)
    try:
        atomic_write(path, b"\x00abc")
    finally:
        os.umask(old)
    assert path.read_bytes() == b"\x00abc"
    assert path.stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in path.parent.iterdir()) == ["x.bin"]  # no temporary left


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "x.txt"
    path.write_bytes(b"old")
    with pytest.raises(TypeError):
        atomic_write(path, "not bytes")  # type: ignore[arg-type]
    assert path.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.txt"]
