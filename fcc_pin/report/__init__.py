"""The reproduction report: ``report.md`` and the same content as ``report.html``.

:func:`write_report` turns a :class:`~fcc_pin.experiments.reproduce.Reproduction`, optional
:class:`~fcc_pin.experiments.studies.Studies` and a :class:`~fcc_pin.model.check.ModelCheckReport`
into a Markdown report with

- the setup and every choice the paper leaves open (read from the configs);
- the paper's errata found by the model check;
- per-scenario metric tables and figures;
- every number the paper publishes (:data:`fcc_pin.experiments.paper.PAPER`) next to ours,
  and the paper's two definitions of Var with both readings;
- what the paper claims but never measures: transient and convergence, the TDE error δ
  of eq. 14, smooth and jitter-free control inputs;
- the controllers' orderings, the paper's claims (each quoted, with a verdict) and,
  apart, our own reproduction criteria;
- a discussion in which every sentence is computed from the measured numbers;
- the studies of what the paper leaves open, with their figures and findings.

The HTML file is rendered from the Markdown by :func:`markdown_to_html` (markdown-it-py).

Modules, each importing only those above it:

========================================= ==================================================
:mod:`~fcc_pin.report.labels`             controller labels, colours, order; captions
:mod:`~fcc_pin.report.plotting`           pyplot-free figures, PNG output, decimation
:mod:`~fcc_pin.report.dynamics_figures`   transient, convergence and TDE-error figures
:mod:`~fcc_pin.report.figures`            the paper's figures and their writers
:mod:`~fcc_pin.report.format`             numbers, table cells, pipe tables, images
:mod:`~fcc_pin.report.comparison`         every published number next to ours, orderings
:mod:`~fcc_pin.report.boxplot_claims`     the paper's Fig. 14 claims checked
:mod:`~fcc_pin.report.dynamics_claims`    its transient, TDE-error and input claims checked
:mod:`~fcc_pin.report.claims`             the paper's claims checked (the table)
:mod:`~fcc_pin.report.criteria`           our reproduction criteria (not the paper's)
:mod:`~fcc_pin.report.var_definition`     Var as variance or standard deviation
:mod:`~fcc_pin.report.dynamics_sections`  transient, TDE-error and input sections
:mod:`~fcc_pin.report.discussion`         sentences computed from the numbers
:mod:`~fcc_pin.report.setup_section`      section 1: setup and open choices
:mod:`~fcc_pin.report.sections`           sections 2, 3 and 8: model check, results, studies
:mod:`~fcc_pin.report.markdown`           the whole document (:func:`render_markdown`)
:mod:`~fcc_pin.report.html`               Markdown → HTML page
:mod:`~fcc_pin.report.writer`             :func:`write_report`
:mod:`~fcc_pin.report.render`             the figures as jobs for a process pool
========================================= ==================================================

Only the figure modules import matplotlib, and only the writers that draw import them (on
first use), so the Markdown and HTML side, e.g. the command line's dispatching process
while a pool draws the figures, never loads it. ``write_all_figures`` runs the jobs of
:mod:`~fcc_pin.report.render`, the one import from below.
"""

from __future__ import annotations

from types import ModuleType

from fcc_pin.report.claims import claims_table
from fcc_pin.report.comparison import PAPER_TRIO, flatten_paper, orderings, paper_comparison
from fcc_pin.report.criteria import criteria_table
from fcc_pin.report.discussion import discussion
from fcc_pin.report.html import html_page, markdown_to_html
from fcc_pin.report.markdown import render_markdown
from fcc_pin.report.writer import write_report

__all__ = [
    "PAPER_TRIO",
    "claims_table",
    "criteria_table",
    "discussion",
    "figures",
    "flatten_paper",
    "html_page",
    "markdown_to_html",
    "orderings",
    "paper_comparison",
    "render_markdown",
    "write_report",
]


def __getattr__(name: str) -> ModuleType:
    """``fcc_pin.report.figures`` on first use: importing the package loads no matplotlib."""
    if name == "figures":
        import importlib

        return importlib.import_module("fcc_pin.report.figures")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
