"""Chunked logging of a run: decimated time series plus every sample of the metrics window.

The loop writes each chunk of :data:`~fcc_pin.loop.memory.CHUNK` samples into small
buffers; :meth:`Recorder.commit` keeps samples 0, E, 2E, … (E = ``sim.log_every``) and,
when E > 1, every sample of the metrics window (the last ``window`` samples of the
run), so the metrics are exactly those of a fully logged run.
"""

from __future__ import annotations

import numpy as np

from fcc_pin.loop.memory import logged_rows

SERIES = ("t", "q", "dq", "q_des", "dq_des", "ddq_des", "u", "u_cmd")


class Recorder:
    """Buffers of one chunk and the kept rows of the whole run.

    Args:
        n_steps: Samples of the run.
        n_joints: Number of joints.
        chunk: Samples per chunk.
        log_every: Keep every this-many samples (E ≥ 1).
        window: Samples at the end of the run kept in full when E > 1.
        trace_names: Names of the controller's log channels.
    """

    def __init__(
        self, n_steps: int, n_joints: int, chunk: int, log_every: int, window: int,
        trace_names: tuple[str, ...],
    ) -> None:  # fmt: skip
        self.n_steps, self.log_every = n_steps, log_every
        self.window_start = n_steps - window if log_every > 1 else n_steps
        size = min(chunk, n_steps)
        self.buffers = {name: np.empty((size, n_joints)) for name in SERIES[1:]}
        self.trace_names = trace_names
        rows = logged_rows(n_steps, log_every)
        self.kept = {name: np.empty((rows, n_joints)) for name in SERIES[1:]}
        self.kept["t"] = np.empty(rows)
        self.kept_traces = np.empty((len(trace_names), rows, n_joints))
        n_tail = n_steps - self.window_start
        self.tail = {name: np.empty((n_tail, n_joints)) for name in SERIES[1:]}
        self.tail["t"] = np.empty(n_tail)
        self.tail_traces = np.empty((len(trace_names), n_tail, n_joints))

    def commit(self, k0: int, m: int, period: float, traces: np.ndarray) -> None:
        """Keep the rows of the chunk of samples ``k0 … k0 + m − 1``.

        Args:
            k0: First sample of the chunk.
            m: Samples in the chunk.
            period: Control period L (s).
            traces: The controller's log of the chunk, shape ``(channels, ≥ m, n)``.
        """
        every = self.log_every
        first = (-k0) % every  # first local row with k % E == 0
        rows = slice(first, m, every)
        r0 = -(-k0 // every)
        count = len(range(first, m, every))
        out = slice(r0, r0 + count)
        for name, buffer in self.buffers.items():
            self.kept[name][out] = buffer[rows]
        self.kept["t"][out] = (k0 + np.arange(first, m, every)) * period
        self.kept_traces[:, out] = traces[:, rows]
        lo = max(k0, self.window_start)
        if lo < k0 + m:
            src = slice(lo - k0, m)
            dst = slice(lo - self.window_start, k0 + m - self.window_start)
            for name, buffer in self.buffers.items():
                self.tail[name][dst] = buffer[src]
            self.tail["t"][dst] = np.arange(lo, k0 + m) * period
            self.tail_traces[:, dst] = traces[:, src]

    def traces(self) -> dict[str, np.ndarray]:
        """The kept rows of each controller trace, shape ``(rows, n_joints)``."""
        return {name: self.kept_traces[c] for c, name in enumerate(self.trace_names)}

    def tail_series(self) -> dict[str, np.ndarray] | None:
        """Every sample of the metrics window (``None`` when nothing is decimated)."""
        if self.log_every == 1:
            return None
        tail = dict(self.tail)
        tail.update({f"trace_{name}": self.tail_traces[c]
                     for c, name in enumerate(self.trace_names)})  # fmt: skip
        return tail
