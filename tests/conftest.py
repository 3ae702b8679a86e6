"""Fixtures shared by the whole suite (per-package ones live in tests/<package>/conftest.py)."""

import pytest

from fcc_pin import load_robot


@pytest.fixture(scope="session")
def paper_robot():
    return load_robot()


@pytest.fixture(scope="module")
def robot():
    """The paper's arm, loaded once per test module (a module may change its model's data)."""
    return load_robot("paper-2dof")
