"""A URDF arm that reaches and tracks full poses (:class:`PoseArm`): the pose's factorization
(:mod:`cmlarm.robots.pose_solver`), then each joint's CML planning from where it stands to its goal state."""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Optional, Sequence

import numpy as np

from .. import _core
from ..arm.kinematics import matrix_quaternion, quaternion_matrix, rotation_angle, rpy_matrix
from ..records.pose import Pose
from .pose_solver import PoseSolver, check_wrist
from .urdf import read_chain
from .urdf_arm import _real

#: The pose tolerance unless told: 1 mm and 0.5 degrees.
POSITION_TOLERANCE, ORIENTATION_TOLERANCE_DEG = 0.001, 0.5


def orientation_matrix(orientation) -> np.ndarray:
    """A rotation matrix from a quaternion (x, y, z, w), or a 3 x 3 rotation matrix (checked: orthonormal, det +1)."""
    a = np.asarray(orientation, dtype=float) if not isinstance(orientation, str) else None
    if a is not None and a.shape == (3, 3):
        if not (np.all(np.isfinite(a)) and np.allclose(a.T @ a, np.eye(3), atol=1e-6) and np.linalg.det(a) > 0):
            raise ValueError("orientation: a 3 x 3 matrix must be a rotation (orthonormal, determinant +1)")
        return a
    return quaternion_matrix(orientation)


