"""Controllers: FCC ≡ TDC at η = 0, adaptation, TDE error bound (the fuzzy basis: test_fuzzy)."""

import numpy as np
import pytest

from fcc_pin import load_config, simulate
from fcc_pin.controllers import FCC, TDC, FCCConfig, TDCConfig
from fcc_pin.controllers.base import DDQ, DDQ_D, DQ, DQ_D, OBS_ROWS, Q_D, Q, U
from fcc_pin.controllers.fuzzy import basis


def _paper_run(name, extra=(), friction=50.0, duration=2.0):
    overrides = [
        f"controller.name={name}",
        f"plant.friction.fv={friction}",
        f"plant.friction.fc={friction}",
        f"sim.duration={duration}",
        *extra,
    ]
    return simulate(load_config(None, overrides))


def test_fcc_with_zero_adaptation_is_tdc_to_the_last_bit(paper_robot):
    tdc = _paper_run("tdc")
    fcc = _paper_run("fcc", ["controller.eta=0"])
    np.testing.assert_array_equal(fcc.u, tdc.u)
    np.testing.assert_array_equal(fcc.q, tdc.q)
    assert np.all(fcc.traces["f"] == 0.0)


def test_tdc_law_is_eq_11_on_a_crafted_observation():
    obs = np.array([[0.1, -0.2], [0.3, 0.4], [1.5, -2.0], [7.0, 3.0],
                    [0.12, -0.25], [0.5, 0.1], [-0.7, 0.9]])  # fmt: skip
    assert obs.shape == (OBS_ROWS, 2)
    tdc = TDC(TDCConfig(mbar=(0.15, 0.2), k1=10.0, k2=70.0), 2, 1e-3)
    out = np.empty(2)
    tdc.compute(0, obs, out)
    mbar, kd, kp = np.array([0.15, 0.2]), 80.0, 700.0
    e, de = obs[Q_D] - obs[Q], obs[DQ_D] - obs[DQ]
    expected = obs[U] - mbar * obs[DDQ] + mbar * (obs[DDQ_D] + kd * de + kp * e)
    np.testing.assert_allclose(out, expected, rtol=1e-15)


