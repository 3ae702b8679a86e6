"""What each controller may change when it is tuned: its declared parameter ranges.

Every compared controller searches its own parameters, the TDE gain M̄ that all of them
share (:data:`MBAR_RANGE`) and, for the laws that have them (TDC, FCC, IVF, FLS), the
error-dynamics gains k1, k2 (:data:`ERROR_DYNAMICS`), each over one range for everyone.
CTC is the reference and is not tuned. (Version 1 searched only a law's own parameters,
with M̄ = 0.15 and k1 = 10, k2 = 70 fixed for all but TDC, whose own parameters are k1
and k2.)

Why M̄ and k1, k2 are searched (protocol version 2): M̄ is the gain of the TDE loop
itself, and the paper chose 0.15 kg·m² for exact, undelayed measurements. With one
sample of delay the TDE loop u_k = u_{k−1} − M̄·M⁻¹·(u_{k−2} + u_{k−3})/2 + … (finite-
difference q̈) is stable only while λ(M⁻¹M̄) stays below 2√2 − 2 ≈ 0.83 (against 2
without delay); on the paper's arm λ_max(M⁻¹·0.15) reaches 1.03 at θ = (0, 0), so at the
paper's M̄ TDC is unstable on 15 % of the paper's reference (ρ up to 1.12 in the
linearised loop of :mod:`fcc_pin.experiments.stability.linear`; see
:mod:`~fcc_pin.experiments.tuning.delay`) and the sensor noise it amplifies there makes
it clip. A smaller M̄ alone does not help: the slow TDE loop then fails the other way
(continuous-time limit (L·M/M̄)·s³ + s² + K_D·s + K_P, stable only for M̄ >
L·M·K_P/K_D), and the linearised loop at k1 = 10, k2 = 70 has ρ > 1 for M̄ ≤ 0.12 kg·m²
without delay and for M̄ ≥ 0.12 with it: at the paper's error-dynamics gains no M̄ is
stable under the delay; a smaller k1 (K_P/K_D) opens the window. No choice of a law's
other gains fixes that; choosing M̄, k1 and k2 for the sensing is what a practitioner
would do, so every law that has them may.

The search has two stages of a seeded Latin hypercube (in log space for gains spanning
decades), ``budget`` parameter sets in all for every controller. Stage 1
(:func:`candidates`, ``ceil(budget / 2)`` sets) is the controller's defaults plus draws
over the whole ranges, so the tuned result is never worse than its defaults on the
tuning cases. Stage 2 (:func:`local_candidates`, the rest) runs in up to
:data:`REFINE_ROUNDS` rounds, each drawing in a box :data:`REFINE_WIDTH` of each range
wide around the choice so far (the best feasible set, else the least infeasible one):
under realistic sensing the stable window of the frictionless tuning case (for TDC at
θ = (0, 0): M̄ ≈ 0.06–0.1 kg·m² with k1 ≲ 5, k2 ≲ 70 1/s in the linearised loop; FCC
also needs a small η) is a few per cent of the search box, which a global hypercube of
20 points misses about half the time.
A Latin hypercube rather than a
grid: the controllers have 3 (TDC) to 6 (NTSM) parameters, and an equal budget on a
grid would mean fewer than 2 values per NTSM parameter; the hypercube puts
one sample in each of ``budget − 1`` strata of every parameter, whatever the dimension.

A controller plugin declares its ranges itself (class attribute ``tuning``, see
docs/plugins.md); :func:`search_space` returns them, so a plugin is tuned by the same
protocol and budget as the built-ins.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from fcc_pin.controllers import CONTROLLERS
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.sweep.sampling import SampleRange, draw_columns

__all__ = [
    "ERROR_DYNAMICS",
    "MBAR_RANGE",
    "REFINE_ROUNDS",
    "REFINE_WIDTH",
    "SEARCH_SPACES",
    "ParameterRange",
    "candidates",
    "check_budget",
    "local_candidates",
    "search_space",
    "stage_sizes",
    "tunable",
]

REFINE_WIDTH = 0.25
"""Width of stage 2's box, as a share of each range (in log space for a log range)."""