class PoseArm:
    """A URDF arm that reaches poses (docs/guide/pose.md). Built by :func:`pose_arm` (or :func:`cmlarm.robot` for a
    pose model): `chain` the chain to the tool, `solver` its pose's factorization (:class:`PoseSolver` for the UR
    family, :class:`cmlarm.robots.pose_seven.SevenSolver` for the Panda's), which also holds the joints' CMLs."""

    def __init__(self, chain, solver, name: str, tolerance: float = POSITION_TOLERANCE,
                 angle_tolerance: float = ORIENTATION_TOLERANCE_DEG, start: Optional[Sequence[float]] = None):
        self.chain, self.solver, self.preset = chain, solver, name
        self.tolerance = _real("tolerance", tolerance)
        self.angle_tolerance = _real("angle_tolerance", angle_tolerance)
        if not (self.tolerance > 0 and self.angle_tolerance > 0):
            raise ValueError(f"tolerance: {tolerance!r} m and angle_tolerance {angle_tolerance!r} degrees must be > 0")
        self.joint_names = list(self.solver.names)
        self._plan = _core.PlanConfig(max_steps=max(_core.PlanConfig().max_steps,
                                                    *(2 * len(c.node_angles) for c in solver.cmls)))
        zero = [min(max(0.0, lo), hi) for lo, hi in solver._limits]
        self._start = self._check_q(start if start is not None else zero, "start")
        self.reset()

    # -- state -----------------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the start configuration."""
        self.q = self._start.copy()
        self.nodes = self.solver.nodes_of(self.q)

    def _check_q(self, q, name: str) -> np.ndarray:
        try:
            v = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: must be {len(self.joint_names)} joint positions, got {q!r}") from None
        if v.shape != (len(self.joint_names),) or not np.all(np.isfinite(v)):
            raise ValueError(f"{name}: must be {len(self.joint_names)} finite joint positions "
                             f"({', '.join(self.joint_names)}), got {q!r}")
        if not self.solver.within_limits(v):
            bad = [n for n, x, (lo, hi) in zip(self.joint_names, v, self.solver._limits) if not lo - 1e-9 <= x <= hi + 1e-9]
            raise ValueError(f"{name}: joint '{bad[0]}' is outside its limits")
        return v

    def fk(self, q: Optional[Sequence[float]] = None):
        """(position, quaternion (x, y, z, w)) of the tip at joint positions q (default: where the arm stands), by
        the URDF's forward kinematics."""
        t = self.solver.fk(self.q if q is None else q)
        return [float(v) for v in t[:3, 3]], matrix_quaternion(t[:3, :3])

    # -- reaching ---------------------------------------------------------------------------------------------
    def reach_pose(self, position, orientation, branches: str = "nearest", deadline: Optional[float] = None) -> Pose:
        """Reach a pose: position (3,) and orientation (a quaternion (x, y, z, w), or a 3 x 3 rotation; for roll,
        pitch, yaw use :func:`cmlarm.arm.kinematics.rpy_matrix`). `branches` "nearest": the branches from the
        nearest to the current configuration, the first within the tolerance taken; "all": every branch, the
        one within the tolerance that changes the joints least. A pose no configuration reaches is
        ``out_of_reach`` with the nearest pose found."""
        return self._pose("reach_pose", position, orientation, branches, deadline)

    def track_pose(self, position, orientation, deadline: Optional[float] = None) -> Pose:
        """One tick of a pose path: warm (from the current configuration and states), local (the nearest branch
        first, the next only when it misses), and within `deadline` seconds (checked between the factorizations'
        levels: the best found so far, flagged in ``reason``)."""
        return self._pose("track_pose", position, orientation, "nearest", deadline)

    def reach_rpy(self, position, rpy: Sequence[float], **kw) -> Pose:
        """:meth:`reach_pose` with roll, pitch, yaw (radians; about the fixed x, y, z axes, a URDF's rpy)."""
        return self.reach_pose(position, rpy_matrix(_rpy(rpy)), **kw)

    def _pose(self, kind: str, position, orientation, branches: str, deadline: Optional[float]) -> Pose:
        started = time.perf_counter()
        p = _target(position)
        r = orientation_matrix(orientation)
        if branches not in ("nearest", "all"):
            raise ValueError(f"branches: is {branches!r}; nearest or all")
        if deadline is not None and not (isinstance(deadline, (int, float)) and not isinstance(deadline, bool)
                                         and 0 < deadline <= 1e6):
            raise ValueError(f"deadline: is {deadline!r}; a budget in seconds, > 0 and at most 1e6")
        until = started + deadline if deadline is not None else math.inf
        best, tried = None, 0
        for sol in self.solver.candidates(p, r, self.q, self.nodes, until, warm=kind == "track_pose"):
            tried += 1
            if best is None or self._better(sol, best):
                best = sol
            if branches == "nearest" and self._within(best) or time.perf_counter() > until:
                break
        solve_s = time.perf_counter() - started
        return self._move(kind, p, r, best, tried, solve_s, started)

    def _within(self, s) -> bool:
        return (s.within_limits and s.position_error <= self.tolerance
                and math.degrees(s.orientation_error) <= self.angle_tolerance)

    def _change(self, s) -> float:
        return float(np.max(np.abs(s.q - self.q)))

    def _better(self, a, b) -> bool:
        """Is solution a better than b: within the joints' limits first, then within the tolerance, then the least
        change; else the nearer pose."""
        if a.within_limits != b.within_limits:
            return a.within_limits
        wa, wb = self._within(a), self._within(b)
        if wa != wb:
            return wa
        if wa:
            return self._change(a) < self._change(b)
        return (a.position_error / self.tolerance + math.degrees(a.orientation_error) / self.angle_tolerance
                < b.position_error / self.tolerance + math.degrees(b.orientation_error) / self.angle_tolerance)

    def _move(self, kind: str, p, r, s, tried: int, solve_s: float, started: float) -> Pose:
        """Plans every joint's CML to its goal state, moves the arm there (the last, within-state step to the
        solved positions) and writes the record."""
        outside = None
        if not s.within_limits:  # no admissible configuration: the arm stays where it stands, and says why
            outside = next(n for n, v, (lo, hi) in zip(self.joint_names, s.q, self.solver._limits)
                           if not lo - 1e-9 <= float(v) <= hi + 1e-9)
            tip = self.solver.fk(self.q)
            s = dataclasses.replace(s, q=self.q.copy(), position_error=float(np.linalg.norm(tip[:3, 3] - p)),
                                    orientation_error=rotation_angle(tip[:3, :3], r), within_limits=True)
        goal = self.solver.nodes_of(s.q)
        plans = [c.plan(a, b, self._plan) for c, a, b in zip(self.solver.cmls, self.nodes, goal)]
        arrived = all(pl.arrived for pl in plans)
        start_q = self.q.copy()
        ok = self._within(s) and outside is None
        if outside is not None:
            status, reason = "blocked", (f"the configurations found for the pose put joint '{outside}' (at least) outside "
                                         "its limits; nothing moved")
        elif not s.reachable:
            status, reason = "out_of_reach", f"no configuration found reaches the pose: {s.why} (the nearest pose found)"
        elif not arrived:
            status, ok = "blocked", False
            reason = "a joint's CML did not arrive: " + "; ".join(pl.reason for pl in plans if not pl.arrived)
        elif ok:
            status, reason = "reached", (f"the tip is {s.position_error:.3g} m and {math.degrees(s.orientation_error):.3g} "
                                         "degrees from the pose")
        else:
            status, reason = "beyond_tolerance", (f"the tip is {s.position_error:.3g} m and "
                                                  f"{math.degrees(s.orientation_error):.3g} degrees from the pose, beyond "
                                                  f"{self.tolerance:g} m and {self.angle_tolerance:g} degrees")
        if s.deadline_hit:
            reason += "; the deadline ended the factorization's levels"
        if status in ("reached", "beyond_tolerance", "out_of_reach") and s.within_limits and arrived:
            self.q, self.nodes = s.q.copy(), goal
        pos, quat = self.fk(s.q)
        return Pose(kind=kind, robot=self.preset, tip=self.chain.tip, method=self.solver.method, seed=int(self.solver.seed),
                    target_position=[float(v) for v in p], target_orientation=matrix_quaternion(r), success=bool(ok),
                    status=status, reason=reason, position=pos, orientation=quat, position_error=s.position_error,
                    orientation_error_deg=math.degrees(s.orientation_error),
                    factorized_position_error=s.factorized_error, position_tolerance=self.tolerance,
                    orientation_tolerance_deg=self.angle_tolerance, joint_names=list(self.joint_names),
                    start_positions=[float(v) for v in start_q], joint_positions=[float(v) for v in s.q],
                    within_limits=bool(s.within_limits), branch=dict(s.branch),
                    branches_tried=tried, levels=s.levels, similarities=s.similarities, iterations=s.iterations,
                    refined=self.solver.refine, states=[int(v) for v in goal], steps=[int(pl.steps) for pl in plans],
                    arrived=bool(arrived), solve_s=solve_s, latency_s=time.perf_counter() - started,
                    settings=self.solver.settings())


