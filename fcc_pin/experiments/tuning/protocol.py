"""One tuning protocol for every compared controller, under a named sensing preset.

For each (sensing, controller) the protocol evaluates the same number of parameter
sets — the *budget*: the controller's defaults plus ``budget − 1`` seeded Latin-
hypercube draws over its declared ranges (:mod:`~fcc_pin.experiments.tuning.space`) —
on every tuning case (:mod:`~fcc_pin.experiments.tuning.cases`), so a budget B costs
``B × cases`` runs per controller and sensing. The rules (version :data:`PROTOCOL_VERSION`):

- the criterion: the mean over joints and cases of the RMS error over the metrics
  window (the last three reference cycles);
- chattering: on every joint in every case, mean|Δu| over the metrics window ≤
  :data:`CHATTER_FACTOR` × mean|Δu*|, where u* is the torque that tracks the case's
  reference exactly (inverse dynamics along it plus eq. 41's friction at the desired
  velocity, :func:`fcc_pin.experiments.inputs.ideal_torque`) over the same window — the
  measure of the report's smoothness criterion (TV(u)/TV(u*)), one bound for every
  controller and both sensings;
- clipping: at most :data:`CLIP_FRACTION` of a case's samples (all joints together)
  clipped at the effort limit over the whole run;
- no divergence; M̄ searched by every law and k1, k2 by every law that has them, each
  over one range (:mod:`~fcc_pin.experiments.tuning.space` says why); CTC an untuned
  reference.

Version 1 bounded mean|Δu| by 2 × that of TDC at the paper's gains in the same case and
sensing, and clipping by that TDC's clipped samples. That reference is not neutral:
without friction TDC's mean|Δu| is within 10 % of u*'s, so the bound there was ≈ 2.2 ×
TV(u*) against 3.6–4.7 × with friction, and FCC had 1 feasible candidate of 20; under
realistic sensing TDC at M̄ = 0.15 is itself unstable near θ = (0, 0) (see
:mod:`~fcc_pin.experiments.tuning.space`), so the "2 × TDC" bound and "no more clipping
than TDC" measured against a broken loop, and no FCC or IVF candidate was feasible.
u* depends on the task only. The factor 10 is an order of magnitude above what the task
needs: under realistic sensing every TDE law passes the encoder noise's second
difference to u, ≈ 13 N·m per sample per kg·m² of M̄ (1.9 N·m at M̄ = 0.15, measured),
against mean|Δu*| = 0.07 N·m per sample on joint 2 without friction, so a bound near
the report's "smooth" (2 ×) would leave no TDE law feasible there; under ideal sensing
TDC at the paper's gains has 1.0–2.4 × (so the bound does not bind it).

Also from version 1: the search is an equal-budget Latin hypercube, TDC is tuned too,
the runs are on tuning cases distinct from the paper's evaluation cases, and everything
is repeated for each sensing preset. All runs go through one
:class:`~fcc_pin.runs.Session` (local processes or Dask).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.inputs import ideal_torque
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning.cases import EVALUATION_CASES, TUNING_CASES, Case, check_cases
from fcc_pin.experiments.tuning.space import SEARCH_SPACES, candidates, check_budget
from fcc_pin.loop.simulation import PAPER_MBAR
from fcc_pin.presets import SENSING_PRESETS
from fcc_pin.runs import RunOutcome, Session
from fcc_pin.runs.metrics import window_slice

__all__ = [
    "CHATTER_FACTOR",
    "CLIP_FRACTION",
    "DEFAULT_BUDGET",
    "PROTOCOL_VERSION",
    "REFERENCE",
    "TUNED_CONTROLLERS",
    "Candidate",
    "TunedController",
    "TuningProtocol",
    "TuningResult",
    "clip_limit",
    "ideal_du",
    "judge",
    "run_tuning",
    "tuning_config",
]

PROTOCOL_VERSION = 2
"""Bumped whenever the protocol's rules change (a cached result then is stale)."""

CHATTER_FACTOR = 10.0
"""Allowed mean|Δu| relative to the ideal torque u*'s, per joint and case."""

CLIP_FRACTION = 0.005
"""Allowed share of a case's samples clipped at the effort limit (all joints together)."""

DEFAULT_BUDGET = 20
"""Parameter sets per (controller, sensing) of ``fcc-pin tune``."""

TUNED_CONTROLLERS: tuple[str, ...] = ("tdc", "ntsm", "fcc", "ivf", "fls")
"""The compared controllers (CTC is the untuned reference)."""

REFERENCE = "tdc"
"""The controller whose run at its defaults under ideal sensing gives each case's reference
samples for u* (any controller would do: u* depends on the reference only)."""


