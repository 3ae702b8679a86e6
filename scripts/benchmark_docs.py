"""Put a benchmark run's leaderboard and figures into docs/benchmark.md.

Usage: ``python scripts/benchmark_docs.py OUT [--data RUN]`` with OUT a directory
written by ``fcc-pin benchmark`` or ``scripts/benchmark_dask.py``. Copies its three
figures to ``docs/_static/benchmark/`` and replaces the text between the markers
``<!-- leaderboard-start -->`` and ``<!-- leaderboard-end -->`` of ``docs/benchmark.md``
with its ``leaderboard.md`` (title dropped, headings moved one level down, figures
pointing at the copies). It also copies the run's data files (:data:`DATA`, those that
exist) from RUN (default OUT) — RUN being the run itself when OUT was written again from
its cache, whose ``tuning.json`` only says "cached". Nothing is recomputed: the page
shows the files as written.
"""

from __future__ import annotations

import argparse
import re
import shutil
from pathlib import Path

from fcc_pin.benchmark.leaderboard import FIGURES

DOCS = Path(__file__).resolve().parent.parent / "docs"
START, END = "<!-- leaderboard-start -->", "<!-- leaderboard-end -->"
DATA = ("leaderboard.csv", "cells.csv", "tuning.json", "run.json")
"""The run's data files copied beside the figures (``results.jsonl`` is too large)."""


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
    p.add_argument("--data", help="the run's own directory (default: OUT)")
    args = p.parse_args()
    out = Path(args.out)
    run = Path(args.data) if args.data else out
    static = DOCS / "_static" / "benchmark"
    static.mkdir(parents=True, exist_ok=True)
    for name in FIGURES:
        shutil.copyfile(out / name, static / name)
    for name in DATA:
        if (run / name).is_file():
            shutil.copyfile(run / name, static / name)
    page = DOCS / "benchmark.md"
    text = page.read_text(encoding="utf-8")
    pattern = re.compile(re.escape(START) + ".*?" + re.escape(END), re.S)
    if not pattern.search(text):
        raise SystemExit(f"{page}: markers {START} … {END} not found")
    page.write_text(pattern.sub(lambda _: f"{START}\n\n{section(out)}\n{END}", text),
                    encoding="utf-8")  # fmt: skip
    print(f"wrote {page}, {len(FIGURES)} figures and the data files to {static}")


if __name__ == "__main__":
    main()
