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
from fcc_pin.experiments.analysis import (
    analyse,
    claims_table,
    criteria_table,
    flatten_paper,
    orderings,
    paper_comparison,
)
from fcc_pin.experiments.analysis.findings import Claim, claim_sentences
from fcc_pin.experiments.paper import PAPER
from fcc_pin.experiments.reproduce import Reproduction, run_reproduction
from fcc_pin.experiments.studies import STUDY_KEYS, run_studies
from fcc_pin.experiments.transient import run_transients
from fcc_pin.model.check import check_model
from fcc_pin.model.robot import load_robot_from_config
from fcc_pin.report import html_page, markdown_to_html, write_report
from fcc_pin.report.figures import (
    FIGURE_KINDS,
    controller_label,
    decimate_minmax,
    write_scenario_figures,
)
from fcc_pin.report.render import figure_jobs, write_figures
from fcc_pin.runs import Job, Session, run_jobs
from fcc_pin.viz.export import write_animations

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
    transients = run_transients(rep.base, reproduction=rep)
    findings = analyse(
        rep, transients=transients, studies=studies, model_check=check_model(n_states=50)
    )
    figures = write_figures(findings, out / "figures")
    md, html_path = write_report(findings, out, figures)
    return {
        "rep": rep,
        "findings": findings,
        "studies": studies,
        "transients": transients,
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


@pytest.mark.slow
def test_every_figure_is_a_readable_png(written: dict) -> None:
    rep, figures = written["rep"], written["figures"]
    names = {p.name for p in figures}
    expected = {f"{s}_{k}.png" for s in rep.results for k in FIGURE_KINDS}
    expected |= {"improvement_vs_paper.png", "rms_vs_friction.png"}
    expected |= {f"study_{k}.png" for k in STUDY_KEYS}
    expected |= {"transient_reference.png", "transient_rest.png", "transient_offset.png"}
    expected |= {"convergence.png", "tde_error.png"}
    assert expected <= names
    for path in figures:
        assert path.is_file()
        width, height = _png_size(path)
        assert 600 <= width <= 3000 and 300 <= height <= 2000, (path.name, width, height)
        assert path.stat().st_size > 15_000, path.name
    if "matplotlib.pyplot" in sys.modules:  # no figure leaked into pyplot's global state
        assert sys.modules["matplotlib.pyplot"].get_fignums() == []


@pytest.mark.slow
def test_a_process_pool_draws_the_same_figures_in_the_same_order(
    written: dict, tmp_path: Path
) -> None:
    rep, serial = written["rep"], written["figures"]
    with Session(2) as session:
        jobs = [Job(*job) for job in figure_jobs(written["findings"], tmp_path / "figures")]
        figures = [path for paths in run_jobs(jobs, session) for path in paths]
        pages = write_animations(rep, tmp_path, session=session)
    assert [p.name for p in figures] == [p.name for p in serial]
    for ours, theirs in zip(figures, serial, strict=True):
        assert ours.read_bytes() == theirs.read_bytes(), ours.name
    assert [p.name for p in pages] == [f"{s}_fcc.html" for s in rep.results]
    assert all(p.stat().st_size > 100_000 for p in pages)


@pytest.mark.slow
def test_report_has_a_row_for_every_published_number(written: dict) -> None:
    md = written["md"]
    keys = flatten_paper(PAPER)
    assert len(keys) >= 13
    comparison = {r.key: r for r in paper_comparison(written["rep"])}
    for key, value in keys:
        rows = [line for line in md.splitlines() if line.startswith(f"| `{key}` |")]
        assert len(rows) == 1, key
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", rows[0])[1:-1]]
        assert float(cells[2]) == pytest.approx(value, rel=1e-6), key
        ours = comparison[key].ours
        assert ours is not None and np.isfinite(ours), key
        assert comparison[key].ratio == pytest.approx(ours / value)
    gains = written["rep"].improvements()
    assert comparison["improvement_var_pct.normal.j2"].ours == pytest.approx(
        gains["normal"]["fcc"][1]
    )
    assert comparison["average_improvement_pct.abstract"].ours == pytest.approx(
        np.mean([x for s in gains for x in gains[s]["fcc"]])
    )


@pytest.mark.slow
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


@pytest.mark.slow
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
        ordering = md.split("### 6.1 Ordering per scenario")[1].splitlines()
        row = next(line for line in ordering if line.startswith(f"| `{scenario}` | "))
        assert " < ".join(controller_label(n) for n in orderings(by, "RMS")) in row
    gains = rep.improvements()
    for j in range(2):
        seq = [gains[s]["fcc"][j] for s in ("none", "normal", "significant")]
        grows = seq[0] < seq[1] < seq[2]
        verb = "grows" if grows else "does not grow"
        assert f"Joint {j + 1}: the improvement {verb} monotonically with friction" in md


@pytest.mark.slow
def test_claims_are_computed_from_the_data(written: dict) -> None:
    rep = written["rep"]
    claims = {c.claim: c for c in claims_table(rep, written["transients"])}
    none = rep.metrics["none"]
    smaller = all(
        np.all(np.array(getattr(none["fcc"], f)) < np.array(getattr(none["tdc"], f)))
        for f in ("MAV", "RMS", "Var")
    )
    assert (
        claims["Without friction FCC's tracking errors are smaller than TDC's"].holds is smaller
    )
    gains = rep.improvements()
    for j in range(2):
        seq = [gains[s]["fcc"][j] for s in ("none", "normal", "significant")]
        claim = claims[f"FCC's variance improvement over TDC grows with friction, joint {j + 1}"]
        assert claim.holds is bool(seq[0] < seq[1] < seq[2])
    for s in ("normal", "significant"):
        by = rep.metrics[s]
        row = next(c for k, c in claims.items() if k.startswith(f"`{s}`: FCC is the best"))
        if "ntsm" not in by:
            assert row.holds is None
            continue
        trio = np.stack([[getattr(by[n], f) for f in ("MAV", "RMS", "Var")]
                         for n in ("tdc", "ntsm", "fcc")])  # fmt: skip
        assert row.holds is bool(np.all(trio[2] <= trio.min(axis=0)))
    worst = claims["`significant`: TDC is the worst of TDC, NTSM, FCC (mean MAV, RMS and Var)"]
    sig = rep.metrics["significant"]
    trio = [n for n in ("tdc", "ntsm", "fcc") if n in sig]
    expect = all(
        np.mean(getattr(sig["tdc"], f)) >= max(np.mean(getattr(sig[n], f)) for n in trio)
        for f in ("MAV", "RMS", "Var")
    )
    assert worst.holds is expect
    if "ntsm" in rep.metrics["normal"]:
        n_by = rep.metrics["normal"]
        beats = all(np.all(np.array(getattr(n_by["fcc"], f)) < np.array(getattr(n_by["ntsm"], f)))
                    for f in ("MAV", "RMS", "Var"))  # fmt: skip
        key = "`normal`: FCC tracks better than NTSM (MAV, RMS and Var on every joint)"
        assert claims[key].holds is beats
    peak = np.abs(rep.results["none"]["fcc"].q_des - rep.results["none"]["fcc"].q).max(axis=0)
    ratio = peak / np.array([0.01, 0.005])
    row = next(c for k, c in claims.items() if k.startswith("Without friction FCC's maximum"))
    assert row.holds is bool(np.all((ratio >= 0.5) & (ratio <= 2.0)))
    assert all(c.quote and c.where for c in claims.values())


@pytest.mark.slow
def test_summary_counts_only_the_papers_claims(written: dict) -> None:
    rep, md = written["rep"], written["md"]
    claims = claims_table(rep, written["transients"])
    criteria = criteria_table(rep)
    sentences = claim_sentences(claims)
    verdicts = [s.holds for s in sentences if s.holds is not None]
    holds = sum(1 for c in claims if c.holds)
    tested = sum(1 for c in claims if c.holds is not None)
    assert (f"- {sum(verdicts)}/{len(verdicts)} testable claims of the paper hold in our "
            "measurements (section 6.2; one claim per quoted sentence, holding when every "
            f"tested sub-part holds; {holds}/{tested} tested sub-parts hold)") in md
    # a sentence holds exactly when every tested row under its quote holds
    for s in sentences:
        rows = [c.holds for c in claims if (c.where, c.quote) == (s.where, s.quote)]
        assert len(rows) == len(s.parts)
        tested_rows = [v for v in rows if v is not None]
        assert s.holds is (all(tested_rows) if tested_rows else None)
    ours = [c for c in criteria if c.holds is not None]
    assert f"- {sum(1 for c in ours if c.holds)}/{len(ours)} of our own reproduction" in md
    # our criteria never appear among the paper's claims, and vice versa
    for c in claims:
        text = c.claim + c.measured
        assert "FCC-TUNED" not in text and "fcc-tuned" not in text
        assert not any(f" {x} " in f" {text} " for x in ("IVF", "FLS", "CTC"))
    paper_part = md.split("### 6.2 The paper's claims")[1].split("### 6.3")[0]
    ours_part = md.split("### 6.3 Our reproduction criteria")[1].split("## 7.")[0]
    assert "percentage points" not in ours_part  # the paper's percentages are its claims
    assert "(`fcc-tuned`)" not in paper_part
    if "fcc-tuned" in rep.metrics["normal"]:
        assert "(`fcc-tuned`)" in ours_part


@pytest.mark.slow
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


@pytest.mark.slow
def test_report_writes_its_own_figures_and_embeds_them(written: dict, tmp_path: Path) -> None:
    rep = written["rep"]
    small = Reproduction(base=rep.base, metrics={"normal": dict(rep.metrics["normal"])},
                         results={"normal": dict(rep.results["normal"])})  # fmt: skip
    # an unknown controller (copy of FCC) must be drawn with a fallback style
    small.metrics["normal"]["mine"] = rep.metrics["normal"]["fcc"]
    small.results["normal"]["mine"] = rep.results["normal"]["fcc"]
    md, html_path = write_report(analyse(small), tmp_path, embed_images=True)
    names = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert names == sorted([f"normal_{k}.png" for k in FIGURE_KINDS]
                           + ["improvement_vs_paper.png", "rms_vs_friction.png"])  # fmt: skip
    html_text = html_path.read_text(encoding="utf-8")
    assert html_text.count('<img src="data:image/png;base64,') == len(names)
    text = md.read_text(encoding="utf-8")
    assert "| MINE |" in text and "studies (η and s_max, integrator, convergence" in text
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


@pytest.mark.slow
def test_studies_run_inline_and_scenario_figures_for_any_controllers(tmp_path: Path) -> None:
    base = load_config(None, ["sim.duration=0.5", "metrics.window_periods=0.1"])
    studies = run_studies(base, session=Session(workers=1), studies=["acceleration"], quick=False)
    values = studies.studies["acceleration"].data["values"]
    # 3 scenarios × (TDC, FCC) × each acceleration source
    assert list(studies.studies) == ["acceleration"] and studies.n_runs == 6 * len(values) >= 12
    assert studies.to_json()["studies"]["acceleration"]["rows"]
    rep = run_reproduction(base, scenarios=("significant",), controllers=("fcc",))
    starts = {n: t for (s, n), t in analyse(rep).window_starts.items() if s == "significant"}
    paths = write_scenario_figures(rep, "significant", tmp_path, starts)
    assert [p.name for p in paths] == [f"significant_{k}.png" for k in FIGURE_KINDS]
    assert dataclasses.is_dataclass(studies.studies["acceleration"])


# ---------------------------------------------------------------- issue 13: every claim measured


def _claim(rows: tuple[Claim, ...], prefix: str) -> Claim:
    return next(c for c in rows if c.claim.startswith(prefix))


def _tukey(x: np.ndarray) -> tuple[float, float, int, float]:
    """IQR, whisker range, outliers and quartile skewness by sorting (no percentile call)."""
    v = np.sort(x)
    pos = lambda p: (v.size - 1) * p  # noqa: E731 - linear interpolation as numpy's default

    def q(p: float) -> float:
        lo = int(np.floor(pos(p)))
        hi = min(lo + 1, v.size - 1)
        return float(v[lo] + (v[hi] - v[lo]) * (pos(p) - lo))

    q1, q2, q3 = q(0.25), q(0.5), q(0.75)
    iqr = q3 - q1
    inside = [y for y in v if q1 - 1.5 * iqr <= y <= q3 + 1.5 * iqr]
    return iqr, inside[-1] - inside[0], v.size - len(inside), (q3 + q1 - 2 * q2) / iqr


@pytest.mark.slow
def test_boxplot_claims_recomputed(written: dict) -> None:
    results = written["rep"].results["significant"]
    if "ntsm" not in results:
        pytest.skip("NTSM not available")
    from fcc_pin.experiments.metrics import window_slice

    rows = claims_table(written["rep"], written["transients"])
    # Fig. 14 is judged over the metrics window (the last three cycles), not all samples
    st = {n: [_tukey(results[n].error[window_slice(results[n]), j]) for j in range(2)]
          for n in ("tdc", "ntsm", "fcc")}  # fmt: skip
    spread = {n: np.mean([b[1] for b in v]) for n, v in st.items()}
    iqr = {n: np.mean([b[0] for b in v]) for n, v in st.items()}
    out = {n: [b[2] for b in v] for n, v in st.items()}
    assert _claim(rows, "Fig. 14: TDC's distribution is the widest").holds is (
        max(spread, key=spread.get) == "tdc")  # fmt: skip
    assert _claim(rows, "Fig. 14: TDC's errors have no outliers").holds is (out["tdc"] == [0, 0])
    assert _claim(rows, "Fig. 14: NTSM's box and whiskers").holds is all(
        st["ntsm"][j][0] < st["tdc"][j][0] and st["ntsm"][j][1] < st["tdc"][j][1]
        for j in range(2))  # fmt: skip
    assert _claim(rows, "Fig. 14: NTSM has outliers on joint 2 only").holds is (
        out["ntsm"][0] == 0 and out["ntsm"][1] > 0)  # fmt: skip
    assert _claim(rows, "Fig. 14: FCC's box is the lowest").holds is (
        min(iqr, key=iqr.get) == "fcc" and min(spread, key=spread.get) == "fcc")  # fmt: skip
    assert _claim(rows, "Fig. 14: FCC's errors have no outliers").holds is (out["fcc"] == [0, 0])
    for j in range(2):  # "smaller and more evenly distributed ... in each joint"
        smaller = all(st["fcc"][j][k] <= min(st[n][j][k] for n in st) for k in (0, 1))
        even = abs(st["fcc"][j][3]) <= min(abs(st[n][j][3]) for n in st)
        assert _claim(rows, f"Fig. 14, joint {j + 1}: FCC's errors are the smallest").holds is (
            smaller and even)  # fmt: skip


def _tde_identity(result) -> np.ndarray:  # noqa: ANN001
    """δ_k = γ_k − a_k (eq. 14) from the logged references, errors and f (TDC gains)."""
    cfg = result.config.controller
    k1, k2 = np.asarray(cfg.k1, dtype=float), np.asarray(cfg.k2, dtype=float)
    e, de = result.q_des - result.q, result.dq_des - result.dq
    gamma = result.ddq_des + (k1 + k2) * de + k1 * k2 * e + result.traces.get("f", 0.0)
    accel = np.diff(result.dq, axis=0) / result.config.sim.period
    return (gamma[:-1] - accel)[1:]


@pytest.mark.slow
def test_tde_error_claim_recomputed(written: dict) -> None:
    from fcc_pin.experiments.metrics import window_slice
    from fcc_pin.experiments.tde_error import tde_error

    rep = written["rep"]
    verdict = True
    for by in rep.results.values():
        for name in ("tdc", "fcc"):
            r = by[name]
            assert np.max(np.abs(r.saturation_count)) == 0
            # the post-processed δ (change of u − M̄a) equals γ − a of eq. 14 to round-off
            delta = tde_error(r).delta[1:]
            np.testing.assert_allclose(delta, _tde_identity(r), atol=1e-9 * np.abs(delta).max())
        w = window_slice(by["fcc"])
        start = w.start
        # the claim is tested on δ itself: FCC's δ against TDC's δ (not the residual δ − f)
        rms_fcc = np.sqrt(np.mean(_tde_identity(by["fcc"])[start - 1 :] ** 2, axis=0))
        rms_tdc = np.sqrt(np.mean(_tde_identity(by["tdc"])[start - 1 :] ** 2, axis=0))
        verdict &= bool(np.all(rms_fcc < rms_tdc))
    assert _claim(claims_table(rep), "FCC suppresses the TDE error").holds is verdict
    assert "### The TDE error δ (eq. 14)" in written["md"]


@pytest.mark.slow
def test_input_claims_recomputed(written: dict) -> None:
    import pinocchio as pin

    rep = written["rep"]
    rows = claims_table(rep)
    model = load_robot_from_config(rep.base.robot).model
    data = model.createData()

    def ratios(r) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
        w = slice(r.t.shape[0] - int(round(0.5 * 4.0 / r.config.sim.period)), None)
        fv = float(np.ravel(r.config.plant.friction.fv)[0])
        fc = float(np.ravel(r.config.plant.friction.fc)[0])
        states = zip(r.q_des, r.dq_des, r.ddq_des, strict=True)
        ideal = np.array(
            [pin.rnea(model, data, q, v, a) + fv * v + fc * np.sign(v) for q, v, a in states]
        )[w]
        tv = np.abs(np.diff(r.u[w], axis=0)).sum(0) / np.abs(np.diff(ideal, axis=0)).sum(0)
        return tv, np.abs(r.u[w]).max(0) / np.abs(ideal).max(0)

    trio = ("tdc", "ntsm", "fcc")
    cases = (("`none`: FCC's control inputs", "none", ("fcc",), False),
             ("`none`: NTSM is “avoiding control jitter”", "none", ("ntsm",), False),
             ("`normal`: FCC's input is smooth", "normal", ("fcc",), True),
             ("`significant`: all three inputs", "significant", trio, True))  # fmt: skip
    for prefix, scenario, names, bounded in cases:
        if not all(n in rep.results[scenario] for n in names):
            continue
        ok = True
        for n in names:
            tv, peak = ratios(rep.results[scenario][n])
            ok &= bool(np.all(tv <= 2.0)) and (not bounded or bool(np.all(peak <= 1.1)))
        assert _claim(rows, prefix).holds is ok, prefix


def _times_by_loop(e: np.ndarray, t: np.ndarray, p: int) -> tuple:
    """Peak, settling and convergence times of one joint by explicit loops (independent)."""
    n = e.shape[0]
    peak = max(abs(x) for x in e[:p])
    last = n - p
    settling = 0.0
    for k in range(n - 1, -1, -1):
        if abs(e[k]) > 0.01:
            settling = np.inf if k >= last else t[k] + (t[1] - t[0])
            break
    dev = [abs(e[k] - e[last + (k % p)]) for k in range(last)]  # last % p == 0 here
    limit = 0.02 * max(dev)
    conv = 0.0
    for k in range(last - 1, -1, -1):
        if dev[k] > limit:
            conv = np.inf if k >= last - 1 else t[k] + (t[1] - t[0])
            break
    return peak, settling, conv


@pytest.fixture(scope="module")
def transients8() -> object:
    base = load_config(None, ["sim.duration=8", "metrics.window_periods=1"])
    return run_transients(base, scenarios=("significant",))


@pytest.mark.slow
def test_transient_metrics_and_claims_recomputed(transients8) -> None:  # noqa: ANN001
    tr = transients8
    rep = Reproduction(base=tr.base)
    times = {}
    for key, r in tr.results.items():
        p = int(round(4.0 / r.config.sim.period))
        m = tr.metrics[key]
        for j in range(2):
            peak, settling, conv = _times_by_loop(r.error[:, j], r.t, p)
            assert m.peak_first_cycle[j] == pytest.approx(peak)
            assert m.settling_time[j] == pytest.approx(settling)
            assert m.convergence_time[j] == pytest.approx(conv)
            times[key + (j,)] = (peak, settling, conv)
        rms = [np.sqrt(np.mean(r.error[c * p : (c + 1) * p] ** 2, axis=0)) for c in range(2)]
        np.testing.assert_allclose(m.cycle_rms, rms)
    rest = tr.results[("rest", "significant", "fcc")]
    assert rest.dq[0] == pytest.approx([0.0, 0.0]) and rest.q[0] == pytest.approx(rest.q_des[0])
    off = tr.results[("offset", "significant", "tdc")]
    assert off.q[0] - off.q_des[0] == pytest.approx([0.1, 0.1])
    rows = claims_table(rep, tr)
    trio = ("tdc", "ntsm", "fcc")
    best = all(
        times[("rest", "significant", "fcc", j)][0] <= times[("rest", "significant", n, j)][0]
        and all(times[(st, "significant", "fcc", j)][1] <= times[(st, "significant", n, j)][1]
                for st in ("rest", "offset"))
        for n in trio for j in range(2)
    )  # fmt: skip
    row = _claim(rows, "`significant`: FCC has the best transient")
    assert row.holds is best
    # where NTSM and FCC are clipped from rest, and FCC's steady state per start
    for n, label in (("ntsm", "NTSM"), ("fcc", "FCC")):
        r = tr.results[("rest", "significant", n)]
        hit = np.flatnonzero(np.any(r.u != r.u_cmd, axis=1))
        expect = f"{label} {hit.size} samples, the last at t = {r.t[hit[-1]]:.3f} s" if hit.size \
            else f"{label} none"
        assert expect in row.measured
    for start in ("reference", "rest", "offset"):
        e = tr.results[(start, "significant", "fcc")].error
        last = np.sqrt(np.mean(e[-int(round(4.0 / 1e-3)):] ** 2, axis=0)).mean()
        assert f"`{start}` {last:.3e}" in row.measured
    for start in ("reference", "rest", "offset"):
        faster = all(times[(start, "significant", "fcc", j)][2]
                     < times[(start, "significant", "tdc", j)][2] for j in range(2))  # fmt: skip
        assert _claim(rows, f"Start `{start}`: FCC converges faster").holds is faster


@pytest.mark.slow
def test_var_definition_both_readings(written: dict) -> None:
    md, rep = written["md"], written["rep"]
    section = md.split('### What "Var" means')[1].split("## 5.")[0]
    by = rep.metrics["normal"]
    for j in range(2):
        as_var = (by["tdc"].Var[j] - by["fcc"].Var[j]) / by["tdc"].Var[j] * 100
        as_std = (np.sqrt(by["tdc"].Var[j]) - np.sqrt(by["fcc"].Var[j])) / np.sqrt(by["tdc"].Var[j])
        assert (
            f"| `normal` | {j + 1} | {PAPER['improvement_var_pct']['normal'][j]:.3f} | "
            f"{as_var:.3f} | {100 * as_std:.3f} |" in section
        )
    assert "standard deviation" in section and "variance" in section
    bound = 1.875e-5 * np.sqrt(20_000 - 1)
    assert f"{bound:.3e}" in section  # Samuelson's bound on the std-dev reading
    assert f"{0.01 / np.sqrt(1.875e-5):.2f} σ" in section
    # the text leads, in the paper's words; the bound is said not to decide
    lead = section.split("| scenario |")[0]
    for quote in ("“The variance data in Figure 5", "“Based on the variance shown in Figure 9",
                  "“according to the variance shown in Figure 9”"):
        assert quote in lead
    assert "the numbers decide nothing; the text does" in section
    tr = written["transients"]
    ratios = []
    for (start, _s, n), r in tr.results.items():
        if start == "rest" and n == "fcc":
            last = tr.metrics[(start, _s, n)].cycle_rms[-1]
            ratios += list(np.max(np.abs(r.error), axis=0) / last)
    assert f"FCC started at rest reaches {min(ratios):.0f}–{max(ratios):.0f}×" in section


@pytest.mark.slow
def test_setup_and_wording_say_what_the_paper_says(written: dict) -> None:
    md = written["md"]
    assert "shapes not stated" not in md
    assert "five Gaussian sets NB…PB (eqs. 21–22); centres and widths not stated" in md
    assert "20,000 samples (§4.4); duration not stated" in md and "| 20 s, 20 000" not in md
    assert "Eq. 39's C is not an erratum in the paper's own terms" in md
    assert "an attribution and a tuning of ours" in md
    assert "our rule (MATLAB's default)" in md
    assert "beyond 1.5·IQR of the box, over the metrics window" in md
    # the default `sticking` integrator: set-valued Coulomb friction, not sgn(0) = 0
    assert "λ ∈ Fc·Sgn(q̇) (joints can stick)" in md and "eq. 41, sgn(0) = 0" not in md
    assert "FCC < NTSM < TDC" not in md
    for name in ("transient_rest.png", "convergence.png", "tde_error.png"):
        assert f"(figures/{name})" in md
