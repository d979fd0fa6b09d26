"""Arm specifications as plain data: a preset name, an ``ArmSpec``, or a spec record (the JSON of
``cmlarm presets NAME --json``), and the way back. Every default is the C++ struct's (``ArmSpec``, ``Segment``).

A spec record is checked against a schema before it becomes an ``ArmSpec`` (:func:`check_record`): an
unknown key, a value of the wrong JSON type and a value out of its range are errors that name the key (and
the file, when there is one). Every key the schema has is used; none is ignored.
"""

from __future__ import annotations

import difflib
import math
import numbers
from typing import Any, Dict, List, Optional, Union

from .. import _core

#: A preset name ("paper", "ring6", ...), an ArmSpec, or a spec record (the JSON of ``cmlarm presets NAME --json``).
ArmLike = Union[str, _core.ArmSpec, Dict[str, Any]]

#: The C++ defaults of a spec (d, seed, bandwidth, constrained, name) and of a segment.
SPEC_DEFAULTS = _core.ArmSpec([])
SEGMENT_DEFAULTS = _core.Segment()
#: A segment's bend and joint range in a spec record (written only when they differ from the defaults).
JOINT_KEYS = {"bend_rad": "bend", "joint_start_rad": "joint_start", "joint_span_rad": "joint_span"}

#: Limits of a spec (C++: kMaxSegments, kMaxNodes, kMaxDim); seeds as the command line takes them.
MAX_SEGMENTS, MAX_STATES, MAX_D, MAX_SEED = 12, 4096, 1 << 20, 2 ** 32 - 2
#: Every preset by name: the three of the paper and the ring<N> family.
PRESET_NAMES = ["paper", "uniform29", "constrained"] + [f"ring{n}" for n in range(1, MAX_SEGMENTS + 1)]

#: The keys of a spec record and what each must be; only `segments` is required, and of a segment only `states`.
#: `lengths` is what spec_record adds for readers: it must equal the segments' lengths.
SPEC_KEYS = {"segments": "a list of 1..12 segment objects", "name": "a non-empty string",
             "d": f"an integer in 1..{MAX_D}", "seed": f"an integer in 0..{MAX_SEED}",
             "bandwidth": "a finite number > 0", "constrained": "true or false",
             "lengths": "a list of numbers, the segments' lengths"}
SEGMENT_KEYS = {"states": f"an integer in 2..{MAX_STATES}", "length": "a finite number > 0",
                "graph": '"ring" or "linear"', "start_rad": "a finite number (radians)",
                "span_rad": "a number in (0, 2 pi] (radians; a ring spans 2 pi)",
                "bend_rad": "a finite number (radians): a bent link's fixed angle",
                "joint_start_rad": "a finite number (radians): the joint range's first angle",
                "joint_span_rad": "a finite number > 0 (radians): the joint range's width (2 pi or more: no limit)"}


class SpecError(ValueError):
    """A spec record that does not fit the schema; the message names the key (and the file)."""


def _kind(v: Any) -> str:
    return {bool: "a boolean", str: "a string", list: "a list", dict: "an object", type(None): "null"}.get(
        type(v), "an integer" if isinstance(v, int) else "a number")


def _is_int(v: Any) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)


def _unknown(keys, known: dict, where: str, what: str, fail) -> None:
    for k in keys:
        if k not in known:
            near = difflib.get_close_matches(str(k), list(known), n=1)
            fail(f"{where}{k}", f"is not a key of {what}" + (f"; did you mean '{near[0]}'?" if near else "")
                 + f" (its keys: {', '.join(known)})")


