"""The panda-gaz twin: Gaz et al. (2019)'s link tables on example-robot-data's kinematics."""

import math

import numpy as np
import pinocchio as pin
import pytest

from fcc_pin import load_robot
from fcc_pin.cli import main
from fcc_pin.errors import FccPinWarning
from fcc_pin.model.inertial_check import check_inertials
from fcc_pin.model.panda_gaz import CENTRES, INERTIAS, MASSES, panda_gaz_urdf
from fcc_pin.model.robot import shipped_urdf_dir

# Craig's modified DH of the Panda (a_{i-1}, d_i, α_{i-1}): Franka's documentation.
DH = [(0.0, 0.333, 0.0), (0.0, 0.0, -math.pi / 2), (0.0, 0.316, math.pi / 2),
      (0.0825, 0.0, math.pi / 2), (-0.0825, 0.384, -math.pi / 2), (0.0, 0.0, math.pi / 2),
      (0.088, 0.0, math.pi / 2)]  # fmt: skip


@pytest.fixture(scope="module")
def twin():
    return load_robot("panda-gaz")


def test_masses_centres_and_tensors_equal_the_tables(twin):
    model = twin.model
    assert twin.n_joints == 7
    for j in range(7):
        inertia = model.inertias[j + 1]
        assert inertia.mass == MASSES[j]
        ixx, ixy, ixz, iyy, iyz, izz = INERTIAS[j]
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        # Pinocchio stores the centre and the tensor about it; its parsing of the URDF's
        # decimal text may cost an ulp or two (2.2e-16 relative each)
        np.testing.assert_allclose(inertia.lever, CENTRES[j], rtol=1e-15, atol=1e-18)
        np.testing.assert_allclose(inertia.inertia, tensor, rtol=1e-15, atol=1e-18)


def test_the_joint_frames_are_the_modified_dh_frames(twin):
    for j, (a, d, alpha) in enumerate(DH):
        placement = twin.model.jointPlacements[j + 1]
        rx = pin.utils.rotate("x", alpha)
        np.testing.assert_allclose(placement.rotation, rx, atol=1e-12)
        np.testing.assert_allclose(placement.translation, np.array([a, 0, 0]) + rx @ [0, 0, d],
                                   atol=1e-12)  # fmt: skip


def test_hand_and_fingers_are_removed_and_the_flange_is_the_end_effector(twin):
    names = [f.name for f in twin.model.frames]
    assert not [n for n in names if "hand" in n or "finger" in n]
    assert twin.end_effector_frame == "panda_link8"
    assert twin.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert np.all(twin.lower <= twin.home) and np.all(twin.home <= twin.upper)


def test_shipped_urdf_is_the_generated_one_and_cites_its_source():
    shipped = (shipped_urdf_dir() / "panda_gaz.urdf").read_text(encoding="utf-8")
    assert shipped == panda_gaz_urdf()
    assert "Gaz, M. Cognetti" in shipped and "RA-L 4(4), 2019" in shipped


def test_inertial_checks_pass_and_the_stock_panda_differs_only_in_c1z_and_link_7(twin):
    report = check_inertials(twin, n_postures=20)
    assert report.as_expected
    for link in report.links:
        lo, mid, hi = link.moments
        assert lo > 0 and lo + mid >= hi
    with pytest.warns(FccPinWarning, match="side branches"):
        stock = load_robot("panda")  # the fingers are locked
    for j in range(6):
        same = stock.model.inertias[j + 1]
        assert same.mass == MASSES[j]
        if j > 0:
            np.testing.assert_allclose(same.lever, CENTRES[j], atol=1e-12)
    assert stock.model.inertias[1].lever[2] == pytest.approx(-0.04762)
    assert stock.model.inertias[7].mass > MASSES[6] + 0.7  # the hand (0.73 kg) merged


def test_check_model_cli_prints_source_and_checks(capsys):
    assert main(["check-model", "--set", "robot.name=panda-gaz"]) == 0
    out = capsys.readouterr().out
    assert "panda_gaz.urdf" in out.splitlines()[0]
    assert out.count(" yes  yes") == 7 and "all checks pass" in out
