"""The oracle of the tracking tests, written independently of the library: each segment's angles from its
Segment spec, the kinematics, the limits (no joint below the floor, no adjacent segments folded onto each other,
no two non-adjacent segments crossing), the state steps (the shorter way round a ring, around blocked states),
and the minimum-change optimum by enumeration."""

from __future__ import annotations

import functools
import math

import cmlarm
import numpy as np

#: The keys of a tick's record the issue asks for (JSONL and attributes alike).
REQUIRED = ("tick", "target", "indices", "end_effector", "displacement", "state_steps", "max_jump", "latency_s", "status")


def segment_angles(seg) -> np.ndarray:
    """The absolute angle of each state of a segment, from its spec alone."""
    m = seg.states
    if seg.ring:
        return seg.start + 2 * math.pi * np.arange(m) / m
    return seg.start + seg.span * np.arange(m) / (m - 1)


def _orient(a, b, c) -> int:
    v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return 0 if abs(v) < 1e-12 else (1 if v > 0 else -1)


def _on(a, b, c) -> bool:
    return (min(a[0], b[0]) - 1e-12 <= c[0] <= max(a[0], b[0]) + 1e-12
            and min(a[1], b[1]) - 1e-12 <= c[1] <= max(a[1], b[1]) + 1e-12)


def segments_meet(p1, p2, q1, q2) -> bool:
    o1, o2, o3, o4 = _orient(p1, p2, q1), _orient(p1, p2, q2), _orient(q1, q2, p1), _orient(q1, q2, p2)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return ((o1 == 0 and _on(p1, p2, q1)) or (o2 == 0 and _on(p1, p2, q2))
            or (o3 == 0 and _on(q1, q2, p1)) or (o4 == 0 and _on(q1, q2, p2)))


def joints_of(lengths, angles) -> np.ndarray:
    a = np.asarray(angles, float)
    steps = np.asarray(lengths, float)[:, None] * np.stack([np.cos(a), np.sin(a)], 1)
    return np.vstack([[0.0, 0.0], np.cumsum(steps, 0)])


def pose_violation(lengths, angles) -> str:
    """Why a pose of absolute angles breaks the constrained arm's limits ("" when it does not)."""
    j = joints_of(lengths, angles)
    if np.any(j[1:, 1] < -1e-9):
        return f"a joint is below the floor: {j[1:, 1].min():.3g}"
    n = len(angles)
    for k in range(1, n):
        if abs(abs(math.remainder(angles[k] - angles[k - 1], 2 * math.pi)) - math.pi) < 1e-9:
            return f"segments {k - 1} and {k} fold onto each other"
    for s in range(n):
        for t in range(s + 2, n):
            if segments_meet(j[s], j[s + 1], j[t], j[t + 1]):
                return f"segments {s} and {t} cross"
    return ""


class Geometry:
    """An arm's geometry from its spec, with every configuration enumerated when there are few."""

    def __init__(self, spec, enumerate_all: bool = True):
        self.lengths = np.array([s.length for s in spec.segments], float)
        self.ring = np.array([bool(s.ring) for s in spec.segments])
        self.sizes = np.array([s.states for s in spec.segments])
        self.angle_table = [segment_angles(s) for s in spec.segments]
        self.constrained = bool(spec.constrained)
        if enumerate_all:
            grids = np.meshgrid(*[np.arange(m) for m in self.sizes], indexing="ij")
            self.all = np.stack([g.ravel() for g in grids], 1)
            a = np.stack([self.angle_table[k][self.all[:, k]] for k in range(len(self.sizes))], 1)
            self.all_ee = np.stack([(self.lengths * np.cos(a)).sum(1), (self.lengths * np.sin(a)).sum(1)], 1)
            self.all_valid = np.array([self.valid(c) for c in self.all]) if self.constrained else np.ones(len(self.all), bool)

    def angles(self, idx) -> np.ndarray:
        return np.array([self.angle_table[k][i] for k, i in enumerate(idx)])

    def end_effector(self, idx) -> np.ndarray:
        return joints_of(self.lengths, self.angles(idx))[-1]

    def valid(self, idx) -> bool:
        return not self.constrained or pose_violation(self.lengths, self.angles(idx)) == ""

    def per_segment_steps(self, a, b) -> np.ndarray:
        d = np.abs(np.asarray(a) - np.asarray(b))
        return np.where(self.ring, np.minimum(d, self.sizes - d), d)

    def steps(self, a, b) -> int:
        return int(self.per_segment_steps(a, b).sum())

    def jump(self, a, b) -> int:
        return int(self.per_segment_steps(a, b).max())

    def steps_from(self, start) -> np.ndarray:
        d = np.abs(self.all - np.asarray(start))
        return np.where(self.ring, np.minimum(d, self.sizes - d), d).sum(1)

    def fewest(self, start, target, tol, allowed=None):
        """The fewest state steps from start to a valid configuration within tol of target (None: none)."""
        ok = self.all_valid & (np.linalg.norm(self.all_ee - np.asarray(target, float), axis=1) <= tol)
        if allowed is not None:
            ok &= allowed
        return int(self.steps_from(start)[ok].min()) if ok.any() else None


@functools.lru_cache(maxsize=None)
def geometry(name: str) -> Geometry:
    return Geometry(cmlarm.preset(name))


def hops_around_blocks(m: int, ring: bool, start: int, blocked: set) -> np.ndarray:
    """Steps from start to every state of one segment's graph when the blocked states are removed (-1:
    unreachable); leaving a blocked start is allowed."""
    out = np.full(m, -1)
    out[start] = 0
    frontier = [start]
    while frontier:
        nxt = []
        for s in frontier:
            for t in ((s + 1) % m, (s - 1) % m) if ring else (s + 1, s - 1):
                if 0 <= t < m and out[t] < 0 and t not in blocked:
                    out[t] = out[s] + 1
                    nxt.append(t)
        frontier = nxt
    return out


def check_trajectory(g: Geometry, r) -> None:
    """A tick's trajectory: from its start to its indices, each pose one state step at most per segment."""
    traj = [list(c) for c in r.trajectory]
    assert traj[0] == list(r.start) and traj[-1] == list(r.indices)
    for a, b in zip(traj, traj[1:]):
        assert g.jump(a, b) == 1, (a, b)
    for pose in traj:
        assert g.valid(pose), (pose, pose_violation(g.lengths, g.angles(pose)))


def controller(name: str, **reach) -> cmlarm.Controller:
    return cmlarm.Controller(cmlarm.Arm(cmlarm.preset(name)), cmlarm.ReachConfig(**reach))
