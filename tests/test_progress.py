"""Long work says how long: the cost model, the estimate line, the bar, ``--quiet``.

No wall-clock threshold anywhere: the estimate's scaling is checked as ratios at one
fixed calibration (``aba_seconds`` replaced by a constant where two estimates are
compared), the line and the bar by what is printed.
"""

import fcntl
import io
import os
import pty
import select
import struct
import subprocess
import sys
import termios

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fcc_pin.runs.estimate as estimate_module
from fcc_pin import progress
from fcc_pin.cli import main
from fcc_pin.config import config_to_dict, load_config
from fcc_pin.errors import FccPinError
from fcc_pin.loop.memory import physical_memory_bytes
from fcc_pin.runs.estimate import estimate_seconds
from fcc_pin.runs.plan import default_batch_size

FLOOR = 1e-6
"""A fixed ``aba`` time (s) for ratio tests."""


def sim(duration=20.0, substeps=10, integrator="sticking", period=1e-3):
    return {"sim": {"duration": duration, "substeps": substeps, "period": period},
            "plant": {"integrator": integrator}}  # fmt: skip


@pytest.fixture
def enabled():
    stream = io.StringIO()
    progress.configure(True, stream)
    yield stream
    progress.configure(False)


@pytest.fixture
def fixed_floor(monkeypatch):
    """A fixed ``aba`` time and a quiet machine: a whole core each, every load average 0."""
    monkeypatch.setattr(estimate_module, "aba_seconds", lambda model: FLOOR)
    monkeypatch.setattr(estimate_module, "share_now", lambda model: 1.0)
    monkeypatch.setattr(progress.os, "getloadavg", lambda: (0.0, 0.0, 0.0))


# ------------------------------------------------------------------------- the cost model


@settings(max_examples=30, deadline=None)
@given(factor=st.floats(0.01, 1e4), substeps=st.integers(1, 200),
       integrator=st.sampled_from(sorted(progress.INTEGRATOR_COST)))  # fmt: skip
def test_the_estimate_is_proportional_to_the_duration(factor, substeps, integrator):
    one = progress.seconds_of(sim(20.0, substeps, integrator), FLOOR)
    scaled = progress.seconds_of(sim(20.0 * factor, substeps, integrator), FLOOR)
    assert scaled == pytest.approx(factor * one, rel=1e-12)


@pytest.mark.parametrize("integrator", sorted(progress.INTEGRATOR_COST))
def test_sub_steps_add_their_integrator_cost_over_a_fixed_period_overhead(integrator):
    c = progress.INTEGRATOR_COST[integrator]
    t10, t50 = (progress.seconds_of(sim(substeps=s, integrator=integrator), FLOOR)
                for s in (10, 50))  # fmt: skip
    assert t50 / t10 == pytest.approx((progress.PERIOD_OVERHEAD + 50 * c)
                                      / (progress.PERIOD_OVERHEAD + 10 * c), rel=1e-12)  # fmt: skip
    periods = 20.0 / 1e-3
    assert t10 == pytest.approx(periods * (2.0 + 10 * c) * progress.ABA_PER_UNIT * FLOOR)


def test_integrators_rank_as_measured_and_the_floor_scales_everything():
    euler, rk4, sticking = (progress.seconds_of(sim(integrator=i), FLOOR)
                            for i in ("semi-implicit-euler", "rk4", "sticking"))  # fmt: skip
    assert rk4 / euler == pytest.approx((2 + 5.0 * 10) / 12.0)
    assert sticking / euler == pytest.approx((2 + 0.7 * 10) / 12.0)
    # A machine 3× slower (a 3× slower aba) gets a 3× longer estimate.
    assert progress.seconds_of(sim(), 3 * FLOOR) == pytest.approx(3 * sticking)


def test_batches_are_cheaper_per_run_and_workers_share_them():
    runs = [sim(integrator="semi-implicit-euler")] * 8
    alone = progress.seconds_of(runs[0], FLOOR)
    assert progress.many_seconds(runs, FLOOR, 1) == pytest.approx(8 * 0.32 * alone)
    assert progress.many_seconds(runs, FLOOR, 2) == pytest.approx(4 * 0.32 * alone)
    assert progress.many_seconds(runs, FLOOR, 2, batched=False) == pytest.approx(4 * alone)
    # Never below the longest run, which one worker does alone.
    mixed = [sim(duration=1000.0), sim(duration=1.0)]
    longest = progress.seconds_of(mixed[0], FLOOR, batched=True)
    assert progress.many_seconds(mixed, FLOOR, 2) == pytest.approx(longest)
    assert progress.many_seconds([], FLOOR, 2) == 0.0
    assert progress.run_cost({"sim": {"period": 0.0}}) == 0.0


