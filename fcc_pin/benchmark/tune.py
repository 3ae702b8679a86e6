"""The fair-tuning protocol applied per (arm, sensing), cached so a rerun does not retune.

This is :mod:`fcc_pin.experiments.tuning` generalised to arms and to every benchmarked
controller, not a second protocol: the same equal budget (each controller's defaults
plus ``budget − 1`` seeded Latin-hypercube draws over its declared ranges, drawn by the
same :func:`~fcc_pin.experiments.tuning.space.candidates`), the same judge
(:func:`~fcc_pin.experiments.tuning.protocol.judge`: mean RMS over joints and cases; no
divergence, mean|Δu| ≤ 2 × TDC-at-defaults and no more clipping than it, per joint and
case) and the same choice (:func:`~fcc_pin.experiments.tuning.protocol.choose`).
What changes per arm are the tuning cases, which are never evaluation cases:
0.8·sin(0.8πt) rad (fitted to the arm), friction ``none`` and ``vc-low``, seed 101
(the evaluation uses seeds 0, 1, …), 8 s (``quick``: 4 s and ``vc-low`` only).

Search spaces: :data:`~fcc_pin.experiments.tuning.space.SEARCH_SPACES` for our
controllers, :data:`EXTRA_SPACES` for CTC and the oracle (their k1, k2 over TDC's
ranges), a plugin class's ``tuning`` attribute (``{"kp": ("log", 1, 1e4)}``, read by
:func:`~fcc_pin.experiments.tuning.space.search_space`); a controller without declared
ranges keeps its defaults. Variants (``fcc-paper``, ``fcc-leak``) search their base
controller's space without their fixed keys (``fcc-paper`` fixes both: not tuned).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from fcc_pin.benchmark.axes import VARIANTS, friction_changes
from fcc_pin.config import RunConfig
from fcc_pin.experiments.tuning.protocol import (
    CHATTER_FACTOR,
    PROTOCOL_VERSION,
    REFERENCE,
    choose,
    judge,
)
from fcc_pin.experiments.tuning.space import SEARCH_SPACES, ParameterRange, candidates
from fcc_pin.experiments.tuning.space import search_space as protocol_space
from fcc_pin.runs import RunOutcome, Session

__all__ = ["DEFAULT_CACHE", "EXTRA_SPACES", "TUNING_FRICTION", "search_space", "tune_suite"]

DEFAULT_CACHE = Path.home() / ".cache" / "fcc-pin" / "benchmark"
"""Where tuned parameters are cached (``--cache`` changes it)."""

TUNING_FRICTION: tuple[str, ...] = ("none", "vc-low")
"""The tuning cases' friction laws (``quick``: ``vc-low`` only)."""
TUNING_SEED = 101
EXTRA_SPACES: dict[str, tuple[ParameterRange, ...]] = {
    "ctc": SEARCH_SPACES["tdc"],
    "ctc-oracle": SEARCH_SPACES["tdc"],
}
"""CTC and the oracle tune the error-dynamics gains k1, k2 over TDC's ranges."""


def base_controller(row: str) -> tuple[str, dict[str, Any]]:
    """The registered controller of a benchmark row and its fixed keys."""
    return VARIANTS.get(row, (row, {}))


def search_space(row: str) -> tuple[ParameterRange, ...]:
    """The declared parameter ranges of a benchmark row (empty: nothing to tune).

    The protocol's :func:`~fcc_pin.experiments.tuning.space.search_space` (built-ins and
    a plugin's declared ``tuning``), plus :data:`EXTRA_SPACES` for CTC and the oracle.
    """
    name, fixed = base_controller(row)
    space = EXTRA_SPACES[name] if name in EXTRA_SPACES else protocol_space(name)
    return tuple(r for r in space if r.key not in fixed)


def defaults_of(row: str) -> dict[str, float]:
    """The default value of every searched key of ``row`` (a scalar per key)."""
    from fcc_pin.controllers import CONTROLLERS

    name, _ = base_controller(row)
    config = CONTROLLERS[name].config()
    out = {}
    for r in search_space(row):
        value = getattr(config, r.key)
        out[r.key] = float(value if not isinstance(value, (tuple, list)) else value[0])
    return out


def draws(row: str, budget: int, seed: int = 0) -> list[dict[str, float]]:
    """``budget`` parameter sets of ``row``: its defaults, then the protocol's LHS draws."""
    space = search_space(row)
    if budget <= 1 or not space:
        return [defaults_of(row)]
    return candidates(row, budget, seed, defaults_of(row), space=space)


def row_changes(row: str, params: Mapping[str, float]) -> dict[str, Any]:
    """Typed ``controller__*`` changes of a benchmark row with parameters ``params``."""
    name, fixed = base_controller(row)
    changes: dict[str, Any] = {"controller__name": name}
    changes.update({f"controller__{k}": v for k, v in fixed.items()})
    changes.update({f"controller__{k}": float(v) for k, v in params.items()})
    return changes


