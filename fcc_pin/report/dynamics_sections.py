"""Report sections on what the paper claims but never measures.

The transient and convergence, the TDE error δ of eq. 14, and the smoothness of the
control inputs.

Each function returns Markdown lines rendered from a
:class:`~fcc_pin.experiments.analysis.findings.Findings`: its transient metrics, TDE
statistics, input smoothness and the sentences the analysis computed from them.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from fcc_pin.experiments.analysis.findings import (
    BAND_RAD,
    CONVERGENCE_FRACTION,
    OFFSET_RAD,
    PAPER_TRIO,
    PEAK_LIMIT,
    SMOOTH_TV_LIMIT,
    Findings,
    Transients,
)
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


def _transient_rows(findings: Findings, transients: Transients) -> list[list[str]]:
    """One row per (start, scenario, controller) with the transient metrics per joint."""
    rows = []
    for (start, scenario, name), m in transients.metrics.items():
        c = findings.cycle_rms[(start, scenario, name)]
        rows.append([
            f"`{start}`", f"`{scenario}`", controller_label(name),
            ", ".join(num(x) for x in m.peak_first_cycle),
            ", ".join(_seconds(x) for x in m.settling_time),
            ", ".join(_seconds(x) for x in m.convergence_time),
            num(c[0]) if c.size else "n/a", num(c[1]) if c.size > 1 else "n/a",
            num(c[-1]) if c.size else "n/a",
            "n/a" if (r := findings.first_cycle_ratio[(start, scenario, name)]) is None
            else f"{r:.1f}",
        ])  # fmt: skip
    return rows


def transient_section(
    findings: Findings, figures: Mapping[str, Path], directory: Path
) -> list[str]:
    """The transient and convergence of TDC, NTSM and FCC from three starts.

    Args:
        findings: The findings; without transients the section says "Not run.".
        figures: Available PNGs by file name.
        directory: Where the report is written (figure links are relative to it).
    """
    lines = ["### Transient and convergence", ""]
    transients = findings.transients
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
            _transient_rows(findings, transients),
        ),  # fmt: skip
        "",
        *(f"- {s}" for s in findings.transient_sentences),
        "",
    ]
    for start in transients.starts():
        lines += _figure(figures, f"transient_{start}.png", directory)
    return lines + _figure(figures, "convergence.png", directory)


def tde_section(findings: Findings, figures: Mapping[str, Path], directory: Path) -> list[str]:
    """The TDE error δ of eq. 14 for the TDE controllers, and FCC's compensation f.

    Args:
        findings: The findings (their TDE statistics and sentences).
        figures: Available PNGs by file name.
        directory: Where the report is written (figure links are relative to it).
    """
    rows = []
    for scenario, by in findings.reproduction.results.items():
        for name in controller_order(n for n in by if n in PAPER_TRIO):
            st = findings.tde[(scenario, name)]
            has_f = name == "fcc"
            rows.append([
                f"`{scenario}`", controller_label(name),
                ", ".join(num(x, 3) for x in st.rms_delta),
                ", ".join(num(x, 3) for x in st.max_delta),
                ", ".join(num(x, 3) for x in st.rms_f) if has_f else "—",
                ", ".join(num(x, 3) for x in st.rms_residual),
                ", ".join(f"{x:.1%}" for x in st.cancelled) if has_f else "—",
                ", ".join(f"{x:.3f}" for x in st.corr) if has_f else "—",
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
        *(f"- {s}" for s in findings.tde_sentences),
        "",
        *_figure(figures, "tde_error.png", directory),
    ]


def inputs_section(findings: Findings) -> list[str]:
    """The smoothness of TDC's, NTSM's and FCC's control inputs against the ideal torque."""
    rows = []
    for scenario, by in findings.reproduction.results.items():
        for name in controller_order(n for n in by if n in PAPER_TRIO):
            st = findings.smoothness[(scenario, name)]
            rows.append([
                f"`{scenario}`", controller_label(name),
                ", ".join(f"{x:.3f}" for x in st.tv_ratio),
                ", ".join(f"{x:.4f}" for x in st.peak_ratio),
                str(int(np.sum(st.clipped))),
            ])  # fmt: skip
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
        f"- {findings.input_sentence}",
        "",
    ]
