"""Every bad-input case of docs/errors.md: one line naming the thing, the value, the fix.

Each case runs the real command line (``fcc_pin.cli.main``) and asserts exit code 2,
a single line on stderr and no traceback. A :class:`Whole` message is the *entire* error
text (thing, value, expectation and fix, as promised); a compiled pattern must match the
entire text where a part depends on the machine or the file; a plain string is a part.
"""

import re
from pathlib import Path

import pytest

from fcc_pin.cli import main


class Whole(str):
    """The entire error text after ``fcc-pin: error: ``."""


ROOT = Path(__file__).resolve().parents[2]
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


U = "robot.urdf = '{urdf}': "
URDF_CASES = {
    "urdf-inverted-limit": (_inverted_limit, Whole(U + "joint 'joint1' has limit lower = 1 > "
                            "upper = -1: expected lower <= upper")),
    "urdf-negative-mass": (_negative_mass, Whole(U + "link 'link2' has mass -3 kg: expected a "
                           "mass >= 0 kg")),
    "urdf-nan-mass": (_nan_mass, Whole(U + "link 'link2' has mass nan: expected a finite mass "
                      ">= 0 kg")),
    "urdf-inertia-not-psd": (_not_psd, Whole(U + "link 'link2' has an inertia tensor that is not "
                             "positive semi-definite (principal moments -0.3369, 0.4, 0.7393 "
                             "kg·m²): expected all >= 0")),
    "urdf-inertia-triangle": (_triangle, Whole(U + "link 'link2' has principal moments 0.0024, "
                              "0.4, 0.9 kg·m² that violate the triangle inequality I1 + I2 >= "
                              "I3: no rigid body has them")),
    "urdf-bad-xml": (_bad_xml, re.compile(r"robot\.urdf = '.+': not well-formed XML "
                                          r"\(unclosed token: line \d+, column \d+\)")),
    "urdf-missing-inertial": (_no_inertial, Whole(U + "the mass matrix is singular (smallest "
                              "eigenvalue 0 kg·m²); the link(s) moved by joint(s) 'joint2' have "
                              "mass 0 (missing <inertial>?); every moving link needs mass and "
                              "inertia")),
    "urdf-zero-axis": (_zero_axis, Whole(U + "joint 'joint1' has axis xyz='0 0 0': expected "
                       "three numbers, not all zero")),
    "urdf-unknown-mesh": (_unknown_mesh, Whole(U + "a visual mesh cannot be found or read (Mesh "
                          "package://nothere/mesh.stl could not be found.); pass "
                          "robot.package_dirs for package:// URIs")),
    "urdf-missing-limits": (_no_limits, re.compile(r"robot\.urdf = '.+': Pinocchio cannot parse it "
                            r"\(.*Joint \[joint1\] is of type REVOLUTE but it does not specify "
                            r"limits.*\)")),
    "urdf-kinematic-loop": (_loop, Whole(U + "link 'link1' is the child of both joint 'joint1' "
                            "and joint 'loop', a kinematic loop: expected a tree (URDF cannot "
                            "close loops)")),
}

