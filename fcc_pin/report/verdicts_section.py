"""Section 6.4: three verdicts per controller-comparison claim, and the summary's lines.

Renders the :class:`~fcc_pin.experiments.analysis.findings.FairVerdicts` a
:class:`~fcc_pin.experiments.analysis.findings.Findings` carries: each comparative
claim of section 6.2 judged with the paper's parameters, with every compared controller
tuned by one protocol under ideal sensing, and under realistic sensing; what changes; the
protocol and its numbers; the parameters every controller ran with; the evaluation runs;
and the delayed TDE loop that makes realistic sensing hard at the paper's M̄. Computes
nothing but formatting.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from fcc_pin.experiments.analysis.findings import FairVerdict, FairVerdicts, Findings
from fcc_pin.report.format import table, yes_no
from fcc_pin.report.labels import controller_label

__all__ = ["verdicts_section", "verdicts_summary"]

_TRIO: tuple[str, ...] = ("tdc", "ntsm", "fcc")
_HEAD = "### 6.4 Three verdicts: paper's parameters, equal tuning, realistic sensing"


def _numbers(rows: Sequence[FairVerdict]) -> str:
    return ", ".join(r.number for r in rows) or "none"


def _count(data: FairVerdicts, k: int) -> str:
    tested = [r.holds[k] for r in data.rows if r.holds[k] is not None]
    return f"{sum(bool(h) for h in tested)}/{len(tested)}"


def verdicts_summary(findings: Findings) -> list[str]:
    """The summary's bullets: the three counts and which verdicts change."""
    data = findings.verdicts
    if data is None:
        why = findings.verdicts_missing or "not computed"
        return [f"- Three verdicts per controller-comparison claim: not available ({why})."]
    counts = "; ".join(f"{label}: {_count(data, k)}" for k, label in enumerate(data.labels))
    tuning = [r for r in data.rows if "tuning" in r.change(data.conditions)]
    sensing = [r for r in data.rows if "sensing" in r.change(data.conditions)]
    steady = [r for r in data.rows if r.change(data.conditions) == "none"]
    return [
        f"- The {len(data.rows)} sub-parts of section 6.2 that compare controllers, judged "
        f"three times (section 6.4), hold in — {counts}.",
        f"- Changes with tuning (paper's parameters → equal tuning, ideal sensing): "
        f"{_numbers(tuning)}; with sensing (equal tuning, ideal → realistic): "
        f"{_numbers(sensing)}; the same under all three: {_numbers(steady)}.",
    ]


def verdicts_section(findings: Findings) -> list[str]:
    """Section 6.4 as Markdown lines (a one-line note when there are no verdicts)."""
    data = findings.verdicts
    if data is None:
        why = findings.verdicts_missing or "not computed"
        return [_HEAD, "", f"Not available: {why}. Run `fcc-pin reproduce --retune`.", ""]
    rows = [
        (r.number, r.where, r.claim, *(yes_no(h) for h in r.holds), r.change(data.conditions))
        for r in data.rows
    ]
    tuned = [k for k, c in enumerate(data.conditions) if c != "paper"]
    evidence = [(r.number, data.labels[k], r.measured[k]) for r in data.rows for k in tuned]
    return [
        _HEAD,
        "",
        *_intro(data),
        "",
        table(("#", "section", "claim (as in 6.2)", *data.labels, "changes with"), rows),
        "",
        *_protocol_text(data),
        "",
        "The parameters each controller ran with (M̄ in kg·m², k1, k2 in 1/s; a "
        "controller's other keys at their defaults); a tuned row gives the feasible "
        "candidates of its budget, its tuning score (geometric mean over the tuning cases "
        "and joints of RMS / the reference's) and its largest mean|Δu| / (mean|Δu*| + "
        "M̄·mean|ã|):",
        "",
        table(
            ("condition", "controller", "parameters", "feasible", "score", "Δu ratio"),
            _parameter_rows(data),
        ),  # fmt: skip
        "",
        "The evaluation runs from the reference start (the paper's cases): mean RMS over "
        "the joints (rad) over the last three cycles · mean|Δu| per joint (N·m per sample) "
        "over the same window · samples clipped at the effort limit over the whole run:",
        "",
        table(
            ("condition", "scenario", *(controller_label(n) for n in _TRIO)), _run_rows(data)
        ),  # fmt: skip
        "",
        *_delay_text(data.delay),
        "What each tuned verdict rests on (the paper's parameters' are in 6.2):",
        "",
        table(("#", "condition", "measured"), evidence),
        "",
    ]


