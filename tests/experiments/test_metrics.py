"""Metrics: the paper's MAV/RMS/Var, Remark 4's improvement, windows."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fcc_pin import compute_metrics, improvement, load_config, simulate
from fcc_pin.experiments.metrics import error_metrics

errors = arrays(np.float64, st.tuples(st.integers(1, 200), st.integers(1, 3)),
                elements=st.floats(-1.0, 1.0))  # fmt: skip


@settings(max_examples=200, deadline=None)
@given(errors)
def test_metrics_obey_their_identities(e):
    m = error_metrics(e)
    tol = 1e-12
    assert np.all(m["MAV"] >= m["RMS"] - tol)
    assert np.all(m["RMS"] ** 2 >= m["Var"] - tol)
    np.testing.assert_allclose(m["Var"], np.mean(e**2, axis=0) - np.mean(e, axis=0) ** 2,
                               atol=1e-12)  # fmt: skip
    assert np.all(m["Var"] >= 0)


def test_improvement_is_remark_4():
    # The paper's own example: Var TDC 1.3575e-4, FCC 1.875e-5 → it prints 86.198 %,
    # but the formula gives 86.188 % (a rounding slip in the paper).
    np.testing.assert_allclose(improvement([1.3575e-4], [1.875e-5]), [86.1878], atol=1e-4)
    np.testing.assert_allclose(improvement([2.0, 1.0], [1.0, 2.0]), [50.0, -100.0])
    assert np.isnan(improvement([0.0], [1.0])[0])


def test_window_is_the_last_three_reference_periods(paper_robot):
    r = simulate(load_config(None, ["sim.duration=13"]), robot=paper_robot)
    m = compute_metrics(r)
    assert m.window[0] == r.t[1000] and m.window[1] == r.t[-1]  # 13 − 3·4 = 1 s
    e = r.error[1000:]
    np.testing.assert_allclose(m.MAV, np.abs(e).max(axis=0))
    np.testing.assert_allclose(m.Var, e.var(axis=0))
    np.testing.assert_allclose(m.mean_du, np.abs(np.diff(r.u[1000:], axis=0)).mean(axis=0))
