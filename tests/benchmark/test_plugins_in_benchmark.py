"""A third-party controller in the benchmark, through a real entry point.

The plugin package is a module plus its ``.dist-info`` (``entry_points.txt`` in group
``fcc_pin.controllers``) in a temporary directory on ``sys.path``, discovered by
:mod:`importlib.metadata` exactly as an installed package would be.
"""

from __future__ import annotations

import csv
import json
import textwrap

import numpy as np
import pytest

import fcc_pin
from fcc_pin.benchmark import select
from fcc_pin.benchmark.axes import controller_names
from fcc_pin.benchmark.tune import draws, search_space
from fcc_pin.cli import main
from fcc_pin.config import config_from_dict
from fcc_pin.controllers import CONTROLLERS, plugin_errors, reload_plugins
from fcc_pin.errors import FccPinWarning
from fcc_pin.experiments.tuning.space import stage_sizes
from fcc_pin.runs import compute_metrics

SOURCE = textwrap.dedent('''
    """Benchmark test plugins: a plain-Python PD and one that raises."""


    class BenchPD:
        """Plain-Python joint PD: u = kp (q_d - q) + kd (dq_d - dq)."""

        tuning = {"kp": ("log", 100.0, 3000.0)}

        def __init__(self, n_joints, period, kp=400.0, kd=40.0):
            self.kp, self.kd = kp, kd

        def step(self, q, dq, q_des, dq_des, ddq_des):
            return self.kp * (q_des - q) + self.kd * (dq_des - dq)


    class Broken:
        """Raises at its fifth sample."""

        def __init__(self, n_joints, period):
            self.k = 0

        def step(self, q, dq, q_des, dq_des, ddq_des):
            self.k += 1
            if self.k == 5:
                raise ValueError("lookup table empty")
            return 0.0 * q
''')

ENTRY_POINTS = """\
[fcc_pin.controllers]
benchpd = fccpin_benchplugins:BenchPD
broken = fccpin_benchplugins:Broken
fcc = fccpin_benchplugins:BenchPD
"""


@pytest.fixture(scope="module")
def plugins(tmp_path_factory, plugin_distribution):
    root = tmp_path_factory.mktemp("site")
    with plugin_distribution(root, "fccpin-benchplugins", {"fccpin_benchplugins": SOURCE},
                             ENTRY_POINTS):  # fmt: skip
        with pytest.warns(FccPinWarning, match="collides with the built-in controller 'fcc'"):
            reload_plugins()
        yield root


def test_plugins_join_the_default_suite_and_a_collision_is_refused(plugins):
    names = controller_names(False)
    assert {"benchpd", "broken"} <= set(names) and names.count("fcc") == 1
    assert set(select().controllers) >= {"benchpd", "broken", "ctc-oracle"}
    message = plugin_errors()["fcc"]
    assert "\n" not in message and message == (
        "controller plugin 'fcc' (fccpin_benchplugins:BenchPD) refused: the name collides "
        "with the built-in controller 'fcc'; rename its entry point"
    )
    assert CONTROLLERS["fcc"].origin == "" and CONTROLLERS["fcc"].controller.__name__ == "FCC"


def test_declared_range_is_searched_with_the_same_budget(plugins):
    (kp,) = search_space("benchpd")
    assert (kp.key, kp.lo, kp.hi, kp.log) == ("kp", 100.0, 3000.0, True)
    sets = draws("benchpd", 4)  # stage 1 of the protocol's search: ceil(4 / 2) sets
    assert sets[0] == {"kp": 400.0} and len(sets) == stage_sizes(4)[0] == len(draws("tdc", 4))
    assert all(100.0 <= s["kp"] <= 3000.0 for s in sets[1:])
    assert draws("broken", 4) == [{}]  # no declared ranges: its defaults only


@pytest.mark.slow
def test_plugin_rows_in_the_leaderboard_and_a_broken_one_fails_alone(plugins, tmp_path):
    out = tmp_path / "out"
    args = ["benchmark", "--quick", "--controllers", "tdc,benchpd,broken", "--arms",
            "paper-2dof", "--tasks", "sine", "--friction", "vc-high", "--sensing", "ideal",
            "--budget", "2",
            "--workers", "1", "--no-cache", "--out", str(out), "--quiet"]  # fmt: skip
    assert main(args) == 0
    board = {r["controller"]: r for r in csv.DictReader(open(out / "leaderboard.csv"))}
    assert set(board) == {"tdc", "benchpd", "broken"}
    assert board["broken"]["failures"] == "1" and board["broken"]["mean_rank"] == "3.0"
    assert board["benchpd"]["failures"] == "0" and board["tdc"]["failures"] == "0"
    runs = {r["labels"]["controller"]: r for r in map(json.loads, open(out / "results.jsonl"))}
    assert runs["broken"]["status"] == "error"
    assert runs["broken"]["error"] == (
        "controller plugin 'broken' (fccpin_benchplugins:Broken): step raised ValueError: "
        "lookup table empty at sample 4"
    )
    # the plugin's leaderboard number is its run, re-simulated from the resolved config
    mine = runs["benchpd"]
    config = config_from_dict(mine["config"])
    assert config.controller.name == "benchpd" and 100.0 <= config.controller.kp <= 3000.0
    rms = np.asarray(compute_metrics(fcc_pin.simulate(config)).RMS)
    assert mine["score"]["rms"] == pytest.approx(float(np.mean(rms)), rel=1e-12)
    tuning = json.loads((out / "tuning.json").read_text())["tuning"]["paper-2dof/ideal"]
    assert tuning["rows"]["benchpd"]["params"]["kp"] == config.controller.kp
