"""Robots: a URDF (or an ``example-robot-data`` name) turned into a checked Pinocchio model.

:func:`load_robot` accepts the shipped paper arm (``"paper-2dof"``), any robot of
``example-robot-data`` by name, or a URDF file path. It refuses, with a one-line
reason, anything that cannot be reduced to a serial chain of 1-DoF joints or whose mass
matrix is singular (a link without ``<inertial>`` loads with mass 0 and makes
Pinocchio's ``aba`` return NaN silently). Grippers are locked, a floating base welded
and one chain chosen by :mod:`fcc_pin.model.chains`; continuous joints become unbounded
angles (:mod:`fcc_pin.model.continuous`).
"""

from __future__ import annotations

import contextlib
import difflib
import math
import os
import tempfile
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from fcc_pin.errors import FccPinWarning, RobotLoadError
from fcc_pin.model.chains import plan_chain
from fcc_pin.model.continuous import angle_configuration, with_revolute_angles
from fcc_pin.model.erd import erd_package_dir
from fcc_pin.model.locking import check_locked, lock_joints, reference_configuration
from fcc_pin.model.panda_gaz import HOME as PANDA_GAZ_HOME
from fcc_pin.model.panda_gaz import PANDA_GAZ

PAPER_ARM = "paper-2dof"
"""Name of the shipped 2-DOF arm of the paper (``urdf/paper_2dof.urdf``)."""

SHIPPED_ARMS: dict[str, tuple[str, tuple[float, ...] | None]] = {
    PAPER_ARM: ("paper_2dof.urdf", None),
    PANDA_GAZ: ("panda_gaz.urdf", PANDA_GAZ_HOME),
}
"""``robot.name`` of each shipped URDF: its file in :func:`shipped_urdf_dir` and home (rad)."""

UNBOUNDED = 1e10
"""Limits at or beyond this magnitude (or zero effort) mean 'no limit'."""


@dataclass
class Robot:
    """A fixed-base serial arm ready for simulation.

    Attributes:
        name: Display name.
        model: Pinocchio model (only the controlled joints; locked ones removed).
        visual_model: Visual geometry for meshcat, or ``None`` when unavailable.
        source: Where the model came from (file path or ``example-robot-data:NAME``).
        joint_names: Names of the controlled joints, in velocity order.
        lower: Lower position limits (rad or m; −inf when unbounded).
        upper: Upper position limits (rad or m; +inf when unbounded).
        velocity_limit: Velocity limits (rad/s or m/s; inf when unbounded).
        effort_limit: Effort limits (N·m or N; inf when the URDF gives none or zero).
        end_effector_frame: Name of the frame used as end effector.
        home: Home configuration (rad or m): example-robot-data's reference posture,
            else zero; a revolute angle outside its limits is moved by ±2π when that
            brings it inside, else to the mid-range. The default reference oscillates
            about it (:mod:`fcc_pin.loop.reference` may move it).
        package_dirs: Directories searched for ``package://`` meshes.
        continuous: Per controlled joint, True for a continuous joint (no position
            limit; its q is an unbounded angle, rad); empty means none.
    """

    name: str
    model: pin.Model
    visual_model: pin.GeometryModel | None
    source: str
    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity_limit: np.ndarray
    effort_limit: np.ndarray
    end_effector_frame: str
    home: np.ndarray
    package_dirs: tuple[str, ...] = field(default=())
    continuous: tuple[bool, ...] = field(default=())

    @property
    def n_joints(self) -> int:
        """Number of controlled joints (nv)."""
        return int(self.model.nv)

    @property
    def continuous_mask(self) -> np.ndarray:
        """Boolean mask over the joints, True for the continuous ones."""
        mask = np.zeros(self.n_joints, dtype=bool)
        mask[: len(self.continuous)] = self.continuous
        return mask

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia M(q) (kg·m²), symmetric, from Pinocchio's CRBA."""
        data = self.model.createData()
        M = pin.crba(self.model, data, np.asarray(q, dtype=float))
        return np.triu(M) + np.triu(M, 1).T


def shipped_urdf_dir() -> Path:
    """Directory of the URDF files shipped with fcc-pin (installed or in the checkout)."""
    package = Path(__file__).resolve().parent.parent
    installed = package / "_urdf"
    if installed.is_dir():
        return installed
    return package.parent / "urdf"


def erd_robot_names() -> list[str]:
    """Names accepted by ``example_robot_data.load``."""
    import example_robot_data as erd

    return sorted(erd.ROBOTS)


