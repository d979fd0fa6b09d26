"""A sweep's spec: a TOML file that names the experiment, its grid and its target sets
(docs/guide/sweep.md explains every key), read and checked before any cell runs, and expanded to cells.

```toml
experiment = "reach"
[grid]
arm = ["ring3", "ring4"]            # a list: swept
seed = { start = 0, stop = 3 }      # a range: 0, 1, 2
d = 256                             # a value: fixed
[grid.factorize]
max_inits = [50, 100]
[targets]
count = 20
[report]
figure = "within_tolerance"
by = "arm"
```

Every list, range and value of ``[grid]``, ``[grid.factorize]`` and ``[targets]`` is crossed with every
other: the cells are their Cartesian product. A cell is a flat dict of every setting of its experiment (the
defaults filled in), the factorizer's as ``factorize.NAME`` and the target set's as ``targets.NAME``.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from ... import _core
from ...io.files import check_tree, read_toml
from .cells import EXPERIMENTS, Experiment, Setting, factorize_settings

TOP_KEYS = ("experiment", "description", "grid", "targets", "report")
REPORT_KEYS = ("figure", "by", "series")
#: The most cells a spec may have, counted before any list is built (the product of the settings' value counts,
#: a range's length by arithmetic): more is a range too long, not a sweep. Each cell is a Dask task (the
#: scheduler's overhead is about a millisecond and a few kilobytes a task), its settings and key in this process
#: (about 2 KB) and a line of about 1 KB in cells.jsonl that every run reads back: at 10^5 cells some 100 MB of
#: records, a dry run of about a second, and days of work at a second a cell.
MAX_CELLS = 100_000
KINDS = {int: "an integer", float: "a number", str: "a string", bool: "true or false"}


@dataclasses.dataclass
class Spec:
    """A checked spec: the experiment, each setting's values in order (one value: fixed), the report's choices."""

    path: str
    experiment: Experiment
    values: Dict[str, List[Any]]
    report: Dict[str, str]
    description: str = ""

    @property
    def swept(self) -> List[str]:
        """The settings with more than one value, in the spec's order."""
        return [k for k, v in self.values.items() if len(v) > 1]

    @property
    def size(self) -> int:
        return math.prod(len(v) for v in self.values.values())

    def cells(self) -> List[Dict[str, Any]]:
        """Every cell's settings (the product of the values, the last setting varying fastest)."""
        names = list(self.values)
        return [dict(zip(names, combo)) for combo in itertools.product(*(self.values[k] for k in names))]


def load_spec(path: str) -> Spec:
    """The spec of a TOML file (read by :func:`cmlarm.io.files.read_toml`: its size, nesting and UTF-8 within the
    limits), checked; ValueError naming the file and the key otherwise."""
    if os.path.exists(path) and not os.path.isfile(path) and not os.path.isdir(path):
        # a pipe or a device: opening it to read would wait for a writer (read_toml checks once it is open)
        raise ValueError(f"spec: {path} is not a regular file")
    return parse_spec(read_toml(path, "spec"), path)


def _unknown(where: str, keys, known: Sequence[str]) -> None:
    for k in keys:
        if k not in known:
            raise ValueError(f"{where}: unknown key {k!r}; the keys are {', '.join(known)}")


