"""A plain progress line for long runs (points done, rate, ETA) on stderr."""

from __future__ import annotations

import sys
import time


class Progress:
    """Prints `label: done/total points, rate, ETA` as work completes.

    `enabled=None` shows it only when the stream is a terminal (quiet in scripts,
    pipes and logs); True or False decide explicitly."""

    def __init__(self, total: int, label: str = "sweep", enabled: bool | None = True, stream=None):
        self.total = total
        self.label = label
        self.stream = stream or sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.start = time.perf_counter()
        self.done = 0
        self.skipped = 0

    def skip(self, n: int) -> None:
        """Points already in the store (resumed): counted, not timed."""
        self.skipped += n
        self.done += n

    def update(self, n: int) -> None:
        self.done += n
        if not self.enabled:
            return
        el = time.perf_counter() - self.start
        fresh = self.done - self.skipped
        rate = fresh / el if el > 0 else float("nan")
        eta = (self.total - self.done) / rate if rate and rate > 0 else float("nan")
        tty = getattr(self.stream, "isatty", lambda: False)()
        end = "\r" if tty and self.done < self.total else "\n"
        unit = "point" if self.total == 1 else "points"
        self.stream.write(f"{self.label}: {self.done}/{self.total} {unit}, {rate:.2f} points/s, ETA {eta:.0f} s{end}")
        self.stream.flush()
