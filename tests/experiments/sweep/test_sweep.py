"""``fcc-pin sweep``: specs, storage, resuming, figures (the runs: tests/runs/)."""

import csv
import io
import json
import math
import shutil

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fcc_pin.loop.batch as batch_module
from fcc_pin import compute_metrics, load_config, simulate
from fcc_pin.cli import main
from fcc_pin.config import replace
from fcc_pin.errors import ConfigError, SimulationDivergedError
from fcc_pin.experiments.sweep import ProgressBar, build_spec, expand, run_sweep
from fcc_pin.experiments.sweep.aggregate import sweep_findings
from fcc_pin.experiments.sweep.sampling import SampleRange, draw_columns, latin_hypercube
from fcc_pin.experiments.sweep.spec import parse_grid, split_values
from fcc_pin.report.sweep_figures import sweep_figure, write_sweep_figures
from fcc_pin.runs import RunOutcome

# A 2-D sweep: η × Coulomb level; η = 1e9 runs away within milliseconds (|q̇| > 10 rad/s).
BASE = ["sim.duration=1.5", "sim.max_velocity=10"]
GRID = ["controller.eta=100,2000,1e9", "plant.friction.fc=0,50"]
METRICS = ("RMS", "MAV", "Var", "max_u", "mean_du")


def sweep_argv(out, *extra, grid=GRID, base=BASE):
    argv = ["sweep", "--out", str(out)]
    for item in base:
        argv += ["--set", item]
    for item in grid:
        argv += ["--grid", item]
    return argv + list(extra)


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def without_timing(rows):
    return [{k: v for k, v in row.items() if k != "wall_time"} for row in rows]


# ----------------------------------------------------------------------------- spec


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@given(a=finite, b=finite, n=st.integers(1, 60))
def test_linear_grid_has_n_values_exact_ends_and_is_monotone(a, b, n):
    if n > 1 and a == b:
        with pytest.raises(ConfigError, match="expected a != b"):
            parse_grid(f"controller.eta={a!r}:{b!r}:{n}")
        return
    values = np.array(parse_grid(f"controller.eta={a!r}:{b!r}:{n}").values)
    assert values.shape == (n,)
    assert values[0] == a
    if n > 1:
        assert values[-1] == b
        steps = np.diff(values) * np.sign(b - a)
        assert np.all(steps >= 0)


@given(a=st.floats(1e-4, 1e6), b=st.floats(1e-4, 1e6), n=st.integers(2, 60))
def test_log_grid_has_n_values_exact_ends_and_constant_ratio(a, b, n):
    if a == b:
        return
    values = np.array(parse_grid(f"controller.eta=log:{a!r}:{b!r}:{n}").values)
    assert values.shape == (n,) and values[0] == a and values[-1] == b
    assert np.all(np.diff(values) * np.sign(b - a) >= 0)
    ratios = values[1:] / values[:-1]
    np.testing.assert_allclose(ratios, (b / a) ** (1 / (n - 1)), rtol=1e-9)


@settings(max_examples=50)
@given(
    n=st.integers(1, 80),
    seed=st.integers(0, 2**32 - 1),
    lo=st.floats(-100, 100),
    width=st.floats(0.01, 100),
)
def test_lhs_puts_one_sample_in_each_stratum_of_every_key(n, seed, lo, width):
    ranges = [
        SampleRange("controller.eta", lo, lo + width, False, ""),
        SampleRange("plant.friction.fc", 0.5, 0.5 + 3 * width, False, ""),
        SampleRange("controller.s_max", 1e-3, 10.0, True, ""),
    ]
    columns = draw_columns([], ranges, n, seed)
    for r in ranges:
        values = columns[r.key]
        assert values.shape == (n,)
        if r.log:
            unit = (np.log(values) - math.log(r.lo)) / (math.log(r.hi) - math.log(r.lo))
        else:
            unit = (values - r.lo) / (r.hi - r.lo)
        strata = np.floor(unit * n).astype(int)
        assert sorted(strata.tolist()) == list(range(n))
    again = draw_columns([], ranges, n, seed)
    assert all(np.array_equal(columns[k], again[k]) for k in columns)


def test_latin_hypercube_unit_strata_and_random_keys_are_seeded():
    rng = np.random.default_rng(7)
    unit = latin_hypercube(rng, 10)
    assert sorted(np.floor(unit * 10).astype(int).tolist()) == list(range(10))
    r = [SampleRange("controller.eta", 10.0, 20.0, False, "")]
    a, b = (
        draw_columns(r, [], 50, 1)["controller.eta"],
        draw_columns(r, [], 50, 1)["controller.eta"],
    )
    c = draw_columns(r, [], 50, 2)["controller.eta"]
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.all((a >= 10.0) & (a < 20.0))


