"""Third-party controllers through real entry points (a ``.dist-info`` on ``sys.path``)."""

import pickle
import sys
import textwrap

import numpy as np
import pytest

from fcc_pin import RunConfig, simulate
from fcc_pin.controllers import CONTROLLERS, plugin_errors, registered, reload_plugins
from fcc_pin.errors import ConfigError, FccPinWarning, PluginError
from fcc_pin.experiments.tuning.space import ParameterRange, candidates, search_space
from fcc_pin.loop.batch import simulate_batch
from fcc_pin.runs import Session

PLUGIN_SOURCE = textwrap.dedent('''
    """Test plugins of fcc-pin: one compiled law, plain-Python laws, faulty ones."""
    from dataclasses import dataclass
    from typing import Literal

    import numba
    import numpy as np

    from fcc_pin.controllers import Controller, ControllerConfig


    @dataclass(frozen=True)
    class JointPDConfig(ControllerConfig):
        name: Literal["jpd"] = "jpd"
        kp: float = 400.0
        kd: float = 40.0


    @numba.njit
    def _pd_law(obs, kp, kd, out):
        for i in range(out.shape[0]):
            out[i] = kp * (obs[4, i] - obs[0, i]) + kd * (obs[5, i] - obs[1, i])


    @numba.njit
    def _pd_batch(obs, kp, kd, row, log, out, active):
        for b in range(obs.shape[0]):
            if active[b]:
                _pd_law(obs[b], kp[b], kd[b], out[b])


    class JointPD(Controller):
        """Compiled joint PD: u = kp e + kd de."""

        config_class = JointPDConfig
        tuning = {"kp": ("log", 10.0, 1e4)}
        batch_law = _pd_batch
        name = "jpd"

        def compute(self, row, obs, out):
            _pd_law(obs, self.config.kp, self.config.kd, out)

        def batch_arguments(self):
            return self.config.kp, self.config.kd


    class PyPD:
        """Plain-Python joint PD: u = kp e + kd de."""

        tuning = {"kp": ("log", 10.0, 1e4), "kd": ("linear", 1.0, 100.0)}
        resets = 0

        def __init__(self, n_joints, period, kp=400.0, kd=40.0, bias=0.0):
            self.kp, self.kd, self.bias = kp, kd, bias
            self.samples = 0

        def reset(self):
            PyPD.resets += 1
            self.samples = 0

        def step(self, q, dq, q_des, dq_des, ddq_des):
            self.samples += 1
            return self.kp * (q_des - q) + self.kd * (dq_des - dq) + self.bias


    class Faulty:
        """A PD that misbehaves at sample ``at`` as ``mode`` says."""

        def __init__(self, n_joints, period, mode="ok", at=3):
            self.n, self.mode, self.at, self.k = n_joints, mode, at, 0

        def step(self, q, dq, q_des, dq_des, ddq_des):
            k, self.k = self.k, self.k + 1
            if k == self.at and self.mode == "raise":
                raise RuntimeError("gain table\\nexhausted")
            if k == self.at and self.mode == "shape":
                return np.zeros(self.n + 1)
            if k == self.at and self.mode == "nan":
                return np.full(self.n, np.nan)
            return 400.0 * (q_des - q) + 40.0 * (dq_des - dq)


    class NoDefault:
        def __init__(self, n_joints, period, gain):
            self.gain = gain

        def step(self, q, dq, q_des, dq_des, ddq_des):
            return self.gain * (q_des - q)
''')

ENTRY_POINTS = """\
[fcc_pin.controllers]
jpd = fccpin_testplugins:JointPD
pypd = fccpin_testplugins:PyPD
faulty = fccpin_testplugins:Faulty
nodefault = fccpin_testplugins:NoDefault
tdc = fccpin_testplugins:PyPD
missing = fccpin_no_such_module:Law
"""

BASE = RunConfig().with_(sim__duration=0.3, plant__friction__fc=5.0, plant__friction__fv=5.0)


