"""Section 1 of the report: the setup and every choice the paper leaves open.

Every value is read from the configurations the runs used, next to what the paper states.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.controllers.fuzzy import uniform_partition
from fcc_pin.experiments.analysis.findings import SCENARIOS, VARIANTS, Reproduction
from fcc_pin.loop.trajectory import make_trajectory
from fcc_pin.model.robot import load_robot_from_config
from fcc_pin.report.format import num, table
from fcc_pin.report.labels import controller_label, controller_order

__all__ = ["setup_section"]

Row = tuple[str, str, str, str]
"""``(what, paper, ours, note)``."""


def setup_section(reproduction: Reproduction) -> list[str]:
    """Section 1 as Markdown lines: the setup table and the controllers' parameters.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`; the
            controller settings are read from its FCC and TDC runs (defaults when absent).
    """
    base = reproduction.base
    fcc_cfg = _run_controller_config(reproduction, "fcc")
    tdc_cfg = _run_controller_config(reproduction, "tdc")
    limits, n, robot_name = _robot_facts(base)
    ref_period = make_trajectory(base.trajectory, n).period
    rows = [
        *_run_rows(reproduction, robot_name, ref_period),
        *_controller_rows(fcc_cfg, tdc_cfg, n),
        *_limit_rows(base, limits, ref_period),
        *_extra_setup_rows(base, fcc_cfg),
    ]
    return [
        "## 1. Setup and the choices the paper leaves open",
        "",
        "Every value below is read from the configurations the runs used.",
        "",
        table(("what", "paper", "ours", "note"), rows),
        "",
        "### Controllers and their parameters",
        "",
        _controllers_table(reproduction),
        "",
        'The paper cites no source and gives no law or gains for its NTSM ("founded on the '
        'principles of TDE and sliding-mode control", §4); our NTSM follows Jin et al. '
        "(IEEE TIE 2009), an attribution and a tuning of ours. The paper runs only TDC, "
        "NTSM and FCC; IVF, FLS, CTC and `fcc-tuned` are our additions.",
        "",
    ]


def _run_controller_config(reproduction: Reproduction, name: str) -> Any:
    """The controller config of the first run of ``name``, else that controller's default."""
    return next(
        (by[name].config.controller for by in reproduction.results.values() if name in by),
        CONTROLLERS[name].config(),
    )


def _robot_facts(base: RunConfig) -> tuple[str, int, str]:
    """``(effort limits text (N·m), number of joints, robot name)``.

    The report must still be written when the robot does not load: the limits then say
    why and two joints are assumed.
    """
    try:
        robot = load_robot_from_config(base.robot)
        limits = ", ".join(num(x) for x in robot.effort_limit) + " N·m"
        return limits, robot.n_joints, robot.name
    except Exception as exc:  # noqa: BLE001 - the report must still be written
        return f"n/a ({exc})", 2, base.robot.name


def _fuzzy_facts(fcc_cfg: Any, n: int) -> tuple[str, str]:
    """``(centres, width)`` (rad/s) of FCC's membership functions on joint 1, as text."""
    try:
        part = uniform_partition(
            n, fcc_cfg.n_sets, np.broadcast_to(fcc_cfg.s_max, (n,)), fcc_cfg.width
        )
    except Exception:  # noqa: BLE001
        return "n/a", "n/a"
    return ", ".join(num(c, 3) for c in part.centres[0]), num(part.widths[0, 0], 3)


def _initial_text(init: Any) -> str:
    """How the runs start (``base.initial``), in words."""
    text = {
        "reference": "on the reference: θ(0) = θ_d(0), θ̇(0) = θ̇_d(0)",
        "rest": "at rest: θ(0) = θ_d(0), θ̇(0) = 0",
    }.get(init.mode, init.mode)
    if init.q is not None or init.dq is not None:
        text += f" (explicit q = {init.q}, q̇ = {init.dq})"
    return text


