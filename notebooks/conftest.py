"""Every notebook nbmake collects here gets the ``notebook`` marker (see pyproject.toml).

Each also gets ``slow``: every notebook runs for more than 10 s.
"""

import pytest


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.path.suffix == ".ipynb":
            item.add_marker(pytest.mark.notebook)
            item.add_marker(pytest.mark.slow)
