"""Zero-phase smoothing and differentiation: a Savitzky–Golay fit on the log's own times.

For every sample k a polynomial of degree :data:`DEGREE` (cubic) is fitted by least
squares to the ``window`` samples centred on k (shifted inwards at the two ends) against
the actual times t_j − t_k; its value at t_k is the smoothed signal and its slope the
derivative. On uniform steps this is exactly the Savitzky–Golay filter (the same
symmetric weights for every interior sample, hence zero phase: ``scipy.signal.
savgol_filter`` gives the same numbers, ``tests/identification/test_filtering.py``);
on uneven steps it stays a local least-squares fit, so no resampling is needed. A cubic
fit reproduces polynomials up to degree 3 exactly, so on a smooth signal the error of
the slope is O((w·h)⁴) times the signal's fifth derivative (w the window, h the step).

The weights of the slope also bound the estimate's error on a non-smooth signal (a
torque held over each control period makes the true q̈ jump at every sample):
:func:`slope_weights` returns them, the tests derive their tolerances from their
1-norm.
"""

from __future__ import annotations

import numpy as np

from fcc_pin.errors import ConfigError

DEGREE = 3
"""Degree of the local polynomial."""


def check_window(window: int) -> int:
    """The window (samples) if it is odd and > DEGREE + 1, else a one-line ConfigError."""
    if isinstance(window, bool) or not isinstance(window, int) or window < DEGREE + 2 \
            or window % 2 == 0:  # fmt: skip
        raise ConfigError(
            f"--window = {window!r}: expected an odd number of samples >= {DEGREE + 2}"
        )
    return window


def _design(t: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Window start per sample, the local design matrices and their time scales."""
    n = t.shape[0]
    half = window // 2
    start = np.clip(np.arange(n) - half, 0, n - window)
    idx = start[:, None] + np.arange(window)[None, :]
    dt = t[idx] - t[:, None]
    scale = np.max(np.abs(dt), axis=1)
    x = dt / scale[:, None]
    design = x[:, :, None] ** np.arange(DEGREE + 1)[None, None, :]
    return idx, design, scale


def slope_weights(t: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    """Weights w_kj of the slope: derivative_k = Σ_j w_kj·x_j over j in ``idx[k]``.

    Returns:
        ``(idx, weights)``, both of shape ``(N, window)``; weights in 1/s.
    """
    idx, design, scale = _design(np.asarray(t, dtype=float), window)
    pinv = np.linalg.pinv(design)  # (N, DEGREE + 1, window)
    return idx, pinv[:, 1, :] / scale[:, None]


def local_polynomial(t: np.ndarray, x: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed value and time derivative of ``x`` at every sample (zero phase).

    Args:
        t: Strictly increasing times (s), shape ``(N,)``, N ≥ ``window``.
        x: Signal, shape ``(N,)`` or ``(N, n)`` (one column per joint, same filter).
        window: Odd number of samples of each local fit (≥ DEGREE + 2).

    Returns:
        ``(value, derivative)`` with the shape of ``x``; the derivative in x's unit per s.
    """
    check_window(window)
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    flat = x[:, None] if x.ndim == 1 else x
    idx, design, scale = _design(t, window)
    pinv = np.linalg.pinv(design)
    coefficients = np.einsum("kpw,kwj->kpj", pinv[:, :2, :], flat[idx])
    value = coefficients[:, 0, :]
    derivative = coefficients[:, 1, :] / scale[:, None]
    if x.ndim == 1:
        return value[:, 0], derivative[:, 0]
    return value, derivative