def tuning_cases(quick: bool) -> list[dict[str, Any]]:
    """The tuning cases' typed changes (never an evaluation case: other reference, seed)."""
    duration = 4.0 if quick else 8.0
    return [{"trajectory__kind": "sine", "trajectory__amplitude": 0.8,
             "trajectory__frequency": 0.4, "metrics__window_periods": duration / 2.5 - 1.0,
             "sim__duration": duration, "sim__seed": TUNING_SEED, **friction_changes(f)}
            for f in (TUNING_FRICTION[1:] if quick else TUNING_FRICTION)]  # fmt: skip


def cache_key(arm_changes: Mapping[str, Any], sensing: str, rows: Sequence[str],
              budget: int, quick: bool) -> str:  # fmt: skip
    """SHA-256 (16 hex digits) of everything a tuning result depends on."""
    doc = {
        "version": PROTOCOL_VERSION, "arm": dict(arm_changes), "sensing": sensing,
        "rows": sorted(rows), "budget": budget, "quick": quick, "cases": tuning_cases(quick),
        "spaces": {r: [asdict(p) for p in search_space(r)] for r in sorted(rows)},
        "variants": {k: [v[0], v[1]] for k, v in VARIANTS.items()},
    }  # fmt: skip
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


def tune_suite(
    arms: Mapping[str, Mapping[str, Any]],
    sensings: Sequence[str],
    rows: Sequence[str],
    budget: int,
    session: Session,
    *,
    quick: bool = False,
    cache: Path | None = DEFAULT_CACHE,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[dict[tuple[str, str], dict[str, dict[str, float]]], dict[str, Any]]:
    """Tune every row on every (arm, sensing) with the same budget; cached.

    Args:
        arms: Arm name → its typed config changes.
        sensings: Sensing presets.
        rows: Benchmark controller rows.
        budget: Parameter sets per row and (arm, sensing); 0 → every row's defaults.
        session: Where the runs go (all in one call).
        quick: Use the quick tuning cases.
        cache: Directory of cached results (``None``: no cache).
        progress: ``progress(done, total)`` in runs.

    Returns:
        ``(params, info)``: ``params[(arm, sensing)][row]`` and per (arm, sensing) the
        tuning record (feasible, score, why, cached) for results.jsonl.
    """
    params: dict[tuple[str, str], dict[str, dict[str, float]]] = {}
    info: dict[str, Any] = {}
    if budget == 0:
        for arm in arms:
            for s in sensings:
                params[(arm, s)] = {r: defaults_of(r) for r in rows}
        return params, {"budget": 0}
    todo: list[tuple[str, str, str]] = []
    for arm, changes in arms.items():
        for s in sensings:
            key = cache_key(changes, s, rows, budget, quick)
            path = None if cache is None else cache / f"{arm}-{s}-{key}.json"
            if path is not None and path.is_file():
                data = json.loads(path.read_text(encoding="utf-8"))
                params[(arm, s)] = data["params"]
                info[f"{arm}/{s}"] = {**data["info"], "cached": True}
            else:
                todo.append((arm, s, key))
    jobs: list[tuple[str, str, str, dict[str, float]]] = []
    for arm, s, _ in todo:
        if REFERENCE not in rows:
            jobs.append((arm, s, REFERENCE, defaults_of(REFERENCE)))
        for row in rows:
            if search_space(row):  # a row without ranges runs at its defaults, untuned
                jobs.extend((arm, s, row, p) for p in draws(row, budget))
    cases = tuning_cases(quick)
    base = RunConfig()
    configs = [base.with_(**arms[a], sensing__preset=s, **case, **row_changes(r, p))
               for a, s, r, p in jobs for case in cases]  # fmt: skip
    outcomes: list[RunOutcome] = session.run(configs, progress=progress) if configs else []
    n = len(cases)
    for arm, s, key in todo:
        mine = [(r, p, outcomes[k * n:(k + 1) * n]) for k, (a, ss, r, p) in enumerate(jobs)
                if a == arm and ss == s]  # fmt: skip
        reference = next(o for r, p, o in mine if r == REFERENCE and p == defaults_of(REFERENCE))
        chosen, record = {}, {}
        for row in rows:
            if not search_space(row):
                chosen[row] = defaults_of(row)
                record[row] = {"feasible": None, "why": "no parameter ranges: its defaults",
                               "score": None, "params": chosen[row]}  # fmt: skip
                continue
            cands = [judge(p, o, reference, CHATTER_FACTOR) for r, p, o in mine if r == row]
            tuned = choose(row, s, cands)
            chosen[row] = tuned.params
            best = tuned.chosen
            record[row] = {"feasible": tuned.feasible, "why": best.why,
                           "score": best.score if math.isfinite(best.score) else None,
                           "params": tuned.params}  # fmt: skip
        params[(arm, s)] = chosen
        info[f"{arm}/{s}"] = {"rows": record, "cached": False, "key": key}
        if cache is not None:
            cache.mkdir(parents=True, exist_ok=True)
            (cache / f"{arm}-{s}-{key}.json").write_text(
                json.dumps({"params": chosen, "info": info[f"{arm}/{s}"]}, indent=1) + "\n",
                encoding="utf-8")  # fmt: skip
    return params, info
