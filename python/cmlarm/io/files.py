"""A user's files: JSON and TOML read with limits, and a command's outputs checked before its work.

Reading (scenes, arm specs, sweep specs, a sweep's store): at most :data:`MAX_BYTES` of UTF-8, nested at most
:data:`MAX_DEPTH` deep, every integer one a float holds (``|n| < 2**1024``). An error is a ValueError that names
the option (or what was being read), the file and, for a value, its key (``segments[0].length``).

Writing: :func:`check_output` refuses, before any work, an output whose folder does not exist, that is a folder,
that is one of the command's inputs, or that exists (without ``force``); :func:`open_output` writes a regular file
(directly, or through a temporary file that replaces it when the work is done) and writes a device or a pipe
(``/dev/stdout``, a FIFO) in place, never replacing it. Write errors (a full disk) name the option and the file.
docs/guide/limits.md lists every limit.
"""

from __future__ import annotations

import contextlib
import json
import os
import stat
import sys
from typing import Any, Iterator, Optional, Sequence, TextIO

#: The largest JSON or TOML file read: a scene, a spec or a sweep spec is a few kilobytes.
MAX_BYTES = 16 * 2 ** 20
#: The deepest nesting of lists and objects in such a file (the scene's is 3).
MAX_DEPTH = 32
#: Integers a float holds: the largest finite double is just below 2**1024.
_FLOAT_LIMIT = 2 ** 1024


def _read_text(path: str, name: str, limit: int = MAX_BYTES) -> str:
    """The UTF-8 text of a regular file of at most `limit` bytes; ValueError naming `name` and the file."""
    try:
        # A pipe too (`--scene <(...)`): opened without waiting for a writer (a named pipe nobody writes reads as
        # empty instead of hanging), then read as usual; a device's endless bytes stop at the limit.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as err:
        raise ValueError(f"{name}: cannot read {path}: {err.strerror or err}") from None
    if len(raw) > limit:
        raise ValueError(f"{name}: {path} is larger than {limit // 2 ** 20} MiB; such a file is a few kilobytes")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise ValueError(f"{name}: {path} is not UTF-8 text (byte {err.start}: {err.reason})") from None


def check_tree(value: Any, name: str, where: str) -> None:
    """ValueError naming `name`, `where` (the file) and the key when `value` nests deeper than MAX_DEPTH or holds
    an integer no float holds (iterative: a deep value is refused, not recursed into)."""
    stack = [(value, "", 0)]
    while stack:
        v, key, depth = stack.pop()
        if isinstance(v, (dict, list)):
            if depth >= MAX_DEPTH:
                raise ValueError(f"{name}: {where}: {key or 'the value'} nests lists and objects more than "
                                 f"{MAX_DEPTH} deep")
            items = v.items() if isinstance(v, dict) else enumerate(v)
            for k, item in items:
                sub = f"{key}[{k}]" if isinstance(v, list) else (f"{key}.{k}" if key else str(k))
                stack.append((item, sub, depth + 1))
        elif isinstance(v, int) and not isinstance(v, bool) and not -_FLOAT_LIMIT < v < _FLOAT_LIMIT:
            raise ValueError(f"{name}: {where}: {key or 'the value'} is an integer of {len(str(abs(v)))} digits; "
                             "too large for a number")


class _DuplicateKey(Exception):
    pass


def _unique_keys(pairs) -> dict:
    """An object's pairs as a dict; _DuplicateKey when a key comes twice."""
    out = {}
    for k, v in pairs:
        if k in out:
            raise _DuplicateKey(k)
        out[k] = v
    return out