@dataclass(frozen=True)
class TuningProtocol:
    """What a tuning run does; validated on construction.

    Attributes:
        budget: Parameter sets per (controller, sensing), ≥ 1.
        sensings: Sensing presets (:data:`fcc_pin.presets.SENSING_PRESETS`) to tune under.
        controllers: Controllers to tune (keys of the search spaces).
        cases: Tuning cases.
        evaluation: The evaluation cases the tuning cases must differ from.
        chatter_factor: The chattering bound relative to u*'s mean|Δu*|.
        seed: Seed of the Latin hypercube.
    """

    budget: int = DEFAULT_BUDGET
    sensings: tuple[str, ...] = ("ideal", "realistic")
    controllers: tuple[str, ...] = TUNED_CONTROLLERS
    cases: tuple[Case, ...] = TUNING_CASES
    evaluation: tuple[Case, ...] = EVALUATION_CASES
    chatter_factor: float = CHATTER_FACTOR
    seed: int = 0

    def __post_init__(self) -> None:
        check_budget(self.budget)
        for s in self.sensings:
            if s not in SENSING_PRESETS:
                raise ConfigError(
                    f"--sensing {s!r}: expected one of {', '.join(map(repr, SENSING_PRESETS))}"
                )
        for c in self.controllers:
            if c not in SEARCH_SPACES:
                raise ConfigError(
                    f"--controllers {c!r}: expected some of {', '.join(SEARCH_SPACES)}"
                )
        if not self.sensings or not self.controllers:
            raise ConfigError("tuning: expected at least one sensing and one controller")
        if not (isinstance(self.chatter_factor, (int, float)) and self.chatter_factor > 0):
            raise ConfigError(f"chatter factor = {self.chatter_factor!r}: expected a number > 0")
        check_cases(self.cases, self.evaluation)

    def n_runs(self) -> int:
        """Simulations of the whole protocol, the u* reference runs (one per case) included."""
        per_sensing = len(self.controllers) * self.budget
        return (len(self.sensings) * per_sensing + 1) * len(self.cases)

    def to_json(self) -> dict[str, Any]:
        """Plain dict (cases as dicts)."""
        data = asdict(self)
        data["cases"] = [c.to_json() for c in self.cases]
        data["evaluation"] = [c.to_json() for c in self.evaluation]
        data["sensings"], data["controllers"] = list(self.sensings), list(self.controllers)
        return data

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> TuningProtocol:
        """Rebuild from :meth:`to_json`."""
        return cls(
            budget=data["budget"], sensings=tuple(data["sensings"]),
            controllers=tuple(data["controllers"]),
            cases=tuple(Case(**c) for c in data["cases"]),
            evaluation=tuple(Case(**c) for c in data["evaluation"]),
            chatter_factor=data["chatter_factor"], seed=data["seed"],
        )  # fmt: skip


HASHED_KEYS: tuple[str, ...] = (
    "robot", "trajectory.kind", "trajectory.offset", "trajectory.phase",
    "trajectory.limit_policy", "plant.friction.model", "plant.friction.scale",
    "plant.integrator", "plant.engine", "plant.external_torque", "plant.disturbance.kind",
    "plant.payload.mass", "sim.period", "sim.substeps", "initial", "metrics",
)  # fmt: skip
"""The base configuration's keys a tuning result depends on (the protocol sets the
friction, reference, duration, seed, sensing and controller itself). Hashing these, not
the whole config, keeps the cache valid when a config key with a no-op default is added."""


def _dotted(data: Mapping[str, Any], key: str) -> Any:
    for part in key.split("."):
        if not isinstance(data, Mapping) or part not in data:
            return None
        data = data[part]
    return data


