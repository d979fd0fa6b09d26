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
import sys
from typing import Any, Dict, List, Optional, Sequence

from ... import _core
from .cells import EXPERIMENTS, Experiment, Setting, factorize_settings

TOP_KEYS = ("experiment", "description", "grid", "targets", "report")
REPORT_KEYS = ("figure", "by", "series")
#: More cells than this is a mistake in the spec (a range too long), not a sweep.
MAX_CELLS = 1_000_000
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


def _toml():
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python 3.9, 3.10
        try:
            import tomli as tomllib
        except ImportError:
            raise ValueError("spec: reading TOML on Python < 3.11 needs tomli: pip install 'cmlarm[sweep]'") from None
    return tomllib


def load_spec(path: str) -> Spec:
    """The spec of a TOML file, checked; ValueError naming the file and the key otherwise."""
    tomllib = _toml()
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as err:
        raise ValueError(f"spec: cannot read {path}: {err.strerror or err}") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: not TOML: {err}") from None
    return parse_spec(data, path)


def _unknown(where: str, keys, known: Sequence[str]) -> None:
    for k in keys:
        if k not in known:
            raise ValueError(f"{where}: unknown key {k!r}; the keys are {', '.join(known)}")


def parse_spec(data: Dict[str, Any], path: str = "<spec>") -> Spec:
    """The spec of TOML's data (a dict), checked: every key known, every value of its setting's type, no
    empty list or range, a grid that names at least one setting."""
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
    values: Dict[str, List[Any]] = {}
    for table, prefix, settings in ((grid, "", exp.settings), (fact, "factorize.", known_fact),
                                    (targets, "targets.", exp.targets)):
        for key, setting in settings.items():
            if prefix == "factorize." and key not in table:
                continue  # the factorizer's settings only when given (the C++ defaults otherwise)
            where = f"{path}: {'grid.' if prefix != 'targets.' else ''}{prefix}{key}"
            values[prefix + key] = _values(where, table.get(key, setting.default), setting)
    if "arm" in values:
        for arm in values["arm"]:
            _check_arm(f"{path}: grid.arm", arm, allow_3d=name == "track")
    if not isinstance(data.get("description", ""), str):
        raise ValueError(f"{path}: description: must be a string, got {data['description']!r}")
    spec = Spec(path=path, experiment=exp, values=values, report={k: str(v) for k, v in report.items()},
                description=data.get("description", ""))
    _check_report(spec)
    if spec.size > MAX_CELLS:
        raise ValueError(f"{path}: grid: {spec.size} cells, more than {MAX_CELLS}; a range is too long")
    return spec


def _table(path: str, where: str, value) -> Dict[str, Any]:
    if value is None:
        raise ValueError(f"{path}: {where}: missing; a spec names its settings and their values under [{where}]")
    if not isinstance(value, dict):
        raise ValueError(f"{path}: {where}: must be a table ([{where}]), got {value!r}")
    return value


def _values(where: str, raw: Any, setting: Setting) -> List[Any]:
    """A setting's values: a list, a range table, or one value; each of the setting's type."""
    if isinstance(raw, dict):
        values = _range(where, raw, setting)
    elif isinstance(raw, list):
        values = [_value(f"{where}[{i}]", v, setting) for i, v in enumerate(raw)]
    else:
        values = [_value(where, raw, setting)]
    if not values:
        raise ValueError(f"{where}: has no values (an empty list or range): the grid has no cells")
    if len(set(map(repr, values))) != len(values):
        raise ValueError(f"{where}: lists a value twice: {values!r}")
    return values


def _value(where: str, v: Any, setting: Setting) -> Any:
    kind = setting.kind
    if kind is float and isinstance(v, int) and not isinstance(v, bool):
        v = float(v)
    if not isinstance(v, kind) or (kind is int and isinstance(v, bool)):
        raise ValueError(f"{where}: is {v!r}; must be {KINDS[kind]}")
    if kind is float and not math.isfinite(v):
        raise ValueError(f"{where}: is {v!r}; must be finite")
    if setting.choices is not None and v not in setting.choices:
        raise ValueError(f"{where}: is {v!r}; use one of {', '.join(setting.choices)}")
    return v


def _range(where: str, raw: Dict[str, Any], setting: Setting) -> List[Any]:
    """{start, stop, step}: integers start, start + step, ... before stop (Python's range, step 1 by
    default); {start, stop, num}: num numbers evenly spaced from start to stop, both included."""
    if setting.kind not in (int, float):
        raise ValueError(f"{where}: a range table is for numbers; give a value or a list, got {raw!r}")
    _unknown(where, raw, ("start", "stop", "step", "num"))
    if "start" not in raw or "stop" not in raw or ("step" in raw and "num" in raw):
        raise ValueError(f"{where}: a range is {{start, stop}} with step (integers) or num (numbers), got {raw!r}")
    if "num" in raw:
        if setting.kind is not float:
            raise ValueError(f"{where}: num spaces numbers; an integer setting takes {{start, stop, step}}")
        num = _value(f"{where}.num", raw["num"], Setting(1, int))
        a, b = (_value(f"{where}.{k}", raw[k], setting) for k in ("start", "stop"))
        return [a + (b - a) * i / (num - 1) if num > 1 else a for i in range(max(num, 0))]
    if setting.kind is not int:
        raise ValueError(f"{where}: {{start, stop, step}} counts integers; numbers take {{start, stop, num}}")
    a, b, step = (_value(f"{where}.{k}", raw.get(k, 1), setting) for k in ("start", "stop", "step"))
    if step == 0:
        raise ValueError(f"{where}.step: is 0; a range steps by a nonzero integer")
    return list(range(a, b, step))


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
