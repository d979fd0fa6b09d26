"""The tracking tick's record: one ``Controller.track`` (or ``Arm3D.track``) as plain data, one JSON line
per tick of ``cmlarm track`` (docs/guide/tracking.md)."""

from __future__ import annotations

import array
import dataclasses
import math
from typing import TYPE_CHECKING, Any, Dict, Iterable, List, Optional

import numpy as np

from .. import _core
from .base import ABSENT, Record, floats, motion_fields
from .reach import _scene, played_poses

if TYPE_CHECKING:
    from ..arm.arm3d import BaseTurn


@dataclasses.dataclass
class Track(Record):
    """One tick. A 3D record lists the base first in ``start``, ``indices``, ``angles_rad`` and each pose;
    its ``state_steps`` and ``max_jump`` count the base's steps too."""

    tick: int
    target: List[float]
    status: str  #: the string form of ReachStatus
    success: bool
    reason: str
    aim: List[float]  #: the point tracked (in 3D, in the arm's plane)
    used_nearest: bool
    search: str  #: "local", "global", "nearest" (nothing within the tolerance) or "none" (blocked)
    radius: int
    candidates: int
    inits: int
    budget_exhausted: bool
    start: List[int]
    indices: List[int]
    angles_rad: List[float]
    end_effector: List[float]
    displacement: float
    state_steps: int
    max_jump: int
    steps: int
    schedule: str  #: how the plans were played (TrackResult.schedule; 3D: the plane's), "" when nothing moved
    similarity: float
    threshold: float
    tolerance: float
    latency_s: float
    cpu_s: float  #: the tick's CPU time (the controller's; 3D: the plane tick's)
    trajectory_rad: List[List[float]]
    # 3D only (ABSENT in 2D: left out of the record)
    plane_target: Optional[List[float]] = ABSENT
    azimuth_target: Optional[float] = ABSENT
    plane_displacement: Optional[float] = ABSENT
    base_steps: Optional[int] = ABSENT
    base_states: Optional[int] = ABSENT
    base_order: Optional[str] = ABSENT  #: among obstacles: BaseTurn.order ("turn first", "move first", "held")
    #: among obstacles: {"scene": the obstacles, cmlarm.scenes.planar's file shape}
    settings: Optional[Dict[str, Any]] = ABSENT
    # 3D on a general base only, as in a Reach record: the frame; an arm from URDF its joints' names and positions
    frame: Optional[str] = ABSENT
    joint_names: Optional[List[str]] = ABSENT
    joint_positions: Optional[List[float]] = ABSENT

    @classmethod
    def build(cls, controller: _core.Controller, result: _core.TrackResult, base: Optional["BaseTurn"] = None,
              latency_s: Optional[float] = None) -> "Track":
        """The record of a ``Controller.track``: the 2D arm's, or with `base` the 3D arm's, the base first.
        `latency_s` (3D: the whole tick's) replaces the controller's own."""
        arm = controller.arm
        poses = [floats(arm.angles(c)) for c in result.trajectory]
        steps, jump, extra = int(result.state_steps), int(result.max_jump), dict(_scene(controller))
        extra = {"settings": extra} if extra else {}
        start, indices, angles = list(result.start), list(result.indices), floats(arm.angles(result.indices))
        plane_gap = float(result.displacement)
        if base is not None:
            held = base.order == "held"  # a 3D tick among obstacles that did not move
            if held:
                poses, indices, angles, steps, jump = poses[:1], list(start), floats(arm.angles(start)), 0, 0
                plane_gap = math.hypot(*(arm.end_effector(start) - np.asarray(base.plane_target)))
            fold = None
            if base.fold:  # "fold first": the fold's single-state moves count too, and the tick began where it did
                moves = np.abs(np.diff(np.asarray(base.fold), axis=0)) > 0
                steps, jump, start = steps + int(moves.sum()), max(jump, int(moves.sum(axis=0).max())), list(base.fold[0])
                fold = [floats(arm.angles(c)) for c in base.fold]
            poses = played_poses(base, poses, fold)
            start, indices, angles = [base.start] + start, [base.index] + indices, [base.azimuth] + angles
            steps, jump = steps + base.steps, max(jump, base.steps)
            extra = {"plane_target": base.plane_target, "azimuth_target": base.azimuth_target,
                     "plane_displacement": plane_gap, "base_steps": base.steps, "base_states": base.states}
            if base.order != "parallel":
                extra["base_order"] = base.order
        return cls(tick=int(result.tick), search=result.search, radius=int(result.radius), candidates=int(result.candidates),
                   inits=int(result.inits), budget_exhausted=bool(result.budget_exhausted), start=start,
                   indices=indices, angles_rad=angles, state_steps=steps, max_jump=jump, steps=len(poses) - 1,
                   schedule="" if base is not None and base.order == "held" else str(result.schedule),
                   similarity=float(result.similarity), threshold=float(result.threshold),
                   tolerance=float(controller.config.tolerance),
                   latency_s=float(result.latency_s if latency_s is None else latency_s), cpu_s=float(result.cpu_s),
                   trajectory_rad=poses,
                   **motion_fields(result, base), **extra)


class TrackFigures:
    """The figures of a followed path gathered tick by tick (:meth:`add`), so that a long path's records need
    not be kept: some 30 bytes a tick."""

    def __init__(self) -> None:
        self._disp, self._tol, self._lat = array.array("d"), array.array("d"), array.array("d")
        self._steps = array.array("q")
        self.reached = self.jumps = 0
        self.search: Dict[str, int] = {}

    def add(self, r: Track) -> None:
        self._disp.append(r.displacement)
        self._tol.append(r.tolerance)
        self._lat.append(r.latency_s)
        self._steps.append(r.state_steps)
        self.reached += bool(r.success)
        self.jumps += r.max_jump > 2
        self.search[r.search] = self.search.get(r.search, 0) + 1

    def figures(self) -> dict:
        """Ticks, share within the tolerance, mean displacement, state steps per tick, ticks with a jump of more
        than 2 states, latency p50 / p99 / max (ms), how ticks were found."""
        disp, lat = np.frombuffer(self._disp), np.frombuffer(self._lat) * 1e3
        return {"ticks": len(disp), "reached": int(self.reached),
                "within_tolerance": float(np.mean(disp <= np.frombuffer(self._tol))),
                "displacement_mean": float(disp.mean()),
                "state_steps_per_tick": float(np.mean(np.frombuffer(self._steps, dtype=np.int64))),
                "jump_ticks": int(self.jumps), "latency_ms_p50": float(np.median(lat)),
                "latency_ms_p99": float(np.percentile(lat, 99)), "latency_ms_max": float(lat.max()),
                "search": dict(self.search)}


def summary(records: Iterable[Track]) -> dict:
    """The figures of a followed path (:meth:`TrackFigures.figures`)."""
    figures = TrackFigures()
    for r in records:
        figures.add(r)
    return figures.figures()
