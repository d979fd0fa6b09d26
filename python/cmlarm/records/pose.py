"""The pose record: one reach or tracking tick of a tip's position and orientation (docs/guide/pose.md)."""

from __future__ import annotations

import dataclasses
from typing import Any, Dict, List

from .base import Record


@dataclasses.dataclass
class Pose(Record):
    """One pose reach (``kind`` "reach_pose") or tick ("track_pose") as plain data. Positions in the root link's
    frame and units (metres), the orientation a quaternion (x, y, z, w), angles in radians, errors of the tip
    recomputed by the URDF's forward kinematics; ``factorized_position_error`` is the error before the
    refinement by forward kinematics (equal to ``position_error`` without it)."""

    kind: str
    robot: str
    tip: str
    method: str
    seed: int
    target_position: List[float]
    target_orientation: List[float]
    success: bool
    status: str  #: reached, beyond_tolerance, out_of_reach, blocked
    reason: str
    position: List[float]
    orientation: List[float]
    position_error: float
    orientation_error_deg: float
    factorized_position_error: float
    position_tolerance: float
    orientation_tolerance_deg: float
    joint_names: List[str]
    start_positions: List[float]
    joint_positions: List[float]
    within_limits: bool
    branch: Dict[str, int]  #: the base's plane (0, 1) and the wrist's sign (+1, -1)
    branches_tried: int
    levels: List[List[float]]  #: the plane links' angles decoded at each level, coarse first
    similarities: List[float]
    iterations: int
    refined: bool
    states: List[int]  #: each joint's CML state nearest its goal, where its plan ends
    steps: List[int]  #: each joint's CML plan's steps
    arrived: bool
    solve_s: float
    latency_s: float
    settings: Dict[str, Any]
