"""The benchmark's axes, the default and ``--quick`` suites, and narrowing them by name.

Axes: controllers (every registered one at call time, plugins and the ``ctc-oracle``
included, plus ``fcc-paper``, FCC at the paper's parameters untuned; the variant
``fcc-leak``, FCC with σ-modification, on request), arms, friction
laws, tasks, sensing presets and seeds. An unknown name on any axis is refused with the
list of known ones.

Friction laws are scaled by each joint's effort (``plant.friction.scale = "effort"``):
``fc`` is a fraction of the joint's effort limit and ``fv`` the same fraction of
effort / velocity limit, so one level means the same burden on every arm.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from fcc_pin.errors import ConfigError

__all__ = [
    "ARMS",
    "FRICTIONS",
    "QUICK",
    "SENSINGS",
    "DEFAULT_VARIANTS",
    "VARIANTS",
    "Selection",
    "controller_names",
    "friction_changes",
    "select",
]

ARMS: dict[str, dict[str, Any]] = {
    "paper-2dof": {"robot__name": "paper-2dof"},
    "ur5": {"robot__name": "ur5"},
    "kinova": {"robot__name": "kinova"},
    "z1": {"robot__name": "z1"},
    "panda-gaz": {"robot__name": "panda-gaz"},
}
"""Arm name → its typed config changes."""

FRICTIONS: dict[str, dict[str, Any]] = {
    "none": {},
    "vc-low": {"scale": "effort", "fv": 0.02, "fc": 0.02},
    "vc-high": {"scale": "effort", "fv": 0.05, "fc": 0.05},
    "stribeck": {"scale": "effort", "fv": 0.02, "fc": 0.02, "fs": 0.04, "vs": 0.05},
    "lugre": {"model": "lugre", "scale": "effort", "fv": 0.02, "fc": 0.02, "fs": 0.03,
              "vs": 0.05, "sigma0": 1e4, "sigma1": 10.0},
    "identified": {"preset": "gaz2019"},
}  # fmt: skip
"""Friction law name → its ``plant.friction`` keys (effort-scaled fractions; ``identified``
is the Panda twin's law of Gaz et al. 2019 and applies to ``panda-gaz`` only)."""

IDENTIFIED_ARMS: frozenset[str] = frozenset({"panda-gaz"})
"""The arms that have an identified friction law."""

SENSINGS: tuple[str, ...] = ("ideal", "realistic")
"""The sensing presets (:data:`fcc_pin.presets.SENSING_PRESETS`)."""

VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "fcc-paper": ("fcc", {"eta": 2000.0, "s_max": 0.2, "k1": 10.0, "k2": 70.0, "mbar": "auto"}),
    "fcc-leak": ("fcc", {"leakage": 1.0}),
}
"""Extra rows: name → (registered controller, fixed keys); a fixed key is not tuned.

``fcc-paper`` is FCC at the paper's η = 2000 1/s², s_max = 0.2 rad/s, k1 = 10, k2 = 70
1/s and M̄ = "auto" (0.15 kg·m² on the paper's arm), untuned (its
chattering on the hold task is the issue's finding; the tuned ``fcc`` row may pick a
smaller η). ``fcc-leak`` (on request only: ``--controllers fcc-leak,…``) is FCC with
σ-modification σ = 1 /s: the hold study (:mod:`~fcc_pin.benchmark.discussion`) measured
that no leakage or projection bound removes the hold chattering at small cost (σ = 1 /s
makes it worse), while a smaller η does."""

DEFAULT_VARIANTS: tuple[str, ...] = ("fcc-paper",)
"""The variants in the default (and quick) suite."""

ORACLE = "ctc-oracle"
QUICK: dict[str, tuple[str, ...]] = {
    "arms": ("paper-2dof", "ur5"),
    "tasks": ("sine", "hold", "reversal"),
    "friction": ("none", "vc-high"),
    "sensing": SENSINGS,
}
"""The ``--quick`` suite: no friction (where FCC at η = 2000 chatters on the hold) and
``vc-high``, one seed, half-length runs (see :mod:`~fcc_pin.benchmark.tasks`), budget 3
and one tuning case (≤ 5 min on 2 cores)."""


