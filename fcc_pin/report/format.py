"""Formatting helpers of the Markdown report: numbers, table cells, pipe tables, images."""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.report.labels import controller_label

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


def is_finite(x: Any) -> bool:
    """Whether ``x`` is a real number (Python or NumPy) and finite."""
    return isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(float(x))


def num(x: Any, digits: int = 4) -> str:
    """A number for a table: ``n/a``, plain for moderate magnitudes, else scientific.

    Args:
        x: A number, bool, ``None`` or anything else (shown with :func:`str`).
        digits: Significant digits for magnitudes in [0.01, 1e5).

    Returns:
        ``"n/a"`` for ``None`` and non-finite floats, ``"yes"``/``"no"`` for bools,
        integers (also integral floats below 1e7) in full, ``"0.1235"``-style for
        moderate floats and ``"1.235e-05"``-style otherwise.
    """
    if x is None or (isinstance(x, (float, np.floating)) and not math.isfinite(float(x))):
        return "n/a"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if not isinstance(x, (float, np.floating)):
        return str(x)
    x = float(x)
    if x == 0:
        return "0"
    if x.is_integer() and abs(x) < 1e7:
        return str(int(x))
    if 1e-2 <= abs(x) < 1e5:
        return f"{x:.{digits}g}"
    return f"{x:.3e}"


def pct(x: Any) -> str:
    """A percentage with three decimals (``"93.062"``), ``"n/a"`` when not finite."""
    return f"{float(x):.3f}" if is_finite(x) else "n/a"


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


def yes_no(flag: bool | None) -> str:
    """A verdict in bold (``**yes**``/``**no**``), ``not testable`` for ``None``."""
    return "not testable" if flag is None else ("**yes**" if flag else "**no**")


def label_list(names: Iterable[str]) -> str:
    """Controller labels joined by commas (``"TDC, NTSM, FCC"``)."""
    return ", ".join(controller_label(n) for n in names)


def mean(values: Sequence[float]) -> float:
    """Mean of ``values``, NaN when empty."""
    arr = np.asarray(values, dtype=float)
    return float(np.mean(arr)) if arr.size else math.nan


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
