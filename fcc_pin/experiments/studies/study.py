"""Result types of the studies: one :class:`Study` and all of them, :class:`Studies`."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig

__all__ = ["Studies", "Study", "clean_json"]


@dataclass
class Study:
    """One study: its question, table, findings and checks.

    Attributes:
        key: Short name (one of :data:`~fcc_pin.experiments.studies.STUDY_KEYS`).
        title: Heading for the report.
        question: What the paper leaves open and why it matters.
        columns: Column names of ``rows``, in display order.
        rows: The table, one dict per row (numbers are floats, ``None`` when missing).
        findings: Sentences computed from the rows (no other source).
        checks: Named yes/no results behind the findings (``None``: not testable).
        data: Extra structured results (e.g. per-span onsets) for plotting and JSON.
    """

    key: str
    title: str
    question: str
    columns: list[str]
    rows: list[dict[str, Any]]
    findings: list[str] = field(default_factory=list)
    checks: dict[str, bool | None] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def figure_name(self) -> str:
        """File name of the study's figure."""
        return f"study_{self.key}.png"

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable form (NaN becomes ``None``)."""
        return clean_json(
            {
                "key": self.key,
                "title": self.title,
                "question": self.question,
                "columns": self.columns,
                "rows": self.rows,
                "findings": self.findings,
                "checks": self.checks,
                "data": self.data,
            }
        )


@dataclass
class Studies:
    """All studies of one :func:`~fcc_pin.experiments.studies.run_studies` call.

    Attributes:
        studies: Key → study, in report order.
        base: The base configuration every run varies.
        quick: Whether the short test variant was run.
        n_runs: Distinct simulations run.
        wall_time: Wall-clock seconds of all runs together.
        cpu_time: Sum of the simulations' loop times (s).
    """

    studies: dict[str, Study]
    base: RunConfig
    quick: bool
    n_runs: int
    wall_time: float
    cpu_time: float

    def __iter__(self) -> Iterator[Study]:
        """The studies in report order."""
        return iter(self.studies.values())

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable summary of every study."""
        return {
            "quick": self.quick,
            "n_runs": self.n_runs,
            "wall_time_s": self.wall_time,
            "cpu_time_s": self.cpu_time,
            "studies": {k: s.to_json() for k, s in self.studies.items()},
        }


def clean_json(value: Any) -> Any:
    """``value`` with NaN/inf as ``None``, NumPy scalars as Python ones, tuples as lists."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): clean_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean_json(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return clean_json(value.item())
    if isinstance(value, np.bool_):
        return bool(value)
    return value
