"""Continuous tracking (issue 19): Controller.track / follow, Arm3D.track / follow, the Track record and
``cmlarm track``, checked against geometry written here.

The oracle is independent of the library: each segment's angles come from its Segment spec (ring: start +
2 pi k / m; linear: start + span k / (m - 1)), the kinematics, the limits (no joint below the floor, no
adjacent segments folded onto each other, no two non-adjacent segments crossing) and the state steps (the
shorter way round a ring) are written below, and the minimum-change optimum is found by enumerating every
configuration (12,673 for the paper and constrained arms). The library's kinematics are compared with the
oracle once (test_the_oracle_agrees_with_the_arm) and never used to judge a tick.

No test asserts a wall time: budgets are judged by the ``budget_exhausted`` flag and by counts.
"""

from __future__ import annotations

import functools
import gc
import json
import math
import threading

import numpy as np
import pytest

import cmlarm
from cmlarm import cli, paths
from cmlarm.arm import Arm3D, make_controller
from cmlarm.records import Track
from cmlarm.records.track import summary

#: The keys of a tick's record the issue asks for (JSONL and attributes alike).
REQUIRED = ("tick", "target", "indices", "end_effector", "displacement", "state_steps", "max_jump", "latency_s", "status")


# ---- the oracle ----------------------------------------------------------------------------------------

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


def test_the_oracle_agrees_with_the_arm():
    """The angles from the spec are the arm's, and the limits written here are the arm's on every
    configuration of the constrained arm (so a disagreement below is the tracker's, not the oracle's)."""
    for name in ("paper", "constrained"):
        g, arm = geometry(name), cmlarm.Arm(cmlarm.preset(name))
        assert len(g.all) == 19 * 23 * 29 == 12673
        for c in g.all[::101]:
            np.testing.assert_allclose(arm.angles(list(c)), g.angles(c), atol=1e-12)
            np.testing.assert_allclose(arm.end_effector(list(c)), g.end_effector(c), atol=1e-12)
    arm = cmlarm.Arm(cmlarm.preset("constrained"))
    g = geometry("constrained")
    assert 0 < g.all_valid.sum() < len(g.all)
    assert [bool(v) for v in arm.valid_mask()] == list(g.all_valid)


# ---- the minimum-change rule against the enumeration ---------------------------------------------------

PATHS = {
    "paper": {
        "circle": lambda: paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=100),
        "line": lambda: paths.line((-1.5, 0.8), (1.8, 1.5), speed=0.05, ticks=100),
        "random_walk": lambda: paths.random_walk((1.0, 1.0), speed=0.05, ticks=100, seed=3, within=0.6),
    },
    "constrained": {
        "circle": lambda: paths.circle((1.0, 1.0), 0.5, speed=0.05, ticks=100),
        "line": lambda: paths.line((0.5, 0.6), (1.8, 1.4), speed=0.05, ticks=100),
        "random_walk": lambda: paths.random_walk((1.0, 1.0), speed=0.05, ticks=100, seed=3, within=0.6),
    },
}


@pytest.mark.parametrize("name,path", [(n, p) for n in PATHS for p in PATHS[n]])
def test_each_tick_is_within_the_tolerance_with_the_fewest_state_steps(name, path):
    g = geometry(name)
    ctl = controller(name)
    tol = ctl.config.tolerance
    points = PATHS[name][path]()
    ctl.reach(points[0])
    optimal, ties, excess = 0, 0, []
    for k, t in enumerate(points):
        start = list(ctl.current)
        fewest = g.fewest(start, t, tol)
        assert fewest is not None, f"the test's path leaves the workspace at tick {k}"
        r = ctl.track(t)
        assert list(r.start) == start and list(r.indices) == list(ctl.current)
        ee = g.end_effector(r.indices)
        assert np.linalg.norm(ee - t) <= tol, (k, r.reason)
        assert r.success and str(r.status) == "reached", (k, r.reason)
        np.testing.assert_allclose(r.end_effector, ee, atol=1e-9)
        assert r.displacement == pytest.approx(float(np.linalg.norm(ee - t)), abs=1e-9)
        steps = g.steps(start, r.indices)
        assert r.state_steps == steps and r.max_jump == g.jump(start, r.indices)
        assert steps >= fewest, f"tick {k}: {steps} state steps, fewer than the enumeration's {fewest}?"
        if steps == fewest:
            optimal += 1
            # ties of the minimum-change rule go to the configuration nearest the target
            d = np.linalg.norm(g.all_ee - t, axis=1)
            tied = g.all_valid & (d <= tol) & (g.steps_from(start) == fewest)
            ties += tied.sum() > 1
            assert np.linalg.norm(ee - t) == pytest.approx(d[tied].min(), abs=1e-12), f"tick {k}: not the nearest of the ties"
        else:
            excess.append((k, steps, fewest, r.search))
        check_trajectory(g, r)
    assert optimal >= 0.95 * len(points), f"{optimal}/{len(points)} ticks optimal; (tick, steps, fewest, search): {excess}"
    assert ties >= 5  # the tie-break was exercised