@pytest.fixture(scope="module")
def plugin_path(tmp_path_factory, plugin_distribution):
    """A directory holding the plugin module and its distribution's metadata, on sys.path."""
    root = tmp_path_factory.mktemp("site")
    with plugin_distribution(root, "fccpin-testplugins", {"fccpin_testplugins": PLUGIN_SOURCE},
                             ENTRY_POINTS):  # fmt: skip
        with pytest.warns(FccPinWarning, match="collides with the built-in controller 'tdc'"):
            reload_plugins()
        yield root


def test_registry_lists_plugins_after_builtins(plugin_path):
    names = list(registered())
    assert names[:7] == ["tdc", "fcc", "ntsm", "ivf", "fls", "ctc", "ctc-oracle"]
    assert set(names[7:]) == {"jpd", "pypd", "faulty", "nodefault", "missing"}
    assert CONTROLLERS["pypd"].origin == "fccpin_testplugins:PyPD"
    assert CONTROLLERS["pypd"].summary == "Plain-Python joint PD: u = kp e + kd de."
    assert CONTROLLERS["tdc"].origin == ""  # the built-in stays


def test_collision_refused_with_one_line(plugin_path):
    message = plugin_errors()["tdc"]
    assert "\n" not in message
    assert message == (
        "controller plugin 'tdc' (fccpin_testplugins:PyPD) refused: the name collides with "
        "the built-in controller 'tdc'; rename its entry point"
    )
    assert CONTROLLERS["tdc"].controller.__name__ == "TDC"


def test_python_plugin_config_typed_from_init_and_tuning(plugin_path):
    cfg = BASE.with_(controller__name="pypd", controller__kp=250)
    assert (cfg.controller.kp, cfg.controller.kd, cfg.controller.bias) == (250.0, 40.0, 0.0)
    assert isinstance(cfg.controller.kp, float)
    with pytest.raises(ConfigError, match='controller.kd = "x": expected a number'):
        BASE.with_(controller__name="pypd", controller__kd="x")
    with pytest.raises(ConfigError, match="unknown key controller.gain"):
        BASE.with_(controller__name="pypd", controller__gain=1.0)
    # the generated config class pickles by name (spawned workers resolve it again)
    assert pickle.loads(pickle.dumps(cfg)) == cfg


def test_declared_ranges_feed_the_tuning_protocol(plugin_path):
    assert search_space("pypd") == (
        ParameterRange("kp", 10.0, 1e4, log=True),
        ParameterRange("kd", 1.0, 100.0, log=False),
    )
    assert search_space("jpd") == (ParameterRange("kp", 10.0, 1e4, log=True),)
    sets = candidates("pypd", 5, 0, {"kp": 400.0, "kd": 40.0})
    assert sets[0] == {"kp": 400.0, "kd": 40.0}
    assert all(10.0 <= s["kp"] <= 1e4 and 1.0 <= s["kd"] <= 100.0 for s in sets)
    with pytest.raises(ConfigError, match="'faulty': it declares no parameter ranges"):
        candidates("faulty", 3, 0, {})


def _pd_of(result, kp, kd):
    return kp * (result.q_des - result.q) + kd * (result.dq_des - result.dq)


