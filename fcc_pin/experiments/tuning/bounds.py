"""What every tuning candidate is measured against, per case: the same for every controller.

Each tuning case has one :class:`CaseReference`, computed once from the run of TDC at
the paper's gains under ideal sensing on that case (any controller would do for u*,
which depends on the reference only; the RMS is the normaliser):

- ``rms``: that run's RMS error per joint (rad) over the metrics window. The tuning
  score divides each case's and joint's RMS by it (:func:`normalised_score`), so a case
  whose errors are ten times larger (the friction cases under ideal sensing, the
  frictionless case under realistic sensing when a loop clips) does not outweigh the
  others: version 1 averaged raw RMS, and one case decided the choice.
- ``ideal_du``: mean|Δu*| per joint (N·m per sample) over the metrics window, u* the
  torque that tracks the case exactly (:func:`fcc_pin.experiments.inputs.ideal_torque`).
- ``noise_acc``: per sensing preset, mean|ã| per joint (rad/s²), ã the error of the
  TDE acceleration the sensor reports for an arm that follows the reference exactly
  (quantisation and read-out noise through the second difference; 0 under ideal
  sensing). Every TDE law is u_k = u_{k−1} − M̄·q̈ᵐ + M̄·(…), so the noise alone moves
  its torque by M̄·|ã| per sample: its floor of mean|Δu| is M̄·mean|ã|.
- ``clip_limit``: the most clipped samples allowed, :data:`CLIP_FRACTION` of the case's.

The chattering bound of a candidate on joint j is then
``chatter_factor × (mean|Δu*_j| + M̄_j·mean|ã_j|)`` (:func:`du_bound`): the motion the
task needs plus the noise the candidate's own M̄ cannot avoid, times one factor for
every controller and both sensings.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from fcc_pin.config import RunConfig
from fcc_pin.controllers.base import DDQ, OBS_ROWS
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.inputs import ideal_torque
from fcc_pin.loop.result import Result
from fcc_pin.loop.sensing import Sensor
from fcc_pin.loop.simulation import resolve
from fcc_pin.model.robot import load_robot_from_config
from fcc_pin.runs import RunOutcome
from fcc_pin.runs.metrics import window_slice

__all__ = [
    "CLIP_FRACTION",
    "RMS_FLOOR",
    "CaseReference",
    "case_reference",
    "du_bound",
    "normalised_score",
    "sensing_noise",
]

CLIP_FRACTION = 0.005
"""Allowed share of a case's samples clipped at the effort limit (all joints together)."""

RMS_FLOOR = 1e-12
"""RMS (rad) below which an error counts as this floor in :func:`normalised_score`: far
below any tracking error (the zero-order-hold floor is about 10⁻⁶ rad), far above 0."""


@dataclass(frozen=True)
class CaseReference:
    """The yardsticks of one tuning case (see the module docstring).

    Attributes:
        rms: RMS error per joint (rad) of TDC at the paper's gains, ideal sensing.
        ideal_du: mean|Δu*| per joint (N·m per sample).
        noise_acc: Sensing preset → mean|ã| per joint (rad/s²).
        clip_limit: The most clipped samples allowed (all joints together).
    """

    rms: tuple[float, ...]
    ideal_du: tuple[float, ...]
    noise_acc: dict[str, tuple[float, ...]] = field(default_factory=dict)
    clip_limit: int = 0

    def to_json(self) -> dict[str, Any]:
        """Plain dict."""
        data = asdict(self)
        data["noise_acc"] = {k: list(v) for k, v in self.noise_acc.items()}
        return data

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> CaseReference:
        """Rebuild from :meth:`to_json`."""
        return cls(
            tuple(float(x) for x in data["rms"]), tuple(float(x) for x in data["ideal_du"]),
            {k: tuple(float(x) for x in v) for k, v in data["noise_acc"].items()},
            int(data["clip_limit"]),
        )  # fmt: skip


