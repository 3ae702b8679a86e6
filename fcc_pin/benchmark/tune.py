"""The fair-tuning protocol applied per (arm, sensing), cached so a rerun does not retune.

This is :mod:`fcc_pin.experiments.tuning` (protocol version 2) generalised to arms and
to every benchmarked controller, not a second protocol: the same equal budget and
two-stage search (:func:`~fcc_pin.experiments.tuning.space.stage_sizes`: the defaults
plus Latin-hypercube draws over the declared ranges by
:func:`~fcc_pin.experiments.tuning.space.candidates`, then rounds around the choice so
far by :func:`~fcc_pin.experiments.tuning.space.local_candidates`), the same judge
(:func:`~fcc_pin.experiments.tuning.protocol.judge`: the per-case normalised RMS
against TDC at its defaults under ideal sensing; no divergence, mean|Δu| ≤
3 × (mean|Δu*| + M̄·mean|ã|) and at most 0.5 % of the samples clipped, per joint and
case) and the same choice (:func:`~fcc_pin.experiments.tuning.protocol.choose`).
What changes per arm are the tuning cases, which are never evaluation cases:
0.8·sin(0.8πt) rad (fitted to the arm), friction ``none`` and ``vc-low``, seed 101
(the evaluation uses seeds 0, 1, …), 8 s (``quick``: 4 s and ``vc-low`` only). Each
case's :class:`~fcc_pin.experiments.tuning.bounds.CaseReference` is built from the arm's
own TDC run, with u* = RNEA + F along the reference for any friction law
(:func:`~fcc_pin.benchmark.score.ideal_torque_variation`).

Search spaces: :data:`~fcc_pin.experiments.tuning.space.SEARCH_SPACES` for our
controllers, :data:`EXTRA_SPACES` for CTC and the oracle (k1, k2 over the shared error-
dynamics ranges), a plugin class's ``tuning`` attribute (``{"kp": ("log", 1, 1e4)}``,
read by :func:`~fcc_pin.experiments.tuning.space.search_space`); a controller without
declared ranges keeps its defaults. M̄ is searched on every arm: on the paper's arm over
the protocol's 0.02–0.3 kg·m², elsewhere as :data:`MBAR_FRACTION`, a fraction of the
arm's own ``mbar = "auto"`` (:func:`~fcc_pin.model.mbar.default_mbar` along the run's
reference: λ(M⁻¹M̄) ≤ 1 there), which :class:`ArmMbar` turns into the explicit per-joint
M̄ of each run. It has to be searched: with a one-sample delay the TDE loop is stable only
for λ(M⁻¹M̄) < 2√2 − 2 ≈ 0.83, so the arm's ``auto`` M̄ clips under realistic sensing
(UR5, tuning case, TDC: 4529 samples clipped at 1 × auto, none at 0.7 × with 200 × less
error). The chattering bound's noise floor is the M̄ each run used (the arm's ``auto`` for
a law without M̄). Variants (``fcc-paper``, ``fcc-leak``) search their base controller's space
without their fixed keys (``fcc-paper`` fixes all five of FCC's: not tuned).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.benchmark.axes import VARIANTS, friction_changes
from fcc_pin.config import RobotConfig, RunConfig, config_from_dict
from fcc_pin.experiments.tuning.bounds import CLIP_FRACTION, CaseReference, sensing_noise
from fcc_pin.experiments.tuning.protocol import (
    CHATTER_FACTOR,
    PROTOCOL_VERSION,
    REFERENCE,
    Candidate,
    choose,
    judge,
)
from fcc_pin.experiments.tuning.space import (
    ERROR_DYNAMICS,
    ParameterRange,
    candidates,
    local_candidates,
    stage_sizes,
)
from fcc_pin.experiments.tuning.space import search_space as protocol_space
from fcc_pin.loop.simulation import PAPER_MBAR, resolve
from fcc_pin.model.robot import Robot, load_robot_from_config
from fcc_pin.runs import RunOutcome, Session

__all__ = [
    "DEFAULT_CACHE",
    "EXTRA_SPACES",
    "MBAR_FRACTION",
    "TUNING_FRICTION",
    "ArmMbar",
    "search_space",
    "tune_suite",
]

DEFAULT_CACHE = Path.home() / ".cache" / "fcc-pin" / "benchmark"
"""Where tuned parameters are cached (``--cache`` changes it)."""

TUNING_FRICTION: tuple[str, ...] = ("none", "vc-low")
"""The tuning cases' friction laws (``quick``: ``vc-low`` only)."""
TUNING_SEED = 101
EXTRA_SPACES: dict[str, tuple[ParameterRange, ...]] = {
    "ctc": ERROR_DYNAMICS,
    "ctc-oracle": ERROR_DYNAMICS,
}
"""CTC and the oracle tune the error-dynamics gains k1, k2 over the shared ranges."""
MBAR_ARMS: frozenset[str] = frozenset({"paper-2dof"})
"""The arms on which M̄ itself is searched (its range is the paper arm's)."""
MBAR_FRACTION = ParameterRange("mbar_fraction", 0.1, 1.5, unit="× auto M̄")
"""M̄ as a fraction of the arm's own ``auto`` M̄, searched on the other arms: 1 is
``auto`` (λ(M⁻¹M̄) ≤ 1 along the reference), 1.5 keeps λ ≤ 1.5 < 2 (eq. 12), 0.1 is a
tenth of it (the paper range's 0.02/0.15 ≈ 0.13)."""


