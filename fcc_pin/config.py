"""Typed run configuration: dataclasses, TOML/JSON loading, ``--set`` overrides, variants.

A run is fully determined by one :class:`RunConfig` (and its ``sim.seed``). Configs
are frozen dataclasses; :func:`config_from_dict` builds one from a nested mapping and
checks every key and value (:mod:`fcc_pin.config_values`), raising
:class:`~fcc_pin.errors.ConfigError` with a message that names the dotted key, the
value and what was expected.

Variants of a config are built in one way, a typed nested replace whose keys are field
paths joined by ``__``: ``cfg.with_(plant__friction__fv=50.0, controller__eta=100.0)``,
also spelled :func:`replace` ``(cfg, ...)``. Values are checked exactly as TOML input
is. Dotted ``key=value`` strings belong to the command line and config files only
(:func:`load_config`, :func:`apply_overrides`, :func:`override_changes`).
:func:`config_hash` gives a config's stable content hash.

Per-joint quantities are *vectors*: a scalar (applied to every joint) or a sequence
with one entry per joint. Their length is checked against the robot when a run is
built (:func:`per_joint`).
"""

from __future__ import annotations

import dataclasses
import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from fcc_pin.config_values import (
    build,
    config_hash,
    config_to_dict,
    controller_config_class,
    convert,
    field_types,
    fields_of,
    is_controller,
    unknown_key,
)
from fcc_pin.controllers.configs import CONFIGS, ControllerConfig
from fcc_pin.errors import ConfigError
from fcc_pin.presets import expand_sensing_preset
from fcc_pin.vectors import Vector, ge0, gt0

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

__all__ = [
    "DisturbanceConfig",
    "FrictionConfig",
    "InitialConfig",
    "MetricsConfig",
    "NoiseConfig",
    "PayloadConfig",
    "PlantConfig",
    "RobotConfig",
    "RunConfig",
    "SensingConfig",
    "SimConfig",
    "TrajectoryConfig",
    "apply_overrides",
    "config_from_dict",
    "config_hash",
    "config_to_dict",
    "load_config",
    "merge_changes",
    "override_changes",
    "parse_override",
    "parse_value",
    "read_config_file",
    "replace",
]


@dataclass(frozen=True)
class RobotConfig:
    """Which arm to simulate.

    Attributes:
        name: ``"paper-2dof"`` (the shipped arm of the paper) or a robot of
            ``example-robot-data`` such as ``"ur5"`` or ``"panda"``.
        urdf: Path of a URDF file; when given it takes precedence over ``name``.
        package_dirs: Directories searched for ``package://`` mesh URIs.
        locked_joints: Joint names held fixed at ``locked_positions`` (e.g. grippers).
        locked_positions: Positions (rad or m) of the locked joints; empty means zero.
        end_effector: Frame whose trail is drawn; empty picks the last frame moved by the
            last controlled joint.
        tip: The last joint (or a link/frame it moves) of the chain to control, for a
            robot with several chains (baxter: ``"left_w2"``) or a floating base holding
            an arm; everything off the root → tip chain is locked at home and a floating
            base welded there. Empty: a single arm is found automatically.
    """

    name: str = "paper-2dof"
    urdf: str | None = None
    package_dirs: tuple[str, ...] = ()
    locked_joints: tuple[str, ...] = ()
    locked_positions: tuple[float, ...] = ()
    end_effector: str = ""
    tip: str = ""


