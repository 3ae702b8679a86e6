"""The run layer: the one place that runs many simulations (and creates pools).

Fourth stage of the data path, between the loop and the experiments: a
:class:`Session` plans configs into batches of similar runs (:mod:`~fcc_pin.runs.plan`),
deduplicates identical typed configs by a stable hash, and runs the batches on the lockstep engine
(:func:`~fcc_pin.loop.batch.simulate_batch`) in this process, on local spawn workers
(:mod:`~fcc_pin.runs.local`, a lost worker's batch retried) or on a Dask cluster
(:mod:`~fcc_pin.runs.cluster`). Every run comes back as one :class:`RunOutcome`
(:mod:`~fcc_pin.runs.outcome`): metrics (:mod:`~fcc_pin.runs.metrics`), saturation,
status, config and optionally the full result, or the failure with its message.
:class:`Job` s run arbitrary module-level functions on the same workers.

Nothing else in the package imports ``concurrent.futures``, ``multiprocessing`` or
``distributed``.
"""

from typing import TYPE_CHECKING

from fcc_pin.lazy import lazy_exports

if TYPE_CHECKING:  # imported on first use: fcc_pin.runs.estimate stays cheap
    from fcc_pin.runs.jobs import Job
    from fcc_pin.runs.metrics import Metrics, compute_metrics, improvement
    from fcc_pin.runs.outcome import STATUSES, RunOutcome, Status, error_message, outcome_from
    from fcc_pin.runs.plan import config_hash, plan_batches, run_cost, similarity_key
    from fcc_pin.runs.session import Session, check_options, run_jobs, start_jobs

_FROM = {
    "fcc_pin.runs.jobs": ("Job",),
    "fcc_pin.runs.metrics": ("Metrics", "compute_metrics", "improvement"),
    "fcc_pin.runs.outcome": ("STATUSES", "RunOutcome", "Status", "error_message", "outcome_from"),
    "fcc_pin.runs.plan": ("config_hash", "plan_batches", "run_cost", "similarity_key"),
    "fcc_pin.runs.session": ("Session", "check_options", "run_jobs", "start_jobs"),
}
__getattr__, __dir__ = lazy_exports(__name__, {n: m for m, ns in _FROM.items() for n in ns})

__all__ = [
    "STATUSES",
    "Job",
    "Metrics",
    "RunOutcome",
    "Session",
    "Status",
    "check_options",
    "compute_metrics",
    "config_hash",
    "error_message",
    "improvement",
    "outcome_from",
    "plan_batches",
    "run_cost",
    "run_jobs",
    "similarity_key",
    "start_jobs",
]
