"""One tuning protocol for every compared controller, under a named sensing preset.

For each (sensing, controller) the protocol evaluates the same number of parameter
sets — the *budget*: the controller's defaults and seeded Latin-hypercube draws over
its declared ranges, then rounds of draws around the best set so far
(:mod:`~fcc_pin.experiments.tuning.space`) — on every tuning case
(:mod:`~fcc_pin.experiments.tuning.cases`), so a budget B costs ``B × cases`` runs per
controller and sensing, plus one reference run per case. The rules (version
:data:`PROTOCOL_VERSION`):

- the criterion: the geometric mean over cases and joints of the RMS error over the
  metrics window (the last three reference cycles), each divided by the RMS of TDC at
  the paper's gains under ideal sensing on the same case and joint
  (:func:`~fcc_pin.experiments.tuning.bounds.normalised_score`): every case weighs the
  same. Version 1 averaged raw RMS, so the case with the largest errors chose alone —
  significant friction under ideal sensing (4–7 × the frictionless RMS), the
  frictionless case under realistic sensing, where the loops at the paper's M̄ clip
  (0.019–0.084 rad against 0.003–0.024 with friction);
- chattering: on every joint in every case, mean|Δu| over the metrics window ≤
  :data:`CHATTER_FACTOR` × (mean|Δu*| + M̄·mean|ã|)
  (:func:`~fcc_pin.experiments.tuning.bounds.du_bound`): u* the torque that tracks the
  case's reference exactly (inverse dynamics plus eq. 41's friction at the desired
  velocity), ã the error of the sensed TDE acceleration (0 under ideal sensing, ≈ 13
  rad/s² mean under realistic sensing), M̄ the candidate's own. The same bound for
  every controller and both sensings;
- clipping: at most :data:`~fcc_pin.experiments.tuning.bounds.CLIP_FRACTION` of a
  case's samples (all joints together) clipped at the effort limit over the whole run;
- no divergence; M̄ searched by every law and k1, k2 by every law that has them, each
  over one range (:mod:`~fcc_pin.experiments.tuning.space` says why); CTC an untuned
  reference.

Version 1 bounded mean|Δu| by 2 × that of TDC at the paper's gains in the same case and
sensing, and clipping by that TDC's clipped samples. That reference is not neutral:
without friction TDC's mean|Δu| is within 10 % of u*'s, so the bound there was ≈ 2.2 ×
u*'s against 3.6–4.7 × with friction, and FCC had 1 feasible candidate of 20; under
realistic sensing TDC at M̄ = 0.15 kg·m² is itself unstable near θ = (0, 0) (see
:mod:`~fcc_pin.experiments.tuning.delay`) and clips, so "2 × TDC" and "no more clipping
than TDC" measured against a broken loop, and no FCC or IVF candidate was feasible.
Under realistic sensing the read-out noise alone moves any TDE law's torque by
M̄·mean|ã| ≈ 13.4 N·m per sample per kg·m² of M̄ (2.0 N·m at M̄ = 0.15), 10–25 × the
mean|Δu*| of the frictionless case: a bound on Δu that ignores it leaves no TDE law
feasible there; the bound counts it with the candidate's own M̄.

Version 1's one-shot hypercube of 20 points left FCC and IVF with no feasible point
under realistic sensing; with M̄, k1 and k2 searched too, the stable window is a corner
of the box (small M̄, k1, k2 and, for FCC, a small η), which the refining rounds walk
into. Kept from version 1: an equal budget
for everyone, TDC tuned too, tuning cases distinct from the paper's evaluation cases,
everything repeated for each sensing preset, all runs through one
:class:`~fcc_pin.runs.Session` (local processes or Dask).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from contextlib import nullcontext
from dataclasses import asdict, dataclass, field
from typing import Any

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning.bounds import (
    CLIP_FRACTION,
    CaseReference,
    case_reference,
    du_bound,
    normalised_score,
    sensing_noise,
)
from fcc_pin.experiments.tuning.cases import EVALUATION_CASES, TUNING_CASES, Case, check_cases
from fcc_pin.experiments.tuning.space import (
    SEARCH_SPACES,
    candidates,
    check_budget,
    local_candidates,
    search_space,
    stage_sizes,
)
from fcc_pin.loop.simulation import PAPER_MBAR
from fcc_pin.presets import SENSING_PRESETS
from fcc_pin.runs import RunOutcome, Session
from fcc_pin.runs.estimate import announce_runs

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
    "case_references",
    "clip_limit",
    "judge",
    "priced_configs",
    "run_tuning",
    "tuning_config",
]

PROTOCOL_VERSION = 2
"""Bumped whenever the protocol's rules change (a cached result then is stale)."""

CHATTER_FACTOR = 3.0
"""Allowed mean|Δu| relative to mean|Δu*| + M̄·mean|ã|, per joint and case."""

