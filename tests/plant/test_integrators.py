"""One physical answer: TDC/FCC variances converge with the sub-step, whatever the integrator.

The plant's Coulomb friction is discontinuous at q̇ = 0; the explicit integrators chatter
through zero where a joint should stick, `sticking` solves the set-valued law. Their
trajectories converge to one answer as h → 0, and so must every number computed from
them — including TDE's `ideal` acceleration, the exact mean over the last period. These
tests run the paper's 20-s scenario (metrics over the last three 4-s cycles).
"""

from functools import cache

import numpy as np
import pytest

from fcc_pin import compute_metrics, replace, simulate
from fcc_pin.config import RunConfig
from fcc_pin.experiments.paper import default_base_config, scenario_config
from fcc_pin.plant import INTEGRATORS

pytestmark = pytest.mark.slow

AGREE = 0.05
"""At h = L/100 the integrators' first-order error terms are ≤ ~1 % (measured); 5 % is
the issue's bound and leaves room for the explicit schemes' O(h) chatter at reversals."""


def config(controller: str, scenario: str, integrator: str, substeps: int) -> RunConfig:
    base = scenario_config(default_base_config(), scenario, controller)
    return replace(base, plant__integrator=integrator, sim__substeps=substeps)


@cache
def variance(controller: str, scenario: str, integrator: str, substeps: int) -> np.ndarray:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the explicit-integrator notice; said once elsewhere
        result = simulate(config(controller, scenario, integrator, substeps))
    return np.asarray(compute_metrics(result).Var)


@pytest.mark.parametrize("controller", ["tdc", "fcc"])
def test_three_integrators_agree_at_100_substeps(controller):
    values = np.array([variance(controller, "normal", i, 100) for i in INTEGRATORS])
    spread = values.max(axis=0) / values.min(axis=0) - 1.0
    assert np.all(spread < AGREE), dict(zip(INTEGRATORS, values.tolist(), strict=True))


@pytest.mark.parametrize("controller", ["tdc", "fcc"])
def test_default_config_is_within_10_percent_of_the_converged_value(controller):
    default = scenario_config(default_base_config(), "normal", controller)
    assert default.plant.integrator == "sticking" and default.sim.substeps == 10
    converged = variance(controller, "normal", "sticking", 100)
    got = variance(controller, "normal", default.plant.integrator, default.sim.substeps)
    assert np.all(np.abs(got / converged - 1.0) < 0.10), (got, converged)


@pytest.mark.parametrize("scenario", ["normal", "significant"])
def test_sticking_tdc_moves_less_than_2_percent_from_10_to_100_substeps(scenario):
    coarse = variance("tdc", scenario, "sticking", 10)
    fine = variance("tdc", scenario, "sticking", 100)
    assert np.all(np.abs(coarse / fine - 1.0) < 0.02), (coarse, fine)


def test_sticking_fcc_converges_at_first_order_in_the_substep():
    # FCC's variance is ~100× smaller than TDC's, so its O(h) term is relatively larger
    # (a few %). Var(h) ≈ V∞ + c·h gives (V(L/10) − V(L/100)) / (V(L/20) − V(L/100))
    # = (1/10 − 1/100) / (1/20 − 1/100) = 2.25; a second-order term shifts it little.
    v10, v20, v100 = (variance("fcc", "normal", "sticking", n) for n in (10, 20, 100))
    ratio = (v10 - v100) / (v20 - v100)
    assert np.all((ratio > 1.5) & (ratio < 3.5)), ratio
    assert np.all(np.abs(v10 / v100 - 1.0) < 0.10)


def test_lugre_friction_gives_one_answer_under_sticking_and_semi_implicit_euler():
    # LuGre is single-valued, so `sticking` integrates it as a velocity-implicit step with
    # the bristle torque explicit; both schemes are first order, so at h = L/100 they must
    # agree to well under 1 % (measured: 4 significant digits).
    values = []
    for integrator in ("sticking", "semi-implicit-euler"):
        cfg = replace(config("tdc", "normal", integrator, 100), plant__friction__model="lugre")
        values.append(np.asarray(compute_metrics(simulate(cfg)).Var))
    np.testing.assert_allclose(values[0], values[1], rtol=0.01)
