"""``fcc-pin identify --out DIR``: the fitted curves over the (q̇, τ − RNEA) cloud and a TOML."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fcc_pin.identification.fit import FrictionFit
from fcc_pin.identification.replay import ReplayResult


def write_identify_outputs(fit: FrictionFit, result: ReplayResult, dq: np.ndarray,
                           out: str | Path, robot_keys: dict[str, Any],
                           source: str) -> list[Path]:  # fmt: skip
    """Write ``identify.png`` (one panel per joint) and ``friction.toml`` into ``out``.

    Args:
        fit: The fitted friction.
        result: The identify result (measured τ, RNEA + fitted friction).
        dq: The filtered velocities the fit used (rad/s), (N, n).
        out: Output directory (created).
        robot_keys: ``[robot]`` keys of the snippet (``name`` or ``urdf`` …).
        source: The log's path, for the snippet's comment.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    n = len(result.joints)
    law = fit.torque(dq)
    cloud = result.residual + law  # τ − RNEA
    cols = min(n, 4)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 2.8 * rows), squeeze=False)
    for j, joint in enumerate(result.joints):
        ax = axes[j // cols, j % cols]
        step = max(1, dq.shape[0] // 4000)
        ax.plot(dq[::step, j], cloud[::step, j], ".", ms=1.5, alpha=0.4, color="0.4",
                label="τ − RNEA")  # fmt: skip
        grid = np.linspace(dq[:, j].min(), dq[:, j].max(), 400)
        curve = fit.torque(np.repeat(grid[:, None], n, axis=1))[:, j]
        ax.plot(grid, curve, color="C3", lw=1.4, label=f"fitted {fit.law}")
        if fit.law != "sigmoid" and fit.min_speed > 0:
            ax.axvspan(-fit.min_speed, fit.min_speed, color="C0", alpha=0.12, lw=0)
        ax.set_title(joint, fontsize=9)
        ax.set_xlabel("q̇ (rad/s)", fontsize=8)
        ax.set_ylabel("N·m", fontsize=8)
    for k in range(n, rows * cols):
        axes[k // cols, k % cols].axis("off")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    figure = out / "identify.png"
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    toml = out / "friction.toml"
    toml.write_text(fit.config_toml(robot_keys, source), encoding="utf-8")
    return [figure, toml]