REFINE_ROUNDS = 4
"""Rounds of stage 2; each draws around the best parameter set found so far."""


@dataclass(frozen=True)
class ParameterRange:
    """The range one controller parameter is searched over.

    Attributes:
        key: The ``controller.*`` key.
        lo: Lower end (the key's unit).
        hi: Upper end (> ``lo``).
        log: Spread evenly in log space (both ends > 0).
        unit: The key's unit, for tables.
    """

    key: str
    lo: float
    hi: float
    log: bool = True
    unit: str = ""


MBAR_RANGE = ParameterRange("mbar", 0.02, 0.3, unit="kg·m²")
"""M̄, searched by every compared controller over the same range (it holds the paper's
0.15 kg·m², the default on the paper's arm)."""

ERROR_DYNAMICS: tuple[ParameterRange, ...] = (
    ParameterRange("k1", 1.0, 30.0, unit="1/s"),
    ParameterRange("k2", 10.0, 2000.0, unit="1/s"),
)
"""k1, k2 of the error dynamics (s + k1)(s + k2), searched by every law that has them
(TDC, FCC, IVF, FLS; NTSM's surface has its own gains) over the same ranges."""

SEARCH_SPACES: dict[str, tuple[ParameterRange, ...]] = {
    "tdc": (*ERROR_DYNAMICS, MBAR_RANGE),
    "fcc": (
        ParameterRange("eta", 10.0, 20000.0, unit="1/s²"),
        ParameterRange("s_max", 0.05, 5.0, unit="rad/s"),
        *ERROR_DYNAMICS,
        MBAR_RANGE,
    ),
    "ntsm": (
        ParameterRange("gamma", 1.05, 1.9, log=False),
        ParameterRange("alpha", 1e-3, 0.3, unit="rad^(1-γ)·s^γ"),
        ParameterRange("K1", 100.0, 30000.0, unit="1/s²"),
        ParameterRange("K2", 1.0, 10000.0, unit="rad^(1-ρ)/s²"),
        ParameterRange("rho", 0.2, 0.95, log=False),
        MBAR_RANGE,
    ),
    "ivf": (ParameterRange("Gamma", 0.03, 30.0, unit="1/s"), *ERROR_DYNAMICS, MBAR_RANGE),
    "fls": (
        ParameterRange("kappa", 10.0, 3000.0, unit="1/s"),
        ParameterRange("s_max", 0.01, 3.0, unit="rad/s"),
        *ERROR_DYNAMICS,
        MBAR_RANGE,
    ),
}
"""Controller → the ranges of its own parameters (the grids of
``benchmarks/tune_baselines.py`` widened to continuous ranges, each holding the
controller's defaults)."""


def search_space(controller: str) -> tuple[ParameterRange, ...]:
    """The ranges ``controller`` is searched over: a built-in's, or a plugin's declared ones.

    Returns:
        The ranges; empty for a controller that declares none (it runs with defaults).

    Raises:
        ConfigError: For a name that is not a registered controller.
    """
    if controller in SEARCH_SPACES:
        return SEARCH_SPACES[controller]
    if controller not in CONTROLLERS:
        raise ConfigError(
            f"tuning controller {controller!r}: expected one of {', '.join(CONTROLLERS)}"
        )
    return tuple(
        ParameterRange(key, lo, hi, log=scale == "log")
        for key, scale, lo, hi in CONTROLLERS[controller].tuning
    )


def tunable() -> tuple[str, ...]:
    """Every registered controller with a search space (built-ins, then plugins)."""
    return tuple(name for name in CONTROLLERS if search_space(name))


