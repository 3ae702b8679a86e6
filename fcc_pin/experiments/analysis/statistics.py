"""Per-run statistics the claims and the report share, computed once per run.

The input smoothness of :mod:`fcc_pin.experiments.inputs` and the TDE-error statistics
of :mod:`fcc_pin.experiments.tde_error`, both over each run's metrics window, for the
paper's three controllers in every scenario that ran them.
"""

from __future__ import annotations

from fcc_pin.experiments.analysis.findings import PAPER_TRIO, InputSmoothness, TdeStatistics
from fcc_pin.experiments.inputs import input_smoothness
from fcc_pin.experiments.metrics import window_slice
from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.experiments.tde_error import tde_error_stats
from fcc_pin.loop.result import Result

__all__ = ["input_statistics", "smoothness_of", "tde_of", "tde_statistics"]


def smoothness_of(result: Result) -> InputSmoothness:
    """:func:`~fcc_pin.experiments.inputs.input_smoothness` over the metrics window."""
    st = input_smoothness(result, window_slice(result))
    return InputSmoothness(st["tv_ratio"], st["peak_ratio"], st["clipped"])


def tde_of(result: Result) -> TdeStatistics:
    """:func:`~fcc_pin.experiments.tde_error.tde_error_stats` over the metrics window."""
    st = tde_error_stats(result, float(result.t[window_slice(result).start]))
    return TdeStatistics(
        st["rms_delta"], st["max_delta"], st["rms_f"], st["rms_residual"], st["cancelled"],
        st["corr"],
    )  # fmt: skip


def input_statistics(reproduction: Reproduction) -> dict[tuple[str, str], InputSmoothness]:
    """:func:`smoothness_of` every TDC, NTSM and FCC run, keyed ``(scenario, controller)``."""
    return {(s, n): smoothness_of(r) for s, by in reproduction.results.items()
            for n, r in by.items() if n in PAPER_TRIO}  # fmt: skip


def tde_statistics(reproduction: Reproduction) -> dict[tuple[str, str], TdeStatistics]:
    """:func:`tde_of` every TDC, NTSM and FCC run, keyed ``(scenario, controller)``."""
    return {(s, n): tde_of(r) for s, by in reproduction.results.items()
            for n, r in by.items() if n in PAPER_TRIO}  # fmt: skip
