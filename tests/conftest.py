import pytest

from fcc_pin import load_robot


@pytest.fixture(scope="session")
def paper_robot():
    return load_robot()
