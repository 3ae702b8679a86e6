"""Desired joint trajectories with exact derivatives, and their check against the limits.

Two references, both for any number of joints:

- :class:`SineTrajectory`, the paper's q_d = offset + A·sin(2πft + φ), per joint;
- :class:`QuinticTrajectory`, a smooth point-to-point motion through waypoints: each
  segment is the minimum-jerk quintic q_a + (q_b − q_a)·s(τ), s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,
  τ = (t − t_j)/T_j, so velocity and acceleration are zero at every waypoint; the
  reference holds the last waypoint afterwards (and the first one before t = 0).

Both give q_d, q̇_d and q̈_d analytically (:meth:`evaluate`), their number of joints and
a ``period`` used for metrics windows (sine: the slowest joint's period; quintic: the
total duration).

:func:`check_limits` compares a reference with the robot's position and velocity
limits over the run, exactly (no sampling): it refuses a reference that leaves them,
with a message naming the joint, the extreme value, the limit and the key to change,
or (``limit_policy = "scale"``) shrinks the sine amplitude about its offset or
stretches the quintic's segment times so that the reference fits with a 5 % margin.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from fcc_pin.errors import ConfigError
from fcc_pin.vectors import per_joint

LIMIT_MARGIN = 0.05
"""Margin of the ``"scale"`` policy: the scaled reference uses at most 95 % of the
distance from the offset (or waypoint) to each position limit and 95 % of the
velocity limit."""

_PEAK_SPEED = 1.875
"""max s'(τ) of the minimum-jerk profile, at τ = 1/2."""

_PEAK_ACCEL = 10.0 * math.sqrt(3.0) / 3.0
"""max |s''(τ)| of the minimum-jerk profile, at τ = (3 ∓ √3)/6."""

_PEAK_JERK = 60.0
"""max |s'''(τ)| of the minimum-jerk profile, at τ = 0 and τ = 1."""

_TOL = 1e-12
"""Relative tolerance of the limit comparisons (a reference *at* a limit is allowed)."""


def _fmt(values: np.ndarray | Sequence[float]) -> str:
    return json.dumps([float(f"{v:.6g}") for v in np.ravel(values)])


@dataclass(frozen=True)
class SineTrajectory:
    """q_d(t) = offset + amplitude·sin(2π·frequency·t + phase), per joint.

    The paper's reference is amplitude 2 rad, frequency 0.25 Hz (0.5π rad/s) on both
    joints.

    Attributes:
        amplitude: Amplitude per joint (rad).
        frequency: Frequency per joint (Hz), > 0.
        offset: Offset per joint (rad).
        phase: Phase per joint (rad).
    """

    amplitude: np.ndarray
    frequency: np.ndarray
    offset: np.ndarray
    phase: np.ndarray

    @classmethod
    def from_config(
        cls, config: object, n_joints: int, home: np.ndarray | None = None
    ) -> SineTrajectory:
        """Build from a :class:`~fcc_pin.config.TrajectoryConfig` for ``n_joints`` joints."""
        return cls(
            amplitude=per_joint(config.amplitude, n_joints, "trajectory.amplitude"),  # type: ignore[attr-defined]
            frequency=per_joint(config.frequency, n_joints, "trajectory.frequency"),  # type: ignore[attr-defined]
            offset=(
                (np.zeros(n_joints) if home is None else np.array(home, dtype=float))
                if config.offset is None  # type: ignore[attr-defined]
                else per_joint(config.offset, n_joints, "trajectory.offset")  # type: ignore[attr-defined]
            ),
            phase=per_joint(config.phase, n_joints, "trajectory.phase"),  # type: ignore[attr-defined]
        )

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.amplitude.shape[0])

    @property
    def period(self) -> float:
        """The reference's repetition period (s): that of its slowest joint."""
        return float(1.0 / self.frequency.min())

    @property
    def time_scale(self) -> float:
        """The fastest joint's period (s), to choose a sampling density."""
        return float(1.0 / self.frequency.max())

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired position (rad), velocity (rad/s) and acceleration (rad/s²).

        Args:
            t: Time(s) (s), shape ``S``.

        Returns:
            Three arrays of shape ``S + (n_joints,)``.
        """
        t = np.asarray(t, dtype=float)[..., None]
        w = 2.0 * np.pi * self.frequency
        angle = w * t + self.phase
        sin, cos = np.sin(angle), np.cos(angle)
        q = self.offset + self.amplitude * sin
        dq = self.amplitude * w * cos
        ddq = -self.amplitude * w * w * sin
        return q, dq, ddq

    def extremes(self, duration: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact min q_d, max q_d (rad) and max |q̇_d| (rad/s) per joint over [0, duration].

        ``duration = None`` means a run long enough to reach every peak.
        """
        if duration is None:
            s_min, s_max, c_abs = -np.ones(self.n_joints), np.ones(self.n_joints), None
        else:
            a = self.phase
            b = self.phase + 2.0 * np.pi * self.frequency * max(float(duration), 0.0)
            s_min, s_max = _sin_range(a, b)
            c_min, c_max = _sin_range(a + 0.5 * np.pi, b + 0.5 * np.pi)  # cos = sin(· + π/2)
            c_abs = np.maximum(np.abs(c_min), np.abs(c_max))
        lo = self.offset + np.minimum(self.amplitude * s_min, self.amplitude * s_max)
        hi = self.offset + np.maximum(self.amplitude * s_min, self.amplitude * s_max)
        speed = np.abs(self.amplitude) * 2.0 * np.pi * self.frequency
        if c_abs is not None:
            speed = speed * c_abs
        return lo, hi, speed

    def to_config(self) -> dict[str, object]:
        """The :class:`~fcc_pin.config.TrajectoryConfig` keys that describe this reference."""
        return {
            "kind": "sine",
            "amplitude": self.amplitude.tolist(),
            "frequency": self.frequency.tolist(),
            "offset": self.offset.tolist(),
            "phase": self.phase.tolist(),
        }


