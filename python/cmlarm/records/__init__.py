"""The library's records, typed: the reach record (2D and 3D, one builder) and the tracking tick's record. Each is
a dataclass whose ``to_dict()`` is the JSON record (:mod:`cmlarm.records.base`); the lab's rows (experiments,
the reproduction, the comparison) are :mod:`cmlarm.lab.records`."""

from .base import ABSENT, Record, as_dicts, flat, floats, key
from .reach import Reach
from .track import Track

__all__ = ["ABSENT", "Record", "as_dicts", "flat", "floats", "key", "Reach", "Track"]
