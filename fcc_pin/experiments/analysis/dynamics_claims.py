"""The paper's claims on transients, convergence, TDE errors and control inputs, checked.

§5's sentence "effectively suppresses TDE errors and provides a faster convergence rate"
is one claim: its sub-parts are the TDE error (FCC's δ against TDC's δ) and the
convergence from each start. The transient rows also say where NTSM and FCC are clipped
at the effort limit from rest and that FCC's periodic steady state depends on the start.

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

__all__ = [
    "CONCLUSION_QUOTE",
    "TRANSIENT_QUOTE",
    "dynamics_claims",
    "input_claims",
    "steady_state_text",
    "transient_claims",
]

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
                   f"`none`: NTSM is “avoiding control jitter” ({smooth})", "4.1",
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


def _clip_text(transients: Transients, start: str, scenario: str) -> str:
    """Where NTSM and FCC are clipped at the effort limit in one transient run."""
    parts = []
    for n in ("ntsm", "fcc"):
        r = transients.results.get((start, scenario, n))
        if r is None:
            continue
        hit = np.flatnonzero(np.any(r.u != r.u_cmd, axis=1))
        parts.append(f"{controller_label(n)} " + (
            f"{hit.size} samples, the last at t = {r.t[hit[-1]]:.3f} s" if hit.size
            else "none"))  # fmt: skip
    return "; ".join(parts)


def steady_state_text(transients: Transients, scenario: str, name: str = "fcc") -> str:
    """``name``'s last-cycle RMS (mean of joints) from every start: its steady state."""
    m = transients.metrics
    vals = {st: float(m[(st, scenario, name)].cycle_rms[-1].mean())
            for st in transients.starts() if (st, scenario, name) in m}  # fmt: skip
    return ", ".join(f"`{st}` {num(v)}" for st, v in vals.items()) + " rad"


def _best_transient(transients: Transients) -> Claim:
    """§4.3: FCC has the smallest first-cycle peak and settling time (significant friction)."""
    claim = (
        "`significant`: FCC has the best transient of the three (smallest first-cycle peak "
        f"|e| from rest, shortest settling into |e| ≤ {BAND_RAD:g} rad from rest and offset)"
    )
    m = transients.metrics
    keys = [(st, "significant", n) for st in ("rest", "offset") for n in PAPER_TRIO]
    if not all(k in m for k in keys):
        return _row(claim, "4.3", TRANSIENT_QUOTE, "rest and offset starts not run", None)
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
    parts.append("clipped at the effort limit from rest: "
                 + _clip_text(transients, "rest", "significant"))
    parts.append("FCC's steady state depends on the start (last-cycle RMS "
                 + steady_state_text(transients, "significant") + "; TDC's "
                 + steady_state_text(transients, "significant", "tdc") + ")")
    return _row(claim, "4.3", TRANSIENT_QUOTE, " · ".join(parts), bool(ok))  # fmt: skip


TRANSIENT_QUOTE = (
    "the proposed FCC delivers the best tracking performance in both transient and "
    "steady-state aspects."
)
"""§4.3's sentence on the transient."""

CONCLUSION_QUOTE = (
    "Compared to existing TDC methods, the proposed method effectively suppresses TDE errors "
    "and provides a faster convergence rate."
)
"""§5's sentence on the TDE error and the convergence rate (one claim, its sub-parts the
TDE error and the convergence from each start)."""


def _seconds(x: float) -> str:
    """A time (s), ``never`` for ``inf``."""
    return "never" if not np.isfinite(x) else f"{x:.3f} s"


def _convergence_rows(transients: Transients) -> list[Claim]:
    """§4.3 and §5: FCC converges faster than TDC, one row per start."""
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
        if start == "rest" and scen:
            clips = "; ".join(f"`{s}` {_clip_text(transients, start, s)}" for s in scen)
            parts.append(f"clipped at the effort limit: {clips}")
        if scen:
            parts.append("FCC's own steady state (last-cycle RMS, mean of joints) from each "
                         f"start, `{scen[-1]}`: {steady_state_text(transients, scen[-1])}")
        rows.append(_row(
            f"Start `{start}`: FCC converges faster than TDC (time to stay within "
            f"{CONVERGENCE_FRACTION:.0%} of the largest deviation from its own periodic "
            "steady state, every scenario and joint; also §4.3: “faster convergence rate of "
            "the AFLS algorithm”)",
            "5", CONCLUSION_QUOTE, "; ".join(parts) if parts else "not run",
            bool(ok) if parts else None))  # fmt: skip
    return rows


def _tde_row(tde: _Tde, scenarios: list[str]) -> Claim:
    """§5: FCC suppresses the TDE error: FCC's δ has a smaller RMS than TDC's δ, every case.

    The residual δ − f equals ë + (k1+k2)ė + k1k2e (eq. 20): FCC's error dynamics, i.e.
    its tracking error restated, not its TDE error; it is reported, not judged.
    """
    claim = (
        "FCC suppresses the TDE error: FCC's δ (eq. 14) has a smaller RMS than TDC's δ, every "
        "scenario and joint"
    )
    parts, ok = [], True
    for s in scenarios:
        if (s, "fcc") not in tde or (s, "tdc") not in tde:
            continue
        f, t = tde[(s, "fcc")], tde[(s, "tdc")]
        ok &= bool(np.all(f.rms_delta < t.rms_delta))
        parts.append(
            f"`{s}`: RMS δ FCC {', '.join(num(x, 3) for x in f.rms_delta)} vs TDC "
            f"{', '.join(num(x, 3) for x in t.rms_delta)} rad/s² "
            f"({', '.join(f'{r:.2f}' for r in f.rms_delta / t.rms_delta)}×)"
        )
    if parts:
        parts.append(
            "the residual δ − f = ë + (k1+k2)ė + k1k2e (eq. 20) is FCC's error dynamics, its "
            "tracking error restated, not a TDE error: RMS "
            + "; ".join(f"`{s}` {', '.join(num(x, 3) for x in tde[(s, 'fcc')].rms_residual)}"
                        for s in scenarios if (s, "fcc") in tde and (s, "tdc") in tde)
            + " rad/s² (not judged)"
        )  # fmt: skip
    return _row(claim, "5", CONCLUSION_QUOTE, "; ".join(parts) or "not run",
                bool(ok) if parts else None)  # fmt: skip


def transient_claims(transients: Transients | None) -> list[Claim]:
    """§4.3: FCC has the best transient (one row; "not testable" without transients)."""
    if transients is None:
        return [_row("FCC has the best transient of the three", "4.3", TRANSIENT_QUOTE,
                     "transients not run", None)]  # fmt: skip
    return [_best_transient(transients)]


def dynamics_claims(
    tde: _Tde, scenarios: list[str], transients: Transients | None
) -> list[Claim]:
    """§5's sentence: the TDE error and the convergence from each start (its sub-parts).

    Args:
        tde: Per ``(scenario, controller)``, from
            :func:`~fcc_pin.experiments.analysis.statistics.tde_statistics`.
        scenarios: The reproduction's scenarios, in its order.
        transients: Its transient runs; ``None`` makes the convergence "not testable".
    """
    if transients is None:
        rows = [_row("FCC converges faster than TDC", "5", CONCLUSION_QUOTE,
                     "transients not run", None)]  # fmt: skip
    else:
        rows = _convergence_rows(transients)
    return [_tde_row(tde, scenarios), *rows]
