"""Plain-text tables of a tuning result (what ``fcc-pin tune`` prints)."""

from __future__ import annotations

from fcc_pin.experiments.tuning.protocol import TuningResult

__all__ = ["format_params", "format_tuning"]


def format_params(params: dict[str, float]) -> str:
    """``k=v`` pairs with 4 significant digits."""
    return " ".join(f"{k}={v:.4g}" for k, v in params.items()) or "(defaults)"


def format_tuning(result: TuningResult) -> str:
    """One line per (sensing, controller): chosen parameters, score, feasibility."""
    p = result.protocol
    lines = [
        f"tuning (config hash {result.config_hash}): budget {p.budget} parameter sets per "
        f"controller and sensing, {len(p.cases)} tuning cases, {p.n_runs()} runs in "
        f"{result.wall_time:.0f} s",
        "cases: " + "; ".join(c.label() for c in p.cases),
        "score: geometric mean over cases and joints of RMS / TDC's (paper's gains, ideal "
        "sensing); du/bound: mean|Δu| / (mean|Δu*| + M̄·mean|ã|), feasible ≤ "
        f"{p.chatter_factor:g}",
        f"{'sensing':<10}{'ctrl':<6}{'score':>10}{'du/bound':>9}{'feasible':>10}  parameters",
    ]
    for sensing, by in result.tuned.items():
        for name, tuned in by.items():
            chosen = tuned.chosen
            n_ok = sum(c.feasible for c in tuned.candidates)
            ok = f"{n_ok}/{len(tuned.candidates)}"
            flag = "" if tuned.feasible else "  (none feasible: closest)"
            lines.append(
                f"{sensing:<10}{name:<6}{chosen.score:10.3g}{chosen.du_ratio:9.2f}{ok:>10}  "
                f"{format_params(tuned.params)}{flag}"
            )
    return "\n".join(lines)