def test_fcc_adaptation_drives_s_down_on_a_scalar_plant_with_constant_disturbance():
    # m·ẍ = u − d with unknown m = 2 kg·m², d = 5 N·m; M̄ = 0.5 (|m⁻¹M̄ − 1| = 0.75 < 1).
    # TDE leaves a lag error when tracking a sinusoid; the AFLS must remove most of it.
    period, n_steps, m, d = 1e-3, 8000, 2.0, 5.0

    def run(eta):
        fcc = FCC(FCCConfig(mbar=0.5, k1=10.0, k2=70.0, eta=eta, s_max=0.2), 1, period)
        fcc.start(n_steps)
        x, v, a, u = 0.0, 0.0, 0.0, np.zeros(1)
        obs = np.zeros((OBS_ROWS, 1))
        for k in range(n_steps):
            t = k * period
            obs[:, 0] = [x, v, a, u[0], np.sin(2 * t), 2 * np.cos(2 * t), -4 * np.sin(2 * t)]
            fcc.compute(k, obs, u)
            a = (u[0] - d) / m  # exact over the hold: constant acceleration
            x, v = x + v * period + 0.5 * a * period**2, v + a * period
        return np.abs(fcc.traces()["s"][:, 0]), fcc

    s_tdc, _ = run(0.0)
    s_fcc, fcc = run(2000.0)
    late = slice(n_steps // 2, None)
    assert s_fcc[late].max() < 0.2 * s_tdc[late].max()
    assert s_fcc[late].mean() < 0.2 * s_tdc[late].mean()
    assert np.all(np.isfinite(fcc.theta))


def test_tdc_error_is_bounded_by_the_tde_error_through_eq_15(paper_robot):
    # Eq. 15: ë + K_D ė + K_P e = δ. With poles −k1, −k2 (real), the impulse response
    # of 1/((s+k1)(s+k2)) is positive with L1 norm 1/(k1·k2), so after the transient
    # |e|∞ ≤ |δ|∞/(k1·k2). δ = γ − q̈ is measured from the run itself.
    result = _paper_run("tdc", friction=0.0, duration=8.0)
    L, k1, k2 = 1e-3, 10.0, 70.0
    e, de = result.error, result.dq_des - result.dq
    ddq = np.gradient(result.dq, L, axis=0)  # plant acceleration at the samples
    gamma = result.ddq_des + (k1 + k2) * de + k1 * k2 * e
    delta = gamma - ddq
    window = slice(2000, -2)  # after the initial transient (time constant 1/k1 = 0.1 s)
    bound = np.abs(delta[window]).max(axis=0) / (k1 * k2)
    peak = np.abs(e[window]).max(axis=0)
    assert np.all(peak <= 1.05 * bound)  # 5 %: the sampled δ vs the continuous one
    assert np.all(peak >= 0.05 * bound)  # and the bound is informative, not vacuous


BOUNDED = ("controller.leakage=20", "controller.theta_max=3")


@pytest.fixture(scope="module", params=[(), BOUNDED], ids=["eq26", "leakage-and-projection"])
def fcc_run(request, paper_robot):
    config = load_config(None, ["sim.duration=0.5", "plant.friction.fv=50",
                                "plant.friction.fc=50", *request.param])  # fmt: skip
    return simulate(config, robot=paper_robot)


def test_fcc_run_follows_eqs_16_to_26_recomputed_from_the_logs(fcc_run):
    # s = ė + k1·e, ψ(s) of five Gaussian sets at s_max·{−1, −½, 0, ½, 1} with widths
    # s_max/2, f = θᵀψ(s), θ_{k+1} = θ_k + L·η·s_k·ψ(s_k) from θ(0) = 0 (with leakage σ:
    # (1 − L·σ)·θ_k + …, then clipped to ±theta_max), and
    # u_k = u_{k−1} − M̄·(q̇_k − q̇_{k−1})/L + M̄·(q̈_d + K_D·ė + K_P·e + f), recomputed
    # with numpy from the logged states. Round-off: the θ recursion sums ≤ 500 terms of
    # size L·η·|s| ≤ 2·|s|; a few ulps of each, relative 1e-12 is ample.
    r = fcc_run
    c = r.config.controller
    L, mbar, k1, kd, kp = r.config.sim.period, 0.15, 10.0, 80.0, 700.0
    e, de = r.q_des - r.q, r.dq_des - r.dq
    s = de + k1 * e
    np.testing.assert_allclose(r.traces["s"], s, rtol=1e-12, atol=1e-15)
    centres = c.s_max * np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
    widths = np.full(5, c.s_max / 2)
    bound = np.inf if c.theta_max is None else c.theta_max
    theta = np.zeros((2, 5))
    f = np.empty_like(s)
    clipped = 0
    for k in range(s.shape[0]):
        for i in range(2):
            psi = basis(s[k, i], centres, widths)
            f[k, i] = theta[i] @ psi
            theta[i] = (1.0 - L * c.leakage) * theta[i] + L * c.eta * s[k, i] * psi
            clipped += np.sum(np.abs(theta[i]) > bound)
            theta[i] = np.clip(theta[i], -bound, bound)
    np.testing.assert_allclose(r.traces["f"], f, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(r.controller_state["theta"], theta, rtol=1e-10, atol=1e-12)
    acc = np.vstack([np.zeros((1, 2)), np.diff(r.dq, axis=0) / L])
    u_prev = np.vstack([np.zeros((1, 2)), r.u[:-1]])
    expected = u_prev - mbar * acc + mbar * (r.ddq_des + kd * de + kp * e + f)
    np.testing.assert_allclose(r.u_cmd, expected, rtol=1e-9, atol=1e-9)
    assert np.abs(f).max() > 1.0  # the fuzzy term is really in play
    assert (clipped > 0) == (c.theta_max is not None)  # and so is the projection