@dataclass(frozen=True)
class TrajectoryConfig:
    """Desired joint trajectory: the paper's sine or a smooth point-to-point motion.

    ``kind = "sine"``: ``q_d(t) = offset + amplitude·sin(2π·frequency·t + phase)``.
    ``kind = "quintic"``: minimum-jerk segments through ``waypoints`` (zero velocity and
    acceleration at each), ``segment_time`` seconds each, then held at the last one.

    Attributes:
        kind: Reference family: ``"sine"`` (the paper's) or ``"quintic"``.
        amplitude: Sine amplitude per joint (rad).
        frequency: Sine frequency per joint (Hz); the paper's 0.5π rad/s is 0.25 Hz.
        offset: Sine offset per joint (rad); unset means the robot's home posture
            (zero for the paper's arm, example-robot-data's reference posture else).
        phase: Sine phase per joint (rad).
        waypoints: Quintic waypoints, one position vector per waypoint (rad); a scalar
            row applies to every joint. At least two.
        segment_time: Duration of each quintic segment (s): a scalar for all segments
            or one per segment.
        limit_policy: When the reference leaves the robot's position or velocity
            limits: ``"refuse"`` (an error naming joint, value and limit) or ``"scale"``
            (shrink the sine amplitude about the offset, or stretch the quintic segment
            times, to fit with a 5 % margin).
    """

    kind: Literal["sine", "quintic"] = "sine"
    amplitude: Vector = 2.0
    frequency: Vector = field(default=0.25, metadata=gt0("Hz"))
    offset: Vector | None = None
    phase: Vector = 0.0
    waypoints: tuple[Vector, ...] = ()
    segment_time: Vector = field(default=1.0, metadata=gt0("s"))
    limit_policy: Literal["refuse", "scale"] = "scale"


@dataclass(frozen=True)
class FrictionConfig:
    """Joint friction: eq. 41 by default, optionally Stribeck, LuGre and cogging.

    With the defaults, F_i = fv_i·q̇_i + fc_i·sgn(q̇_i) (eq. 41). See
    :mod:`fcc_pin.plant.friction` for the extended models.

    Attributes:
        model: ``"static"`` (eq. 41, optionally with Stribeck decay) or ``"lugre"``.
        fv: Viscous coefficient per joint (N·m·s/rad).
        fc: Coulomb level per joint (N·m).
        fs: Static (breakaway) level per joint (N·m), ≥ fc; unset means fc (no Stribeck).
        vs: Stribeck velocity per joint (rad/s).
        sigma0: LuGre bristle stiffness per joint (N·m/rad).
        sigma1: LuGre bristle damping per joint (N·m·s/rad).
        cogging_amplitude: Amplitude A of the cogging torque A·sin(N·q + φ) (N·m).
        cogging_cycles: Cogging cycles N per revolution.
        cogging_phase: Cogging phase φ (rad).
        phi1, phi2, phi3: Sigmoid law φ1/(1+e^(−φ2(q̇+φ3))) − φ1/(1+e^(−φ2φ3)) per joint
            (N·m, s/rad, rad/s; off while φ1 = 0), Gaz et al. 2019's Panda friction.
        preset: A named table that sets the keys it names (``"gaz2019"``: the Panda's
            sigmoid law; see :mod:`fcc_pin.plant.friction_presets`); empty: none.
        preset_file: A TOML file of user presets, one ``[name]`` table each.
        scale: ``"absolute"`` (values in N·m, N·m·s/rad) or ``"effort"``: fc, fs and
            cogging_amplitude are fractions of each joint's effort limit, and fv is the
            fraction of the effort limit reached at the joint's velocity limit — a
            way to give any arm comparable friction without knowing its sizes.
    """

    model: Literal["static", "lugre"] = "static"
    scale: Literal["absolute", "effort"] = "absolute"
    fv: Vector = field(default=0.0, metadata=ge0("N·m·s/rad"))
    fc: Vector = field(default=0.0, metadata=ge0("N·m"))
    fs: Vector | None = field(default=None, metadata=ge0("N·m"))
    vs: Vector = field(default=0.05, metadata=gt0("rad/s"))
    sigma0: Vector = field(default=1e5, metadata=gt0("N·m/rad"))
    sigma1: Vector = field(default=10.0, metadata=ge0("N·m·s/rad"))
    cogging_amplitude: Vector = field(default=0.0, metadata=ge0("N·m"))
    cogging_cycles: Vector = field(default=50.0, metadata=ge0("cycles/rev"))
    cogging_phase: Vector = 0.0
    phi1: Vector = field(default=0.0, metadata=ge0("N·m"))
    phi2: Vector = field(default=1.0, metadata=gt0("s/rad"))
    phi3: Vector = 0.0
    preset: str = ""
    preset_file: str = ""