@contextlib.contextmanager
def _captured_c_stderr() -> Iterator[list[str]]:
    """Capture what C++ code prints on file descriptor 2 (urdfdom's real reasons)."""
    lines: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as sink:
        saved = os.dup(2)
        try:
            os.dup2(sink.fileno(), 2)
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            text = sink.read().decode("utf-8", "replace")
            lines.extend(line.strip() for line in text.splitlines() if line.strip())


def _reason(exc: Exception, c_lines: Sequence[str]) -> str:
    useful = [line for line in c_lines if not line.lower().startswith("at line")]
    detail = "; ".join(useful[-2:]) if useful else (str(exc).strip().splitlines() or [""])[0]
    return detail or type(exc).__name__


INERTIA_TOLERANCE = 1e-3
"""Relative slack of the inertia checks (URDF files round their tensors to a few digits)."""
INERTIA_FLOOR = 1e-12
"""Absolute slack of the inertia checks (kg·m²): round-off of an all-but-zero tensor."""


def _mass_error(inertial: ET.Element) -> str | None:
    """Why an ``<inertial>``'s mass is impossible (a rigid body has a finite m ≥ 0)."""
    mass = inertial.find("mass")
    text = mass.get("value", "0") if mass is not None else "0"
    try:
        m = float(text)
    except ValueError:
        return f"has mass {text!r}: expected a number"
    if not math.isfinite(m):
        return f"has mass {m}: expected a finite mass >= 0 kg"
    if m < 0.0:
        return f"has mass {m:g} kg: expected a mass >= 0 kg"
    return None


def _tensor_error(inertial: ET.Element) -> str | None:
    """Why an ``<inertial>``'s inertia tensor is impossible, or None when it is fine.

    The tensor about the centre of mass must be positive semi-definite with principal
    moments obeying the triangle inequality I₁ + I₂ ≥ I₃ (each moment is a sum of two
    squared distances). The checks allow :data:`INERTIA_TOLERANCE` of the largest moment
    (at least :data:`INERTIA_FLOOR`) for rounding in the file.
    """
    inertia = inertial.find("inertia")
    if inertia is None:
        return None
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    try:
        ixx, ixy, ixz, iyy, iyz, izz = (float(inertia.get(k, "0")) for k in keys)
    except ValueError:
        return f"has inertia {dict(inertia.attrib)}: expected numbers"
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if not np.all(np.isfinite(tensor)):
        return f"has a non-finite inertia tensor ({dict(inertia.attrib)})"
    moments = np.linalg.eigvalsh(tensor)
    slack = max(INERTIA_TOLERANCE * float(np.abs(moments).max()), INERTIA_FLOOR)
    shown = ", ".join(f"{x:.4g}" for x in moments)
    if moments[0] < -slack:
        return (
            f"has an inertia tensor that is not positive semi-definite (principal moments "
            f"{shown} kg·m²): expected all >= 0"
        )
    if moments[0] + moments[1] < moments[2] - slack:
        return (
            f"has principal moments {shown} kg·m² that violate the triangle inequality "
            "I1 + I2 >= I3: no rigid body has them"
        )
    return None


def _check_inertials(root: ET.Element, where: str, tensors_warn: bool = False) -> None:
    """Refuse impossible inertial parameters, naming the link.

    Args:
        root: The URDF's root element.
        where: The config key and value, for the message.
        tensors_warn: Warn instead of refusing for an impossible inertia *tensor*
            (used for example-robot-data's published models, several of which ship
            such tensors on sensor or base links); an impossible mass is always refused.
    """
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        name = link.get("name", "?")
        reason = _mass_error(inertial)
        if reason is not None:
            raise RobotLoadError(f"{where}: link {name!r} {reason}")
        reason = _tensor_error(inertial)
        if reason is None:
            continue
        message = f"{where}: link {name!r} {reason}"
        if not tensors_warn:
            raise RobotLoadError(message)
        warnings.warn(
            f"{message} (kept: a published model; its dynamics use this tensor as given)",
            FccPinWarning,
            stacklevel=4,
        )


