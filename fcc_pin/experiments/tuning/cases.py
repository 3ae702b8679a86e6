"""The cases a controller is tuned on and the paper's cases it is judged on.

A :class:`Case` is one friction level under one reference and seed. The evaluation
cases are the paper's three (§4.1–4.3: fv = fc ∈ {0, 50, 100}, 2·sin(0.5πt) rad, 20 s,
seed 0). The tuning cases keep the three friction levels — the claims are about them —
but track another reference, 0.8·sin(0.8πt) rad (0.4 Hz: 2.0 rad/s and 5.1 rad/s² at
the peaks against the paper's 3.1 rad/s and 4.9 rad/s²; faster references need more
inertial torque than the limit policy allows and would be scaled down), for 10 s (four
cycles; the metrics window is the last three), with seed 1 for the measurement noise.
A tuning case equal to an evaluation case (same friction, reference and seed) is
refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from fcc_pin.errors import ConfigError
from fcc_pin.experiments.reproduce import SCENARIOS

__all__ = ["EVALUATION_CASES", "TUNING_CASES", "Case", "check_cases"]


@dataclass(frozen=True)
class Case:
    """One run condition besides the controller and the sensing.

    Attributes:
        friction: fv = fc on every joint (N·m·s/rad and N·m).
        amplitude: Reference sine amplitude on every joint (rad).
        frequency: Reference frequency (Hz).
        duration: Simulated time (s).
        seed: ``sim.seed`` (measurement noise).
        name: Label (the paper's scenario name for an evaluation case).
    """

    friction: float
    amplitude: float = 2.0
    frequency: float = 0.25
    duration: float = 20.0
    seed: int = 0
    name: str = ""

    def key(self) -> tuple[float, float, float, int]:
        """What makes two cases the same: friction, reference and seed (not the length)."""
        return (float(self.friction), float(self.amplitude), float(self.frequency), self.seed)

    def changes(self) -> dict[str, Any]:
        """The typed changes (:meth:`~fcc_pin.config.RunConfig.with_`) of this case."""
        f = float(self.friction)
        return {
            "plant__friction__fv": f, "plant__friction__fc": f,
            "trajectory__amplitude": float(self.amplitude),
            "trajectory__frequency": float(self.frequency),
            "sim__duration": float(self.duration), "sim__seed": int(self.seed),
        }  # fmt: skip

    def label(self) -> str:
        """Short text: name or friction, reference, seed."""
        head = self.name or f"f={self.friction:g}"
        return f"{head} ({self.amplitude:g} rad, {self.frequency:g} Hz, {self.duration:g} s, "\
               f"seed {self.seed})"  # fmt: skip

    def to_json(self) -> dict[str, Any]:
        """Plain dict."""
        return asdict(self)


EVALUATION_CASES: tuple[Case, ...] = tuple(
    Case(friction=level, name=name) for name, level in SCENARIOS.items()
)
"""The paper's three scenarios (none, normal, significant)."""

TUNING_CASES: tuple[Case, ...] = tuple(
    Case(friction=level, amplitude=0.8, frequency=0.4, duration=10.0, seed=1, name=f"tune-{name}")
    for name, level in SCENARIOS.items()
)
"""The tuning cases: the paper's friction levels on another reference and seed."""


def check_cases(tuning: Sequence[Case], evaluation: Sequence[Case]) -> None:
    """Refuse no tuning case and a tuning case that is an evaluation case.

    Raises:
        ConfigError: Naming the offending case.
    """
    if not tuning:
        raise ConfigError("tuning cases: none given; expected at least one")
    judged = {c.key(): c for c in evaluation}
    for i, case in enumerate(tuning):
        if case.key() in judged:
            raise ConfigError(
                f"tuning case {i} ({case.label()}) equals evaluation case "
                f"{judged[case.key()].label()}: expected another reference or seed"
            )