def sensing_noise(config: RunConfig) -> tuple[float, ...]:
    """mean|ã| per joint (rad/s²) of ``config``'s sensing along its reference.

    The sensor of ``config`` (seed ``sim.seed``) reads an arm that follows the reference
    exactly; ã is its TDE acceleration minus the reference's acceleration at the sample
    the (delayed) second difference is centred on. Zero for ideal sensing.
    """
    sensing = config.sensing
    robot = load_robot_from_config(config.robot)
    n, period, steps = robot.n_joints, float(config.sim.period), int(config.n_steps)
    if sensing.is_ideal:
        return (0.0,) * n
    _, trajectory = resolve(config, robot)
    q, dq, ddq = trajectory.evaluate(np.arange(steps) * period)
    sensor = Sensor(sensing, n, period, steps, config.sim.seed)
    sensor.start(q[0], dq[0])
    obs = np.zeros((OBS_ROWS, n))
    reference = np.ascontiguousarray(np.stack([q, dq, ddq], axis=1))
    now_q, now_dq, now_acc = q[0].copy(), dq[0].copy(), ddq[0].copy()
    sample = sensor.bind(now_q, now_dq, now_acc, reference, obs, np.zeros((steps, n)),
                         np.zeros((steps, n)))  # fmt: skip
    measured = np.empty((steps, n))
    for k in range(steps):  # the sampler reads these arrays, updated in place
        now_q[:], now_dq[:], now_acc[:] = q[k], dq[k], ddq[k]
        sample(k, k)
        measured[k] = obs[DDQ]
    lag = int(sensing.delay) + (1 if sensing.acceleration == "finite-difference" else 0)
    start = lag + 3
    error = measured[start:] - ddq[start - lag : steps - lag]
    return tuple(float(x) for x in np.abs(error).mean(axis=0))


def case_reference(
    outcome: RunOutcome, noise: Mapping[str, Sequence[float]], clip_limit: int
) -> CaseReference:
    """The :class:`CaseReference` of a case from its reference run (kept result).

    Raises:
        ConfigError: When the run has no result or its friction is not eq. 41's.
    """
    result: Result | None = outcome.result
    if result is None or outcome.metrics is None:
        raise ConfigError(f"tuning: the reference run of a case has no result: {outcome.text}")
    try:
        torque = ideal_torque(result)[window_slice(result)]
    except ValueError as exc:
        raise ConfigError(f"tuning: u* cannot be computed for this friction model ({exc})") \
            from None  # fmt: skip
    du = np.abs(np.diff(torque, axis=0)).mean(axis=0)
    return CaseReference(
        tuple(float(x) for x in outcome.metrics.RMS), tuple(float(x) for x in du),
        {k: tuple(float(x) for x in v) for k, v in noise.items()}, int(clip_limit),
    )  # fmt: skip


def du_bound(
    reference: CaseReference, sensing: str, mbar: float | Sequence[float], factor: float
) -> tuple[float, ...]:
    """Per joint, the largest mean|Δu| (N·m per sample) a candidate may have in this case.

    ``factor × (mean|Δu*| + M̄·mean|ã|)`` with the candidate's own M̄ (kg·m²).
    """
    n = len(reference.ideal_du)
    bar = np.broadcast_to(np.asarray(mbar, dtype=float), (n,))
    noise = reference.noise_acc.get(sensing, (0.0,) * n)
    return tuple(float(factor * (u + b * a))
                 for u, b, a in zip(reference.ideal_du, bar, noise, strict=True))  # fmt: skip


def normalised_score(rms: Sequence[Sequence[float]], references: Sequence[CaseReference]) -> float:
    """The tuning criterion: geometric mean over cases and joints of RMS / reference RMS.

    1 means as accurate as TDC at the paper's gains under ideal sensing, on every case
    on average; every case and joint weighs the same whatever the size of its errors.
    ``inf`` when an RMS is not finite. Both RMS are floored at :data:`RMS_FLOOR`: a joint
    the reference does not move (a gripper joint whose range holds no motion: its RMS is
    exactly 0 for every controller) then counts as a ratio of 1, not as 0/0.
    """
    logs = []
    for row, ref in zip(rms, references, strict=True):
        for value, base in zip(row, ref.rms, strict=True):
            if not (math.isfinite(value) and value >= 0):
                return math.inf
            logs.append(math.log(max(value, RMS_FLOOR) / max(base, RMS_FLOOR)))
    return math.exp(sum(logs) / len(logs))