class ArmMbar:
    """Each run's explicit M̄ from a benchmark parameter set's ``mbar_fraction``.

    The arm's own M̄ (``controller.mbar = "auto"``) depends on the run's reference
    (robot, trajectory, duration, friction: the reference is fitted to the limits), so it
    is resolved per reference and remembered by this object (one per tuning or suite).
    """

    def __init__(self, robots: Mapping[RobotConfig, Robot] | None = None) -> None:
        """``robots``: robots already loaded, by their config section (others are loaded)."""
        self._auto: dict[tuple[Any, ...], tuple[float, ...]] = {}
        self._robots: dict[RobotConfig, Robot] = dict(robots or {})

    def auto(self, config: RunConfig) -> tuple[float, ...]:
        """The arm's own per-joint M̄ (kg·m²) along ``config``'s reference."""
        import warnings

        key = (config.robot, config.trajectory, config.sim.duration, config.plant.friction)
        if key not in self._auto:
            if config.robot not in self._robots:
                self._robots[config.robot] = load_robot_from_config(config.robot)
            robot = self._robots[config.robot]
            with warnings.catch_warnings():  # the run itself reports a fitted reference
                warnings.simplefilter("ignore")
                explicit, _ = resolve(config.with_(controller__name=REFERENCE,
                                                   controller__mbar="auto"), robot)  # fmt: skip
            mbar = explicit.controller.mbar  # type: ignore[attr-defined]
            self._auto[key] = tuple(float(m) for m in np.broadcast_to(mbar, (robot.n_joints,)))
        return self._auto[key]

    def configure(self, config: RunConfig, params: Mapping[str, float]) -> RunConfig:
        """``config`` with M̄ = ``params["mbar_fraction"]`` × the arm's own, if given."""
        fraction = params.get("mbar_fraction")
        if fraction is None:
            return config
        return config.with_(controller__mbar=tuple(float(fraction) * m
                                                   for m in self.auto(config)))  # fmt: skip

    def floor(self, config: RunConfig) -> float | tuple[float, ...]:
        """The M̄ (kg·m²) of ``config``'s noise floor: its own, else the arm's ``auto``."""
        mbar = getattr(config.controller, "mbar", "auto")
        if mbar == "auto":
            return self.auto(config)
        return mbar if isinstance(mbar, (int, float)) else tuple(mbar)


def base_controller(row: str) -> tuple[str, dict[str, Any]]:
    """The registered controller of a benchmark row and its fixed keys."""
    return VARIANTS.get(row, (row, {}))


def search_space(row: str, arm: str | None = None) -> tuple[ParameterRange, ...]:
    """The declared parameter ranges of a benchmark row on ``arm`` (empty: not tuned).

    The protocol's :func:`~fcc_pin.experiments.tuning.space.search_space` (built-ins and
    a plugin's declared ``tuning``), plus :data:`EXTRA_SPACES` for CTC and the oracle,
    without the variant's fixed keys and, on an arm not in :data:`MBAR_ARMS`, with M̄
    searched as :data:`MBAR_FRACTION` (``arm = None``: as on the paper's arm).
    """
    name, fixed = base_controller(row)
    space = EXTRA_SPACES[name] if name in EXTRA_SPACES else protocol_space(name)
    fraction = arm is not None and arm not in MBAR_ARMS
    return tuple(MBAR_FRACTION if fraction and r.key == "mbar" else r
                 for r in space if r.key not in fixed)  # fmt: skip


