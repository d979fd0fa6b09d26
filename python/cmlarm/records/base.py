"""The record machinery: a dataclass whose ``to_dict()`` is the JSON record, keys in field order; a field
whose value is ``ABSENT`` is left out (None is a JSON null), a field marked ``flat`` (a dict of settings)
is spread in place, and ``key`` names a JSON key that is no identifier ("within_0.1"). And the fields a reach's
record and a tick's share (:func:`motion_fields`), read once from the C++ results' shared part (MotionResult).
"""

from __future__ import annotations

import copy
import dataclasses
import json
from typing import Any, ClassVar, Dict, List, Optional, Tuple


#: The value of a field left out of the record (pickled by name: still ABSENT in another process).
ABSENT: Any = type("Absent", (), {"__repr__": lambda self: "ABSENT", "__reduce__": lambda self: "ABSENT"})()


def key(name: str, default: Any = dataclasses.MISSING) -> Any:
    """A field written under the JSON key `name`."""
    return dataclasses.field(default=default, metadata={"key": name})


def flat(empty: bool = True) -> Any:
    """A field (a dict, or a record) whose items are written in its place; an empty dict by default."""
    return dataclasses.field(**({"default_factory": dict} if empty else {}), metadata={"flat": True})


class Record:
    """The base of every record: ``to_dict`` (and ``to_json``) in field order; ``TAG``, when a class sets
    it, is the (key, value) written first ("experiment" or "kind")."""

    TAG: ClassVar[Optional[Tuple[str, str]]] = None

    def to_dict(self) -> dict:
        out = dict([self.TAG]) if self.TAG else {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is ABSENT:
                continue
            if f.metadata.get("flat"):
                out.update(value.to_dict() if isinstance(value, Record) else copy.deepcopy(value))
                continue
            out[f.metadata.get("key", f.name)] = value.to_dict() if isinstance(value, Record) else copy.deepcopy(value)
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), allow_nan=False)

    def __getitem__(self, name: str) -> Any:
        """The value of a JSON key, as in the record's dict (``rec["within_0.1"]``)."""
        return self.to_dict()[name]

    @classmethod
    def from_dict(cls, data: dict):
        """The record of its JSON form (the TAG key dropped; classes without flat fields)."""
        names = {f.metadata.get("key", f.name): f.name for f in dataclasses.fields(cls)}
        return cls(**{names[k]: v for k, v in data.items() if not (cls.TAG and k == cls.TAG[0])})


def as_dicts(records) -> List[dict]:
    """Records as their JSON form, whether typed or already plain dicts (read back from a .jsonl)."""
    return [r.to_dict() if isinstance(r, Record) else r for r in records]


def floats(values) -> List[float]:
    """Plain floats of any sequence of numbers (numpy scalars included)."""
    return [float(v) for v in values]


#: The fields a reach's record (Reach) and a tick's (Track) take from the C++ result's MotionResult part, or in 3D
#: from the base turn (cmlarm.arm.BaseTurn's attributes of the same names). Each record declares them in its own
#: place: the records' keys keep their order.
OUTCOME = ("target", "success", "status", "reason", "end_effector", "displacement")


def motion_fields(result, base=None) -> Dict[str, Any]:
    """The fields of a reach's or a tick's record read from its result (a ReachResult or a TrackResult): the
    OUTCOME fields (with `base`, a 3D motion's base turn, the base turn's), the aim and used_nearest."""
    if base is None:
        outcome = {"target": floats(result.target), "success": bool(result.success), "status": str(result.status),
                   "reason": result.reason, "end_effector": floats(result.end_effector),
                   "displacement": float(result.displacement)}
    else:
        outcome = {k: getattr(base, k) for k in OUTCOME}
    return {**outcome, "aim": floats(result.aim), "used_nearest": bool(result.used_nearest)}
