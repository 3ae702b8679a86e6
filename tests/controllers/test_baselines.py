"""Defining properties of the baseline controllers: ntsm, ivf, fls, ctc."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from fcc_pin.config import load_config
from fcc_pin.controllers import CONTROLLERS, OBS_ROWS, make_controller
from fcc_pin.controllers.base import DDQ, DDQ_D, DQ, DQ_D, Q_D, Q, U
from fcc_pin.controllers.ctc import CTC, CTCConfig, perturbed_model
from fcc_pin.controllers.fcc import FCC, FCCConfig
from fcc_pin.controllers.fls import FLS, FLSConfig, rule_outputs
from fcc_pin.controllers.fuzzy import basis
from fcc_pin.controllers.ivf import IVFConfig
from fcc_pin.controllers.ntsm import NTSM, NTSMConfig
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.metrics import compute_metrics
from fcc_pin.loop.simulation import simulate

L = 1e-3


def run(
    robot,
    name: str,
    friction: float = 0.0,
    duration: float = 20.0,
    controller=None,
    extra: tuple[str, ...] = (),
):  # noqa: ANN001, ANN201
    cfg = load_config(None, [
        f"controller.name={name}", f"plant.friction.fv={friction}",
        f"plant.friction.fc={friction}", f"sim.duration={duration}",
        "plant.integrator=semi-implicit-euler", "sim.substeps=10", f"sim.period={L}", *extra,
    ])  # fmt: skip
    return simulate(cfg, robot=robot, controller=controller)  # None: simulate builds it


def crafted_obs(rng: np.random.Generator, e: np.ndarray, de: np.ndarray) -> np.ndarray:
    """A random observation with prescribed e = q_d − q and ė = q̇_d − q̇."""
    n = e.shape[0]
    obs = np.zeros((OBS_ROWS, n))
    obs[Q], obs[DQ] = rng.normal(size=n), rng.normal(size=n)
    obs[Q_D], obs[DQ_D] = obs[Q] + e, obs[DQ] + de
    obs[DDQ], obs[U], obs[DDQ_D] = rng.normal(size=n), 10 * rng.normal(size=n), rng.normal(size=n)
    return obs


def sig(x: np.ndarray, p: float) -> np.ndarray:
    return np.sign(x) * np.abs(x) ** p


# ------------------------------------------------------------------------------- NTSM

NTSM_CFG = NTSMConfig(mbar=0.15, alpha=0.05, gamma=1.4, K1=800.0, K2=60.0, rho=0.6)


def ntsm_u(obs: np.ndarray, cfg: NTSMConfig = NTSM_CFG) -> tuple[np.ndarray, np.ndarray]:
    ctrl = NTSM(cfg, obs.shape[1], L)
    out = np.empty(obs.shape[1])
    ctrl.compute(0, obs, out)
    return out, ctrl.traces()["s"][0]


def test_ntsm_on_sliding_surface_is_tde_plus_equivalent_control() -> None:
    rng = np.random.default_rng(1)
    c = NTSM_CFG
    de = np.array([-0.25, 1e-6, 3.0, -4e-3, 0.7])
    e = -c.alpha * sig(de, c.gamma)  # s = 0
    obs = crafted_obs(rng, e, de)
    obs[Q_D], obs[DQ_D], obs[Q], obs[DQ] = e, de, 0.0, 0.0  # e, ė exact in the kernel
    u, s = ntsm_u(obs)
    np.testing.assert_array_equal(s, 0.0)  # exactly on the surface
    h_hat = obs[U] - c.mbar * obs[DDQ]
    u_eq = h_hat + c.mbar * (obs[DDQ_D] + sig(de, 2 - c.gamma) / (c.alpha * c.gamma))
    # K1·s + K2·sig(s)^ρ vanish: u is TDE + M̄(q̈_d + equivalent term) to rounding.
    np.testing.assert_allclose(u, u_eq, rtol=1e-13, atol=1e-13)
    # ... and they matter off the surface: shift e by 1e-3 rad.
    obs[Q_D] += 1e-3
    u_off, s_off = ntsm_u(obs)
    reach = c.K1 * s_off + c.K2 * sig(s_off, c.rho)
    np.testing.assert_allclose(u_off - u_eq, c.mbar * reach, rtol=1e-9)


def test_ntsm_zero_velocity_error_is_finite_and_exact() -> None:
    c = NTSM_CFG
    e = np.array([0.0, 2e-3, -5e-2, 0.0])
    de = np.zeros(4)
    obs = crafted_obs(np.random.default_rng(2), e, de)
    obs[Q_D], obs[DQ_D], obs[Q], obs[DQ] = e, de, 0.0, 0.0
    u, s = ntsm_u(obs)
    assert np.all(np.isfinite(u))
    np.testing.assert_array_equal(s, e)
    expected = obs[U] - c.mbar * obs[DDQ] + c.mbar * (obs[DDQ_D] + c.K1 * e + c.K2 * sig(e, c.rho))
    np.testing.assert_allclose(u, expected, rtol=1e-14, atol=1e-12)
    # e = ė = 0 exactly: only TDE + feedforward remain.
    assert u[0] == obs[U, 0] - c.mbar * obs[DDQ, 0] + c.mbar * obs[DDQ_D, 0]


def test_ntsm_sign_convention_makes_s_decrease() -> None:
    # Perfect TDE (δ = 0): q̈ = w, so ë = q̈_d − w = −v with v = w − q̈_d recovered from u.
    # The derivation says ṡ = ė + αγ|ė|^(γ−1)ë = −αγ|ė|^(γ−1)(K1 s + K2 sig(s)^ρ).
    c = NTSM_CFG
    rng = np.random.default_rng(3)
    e = rng.normal(scale=1e-2, size=200)
    de = rng.normal(scale=1e-1, size=200)
    obs = crafted_obs(rng, e, de)
    u, s = ntsm_u(obs)
    v = (u - (obs[U] - c.mbar * obs[DDQ])) / c.mbar - obs[DDQ_D]
    weight = c.alpha * c.gamma * np.abs(de) ** (c.gamma - 1)
    s_dot = de + weight * (-v)
    np.testing.assert_allclose(s_dot, -weight * (c.K1 * s + c.K2 * sig(s, c.rho)),
                               rtol=1e-6, atol=1e-12)  # fmt: skip
    assert np.all(s * s_dot <= 0.0)


@pytest.mark.parametrize("key", ["controller.gamma=2.0", "controller.rho=1.0"])
def test_ntsm_rejects_exponents_outside_open_interval(key: str) -> None:
    cfg = load_config(None, ["controller.name=ntsm", "controller.mbar=0.15", key])
    with pytest.raises(ConfigError, match="expected"):
        make_controller(cfg.controller, 2, L)
    with pytest.raises(ConfigError, match="expected a value > 1"):
        load_config(None, ["controller.name=ntsm", "controller.gamma=1.0"])


# -------------------------------------------------------------------------------- IVF


def test_ivf_with_zero_gain_is_tdc_bit_for_bit(robot) -> None:  # noqa: ANN001
    tdc = run(robot, "tdc", friction=50.0, duration=2.0)
    ivf = run(robot, "ivf", friction=50.0, duration=2.0, extra=("controller.Gamma=0.0",))
    np.testing.assert_array_equal(ivf.u, tdc.u)
    np.testing.assert_array_equal(ivf.q, tdc.q)


def test_ivf_sigma_is_the_ideal_velocity_error(robot) -> None:  # noqa: ANN001
    res = run(robot, "ivf", friction=50.0, duration=2.0, extra=("controller.Gamma=5.0",))
    e, de = res.error, res.dq_des - res.dq
    kd, kp = 80.0, 700.0
    sigma = de + kd * e + kp * np.cumsum(L * e, axis=0)
    np.testing.assert_allclose(res.traces["sigma"], sigma, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.controller_state["integral"], L * e.sum(axis=0), rtol=1e-9)
    # Γσ feedback: with Γ > 0 the ideal-velocity error is smaller than TDC's.
    tdc = run(robot, "tdc", friction=50.0, duration=2.0)
    sigma_tdc = (tdc.dq_des - tdc.dq) + kd * tdc.error + kp * np.cumsum(L * tdc.error, axis=0)
    assert np.all(np.abs(res.traces["sigma"]).max(0) < np.abs(sigma_tdc).max(0))


# -------------------------------------------------------------------------------- FLS


def test_fls_is_fcc_without_adaptation_bit_for_bit(robot) -> None:  # noqa: ANN001
    fls_cfg = FLSConfig(mbar=0.15, kappa=400.0, s_max=0.05)
    rules = rule_outputs(fls_cfg, 2)
    assert np.all(rules[0] == rules[1])
    fcc_cfg = FCCConfig(mbar=0.15, eta=0.0, s_max=0.05, theta0=tuple(rules[0]))
    fls = run(robot, "fls", 50.0, 2.0, controller=FLS(fls_cfg, 2, L))
    fcc = run(robot, "fcc", 50.0, 2.0, controller=FCC(fcc_cfg, 2, L))
    np.testing.assert_array_equal(fls.u, fcc.u)
    np.testing.assert_array_equal(fls.traces["f"], fcc.traces["f"])
    np.testing.assert_array_equal(fls.controller_state["theta"], rules)  # never adapted
    assert np.abs(fls.traces["f"]).max() > 1.0  # the fuzzy term did act


def test_fls_rule_map_is_an_odd_saturating_gain() -> None:
    cfg = FLSConfig(mbar=0.15, kappa=300.0, s_max=0.2)
    from fcc_pin.controllers.fuzzy import uniform_partition

    p = uniform_partition(1, cfg.n_sets, 0.2, cfg.width)
    theta = rule_outputs(cfg, 1)[0]
    np.testing.assert_allclose(theta, cfg.kappa * p.centres[0], rtol=0)
    s = np.linspace(-3.0, 3.0, 6001)
    f = basis(s, p.centres[0], p.widths[0]) @ theta
    assert abs(basis(0.0, p.centres[0], p.widths[0]) @ theta) < 1e-12
    np.testing.assert_allclose(f, -f[::-1], atol=1e-12)  # odd
    assert np.all(np.diff(f) >= -1e-12)  # monotonic (to rounding), the sign of s ...
    assert np.all(np.diff(f[np.abs(s) < 0.4]) > 0)  # ... strictly inside 2·s_max
    assert abs(f[-1] - cfg.kappa * 0.2) < 1e-6 * cfg.kappa * 0.2  # saturates at κ·s_max
    small = np.abs(s) <= 0.02
    slope = f[small] / np.where(s[small] == 0, 1, s[small])
    assert np.all((slope[s[small] != 0] > 0.5 * cfg.kappa) & (slope[s[small] != 0] < cfg.kappa))


# -------------------------------------------------------------------------------- CTC


def test_ctc_needs_a_model_and_never_touches_it(robot) -> None:  # noqa: ANN001
    cfg = CTCConfig(model_error=0.3)
    assert CONTROLLERS["ctc"].model_based and not CONTROLLERS["ivf"].model_based
    with pytest.raises(ConfigError, match="model"):
        make_controller(cfg, 2, L)
    masses = [robot.model.inertias[j].mass for j in range(robot.model.njoints)]
    ctrl = make_controller(cfg, 2, L, model=robot.model)
    assert isinstance(ctrl, CTC)
    assert [robot.model.inertias[j].mass for j in range(robot.model.njoints)] == masses


def test_ctc_model_error_scales_rnea_exactly(robot) -> None:  # noqa: ANN001
    model, eps = robot.model, 0.25
    pert = perturbed_model(model, eps)
    rng = np.random.default_rng(4)
    d1, d2 = model.createData(), pert.createData()
    for _ in range(5):
        q, v, a = rng.normal(size=(3, 2))
        tau = pin.rnea(model, d1, q, v, a).copy()
        np.testing.assert_allclose(pin.rnea(pert, d2, q, v, a), (1 + eps) * tau, rtol=1e-12)


def _minv_udot(robot, res) -> np.ndarray:  # noqa: ANN001
    udot = np.diff(res.u, axis=0) / res.config.sim.period
    pairs = zip(res.q[:-1], udot, strict=True)
    return np.array([np.linalg.solve(robot.mass_matrix(q), ud) for q, ud in pairs])


def test_ctc_exact_model_error_is_the_zoh_floor(robot) -> None:  # noqa: ANN001
    # Exact model, no friction: the only mismatch is the zero-order hold. Within a period
    # the plant's acceleration drifts from the commanded one by M⁻¹u̇·(t − t_k), a mean
    # forcing (L/2)·M⁻¹u̇ of ë + K_D ė + K_P e; the error filter is overdamped (poles −10,
    # −70), so its peak gain is its DC gain 1/K_P: |e| ≲ (L/2)·max|M⁻¹u̇|/K_P = O(L).
    res = run(robot, "ctc", 0.0, 2.0)
    err = np.abs(res.error).max(axis=0)
    bound = 0.5 * L * np.abs(_minv_udot(robot, res)).max(axis=0) / 700.0
    assert np.all(err < bound) and np.all(err > 0.2 * bound), (err, bound)
    # First order in L: halving the period halves the error.
    half = run(robot, "ctc", 0.0, 2.0, extra=(f"sim.period={L / 2}",))
    ratio = np.abs(half.error).max(axis=0) / err
    np.testing.assert_allclose(ratio, 0.5, atol=0.03)
    # Far below TDC, whose error is the TDE error δ, not the hold.
    tdc = run(robot, "tdc", 0.0, 2.0)
    assert np.all(err < 0.5 * np.abs(tdc.error).max(axis=0))
    assert np.abs(res.error).max() < 1e-3


def test_ctc_model_error_makes_tracking_worse(robot) -> None:  # noqa: ANN001
    exact = np.abs(run(robot, "ctc", 0.0, 2.0).error).max(axis=0)
    for eps in (0.1, -0.1):
        res = run(robot, "ctc", 0.0, 2.0, extra=(f"controller.model_error={eps}",))
        assert np.all(np.abs(res.error).max(axis=0) > 3 * exact)


# ------------------------------------------------------------------- versus TDC (tuned)


@pytest.fixture(scope="module")
def scenario_metrics(robot):  # noqa: ANN001, ANN201
    table = {}
    for name in ("tdc", "ntsm", "ivf", "fls", "ctc"):
        for f in (0.0, 50.0, 100.0):
            table[name, f] = compute_metrics(run(robot, name, f))
    return table


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ntsm", "ivf", "fls"])
@pytest.mark.parametrize("friction", [0.0, 50.0, 100.0])
def test_tuned_tde_baselines_beat_tdc_without_extra_chattering(
    scenario_metrics, name: str, friction: float
) -> None:  # noqa: ANN001
    # A third element that feeds back the (filtered) TDE error can only shrink eq. 15's
    # forced response; the tuning constraint bounds the chattering at 2× TDC's.
    tdc, m = scenario_metrics["tdc", friction], scenario_metrics[name, friction]
    assert np.all(np.array(m.RMS) < 0.9 * np.array(tdc.RMS)), (m.RMS, tdc.RMS)
    assert np.all(np.array(m.mean_du) <= 2.0 * np.array(tdc.mean_du))


@pytest.mark.slow
def test_ctc_beats_tdc_only_without_friction(scenario_metrics) -> None:  # noqa: ANN001
    # Exact rigid-body model: ZOH floor ≪ TDE error. With friction it has no estimate of F,
    # so ë + K_D ė + K_P e = M⁻¹F: errors of order M⁻¹F/K_P, far above TDC's (TDE sees F).
    assert np.all(np.array(scenario_metrics["ctc", 0.0].RMS) < 0.3 * np.array(
        scenario_metrics["tdc", 0.0].RMS))  # fmt: skip
    for f in (50.0, 100.0):
        ctc, tdc = scenario_metrics["ctc", f], scenario_metrics["tdc", f]
        assert np.all(np.array(ctc.RMS) > 10 * np.array(tdc.RMS))


def test_registry_and_config_keys() -> None:
    for name in ("ntsm", "ivf", "fls", "ctc"):
        assert CONTROLLERS[name].config().name == name
        assert CONTROLLERS[name].summary
    cfg = load_config(None, ["controller.name=ntsm", "controller.alpha=0.1"])
    assert isinstance(cfg.controller, NTSMConfig) and cfg.controller.alpha == 0.1
    cfg = load_config(None, ["controller.name=ivf", "controller.Gamma=3"])
    assert isinstance(cfg.controller, IVFConfig) and cfg.controller.Gamma == 3.0
    cfg = load_config(None, ["controller.name=ctc", "controller.model_error=0.2"])
    assert cfg.controller.model_error == 0.2
    with pytest.raises(ConfigError, match="model_error"):
        load_config(None, ["controller.name=ctc", "controller.model_error=-1.0"])
