"""Simulated stability: the instability criterion and the batch evaluator of candidates.

**Criterion** (the same for every quantity and both controllers). A run is *unstable*
when, within the run,

1. it diverged (non-finite state or |q̇| > ``sim.max_velocity``:
   :class:`~fcc_pin.errors.SimulationDivergedError`), or
2. a torque was clipped at the effort limit inside the metrics window (the last half of
   the run, so the start-up transient does not count), or
3. it chatters: on some joint the torque rate mean|Δu|/L (N·m/s) over the window exceeds
   :data:`CHATTER_LIMIT` × that of the *reference run* — TDC with the given config.

Dividing mean|Δu| by L makes the chattering measure comparable across control periods
(a smooth torque has |Δu| ∝ L). Every test grows with the amplitude of an unstable
mode, so the verdict is monotone in the swept quantity as long as instability is; an
unstable mode that grows too slowly to reach any threshold within the run is called
stable, so the simulated boundary approaches the asymptotic one from above as the run
lengthens (measured in ``docs/stability.md``). When the reference run is itself
unstable by 1–2, test 3 is switched off (and the settings say so).

Sub-steps: when L changes the plant's step h = L/``substeps`` is *kept* at its
configured value (``substeps = round(L/h)``, at least 1), so that every candidate
integrates the same continuous plant equally accurately and only the sampling changes.
"""

from __future__ import annotations

import contextlib
import os
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig, config_hash
from fcc_pin.errors import ConfigError, FccPinWarning
from fcc_pin.experiments.instability import CHATTER_LIMIT
from fcc_pin.experiments.stability.bisection import Search
from fcc_pin.runs import RunOutcome, Session

__all__ = ["CHATTER_LIMIT", "Evaluator", "Point", "classify", "point_config", "torque_rate"]


@dataclass(frozen=True)
class Point:
    """One candidate run: a controller and the swept values that differ from nominal.

    Attributes:
        controller: ``"tdc"`` or ``"fcc"``.
        period: Control period L (s), or ``None`` for the nominal one.
        delay: Measurement delay (samples), or ``None``.
        mbar_scale: Factor c on the resolved M̄, or ``None``.
        eta: FCC's adaptation rate η (1/s²), or ``None``.
        s_max: FCC's outermost set centre (rad/s), or ``None``.
    """

    controller: str
    period: float | None = None
    delay: int | None = None
    mbar_scale: float | None = None
    eta: float | None = None
    s_max: float | None = None


def point_config(bases: Mapping[str, RunConfig], point: Point, fixed_step: bool) -> RunConfig:
    """The config of ``point`` from the controllers' nominal configs.

    Args:
        bases: ``"tdc"``/``"fcc"`` → the nominal config (resolved M̄, as a per-joint
            vector, and reference).
        point: The candidate.
        fixed_step: Keep h = L/substeps when L changes (else keep ``substeps``).

    Raises:
        ConfigError: For a candidate value no config accepts.
    """
    base = bases[point.controller]
    changes: dict[str, Any] = {}
    if point.period is not None:
        if fixed_step:
            h = float(base.sim.period) / int(base.sim.substeps)
            changes["sim__substeps"] = max(1, int(round(point.period / h)))
        changes["sim__period"] = float(point.period)
    if point.delay is not None:
        changes["sensing__delay"] = int(point.delay)
    if point.mbar_scale is not None:
        mbar = base.controller.mbar  # type: ignore[attr-defined]
        changes["controller__mbar"] = [float(point.mbar_scale) * float(v) for v in mbar]
    if point.eta is not None:
        changes["controller__eta"] = float(point.eta)
    if point.s_max is not None:
        changes["controller__s_max"] = float(point.s_max)
    return base.with_(**changes)


def torque_rate(outcome: RunOutcome, period: float) -> np.ndarray | None:
    """mean|Δu|/L per joint over the window (N·m/s), ``None`` without metrics."""
    if outcome.metrics is None:
        return None
    return np.asarray(outcome.metrics.mean_du, dtype=float) / float(period)


def classify(
    outcome: RunOutcome, period: float, reference_rate: np.ndarray | None
) -> tuple[bool, str]:
    """(stable, reason) of one run by the module's criterion.

    Args:
        outcome: The run.
        period: Its control period L (s).
        reference_rate: The reference run's :func:`torque_rate`, ``None`` to skip test 3.

    Returns:
        ``(True, "stable")`` or ``(False, "diverged" | "saturates" | "chatters")``.

    Raises:
        ConfigError: For a run that failed for another reason (bad config, dead worker).
    """
    if outcome.status == "error":
        raise ConfigError(f"stability: a run failed: {outcome.error.splitlines()[0]}")
    if outcome.diverged:
        return False, "diverged"
    if any(int(s) > 0 for s in outcome.window_saturation):
        return False, "saturates"
    rate = torque_rate(outcome, period)
    if reference_rate is not None and rate is not None:
        ratio = rate / np.maximum(reference_rate, 1e-300)
        if np.nanmax(ratio) > CHATTER_LIMIT:
            return False, "chatters"
    return True, "stable"


