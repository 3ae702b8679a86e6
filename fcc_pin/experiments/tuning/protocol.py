"""One tuning protocol for every compared controller, under a named sensing preset.

For each (sensing, controller) the protocol evaluates the same number of parameter
sets — the *budget*: the controller's defaults plus ``budget − 1`` seeded Latin-
hypercube draws over its declared ranges (:mod:`~fcc_pin.experiments.tuning.space`) —
on every tuning case (:mod:`~fcc_pin.experiments.tuning.cases`), so a budget B costs
``B × cases`` runs per controller and sensing. Kept from ``benchmarks/tune_baselines.py``:

- the criterion: the mean over joints and cases of the RMS error over the metrics
  window (the last three reference cycles);
- the constraints: no divergence and mean|Δu| ≤ :data:`CHATTER_FACTOR` × TDC's (TDC at
  the paper's gains, same sensing, same case) on every joint in every case;
- the shared TDE gains fixed at the paper's values (only a controller's own parameters
  are searched) and CTC as an untuned reference.

Changed: the search is an equal-budget Latin hypercube instead of per-controller grids
(and NTSM's two stages), TDC is tuned too (over k1, k2), the runs are on tuning cases
distinct from the paper's evaluation cases, a point may not clip the torque at the
effort limit more often than the TDC reference does in the same case, and everything is
repeated for each sensing preset. All runs go through one call of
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

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning.cases import EVALUATION_CASES, TUNING_CASES, Case, check_cases
from fcc_pin.experiments.tuning.space import SEARCH_SPACES, candidates, check_budget, search_space
from fcc_pin.presets import SENSING_PRESETS
from fcc_pin.runs import RunOutcome, Session

__all__ = [
    "CHATTER_FACTOR",
    "DEFAULT_BUDGET",
    "PROTOCOL_VERSION",
    "REFERENCE",
    "TUNED_CONTROLLERS",
    "Candidate",
    "TunedController",
    "TuningProtocol",
    "TuningResult",
    "judge",
    "run_tuning",
    "tuning_config",
]

PROTOCOL_VERSION = 1
"""Bumped whenever the protocol's rules change (a cached result then is stale)."""

CHATTER_FACTOR = 2.0
"""Allowed mean|Δu| relative to the TDC reference's, per joint and case."""

DEFAULT_BUDGET = 20
"""Parameter sets per (controller, sensing) of ``fcc-pin tune``."""

TUNED_CONTROLLERS: tuple[str, ...] = ("tdc", "ntsm", "fcc", "ivf", "fls")
"""The compared controllers (CTC is the untuned reference)."""

REFERENCE = "tdc"
"""The chattering and clipping reference: this controller at its defaults (paper's gains)."""


@dataclass(frozen=True)
class TuningProtocol:
    """What a tuning run does; validated on construction.

    Attributes:
        budget: Parameter sets per (controller, sensing), ≥ 1.
        sensings: Sensing presets (:data:`fcc_pin.presets.SENSING_PRESETS`) to tune under.
        controllers: Controllers to tune (keys of the search spaces).
        cases: Tuning cases.
        evaluation: The evaluation cases the tuning cases must differ from.
        chatter_factor: The chattering bound relative to the reference.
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
        """Simulations of the whole protocol (the TDC reference shares TDC's defaults)."""
        per_sensing = len(self.controllers) * self.budget + (REFERENCE not in self.controllers)
        return len(self.sensings) * per_sensing * len(self.cases)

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
    """The default value of every searched parameter of ``controller``."""
    config = CONTROLLERS[controller].config()
    return {r.key: float(getattr(config, r.key)) for r in search_space(controller)}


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
        du_ratio: Largest mean|Δu| ratio to the reference over joints and cases.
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
    reference: Sequence[RunOutcome],
    chatter_factor: float = CHATTER_FACTOR,
) -> Candidate:
    """Score a parameter set from its outcomes, one per case, against the reference's.

    Raises:
        ConfigError: When the reference itself has no metrics in a case.
    """
    for o in reference:
        if o.metrics is None:
            raise ConfigError(f"tuning reference {REFERENCE} has no metrics: {o.text}")
    clipped = tuple(int(sum(o.saturation)) for o in outcomes)
    if any(o.metrics is None for o in outcomes):
        bad = next(o for o in outcomes if o.metrics is None)
        rms = tuple(math.nan if o.metrics is None else _mean(o.metrics.RMS) for o in outcomes)
        why = "diverged" if bad.diverged else f"error: {bad.text}"
        return Candidate(dict(params), rms, math.inf, math.inf, clipped, False, why)
    rms = tuple(_mean(o.metrics.RMS) for o in outcomes)  # type: ignore[union-attr]
    ratios = [
        du / ref_du if ref_du > 0 else (math.inf if du > 0 else 1.0)
        for o, r in zip(outcomes, reference, strict=True)
        for du, ref_du in zip(o.metrics.mean_du, r.metrics.mean_du, strict=True)  # type: ignore[union-attr]
    ]
    du_ratio = max(ratios)
    score = _mean(rms)
    why = []
    if not all(math.isfinite(x) for x in rms) or not math.isfinite(du_ratio):
        why.append("non-finite")
    if du_ratio > chatter_factor:
        why.append(f"chatter {du_ratio:.2f}x")
    ref_clipped = [int(sum(r.saturation)) for r in reference]
    if any(c > rc for c, rc in zip(clipped, ref_clipped, strict=True)):
        why.append(f"clips {sum(clipped)} samples")
    return Candidate(dict(params), rms, score, du_ratio, clipped, not why, "; ".join(why))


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
    """

    protocol: TuningProtocol
    config_hash: str
    tuned: dict[str, dict[str, TunedController]] = field(default_factory=dict)
    wall_time: float = 0.0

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
        if REFERENCE not in protocol.controllers:
            jobs.append((sensing, REFERENCE, controller_defaults(REFERENCE)))
        for controller in protocol.controllers:
            defaults = controller_defaults(controller)
            for params in candidates(controller, protocol.budget, protocol.seed, defaults):
                jobs.append((sensing, controller, params))
    configs = [tuning_config(base, s, case, c, p) for s, c, p in jobs for case in protocol.cases]
    started = time.perf_counter()
    if session is None:
        with Session(workers, scheduler=scheduler) as own:
            outcomes = own.run(configs, progress=progress)
    else:
        outcomes = session.run(configs, progress=progress)
    n = len(protocol.cases)
    by_job = [outcomes[k * n : (k + 1) * n] for k in range(len(jobs))]
    result = TuningResult(protocol, config_hash(protocol, base))
    result.wall_time = time.perf_counter() - started
    for sensing in protocol.sensings:
        mine = [(c, p, o) for (s, c, p), o in zip(jobs, by_job, strict=True) if s == sensing]
        ref_defaults = controller_defaults(REFERENCE)
        reference = next(o for c, p, o in mine if c == REFERENCE and p == ref_defaults)
        result.tuned[sensing] = {}
        for controller in protocol.controllers:
            cands = [judge(p, o, reference, protocol.chatter_factor)
                     for c, p, o in mine if c == controller]  # fmt: skip
            result.tuned[sensing][controller] = choose(controller, sensing, cands)
    return result
