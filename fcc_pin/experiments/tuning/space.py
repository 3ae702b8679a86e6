"""What each controller may change when it is tuned: its declared parameter ranges.

Every compared controller searches only its own parameters; the gains it shares with
the others stay at the paper's values (M̄ = 0.15 kg·m² and, for the laws that have them,
k1 = 10, k2 = 70 1/s), as in ``benchmarks/tune_baselines.py``. TDC's own parameters
*are* k1 and k2, so TDC searches them. CTC is the reference and is not tuned.

The search draws ``budget − 1`` points of a seeded Latin hypercube over the ranges (in
log space for gains spanning decades) and adds the controller's defaults as the first
point, so each controller gets exactly ``budget`` parameter sets and the tuned result
is never worse than its defaults on the tuning cases. A Latin hypercube rather than a
grid: the controllers have 1 (IVF) to 5 (NTSM) parameters, and an equal budget on a
grid would mean 20 values of Γ but fewer than 2 per NTSM parameter; the hypercube puts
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
    "SEARCH_SPACES",
    "ParameterRange",
    "candidates",
    "check_budget",
    "search_space",
    "tunable",
]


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


SEARCH_SPACES: dict[str, tuple[ParameterRange, ...]] = {
    "tdc": (
        ParameterRange("k1", 3.0, 30.0, unit="1/s"),
        ParameterRange("k2", 20.0, 2000.0, unit="1/s"),
    ),
    "fcc": (
        ParameterRange("eta", 100.0, 20000.0, unit="1/s²"),
        ParameterRange("s_max", 0.05, 5.0, unit="rad/s"),
    ),
    "ntsm": (
        ParameterRange("gamma", 1.05, 1.9, log=False),
        ParameterRange("alpha", 1e-3, 0.3, unit="rad^(1-γ)·s^γ"),
        ParameterRange("K1", 100.0, 30000.0, unit="1/s²"),
        ParameterRange("K2", 1.0, 10000.0, unit="rad^(1-ρ)/s²"),
        ParameterRange("rho", 0.2, 0.95, log=False),
    ),
    "ivf": (ParameterRange("Gamma", 0.3, 30.0, unit="1/s"),),
    "fls": (
        ParameterRange("kappa", 10.0, 3000.0, unit="1/s"),
        ParameterRange("s_max", 0.01, 3.0, unit="rad/s"),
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
            untuned).

    Returns:
        ``budget`` dicts key → value; the first is ``defaults``.

    Raises:
        ConfigError: For an unknown controller or a bad budget.
    """
    budget = check_budget(budget)
    space = search_space(controller) if space is None else space
    if not space:
        raise ConfigError(
            f"tuning controller {controller!r}: it declares no parameter ranges; expected one "
            f"of {', '.join(tunable())}"
        )
    first = {r.key: float(defaults[r.key]) for r in space}
    if budget == 1:
        return [first]
    ranges = [SampleRange(r.key, r.lo, r.hi, r.log, f"{r.key}={r.lo}:{r.hi}") for r in space]
    columns = draw_columns([], ranges, budget - 1, seed)
    draws = [{r.key: float(f"{columns[r.key][i]:.4g}") for r in space} for i in range(budget - 1)]
    return [first, *draws]
