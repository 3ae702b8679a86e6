"""The paper's claims about its Section 4 and 5, each quoted and checked against our data.

:func:`claims_table` assembles one small check per claim (or group of claims, e.g. one per
joint). Every claim carries the paper's section and its words, what we measured and a
verdict: ``True``/``False``, or ``None`` when the data to test it was not run. Only the
paper's own claims are here; our reproduction criteria are in
:mod:`~fcc_pin.experiments.analysis.criteria`. The claims on the transient, convergence,
TDE error and control inputs are in :mod:`~fcc_pin.experiments.analysis.dynamics_claims`;
those on the box plots of Fig. 14 in :mod:`~fcc_pin.experiments.analysis.boxplot_claims`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from fcc_pin.experiments.analysis.boxplot_claims import boxplot_claims
from fcc_pin.experiments.analysis.comparison import fcc_gains
from fcc_pin.experiments.analysis.dynamics_claims import (
    dynamics_claims,
    input_claims,
    transient_claims,
)
from fcc_pin.experiments.analysis.findings import (
    PAPER_TRIO,
    Claim,
    InputSmoothness,
    TdeStatistics,
)
from fcc_pin.experiments.analysis.number_claims import (
    abstract_claim,
    average_claims,
    improvement_claims,
    remark4_claims,
)
from fcc_pin.experiments.analysis.statistics import input_statistics, tde_statistics
from fcc_pin.experiments.metrics import Metrics
from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.text import controller_label, label_list, mean, num, pct, yes_no

if TYPE_CHECKING:
    from fcc_pin.experiments.transient import Transients
    from fcc_pin.loop.result import Result

__all__ = [
    "ACCURATE_FRACTION",
    "FRICTION_SCENARIOS",
    "MAX_ERROR_FACTOR",
    "best_in_all",
    "claim_row",
    "claims_table",
]

FRICTION_SCENARIOS: tuple[str, ...] = ("normal", "significant")
"""The scenarios with friction."""

MAX_ERROR_FACTOR = 2.0
"""The paper's "approximately 0.01 rad" holds when ours is within this factor of it."""

_ByScenario = Mapping[str, Mapping[str, Metrics]]


def claim_row(claim: str, where: str, quote: str, measured: str, holds: bool | None) -> Claim:
    """One row of a claims table.

    Args:
        claim: The claim in our words.
        where: The paper's section.
        quote: The paper's words.
        measured: What we measured (text computed from the data).
        holds: The verdict; ``None`` when not testable with the runs made.
    """
    return Claim(claim, where, quote, measured, holds)


def claims_table(
    reproduction: Reproduction,
    transients: Transients | None = None,
    smoothness: Mapping[tuple[str, str], InputSmoothness] | None = None,
    tde: Mapping[tuple[str, str], TdeStatistics] | None = None,
) -> tuple[Claim, ...]:
    """The paper's claims, each with its section, quote, our measurement and a verdict.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
        transients: Optional :class:`~fcc_pin.experiments.transient.Transients`; without
            it the transient and convergence claims are "not testable".
        smoothness: The runs' input smoothness
            (:func:`~fcc_pin.experiments.analysis.statistics.input_statistics`, computed
            when not given).
        tde: The runs' TDE statistics
            (:func:`~fcc_pin.experiments.analysis.statistics.tde_statistics`, computed
            when not given).

    Returns:
        The claims in the paper's order, one row per sub-part: consecutive rows with the
        same section and quote are one sentence-level claim
        (:func:`~fcc_pin.experiments.analysis.findings.claim_sentences`).
    """
    metrics = reproduction.metrics
    gains = fcc_gains(reproduction)
    smoothness = input_statistics(reproduction) if smoothness is None else smoothness
    tde = tde_statistics(reproduction) if tde is None else tde
    jitter_fcc, jitter_ntsm, smooth_normal, smooth_significant = input_claims(smoothness)
    best_normal, best_significant = _fcc_best_claims(metrics)
    improvement = improvement_claims(gains)
    return (
        *abstract_claim(gains),
        *_friction_worsens_tdc_claim(metrics),
        *_max_error_claim(reproduction),
        *_no_friction_claim(metrics),
        jitter_fcc,
        jitter_ntsm,
        *_under_friction_claims(metrics),
        *improvement["none"],
        *remark4_claims(reproduction),
        *_accurate_tracking_claim(reproduction),
        *_fcc_beats_ntsm_claim(metrics),
        smooth_normal,
        best_normal,
        *improvement["normal"],
        smooth_significant,
        *_tdc_worst_claim(metrics),
        best_significant,
        *improvement["significant"],
        *transient_claims(transients),
        *_growth_claims(gains),
        *boxplot_claims(reproduction.results.get("significant", {})),
        *dynamics_claims(tde, list(reproduction.results), transients),
        *_efficiency_claim(),
        *average_claims(gains),
    )


