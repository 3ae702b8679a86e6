"""Write the report files: ``report.md`` and the same content as ``report.html``."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fcc_pin.experiments.reproduce import Reproduction
from fcc_pin.report.html import html_page
from fcc_pin.report.markdown import render_markdown

if TYPE_CHECKING:
    from fcc_pin.experiments.studies import Studies
    from fcc_pin.experiments.transient import Transients
    from fcc_pin.model.check import ModelCheckReport

__all__ = ["write_report"]


def write_report(
    reproduction: Reproduction,
    studies: Studies | None = None,
    model_check_report: ModelCheckReport | None = None,
    directory: str | os.PathLike[str] = ".",
    figures: Sequence[str | os.PathLike[str]] | None = None,
    *,
    embed_images: bool = False,
    timings: Mapping[str, float] | None = None,
    transients: Transients | None = None,
    substep_check: Any = None,
) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``directory``.

    Args:
        reproduction: A :class:`~fcc_pin.experiments.reproduce.Reproduction`.
        studies: Optional :class:`~fcc_pin.experiments.studies.Studies` (section 8).
        model_check_report: Optional :class:`~fcc_pin.model.check.ModelCheckReport`
            (section 2); ``None`` leaves the section as "Not run".
        directory: Output directory (created if missing).
        figures: PNGs to embed, e.g. from :func:`fcc_pin.report.figures.write_all_figures`.
            ``None`` writes all figures (and the studies') into ``directory/figures``.
            Study, transient and TDE-error figures missing from a given list are written
            there too.
        embed_images: Put the PNGs into the HTML as base64 data (a self-contained
            file) instead of relative links.
        timings: Extra wall times (label → s) to state in the report's header.
        transients: Optional :class:`~fcc_pin.experiments.transient.Transients` (the
            transient and convergence section, its figures and claims).
        substep_check: Optional
            :class:`~fcc_pin.experiments.substep_check.SubstepCheck` (section 8).

    Returns:
        ``(report.md, report.html)`` paths.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = _figure_paths(reproduction, studies, directory, figures)
    have = {p.name for p in paths}
    if "tde_error.png" not in have or (transients is not None and "convergence.png" not in have):
        from fcc_pin.report.dynamics_figures import write_dynamics_figures  # matplotlib

        written = write_dynamics_figures(reproduction, transients, directory / "figures")
        paths += [p for p in written if p.name not in have]
    text = render_markdown(
        reproduction, studies, model_check_report, directory, paths, timings, transients,
        substep_check,
    )
    md_path = directory / "report.md"
    md_path.write_text(text, encoding="utf-8")
    html_path = directory / "report.html"
    html_path.write_text(
        html_page(text, base=directory if embed_images else None), encoding="utf-8"
    )
    return md_path, html_path


def _figure_paths(
    reproduction: Reproduction,
    studies: Studies | None,
    directory: Path,
    figures: Sequence[str | os.PathLike[str]] | None,
) -> list[Path]:
    """The report's PNGs: ``figures``, plus whatever is missing written to ``directory/figures``.

    ``None`` writes every figure; otherwise only the studies' figures absent from the list
    are written.
    """
    if figures is None:
        from fcc_pin.report.figures import write_all_figures  # matplotlib

        return write_all_figures(reproduction, directory / "figures", studies=studies)
    paths = [Path(f) for f in figures]
    if studies is not None:
        have = {p.name for p in paths}
        if any(s.figure_name not in have for s in studies):
            from fcc_pin.report.study_figures import write_study_figures

            written = write_study_figures(studies, directory / "figures")
            paths += [p for p in written if p.name not in have]
    return paths
