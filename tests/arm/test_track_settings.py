"""The tracking tick's settings and guarantees: budgets and tolerances refused or honoured, the TrackConfig,
blocked states never entered and counted round, two threads on one controller, the Track record's fields.
Judged by flags and counts (track_oracle.py), no wall time."""

from __future__ import annotations

import json
import math
import threading

import cmlarm
import numpy as np
import pytest
from cmlarm.arm.controller import make_controller
from cmlarm.io import paths
from cmlarm.records import Track
from cmlarm.records.track import summary
from track_oracle import (
    REQUIRED,
    Geometry,
    check_trajectory,
    controller,
    geometry,
    hops_around_blocks,
)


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
