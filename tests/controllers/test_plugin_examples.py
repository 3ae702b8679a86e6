"""The two example plugin packages of docs/plugins.md, installed as written, compute their laws.

The module sources and entry points are read from the page's code blocks, written with a
``.dist-info`` into a temporary directory on ``sys.path`` and discovered through
:mod:`importlib.metadata`, as ``pip install`` would make them.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from fcc_pin import RunConfig, simulate
from fcc_pin.controllers import CONTROLLERS, plugin_errors, reload_plugins

PAGE = Path(__file__).resolve().parents[2] / "docs" / "plugins.md"
BASE = RunConfig().with_(sim__duration=0.3, plant__friction__fc=5.0, plant__friction__fv=5.0)


def _block(text: str, caption: str, lang: str) -> str:
    """The fenced ``lang`` block right after the line ``caption``."""
    match = re.search(rf"^{re.escape(caption)}\n\n```{lang}\n(.*?)\n```", text, re.M | re.S)
    assert match, caption
    return match.group(1) + "\n"


@pytest.fixture(scope="module")
def examples(tmp_path_factory, plugin_distribution):
    text = PAGE.read_text(encoding="utf-8")
    modules = {m: _block(text, f"`{m}.py`:", "python") for m in ("fcc_pd_ff", "fcc_pypid")}
    # the entry points exactly as the two pyproject.toml blocks declare them
    entries = re.findall(r'^\[project\.entry-points\."fcc_pin\.controllers"\]\n(.+?)$', text,
                         re.M)  # fmt: skip
    assert len(entries) == 3  # the page's opening snippet and the two packages
    # TOML's `name = "module:Class"` is entry_points.txt's `name = module:Class`
    points = "[fcc_pin.controllers]\n" + "\n".join(e.replace('"', "") for e in entries[1:]) + "\n"
    root = tmp_path_factory.mktemp("site")
    with plugin_distribution(root, "fcc-plugin-examples", modules, points):
        reload_plugins()
        yield root


def test_both_examples_register(examples):
    assert {"pd-ff", "pypid"} <= set(CONTROLLERS) and not plugin_errors()
    assert CONTROLLERS["pd-ff"].origin == "fcc_pd_ff:PDFeedforward"
    assert CONTROLLERS["pypid"].origin == "fcc_pypid:PID"


def test_compiled_example_computes_pd_plus_smooth_coulomb_feedforward(examples):
    """u = K_P e + K_D ė + f̂_c·tanh(q̇_d / v_ε) on every logged (ideal) sample."""
    r = simulate(BASE.with_(controller__name="pd-ff", controller__kp=300.0,
                            controller__fc_hat=4.0))  # fmt: skip
    expected = 300.0 * (r.q_des - r.q) + 40.0 * (r.dq_des - r.dq) + 4.0 * np.tanh(r.dq_des / 0.05)
    np.testing.assert_allclose(r.u_cmd, expected, rtol=1e-12, atol=1e-9)


def test_python_example_computes_a_pid_with_its_integral(examples):
    """u_k = kp e_k + ki Σ_{i≤k} e_i L + kd ė_k (the windup bound of 50 is not reached)."""
    r = simulate(BASE.with_(controller__name="pypid", controller__kp=500.0, controller__ki=20.0))
    e = r.q_des - r.q
    integral = np.cumsum(e, axis=0) * BASE.sim.period
    assert np.max(np.abs(integral)) < 50.0
    expected = 500.0 * e + 20.0 * integral + 40.0 * (r.dq_des - r.dq)
    np.testing.assert_allclose(r.u_cmd, expected, rtol=1e-10, atol=1e-9)