def _run_rows(reproduction: Reproduction, robot_name: str, ref_period: float) -> list[Row]:
    """Arm, reference, scenarios, timing, integration and start of the runs.

    Args:
        reproduction: The reproduction (its first run holds the resolved reference).
        robot_name: Name of the simulated arm.
        ref_period: Period of the reference (s).
    """
    base, sim = reproduction.base, reproduction.base.sim
    first_run = next(iter(next(iter(reproduction.results.values()), {}).values()), None)
    tr = first_run.config.trajectory if first_run is not None else base.trajectory  # resolved
    return [
        (
            "arm",
            "Table 1, eqs. 38–41",
            f"`{robot_name}` (URDF, dynamics from Pinocchio)",
            "the model check below compares the two",
        ),
        (
            "reference",
            "θ_d = 2·sin(0.5πt) rad, both joints",
            f"{tr.offset} + {tr.amplitude}·sin(2π·{tr.frequency}·t + {tr.phase}) rad "
            f"(period {num(ref_period)} s)",
            "",
        ),
        (
            "friction scenarios (Fv = Fc)",
            "0, 50, 100",
            ", ".join(f"`{k}` {num(v)}" for k, v in SCENARIOS.items()),
            "N·m·s/rad and N·m",
        ),
        (
            "duration, samples",
            "20,000 samples (§4.4); duration not stated",
            f"{num(sim.duration)} s, {base.n_steps} samples",
            "our duration; five 4-s reference cycles",
        ),
        (
            "control period L",
            "not stated",
            f"{num(sim.period * 1e3)} ms, zero-order hold",
            "ours: with our 20 s it gives the paper's 20,000 samples",
        ),
        (
            "integration sub-steps",
            "not stated",
            f"{sim.substeps} per period (h = {num(sim.period / sim.substeps * 1e3)} ms)",
            "",
        ),
        ("integrator", "not stated", f"`{base.plant.integrator}`", "study below"),
        (
            "TDE acceleration θ̈(t − L)",
            "not stated",
            f"`{base.sensing.acceleration}`",
            "study below",
        ),
        ("history at t = 0", "not stated", "u(−L) = 0, θ̈(−L) = 0", ""),
        ("initial state", "not stated", _initial_text(base.initial), "study below"),
    ]


def _controller_rows(fcc_cfg: Any, tdc_cfg: Any, n: int) -> list[Row]:
    """FCC's and TDC's settings: M̄, gains, fuzzy sets, adaptation rate (1/s²), θ(0)."""
    centres, widths = _fuzzy_facts(fcc_cfg, n)
    kd = np.asarray(tdc_cfg.k1, dtype=float) + np.asarray(tdc_cfg.k2, dtype=float)
    kp = np.asarray(tdc_cfg.k1, dtype=float) * np.asarray(tdc_cfg.k2, dtype=float)
    return [
        (
            "M̄, k1, k2",
            "0.15, 10, 70",
            f"{fcc_cfg.mbar}, {fcc_cfg.k1}, {fcc_cfg.k2}",
            "the paper's values",
        ),
        (
            "TDC gains",
            "not stated",
            f"K_D = k1 + k2 = {num(float(np.mean(kd)))}, K_P = k1·k2 = {num(float(np.mean(kp)))}",
            "the same linear error dynamics as FCC",
        ),
        (
            "fuzzy sets",
            "five Gaussian sets NB…PB (eqs. 21–22); centres and widths not stated",
            f"{fcc_cfg.n_sets} Gaussian sets, centres {centres} rad/s, width {widths} rad/s",
            f"s_max = {fcc_cfg.s_max} rad/s, width = {fcc_cfg.width} × spacing",
        ),
        ("adaptation rate η", "not stated", f"{fcc_cfg.eta} 1/s²", "study below"),
        ("θ(0)", "not stated", f"{fcc_cfg.theta0}", "θ(0) = 0 with η = 0 is exactly TDC"),
    ]


def _limit_rows(base: RunConfig, limits: str, ref_period: float) -> list[Row]:
    """Effort limits, the metrics window and the runaway guard.

    Args:
        base: The base configuration.
        limits: Effort limits as text (N·m).
        ref_period: Period of the reference (s).
    """
    window = base.metrics.window_periods
    return [
        ("effort limits", "not stated", limits, "commands beyond are clipped and counted"),
        (
            "metrics window",
            "last three cycles",
            f"last {num(window)} reference periods ({num(window * ref_period)} s)",
            "MAV, RMS, Var of e = θ_d − θ; Var is the variance (see section 4)",
        ),
        (
            "box-plot outliers (Fig. 14)",
            '"outside the upper and lower limits" (limits not defined)',
            "beyond 1.5·IQR of the box, over the metrics window",
            "our rule (MATLAB's default); the window leaves the start transient out",
        ),
        ("runaway guard", "—", f"|θ̇| > {num(base.sim.max_velocity)} rad/s stops a run", ""),
    ]