def config_hash(protocol: TuningProtocol, base: RunConfig) -> str:
    """SHA-256 (hex, 16 digits) of everything a tuning result depends on.

    The protocol's version and fields, the base configuration's :data:`HASHED_KEYS`
    and the search spaces.
    """
    base_dict = config_to_dict(base)
    doc = {
        "version": PROTOCOL_VERSION,
        "protocol": protocol.to_json(),
        "base": {key: _dotted(base_dict, key) for key in HASHED_KEYS},
        "spaces": {k: [asdict(r) for r in v] for k, v in SEARCH_SPACES.items()},
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def controller_defaults(controller: str) -> dict[str, float]:
    """The default value of every searched parameter of ``controller``.

    ``mbar = "auto"`` is the paper's 0.15 kg·m² on the paper's arm, the tuning's base.
    """
    config = CONTROLLERS[controller].config()
    out = {}
    for r in SEARCH_SPACES[controller]:
        value = getattr(config, r.key)
        out[r.key] = PAPER_MBAR if r.key == "mbar" and value == "auto" else float(value)
    return out


def tuning_config(
    base: RunConfig, sensing: str, case: Case, controller: str, params: Mapping[str, float]
) -> RunConfig:
    """The run of one parameter set in one case under one sensing preset."""
    gains = {f"controller__{k}": float(v) for k, v in params.items()}
    return base.with_(sensing={"preset": sensing}, **case.changes(),
                      controller__name=controller, **gains)  # fmt: skip


@dataclass(frozen=True)
class Candidate:
    """One parameter set's evaluation.

    Attributes:
        params: The parameter values.
        rms: Mean RMS over joints (rad) per case; ``nan`` for a run without metrics.
        score: The criterion, mean of ``rms`` (rad); ``inf`` when a run has no metrics.
        du_ratio: Largest mean|Δu| / mean|Δu*| over joints and cases.
        clipped: Clipped samples per case (whole run, all joints).
        feasible: Whether every constraint holds.
        why: Why not (``""`` when feasible).
    """

    params: dict[str, float]
    rms: tuple[float, ...]
    score: float
    du_ratio: float
    clipped: tuple[int, ...]
    feasible: bool
    why: str = ""


def judge(
    params: Mapping[str, float],
    outcomes: Sequence[RunOutcome],
    ideal_du: Sequence[Sequence[float]],
    clip_limits: Sequence[int],
    chatter_factor: float = CHATTER_FACTOR,
) -> Candidate:
    """Score a parameter set from its outcomes, one per case.

    Args:
        params: The parameter set.
        outcomes: One run outcome per case.
        ideal_du: Per case, mean|Δu*| per joint (N·m per sample) over the metrics window.
        clip_limits: Per case, the most clipped samples allowed (all joints together).
        chatter_factor: The chattering bound relative to ``ideal_du``.
    """
    clipped = tuple(int(sum(o.saturation)) for o in outcomes)
    if any(o.metrics is None for o in outcomes):
        bad = next(o for o in outcomes if o.metrics is None)
        rms = tuple(math.nan if o.metrics is None else _mean(o.metrics.RMS) for o in outcomes)
        why = "diverged" if bad.diverged else f"error: {bad.text}"
        return Candidate(dict(params), rms, math.inf, math.inf, clipped, False, why)
    rms = tuple(_mean(o.metrics.RMS) for o in outcomes)  # type: ignore[union-attr]
    ratios = [
        du / ref_du if ref_du > 0 else (math.inf if du > 0 else 1.0)
        for o, ref in zip(outcomes, ideal_du, strict=True)
        for du, ref_du in zip(o.metrics.mean_du, ref, strict=True)  # type: ignore[union-attr]
    ]
    du_ratio = max(ratios)
    score = _mean(rms)
    why = []
    if not all(math.isfinite(x) for x in rms) or not math.isfinite(du_ratio):
        why.append("non-finite")
    if du_ratio > chatter_factor:
        why.append(f"chatter {du_ratio:.2f}x")
    if any(c > limit for c, limit in zip(clipped, clip_limits, strict=True)):
        why.append(f"clips {sum(clipped)} samples")
    return Candidate(dict(params), rms, score, du_ratio, clipped, not why, "; ".join(why))


def ideal_du(outcome: RunOutcome) -> list[float]:
    """mean|Δu*| per joint (N·m per sample) over the metrics window of ``outcome``'s run.

    Raises:
        ConfigError: When the run has no result or its friction is not eq. 41's.
    """
    result = outcome.result
    if result is None:
        raise ConfigError(f"tuning: the u* reference run has no result: {outcome.text}")
    try:
        torque = ideal_torque(result)[window_slice(result)]
    except ValueError as exc:
        raise ConfigError(f"tuning: u* cannot be computed for this friction model ({exc})") \
            from None
    return np.abs(np.diff(torque, axis=0)).mean(axis=0).tolist()


def clip_limit(case: Case, period: float) -> int:
    """The most clipped samples allowed in ``case``: :data:`CLIP_FRACTION` of its samples."""
    return int(CLIP_FRACTION * round(case.duration / period))


def _mean(values: Sequence[float]) -> float:
    return float(sum(values) / len(values))


@dataclass(frozen=True)
class TunedController:
    """The tuning of one controller under one sensing.

    Attributes:
        controller: Controller name.
        sensing: Sensing preset.
        params: The chosen parameters (see :func:`choose`).
        feasible: Whether a feasible candidate exists.
        candidates: Every evaluated parameter set, in evaluation order (defaults first).
    """

    controller: str
    sensing: str
    params: dict[str, float]
    feasible: bool
    candidates: tuple[Candidate, ...]

    @property
    def chosen(self) -> Candidate:
        """The chosen candidate."""
        return next(c for c in self.candidates if c.params == self.params)

    def to_json(self) -> dict[str, Any]:
        """Plain dict (``inf``/``nan`` as ``None``)."""
        data = asdict(self)
        data["candidates"] = [_finite(asdict(c)) for c in self.candidates]
        return data

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> TunedController:
        """Rebuild from :meth:`to_json`."""
        def num(x: Any, missing: float) -> float:
            return missing if x is None else float(x)

        cands = tuple(
            Candidate(
                params={k: float(v) for k, v in c["params"].items()},
                rms=tuple(num(x, math.nan) for x in c["rms"]), score=num(c["score"], math.inf),
                du_ratio=num(c["du_ratio"], math.inf), clipped=tuple(c["clipped"]),
                feasible=bool(c["feasible"]), why=c["why"],
            )
            for c in data["candidates"]
        )  # fmt: skip
        return cls(data["controller"], data["sensing"],
                   {k: float(v) for k, v in data["params"].items()}, bool(data["feasible"]),
                   cands)  # fmt: skip


def _finite(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    return value


def choose(controller: str, sensing: str, cands: Sequence[Candidate]) -> TunedController:
    """The feasible candidate with the lowest score (the first on a tie).

    When none is feasible: the one closest to feasible (smallest chattering ratio, then
    fewest clipped samples), flagged ``feasible = False``.
    """
    feasible = [c for c in cands if c.feasible]
    if feasible:
        pick = min(feasible, key=lambda c: c.score)
    else:
        pick = min(cands, key=lambda c: (c.du_ratio, sum(c.clipped)))
    return TunedController(controller, sensing, dict(pick.params), bool(feasible), tuple(cands))


@dataclass
class TuningResult:
    """Every tuned controller of a protocol run.

    Attributes:
        protocol: The protocol.
        config_hash: :func:`config_hash` of the protocol and base configuration.
        tuned: ``tuned[sensing][controller]``.
        wall_time: Seconds the runs took.
        ideal_du: Per tuning case, mean|Δu*| per joint (N·m per sample), the chattering
            reference.
    """

    protocol: TuningProtocol
    config_hash: str
    tuned: dict[str, dict[str, TunedController]] = field(default_factory=dict)
    wall_time: float = 0.0
    ideal_du: list[list[float]] = field(default_factory=list)

    def params(self, sensing: str, controller: str) -> dict[str, float]:
        """The tuned parameters of ``controller`` under ``sensing``.

        Raises:
            ConfigError: When that pair was not tuned.
        """
        try:
            return dict(self.tuned[sensing][controller].params)
        except KeyError:
            raise ConfigError(
                f"no tuned parameters for {controller!r} under sensing {sensing!r}: "
                "run fcc-pin tune with it"
            ) from None


def run_tuning(
    protocol: TuningProtocol,
    base: RunConfig | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    session: Session | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> TuningResult:
    """Run the protocol: every candidate of every controller in every case and sensing.

    Args:
        protocol: What to tune.
        base: The shared configuration (default: the paper's setup).
        workers: Local worker processes (``None``: every core).
        scheduler: A Dask scheduler address instead of local processes.
        session: A run-layer session to reuse instead (its workers, local or Dask).
        progress: ``progress(done, total)`` in runs.

    Returns:
        The :class:`TuningResult`.
    """
    base = default_base_config() if base is None else base
    jobs: list[tuple[str, str, dict[str, float]]] = []  # (sensing, controller, params)
    for sensing in protocol.sensings:
        for controller in protocol.controllers:
            defaults = controller_defaults(controller)
            for params in candidates(controller, protocol.budget, protocol.seed, defaults):
                jobs.append((sensing, controller, params))
    configs = [tuning_config(base, s, case, c, p) for s, c, p in jobs for case in protocol.cases]
    references = [tuning_config(base, "ideal", case, REFERENCE, {}) for case in protocol.cases]
    started = time.perf_counter()
    if session is None:
        with Session(workers, scheduler=scheduler) as own:
            outcomes = own.run(configs, progress=progress)
            reference = own.run(references, keep_results=True)
    else:
        outcomes = session.run(configs, progress=progress)
        reference = session.run(references, keep_results=True)
    ideal = [ideal_du(o) for o in reference]
    limits = [clip_limit(case, float(base.sim.period)) for case in protocol.cases]
    n = len(protocol.cases)
    by_job = [outcomes[k * n : (k + 1) * n] for k in range(len(jobs))]
    result = TuningResult(protocol, config_hash(protocol, base), ideal_du=ideal)
    result.wall_time = time.perf_counter() - started
    for sensing in protocol.sensings:
        mine = [(c, p, o) for (s, c, p), o in zip(jobs, by_job, strict=True) if s == sensing]
        result.tuned[sensing] = {}
        for controller in protocol.controllers:
            cands = [judge(p, o, ideal, limits, protocol.chatter_factor)
                     for c, p, o in mine if c == controller]  # fmt: skip
            result.tuned[sensing][controller] = choose(controller, sensing, cands)
    return result
