"""How numbers, verdicts and controller names are written: shared by analysis and report.

The analysis stage (:mod:`fcc_pin.experiments.analysis`) writes its claims' evidence with
these words and the report renders tables with the same ones, so a number reads the same
wherever it appears. Nothing here knows a result type, draws or imports matplotlib.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = [
    "CONTROLLER_LABELS",
    "controller_label",
    "controller_order",
    "is_finite",
    "label_list",
    "mean",
    "num",
    "pct",
    "stable",
    "yes_no",
]

CONTROLLER_LABELS: dict[str, str] = {
    "tdc": "TDC",
    "ntsm": "NTSM",
    "fcc": "FCC",
    "ivf": "IVF",
    "fls": "FLS",
    "ctc": "CTC",
}
"""Display labels of the known controllers; any other name is shown upper-cased."""

_PREFERRED_ORDER = ("tdc", "ntsm", "fcc", "ivf", "fls", "ctc")


def controller_order(names: Iterable[str]) -> list[str]:
    """Controllers in display order: TDC, NTSM, FCC (the paper's), then the others.

    Args:
        names: Controller names, e.g. the keys of ``reproduction.results[scenario]``;
            duplicates are dropped.

    Returns:
        The known controllers in their preferred order, then the others as given.
    """
    names = list(dict.fromkeys(names))
    known = [n for n in _PREFERRED_ORDER if n in names]
    return known + [n for n in names if n not in known]


def controller_label(name: str) -> str:
    """Display label of a controller (``"fcc"`` → ``"FCC"``)."""
    return CONTROLLER_LABELS.get(name, name.upper())


def label_list(names: Iterable[str]) -> str:
    """Controller labels joined by commas (``"TDC, NTSM, FCC"``)."""
    return ", ".join(controller_label(n) for n in names)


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


def yes_no(flag: bool | None) -> str:
    """A verdict, emphasised (``**yes**``/``**no**``), ``not testable`` for ``None``.

    The emphasis is the report's inline mark for a verdict; evidence texts that quote a
    verdict use the same word so the tables read alike.
    """
    return "not testable" if flag is None else ("**yes**" if flag else "**no**")


def mean(values: Sequence[float]) -> float:
    """Mean of ``values``, NaN when empty."""
    arr = np.asarray(values, dtype=float)
    return float(np.mean(arr)) if arr.size else math.nan


def stable(status: str) -> bool:
    """Whether a run's status word (``"stable"``, ``"diverged …"``, …) counts as stable."""
    return status.startswith("stable")
