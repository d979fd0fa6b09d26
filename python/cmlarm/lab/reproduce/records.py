"""Every per-target record of the report (``records.jsonl``): coverage, factorizations (2D and 3D) and the
controller's reaches. Seeds as the package says: bases S, targets S + 1, restarts S + i, the 3D base S + 1."""

from __future__ import annotations

import functools
from typing import List, Optional, Sequence

import numpy as np

from ... import _core
from ...io.progress import progress
from ...arm.controller import FACTORIZE_METHODS, METHODS, make_controller
from ...arm.arm3d import Arm3D
from ...arm.kinematics import end_effector, lift, split
from ...records import ABSENT, Reach
from ..records import Coverage, Factorization, ReachOutcome
from ..experiments import coverage, trajectory_violations
from ..pool import CONNECT_TIMEOUT, fan_out
from ..targets import accessible_targets, arm_grid, turned, valid_attainable
from .settings import BASE_STATES, D, PAPER_TARGETS, RELAXED_THRESHOLD, SOLUTION_INITS, check_seed


def _distinct(arm, p, cfg, admissible) -> int:
    """Distinct accepted (and admissible) configurations in SOLUTION_INITS initializations (Fig. 8c/f)."""
    sols = _core.factorize_solutions(arm.codebooks, p, SOLUTION_INITS, cfg)
    return len({tuple(s.indices) for s in sols if admissible is None or admissible(s.indices)})


def _factorization_records(section: str, arm, targets: np.ndarray, main: int, seed: int,
                           base=None, show_progress: bool = False,
                           methods: Sequence[str] = FACTORIZE_METHODS) -> List[Factorization]:
    """One record per (method, target) for the resonator, Hopfield (default FactorizeConfig: the paper's
    threshold policy, 0.99 relaxed by 0.01 after 50 initializations) and the exhaustive optimum. 2D targets
    are plane points; 3D targets (x, y, z) are split into an azimuth, turned to by the base's nearest state,
    and the point (horizontal distance, height) of the arm's plane, which is factorized."""
    azimuth, plane = (np.zeros(len(targets)), targets) if base is None else split(targets)
    P = arm.encoder.encode(plane)
    admissible = arm.valid if arm.spec.constrained else None
    out = []
    for method in methods:
        for i in progress(range(len(targets)), f"{section} {method}: factorize", enabled=show_progress,
                          total=len(targets)):
            r = _core.factorize(arm.codebooks, P[i], _core.FactorizeConfig(method=method, seed=seed + i),
                                admissible=admissible)
            rec = _factorization(section, method, i, i < main, targets[i], arm, r)
            ee = end_effector(arm.lengths, rec.angles_rad) if rec.angles_rad else None  # None: none decoded
            if base is not None:
                k = int(base.nearest_node(float(azimuth[i])))
                phi = float(base.node_angles[k])
                rec.indices, rec.angles_rad = [k] + rec.indices, [phi] + rec.angles_rad
                rec.plane_target = [float(v) for v in plane[i]]
                rec.plane_displacement = None if ee is None else float(np.linalg.norm(ee - plane[i]))
                ee = None if ee is None else lift(ee, phi)
            rec.end_effector = None if ee is None else [float(v) for v in ee]
            rec.displacement = None if ee is None else float(np.linalg.norm(ee - targets[i]))
            if method != "exhaustive" and i < main:
                rec.solutions = _distinct(arm, P[i], _core.FactorizeConfig(method=method, seed=seed + i), admissible)
                relaxed = _core.FactorizeConfig(method=method, seed=seed + i, threshold=RELAXED_THRESHOLD)
                rec.relaxed = {f"solutions_{RELAXED_THRESHOLD}": _distinct(arm, P[i], relaxed, admissible)}
            if method == "exhaustive" and i < main and admissible is None:
                rec.above_099 = int(_core.exhaustive_search(arm.codebooks, P[i], 0.99, "magnitude").above_threshold)
            out.append(rec)
    return out


def _factorization(section: str, method: str, i: int, main: bool, target, arm, r) -> Factorization:
    """The record of one factorization of a plane arm (its 3D and per-target extras are added after)."""
    return Factorization(
        section=section, method=method, target_index=i, main=main, target=[float(v) for v in target],
        lengths=list(arm.lengths), indices=[int(v) for v in r.indices],
        angles_rad=[float(a) for a in arm.angles(r.indices)] if r.indices else [],
        similarity=float(r.similarity), threshold=float(r.threshold), converged=bool(r.converged),
        inits=int(r.inits), rounds=int(r.rounds), first_init=bool(r.first_init), first_round=bool(r.first_round),
        factor_similarities=[round(float(s), 6) for s in r.factor_similarities])


