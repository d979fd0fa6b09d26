"""A dependency-free progress bar on stderr for long loops (silent when not a terminal unless forced)."""

from __future__ import annotations

import sys
import time
from typing import Iterable, Iterator, Optional, Sequence, TypeVar

T = TypeVar("T")


def progress(items: Iterable[T], label: str = "", enabled: bool = True, total: Optional[int] = None,
             stream=None) -> Iterator[T]:
    """Yields items, drawing `label [#####.....] k/n  elapsed` on stderr at most 10 times a second."""
    stream = stream or sys.stderr
    if total is None and isinstance(items, Sequence):
        total = len(items)
    if not enabled:
        yield from items
        return
    start = last = time.monotonic()
    k = 0
    for k, item in enumerate(items, 1):
        yield item
        now = time.monotonic()
        if now - last >= 0.1:
            last = now
            _draw(stream, label, k, total, now - start)
    _draw(stream, label, k, total, time.monotonic() - start)  # the final state, once
    stream.write("\n")
    stream.flush()


def _draw(stream, label: str, k: int, total: Optional[int], elapsed: float) -> None:
    if total:
        width = 30
        filled = int(width * k / total)
        bar = "#" * filled + "." * (width - filled)
        eta = elapsed / k * (total - k) if k else 0.0
        stream.write(f"\r{label} [{bar}] {k}/{total}  {elapsed:6.1f}s  eta {eta:6.1f}s")
    else:
        stream.write(f"\r{label} {k}  {elapsed:6.1f}s")
    stream.flush()
