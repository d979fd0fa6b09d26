"""The rows the lab writes: experiments (``cmlarm experiment``), the reproduction and the comparison."""

from __future__ import annotations

import dataclasses
from typing import Any, Dict, List, Optional

from ..records.base import ABSENT, Record, flat, key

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


@dataclasses.dataclass
class TrackEvaluation(Record):
    """One follower on one path (``cmlarm experiment track``): the share of reachable ticks within the
    tolerance, displacement, state steps per tick, ticks with a jump of more than 2 states, latency."""

    TAG = ("experiment", "track")
    arm: str
    path: str
    solver: str
    method: str
    seed: int
    path_seed: int
    configurations: float
    ticks: int
    reachable_ticks: int
    within_reachable: float
    displacement_mean: float
    state_steps_per_tick: float
    jump_ticks: int
    base_steps_per_tick: float
    violations: int
    latency_ms_p50: float
    latency_ms_p99: float
    latency_ms_max: float
    cpu_ms_p50: Optional[float] = None  #: cmlarm's 2D ticks: the CPU time of the tick (no scheduler quanta)
    cpu_ms_p99: Optional[float] = None