def _sin_range(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact min and max of sin over the angle intervals [a, b] (elementwise, a ≤ b)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    two_pi = 2.0 * np.pi
    has_max = np.floor((b - 0.5 * np.pi) / two_pi) >= np.ceil((a - 0.5 * np.pi) / two_pi)
    has_min = np.floor((b + 0.5 * np.pi) / two_pi) >= np.ceil((a + 0.5 * np.pi) / two_pi)
    ends_lo = np.minimum(np.sin(a), np.sin(b))
    ends_hi = np.maximum(np.sin(a), np.sin(b))
    return np.where(has_min, -1.0, ends_lo), np.where(has_max, 1.0, ends_hi)


@dataclass(frozen=True)
class QuinticTrajectory:
    """Minimum-jerk point-to-point motion through waypoints, then held at the last one.

    Segment j goes from ``waypoints[j]`` to ``waypoints[j + 1]`` in ``segment_time[j]``
    seconds as q = q_a + (q_b − q_a)·s(τ), s(τ) = 10τ³ − 15τ⁴ + 6τ⁵: velocity and
    acceleration are zero at every waypoint and q_d, q̇_d, q̈_d are continuous (the jerk
    jumps at the waypoints). Each joint moves monotonically within a segment, so the
    position extremes are waypoints; the peak speed of a segment is 1.875·|Δq|/T, at
    its midpoint.

    Attributes:
        waypoints: Positions, shape ``(p, n_joints)`` with p ≥ 2 (rad).
        segment_time: Duration of each of the p − 1 segments (s), > 0.
    """

    waypoints: np.ndarray
    segment_time: np.ndarray

    def __post_init__(self) -> None:
        w = np.asarray(self.waypoints, dtype=float)
        T = np.asarray(self.segment_time, dtype=float)
        if w.ndim != 2 or w.shape[0] < 2:
            raise ConfigError(
                f"trajectory.waypoints has {w.shape[0] if w.ndim else 0} waypoint(s): "
                'expected at least 2 for trajectory.kind = "quintic"'
            )
        if T.shape != (w.shape[0] - 1,) or not np.all(T > 0) or not np.all(np.isfinite(T)):
            raise ConfigError(
                f"trajectory.segment_time = {_fmt(T)}: expected {w.shape[0] - 1} finite "
                "durations > 0 s (one per segment)"
            )
        object.__setattr__(self, "waypoints", w)
        object.__setattr__(self, "segment_time", T)
        knots = np.concatenate([[0.0], np.cumsum(T)])
        object.__setattr__(self, "_knots", knots)
        # Durations consistent with the knots to the last bit, so τ = 1 exactly at a knot.
        object.__setattr__(self, "_spans", np.diff(knots))

    @classmethod
    def from_config(cls, config: object, n_joints: int) -> QuinticTrajectory:
        """Build from a :class:`~fcc_pin.config.TrajectoryConfig` for ``n_joints`` joints.

        A waypoint given as a scalar applies to every joint; ``segment_time`` is a
        scalar (every segment) or one duration per segment.
        """
        rows = config.waypoints  # type: ignore[attr-defined]
        if len(rows) < 2:
            raise ConfigError(
                f"trajectory.waypoints = {json.dumps(list(rows))}: expected at least 2 "
                'waypoints (one position per joint each, rad) for trajectory.kind = "quintic"'
            )
        waypoints = np.stack(
            [per_joint(row, n_joints, f"trajectory.waypoints[{i}]") for i, row in enumerate(rows)]
        )
        segment_time = per_joint(
            config.segment_time,  # type: ignore[attr-defined]
            len(rows) - 1,
            "trajectory.segment_time",
            what="segment",
        )
        return cls(waypoints=waypoints, segment_time=segment_time)

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.waypoints.shape[1])

    @property
    def knots(self) -> np.ndarray:
        """Times at which the waypoints are reached (s), shape ``(p,)``."""
        return self._knots  # type: ignore[attr-defined]

    @property
    def duration(self) -> float:
        """Time to reach the last waypoint (s)."""
        return float(self.knots[-1])

    @property
    def period(self) -> float:
        """Window length for metrics (s): the total duration of the motion."""
        return self.duration

    @property
    def time_scale(self) -> float:
        """Shortest segment time (s) (used to choose a sampling density)."""
        return float(self.segment_time.min())

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired position (rad), velocity (rad/s) and acceleration (rad/s²).

        Args:
            t: Time(s) (s), shape ``S``; before 0 the first waypoint is held, after
                :attr:`duration` the last.

        Returns:
            Three arrays of shape ``S + (n_joints,)``.
        """
        t = np.asarray(t, dtype=float)
        knots = self.knots
        j = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, knots.shape[0] - 2)
        T = self._spans[j]  # type: ignore[attr-defined]
        tau = np.clip((t - knots[j]) / T, 0.0, 1.0)
        tau2 = tau * tau
        s = tau2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
        ds = 30.0 * tau2 * (1.0 + tau * (-2.0 + tau))  # 30τ²(1 − τ)²
        dds = 60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau))  # 60τ(1 − τ)(1 − 2τ)
        start, end = self.waypoints[j], self.waypoints[j + 1]
        delta = end - start
        q = start * (1.0 - s)[..., None] + end * s[..., None]  # exact at both waypoints
        dq = delta * (ds / T)[..., None]
        ddq = delta * (dds / (T * T))[..., None]
        return q, dq, ddq

    def extremes(self, duration: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact min q_d, max q_d (rad) and max |q̇_d| (rad/s) per joint over [0, duration]."""
        lo, hi, speed = self.segment_extremes(duration)
        return lo.min(axis=0), hi.max(axis=0), speed.max(axis=0)

    def segment_extremes(
        self, duration: float | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-segment exact min q_d, max q_d and max |q̇_d| over [0, duration].

        Returns:
            Three arrays of shape ``(p − 1, n_joints)``; segments that start after
            ``duration`` report their start position and zero speed.
        """
        horizon = np.inf if duration is None else max(float(duration), 0.0)
        knots, T = self.knots[:-1], self._spans  # type: ignore[attr-defined]
        tau_end = np.clip((horizon - knots) / T, 0.0, 1.0)  # reached part of each segment
        tau_peak = np.minimum(0.5, tau_end)  # speed rises until τ = 1/2
        s_end = tau_end**3 * (10.0 + tau_end * (-15.0 + 6.0 * tau_end))
        ds_peak = 30.0 * tau_peak**2 * (1.0 - tau_peak) ** 2
        start = self.waypoints[:-1]
        delta = self.waypoints[1:] - start
        end = start * (1.0 - s_end)[:, None] + self.waypoints[1:] * s_end[:, None]
        speed = np.abs(delta) * (ds_peak / T)[:, None]
        return np.minimum(start, end), np.maximum(start, end), speed

    def to_config(self) -> dict[str, object]:
        """The :class:`~fcc_pin.config.TrajectoryConfig` keys that describe this reference."""
        return {
            "kind": "quintic",
            "waypoints": self.waypoints.tolist(),
            "segment_time": self.segment_time.tolist(),
        }


Trajectory = SineTrajectory | QuinticTrajectory
"""Any reference of this module."""


def make_trajectory(config: object, n_joints: int, home: np.ndarray | None = None) -> Trajectory:
    """Build the trajectory a :class:`~fcc_pin.config.TrajectoryConfig` describes.

    Args:
        config: The trajectory config.
        n_joints: Number of joints.
        home: The robot's home posture, the sine's offset when ``config.offset`` is unset
            (zero when not given).

    Raises:
        ConfigError: For vectors of the wrong length, fewer than two quintic waypoints,
            or waypoints given for a sine reference.
    """
    kind = getattr(config, "kind", "sine")
    if kind == "quintic":
        return QuinticTrajectory.from_config(config, n_joints)
    if kind == "sine":
        if getattr(config, "waypoints", ()):
            raise ConfigError(
                'trajectory.waypoints is set but trajectory.kind = "sine": set '
                'trajectory.kind = "quintic" to move through the waypoints'
            )
        return SineTrajectory.from_config(config, n_joints, home)
    raise ConfigError(f'trajectory.kind = {kind!r}: expected "sine" or "quintic"')


# --------------------------------------------------------------------------- limits


def _joint(i: int, names: Sequence[str] | None) -> str:
    return f"joint {i + 1} ({names[i]})" if names else f"joint {i + 1}"


def check_limits(
    trajectory: Trajectory,
    lower: np.ndarray,
    upper: np.ndarray,
    velocity_limit: np.ndarray,
    duration: float | None = None,
    policy: str = "refuse",
    joint_names: Sequence[str] | None = None,
) -> tuple[Trajectory, list[str]]:
    """Check a reference against position and velocity limits over [0, duration].

    The extremes are computed exactly (sine: the peaks reached within the run;
    quintic: the waypoints and the segment mid-points), not sampled. A reference that
    touches a limit is accepted; one that goes beyond it is refused or, with policy
    ``"scale"``, adjusted with a 5 % margin (:data:`LIMIT_MARGIN`):

    - sine: the amplitude of each offending joint is shrunk about its offset so that
      the joint uses at most 95 % of the distance from the offset to its position limit
      and 95 % of its velocity limit (frequency and period are unchanged);
    - quintic: each segment whose peak speed exceeds a limit is slowed down
      (``segment_time`` stretched) to 95 % of the limit. Waypoints outside the position
      limits cannot be fixed by timing and are always refused.

    Args:
        trajectory: The reference.
        lower: Lower position limits per joint (rad; −inf when unbounded).
        upper: Upper position limits per joint (rad; +inf when unbounded).
        velocity_limit: Velocity limits per joint (rad/s; inf when unbounded).
        duration: Length of the run (s); ``None`` checks the whole reference.
        policy: ``"refuse"`` or ``"scale"``.
        joint_names: Names for the messages (optional).

    Returns:
        The (possibly adjusted) trajectory and one message per adjustment (empty when
        the reference is within the limits).

    Raises:
        ConfigError: When the reference leaves the limits and cannot or may not be
            adjusted; the message names the joint, the extreme value, the limit and the
            key to change.
    """
    if policy not in ("refuse", "scale"):
        raise ConfigError(f'trajectory.limit_policy = {policy!r}: expected "refuse" or "scale"')
    n = trajectory.n_joints
    lower = np.broadcast_to(np.asarray(lower, dtype=float), (n,))
    upper = np.broadcast_to(np.asarray(upper, dtype=float), (n,))
    vmax = np.broadcast_to(np.asarray(velocity_limit, dtype=float), (n,))
    if isinstance(trajectory, SineTrajectory):
        return _check_sine(trajectory, lower, upper, vmax, duration, policy, joint_names)
    if isinstance(trajectory, QuinticTrajectory):
        return _check_quintic(trajectory, lower, upper, vmax, duration, policy, joint_names)
    raise TypeError(f"unsupported trajectory {type(trajectory).__name__}")  # pragma: no cover


def _above(value: np.ndarray, limit: np.ndarray) -> np.ndarray:
    return value > limit + _TOL * np.maximum(1.0, np.abs(limit))


def _check_sine(
    traj: SineTrajectory,
    lower: np.ndarray,
    upper: np.ndarray,
    vmax: np.ndarray,
    duration: float | None,
    policy: str,
    names: Sequence[str] | None,
) -> tuple[Trajectory, list[str]]:
    lo, hi, speed = traj.extremes(duration)
    off = traj.offset
    bad_off = _above(off, upper) | _above(lower, off)
    if bad_off.any():
        i = int(np.argmax(bad_off))
        raise ConfigError(
            f"trajectory.offset puts {_joint(i, names)} at {off[i]:.6g} rad, outside its "
            f"position limits [{lower[i]:.6g}, {upper[i]:.6g}] rad: change "
            f"trajectory.offset (e.g. to the mid-range {_fmt(_mid_range(lower, upper))})"
        )
    over_hi, under_lo, too_fast = _above(hi, upper), _above(lower, lo), _above(speed, vmax)
    bad = over_hi | under_lo | too_fast
    if not bad.any():
        return traj, []
    # The largest |amplitude| that fits with the margin, per joint (q − offset ∝ A).
    keep = 1.0 - LIMIT_MARGIN
    with np.errstate(divide="ignore", invalid="ignore"):
        fit_hi = np.where(hi > off, keep * (upper - off) / (hi - off), np.inf)
        fit_lo = np.where(lo < off, keep * (off - lower) / (off - lo), np.inf)
        fit_v = np.where(speed > 0, keep * vmax / speed, np.inf)
    factor = np.where(bad, np.minimum(np.minimum(fit_hi, fit_lo), np.minimum(fit_v, 1.0)), 1.0)
    if policy == "refuse":
        problems = []
        for i in np.flatnonzero(bad):
            fits = abs(traj.amplitude[i]) * factor[i]
            if over_hi[i]:
                what = f"reaches {hi[i]:.6g} rad > upper limit {upper[i]:.6g} rad"
            elif under_lo[i]:
                what = f"reaches {lo[i]:.6g} rad < lower limit {lower[i]:.6g} rad"
            else:
                what = f"reaches |q̇| = {speed[i]:.6g} rad/s > velocity limit {vmax[i]:.6g} rad/s"
            problems.append(f"{_joint(i, names)} {what} (amplitude ≤ {fits:.4g} rad fits)")
        raise ConfigError(
            "the sine reference leaves the joint limits: " + "; ".join(problems) + ". Lower "
            "trajectory.amplitude (or trajectory.frequency for a speed), move "
            'trajectory.offset, or set trajectory.limit_policy = "scale"'
        )
    amplitude = traj.amplitude * factor
    messages = []
    for i in np.flatnonzero(bad):
        reason = "velocity" if fit_v[i] <= min(fit_hi[i], fit_lo[i]) else "position"
        messages.append(
            f"trajectory.amplitude of {_joint(i, names)} scaled from {traj.amplitude[i]:.6g} "
            f"to {amplitude[i]:.6g} rad to keep within its {reason} limits "
            f"([{lower[i]:.6g}, {upper[i]:.6g}] rad, |q̇| ≤ {vmax[i]:.6g} rad/s) with a "
            f"{LIMIT_MARGIN:.0%} margin"
        )
    return replace(traj, amplitude=amplitude), messages


def _mid_range(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(lower) & np.isfinite(upper), 0.5 * (lower + upper), 0.0)


def _check_quintic(
    traj: QuinticTrajectory,
    lower: np.ndarray,
    upper: np.ndarray,
    vmax: np.ndarray,
    duration: float | None,
    policy: str,
    names: Sequence[str] | None,
) -> tuple[Trajectory, list[str]]:
    lo, hi, speed = traj.segment_extremes(duration)
    # Positions: the extremes of a segment are waypoints it reaches.
    horizon = np.inf if duration is None else float(duration)
    reached = traj.knots <= horizon + 1e-12  # waypoints reached within the run
    w = traj.waypoints
    problems = []
    for k in np.flatnonzero(reached):
        for i in np.flatnonzero(_above(w[k], upper) | _above(lower, w[k])):
            side, limit = ("upper", upper[i]) if w[k, i] > upper[i] else ("lower", lower[i])
            problems.append(
                f"trajectory.waypoints[{k}] puts {_joint(i, names)} at {w[k, i]:.6g} rad, beyond "
                f"its {side} limit {limit:.6g} rad"
            )
    # A segment cut short by the end of the run: its extremes are its start and the
    # position reached at the end (only matters when its end waypoint is not reached).
    cut = reached[:-1] & ~reached[1:]
    partial_hi, partial_lo = _above(hi, upper) & cut[:, None], _above(lower, lo) & cut[:, None]
    for j, i in zip(*np.nonzero(partial_hi | partial_lo), strict=True):
        value, limit = (hi[j, i], upper[i]) if partial_hi[j, i] else (lo[j, i], lower[i])
        problems.append(
            f"segment {j} (waypoint {j} → {j + 1}) reaches {value:.6g} rad on "
            f"{_joint(i, names)} before the run ends, beyond its limit {limit:.6g} rad"
        )
    if problems:
        raise ConfigError(
            "the quintic reference leaves the joint limits: "
            + "; ".join(problems)
            + ". Change trajectory.waypoints (timing cannot fix a position)"
        )
    too_fast = _above(speed, vmax[None, :])
    if not too_fast.any():
        return traj, []
    keep = 1.0 - LIMIT_MARGIN
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.abs(np.diff(w, axis=0))
        needed = np.where(np.isfinite(vmax), _PEAK_SPEED * delta / (keep * vmax), 0.0)
    stretched = np.where(
        too_fast.any(axis=1), np.maximum(traj.segment_time, needed.max(1)), traj.segment_time
    )
    if policy == "refuse":
        problems = []
        for j, i in zip(*np.nonzero(too_fast), strict=True):
            problems.append(
                f"segment {j} (waypoint {j} → {j + 1}) reaches |q̇| = {speed[j, i]:.6g} rad/s on "
                f"{_joint(i, names)} > velocity limit {vmax[i]:.6g} rad/s (segment_time ≥ "
                f"{stretched[j]:.4g} s fits)"
            )
        raise ConfigError(
            "the quintic reference is too fast for the joint limits: "
            + "; ".join(problems)
            + ". Increase trajectory.segment_time (per segment: a list), or set "
            'trajectory.limit_policy = "scale"'
        )
    messages = [
        f"trajectory.segment_time[{j}] stretched from {traj.segment_time[j]:.6g} to "
        f"{stretched[j]:.6g} s to keep segment {j} within the velocity limits with a "
        f"{LIMIT_MARGIN:.0%} margin"
        for j in np.flatnonzero(stretched != traj.segment_time)
    ]
    return QuinticTrajectory(waypoints=w, segment_time=stretched), messages


def make_checked_trajectory(
    config: object, robot: object, duration: float | None
) -> tuple[Trajectory, list[str]]:
    """Build the reference of ``config`` for ``robot`` and check it against its limits.

    Position and velocity limits only; :func:`fcc_pin.loop.reference.make_run_reference`
    adds the effort limits and the default posture's choices.

    Args:
        config: A :class:`~fcc_pin.config.TrajectoryConfig` (its ``limit_policy``
            decides between refusing and scaling).
        robot: A :class:`~fcc_pin.model.robot.Robot` (limits, joint names).
        duration: Length of the run (s); ``None`` checks the whole reference.

    Returns:
        The trajectory (adjusted under ``limit_policy = "scale"``) and the messages that
        describe each adjustment (empty when nothing was changed).

    Raises:
        ConfigError: When the reference leaves the limits under ``"refuse"`` (or cannot
            be fixed by scaling).
    """
    trajectory = make_trajectory(config, robot.n_joints, getattr(robot, "home", None))  # type: ignore[attr-defined]
    return check_limits(
        trajectory,
        robot.lower,  # type: ignore[attr-defined]
        robot.upper,  # type: ignore[attr-defined]
        robot.velocity_limit,  # type: ignore[attr-defined]
        duration,
        getattr(config, "limit_policy", "refuse"),
        joint_names=getattr(robot, "joint_names", None),
    )
