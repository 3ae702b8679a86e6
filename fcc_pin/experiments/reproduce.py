"""The paper's experiments (Section 4): three friction scenarios × controllers.

:func:`run_reproduction` simulates every (scenario, controller) pair on the paper's
arm, computes MAV/RMS/Var over the last three reference cycles, the variance
improvement over TDC (Remark 4), and writes everything into one output directory.
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fcc_pin.config import RunConfig, apply_overrides, config_from_dict, config_to_dict
from fcc_pin.errors import ConfigError, FccPinError, OutputExistsError
from fcc_pin.experiments.metrics import Metrics, compute_metrics, improvement
from fcc_pin.loop.result import Result

SCENARIOS: dict[str, float] = {"none": 0.0, "normal": 50.0, "significant": 100.0}
"""Scenario name → Fv = Fc on both joints (N·m·s/rad and N·m), Sections 4.1–4.3."""

CONTROLLER_ORDER: tuple[str, ...] = ("tdc", "ntsm", "fcc", "ivf", "fls", "ctc", "fcc-tuned")
"""Runs of ``reproduce``: the paper's three (TDC first: every improvement is over it),
our other baselines, and FCC tuned with the baselines' protocol."""

VARIANTS: dict[str, tuple[str, tuple[str, ...]]] = {
    "fcc-tuned": ("fcc", ("controller.eta=10000", "controller.s_max=2.0")),
}
"""Label → (controller, overrides) for runs that are not a controller's defaults.

``fcc-tuned`` is FCC tuned exactly like the baselines in
``scripts/tune_baselines.py`` (lowest mean RMS over joints and scenarios with
mean|Δu| ≤ 2× TDC's and no divergence; grid in ``scripts/sweep_fcc.py --fine``).
On the converged physics (``sticking``, period-mean TDE acceleration) the protocol picks
η = 10 000, s_max = 2 (mean RMS 1.48e-4 rad, mean|Δu| 1.99× TDC's); the earlier pick,
η = 5000, s_max = 0.1, now chatters 2.10× TDC's and fails the constraint. FCC's defaults
(η = 2000, s_max = 0.2) keep a 5× margin in η to instability on the paper's moving
sine instead (not on an arm that holds still: see ``fcc-pin stability``).
"""

PAPER: dict[str, Any] = {
    "improvement_var_pct": {
        "none": [86.198, 71.286],
        "normal": [96.105, 96.376],
        "significant": [97.885, 97.712],
    },
    "var": {"none": {"tdc": [1.3575e-4, None], "fcc": [1.875e-5, None]}},
    "fcc_max_error_rad": {"none": [0.01, 0.005]},
    "average_improvement_pct": {"joint": [93.0623, 88.125], "abstract": 90.59},
}
"""Every number the paper publishes about its simulations (DESIGN §7)."""


@dataclass
class Reproduction:
    """Metrics of every (scenario, controller) run plus the base config.

    Attributes:
        base: Configuration shared by all runs (friction and controller vary).
        metrics: ``metrics[scenario][controller]``.
        results: The runs' results, same keys (kept in memory for plots).
    """

    base: RunConfig
    metrics: dict[str, dict[str, Metrics]] = field(default_factory=dict)
    results: dict[str, dict[str, Result]] = field(default_factory=dict)

    def improvements(self, baseline: str = "tdc") -> dict[str, dict[str, list[float]]]:
        """Variance improvement (%) of every controller over ``baseline`` per scenario."""
        out: dict[str, dict[str, list[float]]] = {}
        for scenario, by_ctrl in self.metrics.items():
            if baseline not in by_ctrl:
                continue
            base_var = by_ctrl[baseline].Var
            out[scenario] = {
                name: improvement(base_var, m.Var).tolist()
                for name, m in by_ctrl.items()
                if name != baseline
            }
        return out

    def to_json(self) -> dict[str, Any]:
        """The ``results.json`` document."""
        return {
            "scenarios": {
                scenario: {name: m.to_dict() for name, m in by_ctrl.items()}
                for scenario, by_ctrl in self.metrics.items()
            },
            "improvement_var_pct": self.improvements(),
            "paper": PAPER,
            "config": config_to_dict(self.base),
            "scenario_friction": {name: {"fv": f, "fc": f} for name, f in SCENARIOS.items()},
        }