def test_expand_crosses_grids_samples_and_seeds_first_key_slowest():
    base = load_config(None, [])
    spec = build_spec(
        base,
        grid=["controller.eta=1:3:3", "plant.integrator=rk4,sticking"],
        random=["plant.friction.fc=log:1:100"],
        samples=2,
        seeds=3,
    )
    points = expand(spec, base)
    assert len(points) == 3 * 2 * 2 * 3
    assert [p.values["controller.eta"] for p in points[:13]] == [1.0] * 12 + [2.0]
    assert [p.values["sim.seed"] for p in points[:4]] == [0, 1, 2, 0]
    assert points[5].config.plant.integrator == "rk4"
    assert points[6].config.plant.integrator == "sticking"
    assert points[0].config.sim.seed == 0 and points[1].config.sim.seed == 1
    fc = {p.values["plant.friction.fc"] for p in points}
    assert len(fc) == 2 and all(1.0 <= v < 100.0 for v in fc)
    assert [p.values for p in expand(spec, base)] == [p.values for p in points]


def test_grid_lists_read_toml_values_and_keep_vectors_whole():
    assert split_values("[1, 2],[3,4], 5") == ["[1, 2]", "[3,4]", "5"]
    assert parse_grid("plant.friction.fc=[1,2],[3,4]").values == ([1, 2], [3, 4])
    assert parse_grid("plant.integrator=rk4,sticking").values == ("rk4", "sticking")
    assert parse_grid("controller.eta=5").values == (5,)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"grid": ["controller.etaa=1,2"]}, "did you mean controller.eta?"),
        ({"grid": ["controller.eta=1:10:0"]}, "n = 0: expected n >= 1"),
        ({"grid": ["controller.eta=-1,2"]}, "controller.eta = -1.0: expected a value >= 0"),
        ({"grid": ["controller.eta=log:0:10:3"]}, "a log range needs a > 0"),
        ({"grid": ["sim.substeps=1:10:3"]}, "sim.substeps = 5.5: expected an integer"),
        ({"random": ["controller.eta=5:1"], "samples": 3}, "lo = 5, hi = 1: expected lo < hi"),
        ({"lhs": ["controller.eta=log:0:1"], "samples": 3}, "a log range needs lo > 0"),
        ({"random": ["sim.substeps=1:10"], "samples": 3}, "takes integers"),
        ({"random": ["controller.eta=1:10"]}, "need --samples N >= 1"),
        ({"grid": ["controller.eta=1,2"], "seeds": 0}, "--seeds = 0"),
        ({"grid": ["controller.eta=1,2", "controller.eta=3"]}, "more than one option"),
        ({}, "nothing to sweep"),
    ],
)
def test_bad_specs_are_one_line_config_errors_naming_the_key(options, message):
    with pytest.raises(ConfigError) as info:
        build_spec(load_config(None, []), **options)
    text = str(info.value)
    assert message in text and "\n" not in text


# ----------------------------------------------------------------------------- engine


def counting_simulate_batch(monkeypatch):
    calls = []
    original = batch_module.simulate_batch

    def counted(configs, **kwargs):
        calls.append(len(configs))
        if any(c.controller.eta == 777.0 for c in configs):
            raise RuntimeError("boom at eta 777")
        return original(configs, **kwargs)

    monkeypatch.setattr(batch_module, "simulate_batch", counted)
    return calls


def test_progress_bar_redraws_on_a_terminal_and_prints_lines_elsewhere():
    plain = io.StringIO()
    bar = ProgressBar(initial=2, stream=plain, interval=0.0)
    bar(1, 4)
    bar(4, 4)
    lines = plain.getvalue().splitlines()
    assert len(lines) == 2 and "3/6" in lines[0] and "6/6 (100 %)" in lines[1]
    assert "runs/min" in lines[0] and "ETA" in lines[0]

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    tty = Terminal()
    bar = ProgressBar(stream=tty)
    bar(1, 2)
    bar(2, 2)
    bar.close()
    assert tty.getvalue().count("\r") == 2 and tty.getvalue().endswith("\n")


# ----------------------------------------------------------------------------- command line


