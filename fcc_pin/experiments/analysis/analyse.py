"""The analysis stage: results in, :class:`~.findings.Findings` out."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fcc_pin.experiments.analysis.claims import claims_table
from fcc_pin.experiments.analysis.comparison import fcc_gains, orderings, paper_comparison
from fcc_pin.experiments.analysis.criteria import criteria_table
from fcc_pin.experiments.analysis.discussion import discussion
from fcc_pin.experiments.analysis.fair_verdicts import fair_verdicts
from fcc_pin.experiments.analysis.findings import (
    Findings,
    Reproduction,
    Studies,
    SubstepCheck,
    TdeFigure,
    Transients,
)
from fcc_pin.experiments.analysis.sentences import (
    input_sentence,
    tde_sentences,
    transient_sentences,
)
from fcc_pin.experiments.analysis.statistics import input_statistics, tde_statistics
from fcc_pin.experiments.analysis.var_readings import var_argument, var_readings
from fcc_pin.experiments.metrics import window_slice
from fcc_pin.experiments.tde_error import tde_error
from fcc_pin.experiments.transient import cycle_length
from fcc_pin.experiments.tuning.verdicts import VerdictData
from fcc_pin.model.check import ModelCheckReport

__all__ = ["analyse", "tde_figure"]


def analyse(
    reproduction: Reproduction,
    *,
    transients: Transients | None = None,
    studies: Studies | None = None,
    model_check: ModelCheckReport | None = None,
    substep_check: SubstepCheck | None = None,
    timings: Mapping[str, float] | None = None,
    verdicts: VerdictData | str | None = None,
) -> Findings:
    """Every number and verdict the report shows, from the runs.

    Each run's input smoothness and TDE statistics are computed once here and shared
    by the claims, the sentences and the tables.

    Args:
        reproduction: The paper's runs.
        transients: The transient runs (``None``: their claims are "not testable").
        studies: The studies, carried for their section and figures.
        model_check: The model check, carried for its section.
        substep_check: The sub-step check, carried for its section.
        timings: Extra wall times (label → s) for the header.
        verdicts: The evaluation runs of the three verdict conditions
            (:mod:`fcc_pin.experiments.tuning.verdicts`), judged here with the claims
            table's functions, or one line saying why there are none.
    """
    scenarios = list(reproduction.results)
    cycle_rms = {} if transients is None else {
        k: m.cycle_rms.mean(axis=1) for k, m in transients.metrics.items()
    }  # fmt: skip
    smoothness = input_statistics(reproduction)
    tde = tde_statistics(reproduction)
    results = reproduction.results
    claims = claims_table(reproduction, transients, smoothness, tde)
    fair = {}
    if isinstance(verdicts, str):
        fair = {"verdicts_missing": verdicts}
    elif verdicts is not None:
        fair = {"verdicts": fair_verdicts(verdicts, claims)}
    return Findings(
        reproduction=reproduction,
        transients=transients,
        studies=studies,
        model_check=model_check,
        substep_check=substep_check,
        timings=dict(timings or {}),
        claims=claims,
        criteria=criteria_table(reproduction),
        comparison=paper_comparison(reproduction),
        orderings={
            s: {f: tuple(orderings(by, f)) for f in ("RMS", "Var")}
            for s, by in reproduction.metrics.items()
        },  # fmt: skip
        smoothness=smoothness,
        tde=tde,
        var_readings=var_readings(reproduction),
        var_argument=var_argument(reproduction, transients),
        discussion=discussion(reproduction),
        transient_sentences=() if transients is None else transient_sentences(transients),
        tde_sentences=tde_sentences(tde, scenarios),
        input_sentence=input_sentence(smoothness),
        n_runs=sum(len(by) for by in results.values()),
        loop_time=sum(r.wall_time for by in results.values() for r in by.values()),
        improvements=reproduction.improvements(),
        gains=fcc_gains(reproduction),
        window_starts={
            (s, n): float(r.t[window_slice(r).start])
            for s, by in results.items()
            for n, r in by.items()
        },  # fmt: skip
        tde_figure=tde_figure(reproduction),
        cycle_rms=cycle_rms,
        first_cycle_ratio={
            k: float(c[0] / c[1]) if c.size > 1 and c[1] > 0 else None for k, c in cycle_rms.items()
        },  # fmt: skip
        transient_samples={}
        if transients is None
        else {
            k: min(r.t.shape[0], 2 * cycle_length(r)) for k, r in transients.results.items()
        },  # fmt: skip
        **fair,
    )


def tde_figure(reproduction: Reproduction, scenario: str = "significant") -> TdeFigure | None:
    """δ of TDC and FCC in ``scenario`` and the last sign change of joint 1's θ̇_d (s)."""
    by = reproduction.results.get(scenario, {})
    if "tdc" not in by or "fcc" not in by:
        return None
    r = by["fcc"]
    flips = np.flatnonzero(np.diff(np.sign(r.dq_des[:, 0])) != 0)
    centre = float(r.t[flips[-1]]) if flips.size else float(r.t[-1]) / 2
    return TdeFigure(scenario, tde_error(by["tdc"]), tde_error(by["fcc"]), centre)
