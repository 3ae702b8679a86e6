"""The paper's published numbers and scenarios (Sun, Liang & Wan, Actuators 2023, §4).

:data:`PAPER` holds every number the paper publishes about its simulations,
:data:`SCENARIOS` its three friction levels, :data:`CONTROLLER_ORDER` the runs of a
reproduction (the paper's three controllers, our baselines and FCC tuned like them),
:data:`VARIANTS` the runs that are not a controller's defaults, and
:func:`scenario_config` builds one (scenario, controller) run from a base config.
"""

from __future__ import annotations

from typing import Any

from fcc_pin.config import RunConfig, config_from_dict, override_changes
from fcc_pin.errors import ConfigError

__all__ = [
    "CONTROLLER_ORDER",
    "PAPER",
    "SCENARIOS",
    "VARIANTS",
    "VARIANT_CHANGES",
    "default_base_config",
    "scenario_config",
]

SCENARIOS: dict[str, float] = {"none": 0.0, "normal": 50.0, "significant": 100.0}
"""Scenario name → Fv = Fc on both joints (N·m·s/rad and N·m), Sections 4.1–4.3."""

CONTROLLER_ORDER: tuple[str, ...] = ("tdc", "ntsm", "fcc", "ivf", "fls", "ctc", "fcc-tuned")
"""Runs of ``reproduce``: the paper's three (TDC first: every improvement is over it),
our other baselines, and FCC tuned with the baselines' protocol."""

VARIANTS: dict[str, tuple[str, tuple[str, ...]]] = {
    "fcc-tuned": ("fcc", ("controller.eta=10000", "controller.s_max=2.0")),
}
"""Label → (controller, overrides) for runs that are not a controller's defaults.

The overrides are written as ``--set`` strings, the form the report prints;
:data:`VARIANT_CHANGES` holds them as typed changes.

``fcc-tuned`` is FCC tuned exactly like the baselines in
``scripts/tune_baselines.py`` (lowest mean RMS over joints and scenarios with
mean|Δu| ≤ 2× TDC's and no divergence; grid in ``scripts/sweep_fcc.py --fine``).
On the converged physics (``sticking``, period-mean TDE acceleration) the protocol picks
η = 10 000, s_max = 2 (mean RMS 1.48e-4 rad, mean|Δu| 1.99× TDC's); the earlier pick,
η = 5000, s_max = 0.1, now chatters 2.10× TDC's and fails the constraint. FCC's defaults
(η = 2000, s_max = 0.2) keep a 5× margin in η to instability on the paper's moving
sine instead (not on an arm that holds still: see ``fcc-pin stability``).
"""

PAPER: dict[str, Any] = {
    "improvement_var_pct": {
        "none": [86.198, 71.286],
        "normal": [96.105, 96.376],
        "significant": [97.885, 97.712],
    },
    "var": {"none": {"tdc": [1.3575e-4, None], "fcc": [1.875e-5, None]}},
    "fcc_max_error_rad": {"none": [0.01, 0.005]},
    "average_improvement_pct": {"joint": [93.0623, 88.125], "abstract": 90.59},
}
"""Every number the paper publishes about its simulations (DESIGN §7)."""

VARIANT_CHANGES: dict[str, dict[str, Any]] = {
    label: override_changes(overrides) for label, (_, overrides) in VARIANTS.items()
}
"""Label → the typed changes (:func:`fcc_pin.config.replace`) of its overrides."""


def default_base_config() -> RunConfig:
    """The paper's setup: 2-DOF arm, 2·sin(0.5πt) rad on both joints, 20 s, L = 1 ms."""
    return config_from_dict({})


def scenario_config(base: RunConfig, scenario: str, controller: str) -> RunConfig:
    """``base`` with the scenario's friction and the named controller (its defaults).

    Args:
        base: The shared configuration.
        scenario: ``none``, ``normal`` or ``significant``.
        controller: A controller name or a label of :data:`VARIANTS`.

    Raises:
        ConfigError: For an unknown scenario.
    """
    extra = VARIANT_CHANGES.get(controller, {})
    controller = VARIANTS[controller][0] if controller in VARIANTS else controller
    if scenario not in SCENARIOS:
        raise ConfigError(
            f"scenario {scenario!r}: expected one of {', '.join(map(repr, SCENARIOS))}"
        )
    level = SCENARIOS[scenario]
    return base.with_(controller__name=controller, plant__friction__fv=level,
                      plant__friction__fc=level, **extra)  # fmt: skip
