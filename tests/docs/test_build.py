"""The documentation builds with no warning, its internal links resolve, and it renders.

The build is the CI command (``python -m sphinx -W --keep-going -b html docs OUT``) run
into a temporary directory; every ``href`` of every built page that points inside the
site must name an existing file and, with a ``#fragment``, an existing ``id``. Then the
index and one API page are opened in the system Chromium (playwright, never
``playwright install``) and must not be blank.
"""

from __future__ import annotations

import io
import os
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.slow]


class _Links(HTMLParser):
    """Collect the ``href`` targets and the ``id`` attributes of one HTML page."""

    def __init__(self) -> None:
        super().__init__()
        self.hrefs: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        if values.get("id"):
            self.ids.add(values["id"])
        if tag == "a" and values.get("href"):
            self.hrefs.append(values["href"])


def _parse(page: Path) -> _Links:
    parser = _Links()
    parser.feed(page.read_text(encoding="utf-8"))
    return parser


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("docs-html")
    done = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
         str(ROOT / "docs"), str(out)],
        capture_output=True, text=True, cwd=ROOT, timeout=900,
    )  # fmt: skip
    assert done.returncode == 0, f"sphinx failed:\n{done.stderr[-4000:]}"
    assert done.stderr.strip() == "", f"sphinx warned:\n{done.stderr[-4000:]}"
    return out


def test_every_internal_link_resolves(site):
    pages = sorted(site.rglob("*.html"))
    assert len(pages) > 20  # guides, notebooks and the API pages
    parsed = {page: _parse(page) for page in pages}
    broken = []
    for page, links in parsed.items():
        for href in links.hrefs:
            parts = urlsplit(href)
            if parts.scheme or parts.netloc or href.startswith("mailto:"):
                continue
            target = (page.parent / unquote(parts.path)).resolve() if parts.path else page
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file():
                broken.append(f"{page.relative_to(site)} → {href}")
            elif parts.fragment and target.suffix == ".html":
                ids = parsed[target].ids if target in parsed else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{page.relative_to(site)} → {href} (no such anchor)")
    assert not broken, "\n".join(broken[:40])


def test_api_reference_documents_the_public_api(site):
    import fcc_pin

    text = (site / "api" / "fcc_pin.html").read_text(encoding="utf-8")
    missing = [name for name in fcc_pin.__all__ if not name.startswith("_")
               and not re.search(rf'id="fcc_pin\.(?:[a-z_.]+\.)?{re.escape(name)}"', text)
               and f'{name}</span></code></a>' not in text]  # fmt: skip
    assert not missing, f"not on the API page: {missing}"


def _browser() -> str | None:
    for candidate in (os.environ.get("FCC_PIN_CHROMIUM"), "/usr/bin/chromium"):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


@pytest.mark.browser
@pytest.mark.parametrize("page", ["index.html", "api/fcc_pin.html"])
def test_page_renders_in_chromium(site, page):
    executable = _browser()
    if executable is None:
        if os.environ.get("CI"):
            pytest.fail("CI: no Chromium executable (install the Debian package 'chromium')")
        pytest.skip("no Chromium executable (install the Debian package 'chromium')")
    from PIL import Image
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=executable, args=["--no-sandbox"])
        try:
            tab = browser.new_page(viewport={"width": 1000, "height": 800})
            tab.goto((site / page).as_uri())
            title = tab.title()
            headings = tab.locator("h1").all_inner_texts()
            png = tab.screenshot()
        finally:
            browser.close()
    assert "fcc-pin" in title
    assert headings and headings[0].strip()
    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)
    assert pixels.std() > 10.0  # text on a page, not a blank canvas
