"""The tuned parameters on disk: ``fcc_pin/data/tuned.json``, shipped with the package.

``fcc-pin tune`` writes it; :func:`load_tuning` reads it back and refuses a file whose
protocol version or configuration hash no longer matches the code (it would hold
parameters tuned under other rules), naming the file and the command that refreshes it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from fcc_pin.config import RunConfig
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.reproduce import default_base_config
from fcc_pin.experiments.tuning.bounds import CaseReference
from fcc_pin.experiments.tuning.protocol import (
    PROTOCOL_VERSION,
    TunedController,
    TuningProtocol,
    TuningResult,
    config_hash,
)

__all__ = ["DEFAULT_PATH", "load_tuning", "save_tuning", "tuning_from_json", "tuning_to_json"]

DEFAULT_PATH = Path(__file__).resolve().parents[2] / "data" / "tuned.json"
"""The cache shipped in the package data."""


def tuning_to_json(result: TuningResult) -> dict[str, Any]:
    """The JSON document of a tuning result."""
    return {
        "protocol_version": PROTOCOL_VERSION,
        "config_hash": result.config_hash,
        "budget": result.protocol.budget,
        "runs": result.protocol.n_runs(),
        "wall_time_s": round(result.wall_time, 1),
        "protocol": result.protocol.to_json(),
        "references": [r.to_json() for r in result.references],
        "tuned": {s: {c: t.to_json() for c, t in by.items()} for s, by in result.tuned.items()},
    }


def tuning_from_json(
    data: Any, where: str = "tuned.json", base: RunConfig | None = None
) -> TuningResult:
    """A tuning result from its JSON document, checked against the current code.

    Raises:
        ConfigError: For a document of another protocol version or configuration hash,
            or one that is not a tuning result.
    """
    rerun = "rerun `fcc-pin tune`"
    if not isinstance(data, dict) or "protocol" not in data or "tuned" not in data:
        raise ConfigError(f"{where}: not a tuning result (no protocol/tuned keys); {rerun}")
    if data.get("protocol_version") != PROTOCOL_VERSION:
        raise ConfigError(
            f"{where}: protocol_version = {data.get('protocol_version')!r}, expected "
            f"{PROTOCOL_VERSION}; {rerun}"
        )
    protocol = TuningProtocol.from_json(data["protocol"])
    expected = config_hash(protocol, default_base_config() if base is None else base)
    if data.get("config_hash") != expected:
        raise ConfigError(
            f"{where}: config_hash = {data.get('config_hash')!r}, expected {expected!r} "
            f"(the protocol, base config or search ranges changed); {rerun}"
        )
    refs = [CaseReference.from_json(r) for r in data.get("references", [])]
    result = TuningResult(protocol, expected, wall_time=float(data.get("wall_time_s", 0.0)),
                          references=refs)  # fmt: skip
    result.tuned = {s: {c: TunedController.from_json(t) for c, t in by.items()}
                    for s, by in data["tuned"].items()}  # fmt: skip
    return result


def save_tuning(result: TuningResult, path: str | Path = DEFAULT_PATH) -> Path:
    """Write ``result`` as JSON to ``path`` (directories created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(tuning_to_json(result), indent=1) + "\n", encoding="utf-8")
    return path


def load_tuning(path: str | Path = DEFAULT_PATH, base: RunConfig | None = None) -> TuningResult:
    """Read and check a tuning result (see :func:`tuning_from_json`).

    Raises:
        ConfigError: For a missing or unreadable file, bad JSON or a stale result.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(
            f"tuned parameters {str(path)!r}: cannot be read ({exc.strerror}); run `fcc-pin tune`"
        ) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"tuned parameters {str(path)!r}: not valid JSON ({exc})") from None
    return tuning_from_json(data, str(path), base)
