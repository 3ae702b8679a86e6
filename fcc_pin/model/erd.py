"""Where example-robot-data's files are installed (its meshes and URDFs)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["erd_package_dir"]


def erd_package_dir() -> Path | None:
    """The ``share`` directory that holds example-robot-data's meshes, if installed."""
    try:
        import example_robot_data  # noqa: F401  (imported for its location)
    except ImportError:  # pragma: no cover - it is a dependency
        return None
    for parent in Path(example_robot_data.__file__).resolve().parents:
        if parent.name == "cmeel.prefix":
            return parent / "share"
    return None
