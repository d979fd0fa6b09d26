"""A sweep's records: one JSON Lines file, ``cells.jsonl`` in the sweep's folder, one line per finished
cell, appended, flushed and synced to disk as the cell finishes.

JSON Lines, not Parquet: a line is written by one ``write`` and ends with a newline, so a cell is in the
file whole or not at all (an interrupted write leaves a last line without its newline, which the next
run cuts off); appending needs no rewrite of what is there; and it needs no dependency (pyarrow). A line:

``{"key", "status": "done" | "failed", "experiment", "settings", "code_version", "records" | "error" and
"traceback", "elapsed_s", "cpu_s", "host", "finished"}``

A cell's **key** is the SHA-256 of its experiment, its settings (every setting, the defaults filled in)
and the **code version**: ``cmlarm.__version__`` and a hash of the installed package's files (every
``.py`` of ``cmlarm`` and its compiled ``_core``), so that changed code runs the cells again, and a git
checkout, an installed wheel and an editable install are all covered. A cell is complete when its newest
line says "done"; a failed cell runs again on the next run.
"""

from __future__ import annotations

import datetime
import functools
import hashlib
import json
import os
from typing import Any, Dict, List

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: no lock
    fcntl = None

STORE_FILE = "cells.jsonl"


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """``VERSION+HASH``: the package's version and the first 12 hex digits of a SHA-256 of its files (the
    relative path and bytes of every .py file and of the compiled extension), computed once per process."""
    import cmlarm
    from cmlarm import _core

    root = os.path.dirname(os.path.abspath(cmlarm.__file__))
    files = []
    for folder, dirs, names in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        files += [os.path.join(folder, n) for n in sorted(names) if n.endswith(".py")]
    digest = hashlib.sha256()
    for f in files + [os.path.abspath(_core.__file__)]:
        digest.update(os.path.relpath(f, root).encode() if f.startswith(root) else b"_core")
        with open(f, "rb") as fh:
            digest.update(fh.read())
    return f"{cmlarm.__version__}+{digest.hexdigest()[:12]}"


def cell_key(experiment: str, settings: Dict[str, Any], version: str) -> str:
    """The key of a cell: 16 hex digits of a SHA-256 of its experiment, settings and the code version."""
    text = json.dumps({"experiment": experiment, "settings": settings, "code": version}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def read_lines(path: str) -> List[dict]:
    """Every complete line of a store file, in order (a last line without its newline, or a line that is
    not a JSON object, is not a record and is skipped)."""
    out = []
    if not os.path.exists(path):
        return out
    with open(path, "rb") as fh:
        data = fh.read()
    for raw in data.split(b"\n")[:-1]:
        try:
            line = json.loads(raw)
        except ValueError:
            continue
        if isinstance(line, dict) and "key" in line:
            out.append(line)
    return out


class Store:
    """The store of a sweep's folder, open for appending, locked against a second sweep in the same folder.
    ``latest`` maps each key to its newest line."""

    def __init__(self, out: str):
        os.makedirs(out, exist_ok=True)
        self.path = os.path.join(out, STORE_FILE)
        self._fh = open(self.path, "a+b")
        if fcntl is not None:
            try:
                fcntl.flock(self._fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                self._fh.close()
                raise ValueError(f"out: {out} is in use by another sweep (its {STORE_FILE} is locked)") from None
        self._cut_torn_tail()
        self.latest: Dict[str, dict] = {line["key"]: line for line in read_lines(self.path)}

    def _cut_torn_tail(self) -> None:
        """Cuts a last line without its newline (a write interrupted by a crash), so that the next line starts clean."""
        fh = self._fh
        fh.seek(0)
        data = fh.read()
        if data and not data.endswith(b"\n"):
            fh.truncate(data.rfind(b"\n") + 1)

    def complete(self) -> set:
        """The keys whose newest line is a finished cell."""
        return {k for k, line in self.latest.items() if line["status"] == "done"}

    def append(self, line: Dict[str, Any]) -> None:
        """Writes one cell's line whole, flushed and synced, and remembers it."""
        self._fh.write((json.dumps(line, allow_nan=False) + "\n").encode())
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.latest[line["key"]] = line

    def close(self) -> None:
        self._fh.close()  # closing releases the lock

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