def test_typed_configs_are_priced_with_the_same_model(fixed_floor):
    base = load_config(None, [])
    one = estimate_seconds([base])
    assert one == pytest.approx(progress.seconds_of(config_to_dict(base), FLOOR))
    long = base.with_(sim__duration=200.0, sim__substeps=20)
    assert estimate_seconds([long]) / one == pytest.approx(10 * (2 + 0.7 * 20) / (2 + 0.7 * 10))
    # 64 equal runs: the session's batches (4 per worker) step in lockstep, the per-run
    # factor f + (1 − f) / size of the batch; the workers share them.
    cores = min(2, os.cpu_count() or 1)
    for workers, size in ((1, 16), (2, 8)):
        assert default_batch_size(64, workers) == size
        batched = 64 * progress.batch_factor("sticking", size) * one
        start = progress.WORKER_START if workers > 1 else 0.0  # one worker: in-process
        expected = start + batched / min(workers, cores)
        assert estimate_seconds([base] * 64, workers=workers) == pytest.approx(expected)
        # Work after the runs (reproduce's figures, in aba calls) is one process's.
        assert estimate_seconds([base] * 64, workers=workers, extra_aba=1e6) == pytest.approx(
            expected + 1e6 * FLOOR
        )
        # Kept results cost KEPT_ABA per control period and run, shared by the workers.
        kept = 64 * 20_000 * estimate_module.KEPT_ABA * FLOOR / min(workers, cores)
        assert estimate_seconds([base] * 64, workers=workers, kept=True) == pytest.approx(
            expected + kept
        )
    assert estimate_seconds([base], extra_aba=1e6) == pytest.approx(one + 1e6 * FLOOR)


def test_a_batch_spreads_a_fixed_part_over_its_runs():
    for integrator, f in progress.BATCH_FACTOR.items():
        assert progress.batch_factor(integrator, 1) == 1.0  # alone
        for size in (2, 8, 64):
            assert progress.batch_factor(integrator, size) == pytest.approx(f + (1 - f) / size)
        assert progress.batch_factor(integrator, 10**9) == pytest.approx(f)


def test_the_calibration_times_real_aba_calls(paper_robot):
    seconds = progress.aba_seconds(paper_robot.model)
    assert 0.0 < seconds < 1.0  # one call of a 2-DoF ABA: a finite, positive time
    share = progress.share_now(paper_robot.model, window=0.01)
    assert 0.0 < share <= 1.0  # CPU time over wall time, clipped to one core


@pytest.mark.parametrize("cores", [1, 2, 8])
@pytest.mark.parametrize("busy", [0, 1, 3, 10])
def test_a_busy_machine_shares_its_cores(cores, busy):
    """B other busy processes on C cores: each of B + n runnable gets C / (B + n)."""
    alone = min(1.0, cores / (busy + 1))  # what share_now measures for one process
    for n in (1, 2, 4):
        expected = min(1.0, cores / (busy + n))
        if alone < 0.95:  # B is read off the measured share
            assert progress.cpu_share(n, alone, cores=cores) == pytest.approx(expected)
        # a whole core alone (B ≤ C − 1): B is the load average, at most C − 1
        assert progress.cpu_share(n, 1.0, load=busy, cores=cores) == pytest.approx(
            min(1.0, cores / (min(cores - 1, busy) + n))
        )


def test_the_estimate_is_divided_by_the_share_of_a_core(fixed_floor, monkeypatch):
    base = load_config(None, [])
    quiet = estimate_seconds([base])
    monkeypatch.setattr(estimate_module, "share_now", lambda model: 0.4)
    assert estimate_seconds([base]) == pytest.approx(quiet / 0.4)
    # Two workers with B = C / 0.4 − 1 other busy processes: C / (B + 2) of a core each.
    cores = os.cpu_count() or 1
    parallel = min(2, cores)
    share = min(1.0, cores / (cores / 0.4 - 1 + parallel))
    batched = 64 * progress.batch_factor("sticking", default_batch_size(64, 2)) * quiet
    assert estimate_seconds([base] * 64, workers=2) == pytest.approx(
        (progress.WORKER_START + batched / parallel) / share
    )
    # A Dask cluster's threads run elsewhere: no share of this machine.
    assert estimate_seconds([base] * 64, workers=2, local=False) == pytest.approx(batched / 2)


@pytest.mark.parametrize(("seconds", "text"), [(8.24, "8.2 s"), (250.0, "4 min 10 s"),
                                               (3 * 3600 + 300, "3 h 05 min"),
                                               (1e7 * 0.045, "5.21 days")])  # fmt: skip
