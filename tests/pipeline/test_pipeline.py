"""The reproduction as a library function, and the CLI as a thin adapter over it."""

from __future__ import annotations

import pytest

import fcc_pin
import fcc_pin.pipeline as pipeline
from fcc_pin import load_config
from fcc_pin.cli import main
from fcc_pin.errors import OutputExistsError
from fcc_pin.experiments.reproduce import Reproduction, format_table
from fcc_pin.experiments.robustness import Robustness
from fcc_pin.experiments.robustness import format_table as robustness_table
from fcc_pin.runs import Metrics


def _metrics(rms: float) -> Metrics:
    return Metrics(MAV=[2 * rms] * 2, RMS=[rms] * 2, Var=[rms * rms] * 2, max_u=[1.0] * 2,
                   mean_du=[0.1] * 2, window=(14.0, 20.0))  # fmt: skip


def test_reproduce_is_exported_from_the_package():
    assert fcc_pin.reproduce is pipeline.reproduce
    assert "reproduce" in fcc_pin.__all__


def test_the_cli_parses_calls_the_library_once_and_prints_its_table(monkeypatch, capsys):
    base = load_config(None, [])
    reproduction = Reproduction(base=base, metrics={"none": {"tdc": _metrics(1e-3),
                                                             "fcc": _metrics(2e-4)}})  # fmt: skip
    calls = []

    def fake(config, out, studies=False, **options):  # noqa: ANN001, ANN003, ANN202
        calls.append((config, str(out), studies, options))
        return reproduction

    monkeypatch.setattr(pipeline, "reproduce", fake)
    argv = ["reproduce", "--out", "somewhere", "--jobs", "3", "--studies", "--quick",
            "--force", "--set", "controller.eta=500"]  # fmt: skip
    assert main(argv) == 0
    ((config, out, studies, options),) = calls
    assert config == load_config(None, ["controller.eta=500"])
    assert (out, studies) == ("somewhere", True)
    assert options["workers"] == 3 and options["quick"] and options["force"]
    printed = capsys.readouterr().out
    assert printed.startswith(format_table(reproduction) + "\n")
    assert "wrote somewhere/report.html" in printed
    assert main([*argv[:-2], "--no-studies"]) == 0 and calls[-1][2] is False


def test_the_robustness_command_is_the_library_call(monkeypatch, capsys):
    study = Robustness(base=load_config(None, []),
                       metrics={"nominal": {"tdc": _metrics(1e-3)}},
                       saturated={"nominal": {"tdc": 0}})  # fmt: skip
    calls = []

    def fake(config, out, **options):  # noqa: ANN001, ANN003, ANN202
        calls.append((str(out), options["workers"], options["force"]))
        return study

    monkeypatch.setattr(pipeline, "robustness", fake)
    assert main(["robustness", "--out", "r", "--jobs", "2"]) == 0
    assert calls == [("r", 2, False)]
    assert capsys.readouterr().out.startswith(robustness_table(study) + "\n")


def test_an_existing_output_is_refused_before_any_run(tmp_path, monkeypatch):
    (tmp_path / "keep.txt").write_text("x")

    def no_session(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        raise AssertionError("a session was started")

    monkeypatch.setattr(pipeline, "Session", no_session)
    with pytest.raises(OutputExistsError, match="already exists and is not empty"):
        fcc_pin.reproduce(None, tmp_path)
    with pytest.raises(OutputExistsError, match="already exists and is not empty"):
        pipeline.robustness(None, tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]