def default_base_config() -> RunConfig:
    """The paper's setup: 2-DOF arm, 2·sin(0.5πt) rad on both joints, 20 s, L = 1 ms."""
    return config_from_dict({})


def scenario_config(base: RunConfig, scenario: str, controller: str) -> RunConfig:
    """``base`` with the scenario's friction and the named controller (its defaults).

    Args:
        base: The shared configuration.
        scenario: ``none``, ``normal`` or ``significant``.
        controller: A controller name or a label of :data:`VARIANTS`.

    Raises:
        ConfigError: For an unknown scenario.
    """
    controller, extra = VARIANTS.get(controller, (controller, ()))
    if scenario not in SCENARIOS:
        raise ConfigError(
            f"scenario {scenario!r}: expected one of {', '.join(map(repr, SCENARIOS))}"
        )
    level = SCENARIOS[scenario]
    data = config_to_dict(base)
    if data["controller"]["name"] != controller:
        data = apply_overrides(data, [f"controller.name={controller}"])
    data = apply_overrides(
        data, [f"plant.friction.fv={level}", f"plant.friction.fc={level}", *extra]
    )
    return config_from_dict(data)


class _Pool(ProcessPoolExecutor):
    """A process pool whose ``with`` block drops the jobs not yet started on an error."""

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> bool:
        self.shutdown(wait=True, cancel_futures=exc_type is not None)
        return False


def process_pool(workers: int | None = None) -> ProcessPoolExecutor:
    """A pool of ``workers`` (default: all cores) spawned processes for simulations.

    The same pool then draws the figures and writes the runs (:func:`run_jobs`). Leaving
    its ``with`` block by an exception (Ctrl-C included) cancels the jobs still queued
    instead of running them to the end.
    """
    count = workers or os.cpu_count() or 1
    return _Pool(count, mp_context=multiprocessing.get_context("spawn"))


@dataclass(frozen=True)
class Job:
    """One independent piece of output work that a process pool can run.

    Attributes:
        fn: A module-level function (a pool pickles it by name).
        args: Its arguments; they are pickled to the worker, so pass only what it needs.
        cost: Estimated CPU time (s); only the order of submission depends on it.
    """

    fn: Callable[..., Any]
    args: tuple[Any, ...] = ()
    cost: float = 1.0


def start_jobs(jobs: Sequence[Job], executor: Executor | None = None) -> Callable[[], list[Any]]:
    """Start independent jobs; the returned function waits for them and gives their results.

    With an executor the jobs are submitted longest first (by :attr:`Job.cost`), so the
    workers finish at about the same time; without one they run here, in order, when the
    returned function is called.

    Args:
        jobs: The jobs.
        executor: Where to run them (e.g. :func:`process_pool`), or ``None``.

    Returns:
        A function returning the jobs' results in the order of ``jobs``; it raises the
        first failed job's exception after cancelling the jobs not yet started.
    """
    if executor is None:
        return lambda: [job.fn(*job.args) for job in jobs]
    order = sorted(range(len(jobs)), key=lambda i: -jobs[i].cost)
    futures = {i: executor.submit(jobs[i].fn, *jobs[i].args) for i in order}

    def finish() -> list[Any]:
        try:
            return [futures[i].result() for i in range(len(jobs))]
        except BaseException:
            for future in futures.values():
                future.cancel()
            raise

    return finish


def run_jobs(jobs: Sequence[Job], executor: Executor | None = None) -> list[Any]:
    """Run independent jobs (in parallel when an executor is given); results in order.

    See :func:`start_jobs`.
    """
    return start_jobs(jobs, executor)()


def _simulate_batch_job(configs: list[RunConfig]) -> list[Result | FccPinError]:
    """Run one batch of :func:`plan_batches` (one robot) in lockstep in a worker."""
    from fcc_pin.experiments.sweep.worker import worker_robot
    from fcc_pin.loop.batch import simulate_batch

    return simulate_batch(configs, robot=worker_robot(configs[0]))


