"""The committed results page and the README's headline are what the current code produces.

``fcc-pin reproduce`` (the default configuration) writes ``results.md``; ``docs/results.md``
and the README block between the results markers must equal it and the headline it
carries. Regenerate both with ``fcc-pin reproduce --out results && python
scripts/update_results.py results``.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from update_results import headline_of, with_block  # scripts/, on pytest's pythonpath

import fcc_pin
from fcc_pin.report.results_page import README_END, README_START

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow
FIX = "run `fcc-pin reproduce --out results && python scripts/update_results.py results`"


@pytest.fixture(scope="module")
def page(tmp_path_factory) -> str:
    out = tmp_path_factory.mktemp("reproduce") / "results"
    fcc_pin.reproduce(out=out)
    return (out / "results.md").read_text(encoding="utf-8")


def test_docs_results_page_is_current(page):
    committed = (ROOT / "docs" / "results.md").read_text(encoding="utf-8")
    assert committed == page, f"docs/results.md is stale: {FIX}"


def test_readme_headline_is_current(page):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert readme.count(README_START) == 1 and readme.count(README_END) == 1
    assert with_block(readme, headline_of(page)) == readme, f"README.md's headline is stale: {FIX}"


def test_the_page_has_no_wall_time(page):
    assert " s in total" not in page and "wall" not in page.lower()
    assert len(headline_of(page)) == 5  # the issue's five lines, the three verdicts' among them
    assert "## Three verdicts per comparison" in page
