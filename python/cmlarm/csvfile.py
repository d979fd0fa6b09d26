"""Reading a CSV of points, checked whole before any work: a header row, then rows of finite numbers.
Errors name the argument, the file and the line."""

from __future__ import annotations

import csv
from typing import Sequence, Tuple

import numpy as np


def read_points(path: str, name: str, headers: Sequence[Sequence[str]]) -> Tuple[list, np.ndarray, list]:
    """(header, rows, line numbers) of the CSV at `path`, whose header (case and spaces ignored; a UTF-8
    byte-order mark allowed) must be one of `headers`; every row must hold that many finite numbers (blank
    lines skipped; the line numbers are the file's, the header's being 1)."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except UnicodeDecodeError as err:
        raise ValueError(f"{name}: {path} is not UTF-8 text (byte {err.start}: {err.reason})") from None
    except OSError as err:
        raise ValueError(f"{name}: cannot read {path}: {err.strerror}") from None
    if not rows:
        raise ValueError(f"{name}: {path} is empty")
    header = [h.strip().lower() for h in rows[0]]
    allowed = [list(h) for h in headers]
    if header not in allowed:
        raise ValueError(f"{name}: {path} must start with a header {' or '.join(','.join(h) for h in allowed)} "
                         f"(got {','.join(map(repr, rows[0]))})")
    data, lines = [], []
    for line, row in enumerate(rows[1:], 2):
        if not row or all(not v.strip() for v in row):
            continue
        if len(row) != len(header):
            raise ValueError(f"{name}: {path} line {line}: {len(row)} values, expected {len(header)}")
        try:
            values = [float(v) for v in row]
        except ValueError as err:
            raise ValueError(f"{name}: {path} line {line}: {err}") from None
        if not all(np.isfinite(values)):
            raise ValueError(f"{name}: {path} line {line}: values must be finite, got {','.join(row)}")
        data.append(values)
        lines.append(line)
    if not data:
        raise ValueError(f"{name}: {path} has no rows of {len(header)} numbers")
    return header, np.array(data, dtype=float), lines
