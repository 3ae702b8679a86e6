"""The paper's qualitative claims, checked on our reproduction (8 s, metrics over the last cycle).

Two kinds of test live here, kept apart:

- **Claims** (derived): each recomputes its quantity from the per-run metrics and asserts
  the *direction* the paper states (FCC lowers TDC's variance everywhere; the improvement
  grows with friction; TDC is the worst of the paper's three under friction) or the
  direction the physics dictates (a friction-free rigid-body model gets worse as friction
  grows and loses to every TDE controller under friction).
- **Regression checks** (golden): today's orderings and improvement percentages, copied
  from a run of this very reproduction (2026-12-15, ``sticking`` integrator, ``ideal`` =
  period-mean acceleration, ``fcc-tuned`` = η 10 000, s_max 2). They catch any sizeable
  change of the numbers; when a deliberate change moves them, rerun and update them here
  and in README.md.
"""

import numpy as np
import pytest

from fcc_pin import load_config
from fcc_pin.experiments.reproduce import run_reproduction

pytestmark = pytest.mark.slow

SCENARIOS = ("none", "normal", "significant")
FRICTION = ("normal", "significant")


@pytest.fixture(scope="module")
def reproduction():
    return run_reproduction(load_config(None, ["sim.duration=8", "metrics.window_periods=1"]))


def var(reproduction, scenario, name):
    return np.asarray(reproduction.metrics[scenario][name].Var)


def mean_rms(reproduction, scenario, name):
    return float(np.mean(reproduction.metrics[scenario][name].RMS))


def remark4(reproduction, scenario, name):
    """(Var_TDC − Var_X)/Var_TDC·100 per joint, recomputed from the variances."""
    tdc = var(reproduction, scenario, "tdc")
    return (tdc - var(reproduction, scenario, name)) / tdc * 100.0


# ----------------------------------------------------------------------------- claims


def test_the_reproduction_runs_every_scenario_and_controller(reproduction):
    assert set(reproduction.metrics) == set(SCENARIOS)
    for by in reproduction.metrics.values():
        assert {"tdc", "fcc", "ntsm", "ivf", "fls", "ctc", "fcc-tuned"} <= set(by)


def test_improvements_are_remark_4_of_the_variances(reproduction):
    for scenario, gains in reproduction.improvements().items():
        for name, values in gains.items():
            np.testing.assert_allclose(values, remark4(reproduction, scenario, name), rtol=1e-12)


def test_fcc_lowers_tdc_variance_on_every_joint_in_every_scenario(reproduction):
    for scenario in SCENARIOS:
        assert np.all(var(reproduction, scenario, "fcc") < var(reproduction, scenario, "tdc"))
        assert np.all(remark4(reproduction, scenario, "fcc") > 0.0)


def test_fcc_improvement_grows_with_friction_on_both_joints(reproduction):
    # The paper: 86.2 → 96.1 → 97.9 % (joint 1), 71.3 → 96.4 → 97.7 % (joint 2).
    gains = np.array([remark4(reproduction, s, "fcc") for s in SCENARIOS])  # (3, joints)
    assert np.all(np.diff(gains, axis=0) > 0.0), gains


def test_tdc_is_the_worst_of_the_papers_three_controllers_under_friction(reproduction):
    for scenario in FRICTION:
        for name in ("fcc", "ntsm"):
            assert mean_rms(reproduction, scenario, name) < mean_rms(reproduction, scenario,
                                                                     "tdc")  # fmt: skip
            assert np.all(var(reproduction, scenario, name) < var(reproduction, scenario, "tdc"))


def test_a_friction_free_rigid_body_model_loses_more_as_friction_grows(reproduction):
    # CTC cancels M, C and G exactly but not F: the uncompensated friction drives its error
    # (ë + K_D ė + K_P e = M⁻¹F), so the error grows with Fv, Fc, and under friction CTC is
    # worse than every model-free TDE controller, which estimates F one period late.
    rms = [mean_rms(reproduction, s, "ctc") for s in SCENARIOS]
    assert rms[0] < rms[1] < rms[2], rms
    for scenario in FRICTION:
        others = [n for n in reproduction.metrics[scenario] if n != "ctc"]
        worst_other = max(mean_rms(reproduction, scenario, n) for n in others)
        assert rms[SCENARIOS.index(scenario)] > 10 * worst_other


def test_at_its_defaults_fcc_is_behind_the_tuned_baselines_and_tuning_closes_the_gap(
    reproduction,
):
    # README: FCC's defaults keep a stability margin in η; NTSM and FLS were tuned for the
    # lowest RMS (scripts/tune_baselines.py), and so was "fcc-tuned".
    for scenario in SCENARIOS:
        fcc = mean_rms(reproduction, scenario, "fcc")
        for name in ("ntsm", "fls", "fcc-tuned"):
            assert mean_rms(reproduction, scenario, name) < 0.5 * fcc, (scenario, name)


# -------------------------------------------------------- regression checks (golden)

# Today's order by mean RMS, best first. A set is a near-tie (mean RMS within 10 %: the
# tuned baselines sit that close and move that much when retuned), whose members may
# come in either order; between groups the gap is ≥ 30 %.
GOLDEN_ORDER = {
    "none": ["ntsm", {"fcc-tuned", "fls"}, "ctc", "fcc", "ivf", "tdc"],
    "normal": [{"ntsm", "fcc-tuned", "fls"}, "fcc", "ivf", "tdc", "ctc"],
    "significant": [{"fls", "fcc-tuned", "ntsm"}, "fcc", "ivf", "tdc", "ctc"],
}
TIE = 1.10

# Today's FCC ΔVar% (joint 1, joint 2), to ±0.05 points.
GOLDEN_FCC_GAIN = {
    "none": (97.689, 96.860),
    "normal": (98.501, 98.488),
    "significant": (98.974, 98.779),
}


def test_regression_ordering_by_rms_is_todays(reproduction):
    for scenario, expected in GOLDEN_ORDER.items():
        order = sorted(reproduction.metrics[scenario],
                       key=lambda name: mean_rms(reproduction, scenario, name))  # fmt: skip
        position = 0
        for group in expected:
            members = group if isinstance(group, set) else {group}
            got = set(order[position: position + len(members)])
            assert got == members, f"ordering changed in {scenario!r}: {order}"
            values = [mean_rms(reproduction, scenario, name) for name in members]
            assert max(values) <= TIE * min(values), (scenario, members, values)
            position += len(members)
        assert position == len(order)


def test_regression_fcc_improvements_are_todays(reproduction):
    for scenario, expected in GOLDEN_FCC_GAIN.items():
        np.testing.assert_allclose(remark4(reproduction, scenario, "fcc"), expected, atol=0.05)
