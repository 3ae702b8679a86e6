"""The :class:`Findings` of a reproduction: what the report shows, computed, not rendered.

:func:`~fcc_pin.experiments.analysis.analyse` builds one from the runs; the report
(:mod:`fcc_pin.report`) renders it into figures, Markdown and HTML and computes nothing.
A finding is either a number (arrays per joint, in the units named on each field) or a
sentence whose every number was computed here; verdicts are ``True``/``False``, or
``None`` when the runs needed to test them were not made.

This module is the report's one window on the experiments: besides the finding types it
names the typed results a :class:`Findings` carries (:class:`Reproduction`,
:class:`Transients`, :class:`Studies`, …, for the figures' time series and the tables'
per-run metrics) and the published numbers and fixed definitions rendered next to ours.
The figures of the other commands find their inputs here too: the stability analysis's
(η, L) :class:`Region` and a sweep's :class:`SweepFindings` (its points with the seeds
aggregated, computed by :func:`~fcc_pin.experiments.sweep.aggregate.sweep_findings`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fcc_pin.experiments.metrics import Metrics, window_slice
from fcc_pin.experiments.paper import PAPER, SCENARIOS, VARIANTS
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.experiments.robustness import Robustness
from fcc_pin.experiments.stability.region import Region
from fcc_pin.experiments.studies import Studies
from fcc_pin.experiments.studies.common import N_JOINTS, PAPER_IMPROVEMENT, SCENARIO_LEVELS
from fcc_pin.experiments.studies.study import Study
from fcc_pin.experiments.substep_check import SubstepCheck
from fcc_pin.experiments.sweep.aggregate import SweepFindings
from fcc_pin.experiments.tde_error import TdeError
from fcc_pin.experiments.transient import (
    BAND_RAD,
    CONVERGENCE_FRACTION,
    OFFSET_RAD,
    Transients,
)

if TYPE_CHECKING:
    from fcc_pin.model.check import ModelCheckReport

__all__ = [
    "BAND_RAD",
    "CONVERGENCE_FRACTION",
    "N_JOINTS",
    "OFFSET_RAD",
    "PAPER",
    "PAPER_IMPROVEMENT",
    "PAPER_SAMPLES",
    "PAPER_TRIO",
    "PEAK_LIMIT",
    "SCENARIOS",
    "SCENARIO_LEVELS",
    "SMOOTH_TV_LIMIT",
    "VARIANTS",
    "CLOSE_PP",
    "Claim",
    "ClaimSentence",
    "Criterion",
    "Findings",
    "InputSmoothness",
    "Metrics",
    "PaperNumber",
    "Reproduction",
    "Robustness",
    "Studies",
    "Study",
    "SubstepCheck",
    "TdeError",
    "TdeFigure",
    "TdeStatistics",
    "Transients",
    "VarArgument",
    "VarReading",
    "FairVerdict",
    "FairVerdicts",
    "claim_sentences",
    "window_slice",
    # the typed results of fcc-pin stability and fcc-pin sweep that their figures draw
    "Region",
    "SweepFindings",
]

PAPER_TRIO: tuple[str, ...] = ("tdc", "ntsm", "fcc")
"""The controllers the paper compares."""

SMOOTH_TV_LIMIT = 2.0
"""An input is smooth (no jitter) when its total variation is ≤ this × the ideal torque's."""

PEAK_LIMIT = 1.1
"""An input is constrained when max|u| ≤ this × the ideal torque's and nothing is clipped."""

CLOSE_PP = 5.0
"""A published percentage is reproduced when ours is within this many percentage points."""

