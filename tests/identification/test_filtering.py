"""The zero-phase local cubic fit: Savitzky–Golay on uniform steps, exact on cubics always."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import savgol_filter

from fcc_pin.errors import ConfigError
from fcc_pin.identification.filtering import local_polynomial, slope_weights


@pytest.mark.parametrize("window", [5, 21, 41])
def test_on_uniform_steps_it_is_scipys_savitzky_golay(window):
    h = 1e-3
    t = 0.3 + h * np.arange(500)
    x = np.sin(7 * t) + 0.01 * np.random.default_rng(0).standard_normal(t.shape)
    value, slope = local_polynomial(t, x, window)
    half = window // 2
    inner = slice(half, -half)  # scipy's "interp" mode fits the ends differently
    np.testing.assert_allclose(value[inner], savgol_filter(x, window, 3)[inner], atol=1e-12)
    np.testing.assert_allclose(slope[inner], savgol_filter(x, window, 3, deriv=1, delta=h)[inner],
                               rtol=1e-9, atol=1e-9)  # fmt: skip


@settings(max_examples=30, deadline=None)
@given(coefficients=st.lists(st.floats(-10, 10), min_size=4, max_size=4),
       seed=st.integers(0, 2**16))  # fmt: skip
def test_a_cubic_is_reproduced_exactly_on_uneven_steps(coefficients, seed):
    steps = np.random.default_rng(seed).uniform(0.5e-3, 2e-3, 60)
    t = np.cumsum(steps)
    c0, c1, c2, c3 = coefficients
    x = c0 + c1 * t + c2 * t**2 + c3 * t**3
    value, slope = local_polynomial(t, x, 11)
    scale = 1 + sum(abs(c) for c in coefficients)
    np.testing.assert_allclose(value, x, atol=1e-11 * scale)
    np.testing.assert_allclose(slope, c1 + 2 * c2 * t + 3 * c3 * t**2, atol=1e-7 * scale)


def test_the_slope_weights_are_the_filter():
    t = np.cumsum(np.random.default_rng(1).uniform(0.5, 1.5, 40))
    x = np.random.default_rng(2).standard_normal((40, 3))
    idx, w = slope_weights(t, 9)
    _, slope = local_polynomial(t, x, 9)
    np.testing.assert_allclose(np.einsum("kw,kwj->kj", w, x[idx]), slope, atol=1e-12)


@pytest.mark.parametrize("window", [4, 3, 22, 0])
def test_a_bad_window_is_one_line(window):
    with pytest.raises(ConfigError, match=rf"^--window = {window}: expected an odd number"):
        local_polynomial(np.arange(50.0), np.zeros(50), window)