def _check_limits(root: ET.Element, where: str) -> None:
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        if limit is None or joint.get("type") not in ("revolute", "prismatic"):
            continue
        try:
            lower, upper = float(limit.get("lower", "0")), float(limit.get("upper", "0"))
        except ValueError:
            raise RobotLoadError(
                f"{where}: joint {joint.get('name', '?')!r} has limit lower="
                f"{limit.get('lower')!r} upper={limit.get('upper')!r}: expected numbers"
            ) from None
        if lower > upper:
            raise RobotLoadError(
                f"{where}: joint {joint.get('name', '?')!r} has limit lower = {lower:g} > "
                f"upper = {upper:g}: expected lower <= upper"
            )


def _check_physical(path: Path, where: str) -> None:
    """Refuse impossible inertials and inverted limits in a URDF file (names the element)."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return  # reported by the loader itself
    _check_inertials(root, where, tensors_warn=True)
    _check_limits(root, where)


def _prevalidate_urdf(path: Path) -> None:
    """Catch what urdfdom misreports or silently accepts: bad XML, zero axes, loops."""
    where = f"robot.urdf = {str(path)!r}"
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise RobotLoadError(f"{where}: not well-formed XML ({exc})") from None
    if root.tag != "robot":
        raise RobotLoadError(f"{where}: the root element is <{root.tag}>: expected <robot>")
    parent_of: dict[str, str] = {}
    for joint in root.iter("joint"):
        name = joint.get("name", "?")
        axis = joint.find("axis")
        if axis is not None and joint.get("type") in ("revolute", "continuous", "prismatic"):
            try:
                xyz = [float(x) for x in axis.get("xyz", "1 0 0").split()]
            except ValueError:
                xyz = []
            if len(xyz) != 3 or not np.all(np.isfinite(xyz)) or np.linalg.norm(xyz) == 0.0:
                raise RobotLoadError(
                    f"{where}: joint {name!r} has axis xyz={axis.get('xyz')!r}: "
                    "expected three numbers, not all zero"
                )
        child = joint.find("child")
        link = child.get("link") if child is not None else None
        if link is not None and link in parent_of:
            raise RobotLoadError(
                f"{where}: link {link!r} is the child of both joint {parent_of[link]!r} and "
                f"joint {name!r}, a kinematic loop: expected a tree (URDF cannot close loops)"
            )
        if link is not None:
            parent_of[link] = name
    _check_inertials(root, where)
    _check_limits(root, where)


def _load_urdf(path: Path, package_dirs: Sequence[str]) -> tuple[pin.Model, pin.GeometryModel]:
    if not path.is_file():
        raise RobotLoadError(f"robot.urdf = {str(path)!r}: no such file")
    _prevalidate_urdf(path)
    with _captured_c_stderr() as c_lines:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except Exception as exc:  # Pinocchio raises a bare ValueError/RuntimeError
            err = exc
        else:
            err = None
    if err is not None:
        raise RobotLoadError(
            f"robot.urdf = {str(path)!r}: Pinocchio cannot parse it ({_reason(err, c_lines)})"
        )
    dirs = [str(d) for d in package_dirs]
    erd_dir = erd_package_dir()
    if erd_dir is not None:
        dirs.append(str(erd_dir))
    with _captured_c_stderr() as c_lines:
        try:
            visual = pin.buildGeomFromUrdf(
                model, str(path), pin.GeometryType.VISUAL, package_dirs=dirs
            )
        except Exception as exc:
            err = exc
        else:
            err = None
    if err is not None:
        raise RobotLoadError(
            f"robot.urdf = {str(path)!r}: a visual mesh cannot be found or read "
            f"({_reason(err, c_lines)}); pass robot.package_dirs for package:// URIs"
        )
    return model, visual


def _load_erd(name: str) -> tuple[pin.Model, pin.GeometryModel, str, np.ndarray]:
    import example_robot_data as erd

    names = erd_robot_names()
    if name not in names:
        close = difflib.get_close_matches(name, names, n=3, cutoff=0.5)
        hint = (
            f"did you mean {', '.join(repr(c) for c in close)}?"
            if close
            else f"known: {', '.join(names)}"
        )
        raise RobotLoadError(
            f"robot.name = {name!r}: not a shipped arm "
            f"({', '.join(map(repr, SHIPPED_ARMS))}) nor a robot of example-robot-data; {hint}"
        )
    with _captured_c_stderr() as c_lines:
        try:
            wrapper = erd.load(name)
        except Exception as exc:
            raise RobotLoadError(
                f"robot.name = {name!r}: example-robot-data cannot load it "
                f"({_reason(exc, c_lines)})"
            ) from None
    source = getattr(wrapper, "urdf", None) or f"example-robot-data:{name}"
    if getattr(wrapper, "urdf", None):
        _check_physical(Path(wrapper.urdf), f"robot.name = {name!r}")
    q0 = getattr(wrapper, "q0", None)
    q0 = pin.neutral(wrapper.model) if q0 is None else np.asarray(q0, dtype=float)
    return wrapper.model, wrapper.visual_model, str(source), q0


def _check_arm(model: pin.Model, where: str) -> None:
    if model.njoints < 2:
        raise RobotLoadError(f"{where}: has no movable joint")
    for j in range(1, model.njoints):
        joint = model.joints[j]
        kind = joint.shortname()
        if joint.nq != 1 or joint.nv != 1:
            raise RobotLoadError(
                f"{where}: joint {model.names[j]!r} is {kind} (nq={joint.nq}, nv={joint.nv}); "
                "expected a chain of 1-DoF revolute, continuous or prismatic joints "
                "(lock it with robot.locked_joints)"
            )
        if model.parents[j] != j - 1:
            raise RobotLoadError(
                f"{where}: joint {model.names[j]!r} branches from "
                f"{model.names[model.parents[j]]!r}; expected a serial chain "
                "(lock the extra branch with robot.locked_joints)"
            )
    rng = np.random.default_rng(0)
    data = model.createData()
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lower, upper = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    for _ in range(8):
        q = rng.uniform(lower, upper)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        smallest = np.linalg.eigvalsh(M)[0] if np.all(np.isfinite(M)) else np.nan
        if not smallest > 1e-12 * max(1.0, float(np.abs(M).max())):
            masses = [model.inertias[j].mass for j in range(1, model.njoints)]
            nan = [model.names[j + 1] for j, m in enumerate(masses) if math.isnan(m)]
            massless = [model.names[j + 1] for j, m in enumerate(masses) if m <= 0]
            if nan:
                hint = f"; the link(s) moved by joint(s) {', '.join(map(repr, nan))} have mass NaN"
            elif massless:
                hint = (
                    f"; the link(s) moved by joint(s) {', '.join(map(repr, massless))} have "
                    "mass 0 (missing <inertial>?)"
                )
            else:
                hint = ""
            raise RobotLoadError(
                f"{where}: the mass matrix is singular (smallest eigenvalue {smallest:.3g} "
                f"kg·m²){hint}; every moving link needs mass and inertia"
            )


def _limits(model: pin.Model) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    def bounded(values: np.ndarray, fill: float) -> np.ndarray:
        values = np.array(values, dtype=float)
        values[~np.isfinite(values) | (np.abs(values) >= UNBOUNDED)] = fill
        return values

    lower = bounded(model.lowerPositionLimit, -np.inf)
    upper = bounded(model.upperPositionLimit, np.inf)
    absent = lower >= upper  # URDF joints without <limit> load as [0, 0]
    lower[absent], upper[absent] = -np.inf, np.inf
    velocity = bounded(model.velocityLimit, np.inf)
    velocity[velocity <= 0] = np.inf
    effort = bounded(model.effortLimit, np.inf)
    effort[effort <= 0] = np.inf
    return lower, upper, velocity, effort


def _home(
    model: pin.Model,
    full: pin.Model,
    q_full: np.ndarray | None,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    """Home posture of the (reduced) model: the full model's q0 where given, else 0.

    A continuous joint's (cos θ, sin θ) in q0 becomes its angle θ (rad).
    """
    home = np.zeros(model.nq)
    if q_full is not None:
        angles = angle_configuration(full, q_full)  # one value per velocity index
        for j in range(1, model.njoints):  # joints keep their names in the reduced model
            joint = full.joints[full.getJointId(model.names[j])]
            home[model.joints[j].idx_q] = angles[joint.idx_v]
    for j in range(1, model.njoints):  # a revolute angle outside its limits: try ± 2π
        i = model.joints[j].idx_q
        kind = model.joints[j].shortname()
        if "Prismatic" in kind or kind.startswith("JointModelP"):
            continue
        for turn in (2.0 * np.pi, -2.0 * np.pi):
            if not lower[i] <= home[i] <= upper[i] and lower[i] <= home[i] + turn <= upper[i]:
                home[i] += turn
    outside = (home < lower) | (home > upper)
    home[outside] = 0.5 * (lower[outside] + upper[outside])
    return home


def load_robot(
    name: str = PAPER_ARM,
    urdf: str | os.PathLike[str] | None = None,
    package_dirs: Sequence[str] = (),
    locked_joints: Sequence[str] = (),
    locked_positions: Sequence[float] = (),
    end_effector: str = "",
    tip: str = "",
) -> Robot:
    """Load and check a serial arm, reducing a larger robot to one chain.

    Side branches of a gripper are locked at home, a floating base is welded at home
    when the rest is one arm or ``tip`` is given, and with several chains ``tip`` picks
    one (:func:`fcc_pin.model.chains.plan_chain`); each of these says so in one
    :class:`~fcc_pin.errors.FccPinWarning` line. Continuous joints become unbounded
    angles (:func:`fcc_pin.model.continuous.with_revolute_angles`).

    Args:
        name: ``"paper-2dof"``, ``"panda-gaz"`` (:mod:`fcc_pin.model.panda_gaz`) or an
            ``example-robot-data`` robot name (``"ur5"``,
            ``"panda"``, ``"double_pendulum"`` …); ignored when ``urdf`` is given.
        urdf: Path of a URDF file.
        package_dirs: Extra directories for ``package://`` mesh URIs.
        locked_joints: Joints held fixed (removed from the model), e.g. grippers.
        locked_positions: Their positions (rad or m); empty means zero.
        end_effector: Frame for the end-effector trail; empty picks the last frame moved
            by the last controlled joint.
        tip: Last joint (or a link/frame it moves) of the chain to control; everything
            off the root → tip chain is locked at home. Empty chooses automatically.

    Returns:
        The robot.

    Raises:
        RobotLoadError: With a one-line reason when the robot cannot be used.
    """
    q_home = None
    if urdf is not None:
        path = Path(urdf).expanduser()
        model, visual = _load_urdf(path, package_dirs)
        source, display, where = str(path), path.stem, f"robot.urdf = {str(path)!r}"
    elif name in SHIPPED_ARMS:
        filename, home = SHIPPED_ARMS[name]
        path = shipped_urdf_dir() / filename
        model, visual = _load_urdf(path, package_dirs)
        source, display, where = str(path), name, f"robot.name = {name!r}"
        q_home = None if home is None else np.array(home)
    else:
        model, visual, source, q_home = _load_erd(name)
        display, where = name, f"robot.name = {name!r}"
    full = model
    check_locked(full, locked_joints, locked_positions)
    plan = plan_chain(full, tip, locked_joints, where)
    for note in plan.notes:
        warnings.warn(note, FccPinWarning, stacklevel=2)
    q_ref = reference_configuration(full, q_home, locked_joints, locked_positions)
    locked = [*locked_joints, *plan.locked, *([plan.base] if plan.base else [])]
    model, visual = lock_joints(full, visual, locked, q_ref)
    model, continuous = with_revolute_angles(model)
    _check_arm(model, where)
    lower, upper, velocity, effort = _limits(model)
    home = _home(model, full, q_home, lower, upper)
    frames = [f.name for f in model.frames]
    if end_effector:
        if not model.existFrame(end_effector):
            close = difflib.get_close_matches(end_effector, frames, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise RobotLoadError(f"robot.end_effector: no frame named {end_effector!r}{hint}")
        ee = end_effector
    else:
        # the last frame the tip moves (after a reduction, frames[-1] may be a locked
        # branch's frame fixed to the base, such as baxter's head sensors)
        last = model.njoints - 1
        on_tip = [f.name for f in model.frames if f.parentJoint == last]
        ee = on_tip[-1] if on_tip else frames[-1]
    return Robot(
        name=display,
        model=model,
        visual_model=visual,
        source=source,
        joint_names=tuple(model.names[1:]),
        lower=lower,
        upper=upper,
        velocity_limit=velocity,
        effort_limit=effort,
        end_effector_frame=ee,
        home=home,
        package_dirs=tuple(str(d) for d in package_dirs),
        continuous=tuple(bool(c) for c in continuous),
    )


def load_robot_from_config(config: object) -> Robot:
    """Load the robot described by a :class:`~fcc_pin.config.RobotConfig`."""
    return load_robot(
        name=config.name,  # type: ignore[attr-defined]
        urdf=config.urdf,  # type: ignore[attr-defined]
        package_dirs=config.package_dirs,  # type: ignore[attr-defined]
        locked_joints=config.locked_joints,  # type: ignore[attr-defined]
        locked_positions=config.locked_positions,  # type: ignore[attr-defined]
        end_effector=config.end_effector,  # type: ignore[attr-defined]
        tip=getattr(config, "tip", ""),
    )