def defaults_of(row: str, arm: str | None = None) -> dict[str, float]:
    """The default value of every searched key of ``row`` on ``arm`` (a scalar per key)."""
    from fcc_pin.controllers import CONTROLLERS

    name, _ = base_controller(row)
    config = CONTROLLERS[name].config()
    out = {}
    for r in search_space(row, arm):
        if r.key == MBAR_FRACTION.key:
            out[r.key] = 1.0  # the arm's own "auto" M̄
            continue
        value = getattr(config, r.key)
        value = value[0] if isinstance(value, (tuple, list)) else value
        out[r.key] = PAPER_MBAR if r.key == "mbar" and value == "auto" else float(value)
    return out


def draws(row: str, budget: int, seed: int = 0, arm: str | None = None) -> list[dict[str, float]]:
    """Stage 1 of the search of ``row``: its defaults, then the protocol's LHS draws.

    ``budget`` is the whole budget; stage 1 has the first of
    :func:`~fcc_pin.experiments.tuning.space.stage_sizes`.
    """
    space = search_space(row, arm)
    if budget <= 1 or not space:
        return [defaults_of(row, arm)]
    first = stage_sizes(budget)[0]
    return candidates(row, first, seed, defaults_of(row, arm), space=space)


def row_changes(row: str, params: Mapping[str, float]) -> dict[str, Any]:
    """Typed ``controller__*`` changes of a benchmark row with parameters ``params``.

    ``mbar_fraction`` is not a config key: :meth:`ArmMbar.configure` applies it.
    """
    name, fixed = base_controller(row)
    changes: dict[str, Any] = {"controller__name": name}
    changes.update({f"controller__{k}": v for k, v in fixed.items()})  # typed by the config
    changes.update({f"controller__{k}": float(v) for k, v in params.items()
                    if k != MBAR_FRACTION.key})  # fmt: skip
    return changes


def tuning_cases(quick: bool) -> list[dict[str, Any]]:
    """The tuning cases' typed changes (never an evaluation case: other reference, seed)."""
    duration = 4.0 if quick else 8.0
    return [{"trajectory__kind": "sine", "trajectory__amplitude": 0.8,
             "trajectory__frequency": 0.4, "metrics__window_periods": duration / 2.5 - 1.0,
             "sim__duration": duration, "sim__seed": TUNING_SEED, **friction_changes(f)}
            for f in (TUNING_FRICTION[1:] if quick else TUNING_FRICTION)]  # fmt: skip


def cache_key(arm: str, arm_changes: Mapping[str, Any], sensing: str, rows: Sequence[str],
              budget: int, quick: bool) -> str:  # fmt: skip
    """SHA-256 (16 hex digits) of everything a tuning result depends on."""
    doc = {
        "version": PROTOCOL_VERSION, "arm": dict(arm_changes), "sensing": sensing,
        "rows": sorted(rows), "budget": budget, "quick": quick, "cases": tuning_cases(quick),
        "spaces": {r: [asdict(p) for p in search_space(r, arm)] for r in sorted(rows)},
        "variants": {k: [v[0], v[1]] for k, v in VARIANTS.items()},
    }  # fmt: skip
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