@dataclass(frozen=True)
class DisturbanceConfig:
    """A time-varying external torque τ_d(t) (N·m), opposing the motor as in eq. 1.

    Attributes:
        kind: ``"none"``, ``"step"`` (amplitude from ``start`` on), ``"sine"``
            (amplitude·sin(2π·frequency·(t − start)) from ``start`` on) or ``"impulse"``
            (a rectangular pulse of ``width`` seconds at ``start``).
        amplitude: Peak torque per joint (N·m).
        start: Onset time (s).
        frequency: Frequency of ``"sine"`` (Hz).
        width: Duration of ``"impulse"`` (s).
    """

    kind: Literal["none", "step", "sine", "impulse"] = "none"
    amplitude: Vector = 0.0
    start: float = field(default=0.0, metadata=ge0("s"))
    frequency: float = field(default=1.0, metadata=gt0("Hz"))
    width: float = field(default=0.01, metadata=gt0("s"))


@dataclass(frozen=True)
class PayloadConfig:
    """A payload attached to the last link mid-run; only the plant's model changes.

    Attributes:
        mass: Point mass added to the last link (kg); 0 means no payload change.
        time: When it is attached (s).
        position: Its position in the last joint's frame (m); unset means the
            end-effector frame's origin.
    """

    mass: float = field(default=0.0, metadata=ge0("kg"))
    time: float = field(default=0.0, metadata=ge0("s"))
    position: tuple[float, ...] | None = None


@dataclass(frozen=True)
class PlantConfig:
    """The simulated arm's physics beyond the rigid-body model.

    Attributes:
        friction: Joint friction.
        integrator: ``"sticking"`` (default: set-valued Coulomb/static friction solved
            exactly in the velocity update, so joints can stick), ``"semi-implicit-euler"``
            or ``"rk4"`` (explicit, sgn(0) = 0: a joint that should stick chatters
            through zero at each reversal).
        external_torque: Constant external joint torque τ_d per joint (N·m), eq. 1.
        disturbance: Time-varying external torque.
        payload: Payload change during the run.
        engine: Physics engine of the plant: ``"pinocchio"`` (default, every option
            above) or ``"mujoco"`` (the same URDF in MuJoCo, extra ``mujoco``: viscous
            friction as joint damping, Coulomb friction as its soft ``frictionloss``;
            see the README's "MuJoCo as a second plant").
    """

    friction: FrictionConfig = field(default_factory=FrictionConfig)
    integrator: Literal["sticking", "semi-implicit-euler", "rk4"] = "sticking"
    external_torque: Vector = 0.0
    disturbance: DisturbanceConfig = field(default_factory=DisturbanceConfig)
    payload: PayloadConfig = field(default_factory=PayloadConfig)
    engine: Literal["pinocchio", "mujoco"] = "pinocchio"


@dataclass(frozen=True)
class SimConfig:
    """Sampled-data loop timing.

    Attributes:
        period: Control period L (s); the torque is held over each period.
        substeps: Plant integration sub-steps per period (h = L/substeps).
        duration: Simulated time (s); the run has ``round(duration/period)`` samples.
        seed: Seed of every random element of the run.
        max_velocity: A joint speed above this (rad/s) counts as a runaway and stops
            the run with an error.
        log_every: Keep every this-many samples in the result's time series, or
            ``"auto"``: every sample while the logs stay under 256 MiB, else the
            smallest decimation that fits. Metrics always use every sample of their
            window, which is kept in full.
    """

    period: float = field(default=1e-3, metadata=gt0("s"))
    substeps: int = field(default=10, metadata={"ge": 1, "doc": "sub-steps"})
    duration: float = field(default=20.0, metadata=gt0("s"))
    seed: int = 0
    max_velocity: float = field(default=1e3, metadata=gt0("rad/s"))
    log_every: int | Literal["auto"] = field(default="auto", metadata={"ge": 1, "doc": "samples"})