def controller_names(variants: bool = True) -> tuple[str, ...]:
    """Benchmarkable rows: the registry now (plugins included), then variants.

    Args:
        variants: Every variant of :data:`VARIANTS` (the known names), else only
            :data:`DEFAULT_VARIANTS` (the default suite).
    """
    from fcc_pin.controllers import CONTROLLERS

    return (*CONTROLLERS, *(VARIANTS if variants else DEFAULT_VARIANTS))


def friction_changes(name: str) -> dict[str, Any]:
    """The typed ``plant__friction__*`` changes of friction law ``name``."""
    return {f"plant__friction__{k}": v for k, v in FRICTIONS[name].items()}


@dataclass(frozen=True)
class Selection:
    """What one benchmark runs.

    Attributes:
        controllers: Controller rows (registered names or :data:`VARIANTS`).
        arms: Keys of :data:`ARMS`.
        tasks: Task names (:data:`fcc_pin.benchmark.tasks.TASKS`).
        friction: Keys of :data:`FRICTIONS`.
        sensing: Sensing presets.
        seeds: Number of evaluation seeds (``sim.seed`` = 0 … seeds − 1).
        budget: Parameter sets per controller and (arm, sensing); 0 = defaults.
        quick: Shorter runs (see :mod:`~fcc_pin.benchmark.tasks`).
    """

    controllers: tuple[str, ...]
    arms: tuple[str, ...]
    tasks: tuple[str, ...]
    friction: tuple[str, ...]
    sensing: tuple[str, ...]
    seeds: int = 3
    budget: int = 8
    quick: bool = False
    extra: dict[str, Any] = field(default_factory=dict)

    def rows(self) -> list[tuple[str, str, str, str, int]]:
        """Every (arm, task, friction, sensing, seed) row that applies."""
        return [
            (a, t, f, s, seed)
            for a in self.arms for t in self.tasks for f in self.friction
            if f != "identified" or a in IDENTIFIED_ARMS
            for s in self.sensing for seed in range(self.seeds)
        ]  # fmt: skip

    def to_json(self) -> dict[str, Any]:
        """Plain dict."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in self.__dict__.items()}


def _names(flag: str, given: str | Sequence[str] | None, known: Sequence[str],
           default: Sequence[str]) -> tuple[str, ...]:  # fmt: skip
    if given is None:
        return tuple(default)
    names = [n.strip() for n in (given.split(",") if isinstance(given, str) else given)]
    names = [n for n in names if n]
    bad = [n for n in names if n not in known]
    if bad or not names:
        raise ConfigError(
            f"{flag} {','.join(bad) or '(empty)'}: unknown; expected some of {', '.join(known)}"
        )
    return tuple(dict.fromkeys(names))


def select(
    *,
    controllers: str | Sequence[str] | None = None,
    arms: str | Sequence[str] | None = None,
    tasks: str | Sequence[str] | None = None,
    friction: str | Sequence[str] | None = None,
    sensing: str | Sequence[str] | None = None,
    seeds: int | None = None,
    budget: int | None = None,
    quick: bool = False,
) -> Selection:
    """Build a :class:`Selection` from names (comma-separated or sequences).

    ``None`` keeps an axis's default (the full suite, or :data:`QUICK` with ``quick``).

    Raises:
        ConfigError: For an unknown name (the message lists the known ones), a seed
            count < 1 or a budget < 0.
    """
    from fcc_pin.benchmark.tasks import TASKS

    base: Mapping[str, Sequence[str]] = QUICK if quick else {
        "arms": tuple(ARMS), "tasks": tuple(TASKS), "friction": tuple(FRICTIONS),
        "sensing": SENSINGS,
    }  # fmt: skip
    every = controller_names()
    if seeds is None:
        seeds = 1 if quick else 3
    if budget is None:
        budget = 3 if quick else 8
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ConfigError(f"--seeds {seeds!r}: expected an integer >= 1")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 0:
        raise ConfigError(f"--budget {budget!r}: expected an integer >= 0 (0 = defaults)")
    return Selection(
        controllers=_names("--controllers", controllers, every, controller_names(False)),
        arms=_names("--arms", arms, tuple(ARMS), base["arms"]),
        tasks=_names("--tasks", tasks, tuple(TASKS), base["tasks"]),
        friction=_names("--friction", friction, tuple(FRICTIONS), base["friction"]),
        sensing=_names("--sensing", sensing, SENSINGS, base["sensing"]),
        seeds=seeds, budget=budget, quick=quick,
    )  # fmt: skip
