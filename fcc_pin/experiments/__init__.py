"""Experiments on top of the run layer: the paper's reproduction, studies, robustness.

Fifth stage of the data path: everything here builds configs, runs them with
:func:`fcc_pin.simulate` or on a :class:`fcc_pin.runs.Session`, and measures; the
paper's published numbers and scenarios are in :mod:`~fcc_pin.experiments.paper`;
:mod:`fcc_pin.experiments.analysis` turns what the experiments return into the findings
that the report renders. The metrics live in :mod:`fcc_pin.runs.metrics` (every run's
outcome carries them) and are re-exported here.
"""

from fcc_pin.runs.metrics import Metrics, compute_metrics, improvement

__all__ = ["Metrics", "compute_metrics", "improvement"]
