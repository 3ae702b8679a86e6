"""Closed form (eqs. 38-41) vs Pinocchio: the errata of DESIGN.md section 3, with numbers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fcc_pin.errors import ConfigError
from fcc_pin.model import closed_form as cf
from fcc_pin.model.check import ModelCheckReport, check_model
from fcc_pin.model.paper_arm import PaperArmParams

# Round-off of these ~O(1..100) quantities is ~1e-13; 1e-9 is a generous bound.
TOL = 1e-9

TABLE1 = PaperArmParams()
VARIANT = PaperArmParams(
    l1=0.8, l2=0.9, lc1=0.3, lce=0.6, I1=0.05, Ie=0.12, m1=2.0, me=1.7, delta_e=0.3, g=9.0
)


@pytest.fixture(scope="module")
def table1_report() -> ModelCheckReport:
    return check_model(TABLE1, n_states=1000, seed=0)


@pytest.fixture(scope="module")
def variant_report() -> ModelCheckReport:
    return check_model(VARIANT, n_states=1000, seed=1)


def _assert_errata(r: ModelCheckReport) -> None:
    p = r.params
    # Correct parts of the closed form agree with Pinocchio to round-off.
    assert r.mass_matrix <= TOL
    assert r.mass_matrix_dot <= TOL
    assert r.coriolis_vector <= TOL
    assert r.gravity_corrected <= TOL
    # The printed G differs by exactly [-m1(l1^2 - lc1^2) g/l1 cos(theta1), 0].
    amp = p.m1 * (p.l1**2 - p.lc1**2) * p.g / p.l1
    assert r.gravity_error_amplitude == pytest.approx(amp, rel=1e-15)
    assert r.gravity_error_model <= TOL
    assert r.gravity_error_coefficient == pytest.approx(-amp, abs=TOL)
    assert r.gravity_printed > 0.9 * amp  # sampled max of |cos| is close to 1
    assert r.gravity_printed <= amp + TOL
    # Printed C: wrong matrix, not skew, right power; Pinocchio's C is skew.
    assert r.coriolis_matrix > 1e-6
    assert r.skew_printed > 1e-6
    assert r.skew_pinocchio <= TOL
    assert r.energy_printed <= TOL
    assert r.energy_pinocchio <= TOL
    assert r.as_expected


def test_table1(table1_report: ModelCheckReport) -> None:
    r = table1_report
    _assert_errata(r)
    assert r.n_states == 1000
    assert r.gravity_error_amplitude == pytest.approx(7.3575, abs=1e-12)
    assert r.gravity_printed == pytest.approx(7.36, abs=0.01)
    assert r.skew_printed > 1.0 and r.coriolis_matrix > 1.0


def test_variant_delta_e(variant_report: ModelCheckReport) -> None:
    _assert_errata(variant_report)


def test_delta_e_sign_convention_matters() -> None:
    # Flipping the sign of delta_e in the closed form (but not in the URDF) must break M:
    # the convention is not vacuous.
    p = VARIANT
    flipped = PaperArmParams(**{**p.__dict__, "delta_e": -p.delta_e})
    q = np.array([0.1, 0.7])
    assert np.max(np.abs(cf.mass_matrix(p, q) - cf.mass_matrix(flipped, q))) > 0.1


@settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    l1=st.floats(0.2, 2.0),
    lc1_frac=st.floats(0.0, 1.0),
    lce=st.floats(0.0, 1.5),
    inertia1=st.floats(0.01, 1.0),
    inertia_e=st.floats(0.01, 1.0),
    m1=st.floats(0.1, 5.0),
    me=st.floats(0.1, 5.0),
    delta_e=st.floats(-math.pi, math.pi),
    g=st.floats(0.0, 20.0),
)
def test_random_arms(
    l1: float,
    lc1_frac: float,
    lce: float,
    inertia1: float,
    inertia_e: float,
    m1: float,
    me: float,
    delta_e: float,
    g: float,
) -> None:
    p = PaperArmParams(
        l1=l1, lc1=lc1_frac * l1, lce=lce, I1=inertia1, Ie=inertia_e, m1=m1, me=me,
        delta_e=delta_e, g=g,
    )  # fmt: skip
    r = check_model(p, n_states=200, seed=3)
    assert r.mass_matrix <= TOL
    assert r.mass_matrix_dot <= TOL
    assert r.coriolis_vector <= TOL
    assert r.gravity_corrected <= TOL
    assert r.gravity_error_model <= TOL
    assert r.skew_pinocchio <= TOL
    assert r.energy_printed <= TOL
    assert r.as_expected
    # The printed C fails skew-symmetry whenever it has any Coriolis terms at all.
    if me * l1 * lce > 0.05:
        assert r.skew_printed > 1e-6
        assert r.coriolis_matrix > 1e-6


def test_rows_table_and_dict(table1_report: ModelCheckReport) -> None:
    r = table1_report
    rows = r.rows()
    assert len(rows) == 10
    verdicts = {q.split(",")[0]: v for q, _, v in rows}
    assert all(isinstance(d, float) for _, d, _ in rows)
    assert sum(v == "DIFFERS (erratum)" for _, _, v in rows) == 3
    assert sum(v.startswith("agrees (≤1e-9)") for _, _, v in rows) == 7
    assert not any("unexpected" in v for _, _, v in rows)
    assert verdicts["C matrix"] == "DIFFERS (erratum)"
    table = r.format_table()
    assert "DIFFERS (erratum)" in table and "7.3575 N·m" in table
    assert "-7.3575" in table
    d = json.loads(json.dumps(r.to_dict()))
    assert d["max_abs_discrepancy"]["gravity_printed"] == pytest.approx(r.gravity_printed)
    assert d["params"]["me"] == 3.0 and d["as_expected"] is True
    assert len(d["rows"]) == 10


def test_deterministic_seed() -> None:
    a = check_model(n_states=20, seed=5)
    b = check_model(n_states=20, seed=5)
    assert a == b


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"n_states": 0}, r"n_states = 0: expected an integer ≥ 1"),
        ({"n_states": 2.5}, r"n_states = 2\.5: expected an integer"),
        ({"seed": -1}, r"seed = -1: expected an integer ≥ 0"),
        ({"tol": 0.0}, r"tol = 0\.0: expected a positive number"),
    ],
)
def test_check_model_bad_args(kwargs: dict[str, object], pattern: str) -> None:
    with pytest.raises(ConfigError, match=pattern):
        check_model(**kwargs)  # type: ignore[arg-type]


def test_closed_form_pieces() -> None:
    c = cf.coefficients(TABLE1)
    assert c.alpha == pytest.approx(0.083 + 0.25 + 0.4 + 3.0 + 3.0)
    assert c.beta == pytest.approx(3.4)
    assert c.delta == pytest.approx(3.0) and c.eta == 0.0
    assert c.e1_printed == pytest.approx(0.5 - 0.083 - 1.0)
    assert c.e1_corrected == pytest.approx(0.5 - 0.083 - 0.25)
    assert c.e2 == pytest.approx(9.81)
    # Corrected cos(theta1) coefficient is (m1 lc1 + me l1) g.
    assert (c.alpha - c.beta + c.e1_corrected) * c.e2 == pytest.approx((0.5 + 3.0) * 9.81)
    q = np.array([0.4, -1.1])
    np.testing.assert_allclose(
        cf.gravity_printed(TABLE1, q) - cf.gravity_corrected(TABLE1, q),
        cf.gravity_printed_error(TABLE1, q),
        atol=1e-12,
    )
    f = cf.friction(np.array([0.0, -2.0]), viscous=50.0, coulomb=np.array([10.0, 100.0]))
    np.testing.assert_array_equal(f, [0.0, -200.0])
    assert cf.friction(0.0, 1.0, 1.0) == 0.0
    with pytest.raises(ValueError, match="shape"):
        cf.mass_matrix(TABLE1, [1.0, 2.0, 3.0])
