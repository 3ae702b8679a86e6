"""``fcc_pin.experiments.output``: refusing a used ``--out``, staging, replacing."""

import pytest

from fcc_pin.errors import OutputExistsError
from fcc_pin.experiments.output import check_output, staged_output


def test_check_output_accepts_a_new_or_empty_directory_and_refuses_a_used_one(tmp_path):
    check_output(tmp_path / "new", force=False)
    (tmp_path / "empty").mkdir()
    check_output(tmp_path / "empty", force=False)
    used = tmp_path / "used"
    used.mkdir()
    (used / "f").write_text("x")
    with pytest.raises(OutputExistsError, match="--out '.*used': already exists and is not"):
        check_output(used, force=False)
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputExistsError):
        check_output(tmp_path / "file", force=False)
    check_output(used, force=True)
    assert (used / "f").read_text() == "x"  # checking never touches it


def test_staged_output_refuses_like_check_output_and_replaces_only_on_success(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old").write_text("1")
    with pytest.raises(OutputExistsError):
        with staged_output(out, force=False):
            pass
    with pytest.raises(RuntimeError):
        with staged_output(out, force=True) as staging:
            (staging / "new").write_text("2")
            raise RuntimeError("half way")
    assert sorted(p.name for p in out.iterdir()) == ["old"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging left
    with staged_output(out, force=True) as staging:
        (staging / "new").write_text("2")
    assert sorted(p.name for p in out.iterdir()) == ["new"]