def run_configs(
    configs: dict[Any, RunConfig],
    executor: Executor | None = None,
    progress: Callable[[Any, Result], None] | None = None,
) -> dict[Any, Result]:
    """Simulate many configurations in lockstep batches, in parallel when given an executor.

    The configurations are cut into batches of similar runs by the sweep engine's
    :func:`~fcc_pin.experiments.sweep.engine.plan_batches`; each batch runs with
    :func:`~fcc_pin.loop.batch.simulate_batch`, so every result is bit for bit the run's
    alone.

    Args:
        configs: Key → configuration.
        executor: Where to run the batches; ``None`` runs them here.
        progress: Called with (key, result) as each run's batch finishes.

    Returns:
        Key → result, in the order of ``configs``.

    Raises:
        FccPinError: The first error of a run (divergence, bad config), as ``simulate``
            raises it.
    """
    from fcc_pin.experiments.sweep.engine import plan_batches

    keys = list(configs)
    workers = 1 if executor is None else int(getattr(executor, "_max_workers", 1) or 1)
    batches = plan_batches([config_to_dict(configs[k]) for k in keys], workers)
    results: dict[Any, Result] = {}

    def collect(batch: list[int], outcomes: list[Result | FccPinError]) -> None:
        for i, outcome in zip(batch, outcomes, strict=True):
            if isinstance(outcome, FccPinError):
                raise outcome
            results[keys[i]] = outcome
            if progress is not None:
                progress(keys[i], outcome)

    if executor is None:
        for batch in batches:
            collect(batch, _simulate_batch_job([configs[keys[i]] for i in batch]))
    else:
        futures = {executor.submit(_simulate_batch_job, [configs[keys[i]] for i in batch]): batch
                   for batch in batches}  # fmt: skip
        for future in as_completed(futures):
            collect(futures[future], future.result())
    return {key: results[key] for key in configs}


def reproduction_configs(
    base: RunConfig,
    scenarios: Sequence[str] = tuple(SCENARIOS),
    controllers: Sequence[str] = CONTROLLER_ORDER,
) -> dict[tuple[str, str], RunConfig]:
    """The reproduction's runs, keyed (scenario, controller label)."""
    return {
        (scenario, name): scenario_config(base, scenario, name)
        for scenario in scenarios
        for name in controllers
    }


def reproduction_from(base: RunConfig, results: Mapping[tuple[str, str], Result]) -> Reproduction:
    """The reproduction from its runs' results (keys as :func:`reproduction_configs`)."""
    reproduction = Reproduction(base=base)
    for (scenario, name), result in results.items():
        reproduction.metrics.setdefault(scenario, {})[name] = compute_metrics(result)
        reproduction.results.setdefault(scenario, {})[name] = result
    return reproduction


def run_progress(
    progress: Callable[[str], None] | None, total: int
) -> Callable[[Any, Result], None]:
    """A :func:`run_configs` callback printing one line per finished run to ``progress``."""
    done = 0

    def report(key: Any, result: Result) -> None:
        nonlocal done
        done += 1
        if progress is not None:
            rms = compute_metrics(result).RMS
            label = " ".join(f"{part:<11}" for part in (key if isinstance(key, tuple) else (key,)))
            progress(f"[{done}/{total}] {label} RMS = {', '.join(f'{x:.3e}' for x in rms)} rad")

    return report


def run_reproduction(
    base: RunConfig | None = None,
    scenarios: Sequence[str] = tuple(SCENARIOS),
    controllers: Sequence[str] = CONTROLLER_ORDER,
    progress: Callable[[str], None] | None = None,
    executor: Executor | None = None,
) -> Reproduction:
    """Simulate every (scenario, controller) pair (in lockstep batches).

    Args:
        base: Shared configuration (defaults: the paper's setup).
        scenarios: Scenario names (``none``, ``normal``, ``significant``).
        controllers: Controller names; each runs with its own default gains.
        progress: Called with a one-line message after each run.
        executor: Runs the batches in parallel (e.g. :func:`process_pool`).

    Returns:
        The reproduction.
    """
    base = default_base_config() if base is None else base
    configs = reproduction_configs(base, scenarios, controllers)
    results = run_configs(configs, executor, run_progress(progress, len(configs)))
    return reproduction_from(base, results)


