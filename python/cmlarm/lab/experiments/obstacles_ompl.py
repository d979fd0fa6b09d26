"""The planner baseline of the obstacles experiment: OMPL's RRTConnect over a controller's joint space (planar
and 3D), its states checked by the controller's own capsule test and limits, seeded."""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np

from ... import _core
from ...arm import kinematics

#: OMPL's RRTConnect's time per target (seconds), and the arms it runs on (the planar ones; ompl_reach).
OMPL_SECONDS = 1.0


def require_ompl():
    """OMPL's Python modules, or MissingPackage naming the wheel."""
    from ...io.packages import MissingPackage

    try:
        from ompl import base, geometric, util
    except ImportError:
        raise MissingPackage("ompl: the planner baseline needs OMPL's wheel, which is not installed: "
                             "pip install 'cmlarm[planners]'") from None
    util.setLogLevel(util.LOG_NONE)
    return base, geometric


def seed_ompl(seed: int) -> int:
    """Seeds OMPL's random numbers (every planner's generator draws its seed from this one), and returns the seed
    in effect: OMPL takes a seed only before its first sample in a process, so a process that planned before
    keeps its first seed (the records say which: ``ompl["seed"]``)."""
    require_ompl()
    from ompl import util

    util.RNG.setSeed(max(1, int(seed)))  # OMPL refuses 0
    return int(util.RNG.getSeed())


def _ompl_space(ob, arm, space=None):
    """The arm's joint space for OMPL: each segment's absolute angle, an SO(2) for a ring segment, its range (the
    states' span) as a bounded interval for a linear one; compound, so that distances are the angles' L1 (added
    to `space` when given). The space, each segment's value reader, and the sum of the subspaces' extents."""
    space = ob.CompoundStateSpace() if space is None else space
    extent = 0.0
    readers = []
    for seg in arm.spec.segments:
        if seg.ring:
            space.addSubspace(ob.SO2StateSpace(), 1.0)
            extent += math.pi
            readers.append(lambda s: s.value)
        else:
            sub = ob.RealVectorStateSpace(1)
            bounds = ob.RealVectorBounds(1)
            bounds.setLow(seg.start)
            bounds.setHigh(seg.start + seg.span)
            sub.setBounds(bounds)
            space.addSubspace(sub, 1.0)
            extent += seg.span
            readers.append(lambda s: s[0])
    return space, readers, extent


def _limits_ok(arm, angles: np.ndarray, joints: np.ndarray) -> bool:
    """The arm's limits for continuous angles, checked here apart from the C++ arm: every joint within its range,
    and for the constrained arm, no joint below the floor, no segment folded back onto the one before and no two
    segments crossing."""
    rel = kinematics.relative_joint_angles(angles - np.array([s.bend for s in arm.spec.segments]))
    for seg, r in zip(arm.spec.segments, rel):
        if seg.joint_span < 2 * math.pi:
            off = math.remainder(r - (seg.joint_start + seg.joint_span / 2), 2 * math.pi)
            if abs(off) > seg.joint_span / 2 + 1e-9:
                return False
    if not arm.spec.constrained:
        return True
    folded = any(abs(abs(math.remainder(b - a, 2 * math.pi)) - math.pi) < 1e-9 for a, b in zip(angles, angles[1:]))
    return not (folded or kinematics.below_floor(joints) or kinematics.self_crossing(joints))


def _solve(og, setup, info, seconds: float) -> dict:
    """RRTConnect on `setup` for at most `seconds`, its solution simplified (shortcuts, as a user would ask of it;
    its time counted): {solved, seconds, steps: None, snapped_free: None, seed}."""
    from ompl import util

    setup.setPlanner(og.RRTConnect(info))
    began = time.perf_counter()
    solved = bool(setup.solve(seconds)) and setup.haveExactSolutionPath()
    if solved:
        setup.simplifySolution()
    took = time.perf_counter() - began
    return {"solved": solved, "seconds": took, "steps": None, "snapped_free": None, "seed": int(util.RNG.getSeed())}