def parse_spec(data: Dict[str, Any], path: str = "<spec>") -> Spec:
    """The spec of TOML's data (a dict), checked: every key known, every value of its setting's type (and
    range), no empty list or range, a grid that names at least one setting, at most :data:`MAX_CELLS` cells
    (counted before any list of values is built)."""
    if not isinstance(data, dict):
        raise ValueError(f"{path}: a spec is a table of keys (experiment, grid, ...), got {type(data).__name__}")
    check_tree(data, "spec", path)
    _unknown(path, data, TOP_KEYS)
    name = data.get("experiment")
    if not isinstance(name, str) or name not in EXPERIMENTS:
        raise ValueError(f"{path}: experiment: is {name!r}; use one of {', '.join(EXPERIMENTS)}")
    exp = EXPERIMENTS[name]
    grid = _table(path, "grid", data.get("grid"))
    targets = _table(path, "targets", data.get("targets", {}))
    report = _table(path, "report", data.get("report", {}))
    fact = _table(path, "grid.factorize", grid.get("factorize", {})) if exp.factorize or "factorize" in grid else {}
    if not grid or (list(grid) == ["factorize"] and not fact):
        raise ValueError(f"{path}: grid: is empty; name at least one setting of {name} "
                         f"({', '.join(exp.settings)}) with its values")
    _unknown(f"{path}: grid", grid, list(exp.settings) + (["factorize"] if exp.factorize else []))
    _unknown(f"{path}: targets", targets, list(exp.targets))
    _unknown(f"{path}: report", report, REPORT_KEYS)
    known_fact = factorize_settings()
    _unknown(f"{path}: grid.factorize", fact, list(known_fact))
    # First every setting's number of values (a range's by arithmetic), then their product against the limit,
    # and only then the lists: a range too long is refused before it is built.
    sources: Dict[str, Tuple[str, int, Callable[[], List[Any]]]] = {}
    for table, prefix, settings in ((grid, "", exp.settings), (fact, "factorize.", known_fact),
                                    (targets, "targets.", exp.targets)):
        for key, setting in settings.items():
            if prefix == "factorize." and key not in table:
                continue  # the factorizer's settings only when given (the C++ defaults otherwise)
            where = f"{path}: {'grid.' if prefix != 'targets.' else ''}{prefix}{key}"
            count, values = _source(where, table.get(key, setting.default), setting)
            if count == 0:
                raise ValueError(f"{where}: has no values (an empty list or range): the grid has no cells")
            sources[prefix + key] = (where, count, values)
    size = math.prod(count for _, count, _ in sources.values())
    if size > MAX_CELLS:
        counts = ", ".join(f"{k}: {_many(c)} values" for k, (_, c, _) in sources.items() if c > 1)
        raise ValueError(f"{path}: grid: {_many(size)} cells ({counts}), more than {MAX_CELLS:,}; "
                         "a range (or a list) is too long")
    values = {k: _distinct(where, make()) for k, (where, _, make) in sources.items()}
    if "arm" in values:
        for arm in values["arm"]:
            _check_arm(f"{path}: grid.arm", arm, allow_3d=name == "track")
    if not isinstance(data.get("description", ""), str):
        raise ValueError(f"{path}: description: must be a string, got {data['description']!r}")
    for key, v in report.items():
        if not isinstance(v, str) or not v:
            raise ValueError(f"{path}: report.{key}: is {v!r}; must be the name of a "
                             + ("numeric field of the records" if key == "figure" else "setting"))
    spec = Spec(path=path, experiment=exp, values=values, report=dict(report),
                description=data.get("description", ""))
    _check_report(spec)
    return spec


def _many(n: int) -> str:
    """A count for a message: 1,234,567, or 10^N beyond a trillion (a range of 2^1000 integers)."""
    return f"{n:,}" if n < 10 ** 12 else f"about 10^{len(str(n)) - 1}"


def _table(path: str, where: str, value) -> Dict[str, Any]:
    if value is None:
        raise ValueError(f"{path}: {where}: missing; a spec names its settings and their values under [{where}]")
    if not isinstance(value, dict):
        raise ValueError(f"{path}: {where}: must be a table ([{where}]), got {value!r}")
    return value


def _source(where: str, raw: Any, setting: Setting) -> Tuple[int, Callable[[], List[Any]]]:
    """A setting's number of values and a function that lists them (checked, each of the setting's type): a
    list, a range table (its length by arithmetic), or one value."""
    if isinstance(raw, dict):
        return _range(where, raw, setting)
    if isinstance(raw, list):
        return len(raw), lambda: [_value(f"{where}[{i}]", v, setting) for i, v in enumerate(raw)]
    value = _value(where, raw, setting)
    return 1, lambda: [value]


def _distinct(where: str, values: List[Any]) -> List[Any]:
    seen = set()
    for v in values:
        if v in seen:  # 0.0 and -0.0 too: the same setting
            raise ValueError(f"{where}: lists the value {v!r} twice")
        seen.add(v)
    return values


def _bounds(setting: Setting) -> str:
    low, high = setting.low, setting.high
    return (f"in {low}..{high}" if low is not None and high is not None else
            f">= {low}" if low is not None else f"<= {high}")