def _extra_setup_rows(base: RunConfig, fcc_cfg: Any) -> list[Row]:
    """Rows for the model extensions beyond the paper (read defensively from the config)."""
    return [
        _friction_row(base),
        _measurement_row(base),
        _disturbance_row(base),
        _safeguard_row(fcc_cfg),
    ]


def _friction_row(base: RunConfig) -> Row:
    """The friction model: eq. 41, or its Stribeck / cogging extensions."""
    friction = base.plant.friction
    model = getattr(friction, "model", "static")
    extra = []
    if getattr(friction, "fs", None) is not None:
        extra.append(f"Stribeck fs = {friction.fs}, vs = {friction.vs}")
    if np.any(np.asarray(getattr(friction, "cogging_amplitude", 0.0), dtype=float) != 0):
        extra.append(f"cogging {friction.cogging_amplitude} N·m")
    if model == "static" and not extra:
        text = (
            "eq. 41 with set-valued Coulomb friction at rest, λ ∈ Fc·Sgn(q̇) (joints can stick)"
            if base.plant.integrator == "sticking"
            else f"eq. 41, sgn(0) = 0 (`{base.plant.integrator}`)"
        )
    else:
        text = f"`{model}`"
    return (
        "friction model",
        "eq. 41",
        text + (f" ({'; '.join(extra)})" if extra else ""),
        "only Fv and Fc vary between scenarios",
    )


def _measurement_row(base: RunConfig) -> Row:
    """What the controller measures: exact samples, or noise, quantisation, delay, filter."""
    sensing = base.sensing
    if getattr(sensing, "is_ideal", True):
        return (
            "measurements",
            "not stated",
            "exact sampled θ, θ̇ (no noise, quantisation or delay)",
            "",
        )
    parts = [f"velocity `{getattr(sensing, 'velocity', '?')}`"]
    noise = getattr(sensing, "noise", None)
    if noise is not None:
        parts.append(f"noise σ_θ = {noise.position}, σ_θ̇ = {noise.velocity}")
    parts += [
        f"quantisation {getattr(sensing, 'quantization', 0)} counts/rev",
        f"delay {getattr(sensing, 'delay', 0)} samples",
        f"acceleration filter {getattr(sensing, 'acceleration_filter', 0)} Hz",
    ]
    return ("measurements", "not stated", ", ".join(parts), "")


def _disturbance_row(base: RunConfig) -> Row:
    """The external disturbance τ_d (N·m) of eq. 1, unused in the paper's Section 4."""
    disturbance = getattr(base.plant, "disturbance", None)
    kind = getattr(disturbance, "kind", "none")
    tau = np.asarray(getattr(base.plant, "external_torque", 0.0), dtype=float)
    ours = (
        "none"
        if kind == "none" and not np.any(tau)
        else f"`{kind}`, constant {base.plant.external_torque} N·m"
    )
    return ("external disturbance τ_d", "eq. 1, not used in Section 4", ours, "")


def _safeguard_row(fcc_cfg: Any) -> Row:
    """FCC's adaptation safeguards (leakage, bound on θ) beyond eq. 26."""
    leakage = getattr(fcc_cfg, "leakage", 0.0)
    theta_max = getattr(fcc_cfg, "theta_max", None)
    ours = (
        "none (eq. 26 as printed)"
        if not leakage and theta_max is None
        else f"leakage {leakage}, |θ| ≤ {theta_max}"
    )
    return ("adaptation safeguards", "none (eq. 26)", ours, "")


def _controllers_table(reproduction: Reproduction) -> str:
    """Every controller run: label, what it is and its parameters (from its first run)."""
    rows = []
    for name in controller_order(n for by in reproduction.results.values() for n in by):
        result = next(by[name] for by in reproduction.results.values() if name in by)
        params = {k: v for k, v in config_to_dict(result.config.controller).items() if k != "name"}
        if name in VARIANTS:
            base_name, changes = VARIANTS[name]
            summary = f"{base_name.upper()} tuned like the baselines ({', '.join(changes)})"
        else:
            summary = CONTROLLERS[name].summary if name in CONTROLLERS else ""
        rows.append(
            (controller_label(name), summary, ", ".join(f"{k} = {v}" for k, v in params.items()))
        )
    return table(("controller", "what", "parameters"), rows)