def ompl_reach(ctl: _core.Controller, goal: Sequence[int], seconds: float = OMPL_SECONDS) -> dict:
    """RRTConnect from the controller's configuration to `goal` in continuous joint space (each segment's absolute
    angle: an SO(2) on a ring, its range on a linear segment), with the scene's check (Scene.free of the pose) and
    the arm's limits (joint ranges; the constrained arm's floor and crossings: _limits_ok); motions checked at a
    resolution that moves no point more than the link radius, as the controller's rule. Its path snapped to the
    arm's states (one segment one state at a time) and re-checked by Arm.valid and Controller.free_motion.
    {solved, seconds, steps, snapped_free, seed}."""
    ob, og = require_ompl()
    arm, scene = ctl.arm, ctl.scene
    lengths = np.array(arm.lengths)
    n = arm.num_segments
    space, readers, extent = _ompl_space(ob, arm)
    setup = og.SimpleSetup(space)
    limited = arm.spec.constrained or any(s.joint_span < 2 * math.pi for s in arm.spec.segments)

    def valid(state):
        q = np.array([readers[k](state[k]) for k in range(n)])
        pose = np.concatenate([[[0.0, 0.0]], np.cumsum(lengths[:, None] * np.stack([np.cos(q), np.sin(q)], 1), 0)])
        return bool(scene.free(pose)) and (not limited or _limits_ok(arm, q, pose))

    setup.setStateValidityChecker(valid)
    start, end = space.allocState(), space.allocState()
    for k, (a, b) in enumerate(zip(arm.angles(list(ctl.current)), arm.angles(list(goal)))):
        seg = arm.spec.segments[k]
        if seg.ring:
            start[k].value, end[k].value = float(math.remainder(a, 2 * math.pi)), float(math.remainder(b, 2 * math.pi))
        else:  # the angle within the segment's range
            start[k][0] = float(seg.start + (a - seg.start) % (2 * math.pi))
            end[k][0] = float(seg.start + (b - seg.start) % (2 * math.pi))
    setup.setStartAndGoalStates(start, end)
    info = setup.getSpaceInformation()
    # a point moves at most max(L) x the L1 distance of the angles, and the compound space's extent (in that
    # distance) is the sum of its subspaces' (pi for an SO(2), the span of a range): a check every
    # link_radius / max(L) of it moves no point more than the link radius
    info.setStateValidityCheckingResolution(scene.link_radius / float(lengths.max()) / extent)
    out = _solve(og, setup, info, seconds)
    if not out["solved"]:
        return out
    path = setup.getSolutionPath()
    path.interpolate(max(2, int(path.length() / (2 * math.pi / max(arm.sizes))) * 2))
    snapped = [[int(arm.cml(k).nearest_node(readers[k](path.getState(i)[k]))) for k in range(n)]
               for i in range(path.getStateCount())]
    snapped[-1] = list(goal)
    walk, free = [list(ctl.current)], True
    for target in snapped[1:]:
        while walk[-1] != target:  # one segment one state towards it (on a ring, the shortest way round)
            cfg = list(walk[-1])
            k = next(k for k in range(n) if cfg[k] != target[k])
            m = arm.sizes[k]
            if arm.spec.segments[k].ring:
                up = (target[k] - cfg[k]) % m
                cfg[k] = (cfg[k] + (1 if up <= m - up else -1)) % m
            else:
                cfg[k] += 1 if target[k] > cfg[k] else -1
            free = free and arm.valid(cfg) and ctl.free_motion(walk[-1], cfg)
            walk.append(cfg)
    out.update(steps=len(walk) - 1, snapped_free=bool(free))
    return out