def test_a_tick_whose_start_is_within_the_tolerance_stays():
    """The start is admissible, within the tolerance and 0 state steps away: the minimum-change rule
    picks it. The local search accepts only configurations whose product clears the similarity threshold
    (similarity_at(tolerance), the kernel's largest value at that distance over all directions), so a
    start 0.099 from the target (1 % inside the tolerance of 0.1) is rejected in most directions and the
    tick moves, by up to 10 state steps when the global factorizer takes over (track.cpp
    track_locally: `tick.within` is asked only of configurations that cleared the threshold)."""
    g = geometry("paper")
    ctl = controller("paper")
    tol = ctl.config.tolerance
    moved, ticks = [], 0
    for start in ([3, 6, 27], [13, 5, 9], [8, 0, 4], [0, 17, 6], [5, 10, 20]):
        ee = g.end_effector(start)
        for a in np.linspace(0, 2 * math.pi, 36, endpoint=False):
            t = ee + 0.99 * tol * np.array([math.cos(a), math.sin(a)])
            ctl.set_current(start)
            r = ctl.track(t)
            ticks += 1
            if r.state_steps:
                moved.append((start, round(float(a), 2), r.state_steps, r.search))
    assert not moved, (f"{len(moved)} of {ticks} ticks moved off a start within the tolerance, up to "
                       f"{max(m[2] for m in moved)} state steps: {moved[:6]}")


def test_a_tolerance_given_to_the_tick_is_the_one_it_searches_with():
    """track(target, tolerance=0.3) must take the fewest state steps within 0.3; the tick keeps the
    similarity threshold of config.tolerance (0.1), so it rejects every configuration between 0.1 and
    0.3 and moves when it need not (the 3D arm passes its plane a tolerance of its own on every tick)."""
    g = geometry("paper")
    ctl = controller("paper")
    points = paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=60)
    ctl.reach(points[0])
    optimal, excess = 0, []
    for k, t in enumerate(points):
        start = list(ctl.current)
        fewest = g.fewest(start, t, 0.3)
        r = ctl.track(t, tolerance=0.3)
        assert r.tolerance == 0.3
        assert np.linalg.norm(g.end_effector(r.indices) - t) <= 0.3
        steps = g.steps(start, r.indices)
        assert steps >= fewest
        optimal += steps == fewest
        if steps != fewest:
            excess.append((k, steps, fewest))
    assert optimal >= 0.95 * len(points), f"{optimal}/{len(points)} optimal at tolerance 0.3: {excess[:10]}"


@pytest.mark.xfail(strict=True, reason="known limit: a tick the neighbourhood cannot serve (a jump beyond radius 16) "
                   "takes the factorizer's accepted configuration that changes the arm least, then descends on the "
                   "change; it is not always the fewest state steps (the fewest on 11 of 26 such ticks here, "
                   "median 1 step more)")
def test_a_far_target_takes_the_fewest_state_steps_too():
    g = geometry("paper")
    ctl = controller("paper")
    tol = ctl.config.tolerance
    rng = np.random.default_rng(5)
    far, optimal, excess = 0, 0, []
    for _ in range(150):
        t = g.all_ee[rng.integers(len(g.all))] + rng.normal(scale=0.02, size=2)
        start = list(ctl.current)
        fewest = g.fewest(start, t, tol)
        r = ctl.track(t)
        if r.search != "global":
            continue
        far += 1
        steps = g.steps(start, r.indices)
        assert steps >= fewest
        optimal += steps == fewest
        excess.append(steps - fewest)
    assert far >= 10
    assert optimal >= 0.95 * far, f"{optimal}/{far} global ticks optimal; excess steps {excess}"


