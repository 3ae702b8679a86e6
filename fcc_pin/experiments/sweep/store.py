"""A sweep's output directory: its identity, its results as they come, its table.

``DIR/sweep.json`` names the sweep (spec, base config, package version, points);
``DIR/results.jsonl`` gets one line per finished point (``{"index": i, "outcome":
…}``), appended, flushed and fsync'ed after every batch; ``DIR/sweep.csv`` is
regenerated from them (see :mod:`~fcc_pin.experiments.sweep.table`). Running the same
sweep again on the same directory skips the points already in ``results.jsonl``; a
directory holding another sweep is refused unless ``force``. The CSV and
``sweep.json`` are written atomically (a temporary file renamed over the old one).
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from fcc_pin.atomic import atomic_write
from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.sweep.spec import Point, SweepSpec
from fcc_pin.experiments.sweep.table import table_rows
from fcc_pin.runs.outcome import RunOutcome
from fcc_pin.version import __version__

__all__ = [
    "FORMAT",
    "SweepStore",
    "describe_difference",
    "first_difference",
    "sweep_header",
]

FORMAT = 1
"""Version of the directory layout."""

SWEEP_JSON, RESULTS, CSV = "sweep.json", "results.jsonl", "sweep.csv"
OURS = (SWEEP_JSON, RESULTS, CSV, "figures")


def sweep_header(spec: SweepSpec, base: RunConfig, points: Sequence[Point]) -> dict[str, Any]:
    """The content of ``sweep.json``: what identifies a sweep."""
    return {
        "format": FORMAT,
        "version": __version__,
        "spec": spec.to_json(),
        "base": config_to_dict(base),
        "points": [{"index": p.index, "values": p.values} for p in points],
    }


def first_difference(there: Any, here: Any, path: str = "") -> tuple[str, Any, Any] | None:
    """The first dotted path where two JSON values differ, with both values; or ``None``."""
    if isinstance(there, Mapping) and isinstance(here, Mapping):
        for key in list(there) + [k for k in here if k not in there]:
            if key not in there or key not in here:
                return (f"{path}{key}", there.get(key, "(absent)"), here.get(key, "(absent)"))
            found = first_difference(there[key], here[key], f"{path}{key}.")
            if found:
                return found
        return None
    if isinstance(there, list) and isinstance(here, list):
        if len(there) != len(here):
            return (path.rstrip(".") + " (length)", len(there), len(here))
        for i, (a, b) in enumerate(zip(there, here, strict=True)):
            found = first_difference(a, b, f"{path.rstrip('.')}[{i}].")
            if found:
                return found
        return None
    return None if there == here else (path.rstrip("."), there, here)


def _options(spec: Mapping[str, Any]) -> dict[str, Any]:
    """The command-line options a stored spec came from."""
    return {
        "--grid": [a.get("text") for a in spec.get("grid", [])],
        "--random": [r.get("text") for r in spec.get("random", [])],
        "--lhs": [r.get("text") for r in spec.get("lhs", [])],
        "--samples": spec.get("samples"),
        "--sample-seed": spec.get("sample_seed"),
        "--seeds": spec.get("seeds"),
    }


def describe_difference(there: Mapping[str, Any], here: Mapping[str, Any]) -> str | None:
    """How the sweep in a directory (``there``) differs from this one, or ``None``.

    Differences are named in the user's terms: the sweep options first, then the base
    config's dotted key, then the package version, then anything else.
    """
    if not isinstance(there, Mapping):
        return f"{SWEEP_JSON} holds {_show(there)}"
    a, b = _options(there.get("spec", {})), _options(here["spec"])
    for option in a:
        if a[option] != b[option]:
            return f"{option} {_show(a[option])} there, {_show(b[option])} here"
    found = first_difference(there.get("base"), here["base"])
    if found is not None:
        key, old, new = found
        return f"base config {key} = {_show(old)} there, {_show(new)} here"
    if there.get("version") != here["version"]:
        return f"fcc-pin {there.get('version')} there, {here['version']} here"
    found = first_difference(there, here)
    if found is not None:
        key, old, new = found
        return f"{key} = {_show(old)} there, {_show(new)} here"
    return None


def _show(value: Any) -> str:
    text = json.dumps(value, ensure_ascii=False)
    return text if len(text) <= 80 else text[:77] + "…"


class SweepStore:
    """The output directory of one sweep (see the module docstring).

    Attributes:
        out: The directory.
        header: The sweep's ``sweep.json`` content.
    """

    def __init__(self, out: Path, header: dict[str, Any]) -> None:
        self.out = out
        self.header = header

    @property
    def results_path(self) -> Path:
        """``DIR/results.jsonl``."""
        return self.out / RESULTS

    @classmethod
    def open(cls, out: str | Path, header: dict[str, Any], force: bool = False) -> SweepStore:
        """Open ``out`` for ``header``'s sweep: resume it, start it, or refuse.

        Args:
            out: The directory (created when missing).
            header: :func:`sweep_header` of the sweep to run.
            force: Start over: remove this module's files (``sweep.json``,
                ``results.jsonl``, ``sweep.csv``, ``figures/``) of whatever is there.

        Raises:
            ConfigError: When ``out`` holds a different sweep (naming the first
                difference), or is a non-empty directory of something else, and not
                ``force``.
        """
        out = Path(out)
        header = json.loads(json.dumps(header))  # compare as it reads back
        if out.exists() and not out.is_dir():
            raise ConfigError(f"--out {str(out)!r}: exists and is not a directory")
        store = cls(out, header)
        existing = out / SWEEP_JSON
        if force:
            store._clear()
        elif existing.exists():
            try:
                there = json.loads(existing.read_text(encoding="utf-8"))
            except (OSError, json.JSONDecodeError) as exc:
                raise ConfigError(
                    f"--out {str(out)!r}: {SWEEP_JSON} cannot be read ({exc}); "
                    "pass --force to start over"
                ) from None
            difference = describe_difference(there, header)
            if difference is not None:
                raise ConfigError(
                    f"--out {str(out)!r}: holds a different sweep ({difference}); pass "
                    "--force to start over or choose another directory"
                )
        elif out.exists() and any(out.iterdir()):
            raise ConfigError(
                f"--out {str(out)!r}: already exists, is not empty and holds no sweep; "
                "choose another directory or pass --force to write the sweep into it"
            )
        out.mkdir(parents=True, exist_ok=True)
        if not existing.exists():
            atomic_write(existing, (json.dumps(header, indent=1) + "\n").encode())
        return store

    def _clear(self) -> None:
        for name in (SWEEP_JSON, RESULTS, CSV):
            (self.out / name).unlink(missing_ok=True)
        figures = self.out / "figures"
        if figures.is_dir():
            for item in figures.iterdir():
                if item.is_file() and item.name.startswith("sweep_"):
                    item.unlink()

    def load(self) -> dict[int, RunOutcome]:
        """The outcomes already in ``results.jsonl``, by point index.

        A line cut short by an interruption (or otherwise unreadable) is dropped, and
        the file is rewritten without it so that appending resumes cleanly.
        """
        if not self.results_path.exists():
            return {}
        n_points = len(self.header["points"])
        raw = self.results_path.read_bytes()
        done: dict[int, RunOutcome] = {}
        kept: list[bytes] = []
        for line in raw.splitlines(keepends=True):
            try:
                if not line.endswith(b"\n"):
                    raise ValueError("unterminated line")
                entry = json.loads(line)
                index = int(entry["index"])
                if not 0 <= index < n_points:
                    raise ValueError(f"index {index} out of range")
                done[index] = RunOutcome.from_json(entry["outcome"])
            except (ValueError, KeyError, TypeError):
                continue
            kept.append(line)
        if sum(len(k) for k in kept) != len(raw):
            atomic_write(self.results_path, b"".join(kept))
        return done

    def append(self, pairs: Iterable[tuple[int, RunOutcome]]) -> None:
        """Append finished points to ``results.jsonl``; flushed and fsync'ed."""
        lines = "".join(
            json.dumps({"index": i, "outcome": o.to_json()}, allow_nan=False) + "\n"
            for i, o in pairs
        )
        with open(self.results_path, "a", encoding="utf-8") as fh:
            fh.write(lines)
            fh.flush()
            os.fsync(fh.fileno())

    def write_csv(
        self, spec: SweepSpec, points: Sequence[Point], outcomes: Mapping[int, RunOutcome]
    ) -> Path:
        """Regenerate ``sweep.csv`` atomically; returns its path."""
        header, rows = table_rows(spec, points, outcomes)
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)
        path = self.out / CSV
        atomic_write(path, buffer.getvalue().encode("utf-8"))
        return path