@dataclass(frozen=True)
class NoiseConfig:
    """Additive Gaussian measurement noise (seeded by ``sim.seed``).

    Attributes:
        position: Standard deviation on positions (rad).
        velocity: Standard deviation on measured velocities (rad/s).
    """

    position: float = field(default=0.0, metadata=ge0("rad"))
    velocity: float = field(default=0.0, metadata=ge0("rad/s"))


@dataclass(frozen=True)
class SensingConfig:
    """What the controller measures.

    The chain is: encoder quantisation → position noise → velocity (sensor + noise,
    or backward difference of the measured positions) → acceleration for TDE →
    measurement delay → optional first-order filter on the acceleration. The key
    ``preset`` (``"ideal"``, ``"realistic"``) sets them all at once: :mod:`fcc_pin.presets`.

    Attributes:
        acceleration: Source of the TDE acceleration q̈_{k−1}: ``"ideal"`` (default: the
            plant's exact mean acceleration over the last period, (q̇_k − q̇_{k−1})/L,
            which makes u_{k−1} − M̄·q̈_{k−1} the period's exact mean of u − M̄·q̈ and
            converges with the sub-step under every integrator), ``"end-of-period"`` (the
            plant's acceleration at t_k⁻: exact under ``sticking``, but under the explicit
            integrators it takes sgn() of a velocity that chatters around zero and does
            not converge with Coulomb friction) or ``"finite-difference"``
            ((q_k − 2q_{k−1} + q_{k−2})/L² from measured positions, what a robot has).
        velocity: ``"sensor"`` (true velocity plus noise) or ``"backward-difference"``
            ((q_k − q_{k−1})/L from measured positions).
        noise: Additive measurement noise.
        quantization: Encoder counts per revolution (0: no quantisation).
        delay: Measurement delay in samples.
        acceleration_filter: Cut-off (Hz) of a first-order low-pass on the TDE
            acceleration (0: no filter).
    """

    acceleration: Literal["ideal", "end-of-period", "finite-difference"] = "ideal"
    velocity: Literal["sensor", "backward-difference"] = "sensor"
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    quantization: int = field(default=0, metadata={"ge": 0, "doc": "counts/rev"})
    delay: int = field(default=0, metadata={"ge": 0, "doc": "samples"})
    acceleration_filter: float = field(default=0.0, metadata=ge0("Hz"))

    @property
    def is_ideal(self) -> bool:
        """True when measurements are the exact sampled state."""
        return (
            self.velocity == "sensor"
            and self.noise.position == 0.0
            and self.noise.velocity == 0.0
            and self.quantization == 0
            and self.delay == 0
            and self.acceleration_filter == 0.0
        )

    @staticmethod
    def expand_preset(data: Mapping[str, Any], prefix: str) -> dict[str, Any]:
        """The section's keys with ``preset`` replaced by the preset's (keys given win)."""
        return expand_sensing_preset(data, prefix or "sensing")


@dataclass(frozen=True)
class InitialConfig:
    """Initial state of the arm.

    Attributes:
        mode: ``"reference"`` starts on the reference (q = q_d(0), q̇ = q̇_d(0));
            ``"rest"`` starts at q = q_d(0) with q̇ = 0.
        q: Explicit initial position per joint (rad); overrides ``mode``'s position.
        dq: Explicit initial velocity per joint (rad/s); overrides ``mode``'s velocity.
    """

    mode: Literal["reference", "rest"] = "reference"
    q: Vector | None = None
    dq: Vector | None = None


@dataclass(frozen=True)
class MetricsConfig:
    """How tracking errors are summarised.

    Attributes:
        window_periods: Metrics use the last this-many periods of the reference.
    """

    window_periods: float = field(default=3.0, metadata=gt0("periods"))