def format_table(reproduction: Reproduction) -> str:
    """Plain-text table of MAV/RMS/Var per joint and the Var improvement vs the paper's."""
    gains = reproduction.improvements()
    head = (
        f"{'scenario':<12}{'ctrl':<10}{'MAV j1':>11}{'MAV j2':>11}{'RMS j1':>11}{'RMS j2':>11}"
        f"{'Var j1':>11}{'Var j2':>11}   {'ΔVar% j1 (paper)':>18} {'ΔVar% j2 (paper)':>18}"
    )
    lines = [
        "Tracking over the last 3 reference cycles (rad, rad²); ΔVar% = improvement over TDC",
        head,
        "-" * len(head),
    ]
    for scenario, by_ctrl in reproduction.metrics.items():
        paper = PAPER["improvement_var_pct"].get(scenario)
        for name, m in by_ctrl.items():
            cells = [f"{x:11.3e}" for x in (*m.MAV[:2], *m.RMS[:2], *m.Var[:2])]
            row = f"{scenario:<12}{name:<10}{''.join(cells)}"
            if name in gains.get(scenario, {}):
                ours = gains[scenario][name]
                ref = paper if (name == "fcc" and paper) else [None, None]
                parts = []
                for j in range(min(2, len(ours))):
                    tail = f"({ref[j]:.3f})" if ref[j] is not None else ""
                    parts.append(f"{ours[j]:9.3f} {tail:>8}")
                row += "   " + " ".join(f"{p:>18}" for p in parts)
            lines.append(row)
    return "\n".join(lines)


def prepare_output(directory: str | os.PathLike[str], force: bool) -> tuple[Path, Path]:
    """Check ``directory`` may be written and create a staging sibling for atomic output.

    Returns:
        (target, staging): write into ``staging``, then :func:`commit_output`.

    Raises:
        OutputExistsError: When ``directory`` exists and is not empty and ``force`` is off.
    """
    target = Path(directory)
    if target.exists() and (not target.is_dir() or any(target.iterdir())) and not force:
        raise OutputExistsError(
            f"--out {str(target)!r}: already exists and is not empty; "
            "choose another directory or pass --force to replace it"
        )
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=target.parent))
    return target, staging


@contextlib.contextmanager
def staged_output(directory: str | os.PathLike[str], force: bool) -> Iterator[Path]:
    """Yield a staging directory that replaces ``directory`` only if the block succeeds.

    On any exception (Ctrl-C included) the staging directory is removed and
    ``directory`` is left as it was.

    Raises:
        OutputExistsError: As :func:`prepare_output`.
    """
    target, staging = prepare_output(directory, force)
    try:
        yield staging
        commit_output(target, staging)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def commit_output(target: Path, staging: Path) -> None:
    """Replace ``target`` by the finished ``staging`` directory."""
    if target.exists():
        if target.is_dir():
            shutil.rmtree(target)
        else:
            target.unlink()
    os.replace(staging, target)


def _write_run(result: Result, run_dir: Path) -> None:
    """Write one run's ``timeseries.npz`` and ``config.json`` into ``run_dir`` (a job)."""
    result.write_into(run_dir)


def write_reproduction(
    reproduction: Reproduction, directory: Path, executor: Executor | None = None
) -> None:
    """Write ``results.json``, ``table.txt`` and every run's time series + config.

    Args:
        reproduction: The reproduction.
        directory: An existing directory; the runs go into ``runs/<scenario>/<controller>/``.
        executor: Writes the runs in parallel (one job per run, each compressing its own
            ``timeseries.npz``); ``None`` writes them here. The files are the same.
    """
    (directory / "results.json").write_text(json.dumps(reproduction.to_json(), indent=2) + "\n")
    (directory / "table.txt").write_text(format_table(reproduction) + "\n")
    (directory / "config.json").write_text(
        json.dumps(config_to_dict(reproduction.base), indent=2) + "\n"
    )
    jobs = []
    for scenario, by_ctrl in reproduction.results.items():
        for name, result in by_ctrl.items():
            run_dir = directory / "runs" / scenario / name
            run_dir.mkdir(parents=True)
            jobs.append(Job(_write_run, (result, run_dir), cost=0.07))
    run_jobs(jobs, executor)