def _intro(data: FairVerdicts) -> list[str]:
    return [
        "Every sub-part of 6.2 that compares controllers, judged by the same code on three "
        "sets of runs of the paper's cases. *Paper's parameters*: the runs above — FCC as "
        "published with η = 2000 (the paper states no η; our default, chosen for a 5× "
        "margin to instability, not for RMS), and the baselines at our defaults, which were "
        "tuned for RMS on these very cases (NTSM's K1 = 10⁴ at the edge of that grid, "
        "close to a high-gain linear law), under ideal sensing, where high gain costs "
        "nothing: the comparisons there set a tuned NTSM against an untuned FCC. *Equal "
        "tuning, ideal* and *equal tuning, realistic*: TDC, NTSM, FCC, IVF and FLS all "
        "tuned by one protocol with one budget, on tuning cases that are not the "
        "evaluation cases, under ideal sensing and under `sensing.preset = realistic` "
        "(19-bit encoder, velocity and TDE acceleration by differences, one sample of "
        "delay, read-out noise; `fcc_pin.presets` gives the sources), and judged under "
        "the same sensing. CTC stays the untuned reference. The `fcc-tuned` rows "
        "elsewhere in this report (η = 10⁴, s_max = 2, chosen by our earlier sweep on "
        "the evaluation cases themselves) are not this protocol's.",
    ]


def _protocol_text(data: FairVerdicts) -> list[str]:
    p = data.protocol
    if not p:
        return ["The tuning protocol of these verdicts was not recorded."]
    cases = "; ".join(p["cases"])
    refs = "; ".join(
        f"{case.split(' (')[0]}: RMS {', '.join(f'{x:.3g}' for x in rms)} rad, mean|Δu*| "
        f"{', '.join(f'{x:.3g}' for x in du)} N·m"
        for case, rms, du in zip(p["cases"], p["reference_rms"], p["ideal_du"], strict=False)
    )
    noise = p["noise_acc"][0] if p.get("noise_acc") else []
    return [
        f"**The protocol** (version {p['version']}, {p['runs']} runs in "
        f"{p['wall_time_s']:.0f} s, cached in `fcc_pin/data/tuned.json`, configuration hash "
        f"`{data.config_hash}`; this report reads the cache, `fcc-pin reproduce --retune` "
        f"reruns it). {p['budget']} parameter sets per controller and sensing: half its "
        "defaults and a seeded Latin hypercube over its own parameters, M̄ and (TDC, FCC, "
        "IVF, FLS) the error-dynamics gains k1, k2 — each range the same for every "
        "controller that has the parameter — then four rounds of draws in a box a quarter "
        f"of each range wide around the best set so far. Tuning cases: {cases}. The score "
        "is the geometric mean over cases and joints of the RMS error over the last three "
        "cycles divided by that of TDC at the paper's gains under ideal sensing on the same "
        "case and joint, so every case weighs the same (the first version averaged raw "
        "RMS, and the case with the largest errors chose alone). The rules, the same for "
        "every controller: no divergence; on every joint and case mean|Δu| ≤ "
        f"{p['chatter_factor']:g} × (mean|Δu*| + M̄·mean|ã|), u* the torque that tracks the "
        "case exactly (inverse dynamics plus eq. 41's friction), ã the error of the "
        "sensed TDE acceleration (0 under ideal sensing; realistic: "
        f"{', '.join(f'{x:.3g}' for x in noise)} rad/s² mean, per joint), M̄ the "
        "candidate's own — every TDE law passes M̄·ã to its torque, so a bound without it "
        "would leave none feasible under realistic sensing; at most "
        f"{100 * p['clip_fraction']:g} % of a case's samples clipped at the effort limit "
        f"({', '.join(str(x) for x in p['clip_limits'])}). The references ({refs}).",
    ]


