"""The streaming controller API: one implementation for anyone's loop and for simulate."""

from __future__ import annotations

import hashlib
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import fcc_pin
from fcc_pin import ConfigError, load_config, make_controller, simulate
from fcc_pin.config import config_to_dict
from fcc_pin.loop.simulation import initial_state, make_plant, resolve_run

L = 1e-3
REFERENCE = Path(__file__).parents[1] / "data" / "simulate_reference.json"
VARIANTS = {
    "ideal": [],
    "fd": ["sensing.acceleration=finite-difference"],
    "noisy": ["sensing.noise.position=1e-5", "sensing.noise.velocity=1e-3", "sensing.delay=1",
              "sensing.acceleration_filter=50"],
}  # fmt: skip
BASE = ["plant.friction.fv=50", "plant.friction.fc=50", "controller.mbar=0.15"]
CASES = [(c, v, 1.0) for c in ("tdc", "fcc", "fls", "ivf", "ntsm", "ctc") for v in VARIANTS]
CASES += [("fcc", "noisy", 9.0), ("tdc", "ideal", 9.0)]  # 9 s: three chunks of the loop


def case_config(ctrl: str, variant: str, duration: float):  # noqa: ANN201
    overrides = [f"controller.name={ctrl}", f"sim.duration={duration}", *BASE, *VARIANTS[variant]]
    if ctrl == "ctc":  # no M̄
        overrides = [o for o in overrides if not o.startswith("controller.mbar")]
    if ctrl == "ntsm":  # NTSM's defaults at 8220c01 (since retuned: K2 = 100, ρ = 0.5)
        overrides += ["controller.K2=3000", "controller.rho=0.9"]
    return load_config(None, overrides)


def digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype=np.float64).tobytes()).hexdigest()[:16]


def case_digests(ctrl: str, variant: str, duration: float) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = simulate(case_config(ctrl, variant, duration))
    return {"u": digest(r.u), "q": digest(r.q), "u_last": r.u[-1].tolist(),
            **{f"trace_{k}": digest(v) for k, v in r.traces.items()}}  # fmt: skip


@pytest.mark.parametrize("ctrl, variant, duration", CASES)
def test_simulate_is_bit_for_bit_what_it_was_before_the_streaming_api(ctrl, variant, duration):
    # tests/data/simulate_reference.json was written by this file's __main__ at commit
    # 8220c01, before the controllers became streaming objects and the loop ran in chunks.
    expected = json.loads(REFERENCE.read_text())[f"{ctrl}/{variant}/{duration:g}"]
    got = case_digests(ctrl, variant, duration)
    assert got["u_last"] == expected["u_last"]
    assert got == expected


def controller_keys(config) -> dict:  # noqa: ANN001
    keys = config_to_dict(config.controller)
    keys.pop("name")
    return keys


def hand_loop(config, robot, *, give_acceleration: bool, clip: bool = False):  # noqa: ANN001, ANN201
    """A plain Python loop: our plant, the controller through step() only."""
    run = resolve_run(config, robot)
    config, trajectory = run.result_config, run.trajectory
    plant = make_plant(config, robot, run.friction)
    n, steps = robot.n_joints, config.n_steps
    q_des, dq_des, ddq_des = trajectory.evaluate(np.arange(steps) * L)
    plant.reset(*initial_state(config.initial, q_des[0], dq_des[0]))
    keys = controller_keys(config)
    ctrl = make_controller(config.controller.name, n, L, model=robot.model, **keys)
    limit = robot.effort_limit
    us, qs = np.empty((steps, n)), np.empty((steps, n))
    for k in range(steps):
        qs[k] = plant.q
        ddq = plant.acceleration if give_acceleration else None
        u = ctrl.step(plant.q, plant.dq, q_des[k], dq_des[k], ddq_des[k], ddq=ddq)
        if clip:
            u = np.clip(u, -limit, limit)
            ctrl.applied(u)
        us[k] = u
        plant.advance(u)
    return us, qs, ctrl


@pytest.mark.parametrize("name", ["tdc", "fcc", "fls", "ivf", "ntsm", "ctc"])
@pytest.mark.parametrize("acceleration", ["ideal", "finite-difference"])
def test_a_hand_written_loop_through_step_reproduces_simulate_bit_for_bit(
    paper_robot, name, acceleration
):
    overrides = [f"controller.name={name}", "sim.duration=0.5", *BASE[:2],
                 f"sensing.acceleration={acceleration}"]  # fmt: skip
    if name != "ctc":
        overrides.append("controller.mbar=0.15")
    config = load_config(None, overrides)
    result = simulate(config, robot=paper_robot)
    us, qs, ctrl = hand_loop(config, paper_robot, give_acceleration=acceleration == "ideal")
    np.testing.assert_array_equal(us, result.u)
    np.testing.assert_array_equal(qs, result.q)
    assert ctrl.state() == result.controller_state
    for key, trace in ctrl.traces().items():  # the default log keeps the last sample
        np.testing.assert_array_equal(trace[-1], result.traces[key][-1])


def test_applied_torque_reaches_tde_as_in_simulate_under_saturation(paper_robot):
    # M̄ = 5 drives TDC into its effort limit often; the caller clips and reports it.
    config = load_config(None, ["controller.name=tdc", "controller.mbar=5", "sim.duration=0.3"])
    with pytest.warns(fcc_pin.FccPinWarning):
        result = simulate(config, robot=paper_robot)
    assert (result.u != result.u_cmd).sum() > 50
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        us, qs, _ = hand_loop(config, paper_robot, give_acceleration=True, clip=True)
    np.testing.assert_array_equal(us, result.u)
    np.testing.assert_array_equal(qs, result.q)


