"""fcc-pin stability: the linear sampled-data TDE model, the K-section search, the CLI."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcc_pin import load_config
from fcc_pin.cli import main
from fcc_pin.controllers import make_controller
from fcc_pin.controllers.base import DDQ, U
from fcc_pin.experiments.stability import (
    Boundary,
    LoopModel,
    Search,
    StabilityReport,
    run_searches,
    spectral_radius,
)
from fcc_pin.experiments.stability.boundaries import StabilitySettings, prepare
from fcc_pin.experiments.stability.linear import closed_loop_matrices, loop_model
from fcc_pin.experiments.stability.predict import Predictor
from fcc_pin.experiments.stability.region import Region
from fcc_pin.experiments.stability.simulated import Evaluator, Point
from fcc_pin.loop.sensing import Sensor
from fcc_pin.loop.simulation import resolve
from fcc_pin.model.mbar import eq12_eigenvalues, mbar_bounds
from fcc_pin.pipeline import write_stability_output

KD, KP = 80.0, 700.0  # the paper's k1 = 10, k2 = 70


def model(n, L, mbar, **kw):
    return LoopModel(np.full(n, mbar) if np.isscalar(mbar) else np.asarray(mbar, float),
                     np.full(n, KD), np.full(n, KP), L, **kw)  # fmt: skip


def largest_stable_scale(mass, m, start=1.0):
    """c_max of the frozen test by bisection on ρ (tolerance 1e-4)."""
    search = Search("c", start, True, 1e-4, 1e3, 1.25, 1e-4)
    run_searches(
        [search],
        lambda pts: [spectral_radius(mass, m.with_(mbar=x * m.mbar)).max() < 1 for _, x in pts],
        k=1,
        max_rounds=300,
    )
    return search.stable


def random_mass(rng, count, n):
    a = rng.normal(size=(count, n, n))
    return a @ np.swapaxes(a, 1, 2) + 0.3 * np.eye(n)


# ----------------------------------------------------------------------- known limits


def test_mbar_equal_to_m_gives_the_zoh_images_of_the_error_dynamics():
    L = 1e-4
    M = np.diag([0.7, 2.0])
    eig = np.linalg.eigvals(closed_loop_matrices(M, model(2, L, [0.7, 2.0]))[0])
    nonzero = np.sort_complex(eig[np.abs(eig) > 1e-6])  # the rest: nilpotent shifts
    # exact: the double integrator under ZOH with the PD law, once per joint
    phi = np.array([[1 - L**2 * KP / 2, L - L**2 * KD / 2], [-L * KP, 1 - L * KD]])
    expected = np.sort_complex(np.tile(np.linalg.eigvals(phi), 2))
    np.testing.assert_allclose(nonzero, expected, atol=1e-12)
    # and, to O(L²), the images e^{-k1 L}, e^{-k2 L} of (s + k1)(s + k2)
    images = np.sort(np.tile(np.exp(-np.array([10.0, 70.0]) * L), 2))
    np.testing.assert_allclose(np.sort(nonzero.real), images, atol=(70 * L) ** 2)
    assert np.all(np.abs(nonzero.imag) < 1e-12)


def test_small_period_mbar_bound_is_the_generalised_eigenvalue_form_of_eq12():
    rng = np.random.default_rng(3)
    mass = random_mass(rng, 40, 3)
    mbar0 = np.array([0.1, 1.0, 0.3])  # a non-scalar diagonal M̄ on full M
    c = largest_stable_scale(mass, model(3, 1e-6, mbar0))
    generalised = 2.0 / eq12_eigenvalues(mass, mbar0).max()  # λ(M⁻¹M̄) < 2
    scalar_form = 2.0 * np.linalg.eigvalsh(mass)[:, 0].min() / mbar0.max()
    assert c == pytest.approx(generalised, rel=1e-3)
    assert abs(scalar_form / generalised - 1.0) > 0.1  # the scalar form is another number


def test_small_period_bound_on_the_paper_arm_matches_mbar_py(paper_robot):
    config, trajectory = resolve(load_config(None, ["controller.name=tdc"]), paper_robot)
    m = loop_model(config, 2).with_(period=1e-5)
    predictor = Predictor(paper_robot, trajectory, m)
    c = largest_stable_scale(predictor.mass, m)
    bounds = mbar_bounds(paper_robot, trajectory, shape=m.mbar, n_random=0)
    assert c == pytest.approx(bounds.reference_diagonal_bound, rel=2e-3)  # ≈ 0.2918 / 0.15


@pytest.mark.parametrize("delay", [1, 2, 3])
def test_delay_bound_tends_to_the_fast_mode_root_condition(delay):
    # u_k = u_{k-1} − λ·u_{k-1-d}: |roots of z^{d+1} − z^d + λ| < 1 iff λ < 2 sin(π/(4d+2))
    mass = np.array([[2.0]])
    c = largest_stable_scale(mass, model(1, 1e-6, 1.0, delay=delay))
    assert c == pytest.approx(2.0 * 2.0 * math.sin(math.pi / (4 * delay + 2)), rel=2e-3)


# ------------------------------------------------- the model against the implementation

CASES = [
    {},
    {"sensing.acceleration": "finite-difference"},
    {"sensing.delay": 2},
    {"sensing.delay": 1, "sensing.acceleration": "finite-difference"},
    {"sensing.velocity": "backward-difference", "sensing.acceleration_filter": 40.0},
]


def brute_force(config, mass, steps, seed=0):
    """The real TDC and Sensor against an exact ZOH double integrator M q̈ = u."""
    n, L = mass.shape[0], config.sim.period
    ctrl = make_controller(config.controller, n, L)
    ctrl.reset()
    sensor = Sensor(config.sensing, n, L, steps, 0)
    rng = np.random.default_rng(seed)
    q, dq = 1e-3 * rng.normal(size=n), 1e-3 * rng.normal(size=n)
    sensor.start(q, dq)
    inv, acc, ref = np.linalg.inv(mass), np.zeros(n), np.zeros((steps, 3, n))
    logs = np.zeros((steps, n)), np.zeros((steps, n))
    out = np.zeros(n)
    rec = {"q": [], "dq": [], "u": [], "a": []}
    for k in range(steps):
        rec["q"].append(q.copy())
        rec["dq"].append(dq.copy())
        sensor.sample(k, q, dq, acc, ref, ctrl.obs, *logs)
        rec["a"].append(ctrl.obs[DDQ].copy())
        ctrl.compute(0, ctrl.obs, out)
        ctrl.obs[U] = out
        rec["u"].append(out.copy())
        acc = inv @ out
        q, dq = q + L * dq + 0.5 * L * L * acc, dq + L * acc
    return {k: np.array(v) for k, v in rec.items()}


def state_at(rec, k, d):
    """z_k of :mod:`linear` from a recorded run."""
    parts = [rec["q"][k - j] for j in range(d + 3)] + [rec["dq"][k - j] for j in range(d + 2)]
    return np.concatenate([*parts, rec["u"][k - 1], rec["a"][k - 1]])


@pytest.mark.parametrize("case", CASES, ids=lambda c: ",".join(f"{k}={v}" for k, v in c.items()))
def test_linear_recursion_reproduces_the_controller_and_sensor(case):
    M = np.array([[3.0, 0.8], [0.8, 0.6]])
    sets = ["controller.name=tdc", "sim.period=0.002", "controller.mbar=[0.5, 0.2]"]
    config = load_config(None, sets + [f"{k}={v}" for k, v in case.items()])
    rec = brute_force(config, M, 400)
    d = config.sensing.delay
    A = closed_loop_matrices(M, loop_model(config, 2))[0]
    k0 = d + 5
    z = state_at(rec, k0, d)
    for k in range(k0 + 1, 400):
        z = A @ z
        np.testing.assert_allclose(z, state_at(rec, k, d), rtol=1e-7, atol=1e-12)


def test_spectral_radius_is_the_growth_rate_of_the_recursion():
    M = np.array([[16.0, 6.0], [6.0, 3.4]])
    config = load_config(None, ["controller.name=tdc", "sim.period=0.005", "controller.mbar=0.15"])
    rho = spectral_radius(M, loop_model(config, 2))[0]
    assert rho > 1.005  # an unstable case: the growth dominates the transient
    rec = brute_force(config, M, 4000)
    size = np.abs(rec["u"]).max(axis=1)
    late, early = size[3800:].max(), size[2800:3000].max()
    assert (late / early) ** (1.0 / 1000.0) == pytest.approx(rho, abs=1e-3)


# ------------------------------------------------------------------------- the search


@settings(max_examples=60, deadline=None)
@given(
    log_threshold=st.floats(-3.0, 3.0),
    stable_below=st.booleans(),
    k=st.integers(1, 4),
    rtol=st.floats(0.005, 0.3),
)
def test_k_section_brackets_a_monotone_threshold_to_its_tolerance(log_threshold, stable_below,
                                                                   k, rtol):  # fmt: skip
    t = 10.0**log_threshold
    search = Search("x", 1.0, stable_below, 1e-5, 1e5, 2.0, rtol)

    def predicate(points):
        return [(x < t) if stable_below else (x > t) for _, x in points]

    found = run_searches([search], predicate, k=k, max_rounds=100)["x"]
    lo, hi = sorted([found.stable, found.unstable])
    assert lo <= t <= hi
    assert hi / lo <= 1.0 + rtol + 1e-12
    assert found.monotone and not found.limited


@settings(max_examples=40, deadline=None)
@given(threshold=st.integers(0, 60), start=st.integers(0, 60), k=st.integers(1, 4))
def test_integer_search_finds_the_exact_threshold(threshold, start, k):
    search = Search("d", start, True, 0, 64, integer=True)
    found = run_searches([search], lambda pts: [x <= threshold for _, x in pts], k=k)["d"]
    assert (found.stable, found.unstable) == (threshold, threshold + 1)


def test_search_reports_a_missing_boundary_and_a_non_monotone_predicate():
    flat = Search("flat", 1.0, False, 1e-3, 10.0, 2.0, 0.05)
    run_searches([flat], lambda pts: [True] * len(pts), k=3)
    assert flat.boundary().limited == "lower" and flat.boundary().stable == 1e-3
    bumpy = Search("bumpy", 1.0, True, 1e-3, 100.0, 2.0, 0.05)
    run_searches([bumpy], lambda pts: [x < 3.0 or x > 6.0 for _, x in pts], k=4)
    found = bumpy.boundary()
    assert found.stable < 3.0 < found.unstable and not found.monotone


# ------------------------------------------------------------ simulated vs predicted


@pytest.mark.slow
def test_simulated_tdc_period_boundary_is_near_the_periodic_prediction():
    settings_ = StabilitySettings(duration=4.0, rtol=0.1, workers=1)
    setup = prepare(load_config(None, []), settings_)
    evaluator = Evaluator(setup.bases, workers=1)
    search = Search("L", 1e-3, True, 1e-4, 0.02, 2.0, 0.1, payload=lambda x: Point("tdc", period=x))
    simulated = run_searches([search], evaluator, k=3)["L"].stable
    m = loop_model(load_config(None, ["controller.name=tdc", "controller.mbar=0.15"]), 2)
    predicted = Predictor(setup.robot, setup.trajectory, m).boundaries("periodic")["L_max"].stable
    frozen = Predictor(setup.robot, setup.trajectory, m).boundaries("frozen")["L_max"].stable
    # paper arm: frozen 1.08 ms (conservative), periodic 1.88 ms, simulated 1.9-2.0 ms
    assert 0.8 < simulated / predicted < 1.25
    assert simulated > frozen


# ----------------------------------------------------------------------------- CLI


@pytest.mark.slow
def test_cli_json_has_the_documented_keys_and_numbers(capsys):
    args = ["stability", "--json", "--duration", "2", "--s-max", "0.2", "--rtol", "0.3",
            "--workers", "1"]  # fmt: skip
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    tdc, fcc = data["tdc"], data["fcc"]
    for entry in (tdc["L_max"], tdc["delay_max"]):
        assert {"simulated", "predicted", "predicted_periodic"} <= set(entry)
    assert isinstance(tdc["L_max"]["simulated"], float) and tdc["L_max"]["predicted"] > 0
    assert all(isinstance(tdc["delay_max"][k], int) for k in ("simulated", "predicted"))
    for key in ("simulated", "predicted", "predicted_periodic"):
        lo, hi = tdc["mbar_scale"][key]
        assert 0 < lo < 1 < hi
    assert fcc["eta_max"]["0.2"] > 0 and fcc["L_max"]["simulated"] > 0
    assert len(fcc["mbar_scale"]["simulated"]) == 2 and "delay_max" in fcc
    s = data["settings"]
    assert s["duration"] == 2 and s["rtol"] == 0.3 and "diverged" in s["criterion"]


@pytest.mark.parametrize(
    "args",
    [["--s-max", "0"], ["--duration", "-1"], ["--workers", "0"], ["--set", "controller.name=ntsm"]],
)
def test_cli_bad_input_is_one_line_and_exit_2(args, capsys):
    assert main(["stability", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("fcc-pin: error:") and "\n" not in err


def test_output_is_written_atomically_and_an_existing_directory_is_refused(tmp_path):
    b = Boundary(0.002, 0.0021, 5, 2, True)
    region = Region(0.2, [1e-3, 2e-3], [1e3, 1e4], [[True, True], [True, False]],
                    [["stable", "stable"], ["stable", "chatters"]], [2e4, 5e3], ["", ""],
                    (2e3, 1e-3), 1.9e-3, 1.4e-3)  # fmt: skip
    report = StabilityReport(
        nominal={
            "robot": "paper-2dof",
            "period": 1e-3,
            "step": 1e-4,
            "mbar": [0.15, 0.15],
            "k1": 10,
            "k2": 70,
            "eta": 2000,
            "s_max": 0.2,
        },  # fmt: skip
        simulated={"tdc/L_max": b, "fcc/eta_max/0.2": Boundary(1e4, 1.1e4, 9, 3, True)},
        settings={"duration": 4, "rtol": 0.05, "runs": 3, "criterion": "x", "substeps": "h kept"},
        region=region,
    )
    out = tmp_path / "stab"
    paths = write_stability_output(report, out)
    assert sorted(p.name for p in paths) == ["stability.json", "stability_eta_L.png", "table.txt"]
    assert (out / "stability_eta_L.png").read_bytes()[:4] == b"\x89PNG"
    assert json.loads((out / "stability.json").read_text())["fcc"]["eta_max"]["0.2"] == 1e4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stab"]  # no staging left
    assert main(["stability", "--out", str(out)]) == 2  # refused before any run
    assert (out / "table.txt").exists()
