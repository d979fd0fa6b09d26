"""The reach record: one reach, 2D or 3D, as plain data (docs/guide/reaching.md: the reach record)."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any, Dict, List, Optional

import numpy as np

from .. import _core
from ..arm.kinematics import relative_joint_angles
from ..arm.spec import bends, spec_record
from .base import ABSENT, Record, floats, motion_fields

if TYPE_CHECKING:
    from ..arm.arm3d import BaseTurn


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
    base_order: Optional[str] = ABSENT  #: among obstacles: BaseTurn.order ("turn first", "move first", "held")
    # 3D on a general base only: the frame targets and end effectors are in; an arm from URDF adds its joints'
    # names and positions (radians, the URDF's convention: set in any URDF tool, they put the tip at end_effector)
    frame: Optional[str] = ABSENT
    joint_names: Optional[List[str]] = ABSENT
    joint_positions: Optional[List[float]] = ABSENT

    @classmethod
    def build(cls, controller: _core.Controller, result: _core.ReachResult, preset: str = "custom",
              method: Optional[str] = None, seed: Optional[int] = None, base: Optional["BaseTurn"] = None) -> "Reach":
        """The record of a ``Controller.reach``: the 2D arm's, or with `base` (:class:`cmlarm.arm.BaseTurn`) the
        3D arm's, the base first."""
        arm, f, cfg = controller.arm, result.factorization, result.config
        held = base is not None and base.order == "held"  # a 3D reach among obstacles that did not move
        fold = base.fold if base is not None and base.fold else None  # "fold first": the plane's motion began there
        indices = list(result.start if held else result.indices)
        angles = floats(arm.angles(indices))
        poses = [floats(arm.angles(c)) for c in ([result.start] if held else result.trajectory)]
        extra: Dict[str, Any] = {}
        shared = motion_fields(result, base)
        if base is not None:  # the base's state first, and each pose padded with the last of the shorter plan
            poses = played_poses(base, poses, [floats(arm.angles(c)) for c in fold] if fold else None)
            # a held reach's plane displacement is the standing arm's from the plane point (its plan was not played)
            plane_gap = (math.hypot(*(arm.end_effector(list(result.start)) - np.asarray(base.plane_target)))
                         if held else float(result.displacement))
            extra = {"plane_target": base.plane_target, "azimuth_target": base.azimuth_target,
                     "plane_displacement": plane_gap, "base_steps": base.steps, "base_states": base.states}
            if base.order != "parallel":
                extra["base_order"] = base.order

        def first(values: list, attr: str) -> list:
            return values if base is None else [getattr(base, attr)] + values

        return cls(
            preset=preset, method=method or cfg.factorize.method, seed=int(cfg.factorize.seed if seed is None else seed),
            start=first(list(fold[0] if fold else result.start), "start"), indices=first(indices, "index"),
            angles_rad=first(angles, "azimuth"),
            joint_rad=first(floats(relative_joint_angles(np.subtract(angles, bends(arm.spec)))), "azimuth"),
            similarity=float(f.similarity), threshold=float(f.threshold),
            threshold_start=float(result.threshold_start), threshold_floor=float(result.threshold_floor),
            inits=int(f.inits), iterations=int(f.iterations), attempts=int(result.attempts), steps=len(poses) - 1,
            schedule="held" if held else result.schedule, trajectory_rad=poses, lengths=floats(result.lengths),
            tolerance=float(cfg.tolerance if base is None or base.tolerance is None else base.tolerance), settings={**cfg.to_dict(), "arm": spec_record(arm.spec), **_scene(controller)},
            **shared, **extra)

    @classmethod
    def planar(cls, controller: _core.Controller, result: _core.ReachResult, preset: str = "custom",
               method: Optional[str] = None, seed: Optional[int] = None) -> "Reach":
        """The record of a 2D ``Controller.reach``."""
        return cls.build(controller, result, preset, method, seed)


def played_poses(base: "BaseTurn", poses: List[List[float]], fold: Optional[List[List[float]]] = None) -> List[List[float]]:
    """A 3D motion's poses, the base's angle first, in the order it was played (``base.order``): the turn then
    the plane's poses, the plane's then the turn, the fold's poses (`fold`, from the start), the turn and the
    plane's (from the folded pose), or both at once, the shorter plan padded with its last."""
    if base.order == "fold first":
        return [[base.path[0]] + q for q in fold] + [[phi] + fold[-1] for phi in base.path[1:]] + \
            [[base.path[-1]] + q for q in poses[1:]]
    if base.order == "turn first":
        return [[phi] + poses[0] for phi in base.path] + [[base.path[-1]] + q for q in poses[1:]]
    if base.order == "move first":
        return [[base.path[0]] + q for q in poses] + [[phi] + poses[-1] for phi in base.path[1:]]
    pad = lambda seq, i: seq[min(i, len(seq) - 1)]  # noqa: E731
    return [[pad(base.path, i)] + pad(poses, i) for i in range(max(len(base.path), len(poses)))]  # parallel, held


def _scene(controller) -> Dict[str, Any]:
    """{"scene": the controller's obstacles (cmlarm.scenes.planar's file shape)} when it has any, else {}."""
    from ..scenes.planar import scene_to_dict

    scene = controller.scene
    return {"scene": scene_to_dict(scene)} if scene.obstacles else {}