@pytest.mark.slow
def test_2d_cli_sweep_matches_simulate_marks_divergence_and_draws_a_heat_map(tmp_path, capsys):
    out = tmp_path / "eta-fc"
    assert main(sweep_argv(out, "--workers", "2")) == 0
    captured = capsys.readouterr()
    assert "6 points (4 ok, 2 diverged, 0 error); ran 6, 0 already done" in captured.out
    rows = read_csv(out / "sweep.csv")
    assert [(float(r["controller.eta"]), float(r["plant.friction.fc"])) for r in rows] == [
        (100, 0), (100, 50), (2000, 0), (2000, 50), (1e9, 0), (1e9, 50)
    ]  # fmt: skip
    base = load_config(None, BASE)
    for row in rows:
        config = replace(base, controller__eta=float(row["controller.eta"]),
                         plant__friction__fc=float(row["plant.friction.fc"]))  # fmt: skip
        if float(row["controller.eta"]) == 1e9:
            with pytest.raises(SimulationDivergedError) as info:
                simulate(config)
            assert row["status"] == "diverged" and row["RMS_j1"] == ""
            assert float(row["diverged_at"]) == info.value.time
            assert row["message"] == str(info.value)
            continue
        assert row["status"] == "ok" and row["message"] == ""
        # Bit for bit what the run gives alone, whatever shared its batch.
        reference = simulate(config)
        for name in METRICS:
            column = [float(row[f"{name}_j1"]), float(row[f"{name}_j2"])]
            assert column == getattr(compute_metrics(reference), name)
        assert int(row["saturation_j1"]) == int(reference.saturation_count[0])
    lines = (out / "results.jsonl").read_text().splitlines()
    assert sorted(json.loads(line)["index"] for line in lines) == list(range(6))
    header = json.loads((out / "sweep.json").read_text())
    assert header["spec"]["grid"][0]["values"] == [100, 2000, 1e9]
    figure = out / "figures" / "sweep_RMS.png"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in out.rglob(".*")]  # no temporary files left behind


def test_resume_runs_only_the_missing_points_and_ends_with_the_same_table(
    tmp_path, monkeypatch, capsys
):
    full = tmp_path / "full"
    assert main(sweep_argv(full, "--workers", "1")) == 0
    cut = tmp_path / "cut"
    shutil.copytree(full, cut)
    lines = (cut / "results.jsonl").read_bytes().splitlines(keepends=True)
    (cut / "results.jsonl").write_bytes(b"".join(lines[:2]) + lines[2][:40])  # killed mid-line
    (cut / "sweep.csv").unlink()
    calls = counting_simulate_batch(monkeypatch)
    capsys.readouterr()
    assert main(sweep_argv(cut, "--workers", "1", "--batch-size", "64")) == 0
    assert sum(calls) == 4
    assert "ran 4, 2 already done" in capsys.readouterr().out
    assert without_timing(read_csv(cut / "sweep.csv")) == without_timing(
        read_csv(full / "sweep.csv")
    )
    indices = [
        json.loads(line)["index"] for line in (cut / "results.jsonl").read_text().splitlines()
    ]
    assert sorted(indices) == list(range(6))
    calls.clear()
    assert main(sweep_argv(cut, "--workers", "1")) == 0
    assert calls == []


