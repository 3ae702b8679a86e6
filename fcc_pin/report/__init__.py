"""The reproduction report, rendered from :class:`Findings`: figures, Markdown and HTML.

The analysis stage (:func:`fcc_pin.experiments.analysis.analyse`) computes every number,
verdict and sentence; this package only renders them. :func:`write_report` turns a
:class:`~fcc_pin.experiments.analysis.findings.Findings` into ``report.md`` and
``report.html`` with

- the setup and every choice the paper leaves open (read from the configs);
- the paper's errata found by the model check;
- per-scenario metric tables and figures;
- every number the paper publishes next to ours, and the paper's two definitions of
  Var with both readings;
- what the paper claims but never measures: transient and convergence, the TDE error δ
  of eq. 14, smooth and jitter-free control inputs;
- the controllers' orderings, the paper's claims (each quoted, with a verdict) and,
  apart, our own reproduction criteria;
- a discussion in which every sentence is computed from the measured numbers;
- the studies of what the paper leaves open, with their figures and findings.

The HTML file is rendered from the Markdown by :func:`markdown_to_html` (markdown-it-py).
The report's figures have one entry point, :mod:`~fcc_pin.report.render`
(:func:`~fcc_pin.report.render.figure_jobs` for a pool,
:func:`~fcc_pin.report.render.write_figures` here).

Modules, each importing only those above it (and, from the experiments, only
:mod:`fcc_pin.experiments.analysis.findings`):

========================================= ==================================================
:mod:`~fcc_pin.report.labels`             controller labels, colours, order; captions
:mod:`~fcc_pin.report.plotting`           pyplot-free figures, PNG output, decimation
:mod:`~fcc_pin.report.dynamics_figures`   transient, convergence and TDE-error figures
:mod:`~fcc_pin.report.figures`            the paper's figures and their writers
:mod:`~fcc_pin.report.study_figures`      one figure per study
:mod:`~fcc_pin.report.render`             every figure of the report, as jobs or here
:mod:`~fcc_pin.report.format`             table cells, pipe tables, images
:mod:`~fcc_pin.report.var_definition`     Var as variance or standard deviation
:mod:`~fcc_pin.report.dynamics_sections`  transient, TDE-error and input sections
:mod:`~fcc_pin.report.setup_section`      section 1: setup and open choices
:mod:`~fcc_pin.report.sections`           sections 2, 3 and 8: model check, results, studies
:mod:`~fcc_pin.report.markdown`           the whole document (:func:`render_markdown`)
:mod:`~fcc_pin.report.html`               Markdown → HTML page
:mod:`~fcc_pin.report.writer`             :func:`write_report`
========================================= ==================================================

The figures of the other commands draw values computed before them (types of
:mod:`fcc_pin.experiments.analysis.findings`): :mod:`~fcc_pin.report.sweep_figures` a
sweep's ``SweepFindings``, :mod:`~fcc_pin.report.stability_figures` the stability
analysis's (η, L) ``Region`` and :mod:`~fcc_pin.report.robustness_figures` a
``Robustness``.

Only the figure modules import matplotlib, and only when they draw, so the Markdown and
HTML side, e.g. the command line's dispatching process while a pool draws the figures,
never loads it.
"""

from __future__ import annotations

from types import ModuleType

from fcc_pin.report.html import html_page, markdown_to_html
from fcc_pin.report.markdown import render_markdown
from fcc_pin.report.writer import write_report

__all__ = [
    "figures",
    "html_page",
    "markdown_to_html",
    "render_markdown",
    "write_report",
]


def __getattr__(name: str) -> ModuleType:
    """``fcc_pin.report.figures`` on first use: importing the package loads no matplotlib."""
    if name == "figures":
        import importlib

        return importlib.import_module("fcc_pin.report.figures")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
