"""Every record cmlarm writes, typed: the reach record (2D and 3D, one builder), and the rows of the lab
(experiments, the reproduction, the comparison). Each is a dataclass whose ``to_dict()`` is the JSON
record, keys in field order: a field whose value is ``ABSENT`` is left out (None is a JSON null), a
field marked ``flat`` (a dict of settings) is spread in place, and ``key`` names a JSON key that is no
identifier ("within_0.1").
"""

from __future__ import annotations

import copy
import dataclasses
import json
from typing import TYPE_CHECKING, Any, ClassVar, Dict, List, Optional, Tuple

from . import _core
from .kinematics import relative_joint_angles
from .spec import spec_record

if TYPE_CHECKING:
    from .arm import BaseTurn


#: The value of a field left out of the record.
ABSENT: Any = type("Absent", (), {"__repr__": lambda self: "ABSENT"})()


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


def _floats(values) -> List[float]:
    return [float(v) for v in values]


# ---- The reach record ----------------------------------------------------------------------------------

@dataclasses.dataclass
class Reach(Record):
    """One reach, 2D or 3D, as plain data (``to_dict`` gives the JSON record; README: the JSON record).

    It carries what a reader needs to recompute it: the lengths, the angles of every step, the settings.
    A 3D record lists the base first in ``start``, ``indices``, ``angles_rad``, ``joint_rad`` and each pose."""

    target: List[float]
    preset: str
    method: str
    seed: int
    success: bool
    status: str  #: the string form of ReachStatus
    reason: str
    aim: List[float]  #: the point factorized (in 3D, in the arm's plane)
    used_nearest: bool
    start: List[int]
    indices: List[int]
    angles_rad: List[float]
    joint_rad: List[float]
    end_effector: List[float]
    displacement: float
    similarity: float
    threshold: float
    threshold_start: float
    threshold_floor: float
    inits: int
    iterations: int
    attempts: int
    steps: int
    schedule: str
    trajectory_rad: List[List[float]]
    lengths: List[float]
    tolerance: float
    settings: Dict[str, Any]
    # 3D only (ABSENT in 2D: left out of the record)
    plane_target: Optional[List[float]] = ABSENT
    azimuth_target: Optional[float] = ABSENT
    plane_displacement: Optional[float] = ABSENT
    base_steps: Optional[int] = ABSENT
    base_states: Optional[int] = ABSENT

    @classmethod
    def build(cls, controller: _core.Controller, result: _core.ReachResult, preset: str = "custom",
              method: Optional[str] = None, seed: Optional[int] = None, base: Optional["BaseTurn"] = None) -> "Reach":
        """The record of a ``Controller.reach``: the 2D arm's, or with `base` (:class:`cmlarm.arm.BaseTurn`) the
        3D arm's, the base first."""
        arm, f, cfg = controller.arm, result.factorization, result.config
        angles = _floats(arm.angles(result.indices))
        poses = [_floats(arm.angles(c)) for c in result.trajectory]
        extra: Dict[str, Any] = {}
        if base is None:
            outcome = {"target": _floats(result.target), "success": bool(result.success), "status": str(result.status),
                       "reason": result.reason, "end_effector": _floats(result.end_effector),
                       "displacement": float(result.displacement)}
        else:  # the base's state first, and each pose padded with the last of the shorter plan
            outcome = {k: getattr(base, k) for k in ("target", "success", "status", "reason", "end_effector",
                                                     "displacement")}
            pad = lambda seq, i: seq[min(i, len(seq) - 1)]  # noqa: E731
            poses = [[pad(base.path, i)] + pad(poses, i) for i in range(max(len(base.path), len(poses)))]
            extra = {"plane_target": base.plane_target, "azimuth_target": base.azimuth_target,
                     "plane_displacement": float(result.displacement), "base_steps": base.steps,
                     "base_states": base.states}

        def first(values: list, attr: str) -> list:
            return values if base is None else [getattr(base, attr)] + values

        return cls(
            preset=preset, method=method or cfg.factorize.method, seed=int(cfg.factorize.seed if seed is None else seed),
            aim=_floats(result.aim), used_nearest=bool(result.used_nearest),
            start=first(list(result.start), "start"), indices=first(list(result.indices), "index"),
            angles_rad=first(angles, "azimuth"), joint_rad=first(_floats(relative_joint_angles(angles)), "azimuth"),
            similarity=float(f.similarity), threshold=float(f.threshold),
            threshold_start=float(result.threshold_start), threshold_floor=float(result.threshold_floor),
            inits=int(f.inits), iterations=int(f.iterations), attempts=int(result.attempts), steps=len(poses) - 1,
            schedule=result.schedule, trajectory_rad=poses, lengths=_floats(result.lengths),
            tolerance=float(cfg.tolerance), settings={**cfg.to_dict(), "arm": spec_record(arm.spec)},
            **outcome, **extra)

    @classmethod
    def planar(cls, controller: _core.Controller, result: _core.ReachResult, preset: str = "custom",
               method: Optional[str] = None, seed: Optional[int] = None) -> "Reach":
        """The record of a 2D ``Controller.reach``."""
        return cls.build(controller, result, preset, method, seed)


