"""A sweep's records: one JSON Lines file, ``cells.jsonl`` in the sweep's folder, one line per finished
cell, appended, flushed and synced to disk as the cell finishes.

JSON Lines, not Parquet: a line is written by one ``write`` and ends with a newline, so a cell is in the
file whole or not at all (an interrupted write leaves a last line without its newline, which the next
run cuts off); appending needs no rewrite of what is there; and it needs no dependency (pyarrow). A line:

``{"key", "status": "done" | "failed", "experiment", "settings", "code_version", "records" | "error" and
"traceback", "elapsed_s", "cpu_s", "host", "finished"}``

Reading it back, a line that is not one of these is skipped, whole, and counted (:func:`scan_lines`): no JSON
object, bad UTF-8, longer than :data:`MAX_LINE_BYTES` or deeper than :data:`cmlarm.io.files.MAX_DEPTH`, a key that
is no key, an unknown status, a done line without its records (a list of objects) or its settings (an object),
a failed line without its error. Its cell is not complete, and runs again.

A cell's **key** is the SHA-256 of its experiment, its settings (every setting, the defaults filled in)
and the **code version**: ``cmlarm.__version__`` and a hash of the installed package's files (every
``.py`` of ``cmlarm`` and its compiled ``_core``), so that changed code runs the cells again, and a git
checkout, an installed wheel and an editable install are all covered. A cell is complete when its newest
line says "done"; a failed cell runs again on the next run.
"""

from __future__ import annotations

import dataclasses
import datetime
import functools
import hashlib
import json
import os
import re
from typing import Any, Container, Dict, List, Optional

from ...io.files import MAX_BYTES, parse_json

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: no lock
    fcntl = None

STORE_FILE = "cells.jsonl"
#: The longest line read back (a cell's line is a few kilobytes; a failed cell's traceback some more): a longer
#: one is damaged, skipped without being held whole in memory. The limit of any file cmlarm reads.
MAX_LINE_BYTES = MAX_BYTES
#: The statuses of a line.
STATUSES = ("done", "failed")
_KEY = re.compile(r"^[0-9a-f]{16}$")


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


def line_problem(line: Any) -> Optional[str]:
    """What makes `line` (a parsed JSON value) no line of a store, or None: an object with a key (16 hex digits,
    as :func:`cell_key` makes), a known status, its settings (an object), and a done line's records (a list of
    objects) or a failed line's error (a string)."""
    if not isinstance(line, dict):
        return "not a JSON object"
    key = line.get("key")
    if not isinstance(key, str) or not _KEY.match(key):
        return "no key of 16 hex digits"
    if line.get("status") not in STATUSES:
        return f"a status not {' or '.join(STATUSES)}"
    if not isinstance(line.get("settings"), dict):
        return "no settings (an object)"
    if line["status"] == "done":
        records = line.get("records")
        if not isinstance(records, list) or not all(isinstance(r, dict) for r in records):
            return "a done line without its records (a list of objects)"
    elif not isinstance(line.get("error"), str):
        return "a failed line without its error (a string)"
    return None


@dataclasses.dataclass
class Scan:
    """What reading a store found: its lines (in order; only those of `keep` when given), and the lines
    skipped as damaged (a torn last line among them)."""

    lines: List[dict]
    skipped: int


def _raw_lines(fh, limit: int):
    """Each line of a binary file without its newline, or None for one longer than `limit` bytes (read past
    in chunks, never held whole); a last line without its newline too (the caller decides)."""
    while True:
        raw = fh.readline(limit + 1)
        if not raw:
            return
        if len(raw) > limit and not raw.endswith(b"\n"):
            while raw and not raw.endswith(b"\n"):
                raw = fh.readline(1 << 20)
            yield None, True
            continue
        yield (raw[:-1], True) if raw.endswith(b"\n") else (raw, False)


def scan_lines(path: str, keep: Optional[Container[str]] = None) -> Scan:
    """Every line of a store file that is a cell's line (:func:`line_problem`), in order, and the number of
    lines skipped: a last line without its newline (a write a crash interrupted), and every damaged line.
    With `keep`, only the lines whose key it holds are kept (the others are checked and let go)."""
    out: List[dict] = []
    skipped = 0
    if not os.path.exists(path):
        return Scan(out, skipped)
    try:
        fh = open(path, "rb")
    except OSError as err:
        raise ValueError(f"out: cannot read {path}: {err.strerror or err}") from None
    with fh:
        for n, (raw, whole) in enumerate(_raw_lines(fh, MAX_LINE_BYTES), 1):
            if raw is None or not whole:
                skipped += 1
                continue
            if not raw.strip():
                continue  # an empty line is no line
            try:
                line = parse_json(raw.decode("utf-8"), "store", f"{path}: line {n}")
            except (UnicodeDecodeError, ValueError):
                skipped += 1
                continue
            if line_problem(line) is not None:
                skipped += 1
            elif keep is None or line["key"] in keep:
                out.append(line)
    return Scan(out, skipped)


def read_lines(path: str) -> List[dict]:
    """Every line of a store file that is a cell's line, in order (damaged ones skipped: :func:`scan_lines`)."""
    return scan_lines(path).lines


def latest(lines: List[dict]) -> Dict[str, dict]:
    """Each key's newest line."""
    return {line["key"]: line for line in lines}


class Store:
    """The store of a sweep's folder, open for appending, locked against a second sweep in the same folder.
    ``latest`` maps each key (of `keep`, when given) to its newest line; ``skipped`` counts the damaged lines
    (a torn last line among them), which are left in the file and ignored."""

    def __init__(self, out: str, keep: Optional[Container[str]] = None):
        os.makedirs(out, exist_ok=True)
        self.path = os.path.join(out, STORE_FILE)
        try:
            self._fh = open(self.path, "a+b")
        except OSError as err:
            raise ValueError(f"out: cannot open {self.path}: {err.strerror or err}") from None
        if fcntl is not None:
            try:
                fcntl.flock(self._fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                self._fh.close()
                raise ValueError(f"out: {out} is in use by another sweep (its {STORE_FILE} is locked)") from None
        torn = self._cut_torn_tail()
        scan = scan_lines(self.path, keep)
        self.latest: Dict[str, dict] = latest(scan.lines)
        self.skipped = scan.skipped + torn

    def _cut_torn_tail(self) -> int:
        """Cuts a last line without its newline (a write interrupted by a crash), so that the next line starts
        clean; 1 if it cut one. Reads the file backwards from its end, a chunk at a time."""
        fh = self._fh
        end = fh.seek(0, os.SEEK_END)
        if end == 0:
            return 0
        fh.seek(end - 1)
        if fh.read(1) == b"\n":
            return 0
        pos = end
        while pos > 0:
            start = max(0, pos - (1 << 16))
            fh.seek(start)
            chunk = fh.read(pos - start)
            at = chunk.rfind(b"\n")
            if at >= 0:
                fh.truncate(start + at + 1)
                return 1
            pos = start
        fh.truncate(0)
        return 1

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
