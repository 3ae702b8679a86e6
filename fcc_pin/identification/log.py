"""Reading and validating a measured log: a CSV of t, q_i, dq_i (optional) and tau_i.

The header names the columns: ``t`` (s), ``q_1 … q_n`` (rad), optionally ``dq_1 … dq_n``
(rad/s; differentiated from q when absent) and ``tau_1 … tau_n`` (N·m), joints 1-based
in the order of the reduced model; other columns are ignored and the time steps may be
uneven. Every problem is one :class:`~fcc_pin.errors.LogError` line that names the file
and the column or row (rows are counted as lines of the file, the header being line 1).
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fcc_pin.errors import LogError

JOINT_COLUMN = re.compile(r"^(q|dq|tau)_([1-9][0-9]*)$")


@dataclass(frozen=True)
class Log:
    """A validated log.

    Attributes:
        path: The file it was read from.
        t: Sample times (s), strictly increasing, shape ``(N,)``.
        q: Joint positions (rad), shape ``(N, n)``.
        dq: Logged joint velocities (rad/s), or ``None`` when the log has none.
        tau: Measured joint torques (N·m), shape ``(N, n)``.
    """

    path: str
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray | None
    tau: np.ndarray

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])


def _columns(header: list[str], where: str, n_joints: int, robot: str) -> dict[str, int]:
    index = {name.strip(): i for i, name in enumerate(header)}
    if "t" not in index:
        raise LogError(f"{where}: no column 't' (time, s) in the header {header[:8]}")
    joints = {kind: sorted(int(m.group(2)) for name in index if (m := JOINT_COLUMN.match(name))
                           and m.group(1) == kind) for kind in ("q", "dq", "tau")}  # fmt: skip
    found = max(joints["q"], default=0)
    if found != n_joints and joints["q"]:
        raise LogError(
            f"{where}: has columns q_1 … q_{found} ({found} joints); robot {robot!r} has "
            f"{n_joints} joints: expected q_1 … q_{n_joints}"
        )
    required = [f"{kind}_{i}" for kind in ("q", "tau") for i in range(1, n_joints + 1)]
    if joints["dq"]:
        required += [f"dq_{i}" for i in range(1, n_joints + 1)]
    for name in required:
        if name not in index:
            raise LogError(
                f"{where}: no column {name!r}: expected t, q_1 … q_{n_joints}, "
                f"tau_1 … tau_{n_joints} (dq_1 … dq_{n_joints} all or none)"
            )
    extra = [f"{kind}_{i}" for kind in ("q", "dq", "tau") for i in joints[kind] if i > n_joints]
    if extra:
        raise LogError(
            f"{where}: has column {extra[0]!r}; robot {robot!r} has {n_joints} joints"
        )
    return index


def read_log(path: str | Path, n_joints: int, robot: str = "", min_samples: int = 2) -> Log:
    """Read and validate a log for an arm of ``n_joints`` joints.

    Args:
        path: The CSV file.
        n_joints: The configured robot's joint count.
        robot: Its name, for the messages.
        min_samples: Fewest rows accepted (the filter's window).

    Raises:
        LogError: For a missing file or column, a joint count other than the robot's,
            a non-numeric or non-finite value, time not strictly increasing, or fewer
            than ``min_samples`` rows.
    """
    where = f"--log {str(path)!r}"
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise LogError(f"{where}: cannot be read ({exc.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise LogError(f"{where}: not a CSV text file ({exc})") from None
    if not rows:
        raise LogError(f"{where}: is empty: expected a header line t, q_1, …, tau_1, …")
    header, body = rows[0], rows[1:]
    index = _columns(header, where, n_joints, robot)
    has_dq = f"dq_{1}" in index
    names = ["t", *(f"{k}_{i}" for k in ("q", *(("dq",) if has_dq else ()), "tau")
                    for i in range(1, n_joints + 1))]  # fmt: skip
    cols = [index[name] for name in names]
    data = np.empty((len(body), len(names)))
    for r, row in enumerate(body):
        line = r + 2
        if len(row) != len(header):
            raise LogError(f"{where}: row {line} has {len(row)} fields; the header has "
                           f"{len(header)}")  # fmt: skip
        for c, (name, col) in enumerate(zip(names, cols, strict=True)):
            text = row[col].strip()
            try:
                value = float(text)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise LogError(f"{where}: row {line}, column {name!r} = {text!r}: expected a "
                               "finite number")  # fmt: skip
            data[r, c] = value
    if data.shape[0] < min_samples:
        raise LogError(
            f"{where}: has {data.shape[0]} samples; expected at least {min_samples} "
            "(the filter's --window)"
        )
    t = data[:, 0]
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        k = int(np.argmax(steps <= 0.0))
        raise LogError(
            f"{where}: row {k + 3}, column 't' = {float(t[k + 1])!r} is not after row "
            f"{k + 2}'s {float(t[k])!r}: expected strictly increasing time"
        )
    n = n_joints
    q = data[:, 1 : 1 + n]
    dq = data[:, 1 + n : 1 + 2 * n] if has_dq else None
    tau = data[:, 1 + (2 if has_dq else 1) * n :]
    return Log(str(path), t.copy(), q.copy(), None if dq is None else dq.copy(), tau.copy())


def write_log(path: str | Path, t: np.ndarray, q: np.ndarray, dq: np.ndarray | None,
              tau: np.ndarray) -> Path:  # fmt: skip
    """Write a log in the format :func:`read_log` reads (``repr`` precision).

    Args:
        path: Destination CSV.
        t: Times (s), shape ``(N,)``.
        q: Positions (rad), ``(N, n)``.
        dq: Velocities (rad/s) or ``None`` to leave the columns out.
        tau: Torques (N·m), ``(N, n)``.
    """
    n = q.shape[1]
    header = ["t", *(f"q_{i}" for i in range(1, n + 1))]
    blocks = [t[:, None], q]
    if dq is not None:
        header += [f"dq_{i}" for i in range(1, n + 1)]
        blocks.append(dq)
    header += [f"tau_{i}" for i in range(1, n + 1)]
    blocks.append(tau)
    table = np.hstack(blocks)
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows([repr(float(x)) for x in row] for row in table)
    return path
