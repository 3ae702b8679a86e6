"""The leaderboard files from a synthetic result: csv, jsonl, md, html, figures."""

from __future__ import annotations

import csv
import json
import math

from fcc_pin.benchmark.discussion import HoldPoint, discussion, free_below, oracle_check
from fcc_pin.benchmark.leaderboard import FIGURES, task_matrix, write_leaderboard


def test_files_and_their_numbers(synthetic, tmp_path):
    paths = write_leaderboard(synthetic, tmp_path, ["a sentence"])
    names = {p.name for p in paths}
    assert {"leaderboard.csv", "results.jsonl", "leaderboard.md", "leaderboard.html",
            *FIGURES} <= names  # fmt: skip
    rows = list(csv.DictReader(open(tmp_path / "leaderboard.csv", encoding="utf-8")))
    assert [r["controller"] for r in rows] == ["ctc-oracle", "fcc", "tdc"]
    assert float(rows[0]["mean_rank"]) == 1.0 and int(rows[1]["failures"]) == 2
    lines = (tmp_path / "results.jsonl").read_text(encoding="utf-8").splitlines()
    assert len(lines) == len(synthetic.labels)
    diverged = [json.loads(x) for x in lines if json.loads(x)["status"] == "diverged"]
    assert len(diverged) == 2 and diverged[0]["score"]["nerr"] is None
    md = (tmp_path / "leaderboard.md").read_text(encoding="utf-8")
    assert "| ctc-oracle | 1 |" in md and "a sentence" in md
    for f in FIGURES:
        assert (tmp_path / f).stat().st_size > 5000


def test_task_matrix_is_the_geometric_mean(synthetic):
    controllers, tasks, m = task_matrix(synthetic.cells)
    i, j = controllers.index("tdc"), tasks.index("sine")
    # 2 sensings, each cell the mean over seeds 0, 1: 4e-3 · 1.05
    assert math.isclose(m[i, j], 4e-3 * 1.05, rel_tol=1e-12)


def test_oracle_check_and_discussion(synthetic):
    good, total, misses = oracle_check(synthetic.cells)
    assert (good, total, misses) == (2, 2, [])
    hold = [
        HoldPoint("tdc", math.nan, (0.015, 0.008), (23.0, 3.0), 6e-5),
        HoldPoint("eta 2000", 2000.0, (63.0, 33.0), (565.0, 284.0), 1e-3),
        HoldPoint("eta 300", 300.0, (1.8, 0.9), (88.0, 37.0), 6e-4),
        HoldPoint("eta 100", 100.0, (0.2, 0.1), (50.0, 20.0), 3e-4),
        HoldPoint("eta 10", 10.0, (0.02, 0.01), (24.0, 4.0), 8e-5),
        HoldPoint("eta 2000, leakage 1/s", 2000.0, (0.5, 0.4), (60.0, 30.0), 2e-3),
    ]
    text = " ".join(discussion(synthetic, hold))
    assert "Best mean rank: ctc-oracle" in text and "2 of 2 ideal-sensing rows" in text
    # < 1 N·m per sample at 100 and 10, not at 300; within 2 × TDC's 0.015 only at 10
    assert "disappears below η ≈ 300: measured free at η ≤ 100, not at 300" in text
    assert "Within 2 × TDC's mean|Δu| (0.03 N·m per sample) only at η ≤ 10" in text
    assert "fcc 2" in text and "leakage 1/s: mean|Δu| 0.5 N·m per sample" in text


def test_free_below_needs_every_smaller_eta_free():
    def point(eta, du):
        return HoldPoint(f"eta {eta:g}", eta, (du,), (0.0,), 0.0)

    points = [point(2000, 63.0), point(200, 0.5), point(100, 1.5), point(50, 0.1)]
    assert free_below(points, 1.0) == 50  # 200 is below 1 but 100 above it
    assert free_below(points, 100.0) == 2000 and free_below(points, 0.05) is None


def test_oracle_misses_are_counted_by_arm_task_and_friction(synthetic):
    from dataclasses import replace

    # make fcc beat the oracle on the ideal hold row: one miss, named and counted
    cells = [replace(c, nerr=1e-5) if (c.controller, c.task, c.sensing) == ("fcc", "hold", "ideal")
             else c for c in synthetic.cells]  # fmt: skip
    good, total, misses = oracle_check(cells)
    assert (good, total) == (1, 2) and misses == [
        "paper-2dof/hold/none/ideal: fcc 1e-05 < oracle 0.00021"
    ]
    result = replace(synthetic, cells=cells)
    text = " ".join(discussion(result))
    assert "by arm: paper-2dof 1; by task: hold 1; by friction law: none 1." in text
    assert "On holds (1 of the misses): at rest a PD around the exact model" in text


def test_each_kind_of_oracle_miss_gets_its_cause():
    from fcc_pin.benchmark.discussion import miss_causes

    misses = ["ur5/hold/lugre/ideal: tdc 1e-08 < oracle 0.003",
              "z1/reversal/stribeck/ideal: ntsm 0.003 < oracle 0.01",
              "ur5/sine/none/ideal: ntsm 3e-06 < oracle 6e-06",
              "ur5/multisine/none/ideal: ntsm 1e-05 < oracle 2e-05",
              "kinova/payload/vc-high/ideal: fcc 1e-3 < oracle 2e-3"]  # fmt: skip
    text = miss_causes(misses)
    assert [t.split(":")[0] for t in text] == [
        "On holds (1 of the misses)", "On Stribeck and LuGre motion (1 of the misses)",
        "On frictionless motion (2 of the misses)", "Elsewhere (1 of the misses)"]  # fmt: skip
    assert "zero-order-hold floor" in text[2] and "results.jsonl" in text[3]


def test_the_standings_of_each_sensing_are_shown_and_discussed(synthetic, tmp_path):
    from dataclasses import replace

    from fcc_pin.benchmark.rank import cells, rank_cells, standings
    from fcc_pin.benchmark.suite import BenchmarkResult

    # the synthetic result with FCC 8× worse than its ideal self under realistic sensing
    scores = [replace(s, nerr=s.nerr * 8) if s.controller == "fcc" and s.sensing == "realistic"
              else s for s in synthetic.scores]  # fmt: skip
    ranked = rank_cells(cells(scores))
    result = BenchmarkResult(synthetic.selection, {}, {}, synthetic.labels, synthetic.outcomes,
                             scores, ranked, standings(ranked), {"tuning_runs": 0.0})  # fmt: skip
    text = " ".join(discussion(result))
    # ideal: fcc 1e-3 < tdc 4e-3 on both rows; realistic: fcc's sine 8e-3·1.05 > tdc's
    assert "Best model-free controller by sensing: ideal fcc (mean rank 2.00" in text
    assert "realistic tdc (mean rank 2.00" in text
    assert ("Tuned FCC beats TDC in 100% of the ideal-sensing rows and in 0% of the "
            "realistic-sensing rows") in text  # fmt: skip
    write_leaderboard(result, tmp_path)
    md = (tmp_path / "leaderboard.md").read_text(encoding="utf-8")
    assert "Under ideal sensing alone (2 rows):" in md and "Under realistic sensing alone" in md
    page = (tmp_path / "leaderboard.html").read_text(encoding="utf-8")
    assert page.count("<table class='sortable'") == 3
