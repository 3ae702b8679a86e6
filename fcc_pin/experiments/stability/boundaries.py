"""``fcc-pin stability``: TDC's and FCC's stability boundaries, simulated and predicted.

For the given config (any arm) this measures, by K-section on the run layer
(:mod:`~fcc_pin.experiments.stability.bisection`, criterion in
:mod:`~fcc_pin.experiments.stability.simulated`):

- FCC: the largest stable η for each s_max;
- TDC and FCC: the largest stable control period L, the largest stable measurement
  delay d (samples; any d > 0 switches the sensing to its non-ideal path, which with
  zero noise and no filter measures the same values d samples late), and the
  admissible range [c_min, c_max] of a factor c on the resolved M̄ vector;

and predicts TDC's L, M̄ and delay boundaries from the linearised loop
(:mod:`~fcc_pin.experiments.stability.predict`), frozen-posture and periodic.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.errors import ConfigError
from fcc_pin.experiments.stability.bisection import ETA_RANGE, Boundary, Search, run_searches
from fcc_pin.experiments.stability.linear import loop_model
from fcc_pin.experiments.stability.predict import Predictor
from fcc_pin.experiments.stability.simulated import Evaluator, Point
from fcc_pin.loop.simulation import resolve
from fcc_pin.model.robot import load_robot_from_config
from fcc_pin.progress import bar
from fcc_pin.runs.estimate import announce_runs
from fcc_pin.vectors import per_joint

__all__ = [
    "DEFAULT_DURATION",
    "DEFAULT_K",
    "DEFAULT_RTOL",
    "DEFAULT_S_MAX",
    "Setup",
    "StabilityReport",
    "StabilitySettings",
    "prepare",
    "run_stability",
    "settings_from",
]

DEFAULT_S_MAX: tuple[float, ...] = (0.1, 0.2, 0.5, 1.0, 2.0)
"""Membership spans s_max (rad/s) of the η search."""
DEFAULT_DURATION = 20.0
"""Simulated seconds per candidate run: the paper's run (five periods of its reference);
on the paper's arm TDC's boundaries equal those of 40-s runs to the 5 % bracket."""
DEFAULT_RTOL = 0.05
"""Relative width of a continuous boundary's final bracket."""
DEFAULT_K = 3
"""Candidates per search and round."""

SCALE_RANGE = (1e-3, 1e2)
"""Search range of the M̄ factor c."""
DELAY_RANGE = (0, 32)
"""Search range of the delay (samples)."""
L_RANGE_FACTOR = (1e-2, 50.0)
"""Search range of L relative to the nominal period (also at most duration/20)."""


@dataclass(frozen=True)
class StabilitySettings:
    """How the boundaries are searched.

    Attributes:
        duration: Simulated time per candidate run (s).
        rtol: Relative bracket width at which a continuous search stops.
        k: Candidates per search and round.
        s_max: Membership spans of the η search (rad/s).
        workers: Worker processes (``None``: every core).
        fixed_step: Keep the plant step h when L changes (else keep the sub-steps).
        predict: Compute the linear predictions.
    """

    duration: float = DEFAULT_DURATION
    rtol: float = DEFAULT_RTOL
    k: int = DEFAULT_K
    s_max: tuple[float, ...] = DEFAULT_S_MAX
    workers: int | None = None
    fixed_step: bool = True
    predict: bool = True

    def __post_init__(self) -> None:
        if not self.duration > 0:
            raise ConfigError(f"--duration = {self.duration!r}: expected a positive number of s")
        if not self.rtol > 0:
            raise ConfigError(f"rtol = {self.rtol!r}: expected a positive tolerance")
        if self.k < 1:
            raise ConfigError(f"k = {self.k!r}: expected at least one candidate per round")
        if not self.s_max or any(not s > 0 for s in self.s_max):
            raise ConfigError(f"--s-max = {list(self.s_max)}: expected positive values (rad/s)")


def settings_from(
    duration: float | None = None,
    rtol: float | None = None,
    s_max: Sequence[float] | None = None,
    workers: int | None = None,
) -> StabilitySettings:
    """Settings from the command line's options (``None``: the default).

    Raises:
        ConfigError: For a non-positive duration, tolerance, s_max or worker count.
    """
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers = {workers}: expected an integer >= 1")
    return StabilitySettings(
        duration=DEFAULT_DURATION if duration is None else float(duration),
        rtol=DEFAULT_RTOL if rtol is None else float(rtol),
        s_max=DEFAULT_S_MAX if not s_max else tuple(float(s) for s in s_max),
        workers=workers,
    )


