"""Fixtures of the viewer tests (tests/viz/)."""

import pytest

from fcc_pin.model.robot import load_robot


@pytest.fixture(scope="module")
def arm():
    """The paper's arm to draw, loaded once per test module."""
    return load_robot("paper-2dof")
