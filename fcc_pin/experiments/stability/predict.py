"""TDC's stability boundaries predicted from the linearised sampled-data loop.

Two predictions, both from :mod:`fcc_pin.experiments.stability.linear`:

- **frozen** (the classical frozen-time test): the loop must be stable with M frozen at
  every posture θ of the reference, i.e. max_θ ρ(A(M(θ))) < 1. Postures are
  :data:`POSTURES` samples of one reference period (the whole motion for a quintic).
- **periodic** (Floquet): for a periodic reference the linearised loop along it is a
  periodic linear system; it is stable iff the monodromy matrix Φ = Π_k A(M(θ(t_k)))
  over one period (N = T/L samples) has ρ(Φ) < 1. We report ρ(Φ)^{1/N}, the mean
  growth per sample, so both numbers compare with 1. M(θ(t)) is held constant over
  each of :data:`BLOCKS` blocks of the period (A^m by repeated squaring), which changes
  ρ by < 1e-7 on the paper's arm against the sample-by-sample product.

The frozen test asks for stability at every posture and is conservative when the arm
only passes through its worst postures; the periodic one is the linear answer for the
motion actually simulated. Both ignore C, G and friction, which TDE cancels one sample
late; saturation, noise and quantisation are not modelled.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fcc_pin.experiments.stability.bisection import Boundary, Search, run_searches
from fcc_pin.experiments.stability.linear import LoopModel, closed_loop_matrices, spectral_radius
from fcc_pin.loop.trajectory import SineTrajectory
from fcc_pin.model.mbar import mass_matrices, reference_times

__all__ = ["BLOCKS", "POSTURES", "Predictor", "periodic_reference"]

POSTURES = 400
"""Reference postures of the frozen test."""

BLOCKS = 400
"""Blocks of constant M per reference period in the periodic test."""

PREDICTED_RTOL = 1e-3
"""Relative tolerance of the predicted boundaries (they cost no simulation)."""


def periodic_reference(trajectory: object) -> float | None:
    """The common period (s) of a sine reference, ``None`` when there is none.

    A sine reference is periodic with the slowest joint's period T when every joint's
    frequency is an integer multiple of the slowest one (within 1e-9).
    """
    if not isinstance(trajectory, SineTrajectory):
        return None
    ratio = trajectory.frequency / trajectory.frequency.min()
    if np.all(np.abs(ratio - np.round(ratio)) < 1e-9):
        return trajectory.period
    return None


@dataclass
class Predictor:
    """Spectral radii of the linearised TDC loop of one robot and reference.

    Args:
        robot: The :class:`~fcc_pin.model.robot.Robot`.
        trajectory: The run's (resolved) reference.
        model: The loop model at the given gains (:func:`~.linear.loop_model`).
    """

    robot: object
    trajectory: object
    model: LoopModel

    def __post_init__(self) -> None:
        t = reference_times(self.trajectory, None, POSTURES)
        self.times = t
        self.mass = mass_matrices(self.robot, self.trajectory.evaluate(t)[0])  # type: ignore[attr-defined]
        self.period = periodic_reference(self.trajectory)
        self._block_mass: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def frozen(self, model: LoopModel | None = None) -> float:
        """The largest ρ(A(M(θ))) over the reference postures (1 = the boundary)."""
        return float(spectral_radius(self.mass, model or self.model).max())

    def frozen_worst_time(self, model: LoopModel | None = None) -> float:
        """Reference time (s) of the posture with the largest frozen ρ."""
        return float(self.times[int(np.argmax(spectral_radius(self.mass, model or self.model)))])

    def _blocks(self, n_samples: int) -> tuple[np.ndarray, np.ndarray]:
        """(mass matrices at the block mid-times, samples per block) for N samples."""
        if n_samples not in self._block_mass:
            edges = np.unique(np.round(np.linspace(0, n_samples, BLOCKS + 1)).astype(int))
            reps = np.diff(edges)
            mid = (edges[:-1] + 0.5 * reps) * (self.period / n_samples)  # type: ignore[operator]
            mass = mass_matrices(self.robot, self.trajectory.evaluate(mid)[0])  # type: ignore[attr-defined]
            self._block_mass[n_samples] = (mass, reps)
        return self._block_mass[n_samples]

    def periodic(self, model: LoopModel | None = None) -> float | None:
        """ρ(Φ)^{1/N} of the monodromy over one reference period, ``None`` if aperiodic."""
        model = model or self.model
        if self.period is None:
            return None
        n_samples = max(1, int(round(self.period / model.period)))
        mass, reps = self._blocks(n_samples)
        matrices = closed_loop_matrices(mass, model)
        product = np.eye(matrices.shape[1])
        log_scale = 0.0
        for a, m in zip(matrices, reps, strict=True):
            product = np.linalg.matrix_power(a, int(m)) @ product
            scale = float(np.abs(product).max())
            if not math.isfinite(scale) or scale == 0.0:
                return math.inf if not math.isfinite(scale) else 0.0
            product /= scale
            log_scale += math.log(scale)
        rho = float(np.abs(np.linalg.eigvals(product)).max())
        if rho == 0.0:
            return 0.0
        return math.exp((math.log(rho) + log_scale) / n_samples)

    def boundaries(self, kind: str = "frozen") -> dict[str, Boundary]:
        """Predicted L_max, M̄ scale range and delay_max for ``kind`` (frozen/periodic).

        Returns:
            ``"L_max"``, ``"mbar_min"``, ``"mbar_max"``, ``"delay_max"`` → boundary.
        """
        radius: Callable[[LoopModel], float | None] = (
            self.frozen if kind == "frozen" else self.periodic
        )
        m0 = self.model
        L0 = float(m0.period)
        searches = [
            Search("L_max", L0, True, L0 * 1e-3, 0.5, 2.0, PREDICTED_RTOL),
            Search("mbar_max", 1.0, True, 1e-3, 1e3, 1.25, PREDICTED_RTOL),
            Search("mbar_min", 1.0, False, 1e-4, 1e3, 2.0, PREDICTED_RTOL),
            Search("delay_max", 0, True, 0, 64, integer=True),
        ]

        def variant(search: Search, x: float) -> LoopModel:
            if search.key == "L_max":
                return m0.with_(period=x)
            if search.key == "delay_max":
                return m0.with_(delay=int(x))
            return m0.with_(mbar=x * m0.mbar)

        def evaluate(points: list[tuple[Search, float]]) -> list[bool]:
            out = []
            for search, x in points:
                rho = radius(variant(search, x))
                out.append(rho is not None and rho < 1.0)
            return out

        return run_searches(searches, evaluate, k=1, max_rounds=200)