@dataclass(frozen=True)
class RunConfig:
    """Everything that determines one simulation run."""

    robot: RobotConfig = field(default_factory=RobotConfig)
    trajectory: TrajectoryConfig = field(default_factory=TrajectoryConfig)
    plant: PlantConfig = field(default_factory=PlantConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    sensing: SensingConfig = field(default_factory=SensingConfig)
    controller: ControllerConfig = field(default_factory=lambda: CONFIGS["fcc"]())
    initial: InitialConfig = field(default_factory=InitialConfig)
    metrics: MetricsConfig = field(default_factory=MetricsConfig)

    @property
    def n_steps(self) -> int:
        """Number of control samples of the run."""
        return int(round(self.sim.duration / self.sim.period))

    def with_(self, **changes: Any) -> RunConfig:
        """A validated copy with ``changes``: ``cfg.with_(plant__friction__fv=50.0)``.

        The method spelling of :func:`replace`, which documents the keys and values.
        """
        return replace(self, **changes)


def config_from_dict(data: Mapping[str, Any]) -> RunConfig:
    """Build a validated :class:`RunConfig` from a nested mapping.

    Args:
        data: Nested mapping of config sections (missing keys take defaults).

    Returns:
        The configuration.

    Raises:
        ConfigError: For an unknown key or a value of the wrong type or range.
    """
    return build(RunConfig, data, "")


def parse_value(raw: str) -> Any:
    """Read the value of an override (``500``, ``[1, 2]``, ``"a"``) as TOML.

    Bare words that are not valid TOML (``rk4``, ``finite-difference``) are strings.
    """
    raw = raw.strip()
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw


def parse_override(text: str) -> tuple[str, Any]:
    """Split a ``dotted.key=value`` override; the value is read by :func:`parse_value`.

    Raises:
        ConfigError: When ``text`` has no ``=`` or an empty key.
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise ConfigError(f"--set {text!r}: expected dotted.key=value, e.g. controller.eta=500")
    return key, parse_value(raw)


def apply_overrides(data: Mapping[str, Any], overrides: Sequence[str]) -> dict[str, Any]:
    """Return a copy of nested mapping ``data`` with ``--set`` overrides applied.

    Setting ``controller.name`` to another controller drops the previous controller's
    keys that only it knows, so ``--set controller.name=tdc`` works on any base config.
    Setting ``sensing.preset`` replaces every sensing key (:mod:`fcc_pin.presets`).
    """
    result = json.loads(json.dumps(data))
    for text in overrides:
        key, value = parse_override(text)
        _merge(result, key.split("."), value, f"--set {text!r}")
    return result


def merge_changes(data: Mapping[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of nested mapping ``data`` with typed ``changes`` written in, unchecked.

    The mapping form of :func:`replace` (same keys, same controller switch), for a
    combination that is to be checked later — a sweep point that no config may accept
    is run as an error point. Values must be JSON-serialisable.

    Raises:
        ConfigError: When a key path runs through a value.
    """
    result = json.loads(json.dumps(data))
    for name, value in changes.items():
        _merge(result, name.split("__"), value, name.replace("__", "."))
    return result


def _merge(node: dict[str, Any], parts: list[str], value: Any, where: str) -> None:
    """Write ``value`` at key path ``parts`` of nested dict ``node`` (``where`` names it)."""
    for i, part in enumerate(parts[:-1]):
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ConfigError(f"{where}: {'.'.join(parts[: i + 1])} is a value, not a table")
        node = child
    if parts == ["sensing", "preset"]:  # a preset sets every sensing key
        node.clear()
    if parts == ["controller", "name"] and node.get("name", value) != value:
        new = controller_config_class(value) if isinstance(value, str) else None
        known = {f.name for f in dataclasses.fields(new)} if new else set()
        for old_key in [k for k in node if k not in known]:
            del node[old_key]
    node[parts[-1]] = value


def read_config_file(path: str | Path) -> dict[str, Any]:
    """Read a TOML (or JSON, by extension) config file into a nested dict.

    Raises:
        ConfigError: When the file is missing or not valid TOML/JSON.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"config file {str(path)!r}: cannot be read ({exc.strerror})") from None
    try:
        if path.suffix.lower() == ".json":
            data = json.loads(text)
            return data.get("config", data) if isinstance(data, dict) else data
        return tomllib.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"config file {str(path)!r}: not valid TOML/JSON ({exc})") from None


def load_config(path: str | Path | None = None, overrides: Sequence[str] = ()) -> RunConfig:
    """Load a run config from an optional file plus ``--set`` overrides.

    Args:
        path: TOML or JSON file; ``None`` starts from the defaults.
        overrides: ``dotted.key=value`` strings applied in order.

    Returns:
        The validated configuration.
    """
    data = read_config_file(path) if path is not None else {}
    return config_from_dict(apply_overrides(data, overrides))


def override_changes(overrides: Sequence[str]) -> dict[str, Any]:
    """Read ``dotted.key=value`` strings (``--set``, ``--grid`` values) as typed changes.

    The boundary between the command line and :func:`replace`: ``"plant.friction.fv=50"``
    becomes ``{"plant__friction__fv": 50}``. Values are read as TOML, as by
    :func:`parse_override`; they are checked when the changes are applied.

    Raises:
        ConfigError: For a string without ``=`` or with an empty key.
    """
    changes: dict[str, Any] = {}
    for text in overrides:
        key, value = parse_override(text)
        name = key.replace(".", "__")
        changes.pop(name, None)  # a repeated key applies in its last position, as --set does
        changes[name] = value
    return changes


def replace(config: RunConfig, **changes: Any) -> RunConfig:
    """Return a validated copy of ``config`` with typed nested ``changes``.

    Each keyword is a field path joined by ``__``; changes apply in order, each checked
    as it is applied::

        replace(cfg, plant__friction__fv=50.0, controller__eta=100.0)
        cfg.with_(plant__friction__fv=50.0, controller__eta=100.0)   # the same

    A value is checked exactly as the same value in a TOML file (type, range, per-joint
    vector, literal choice), with the key named in dotted form in the error; a whole
    section may be given as its dataclass or a mapping (``plant__friction={"fv": 5}``).
    Setting ``controller__name`` to another controller switches the controller section
    to that controller's config class: the keys both classes know keep their values,
    the others take the new class's defaults (as ``--set controller.name=…`` does).
    Sections not on a changed path are shared with ``config`` (configs are frozen).

    Args:
        config: The configuration to vary.
        **changes: ``section__…__field=value`` pairs.

    Returns:
        The new configuration; ``config`` itself is unchanged.

    Raises:
        ConfigError: For an unknown key (named in dotted form, with a did-you-mean) or
            a value of the wrong type or range.
    """
    for name, value in changes.items():
        path = name.split("__")
        if not all(path) or any("." in part for part in path):
            raise ConfigError(
                f"{name}: expected a key path joined by __ such as plant__friction__fv, "
                "not a dotted key"
            )
        config = _replace_path(config, path, value, "")
    return config


def _replace_path(node: Any, path: list[str], value: Any, prefix: str) -> Any:
    """``node`` (the section at dotted ``prefix``) with ``path`` set to ``value``."""
    cls, head, rest = type(node), path[0], path[1:]
    fields = fields_of(cls)
    if head == "preset" and not rest and hasattr(cls, "expand_preset"):  # the whole section
        return build(cls, {"preset": value}, prefix)
    if head not in fields:
        raise unknown_key(head, cls, prefix)
    dotted = f"{prefix}.{head}" if prefix else head
    if rest:
        child = getattr(node, head)
        if not dataclasses.is_dataclass(child):
            raise ConfigError(f"{dotted}.{'.'.join(rest)}: {dotted} is a value, not a table")
        new = _replace_path(child, rest, value, dotted)
    elif is_controller(cls) and head == "name" and value != node.name:
        target = controller_config_class(value) if isinstance(value, str) else None
        known = {f.name for f in dataclasses.fields(target)} if target else set()
        kept = {k: v for k, v in config_to_dict(node).items() if k in known}
        return build(ControllerConfig, {**kept, "name": value}, prefix)
    else:
        new = convert(value, field_types(cls)[head], dotted, fields[head].metadata)
    return dataclasses.replace(node, **{head: new})