def _value(where: str, v: Any, setting: Setting) -> Any:
    kind = setting.kind
    if kind is float and isinstance(v, int) and not isinstance(v, bool):
        try:
            v = float(v)
        except OverflowError:
            raise ValueError(f"{where}: is an integer of {len(str(abs(v)))} digits; too large for a number") from None
    if not isinstance(v, kind) or (kind is int and isinstance(v, bool)):
        raise ValueError(f"{where}: is {_show(v)}; must be {KINDS[kind]}")
    if kind is float and not math.isfinite(v):
        raise ValueError(f"{where}: is {v!r}; must be finite")
    if kind is int and _outside(setting, v, v):
        raise ValueError(f"{where}: is {v}; must be an integer {_bounds(setting)}")
    if setting.choices is not None and v not in setting.choices:
        raise ValueError(f"{where}: is {v!r}; use one of {', '.join(setting.choices)}")
    return v


def _outside(setting: Setting, low: int, high: int) -> bool:
    """Do integers from `low` to `high` leave the setting's bounds?"""
    return (setting.low is not None and low < setting.low) or (setting.high is not None and high > setting.high)


def _show(v: Any) -> str:
    """A value for a message, at most 80 characters of it (a list of a million entries is not printed)."""
    text = repr(v)
    return text if len(text) <= 80 else text[:77] + "..."


_INTEGER = Setting(0, int)


def _range(where: str, raw: Dict[str, Any], setting: Setting) -> Tuple[int, Callable[[], List[Any]]]:
    """{start, stop, step}: integers start, start + step, ... before stop (Python's range, step 1 by
    default); {start, stop, num}: num numbers evenly spaced from start to stop, both included. The count by
    arithmetic; the values only when asked for."""
    if setting.kind not in (int, float):
        raise ValueError(f"{where}: a range table is for numbers; give a value or a list, got {_show(raw)}")
    _unknown(where, raw, ("start", "stop", "step", "num"))
    if "start" not in raw or "stop" not in raw or ("step" in raw and "num" in raw):
        raise ValueError(f"{where}: a range is {{start, stop}} with step (integers) or num (numbers), got {_show(raw)}")
    if "num" in raw:
        if setting.kind is not float:
            raise ValueError(f"{where}: num spaces numbers; an integer setting takes {{start, stop, step}}")
        num = _value(f"{where}.num", raw["num"], Setting(1, int, low=1))
        a, b = (_value(f"{where}.{k}", raw[k], setting) for k in ("start", "stop"))
        return num, lambda: _spaced(a, b, num)
    if setting.kind is not int:
        raise ValueError(f"{where}: {{start, stop, step}} counts integers; numbers take {{start, stop, num}}")
    a, b, step = (_value(f"{where}.{k}", raw.get(k, 1), _INTEGER) for k in ("start", "stop", "step"))
    if step == 0:
        raise ValueError(f"{where}.step: is 0; a range steps by a nonzero integer")
    count = max(0, (b - a + step - 1) // step if step > 0 else (a - b - step - 1) // -step)
    last = a + (count - 1) * step
    low, high = min(a, last), max(a, last)
    if count and _outside(setting, low, high):
        raise ValueError(f"{where}: runs from {_show(a)} to {_show(last)}; each value must be an integer "
                         f"{_bounds(setting)}")
    return count, lambda: list(range(a, b, step))


def _spaced(a: float, b: float, num: int) -> List[float]:
    """num numbers from a to b, both included (b - a beyond the largest double: weighted, so none overflows)."""
    if num == 1:
        return [a]
    if math.isfinite(b - a):
        return [a + (b - a) * i / (num - 1) for i in range(num)]
    return [a * (1 - i / (num - 1)) + b * (i / (num - 1)) for i in range(num - 1)] + [b]


def _check_arm(where: str, arm: str, allow_3d: bool) -> None:
    if allow_3d and arm == "3d":
        return
    try:
        _core.preset(arm)
    except ValueError as err:
        raise ValueError(f"{where}: {arm!r}: {err}") from None


def _check_report(spec: Spec) -> None:
    for key in ("by", "series"):
        name: Optional[str] = spec.report.get(key)
        if name is not None and name not in spec.values:
            raise ValueError(f"{spec.path}: report.{key}: {name!r} is no setting of the sweep; "
                             f"use one of {', '.join(spec.values)}")
