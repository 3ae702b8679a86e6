"""The paper's qualitative claims, as far as our own full reproduction supports them.

Our full 20-s run (``fcc-pin reproduce``; numbers in README.md and report.md) gives,
by mean RMS over the joints in the last three cycles, best first:

- ``none``:        NTSM < FLS < FCC-tuned < CTC < FCC < IVF < TDC
- ``normal``:      FCC-tuned < NTSM < FLS < FCC < IVF < TDC < CTC
- ``significant``: FCC-tuned < NTSM < FLS < FCC < IVF < TDC < CTC

So the paper's "FCC beats TDC" holds everywhere, and its "FCC best under friction"
holds only for FCC tuned with the same protocol as the baselines: at its defaults FCC
is behind the tuned NTSM and FLS. This test reruns the reproduction at 8 s (metrics
over the last cycle), where the orderings are the same, and fails loudly if any of them
changes.
"""

import numpy as np
import pytest

from fcc_pin import load_config
from fcc_pin.experiments.reproduce import run_reproduction

EXPECTED = {
    "none": ["ntsm", "fls", "fcc-tuned", "ctc", "fcc", "ivf", "tdc"],
    "normal": ["fcc-tuned", "ntsm", "fls", "fcc", "ivf", "tdc", "ctc"],
    "significant": ["fcc-tuned", "ntsm", "fls", "fcc", "ivf", "tdc", "ctc"],
}


@pytest.fixture(scope="module")
def reproduction():
    return run_reproduction(load_config(None, ["sim.duration=8", "metrics.window_periods=1"]))


def test_controller_ordering_by_rms_is_unchanged(reproduction):
    for scenario, expected in EXPECTED.items():
        by = reproduction.metrics[scenario]
        order = sorted(by, key=lambda name: np.mean(by[name].RMS))
        assert order == expected, f"ordering changed in {scenario!r}: {order} != {expected}"


def test_fcc_lowers_tdc_variance_on_every_joint_in_every_scenario(reproduction):
    for scenario, gains in reproduction.improvements().items():
        assert min(gains["fcc"]) > 95.0, (scenario, gains["fcc"])  # measured ≥ 97.0 %


def test_fcc_improvement_grows_with_friction_on_joint_1_only(reproduction):
    gains = reproduction.improvements()
    joint1 = [gains[s]["fcc"][0] for s in ("none", "normal", "significant")]
    assert joint1 == sorted(joint1), joint1
    joint2 = [gains[s]["fcc"][1] for s in ("none", "normal", "significant")]
    assert joint2 != sorted(joint2), "joint 2 now grows monotonically too: update the claim"


def test_a_perfect_rigid_body_model_is_the_worst_under_friction(reproduction):
    for scenario in ("normal", "significant"):
        by = reproduction.metrics[scenario]
        assert max(by, key=lambda name: np.mean(by[name].RMS)) == "ctc"