def ompl_reach_3d(arm, start: Sequence[int], goal: Sequence[int], seconds: float = OMPL_SECONDS) -> dict:
    """RRTConnect for the 3D arm (an Arm3D with a scene) from `start` to `goal` (each the base's state, then the
    plane arm's), in continuous joint space: the base's angle an SO(2) (its range an interval when it is not a full
    circle), the plane arm's as ompl_reach's; a pose valid when the 3D scene's check (Scene3D.free of the joints the
    base's geometry lifts) and the plane arm's limits (_limits_ok) pass; motions checked so that no point moves more
    than the link radius (a point moves at most the arm's reach x the L1 distance of the angles). Its path snapped
    to the states (one state of the base or of a segment at a time) and each step re-checked, sampled the same way.
    {solved, seconds, steps, snapped_free, seed}."""
    ob, og = require_ompl()
    plane, scene, geo = arm.controller.arm, arm.scene, arm.geometry
    lengths = np.array(plane.lengths)
    n = plane.num_segments
    space = ob.CompoundStateSpace()
    phis = np.asarray(arm.base.node_angles, float)
    if geo.full_circle:
        space.addSubspace(ob.SO2StateSpace(), 1.0)
        extent, read_base = math.pi, (lambda st: st.value)
    else:
        sub, bounds = ob.RealVectorStateSpace(1), ob.RealVectorBounds(1)
        bounds.setLow(float(phis.min()))
        bounds.setHigh(float(phis.max()))
        sub.setBounds(bounds)
        space.addSubspace(sub, 1.0)
        extent, read_base = float(phis.max() - phis.min()), (lambda st: st[0])
    _, readers, plane_extent = _ompl_space(ob, plane, space)  # the plane arm's subspaces, as ompl_reach's
    extent += plane_extent

    def angles(state):
        return float(read_base(state[0])), np.array([readers[k](state[k + 1]) for k in range(n)])

    def clear(phi: float, q: np.ndarray) -> bool:
        flat = kinematics.joint_positions(lengths, q)
        return bool(scene.free(geo.lift(flat, phi))) and _limits_ok(plane, q, flat)

    setup = og.SimpleSetup(space)
    setup.setStateValidityChecker(lambda state: clear(*angles(state)))
    ends = []
    for config in (start, goal):
        st = space.allocState()
        phi = float(phis[config[0]])
        if geo.full_circle:
            st[0].value = float(math.remainder(phi, 2 * math.pi))
        else:
            st[0][0] = phi
        for k, a in enumerate(plane.angles(list(config[1:]))):
            seg = plane.spec.segments[k]
            if seg.ring:
                st[k + 1].value = float(math.remainder(a, 2 * math.pi))
            else:
                st[k + 1][0] = float(seg.start + (a - seg.start) % (2 * math.pi))
        ends.append(st)
    setup.setStartAndGoalStates(ends[0], ends[1])
    info = setup.getSpaceInformation()
    info.setStateValidityCheckingResolution(scene.link_radius / float(lengths.sum()) / extent)
    out = _solve(og, setup, info, seconds)
    if not out["solved"]:
        return out
    path = setup.getSolutionPath()
    path.interpolate(max(2, int(path.length() / (2 * math.pi / max(max(plane.sizes), len(phis)))) * 2))
    snapped = []
    for i in range(path.getStateCount()):
        phi, q = angles(path.getState(i))
        snapped.append([int(arm.base.nearest_node(phi))] + [int(plane.cml(k).nearest_node(q[k])) for k in range(n)])
    snapped[-1] = list(goal)
    sizes = [len(phis)] + list(plane.sizes)
    rings = [geo.full_circle] + [s.ring for s in plane.spec.segments]

    def pose_angles(config):
        return float(phis[config[0]]), np.array(plane.angles(list(config[1:])), float)

    walk, free = [list(start)], True
    for target in snapped[1:]:
        while walk[-1] != target:  # one state of the base or of a segment towards it (on a ring, the short way)
            cfg = list(walk[-1])
            k = next(k for k in range(n + 1) if cfg[k] != target[k])
            if rings[k]:
                up = (target[k] - cfg[k]) % sizes[k]
                cfg[k] = (cfg[k] + (1 if up <= sizes[k] - up else -1)) % sizes[k]
            else:
                cfg[k] += 1 if target[k] > cfg[k] else -1
            (pa, qa), (pb, qb) = pose_angles(walk[-1]), pose_angles(cfg)
            turn = np.array([pb - pa] + list(qb - qa))
            turn = np.where(rings, np.remainder(turn + math.pi, 2 * math.pi) - math.pi, turn)
            m = max(1, math.ceil(float(lengths.sum()) * float(np.abs(turn).sum()) / scene.link_radius))
            free = free and all(clear(pa + turn[0] * j / m, qa + turn[1:] * j / m) for j in range(1, m + 1))
            walk.append(cfg)
    out.update(steps=len(walk) - 1, snapped_free=bool(free))
    return out
