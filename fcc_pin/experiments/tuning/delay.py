"""Why TDC at the paper's gains clips under realistic sensing: the delayed TDE loop.

Under the ``realistic`` preset TDC at the paper's gains clips without friction, and only
with both the one-sample delay and the finite-difference q̈. The loop as implemented
pairs the torque the controller knows it applied, u_{k−1}, with the acceleration of the
newest reading it has, (q_{k−1} − 2q_{k−2} + q_{k−3})/L², which for a held torque is
(a_{k−2} + a_{k−3})/2: TDE then runs u_k = u_{k−1} − M̄·M⁻¹·(u_{k−2} + u_{k−3})/2 + …:
with r = λ(M⁻¹M̄) its characteristic polynomial z³ − z² + (r/2)·z + r/2 has every root
inside the unit circle only for r < 2√2 − 2 ≈ 0.83 (against r < 2 without delay, eq.
12). This is the physics of a delayed TDE loop, not an inconsistency to fix: pairing
instead u_{k−2} (the torque of the delayed reading) gives u_k = u_{k−2} − …, whose
characteristic polynomial z³ − (1 − r/2)·z + r/2 has the root z = −1 for every r =
λ(M⁻¹M̄) — a mode on the unit circle, no better.

:func:`delay_stability` measures it along a reference with the linearised loop of
:mod:`fcc_pin.experiments.stability.linear` (the same pairing as the simulation): the
largest λ(M⁻¹M̄) and the spectral radius ρ with and without the delay.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.stability.linear import LoopModel, spectral_radius
from fcc_pin.loop.simulation import PAPER_MBAR
from fcc_pin.loop.trajectory import make_trajectory
from fcc_pin.model.mbar import mass_matrices
from fcc_pin.model.robot import load_robot_from_config
from fcc_pin.presets import SENSING_PRESETS
from fcc_pin.runs import RunOutcome

__all__ = ["DELAY_RUNS", "DelayStability", "delay_runs", "delay_stability"]

DELAY_RUNS: tuple[tuple[float, int], ...] = ((PAPER_MBAR, 1), (PAPER_MBAR, 0), (0.12, 1))
"""(M̄ in kg·m², delay in samples) of :func:`delay_runs`: the paper's M̄ with and without
the delay, and an M̄ with λ_max(M⁻¹M̄) ≈ 0.82 < 2√2 − 2 with it."""


@dataclass(frozen=True)
class DelayStability:
    """The TDE loop along one period of a reference, with and without the delay.

    Attributes:
        mbar: The scalar M̄ (kg·m²).
        delay: The delay of the delayed case (samples).
        lambda_max: Largest eigenvalue of M(θ)⁻¹M̄ along the reference.
        posture: θ (rad) where it is largest.
        rho_undelayed: Largest spectral radius without the delay.
        rho_delayed: Largest spectral radius with the delay.
        unstable_fraction: Share of the period's postures with ρ > 1 under the delay.
        samples: Postures evaluated (one period).
        runs: Simulated evidence (:func:`delay_runs`): per run its ``mbar`` (kg·m²),
            ``delay`` (samples), ``clipped`` samples and mean ``rms`` (rad, ``None`` when
            it diverged), TDC at k1 = 10, k2 = 70 1/s under realistic sensing, ``none``.
    """

    mbar: float
    delay: int
    lambda_max: float
    posture: tuple[float, ...]
    rho_undelayed: float
    rho_delayed: float
    unstable_fraction: float
    samples: int
    runs: tuple[dict[str, Any], ...] = ()

    def to_json(self) -> dict[str, Any]:
        """Plain dict."""
        data = asdict(self)
        data["posture"] = list(self.posture)
        data["runs"] = [dict(r) for r in self.runs]
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> DelayStability:
        """Rebuild from :meth:`to_json`."""
        runs = tuple(dict(r) for r in data.get("runs", ()))
        return cls(**{**data, "posture": tuple(data["posture"]), "runs": runs})


def delay_stability(
    base: RunConfig | None = None,
    mbar: float = PAPER_MBAR,
    samples: int = 800,
    k1: float = 10.0,
    k2: float = 70.0,
) -> DelayStability:
    """The delayed and undelayed TDC loop along one period of ``base``'s reference.

    The sensing is the ``realistic`` preset's velocity, acceleration and delay; the
    gains are TDC's defaults (k1 = 10, k2 = 70 1/s) with the scalar ``mbar``.

    Args:
        base: The configuration whose robot and reference to use (default: the paper's).
        mbar: M̄ (kg·m²), the same on every joint.
        samples: Postures over one reference period.
        k1: Error-dynamics gain k1 (1/s).
        k2: Error-dynamics gain k2 (1/s).
    """
    base = default_base_config() if base is None else base
    robot = load_robot_from_config(base.robot)
    n = robot.model.nv
    trajectory = make_trajectory(base.trajectory, n)
    t = np.linspace(0.0, trajectory.time_scale, samples, endpoint=False)
    q, _, _ = trajectory.evaluate(t)
    mass = mass_matrices(robot, q)
    bar = np.full(n, float(mbar))
    lam = np.array([np.linalg.eigvals(np.linalg.solve(m, np.diag(bar))).real.max() for m in mass])
    realistic = SENSING_PRESETS["realistic"]
    model = LoopModel(mbar=bar, kd=np.full(n, k1 + k2), kp=np.full(n, k1 * k2),
                      period=float(base.sim.period), delay=0,
                      acceleration=str(realistic["acceleration"]),
                      velocity=str(realistic["velocity"]))  # fmt: skip
    delay = int(realistic["delay"])
    rho0 = spectral_radius(mass, model)
    rho1 = spectral_radius(mass, model.with_(delay=delay))
    worst = int(np.argmax(lam))
    return DelayStability(
        mbar=float(mbar), delay=delay, lambda_max=float(lam[worst]),
        posture=tuple(float(x) for x in q[worst]), rho_undelayed=float(rho0.max()),
        rho_delayed=float(rho1.max()), unstable_fraction=float(np.mean(rho1 > 1.0)),
        samples=int(samples),
    )  # fmt: skip


def delay_configs(base: RunConfig | None = None) -> list[RunConfig]:
    """TDC at k1 = 10, k2 = 70 under realistic sensing in ``none``, one per :data:`DELAY_RUNS`."""
    base = default_base_config() if base is None else base
    return [
        base.with_(sensing={**SENSING_PRESETS["realistic"], "delay": delay},
                   controller__name="tdc", controller__mbar=mbar)
        for mbar, delay in DELAY_RUNS
    ]  # fmt: skip


def delay_runs(outcomes: Sequence[RunOutcome]) -> tuple[dict[str, Any], ...]:
    """The evidence rows of :attr:`DelayStability.runs` from the runs of :func:`delay_configs`."""
    return tuple(
        {"mbar": mbar, "delay": delay, "clipped": int(sum(o.saturation)),
         "rms": None if o.metrics is None else float(np.mean(o.metrics.RMS))}
        for (mbar, delay), o in zip(DELAY_RUNS, outcomes, strict=True)
    )  # fmt: skip