# ---- Experiment records (``cmlarm experiment``) ---------------------------------------------------------

@dataclasses.dataclass
class RingPlanOptimality(Record):
    TAG = ("experiment", "ring_plan_optimality")
    m: int
    d: int
    seed: int
    pairs: int
    arrived: int
    equal: int
    equal_fraction: float
    worst_excess: int


@dataclasses.dataclass
class LinearRangeCheck(Record):
    TAG = ("experiment", "linear_range_check")
    m: int
    start: float
    stop: float
    blocked: List[int]
    arrived: int
    unreachable: int
    other_failures: int
    steps_outside_range: int
    steps_into_blocked: int


@dataclasses.dataclass
class LearnedCmlQuality(Record):
    TAG = ("experiment", "learned_cml_quality")
    graph: str
    n: int
    edges: int
    d: int
    epochs: int
    seed: int
    avoid_revisits: bool
    pairs: int
    success: float
    mean_length: float
    mean_shortest: float
    length_ratio: float
    statuses: Dict[str, int]


@dataclasses.dataclass
class FactorizerOnArm(Record):
    """A factorizer variant (or, with ``exhaustive`` fields, the exhaustive search) on the arm's codebooks;
    ``outcome`` holds the variant's or the exhaustive search's own figures, in that order."""
    TAG = ("experiment", "factorizer_on_arm")
    name: str
    ms: List[int]
    d: int
    seed: int
    target_seed: int
    targets: int
    settings: Dict[str, Any] = flat()
    displacement_mean: float = 0.0
    displacement_std: float = 0.0
    within_01: float = key("within_0.1", 0.0)
    outcome: Dict[str, Any] = flat()
    solutions_inits: int = ABSENT
    solutions_mean: float = ABSENT
    solutions_std: float = ABSENT
    paper: Optional[dict] = ABSENT  #: the paper's figures for the variant (`cmlarm experiment factorize`)


@dataclasses.dataclass
class RandomCodebookRecovery(Record):
    TAG = ("experiment", "random_codebook_recovery")
    name: str
    sizes: List[int]
    d: int
    trials: int
    settings: Dict[str, Any] = flat()  #: the FactorizeConfig, its seed as factorizer_seed
    seed: int = 0
    exact: float = 0.0
    first_init: float = 0.0
    first_init_iterations_mean: float = 0.0
    iterations_mean: float = 0.0
    iterations_std: float = 0.0
    inits_mean: float = 0.0


@dataclasses.dataclass
class Coverage(Record):
    """Fig. 6 for one arm; the reproduction's record adds ``kind`` and the floor rule, without ``paper``."""
    TAG = ("experiment", "coverage")
    preset: str
    configurations: int
    valid_configurations: int
    distinct_points: int
    grid_points: int
    covered: int
    coverage: float
    cell: float
    paper: Optional[dict] = ABSENT
    kind: str = ABSENT
    covered_floor_rule: float = ABSENT


@dataclasses.dataclass
class ReachEvaluation(Record):
    TAG = ("experiment", "reach_evaluation")
    preset: str
    method: str
    d: int
    seed: int
    aim: float
    inits_mean: float
    target_seed: int
    targets: int
    accessible_grid_points: int
    within_01: float = key("within_0.1")
    success: float = 0.0
    displacement_mean: float = 0.0
    displacement_std: float = 0.0
    floor_violations: Optional[int] = None
    crossing_violations: Optional[int] = None
    statuses: Dict[str, int] = dataclasses.field(default_factory=dict)
    records: List[dict] = ABSENT


@dataclasses.dataclass
class Segments(Record):
    """One ring<N> arm reaching random targets in a process of its own (``peak_rss_mb`` is that process's)."""
    TAG = ("experiment", "segments")
    preset: str
    segments: int
    method: str
    d: int
    seed: int
    target_seed: int
    targets: int
    tolerance: float
    configurations: float
    within_tolerance: float
    within_01: float = key("within_0.1")
    displacement_mean: float = 0.0
    displacement_std: float = 0.0
    inits_mean: float = 0.0
    time_median_s: float = 0.0
    time_p95_s: float = 0.0
    statuses: Dict[str, int] = dataclasses.field(default_factory=dict)
    peak_rss_mb: float = 0.0
    baseline_rss_mb: float = ABSENT