def _target(position) -> np.ndarray:
    try:
        t = np.asarray(position, float)
    except (TypeError, ValueError):
        raise ValueError(f"target: must be three finite coordinates, got {position!r}") from None
    if t.shape != (3,) or not np.all(np.isfinite(t)) or np.max(np.abs(t)) > _core.MAX_TARGET_DISTANCE:
        raise ValueError(f"target: must be three finite coordinates (at most 1e300), got {position!r}")
    return t


def _rpy(rpy) -> list:
    try:
        v = [float(x) for x in rpy]
    except (TypeError, ValueError):
        raise ValueError(f"rpy: must be roll, pitch, yaw (three finite numbers, radians), got {rpy!r}") from None
    if len(v) != 3 or not all(math.isfinite(x) for x in v):
        raise ValueError(f"rpy: must be roll, pitch, yaw (three finite numbers, radians), got {rpy!r}")
    return v


#: The keywords pose_arm passes on to the wrist centre's from_urdf arm.
WRIST_CENTRE_SETTINGS = frozenset({"states", "base_states", "d", "seed", "method", "spacing", "ranges", "bandwidth",
                                   "polish"})


def pose_arm(path, tip: str, wrist_centre: Optional[str] = None, name: str = "custom", wrist_states: int = 256,
             tolerance: float = POSITION_TOLERANCE, angle_tolerance: float = ORIENTATION_TOLERANCE_DEG,
             levels: int = 3, refine: bool = True, start=None, **settings) -> PoseArm:
    """A :class:`PoseArm` on the chain of a URDF from its root to the link `tip` (the tool), of the UR family
    (:mod:`cmlarm.robots.pose_solver`: a base, parallel plane joints, a wrist of two joints meeting at the origin
    of the link `wrist_centre`, by default the last joint's child). Other keywords build the wrist centre's
    :func:`cmlarm.from_urdf` arm (states, base_states, d, seed, method, ...)."""
    from .urdf_arm import from_urdf

    for k in settings:
        if k not in WRIST_CENTRE_SETTINGS:
            own = WRIST_CENTRE_SETTINGS | {"levels", "refine", "wrist_states", "tolerance", "angle_tolerance", "start",
                                           "wrist_centre"}
            raise ValueError(f"{k}: is not a setting of a pose arm ({', '.join(sorted(own))})")
    chain = read_chain(path, tip)
    moving = chain.movable
    if len(moving) < 5:
        names = ", ".join(j.name for j in moving) or "none"
        raise ValueError(f"urdf: {chain.path}: the chain to '{tip}' has {len(moving)} moving joints ({names}); a pose "
                         "needs a base, two or more plane joints and two wrist joints: the tool cannot be turned "
                         "about every axis" + (" (the wrist's are missing)" if len(moving) >= 3 else ""))
    w5, w6 = moving[-2], moving[-1]
    centre = wrist_centre or w6.child
    lock = {w5.name: 0.0, w6.name: 0.0}
    for j in (w5, w6):
        if not j.lower <= 0.0 <= j.upper:
            lock[j.name] = min(max(0.0, j.lower), j.upper)
    arm = from_urdf(path, centre, lock=lock, **settings)
    if [j.name for j in moving[:-2]] != arm.urdf.joint_names:
        raise ValueError(f"urdf: {chain.path}: the chain to '{tip}' must pass through '{centre}' after the arm's "
                         "joints and before the wrist's two")
    check_wrist(chain, [j.name for j in moving], arm.urdf.joint_names[1], sum(s.length for s in arm.urdf.spec.segments))
    solver = PoseSolver(chain, arm, levels=levels, refine=refine, wrist_states=wrist_states)
    return PoseArm(chain, solver, name, tolerance=tolerance, angle_tolerance=angle_tolerance, start=start)


def seven_arm(path, tip: str, name: str = "custom", tolerance: float = POSITION_TOLERANCE,
              angle_tolerance: float = ORIENTATION_TOLERANCE_DEG, start=None, **settings) -> PoseArm:
    """A :class:`PoseArm` on the 7-joint chain of a URDF from its root to the link `tip`, of the Panda's family
    (:mod:`cmlarm.robots.pose_seven`); keywords: states (the elbow's links'), d, seed, method, q7_states,
    joint_states, levels, refine."""
    from .pose_seven import SevenSolver

    allowed = {"states", "d", "seed", "method", "q7_states", "joint_states", "levels", "refine"}
    for k in settings:
        if k not in allowed:
            raise ValueError(f"{k}: is not a setting of a 7-joint pose arm ({', '.join(sorted(allowed))})")
    chain = read_chain(path, tip)
    return PoseArm(chain, SevenSolver(chain, **settings), name, tolerance=tolerance, angle_tolerance=angle_tolerance,
                   start=start)