def test_even_rings_and_a_linear_segment_at_its_ends():
    """An arm of rings of 20 and 16 states (a state m/2 away is one state, reached either way) and a
    linear segment of 13 states driven to its ends: state steps and jumps as recomputed here, never
    fewer than the enumeration, optimal on the local ticks."""
    spec = cmlarm.ArmSpec(segments=[cmlarm.Segment(states=20), cmlarm.Segment(states=16),
                                    cmlarm.Segment(states=13, ring=False, start=-math.pi / 2, span=math.pi)])
    arm = cmlarm.Arm(spec)
    g = Geometry(arm.spec)
    ctl = cmlarm.Controller(arm)
    tol = ctl.config.tolerance
    at_ends, local, local_optimal = 0, 0, 0
    for start, points in (([10, 8, 0], paths.circle((0.0, 0.0), 2.0, speed=0.06, ticks=60)),
                          ([0, 0, 12], paths.line((1.5, 0.5), (-1.0, 1.5), speed=0.06, ticks=60))):
        ctl.set_current(start)
        r = ctl.track(points[0])  # from a folded start (half turns) or the linear segment's end
        for t in points:
            start = list(ctl.current)
            fewest = g.fewest(start, t, tol)
            r = ctl.track(t)
            assert np.linalg.norm(g.end_effector(r.indices) - t) <= tol, r.reason
            steps = g.steps(start, r.indices)
            assert (r.state_steps, r.max_jump) == (steps, g.jump(start, r.indices))
            assert steps >= fewest
            at_ends += r.indices[2] in (0, 12)
            if r.search == "local":
                local += 1
                local_optimal += steps == fewest
                assert r.radius == steps
            check_trajectory(g, r)
    assert at_ends >= 1
    assert local_optimal >= 0.95 * local, f"{local_optimal}/{local} local ticks optimal"


@pytest.mark.parametrize("name,radius", [("ring6", 3.0), ("ring12", 6.0)])
def test_ring_arms_track_a_circle(name, radius):
    arm = cmlarm.Arm(cmlarm.preset(name))
    g = Geometry(arm.spec, enumerate_all=False)
    ctl = cmlarm.Controller(arm)
    tol = ctl.config.tolerance
    points = paths.circle((0.0, 0.0), radius, speed=0.05, ticks=80)
    ctl.reach(points[0])
    for k, t in enumerate(points):
        start = list(ctl.current)
        r = ctl.track(t)
        assert np.linalg.norm(g.end_effector(r.indices) - t) <= tol, (k, r.reason)
        assert r.success
        assert r.state_steps == g.steps(start, r.indices)
        assert r.max_jump == g.jump(start, r.indices)
        assert r.steps == len(r.trajectory) - 1
        check_trajectory(g, r)


# ---- the 3D arm ----------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def arm3d_360():
    """One 3D constrained arm with a base of 360 states (building its base CML takes seconds), reset per test."""
    return Arm3D("constrained", base_states=360)


@pytest.fixture
def arm3d(arm3d_360):
    arm3d_360.reset()
    yield arm3d_360
    arm3d_360.reset()


@pytest.mark.parametrize("path", ["horizontal_circle", "line", "random_walk"])
def test_the_3d_arm_ends_within_the_tolerance_of_each_3d_target(path, arm3d):
    a3 = arm3d
    g = geometry("constrained")
    points = {
        "horizontal_circle": lambda: paths.circle((0.0, 0.0, 0.8), 1.3, speed=0.05, ticks=60),
        "line": lambda: paths.line((1.2, 0.3, 0.4), (-0.6, 1.1, 1.2), speed=0.05, ticks=60),
        "random_walk": lambda: paths.random_walk((0.6, 0.8, 0.9), speed=0.05, ticks=60, seed=2, within=0.4),
    }[path]()
    a3.reach(points[0])
    base_start = a3.base_index
    for k, (rec, t) in enumerate(zip(a3.follow(points), points)):
        assert isinstance(rec, Track)
        phi = 2 * math.pi * rec.indices[0] / 360
        u, v = g.end_effector(rec.indices[1:])
        ee = np.array([u * math.cos(phi), u * math.sin(phi), v])
        assert np.linalg.norm(ee - t) <= a3.tolerance, (k, rec.reason)
        assert rec.success and rec.status == "reached"
        np.testing.assert_allclose(rec.end_effector, ee, atol=1e-9)
        assert rec.displacement == pytest.approx(float(np.linalg.norm(ee - t)), abs=1e-9)
        # state steps: the base's (a ring of 360) and the plane's, recomputed
        base_steps = min(abs(rec.indices[0] - rec.start[0]), 360 - abs(rec.indices[0] - rec.start[0]))
        plane = g.per_segment_steps(rec.start[1:], rec.indices[1:])
        assert rec.state_steps == base_steps + int(plane.sum())
        assert rec.max_jump == max(base_steps, int(plane.max()))
        assert rec.start[0] == base_start
        base_start = rec.indices[0]
        for pose in rec.trajectory_rad:  # base azimuth first, then the plane's absolute angles
            assert pose_violation(g.lengths, pose[1:]) == "", (k, pose)
        assert rec.trajectory_rad[-1] == rec.angles_rad


