"""Every bad-input case of docs/errors.md: one line naming the thing, the value, the fix.

Each case runs the real command line (``fcc_pin.cli.main``) and asserts exit code 2,
a single line on stderr that contains the documented message, and no traceback.
"""

import re
from pathlib import Path

import pytest

from fcc_pin.cli import main

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = (ROOT / "urdf" / "paper_2dof.urdf").read_text()


def _bad_xml(text):
    return text[: len(text) // 2]


def _no_inertial(text):
    return re.sub(r'(<link name="link2">\s*)<inertial>.*?</inertial>', r"\1", text, flags=re.S)


def _zero_axis(text):
    return text.replace('<axis xyz="0.0 -1.0 0.0"/>', '<axis xyz="0 0 0"/>', 1)


def _unknown_mesh(text):
    return re.sub(r"<geometry>\s*<box[^>]*/>\s*</geometry>",
                  '<geometry><mesh filename="package://nothere/mesh.stl"/></geometry>', text,
                  count=1)  # fmt: skip


def _no_limits(text):
    return re.sub(r"<limit [^>]*/>", "", text, count=1)


def _loop(text):
    extra = ('<joint name="loop" type="revolute"><parent link="link2"/><child link="link1"/>'
             '<axis xyz="0 1 0"/><limit effort="1" velocity="1" lower="-1" upper="1"/></joint>')
    return text.replace("</robot>", extra + "</robot>")


def _inverted_limit(text):
    return text.replace('<limit lower="-6.3" upper="6.3"', '<limit lower="1.0" upper="-1.0"', 1)


def _negative_mass(text):
    return text.replace('<mass value="3.0"/>', '<mass value="-3.0"/>', 1)


def _nan_mass(text):
    return text.replace('<mass value="3.0"/>', '<mass value="nan"/>', 1)


def _not_psd(text):
    return text.replace('ixx="0.0024" ixy="0.0"', 'ixx="0.0024" ixy="0.5"', 1)


def _triangle(text):
    # positive definite, but Ixx + Iyy = 0.4024 < Izz = 0.9: no mass distribution has it
    return text.replace('iyy="0.4" iyz="0.0" izz="0.4"', 'iyy="0.4" iyz="0.0" izz="0.9"', 1)


URDF_CASES = {
    "urdf-inverted-limit": (_inverted_limit, "joint 'joint1' has limit lower = 1 > upper = -1: "
                            "expected lower <= upper"),
    "urdf-negative-mass": (_negative_mass, "link 'link2' has mass -3 kg: expected a mass >= 0 kg"),
    "urdf-nan-mass": (_nan_mass, "link 'link2' has mass nan: expected a finite mass >= 0 kg"),
    "urdf-inertia-not-psd": (_not_psd, "link 'link2' has an inertia tensor that is not positive "
                             "semi-definite (principal moments -0.3369, 0.4, 0.7393"),
    "urdf-inertia-triangle": (_triangle, "link 'link2' has principal moments 0.0024, 0.4, 0.9 "
                              "kg·m² that violate the triangle inequality I1 + I2 >= I3"),
    "urdf-bad-xml": (_bad_xml, "not well-formed XML"),
    "urdf-missing-inertial": (_no_inertial, "the mass matrix is singular"),
    "urdf-zero-axis": (_zero_axis, "has axis xyz='0 0 0': expected three numbers, not all zero"),
    "urdf-unknown-mesh": (_unknown_mesh, "a visual mesh cannot be found or read"),
    "urdf-missing-limits": (_no_limits, "does not specify limits"),
    "urdf-kinematic-loop": (_loop, "a kinematic loop: expected a tree"),
}

SHORT = ["--set", "sim.duration=0.05"]
CLI_CASES = {
    "urdf-no-file": (["--set", "robot.urdf=/nonexistent/arm.urdf"], "no such file"),
    "robot-unknown-name": (["--set", "robot.name=ur55"], "did you mean 'ur5', 'ur3', 'ur10'?"),
    "robot-floating-base": (["--set", "robot.name=solo12"], "has a floating base"),
    "robot-continuous-joint": (["--set", "robot.name=double_pendulum_continuous"],
                               "expected a fixed-base arm of 1-DoF"),
    "robot-tree": (["--set", "robot.name=panda"], "expected a serial chain"),
    "robot-unknown-locked-joint": (["--set", "robot.name=ur5", "--set",
                                    'robot.locked_joints=["elbow"]'],
                                   "no joint named 'elbow'"),
    "config-negative-period": (["--set", "sim.period=-0.001"],
                               "sim.period = -0.001: expected a value > 0"),
    "config-wrong-length": (["--set", "plant.friction.fv=[1, 2, 3]"],
                            "expected a number or 2 numbers (one per joint), got 3"),
    "config-nan-gain": (["--set", "controller.k1=nan"], "controller.k1 = nan: expected a finite"),
    "config-unknown-key": (["--set", "controller.etaa=5"], "did you mean controller.eta?"),
    "config-mbar-not-positive": (["--set", "controller.mbar=0"],
                                 "controller.mbar = 0.0: expected a value > 0"),
    "config-wrong-type": (["--set", "sim.substeps=ten"], 'sim.substeps = "ten": expected an'),
    "config-bad-choice": (["--set", "plant.integrator=euler"],
                          'plant.integrator = "euler": expected one of'),
    "config-static-below-coulomb": (["--set", "plant.friction.fc=50", "--set",
                                     "plant.friction.fs=20"],
                                    "expected a static level >= the Coulomb level"),
    "config-lugre-integrator": (["--set", "plant.friction.model=lugre", "--set",
                                 "plant.integrator=rk4"], "LuGre friction model is integrated"),
    "config-run-too-long": (["--set", "sim.duration=1e7"],
                            "sim.duration = 1e+07 s: the run would keep ≈ "),
    "state-runaway": (["--set", "robot.name=double_pendulum", "--set", "controller.name=tdc",
                       "--set", "controller.mbar=5", "--set", "trajectory.amplitude=0.5",
                       "--set", "sim.duration=5"], "simulation diverged at t = "),
}  # fmt: skip


def _run(args, capsys):
    code = main(args)
    err = capsys.readouterr().err
    return code, err


def _assert_one_line(code, err, message):
    assert code == 2, err
    assert "Traceback" not in err
    errors = [line for line in err.splitlines() if not line.startswith("fcc-pin: warning: ")]
    assert len(errors) == 1, err  # warnings (e.g. M̄ outside eq. 12) may come first
    assert errors[0].startswith("fcc-pin: error: ")
    assert message in errors[0], err


@pytest.mark.parametrize("case", sorted(URDF_CASES))
def test_malformed_urdf(case, tmp_path, capsys):
    mutate, message = URDF_CASES[case]
    text = mutate(SHIPPED)
    assert text != SHIPPED, "the mutation did not apply"
    path = tmp_path / f"{case}.urdf"
    path.write_text(text)
    code, err = _run(["simulate", "--set", f"robot.urdf={path}", *SHORT], capsys)
    _assert_one_line(code, err, message)


@pytest.mark.parametrize("case", sorted(CLI_CASES))
def test_bad_cli_input(case, capsys):
    args, message = CLI_CASES[case]
    duration = [] if any("sim.duration" in a for a in args) else SHORT
    code, err = _run(["simulate", *args, *duration], capsys)
    _assert_one_line(code, err, message)


def test_bad_config_file(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text("[sim\nperiod = 1")
    code, err = _run(["simulate", "--config", str(path)], capsys)
    _assert_one_line(code, err, "not valid TOML/JSON")


def test_existing_output_directory_is_refused_then_replaced_with_force(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("x")
    args = ["reproduce", "--out", str(out), "--jobs", "1", "--set", "sim.duration=2",
            "--set", "metrics.window_periods=0.25"]  # fmt: skip
    code, err = _run(args, capsys)
    _assert_one_line(code, err, "already exists and is not empty; choose another directory "
                     "or pass --force")  # fmt: skip
    assert main([*args, "--force"]) == 0
    assert (out / "results.json").is_file() and not (out / "old.txt").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging left


def test_interrupted_run_leaves_no_half_written_output(tmp_path, monkeypatch, capsys):
    import fcc_pin.experiments.reproduce as reproduce

    def explode(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(reproduce, "write_reproduction", explode)
    out = tmp_path / "out"
    code = main(["reproduce", "--out", str(out), "--jobs", "1", "--set", "sim.duration=2",
                 "--set", "metrics.window_periods=0.25"])  # fmt: skip
    assert code == 130
    assert list(tmp_path.iterdir()) == []


def test_every_case_is_documented():
    doc = (ROOT / "docs" / "errors.md").read_text()
    for case in [*URDF_CASES, *CLI_CASES, "config-bad-file", "output-exists", "output-interrupted"]:
        assert f"`{case}`" in doc, case