def test_both_kinds_compute_the_pd_law_in_simulate(plugin_path):
    """u_k = kp (q_d − q_k) + kd (q̇_d − q̇_k) on the logged (ideal) samples, both kinds."""
    before = sys.modules["fccpin_testplugins"].PyPD.resets
    py = simulate(BASE.with_(controller__name="pypd", controller__kp=300.0, controller__kd=30.0))
    jit = simulate(BASE.with_(controller__name="jpd", controller__kp=300.0, controller__kd=30.0))
    assert sys.modules["fccpin_testplugins"].PyPD.resets == before + 1  # once, before the run
    for result in (py, jit):
        assert result.u_cmd.shape == (300, 2)
        np.testing.assert_allclose(result.u_cmd, _pd_of(result, 300.0, 30.0), rtol=1e-12,
                                   atol=1e-9)  # fmt: skip
    # the same law in Python and compiled: the same closed loop, to round-off
    np.testing.assert_allclose(py.q, jit.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(py.u, jit.u, rtol=0, atol=1e-9)


def test_compiled_plugin_runs_on_the_batch_engine_bit_for_bit(plugin_path):
    gains = (100.0, 300.0, 900.0)
    configs = [BASE.with_(controller__name="jpd", controller__kp=kp) for kp in gains]
    batch = simulate_batch(configs)
    for config, result in zip(configs, batch, strict=True):
        alone = simulate(config)
        assert np.array_equal(result.q, alone.q) and np.array_equal(result.u, alone.u)


@pytest.mark.parametrize(
    ("mode", "message"),
    [
        ("raise", "step raised RuntimeError: gain table exhausted at sample 3"),
        (
            "shape",
            "step returned shape (3,) at sample 3; expected (2,), one torque per joint (N·m)",
        ),
        ("nan", "step returned a non-finite torque [nan, nan] at sample 3 (t = 0.003 s)"),
    ],
)
def test_faulty_plugin_fails_its_run_with_a_one_line_message(plugin_path, mode, message):
    config = BASE.with_(controller__name="faulty", controller__mode=mode)
    with pytest.raises(PluginError) as info:
        simulate(config)
    text = str(info.value)
    assert text == f"controller plugin 'faulty' (fccpin_testplugins:Faulty): {message}"


def test_faulty_run_does_not_stop_its_batch(plugin_path):
    modes = ["ok", "raise", "ok", "nan", "shape"]
    configs = [BASE.with_(controller__name="faulty", controller__mode=m) for m in modes]
    outcomes = simulate_batch(configs)
    alone = simulate(configs[0])
    for mode, outcome in zip(modes, outcomes, strict=True):
        if mode == "ok":
            assert np.array_equal(outcome.q, alone.q) and np.array_equal(outcome.u, alone.u)
        else:
            assert isinstance(outcome, PluginError) and "at sample 3" in str(outcome)


def test_unloadable_plugins_fail_only_their_runs(plugin_path):
    errors = plugin_errors()
    assert errors["missing"] == (
        "controller plugin 'missing' (fccpin_no_such_module:Law) failed to import: "
        "ModuleNotFoundError: No module named 'fccpin_no_such_module'"
    )
    assert errors["nodefault"] == (
        "controller plugin 'nodefault' (fccpin_testplugins:NoDefault): parameter 'gain' has "
        "no default and no tuning range"
    )
    for name in ("missing", "nodefault"):
        with pytest.raises(PluginError) as info:
            simulate(BASE.with_(controller__name=name))
        assert str(info.value) == errors[name]


def test_session_with_two_spawned_workers_loads_the_plugins(plugin_path):
    """Spawned workers inherit sys.path and discover the entry points themselves."""
    configs = [
        BASE.with_(controller__name="pypd"),
        BASE.with_(controller__name="jpd"),
        BASE.with_(controller__name="faulty", controller__mode="nan"),
        BASE.with_(controller__name="missing"),
        BASE.with_(controller__name="tdc"),
    ]
    inline = Session(workers=1).run(configs)
    with Session(2) as session:
        local = session.run(configs, batch_size=1)
    assert [o.status for o in local] == ["ok", "ok", "error", "error", "ok"]
    # the same metrics and messages in this process and in the workers
    assert [(o.metrics, o.error) for o in local] == [(o.metrics, o.error) for o in inline]
    assert local[2].error.endswith("a non-finite torque [nan, nan] at sample 3 (t = 0.003 s)")
    assert local[3].error == plugin_errors()["missing"]
    # a PD with the plugin's defaults: its metrics equal those of the compiled one
    np.testing.assert_allclose(local[0].metrics.RMS, local[1].metrics.RMS, rtol=1e-9)
