"""Section 6.4: three verdicts per controller-comparison claim, and the summary's line.

Renders the :class:`~fcc_pin.experiments.analysis.findings.VerdictData` a
:class:`~fcc_pin.experiments.analysis.findings.Findings` carries (read from
``fcc_pin/data/verdicts.json`` or rerun by ``fcc-pin reproduce --retune``): the verdict
of each claim under the paper's parameters, equal tuning with ideal sensing and equal
tuning with realistic sensing; the numbers behind each; the tuning protocol; the
parameters every controller ran with; and the delayed TDE loop that makes realistic
sensing hard for every TDE law at the paper's M̄. Computes nothing but formatting.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from fcc_pin.experiments.analysis.findings import CONDITION_LABELS, Findings, VerdictData
from fcc_pin.report.format import table, yes_no
from fcc_pin.report.labels import controller_label

__all__ = ["verdicts_section", "verdicts_summary"]

_SCENARIOS: tuple[str, ...] = ("normal", "significant")
"""The scenarios whose runs the evidence table lists (the claims' scenarios)."""


def verdicts_summary(findings: Findings) -> list[str]:
    """The summary's bullet: which verdicts change with tuning or sensing."""
    data = findings.verdicts
    if data is None:
        why = findings.verdicts_missing or "not computed"
        return [f"- Three verdicts per controller-comparison claim: not available ({why})."]
    changed = [c for c in data.claims if c.change() != "none"]
    head = (
        f"- Equal tuning and realistic sensing (section 6.4): of claims "
        f"{_numbers(c.number for c in data.claims)}, "
    )
    if not changed:
        return [head + "no verdict changes with tuning or sensing."]
    parts = [f"{c.number} changes with {c.change()}" for c in changed]
    steady = [c.number for c in data.claims if c.change() == "none"]
    tail = f"; {_numbers(steady)} keep their verdict" if steady else ""
    return [head + "; ".join(parts) + tail + "."]


def _numbers(numbers: Any) -> str:
    return ", ".join(str(n) for n in numbers)


def verdicts_section(findings: Findings) -> list[str]:
    """Section 6.4 as Markdown lines (a one-line note when there are no verdicts)."""
    head = ["### 6.4 Three verdicts: paper's parameters, equal tuning, realistic sensing", ""]
    data = findings.verdicts
    if data is None:
        why = findings.verdicts_missing or "not computed"
        return [*head, f"Not available: {why}. Run `fcc-pin reproduce --retune`.", ""]
    conditions = list(data.runs)
    rows = [
        (str(c.number), c.where, c.claim, *(yes_no(c.holds(k)) for k in conditions), c.change())
        for c in data.claims
    ]
    evidence = [
        (str(c.number), CONDITION_LABELS[v.condition], v.measured)
        for c in data.claims
        for v in c.verdicts
    ]
    return [
        *head,
        *_protocol_text(data),
        "",
        table(("claim", "section", "claim (our reading)",
               *(CONDITION_LABELS[k] for k in conditions), "changes with"), rows),  # fmt: skip
        "",
        "The numbers behind each verdict (per joint; RMS and Var in rad and rad², "
        "transients in rad and s):",
        "",
        table(("claim", "condition", "measured"), evidence),
        "",
        "The parameters each controller ran with (M̄ in kg·m²; a controller's other keys "
        "at their defaults). Under *paper's parameters* FCC runs at η = 2000, the paper's "
        "setting, and the baselines at our defaults:",
        "",
        table(("condition", "controller", "parameters", "feasible candidates",
               "tuning mean RMS (rad)", "max mean|Δu| / mean|Δu*|"),
              _parameter_rows(data)),  # fmt: skip
        "",
        "The evaluation runs (the paper's cases, from the reference start): mean RMS over "
        "the joints over the last three cycles, mean|Δu| per joint (N·m per sample) and "
        "samples clipped at the effort limit over the whole run:",
        "",
        table(("condition", "scenario", *(controller_label(n) for n in _TRIO)),
              _run_rows(data.stored_runs or data.run_table())),  # fmt: skip
        "",
        *_delay_text(data),
        "The `fcc-tuned` rows elsewhere in this report are FCC at η = 10 000, s_max = 2, "
        "chosen by our earlier sweep on the paper's evaluation cases themselves: they are "
        "not tuned by this protocol, and their comparisons are not equal-tuning verdicts; "
        "the FCC of the two equal-tuning conditions above is.",
        "",
    ]


_TRIO: tuple[str, ...] = ("tdc", "ntsm", "fcc")


def _protocol_text(data: VerdictData) -> list[str]:
    p = data.protocol
    if not p:
        return ["The tuning protocol of these verdicts was not recorded."]
    ideal = "; ".join(
        f"{case.split(' (')[0]}: {', '.join(f'{x:.3g}' for x in du)}"
        for case, du in zip(p["cases"], p["ideal_du"], strict=False)
    )
    return [
        "Each claim that compares controllers, judged three times: with the paper's "
        "parameters (as in the sections above), and with every compared controller (TDC, "
        "NTSM, FCC, IVF, FLS; CTC stays the untuned reference) tuned by one protocol under "
        "ideal and under realistic sensing (`sensing.preset = realistic`: 19-bit encoder, "
        "velocity and TDE acceleration by differences, one sample of delay, read-out "
        "noise), then judged on the paper's cases under the same sensing.",
        "",
        f"The protocol (version {p['version']}): {p['budget']} parameter sets per controller "
        "and sensing — its defaults and a seeded Latin hypercube over its own parameters, "
        "M̄ and (TDC, FCC, IVF, FLS) the error-dynamics gains k1, k2 — on tuning cases that "
        "are not the paper's "
        f"({'; '.join(p['cases'])}). It minimises the mean RMS error over joints and cases, "
        "subject to the same rules for every controller: no divergence; on every joint "
        f"and case mean|Δu| ≤ {p['chatter_factor']:g} × mean|Δu*|, where u* is the torque "
        "that tracks the case exactly (inverse dynamics plus eq. 41's friction; "
        f"mean|Δu*| in N·m per sample: {ideal}); at most "
        f"{100 * p['clip_fraction']:g} % of a case's samples clipped at the effort limit. "
        f"{p['runs']} runs (cached in `fcc_pin/data/tuned.json`, configuration hash "
        f"`{data.config_hash}`; this report reads the cache, `fcc-pin reproduce --retune` "
        "reruns the tuning and the verdicts).",
        "",
        "Version 1 bounded chattering by 2 × TDC's mean|Δu| at the paper's gains in the "
        "same case: without friction TDC's input moves barely more than u*, so that bound "
        "was the strictest exactly where friction is absent, and under realistic sensing "
        "TDC at the paper's M̄ is itself unstable near θ = (0, 0) (below), so the reference "
        "was a broken loop and no FCC or IVF candidate was feasible. u* depends on the "
        "task only; the factor leaves room for the encoder noise that every TDE law passes "
        "to u through M̄ under realistic sensing.",
    ]


def _parameter_rows(data: VerdictData) -> list[tuple[str, ...]]:
    rows = []
    for condition, runs in data.runs.items():
        notes = data.tuning_notes.get(condition, {})
        for name, params in runs.params.items():
            note: Mapping[str, Any] = notes.get(name, {})
            shown = params or note.get("params", {})
            text = " ".join(f"{k} = {v:.4g}" for k, v in shown.items()) or "defaults"
            if condition == "paper" and name == "fcc":
                text += " (the paper's setting)"
            if "candidates" in note:
                ok = f"{note['feasible_candidates']}/{note['candidates']}"
                if not note["feasible"]:
                    ok += f" (none: closest, {note['why']})"
                score = f"{note['tuning_score']:.3g}"
                ratio = f"{note['tuning_du_ratio']:.3g}"
            else:
                ok, score, ratio = "—", "—", "—"
            rows.append((CONDITION_LABELS[condition], controller_label(name), text, ok, score,
                         ratio))  # fmt: skip
    return rows


def _run_rows(runs: Sequence[Mapping[str, Any]]) -> list[tuple[str, ...]]:
    cell: dict[tuple[str, str], dict[str, str]] = {}
    for r in runs:
        if r["start"] != "reference" or r["scenario"] not in _SCENARIOS:
            continue
        if r["RMS"] is None:
            text = f"{r['status']}"
        else:
            rms = sum(r["RMS"]) / len(r["RMS"])
            du = ", ".join(f"{x:.3g}" for x in r["mean_du"])
            text = f"{rms:.3g} · {du} · {r['clipped']}"
        cell.setdefault((r["condition"], r["scenario"]), {})[r["controller"]] = text
    return [
        (CONDITION_LABELS[c], f"`{s}`", *(by.get(n, "—") for n in _TRIO))
        for (c, s), by in cell.items()
    ]


def _delay_text(data: VerdictData) -> list[str]:
    d = data.delay
    if d is None:
        return []
    posture = ", ".join(f"{x:.2g}" for x in d.posture)
    return [
        f"Why realistic sensing is hard at the paper's M̄ = {d.mbar:g} kg·m²: with "
        f"{d.delay} sample of delay TDE pairs the torque it knows it applied, u_(k−1), with "
        "the acceleration of its newest reading, (a_(k−2) + a_(k−3))/2, and the loop "
        "u_k = u_(k−1) − r·(u_(k−2) + u_(k−3))/2 + … is stable only for r = λ(M⁻¹M̄) < "
        f"2√2 − 2 ≈ 0.83 (< 2 without delay). Along the paper's reference λ_max reaches "
        f"{d.lambda_max:.3g} at θ = ({posture}) rad; the linearised loop's spectral radius "
        f"reaches {d.rho_delayed:.3g} with the delay ({100 * d.unstable_fraction:.3g} % of "
        f"the period above 1) against {d.rho_undelayed:.4g} without it. This is the "
        "physics of a delayed TDE loop, not a defect of our loop: pairing u_(k−2) instead "
        "puts a root at z = −1 for every r. A smaller M̄ alone fails the other way (a slow "
        "TDE loop needs M̄ > L·M·K_P/K_D): at k1 = 10, k2 = 70 no M̄ is stable with the "
        "delay, smaller k1, k2 open the window. Hence the protocol searches M̄, k1 and k2 "
        "for every law that has them.",
        "",
    ]
