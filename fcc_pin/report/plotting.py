"""Matplotlib plumbing for the report's figures: pyplot-free figures, PNG output, decimation.

Every figure is a :class:`matplotlib.figure.Figure` attached to its own Agg canvas: no
pyplot, no global state. Lines are decimated (min/max per pixel column) so plotting
stays fast at screen resolution.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = [
    "DPI",
    "LINE_POINTS",
    "block_max",
    "decimate_minmax",
    "figure_legend",
    "new_figure",
    "save_figure",
    "spans_decades",
]

DPI = 110
"""Resolution of every PNG (dots per inch)."""

LINE_POINTS = 1200
"""Pixel columns a decimated line keeps (each holds its min and max sample)."""


def decimate_minmax(
    t: np.ndarray, y: np.ndarray, n_points: int = LINE_POINTS
) -> tuple[np.ndarray, np.ndarray]:
    """Shrink a line to ``2·n_points`` samples keeping each bin's min and max.

    Unlike striding, the envelope (spikes, chattering) survives, so the plot looks
    like the full-resolution one at screen resolution.

    Args:
        t: Sample times (s), shape ``(N,)``.
        y: Values, shape ``(N,)``.
        n_points: Number of bins.

    Returns:
        ``(t, y)`` of the decimated line (the input itself when it is short enough).
    """
    n = t.shape[0]
    if n <= 2 * n_points:
        return t, y
    size = -(-n // n_points)  # samples per bin (ceil)
    n_bins = -(-n // size)
    pad = n_bins * size - n
    blocks = np.concatenate([y, np.full(pad, y[-1])]).reshape(n_bins, size)
    base = np.arange(n_bins) * size
    i_lo = np.minimum(base + np.argmin(blocks, axis=1), n - 1)
    i_hi = np.minimum(base + np.argmax(blocks, axis=1), n - 1)
    index = np.empty(2 * n_bins, dtype=int)
    index[0::2] = np.minimum(i_lo, i_hi)
    index[1::2] = np.maximum(i_lo, i_hi)
    return t[index], y[index]


def block_max(
    t: np.ndarray, y: np.ndarray, n_points: int = LINE_POINTS
) -> tuple[np.ndarray, np.ndarray]:
    """Maximum of ``y`` over ``n_points`` equal blocks (an envelope for log axes).

    Args:
        t: Sample times (s), shape ``(N,)``.
        y: Values, shape ``(N,)``.
        n_points: Number of blocks.

    Returns:
        ``(t, y)``: each block's first time and its maximum (the input when short).
    """
    n = t.shape[0]
    if n <= n_points:
        return t, y
    edges = np.linspace(0, n, n_points + 1).astype(int)
    return t[edges[:-1]], np.maximum.reduceat(y, edges[:-1])


def new_figure(
    width: float,
    height: float,
    *,
    left: float = 0.8,
    right: float = 0.15,
    top: float = 0.6,
    bottom: float = 0.6,
    wspace: float = 0.25,
    hspace: float = 0.5,
) -> Figure:
    """A pyplot-free figure attached to an Agg canvas, with fixed margins.

    Fixed margins instead of a layout engine halve the drawing time (a layout
    engine measures every text twice).

    Args:
        width: Figure width (in).
        height: Figure height (in).
        left: Left margin (in).
        right: Right margin (in).
        top: Top margin (in), room for the title.
        bottom: Bottom margin (in), room for tick labels, x label and legend.
        wspace: Horizontal gap between axes (fraction of the mean axes width).
        hspace: Vertical gap between axes (fraction of the mean axes height).
    """
    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        top=1 - top / height,
        bottom=bottom / height,
        wspace=wspace,
        hspace=hspace,
    )
    return fig


def save_figure(fig: Figure, path: Path) -> Path:
    """Write ``fig`` as PNG to ``path``.

    The figure is left as it is and freed with its last reference: ``fig.clear()``
    re-initialised every axes for nothing (0.4 s over the report's 22 figures).

    Returns:
        ``path``.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", dpi=DPI)
    return path


def figure_legend(fig: Figure, handles_from: Axes, ncol: int) -> None:
    """One legend for the whole figure, centred below the axes.

    Args:
        fig: The figure.
        handles_from: Axes whose labelled artists make the legend.
        ncol: Wanted number of columns (at most 7 are used).
    """
    handles, labels = handles_from.get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=min(ncol, 7),
        frameon=False,
    )


def spans_decades(values: np.ndarray, ratio: float = 30.0) -> bool:
    """Whether the finite positive ``values`` span more than ``ratio`` (max/min)."""
    v = values[np.isfinite(values) & (values > 0)]
    return v.size > 1 and float(v.max() / v.min()) > ratio