def test_3d_follow_names_a_bad_tick_and_leaves_the_arm(arm3d):
    a3 = arm3d
    good = paths.circle((0.0, 0.0, 0.8), 1.3, speed=0.05, ticks=4)

    def targets():
        yield from good[:3]
        yield [1.0, float("nan"), 0.5]
        yield good[3]

    recs = []
    with pytest.raises(ValueError, match=r"tick 3\b.*target"):
        for rec in a3.follow(targets()):
            recs.append(rec)
    assert len(recs) == 3
    assert a3.base_index == recs[-1].indices[0] and list(a3.controller.current) == recs[-1].indices[1:]
    with pytest.raises(ValueError, match=r"tick 1\b"):
        list(a3.follow([good[0], [1.0, 0.5]]))
    with pytest.raises(ValueError, match="deadline"):
        list(a3.follow(good, deadline=0.0))


# ---- follow, bad input and the budget ------------------------------------------------------------------

def test_follow_a_generator_one_record_per_tick():
    g = geometry("paper")
    ctl = controller("paper")
    ctl.reach([1.2, 0.0])
    points = paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=20)
    before = list(ctl.current)
    results = list(ctl.follow(t for t in points))
    assert len(results) == len(points)
    assert [r.tick for r in results] == list(range(results[0].tick, results[0].tick + len(points)))
    assert list(results[0].start) == before
    for prev, r in zip(results, results[1:]):
        assert list(r.start) == list(prev.indices)
    for r, t in zip(results, points):
        np.testing.assert_allclose(r.target, t)
        assert np.linalg.norm(g.end_effector(r.indices) - t) <= ctl.config.tolerance
    assert list(ctl.current) == list(results[-1].indices)
    assert list(ctl.follow([])) == []
    assert len(list(ctl.follow(iter(points[:3])))) == 3  # any iterable


@pytest.mark.parametrize("bad", [[float("nan"), 0.5], [1.0, float("inf")], [1.0, 0.5, 0.2], [1.0], "xy", None])
def test_a_bad_target_in_the_middle_names_its_tick_and_leaves_the_controller(bad):
    ctl = controller("paper")
    ctl.reach([1.2, 0.0])
    points = paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=6)

    def targets():
        yield from points[:3]
        yield bad
        yield from points[3:]

    results = []
    with pytest.raises(ValueError, match=r"^tick 3: target"):
        for r in ctl.follow(targets()):
            results.append(r)
    assert len(results) == 3
    assert list(ctl.current) == list(results[-1].indices)
    # the controller goes on from there
    r = ctl.track(points[3])
    assert list(r.start) == list(results[-1].indices) and r.tick == results[-1].tick + 1


def test_follow_asks_for_each_target_only_when_it_tracks_it():
    """A generator may compute the next target from where the arm is (a closed loop), and a sensor that
    fails must not cost the targets it already gave. Follow.__next__ advances the Python iterator
    before it tracks (cpp/bindings/arm.cpp, `++targets` ahead of controller->track): target k + 1 is
    pulled while tick k has not run, and an error raised making target k + 1 loses tick k."""
    ctl = controller("paper")
    ctl.reach([1.2, 0.0])
    done, asked_after = [], []

    def sensor():
        for k in range(4):
            asked_after.append(len(done))
            yield [1.2 * math.cos(0.05 * k), 1.2 * math.sin(0.05 * k)]
        raise RuntimeError("sensor lost")

    with pytest.raises(RuntimeError, match="sensor lost"):
        for r in ctl.follow(sensor()):
            done.append(r)
    assert asked_after == [0, 1, 2, 3], "target k must be asked for after tick k - 1 ran"
    assert len(done) == 4, "every target yielded before the error is tracked"


def test_the_follow_iterator_keeps_its_controller():
    it = controller("paper").follow(paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=3))
    gc.collect()
    assert len(list(it)) == 3