def _no_friction_claim(metrics: _ByScenario) -> list[Claim]:
    """§4.1: without friction FCC's errors are smaller than TDC's (every index and joint)."""
    claim = "Without friction FCC's tracking errors are smaller than TDC's"
    quote = (
        "Compared to the TDC algorithm with linear error dynamics, the FCC exhibits smaller "
        "tracking errors."
    )
    by = metrics.get("none", {})
    if "fcc" not in by or "tdc" not in by:
        return [claim_row(claim, "4.1", quote, "scenario `none` with TDC and FCC not run", None)]
    smaller = {
        f: all(a < b for a, b in zip(getattr(by["fcc"], f), getattr(by["tdc"], f), strict=True))
        for f in ("MAV", "RMS", "Var")
    }
    measured = "smaller on every joint in " + ", ".join(
        f"{f}: {yes_no(v)}" for f, v in smaller.items()
    )
    return [claim_row(claim, "4.1", quote, measured, all(smaller.values()))]


def _max_error_claim(reproduction: Reproduction) -> list[Claim]:
    """§4.1: FCC's maximum errors without friction are ≈ 0.01 and 0.005 rad.

    The paper's Figs. 3, 7 and 11 draw whole runs, so the verdict is the whole run's;
    the metrics window's maximum (MAV) is stated with its own verdict.
    """
    paper = PAPER["fcc_max_error_rad"]["none"]
    claim = (
        "Without friction FCC's maximum errors are ≈ "
        + " and ".join(f"{p:g}" for p in paper)
        + f" rad (joints 1, 2; ours within a factor {MAX_ERROR_FACTOR:g}; over the whole run, "
        "as Figs. 3/7/11 draw)"
    )
    quote = (
        "The FCC achieves maximum tracking errors of approximately 0.01 rad and 0.005 rad "
        "for joint 1 and joint 2, respectively."
    )
    by = reproduction.results.get("none", {})
    result = by.get("fcc")
    if result is None:
        return [claim_row(claim, "4.1", quote, "FCC in `none` not run", None)]
    n = len(paper)

    def within(values: Sequence[float]) -> bool:
        return all(1 / MAX_ERROR_FACTOR <= v / p <= MAX_ERROR_FACTOR
                   for v, p in zip(values, paper, strict=True))  # fmt: skip

    def describe(values: Sequence[float]) -> str:
        return ", ".join(f"joint {j + 1} {num(v)} rad ({v / p:.2f}×)"
                         for j, (v, p) in enumerate(zip(values, paper, strict=True)))  # fmt: skip

    whole = np.max(np.abs(result.error), axis=0)[:n]
    at = [float(result.t[k]) for k in np.argmax(np.abs(result.error), axis=0)[:n]]
    mav = list(reproduction.metrics["none"]["fcc"].MAV[:n])
    parts = [
        f"whole run: {describe(whole)}, reached at t = "
        + ", ".join(f"{x:.3f}" for x in at)
        + f" s, in the start transient: {yes_no(within(whole))}"
    ]
    tdc = by.get("tdc")
    if tdc is not None:
        t_at = [float(tdc.t[k]) for k in np.argmax(np.abs(tdc.error), axis=0)[:n]]
        parts.append(
            "TDC has the same start transient (max "
            + ", ".join(num(x) for x in np.max(np.abs(tdc.error), axis=0)[:n])
            + " rad at t = "
            + ", ".join(f"{x:.3f}" for x in t_at)
            + " s)"
        )
    parts += [
        "it depends on the initial history the paper does not state (ours: "
        f"{_history_text(result)})",
        f"metrics window (MAV): {describe(mav)}: {yes_no(within(mav))}",
        "the verdict is the whole run's, the reading the paper's error figures support",
    ]
    return [claim_row(claim, "4.1", quote, "; ".join(parts), within(whole))]


def _history_text(result: Result) -> str:
    """The run's start: its initial state and the TDE history at t = 0."""
    mode = result.config.initial.mode
    start = "on the reference" if mode == "reference" else f"`{mode}`"
    return f"start {start}, u(−L) = 0, θ̈(−L) = 0"


