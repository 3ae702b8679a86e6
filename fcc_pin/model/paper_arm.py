"""The 2-DOF arm of Sun, Liang & Wan (Actuators 2023, 12, 184, Section 4) as a URDF.

The arm moves in the vertical x–z plane of the URDF world, under Pinocchio's
default gravity (0, 0, −9.81) m/s². At q = 0 both links point along +x. Both
joint axes are −y, so a *positive* joint angle lifts the arm (rotates +x towards
+z): angles are measured from the horizontal, as in the paper.

Sign convention of δe (``delta_e``). The centre of mass of link 2 sits at a
distance ``lce`` from joint 2, rotated by −δe about the joint axis from the link
axis, i.e. at ``(lce·cos δe, 0, −lce·sin δe)`` in the link-2 frame: its absolute
angle from the horizontal is θ1 + θ2 − δe. This is the convention under which
the paper's eq. 38 (``+2η sin θ2`` in M11, ``+η sin θ2`` in M12, with
η = me·l1·lce·sin δe) and the ``+η·e2·sin(θ1 + θ2)`` terms of eq. 40 hold, so the
closed form of :mod:`fcc_pin.model.closed_form` (with the corrected e1) matches
Pinocchio for any δe.

Inertias are given about each link's centre of mass. Only the component about
the joint axis (``iyy``) enters the planar dynamics; the other two are chosen so
that the tensor is physically valid: ``izz = iyy`` and ``ixx = m·r²/2`` (a
slender rod of radius ``r = link_radius`` about its long axis), which satisfies
the triangle inequalities.

The link ``end_effector`` is attached to ``link2`` by the fixed joint
``ee_joint`` at ``l2`` along link 2; it is massless, and Pinocchio merges it
into ``link2`` as an operational frame (the model keeps nq = nv = 2).
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from fcc_pin.errors import ConfigError

__all__ = [
    "JOINT_NAMES",
    "LINK_NAMES",
    "END_EFFECTOR_FRAME",
    "LINK_COLOURS",
    "LINK_COLOURS_HEX",
    "PaperArmParams",
    "paper_arm_urdf",
    "write_paper_arm_urdf",
]

#: Names of the two revolute joints, base to tip.
JOINT_NAMES: tuple[str, str] = ("joint1", "joint2")

#: Names of the URDF links, base to tip (``end_effector`` is a massless fixed link).
LINK_NAMES: tuple[str, ...] = ("base_link", "link1", "link2", "end_effector")

#: Name of the end-effector frame (at ``l2`` along link 2).
END_EFFECTOR_FRAME: str = "end_effector"

#: RGBA colours (each in [0, 1]) of the visual materials, by material role. The two
#: links have distinct colours: link 1 orange, link 2 blue. Each component times 255
#: is at least 0.15 away from rounding ambiguity, so truncation (Pinocchio's meshcat
#: visualizer) and rounding give the same 8-bit value: see :data:`LINK_COLOURS_HEX`.
#: The URDF material names are ``<role>_colour`` (e.g. ``link1_colour``).
LINK_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "base": (0.35, 0.35, 0.35, 1.0),
    "link1": (0.95, 0.55, 0.15, 1.0),
    "link2": (0.15, 0.44, 0.86, 1.0),
    "joint": (0.13, 0.13, 0.13, 1.0),
    "end_effector": (0.86, 0.13, 0.13, 1.0),
}

#: The same colours as ``#rrggbb`` hex strings, as a browser shows them (link 1
#: ``#f28c26``, link 2 ``#2670db``); computed like Pinocchio's meshcat visualizer.
LINK_COLOURS_HEX: dict[str, str] = {
    role: "#" + "".join(f"{int(c * 255):02x}" for c in rgba[:3])
    for role, rgba in LINK_COLOURS.items()
}


@dataclass(frozen=True)
class PaperArmParams:
    """Physical parameters of the paper's arm (Table 1) plus drawing and limit settings.

    Attributes:
        l1: Length of link 1, joint 1 to joint 2 (m).
        l2: Length of link 2, joint 2 to the end effector (m). Drawing and
            end-effector frame only; it does not enter the dynamics.
        lc1: Distance from joint 1 to the centre of mass of link 1 (m).
        lce: Distance from joint 2 to the centre of mass of link 2 with payload (m).
        I1: Moment of inertia of link 1 about its centre of mass, about the joint axis (kg·m²).
        Ie: Moment of inertia of link 2 with payload about its centre of mass (kg·m²).
            Table 1 calls it I2.
        m1: Mass of link 1 (kg).
        me: Mass of link 2 with payload (kg).
        delta_e: Angle of link 2's centre of mass from the link-2 axis (rad),
            measured against the positive joint direction (see the module docstring).
        g: Magnitude of gravity (m/s²), used by the closed form. The URDF cannot carry
            gravity; Pinocchio's default is 9.81, and :mod:`fcc_pin.model.check` sets
            ``model.gravity`` from this value.
        link_radius: Radius of the drawn link cylinders (m); also sets the (dynamically
            irrelevant) inertia about each link's long axis.
        position_limit: Symmetric joint position limit (rad).
        velocity_limit: Joint velocity limit (rad/s).
        effort_limit: Joint torque limit (N·m).
    """

    l1: float = 1.0
    l2: float = 1.2
    lc1: float = 0.5
    lce: float = 1.0
    I1: float = 0.083
    Ie: float = 0.4
    m1: float = 1.0
    me: float = 3.0
    delta_e: float = 0.0
    g: float = 9.81
    link_radius: float = 0.04
    position_limit: float = 6.3
    velocity_limit: float = 20.0
    effort_limit: float = 2000.0

    def __post_init__(self) -> None:
        """Check every field; raise ConfigError naming the field, its value and what was expected.

        Raises:
            ConfigError: If a field is not a finite real number or is out of range.
        """
        for name in (
            "l1",
            "l2",
            "lc1",
            "lce",
            "I1",
            "Ie",
            "m1",
            "me",
            "delta_e",
            "g",
            "link_radius",
            "position_limit",
            "velocity_limit",
            "effort_limit",
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(
                    f"PaperArmParams.{name} = {value!r}: expected a real number, "
                    f"got {type(value).__name__}"
                )
            if not math.isfinite(value):
                raise ConfigError(f"PaperArmParams.{name} = {value!r}: expected a finite number")
        positive = {
            "l1": "m",
            "l2": "m",
            "I1": "kg·m²",
            "Ie": "kg·m²",
            "m1": "kg",
            "me": "kg",
            "link_radius": "m",
            "position_limit": "rad",
            "velocity_limit": "rad/s",
            "effort_limit": "N·m",
        }
        for name, unit in positive.items():
            value = getattr(self, name)
            if value <= 0:
                raise ConfigError(
                    f"PaperArmParams.{name} = {value!r}: expected a positive value ({unit})"
                )
        for name in ("lc1", "lce"):
            value = getattr(self, name)
            if value < 0:
                raise ConfigError(
                    f"PaperArmParams.{name} = {value!r}: expected a non-negative distance (m)"
                )
        if self.g < 0:
            raise ConfigError(
                f"PaperArmParams.g = {self.g!r}: expected a non-negative gravity magnitude (m/s²)"
            )
        if abs(self.delta_e) > math.pi:
            raise ConfigError(
                f"PaperArmParams.delta_e = {self.delta_e!r}: expected an angle in [-pi, pi] (rad)"
            )


def _f(x: float) -> str:
    """Format a float exactly (shortest round-trip repr), never as ``-0.0``."""
    return repr(float(x) + 0.0)


def _vec(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _rgba(name: str) -> str:
    return " ".join(repr(float(c)) for c in LINK_COLOURS[name])


def _material(name: str) -> str:
    return f'<material name="{name}_colour"><color rgba="{_rgba(name)}"/></material>'


def _rod_inertial(
    mass: float, inertia: float, radius: float, com: tuple[float, float, float]
) -> str:
    """Inertial block: a rod along x, ``inertia`` about y and z, ``m·r²/2`` about x."""
    ixx = 0.5 * mass * radius * radius
    return (
        "    <inertial>\n"
        f'      <origin xyz="{_vec(*com)}" rpy="0.0 0.0 0.0"/>\n'
        f'      <mass value="{_f(mass)}"/>\n'
        f'      <inertia ixx="{_f(ixx)}" ixy="0.0" ixz="0.0" iyy="{_f(inertia)}" iyz="0.0"'
        f' izz="{_f(inertia)}"/>\n'
        "    </inertial>\n"
    )


def _link_visuals(link: str, length: float, radius: float) -> str:
    """Return visuals: a cylinder of ``length`` along +x and a short joint cylinder about y."""
    half_pi = _f(math.pi / 2)
    return (
        "    <visual>\n"
        f'      <origin xyz="{_vec(length / 2, 0.0, 0.0)}" rpy="0.0 {half_pi} 0.0"/>\n'
        f'      <geometry><cylinder radius="{_f(radius)}" length="{_f(length)}"/></geometry>\n'
        f"      {_material(link)}\n"
        "    </visual>\n"
        "    <visual>\n"
        f'      <origin xyz="0.0 0.0 0.0" rpy="{half_pi} 0.0 0.0"/>\n'
        f'      <geometry><cylinder radius="{_f(1.5 * radius)}" length="{_f(4 * radius)}"/>'
        "</geometry>\n"
        f"      {_material('joint')}\n"
        "    </visual>\n"
    )


def _limit(p: PaperArmParams) -> str:
    return (
        f'    <limit lower="{_f(-p.position_limit)}" upper="{_f(p.position_limit)}"'
        f' velocity="{_f(p.velocity_limit)}" effort="{_f(p.effort_limit)}"/>\n'
    )


def paper_arm_urdf(params: PaperArmParams | None = None) -> str:
    """Return the URDF of the paper's 2-DOF vertical-plane arm.

    The output is deterministic (floats are written with their shortest exact
    representation), so ``urdf/paper_2dof.urdf`` equals ``paper_arm_urdf()``.

    Args:
        params: Physical parameters; Table 1 of the paper when omitted.

    Returns:
        The URDF document as a string (links ``base_link``, ``link1``, ``link2``,
        ``end_effector``; revolute joints ``joint1``, ``joint2`` about −y; fixed
        joint ``ee_joint``).
    """
    p = PaperArmParams() if params is None else params
    r = p.link_radius
    com2 = (p.lce * math.cos(p.delta_e), 0.0, -p.lce * math.sin(p.delta_e))
    # The base is a mounting plate behind the joint-1 cylinder (+y side), out of the
    # arm's plane of motion, so that no link passes through it.
    base_size = 6 * r
    return (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by fcc_pin.model.paper_arm.paper_arm_urdf(); do not edit by hand.\n"
        "     2-DOF arm of Sun, Liang & Wan, Actuators 2023, 12, 184 (Section 4, Table 1).\n"
        "     Vertical x-z plane, gravity -z; links along +x at q = 0; joint axes -y so\n"
        "     positive angles lift the arm. Link-2 COM at angle -delta_e from the link axis.\n"
        f"     l1={_f(p.l1)} l2={_f(p.l2)} lc1={_f(p.lc1)} lce={_f(p.lce)} I1={_f(p.I1)}"
        f" Ie={_f(p.Ie)} m1={_f(p.m1)} me={_f(p.me)} delta_e={_f(p.delta_e)} -->\n"
        '<robot name="paper_2dof">\n'
        '  <link name="base_link">\n'
        "    <visual>\n"
        f'      <origin xyz="{_vec(0.0, 2.5 * r, 0.0)}" rpy="0.0 0.0 0.0"/>\n'
        f'      <geometry><box size="{_vec(base_size, r, base_size)}"/></geometry>\n'
        f"      {_material('base')}\n"
        "    </visual>\n"
        "  </link>\n"
        '  <joint name="joint1" type="revolute">\n'
        '    <parent link="base_link"/>\n'
        '    <child link="link1"/>\n'
        '    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>\n'
        '    <axis xyz="0.0 -1.0 0.0"/>\n'
        f"{_limit(p)}"
        "  </joint>\n"
        '  <link name="link1">\n'
        f"{_rod_inertial(p.m1, p.I1, r, (p.lc1, 0.0, 0.0))}"
        f"{_link_visuals('link1', p.l1, r)}"
        "  </link>\n"
        '  <joint name="joint2" type="revolute">\n'
        '    <parent link="link1"/>\n'
        '    <child link="link2"/>\n'
        f'    <origin xyz="{_vec(p.l1, 0.0, 0.0)}" rpy="0.0 0.0 0.0"/>\n'
        '    <axis xyz="0.0 -1.0 0.0"/>\n'
        f"{_limit(p)}"
        "  </joint>\n"
        '  <link name="link2">\n'
        f"{_rod_inertial(p.me, p.Ie, r, com2)}"
        f"{_link_visuals('link2', p.l2, r)}"
        "  </link>\n"
        '  <joint name="ee_joint" type="fixed">\n'
        '    <parent link="link2"/>\n'
        '    <child link="end_effector"/>\n'
        f'    <origin xyz="{_vec(p.l2, 0.0, 0.0)}" rpy="0.0 0.0 0.0"/>\n'
        "  </joint>\n"
        '  <link name="end_effector">\n'
        "    <visual>\n"
        '      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>\n'
        f'      <geometry><sphere radius="{_f(1.5 * r)}"/></geometry>\n'
        f"      {_material('end_effector')}\n"
        "    </visual>\n"
        "  </link>\n"
        "</robot>\n"
    )


def write_paper_arm_urdf(
    path: str | os.PathLike[str], params: PaperArmParams | None = None
) -> Path:
    """Write :func:`paper_arm_urdf` to ``path`` atomically (temporary file + ``os.replace``).

    Args:
        path: Destination file; its directory must exist.
        params: Physical parameters; Table 1 of the paper when omitted.

    Returns:
        The destination path.

    Raises:
        ConfigError: If the destination directory does not exist.
    """
    dest = Path(path)
    directory = dest.parent if str(dest.parent) else Path(".")
    if not directory.is_dir():
        raise ConfigError(
            f"path = {str(dest)!r}: expected a file in an existing directory, "
            f"but {str(directory)!r} is not a directory"
        )
    text = paper_arm_urdf(params)
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp creates the file 0600; keep an existing file's mode, else 0644.
        try:
            mode = dest.stat().st_mode & 0o777
        except FileNotFoundError:
            mode = 0o644
        os.chmod(tmp, mode)
        os.replace(tmp, dest)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return dest