SHORT = ["--set", "sim.duration=0.05"]
CLI_CASES = {
    "urdf-no-file": (["--set", "robot.urdf=/nonexistent/arm.urdf"],
                     Whole("robot.urdf = '/nonexistent/arm.urdf': no such file")),
    "robot-unknown-name": (["--set", "robot.name=ur55"],
                           Whole("robot.name = 'ur55': not a shipped arm ('paper-2dof', "
                                 "'panda-gaz') nor a robot of example-robot-data; did you "
                                 "mean 'ur5', 'ur3', 'ur10'?")),
    "robot-floating-base": (["--set", "robot.name=solo12"],
                            Whole("robot.name = 'solo12': has a floating base (JointModelFreeFlyer "
                                  "'root_joint') and 4 kinematic chains: expected one arm; set "
                                  "robot.tip to the last joint of the chain to control "
                                  "(candidates: 'FL_KFE' (3 joints), 'FR_KFE' (3 joints), "
                                  "'HL_KFE' (3 joints), 'HR_KFE' (3 joints))")),
    "robot-humanoid-no-tip": (["--set", "robot.name=talos"],
                              "has a floating base (JointModelFreeFlyer 'root_joint') and 5 "
                              "kinematic chains: expected one arm; set robot.tip"),
    "robot-several-chains": (["--set", "robot.name=baxter"],
                             "(candidates: 'left_w2' (7 joints), 'right_w2' (7 joints), "
                             "'head_pan' (1 joint))"),
    "robot-unknown-tip": (["--set", "robot.name=baxter", "--set", "robot.tip=left_w9"],
                          "robot.tip = 'left_w9': no joint, link or frame of that name; "
                          "did you mean 'left_w2'?"),
    "robot-unknown-locked-joint": (["--set", "robot.name=ur5", "--set",
                                    'robot.locked_joints=["elbow"]'],
                                   Whole("robot.locked_joints: no joint named 'elbow'; did you "
                                         "mean 'elbow_joint'?")),
    "config-negative-period": (["--set", "sim.period=-0.001"],
                               Whole("sim.period = -0.001: expected a value > 0.0 s")),
    "config-wrong-length": (["--set", "plant.friction.fv=[1, 2, 3]"],
                            Whole("plant.friction.fv = [1.0, 2.0, 3.0]: expected a number or 2 "
                                  "numbers (one per joint), got 3")),
    "config-nan-gain": (["--set", "controller.k1=nan"],
                        Whole("controller.k1 = nan: expected a finite number")),
    "config-unknown-key": (["--set", "controller.etaa=5"],
                           Whole("unknown key controller.etaa; did you mean controller.eta? (known "
                                 "keys of controller: name, mbar, k1, k2, eta, s_max, n_sets, "
                                 "width, theta0, leakage, theta_max)")),
    "config-mbar-not-positive": (["--set", "controller.mbar=0"],
                                 Whole("controller.mbar = 0.0: expected a value > 0.0 kg·m²")),
    "config-wrong-type": (["--set", "sim.substeps=ten"],
                          Whole('sim.substeps = "ten": expected an integer')),
    "config-bad-choice": (["--set", "plant.integrator=euler"],
                          Whole('plant.integrator = "euler": expected one of "sticking", '
                                '"semi-implicit-euler", "rk4"')),
    "config-static-below-coulomb": (["--set", "plant.friction.fc=50", "--set",
                                     "plant.friction.fs=20"],
                                    Whole("plant.friction.fs = 20 on joint 1: expected a static "
                                          "level >= the Coulomb level plant.friction.fc = 50 N·m")),
    "config-lugre-integrator": (["--set", "plant.friction.model=lugre", "--set",
                                 "plant.integrator=rk4"],
                                Whole("plant.integrator = 'rk4': the LuGre friction model is "
                                      'integrated with "sticking" or "semi-implicit-euler" (its '
                                      "bristle state is advanced exactly per sub-step, which "
                                      "RK4's stages cannot do)")),
    "mujoco-unsupported": (["--set", "plant.engine=mujoco", "--set", "plant.friction.fc=50",
                            "--set", "plant.friction.fs=80"],
                           'plant.friction.fs = 80.0: plant.engine = "mujoco" has no Stribeck'),
    "config-run-too-long": (["--set", "sim.duration=1e7", "--set", "sim.log_every=1"],
                            re.compile(r"sim\.duration = 1e\+07 s: the run would keep ≈ \S+ GiB "
                                       r".*; expected sim\.duration <= \S+ s at sim\.period = "
                                       r"0\.001 s.*")),
    "state-runaway": (["--set", "robot.name=double_pendulum", "--set", "controller.name=tdc",
                       "--set", "controller.mbar=5", "--set", "trajectory.amplitude=0.5",
                       "--set", "sim.duration=5"],
                      Whole("simulation diverged at t = 0.0030 s: joint 1 (joint1) ran away "
                            "(|q̇| = 2773 rad/s > sim.max_velocity = 1000); the loop is unstable "
                            "for these gains, M̄ or period")),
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
    text = errors[0][len("fcc-pin: error: "):]
    if isinstance(message, re.Pattern):
        assert message.fullmatch(text), text
    elif isinstance(message, Whole):
        assert text == message
    else:
        assert message in text, err


@pytest.mark.parametrize("case", sorted(URDF_CASES))
def test_malformed_urdf(case, tmp_path, capsys):
    mutate, message = URDF_CASES[case]
    text = mutate(SHIPPED)
    assert text != SHIPPED, "the mutation did not apply"
    path = tmp_path / f"{case}.urdf"
    path.write_text(text)
    code, err = _run(["simulate", "--set", f"robot.urdf={path}", *SHORT], capsys)
    if isinstance(message, Whole):
        message = Whole(message.replace("{urdf}", str(path)))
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
    _assert_one_line(code, err, Whole(f"config file '{path}': not valid TOML/JSON (Expected ']' "
                                      "at the end of a table declaration (at line 1, column 5))"))


@pytest.mark.slow
def test_existing_output_directory_is_refused_then_replaced_with_force(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("x")
    args = ["reproduce", "--out", str(out), "--jobs", "1", "--set", "sim.duration=2",
            "--set", "metrics.window_periods=0.25"]  # fmt: skip
    code, err = _run(args, capsys)
    _assert_one_line(code, err, Whole(f"--out '{out}': already exists and is not empty; choose "
                                      "another directory or pass --force to replace it"))
    assert main([*args, "--force"]) == 0
    assert (out / "results.json").is_file() and not (out / "old.txt").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging left


@pytest.mark.slow
def test_interrupted_run_leaves_no_half_written_output(tmp_path, monkeypatch, capsys):
    import fcc_pin.pipeline as pipeline

    def explode(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "write_reproduction", explode)
    out = tmp_path / "out"
    code = main(["reproduce", "--out", str(out), "--jobs", "1", "--set", "sim.duration=2",
                 "--set", "metrics.window_periods=0.25"])  # fmt: skip
    assert code == 130
    assert list(tmp_path.iterdir()) == []


def test_every_case_is_documented():
    doc = (ROOT / "docs" / "errors.md").read_text()
    for case in [*URDF_CASES, *CLI_CASES, "config-bad-file", "output-exists", "output-interrupted"]:
        assert f"`{case}`" in doc, case
