"""The fuzzy basis of eq. 22: partition of unity, the five sets NB…PB, the compiled form."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fcc_pin.controllers.fuzzy import basis, basis_into, memberships, uniform_partition


@settings(max_examples=200, deadline=None)
@given(
    s=st.floats(-1e6, 1e6, allow_nan=False),
    n_sets=st.integers(1, 9),
    s_max=st.floats(1e-3, 10.0),
    width=st.floats(0.1, 3.0),
)
def test_fuzzy_basis_is_a_partition_of_unity(s, n_sets, s_max, width):
    p = uniform_partition(1, n_sets, s_max, width)
    psi = basis(s, p.centres[0], p.widths[0])
    assert np.all(psi >= 0.0) and np.all(np.isfinite(psi))
    assert abs(psi.sum() - 1.0) <= 4 * n_sets * np.finfo(float).eps
    out = np.empty(n_sets)
    basis_into(s, p.centres[0], p.widths[0], out)
    np.testing.assert_allclose(out, psi, rtol=1e-12, atol=1e-300)


@settings(max_examples=100, deadline=None)
@given(s=st.floats(-2.0, 2.0))
def test_fuzzy_basis_is_eq_22_where_memberships_do_not_underflow(s):
    p = uniform_partition(1, 5, 1.0)
    mu = memberships(s, p.centres[0], p.widths[0])
    np.testing.assert_allclose(basis(s, p.centres[0], p.widths[0]), mu / mu.sum(), rtol=1e-12)


def test_five_sets_are_nb_to_pb_and_far_inputs_select_the_outer_set():
    p = uniform_partition(1, 5, 0.2)
    np.testing.assert_allclose(p.centres[0], [-0.2, -0.1, 0.0, 0.1, 0.2])
    np.testing.assert_allclose(p.widths[0], 0.1)
    np.testing.assert_allclose(basis(1e3, p.centres[0], p.widths[0]), [0, 0, 0, 0, 1])
    np.testing.assert_allclose(basis(-1e3, p.centres[0], p.widths[0]), [1, 0, 0, 0, 0])


@settings(max_examples=200, deadline=None)
@given(st.floats(-10.0, 10.0), st.integers(1, 9), st.floats(0.01, 5.0), st.floats(0.2, 3.0))
def test_compiled_fuzzy_basis_equals_eq_22(s, n_sets, s_max, width):
    p = uniform_partition(1, n_sets, s_max, width)
    out = np.empty(n_sets)
    basis_into(s, p.centres[0], p.widths[0], out)
    np.testing.assert_allclose(out, basis(s, p.centres[0], p.widths[0]), rtol=1e-12,
                               atol=1e-300)  # fmt: skip
