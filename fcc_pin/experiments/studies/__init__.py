"""What the paper leaves open, measured: small simulation studies for the report.

The paper does not state its adaptation rate η, its membership functions, its
integrator, how TDE gets θ̈(t − L), or the arm's initial state. Each study here runs
a small set of simulations around the base configuration and returns a table (a list
of dict rows), computed findings (sentences produced from the numbers only) and
boolean checks, and can draw one figure:

- ``eta``: FCC's variance improvement over TDC vs η on a log grid from 0 to beyond the
  onset of instability, for a few membership spans s_max
  (:mod:`~fcc_pin.experiments.studies.eta`);
- ``integrator``: semi-implicit Euler / RK4 / sticking (set-valued Coulomb friction);
- ``convergence``: Var against the sub-steps per period for each integrator, against the
  converged value (sticking at 100 sub-steps)
  (:mod:`~fcc_pin.experiments.studies.convergence`);
- ``acceleration``: TDE acceleration from the plant (ideal) or from finite differences;
- ``initial``: start on the reference or at rest.

(``integrator``, ``acceleration`` and ``initial``:
:mod:`~fcc_pin.experiments.studies.variants`.)

A run counts as *unstable* when it diverges (:class:`~fcc_pin.errors.SimulationDivergedError`),
when a command is clipped at the effort limit inside the metrics window, or when its
chattering mean|Δu| exceeds :data:`CHATTER_LIMIT` × TDC's in the same setting.
Clipping only during the initial transient is reported but is not instability.

All runs of all studies are submitted at once (longest first) to one
:class:`~fcc_pin.runs.Session`, by default one of 2 worker processes; duplicated
configurations are simulated once (:mod:`~fcc_pin.experiments.studies.runner`). The full
set is about 110 distinct runs of 20 s; the convergence study dominates (RK4 at 100
sub-steps ≈ 17 s per run) and the whole set takes a few minutes of wall time on two
cores.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any

from fcc_pin.config import RunConfig
from fcc_pin.experiments.studies import convergence, eta, variants
from fcc_pin.experiments.studies.common import (
    CHATTER_LIMIT,
    PAPER_IMPROVEMENT,
    SCENARIO_LEVELS,
    study_base,
)
from fcc_pin.experiments.studies.eta import (
    ETA_GRID,
    ETA_GRID_QUICK,
    ETA_SCENARIOS,
    SPANS,
    SPANS_QUICK,
)
from fcc_pin.experiments.studies.runner import Runner, RunOutcome
from fcc_pin.experiments.studies.study import Studies, Study
from fcc_pin.runs import Session

__all__ = [
    "CHATTER_LIMIT",
    "ETA_GRID",
    "ETA_GRID_QUICK",
    "ETA_SCENARIOS",
    "PAPER_IMPROVEMENT",
    "SCENARIO_LEVELS",
    "SPANS",
    "SPANS_QUICK",
    "STUDY_KEYS",
    "RunOutcome",
    "Studies",
    "Study",
    "run_studies",
    "study_configs",
]

STUDY_KEYS: tuple[str, ...] = ("eta", "integrator", "convergence", "acceleration", "initial")
"""The studies :func:`run_studies` runs by default, in report order."""


def _plan(runner: Runner, base: RunConfig, key: str, quick: bool) -> dict[str, Any]:
    """Register the runs of study ``key``; returns its plan."""
    if key == "eta":
        return eta.plan(runner, base, quick)
    if key == "convergence":
        return convergence.plan(runner, base, quick)
    return variants.plan(runner, base, key)


def _build(key: str, plan: dict[str, Any], outcomes: dict[str, RunOutcome]) -> Study:
    """Study ``key`` from its plan and the outcomes of all runs."""
    if key == "eta":
        return eta.build(plan, outcomes)
    if key == "convergence":
        return convergence.build(plan, outcomes)
    return variants.build(plan, outcomes)


def _planned(
    base_config: RunConfig, quick: bool, studies: Iterable[str]
) -> tuple[list[str], Runner, dict[str, dict[str, Any]]]:
    """The study keys in report order, a runner holding their runs, and their plans."""
    wanted = set(studies)
    unknown = wanted - set(STUDY_KEYS)
    if unknown:
        raise ValueError(
            f"unknown studies {sorted(unknown)}: expected some of {', '.join(STUDY_KEYS)}"
        )
    keys = [k for k in STUDY_KEYS if k in wanted]
    base = study_base(base_config, quick)
    runner = Runner()
    return keys, runner, {key: _plan(runner, base, key, quick) for key in keys}


def study_configs(
    base_config: RunConfig, quick: bool = False, studies: Iterable[str] = STUDY_KEYS
) -> list[RunConfig]:
    """The distinct runs :func:`run_studies` would simulate, without running them.

    For a time estimate made before a larger command starts (``reproduce --studies``).

    Args:
        base_config: As in :func:`run_studies`.
        quick: As in :func:`run_studies`.
        studies: As in :func:`run_studies`.
    """
    return list(_planned(base_config, quick, studies)[1].jobs.values())


def run_studies(
    base_config: RunConfig | None = None,
    session: Session | None = None,
    progress: Callable[[str], None] | None = None,
    quick: bool = False,
    studies: Iterable[str] = STUDY_KEYS,
    max_workers: int = 2,
) -> Studies:
    """Run the studies of what the paper leaves open.

    Args:
        base_config: The configuration every run varies (the reproduction's base;
            default: the paper's setup). Its controller section supplies FCC's η,
            s_max and fuzzy sets when it is FCC (TDC always runs with defaults
            expanded from the shared TDE gains of the base).
        session: Where to run the simulations. ``None`` starts a
            :class:`~fcc_pin.runs.Session` of ``max_workers`` processes and closes it
            afterwards; a given session is left open. ``Session(workers=1)`` runs
            everything in this process.
        progress: Called with a one-line message after each run.
        quick: Short runs (4 s, metrics over the last half reference period, 2 s), a
            coarse η grid, and a small convergence study (TDC in ``normal`` only, at
            5, 10 and 100 sub-steps), for tests.
        studies: Which of :data:`STUDY_KEYS` to run (always in report order).
        max_workers: Worker processes when ``session`` is ``None``.

    Returns:
        The studies with their tables, findings and checks.

    Raises:
        ValueError: For a study key not in :data:`STUDY_KEYS`.
    """
    from fcc_pin.experiments.paper import default_base_config

    base_config = default_base_config() if base_config is None else base_config
    keys, runner, plans = _planned(base_config, quick, studies)
    started = time.perf_counter()
    if session is None:
        with Session(max_workers) as own:
            runner.run(own, progress)
    else:
        runner.run(session, progress)
    wall = time.perf_counter() - started
    return Studies(
        studies={key: _build(key, plans[key], runner.outcomes) for key in keys},
        base=base_config,
        quick=quick,
        n_runs=len(runner.jobs),
        wall_time=wall,
        cpu_time=float(sum(o.wall_time for o in runner.outcomes.values())),
    )
