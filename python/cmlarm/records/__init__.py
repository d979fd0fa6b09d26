"""Every record cmlarm writes, typed: the reach record (2D and 3D, one builder), the tracking tick's
record, and the rows of the lab (experiments, the reproduction, the comparison). Each is a dataclass
whose ``to_dict()`` is the JSON record (:mod:`cmlarm.records.base`).
"""

from .base import ABSENT, Record, as_dicts, flat, floats, key
from .lab import (
    CompareRow,
    Coverage,
    Factorization,
    FactorizerEngine,
    FactorizerOnArm,
    HardRecord,
    LearnedCmlQuality,
    LinearRangeCheck,
    RandomCodebookRecovery,
    ReachEvaluation,
    ReachOutcome,
    ReportRow,
    RingPlanOptimality,
    Score,
    Segments,
    SkippedRecord,
    SolveRecord,
    SummaryRow,
    TrackEvaluation,
)
from .reach import Reach
from .track import Track

__all__ = [
    "ABSENT", "Record", "as_dicts", "flat", "floats", "key",
    "Reach",
    "Track",
    "RingPlanOptimality", "LinearRangeCheck", "LearnedCmlQuality", "FactorizerOnArm", "RandomCodebookRecovery",
    "Coverage", "ReachEvaluation", "Segments", "FactorizerEngine", "Factorization", "ReachOutcome", "ReportRow",
    "Score", "SolveRecord", "HardRecord", "SkippedRecord", "CompareRow", "SummaryRow", "TrackEvaluation",
]
