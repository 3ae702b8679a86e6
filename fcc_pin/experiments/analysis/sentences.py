"""Sentences on the transients, the TDE error and the inputs, computed from the numbers.

Each is conditional on the data (who wins how many cases, what was clipped, which input
exceeds the smoothness limit); the report lists them under its tables.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fcc_pin.experiments.analysis.findings import (
    PAPER_TRIO,
    SMOOTH_TV_LIMIT,
    InputSmoothness,
    TdeStatistics,
)
from fcc_pin.experiments.transient import Transients
from fcc_pin.text import controller_label, controller_order

__all__ = ["input_sentence", "tde_sentences", "transient_sentences"]


def transient_sentences(transients: Transients) -> tuple[str, ...]:
    """Who has the smallest peak and the fastest settling/convergence, per start; clipping."""
    out = []
    for start in transients.starts():
        for key, what in (("peak_first_cycle", "the smallest first-cycle peak |e|"),
                          ("settling_time", "the shortest settling time"),
                          ("convergence_time", "the shortest convergence time")):  # fmt: skip
            if start == "offset" and key == "peak_first_cycle":
                continue  # the initial offset is every controller's peak
            wins: dict[str, int] = {}
            cases = 0
            for scenario in transients.scenarios():
                ms = {n: transients.metrics.get((start, scenario, n)) for n in PAPER_TRIO}
                if any(v is None for v in ms.values()):
                    continue
                for j in range(len(ms["fcc"].peak_first_cycle)):
                    best = min(PAPER_TRIO, key=lambda n, j=j: getattr(ms[n], key)[j])
                    wins[best] = wins.get(best, 0) + 1
                    cases += 1
            if cases:
                text = ", ".join(f"{controller_label(n)} {wins[n]}" for n in controller_order(wins))
                out.append(f"Start `{start}`: {what} among TDC, NTSM, FCC in {cases} "
                           f"(scenario, joint) cases: {text}.")  # fmt: skip
    clipped = []
    for (st, sc, n), r in transients.results.items():
        hit = np.flatnonzero(np.any(r.u != r.u_cmd, axis=1))
        if hit.size:
            clipped.append(f"{controller_label(n)} `{st}`/`{sc}` ({hit.size} samples, the last "
                           f"at t = {r.t[hit[-1]]:.3f} s)")  # fmt: skip
    out.append(
        "Clipped at the effort limit: " + ", ".join(clipped) + "."
        if clipped
        else "No transient run was clipped at the effort limit."
    )
    steady = []
    for scenario in transients.scenarios():
        last = {
            st: transients.metrics[(st, scenario, "fcc")].cycle_rms[-1].mean()
            for st in transients.starts()
            if (st, scenario, "fcc") in transients.metrics
        }
        if len(last) > 1:
            lo, hi = min(last.values()), max(last.values())
            steady.append(f"`{scenario}` {hi / lo:.2f}×" if lo > 0 else f"`{scenario}` —")
    if steady:
        out.append(
            "FCC's periodic steady state depends on the start: its last-cycle RMS "
            "(mean of joints) differs between starts by "
            + ", ".join(steady)
            + " (largest / smallest)."
        )
    return tuple(out)


def tde_sentences(
    tde: Mapping[tuple[str, str], TdeStatistics], scenarios: list[str]
) -> tuple[str, ...]:
    """FCC's δ and residual against TDC's δ (ratio ranges over scenarios and joints).

    Args:
        tde: Per ``(scenario, controller)``.
        scenarios: The reproduction's scenarios, in its order.
    """
    own, residual = [], []
    for s in scenarios:
        if (s, "fcc") in tde and (s, "tdc") in tde:
            f, t = tde[(s, "fcc")], tde[(s, "tdc")]
            own += list(f.rms_delta / t.rms_delta)
            residual += list(t.rms_delta / f.rms_residual)
    if not own:
        return ()
    larger = sum(1 for r in own if r > 1)
    return (
        f"FCC's own TDE error δ has {min(own):.2f}× to {max(own):.2f}× the RMS of TDC's; it is "
        f"larger in {larger}/{len(own)} (scenario, joint) cases"
        + (
            ": FCC does not shrink δ itself (its torque changes more between periods)."
            if larger > len(own) / 2
            else "."
        ),
        f"The residual δ − f has {min(residual):.1f}× to {max(residual):.1f}× less RMS than "
        "TDC's δ, but it equals ë + (k1+k2)ė + k1k2e (eq. 20): it is FCC's error dynamics, "
        "i.e. its smaller tracking error restated, not a smaller TDE error.",
    )


def input_sentence(smoothness: Mapping[tuple[str, str], InputSmoothness]) -> str:
    """Which of TDC's, NTSM's and FCC's inputs exceed :data:`SMOOTH_TV_LIMIT`, if any.

    Args:
        smoothness: Per ``(scenario, controller)``, in the reproduction's scenario order.
    """
    over = []
    for scenario in dict.fromkeys(s for s, _ in smoothness):
        names = [n for s, n in smoothness if s == scenario]
        for name in controller_order(names):
            st = smoothness[(scenario, name)]
            if np.any(st.tv_ratio > SMOOTH_TV_LIMIT):
                over.append(f"{controller_label(name)} in `{scenario}` "
                            f"({', '.join(f'{x:.2f}' for x in st.tv_ratio)})")  # fmt: skip
    return (
        f"Above {SMOOTH_TV_LIMIT:g}×: " + "; ".join(over) + "." if over
        else f"Every input stays within {SMOOTH_TV_LIMIT:g}× the ideal torque's total variation."
    )  # fmt: skip