@dataclass
class Setup:
    """The resolved nominal point: robot, reference, nominal config per controller."""

    robot: Any
    trajectory: Any
    resolved: RunConfig
    bases: dict[str, RunConfig]
    nominal: dict[str, Any]


def prepare(base: RunConfig, settings: StabilitySettings) -> Setup:
    """Load the robot, resolve M̄ and the reference, build TDC's and FCC's nominal configs.

    Raises:
        ConfigError: When the controller is not TDC or FCC, or the config is invalid.
    """
    name = base.controller.name
    if name not in ("tdc", "fcc"):
        raise ConfigError(
            f"controller.name = {name!r}: fcc-pin stability analyses tdc and fcc (their "
            "gains mbar, k1, k2 come from this section)"
        )
    robot = load_robot_from_config(base.robot)
    resolved, trajectory = resolve(base, robot)
    n = robot.n_joints
    ctrl = config_to_dict(resolved.controller)
    mbar = per_joint(ctrl["mbar"], n, "controller.mbar").tolist()
    gains = {"mbar": mbar, "k1": ctrl["k1"], "k2": ctrl["k2"]}
    common = resolved.with_(
        sim__duration=float(settings.duration),
        metrics__window_periods=0.5 * settings.duration / float(trajectory.period),
    )
    tdc = common.with_(controller={"name": "tdc", **gains})
    fcc = common.with_(controller={**ctrl, **gains} if name == "fcc" else {"name": "fcc", **gains})
    fcc_cfg = config_to_dict(fcc.controller)
    period, substeps = float(common.sim.period), int(common.sim.substeps)
    nominal = {
        "robot": robot.name,
        "joints": list(robot.joint_names),
        "period": period,
        "substeps": substeps,
        "step": period / substeps,
        "delay": int(common.sensing.delay),
        "mbar": mbar,
        "k1": ctrl["k1"],
        "k2": ctrl["k2"],
        "eta": fcc_cfg["eta"],
        "s_max": fcc_cfg["s_max"],
        "integrator": common.plant.integrator,
        "sensing_acceleration": common.sensing.acceleration,
    }
    return Setup(robot, trajectory, resolved, {"tdc": tdc, "fcc": fcc}, nominal)


def _scalar(value: Any, what: str) -> float:
    if isinstance(value, (list, tuple)):
        if len(set(value)) != 1:
            raise ConfigError(f"controller.{what} = {list(value)}: the η search needs one value")
        value = value[0]
    return float(value)


def simulated_searches(setup: Setup, settings: StabilitySettings) -> list[Search]:
    """Every simulated search: FCC's η per s_max, then L, delay, M̄ range per controller."""
    nominal, rtol = setup.nominal, settings.rtol
    L0 = float(nominal["period"])
    L_hi = min(L0 * L_RANGE_FACTOR[1], settings.duration / 20.0)
    eta0 = _scalar(nominal["eta"], "eta")
    eta0 = eta0 if eta0 > 0 else 1000.0
    searches = []
    for s in settings.s_max:
        searches.append(
            Search(
                f"fcc/eta_max/{s:g}",
                min(max(eta0, ETA_RANGE[0]), ETA_RANGE[1]),
                True,
                *ETA_RANGE,
                factor=4.0,
                rtol=rtol,
                payload=lambda x, s=s: Point("fcc", eta=x, s_max=s),
            )  # fmt: skip
        )
    d0 = int(nominal["delay"])
    for c in ("tdc", "fcc"):
        searches += [
            Search(f"{c}/L_max", L0, True, L0 * L_RANGE_FACTOR[0], max(L_hi, L0), 2.0, rtol,
                   payload=lambda x, c=c: Point(c, period=x)),
            Search(f"{c}/delay_max", d0, True, *DELAY_RANGE, integer=True,
                   payload=lambda x, c=c: Point(c, delay=int(x))),
            Search(f"{c}/mbar_max", 1.0, True, *SCALE_RANGE, factor=1.5, rtol=rtol,
                   payload=lambda x, c=c: Point(c, mbar_scale=x)),
            Search(f"{c}/mbar_min", 1.0, False, *SCALE_RANGE, factor=2.0, rtol=rtol,
                   payload=lambda x, c=c: Point(c, mbar_scale=x)),
        ]  # fmt: skip
    return searches


