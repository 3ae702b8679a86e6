"""Check the paper's closed-form model (eqs. 38–40) against Pinocchio, state by state.

:func:`check_model` builds the Pinocchio model of :func:`fcc_pin.model.paper_arm.paper_arm_urdf`,
samples random states (θ uniform in [−π, π] rad, θ̇ uniform in [−5, 5] rad/s, from a
seeded :class:`numpy.random.Generator`) and reports the largest absolute discrepancy
of each quantity over all states. The result makes the errata of DESIGN.md §3
visible with numbers:

- M (eq. 38), its time derivative and the product C(θ, θ̇)·θ̇ (eq. 39) agree with
  Pinocchio to round-off;
- the printed G (eq. 40) is off on joint 1 by exactly −m1·(l1² − lc1²)·(g/l1)·cos θ1
  (≈ 7.36 N·m at most for Table 1); the corrected G agrees;
- the printed C matrix differs from Pinocchio's Christoffel C, and Ṁ − 2C is not
  skew-symmetric for it (while it is for Pinocchio's), although θ̇ᵀ(Ṁ − 2C)θ̇ = 0.

Ṁ is computed analytically by Pinocchio (never by finite differences): with v = 0,
a = e_j and zero gravity, RNEA returns M(θ)·e_j, so its configuration derivative
from ``computeRNEADerivatives`` is ∂(M e_j)/∂θ, and Ṁ[:, j] = (∂(M e_j)/∂θ)·θ̇.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from fcc_pin.errors import ConfigError, RobotLoadError
from fcc_pin.model import closed_form as cf
from fcc_pin.model.paper_arm import PaperArmParams, paper_arm_urdf

__all__ = ["DEFAULT_TOL", "ModelCheckReport", "check_model", "pinocchio_paper_arm"]

#: Default agreement tolerance (absolute, in the quantity's SI unit). Round-off of the
#: paper's arm is ~1e-13; 1e-9 leaves room for larger arms.
DEFAULT_TOL: float = 1e-9

#: Range of the sampled joint angles (rad) and velocities (rad/s).
THETA_RANGE: tuple[float, float] = (-math.pi, math.pi)
THETA_DOT_RANGE: tuple[float, float] = (-5.0, 5.0)

# (field, label, unit, expectation): expectation "agree" means the closed form is
# expected to match Pinocchio; "erratum" means DESIGN.md §3 says the paper is wrong.
_ROWS: tuple[tuple[str, str, str, str], ...] = (
    ("mass_matrix", "M(θ), eq. 38 vs pin.crba", "kg·m²", "agree"),
    ("mass_matrix_dot", "Ṁ = dM/dt of eq. 38 vs Pinocchio (RNEA derivatives)", "kg·m²/s", "agree"),
    ("coriolis_vector", "C(θ,θ̇)·θ̇, eq. 39 vs pin.nonLinearEffects − G", "N·m", "agree"),
    (
        "coriolis_matrix",
        "C matrix, eq. 39 as printed vs pin.computeCoriolisMatrix",
        "kg·m²/s",
        "erratum",
    ),
    (
        "gravity_printed",
        "G(θ), eq. 40 printed e1 vs pin.computeGeneralizedGravity",
        "N·m",
        "erratum",
    ),
    ("gravity_corrected", "G(θ), eq. 40 corrected e1 vs Pinocchio", "N·m", "agree"),
    ("gravity_error_model", "G_printed − G_pin vs [−m1(l1²−lc1²)(g/l1)cos θ1, 0]", "N·m", "agree"),
    ("skew_printed", "max |N + Nᵀ|, N = Ṁ − 2·C_printed (skew-symmetry)", "kg·m²/s", "erratum"),
    ("skew_pinocchio", "max |N + Nᵀ|, N = Ṁ − 2·C_pinocchio (skew-symmetry)", "kg·m²/s", "agree"),
    ("energy_printed", "θ̇ᵀ(Ṁ − 2·C_printed)θ̇ (should be 0)", "W", "agree"),
)


def _tol_str(tol: float) -> str:
    mantissa, exponent = f"{tol:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def pinocchio_paper_arm(params: PaperArmParams | None = None) -> pin.Model:
    """Build the Pinocchio model of the paper's arm, with gravity set from ``params.g``.

    Args:
        params: Arm parameters; Table 1 when omitted.

    Returns:
        The model (nq = nv = 2), ``model.gravity.linear = (0, 0, −g)`` (m/s²).

    Raises:
        RobotLoadError: If the generated URDF does not give a 2-DOF model.
    """
    p = PaperArmParams() if params is None else params
    model = pin.buildModelFromXML(paper_arm_urdf(p))
    if model.nq != 2 or model.nv != 2:
        raise RobotLoadError(
            f"paper arm URDF: expected nq = nv = 2, got nq = {model.nq}, nv = {model.nv}"
        )
    model.gravity = pin.Motion(np.array([0.0, 0.0, -p.g]), np.zeros(3))
    return model


@dataclass(frozen=True)
class ModelCheckReport:
    """Largest absolute discrepancies between the closed form and Pinocchio.

    All ``max`` values are over the sampled states, taken elementwise over the
    matrix or vector, in the quantity's SI unit.

    Attributes:
        params: The arm checked.
        n_states: Number of sampled states.
        seed: Seed of the state sampler.
        tol: Agreement tolerance used for the verdicts.
        mass_matrix: max |M_eq38 − M_crba| (kg·m²).
        mass_matrix_dot: max |Ṁ_eq38 − Ṁ_pin| (kg·m²/s).
        coriolis_vector: max |C_eq39·θ̇ − (nle − G)_pin| (N·m).
        coriolis_matrix: max |C_eq39 − C_pin| (kg·m²/s).
        gravity_printed: max |G_eq40,printed − G_pin| (N·m).
        gravity_corrected: max |G_eq40,corrected − G_pin| (N·m).
        gravity_error_model: max |(G_printed − G_pin) − [−A·cos θ1, 0]| with
            A = m1·(l1² − lc1²)·g/l1 (N·m).
        gravity_error_amplitude: A = m1·(l1² − lc1²)·g/l1 (N·m), ≈ 7.3575 for Table 1.
        gravity_error_coefficient: Least-squares k in (G_printed − G_pin)_1 ≈ k·cos θ1
            over the samples (N·m); −A when the error model holds (the printed G is
            too small by A·cos θ1).
        skew_printed: max |N + Nᵀ| for N = Ṁ_pin − 2·C_eq39 (kg·m²/s).
        skew_pinocchio: max |N + Nᵀ| for N = Ṁ_pin − 2·C_pin (kg·m²/s).
        energy_printed: max |θ̇ᵀ(Ṁ_pin − 2·C_eq39)θ̇| (W).
        energy_pinocchio: max |θ̇ᵀ(Ṁ_pin − 2·C_pin)θ̇| (W).
    """

    params: PaperArmParams
    n_states: int
    seed: int
    tol: float
    mass_matrix: float
    mass_matrix_dot: float
    coriolis_vector: float
    coriolis_matrix: float
    gravity_printed: float
    gravity_corrected: float
    gravity_error_model: float
    gravity_error_amplitude: float
    gravity_error_coefficient: float
    skew_printed: float
    skew_pinocchio: float
    energy_printed: float
    energy_pinocchio: float

    def agrees(self, name: str) -> bool:
        """Whether the quantity ``name`` (a field name) is within ``tol``."""
        return bool(getattr(self, name) <= self.tol)

    def _verdict(self, name: str, expectation: str) -> str:
        if self.agrees(name):
            return f"agrees (≤{_tol_str(self.tol)})"
        return "DIFFERS (erratum)" if expectation == "erratum" else "DIFFERS (unexpected!)"

    @property
    def as_expected(self) -> bool:
        """True when every quantity that should agree with Pinocchio does."""
        return all(self.agrees(name) for name, _, _, exp in _ROWS if exp == "agree")

    def rows(self) -> list[tuple[str, float, str]]:
        """Table rows.

        Returns:
            One ``(quantity, max abs discrepancy, verdict)`` tuple per checked quantity;
            the quantity label ends with its unit in brackets.
        """
        return [
            (f"{label} [{unit}]", float(getattr(self, name)), self._verdict(name, exp))
            for name, label, unit, exp in _ROWS
        ]

    def format_table(self) -> str:
        """Render the report as a plain-text table (for ``fcc-pin check-model``).

        Returns:
            A multi-line string ending with a newline.
        """
        p = self.params
        rows = self.rows()
        w_q = max(len("quantity"), *(len(r[0]) for r in rows))
        w_v = max(len("verdict"), *(len(r[2]) for r in rows))
        header = f"{'quantity':<{w_q}}  {'max |Δ|':>10}  verdict"
        rule = "-" * (w_q + 2 + 10 + 2 + w_v)
        lines = [
            "Closed-form model of Sun, Liang & Wan (2023), eqs. 38-40, vs Pinocchio",
            (
                f"arm: l1={p.l1:g} l2={p.l2:g} lc1={p.lc1:g} lce={p.lce:g} I1={p.I1:g} "
                f"Ie={p.Ie:g} m1={p.m1:g} me={p.me:g} delta_e={p.delta_e:g} rad g={p.g:g}"
            ),
            (
                f"{self.n_states} random states (seed {self.seed}): θ in [-π, π] rad, "
                f"θ̇ in [{THETA_DOT_RANGE[0]:g}, {THETA_DOT_RANGE[1]:g}] rad/s; "
                f"tolerance {_tol_str(self.tol)}"
            ),
            "",
            header,
            rule,
        ]
        lines += [f"{q:<{w_q}}  {d:>10.3e}  {v}" for q, d, v in rows]
        lines += [
            rule,
            "Erratum in eq. 40: printed e1 = m1·l1·lc1 − I1 − m1·l1²; physically e1 = m1·l1·lc1"
            " − I1 − m1·lc1².",
            "  So G_printed − G_true = [−A·cos θ1, 0] with"
            f" A = m1(l1² − lc1²)·g/l1 = {self.gravity_error_amplitude:.4f} N·m",
            f"  (least-squares coefficient of cos θ1 over the samples:"
            f" {self.gravity_error_coefficient:+.4f} N·m).",
            "Eq. 39's C gives the right C·θ̇ but is not the Christoffel matrix, so Ṁ − 2C is not",
            "  skew-symmetric for it; use pin.computeCoriolisMatrix where the matrix matters.",
        ]
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary of the report (parameters, numbers, rows, verdicts)."""
        return {
            "params": dataclasses.asdict(self.params),
            "n_states": self.n_states,
            "seed": self.seed,
            "tol": self.tol,
            "max_abs_discrepancy": {name: float(getattr(self, name)) for name, _, _, _ in _ROWS},
            "gravity_error_amplitude": self.gravity_error_amplitude,
            "gravity_error_coefficient": self.gravity_error_coefficient,
            "energy_pinocchio": self.energy_pinocchio,
            "as_expected": self.as_expected,
            "rows": [
                {"quantity": q, "max_abs_discrepancy": d, "verdict": v} for q, d, v in self.rows()
            ],
        }