def test_another_sweep_in_the_directory_is_refused_unless_forced(tmp_path, capsys):
    out = tmp_path / "sweep"
    grid = ["controller.eta=100,2000"]
    assert main(sweep_argv(out, "--workers", "1", grid=grid)) == 0
    capsys.readouterr()
    before = (out / "results.jsonl").read_bytes()
    assert main(sweep_argv(out, "--workers", "1", grid=["controller.eta=100,3000"])) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "holds a different sweep" in err
    assert "controller.eta=100,2000" in err and "controller.eta=100,3000" in err
    assert main(sweep_argv(out, "--workers", "1", grid=grid, base=[*BASE, "sim.seed=3"])) == 2
    assert "base config sim.seed = 0 there, 3 here" in capsys.readouterr().err
    assert (out / "results.jsonl").read_bytes() == before
    assert main(sweep_argv(out, "--workers", "1", "--force", grid=["controller.eta=3000"])) == 0
    rows = read_csv(out / "sweep.csv")
    assert [r["controller.eta"] for r in rows] == ["3000"] and rows[0]["status"] == "ok"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            ["--grid", "controller.etaa=1,2"],
            "unknown key controller.etaa; did you mean controller.eta?",
        ),
        (["--grid", "controller.eta=1:10:0"], "n = 0: expected n >= 1 values"),
        (["--random", "controller.eta=5:1", "--samples", "4"], "expected lo < hi"),
        (["--grid", "controller.eta=1,2", "--scheduler", "localhost:8786"], "tcp://host:port"),
        (["--grid", "controller.eta=1,2", "--scheduler", "tcp://127.0.0.1:99999"], "tcp://host"),
        (["--grid", "controller.eta=1,2", "--metric", "rms"], "--metric 'rms'"),
        (["--grid", "controller.eta=1,2", "--workers", "0"], "--workers = 0"),
        (["--grid", "controller.eta=1,2", "--batch-size", "0"], "--batch-size = 0"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, extra, message):
    out = tmp_path / "never"
    assert main(["sweep", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fcc-pin: error: ") and err.count("\n") == 1 and message in err
    assert not out.exists()


# ----------------------------------------------------------------------------- figures


def test_heat_map_shows_the_mean_rms_and_masks_the_diverged_cells(tmp_path):
    base = load_config(None, BASE)
    spec = build_spec(base, grid=["controller.eta=100,1e9", "plant.friction.fc=0,50"])
    run = run_sweep(spec, base, tmp_path / "s", workers=1)
    figure = sweep_figure(sweep_findings(run, "RMS"))
    image = figure.axes[0].images[0].get_array()
    expected = [float(np.mean(run.outcomes[i].metrics.RMS)) for i in (0, 1)]
    assert image[0].tolist() == expected and image.mask[1].tolist() == [True, True]
    assert figure.axes[0].get_ylabel() == "controller.eta (1/s²)"
    assert figure.axes[0].get_xlabel() == "plant.friction.fc (N·m)"
    marks = figure.axes[0].collections[0].get_offsets()
    assert marks.tolist() == [[0.0, 1.0], [1.0, 1.0]]  # ✕ on both η = 1e9 cells


def test_seeds_are_averaged_and_a_point_is_unstable_if_any_seed_is(tmp_path):
    base = load_config(None, [*BASE, "sensing.noise.position=1e-4"])
    spec = build_spec(base, grid=["controller.eta=100,2000"], seeds=2)
    run = run_sweep(spec, base, tmp_path / "s", workers=1)
    assert [p.values["sim.seed"] for p in run.points] == [0, 1, 0, 1]
    rms = [run.outcomes[i].metrics.RMS[0] for i in range(4)]
    assert rms[0] != rms[1]  # the seed draws the noise
    data = sweep_findings(run, "RMS_j1")
    assert data.values == ((100,), (2000,)) and data.seeds == 2
    assert data.metric.tolist() == [np.mean(rms[:2]), np.mean(rms[2:])]
    assert data.unstable.tolist() == [False, False]
    run.outcomes[1] = RunOutcome(None, diverged_at=0.1, message="diverged")  # one seed only
    data = sweep_findings(run, "RMS_j1")
    assert data.unstable.tolist() == [True, False] and data.metric[0] == rms[0]
    lines = sweep_figure(sweep_findings(run, "RMS")).axes[0]
    assert len(lines.get_lines()) == 2  # one per joint
    assert lines.collections[0].get_offsets()[:, 0].tolist() == [100.0]
    paths = write_sweep_figures(sweep_findings(run, "RMS"), tmp_path / "figures")
    assert [p.name for p in paths] == ["sweep_RMS.png"] and paths[0].stat().st_size > 0


def test_samples_are_drawn_as_a_scatter_of_the_first_two_keys(tmp_path):
    base = load_config(None, ["sim.duration=1"])
    spec = build_spec(
        base,
        lhs=["controller.eta=log:100:1e4", "plant.friction.fc=0:50"],
        samples=4,
        sample_seed=5,
    )
    run = run_sweep(spec, base, tmp_path / "s", workers=1)
    axes = sweep_figure(sweep_findings(run, "MAV_max")).axes
    dots = axes[0].collections[0]
    expected = [[p.values["controller.eta"], p.values["plant.friction.fc"]] for p in run.points]
    assert dots.get_offsets().tolist() == expected
    worst = [max(run.outcomes[i].metrics.MAV) for i in range(4)]
    assert dots.get_array().tolist() == worst
    assert axes[0].get_xscale() == "log" and "worst joint" in axes[1].get_ylabel()


def test_a_point_held_only_by_saturation_is_marked_unstable(tmp_path):
    # η far past the onset (≈ 1.2e4): the run stays finite but clips the torque inside
    # the metrics window — the studies' instability, marked even though it finished.
    base = load_config(None, BASE)
    spec = build_spec(base, grid=["controller.eta=100,5e4"])
    run = run_sweep(spec, base, tmp_path / "s", workers=1)
    calm, wild = run.outcomes[0], run.outcomes[1]
    assert calm.status == wild.status == "ok"
    assert sum(calm.window_saturation) == 0 and sum(wild.window_saturation) > 0
    assert sweep_findings(run, "RMS").unstable.tolist() == [False, True]
