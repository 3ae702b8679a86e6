"""Figures, studies and the report on a quick (4-s) reproduction."""

from __future__ import annotations

import dataclasses
import html
import re
import struct
import sys
from pathlib import Path

import numpy as np
import pytest

from fcc_pin.config import load_config
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.errors import FccPinError
from fcc_pin.experiments.reproduce import PAPER, Reproduction, run_reproduction
from fcc_pin.experiments.studies import STUDY_KEYS, InlineExecutor, run_studies
from fcc_pin.model.check import check_model
from fcc_pin.report import (
    claims_table,
    flatten_paper,
    html_page,
    markdown_to_html,
    orderings,
    paper_comparison,
    write_report,
)
from fcc_pin.report.figures import (
    FIGURE_KINDS,
    controller_label,
    decimate_minmax,
    write_all_figures,
    write_scenario_figures,
)

QUICK = ["sim.duration=4", "metrics.window_periods=0.5"]


def _quick_reproduction() -> Reproduction:
    base = load_config(None, QUICK)
    rep = run_reproduction(base, controllers=("tdc", "fcc"))
    # whatever other controllers exist and run stably join in (they may be work in progress)
    for name in ("ntsm", "fls", "ivf", "ctc"):
        if name not in CONTROLLERS:
            continue
        try:
            extra = run_reproduction(base, controllers=(name,))
        except (FccPinError, TypeError, ValueError):
            continue
        for scenario in extra.metrics:
            rep.metrics[scenario][name] = extra.metrics[scenario][name]
            rep.results[scenario][name] = extra.results[scenario][name]
    return rep


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> dict:
    out = tmp_path_factory.mktemp("report")
    rep = _quick_reproduction()
    studies = run_studies(rep.base, quick=True)  # default: 2-process spawn pool
    figures = write_all_figures(rep, out / "figures", studies=studies)
    md, html_path = write_report(rep, studies, check_model(n_states=50), out, figures)
    return {
        "rep": rep,
        "studies": studies,
        "figures": figures,
        "out": out,
        "md": md.read_text(encoding="utf-8"),
        "html": html_path.read_text(encoding="utf-8"),
    }


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_every_figure_is_a_readable_png(written: dict) -> None:
    rep, figures = written["rep"], written["figures"]
    names = {p.name for p in figures}
    expected = {f"{s}_{k}.png" for s in rep.results for k in FIGURE_KINDS}
    expected |= {"improvement_vs_paper.png", "rms_vs_friction.png"}
    expected |= {f"study_{k}.png" for k in STUDY_KEYS}
    assert expected <= names
    for path in figures:
        assert path.is_file()
        width, height = _png_size(path)
        assert 600 <= width <= 3000 and 300 <= height <= 2000, (path.name, width, height)
        assert path.stat().st_size > 15_000, path.name
    if "matplotlib.pyplot" in sys.modules:  # no figure leaked into pyplot's global state
        assert sys.modules["matplotlib.pyplot"].get_fignums() == []


def test_report_has_a_row_for_every_published_number(written: dict) -> None:
    md = written["md"]
    keys = flatten_paper(PAPER)
    assert len(keys) >= 13
    comparison = {r["key"]: r for r in paper_comparison(written["rep"])}
    for key, value in keys:
        rows = [line for line in md.splitlines() if line.startswith(f"| `{key}` |")]
        assert len(rows) == 1, key
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", rows[0])[1:-1]]
        assert float(cells[2]) == pytest.approx(value, rel=1e-6), key
        ours = comparison[key]["ours"]
        assert ours is not None and np.isfinite(ours), key
        assert comparison[key]["ratio"] == pytest.approx(ours / value)
    gains = written["rep"].improvements()
    assert comparison["improvement_var_pct.normal.j2"]["ours"] == pytest.approx(
        gains["normal"]["fcc"][1]
    )
    assert comparison["average_improvement_pct.abstract"]["ours"] == pytest.approx(
        np.mean([x for s in gains for x in gains[s]["fcc"]])
    )


def test_html_carries_the_same_tables_and_the_images(written: dict) -> None:
    md, html_text, out = written["md"], written["html"], written["out"]
    md_images = re.findall(r"^!\[[^\]]*\]\(([^)]+)\)$", md, flags=re.M)
    srcs = re.findall(r'<img src="([^"]+)"', html_text)
    assert srcs == md_images and len(srcs) == len(written["figures"])
    for src in srcs:
        assert not src.startswith("/") and (out / src).is_file()
    n_tables = sum(1 for i, line in enumerate(md.splitlines()) if re.match(r"^\|---", line))
    assert html_text.count("<table>") == n_tables >= 10
    assert "|---|" not in html_text and "<th>key</th>" in html_text
    assert html_text.startswith("<!DOCTYPE html>") and html_text.rstrip().endswith("</html>")
    for key, _ in flatten_paper(PAPER):
        assert f"<code>{key}</code>" in html_text


