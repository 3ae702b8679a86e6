"""The controllers' typed parameter sets, without their kernels.

One frozen dataclass per controller (the ``controller.*`` keys of a config) and
:data:`CONFIGS`, ``controller.name`` → its class. Nothing here compiles or imports
numba, so the config loader (:mod:`fcc_pin.config`) can type a config, and the command
line print a run's time estimate, before the kernels are imported; the controllers'
modules import their classes from here (``fcc_pin.controllers.fcc.FCCConfig`` is
this ``FCCConfig``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from fcc_pin.vectors import Vector, ge0, gt0

__all__ = [
    "CONFIGS",
    "CTCConfig",
    "ControllerConfig",
    "FCCConfig",
    "FLSConfig",
    "IVFConfig",
    "NTSMConfig",
    "OracleConfig",
    "TDCConfig",
    "TdeConfig",
]


@dataclass(frozen=True)
class ControllerConfig:
    """Base of every controller's typed parameter set.

    Attributes:
        name: Registry name of the controller.
    """

    name: str = ""


@dataclass(frozen=True)
class TdeConfig(ControllerConfig):
    """Gains shared by the TDE controllers (the paper's values are the defaults).

    The linear error dynamics are (s + k1)(s + k2): K_D = k1 + k2, K_P = k1·k2, which
    makes TDC and FCC directly comparable.

    Attributes:
        mbar: Diagonal of the constant inertia estimate M̄ (kg·m²), per joint, or
            ``"auto"``: the paper's 0.15 on the paper's arm, otherwise half the bound
            of eq. 12 computed from Pinocchio's M(θ) along the reference
            (:func:`fcc_pin.model.mbar.default_mbar`). Resolved before the run starts;
            the result's config holds the numbers.
        k1: Sliding-surface gain k1 (1/s), per joint.
        k2: Second error-dynamics gain k2 (1/s), per joint.
    """

    mbar: Vector | Literal["auto"] = field(default="auto", metadata=gt0("kg·m²"))
    k1: Vector = field(default=10.0, metadata=gt0("1/s"))
    k2: Vector = field(default=70.0, metadata=gt0("1/s"))


@dataclass(frozen=True)
class TDCConfig(TdeConfig):
    """TDC parameters: the shared TDE gains (K_D = k1 + k2, K_P = k1·k2)."""

    name: Literal["tdc"] = "tdc"


@dataclass(frozen=True)
class FCCConfig(TdeConfig):
    """FCC parameters (paper: M̄ = 0.15, k1 = 10, k2 = 70; the rest is our choice).

    Attributes:
        eta: Adaptation rate η per joint (rad/s³ per unit s, i.e. 1/s² · 1/(rad/s)).
        s_max: Outermost fuzzy-set centre per joint (rad/s, the unit of s).
        n_sets: Number of fuzzy sets per joint.
        width: Set width as a fraction of the centre spacing.
        theta0: Initial rule outputs θ(0) (rad/s²): one value for all sets, or one per
            set (shared by all joints).
        leakage: σ-modification rate σ per joint (1/s); 0 is the paper's eq. 26.
        theta_max: Projection bound on every |θ_m| (rad/s²); unset means unbounded.
    """

    name: Literal["fcc"] = "fcc"
    eta: Vector = field(default=2000.0, metadata=ge0("1/s²"))
    s_max: Vector = field(default=0.2, metadata=gt0("rad/s"))
    n_sets: int = field(default=5, metadata={"ge": 1, "doc": "sets"})
    width: float = field(default=1.0, metadata=gt0("× spacing"))
    theta0: Vector = 0.0
    leakage: Vector = field(default=0.0, metadata=ge0("1/s"))
    theta_max: float | None = field(default=None, metadata=gt0("rad/s²"))


@dataclass(frozen=True)
class FLSConfig(TdeConfig):
    """TDE-FLS parameters: shared TDE gains, FCC's fuzzy sets and the rule-output slope.

    ``kappa``/``s_max`` defaults from ``scripts/tune_baselines.py`` (paper-2dof,
    20 s, fv = fc ∈ {0, 50, 100}, semi-implicit Euler, 10 sub-steps, L = 1 ms, paper's
    M̄ = 0.15, k1 = 10, k2 = 70): lowest mean RMS error over joints and scenarios
    subject to mean|Δu| ≤ 2× TDC's in every scenario and joint: κ = 1500,
    s_max = 1 rad/s give mean RMS 1.43e-4 rad vs TDC's 3.25e-3 (×0.044), mean|Δu|
    ≤ 1.86× TDC's (s_max = 0.3 ties to 3 digits). |s| stays well inside s_max, so
    the winner works in the map's linear range: it is TDC with k2 → k2 + κ (TDC with
    k2 = 1570 scores 1.42e-4, the same); the saturation only matters for s_max ≲ 0.03.

    Attributes:
        kappa: Rule-output slope κ (1/s): θ_m = κ·c_m, per joint.
        s_max: Outermost fuzzy-set centre per joint (rad/s); |f| saturates at κ·s_max.
        n_sets: Number of fuzzy sets per joint.
        width: Set width as a fraction of the centre spacing.
    """

    name: Literal["fls"] = "fls"
    # Tuned defaults: scripts/tune_baselines.py (see above).
    kappa: Vector = field(default=1500.0, metadata=ge0("1/s"))
    s_max: Vector = field(default=1.0, metadata=gt0("rad/s"))
    n_sets: int = field(default=5, metadata={"ge": 1, "doc": "sets"})
    width: float = field(default=1.0, metadata=gt0("× spacing"))

    def fcc_config(self) -> FCCConfig:
        """Return the equivalent FCC parameters with η = 0 (θ(0) is set by :class:`FLS`)."""
        return FCCConfig(
            mbar=self.mbar, k1=self.k1, k2=self.k2, eta=0.0, s_max=self.s_max,
            n_sets=self.n_sets, width=self.width, theta0=0.0,
        )  # fmt: skip


@dataclass(frozen=True)
class IVFConfig(TdeConfig):
    """TDE-IVF parameters: the shared TDE gains plus the IVF gain Γ.

    ``Gamma`` default from ``scripts/tune_baselines.py`` (paper-2dof, 20 s,
    fv = fc ∈ {0, 50, 100}, semi-implicit Euler, 10 sub-steps, L = 1 ms, paper's
    M̄ = 0.15, k1 = 10, k2 = 70): lowest mean RMS error over joints and scenarios
    subject to mean|Δu| ≤ 2× TDC's in every scenario and joint: Γ = 7 gives mean RMS
    1.67e-3 rad vs TDC's 3.25e-3 (×0.51), mean|Δu| ≤ 1.18× TDC's. Γ = 8 already
    oscillates without friction (mean|Δu| 2.2× TDC's) and Γ ≥ 9 limit-cycles or
    diverges: with M̄ = 0.15 ≪ M₁₁ (≈ 7–13 kg·m²) the TDE loop u_k = (1 − M̄/m)u_{k−1} + …
    is a first-order lag of ≈ L·m/M̄ (tens of ms) in the heavy direction, and Γ adds
    mostly stiffness (Γ·K_D) and integral action, little damping.

    Attributes:
        Gamma: IVF gain Γ (1/s), per joint; 0 gives TDC.
    """

    name: Literal["ivf"] = "ivf"
    # Tuned default: scripts/tune_baselines.py (see above).
    Gamma: Vector = field(default=7.0, metadata=ge0("1/s"))


@dataclass(frozen=True)
class NTSMConfig(ControllerConfig):
    """TDE-NTSM parameters.

    Not a subclass of :class:`~fcc_pin.controllers.tde.TdeConfig`: the law has no
    K_D/K_P, so inherited ``k1``/``k2`` keys would be accepted and silently ignored.
    M̄ is the shared TDE gain with the same key, meaning and default.

    Defaults come from ``scripts/tune_baselines.py`` (paper-2dof, 20 s,
    fv = fc ∈ {0, 50, 100}, the ``sticking`` integrator, 10 sub-steps, L = 1 ms,
    M̄ = 0.15, ideal = period-mean TDE acceleration): the grid point with the lowest
    mean RMS error over joints and scenarios among those with mean|Δu| ≤ 2× TDC's in
    every scenario and joint: mean RMS 1.43e-4 rad vs TDC's 3.37e-3 rad (×0.042),
    mean|Δu| ≤ 1.87× TDC's. The winner is nearly linear (γ = 1.1 at the grid's edge
    towards 1, a small power term K2 = 100, ρ = 0.5): the terminal features cost
    chattering per unit of accuracy under this constraint. The earlier pick (K2 = 3000,
    ρ = 0.9, tuned under the old explicit-integrator physics) now chatters 2.01× TDC's
    and fails the constraint; retune if M̄ or L change.

    Attributes:
        mbar: Diagonal of the constant inertia estimate M̄ (kg·m²), per joint.
        alpha: Sliding-surface weight α (rad^(1−γ)·s^γ), per joint.
        gamma: Velocity exponent γ, 1 < γ < 2, per joint.
        K1: Linear reaching gain K1 (1/s²), per joint.
        K2: Power reaching gain K2 (rad^(1−ρ)/s²), per joint.
        rho: Power reaching exponent ρ, 0 < ρ < 1, per joint.
    """

    name: Literal["ntsm"] = "ntsm"
    mbar: Vector | Literal["auto"] = field(default="auto", metadata=gt0("kg·m²"))
    # Tuned defaults: scripts/tune_baselines.py (stage 2 winner, see above).
    alpha: Vector = field(default=0.001, metadata=gt0("rad^(1-γ)·s^γ"))
    gamma: Vector = field(default=1.1, metadata={"gt": 1.0, "le": 2.0, "doc": "(1 < γ < 2)"})
    K1: Vector = field(default=10000.0, metadata=gt0("1/s²"))
    K2: Vector = field(default=100.0, metadata={"ge": 0.0, "doc": "rad^(1-ρ)/s²"})
    rho: Vector = field(default=0.5, metadata={"gt": 0.0, "le": 1.0, "doc": "(0 < ρ < 1)"})


@dataclass(frozen=True)
class CTCConfig(ControllerConfig):
    """Computed-torque parameters.

    Not a :class:`~fcc_pin.controllers.tde.TdeConfig` (there is no M̄); ``k1``/``k2``
    have the same meaning and the paper's values, so CTC, TDC and FCC share the error
    dynamics (s + k1)(s + k2) and differ only in how they cancel the dynamics.
    They are deliberately not tuned (see ``scripts/tune_baselines.py``).

    Attributes:
        k1: First error-dynamics gain (1/s), per joint.
        k2: Second error-dynamics gain (1/s), per joint.
        model_error: Relative perturbation ε of the model copy's masses and inertias
            (0 is the exact rigid-body model; > −1).
    """

    name: Literal["ctc"] = "ctc"
    k1: Vector = field(default=10.0, metadata=gt0("1/s"))
    k2: Vector = field(default=70.0, metadata=gt0("1/s"))
    model_error: float = field(default=0.0, metadata={"gt": -1.0, "doc": "(relative)"})


@dataclass(frozen=True)
class OracleConfig(ControllerConfig):
    """Oracle parameters: the error-dynamics gains of CTC (tuned like every controller).

    Attributes:
        k1: First error-dynamics gain (1/s), per joint.
        k2: Second error-dynamics gain (1/s), per joint.
        friction_at: ``"predicted"``: the friction law at the mean velocity of the
            coming period under the commanded acceleration, q̇ + ½·L·a (supplies the
            breakaway torque at rest); ``"sensed"``: at the sensed q̇ (sgn 0 = 0: the PD must
            build up the stiction torque at every reversal).
        v_reg: Below this predicted speed (rad/s) the velocity-odd part of the law
            (Coulomb, Stribeck) is scaled by |v|/v_reg, so a converged hold does not
            flip ±Fc from one sample to the next.
        payload: ``"known"``: when the plant's payload is attached (``plant.payload``)
            the oracle's model copy gains the same mass at the same time, so its model
            stays exact; ``"unknown"``: it keeps the unloaded arm's model.
    """

    name: Literal["ctc-oracle"] = "ctc-oracle"
    k1: Vector = field(default=10.0, metadata=gt0("1/s"))
    k2: Vector = field(default=70.0, metadata=gt0("1/s"))
    friction_at: Literal["predicted", "sensed"] = "predicted"
    v_reg: float = field(default=1e-3, metadata=gt0("rad/s"))
    payload: Literal["known", "unknown"] = "known"


CONFIGS: dict[str, type[ControllerConfig]] = {
    "tdc": TDCConfig,
    "fcc": FCCConfig,
    "ntsm": NTSMConfig,
    "ivf": IVFConfig,
    "fls": FLSConfig,
    "ctc": CTCConfig,
    "ctc-oracle": OracleConfig,
}
"""``controller.name`` → its parameter class (the registry's ``config`` of each)."""

