"""Long work says how long: the cost model, a calibrated wall-time estimate, a progress bar.

Three parts, a shared leaf below every stage (it imports nothing of ``fcc_pin`` but
:mod:`fcc_pin.errors`):

- **The cost model** (:func:`run_cost`, in *units*: one semi-implicit-Euler sub-step of
  the paper's arm): control periods × (:data:`PERIOD_OVERHEAD` + sub-steps ×
  :data:`INTEGRATOR_COST`). The run layer schedules the longest batches first with it
  (:mod:`fcc_pin.runs.plan` re-exports it).
- **The estimate**: machines differ up to 3×, so a unit is calibrated in this process:
  :func:`aba_seconds` times :data:`CALIBRATION_CALLS` bare ``pinocchio.aba`` calls on
  the run's model (≈ 1 ms), and a unit costs :data:`ABA_PER_UNIT` of them
  (:func:`seconds_of`). Runs in lockstep batches cost :data:`BATCH_FACTOR` of that per
  run, and workers share the sum (:func:`many_seconds`). A busy machine gives each
  process only a share of a core, measured over :data:`SHARE_WINDOW` (:func:`share_now`,
  :func:`cpu_share`), which divides the time.
  :func:`fcc_pin.runs.estimate.estimate_seconds` does all of it for typed configs.
- **What the user sees**, only after :func:`configure` enabled it (the command line does,
  unless ``--quiet``; a library call prints nothing): :func:`announce` prints one line on
  stderr, ``fcc-pin: <what>: about 3 h 10 min of wall time (estimated …)``, when the
  estimate exceeds :data:`THRESHOLD` seconds, before the work starts — once per command:
  the first estimate made after :func:`configure` is the command's, so a stage that
  announces its own runs inside a larger command (the studies inside ``reproduce
  --studies``) stays silent; :func:`bar` draws a tqdm progress bar with an ETA, only when
  the stream is a terminal; :func:`message` prints a status line without breaking an
  open bar.

Any long loop can use the same API (e.g. ``fcc-pin benchmark``)::

    from fcc_pin import progress

    progress.announce("benchmark", estimate_s)         # one line when > 10 s
    with progress.bar(total=n_cases, unit="case", desc="benchmark") as update:
        for i, case in enumerate(cases):
            run(case)
            update(i + 1, n_cases)                       # done, total

``update(done, total)`` is also the ``progress`` callback of
:meth:`fcc_pin.runs.Session.run`, :func:`fcc_pin.simulate` (in control periods),
:func:`fcc_pin.pipeline.sweep` and the tuning functions.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TextIO

__all__ = [
    "ABA_PER_UNIT",
    "BATCH_FACTOR",
    "CALIBRATION_CALLS",
    "INTEGRATOR_COST",
    "PERIOD_OVERHEAD",
    "SHARE_WINDOW",
    "THRESHOLD",
    "WORKER_START",
    "Bar",
    "aba_seconds",
    "announce",
    "batch_factor",
    "bar",
    "configure",
    "cpu_share",
    "enabled",
    "estimate_line",
    "format_duration",
    "many_seconds",
    "message",
    "pending",
    "periods",
    "run_cost",
    "seconds_of",
    "share_now",
]

INTEGRATOR_COST: dict[str, float] = {"semi-implicit-euler": 1.0, "rk4": 5.0, "sticking": 0.7}
"""Loop time per sub-step relative to semi-implicit Euler.

Fitted to docs/performance.md's loop times at 10 sub-steps with :data:`PERIOD_OVERHEAD`
= 2 (paper arm: sticking 17.1, semi-implicit Euler 23.1, RK4 99.4 µs per period; UR5
and Panda give 0.74 and 0.76 for sticking).
"""

PERIOD_OVERHEAD = 2.0
"""Per-period cost of the controller and sensing, in semi-implicit-Euler sub-steps."""

ABA_PER_UNIT = 2.14
"""Wall time of one cost unit in bare ``pinocchio.aba`` calls of the run's model.

The paper arm's semi-implicit-Euler loop: 23.1 µs per period of 12 units over a 0.9 µs
``aba`` (docs/performance.md). The 6- and 7-DoF arms measure 1.4-1.5, so their estimates
run high by up to 1.5×, never low.
"""

BATCH_FACTOR: dict[str, float] = {"semi-implicit-euler": 0.32, "rk4": 0.32, "sticking": 0.68}
"""Wall time per run in a lockstep batch relative to alone, per integrator.