def test_durations_read_as_people_say_them(seconds, text):
    assert progress.format_duration(seconds) == text


# -------------------------------------------------------------------- line, bar, --quiet


def test_the_line_appears_only_for_long_work_and_only_when_enabled(enabled):
    assert not progress.announce("simulate", 9.9)
    progress.configure(True, enabled)  # a second command
    assert progress.announce("simulate", 3600.0)
    assert enabled.getvalue() == (
        "fcc-pin: simulate: about 1 h 00 min of wall time "
        "(estimated from this machine's speed; --quiet hides this)\n"
    )
    progress.configure(False)
    assert not progress.announce("simulate", 1e6)
    progress.message("hidden")
    assert enabled.getvalue().count("\n") == 1


def test_a_command_makes_one_estimate_the_first(enabled):
    """A stage inside a larger command (the studies inside reproduce) stays silent."""
    assert progress.pending()
    assert progress.announce("reproduce", 600.0)
    assert not progress.pending() and not progress.announce("studies", 300.0)
    progress.configure(True, enabled)  # the next command
    assert not progress.announce("simulate", 5.0)  # short: its estimate, not printed
    assert not progress.pending() and not progress.announce("inner", 50.0)
    assert enabled.getvalue().count("\n") == 1 and "reproduce" in enabled.getvalue()


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_bar_draws_only_on_a_terminal():
    tty = Terminal()
    progress.configure(True, tty)
    try:
        with progress.bar(4, unit="run", desc="sweep", initial=2) as update:
            assert update.shown
            update(1, 4)
            progress.message("a status line above the bar")
            update(4, 4)
    finally:
        progress.configure(False)
    text = tty.getvalue()
    assert "sweep" in text and "3/6" in text and "6/6" in text and "100%" in text
    assert "a status line above the bar\n" in text
    plain = io.StringIO()
    progress.configure(True, plain)
    try:
        with progress.bar(4) as update:
            update(4, 4)
    finally:
        progress.configure(False)
    assert not update.shown and plain.getvalue() == ""
    with progress.bar(4) as update:  # disabled (a library call): nothing, on any stream
        update(4, 4)
    assert not update.shown


def test_a_bar_of_unknown_size_opens_at_its_first_update_after_the_estimate():
    tty = Terminal()
    progress.configure(True, tty)
    try:
        with progress.bar(0, unit="run", desc="verdicts") as update:
            assert tty.getvalue() == ""  # nothing drawn before the size is known
            assert progress.announce("verdicts", 120.0)
            update(3, 12)
            progress.message("a status line")
            update(12, 12)
    finally:
        progress.configure(False)
    text = tty.getvalue()
    line = text.index("fcc-pin: verdicts: about 2 min 00 s")
    assert line == 0 and text.index("3/12") > line and "12/12" in text
    assert "a status line\n" in text


def test_simulate_reports_every_chunk_and_gives_the_same_bits(paper_robot):
    from fcc_pin import simulate

    config = load_config(None, ["sim.duration=10"])  # 10 000 periods: 3 chunks of 4096
    calls = []
    with_bar = simulate(config, robot=paper_robot, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(4096, 10_000), (8192, 10_000), (10_000, 10_000)]
    plain = simulate(config, robot=paper_robot)
    assert with_bar.q.tobytes() == plain.q.tobytes() and with_bar.u.tobytes() == plain.u.tobytes()


def _stopped(*_args, **_kwargs):
    raise FccPinError("stopped here by the test")


@pytest.mark.parametrize("quiet", [False, True])
def test_simulate_prints_the_estimate_first_and_quiet_silences_it(monkeypatch, capsys, quiet):
    import fcc_pin.loop.simulation as simulation

    monkeypatch.setattr(simulation, "simulate", _stopped)
    code = main(["simulate", "--set", "sim.duration=1e5", *(["--quiet"] if quiet else [])])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and err[-1] == "fcc-pin: error: stopped here by the test"
    if quiet:
        assert len(err) == 1
    else:
        assert len(err) == 2 and err[0].startswith("fcc-pin: simulate: about ")
    code = main(["simulate", "--set", "sim.duration=0.5"])  # ≪ 10 s: no line
    assert code == 2 and len(capsys.readouterr().err.splitlines()) == 1


def _cli(*args):
    return [sys.executable, "-c", "import sys; from fcc_pin.cli import main; sys.exit(main())",
            *args]  # fmt: skip


