"""Tests of the paper's arm URDF (fcc_pin.model.paper_arm)."""

from __future__ import annotations

import math
import os
import stat
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from fcc_pin.errors import ConfigError
from fcc_pin.model.paper_arm import (
    END_EFFECTOR_FRAME,
    JOINT_NAMES,
    LINK_COLOURS,
    LINK_COLOURS_HEX,
    PaperArmParams,
    paper_arm_urdf,
    write_paper_arm_urdf,
)

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "urdf" / "paper_2dof.urdf"


def test_shipped_file_is_generated_default() -> None:
    assert SHIPPED.read_text(encoding="utf-8") == paper_arm_urdf()


def test_output_is_deterministic_and_parses() -> None:
    text = paper_arm_urdf(PaperArmParams())
    assert text == paper_arm_urdf()
    root = ET.fromstring(text)
    assert root.tag == "robot"
    assert "-0.0" not in text


def test_pinocchio_loads_shipped_file() -> None:
    model = pin.buildModelFromUrdf(str(SHIPPED))
    p = PaperArmParams()
    assert model.nq == 2 and model.nv == 2
    assert pin.computeTotalMass(model) == pytest.approx(p.m1 + p.me, abs=1e-12)
    assert [model.names[i] for i in range(1, model.njoints)] == list(JOINT_NAMES)
    assert model.existFrame(END_EFFECTOR_FRAME)
    np.testing.assert_allclose(model.gravity.linear, [0.0, 0.0, -9.81])
    np.testing.assert_allclose(model.lowerPositionLimit, [-6.3, -6.3])
    np.testing.assert_allclose(model.upperPositionLimit, [6.3, 6.3])
    np.testing.assert_allclose(model.velocityLimit, [20.0, 20.0])
    np.testing.assert_allclose(model.effortLimit, [2000.0, 2000.0])


def test_kinematics_vertical_plane_positive_lifts() -> None:
    p = PaperArmParams()
    model = pin.buildModelFromXML(paper_arm_urdf(p))
    data = model.createData()
    fid = model.getFrameId(END_EFFECTOR_FRAME)
    for q in ([0.0, 0.0], [0.3, 0.5], [-1.2, 2.0]):
        qa = np.array(q)
        pin.framesForwardKinematics(model, data, qa)
        x = p.l1 * math.cos(q[0]) + p.l2 * math.cos(q[0] + q[1])
        z = p.l1 * math.sin(q[0]) + p.l2 * math.sin(q[0] + q[1])
        np.testing.assert_allclose(data.oMf[fid].translation, [x, 0.0, z], atol=1e-12)
    # At q = 0 both links are horizontal: gravity torque is maximal and positive
    # (gravity pulls the arm towards negative angles).
    g0 = pin.computeGeneralizedGravity(model, data, np.zeros(2))
    np.testing.assert_allclose(
        g0, [(p.m1 * p.lc1 + p.me * (p.l1 + p.lce)) * p.g, p.me * p.lce * p.g]
    )


def test_inertias_physically_valid() -> None:
    model = pin.buildModelFromXML(paper_arm_urdf(PaperArmParams(delta_e=0.3)))
    for inertia in list(model.inertias)[1:]:
        eig = np.linalg.eigvalsh(inertia.inertia)
        assert np.all(eig > 0)
        a, b, c = eig
        assert a + b >= c and a + c >= b and b + c >= a


def test_visuals_primitive_with_distinct_link_colours() -> None:
    text = paper_arm_urdf()
    model = pin.buildModelFromXML(text)
    geom = pin.buildGeomFromUrdfString(model, text, pin.VISUAL)
    kinds = {type(o.geometry).__name__ for o in geom.geometryObjects}
    assert kinds <= {"Cylinder", "Box", "Sphere"}
    by_name = {o.name: o for o in geom.geometryObjects}
    np.testing.assert_allclose(by_name["link1_0"].meshColor, LINK_COLOURS["link1"], atol=1e-6)
    np.testing.assert_allclose(by_name["link2_0"].meshColor, LINK_COLOURS["link2"], atol=1e-6)
    assert by_name["link1_0"].geometry.halfLength == pytest.approx(0.5)
    assert by_name["link2_0"].geometry.halfLength == pytest.approx(0.6)
    assert LINK_COLOURS_HEX["link1"] != LINK_COLOURS_HEX["link2"]
    # Pinocchio stores colours as float32; truncation to 8 bits must still give the hex.
    for role in ("link1", "link2"):
        rgb = np.asarray(by_name[f"{role}_0"].meshColor, dtype=np.float32)[:3]
        hexed = "#" + "".join(f"{int(c * 255):02x}" for c in rgb)
        assert hexed == LINK_COLOURS_HEX[role]


def test_write_atomic(tmp_path: Path) -> None:
    dest = tmp_path / "arm.urdf"
    params = PaperArmParams(delta_e=0.2, me=2.0)
    out = write_paper_arm_urdf(dest, params)
    assert out == dest
    assert dest.read_text(encoding="utf-8") == paper_arm_urdf(params)
    assert stat.S_IMODE(os.stat(dest).st_mode) == 0o644
    write_paper_arm_urdf(dest)  # overwrite
    assert dest.read_text(encoding="utf-8") == paper_arm_urdf()
    assert [p.name for p in tmp_path.iterdir()] == ["arm.urdf"]


def test_write_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not a directory"):
        write_paper_arm_urdf(tmp_path / "nope" / "arm.urdf")


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"m1": 0.0}, r"PaperArmParams\.m1 = 0\.0: expected a positive value \(kg\)"),
        ({"me": -3.0}, r"PaperArmParams\.me = -3\.0: expected a positive value"),
        ({"l1": -1.0}, r"PaperArmParams\.l1 = -1\.0: expected a positive value \(m\)"),
        ({"l2": 0}, r"PaperArmParams\.l2 = 0: expected a positive"),
        ({"I1": 0.0}, r"PaperArmParams\.I1 = 0\.0: expected a positive value \(kg·m²\)"),
        ({"Ie": -0.4}, r"PaperArmParams\.Ie = -0\.4: expected a positive"),
        ({"lc1": -0.5}, r"PaperArmParams\.lc1 = -0\.5: expected a non-negative distance"),
        ({"lce": float("nan")}, r"PaperArmParams\.lce = nan: expected a finite number"),
        ({"g": -9.81}, r"PaperArmParams\.g = -9\.81: expected a non-negative"),
        ({"delta_e": 4.0}, r"PaperArmParams\.delta_e = 4\.0: expected an angle in \[-pi, pi\]"),
        ({"m1": "1"}, r"PaperArmParams\.m1 = '1': expected a real number, got str"),
        ({"me": True}, r"PaperArmParams\.me = True: expected a real number"),
        ({"effort_limit": 0.0}, r"PaperArmParams\.effort_limit = 0\.0: expected a positive"),
    ],
)
def test_bad_params(kwargs: dict[str, object], pattern: str) -> None:
    with pytest.raises(ConfigError, match=pattern):
        PaperArmParams(**kwargs)  # type: ignore[arg-type]
