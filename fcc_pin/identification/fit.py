"""Fit a friction law per joint to the residual r = τ − RNEA(q, q̇, q̈) of a log.

Laws (``--friction``), each joint on its own (friction is per joint):

- ``viscous-coulomb``: r = fv·q̇ + fc·sgn(q̇) + c (c a constant offset, e.g. a torque
  sensor's bias; it becomes ``plant.external_torque``). Linear in (fv, fc, c): bounded
  linear least squares (fv, fc ≥ 0; ``scipy.optimize.lsq_linear``).
- ``stribeck``: r = fv·q̇ + (fc + (fs − fc)·e^(−(q̇/vs)²))·sgn(q̇). Nonlinear in vs:
  bounded nonlinear least squares (``scipy.optimize.least_squares``, trust-region
  reflective; fv, fc ≥ 0, fs ≥ fc, 1e-4 ≤ vs ≤ 10 rad/s), started from the
  viscous-Coulomb fit.
- ``sigmoid``: r = φ1/(1 + e^(−φ2(q̇ + φ3))) − φ1/(1 + e^(−φ2·φ3)) (Gaz et al. 2019).
  Bounded nonlinear least squares (φ1 ≥ 0, 0.01 ≤ φ2 ≤ 1000 s/rad, |φ3| ≤ 1 rad/s) from
  three starts (φ2 = 3, 10, 30), the best kept.

Samples near zero velocity: the two sign-based laws are set-valued at q̇ = 0 (a joint
at rest holds any friction up to its static level), so their fits drop the samples with
|q̇| < ``min_speed`` (rad/s, default 0.02); the smooth sigmoid uses every sample. The
reported residual (and ratio) is over every sample, with sgn(0) = 0 as in the plant.

Standard errors: s² (JᵀJ)⁻¹ with J the Jacobian of the model at the estimate and
s² = SSR/(m − p) (m samples used, p parameters); they assume independent residuals of
equal variance, and a bound that is active makes its parameter's error meaningless.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares, lsq_linear
from scipy.special import expit

from fcc_pin.errors import ConfigError
from fcc_pin.identification.replay import ReplayResult, estimate_motion, rigid_body_torque

FRICTION_LAWS: dict[str, tuple[str, ...]] = {
    "viscous-coulomb": ("fv", "fc", "offset"),
    "stribeck": ("fv", "fc", "fs", "vs"),
    "sigmoid": ("phi1", "phi2", "phi3"),
}
"""Each law's parameters, in the order of the fit."""

UNITS = {"fv": "N·m·s/rad", "fc": "N·m", "offset": "N·m", "fs": "N·m", "vs": "rad/s",
         "phi1": "N·m", "phi2": "s/rad", "phi3": "rad/s"}  # fmt: skip


