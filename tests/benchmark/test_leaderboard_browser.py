"""leaderboard.html in a real headless Chromium: the table sorts, the figures load."""

from __future__ import annotations

import os
import shutil

import pytest

from fcc_pin.benchmark.leaderboard import FIGURES, write_leaderboard

pytestmark = pytest.mark.browser

LAUNCH_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--no-first-run"]  # fmt: skip
MISSING = ("no Chromium executable found (install the Debian package 'chromium' "
           "or set FCC_PIN_CHROMIUM)")  # fmt: skip


def find_browser() -> str | None:
    """The Chromium executable, as tests/viz/test_viz_browser.py finds it."""
    for candidate in (os.environ.get("FCC_PIN_CHROMIUM"), "/usr/bin/chromium",
                      shutil.which("chromium"), shutil.which("chromium-browser")):  # fmt: skip
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


BROWSER = find_browser()


def test_table_sorts_and_figures_load(synthetic, tmp_path):
    if BROWSER is None:
        if os.environ.get("CI"):
            pytest.fail(f"CI is set but {MISSING}")
        pytest.skip(MISSING)
    from playwright.sync_api import sync_playwright

    write_leaderboard(synthetic, tmp_path)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=BROWSER, headless=True, args=LAUNCH_ARGS)
        try:
            page = browser.new_page()
            page.goto((tmp_path / "leaderboard.html").as_uri())
            first = "#leaderboard tbody tr td:first-child"
            assert page.locator(first).all_text_contents() == ["ctc-oracle", "fcc", "tdc"]
            page.click("#leaderboard th:nth-child(7)")  # chattering / effort, ascending
            page.click("#leaderboard th:nth-child(7)")  # descending
            assert page.locator(first).all_text_contents()[0] == "fcc"
            loaded = page.evaluate(
                "() => Array.from(document.images).map(i => i.complete && i.naturalWidth > 0)"
            )
            assert loaded == [True] * len(FIGURES)
        finally:
            browser.close()