def _reach_records(section: str, targets: np.ndarray, seed: int, show_progress: bool = False,
                   methods: Sequence[str] = METHODS) -> List[ReachOutcome]:
    """The whole controller (factorize, plan, schedule), chained over the targets from one start."""
    out = []
    for method in methods:
        if section == "3d":
            arm3 = Arm3D("constrained", base_states=BASE_STATES, method=method, seed=seed, d=D)
            one = lambda t: arm3.reach(t)  # noqa: E731
        else:
            ctl = make_controller("paper", method=method, seed=seed, d=D)
            one = lambda t: Reach.planar(ctl, ctl.reach(t), "paper", method, seed)  # noqa: E731
        for i in progress(range(len(targets)), f"{section} {method}: reach", enabled=show_progress,
                          total=len(targets)):
            rec = one(targets[i]).to_dict()
            v = trajectory_violations(rec, rec["lengths"])
            out.append(ReachOutcome(section=section, method=method, target_index=i, target=rec["target"],
                                    lengths=rec["lengths"], indices=rec["indices"], angles_rad=rec["angles_rad"],
                                    end_effector=rec["end_effector"], displacement=rec["displacement"],
                                    success=rec["success"], status=rec["status"], steps=rec["steps"],
                                    floor_violations=v["floor"], crossing_violations=v["crossing"]))
    return out


def _coverage_record(preset: str) -> Coverage:
    rec = coverage(preset)
    arm = _core.Arm(_core.preset(preset, d=256, seed=0))
    pts = valid_attainable(arm)
    grid, _ = arm_grid(arm)
    floor_cells = {tuple(c) for c in np.floor(pts / 0.1).astype(np.int64)}
    ij = np.round(grid / 0.1).astype(np.int64)
    rec.kind, rec.paper = "coverage", ABSENT
    rec.covered_floor_rule = float(np.mean([tuple(c) in floor_cells for c in ij]))
    return rec


@functools.lru_cache(maxsize=2)
def _base(seed: int):
    """The 3D arm's base CML (seeded with S + 1), built once per process (it takes a second or two; only read)."""
    return _core.circular_cml(D, BASE_STATES, seed=seed + 1)


def record_part(kind: str, args: tuple, show_progress: bool = False) -> list:
    """One independent part of the report's records (a task of :func:`record_parts`): "coverage" (preset),
    "factorization" (section, method, targets, main, seed) or "reach" (section, method, targets, seed)."""
    if kind == "coverage":
        return [_coverage_record(*args)]
    if kind == "reach":
        section, method, targets, seed = args
        return _reach_records(section, targets, seed, show_progress, methods=[method])
    section, method, targets, main, seed = args
    arm = _core.Arm(_core.preset("paper" if section == "2d" else "constrained", d=D, seed=seed))
    base = _base(seed) if section == "3d" else None
    return _factorization_records(section, arm, targets, main, seed, base=base, show_progress=show_progress,
                                  methods=[method])


def record_parts(seed: int, targets: int, large: int) -> List[tuple]:
    """The report's records as independent parts, (kind, args) for :func:`record_part`, in the report's order:
    coverage per preset, factorizations per section and method, reaches per section and method. The targets
    are drawn here, from one generator seeded with S + 1 (the 2D set first), as the package says."""
    total = max(int(targets), int(large))
    rng = np.random.default_rng(seed + 1)
    t2 = accessible_targets(_core.Arm(_core.preset("paper", d=D, seed=seed)), total, rng)
    t3 = turned(accessible_targets(_core.Arm(_core.preset("constrained", d=D, seed=seed)), total, rng), rng)
    parts: List[tuple] = [("coverage", (p,)) for p in ("uniform29", "paper", "constrained")]
    for section, pts in (("2d", t2), ("3d", t3)):
        parts += [("factorization", (section, m, pts, int(targets), seed)) for m in FACTORIZE_METHODS]
    for section, pts in (("2d", t2), ("3d", t3)):
        parts += [("reach", (section, m, pts[:targets], seed)) for m in METHODS]
    return parts


def compute_records(seed: int = 0, targets: int = PAPER_TARGETS, large: int = 0, show_progress: bool = False,
                    workers: Optional[int] = None, scheduler: Optional[str] = None,
                    timeout: float = CONNECT_TIMEOUT) -> list:
    """Every record of the report. `targets` per paper row; `large` (>= targets, or 0) targets in all for
    the factorization records that sharpen Fig. 7 (the first `targets` of them are the paper rows'). The
    parts (:func:`record_parts`) run here one after the other, or with `workers` (a local Dask cluster) or
    `scheduler` (a running one's address) on Dask's workers: the same records in the same order."""
    seed = check_seed(seed)
    if not isinstance(targets, (int, np.integer)) or targets < 1:
        raise ValueError(f"targets: is {targets!r}; must be an integer >= 1")
    parts = record_parts(seed, targets, large)
    here = not workers and not scheduler
    done = fan_out(record_part, [(kind, args, show_progress and here) for kind, args in parts], workers, scheduler,
                   timeout, label=f"report: {len(parts)} parts", show_progress=show_progress and not here)
    return [r for part in done for r in part]