def case_references(
    arm: str, arm_changes: Mapping[str, Any], sensings: Sequence[str], quick: bool,
    outcomes: Sequence[RunOutcome],
) -> list[CaseReference]:  # fmt: skip
    """One :class:`~fcc_pin.experiments.tuning.bounds.CaseReference` per tuning case of ``arm``.

    From the case's run of TDC at its defaults under ideal sensing: its RMS, mean|Δu*|
    of u* = RNEA + F along the resolved reference over its window, the sensing noise
    mean|ã| of every preset and the clipping limit (0.5 % of the case's samples).

    Raises:
        ConfigError: When a reference run has no metrics.
    """
    from fcc_pin.benchmark.score import ideal_torque_variation
    from fcc_pin.errors import ConfigError
    from fcc_pin.model.robot import load_robot

    robot = load_robot(arm)
    refs = []
    for case, outcome in zip(tuning_cases(quick), outcomes, strict=True):
        if outcome.metrics is None:
            raise ConfigError(f"benchmark tuning on {arm}: the TDC reference run of a case "
                              f"has no metrics: {outcome.text}")  # fmt: skip
        config = config_from_dict(outcome.config)
        du = ideal_torque_variation(config, robot, outcome.metrics.window)
        noise = {s: sensing_noise(RunConfig().with_(**arm_changes, sensing__preset=s, **case,
                                                    controller__name=REFERENCE))
                 for s in sensings}  # fmt: skip
        limit = int(CLIP_FRACTION * round(config.sim.duration / config.sim.period))
        refs.append(CaseReference(tuple(outcome.metrics.RMS), tuple(float(x) for x in du),
                                  noise, limit))  # fmt: skip
    return refs


def _cached(
    arms: Mapping[str, Mapping[str, Any]], sensings: Sequence[str], rows: Sequence[str],
    budget: int, quick: bool, cache: Path | None,
) -> tuple[dict[tuple[str, str], dict[str, dict[str, float]]], dict[str, Any],
           list[tuple[str, str, str]]]:  # fmt: skip
    """The cached tunings' params and info, and the (arm, sensing, key)s still to tune."""
    params: dict[tuple[str, str], dict[str, dict[str, float]]] = {}
    info: dict[str, Any] = {}
    todo: list[tuple[str, str, str]] = []
    for arm, changes in arms.items():
        for s in sensings:
            key = cache_key(arm, changes, s, rows, budget, quick)
            path = None if cache is None else cache / f"{arm}-{s}-{key}.json"
            if path is not None and path.is_file():
                data = json.loads(path.read_text(encoding="utf-8"))
                params[(arm, s)] = data["params"]
                info[f"{arm}/{s}"] = {**data["info"], "cached": True}
            else:
                todo.append((arm, s, key))
    return params, info, todo


def cached_params(
    arms: Mapping[str, Mapping[str, Any]], sensings: Sequence[str], rows: Sequence[str],
    budget: int, quick: bool, cache: Path | None,
) -> dict[tuple[str, str], dict[str, dict[str, float]]] | None:  # fmt: skip
    """Every row's tuned parameters per (arm, sensing) when all are cached, else ``None``.

    ``budget = 0`` (``--no-tune``): every row's defaults, nothing to tune.
    """
    if budget == 0:
        return {(arm, s): {r: defaults_of(r, arm) for r in rows} for arm in arms
                for s in sensings}  # fmt: skip
    params, _info, todo = _cached(arms, sensings, rows, budget, quick, cache)
    return None if todo else params


