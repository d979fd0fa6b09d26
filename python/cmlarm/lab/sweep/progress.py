"""A sweep's progress on stderr: cells done, failed, running and waiting, and an estimate of the time left
(the cells left times the mean time between finished cells of this run so far)."""

from __future__ import annotations

import sys
import time
from typing import Callable, Optional


class Progress:
    """``sweep 15/40 done (3 before), 1 failed, 2 running, 22 waiting  41s  eta 1m38s``: redrawn in place on a
    terminal at most 10 times a second, a line every 10 s otherwise. `running` is asked for when a line is
    drawn: the cells on a worker now (at most the workers' threads)."""

    def __init__(self, total: int, skipped: int, running: Callable[[], int], enabled: bool = True, stream=None):
        self.total, self.skipped, self.running = total, skipped, running
        self.done = self.failed = 0
        self.enabled, self.stream = enabled, stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = self._last = time.monotonic()

    @property
    def left(self) -> int:
        return self.total - self.skipped - self.done - self.failed

    def eta(self) -> Optional[float]:
        """Seconds left: the cells left times the mean time per cell finished in this run."""
        finished = self.done + self.failed
        return (time.monotonic() - self.start) / finished * self.left if finished else None

    def line(self) -> str:
        running = min(self.running(), self.left)
        eta = self.eta()
        return (f"sweep {self.skipped + self.done}/{self.total} done" + (f" ({self.skipped} before)" if self.skipped else "")
                + f", {self.failed} failed, {running} running, {self.left - running} waiting"
                + f"  {_clock(time.monotonic() - self.start)}  eta {'-' if eta is None else _clock(eta)}")

    def update(self, ok: bool, force: bool = False) -> None:
        if ok:
            self.done += 1
        else:
            self.failed += 1
        self.draw(force)

    def draw(self, force: bool = False) -> None:
        now = time.monotonic()
        if not self.enabled or (not force and now - self._last < (0.1 if self.tty else 10.0)):
            return
        self._last = now
        self.stream.write(("\r" + self.line() + "\033[K") if self.tty else self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        self.draw(force=True)
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}h{m:02d}m{s:02d}s" if h else f"{m}m{s:02d}s" if m else f"{s}s"