@pytest.mark.parametrize("deadline", [0.0, -1.0, float("nan"), -math.inf])
def test_a_budget_that_is_not_positive_is_refused(deadline):
    ctl = controller("paper")
    before = list(ctl.current)
    with pytest.raises(ValueError, match="^deadline"):
        ctl.track([1.0, 1.0], deadline=deadline)
    with pytest.raises(ValueError, match="^deadline"):
        ctl.follow([[1.0, 1.0]], deadline=deadline)  # refused when called, before any tick
    assert list(ctl.current) == before
    with pytest.raises(TypeError, match="deadline"):
        ctl.track([1.0, 1.0], deadline="1")


@pytest.mark.parametrize("tolerance", [0.0, -0.1, float("nan"), math.inf])
def test_a_tolerance_that_is_not_positive_and_finite_is_refused(tolerance):
    ctl = controller("paper")
    with pytest.raises(ValueError, match="^tolerance"):
        ctl.track([1.0, 1.0], tolerance=tolerance)


@pytest.mark.parametrize("field,value", [("deadline", 0.0), ("deadline", -1.0), ("deadline", float("nan")),
                                         ("max_candidates", 0), ("max_candidates", 10 ** 6 + 1),
                                         ("max_radius", -1), ("max_radius", 65)])
def test_track_config_refuses_bad_values(field, value):
    with pytest.raises(ValueError, match=f"^{field}"):
        cmlarm.TrackConfig(**{field: value})
    tc = cmlarm.TrackConfig()
    with pytest.raises(ValueError, match=f"^{field}"):
        setattr(tc, field, value)
    assert repr(tc) == repr(cmlarm.TrackConfig())


def test_track_config_is_the_reach_configs_and_is_used():
    assert repr(cmlarm.ReachConfig().track) == repr(cmlarm.TrackConfig())
    ctl = controller("paper", track=cmlarm.TrackConfig(max_radius=0, global_search=False))
    assert ctl.config.track.max_radius == 0
    r = ctl.track([-1.0, 0.5])  # far from the start: nothing at radius 0, and no global search
    assert r.candidates == 1 and r.inits == 0 and r.search == "nearest"
    assert str(r.status) == "beyond_tolerance" and not r.success
    ctl = controller("paper", track=cmlarm.TrackConfig(max_candidates=7))
    assert ctl.track([-1.0, 0.5]).candidates == 7
    # make_controller and the arms built on it take the tick's settings as a TrackConfig or a dict
    ctl = cmlarm.make_controller("paper", track={"max_radius": 0, "global_search": False})
    assert ctl.config.track.max_radius == 0 and not ctl.config.track.global_search
    with pytest.raises((TypeError, ValueError)):
        cmlarm.make_controller("paper", track={"radius": 3})


def test_a_tiny_budget_cuts_a_huge_search_short_and_says_so():
    # ring12 with a local search allowed a million candidates out to radius 64 and the global factorizer
    ctl = controller("ring12", track=cmlarm.TrackConfig(max_candidates=10 ** 6, max_radius=64))
    g = Geometry(ctl.arm.spec, enumerate_all=False)
    start = list(ctl.current)
    r = ctl.track([-3.0, 2.0], deadline=1e-3)
    assert r.budget_exhausted
    assert 0 < r.candidates < 10 ** 6
    assert r.inits < ctl.factorize_config.max_inits
    assert not r.success and r.search in ("nearest", "local")
    assert list(r.start) == start and list(r.indices) == list(ctl.current)
    assert r.state_steps == g.steps(start, r.indices)
    # with no budget the same search goes on (not cut short)
    ctl = controller("ring12", track=cmlarm.TrackConfig(max_candidates=3000, max_radius=64, global_search=False))
    r = ctl.track([-3.0, 2.0])
    assert not r.budget_exhausted and r.candidates == 3000


def test_a_tiny_budget_on_the_constrained_arm_gives_an_admissible_configuration():
    g = geometry("constrained")
    for target in ([-1.2, 0.6], [0.3, 1.9], [2.0, 0.2]):
        ctl = controller("constrained", track=cmlarm.TrackConfig(max_candidates=10 ** 6, max_radius=64))
        r = ctl.track(target, deadline=1e-4)
        assert r.budget_exhausted, r.reason
        assert g.valid(r.indices)
        check_trajectory(g, r)


