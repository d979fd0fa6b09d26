"""Experiments on the arm: its workspace (coverage, Fig. 6) and reaching with every preset, checked at every
pose by an analytic check independent of the C++ code that plans."""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ... import _core
from ...io.progress import progress
from ...arm.controller import make_controller
from ...arm.kinematics import below_floor, joint_positions, plane_angles, self_crossing
from ..records import Coverage, ReachEvaluation
from ...records import Reach
from ...arm.spec import SPEC_DEFAULTS, preset_record
from ..targets import arm_grid, draw, valid_attainable

#: The paper's Fig. 6 figures.
PAPER_COVERAGE = {"uniform29": {"points": 24389, "coverage": 0.745}, "paper": {"points": 12673, "coverage": 0.988},
                  "constrained": {"coverage": 0.994}}


def coverage(preset: str, d: int = 256, seed: int = 0, cell: float = 0.1, plot: Optional[str] = None,
             metadata: Optional[dict] = None) -> Coverage:
    """Fig. 6: attainable end-effector points and the share of grid cells they cover.

    Cell rule: the grid points are (i, j) * cell with |(i, j)| * cell < reach (the sum of the
    lengths; for the constrained arm also i, j >= 0, the first quadrant); the cell of a grid point is the
    square of side `cell` centred on it; a cell is covered when at least one attainable point (of a
    configuration that respects the arm's limits) falls in it. Coverage = covered / grid points."""
    arm = _core.Arm(_core.preset(preset, d=d, seed=seed))
    pts = valid_attainable(arm)
    grid, acc = arm_grid(arm, cell=cell)
    distinct = len({tuple(c) for c in np.round(pts, 9)})
    if plot:
        from ..plots import plot_coverage

        plot_coverage(pts, grid, acc, cell, f"{preset}: coverage of 0.1 x 0.1 cells", plot, metadata)
    return Coverage(preset=preset, configurations=int(len(arm.attainable())), valid_configurations=int(len(pts)),
                    distinct_points=distinct, grid_points=int(len(grid)), covered=int(len(acc)),
                    coverage=len(acc) / len(grid), cell=cell, paper=PAPER_COVERAGE.get(preset))


def trajectory_violations(record: dict, lengths: Sequence[float]) -> dict:
    """Independent analytic check of a reach record: floor contacts and self-crossings at every step."""
    traj = plane_angles(record["trajectory_rad"], len(record["target"]))
    floor = crossing = 0
    for angles in traj:
        j = joint_positions(lengths, angles)
        floor += below_floor(j)
        rel = np.diff(angles)
        folded = np.any(np.abs(np.abs((rel + np.pi) % (2 * np.pi) - np.pi) - np.pi) < 1e-9)
        crossing += bool(self_crossing(j) or folded)
    return {"floor": int(floor), "crossing": int(crossing), "steps": int(len(traj))}


def reach_evaluation(preset: str, targets: int = 1000, method: str = "resonator", d: int = SPEC_DEFAULTS.d, seed: int = 0,
                     target_seed: int = 1, show_progress: bool = False, keep_records: bool = False,
                     aim: Optional[float] = None) -> ReachEvaluation:
    """Reach `targets` random accessible grid points (cells holding a valid attainable point), chained
    from one controller: share within 0.1, displacement, and the independent check of every step."""
    ctl = make_controller(preset, method=method, seed=seed, d=d, aim=aim)
    lengths = preset_record(preset)["lengths"]
    _, acc = arm_grid(ctl.arm)
    pts = draw(acc, targets, np.random.default_rng(target_seed))
    recs, disp, inits, ok, floor, crossing, statuses = [], [], [], 0, 0, 0, {}
    for t in progress(list(pts), f"{preset}/{method}", enabled=show_progress):
        rec = Reach.planar(ctl, ctl.reach(t), preset, method, seed).to_dict()
        inits.append(rec["inits"])
        v = trajectory_violations(rec, lengths)
        floor += v["floor"]
        crossing += v["crossing"]
        ok += rec["success"]
        disp.append(rec["displacement"])
        statuses[rec["status"]] = statuses.get(rec["status"], 0) + 1
        if keep_records:
            recs.append(rec)
    disp = np.array(disp)
    constrained = ctl.arm.spec.constrained
    out = ReachEvaluation(preset=preset, method=method, d=d, seed=seed, aim=ctl.config.aim,
                          inits_mean=float(np.mean(inits)), target_seed=target_seed, targets=targets,
                          accessible_grid_points=int(len(acc)), within_01=float(np.mean(disp <= 0.1)),
                          success=ok / targets, displacement_mean=float(disp.mean()), displacement_std=float(disp.std()),
                          floor_violations=floor if constrained else None,
                          crossing_violations=crossing if constrained else None, statuses=statuses)
    if keep_records:
        out.records = recs
    return out
