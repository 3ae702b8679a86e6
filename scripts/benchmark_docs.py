"""Put a benchmark run's leaderboard and figures into docs/benchmark.md.

Usage: ``python scripts/benchmark_docs.py OUT`` with OUT a directory written by
``fcc-pin benchmark`` or ``scripts/benchmark_dask.py``. Copies its three figures to
``docs/_static/benchmark/`` and replaces the text between the markers
``<!-- leaderboard-start -->`` and ``<!-- leaderboard-end -->`` of ``docs/benchmark.md``
with its ``leaderboard.md`` (title dropped, headings moved one level down, figures
pointing at the copies). Nothing is recomputed: the page shows the files as written.
"""

from __future__ import annotations

import argparse
import re
import shutil
from pathlib import Path

from fcc_pin.benchmark.leaderboard import FIGURES

DOCS = Path(__file__).resolve().parent.parent / "docs"
START, END = "<!-- leaderboard-start -->", "<!-- leaderboard-end -->"


def section(out: Path) -> str:
    """The leaderboard of ``out`` as a section of the docs page."""
    text = (out / "leaderboard.md").read_text(encoding="utf-8")
    lines = text.splitlines()[1:]  # drop the "# Friction-compensation benchmark" title
    body = "\n".join("#" + line if line.startswith("## ") else line for line in lines)
    for name in FIGURES:
        body = body.replace(f"]({name})", f"](_static/benchmark/{name})")
    return body.strip() + "\n"


def main() -> None:
    """Copy the figures and splice the leaderboard into the page."""
    p = argparse.ArgumentParser()
    p.add_argument("out")
    out = Path(p.parse_args().out)
    static = DOCS / "_static" / "benchmark"
    static.mkdir(parents=True, exist_ok=True)
    for name in FIGURES:
        shutil.copyfile(out / name, static / name)
    page = DOCS / "benchmark.md"
    text = page.read_text(encoding="utf-8")
    pattern = re.compile(re.escape(START) + ".*?" + re.escape(END), re.S)
    if not pattern.search(text):
        raise SystemExit(f"{page}: markers {START} … {END} not found")
    page.write_text(pattern.sub(lambda _: f"{START}\n\n{section(out)}\n{END}", text),
                    encoding="utf-8")  # fmt: skip
    print(f"wrote {page} and {len(FIGURES)} figures to {static}")


if __name__ == "__main__":
    main()