def test_a_spent_budget_skips_the_pair_ascent():
    """The tick's global step relies on the factorizer returning soon after its deadline
    (track_config.hpp: "within the budget plus one factorizer iteration"). After a round cut by the
    deadline the factorizer still runs its pair ascent (factorize.cpp polish(), no deadline check): on
    ring12 a 0.1 ms tick spends ~160 ms there and even reports a configuration the ascent found."""
    arm = cmlarm.Arm(cmlarm.preset("ring12"))
    r = cmlarm.factorize(arm.codebooks, arm.encoder.encode([-3.0, 2.0]), cmlarm.FactorizeConfig(deadline=1e-4))
    assert r.rounds == 1 and r.inits == cmlarm.FactorizeConfig().parallel  # one round, cut at its first check
    assert not r.polished, r.reason


# ---- blocks ---------------------------------------------------------------------------------------------

def test_blocked_states_never_appear_in_any_pose():
    arm = cmlarm.Arm(cmlarm.preset("paper"))
    g = geometry("paper")
    ctl = cmlarm.Controller(arm)
    points = paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=80)
    ctl.reach(points[0])
    start = list(ctl.current)
    blocked = {0: {(start[0] + 4) % 19}, 1: {(start[1] + 2) % 23, (start[1] - 5) % 23}, 2: {(start[2] - 3) % 29}}
    for k, nodes in blocked.items():
        for n in nodes:
            arm.cml(k).block_node(n)
    tol = ctl.config.tolerance
    within = 0
    for t in points:
        before = list(ctl.current)
        hops = [hops_around_blocks(m, True, before[k], blocked.get(k, set())) for k, m in enumerate(g.sizes)]
        allowed = np.all([hops[k][g.all[:, k]] >= 0 for k in range(3)], axis=0)
        fewest = g.fewest(before, t, tol, allowed)
        r = ctl.track(t)
        for pose in r.trajectory:
            for k, nodes in blocked.items():
                assert pose[k] not in nodes, (pose, k)
        assert not any(r.indices[k] in nodes for k, nodes in blocked.items())
        if np.linalg.norm(g.end_effector(r.indices) - t) <= tol:
            within += 1
            assert fewest is not None and g.steps(before, r.indices) >= fewest
        else:
            assert not r.success
    assert within >= 0.9 * len(points)


def test_a_tick_leaves_a_state_blocked_under_it():
    arm = cmlarm.Arm(cmlarm.preset("paper"))
    ctl = cmlarm.Controller(arm)
    ctl.reach([1.2, 0.0])
    cur = list(ctl.current)
    arm.cml(0).block_node(cur[0])
    r = ctl.track([1.2, 0.0])
    assert r.indices[0] != cur[0], (r.search, r.reason)


def test_the_fewest_steps_count_the_way_round_a_block():
    g = geometry("paper")
    arm = cmlarm.Arm(cmlarm.preset("paper"))
    ctl = cmlarm.Controller(arm, start=[0, 0, 0])
    arm.cml(2).block_node(1)
    target = g.end_effector([0, 0, 2])
    hops = [hops_around_blocks(m, True, 0, {1} if k == 2 else set()) for k, m in enumerate(g.sizes)]
    h = np.stack([hops[k][g.all[:, k]] for k in range(3)], 1)
    ok = (h >= 0).all(1) & (np.linalg.norm(g.all_ee - target, axis=1) <= ctl.config.tolerance)
    fewest_poses = int(h[ok].sum(1).min())
    r = ctl.track(target)
    assert r.success
    assert r.steps <= fewest_poses, f"{r.steps} poses (state_steps {r.state_steps}); {fewest_poses} would do"


# ---- threads, records ----------------------------------------------------------------------------------

def test_two_threads_tracking_one_controller_take_turns():
    ctl = controller("paper")
    ctl.reach([1.2, 0.0])
    out = {0: [], 1: []}

    def run(k, pts):
        for r in ctl.follow(pts):
            out[k].append(r)

    threads = [threading.Thread(target=run, args=(0, paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=40))),
               threading.Thread(target=run, args=(1, paths.circle((0.0, 0.0), 1.25, speed=0.05, ticks=40)))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    ticks = sorted(out[0] + out[1], key=lambda r: r.tick)
    assert [r.tick for r in ticks] == list(range(ticks[0].tick, ticks[0].tick + 80))
    for prev, r in zip(ticks, ticks[1:]):  # each tick started where the one before it (either thread's) ended
        assert list(r.start) == list(prev.indices)
    assert list(ctl.current) == list(ticks[-1].indices)


