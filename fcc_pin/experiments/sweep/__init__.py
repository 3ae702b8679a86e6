"""Sweeps at scale: many runs in batches, locally or on a Dask cluster, stored resumably.

The runs themselves go through the run layer (:class:`fcc_pin.runs.Session`: batches
on local processes or Dask, outcomes as :class:`fcc_pin.runs.RunOutcome`).

- :mod:`~fcc_pin.experiments.sweep.spec`: :class:`SweepSpec` (``--grid``, ``--random``,
  ``--lhs``, ``--seeds``), :func:`build_spec` and :func:`expand`; the seeded draws are in
  :mod:`~fcc_pin.experiments.sweep.sampling`.
- :mod:`~fcc_pin.experiments.sweep.store`: the resumable output directory.
- :mod:`~fcc_pin.experiments.sweep.table`: ``sweep.csv`` and the figures' metric.
- :mod:`~fcc_pin.experiments.sweep.aggregate`: :func:`sweep_findings`, what the figure
  draws (:class:`SweepFindings`: the seeds averaged, the unstable points, labels, layout).
- :mod:`~fcc_pin.experiments.sweep.run`: :func:`run_sweep`, all of it in one call.
- :mod:`~fcc_pin.experiments.sweep.progress`: the command line's progress bar.

Example::

    from fcc_pin import load_config
    from fcc_pin.experiments.sweep import build_spec, run_sweep

    base = load_config().with_(sim__duration=5.0)
    spec = build_spec(base, grid=["controller.eta=log:100:1e4:5", "plant.friction.fc=0,50"])
    sweep = run_sweep(spec, base, "eta-fc", workers=2)
    print(sweep.summary())
"""

from fcc_pin.experiments.sweep.aggregate import SweepFindings, sweep_findings
from fcc_pin.experiments.sweep.progress import ProgressBar
from fcc_pin.experiments.sweep.run import SweepRun, run_sweep
from fcc_pin.experiments.sweep.spec import Point, SweepSpec, build_spec, expand
from fcc_pin.experiments.sweep.table import check_metric, metric_label, metric_value

__all__ = [
    "Point",
    "ProgressBar",
    "SweepFindings",
    "SweepRun",
    "SweepSpec",
    "build_spec",
    "check_metric",
    "expand",
    "metric_label",
    "metric_value",
    "run_sweep",
    "sweep_findings",
]