def parse_json(text: str, name: str, where: str) -> Any:
    """The value of JSON text, checked by :func:`check_tree`; ValueError naming `name` and `where` otherwise."""
    try:
        value = json.loads(text, object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as err:
        raise ValueError(f"{name}: {where} is not JSON: {err}") from None
    except _DuplicateKey as err:  # one value a key: a file that says two is ambiguous, not the last one's
        raise ValueError(f"{name}: {where}: the key {err.args[0]!r} is given twice in one object") from None
    except RecursionError:
        raise ValueError(f"{name}: {where} nests lists and objects more than {MAX_DEPTH} deep") from None
    except ValueError as err:  # Python's limit on an integer's digits (4,300)
        raise ValueError(f"{name}: {where}: {err}") from None
    check_tree(value, name, where)
    return value


def read_json(path: str, name: str) -> Any:
    """The value of the JSON file at `path`, within the limits (module docstring)."""
    return parse_json(_read_text(path, name), name, path)


def read_toml(path: str, name: str) -> dict:
    """The table of the TOML file at `path`, within the limits (module docstring)."""
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python 3.9, 3.10
        try:
            import tomli as tomllib
        except ImportError:
            raise ValueError(f"{name}: reading TOML on Python < 3.11 needs tomli: pip install 'cmlarm[sweep]'") from None
    text = _read_text(path, name)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{name}: {path} is not TOML: {err}") from None
    except RecursionError:
        raise ValueError(f"{name}: {path} nests arrays and tables more than {MAX_DEPTH} deep") from None
    except ValueError as err:
        raise ValueError(f"{name}: {path}: {err}") from None
    check_tree(data, name, path)
    return data


def _special(path: str) -> bool:
    """Is `path` an existing file that is neither regular nor a folder (a device, a pipe, a socket)?"""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def check_output(path: Optional[str], option: str, force: bool = False, inputs: Sequence[Optional[str]] = (),
                 exists_ok: bool = False) -> None:
    """Before any work: ValueError naming --`option` when `path`'s folder does not exist, `path` is a folder or one
    of `inputs`, or it exists (a regular file) and neither `force` nor `exists_ok` (a picture, replaced as a
    picture is) allows replacing it. A device or a pipe is written in place (:func:`open_output`)."""
    if not path:
        return
    if os.path.isdir(path):
        raise ValueError(f"{option}: {path} is a folder; give a file's path")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"{option}: the folder of {path} does not exist")
    if not os.access(folder, os.W_OK) and not os.path.exists(path):
        raise ValueError(f"{option}: cannot write in the folder of {path}")
    for other in inputs:
        if other and os.path.exists(path) and os.path.exists(other) and os.path.samefile(path, other):
            raise ValueError(f"{option}: {path} is the input file {other}; choose another --{option}")
    if os.path.exists(path) and not _special(path) and not (force or exists_ok):
        raise ValueError(f"{option}: {path} exists; use --force to overwrite it")


@contextlib.contextmanager
def open_output(path: Optional[str], option: str, force: bool = False, whole: bool = False) -> Iterator[TextIO]:
    """A text stream to the output at `path` (checked by :func:`check_output`; None: nowhere). A regular file is
    written directly (`whole` False: an interrupted run keeps its finished lines) or, with `whole`, to a temporary
    file beside it that replaces it only when the block ends without an error; a device or a pipe is written in
    place. OSError while writing becomes a ValueError naming `option` and the file."""
    if not path:
        with open(os.devnull, "w") as fh:
            yield fh
        return
    special = _special(path)
    target = f"{path}.part" if whole and not special else path
    try:
        fh = open(target, "w" if force or special or whole else "x", encoding="utf-8")
    except OSError as err:
        raise ValueError(f"{option}: cannot write {path}: {err.strerror or err}") from None
    done = False
    try:
        try:
            with fh:
                yield fh
            if target != path:
                os.replace(target, path)
            done = True
        except BrokenPipeError:  # the reader of a pipe stopped reading: the command line ends quietly (141)
            raise
        except OSError as err:
            raise ValueError(f"{option}: cannot write {path}: {err.strerror or err}") from None
    finally:
        if target != path and not done and os.path.exists(target):
            os.remove(target)  # a run that failed or was interrupted leaves no file