def test_the_record_of_a_tick_has_the_fields_as_attributes_and_keys():
    ctl = make_controller("paper")
    r = ctl.track([1.5, 1.2])
    rec = Track.build(ctl, r)
    d = rec.to_dict()
    json.loads(rec.to_json())
    for key in REQUIRED + ("success", "reason", "search", "budget_exhausted", "candidates", "inits", "tolerance",
                           "schedule"):
        assert hasattr(r, key) and hasattr(rec, key) and key in d, key
    assert d["tick"] == r.tick and d["indices"] == list(r.indices) and d["status"] == str(r.status)
    assert d["state_steps"] == r.state_steps and d["max_jump"] == r.max_jump and d["schedule"] == "parallel"
    g = geometry("paper")
    np.testing.assert_allclose(d["end_effector"], g.end_effector(d["indices"]), atol=1e-9)
    np.testing.assert_allclose(d["angles_rad"], g.angles(d["indices"]), atol=1e-12)
    assert len(d["trajectory_rad"]) == d["steps"] + 1 == len(r.trajectory)
    fig = summary([rec, Track.build(ctl, ctl.track([1.5, 1.25]))])
    assert fig["ticks"] == 2 and fig["reached"] == 2 and fig["within_tolerance"] == 1.0


# ---- the command line ----------------------------------------------------------------------------------

def read_jsonl(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_cli_circle_writes_a_record_per_tick(tmp_path, capsys):
    out = tmp_path / "t.jsonl"
    assert cli.main(["track", "--circle", "0,0,1.2", "--speed", "0.05", "--ticks", "30", "--out", str(out),
                     "--quiet", "--json"]) == 0
    fig = json.loads(capsys.readouterr().out)
    assert fig["ticks"] == 30 and fig["reached"] == 30 and fig["within_tolerance"] == 1.0
    recs = read_jsonl(out)
    assert len(recs) == 30
    g = geometry("paper")
    points = paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=30)
    for k, (rec, t) in enumerate(zip(recs, points)):
        assert all(key in rec for key in REQUIRED), set(REQUIRED) - set(rec)
        assert rec["tick"] == k and rec["status"] == "reached"
        np.testing.assert_allclose(rec["target"], t)
        ee = g.end_effector(rec["indices"])
        np.testing.assert_allclose(rec["end_effector"], ee, atol=1e-9)
        assert rec["displacement"] == pytest.approx(float(np.linalg.norm(ee - t)), abs=1e-9) and rec["displacement"] <= 0.1
        assert rec["state_steps"] == g.steps(rec["start"], rec["indices"])
        assert rec["max_jump"] == g.jump(rec["start"], rec["indices"])
        assert rec["latency_s"] > 0
        assert 0 <= rec["cpu_s"] <= rec["latency_s"] + 1e-3  # the thread's CPU time within the tick's wall time
        if k:
            assert rec["start"] == recs[k - 1]["indices"]


def test_cli_3d_circle(tmp_path, capsys):
    out = tmp_path / "t.jsonl"
    status = cli.main(["track", "--circle", "0.3,0.2,1.3,0.8", "--ticks", "20", "--preset", "constrained",
                       "--out", str(out), "--quiet"])
    g = geometry("constrained")
    recs = read_jsonl(out)
    assert len(recs) == 20
    for rec in recs:
        m = rec["base_states"]
        assert m == 360  # the command line's 3D base (the README's, the 3D results')
        phi = 2 * math.pi * rec["indices"][0] / m
        u, v = g.end_effector(rec["indices"][1:])
        ee = np.array([u * math.cos(phi), u * math.sin(phi), v])
        np.testing.assert_allclose(rec["end_effector"], ee, atol=1e-9)
        assert rec["success"] == (np.linalg.norm(ee - np.array(rec["target"])) <= 0.1)
    assert status == (0 if all(r["success"] for r in recs) else 1)
    assert sum(r["success"] for r in recs) >= 18


