"""Experiments on top of the loop: metrics, the paper's reproduction, studies, robustness.

Fourth stage of the data path: everything here runs :func:`fcc_pin.simulate` and
measures; :mod:`fcc_pin.experiments.analysis` turns what it returns into the findings
that the report renders.
"""

from fcc_pin.experiments.metrics import Metrics, compute_metrics, improvement

__all__ = ["Metrics", "compute_metrics", "improvement"]
