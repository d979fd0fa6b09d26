"""Scoring, independent of every solver: displacement by :mod:`cmlarm.arm.kinematics`, the arm's limits (joint
ranges, floor, self-crossing) by the same analytic check, continuous solutions scored as they are and
snapped to the discrete arm's nearest states, the path from the start, and the geometric optimum."""

from __future__ import annotations

from typing import List, Optional, Sequence

import numpy as np

from ...arm.controller import REACH_DEFAULTS
from ...arm.kinematics import below_floor, joint_positions, lift, relative_joint_angles, self_crossing, split
from ..records import Score
from .cases import EXHAUSTIVE_LIMIT, Case, nearest_base, plane_of, snap_indices, wrap
from .solve import Solve

#: Success: within the controller's default tolerance (and, on constrained arms, a valid pose).
TOLERANCE = REACH_DEFAULTS.tolerance
#: Interpolated poses of a straight joint-space move (the IK solvers' path).
PATH_POSES = 41


def forward(case: Case, angles: Sequence[float]) -> np.ndarray:
    """The end effector of a pose (3D: base azimuth first)."""
    plane = joint_positions(case.lengths, plane_of(case, angles))[-1]
    return plane if case.dims == 2 else lift(plane, angles[0])


def target_plane(case: Case, target) -> tuple:
    """(azimuth, plane point) of a 3D target; (None, target) in 2D."""
    t = np.asarray(target, float)
    if case.dims == 2:
        return None, t
    azimuth, plane = split(t)
    return azimuth, np.array(plane)


def violation(case: Case, angles: Sequence[float]) -> str:
    """"" when the pose respects the arm's limits, else what it breaks (ranges, floor, crossing)."""
    if not case.constrained:
        return ""
    a = plane_of(case, angles)
    for k, r in enumerate(case.ranges):
        if r is not None and (a[k] - r[0]) % (2 * np.pi) > (r[1] - r[0]) + 1e-9:
            return f"segment {k} outside its range"
    j = joint_positions(case.lengths, a)
    if below_floor(j):
        return "floor"
    if self_crossing(j):
        return "self-crossing"
    return ""


def snap(case: Case, angles: Sequence[float]) -> List[float]:
    """The nearest state of each segment (circular distance; a linear segment's states cover only its
    range, so this also clamps), and the base's nearest state on the 3D arm."""
    out = [nearest_base(case, angles[0])] if case.dims == 3 else []
    return out + [float(nodes[i]) for nodes, i in zip(case.node_angles, snap_indices(case, angles))]


def motor_joints(case: Case, angles: Sequence[float]) -> np.ndarray:
    """Motor (relative) joint angles: the base azimuth, then a_0, a_k - a_(k-1)."""
    rel = relative_joint_angles(plane_of(case, angles))
    return np.concatenate([[angles[0]], rel]) if case.dims == 3 else rel


def absolute(case: Case, joints: np.ndarray) -> List[float]:
    """Motor joints (3D: base yaw, then pitches with positive = up; 2D: relative angles) to absolute angles."""
    plane = np.cumsum(joints[1:] if case.dims == 3 else joints)
    return ([float(joints[0])] if case.dims == 3 else []) + [float(v) for v in plane]


def straight_path(case: Case, start: Sequence[float], goal: Sequence[float], poses: int = PATH_POSES) -> List[List[float]]:
    """A straight move in motor-joint space, each joint the short way round."""
    q0 = motor_joints(case, start)
    dq = wrap(motor_joints(case, goal) - q0)
    return [absolute(case, q0 + s * dq) for s in np.linspace(0.0, 1.0, poses)]


def path_metrics(case: Case, path: List[List[float]]) -> dict:
    """Joint-space length (sum of absolute motor-angle changes), end-effector path length, and the poses
    of the path that break the arm's limits."""
    q = np.array([motor_joints(case, p) for p in path])
    ee = np.array([forward(case, p) for p in path])
    return {"joint_path": float(np.sum(np.abs(wrap(np.diff(q, axis=0))))) if len(q) > 1 else 0.0,
            "ee_path": float(np.sum(np.linalg.norm(np.diff(ee, axis=0), axis=1))) if len(ee) > 1 else 0.0,
            "path_violations": int(sum(bool(violation(case, p)) for p in path))}


def score(case: Case, target: np.ndarray, solve: Solve, start: Sequence[float], optimum: Optional[float]) -> Score:
    """The score of one solve: as returned, and snapped to the arm's states (continuous solvers)."""
    claim = dict(time_s=solve.time_s, claimed=bool(solve.claimed), note=solve.note, discrete=solve.discrete)
    if solve.angles is None:
        return Score(**claim)
    angles = [float(a) for a in solve.angles]
    disp = float(np.linalg.norm(forward(case, angles) - target))
    valid = not violation(case, angles)
    snapped = angles if solve.discrete else snap(case, angles)
    s_disp = float(np.linalg.norm(forward(case, snapped) - target))
    s_valid = not violation(case, snapped)
    path = solve.trajectory if solve.trajectory is not None else straight_path(case, start, angles)
    return Score(**claim, angles=angles, displacement=disp, valid=valid, success=bool(valid and disp <= TOLERANCE),
                 snapped_angles=snapped, snapped_displacement=s_disp, snapped_valid=s_valid,
                 snapped_success=bool(s_valid and s_disp <= TOLERANCE),
                 within_optimum=None if optimum is None else bool(valid and disp <= optimum + 0.01),
                 snapped_within_optimum=None if optimum is None else bool(s_valid and s_disp <= optimum + 0.01),
                 **path_metrics(case, path))


def geometric_optimum(case: Case, targets: np.ndarray) -> Optional[np.ndarray]:
    """Per target, the smallest displacement over every (valid) discrete configuration, the base at its
    nearest state on the 3D arm; None above EXHAUSTIVE_LIMIT configurations."""
    if case.configurations > EXHAUSTIVE_LIMIT:
        return None
    pts = case.arm.attainable()
    if case.constrained:
        pts = pts[case.arm.valid_mask()]
    out = []
    for t in targets:
        if case.dims == 3:
            p3 = lift(pts, nearest_base(case, split(t)[0]))
            out.append(float(np.min(np.linalg.norm(p3 - t, axis=1))))
        else:
            out.append(float(np.min(np.linalg.norm(pts - t, axis=1))))
    return np.array(out)