def test_cli_plot_and_animation(tmp_path, capsys):
    png, gif = tmp_path / "t.png", tmp_path / "t.gif"
    assert cli.main(["track", "--circle", "0,0,1.2", "--ticks", "6", "--quiet", "--plot", str(png),
                     "--animate", str(gif)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and gif.read_bytes()[:3] == b"GIF"


def test_cli_path_file_and_exit_status(tmp_path, capsys):
    inside = tmp_path / "in.csv"
    inside.write_text("t,x,y\n" + "".join(f"{0.1 * k},{1.2 * math.cos(0.04 * k)},{1.2 * math.sin(0.04 * k)}\n"
                                          for k in range(10)))
    out = tmp_path / "in.jsonl"
    assert cli.main(["track", "--path", str(inside), "--out", str(out), "--quiet"]) == 0
    assert [r["tick"] for r in read_jsonl(out)] == list(range(10))
    # a path that leaves the reach (3): every tick runs, the ones outside fail, the exit status is 1
    leaving = tmp_path / "out.csv"
    leaving.write_text("t,x,y\n0,2.7,0\n1,2.8,0\n2,3.2,0\n3,3.4,0\n")
    out = tmp_path / "out.jsonl"
    assert cli.main(["track", "--path", str(leaving), "--out", str(out), "--quiet"]) == 1
    recs = read_jsonl(out)
    assert len(recs) == 4 and [r["status"] for r in recs[2:]] == ["out_of_reach"] * 2
    # 3D path file
    three = tmp_path / "three.csv"
    three.write_text("t,x,y,z\n0,1.0,0.5,0.8\n0.5,1.0,0.55,0.8\n")
    out = tmp_path / "three.jsonl"
    assert cli.main(["track", "--path", str(three), "--preset", "constrained", "--out", str(out), "--quiet"]) == 0
    assert all(len(r["end_effector"]) == 3 for r in read_jsonl(out))


BAD_PATHS = {
    "header": ("t,x\n0,1\n", 1, "header"),
    "header_names": ("x,y,t\n0,1,2\n", 1, "header"),
    "equal_t": ("t,x,y\n0,1.2,0\n0,1.2,0.05\n", 3, "t must increase"),
    "decreasing_t": ("t,x,y\n0,1.2,0\n1,1.2,0.05\n0.5,1.2,0.1\n", 4, "t must increase"),
    "nan": ("t,x,y\n0,1.2,0\n1,nan,0.05\n", 3, "finite"),
    "inf": ("t,x,y\n0,1.2,0\n1,1.2,inf\n", 3, "finite"),
    "text": ("t,x,y\n0,1.2,0\n1,one,0.05\n", 3, ""),
    "too_many": ("t,x,y\n0,1.2,0\n1,1.2,0.05,7\n", 3, "values"),
    "too_few": ("t,x,y,z\n0,1.2,0,1\n1,1.2,0.05\n", 3, "values"),
    "blank_line_then_equal_t": ("t,x,y\n0,1.2,0\n1,1.2,0.05\n\n1,1.2,0.1\n", 5, "t must increase"),
}


@pytest.mark.parametrize("case", list(BAD_PATHS))
def test_cli_a_bad_path_file_is_refused_before_any_tick(case, tmp_path, capsys):
    text, line, words = BAD_PATHS[case]
    path = tmp_path / f"{case}.csv"
    path.write_text(text)
    out = tmp_path / "o.jsonl"
    assert cli.main(["track", "--path", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and words in err, err
    if line > 1:
        assert f"line {line}:" in err, err
    assert not out.exists()


@pytest.mark.parametrize("args,words", [
    (["--circle", "0,0,1.2", "--deadline", "0"], "deadline"),
    (["--circle", "0,0,1.2", "--deadline", "nan"], "deadline"),
    (["--circle", "0,0,1.2", "--speed", "0"], "speed"),
    (["--circle", "0,0,-1"], "radius"),
    (["--circle", "0,0"], "circle"),
    (["--circle", "0,0,1.2", "--tolerance", "0"], "tolerance"),
    ([], "path"),
    (["--circle", "0,0,1.2", "--path", "x.csv"], "path"),
    (["--path", "missing.csv"], "missing.csv"),
    (["--path", "p.csv", "--speed", "0.1"], "shape a --circle"),
    (["--path", "p.csv", "--ticks", "10"], "shape a --circle"),
    (["--circle", "0,0,1.2", "--plot", "no/such/folder/t.png"], "plot: the folder of"),
])
def test_cli_bad_arguments_exit_2_and_write_nothing(args, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.csv").write_text("t,x,y\n0,1.2,0.5\n0.1,1.2,0.6\n")
    assert cli.main(["track", *args, "--out", "o.jsonl", "--quiet"]) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "o.jsonl").exists()


def test_cli_does_not_overwrite_without_force(tmp_path, capsys):
    out = tmp_path / "o.jsonl"
    out.write_text("keep\n")
    assert cli.main(["track", "--circle", "0,0,1.2", "--ticks", "3", "--out", str(out), "--quiet"]) == 2
    assert out.read_text() == "keep\n"
    assert cli.main(["track", "--circle", "0,0,1.2", "--ticks", "3", "--out", str(out), "--quiet", "--force"]) == 0
    assert len(read_jsonl(out)) == 3