def law_torque(law: str, x: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """The law's torque (N·m) with parameters ``x`` at velocities ``dq`` (sgn(0) = 0)."""
    s = np.sign(dq)
    if law == "viscous-coulomb":
        return x[0] * dq + x[1] * s + x[2]
    if law == "stribeck":
        return x[0] * dq + (x[1] + (x[2] - x[1]) * np.exp(-((dq / x[3]) ** 2))) * s
    phi1, phi2, phi3 = x
    return phi1 * (expit(phi2 * (dq + phi3)) - expit(phi2 * phi3))  # no overflow for large φ2


def _standard_errors(jac: np.ndarray, residual: np.ndarray) -> np.ndarray:
    m, p = jac.shape
    if m <= p:
        return np.full(p, np.inf)
    s2 = float(residual @ residual) / (m - p)
    try:
        cov = np.linalg.inv(jac.T @ jac) * s2
    except np.linalg.LinAlgError:
        return np.full(p, np.inf)
    return np.sqrt(np.maximum(np.diag(cov), 0.0))


def _fit_linear(dq: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    A = np.column_stack([dq, np.sign(dq), np.ones_like(dq)])
    sol = lsq_linear(A, r, bounds=([0.0, 0.0, -np.inf], [np.inf, np.inf, np.inf]))
    return sol.x, _standard_errors(A, r - A @ sol.x)


def _fit_stribeck(dq: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    (fv, fc, _), _ = _fit_linear(dq, r)
    s = np.sign(dq)

    def unpack(y: np.ndarray) -> np.ndarray:  # y = (fv, fc, fs − fc, vs)
        return np.array([y[0], y[1], y[1] + y[2], y[3]])

    def fun(y: np.ndarray) -> np.ndarray:
        return law_torque("stribeck", unpack(y), dq) - r

    best = None
    for vs0 in (0.02, 0.1, 0.5):
        sol = least_squares(fun, [fv, fc, 0.1 * fc + 1e-3, vs0], x_scale="jac",
                            bounds=([0, 0, 0, 1e-4], [np.inf, np.inf, np.inf, 10.0]))  # fmt: skip
        if best is None or sol.cost < best.cost:
            best = sol
    x = unpack(best.x)
    e = np.exp(-((dq / x[3]) ** 2))
    jac = np.column_stack([dq, (1 - e) * s, e * s,
                           (x[2] - x[1]) * e * 2 * dq**2 / x[3] ** 3 * s])  # fmt: skip
    return x, _standard_errors(jac, best.fun)


def _fit_sigmoid(dq: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    def fun(x: np.ndarray) -> np.ndarray:
        return law_torque("sigmoid", x, dq) - r

    phi1 = max(float(np.percentile(np.abs(r), 95)), 1e-6)
    best = None
    for phi2 in (3.0, 10.0, 30.0):
        sol = least_squares(fun, [phi1, phi2, 0.0], x_scale="jac",
                            bounds=([0.0, 0.01, -1.0], [np.inf, 1e3, 1.0]))  # fmt: skip
        if best is None or sol.cost < best.cost:
            best = sol
    phi1, phi2, phi3 = best.x
    a = expit(phi2 * (dq + phi3))
    b = expit(phi2 * phi3)
    jac = np.column_stack([a - b, phi1 * (a * (1 - a) * (dq + phi3) - b * (1 - b) * phi3),
                           phi1 * phi2 * (a * (1 - a) - b * (1 - b))])  # fmt: skip
    return best.x, _standard_errors(jac, best.fun)


@dataclass(frozen=True)
class FrictionFit:
    """Fitted parameters per joint.

    Attributes:
        law: The friction law.
        values: Parameter name → one value per joint.
        errors: Parameter name → one standard error per joint.
        samples: Samples used per joint.
        min_speed: Velocity threshold of the sign-based laws (rad/s).
    """

    law: str
    values: dict[str, np.ndarray]
    errors: dict[str, np.ndarray]
    samples: np.ndarray
    min_speed: float

    def torque(self, dq: np.ndarray) -> np.ndarray:
        """The fitted friction (N·m) at velocities ``dq`` (N, n)."""
        names = FRICTION_LAWS[self.law]
        return np.column_stack([
            law_torque(self.law, np.array([self.values[k][j] for k in names]), dq[:, j])
            for j in range(dq.shape[1])
        ])  # fmt: skip

    def to_json(self) -> dict[str, Any]:
        """The fit's JSON entries."""
        return {"friction": self.law, "min_speed": self.min_speed,
                "parameters": {k: v.tolist() for k, v in self.values.items()},
                "standard_errors": {k: v.tolist() for k, v in self.errors.items()},
                "units": {k: UNITS[k] for k in self.values},
                "samples_used": self.samples.tolist()}  # fmt: skip

    def format_table(self, joints: tuple[str, ...]) -> str:
        """Parameters ± standard errors, one line per joint."""
        names = FRICTION_LAWS[self.law]
        head = "".join(f"{f'{k} ({UNITS[k]})':>26}" for k in names)
        lines = [f"{self.law} friction, ± one standard error", f"{'joint':<16}{head}"]
        for j, joint in enumerate(joints):
            cells = "".join(f"{f'{self.values[k][j]:.5g} ± {self.errors[k][j]:.2g}':>26}"
                            for k in names)  # fmt: skip
            lines.append(f"{joint:<16}{cells}")
        return "\n".join(lines)

    def config_toml(self, robot_keys: dict[str, Any], source: str) -> str:
        """A TOML snippet ``--config`` accepts: the robot and the identified friction."""
        def value(x: Any) -> str:
            if isinstance(x, str):
                return f'"{x}"'
            if isinstance(x, (list, tuple, np.ndarray)):
                return "[" + ", ".join(repr(float(v)) for v in x) + "]"
            return repr(float(x))

        v = self.values
        friction = {"viscous-coulomb": {"fv": v.get("fv"), "fc": v.get("fc"), "phi1": 0.0},
                    "stribeck": {"fv": v.get("fv"), "fc": v.get("fc"), "fs": v.get("fs"),
                                 "vs": v.get("vs"), "phi1": 0.0},
                    "sigmoid": {"fv": 0.0, "fc": 0.0, "phi1": v.get("phi1"),
                                "phi2": v.get("phi2"), "phi3": v.get("phi3")}}  # fmt: skip
        friction = friction[self.law]
        lines = [f"# fcc-pin identify --friction {self.law} --log {source}", "[robot]"]
        lines += [f"{k} = {value(x)}" for k, x in robot_keys.items()]
        if self.law == "viscous-coulomb":
            lines += ["", "[plant]", f"external_torque = {value(v['offset'])}"]
        lines += ["", "[plant.friction]"]
        lines += [f"{k} = {value(x)}" for k, x in friction.items()]
        return "\n".join(lines) + "\n"


def fit_friction(law: str, dq: np.ndarray, residual: np.ndarray, min_speed: float = 0.02,
                 progress: Callable[[int, int], None] | None = None) -> FrictionFit:  # fmt: skip
    """Fit ``law`` per joint to ``residual`` (N·m) against velocities ``dq`` (rad/s), (N, n).

    ``progress(done, n)`` is called after each joint's fit.

    Raises:
        ConfigError: For an unknown law, a negative ``min_speed``, or a joint with fewer
            samples above ``min_speed`` than the law has parameters.
    """
    if law not in FRICTION_LAWS:
        raise ConfigError(f"--friction = {law!r}: expected one of "
                          f"{', '.join(map(repr, FRICTION_LAWS))}")  # fmt: skip
    if not min_speed >= 0.0:
        raise ConfigError(f"--min-speed = {min_speed!r}: expected a speed >= 0 rad/s")
    names = FRICTION_LAWS[law]
    values = {k: np.empty(dq.shape[1]) for k in names}
    errors = {k: np.empty(dq.shape[1]) for k in names}
    used = np.empty(dq.shape[1], dtype=int)
    fit = {"viscous-coulomb": _fit_linear, "stribeck": _fit_stribeck, "sigmoid": _fit_sigmoid}
    for j in range(dq.shape[1]):
        keep = np.abs(dq[:, j]) >= min_speed if law != "sigmoid" else np.ones(len(dq), bool)
        if keep.sum() <= len(names):
            raise ConfigError(
                f"--friction {law}: joint {j + 1} has {int(keep.sum())} samples with |q̇| >= "
                f"--min-speed {min_speed:g} rad/s; expected more than {len(names)}"
            )
        x, se = fit[law](dq[keep, j], residual[keep, j])
        for k, name in enumerate(names):
            values[name][j], errors[name][j] = x[k], se[k]
        used[j] = int(keep.sum())
        if progress is not None:
            progress(j + 1, dq.shape[1])
    return FrictionFit(law, values, errors, used, float(min_speed))


BOUNDS = {"viscous-coulomb": ([0.0, 0.0, -np.inf], [np.inf, np.inf, np.inf]),
          "stribeck": ([0.0, 0.0, 0.0, 1e-4], [np.inf, np.inf, np.inf, 10.0]),
          "sigmoid": ([0.0, 0.01, -1.0], [np.inf, 1e3, 1.0])}  # fmt: skip
"""Bounds of each law's parameters in the joint fit (stribeck: fv, fc, fs − fc, vs)."""


def _joint_friction(fit: FrictionFit, Y: np.ndarray, dq: np.ndarray, tau: np.ndarray,
                    keep: np.ndarray) -> np.ndarray:  # fmt: skip
    """Friction parameters (n, p) fitted jointly with unconstrained base parameters.

    Variable projection: for given friction the best rigid body is the linear least
    squares on Y's columns, so the friction parameters minimise the part of
    τ − τ_f orthogonal to them, ‖(1 − QQᵀ)(τ − τ_f)‖ over the kept rows (Y = QR).
    """
    names = FRICTION_LAWS[fit.law]
    n = dq.shape[1]
    x0 = np.array([[fit.values[k][j] for k in names] for j in range(n)])
    if fit.law == "stribeck":
        x0[:, 2] = np.maximum(x0[:, 2] - x0[:, 1], 0.0)
    rows = keep.reshape(-1)
    Q, _ = np.linalg.qr(Y[rows])
    y = tau.reshape(-1)[rows]

    def full(x: np.ndarray) -> np.ndarray:
        x = x.reshape(n, len(names)).copy()
        if fit.law == "stribeck":
            x[:, 2] += x[:, 1]
        return x

    def fun(x: np.ndarray) -> np.ndarray:
        p = full(x)
        f = np.column_stack([law_torque(fit.law, p[j], dq[:, j]) for j in range(n)])
        r = y - f.reshape(-1)[rows]
        return r - Q @ (Q.T @ r)

    lo, hi = BOUNDS[fit.law]
    start = np.clip(x0.reshape(-1), np.tile(lo, n), np.tile(hi, n))
    sol = least_squares(fun, start, bounds=(np.tile(lo, n), np.tile(hi, n)), x_scale="jac")
    return full(sol.x)


def identify(log: Any, robot: Any, law: str, window: int = 21, min_speed: float = 0.02,
             rigid_body: bool = False, progress: Callable[[int, int], None] | None = None,
             ) -> tuple[FrictionFit, ReplayResult, np.ndarray]:  # fmt: skip
    """Fit ``law`` to ``log`` with ``robot``'s rigid-body model (or with its own, too).

    With ``rigid_body``, the friction is first fitted jointly with unconstrained base
    parameters (variable projection, :func:`_joint_friction`), then every link's inertial
    parameters are fitted physically consistently to τ − τ_f
    (:mod:`fcc_pin.identification.rigid_body`, from the configured model), and the
    friction is refitted on τ − Y·π for its standard errors (conditional on π); the JSON
    gains a ``rigid_body`` entry.

    ``progress(done, total)`` is called after each joint's friction fit (``total``: the
    joints, twice with ``rigid_body``).

    Returns:
        The fit, a :class:`~fcc_pin.identification.replay.ReplayResult` whose prediction
        is the rigid body + the fitted friction (its ``extra`` holds the fit's JSON), and
        the filtered velocities q̇ (rad/s, (N, n)) the fit used.
    """
    motion = estimate_motion(log, window)
    rigid = rigid_body_torque(robot, motion)
    n, rounds = motion.dq.shape[1], 2 if rigid_body else 1

    def step(offset: int) -> Callable[[int, int], None] | None:
        if progress is None:
            return None
        return lambda done, _n: progress(offset + done, rounds * n)

    fit = fit_friction(law, motion.dq, log.tau - rigid, min_speed, step(0))
    extra: dict[str, Any] = {}
    if rigid_body:
        from fcc_pin.identification.rigid_body import fit_rigid_body, regressor

        Y = regressor(robot, motion.q, motion.dq, motion.ddq)
        keep = np.abs(motion.dq) >= (min_speed if law != "sigmoid" else 0.0)
        joint = _joint_friction(fit, Y, motion.dq, log.tau, keep)
        names = FRICTION_LAWS[law]
        values = {k: joint[:, i] for i, k in enumerate(names)}
        joint_fit = FrictionFit(law, values, fit.errors, fit.samples, fit.min_speed)
        body = fit_rigid_body(robot, Y, log.tau - joint_fit.torque(motion.dq))
        rigid = (Y @ body.parameters).reshape(log.tau.shape)
        fit = fit_friction(law, motion.dq, log.tau - rigid, min_speed, step(n))
        extra["rigid_body"] = body.to_json()
    predicted = rigid + fit.torque(motion.dq)
    result = ReplayResult(robot.joint_names, log.t, log.tau, predicted,
                          {**fit.to_json(), **extra})  # fmt: skip
    return fit, result, motion.dq
