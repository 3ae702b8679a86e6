"""Structure and arithmetic of the convergence study (quick mode, in this process).

No physical agreement numbers are asserted here: whether the integrators converge is
the simulator's business (and its tests'); this file checks that the study's table,
converged value, spreads and checks are computed consistently from its own runs.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import pytest

from fcc_pin.config import RunConfig, config_hash, config_to_dict, load_config
from fcc_pin.experiments.studies import (
    STUDY_KEYS,
    Study,
    convergence,
    run_studies,
    study_configs,
)
from fcc_pin.experiments.studies.common import study_base
from fcc_pin.experiments.studies.convergence import (
    AGREE_TOL,
    COLUMNS,
    DEFAULT_TOL,
    INTEGRATORS,
    REFERENCE,
    STICKING_TOL,
    SUBSTEPS,
    SUBSTEPS_QUICK,
)
from fcc_pin.experiments.studies.runner import Runner
from fcc_pin.runs import Session, run_cost

VAR = ("Var j1 (rad²)", "Var j2 (rad²)")
REL = ("(Var−Var*)/Var* j1 (%)", "(Var−Var*)/Var* j2 (%)")


@pytest.fixture(scope="module")
def base() -> RunConfig:
    return load_config(None, [])


@pytest.fixture(scope="module")
def study(base: RunConfig) -> Study:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the explicit integrators warn about sgn(0)
        studies = run_studies(base, session=Session(workers=1), quick=True, studies=["convergence"])
    assert list(studies.studies) == ["convergence"]
    assert studies.n_runs == len(studies.studies["convergence"].rows)
    # reproduce --studies prices exactly these runs in its estimate, before running them
    planned = study_configs(base, quick=True, studies=["convergence"])
    assert len(planned) == studies.n_runs and len({config_hash(c) for c in planned}) == len(planned)
    return studies.studies["convergence"]


def _by(study: Study) -> dict[tuple[str, str, str, int], dict]:
    return {(r["controller"], r["scenario"], r["integrator"], r["substeps"]): r for r in study.rows}


def test_convergence_is_a_default_study() -> None:
    assert "convergence" in STUDY_KEYS
    with pytest.raises(ValueError, match="unknown studies"):
        run_studies(session=Session(workers=1), studies=["nope"])


def test_plan_of_the_full_study_adds_the_base_substeps() -> None:
    base = study_base(load_config(None, ["plant.integrator=rk4", "sim.substeps=7"]), quick=False)
    runner = Runner()
    plan = convergence.plan(runner, base, quick=False)
    assert plan["substeps"]["rk4"] == sorted([*SUBSTEPS, 7])
    assert plan["substeps"]["sticking"] == list(SUBSTEPS)
    per_group = sum(len(v) for v in plan["substeps"].values())
    assert len(runner.jobs) == len(plan["runs"]) == 2 * 2 * per_group
    longest = max(runner.jobs.values(), key=lambda c: run_cost(config_to_dict(c)))
    assert (longest.plant.integrator, longest.sim.substeps) == ("rk4", 100)
    assert longest.sim.duration == 20.0


@pytest.mark.slow
def test_quick_table_structure(study: Study, base: RunConfig) -> None:
    assert study.key == "convergence" and study.columns == COLUMNS
    expect = {("tdc", "normal", i, n) for i in INTEGRATORS for n in SUBSTEPS_QUICK}
    expect.add(("tdc", "normal", base.plant.integrator, base.sim.substeps))  # if off the grid
    assert len(study.rows) == len(expect) and set(_by(study)) == expect
    for row in study.rows:
        assert set(row) == set(COLUMNS)
        assert row["h (µs)"] == pytest.approx(1e6 * base.sim.period / row["substeps"])
    assert study.data["controllers"] == ["tdc"] and study.data["scenarios"] == ["normal"]


@pytest.mark.slow
def test_converged_value_is_the_sticking_100_row(study: Study) -> None:
    ref = _by(study)[("tdc", "normal", *REFERENCE)]
    assert REFERENCE == ("sticking", 100)
    assert "converged value" in ref["note"]
    assert study.data["converged"]["tdc/normal"] == [ref[k] for k in VAR]
    assert all(ref[k] == pytest.approx(0.0, abs=1e-12) for k in REL)
    notes = [r for r in study.rows if "converged value" in r["note"]]
    assert notes == [ref]


@pytest.mark.slow
def test_relative_distances_recomputed_from_the_table(study: Study) -> None:
    ref = _by(study)[("tdc", "normal", *REFERENCE)]
    for row in study.rows:
        for var, rel in zip(VAR, REL, strict=True):
            if not math.isfinite(row[var]):
                assert not math.isfinite(row[rel])
                continue
            expect = 100.0 * (row[var] - ref[var]) / ref[var]
            assert row[rel] == pytest.approx(expect, rel=1e-12, abs=1e-12)


@pytest.mark.slow
def test_spread_and_checks_agree_with_the_table(study: Study, base: RunConfig) -> None:
    by = _by(study)
    at_ref = [by[("tdc", "normal", i, REFERENCE[1])] for i in INTEGRATORS]
    spread = [100.0 * (max(r[k] for r in at_ref) / min(r[k] for r in at_ref) - 1) for k in VAR]
    assert study.data["spread_at_reference_pct"]["tdc/normal"] == pytest.approx(spread)
    assert study.checks["integrators_agree_at_100"] is all(s <= 100 * AGREE_TOL for s in spread)

    own = by[("tdc", "normal", base.plant.integrator, base.sim.substeps)]
    assert "base config" in own["note"]
    within = all(abs(own[k]) <= 100 * DEFAULT_TOL for k in REL)
    assert study.checks["default_within_10pct"] is within

    ten = by[("tdc", "normal", "sticking", 10)]
    change = [abs(ten[v] - by[("tdc", "normal", *REFERENCE)][v]) for v in VAR]
    converged = [by[("tdc", "normal", *REFERENCE)][v] for v in VAR]
    small = all(c / r < STICKING_TOL for c, r in zip(change, converged, strict=True))
    assert study.checks["sticking_converged_10_to_100"] is small

    assert set(study.checks) == {
        "integrators_agree_at_100",
        "default_within_10pct",
        "sticking_converged_10_to_100",
    }


@pytest.mark.slow
def test_findings_state_the_checks(study: Study) -> None:
    text = " ".join(study.findings)
    answers = {True: "yes", False: "no", None: "not testable"}
    agree, default, sticking = study.findings[:3]
    assert agree.startswith("At 100 sub-steps the 3 integrators agree within 5 %")
    assert f": {answers[study.checks['integrators_agree_at_100']]} (" in agree
    assert default.endswith(f": {answers[study.checks['default_within_10pct']]}.")
    assert sticking.endswith(f": {answers[study.checks['sticking_converged_10_to_100']]}.")
    assert "tdc/normal" in text


@pytest.mark.slow
def test_figure_and_json(study: Study, tmp_path: Path) -> None:
    from fcc_pin.report.figures import save_figure
    from fcc_pin.report.study_figures import study_figure

    fig = study_figure(study)
    assert fig is not None
    panels = [ax for ax in fig.axes if ax.get_title(loc="right")]
    assert len(panels) == 2  # one (controller, scenario) × two joints
    ax = panels[0]
    assert ax.get_xscale() == "log"
    assert {line.get_label() for line in ax.get_lines()} >= {*INTEGRATORS, "converged value Var*"}
    path = save_figure(fig, tmp_path / study.figure_name)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = study.to_json()
    assert len(data["rows"]) == len(study.rows) and data["checks"] == study.checks
