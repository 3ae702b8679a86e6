"""fcc-pin identify: the friction a simulated log was made with comes back."""

import json

import numpy as np
import pytest

import fcc_pin
from fcc_pin.cli import main
from fcc_pin.errors import ConfigError
from fcc_pin.identification.fit import fit_friction, identify, law_torque
from fcc_pin.identification.log import read_log
from fcc_pin.model.panda_gaz import GAZ2019_FRICTION

TRUE = {k: np.array(v) for k, v in GAZ2019_FRICTION.items()}


def z_scores(fit):
    return {k: (fit.values[k] - TRUE[k]) / fit.errors[k] for k in TRUE}


def test_a_noise_free_log_gives_its_own_sigmoid_back(twin_log):
    log = read_log(twin_log["paths"]["clean"], 7)
    fit, result, _ = identify(log, twin_log["robot"], "sigmoid", window=21)
    for key, z in z_scores(fit).items():
        # the residual is the filter's deterministic error, not noise: its "standard
        # errors" are the spread it causes; measured |z| ≤ 1.1
        assert np.all(np.abs(z) <= 2.0), (key, z)
        np.testing.assert_allclose(fit.values[key], TRUE[key], rtol=2e-3, atol=1e-5)
    assert np.all(result.ratio < 1e-3)


def test_with_noise_the_parameters_stay_within_three_standard_errors(twin_log):
    log = read_log(twin_log["paths"]["noisy"], 7)
    fit, _, _ = identify(log, twin_log["robot"], "sigmoid", window=21)
    for key, z in z_scores(fit).items():
        assert np.all(np.abs(z) <= 3.0), (key, z)
    assert np.all(fit.errors["phi1"] < 0.05 * TRUE["phi1"])  # and they are informative


@pytest.mark.parametrize("law", ["viscous-coulomb", "stribeck"])
def test_the_sign_based_laws_recover_synthetic_friction_within_three_errors(law):
    rng = np.random.default_rng(3)
    dq = np.concatenate([rng.uniform(-2, 2, (4000, 2)), np.zeros((300, 2))])
    truth = {"viscous-coulomb": np.array([0.8, 1.5, -0.3]),
             "stribeck": np.array([0.8, 1.5, 2.5, 0.15])}[law]  # fmt: skip
    tau = law_torque(law, truth, dq) + 0.05 * rng.standard_normal(dq.shape)
    tau[-300:] = rng.uniform(-2.5, 2.5, (300, 2))  # at rest: any torque up to static
    fit = fit_friction(law, dq, tau, min_speed=0.02)
    assert fit.samples.tolist() == [int(np.sum(np.abs(dq[:, j]) >= 0.02)) for j in range(2)]
    for k, name in enumerate(fit.values):
        z = (fit.values[name] - truth[k]) / fit.errors[name]
        assert np.all(np.abs(z) <= 3.0), (name, z)


def test_too_few_moving_samples_is_one_line():
    with pytest.raises(ConfigError, match=r"^--friction stribeck: joint 1 has 0 samples"):
        fit_friction("stribeck", np.zeros((50, 1)), np.zeros((50, 1)))


def test_cli_json_out_and_the_snippet_simulates(twin_log, tmp_path, capsys):
    path = str(twin_log["paths"]["noisy"])
    out = tmp_path / "id"
    assert main(["identify", "--log", path, "--set", "robot.name=panda-gaz", "--friction",
                 "sigmoid", "--json", "--out", str(out)]) == 0  # fmt: skip
    data = json.loads(capsys.readouterr().out)
    assert {"joints", "rms_measured", "rms_residual", "ratio", "parameters",
            "standard_errors", "friction"} <= set(data)  # fmt: skip
    assert set(data["parameters"]) == {"phi1", "phi2", "phi3"}
    assert (out / "identify.png").stat().st_size > 10_000
    config = fcc_pin.load_config(out / "friction.toml", ["sim.duration=0.05"])
    assert config.robot.name == "panda-gaz"
    assert list(config.plant.friction.phi1) == data["parameters"]["phi1"]
    result = fcc_pin.simulate(config)
    assert np.all(np.isfinite(result.q))
