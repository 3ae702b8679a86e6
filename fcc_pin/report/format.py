"""Formatting helpers of the Markdown report: table cells, pipe tables, images.

Numbers and verdicts are written by :mod:`fcc_pin.text` (re-exported here), the same
words the analysis stage uses.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from fcc_pin.text import is_finite, label_list, mean, num, pct, yes_no

__all__ = [
    "cell",
    "image",
    "is_finite",
    "joint_cols",
    "label_list",
    "mean",
    "num",
    "pct",
    "table",
    "yes_no",
]


def cell(text: Any) -> str:
    """Escape a table cell (pipes, newlines)."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A Markdown pipe table (header, ``|---|`` separator, one line per row).

    Args:
        header: Column titles.
        rows: Cells per row; each is shown with :func:`str` and escaped by :func:`cell`.

    Returns:
        The table's lines joined by newlines (no trailing newline).
    """
    lines = [
        "| " + " | ".join(cell(h) for h in header) + " |",
        "|" + "|".join("---" for _ in header) + "|",
    ]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def joint_cols(prefix: str, n: int) -> list[str]:
    """Column titles ``"<prefix> j1"`` … ``"<prefix> j<n>"``."""
    return [f"{prefix} j{j + 1}" for j in range(n)]


def image(path: Path, directory: Path, alt: str) -> str:
    """A Markdown image of ``path`` linked relative to ``directory`` (``/`` separators).

    Args:
        path: The image file.
        directory: Where the Markdown file is written.
        alt: Alternative text, shown as the caption in the HTML.
    """
    rel = os.path.relpath(path, directory).replace(os.sep, "/")
    return f"![{alt}]({rel})"