def _fmt_params(params: Mapping[str, float]) -> str:
    return " ".join(f"{k} = {v:.4g}" for k, v in params.items()) or "defaults"


def _parameter_rows(data: FairVerdicts) -> list[tuple[str, ...]]:
    labels = dict(zip(data.conditions, data.labels, strict=True))
    rows = []
    for condition, name, params, note in data.parameters:
        text = _fmt_params(params)
        if condition == "paper" and name == "fcc":
            text += " (the paper's setting of these verdicts: the paper states no η; our default)"
        if "candidates" in note:
            ok = f"{note['feasible_candidates']}/{note['candidates']}"
            if not note["feasible"]:
                ok += f" (none; closest: {note['why']})"
            score, ratio = _g(note["tuning_score"]), _g(note["tuning_du_ratio"])
        else:
            ok, score, ratio = "—", "—", "—"
        rows.append((labels[condition], controller_label(name), text, ok, score, ratio))
    return rows


def _g(x: Any) -> str:
    return "—" if x is None else f"{float(x):.3g}"


def _run_rows(data: FairVerdicts) -> list[tuple[str, ...]]:
    labels = dict(zip(data.conditions, data.labels, strict=True))
    cell: dict[tuple[str, str], dict[str, str]] = {}
    for condition, scenario, name, rms, du, clipped, status in data.runs:
        if name not in _TRIO:
            continue
        text = status if rms is None else (
            f"{rms:.3g} · {', '.join(f'{x:.3g}' for x in du)} · {clipped}"
        )  # fmt: skip
        cell.setdefault((condition, scenario), {})[name] = text
    return [(labels[c], f"`{s}`", *(by.get(n, "—") for n in _TRIO)) for (c, s), by in cell.items()]


def _delay_text(d: Mapping[str, Any] | None) -> list[str]:
    if d is None:
        return []
    posture = ", ".join(f"{x:.2g}" for x in d["posture"])
    return [
        f"**Why TDC clips under realistic sensing at the paper's gains** (M̄ = "
        f"{d['mbar']:g} kg·m², k1 = 10, k2 = 70 1/s): it is the delayed TDE loop, not a "
        f"defect of the simulation. With {d['delay']} sample of delay TDE pairs the "
        "torque it applied last, u_(k−1), with the acceleration of its newest reading, "
        "(a_(k−2) + a_(k−3))/2; per mode the loop is u_k = u_(k−1) − r·(u_(k−2) + "
        "u_(k−3))/2 + …, r = λ(M⁻¹M̄), stable only for r < 2√2 − 2 ≈ 0.83 (r < 2 "
        f"without delay). Along the paper's reference λ_max reaches {d['lambda_max']:.3g} "
        f"at θ = ({posture}) rad, and the linearised loop's spectral radius reaches "
        f"{d['rho_delayed']:.4g} with the delay ({100 * d['unstable_fraction']:.3g} % of "
        f"the period above 1) against {d['rho_undelayed']:.4g} without it. Simulated "
        f"(TDC at k1 = 10, k2 = 70 1/s, realistic sensing, `none`): {_runs_text(d)}. "
        "Aligning the "
        "torque with the delayed reading does not help at this M̄: u_(k−2) puts a root at "
        "z = −1 for every r, and (u_(k−2) + u_(k−3))/2 lengthens the loop's delay and "
        "makes its slow mode unstable (`scripts/tde_pairing.py` runs both). A smaller M̄ "
        "alone fails the other way (the slow "
        "TDE mode needs M̄ above ≈ L·M·K_P/K_D): the window opens for smaller k1, k2. The "
        "tuning therefore searches M̄, k1 and k2 for every law that has them, under both "
        "sensings.",
        "",
    ]


def _runs_text(d: Mapping[str, Any]) -> str:
    return (
        "; ".join(
            f"M̄ = {r['mbar']:g}, delay {r['delay']}: {r['clipped']} samples clipped, mean RMS "
            + ("diverged" if r["rms"] is None else f"{r['rms']:.3g} rad")
            for r in d.get("runs", ())
        )
        or "not run"
    )
