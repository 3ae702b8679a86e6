"""TDE with a fixed fuzzy logic system (TDE-FLS, after Bae et al.).

Exactly the FCC of :mod:`fcc_pin.controllers.fcc` with the adaptation switched off
(η = 0) and the rule outputs θ fixed:

    s = ė + k1·e,   u = Ĥ + M̄·(q̈_d + (k1 + k2)·ė + k1·k2·e + f(s)),   f_i = θ_iᵀψ(s_i)

It reuses FCC's kernel and fuzzy partition (same sets NB…PB, centres
s_max·{−1, −½, 0, ½, 1}, widths ``width`` × spacing), so the only difference from FCC
is θ. Rule outputs (our choice; Bae et al.'s table is not reproduced here): the
consequent of "IF s is A_m THEN f is B_m" is proportional to the antecedent's centre,

    θ_m = κ·c_m                                                (rad/s²)

which with centre-average defuzzification gives a smooth *saturating gain*:
f(s) = κ·Σ c_m ψ_m(s) ≈ κ·s for |s| ≲ s_max (exactly 0 at s = 0 for symmetric sets)
and → ±κ·s_max for |s| ≫ s_max (ψ concentrates on NB/PB). It follows the paper's
rule base (|f| grows with |s|, f = 0 at s = 0). Since (k1+k2)ė + k1k2·e =
k2·s + k1·ė, for small s the FLS raises k2 to k2 + κ, and for large s it adds a
bounded push κ·s_max — a boundary-layer sliding term. Sign: with the TDE closed loop
ṡ = δ − k2·s − f(s) (eq. 29), f must have the sign of s, i.e. κ > 0.
"""

from __future__ import annotations

import numpy as np

from fcc_pin.controllers.configs import FLSConfig
from fcc_pin.controllers.fcc import FCC
from fcc_pin.controllers.fuzzy import uniform_partition
from fcc_pin.vectors import per_joint


def rule_outputs(config: FLSConfig, n_joints: int) -> np.ndarray:
    """Return the fixed rule outputs θ = κ·c (rad/s²), shape ``(n_joints, n_sets)``."""
    kappa = per_joint(config.kappa, n_joints, "controller.kappa")
    s_max = per_joint(config.s_max, n_joints, "controller.s_max")
    centres = uniform_partition(n_joints, config.n_sets, s_max, config.width).centres
    return kappa[:, None] * centres


class FLS(FCC):
    """TDE + fixed fuzzy logic system: FCC with η = 0 and θ = κ·c."""

    name = "fls"

    def __init__(self, config: FLSConfig, n_joints: int, period: float) -> None:
        self.rules = rule_outputs(config, n_joints)
        super().__init__(config.fcc_config(), n_joints, period)
        self.config = config

    def _reset_state(self) -> None:
        """Set θ to the fixed rule outputs."""
        self.theta[:] = self.rules
