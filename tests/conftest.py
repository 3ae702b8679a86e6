"""Fixtures shared by the whole suite (per-package ones live in tests/<package>/conftest.py)."""

import sys
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

import pytest

from fcc_pin import load_robot
from fcc_pin.controllers import reload_plugins


@pytest.fixture(scope="session")
def paper_robot():
    return load_robot()


@pytest.fixture(scope="module")
def robot():
    """The paper's arm, loaded once per test module (a module may change its model's data)."""
    return load_robot("paper-2dof")


@contextmanager
def _plugin_distribution(
    root: Path, name: str, modules: Mapping[str, str], entry_points: str
) -> Iterator[Path]:
    """A throw-away distribution ``name`` in ``root`` on ``sys.path``, removed on exit.

    Writes each module's source, a ``.dist-info`` with ``METADATA`` and ``entry_points.txt``
    and puts ``root`` first on ``sys.path``; the caller runs ``reload_plugins()`` (inside
    ``pytest.warns`` when a plugin should be refused). On exit the path and the modules
    go and the registry is reloaded without them.
    """
    for module, source in modules.items():
        (root / f"{module}.py").write_text(source)
    info = root / f"{name.replace('-', '_')}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(entry_points)
    sys.path.insert(0, str(root))
    try:
        yield root
    finally:
        sys.path.remove(str(root))
        for module in modules:
            sys.modules.pop(module, None)
        reload_plugins()


@pytest.fixture(scope="session")
def plugin_distribution():
    """``with plugin_distribution(root, name, {module: source}, entry_points):`` (above)."""
    return _plugin_distribution
