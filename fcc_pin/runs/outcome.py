"""The one outcome type of a run: metrics, saturation, status, config, optional series.

A :class:`RunOutcome` is what crosses process (and Dask) boundaries, what every caller
of the run layer gets back and what a sweep stores, one JSON line per point: the
numbers a table or a figure needs, the run's status (or its failure and message), the
configuration that produced it and, when asked for, the run's full
:class:`~fcc_pin.loop.result.Result` (time series; never written to JSON).
"""

from __future__ import annotations

import dataclasses
import math
import traceback
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from fcc_pin.config import RunConfig, config_to_dict
from fcc_pin.errors import FccPinError, SimulationDivergedError
from fcc_pin.loop.result import Result
from fcc_pin.runs.metrics import Metrics, compute_metrics, window_slice

__all__ = ["STATUSES", "RunOutcome", "Status", "error_message", "outcome_from"]

Status = Literal["ok", "diverged", "error"]
"""``"ok"`` (metrics), ``"diverged"`` (:class:`SimulationDivergedError`) or ``"error"``."""

STATUSES: tuple[Status, ...] = ("ok", "diverged", "error")


@dataclass(frozen=True)
class RunOutcome:
    """Outcome of one run: its metrics and status, and its time series when kept.

    Attributes:
        metrics: Metrics over the metrics window, ``None`` when the run diverged or
            failed.
        saturation: Samples clipped at the effort limit, per joint (whole run).
        window_saturation: Samples clipped inside the metrics window, per joint.
        last_saturation: Time (s) of the last clipped sample, or ``None``.
        diverged_at: Time (s) at which the run diverged, or ``None``.
        message: The divergence message, or ``""``.
        wall_time: Seconds the simulation loop took (0 for a failed run).
        status: ``"ok"``, ``"diverged"`` or ``"error"``; inferred when not given:
            ``"ok"`` with metrics, else ``"error"`` when ``error`` is set, else
            ``"diverged"``.
        error: One-line message of a failure other than divergence (bad config, robot
            that does not load, unexpected exception, dead worker), or ``""``.
        config: The run's configuration as a nested dict: the resolved one
            (``result.config``, with M̄ and the reference fitted) for a finished run,
            the input one for a failure.
        result: The run's full result (time series), kept only when the caller asked
            for it (``keep_results``); ``None`` otherwise and for a failure. Not part
            of equality, ``repr`` or :meth:`to_json`.
    """

    metrics: Metrics | None
    saturation: tuple[int, ...] = ()
    window_saturation: tuple[int, ...] = ()
    last_saturation: float | None = None
    diverged_at: float | None = None
    message: str = ""
    wall_time: float = 0.0
    status: Status | None = None
    error: str = ""
    config: dict[str, Any] = field(default_factory=dict)
    result: Result | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.status is None:
            status = "ok" if self.metrics is not None else ("error" if self.error else "diverged")
            object.__setattr__(self, "status", status)
        elif self.status not in STATUSES:
            raise ValueError(f"status = {self.status!r}: expected one of {STATUSES}")

    @property
    def ok(self) -> bool:
        """Whether the run finished and has metrics."""
        return self.status == "ok"

    @property
    def diverged(self) -> bool:
        """Whether the run stopped with :class:`~fcc_pin.errors.SimulationDivergedError`."""
        return self.status == "diverged"

    @property
    def text(self) -> str:
        """The divergence or error message (``""`` for a finished run)."""
        return self.message or self.error

    def raise_failure(self) -> None:
        """Raise the run's failure as :func:`~fcc_pin.loop.simulation.simulate` would.

        Raises:
            SimulationDivergedError: For a diverged run (time and message kept; the
                joint is not kept and reads -1).
            FccPinError: For any other failure, with its one-line message.
        """
        if self.status == "diverged":
            raise SimulationDivergedError(self.message, float(self.diverged_at or 0.0), -1)
        if self.status == "error":
            raise FccPinError(self.error)

    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable dict (non-finite floats become ``None``; no ``result``)."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        data.pop("result")
        data["metrics"] = None if self.metrics is None else _finite(self.metrics.to_dict())
        data["saturation"] = list(self.saturation)
        data["window_saturation"] = list(self.window_saturation)
        return data

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> RunOutcome:
        """Rebuild an outcome written by :meth:`to_json`."""
        metrics = data.get("metrics")
        if metrics is not None:
            metrics = Metrics(
                **{
                    k: [math.nan if x is None else float(x) for x in metrics[k]]
                    for k in ("MAV", "RMS", "Var", "max_u", "mean_du")
                },
                window=tuple(float(x) for x in metrics["window"]),
            )
        return cls(
            metrics=metrics,
            saturation=tuple(int(x) for x in data.get("saturation", ())),
            window_saturation=tuple(int(x) for x in data.get("window_saturation", ())),
            last_saturation=data.get("last_saturation"),
            diverged_at=data.get("diverged_at"),
            message=str(data.get("message", "")),
            wall_time=float(data.get("wall_time", 0.0)),
            status=data.get("status"),
            error=str(data.get("error", "")),
            config=dict(data.get("config") or {}),
        )


