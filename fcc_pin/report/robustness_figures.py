"""Figures of the robustness study: RMS error and chattering per case and controller."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fcc_pin.experiments.analysis.findings import Robustness

__all__ = ["write_robustness_figures"]


def write_robustness_figures(study: Robustness, directory: Path) -> list[Path]:
    """Bar charts of RMS error and chattering per case and controller (PNG)."""
    from matplotlib.figure import Figure

    cases = list(study.metrics)
    names = list(next(iter(study.metrics.values())))
    x = np.arange(len(cases))
    width = 0.8 / len(names)
    paths = []
    for key, label, fname in (
        ("RMS", "RMS tracking error, mean of joints (rad)", "robustness_rms.png"),
        ("mean_du", "chattering mean|u_k − u_{k−1}|, mean of joints (N·m)", "robustness_du.png"),
    ):
        fig = Figure(figsize=(11, 5.5), layout="constrained")
        ax = fig.add_subplot()
        for i, name in enumerate(names):
            values = [np.mean(getattr(study.metrics[c][name], key)) for c in cases]
            ax.bar(x + (i - (len(names) - 1) / 2) * width, values, width, label=name.upper())
        ax.set_yscale("log")
        ax.set_xticks(x, cases, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(label)
        ax.set_title("FCC vs TDC/NTSM beyond the paper (normal friction + one change)")
        ax.legend()
        ax.grid(True, axis="y", which="both", alpha=0.3)
        path = directory / fname
        fig.savefig(path, dpi=110)
        paths.append(path)
    return paths
