"""The batch engine: runs in lockstep give bit for bit what they give alone.

Every run of a batch makes the same Pinocchio calls and the same compiled kernel calls
as alone, on its own slice of the stacked arrays, so ``simulate_batch`` equals
``simulate`` exactly — whatever else shares the batch, its size or the threads — and
a diverging run stops at the same sample while the others go on.
"""

import warnings

import numpy as np
import pytest

import fcc_pin
from fcc_pin.errors import ConfigError, SimulationDivergedError
from fcc_pin.loop.batch import group_key, simulate_batch
from fcc_pin.loop.simulation import prepare_run

BASE = ["sim.duration=2", "plant.friction.fc=50", "plant.friction.fv=50"]


def cfg(*extra):
    return fcc_pin.load_config(None, [*BASE, *extra])


def assert_identical(a, b):
    for name in ("q", "dq", "u", "u_cmd", "q_des"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for name in a.traces:
        assert np.array_equal(a.traces[name], b.traces[name]), name
    assert a.controller_state == b.controller_state


VARIANTS = {
    "fcc-sticking": [],
    "fcc-semi": ["plant.integrator=semi-implicit-euler"],
    "tdc": ["controller.name=tdc"],
    "ntsm": ["controller.name=ntsm"],
    "ivf": ["controller.name=ivf"],
    "fls": ["controller.name=fls"],
    "ctc": ["controller.name=ctc"],
    "stribeck+cogging": ["plant.friction.fs=70", "plant.friction.cogging_amplitude=2"],
    "lugre-sticking": ["plant.friction.model=lugre"],
    "lugre-semi": ["plant.friction.model=lugre", "plant.integrator=semi-implicit-euler"],
    "finite-difference": ["sensing.acceleration=finite-difference"],
    "end-of-period": ["sensing.acceleration=end-of-period"],
    "realistic": ["sensing.noise.position=1e-6", "sensing.noise.velocity=1e-4",
                  "sensing.quantization=1048576", "sensing.delay=1",
                  "sensing.acceleration_filter=500"],  # fmt: skip
    "rk4": ["plant.integrator=rk4", "sim.duration=0.5"],
    "disturbance": ["plant.disturbance.kind=sine", "plant.disturbance.amplitude=5",
                    "plant.external_torque=[1.0, -2.0]"],  # fmt: skip
}


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_a_batched_run_is_bit_for_bit_the_run_alone(robot, name):
    extra = VARIANTS[name]
    configs = [cfg(*extra), cfg(*extra, "plant.friction.fc=20", "plant.friction.fv=10")]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batched = simulate_batch(configs, robot=robot)
        alone = [fcc_pin.simulate(c, robot=robot) for c in configs]
    for b, a in zip(batched, alone, strict=True):
        assert_identical(b, a)  # incl. the adapted θ / ∫e copied back from the batch
        assert np.array_equal(b.saturation_count, a.saturation_count)


def test_runs_of_one_batch_step_together(robot):
    configs = [cfg(f"controller.eta={eta}") for eta in (0, 1000, 3000)]
    configs.append(cfg("sensing.noise.position=1e-5", "sim.seed=3"))
    runs = [prepare_run(c, robot) for c in configs]
    keys = [group_key(r) for r in runs]
    assert keys[0] == keys[1] == keys[2] is not None  # numbers differ: one batch
    assert keys[3] != keys[0]  # another sensing kind: another batch
    payload = prepare_run(cfg("plant.payload.mass=0.5", "plant.payload.time=0.2"), robot)
    assert group_key(payload) is None  # it edits its own model: runs alone


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["sticking", "semi-implicit-euler", "rk4"])
def test_a_run_does_not_depend_on_its_batch_mates_size_or_threads(robot, integrator):
    target = cfg(f"plant.integrator={integrator}", "sim.duration=0.5", "controller.eta=1500",
                 "sensing.noise.position=1e-6", "sensing.delay=1")  # fmt: skip
    mates = [
        cfg(f"plant.integrator={integrator}", "sim.duration=0.5", "controller.eta=800",
            "sensing.noise.position=2e-6", "sensing.delay=3", "sim.seed=7"),
        cfg(f"plant.integrator={integrator}", "sim.duration=0.5", "controller.eta=1e9",
            "sensing.noise.position=1e-6", "sensing.delay=2"),
    ]
    alone = simulate_batch([target], robot=robot)[0]
    crowded = simulate_batch([mates[0], target, mates[1]], robot=robot)
    threaded = simulate_batch([target, *mates], robot=robot, threads=2)
    assert_identical(alone, crowded[1])
    assert_identical(alone, threaded[0])


def test_a_diverging_run_stops_where_it_stops_alone_and_the_others_go_on(robot):
    # A speed bound at 90 % of the run's top speed makes it "run away" where it first
    # passes that speed.
    rest = ("initial.mode=rest", "trajectory.amplitude=[2, 1]")
    top = 0.9 * float(np.abs(fcc_pin.simulate(cfg(*rest), robot=robot).dq).max())
    configs = [cfg(), cfg(*rest, f"sim.max_velocity={top!r}"), cfg(*rest, "controller.k1=5")]
    outcomes = simulate_batch(configs, robot=robot)
    with pytest.raises(SimulationDivergedError) as alone:
        fcc_pin.simulate(configs[1], robot=robot)
    diverged = outcomes[1]
    assert isinstance(diverged, SimulationDivergedError)
    assert diverged.time == pytest.approx(alone.value.time, abs=1e-12)
    assert diverged.joint == alone.value.joint
    assert str(diverged) == str(alone.value)
    for i in (0, 2):
        assert_identical(outcomes[i], fcc_pin.simulate(configs[i], robot=robot))


def test_bad_configs_come_back_as_errors_in_place(robot):
    good = cfg()
    bad = cfg("controller.mbar=[0.1, 0.2, 0.3]")  # three values for two joints
    outcomes = simulate_batch([good, bad, good], robot=robot)
    assert isinstance(outcomes[1], ConfigError)
    assert "controller.mbar" in str(outcomes[1])
    assert_identical(outcomes[0], outcomes[2])


@pytest.mark.mujoco  # one of the runs is on plant.engine = mujoco
def test_runs_without_a_batched_path_are_bit_for_bit_the_single_run(robot):
    configs = [
        cfg("plant.payload.mass=0.5", "plant.payload.time=0.2", "sim.duration=0.5"),
        cfg("plant.engine=mujoco", "sim.duration=0.5"),
    ]
    outcomes = simulate_batch(configs, robot=robot)
    for outcome, config in zip(outcomes, configs, strict=True):
        assert_identical(outcome, fcc_pin.simulate(config, robot=robot))