def test_applied_shifts_the_next_tdc_command_by_the_clipped_amount():
    ctrl = make_controller("tdc", 2, L, mbar=0.15)
    x = [np.array([0.1, -0.2]), np.array([0.3, 0.1]), np.zeros(2), np.zeros(2), np.zeros(2)]
    u0 = ctrl.step(*x)
    free = ctrl.step(*x, ddq=np.zeros(2))
    ctrl.reset()
    assert np.array_equal(ctrl.step(*x), u0)
    ctrl.applied(u0 - 1.0)
    clipped = ctrl.step(*x, ddq=np.zeros(2))
    np.testing.assert_allclose(free - clipped, 1.0, rtol=0, atol=1e-12)  # Ĥ = u_{k−1} − M̄q̈


def test_reset_restarts_the_same_sequence_and_simulate_resets_a_given_controller(paper_robot):
    rng = np.random.default_rng(1)
    samples = [tuple(rng.normal(size=2) for _ in range(5)) for _ in range(50)]
    ctrl = make_controller("fcc", 2, L, mbar=0.15, eta=2000)
    first = np.array([ctrl.step(*s) for s in samples])
    assert ctrl.samples == 50 and np.abs(ctrl.theta).max() > 0
    ctrl.reset()
    assert ctrl.samples == 0 and np.all(ctrl.theta == 0)
    np.testing.assert_array_equal(np.array([ctrl.step(*s) for s in samples]), first)
    config = load_config(None, ["sim.duration=0.2", "controller.mbar=0.15"])
    own = simulate(config, robot=paper_robot)
    given = simulate(config, robot=paper_robot, controller=ctrl)  # used, hence reset first
    np.testing.assert_array_equal(given.u, own.u)


def test_ring_log_keeps_the_last_samples_of_f_s_and_theta_in_order():
    rng = np.random.default_rng(2)
    samples = [tuple(rng.normal(size=3) for _ in range(5)) for _ in range(25)]
    full = make_controller("fcc", 3, L, mbar=0.15)
    full.enable_log(100, theta=True)
    ring = make_controller("fcc", 3, L, mbar=0.15)
    ring.enable_log(10, theta=True)
    thetas = []
    for s in samples:
        full.step(*s)
        ring.step(*s)
        thetas.append(ring.theta.copy())
    f, r = full.traces(), ring.traces()
    assert f["f"].shape == (25, 3) and r["s"].shape == (10, 3)
    assert r["theta"].shape == (10, 3, 5)
    for key in ("f", "s", "theta"):
        np.testing.assert_array_equal(r[key], f[key][-10:])
    np.testing.assert_array_equal(r["theta"][-1], thetas[-1])
    ring.enable_log(0)
    ring.step(*samples[0])
    assert ring.traces()["f"].shape == (0, 3)


def test_step_writes_into_out_and_never_hands_out_its_memory():
    ctrl = make_controller("tdc", 2, L, mbar=0.15)
    x = [np.ones(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)]
    u = ctrl.step(*x)
    u[:] = 1e9  # the caller scribbling on the result does not reach TDE
    out = np.empty(2)
    again = ctrl.step(*x, out=out)
    assert again is out and np.all(np.abs(out) < 1e3)


@pytest.mark.parametrize("call, message", [
    (lambda: make_controller("fcc", 2, L, mbar=0.15, etaa=3), "unknown key controller.etaa"),
    (lambda: make_controller("fcc", 2, L, mbar=0.15, eta=-1), "controller.eta = -1"),
    (lambda: make_controller("fc", 2, L, mbar=0.15), 'controller.name = "fc"'),
    (lambda: make_controller("fcc", 2, L), 'controller.mbar = "auto"'),
    (lambda: make_controller("fcc", 0, L, mbar=0.15), "n_joints = 0"),
    (lambda: make_controller("fcc", 2, -1.0, mbar=0.15), "period = -1.0"),
    (lambda: make_controller("fcc", 2, L, mbar=[0.1, 0.2, 0.3]), "controller.mbar"),
    (lambda: make_controller("ctc", 2, L), "model-based"),
    (lambda: make_controller("tdc", 2, L, mbar=0.15).step(*[np.zeros(3)] * 5), "q has shape (3,)"),
    (lambda: make_controller("tdc", 2, L, mbar=0.15).step(*[np.zeros(2)] * 5, ddq=np.zeros(1)),
     "ddq has shape (1,)"),
    (lambda: make_controller("tdc", 2, L, mbar=0.15).applied(np.zeros(3)), "u has shape (3,)"),
])  # fmt: skip
def test_bad_streaming_input_is_one_clear_config_error(call, message):
    with pytest.raises(ConfigError) as info:
        call()
    assert message in str(info.value) and "\n" not in str(info.value)


if __name__ == "__main__":  # regenerate the reference (only on purpose: it pins the numerics)
    table = {f"{c}/{v}/{d:g}": case_digests(c, v, d) for c, v, d in CASES}
    REFERENCE.write_text(json.dumps(table, indent=1) + "\n")
    print(f"wrote {len(table)} cases to {REFERENCE}", file=sys.stderr)