@dataclasses.dataclass
class FactorizerEngine(Record):
    TAG = ("experiment", "factorizer_engine")
    preset: str
    variant: str
    d: int
    seed: int
    target_seed: int
    targets: int
    tolerance: float
    aim: float
    settings: Dict[str, Any] = flat()  #: the FactorizeConfig, its seed as factorizer_seed
    first_round: float = 0.0
    rounds_mean: float = 0.0
    rounds_std: float = 0.0
    inits_mean: float = 0.0
    inits_std: float = 0.0
    displacement_mean: float = 0.0
    displacement_std: float = 0.0
    within_tolerance: float = 0.0
    time_median_s: float = 0.0
    time_p95_s: float = 0.0


# ---- The reproduction (``cmlarm reproduce``: records.jsonl and the report's rows) -----------------------

@dataclasses.dataclass
class Factorization(Record):
    """One factorization of a target (Sec. IV.A / B); the 3D arm's adds the plane target and displacement,
    a main target of a factorizer its distinct configurations, the 2D exhaustive search its count above 0.99."""
    TAG = ("kind", "factorization")
    section: str
    method: str
    target_index: int
    main: bool
    target: List[float]
    lengths: List[float]
    indices: List[int]
    angles_rad: List[float]
    similarity: float
    threshold: float
    converged: bool
    inits: int
    rounds: int
    first_init: bool
    first_round: bool
    factor_similarities: List[float]
    plane_target: List[float] = ABSENT
    plane_displacement: Optional[float] = ABSENT
    end_effector: Optional[List[float]] = None
    displacement: Optional[float] = None
    solutions: int = ABSENT
    relaxed: Dict[str, int] = flat()  #: {"solutions_<threshold>": distinct configurations at a lower threshold}
    above_099: int = key("above_0.99", ABSENT)


@dataclasses.dataclass
class ReachOutcome(Record):
    """One reach of the whole controller in the reproduction, with the independent check of every pose."""
    TAG = ("kind", "reach")
    section: str
    method: str
    target_index: int
    target: List[float]
    lengths: List[float]
    indices: List[int]
    angles_rad: List[float]
    end_effector: List[float]
    displacement: float
    success: bool
    status: str
    steps: int
    floor_violations: int
    crossing_violations: int


@dataclasses.dataclass
class ReportRow(Record):
    """A row of the reproduction report: cmlarm's value beside the paper's (and the exhaustive optimum's)."""

    id: str
    paper: Optional[float]
    cmlarm: Optional[float]
    unit: str
    exhaustive: float = ABSENT


# ---- The comparison (``cmlarm compare``) ----------------------------------------------------------------

@dataclasses.dataclass
class Score(Record):
    """One solve scored independently of the solver: as returned, and snapped to the arm's states."""

    time_s: float
    claimed: bool
    note: str
    discrete: bool
    angles: Optional[List[float]] = None
    displacement: Optional[float] = None
    valid: bool = False
    success: bool = False
    snapped_angles: Optional[List[float]] = None
    snapped_displacement: Optional[float] = None
    snapped_valid: bool = False
    snapped_success: bool = False
    within_optimum: Optional[bool] = None
    snapped_within_optimum: Optional[bool] = None
    joint_path: Optional[float] = None
    ee_path: Optional[float] = None
    path_violations: Optional[int] = None


@dataclasses.dataclass
class SolveRecord(Record):
    TAG = ("kind", "solve")
    arm: str
    solver: str
    target_index: int
    target: List[float]
    start: List[float]
    lengths: List[float]
    optimum: Optional[float]
    score: Score = flat(empty=False)


@dataclasses.dataclass
class HardRecord(Record):
    TAG = ("kind", "hard")
    arm: str
    solver: str
    name: str
    target: List[float]
    start: List[float]
    lengths: List[float]
    score: Score = flat(empty=False)


@dataclasses.dataclass
class SkippedRecord(Record):
    TAG = ("kind", "skipped")
    arm: str
    solver: str
    reason: str


@dataclasses.dataclass
class CompareRow(Record):
    """One row of the comparison's table: a solver on an arm, as returned or snapped."""

    arm: str
    solver: str
    variant: str
    targets: int
    success: float
    valid: float
    within_optimum: Optional[float]
    displacement_mean: Optional[float]
    displacement_p95: Optional[float]
    time_median_s: float
    time_p95_s: float
    joint_path_mean: Optional[float]
    ee_path_mean: Optional[float]
    path_violations: float
    optimum_mean: Optional[float]


@dataclasses.dataclass
class SummaryRow(Record):
    """Per arm: cmlarm's faster controller against the peers (IK solvers), when there are any."""

    arm: str
    cmlarm: str
    cmlarm_success: float
    cmlarm_displacement: Optional[float]
    cmlarm_ms: float
    cmlarm_path_violations: float
    fastest_peer: str = ABSENT
    fastest_peer_ms: float = ABSENT
    speed_ratio: float = ABSENT
    peer_success: List[float] = ABSENT
    peer_path_violations: List[float] = ABSENT
    snapped_success: List[float] = ABSENT
    snapped_displacement: List[float] = ABSENT
