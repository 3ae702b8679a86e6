"""Write the report files: ``report.md``, the same content as ``report.html``, ``results.md``."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from fcc_pin.experiments.analysis.findings import Findings
from fcc_pin.report.html import html_page
from fcc_pin.report.markdown import render_markdown
from fcc_pin.report.results_page import results_page

__all__ = ["write_report"]


def write_report(
    findings: Findings,
    out: str | os.PathLike[str] = ".",
    figures: Sequence[str | os.PathLike[str]] | None = None,
    *,
    embed_images: bool = False,
) -> tuple[Path, Path]:
    """Render ``findings`` into ``out/report.md``, ``out/report.html`` and ``out/results.md``.

    ``results.md`` is the documentation's results page (:mod:`fcc_pin.report.results_page`):
    no wall times, so it is the same on every machine for the same config.

    Args:
        findings: What to report, from :func:`~fcc_pin.experiments.analysis.analyse`.
        out: Output directory (created if missing).
        figures: PNGs already drawn, e.g. by the jobs of
            :func:`~fcc_pin.report.render.figure_jobs` on a pool; ``None`` draws every
            figure here (:func:`~fcc_pin.report.render.write_figures`) into
            ``out/figures``.
        embed_images: Put the PNGs into the HTML as base64 data (a self-contained
            file) instead of relative links.

    Returns:
        ``(report.md, report.html)`` paths.
    """
    directory = Path(out)
    directory.mkdir(parents=True, exist_ok=True)
    if figures is None:
        from fcc_pin.report.render import write_figures

        paths = write_figures(findings, directory / "figures")
    else:
        paths = [Path(f) for f in figures]
    text = render_markdown(findings, directory, paths)
    md_path = directory / "report.md"
    md_path.write_text(text, encoding="utf-8")
    html_path = directory / "report.html"
    html_path.write_text(
        html_page(text, base=directory if embed_images else None), encoding="utf-8"
    )
    (directory / "results.md").write_text(results_page(findings) + "\n", encoding="utf-8")
    return md_path, html_path