def test_discussion_agrees_with_the_metrics(written: dict) -> None:
    rep, md = written["rep"], written["md"]
    for field in ("RMS", "Var"):
        m = re.search(
            rf"FCC has the lowest mean {field} over the joints in (\d+)/(\d+) scenarios", md
        )
        assert m, field
        lowest = {s: min(by, key=lambda n: np.mean(getattr(by[n], field)))
                  for s, by in rep.metrics.items()}  # fmt: skip
        assert int(m.group(1)) == sum(1 for n in lowest.values() if n == "fcc")
        assert int(m.group(2)) == len(rep.metrics)
    for scenario, by in rep.metrics.items():
        m = re.search(rf"`{scenario}`: lowest mean RMS: (\w+) \(([^ ]+) rad\); highest: (\w+)", md)
        assert m, scenario
        best = min(by, key=lambda n: np.mean(by[n].RMS))
        worst = max(by, key=lambda n: np.mean(by[n].RMS))
        assert m.group(1) == controller_label(best) and m.group(3) == controller_label(worst)
        assert float(m.group(2)) == pytest.approx(np.mean(by[best].RMS), rel=1e-3)
        row = next(line for line in md.splitlines() if line.startswith(f"| `{scenario}` | "))
        assert " < ".join(controller_label(n) for n in orderings(by, "RMS")) in row
    gains = rep.improvements()
    for j in range(2):
        seq = [gains[s]["fcc"][j] for s in ("none", "normal", "significant")]
        grows = seq[0] < seq[1] < seq[2]
        verb = "grows" if grows else "does not grow"
        assert f"Joint {j + 1}: the improvement {verb} monotonically with friction" in md


def test_claims_are_computed_from_the_data(written: dict) -> None:
    rep = written["rep"]
    claims = {c["claim"]: c for c in claims_table(rep)}
    none = rep.metrics["none"]
    smaller = all(
        np.all(np.array(getattr(none["fcc"], f)) < np.array(getattr(none["tdc"], f)))
        for f in ("MAV", "RMS", "Var")
    )
    assert (
        claims["Without friction FCC's tracking errors are smaller than TDC's"]["holds"] is smaller
    )
    gains = rep.improvements()
    for j in range(2):
        seq = [gains[s]["fcc"][j] for s in ("none", "normal", "significant")]
        claim = claims[f"FCC's improvement over TDC grows with friction, joint {j + 1}"]
        assert claim["holds"] is bool(seq[0] < seq[1] < seq[2])
    ordering = claims["Under friction the ordering is FCC < NTSM < TDC (smaller error first)"]
    if "ntsm" not in rep.metrics["normal"]:
        assert ordering["holds"] is None
    else:
        expect = all(
            [n for n in orderings(rep.metrics[s], f) if n in ("tdc", "ntsm", "fcc")]
            == ["fcc", "ntsm", "tdc"]
            for s in ("normal", "significant") for f in ("RMS", "Var")
        )  # fmt: skip
        assert ordering["holds"] is expect
    holds = sum(1 for c in claims.values() if c["holds"])
    tested = sum(1 for c in claims.values() if c["holds"] is not None)
    assert f"- {holds}/{tested} testable claims of the paper hold" in written["md"]


def test_study_checks_match_their_rows(written: dict) -> None:
    studies = written["studies"]
    assert list(studies.studies) == list(STUDY_KEYS)
    assert studies.n_runs >= 30 and studies.quick
    eta = studies.studies["eta"]
    zero = [r for r in eta.rows if r["η (1/s²)"] == 0]
    assert zero and all(r["ΔVar% j1"] == pytest.approx(0.0, abs=1e-9) for r in zero)
    stable = [r for r in eta.rows if r["status"].startswith("stable") and r["η (1/s²)"] > 0]
    assert eta.checks["fcc_beats_tdc_at_every_stable_eta"] == all(
        r["ΔVar% j1"] > 0 and r["ΔVar% j2"] > 0 for r in stable
    )
    for key in ("integrator", "acceleration", "initial"):
        study = studies.studies[key]
        assert len(study.rows) == 3 * len(study.data["values"])
        beats = all(r["ΔVar% j1"] > 0 and r["ΔVar% j2"] > 0 for r in study.rows)
        assert study.checks["fcc_beats_tdc_everywhere"] is beats
        assert f"tested: {'yes' if beats else 'no'} (" in study.findings[0]
        assert study.title in written["md"]
    # the integrator study's default rows are the reproduction's TDC/FCC runs
    default = next(r for r in studies.studies["integrator"].rows
                   if r["variant"].endswith("(default)") and r["scenario"] == "normal")  # fmt: skip
    assert default["TDC Var j1 (rad²)"] == pytest.approx(
        written["rep"].metrics["normal"]["tdc"].Var[0]
    )
    assert default["FCC Var j2 (rad²)"] == pytest.approx(
        written["rep"].metrics["normal"]["fcc"].Var[1]
    )