def _friction_worsens_tdc_claim(metrics: _ByScenario) -> list[Claim]:
    """Remark 1 (§2.2): friction makes TDE err and TDC's tracking errors larger."""
    quote = "This, in turn, leads to larger tracking errors, as shown by Equation (15)."
    claim = ("Friction makes TDC's tracking errors larger: its MAV, RMS and Var grow from "
             "`none` to `normal` to `significant` on every joint")  # fmt: skip
    order = [s for s in ("none", "normal", "significant") if "tdc" in metrics.get(s, {})]
    if len(order) < 2:
        return [claim_row(claim, "2.2", quote, "TDC not run in two friction levels", None)]
    grows = {
        f: all(np.all(np.asarray(getattr(metrics[b]["tdc"], f))
                      > np.asarray(getattr(metrics[a]["tdc"], f)))
               for a, b in zip(order, order[1:], strict=False))
        for f in ("MAV", "RMS", "Var")
    }  # fmt: skip
    rms = "; ".join(f"`{s}` {', '.join(num(x) for x in metrics[s]['tdc'].RMS)}" for s in order)
    measured = (", ".join(f"{f} grows: {yes_no(v)}" for f, v in grows.items())
                + f" (TDC's RMS {rms} rad)")  # fmt: skip
    return [claim_row(claim, "2.2", quote, measured, all(grows.values()))]


def _under_friction_claims(metrics: _ByScenario) -> list[Claim]:
    """§4.1: in contrast to TDC and NTSM, FCC tracks excellently under friction."""
    quote = (
        "In contrast to the TDC and NTSM algorithms, the FCC not only eliminates uncertainties "
        "but also achieves excellent tracking performance in the presence of frictional force "
        "interference."
    )
    rows = []
    for other in ("tdc", "ntsm"):
        label = controller_label(other)
        claim = (f"Under friction (`normal`, `significant`) FCC tracks better than {label}: "
                 "smaller MAV, RMS and Var on every joint")  # fmt: skip
        scen = [s for s in FRICTION_SCENARIOS
                if "fcc" in metrics.get(s, {}) and other in metrics.get(s, {})]  # fmt: skip
        if not scen:
            rows.append(claim_row(claim, "4.1", quote, f"FCC and {label} not run", None))
            continue
        parts, ok = [], True
        for s in scen:
            by = metrics[s]
            ratio = {f: np.asarray(getattr(by["fcc"], f)) / np.asarray(getattr(by[other], f))
                     for f in ("MAV", "RMS", "Var")}  # fmt: skip
            ok &= all(bool(np.all(r < 1)) for r in ratio.values())
            parts.append(
                f"`{s}` FCC / {label}: "
                + "; ".join(f"{f} {', '.join(f'{x:.2f}' for x in r)}" for f, r in ratio.items())
            )
        rows.append(claim_row(claim, "4.1", quote, " · ".join(parts), bool(ok)))
    return rows


ACCURATE_FRACTION = 0.01
"""FCC "can accurately track" when its max |e| over the metrics window is at most this
fraction of the reference amplitude (our threshold; the paper gives none)."""


def _accurate_tracking_claim(reproduction: Reproduction) -> list[Claim]:
    """§4.2 (Fig. 6): FCC accurately tracks the desired trajectory under normal friction."""
    quote = (
        "The simulation results presented in Figure 6 demonstrate that the FCC can accurately "
        "track the desired motion trajectory of the load."
    )
    claim = (f"`normal`: FCC tracks accurately: max |e| over the metrics window ≤ "
             f"{ACCURATE_FRACTION:.0%} of the reference amplitude, every joint")  # fmt: skip
    result = reproduction.results.get("normal", {}).get("fcc")
    if result is None:
        return [claim_row(claim, "4.2", quote, "FCC in `normal` not run", None)]
    amp = np.abs(np.broadcast_to(np.asarray(result.config.trajectory.amplitude, dtype=float),
                                 (result.n_joints,)))  # fmt: skip
    mav = np.asarray(reproduction.metrics["normal"]["fcc"].MAV)
    whole = np.max(np.abs(result.error), axis=0)
    measured = (
        "max |e| / amplitude over the window "
        + ", ".join(f"{x:.3%}" for x in mav / amp)
        + "; over the whole run (start transient included) "
        + ", ".join(f"{x:.3%}" for x in whole / amp)
    )
    return [claim_row(claim, "4.2", quote, measured, bool(np.all(mav <= ACCURATE_FRACTION * amp)))]


def _efficiency_claim() -> list[Claim]:
    """§5: "high efficiency": the paper defines no measure of it, so it is not testable."""
    quote = (
        "Numerical experiments demonstrate that the proposed friction compensation control "
        "algorithm has fast convergence, high efficiency, and strong anti-interference "
        "capability, and achieves excellent position-tracking performance even under a large "
        "amount of nonlinear interference."
    )
    return [claim_row(
        "FCC has high efficiency", "5", quote,
        "not testable: the paper names no measure of efficiency and reports no computation "
        "time; its convergence and anti-interference parts are the §4.3 and §5 rows above",
        None,
    )]  # fmt: skip


def best_in_all(by: Mapping[str, Metrics], names: Sequence[str], who: str) -> bool | None:
    """Whether ``who`` has the smallest MAV, RMS and Var on every joint among ``names``."""
    names = [n for n in names if n in by]
    if who not in names or len(names) < 2:
        return None
    for field in ("MAV", "RMS", "Var"):
        values = np.array([getattr(by[n], field) for n in names], dtype=float)
        mine = values[names.index(who)]
        if np.any(mine > values.min(axis=0)):
            return False
    return True