def test_a_run_of_days_prints_its_estimate_first_and_can_be_stopped_then():
    """The issue's case: ``simulate --set sim.duration=1e7`` said nothing for minutes."""
    proc = subprocess.Popen(_cli("simulate", "--set", "sim.duration=1e7"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        first = proc.stderr.readline()
    finally:
        proc.kill()
        proc.communicate()
    assert first.startswith("fcc-pin: simulate: about ") and " days of wall time" in first


def test_the_estimate_needs_no_kernel_import():
    """What a 1e7-s simulate does before its line loads neither numba nor SciPy.

    Those imports are most of a second; the line must come first (issue 22).
    """
    code = (
        "import sys\n"
        "from fcc_pin.cli import main\n"
        "from fcc_pin import progress\n"
        "progress.configure(True)\n"
        "from fcc_pin.config import load_config\n"
        "from fcc_pin.loop.memory import check_run_memory\n"
        "from fcc_pin.model.robot import load_robot_from_config\n"
        "from fcc_pin.runs.estimate import estimate_seconds\n"
        "config = load_config(None, ['sim.duration=1e7'])\n"
        "robot = load_robot_from_config(config.robot)\n"
        "check_run_memory(config, robot.n_joints)\n"
        "assert progress.announce('simulate', estimate_seconds([config], robot=robot))\n"
        "print(sorted(m for m in ('numba', 'scipy', 'llvmlite') if m in sys.modules))\n"
        "import fcc_pin\n"
        "fcc_pin.simulate, fcc_pin.CONTROLLERS\n"  # the lazy exports still resolve
        "print('numba' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split("\n")[:2] == ["[]", "True"]
    assert out.stderr.startswith("fcc-pin: simulate: about ")


def test_the_lazy_exports_are_the_modules_objects():
    import fcc_pin
    import fcc_pin.controllers as controllers
    import fcc_pin.runs as runs
    from fcc_pin.controllers.configs import CONFIGS
    from fcc_pin.controllers.registry import CONTROLLERS
    from fcc_pin.loop.simulation import simulate
    from fcc_pin.runs.session import Session

    assert fcc_pin.simulate is simulate and runs.Session is Session
    assert controllers.CONTROLLERS is CONTROLLERS and fcc_pin.CONTROLLERS is CONTROLLERS
    assert {name: spec.config for name, spec in CONTROLLERS.items()} == CONFIGS
    assert set(fcc_pin.__all__) <= set(dir(fcc_pin))
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        fcc_pin.nope  # noqa: B018


@pytest.mark.skipif(physical_memory_bytes() > 2**41, reason="a machine that could keep 1 TiB")
def test_a_run_refused_for_memory_says_only_that(capsys):
    code = main(["simulate", "--set", "sim.duration=1e7", "--set", "sim.log_every=1"])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("fcc-pin: error: sim.duration")


def _run_on_a_pty(*args):
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = subprocess.Popen(_cli(*args), stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        ready, _, _ = select.select([master], [], [], 120)
        if not ready:
            break
        try:
            data = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    proc.wait(timeout=120)
    return proc.returncode, b"".join(chunks).decode(errors="replace")


def test_simulate_draws_a_bar_on_a_terminal_and_not_elsewhere_nor_quiet():
    code, text = _run_on_a_pty("simulate", "--set", "sim.duration=9")
    assert code == 0 and "simulate" in text and "100%" in text and "9000/9000" in text
    code, text = _run_on_a_pty("simulate", "--set", "sim.duration=9", "--quiet")
    assert code == 0 and text == ""
    piped = subprocess.run(_cli("simulate", "--set", "sim.duration=9"), capture_output=True,
                           text=True, check=True)  # fmt: skip
    assert piped.stderr == ""


def test_runs_step_together_only_with_their_kind_inside_a_planned_batch(fixed_floor):
    from fcc_pin.config import RunConfig
    from fcc_pin.runs.estimate import LAW_ABA, stepping_sizes
    from fcc_pin.runs.plan import plan_batches

    base = RunConfig().with_(sim__duration=1.0)
    ideal = [base.with_(sim__seed=k) for k in range(4)]
    real = [base.with_(sim__seed=k, sensing__preset="realistic") for k in range(2)]
    loaded = [base.with_(plant__payload__mass=1.0, plant__payload__time=0.5)]
    datas = [config_to_dict(c) for c in ideal + real + loaded]
    batches = plan_batches(datas, 1, batch_size=64)
    assert len(batches) == 1  # one planned batch: same robot, length and controller
    # the engine steps the ideal, the realistic and the payload run as separate groups
    assert stepping_sizes(datas, batches) == [4, 4, 4, 4, 2, 2, 1]
    # a model-based law adds its per-period cost, shared by the workers like the rest
    one = estimate_seconds([base], workers=1)
    ctc = estimate_seconds([base.with_(controller__name="ctc-oracle")], workers=1)
    assert ctc - one == pytest.approx(1000 * LAW_ABA["ctc-oracle"] * FLOOR, rel=1e-9)