def _space(controller: str, space: tuple[ParameterRange, ...] | None) -> tuple[ParameterRange, ...]:
    """``space``, else the controller's declared ranges (refused when it has none)."""
    space = search_space(controller) if space is None else space
    if not space:
        raise ConfigError(
            f"tuning controller {controller!r}: it declares no parameter ranges; expected one "
            f"of {', '.join(tunable())}"
        )
    return space


def check_budget(budget: object) -> int:
    """The budget as an int ≥ 1.

    Raises:
        ConfigError: For 0, a negative number or a non-integer.
    """
    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 1:
        raise ConfigError(
            f"tuning budget = {budget!r}: expected an integer >= 1 (parameter sets per "
            "controller and sensing)"
        )
    return int(budget)


def candidates(
    controller: str,
    budget: int,
    seed: int,
    defaults: Mapping[str, float],
    space: tuple[ParameterRange, ...] | None = None,
) -> list[dict[str, float]]:
    """The ``budget`` parameter sets of one controller: its defaults, then LHS draws.

    Args:
        controller: A key of :data:`SEARCH_SPACES` or a plugin declaring ``tuning``.
        budget: Parameter sets (≥ 1).
        seed: Seed of the Latin hypercube (the same seed gives the same sets).
        defaults: The controller's default value of every searched key.
        space: Search these ranges instead of :func:`search_space` of ``controller``
            (the benchmark's ranges of CTC and its oracle, which ``fcc-pin tune`` keeps
            untuned, and of arms other than the paper's).

    Returns:
        ``budget`` dicts key → value; the first is ``defaults``.

    Raises:
        ConfigError: For an unknown controller, one without ranges, or a bad budget.
    """
    budget = check_budget(budget)
    space = _space(controller, space)
    first = {r.key: float(defaults[r.key]) for r in space}
    if budget == 1:
        return [first]
    ranges = [SampleRange(r.key, r.lo, r.hi, r.log) for r in space]
    columns = draw_columns([], ranges, budget - 1, seed)
    draws = [{r.key: float(f"{columns[r.key][i]:.4g}") for r in space} for i in range(budget - 1)]
    return [first, *draws]


def stage_sizes(budget: int) -> tuple[int, ...]:
    """Parameter sets per round: stage 1 (defaults and global draws), then stage 2's rounds.

    Stage 1 has ``ceil(budget / 2)``; the rest is split as evenly as possible into at
    most :data:`REFINE_ROUNDS` rounds (earlier rounds get the remainder).
    """
    budget = check_budget(budget)
    first = -(-budget // 2)
    rest = budget - first
    rounds = min(REFINE_ROUNDS, rest)
    return (first, *(rest // rounds + (i < rest % rounds) for i in range(rounds)))


def local_candidates(
    controller: str,
    n: int,
    seed: int,
    centre: Mapping[str, float],
    width: float = REFINE_WIDTH,
    space: tuple[ParameterRange, ...] | None = None,
) -> list[dict[str, float]]:
    """``n`` Latin-hypercube draws in a box around ``centre`` (stage 2 of the search).

    Each parameter's box is ``width`` of its range wide (in log space for a log range),
    centred on ``centre``'s value and shifted to stay inside the range. ``space`` as for
    :func:`candidates`.

    Raises:
        ConfigError: For an unknown controller or one without ranges.
    """
    space = _space(controller, space)
    if n < 1:
        return []
    ranges = []
    for r in space:
        f = np.log if r.log else (lambda x: x)
        lo, hi, c = float(f(r.lo)), float(f(r.hi)), float(f(centre[r.key]))
        half = 0.5 * width * (hi - lo)
        a = min(max(c - half, lo), hi - 2 * half)
        b = a + 2 * half
        back = np.exp if r.log else (lambda x: x)
        ranges.append(SampleRange(r.key, float(back(a)), float(back(b)), r.log, r.key))
    columns = draw_columns([], ranges, n, seed)
    return [{r.key: float(f"{columns[r.key][i]:.4g}") for r in ranges} for i in range(n)]