def _fcc_best_claims(metrics: _ByScenario) -> list[Claim]:
    """§4.2 (normal) and §4.3 (significant): FCC best of the three in MAV, RMS and Var."""
    quotes = {
        "normal": (
            "4.2",
            "the FCC exhibited excellent anti-interference performance in the three "
            "indicators of MAV, RMS, and Var, which is the best among the three controllers.",
        ),
        "significant": (
            "4.3",
            "the FCC delivers the best performance in all performance indicators.",
        ),
    }
    rows = []
    for s, (where, quote) in quotes.items():
        claim = f"`{s}`: FCC is the best of TDC, NTSM, FCC in MAV, RMS and Var on every joint"
        by = metrics.get(s, {})
        trio = [n for n in PAPER_TRIO if n in by]
        v = best_in_all(by, trio, "fcc") if len(trio) == 3 else None
        if v is None:
            rows.append(claim_row(claim, where, quote, "TDC, NTSM and FCC not all run", None))
            continue
        best = {
            f: [controller_label(min(trio, key=lambda n, f=f, j=j: getattr(by[n], f)[j]))
                for j in range(len(by["fcc"].RMS))]
            for f in ("MAV", "RMS", "Var")
        }  # fmt: skip
        measured = "best per joint: " + "; ".join(f"{f} {', '.join(b)}" for f, b in best.items())
        rows.append(claim_row(claim, where, quote, measured, v))
    return rows


def _fcc_beats_ntsm_claim(metrics: _ByScenario) -> list[Claim]:
    """§4.2 (normal friction): FCC tracks better than NTSM (every index and joint)."""
    claim = "`normal`: FCC tracks better than NTSM (MAV, RMS and Var on every joint)"
    quote = "The AFLS compensation mechanism resulted in better tracking performance than the NTSM."
    by = metrics.get("normal", {})
    if "fcc" not in by or "ntsm" not in by:
        return [claim_row(claim, "4.2", quote, "FCC and NTSM not both run in `normal`", None)]
    ratios = {f: [a / b for a, b in zip(getattr(by["fcc"], f), getattr(by["ntsm"], f), strict=True)]
              for f in ("MAV", "RMS", "Var")}  # fmt: skip
    measured = "FCC / NTSM per joint: " + "; ".join(
        f"{f} {', '.join(f'{r:.2f}' for r in rs)}" for f, rs in ratios.items()
    )
    return [
        claim_row(claim, "4.2", quote, measured, all(r < 1 for rs in ratios.values() for r in rs))
    ]


def _tdc_worst_claim(metrics: _ByScenario) -> list[Claim]:
    """§4.3 only (significant friction): TDC is the worst of the paper's controllers."""
    claim = "`significant`: TDC is the worst of TDC, NTSM, FCC (mean MAV, RMS and Var)"
    quote = (
        "Figure 13 summarizes the performance indicators for the last three cycles, with "
        "TDC demonstrating the worst tracking performance"
    )
    by = metrics.get("significant", {})
    trio = [n for n in PAPER_TRIO if n in by]
    if "tdc" not in trio or len(trio) < 2:
        return [claim_row(claim, "4.3", quote, "not enough of the paper's controllers run", None)]
    worst = {
        f: max(trio, key=lambda n, f=f: mean(getattr(by[n], f))) for f in ("MAV", "RMS", "Var")
    }
    measured = (
        "worst by mean "
        + ", ".join(f"{f}: {controller_label(w)}" for f, w in worst.items())
        + f" (among {label_list(trio)})"
    )
    return [claim_row(claim, "4.3", quote, measured, all(w == "tdc" for w in worst.values()))]


def _growth_claims(gains: Mapping[str, list[float]]) -> list[Claim]:
    """§4.3, last paragraph: FCC's improvement over TDC grows with friction, per joint."""
    quote = "As the disturbance increased, the performance of FCC became increasingly superior"
    order = [s for s in ("none", "normal", "significant") if s in gains]
    n = len(next(iter(gains.values()))) if gains else 0
    rows = []
    for j in range(n):
        seq = [gains[s][j] for s in order]
        ok = len(seq) >= 2 and all(b > a for a, b in zip(seq, seq[1:], strict=False))
        sep = " < " if ok else ", "
        measured = "ΔVar%: " + sep.join(
            f"{pct(x)} (`{s}`)" for x, s in zip(seq, order, strict=True)
        )
        rows.append(
            claim_row(
                f"FCC's variance improvement over TDC grows with friction, joint {j + 1}",
                "4.3",
                quote,
                measured,
                ok if len(seq) >= 2 else None,
            )
        )
    return rows