def _check_segment(s: Any, k: int, fail) -> None:
    where = f"segments[{k}]"
    if not isinstance(s, dict):
        fail(where, f"is {_kind(s)}; must be an object with at least 'states'")
    _unknown(s, SEGMENT_KEYS, where + ".", "a segment", fail)
    if "states" not in s:
        fail(where + ".states", "is missing; every segment needs its number of states")
    m = s["states"]
    if not _is_int(m) or not 2 <= m <= MAX_STATES:
        fail(where + ".states", f"is {m!r} ({_kind(m)}); must be {SEGMENT_KEYS['states']}")
    for key in ("length", "start_rad", "span_rad", *JOINT_KEYS):
        if key in s and not _is_number(s[key]):
            fail(f"{where}.{key}", f"is {s[key]!r} ({_kind(s[key])}); must be a finite number")
    if "length" in s and not s["length"] > 0:
        fail(where + ".length", f"is {s['length']!r}; must be > 0")
    if "joint_span_rad" in s and not s["joint_span_rad"] > 0:
        fail(where + ".joint_span_rad", f"is {s['joint_span_rad']!r}; must be > 0")
    graph = s.get("graph", "ring")
    if graph not in ("ring", "linear"):
        fail(where + ".graph", f"is {graph!r}; must be \"ring\" or \"linear\"")
    if "span_rad" in s:
        span = s["span_rad"]
        if graph == "ring" and abs(span - 2 * math.pi) > 1e-9:
            fail(where + ".span_rad", f"is {span!r}; a ring spans 2 pi (give span_rad only for a linear graph)")
        if not 0 < span <= 2 * math.pi + 1e-12:
            fail(where + ".span_rad", f"is {span!r}; a range must be in (0, 2 pi]")


def check_record(record: Any, source: Optional[str] = None) -> None:
    """Raises SpecError unless `record` is a spec record: an object with the keys of SPEC_KEYS (only
    `segments` is required), each segment with those of SEGMENT_KEYS (only `states` is required)."""
    prefix = f"spec: {source}: " if source else "spec: "

    def fail(key: str, what: str):
        raise SpecError(f"{prefix}{key}: {what}")

    if isinstance(record, list):
        raise SpecError(f"{prefix}holds a list of {len(record)} values; a spec is one object, "
                        "as `cmlarm presets NAME --json` prints (e.g. `cmlarm presets paper --json > my_arm.json`)")
    if not isinstance(record, dict):
        raise SpecError(f"{prefix}is {_kind(record)}; a spec is one object with a list 'segments'")
    _unknown(record, SPEC_KEYS, "", "a spec", fail)
    segments = record.get("segments")
    if not isinstance(segments, list) or not 1 <= len(segments) <= MAX_SEGMENTS:
        what = "is missing" if segments is None else (f"is {_kind(segments)}" if not isinstance(segments, list)
                                                       else f"has {len(segments)} segments")
        fail("segments", f"{what}; must be {SPEC_KEYS['segments']}")
    for k, s in enumerate(segments):
        _check_segment(s, k, fail)
    checks = {"name": lambda v: isinstance(v, str) and v != "", "d": lambda v: _is_int(v) and 1 <= v <= MAX_D,
              "seed": lambda v: _is_int(v) and 0 <= v <= MAX_SEED, "bandwidth": lambda v: _is_number(v) and v > 0,
              "constrained": lambda v: isinstance(v, bool)}
    for key, ok in checks.items():
        if key in record and not ok(record[key]):
            fail(key, f"is {record[key]!r} ({_kind(record[key])}); must be {SPEC_KEYS[key]}")
    if "lengths" in record:
        lengths = [s.get("length", SEGMENT_DEFAULTS.length) for s in segments]
        given = record["lengths"]
        if not (isinstance(given, list) and len(given) == len(lengths) and all(_is_number(v) for v in given)
                and all(abs(a - b) <= 1e-12 * max(1.0, abs(b)) for a, b in zip(given, lengths))):
            fail("lengths", f"is {given!r}; must be the segments' lengths {lengths} (or leave it out)")