@dataclass
class StabilityReport:
    """What ``fcc-pin stability`` measured.

    Attributes:
        nominal: The nominal point (robot, L, h, M̄ (kg·m²), gains, η, s_max …).
        simulated: Search key (``"tdc/L_max"``, ``"fcc/eta_max/0.2"`` …) → boundary.
        predicted: ``"frozen"``/``"periodic"`` → ``"L_max"``, ``"mbar_min"``,
            ``"mbar_max"``, ``"delay_max"`` → boundary (TDC only).
        radius: ``"frozen"``/``"periodic"`` → ρ at the nominal point.
        settings: Duration, tolerance, criterion, run counts.
        wall_time: Seconds for the whole analysis.
        region: The (η, L) grid of FCC when asked (see :mod:`.region`), else ``None``.
    """

    nominal: dict[str, Any]
    simulated: dict[str, Boundary]
    predicted: dict[str, dict[str, Boundary]] = field(default_factory=dict)
    radius: dict[str, float | None] = field(default_factory=dict)
    settings: dict[str, Any] = field(default_factory=dict)
    wall_time: float = 0.0
    region: Any = None

    def to_json(self) -> dict[str, Any]:
        """JSON keyed by controller and quantity (see ``docs/stability.md``)."""
        from fcc_pin.experiments.stability.table import report_json

        return report_json(self)


def predictions(setup: Setup) -> tuple[dict[str, dict[str, Boundary]], dict[str, float | None]]:
    """TDC's predicted boundaries (frozen and, for a periodic reference, periodic)."""
    model = loop_model(setup.bases["tdc"], setup.robot.n_joints)
    predictor = Predictor(setup.robot, setup.trajectory, model)
    predicted = {"frozen": predictor.boundaries("frozen")}
    radius: dict[str, float | None] = {"frozen": predictor.frozen(), "periodic": None}
    if predictor.period is not None:
        predicted["periodic"] = predictor.boundaries("periodic")
        radius["periodic"] = predictor.periodic()
    return predicted, radius


def _announce(
    setup: Setup, settings: StabilitySettings, searches: list[Search], region: bool
) -> int:
    """Print the estimate of the searches (and the grid) when enabled; the runs expected."""
    from fcc_pin.experiments.stability.estimate import expected_configs, expected_runs
    from fcc_pin.experiments.stability.region import GRID_ETAS, GRID_PERIODS, REGION_RTOL

    extra: list[tuple[Point, int]] = []
    if region:
        per_period = expected_runs(
            Search("eta", 1.0, factor=4.0, rtol=max(settings.rtol, REGION_RTOL)), settings.k
        )
        extra.append((Point("fcc"), GRID_PERIODS * (GRID_ETAS + per_period)))  # fmt: skip
    configs = expected_configs(setup.bases, searches, settings.k, settings.fixed_step, extra)
    announce_runs("stability", configs, workers=settings.workers, robot=setup.robot)
    return len(configs)


def run_stability(
    base: RunConfig,
    settings: StabilitySettings | None = None,
    *,
    region: bool = False,
    progress: Callable[[str], None] | None = None,
) -> StabilityReport:
    """Measure and predict the stability boundaries of ``base``'s arm and gains.

    Args:
        base: The run config (TDC or FCC; its gains, M̄, L, sensing and reference).
        settings: Search settings (defaults: :class:`StabilitySettings`).
        region: Also run FCC's (η, L) grid for the figure.
        progress: Called with one-line messages.

    Returns:
        The report.

    Raises:
        ConfigError: For bad input or a run that fails for a reason other than
            instability.
    """
    settings = settings or StabilitySettings()
    started = time.perf_counter()
    setup = prepare(base, settings)
    evaluator = Evaluator(setup.bases, settings.fixed_step, settings.workers, progress)
    predicted, radius = predictions(setup) if settings.predict else ({}, {})
    searches = simulated_searches(setup, settings)
    expected = _announce(setup, settings, searches, region)
    with bar(expected, unit="run", desc="stability") as update:

        def say(message: str) -> None:
            if progress is not None:
                progress(message)
            update(evaluator.runs, max(expected, evaluator.runs))

        try:
            simulated = run_searches(searches, evaluator, k=settings.k, progress=say)
            grid = None
            if region:
                from fcc_pin.experiments.stability.region import run_region

                grid = run_region(setup, settings, evaluator, simulated, say)
        finally:
            evaluator.close()
    info = {
        "duration": settings.duration,
        "rtol": settings.rtol,
        "k": settings.k,
        "s_max": list(settings.s_max),
        "workers": settings.workers,
        "metrics_window": "last half of each run",
        **evaluator.settings(),
    }
    return StabilityReport(
        nominal=setup.nominal,
        simulated=simulated,
        predicted=predicted,
        radius=radius,
        settings=info,
        wall_time=time.perf_counter() - started,
        region=grid,
    )