def _finite(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    return value


def error_message(exc: BaseException) -> str:
    """One line describing ``exc``: its message, prefixed by its type unless it is ours.

    An unexpected exception also names the innermost frame it came from.
    """
    text = " ".join(str(exc).split()) or "(no message)"
    if isinstance(exc, FccPinError):
        return text
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" (at {frames[-1].filename}:{frames[-1].lineno})" if frames else ""
    return f"{type(exc).__name__}: {text}{where}"


def _config_dict(config: RunConfig | Mapping[str, Any] | None) -> dict[str, Any]:
    if config is None:
        return {}
    if isinstance(config, RunConfig):
        return config_to_dict(config)
    return dict(config)


def outcome_from(
    outcome_or_error: Any,
    config: RunConfig | Mapping[str, Any] | None,
    keep_result: bool = False,
) -> RunOutcome:
    """The compact outcome of one run from its result or the exception it stopped with.

    Args:
        outcome_or_error: A :class:`~fcc_pin.loop.result.Result`, or any exception
            (what :func:`~fcc_pin.loop.batch.simulate_batch` returns in its place, or an
            unexpected one).
        config: The run's input configuration (a config or its dict); stored for a
            failure. A finished run stores its resolved ``result.config`` instead.
        keep_result: Keep the full result in :attr:`RunOutcome.result`.

    Returns:
        Status ``"ok"`` with metrics and saturation counts; ``"diverged"`` with the time
        (s) and message; or ``"error"`` with a one-line message (also when the metrics
        of a finished run cannot be computed).
    """
    if isinstance(outcome_or_error, SimulationDivergedError):
        return RunOutcome(
            None,
            diverged_at=float(outcome_or_error.time),
            message=" ".join(str(outcome_or_error).split()),
            status="diverged",
            config=_config_dict(config),
        )
    if isinstance(outcome_or_error, BaseException):
        return RunOutcome(
            None, status="error", error=error_message(outcome_or_error), config=_config_dict(config)
        )
    result = outcome_or_error
    try:
        metrics = compute_metrics(result)
        clipped = result.u_cmd != result.u
        window = window_slice(result)
    except Exception as exc:  # noqa: BLE001 - recorded as the point's error
        return RunOutcome(
            None, status="error", error=error_message(exc), config=_config_dict(config)
        )
    hits = np.flatnonzero(clipped.any(axis=1))
    saturation = (
        result.saturation_count if result.saturation_count is not None else clipped.sum(axis=0)
    )
    return RunOutcome(
        metrics,
        saturation=tuple(int(x) for x in saturation),
        window_saturation=tuple(int(x) for x in clipped[window].sum(axis=0)),
        last_saturation=float(result.t[hits[-1]]) if hits.size else None,
        wall_time=float(result.wall_time),
        status="ok",
        config=config_to_dict(result.config),
        result=result if keep_result else None,
    )