PAPER_SAMPLES = 20_000
"""The paper's sample count (§4.4), an upper bound on the samples of its metrics window."""


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims, checked.

    Attributes:
        claim: The claim in our words (with our definition where the paper gives none).
        where: The paper's section, e.g. ``"4.3"``.
        quote: The paper's words.
        measured: What we measured, a sentence computed from the data.
        holds: The verdict; ``None`` when not testable with the runs made.
    """

    claim: str
    where: str
    quote: str
    measured: str
    holds: bool | None


@dataclass(frozen=True)
class ClaimSentence:
    """One quoted sentence of the paper: the unit the report counts claims in.

    Consecutive :class:`Claim` rows with the same section and quote are the sub-parts
    of one sentence (e.g. one row per joint or per start).

    Attributes:
        number: Its position in the claims table, from 1.
        where: The paper's section.
        quote: The paper's words.
        parts: Its sub-parts, in table order.
    """

    number: int
    where: str
    quote: str
    parts: tuple[Claim, ...]

    @property
    def holds(self) -> bool | None:
        """``None`` when no sub-part could be tested, else whether every tested one holds."""
        tested = [c.holds for c in self.parts if c.holds is not None]
        return all(tested) if tested else None


def claim_sentences(claims: tuple[Claim, ...]) -> tuple[ClaimSentence, ...]:
    """Group consecutive rows with the same section and quote into numbered sentences."""
    groups: list[list[Claim]] = []
    for c in claims:
        if groups and (groups[-1][0].where, groups[-1][0].quote) == (c.where, c.quote):
            groups[-1].append(c)
        else:
            groups.append([c])
    return tuple(
        ClaimSentence(i + 1, g[0].where, g[0].quote, tuple(g)) for i, g in enumerate(groups)
    )


@dataclass(frozen=True)
class FairVerdict:
    """One controller-comparison claim judged under each verdict condition.

    Attributes:
        number: Its row in the claims table (``"13"``, ``"7b"``).
        where: The paper's section.
        claim: The claim in our words (the claims table's).
        holds: The verdict per condition (:attr:`FairVerdicts.conditions` order).
        measured: What was measured per condition (the claims table's text).
    """

    number: str
    where: str
    claim: str
    holds: tuple[bool | None, ...]
    measured: tuple[str, ...]

    def change(self, conditions: tuple[str, ...]) -> str:
        """``"none"``, ``"tuning"``, ``"sensing"`` or ``"tuning and sensing"``.

        Tuning: the verdict with the paper's parameters differs from the one with equal
        tuning under ideal sensing; sensing: equal tuning's verdict differs between ideal
        and realistic sensing. A verdict that could not be tested changes nothing.
        """
        by = dict(zip(conditions, self.holds, strict=True))

        def differ(a: str, b: str) -> bool:
            return by.get(a) is not None and by.get(b) is not None and by[a] != by[b]

        parts = [w for w, (a, b) in (("tuning", ("paper", "tuned-ideal")),
                                     ("sensing", ("tuned-ideal", "tuned-realistic")))
                 if differ(a, b)]  # fmt: skip
        return " and ".join(parts) or "none"


@dataclass(frozen=True)
class FairVerdicts:
    """The three verdicts of every controller-comparison claim and what they rest on.

    Attributes:
        conditions: The condition keys (``paper``, ``tuned-ideal``, ``tuned-realistic``).
        labels: Their labels, same order.
        rows: One :class:`FairVerdict` per claim, in the claims table's order.
        parameters: ``(condition, controller, parameters, note)`` per evaluated
            controller; ``note`` holds the tuning's feasibility and scores (``{}`` for
            the paper's condition).
        runs: ``(condition, scenario, controller, mean RMS (rad) or None, mean|Δu| per
            joint (N·m per sample), clipped samples, status)`` of the runs from the
            reference start.
        protocol: The tuning protocol's rules and per-case references (plain data).
        delay: The delayed TDE loop at the paper's M̄ (plain data) or ``None``.
        config_hash: The tuning's configuration hash.
    """

    conditions: tuple[str, ...]
    labels: tuple[str, ...]
    rows: tuple[FairVerdict, ...]
    parameters: tuple[tuple[str, str, dict[str, float], dict[str, Any]], ...]
    runs: tuple[tuple[str, str, str, float | None, tuple[float, ...], int, str], ...]
    protocol: dict[str, Any]
    delay: dict[str, Any] | None
    config_hash: str

    def changed(self) -> tuple[FairVerdict, ...]:
        """The rows whose verdict changes with tuning or sensing."""
        return tuple(r for r in self.rows if r.change(self.conditions) != "none")


@dataclass(frozen=True)
class Criterion:
    """One of our own reproduction criteria (not a claim of the paper), checked.

    Attributes:
        criterion: What we require.
        measured: What we measured, a sentence computed from the data.
        holds: The verdict; ``None`` when not testable.
    """

    criterion: str
    measured: str
    holds: bool | None


@dataclass(frozen=True)
class PaperNumber:
    """One number the paper publishes next to ours.

    Attributes:
        key: Dotted key into :data:`PAPER`, e.g. ``"var.none.tdc.j1"``.
        quantity: What it measures, with its unit.
        paper: The published value.
        ours: Our value; ``None`` when we did not run what it needs.
        ratio: ours / paper; ``None`` when either is missing, not finite or zero.
        note: How ours was obtained, when that needs saying.
    """

    key: str
    quantity: str
    paper: float
    ours: float | None
    ratio: float | None
    note: str


@dataclass(frozen=True)
class InputSmoothness:
    """A run's control input against the ideal torque u*, per joint, over the metrics window.

    Attributes:
        tv_ratio: Total variation Σ|Δu| over u*'s (dimensionless).
        peak_ratio: max|u| over max|u*| (dimensionless).
        clipped: Samples clipped at the effort limit over the whole run (count).
    """

    tv_ratio: np.ndarray
    peak_ratio: np.ndarray
    clipped: np.ndarray

    @property
    def smooth(self) -> bool:
        """Every joint's TV ratio ≤ :data:`SMOOTH_TV_LIMIT`."""
        return bool(np.all(self.tv_ratio <= SMOOTH_TV_LIMIT))

    @property
    def constrained(self) -> bool:
        """Every peak ratio ≤ :data:`PEAK_LIMIT` and no sample clipped."""
        return bool(np.all(self.peak_ratio <= PEAK_LIMIT) and not np.any(self.clipped))


@dataclass(frozen=True)
class TdeStatistics:
    """The TDE error δ of eq. 14, FCC's f and δ − f over the metrics window, per joint.

    Attributes:
        rms_delta: RMS of δ (rad/s²).
        max_delta: max |δ| (rad/s²).
        rms_f: RMS of the compensation f (rad/s²; zero for TDC).
        rms_residual: RMS of δ − f (rad/s²).
        cancelled: 1 − RMS(δ − f)/RMS(δ) (dimensionless).
        corr: Correlation of δ and f (dimensionless).
    """

    rms_delta: np.ndarray
    max_delta: np.ndarray
    rms_f: np.ndarray
    rms_residual: np.ndarray
    cancelled: np.ndarray
    corr: np.ndarray


@dataclass(frozen=True)
class TdeFigure:
    """What the TDE-error figure draws: δ, f and δ − f of TDC and FCC around a reversal.

    Attributes:
        scenario: The scenario (significant friction).
        tdc: TDC's δ per period.
        fcc: FCC's δ, f and residual per period.
        centre: The last time joint 1's reference velocity changes sign (s).
    """

    scenario: str
    tdc: TdeError
    fcc: TdeError
    centre: float


@dataclass(frozen=True)
class VarReading:
    """FCC's improvement over TDC in one scenario and joint under both readings of Var.

    Attributes:
        scenario: Scenario name.
        joint: Joint number, from 1.
        paper_pct: The paper's improvement (%); ``None`` beyond its joints, NaN where it
            leaves the number out.
        as_variance_pct: Ours with Var = variance (%), (V_TDC − V_FCC)/V_TDC·100.
        as_std_pct: Ours with Var = standard deviation (%), (σ_TDC − σ_FCC)/σ_TDC·100.
    """

    scenario: str
    joint: int
    paper_pct: float | None
    as_variance_pct: float
    as_std_pct: float


@dataclass(frozen=True)
class VarArgument:
    """The paper's joint-1 numbers without friction tested against both readings of Var.

    Samuelson's inequality: N samples with standard deviation σ stray at most σ·√(N − 1)
    from their mean.

    Attributes:
        var_tdc: The paper's TDC Var (rad² or rad).
        var_fcc: The paper's FCC Var (rad² or rad).
        max_fcc: The paper's FCC maximum error (rad).
        sd_tdc: √var_tdc, TDC's σ if Var is a variance (rad).
        sd_fcc: √var_fcc, FCC's σ if Var is a variance (rad).
        max_in_sd_as_variance: max_fcc / sd_fcc (σ).
        max_in_sd_as_std: max_fcc / var_fcc (σ), if Var is a standard deviation.
        samples: The paper's sample count.
        bound: var_fcc·√(samples − 1), Samuelson's bound if Var is σ (rad).
        offset_needed: max_fcc − bound, the mean offset such a maximum would need (rad).
        paper_improvement_pct: (var_tdc − var_fcc)/var_tdc·100, Remark 4's ratio (%).
        ours_sd: Our FCC's σ in ``none``, joint 1 (rad); ``None`` without that run
            (its metrics and its series).
        ours_mav_in_sd: Our MAV over the window in σ.
        ours_max_in_sd: Our max |e| over the whole run in σ.
        rest_max_over_rms: Over FCC's runs started at rest (every scenario and joint),
            the smallest and largest max |e| over the whole run in units of the last
            cycle's RMS; ``None`` without transient runs.
    """

    var_tdc: float
    var_fcc: float
    max_fcc: float
    sd_tdc: float
    sd_fcc: float
    max_in_sd_as_variance: float
    max_in_sd_as_std: float
    samples: int
    bound: float
    offset_needed: float
    paper_improvement_pct: float
    ours_sd: float | None = None
    ours_mav_in_sd: float | None = None
    ours_max_in_sd: float | None = None
    rest_max_over_rms: tuple[float, float] | None = None


@dataclass(frozen=True)
class Findings:
    """Everything the report shows: the runs it draws and the numbers it states.

    Attributes:
        reproduction: The paper's runs (metrics and time series).
        transients: The transient runs; ``None`` when not run.
        studies: The studies; ``None`` when not run.
        model_check: The model check; ``None`` when not run.
        substep_check: The sub-step check; ``None`` when not run.
        timings: Wall times (label → s) the header states.
        claims: The paper's claims, in the paper's order, one row per sub-part; the
            report counts them per quoted sentence (:attr:`sentences`).
        criteria: Our reproduction criteria.
        comparison: Every number the paper publishes next to ours.
        orderings: ``orderings[scenario][field]``: controllers by mean ``field`` over the
            joints, best (smallest) first, for ``RMS`` and ``Var``.
        smoothness: ``smoothness[(scenario, controller)]`` for TDC, NTSM and FCC.
        tde: ``tde[(scenario, controller)]`` for TDC, NTSM and FCC (f is zero but FCC's).
        var_readings: FCC's improvement under both readings of Var.
        var_argument: The paper's numbers against both readings.
        discussion: Sentences computed from the numbers; the first two are the summary's.
        transient_sentences: Who wins the transient comparisons, and what was clipped.
        tde_sentences: FCC's δ and residual against TDC's δ.
        input_sentence: Which inputs exceed the smoothness limit.
        n_runs: Paper runs made.
        loop_time: Their simulation loops' wall time in total (s).
        improvements: ``improvements[scenario][controller]``: the variance improvement
            over TDC (%, per joint, Remark 4) of every other controller.
        gains: FCC's variance improvement over TDC (%, per joint) per scenario.
        window_starts: ``window_starts[(scenario, controller)]``: the first logged time
            inside the run's metrics window (s), shaded in the error figures.
        tde_figure: The TDE-error figure's series; ``None`` without TDC and FCC under
            significant friction.
        cycle_rms: ``cycle_rms[(start, scenario, controller)]``: a transient run's RMS
            of e per reference cycle, mean over the joints (rad).
        first_cycle_ratio: Per transient run, its first cycle's RMS over its second's;
            ``None`` with fewer than two cycles or a zero second.
        transient_samples: ``transient_samples[(start, scenario, controller)]``: the
            logged samples of the first two reference cycles, drawn in the transient
            figures.
        verdicts: The three verdicts of each controller-comparison claim (paper's
            parameters / equal tuning, ideal / equal tuning, realistic) with the tuned
            parameters, judged on the cached or rerun evaluation runs by the claims
            table's own functions; ``None`` when not available.
        verdicts_missing: Why ``verdicts`` is ``None`` (one line; ``""`` otherwise).
    """

    reproduction: Reproduction
    transients: Transients | None
    studies: Studies | None
    model_check: ModelCheckReport | None
    substep_check: SubstepCheck | None
    timings: Mapping[str, float]
    claims: tuple[Claim, ...]
    criteria: tuple[Criterion, ...]
    comparison: tuple[PaperNumber, ...]
    orderings: Mapping[str, Mapping[str, tuple[str, ...]]]
    smoothness: Mapping[tuple[str, str], InputSmoothness]
    tde: Mapping[tuple[str, str], TdeStatistics]
    var_readings: tuple[VarReading, ...]
    var_argument: VarArgument
    discussion: tuple[str, ...]
    transient_sentences: tuple[str, ...]
    tde_sentences: tuple[str, ...]
    input_sentence: str
    n_runs: int
    loop_time: float
    improvements: Mapping[str, Mapping[str, list[float]]]
    gains: Mapping[str, list[float]]
    window_starts: Mapping[tuple[str, str], float]
    tde_figure: TdeFigure | None
    cycle_rms: Mapping[tuple[str, str, str], np.ndarray]
    first_cycle_ratio: Mapping[tuple[str, str, str], float | None]
    transient_samples: Mapping[tuple[str, str, str], int]
    verdicts: FairVerdicts | None = None
    verdicts_missing: str = ""

    @property
    def tested_claims(self) -> tuple[Claim, ...]:
        """The claims the runs could test."""
        return tuple(c for c in self.claims if c.holds is not None)

    @property
    def holding_claims(self) -> int:
        """How many tested claims hold."""
        return sum(1 for c in self.tested_claims if c.holds)

    @property
    def sentences(self) -> tuple[ClaimSentence, ...]:
        """The claims counted one way: one per quoted sentence, its rows the sub-parts."""
        return claim_sentences(self.claims)

    @property
    def tested_sentences(self) -> tuple[ClaimSentence, ...]:
        """The sentences with at least one tested sub-part."""
        return tuple(s for s in self.sentences if s.holds is not None)

    @property
    def holding_sentences(self) -> int:
        """How many tested sentences hold (every tested sub-part holds)."""
        return sum(1 for s in self.tested_sentences if s.holds)

    @property
    def tested_criteria(self) -> tuple[Criterion, ...]:
        """Our criteria the runs could test."""
        return tuple(c for c in self.criteria if c.holds is not None)

    @property
    def holding_criteria(self) -> int:
        """How many tested criteria hold."""
        return sum(1 for c in self.tested_criteria if c.holds)
