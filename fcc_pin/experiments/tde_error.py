"""The TDE error δ of eq. 14, computed from a run's logs, and how FCC's f compensates it.

Over period k the torque u_k is held, so the plant obeys u_k = M̄·a_k + H̄_k exactly,
with a_k = (q̇_{k+1} − q̇_k)/L the period-mean acceleration and H̄_k the period-mean of
eq. 3's H̄. The TDE element estimates Ĥ_k = u_{k−1} − M̄·â_{k−1}; with
``sensing.acceleration = "ideal"`` â_{k−1} = a_{k−1}, so Ĥ_k = H̄_{k−1} and eq. 14 reads

    δ_k = M̄⁻¹(H̄_k − Ĥ_k) = M̄⁻¹[(u_k − M̄·a_k) − (u_{k−1} − M̄·a_{k−1})]  (rad/s²),

the change of u − M̄·q̈ between periods. Before t = 0 the controller assumes
u_{−1} = 0 and â_{−1} = 0, so δ_0 = M̄⁻¹·H̄_0. Substituting the control law gives
δ_k = γ_k − a_k (eq. 14; for FCC γ_f of eq. 18, which contains f): the tests check
that identity against the logged references, errors and f. The closed-loop error
dynamics are ë + K_D·ė + K_P·e = δ for TDC (eq. 15) and δ − f for FCC (eq. 20), so
the *residual* δ − f is what drives FCC's tracking error.

Nothing here touches the loop: everything is post-processing of a
:class:`~fcc_pin.loop.result.Result`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcc_pin.loop.result import Result

__all__ = ["TdeError", "tde_error", "tde_error_stats"]


@dataclass(frozen=True)
class TdeError:
    """δ of eq. 14 and FCC's compensation per period, shape ``(N − 1, n)``.

    Attributes:
        t: Period start times t_k (s), shape ``(N − 1,)``.
        delta: TDE error δ_k (rad/s²).
        f: The fuzzy compensation f_k the controller added to γ (rad/s²; zeros for a
            controller without ``f``).
        residual: δ_k − f_k (rad/s²), what is left to drive the error dynamics.
    """

    t: np.ndarray
    delta: np.ndarray
    f: np.ndarray
    residual: np.ndarray


def tde_error(result: Result) -> TdeError:
    """δ of eq. 14 from the logs of a run with ideal sensing.

    Args:
        result: A run of a TDE controller (``controller.mbar`` resolved, as every
            result's config is) with ``sensing.acceleration = "ideal"`` and no noise,
            quantisation or delay.

    Returns:
        The :class:`TdeError`.

    Raises:
        ValueError: When the run's sensing is not ideal or it has no M̄.
    """
    sensing = result.config.sensing
    if sensing.acceleration != "ideal" or not getattr(sensing, "is_ideal", True):
        raise ValueError(
            "tde_error needs sensing.acceleration = 'ideal' and exact sensing: "
            "only then is the controller's acceleration the period-mean one"
        )
    mbar = getattr(result.config.controller, "mbar", None)
    if mbar is None or isinstance(mbar, str):
        raise ValueError(f"controller.mbar = {mbar!r}: expected the resolved M̄ (kg·m²)")
    mbar = np.broadcast_to(np.asarray(mbar, dtype=float), (result.n_joints,))
    period = result.config.sim.period
    accel = (result.dq[1:] - result.dq[:-1]) / period
    h_bar = result.u[:-1] - mbar * accel
    delta = np.empty_like(h_bar)
    delta[0] = h_bar[0] / mbar
    delta[1:] = (h_bar[1:] - h_bar[:-1]) / mbar
    f = result.traces.get("f")
    f = np.zeros_like(delta) if f is None else np.asarray(f, dtype=float)[:-1]
    return TdeError(t=result.t[:-1], delta=delta, f=f, residual=delta - f)


def _rms(x: np.ndarray) -> np.ndarray:
    """RMS per column."""
    return np.sqrt(np.mean(x**2, axis=0))


def tde_error_stats(result: Result, start_time: float) -> dict[str, np.ndarray]:
    """Summary of δ, f and δ − f from ``start_time`` (s) on, per joint.

    Args:
        result: As for :func:`tde_error`.
        start_time: Start of the window (s), e.g. the metrics window's.

    Returns:
        ``rms_delta``, ``max_delta``, ``rms_f``, ``rms_residual`` (rad/s²),
        ``cancelled`` (1 − RMS(δ − f)/RMS(δ), the share of δ that f cancels) and
        ``corr`` (correlation of f with δ; NaN without f).
    """
    err = tde_error(result)
    w = err.t >= start_time - 1e-12
    delta, f, residual = err.delta[w], err.f[w], err.residual[w]
    rms_delta = _rms(delta)
    has_f = bool(np.any(f))
    corr = np.array(
        [
            np.corrcoef(delta[:, j], f[:, j])[0, 1] if has_f else np.nan
            for j in range(delta.shape[1])
        ]
    )
    return {
        "rms_delta": rms_delta,
        "max_delta": np.max(np.abs(delta), axis=0),
        "rms_f": _rms(f),
        "rms_residual": _rms(residual),
        "cancelled": 1.0 - _rms(residual) / rms_delta,
        "corr": corr,
    }
