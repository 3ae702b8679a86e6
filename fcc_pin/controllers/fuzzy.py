"""Single-input fuzzy logic system of eqs. 21–22.

Each joint has M fuzzy sets on the sliding variable s with Gaussian memberships
μ_m(s) = exp(−((s − c_m)/σ_m)²). With singleton fuzzification, product inference
and centre-average defuzzification the output is f = θᵀψ(s), where
ψ_m(s) = μ_m(s)/Σ_j μ_j(s) are the *fuzzy basis functions* (they sum to one).

The basis is evaluated in a shifted form, exp(−(z_m − min_j z_j)) with
z_m = ((s − c_m)/σ_m)², which is algebraically identical to eq. 22 but never
divides 0 by 0 when |s| lies far outside the sets (where every μ underflows).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from fcc_pin.errors import ConfigError


@dataclass(frozen=True)
class FuzzyPartition:
    """Fuzzy sets of every joint.

    Attributes:
        centres: Set centres c, shape ``(n_joints, n_sets)`` (same unit as s).
        widths: Set widths σ > 0, shape ``(n_joints, n_sets)``.
    """

    centres: np.ndarray
    widths: np.ndarray

    @property
    def n_sets(self) -> int:
        """Number of fuzzy sets per joint."""
        return int(self.centres.shape[1])


def uniform_partition(
    n_joints: int, n_sets: int, s_max: np.ndarray | float, width: float | None = None
) -> FuzzyPartition:
    """Sets with centres evenly spread over [−s_max, s_max] (NB … PB for five sets).

    Args:
        n_joints: Number of joints.
        n_sets: Number of sets per joint (odd numbers put one set at zero).
        s_max: Outermost centre per joint (or one for all).
        width: Width σ as a fraction of the spacing between centres; ``None`` means
            1.0 (neighbouring sets cross at μ = e^{-1/4} ≈ 0.78).

    Returns:
        The partition.
    """
    if n_sets < 1:
        raise ConfigError(f"controller.n_sets = {n_sets}: expected at least 1 fuzzy set")
    s_max = np.broadcast_to(np.asarray(s_max, dtype=float), (n_joints,))
    unit = np.linspace(-1.0, 1.0, n_sets) if n_sets > 1 else np.zeros(1)
    centres = s_max[:, None] * unit[None, :]
    spacing = 2.0 * s_max / (n_sets - 1) if n_sets > 1 else s_max.copy()
    fraction = 1.0 if width is None else float(width)
    widths = np.repeat((fraction * spacing)[:, None], n_sets, axis=1)
    return FuzzyPartition(centres=centres, widths=widths)


def memberships(s: np.ndarray | float, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Gaussian memberships μ_m(s) of eq. 21 for one joint.

    Args:
        s: Input value(s), any shape ``S``.
        centres: Set centres, shape ``(M,)``.
        widths: Set widths, shape ``(M,)``.

    Returns:
        Array of shape ``S + (M,)``.
    """
    s = np.asarray(s, dtype=float)[..., None]
    return np.exp(-(((s - centres) / widths) ** 2))


def basis(s: np.ndarray | float, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Normalised fuzzy basis ψ(s) of eq. 22 for one joint (sums to one over sets).

    Args:
        s: Input value(s), any shape ``S``.
        centres: Set centres, shape ``(M,)``.
        widths: Set widths, shape ``(M,)``.

    Returns:
        Array of shape ``S + (M,)``.
    """
    s = np.asarray(s, dtype=float)[..., None]
    z = ((s - centres) / widths) ** 2
    mu = np.exp(-(z - z.min(axis=-1, keepdims=True)))
    return mu / mu.sum(axis=-1, keepdims=True)


@numba.njit(cache=True)
def basis_into(s: float, centres: np.ndarray, widths: np.ndarray, out: np.ndarray) -> None:
    """Write ψ(s) of one joint into ``out`` (the allocation-free form of :func:`basis`)."""
    m = centres.shape[0]
    zmin = math.inf
    for j in range(m):
        d = (s - centres[j]) / widths[j]
        out[j] = d * d
        if out[j] < zmin:
            zmin = out[j]
    total = 0.0
    for j in range(m):
        out[j] = math.exp(-(out[j] - zmin))
        total += out[j]
    for j in range(m):
        out[j] /= total
