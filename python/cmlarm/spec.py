"""Arm specifications as plain data: a preset name, an ``ArmSpec``, or a spec record (the JSON of
``cmlarm presets --json``), and the way back. Every default is the C++ struct's (``ArmSpec``, ``Segment``).
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Union

from . import _core

#: A preset name ("paper", "ring6", ...), an ArmSpec, or a spec record (the JSON of ``cmlarm presets --json``).
ArmLike = Union[str, _core.ArmSpec, Dict[str, Any]]

#: The C++ defaults of a spec (d, seed, bandwidth, constrained, name) and of a segment.
SPEC_DEFAULTS = _core.ArmSpec([])
SEGMENT_DEFAULTS = _core.Segment()
#: A segment's bend and joint range in a spec record (written only when they differ from the defaults).
JOINT_KEYS = {"bend_rad": "bend", "joint_start_rad": "joint_start", "joint_span_rad": "joint_span"}


def spec_from_record(record: Dict[str, Any], d: Optional[int] = None, seed: Optional[int] = None) -> _core.ArmSpec:
    """An ArmSpec from plain data: ``{"segments": [{"length", "states", "graph": "ring" | "linear",
    "start_rad", "span_rad", "bend_rad", "joint_start_rad", "joint_span_rad"}, ...], "constrained": bool, "name": str, "d", "seed", "bandwidth"}``
    (the shape ``preset_record`` writes; only ``segments`` with ``states`` is required)."""
    if not isinstance(record, dict) or not isinstance(record.get("segments"), list):
        raise ValueError("spec: must be an object with a list 'segments'")
    segments = []
    for k, s in enumerate(record["segments"]):
        if not isinstance(s, dict) or "states" not in s:
            raise ValueError(f"spec: segments[{k}] must be an object with at least 'states'")
        graph = s.get("graph", "ring")
        if graph not in ("ring", "linear"):
            raise ValueError(f"spec: segments[{k}].graph is {graph!r}; use 'ring' or 'linear'")
        try:
            segments.append(_core.Segment(length=float(s.get("length", SEGMENT_DEFAULTS.length)), states=int(s["states"]),
                                          ring=graph == "ring", start=float(s.get("start_rad", SEGMENT_DEFAULTS.start)),
                                          span=float(s.get("span_rad", SEGMENT_DEFAULTS.span)),
                                          **{attr: float(s[key]) for key, attr in JOINT_KEYS.items() if key in s}))
        except (TypeError, ValueError) as err:
            raise ValueError(f"spec: segments[{k}]: {err}") from None
    return _core.ArmSpec(segments, d=int(d if d is not None else record.get("d", SPEC_DEFAULTS.d)),
                         seed=int(seed if seed is not None else record.get("seed", SPEC_DEFAULTS.seed)),
                         bandwidth=float(record.get("bandwidth", SPEC_DEFAULTS.bandwidth)),
                         constrained=bool(record.get("constrained", SPEC_DEFAULTS.constrained)),
                         name=str(record.get("name", SPEC_DEFAULTS.name)))


def arm_spec(arm: ArmLike = "paper", d: Optional[int] = None, seed: Optional[int] = None) -> _core.ArmSpec:
    """The ArmSpec of a preset name or a spec record, with the FPE basis (d, seed) given (None: the
    record's, else the C++ default); an ArmSpec as it is."""
    if isinstance(arm, _core.ArmSpec):
        return arm
    if isinstance(arm, dict):
        return spec_from_record(arm, d=d, seed=seed)
    return _core.preset(str(arm), **{k: v for k, v in (("d", d), ("seed", seed)) if v is not None})


def arm_name(arm: ArmLike) -> str:
    """The name a record gives the arm: the preset's, the spec's, or the spec record's ("custom" without one)."""
    if isinstance(arm, str):
        return arm
    if isinstance(arm, _core.ArmSpec):
        return arm.name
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
    """A preset as plain data."""
    return spec_record(arm_spec(name, d=d, seed=seed))


def presets() -> List[str]:
    return ["paper", "uniform29", "constrained", "ring<N>"]