DEFAULT_BUDGET = 40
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
        chatter_factor: The chattering bound relative to mean|Δu*| + M̄·mean|ã|.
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
    for r in search_space(controller):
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
        score: The criterion (dimensionless): the geometric mean over cases and joints
            of RMS / the case's reference RMS; ``inf`` when a run has no metrics.
        du_ratio: Largest mean|Δu| / (mean|Δu*| + M̄·mean|ã|) over joints and cases.
        clipped: Clipped samples per case (whole run, all joints).
        feasible: Whether every constraint holds.
        why: Why not (``""`` when feasible).
        violation: How far over its bounds: the largest of mean|Δu| / bound and clipped
            samples / allowed over joints and cases (≤ 1 when both constraints hold;
            ``inf`` for a run without metrics).
    """

    params: dict[str, float]
    rms: tuple[float, ...]
    score: float
    du_ratio: float
    clipped: tuple[int, ...]
    feasible: bool
    why: str = ""
    violation: float = math.inf


def judge(
    params: Mapping[str, float],
    outcomes: Sequence[RunOutcome],
    references: Sequence[CaseReference],
    sensing: str,
    chatter_factor: float = CHATTER_FACTOR,
    floors: Sequence[float | Sequence[float]] | None = None,
) -> Candidate:
    """Score a parameter set from its outcomes, one per case.

    Args:
        params: The parameter set (its ``mbar``, kg·m², sets the noise floor of the
            chattering bound; the paper's 0.15 when absent).
        outcomes: One run outcome per case.
        references: One :class:`~fcc_pin.experiments.tuning.bounds.CaseReference` per
            case.
        sensing: The sensing preset the outcomes ran under.
        chatter_factor: The factor of :func:`~fcc_pin.experiments.tuning.bounds.du_bound`.
        floors: Per case, the M̄ (kg·m², scalar or per joint) of its noise floor when it
            is not ``params["mbar"]``: the M̄ the run really used (a benchmark arm whose
            M̄ is a fraction of its own inertia) or, for a law without M̄, the arm's own.
    """
    clipped = tuple(int(sum(o.saturation)) for o in outcomes)
    if any(o.metrics is None for o in outcomes):
        bad = next(o for o in outcomes if o.metrics is None)
        rms = tuple(math.nan if o.metrics is None else _mean(o.metrics.RMS) for o in outcomes)
        why = "diverged" if bad.diverged else f"error: {bad.text}"
        return Candidate(dict(params), rms, math.inf, math.inf, clipped, False, why)
    if floors is None:
        floors = [float(params.get("mbar", PAPER_MBAR))] * len(outcomes)
    ratios = [
        du / (bound / chatter_factor) if bound > 0 else (math.inf if du > 0 else 1.0)
        for o, ref, mbar in zip(outcomes, references, floors, strict=True)
        for du, bound in zip(o.metrics.mean_du,  # type: ignore[union-attr]
                             du_bound(ref, sensing, mbar, chatter_factor), strict=True)
    ]  # fmt: skip
    du_ratio = max(ratios)
    rms = tuple(_mean(o.metrics.RMS) for o in outcomes)  # type: ignore[union-attr]
    score = normalised_score([o.metrics.RMS for o in outcomes], references)  # type: ignore[union-attr]
    why = []
    if not math.isfinite(score) or not math.isfinite(du_ratio):
        why.append("non-finite")
    if du_ratio > chatter_factor:
        why.append(f"chatter {du_ratio:.2f}x")
    if any(c > ref.clip_limit for c, ref in zip(clipped, references, strict=True)):
        why.append(f"clips {sum(clipped)} samples")
    over = [c / ref.clip_limit if ref.clip_limit > 0 else (math.inf if c else 0.0)
            for c, ref in zip(clipped, references, strict=True)]  # fmt: skip
    violation = max(du_ratio / chatter_factor, *over)
    return Candidate(dict(params), rms, score, du_ratio, clipped, not why, "; ".join(why),
                     violation)  # fmt: skip


def clip_limit(case: Case, period: float) -> int:
    """The most clipped samples allowed in ``case``: :data:`CLIP_FRACTION` of its samples."""
    return int(CLIP_FRACTION * round(case.duration / period))


def case_references(
    protocol: TuningProtocol, base: RunConfig, outcomes: Sequence[RunOutcome]
) -> list[CaseReference]:
    """One :class:`CaseReference` per tuning case from its reference run (kept result)."""
    period = float(base.sim.period)
    return [
        case_reference(
            outcome,
            {s: sensing_noise(tuning_config(base, s, case, REFERENCE, {}))
             for s in protocol.sensings},
            clip_limit(case, period),
        )
        for case, outcome in zip(protocol.cases, outcomes, strict=True)
    ]  # fmt: skip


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
                violation=num(c.get("violation"), math.inf),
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

    When none is feasible: the one closest to feasible (smallest
    :attr:`Candidate.violation`, then score), flagged ``feasible = False``.
    """
    feasible = [c for c in cands if c.feasible]
    if feasible:
        pick = min(feasible, key=lambda c: c.score)
    else:
        pick = min(cands, key=lambda c: (c.violation, c.score))
    return TunedController(controller, sensing, dict(pick.params), bool(feasible), tuple(cands))


@dataclass
class TuningResult:
    """Every tuned controller of a protocol run.

    Attributes:
        protocol: The protocol.
        config_hash: :func:`config_hash` of the protocol and base configuration.
        tuned: ``tuned[sensing][controller]``.
        wall_time: Seconds the runs took.
        references: Per tuning case, what its candidates were measured against.
    """

    protocol: TuningProtocol
    config_hash: str
    tuned: dict[str, dict[str, TunedController]] = field(default_factory=dict)
    wall_time: float = 0.0
    references: list[CaseReference] = field(default_factory=list)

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
    first, *rounds = stage_sizes(protocol.budget)
    ref_configs = [tuning_config(base, "ideal", case, REFERENCE, {}) for case in protocol.cases]
    total = protocol.n_runs()
    done = [0]

    def tick(k: int, _n: int) -> None:
        if progress is not None:
            progress(done[0] + k, total)

    started = time.perf_counter()
    owner = Session(workers, scheduler=scheduler) if session is None else nullcontext(session)
    stage1 = {
        (s, c): candidates(c, first, protocol.seed, controller_defaults(c))
        for s in protocol.sensings for c in protocol.controllers
    }  # fmt: skip
    with owner as runner:
        announce_runs("tune", priced_configs(protocol, base, stage1), runner)
        outcomes = runner.run(ref_configs, keep_results=True, progress=tick)
        done[0] += len(ref_configs)
        references = case_references(protocol, base, outcomes)
        judged = _run_stage(protocol, base, runner, stage1, references, tick, done)
        for i, size in enumerate(rounds):
            local = {
                (s, c): local_candidates(c, size, protocol.seed + 1 + i,
                                         choose(c, s, judged[(s, c)]).params)
                for s in protocol.sensings for c in protocol.controllers
            }  # fmt: skip
            more = _run_stage(protocol, base, runner, local, references, tick, done)
            judged = {key: [*judged[key], *more[key]] for key in judged}
    result = TuningResult(protocol, config_hash(protocol, base), references=references)
    result.wall_time = time.perf_counter() - started
    for sensing in protocol.sensings:
        result.tuned[sensing] = {
            c: choose(c, sensing, judged[(sensing, c)]) for c in protocol.controllers
        }
    return result


def priced_configs(
    protocol: TuningProtocol,
    base: RunConfig,
    stage1: Mapping[tuple[str, str], Sequence[dict[str, float]]] | None = None,
) -> list[RunConfig]:
    """The :meth:`TuningProtocol.n_runs` runs of a tuning, for its time estimate.

    The reference runs and the first stage's are known before anything runs; the
    refining rounds' candidates depend on them, and each is priced as one of the first
    stage's runs (same cases, the same controller: the same cost).

    Args:
        protocol: What to tune.
        base: The shared configuration.
        stage1: The first stage's parameter sets (``None``: drawn as :func:`run_tuning`
            draws them).
    """
    first = stage_sizes(protocol.budget)[0]
    if stage1 is None:
        stage1 = {
            (s, c): candidates(c, first, protocol.seed, controller_defaults(c))
            for s in protocol.sensings for c in protocol.controllers
        }  # fmt: skip
    known = [tuning_config(base, "ideal", case, REFERENCE, {}) for case in protocol.cases]
    staged = [tuning_config(base, s, case, c, p)
              for (s, c), ps in stage1.items() for p in ps for case in protocol.cases]  # fmt: skip
    later = max(0, protocol.n_runs() - len(known) - len(staged))
    return known + staged + [staged[i % len(staged)] for i in range(later if staged else 0)]


def _run_stage(
    protocol: TuningProtocol,
    base: RunConfig,
    runner: Session,
    sets: Mapping[tuple[str, str], Sequence[dict[str, float]]],
    references: Sequence[CaseReference],
    tick: Callable[[int, int], None],
    done: list[int],
) -> dict[tuple[str, str], list[Candidate]]:
    """Run every parameter set of ``sets[(sensing, controller)]`` in every case; judge."""
    jobs = [(s, c, p) for (s, c), ps in sets.items() for p in ps]
    configs = [tuning_config(base, s, case, c, p) for s, c, p in jobs for case in protocol.cases]
    outcomes = runner.run(configs, progress=tick) if configs else []
    done[0] += len(configs)
    n = len(protocol.cases)
    out: dict[tuple[str, str], list[Candidate]] = {key: [] for key in sets}
    for k, (s, c, p) in enumerate(jobs):
        out[(s, c)].append(judge(p, outcomes[k * n : (k + 1) * n], references, s,
                                 protocol.chatter_factor))  # fmt: skip
    return out
