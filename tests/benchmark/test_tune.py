"""M̄ in the benchmark's tuning: searched on every arm, resolved per run, the noise floor."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from fcc_pin.benchmark.axes import ARMS, friction_changes
from fcc_pin.benchmark.tune import (
    MBAR_FRACTION,
    ArmMbar,
    defaults_of,
    row_changes,
    search_space,
    tuning_cases,
)
from fcc_pin.config import RunConfig
from fcc_pin.experiments.tuning.space import MBAR_RANGE
from fcc_pin.loop.simulation import PAPER_MBAR, resolve
from fcc_pin.model.robot import load_robot


def test_m_bar_is_searched_on_every_arm_as_the_papers_range_or_a_fraction():
    for row in ("tdc", "fcc", "ntsm", "ivf", "fls"):
        paper = {r.key: r for r in search_space(row, "paper-2dof")}
        other = {r.key: r for r in search_space(row, "ur5")}
        assert paper["mbar"] == MBAR_RANGE and "mbar_fraction" not in paper
        assert other["mbar_fraction"] == MBAR_FRACTION and "mbar" not in other
        assert defaults_of(row, "ur5")["mbar_fraction"] == 1.0  # the arm's own "auto"
        assert defaults_of(row, "paper-2dof")["mbar"] == PAPER_MBAR
    # the fraction keeps λ(M⁻¹M̄) ≤ 1.5 < 2 (eq. 12) and reaches below the delayed bound
    assert MBAR_FRACTION.hi * 1.0 < 2.0 and MBAR_FRACTION.lo < 2 * 2**0.5 - 2
    # laws without M̄ and the untuned paper variant get none
    assert not {"mbar", "mbar_fraction"} & {r.key for r in search_space("ctc-oracle", "ur5")}
    assert search_space("fcc-paper", "ur5") == ()
    assert "controller__mbar_fraction" not in row_changes("tdc", {"mbar_fraction": 0.5})


@pytest.mark.parametrize("arm", ["ur5", "kinova"])
def test_the_fraction_scales_the_arms_own_m_bar_along_each_runs_reference(arm):
    robot = load_robot(arm)
    case = tuning_cases(False)[1]
    base = RunConfig().with_(**ARMS[arm], **case, controller__name="tdc")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        auto = np.asarray(resolve(base, robot)[0].controller.mbar)
    resolver = ArmMbar()
    scaled = resolver.configure(base, {"mbar_fraction": 0.4, "k1": 5.0})
    assert np.asarray(scaled.controller.mbar) == pytest.approx(0.4 * auto, rel=1e-12)
    assert resolver.floor(scaled) == pytest.approx(tuple(0.4 * auto), rel=1e-12)
    # no fraction: the config as it was; a law without M̄ has the arm's own as its floor
    assert resolver.configure(base, {"k1": 5.0}) is base
    oracle = base.with_(controller__name="ctc-oracle")
    assert resolver.floor(oracle) == pytest.approx(tuple(auto), rel=1e-12)
    # the reference decides: a shorter, slower motion has its own "auto"
    other = base.with_(trajectory__frequency=0.1, **friction_changes("none"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        other_auto = np.asarray(resolve(other, robot)[0].controller.mbar)
    assert np.asarray(resolver.configure(other, {"mbar_fraction": 1.0}).controller.mbar) == (
        pytest.approx(other_auto, rel=1e-12))
    assert not np.allclose(other_auto, auto)
