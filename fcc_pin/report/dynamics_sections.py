"""Report sections on what the paper claims but never measures.

The transient and convergence, the TDE error δ of eq. 14, and the smoothness of the
control inputs.

Each function returns Markdown lines; numbers come from
:mod:`fcc_pin.experiments.transient`, :mod:`fcc_pin.experiments.tde_error` and
:mod:`fcc_pin.experiments.inputs` (via the cached helpers of
:mod:`~fcc_pin.report.dynamics_claims`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.experiments.transient import (
    BAND_RAD,
    CONVERGENCE_FRACTION,
    OFFSET_RAD,
    Transients,
)
from fcc_pin.report.comparison import PAPER_TRIO
from fcc_pin.report.dynamics_claims import PEAK_LIMIT, SMOOTH_TV_LIMIT, smoothness, tde_stats
from fcc_pin.report.format import image, num, table
from fcc_pin.report.labels import caption_for, controller_label, controller_order

__all__ = ["inputs_section", "tde_section", "transient_section"]


def _seconds(x: float) -> str:
    """A time (s) for a table, ``never`` for ``inf``."""
    return "never" if not np.isfinite(x) else f"{x:.3f}"


def _figure(figures: Mapping[str, Path], name: str, directory: Path) -> list[str]:
    """A captioned image and a blank line, or nothing when ``name`` was not written."""
    fig = figures.get(name)
    return [image(fig, directory, caption_for(fig)), ""] if fig is not None else []


def _transient_rows(transients: Transients) -> list[list[str]]:
    """One row per (start, scenario, controller) with the transient metrics per joint."""
    rows = []
    for (start, scenario, name), m in transients.metrics.items():
        c = m.cycle_rms.mean(axis=1)
        rows.append([
            f"`{start}`", f"`{scenario}`", controller_label(name),
            ", ".join(num(x) for x in m.peak_first_cycle),
            ", ".join(_seconds(x) for x in m.settling_time),
            ", ".join(_seconds(x) for x in m.convergence_time),
            num(c[0]) if c.size else "n/a", num(c[1]) if c.size > 1 else "n/a",
            num(c[-1]) if c.size else "n/a",
            f"{c[0] / c[1]:.1f}" if c.size > 1 and c[1] > 0 else "n/a",
        ])  # fmt: skip
    return rows


def _transient_findings(transients: Transients) -> list[str]:
    """Sentences: who has the smallest peak and the fastest settling/convergence, per start."""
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
    return out


def transient_section(
    transients: Transients | None, figures: Mapping[str, Path], directory: Path
) -> list[str]:
    """The transient and convergence of TDC, NTSM and FCC from three starts.

    Args:
        transients: From :func:`~fcc_pin.experiments.transient.run_transients`; ``None``
            writes "Not run.".
        figures: Available PNGs by file name.
        directory: Where the report is written (figure links are relative to it).
    """
    lines = ["### Transient and convergence", ""]
    if transients is None:
        return [*lines, "Not run.", ""]
    lines += [
        'The paper claims FCC is best "in both transient and steady-state aspects" (§4.3) '
        'and has a "faster convergence rate" (§4.3, §5), but measures only the last three '
        "cycles and does not state its initial state. We run TDC, NTSM and FCC from three "
        f"starts: on the reference (our default), at rest (θ̇(0) = 0) and offset by "
        f"{OFFSET_RAD:g} rad on every joint. Our definitions (the paper gives none): *peak* = "
        "max |e| over the first reference cycle; *settling* = the time after which |e| stays "
        f'≤ {BAND_RAD:g} rad ("never": not within the band even in the last cycle); '
        "*convergence* = the time after which e stays within "
        f"{CONVERGENCE_FRACTION:.0%} of its largest deviation from its own periodic steady "
        "state (the last cycle at the same phase); per-cycle RMS is the mean over joints.",
        "",
        table(
            (
                "start",
                "scenario",
                "controller",
                "peak j1, j2 (rad)",
                "settling j1, j2 (s)",
                "convergence j1, j2 (s)",
                "RMS cycle 1 (rad)",
                "RMS cycle 2 (rad)",
                "RMS last cycle (rad)",
                "cycle 1 / cycle 2",
            ),
            _transient_rows(transients),
        ),  # fmt: skip
        "",
        *(f"- {s}" for s in _transient_findings(transients)),
        "",
    ]
    for start in transients.starts():
        lines += _figure(figures, f"transient_{start}.png", directory)
    return lines + _figure(figures, "convergence.png", directory)


def tde_section(
    reproduction: Reproduction, figures: Mapping[str, Path], directory: Path
) -> list[str]:
    """The TDE error δ of eq. 14 for the TDE controllers, and FCC's compensation f.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
        figures: Available PNGs by file name.
        directory: Where the report is written (figure links are relative to it).
    """
    rows = []
    for scenario, by in reproduction.results.items():
        for name in controller_order(n for n in by if n in PAPER_TRIO):
            st = tde_stats(by[name])
            has_f = name == "fcc"
            rows.append([
                f"`{scenario}`", controller_label(name),
                ", ".join(num(x, 3) for x in st["rms_delta"]),
                ", ".join(num(x, 3) for x in st["max_delta"]),
                ", ".join(num(x, 3) for x in st["rms_f"]) if has_f else "—",
                ", ".join(num(x, 3) for x in st["rms_residual"]),
                ", ".join(f"{x:.1%}" for x in st["cancelled"]) if has_f else "—",
                ", ".join(f"{x:.3f}" for x in st["corr"]) if has_f else "—",
            ])  # fmt: skip
    return [
        "### The TDE error δ (eq. 14) and how FCC's f compensates it",
        "",
        "In simulation the true H̄ is known: the torque is held over each period, so "
        "u_k = M̄·a_k + H̄_k exactly with a_k = (θ̇_{k+1} − θ̇_k)/L, the period-mean "
        'acceleration that `sensing.acceleration = "ideal"` feeds TDE. Hence '
        "δ_k = M̄⁻¹(H̄_k − Ĥ_k) = M̄⁻¹[(u − M̄·a)_k − (u − M̄·a)_{k−1}], computed from the "
        "logs (`fcc_pin.experiments.tde_error`); it equals γ_k − a_k (eq. 14) to round-off. "
        "TDC's error dynamics are driven by δ (eq. 15), FCC's by the residual δ − f (eq. 20). "
        "Over the metrics window, per joint (rad/s²); *cancelled* = 1 − RMS(δ − f)/RMS(δ):",
        "",
        table(
            (
                "scenario",
                "controller",
                "RMS δ",
                "max |δ|",
                "RMS f",
                "RMS of the residual",
                "cancelled",
                "corr(δ, f)",
            ),
            rows,
        ),  # fmt: skip
        "",
        *(f"- {s}" for s in _tde_findings(reproduction)),
        "",
        *_figure(figures, "tde_error.png", directory),
    ]


def _tde_findings(reproduction: Reproduction) -> list[str]:
    """Sentences comparing FCC's δ, residual and TDC's δ (ratios over scenarios, joints)."""
    own, residual = [], []
    for by in reproduction.results.values():
        if "fcc" in by and "tdc" in by:
            f, t = tde_stats(by["fcc"]), tde_stats(by["tdc"])
            own += list(f["rms_delta"] / t["rms_delta"])
            residual += list(t["rms_delta"] / f["rms_residual"])
    if not own:
        return []
    larger = sum(1 for r in own if r > 1)
    return [
        f"FCC's own TDE error δ has {min(own):.2f}× to {max(own):.2f}× the RMS of TDC's; it is "
        f"larger in {larger}/{len(own)} (scenario, joint) cases"
        + (
            ": FCC does not shrink δ itself (its torque changes more between periods)."
            if larger > len(own) / 2
            else "."
        ),
        f"What FCC suppresses is the effect of δ: f follows δ, and the residual δ − f has "
        f"{min(residual):.1f}× to {max(residual):.1f}× less RMS than TDC's δ.",
    ]


def inputs_section(reproduction: Reproduction) -> list[str]:
    """The smoothness of TDC's, NTSM's and FCC's control inputs against the ideal torque."""
    rows, over = [], []
    for scenario, by in reproduction.results.items():
        for name in controller_order(n for n in by if n in PAPER_TRIO):
            st = smoothness(by[name])
            if np.any(st["tv_ratio"] > SMOOTH_TV_LIMIT):
                over.append(f"{controller_label(name)} in `{scenario}` "
                            f"({', '.join(f'{x:.2f}' for x in st['tv_ratio'])})")  # fmt: skip
            rows.append([
                f"`{scenario}`", controller_label(name),
                ", ".join(f"{x:.3f}" for x in st["tv_ratio"]),
                ", ".join(f"{x:.4f}" for x in st["peak_ratio"]),
                str(int(np.sum(st["clipped"]))),
            ])  # fmt: skip
    verdict = (
        f"Above {SMOOTH_TV_LIMIT:g}×: " + "; ".join(over) + "." if over
        else f"Every input stays within {SMOOTH_TV_LIMIT:g}× the ideal torque's total variation."
    )  # fmt: skip
    return [
        "### Control inputs: smooth, constrained, jitter",
        "",
        "The paper calls the inputs smooth, limited, constrained and free of jitter "
        "(§4.1–4.3) without a measure. Ours compares u with the jitter-free torque that tracks "
        "the reference exactly, u* = RNEA(θ_d, θ̇_d, θ̈_d) + Fv·θ̇_d + Fc·sgn(θ̇_d) "
        "(`fcc_pin.experiments.inputs`): TV/TV* is the total variation Σ|Δu| over the metrics "
        f"window relative to u*'s (smooth: ≤ {SMOOTH_TV_LIMIT:g}); peak/peak* = max|u| / "
        f"max|u*| (constrained: ≤ {PEAK_LIMIT:g} and nothing clipped).",
        "",
        table(("scenario", "controller", "TV/TV* j1, j2", "peak/peak* j1, j2", "clipped"), rows),
        "",
        f"- {verdict}",
        "",
    ]
