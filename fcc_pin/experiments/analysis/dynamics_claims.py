"""The paper's claims on transients, convergence, TDE errors and control inputs, checked.

The paper states these without a measurement; the definitions are ours and are stated
with every row: the transient and convergence metrics of
:mod:`fcc_pin.experiments.transient`, the TDE error δ of eq. 14 from
:mod:`fcc_pin.experiments.tde_error`, and the input smoothness against the ideal torque
of :mod:`fcc_pin.experiments.inputs`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from fcc_pin.experiments.analysis.findings import (
    PAPER_TRIO,
    PEAK_LIMIT,
    SMOOTH_TV_LIMIT,
    Claim,
    InputSmoothness,
    TdeStatistics,
)
from fcc_pin.experiments.transient import BAND_RAD, CONVERGENCE_FRACTION
from fcc_pin.text import controller_label, num

if TYPE_CHECKING:
    from fcc_pin.experiments.transient import Transients

__all__ = ["dynamics_claims", "input_claims"]

_Smoothness = Mapping[tuple[str, str], InputSmoothness]
_Tde = Mapping[tuple[str, str], TdeStatistics]


def _row(claim: str, where: str, quote: str, measured: str, holds: bool | None) -> Claim:
    return Claim(claim, where, quote, measured, holds)


def _input_row(
    smoothness: _Smoothness, scenario: str, names: tuple[str, ...], claim: str, where: str,
    quote: str, constrained: bool,
) -> Claim:  # fmt: skip
    """One input claim: every named run smooth (and, if asked, constrained)."""
    if not all((scenario, n) in smoothness for n in names):
        return _row(claim, where, quote, "not run", None)
    parts, ok = [], True
    for n in names:
        st = smoothness[(scenario, n)]
        ok &= st.smooth
        text = f"{controller_label(n)} TV/TV* {', '.join(f'{x:.2f}' for x in st.tv_ratio)}"
        if constrained:
            ok &= st.constrained
            text += (
                f", peak/peak* {', '.join(f'{x:.3f}' for x in st.peak_ratio)}, "
                f"clipped {int(np.sum(st.clipped))}"
            )
        parts.append(text)
    return _row(claim, where, quote, "; ".join(parts), ok)


def input_claims(smoothness: _Smoothness) -> list[Claim]:
    """§4.1–4.3: the control inputs are smooth (no jitter) and constrained.

    Smooth: total variation of u over the metrics window ≤ :data:`SMOOTH_TV_LIMIT` × that
    of the ideal torque u*; constrained: also max|u| ≤ :data:`PEAK_LIMIT` × max|u*| and no
    clipped sample (our definitions).

    Args:
        smoothness: Per ``(scenario, controller)``, from
            :func:`~fcc_pin.experiments.analysis.statistics.input_statistics`.
    """
    res = smoothness
    smooth = f"TV(u) ≤ {SMOOTH_TV_LIMIT:g}× TV(u*)"
    bound = f"{smooth}, max|u| ≤ {PEAK_LIMIT:g}× max|u*|, no clipping"
    return [
        _input_row(res, "none", ("fcc",),
                   f"`none`: FCC's control inputs have no jitter ({smooth})", "4.1",
                   "Figure 4 demonstrates that there is no jitter in the control inputs of the "
                   "two joints.", False),
        _input_row(res, "none", ("ntsm",),
                   f"`none`: NTSM avoids control jitter ({smooth})", "4.1",
                   "the NTSM algorithm achieves high-precision tracking while also avoiding "
                   "control jitter.", False),
        _input_row(res, "normal", ("fcc",),
                   f"`normal`: FCC's input is smooth and limited ({bound})", "4.2",
                   "Figure 8 shows the control input voltage of the FCC, which is both smooth "
                   "and limited.", True),
        _input_row(res, "significant", PAPER_TRIO,
                   f"`significant`: all three inputs are smooth and constrained ({bound})",
                   "4.3", "their input voltage remains smooth and constrained.", True),
    ]  # fmt: skip


def _best_transient(transients: Transients) -> Claim:
    """§4.3: FCC has the smallest first-cycle peak and settling time (significant friction)."""
    claim = (
        "`significant`: FCC has the best transient of the three (smallest first-cycle peak "
        f"|e| from rest, shortest settling into |e| ≤ {BAND_RAD:g} rad from rest and offset)"
    )
    quote = (
        "the proposed FCC delivers the best tracking performance in both transient and "
        "steady-state aspects."
    )
    m = transients.metrics
    keys = [(st, "significant", n) for st in ("rest", "offset") for n in PAPER_TRIO]
    if not all(k in m for k in keys):
        return _row(claim, "4.3", quote, "rest and offset starts not run", None)
    peak = {n: m[("rest", "significant", n)].peak_first_cycle for n in PAPER_TRIO}
    ok = all(np.all(peak["fcc"] <= peak[n]) for n in PAPER_TRIO)
    parts = [
        "rest: peak "
        + "; ".join(
            f"{controller_label(n)} {', '.join(num(x) for x in peak[n])}" for n in PAPER_TRIO
        )
        + " rad"
    ]
    for st in ("rest", "offset"):
        ts = {n: m[(st, "significant", n)].settling_time for n in PAPER_TRIO}
        ok &= all(np.all(ts["fcc"] <= ts[n]) for n in PAPER_TRIO)
        parts.append(
            f"{st}: settling "
            + "; ".join(
                f"{controller_label(n)} {', '.join(_seconds(x) for x in ts[n])}" for n in PAPER_TRIO
            )
        )
    return _row(claim, "4.3", quote, " · ".join(parts), bool(ok))  # fmt: skip


def _seconds(x: float) -> str:
    """A time (s), ``never`` for ``inf``."""
    return "never" if not np.isfinite(x) else f"{x:.3f} s"


def _convergence_rows(transients: Transients) -> list[Claim]:
    """§4.3 and §5: FCC converges faster than TDC, one row per start."""
    quote = (
        "the proposed method effectively suppresses TDE errors and provides a faster "
        "convergence rate (§5); the FCC ... has ... faster convergence rate of the AFLS "
        "algorithm (§4.3)"
    )
    rows = []
    for start in transients.starts():
        scen = [s for s in transients.scenarios() if
                all((start, s, n) in transients.metrics for n in ("tdc", "fcc"))]  # fmt: skip
        ok, parts = True, []
        for s in scen:
            tf = transients.metrics[(start, s, "fcc")].convergence_time
            tt = transients.metrics[(start, s, "tdc")].convergence_time
            ok &= bool(np.all(tf < tt))
            parts.append(f"`{s}`: FCC {', '.join(_seconds(x) for x in tf)} vs TDC "
                         f"{', '.join(_seconds(x) for x in tt)}")  # fmt: skip
        rows.append(_row(
            f"Start `{start}`: FCC converges faster than TDC (time to stay within "
            f"{CONVERGENCE_FRACTION:.0%} of the largest deviation from its own periodic "
            "steady state, every scenario and joint)",
            "4.3, 5", quote, "; ".join(parts) if parts else "not run",
            bool(ok) if parts else None))  # fmt: skip
    return rows


def _tde_row(tde: _Tde, scenarios: list[str]) -> Claim:
    """§5: FCC suppresses TDE errors: RMS(δ − f) of FCC < RMS(δ) of TDC, every case."""
    claim = (
        "FCC suppresses the TDE error: the residual δ − f that drives its error dynamics "
        "(eq. 20) has a smaller RMS than TDC's δ (eq. 15), every scenario and joint"
    )
    quote = (
        "Compared to existing TDC methods, the proposed method effectively suppresses TDE errors"
    )
    parts, ok = [], True
    for s in scenarios:
        if (s, "fcc") not in tde or (s, "tdc") not in tde:
            continue
        f, t = tde[(s, "fcc")], tde[(s, "tdc")]
        ok &= bool(np.all(f.rms_residual < t.rms_delta))
        parts.append(
            f"`{s}`: RMS δ−f FCC {', '.join(num(x, 3) for x in f.rms_residual)} vs δ TDC "
            f"{', '.join(num(x, 3) for x in t.rms_delta)} rad/s² (FCC's own δ "
            f"{', '.join(num(x, 3) for x in f.rms_delta)})"
        )
    return _row(claim, "5", quote, "; ".join(parts) or "not run", bool(ok) if parts else None)


def dynamics_claims(
    tde: _Tde, scenarios: list[str], transients: Transients | None
) -> list[Claim]:
    """The transient (§4.3), convergence (§4.3, §5) and TDE-error (§5) claims.

    Args:
        tde: Per ``(scenario, controller)``, from
            :func:`~fcc_pin.experiments.analysis.statistics.tde_statistics`.
        scenarios: The reproduction's scenarios, in its order.
        transients: Its transient runs; ``None`` makes those claims "not testable".
    """
    if transients is None:
        rows = [
            _row("FCC has the best transient of the three", "4.3",
                 "in both transient and steady-state aspects", "transients not run", None),
            _row("FCC converges faster than TDC", "4.3, 5", "a faster convergence rate",
                 "transients not run", None),
        ]  # fmt: skip
    else:
        rows = [_best_transient(transients), *_convergence_rows(transients)]
    return [*rows, _tde_row(tde, scenarios)]
