"""Tracking metrics of the paper (MAV, RMS, Var) plus control effort and chattering."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from fcc_pin.errors import ConfigError
from fcc_pin.loop.result import Result, window_samples
from fcc_pin.loop.trajectory import make_trajectory


@dataclass(frozen=True)
class Metrics:
    """Per-joint summary of one run over a time window.

    Attributes:
        MAV: max |e| (rad).
        RMS: sqrt(mean e²) (rad).
        Var: population variance of e (rad²).
        max_u: max |u| (N·m).
        mean_du: mean |u_k − u_{k−1}| (N·m per sample), a chattering measure.
        window: (start, stop) times of the window (s).
    """

    MAV: list[float]
    RMS: list[float]
    Var: list[float]
    max_u: list[float]
    mean_du: list[float]
    window: tuple[float, float]

    def to_dict(self) -> dict[str, object]:
        """Plain dict for JSON."""
        data = asdict(self)
        data["window"] = list(self.window)
        return data


def error_metrics(error: np.ndarray) -> dict[str, np.ndarray]:
    """MAV, RMS and Var of an error array along axis 0.

    Args:
        error: Errors, shape ``(N, n)`` (rad).

    Returns:
        Per-column ``MAV`` (rad), ``RMS`` (rad) and ``Var`` (population, rad²).
    """
    error = np.asarray(error, dtype=float)
    if error.ndim == 1:
        error = error[:, None]
    if error.shape[0] == 0:
        raise ConfigError("metrics window holds no samples: expected at least one")
    return {
        "MAV": np.max(np.abs(error), axis=0),
        "RMS": np.sqrt(np.mean(error**2, axis=0)),
        "Var": np.var(error, axis=0),
    }


def _window(result: Result, window_periods: float | None) -> tuple[int, int]:
    """(samples of the run, samples of the window) of ``result``."""
    periods = result.config.metrics.window_periods if window_periods is None else window_periods
    ref_period = make_trajectory(result.config.trajectory, result.n_joints).period
    n_total = result.t.shape[0] if result.log_every == 1 else result.config.n_steps
    return n_total, window_samples(n_total, result.config.sim.period, ref_period, periods)


def window_slice(result: Result, window_periods: float | None = None) -> slice:
    """Rows of ``result``'s series in the last ``window_periods`` periods of the reference.

    A run shorter than the window is summarised over its whole length (the returned
    metrics state the window they used). For a decimated result (``log_every`` > 1)
    these are the kept rows inside the window; :func:`compute_metrics` uses every
    sample of it from ``result.tail``.
    """
    n_total, n_window = _window(result, window_periods)
    start = -(-(n_total - n_window) // result.log_every)
    return slice(start, result.t.shape[0])


def window_series(
    result: Result, window_periods: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every sample of the metrics window: t (s), e = q_d − q (rad) and u (N·m).

    Raises:
        ConfigError: When a decimated result did not keep that much of its end.
    """
    if result.log_every == 1:
        window = window_slice(result, window_periods)
        return result.t[window], result.error[window], result.u[window]
    _, n_window = _window(result, window_periods)
    tail = result.tail or {"t": np.empty(0)}
    if tail["t"].shape[0] < n_window:
        raise ConfigError(
            f"metrics.window_periods = {window_periods!r}: this run logged every "
            f"{result.log_every}th sample and kept only its last {tail['t'].shape[0]} "
            f"samples in full; expected a window of at most that many samples "
            "(or rerun with sim.log_every = 1)"
        )
    part = slice(tail["t"].shape[0] - n_window, tail["t"].shape[0])
    return tail["t"][part], tail["q_des"][part] - tail["q"][part], tail["u"][part]


def compute_metrics(result: Result, window_periods: float | None = None) -> Metrics:
    """MAV/RMS/Var of e = q_d − q and effort/chattering of u over the metrics window.

    Args:
        result: A simulation result (fully logged or decimated: the window's samples
            are always all there).
        window_periods: Periods of the reference at the end of the run; ``None`` uses
            ``result.config.metrics.window_periods`` (default 3, as in the paper).
    """
    t, error, u = window_series(result, window_periods)
    em = error_metrics(error)
    du = np.abs(np.diff(u, axis=0)).mean(axis=0) if u.shape[0] > 1 else np.zeros(u.shape[1])
    return Metrics(
        MAV=em["MAV"].tolist(),
        RMS=em["RMS"].tolist(),
        Var=em["Var"].tolist(),
        max_u=np.max(np.abs(u), axis=0).tolist(),
        mean_du=du.tolist(),
        window=(float(t[0]), float(t[-1])),
    )


def improvement(baseline: np.ndarray | list[float], other: np.ndarray | list[float]) -> np.ndarray:
    """Improvement of ``other`` over ``baseline`` in % (Remark 4): (b − o)/b·100.

    Args:
        baseline: Baseline values (e.g. TDC's Var per joint).
        other: Compared values (e.g. FCC's Var per joint).
    """
    b, o = np.asarray(baseline, dtype=float), np.asarray(other, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(b > 0, (b - o) / b * 100.0, np.nan)
