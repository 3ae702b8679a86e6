"""Rules of the suite itself: browser tests are required in CI; no wall-clock assertions."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent

HIDE_CHROMIUM = """
import os
_access = os.access
os.access = lambda p, m, *a, **k: False if "chrom" in str(p) else _access(p, m, *a, **k)
"""


def _run_browser_tests(tmp_path, ci):
    (tmp_path / "hide_chromium.py").write_text(HIDE_CHROMIUM)
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "FCC_PIN_CHROMIUM")}
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), env.get("PYTHONPATH", "")])
    if ci:
        env["CI"] = "1"
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "hide_chromium", "-p", "no:cacheprovider",
         str(TESTS / "viz" / "test_viz_browser.py")],
        capture_output=True, text=True, env=env, cwd=tmp_path, check=False,
    )  # fmt: skip


@pytest.mark.slow
def test_browser_tests_fail_in_ci_and_skip_elsewhere_without_chromium(tmp_path):
    ci = _run_browser_tests(tmp_path, ci=True)
    assert ci.returncode != 0, ci.stdout
    assert "the browser tests are required in CI" in ci.stdout and "skipped" not in ci.stdout
    local = _run_browser_tests(tmp_path, ci=False)
    assert local.returncode == 0, local.stdout
    assert re.search(r"\b2 skipped\b", local.stdout), local.stdout


def test_no_test_measures_wall_clock_time():
    # Timings belong in benchmarks/: a loaded CI machine must not fail a correct program.
    # A stored wall time may be read back (a JSON round trip); comparing one is a timing.
    pattern = re.compile(
        r"perf_counter|process_time|time\.time\(\)|wall_time\w*\W{0,3}\s*[<>]"
    )
    offenders = [
        f"{path.relative_to(TESTS)}:{number}"
        for path in sorted(TESTS.rglob("test_*.py"))
        if path.name != Path(__file__).name
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert not offenders, offenders


NEEDS = {  # what a test file does → the marker it must carry
    "dask": re.compile(r"^from distributed import|^import distributed|^from dask", re.M),
    "mujoco": re.compile(r"importorskip\(\"mujoco\"\)|^import mujoco", re.M),
    "browser": re.compile(r"playwright"),
}


def test_tests_that_need_dask_mujoco_or_a_browser_carry_its_marker():
    # So that `-m "not dask"` etc. deselect every such test (markers: pyproject.toml).
    unmarked = [
        f"{path.relative_to(TESTS)}: {marker}"
        for path in sorted(TESTS.rglob("test_*.py"))
        if path.name != Path(__file__).name
        for marker, needs in NEEDS.items()
        if needs.search(text := path.read_text()) and f"pytest.mark.{marker}" not in text
    ]
    assert not unmarked, unmarked


@pytest.mark.slow
def test_every_notebook_is_collected_with_the_notebook_marker(tmp_path):
    notebooks = TESTS.parent / "notebooks"
    expected = sorted(p.name for p in notebooks.glob("*.ipynb"))

    def collected(expression):
        out = subprocess.run(
            [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
             "-m", expression, str(notebooks)],
            capture_output=True, text=True, cwd=tmp_path, check=False,
        ).stdout  # fmt: skip
        return sorted(Path(line.split("::")[0]).name for line in out.splitlines()
                      if line.endswith(".ipynb"))  # fmt: skip

    assert expected and collected("notebook") == expected
    assert collected("not notebook") == []


def test_ci_runs_the_readme_test_command_and_the_docs_build():
    root = TESTS.parent
    readme = (root / "README.md").read_text(encoding="utf-8")
    ci = (root / ".ci" / "run").read_text(encoding="utf-8")
    blocks = re.findall(r"```bash\n(.*?)```", readme, re.S)
    test_command = next(line for b in blocks for line in b.splitlines() if "pytest" in line
                        and "[test]" in line)  # fmt: skip
    assert test_command in ci.splitlines()
    sphinx = re.search(r"python -m sphinx -W --keep-going -b html docs docs/_build/html", readme)
    assert sphinx, "the README names the docs build"
    assert re.search(r"python -m sphinx -W --keep-going( -q)? -b html docs docs/_build/html", ci)
