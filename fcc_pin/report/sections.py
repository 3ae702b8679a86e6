"""Report sections built from one input each: the model check, the metrics, the studies.

Each function returns the section as Markdown lines (joined by newlines in the report).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fcc_pin.experiments.analysis.findings import SCENARIOS, Findings
from fcc_pin.report.format import image, joint_cols, num, pct, table, yes_no
from fcc_pin.report.labels import (
    FIGURE_KINDS,
    caption_for,
    controller_label,
    controller_order,
    scenario_title,
)

if TYPE_CHECKING:
    from fcc_pin.experiments.analysis.findings import Studies
    from fcc_pin.model.check import ModelCheckReport

__all__ = ["metrics_rows", "model_check_section", "results_section", "study_section"]


# ----------------------------------------------------------------------------- 2. model check


def model_check_section(report: ModelCheckReport | None) -> list[str]:
    """Section 2: the paper's model (eqs. 38–40) checked against Pinocchio, with its errata.

    Args:
        report: From :func:`fcc_pin.model.check.check_model`; ``None`` writes "Not run.".
    """
    lines = ["## 2. The paper's model checked against Pinocchio (errata)", ""]
    if report is None:
        return [*lines, "Not run.", ""]
    p = report.params
    lines += [
        f"`fcc_pin.model.check.check_model()` compared eqs. 38–40 with Pinocchio over "
        f"{report.n_states} random states (seed {report.seed}, tolerance {report.tol:g}). "
        f"Arm: l1 = {p.l1:g}, l2 = {p.l2:g}, lc1 = {p.lc1:g}, lce = {p.lce:g}, I1 = {p.I1:g}, "
        f"Ie = {p.Ie:g}, m1 = {p.m1:g}, me = {p.me:g}, δe = {p.delta_e:g}.",
        "",
        table(
            ("quantity", "max |Δ|", "verdict"), [(q, f"{d:.3e}", v) for q, d, v in report.rows()]
        ),
        "",
        _errata_summary(report),
        "",
        "Further errata the code follows (DESIGN.md §3): eq. 11 drops a θ̈ (TDE uses "
        "u(t − L) − M̄·θ̈(t − L), as in eq. 9); the proof writes k1 where k2 is meant; "
        "l2 never enters the dynamics.",
        "",
    ]
    return lines


def _errata_summary(report: ModelCheckReport) -> str:
    """How many quantities differ as the errata predict, and the gravity error A (N·m)."""
    errata = [q for q, _d, v in report.rows() if "erratum" in v]
    unexpected = [q for q, _d, v in report.rows() if "unexpected" in v]
    return (
        f"{len(errata)} quantities differ as the errata predict; "
        f"{'none' if not unexpected else len(unexpected)} differ unexpectedly"
        f"{': ' + '; '.join(unexpected) if unexpected else ''}. The printed G is off by "
        f"A·cos θ1 with A = m1(l1² − lc1²)·g/l1 = {report.gravity_error_amplitude:.4f} N·m "
        f"(least-squares coefficient over the samples: {report.gravity_error_coefficient:+.4f} "
        "N·m): eq. 40's e1 should read m1·l1·lc1 − I1 − m1·lc1². Eq. 39's C is not an "
        "erratum in the paper's own terms: the paper uses only the product C·θ̇, which is "
        "right, and never claims Ṁ − 2C is skew-symmetric. It is a valid factorisation of the "
        "Coriolis and centrifugal torques, not the Christoffel one, so Ṁ − 2C is not "
        "skew-symmetric for it (only θ̇ᵀ(Ṁ − 2C)θ̇ = 0): it cannot be used where that property "
        'is needed (e.g. passivity-based control). The check\'s "erratum" label on those two '
        'rows means "differs from Pinocchio\'s Christoffel C, as expected".'
    )


# ----------------------------------------------------------------------------- 3. results


def results_section(
    findings: Findings, figures: Mapping[str, Path], directory: Path
) -> list[str]:
    """Section 3: per scenario the metrics table and its figures, then the cross-scenario ones.

    Args:
        findings: The findings (the reproduction's metrics and improvements).
        figures: Available PNGs by file name (e.g. ``"normal_error.png"``); missing ones
            are left out.
        directory: Where the report is written (figure links are relative to it).
    """
    metrics = findings.reproduction.metrics
    window = next(iter(next(iter(metrics.values())).values())).window if metrics else (0, 0)
    lines = [
        "## 3. Results per scenario",
        "",
        f"Metrics over the metrics window ({window[0]:.1f}–{window[1]:.1f} s); ΔVar% is Remark "
        "4's (Var_TDC − Var)/Var_TDC; mean|Δu| is the mean of |u_k − u_{k−1}| (chattering); "
        "clipped counts samples clipped at the effort limit.",
        "",
    ]
    for scenario in metrics:
        level = SCENARIOS.get(scenario)
        title = scenario_title(scenario)
        if level is not None and "Fv" not in title:
            title += f" (Fv = Fc = {level:g})"
        header, rows = metrics_rows(findings, scenario)
        lines += [f"### `{scenario}`: {title}", "", table(header, rows), ""]
        names = [f"{scenario}_{kind}.png" for kind in FIGURE_KINDS]
        lines += _figure_lines(figures, names, directory)
    return lines + _figure_lines(
        figures, ("improvement_vs_paper.png", "rms_vs_friction.png"), directory
    )


def _figure_lines(figures: Mapping[str, Path], names: Iterable[str], directory: Path) -> list[str]:
    """A captioned image (and a blank line) for each of ``names`` found in ``figures``."""
    lines: list[str] = []
    for name in names:
        fig = figures.get(name)
        if fig is not None:
            lines += [image(fig, directory, caption_for(fig)), ""]
    return lines


def metrics_rows(findings: Findings, scenario: str) -> tuple[list[str], list[list[str]]]:
    """The metrics table of one scenario: header and one row per controller.

    Columns per joint: MAV, RMS (rad), Var (rad²), ΔVar% vs TDC, max|u| and mean|Δu|
    (N·m); then the number of samples clipped at the effort limit.

    Args:
        findings: The findings (metrics, improvements over TDC, the runs' clipping).
        scenario: A key of ``findings.reproduction.metrics``.

    Returns:
        ``(header, rows)``, controllers in display order.
    """
    reproduction = findings.reproduction
    by = reproduction.metrics[scenario]
    names = controller_order(by)
    n = len(by[names[0]].RMS)
    gains = findings.improvements.get(scenario, {})
    header = (
        ["controller"]
        + joint_cols("MAV (rad)", n)
        + joint_cols("RMS (rad)", n)
        + joint_cols("Var (rad²)", n)
        + joint_cols("ΔVar% vs TDC", n)
        + joint_cols("max|u| (N·m)", n)
        + joint_cols("mean|Δu| (N·m)", n)
        + ["clipped"]
    )
    rows = []
    for name in names:
        m = by[name]
        g = gains.get(name, [math.nan] * n) if name != "tdc" else ["—"] * n
        r = reproduction.results.get(scenario, {}).get(name)
        clipped = (
            int(np.sum(r.saturation_count))
            if r is not None and r.saturation_count is not None
            else 0
        )
        rows.append(
            [controller_label(name)]
            + [num(x) for x in m.MAV]
            + [num(x) for x in m.RMS]
            + [num(x) for x in m.Var]
            + [x if isinstance(x, str) else pct(x) for x in g]
            + [num(x) for x in m.max_u]
            + [num(x, 3) for x in m.mean_du]
            + [str(clipped)]
        )
    return header, rows


# ----------------------------------------------------------------------------- 7. studies


def substep_check_lines(check: Any) -> list[str]:
    """The reproduction's own convergence check (:mod:`fcc_pin.experiments.substep_check`)."""
    if check is None:
        return []
    n = check.substeps
    columns = ["scenario", "controller", f"Var({n}) j1, j2 (rad²)", f"Var({2 * n}) j1, j2 (rad²)",
               "change j1, j2 (%)", "estimated distance from converged j1, j2 (%)"]  # fmt: skip
    rows = [
        [r["scenario"], r["controller"].upper(), ", ".join(f"{v:.4e}" for v in r["var_n"]),
         ", ".join(f"{v:.4e}" for v in r["var_2n"]),
         ", ".join(f"{v:+.2f}" for v in r["change_pct"]),
         ", ".join(f"{v:+.2f}" for v in r["estimated_distance_pct"])]
        for r in check.rows
    ]  # fmt: skip
    return [
        "### Convergence check of this report's numbers", "",
        f"TDC and FCC rerun in the friction scenarios at {2 * n} sub-steps instead of {n} "
        f"(`{check.integrator}`); the integrators are first order in h, so the distance of "
        "the reported Var from the converged value is about −2 × the change.", "",
        table(columns, rows), "", *[f"- {f}" for f in check.findings()], "",
    ]  # fmt: skip


def study_section(
    studies: Studies | None, figures: Mapping[str, Path], directory: Path, check: Any = None
) -> list[str]:
    """Section 8: what the paper leaves open, measured (one subsection per study).

    Args:
        studies: A :class:`~fcc_pin.experiments.studies.Studies`; ``None`` says how to
            run them.
        figures: Available PNGs by file name (each study names its figure).
        directory: Where the report is written (figure links are relative to it).
        check: The reproduction's
            :class:`~fcc_pin.experiments.substep_check.SubstepCheck`, or ``None``.
    """
    lines = ["## 8. What the paper leaves open, measured", ""]
    if studies is None:
        return [
            *lines,
            "The open-choice studies (η and s_max, integrator, convergence over 5–100 "
            "sub-steps for three integrators, q̈ source, initial state) were not run: "
            "`fcc-pin reproduce --studies` runs them (a few minutes on two cores).", "",
            *substep_check_lines(check),
        ]  # fmt: skip
    lines += [
        f"{studies.n_runs} distinct simulations"
        f"{' (quick variant: short runs)' if studies.quick else ''}, "
        f"{studies.wall_time:.1f} s wall time ({studies.cpu_time:.1f} s of simulation loops). "
        "Each study varies one choice around the base configuration and runs TDC and FCC.",
        "",
    ]
    lines += _beats_everywhere(studies) + _checks_at_a_glance(studies)
    lines += substep_check_lines(check)
    for i, study in enumerate(studies, start=1):
        lines += [f"### 8.{i} {study.title}", "", study.question, ""]
        rows = [[_study_cell(r.get(c)) for c in study.columns] for r in study.rows]
        lines += [table(study.columns, rows), ""]
        fig = figures.get(study.figure_name)
        if fig is not None:
            lines += [image(fig, directory, f"Study: {study.title}"), ""]
        lines += [f"- {f}" for f in study.findings] + [""]
    return lines


def _beats_everywhere(studies: Studies) -> list[str]:
    """One sentence: whether FCC beats TDC under every setting of every study."""
    beats = {
        st.title: st.checks.get(
            "fcc_beats_tdc_everywhere", st.checks.get("fcc_beats_tdc_at_every_stable_eta")
        )
        for st in studies
    }
    known = [v for v in beats.values() if v is not None]
    if not known:
        return []
    fails = (
        "" if all(known) else f" (fails in: {', '.join(t for t, v in beats.items() if v is False)})"
    )
    return [
        "FCC beats TDC under every setting of every study (every scenario, every stable "
        f"η): {yes_no(all(known))}" + fails + ".",
        "",
    ]


def _checks_at_a_glance(studies: Studies) -> list[str]:
    """The table of every study's checks and whether each holds."""
    summary = [
        (study.title, name.replace("_", " "), yes_no(flag))
        for study in studies
        for name, flag in study.checks.items()
    ]
    if not summary:
        return []
    return ["### Robustness at a glance", "", table(("study", "check", "holds"), summary), ""]


def _study_cell(x: Any) -> str:
    """A study table cell: floats via :func:`~fcc_pin.report.format.num`, ``None`` → n/a."""
    if isinstance(x, float):
        return num(x)
    return "n/a" if x is None else str(x)