def priced_tuning_configs(
    arms: Mapping[str, Mapping[str, Any]],
    sensings: Sequence[str],
    rows: Sequence[str],
    budget: int,
    *,
    quick: bool = False,
    cache: Path | None = DEFAULT_CACHE,
) -> list[RunConfig]:
    """As many runs as :func:`tune_suite` will make, at each row's defaults (for pricing).

    A run's cost depends on its arm, controller, sensing and case, not on the values of
    the tuned parameters, so the defaults price the search. Cached tunings cost nothing.
    """
    if budget == 0:
        return []
    _params, _info, todo = _cached(arms, sensings, rows, budget, quick, cache)
    if not todo:
        return []
    cases = tuning_cases(quick)
    base = RunConfig()
    tuned_rows = [r for r in rows if search_space(r)]
    refs = [base.with_(**arms[a], sensing__preset="ideal", **case, controller__name=REFERENCE)
            for a in sorted({a for a, _, _ in todo}) for case in cases]  # fmt: skip
    sets = [base.with_(**arms[a], sensing__preset=s, **case, **row_changes(r, defaults_of(r, a)))
            for a, s, _ in todo for r in tuned_rows for case in cases]  # fmt: skip
    return refs + [c for c in sets for _ in range(budget)]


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

    The runs go to ``session`` stage by stage, every (arm, sensing, row) of a stage in
    one call: the TDC reference runs, stage 1, then each round of stage 2.

    Args:
        arms: Arm name → its typed config changes.
        sensings: Sensing presets.
        rows: Benchmark controller rows.
        budget: Parameter sets per row and (arm, sensing); 0 → every row's defaults.
        session: Where the runs go.
        quick: Use the quick tuning cases.
        cache: Directory of cached results (``None``: no cache).
        progress: ``progress(done, total)`` in runs.

    Returns:
        ``(params, info)``: ``params[(arm, sensing)][row]`` and per (arm, sensing) the
        tuning record (feasible, score, why, cached) for tuning.json.
    """
    if budget == 0:
        return cached_params(arms, sensings, rows, 0, quick, cache), {"budget": 0}  # type: ignore[return-value]
    params, info, todo = _cached(arms, sensings, rows, budget, quick, cache)
    if not todo:
        return params, info
    cases = tuning_cases(quick)
    base = RunConfig()
    first, *rounds = stage_sizes(budget)
    tuned_rows = [r for r in rows if search_space(r)]  # the others run at their defaults
    pending = sorted({a for a, _, _ in todo})
    per_set = len(cases)
    total = per_set * (len(pending) + len(todo) * len(tuned_rows) * budget)
    done = [0]

    def tick(k: int, _n: int) -> None:
        if progress is not None:
            progress(done[0] + k, total)

    def run(configs: list[RunConfig]) -> list[RunOutcome]:
        outcomes = session.run(configs, progress=tick) if configs else []
        done[0] += len(configs)
        return outcomes

    ref_runs = run([base.with_(**arms[a], sensing__preset="ideal", **case,
                               controller__name=REFERENCE)
                    for a in pending for case in cases])  # fmt: skip
    references = {a: case_references(a, arms[a], sensings, quick,
                                     ref_runs[i * per_set:(i + 1) * per_set])
                  for i, a in enumerate(pending)}  # fmt: skip
    judged: dict[tuple[str, str, str], list[Candidate]] = {}

    arm_mbar = ArmMbar()

    def stage(sets: Mapping[tuple[str, str, str], Sequence[dict[str, float]]]) -> None:
        jobs = [(key, p) for key, ps in sets.items() for p in ps]
        configs = [arm_mbar.configure(base.with_(**arms[a], sensing__preset=s, **case,
                                                 **row_changes(r, p)), p)
                   for (a, s, r), p in jobs for case in cases]  # fmt: skip
        outcomes = run(configs)
        for k, ((a, s, r), p) in enumerate(jobs):
            part = slice(k * per_set, (k + 1) * per_set)
            cand = judge(p, outcomes[part], references[a], s, CHATTER_FACTOR,
                         floors=[arm_mbar.floor(c) for c in configs[part]])  # fmt: skip
            judged.setdefault((a, s, r), []).append(cand)

    stage({(a, s, r): candidates(r, first, 0, defaults_of(r, a), space=search_space(r, a))
           for a, s, _ in todo for r in tuned_rows})  # fmt: skip
    for i, size in enumerate(rounds):
        stage({(a, s, r): local_candidates(r, size, 1 + i, choose(r, s, judged[(a, s, r)]).params,
                                           space=search_space(r, a))
               for a, s, _ in todo for r in tuned_rows})  # fmt: skip
    for arm, s, key in todo:
        chosen, record = {}, {}
        for row in rows:
            if row not in tuned_rows:
                chosen[row] = defaults_of(row, arm)
                record[row] = {"feasible": None, "why": "no parameter ranges: its defaults",
                               "score": None, "params": chosen[row]}  # fmt: skip
                continue
            tuned = choose(row, s, judged[(arm, s, row)])
            chosen[row] = tuned.params
            best = tuned.chosen
            record[row] = {"feasible": tuned.feasible, "why": best.why,
                           "score": best.score if math.isfinite(best.score) else None,
                           "params": tuned.params}  # fmt: skip
        params[(arm, s)] = chosen
        info[f"{arm}/{s}"] = {"rows": record, "cached": False, "key": key,
                              "references": [r.to_json() for r in references[arm]]}  # fmt: skip
        if cache is not None:
            cache.mkdir(parents=True, exist_ok=True)
            (cache / f"{arm}-{s}-{key}.json").write_text(
                json.dumps({"params": chosen, "info": info[f"{arm}/{s}"]}, indent=1) + "\n",
                encoding="utf-8")  # fmt: skip
    return params, info
