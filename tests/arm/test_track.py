"""Continuous tracking (issue 19): Controller.track / follow, Arm3D.track / follow, the Track record and
``cmlarm track``, checked against geometry written here.

The oracle is independent of the library: each segment's angles come from its Segment spec (ring: start +
2 pi k / m; linear: start + span k / (m - 1)), the kinematics, the limits (no joint below the floor, no
adjacent segments folded onto each other, no two non-adjacent segments crossing) and the state steps (the
shorter way round a ring) are written below, and the minimum-change optimum is found by enumerating every
configuration (12,673 for the paper and constrained arms). The library's kinematics are compared with the
oracle once (test_the_oracle_agrees_with_the_arm) and never used to judge a tick.

No test asserts a wall time: budgets are judged by the ``budget_exhausted`` flag and by counts."""

from __future__ import annotations

import gc
import math

import cmlarm
import numpy as np
import pytest
from cmlarm.arm.arm3d import Arm3D
from cmlarm.io import paths
from cmlarm.records import Track
from track_oracle import (
    Geometry,
    check_trajectory,
    controller,
    geometry,
    pose_violation,
)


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
