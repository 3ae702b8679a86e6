"""How long ``replay`` and ``identify`` will take, from the log's size, before reading it.

Their time is proportional to the log: parsing its values, then per sample and joint the
filter, the rigid-body torque and the friction fit (SciPy's iterations, whose count is
the typical one measured, not a bound). Each cost is in bare ``pinocchio.aba`` calls of
the configured robot (:func:`fcc_pin.progress.aba_seconds`), measured on a 60-s log of
the Panda twin (59 999 rows, 7 joints, 22 columns; ``aba`` 3.34 µs in the same process),
so a machine's speed scales them all.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fcc_pin.progress import aba_seconds, cpu_share, share_now

__all__ = ["FIT_ABA", "LOG_VALUE_ABA", "REPLAY_ABA", "RIGID_BODY_ABA", "log_size", "log_seconds"]

LOG_VALUE_ABA = 0.364
"""Reading one value of the CSV (1.61 s of CPU for 59 999 × 22 values)."""

REPLAY_ABA = 1.455
"""``replay`` per sample and joint: filter, RNEA, friction (2.04 s for 59 999 × 7)."""

FIT_ABA: dict[str, float] = {"viscous-coulomb": 0.856, "stribeck": 17.3, "sigmoid": 5.79}
"""``identify`` per sample and joint, by law: filter, RNEA and the fit (1.20, 24.3 and
8.12 s of CPU for 59 999 × 7)."""

RIGID_BODY_ABA = 36.7
"""What ``identify --rigid-body`` adds per sample and joint: the regressor, the joint fit
by variable projection, the inertial fit and the refit (52.7 s of CPU instead of 1.20 s
with ``viscous-coulomb``; the other laws' joint fits may take longer)."""


def log_size(path: str | Path) -> tuple[int, int]:
    """Rows and columns of a CSV log, counted without parsing it ((0, 0) if unreadable).

    Args:
        path: The CSV file.
    """
    try:
        with open(path, "rb") as fh:
            header = fh.readline()
            rows = sum(chunk.count(b"\n") for chunk in iter(lambda: fh.read(1 << 20), b""))
    except OSError:
        return 0, 0
    return rows, header.count(b",") + 1


def log_seconds(path: str | Path, robot: Any, law: str | None = None,
                rigid_body: bool = False) -> float:  # fmt: skip
    """Estimated wall time (s) of ``replay`` (``law`` None) or ``identify`` of a log.

    Args:
        path: The CSV log.
        robot: The configured :class:`~fcc_pin.model.robot.Robot`.
        law: The friction law ``identify`` fits; ``None`` for ``replay``.
        rigid_body: ``identify --rigid-body``.
    """
    rows, columns = log_size(path)
    per_sample = REPLAY_ABA if law is None else FIT_ABA.get(law, max(FIT_ABA.values()))
    if law is not None and rigid_body:
        per_sample += RIGID_BODY_ABA
    calls = rows * (columns * LOG_VALUE_ABA + robot.n_joints * per_sample)
    return calls * aba_seconds(robot.model) / cpu_share(1, share_now(robot.model))
