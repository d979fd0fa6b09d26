"""Reading a CSV of points, checked whole before any work: a header row, then rows of finite numbers.
Errors name the argument, the file and the line. The rows are read one at a time into a flat array of floats
(8 bytes a value), so that a file of a million rows takes some 32 MB, not the gigabyte its parsed strings would."""

from __future__ import annotations

import array
import csv
import math
from typing import Optional, Sequence, Tuple

import numpy as np

#: The longest field of a row: a number is some 25 characters.
MAX_FIELD = 1000


#: The longest line of a file (a row of four numbers is some 100 characters) and the most rows (a path's ticks).
MAX_LINE = 10 * MAX_FIELD
MAX_ROWS = 10 ** 7


def _lines(fh, name: str, path: str):
    """The file's lines, each read with a cap (an endless line, /dev/zero's, is refused, not held)."""
    for k in range(MAX_ROWS + 2):
        line = fh.readline(MAX_LINE + 1)
        if not line:
            return
        if len(line) > MAX_LINE:
            raise ValueError(f"{name}: {path} line {k + 1} is longer than {MAX_LINE} characters")
        yield line
    raise ValueError(f"{name}: {path} has more than {MAX_ROWS:,} rows")


def _rows(fh, name: str, path: str):
    """(line, row) of the file, a csv.Error (a field over MAX_FIELD characters, a NUL) as a ValueError."""
    reader = csv.reader(_lines(fh, name, path))
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as err:
            raise ValueError(f"{name}: {path} line {reader.line_num}: {err}") from None
        yield reader.line_num, row


def read_points(path: str, name: str, headers: Sequence[Sequence[str]],
                max_abs: Optional[float] = None) -> Tuple[list, np.ndarray, np.ndarray]:
    """(header, rows, line numbers) of the CSV at `path`, whose header (case and spaces ignored; a UTF-8
    byte-order mark allowed) must be one of `headers`; every row must hold that many finite numbers, each of at
    most `max_abs` in size when given (blank lines skipped; the line numbers are the file's, the header's 1)."""
    allowed = [list(h) for h in headers]
    data, lines = array.array("d"), array.array("q")
    header = None
    previous = csv.field_size_limit(MAX_FIELD)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            for line, row in _rows(fh, name, path):
                if header is None:
                    header = [h.strip().lower() for h in row]
                    if header not in allowed:
                        raise ValueError(f"{name}: {path} must start with a header "
                                         f"{' or '.join(','.join(h) for h in allowed)} (got {','.join(map(repr, row))})")
                    continue
                if not row or all(not v.strip() for v in row):
                    continue
                data.extend(_values(row, len(header), max_abs, f"{name}: {path} line {line}"))
                lines.append(line)
    except UnicodeDecodeError as err:
        raise ValueError(f"{name}: {path} is not UTF-8 text (byte {err.start}: {err.reason})") from None
    except OSError as err:
        raise ValueError(f"{name}: cannot read {path}: {err.strerror}") from None
    finally:
        csv.field_size_limit(previous)
    if header is None:
        raise ValueError(f"{name}: {path} is empty")
    if not lines:
        raise ValueError(f"{name}: {path} has no rows of {len(header)} numbers")
    return header, np.frombuffer(data, dtype=float).reshape(-1, len(header)), np.frombuffer(lines, dtype=np.int64)


def _values(row: Sequence[str], n: int, max_abs: Optional[float], where: str) -> list:
    """The n finite numbers of a row; ValueError starting with `where` otherwise."""
    if len(row) != n:
        raise ValueError(f"{where}: {len(row)} values, expected {n}")
    try:
        values = [float(v) for v in row]
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"{where}: values must be finite, got {','.join(row)}")
    if max_abs is not None and max(abs(v) for v in values) > max_abs:
        raise ValueError(f"{where}: {','.join(row)} holds a value beyond {max_abs:g} (a target farther than that from "
                         "the base is refused)")
    return values