def spec_from_record(record: Dict[str, Any], d: Optional[int] = None, seed: Optional[int] = None,
                     source: Optional[str] = None) -> _core.ArmSpec:
    """An ArmSpec from plain data: ``{"segments": [{"length", "states", "graph": "ring" | "linear",
    "start_rad", "span_rad", "bend_rad", "joint_start_rad", "joint_span_rad"}, ...], "constrained": bool, "name": str, "d", "seed", "bandwidth"}``
    (the shape ``preset_record`` writes; only ``segments`` with ``states`` is required), checked by
    :func:`check_record` (`source`: the file it came from, for the messages). `d` and `seed`, when given,
    take the place of the record's."""
    check_record(record, source)
    segments = [_core.Segment(length=float(s.get("length", SEGMENT_DEFAULTS.length)), states=int(s["states"]),
                              ring=s.get("graph", "ring") == "ring", start=float(s.get("start_rad", SEGMENT_DEFAULTS.start)),
                              span=float(s.get("span_rad", SEGMENT_DEFAULTS.span)),
                              **{attr: float(s[key]) for key, attr in JOINT_KEYS.items() if key in s})
                for s in record["segments"]]
    try:
        return _core.ArmSpec(segments, d=int(d if d is not None else record.get("d", SPEC_DEFAULTS.d)),
                             seed=int(seed if seed is not None else record.get("seed", SPEC_DEFAULTS.seed)),
                             bandwidth=float(record.get("bandwidth", SPEC_DEFAULTS.bandwidth)),
                             constrained=bool(record.get("constrained", SPEC_DEFAULTS.constrained)),
                             name=str(record.get("name", SPEC_DEFAULTS.name)))
    except (TypeError, ValueError) as err:
        raise SpecError(f"spec: {source}: {err}" if source else f"spec: {err}") from None


def arm_spec(arm: ArmLike = "paper", d: Optional[int] = None, seed: Optional[int] = None) -> _core.ArmSpec:
    """The ArmSpec of a preset name or a spec record, with the FPE basis (d, seed) given (None: the
    record's, else the C++ default); an ArmSpec as it is."""
    if isinstance(arm, _core.ArmSpec):
        return arm
    if isinstance(arm, dict):
        return spec_from_record(arm, d=d, seed=seed)
    if not isinstance(arm, str):
        raise TypeError(f"arm: is {arm!r}; an arm is a preset's name, a spec record (a dict) or a cmlarm.ArmSpec")
    return _core.preset(arm, **{k: v for k, v in (("d", d), ("seed", seed)) if v is not None})


def arm_name(arm: ArmLike) -> str:
    """The name a record gives the arm: the preset's, the spec's, or the spec record's ("custom" without one)."""
    if isinstance(arm, str):
        return arm
    if isinstance(arm, _core.ArmSpec):
        return arm.name
    if not isinstance(arm, dict):
        raise TypeError(f"arm: is {arm!r}; an arm is a preset's name, a spec record (a dict) or a cmlarm.ArmSpec")
    return str(arm.get("name", SPEC_DEFAULTS.name))


def spec_record(spec: _core.ArmSpec) -> dict:
    """An ArmSpec as plain data: lengths, states, graphs, ranges, limits (``spec_from_record`` reads it back)."""
    return {"name": spec.name, "d": spec.d, "seed": spec.seed, "bandwidth": spec.bandwidth,
            "constrained": spec.constrained,
            "segments": [{"length": s.length, "states": s.states, "graph": "ring" if s.ring else "linear",
                          "start_rad": s.start, "span_rad": (2 * math.pi if s.ring else s.span), **_joint(s)}
                         for s in spec.segments],
            "lengths": [s.length for s in spec.segments]}


def _joint(segment: _core.Segment) -> dict:
    """A segment's bend and joint range as record entries, those that differ from the defaults."""
    return {key: getattr(segment, attr) for key, attr in JOINT_KEYS.items()
            if getattr(segment, attr) != getattr(SEGMENT_DEFAULTS, attr)}


def bends(spec: _core.ArmSpec) -> List[float]:
    """Each segment's bend (radians; 0 for a straight link)."""
    return [s.bend for s in spec.segments]


def preset_record(name: str, d: Optional[int] = None, seed: Optional[int] = None) -> dict:
    """A preset as plain data: a spec record that ``spec_from_record`` (and ``cmlarm reach --spec``) takes as it is."""
    return spec_record(arm_spec(name, d=d, seed=seed))


def presets() -> List[str]:
    return ["paper", "uniform29", "constrained", "ring<N>"]
