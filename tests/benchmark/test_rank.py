"""Ranking math: per-row ranks with ties and failures, seed spread, win rate vs TDC."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st

from fcc_pin.benchmark.rank import cells, rank_cells, standings
from fcc_pin.benchmark.score import Score


def s(controller, nerr, seed=0, task="sine", status="ok", chatter=0.0):
    return Score(controller, "paper-2dof", task, "none", "ideal", seed, status,
                 nerr=nerr if status == "ok" else math.nan, chatter=chatter,
                 chatter_rel=chatter / 2000.0)  # fmt: skip


def test_cells_mean_and_sample_spread_over_seeds():
    (c,) = cells([s("tdc", 1.0, 0), s("tdc", 3.0, 1)])
    assert c.nerr == 2.0 and math.isclose(c.spread, math.sqrt(2.0)) and c.seeds == 2


def test_a_failed_seed_fails_the_cell_and_is_counted():
    (c,) = cells([s("fcc", 1.0, 0), s("fcc", 0.0, 1, status="diverged")])
    assert math.isnan(c.nerr) and c.failures == 1


def test_ranks_ties_and_failures_last():
    ranked = rank_cells(cells([s("a", 1.0), s("b", 1.0), s("c", 0.5), s("d", 0, status="error"),
                               s("e", 0, status="diverged")]))  # fmt: skip
    r = {c.controller: c.rank for c in ranked}
    assert r == {"c": 1.0, "a": 2.5, "b": 2.5, "d": 4.5, "e": 4.5}


def test_standings_win_rate_against_tdc_and_mean_rank():
    scores = [s("tdc", 2.0), s("fcc", 1.0), s("tdc", 1.0, task="hold"), s("fcc", 4.0, task="hold")]
    by = {x.controller: x for x in standings(rank_cells(cells(scores)))}
    assert by["fcc"].win_rate == 0.5 and math.isnan(by["tdc"].win_rate)
    assert by["fcc"].mean_rank == 1.5 and by["tdc"].mean_rank == 1.5
    assert math.isclose(by["fcc"].nerr, 2.0)  # geometric mean of 1 and 4
    assert by["fcc"].firsts == 1 and by["fcc"].failures == 0


def test_failing_tdc_row_is_a_win_for_a_finished_controller():
    scores = [s("tdc", 0, status="diverged"), s("fcc", 1.0)]
    by = {x.controller: x for x in standings(rank_cells(cells(scores)))}
    assert by["fcc"].win_rate == 1.0 and by["tdc"].failures == 1


@given(st.lists(st.one_of(st.none(), st.floats(0.001, 10.0)), min_size=1, max_size=9))
def test_ranks_of_a_row_sum_to_the_triangle_number(values):
    scores = [s(f"c{i}", 0.0 if v is None else v, status="error" if v is None else "ok")
              for i, v in enumerate(values)]  # fmt: skip
    ranked = rank_cells(cells(scores))
    n = len(values)
    assert math.isclose(sum(c.rank for c in ranked), n * (n + 1) / 2)
    finished = [c for c in ranked if not math.isnan(c.nerr)]
    failed = [c for c in ranked if math.isnan(c.nerr)]
    assert all(f.rank > g.rank for f in failed for g in finished)
    for a in finished:
        for b in finished:
            if a.nerr < b.nerr:
                assert a.rank < b.rank


def test_each_sensing_ranks_its_own_rows():
    from fcc_pin.benchmark.rank import standings_by_sensing
    from fcc_pin.benchmark.score import Score

    def score(controller, task, sensing, nerr):
        return Score(controller, "ur5", task, "none", sensing, 0, "ok", nerr=nerr, chatter=0.0,
                     chatter_rel=0.0)  # fmt: skip

    # FCC ahead on both ideal rows, TDC ahead on both realistic ones (the verdict flips)
    scores = [score("fcc", t, "ideal", 1.0) for t in ("sine", "hold")]
    scores += [score("tdc", t, "ideal", 2.0) for t in ("sine", "hold")]
    scores += [score("fcc", t, "realistic", 8.0) for t in ("sine", "hold")]
    scores += [score("tdc", t, "realistic", 4.0) for t in ("sine", "hold")]
    ranked = rank_cells(cells(scores))
    overall = {x.controller: x for x in standings(ranked)}
    assert overall["fcc"].mean_rank == overall["tdc"].mean_rank == 1.5  # a tie over all
    split = standings_by_sensing(ranked, ("ideal", "realistic"))
    assert [x.controller for x in split["ideal"]] == ["fcc", "tdc"]
    assert [x.controller for x in split["realistic"]] == ["tdc", "fcc"]
    ideal, real = split["ideal"][0], split["realistic"][1]
    assert (ideal.mean_rank, ideal.win_rate, ideal.rows) == (1.0, 1.0, 2)
    assert (real.mean_rank, real.win_rate) == (2.0, 0.0)
    assert math.isclose(real.nerr, 8.0, rel_tol=1e-12)  # geometric mean of 8 and 8
