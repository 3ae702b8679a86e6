"""Atomic output directories: write into a staging sibling, then replace the target.

:func:`staged_output` is what every command that writes a directory uses, so an
interrupted or failed run never leaves a half-written ``--out`` behind.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from fcc_pin.errors import OutputExistsError

__all__ = ["check_output", "commit_output", "prepare_output", "staged_output"]


def check_output(directory: str | os.PathLike[str], force: bool) -> None:
    """Refuse a non-empty ``directory`` without ``force`` (call it before any run starts).

    Raises:
        OutputExistsError: When ``directory`` exists, is not an empty directory and
            ``force`` is off.
    """
    target = Path(directory)
    if force or not target.exists():
        return
    if not target.is_dir() or any(target.iterdir()):
        raise OutputExistsError(
            f"--out {str(target)!r}: already exists and is not empty; "
            "choose another directory or pass --force to replace it"
        )


def prepare_output(directory: str | os.PathLike[str], force: bool) -> tuple[Path, Path]:
    """Check ``directory`` may be written and create a staging sibling for atomic output.

    Returns:
        (target, staging): write into ``staging``, then :func:`commit_output`.

    Raises:
        OutputExistsError: When ``directory`` exists and is not empty and ``force`` is off.
    """
    check_output(directory, force)
    target = Path(directory)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=target.parent))
    return target, staging


@contextlib.contextmanager
def staged_output(directory: str | os.PathLike[str], force: bool) -> Iterator[Path]:
    """Yield a staging directory that replaces ``directory`` only if the block succeeds.

    On any exception (Ctrl-C included) the staging directory is removed and
    ``directory`` is left as it was.

    Raises:
        OutputExistsError: As :func:`prepare_output`.
    """
    target, staging = prepare_output(directory, force)
    try:
        yield staging
        commit_output(target, staging)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def commit_output(target: Path, staging: Path) -> None:
    """Replace ``target`` by the finished ``staging`` directory."""
    if target.exists():
        if target.is_dir():
            shutil.rmtree(target)
        else:
            target.unlink()
    os.replace(staging, target)