docs/sweeps.md's throughput (200 paper runs, one process): sticking 47.5 / 70.3 s,
semi-implicit Euler 30.2 / 94.0 s; RK4 (four batched ABA per sub-step) is taken as
semi-implicit Euler.
"""

WORKER_START = 3.0
"""Seconds to start local worker processes (imports, the kernels' cache; in parallel)
with a whole core each.

The stability evaluator measured ≈ 1.5 s per worker on the quiet 2-core machine. It is
CPU work, so a busy machine takes longer: the estimate divides it by the share of a
core each worker gets (:func:`cpu_share`).
"""

CALIBRATION_CALLS = 200
"""Bare ``aba`` calls timed by :func:`aba_seconds` (≈ 1 ms)."""

SHARE_WINDOW = 0.05
"""Wall time (s) over which :func:`share_now` measures this process's share of a core."""

THRESHOLD = 10.0
"""Estimates above this (s) are announced."""


def _section(data: Mapping[str, Any], name: str) -> Mapping[str, Any]:
    value = data.get(name, {})
    return value if isinstance(value, Mapping) else {}


def periods(data: Mapping[str, Any]) -> float:
    """Control periods of a run: ``sim.duration / sim.period`` (0 if unreadable)."""
    sim = _section(data, "sim")
    try:
        steps = float(sim.get("duration", 20.0)) / float(sim.get("period", 1e-3))
    except (TypeError, ValueError, ZeroDivisionError):
        return 0.0
    return steps if math.isfinite(steps) and steps > 0.0 else 0.0


def run_cost(data: Mapping[str, Any]) -> float:
    """Cost of a run in units (semi-implicit-Euler sub-steps of the paper's arm).

    Proportional to the control periods times the work per period: a fixed
    :data:`PERIOD_OVERHEAD` plus the sub-steps weighted by :data:`INTEGRATOR_COST`
    (0 for a config whose numbers cannot be read).

    Args:
        data: A config dict (missing keys take the defaults: 20 s, 1 ms, 10 sub-steps,
            sticking).
    """
    plant, sim = _section(data, "plant"), _section(data, "sim")
    factor = INTEGRATOR_COST.get(str(plant.get("integrator", "sticking")), 1.0)
    try:
        steps = float(sim.get("duration", 20.0)) / float(sim.get("period", 1e-3))
        cost = steps * (PERIOD_OVERHEAD + factor * float(sim.get("substeps", 10)))
    except (TypeError, ValueError, ZeroDivisionError):
        return 0.0
    return cost if math.isfinite(cost) and cost > 0.0 else 0.0


def aba_seconds(model: Any, calls: int = CALIBRATION_CALLS) -> float:
    """Seconds of one bare ``pinocchio.aba`` call on ``model`` in this process, now.

    The best of four blocks of ``calls / 4`` calls at the neutral configuration, so a
    busy moment of the machine does not inflate it.

    Args:
        model: A ``pinocchio.Model``.
        calls: Calls in all (≥ 4).
    """
    import numpy as np
    import pinocchio as pin

    data = model.createData()
    q = pin.neutral(model)
    v, tau = np.zeros(model.nv), np.zeros(model.nv)
    block = max(1, calls // 4)
    pin.aba(model, data, q, v, tau)
    best = math.inf
    for _ in range(4):
        started = time.perf_counter()
        for _ in range(block):
            pin.aba(model, data, q, v, tau)
        best = min(best, (time.perf_counter() - started) / block)
    return best


def share_now(model: Any, window: float = SHARE_WINDOW) -> float:
    """Share of a core this process gets now (0 < share ≤ 1), measured.

    Busy ``pinocchio.aba`` calls for ``window`` seconds of wall time, several scheduler
    slices: the CPU time they got over the wall time they took. :func:`aba_seconds`
    times bursts shorter than a slice, so it sees the machine's speed, not how busy it
    is; this sees how busy it is.

    Args:
        model: A ``pinocchio.Model``.
        window: Wall time (s) of the measurement.
    """
    import numpy as np
    import pinocchio as pin

    data = model.createData()
    q, zero = pin.neutral(model), np.zeros(model.nv)
    wall, cpu = time.perf_counter(), time.process_time()
    while time.perf_counter() - wall < window:
        for _ in range(20):
            pin.aba(model, data, q, zero, zero)
    share = (time.process_time() - cpu) / (time.perf_counter() - wall)
    return min(1.0, max(share, 1e-3))


def cpu_share(
    processes: int = 1, alone: float = 1.0, load: float | None = None, cores: int | None = None
) -> float:
    """Share of a core each of ``processes`` busy processes about to start will get.

    Other busy processes ``B`` on ``cores`` cores ``C`` give each of ``B + processes``
    runnable ones ``C / (B + processes)`` of a core, at most one. ``B`` comes from the
    share measured alone (:func:`share_now`), ``alone = C / (B + 1)``; when that is a
    whole core (≥ 0.95: ``B ≤ C − 1``) from the 1-minute load average, at most ``C − 1``.

    Args:
        processes: The busy processes about to start (the workers; 1 alone).
        alone: The share one process gets now (:func:`share_now`).
        load: The load average (``None``: :func:`os.getloadavg`; 0 where there is none).
        cores: Cores (``None``: :func:`os.cpu_count`).
    """
    cores = (os.cpu_count() or 1) if cores is None else cores
    if alone < 0.95:
        busy = cores / alone - 1.0
    else:
        if load is None:
            try:
                load = os.getloadavg()[0]
            except (AttributeError, OSError):  # no load average on this system
                load = 0.0
        busy = min(cores - 1.0, load)
    return min(1.0, cores / (busy + max(1, processes)))


def seconds_of(data: Mapping[str, Any], aba_s: float, *, batched: bool = False) -> float:
    """Estimated wall time (s) of one run, from its cost and the calibrated ``aba`` time.

    Args:
        data: A config dict.
        aba_s: Seconds of one bare ``aba`` on the run's model (:func:`aba_seconds`).
        batched: The run steps in a lockstep batch (× :data:`BATCH_FACTOR`).
    """
    integrator = str(_section(data, "plant").get("integrator", "sticking"))
    factor = BATCH_FACTOR.get(integrator, 1.0) if batched else 1.0
    return run_cost(data) * factor * ABA_PER_UNIT * aba_s


def batch_factor(integrator: str, size: int) -> float:
    """Wall time per run in a lockstep batch of ``size`` runs relative to alone.

    :data:`BATCH_FACTOR` for large batches; a batch also has a fixed part of about one
    run's overhead, spread over its runs: ``f + (1 − f) / size`` (1 alone).

    Args:
        integrator: The runs' ``plant.integrator``.
        size: Runs in the batch (≥ 1).
    """
    factor = BATCH_FACTOR.get(integrator, 1.0)
    return factor + (1.0 - factor) / max(1, size)


def many_seconds(
    datas: Sequence[Mapping[str, Any]],
    aba_s: float | Sequence[float],
    workers: int = 1,
    *,
    batched: bool = True,
    sizes: Sequence[int] | None = None,
) -> float:
    """Estimated wall time (s) of many runs on ``workers`` parallel workers.

    The runs' batched times summed and shared by the workers, but never less than the
    longest run (which one worker must do alone).

    Args:
        datas: Config dicts.
        aba_s: Seconds of one bare ``aba`` (:func:`aba_seconds`), or one per run (runs
            of several robots).
        workers: Workers that really run in parallel (≥ 1; cores, not processes).
        batched: The runs step in lockstep batches (more than one run).
        sizes: The size of each run's batch (:func:`batch_factor`); ``None``: large
            batches (:data:`BATCH_FACTOR`).
    """
    if not datas:
        return 0.0
    together = batched and len(datas) > 1
    floors = [aba_s] * len(datas) if isinstance(aba_s, (int, float)) else list(aba_s)
    times = [seconds_of(d, f) for d, f in zip(datas, floors, strict=True)]
    if together:
        integrators = [str(_section(d, "plant").get("integrator", "sticking")) for d in datas]
        given = sizes if sizes is not None else [0] * len(datas)
        factors = [BATCH_FACTOR.get(i, 1.0) if sizes is None else batch_factor(i, k)
                   for i, k in zip(integrators, given, strict=True)]  # fmt: skip
        times = [t * f for t, f in zip(times, factors, strict=True)]
    return max(sum(times) / max(1, min(workers, len(datas))), max(times))


def format_duration(seconds: float) -> str:
    """A duration for people: ``8.2 s``, ``4 min 10 s``, ``3 h 05 min``, ``116 days``."""
    if not math.isfinite(seconds):
        return "forever"
    if seconds < 60.0:
        return f"{seconds:.1f} s"
    if seconds < 3600.0:
        minutes, secs = divmod(int(round(seconds)), 60)
        return f"{minutes} min {secs:02d} s"
    if seconds < 86400.0 * 2:
        hours, minutes = divmod(int(round(seconds / 60.0)), 60)
        return f"{hours} h {minutes:02d} min"
    return f"{seconds / 86400.0:.3g} days"


def estimate_line(what: str, seconds: float) -> str:
    """The announcement of an estimate: ``fcc-pin: <what>: about … of wall time (…)``."""
    return (
        f"fcc-pin: {what}: about {format_duration(seconds)} of wall time "
        "(estimated from this machine's speed; --quiet hides this)"
    )


@dataclass
class _Settings:
    enabled: bool = False
    stream: TextIO | None = None
    open_bars: int = 0
    announced: bool = False

    def out(self) -> TextIO:
        return self.stream if self.stream is not None else sys.stderr


_SETTINGS = _Settings()


def configure(enabled: bool, stream: TextIO | None = None) -> None:
    """Turn the estimate lines, bars and messages on or off (off by default).

    Args:
        enabled: Print them (the command line: ``not --quiet``).
        stream: Where (``None``: ``sys.stderr`` at the time of printing).
    """
    _SETTINGS.enabled = enabled
    _SETTINGS.stream = stream
    _SETTINGS.announced = False


def enabled() -> bool:
    """Whether :func:`announce`, :func:`bar` and :func:`message` print anything."""
    return _SETTINGS.enabled


def pending() -> bool:
    """Whether an estimate is still to be made: printing is on and none was made yet.

    Callers skip the calibration and the pricing when this is false.
    """
    return _SETTINGS.enabled and not _SETTINGS.announced


def announce(what: str, seconds: float, threshold: float = THRESHOLD) -> bool:
    """Print :func:`estimate_line` when :func:`pending` and ``seconds`` > ``threshold``.

    The first call after :func:`configure` is the command's estimate, printed or not
    (≤ ``threshold``: the command is short); later calls print nothing.

    Returns:
        Whether the line was printed.
    """
    if not pending():
        return False
    _SETTINGS.announced = True
    if not seconds > threshold:
        return False
    _write(estimate_line(what, seconds))
    return True


def message(text: str) -> None:
    """Print a status line on the stream when enabled (above an open bar)."""
    if _SETTINGS.enabled:
        _write(text)


def _write(text: str) -> None:
    """One line on the stream, above an open bar (tqdm redraws it below)."""
    stream = _SETTINGS.out()
    if _SETTINGS.open_bars:
        from tqdm import tqdm

        tqdm.write(text, file=stream)
    else:
        print(text, file=stream, flush=True)


class Bar:
    """``update(done, total)`` callback drawing a tqdm bar (rate, ETA) on a terminal.

    A no-op unless printing is enabled (:func:`configure`) and the stream is a terminal;
    a context manager that closes the bar. ``done`` and ``total`` are absolute counts:
    the bar jumps to ``initial + done`` of ``initial + total``. A bar of unknown total
    (0: the work's size is known only once it runs) opens at its first update, so an
    estimate line printed in between comes first.
    """

    def __init__(self, total: float, unit: str, desc: str = "", initial: int = 0) -> None:
        stream = _SETTINGS.out()
        self.initial = initial
        self.shown = _SETTINGS.enabled and bool(getattr(stream, "isatty", lambda: False)())
        self._tqdm: Any = None
        self._args = (unit, desc)
        if self.shown and total > 0:
            self._open(total)

    def _open(self, total: float) -> None:
        from tqdm import tqdm

        unit, desc = self._args
        self._tqdm = tqdm(total=self.initial + total, unit=unit, desc=desc or None,
                          initial=self.initial, file=_SETTINGS.out(), dynamic_ncols=True,
                          unit_scale=total >= 1e5)  # fmt: skip
        _SETTINGS.open_bars += 1

    def __call__(self, done: float, total: float) -> None:
        """Show ``done`` of ``total`` (without :attr:`initial`)."""
        if not self.shown:
            return
        if self._tqdm is None:
            self._open(total)
        whole = self.initial + total
        if self._tqdm.total != whole:
            self._tqdm.total = whole
        self._tqdm.update(self.initial + done - self._tqdm.n)

    def close(self) -> None:
        """End the bar (idempotent; a closed bar no longer draws)."""
        self.shown = False
        if self._tqdm is not None:
            self._tqdm.close()
            self._tqdm = None
            _SETTINGS.open_bars -= 1

    def __enter__(self) -> Bar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def bar(total: float, unit: str = "run", desc: str = "", initial: int = 0) -> Bar:
    """A :class:`Bar` over ``total`` units (``initial`` already done before, e.g. resumed).

    Args:
        total: Units of work to do now (runs, control periods, cases …).
        unit: Their name, singular (tqdm shows ``unit/s``).
        desc: A short label in front of the bar.
        initial: Units done before this run (shown, not counted in the rate).
    """
    return Bar(total, unit, desc, initial)
