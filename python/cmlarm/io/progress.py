"""A dependency-free progress bar on stderr for long loops: on a terminal a bar redrawn in place at most 10
times a second; off a terminal (a log, a CI job) a plain line at most every LOG_EVERY seconds and the last."""

from __future__ import annotations

import sys
import time
from typing import Iterable, Iterator, Optional, Sequence, TypeVar

T = TypeVar("T")

#: Seconds between two lines of progress written to a log (off a terminal).
LOG_EVERY = 30.0


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


def progress(items: Iterable[T], label: str = "", enabled: bool = True, total: Optional[int] = None,
             stream=None) -> Iterator[T]:
    """Yields items, drawing `label [#####.....] k/n  elapsed` on stderr (module docstring)."""
    stream = stream or sys.stderr
    if total is None and isinstance(items, Sequence):
        total = len(items)
    if not enabled:
        yield from items
        return
    terminal = _is_terminal(stream)
    every, lead = (0.1, "\r") if terminal else (LOG_EVERY, "")
    start = last = time.monotonic()
    k = 0
    for k, item in enumerate(items, 1):
        yield item
        now = time.monotonic()
        if now - last >= every:
            last = now
            _draw(stream, label, k, total, now - start, lead)
            if not terminal:
                stream.write("\n")
    _draw(stream, label, k, total, time.monotonic() - start, lead)  # the final state, once
    stream.write("\n")
    stream.flush()


def _draw(stream, label: str, k: int, total: Optional[int], elapsed: float, lead: str) -> None:
    if total:
        width = 30
        filled = int(width * k / total)
        bar = "#" * filled + "." * (width - filled)
        eta = elapsed / k * (total - k) if k else 0.0
        stream.write(f"{lead}{label} [{bar}] {k}/{total}  {elapsed:6.1f}s  eta {eta:6.1f}s")
    else:
        stream.write(f"{lead}{label} {k}  {elapsed:6.1f}s")
    stream.flush()
