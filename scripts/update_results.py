"""Copy a reproduction's generated results into the documentation and the README.

``fcc-pin reproduce`` writes ``results.md`` (:mod:`fcc_pin.report.results_page`) beside its
report. This script copies it to ``docs/results.md`` and replaces the README's block between
``<!-- results-start -->`` and ``<!-- results-end -->`` with the headline rendered from the
same run (read back from the page, so the two cannot disagree).

Usage: ``fcc-pin reproduce --out results && python scripts/update_results.py results``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fcc_pin.report.results_page import README_END, README_START

ROOT = Path(__file__).resolve().parent.parent


def headline_of(page: str) -> list[str]:
    """The bullet lines of the page's ``## Headline`` section."""
    lines = page.splitlines()
    start = lines.index("## Headline") + 1
    out = []
    for line in lines[start:]:
        if line.startswith("## "):
            break
        if line.startswith("- "):
            out.append(line)
    return out


def with_block(readme: str, block: list[str]) -> str:
    """``readme`` with the text between the markers replaced by ``block``."""
    head, sep, rest = readme.partition(README_START)
    _, sep2, tail = rest.partition(README_END)
    if not sep or not sep2:
        raise SystemExit(f"README.md: the markers {README_START} / {README_END} are missing")
    return head + "\n".join([README_START, *block, README_END]) + tail


def main(argv: list[str] | None = None) -> int:
    """Copy ``OUT/results.md`` into docs/ and its headline into the README."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="the output directory of `fcc-pin reproduce`")
    args = parser.parse_args(argv)
    page_path = Path(args.out) / "results.md"
    if not page_path.is_file():
        print(f"update_results: {page_path}: no such file (run fcc-pin reproduce first)",
              file=sys.stderr)  # fmt: skip
        return 2
    page = page_path.read_text(encoding="utf-8")
    (ROOT / "docs" / "results.md").write_text(page, encoding="utf-8")
    readme = ROOT / "README.md"
    readme.write_text(with_block(readme.read_text(encoding="utf-8"), headline_of(page)),
                      encoding="utf-8")  # fmt: skip
    print("updated docs/results.md and the README's headline")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
