"""Experiments on top of the loop: metrics, the paper's reproduction, studies, robustness.

Fourth stage of the data path: everything here runs :func:`fcc_pin.simulate` and
measures; the report and the CLI read what it returns.
"""

from fcc_pin.experiments.metrics import Metrics, compute_metrics, improvement

__all__ = ["Metrics", "compute_metrics", "improvement"]
