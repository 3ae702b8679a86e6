"""The friction-compensation benchmark (``fcc-pin benchmark``, issue 21).

Every registered controller (read from :data:`fcc_pin.controllers.CONTROLLERS` at call
time, plugins included) plus the ``ctc-oracle``, on a suite of arms, tasks, friction
laws, sensing presets and seeds, each controller tuned with the same budget by the
fair-tuning protocol of :mod:`fcc_pin.experiments.tuning`, scored, ranked and written
as a leaderboard.

- :mod:`~fcc_pin.benchmark.axes`: the axes, their default and quick suites, selection.
- :mod:`~fcc_pin.benchmark.tasks`: the five tasks fitted to each arm.
- :mod:`~fcc_pin.benchmark.tune`: the tuning protocol per (arm, sensing), cached.
- :mod:`~fcc_pin.benchmark.score`: per-run scores (normalised error, chattering, …).
- :mod:`~fcc_pin.benchmark.rank`: ranks, mean rank, win rate vs TDC, seed spread.
- :mod:`~fcc_pin.benchmark.leaderboard`: csv, jsonl, Markdown and HTML with figures.
- :mod:`~fcc_pin.benchmark.suite`: :func:`run_benchmark`, the whole thing.
"""

from fcc_pin.benchmark.axes import Selection, select
from fcc_pin.benchmark.suite import BenchmarkResult, run_benchmark

__all__ = ["BenchmarkResult", "Selection", "run_benchmark", "select"]