def _check_int(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ConfigError(f"{name} = {value!r}: expected an integer ≥ {minimum}")
    if value < minimum:
        raise ConfigError(f"{name} = {value!r}: expected an integer ≥ {minimum}")
    return int(value)


def check_model(
    params: PaperArmParams | None = None,
    n_states: int = 1000,
    seed: int = 0,
    tol: float = DEFAULT_TOL,
) -> ModelCheckReport:
    """Compare the paper's closed form with Pinocchio over random states.

    Args:
        params: Arm parameters; Table 1 when omitted.
        n_states: Number of random states (θ, θ̇) to sample (≥ 1).
        seed: Seed of the :class:`numpy.random.Generator` (≥ 0).
        tol: Absolute tolerance for the "agrees" verdicts (SI units).

    Returns:
        The report of maximum absolute discrepancies.

    Raises:
        ConfigError: If ``n_states``, ``seed`` or ``tol`` is invalid.
    """
    p = PaperArmParams() if params is None else params
    n = _check_int("n_states", n_states, 1)
    seed = _check_int("seed", seed, 0)
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (tol > 0):
        raise ConfigError(f"tol = {tol!r}: expected a positive number")
    if not math.isfinite(tol):
        raise ConfigError(f"tol = {tol!r}: expected a finite positive number")

    model = pinocchio_paper_arm(p)
    data = model.createData()
    model0 = pin.Model(model)  # zero-gravity copy for Ṁ
    model0.gravity = pin.Motion.Zero()
    data0 = model0.createData()

    rng = np.random.default_rng(seed)
    thetas = rng.uniform(*THETA_RANGE, size=(n, 2))
    theta_dots = rng.uniform(*THETA_DOT_RANGE, size=(n, 2))

    amp = p.m1 * (p.l1**2 - p.lc1**2) * p.g / p.l1
    zeros = np.zeros(2)
    eye = np.eye(2)
    err = dict.fromkeys(
        (
            "mass_matrix",
            "mass_matrix_dot",
            "coriolis_vector",
            "coriolis_matrix",
            "gravity_printed",
            "gravity_corrected",
            "gravity_error_model",
            "skew_printed",
            "skew_pinocchio",
            "energy_printed",
            "energy_pinocchio",
        ),
        0.0,
    )
    g_err_1 = np.empty(n)

    def upd(key: str, value: np.ndarray | float) -> None:
        err[key] = max(err[key], float(np.max(np.abs(value))))

    for k in range(n):
        q = thetas[k]
        v = theta_dots[k]

        m_pin = np.array(pin.crba(model, data, q))
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        g_pin = np.array(pin.computeGeneralizedGravity(model, data, q))
        cv_pin = np.array(pin.nonLinearEffects(model, data, q, v)) - g_pin
        c_pin = np.array(pin.computeCoriolisMatrix(model, data, q, v))
        m_dot = np.empty((2, 2))
        for j in range(2):
            dtau_dq, _, _ = pin.computeRNEADerivatives(model0, data0, q, zeros, eye[j])
            m_dot[:, j] = np.asarray(dtau_dq) @ v

        c_printed = cf.coriolis_matrix_printed(p, q, v)
        g_printed = cf.gravity_printed(p, q)

        upd("mass_matrix", cf.mass_matrix(p, q) - m_pin)
        upd("mass_matrix_dot", cf.mass_matrix_dot(p, q, v) - m_dot)
        upd("coriolis_vector", c_printed @ v - cv_pin)
        upd("coriolis_matrix", c_printed - c_pin)
        upd("gravity_printed", g_printed - g_pin)
        upd("gravity_corrected", cf.gravity_corrected(p, q) - g_pin)
        predicted = np.array([-amp * math.cos(q[0]), 0.0])
        upd("gravity_error_model", g_printed - g_pin - predicted)
        g_err_1[k] = g_printed[0] - g_pin[0]
        n_printed = m_dot - 2.0 * c_printed
        n_pin = m_dot - 2.0 * c_pin
        upd("skew_printed", n_printed + n_printed.T)
        upd("skew_pinocchio", n_pin + n_pin.T)
        upd("energy_printed", v @ n_printed @ v)
        upd("energy_pinocchio", v @ n_pin @ v)

    cos1 = np.cos(thetas[:, 0])
    coefficient = float(np.dot(g_err_1, cos1) / np.dot(cos1, cos1))
    return ModelCheckReport(
        params=p,
        n_states=n,
        seed=seed,
        tol=float(tol),
        gravity_error_amplitude=float(amp),
        gravity_error_coefficient=coefficient,
        **err,
    )
