"""Draw the README's picture: FCC against TDC on the paper's arm under normal friction.

Reads the two runs a reproduction wrote (``runs/normal/{tdc,fcc}``) and plots the tracking
error of both joints on a log scale (the largest |e| per 20-ms bin, so both the start
transient and the periodic steady state show), with the metrics window shaded.

Usage: ``fcc-pin reproduce --out results && python scripts/readme_figure.py results``
(writes ``docs/_static/fcc_vs_tdc.png``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fcc_pin import Result  # noqa: E402
from fcc_pin.runs.metrics import window_slice  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
BIN = 20  # samples per plotted point (20 ms at L = 1 ms)


def envelope(t: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bin centres (s) and the largest |e| (rad) of each bin."""
    n = (len(t) // BIN) * BIN
    return t[:n].reshape(-1, BIN).mean(axis=1), np.abs(e[:n]).reshape(-1, BIN).max(axis=1)


def main() -> None:
    """Plot ``OUT/runs/normal/{tdc,fcc}`` into docs/_static/fcc_vs_tdc.png."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="output directory of `fcc-pin reproduce`")
    parser.add_argument("--to", default=str(ROOT / "docs" / "_static" / "fcc_vs_tdc.png"))
    args = parser.parse_args()
    runs = {name: Result.load(Path(args.out) / "runs" / "normal" / name) for name in ("tdc", "fcc")}
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.3), sharey=True, layout="constrained")
    start = runs["fcc"].t[window_slice(runs["fcc"]).start]
    for j, ax in enumerate(axes):
        for name, colour in (("tdc", "tab:blue"), ("fcc", "tab:red")):
            r = runs[name]
            tb, eb = envelope(r.t, r.error[:, j])
            ax.semilogy(tb, eb, color=colour, lw=1.0, label=name.upper())
        ax.axvspan(start, runs["fcc"].t[-1], color="0.9", zorder=0)
        ax.set_title(f"joint {j + 1}", fontsize=10)
        ax.set_xlabel("time t (s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("|e| (rad), max per 20 ms")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2,
               frameon=False)  # fmt: skip
    fig.suptitle("FCC against TDC, paper's arm, normal friction (Fv = Fc = 50); grey: metrics "
                 "window", fontsize=10)  # fmt: skip
    Path(args.to).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.to, dpi=110)
    print(f"wrote {args.to}")


if __name__ == "__main__":
    main()