def test_report_writes_its_own_figures_and_embeds_them(written: dict, tmp_path: Path) -> None:
    rep = written["rep"]
    small = Reproduction(base=rep.base, metrics={"normal": dict(rep.metrics["normal"])},
                         results={"normal": dict(rep.results["normal"])})  # fmt: skip
    # an unknown controller (copy of FCC) must be drawn with a fallback style
    small.metrics["normal"]["mine"] = rep.metrics["normal"]["fcc"]
    small.results["normal"]["mine"] = rep.results["normal"]["fcc"]
    md, html_path = write_report(small, None, None, tmp_path, embed_images=True)
    names = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert names == sorted([f"normal_{k}.png" for k in FIGURE_KINDS]
                           + ["improvement_vs_paper.png", "rms_vs_friction.png"])  # fmt: skip
    html_text = html_path.read_text(encoding="utf-8")
    assert html_text.count('<img src="data:image/png;base64,') == len(names)
    text = md.read_text(encoding="utf-8")
    assert "| MINE |" in text and "Studies not run." in text
    assert "`improvement_var_pct.none.j1`" in text  # row kept, value n/a
    row = (
        "| `improvement_var_pct.none.j1` | FCC variance improvement over TDC, `none`, joint 1 (%) |"
    )
    assert f"{row} 86.198 | n/a |" in text


def test_markdown_to_html_subset(tmp_path: Path) -> None:
    text = "\n".join([
        "# Title *it* & more", "", "A paragraph with `a|b` and **bold** and [link](x.html).",
        "continued.", "", "- item one", "- item `two`", "",
        "| a | b \\| c |", "|---|---|", "| 1 | x \\| y |", "",
        "![caption](fig.png)", "", "```json", '{"k": "<v>"}', "```",
    ])  # fmt: skip
    out = markdown_to_html(text)
    assert '<h1 id="title-it-more">Title <em>it</em> &amp; more</h1>' in out
    # the two source lines make one paragraph (joined by a line break, i.e. white space)
    assert re.search(
        r"<p>A paragraph with <code>a\|b</code> and <strong>bold</strong> and "
        r'<a href="x.html">link</a>\.\s+continued\.</p>', out
    )  # fmt: skip
    assert "<ul>\n<li>item one</li>\n<li>item <code>two</code></li>\n</ul>" in out
    assert "<th>b | c</th>" in out and "<td>x | y</td>" in out
    assert out.count("<table>") == 1 and "|---|" not in out
    assert '<figure><img src="fig.png" alt="caption"><figcaption>caption</figcaption>' in out
    code = re.search(r'<pre><code class="language-json">(.*?)</code></pre>', out, flags=re.S)
    assert code and html.unescape(code.group(1)).strip() == '{"k": "<v>"}'
    assert "<v>" not in out  # HTML special characters are escaped, in code and in text
    raw = markdown_to_html("a <script>x</script> & b < c\n\n| <i>h</i> |\n|---|\n| `<k>` |")
    assert "<script>" not in raw and "&lt;script&gt;" in raw and "&amp; b &lt; c" in raw
    assert "<th>&lt;i&gt;h&lt;/i&gt;</th>" in raw and "<td><code>&lt;k&gt;</code></td>" in raw
    # images next to the page are embedded when a base directory is given
    (tmp_path / "fig.png").write_bytes(b"\x89PNG\r\n\x1a\nfake")
    embedded = markdown_to_html("![caption](fig.png)", base=tmp_path)
    assert '<img src="data:image/png;base64,iVBORw0KGgpmYWtl" alt="caption">' in embedded
    page = html_page(text)
    assert page.startswith("<!DOCTYPE html>") and "<title>Title it &amp; more</title>" in page


def test_decimation_keeps_the_envelope() -> None:
    t = np.arange(20_000) * 1e-3
    y = np.sin(t) + (np.arange(t.size) == 12_345) * 5.0
    td, yd = decimate_minmax(t, y, 500)
    assert td.size == 1000 and np.all(np.diff(td) >= 0)
    assert yd.max() == y.max() and yd.min() == y.min()


def test_studies_run_inline_and_scenario_figures_for_any_controllers(tmp_path: Path) -> None:
    base = load_config(None, ["sim.duration=0.5", "metrics.window_periods=0.1"])
    studies = run_studies(base, executor=InlineExecutor(), studies=["acceleration"], quick=False)
    assert list(studies.studies) == ["acceleration"] and studies.n_runs == 12
    assert studies.to_json()["studies"]["acceleration"]["rows"]
    rep = run_reproduction(base, scenarios=("significant",), controllers=("fcc",))
    paths = write_scenario_figures(rep, "significant", tmp_path)
    assert [p.name for p in paths] == [f"significant_{k}.png" for k in FIGURE_KINDS]
    assert dataclasses.is_dataclass(studies.studies["acceleration"])