class Evaluator:
    """Runs candidate points on one run-layer session and classifies them, with a cache.

    Args:
        bases: ``"tdc"``/``"fcc"`` → nominal config.
        fixed_step: See :func:`point_config`.
        workers: Worker processes of the :class:`~fcc_pin.runs.Session` (``None``: one
            per core; 1: this process).
        progress: Called with one-line messages.
    """

    def __init__(
        self,
        bases: Mapping[str, RunConfig],
        fixed_step: bool = True,
        workers: int | None = None,
        progress: Callable[[str], None] | None = None,
    ) -> None:
        self.bases = dict(bases)
        self.fixed_step = fixed_step
        self.workers = workers
        self.progress = progress
        self.outcomes: dict[str, tuple[RunOutcome, float]] = {}
        self.reference_rate: np.ndarray | None = None
        self.chatter_test = True
        self.runs = 0
        self.simulated_seconds = 0.0
        self.loop_seconds = 0.0
        self._session: Session | None = None  # one for every round (start-up ~1.5 s/worker)

    def _run(self, configs: list[RunConfig]) -> None:
        todo: dict[str, RunConfig] = {}
        for config in configs:
            key = config_hash(config)
            if key not in self.outcomes:
                todo[key] = config
        if not todo:
            return
        with quiet_runs():  # the workers start inside it and inherit its filter
            if self._session is None:
                self._session = Session(self.workers)
            outcomes = self._session.run(list(todo.values()))
        for (key, config), outcome in zip(todo.items(), outcomes, strict=True):
            self.outcomes[key] = (outcome, float(config.sim.period))
            self.runs += 1
            self.simulated_seconds += float(config.sim.duration)
            self.loop_seconds += float(outcome.wall_time)

    def close(self) -> None:
        """Close the session (the evaluator can still be used: it starts a new one)."""
        if self._session is not None:
            self._session.close(cancel=True)
            self._session = None

    def _ensure_reference(self, extra: list[RunConfig]) -> None:
        if self.reference_rate is not None or not self.chatter_test:
            return
        reference = self.bases["tdc"]
        self._run([reference, *extra])
        outcome, period = self.outcomes[config_hash(reference)]
        ok, _ = classify(outcome, period, None)
        if ok:
            self.reference_rate = torque_rate(outcome, period)
        else:
            self.chatter_test = False

    def verdicts(self, points: list[Point]) -> list[tuple[bool, str]]:
        """(stable, reason) of each point, running what is not cached in one batch."""
        configs = [point_config(self.bases, p, self.fixed_step) for p in points]
        self._ensure_reference(configs)
        self._run(configs)
        out = []
        for config in configs:
            outcome, period = self.outcomes[config_hash(config)]
            out.append(classify(outcome, period, self.reference_rate))
        return out

    def __call__(self, points: list[tuple[Search, float]]) -> list[bool]:
        """The batch predicate of :func:`~.bisection.run_searches` (payload → Point)."""
        made = [search.payload(x) for search, x in points]
        verdicts = self.verdicts(made)
        if self.progress is not None:
            unstable = sum(not ok for ok, _ in verdicts)
            self.progress(f"  {len(made)} candidates: {unstable} unstable")
        return [ok for ok, _ in verdicts]

    def settings(self) -> dict[str, Any]:
        """The criterion and the run count, for the JSON output."""
        return {
            "criterion": (
                "unstable if the run diverged, or clipped a torque at the effort limit in "
                "the metrics window (last half of the run), or "
                + (
                    f"its mean|Δu|/L exceeded {CHATTER_LIMIT:g}× the nominal TDC run's on a joint"
                    if self.chatter_test
                    else "(chatter test off: the nominal TDC run is itself unstable)"
                )
            ),
            "chatter_limit": CHATTER_LIMIT if self.chatter_test else None,
            "reference_torque_rate": None
            if self.reference_rate is None
            else [float(x) for x in self.reference_rate],
            "runs": self.runs,
            "simulated_seconds": self.simulated_seconds,
            "loop_seconds": self.loop_seconds,
            "substeps": "h kept" if self.fixed_step else "substeps kept",
        }


QUIET_PREFIXES: tuple[str, ...] = ("controller.mbar", "plant.integrator", "reference adjusted")
"""Starts of the warnings a candidate run may give (see :func:`quiet_runs`)."""


@contextlib.contextmanager
def quiet_runs() -> Iterator[None]:
    """Silence :class:`FccPinWarning` of the candidate runs, here and in spawned workers.

    Off-nominal candidates warn by design (an M̄ beyond eq. 12 …); the nominal config's
    own warnings are shown once, when it is resolved. Spawned workers read the filter
    from ``PYTHONWARNINGS`` (restored afterwards), where a category of ours cannot be
    named (it is not importable at interpreter start-up): the rules match the starts of
    the loop's warning messages instead.
    """
    rule = ",".join(f"ignore:{start}" for start in QUIET_PREFIXES)
    old = os.environ.get("PYTHONWARNINGS")
    os.environ["PYTHONWARNINGS"] = f"{old},{rule}" if old else rule
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FccPinWarning)
            yield
    finally:
        if old is None:
            os.environ.pop("PYTHONWARNINGS", None)
        else:
            os.environ["PYTHONWARNINGS"] = old
