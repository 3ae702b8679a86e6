"""A one-line progress bar for long sweeps: done/total, runs per minute, ETA."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["ProgressBar", "format_duration"]


def format_duration(seconds: float) -> str:
    """``h:mm:ss`` (or ``m:ss`` under an hour) of a duration in seconds."""
    seconds = max(0, int(round(seconds)))
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


class ProgressBar:
    """``progress(done, total)`` callback that draws on a stream (stderr by default).

    On a terminal one line is redrawn in place (carriage return); otherwise a plain line is
    printed at most every ``interval`` seconds, and at the end.

    Attributes:
        initial: Points already done before this run (a resumed sweep), counted in
            done/total but not in the rate.
        label: The line's first word (``"sweep"``; ``fcc-pin benchmark``: ``"benchmark"``).
    """

    def __init__(
        self,
        *,
        initial: int = 0,
        stream: TextIO | None = None,
        interval: float = 10.0,
        width: int = 24,
        label: str = "sweep",
    ) -> None:
        self.initial = initial
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.interval = interval
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.started = time.perf_counter()
        self._last_print = -float("inf")
        self._drawn = False
        self._last_line = ""

    def line(self, done: int, total: int) -> str:
        """The progress text for ``done`` of ``total`` points run now (without initial)."""
        elapsed = time.perf_counter() - self.started
        shown, whole = self.initial + done, self.initial + total
        fraction = shown / whole if whole else 1.0
        filled = int(round(self.width * fraction))
        bar = "#" * filled + "-" * (self.width - filled)
        rate = 60.0 * done / elapsed if elapsed > 0 and done else 0.0
        eta = format_duration(60.0 * (total - done) / rate) if rate else "?"
        return (
            f"{self.label} [{bar}] {shown}/{whole} ({100 * fraction:.0f} %) "
            f"{rate:.0f} runs/min, ETA {eta}"
        )

    def __call__(self, done: int, total: int) -> None:
        """Report ``done`` of ``total`` points of this run."""
        now = time.perf_counter()
        text = self.line(done, total)
        self._last_line = text
        if self.tty:
            self.stream.write("\r" + text.ljust(79))
            self._drawn = True
        elif done == total or now - self._last_print >= self.interval:
            self.stream.write(text + "\n")
            self._last_print = now
        self.stream.flush()

    def close(self) -> None:
        """End the line on a terminal."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False
