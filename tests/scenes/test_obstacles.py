"""Obstacles in the controller (Controller.scene): reaches and ticks among random scenes, every executed pose and
every motion checked by a collision test written apart from the controller's (shapely, and forward kinematics
here): each pose's capsules clear of every obstacle, and between two poses, sampled finely, no link's centre line
touching one."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely import affinity
from shapely.geometry import LineString, Point, box as shapely_box

import cmlarm
from cmlarm.io import paths
from cmlarm.arm.controller import reach_record

RADIUS = 0.05


def polygon(d):
    if d["type"] == "circle":
        return Point(*d["center"]).buffer(d["radius"], quad_segs=4096)  # within 1e-7 of the circle
    (x, y), (w, h) = d["center"], d["size"]
    return affinity.rotate(shapely_box(x - w / 2, y - h / 2, x + w / 2, y + h / 2), d["angle"], origin=(x, y),
                           use_radians=True)


def random_scene(rng, reach, n):
    """n obstacles away from the base (a circle of 0.4 about it is kept free) within the arm's reach."""
    out = []
    while len(out) < n:
        c = rng.uniform(-reach, reach, 2)
        if rng.random() < 0.5:
            d = {"type": "circle", "center": c.tolist(), "radius": float(rng.uniform(0.1, 0.35))}
        else:
            d = {"type": "box", "center": c.tolist(), "size": rng.uniform(0.1, 0.6, 2).tolist(),
                 "angle": float(rng.uniform(-math.pi, math.pi))}
        if polygon(d).distance(Point(0, 0)) > 0.4:
            out.append(d)
    return {"link_radius": RADIUS, "obstacles": out}


def joints(lengths, angles):
    pts = np.concatenate([[[0.0, 0.0]], np.cumsum(np.array(lengths)[:, None] * np.stack([np.cos(angles), np.sin(angles)], 1), 0)])
    return pts


def gaps(lines, obstacle):
    """Each line's distance to an obstacle of the scene file's shape (a circle's: to its centre less its radius)."""
    if obstacle["type"] == "circle":
        return shapely.distance(lines, Point(*obstacle["center"])) - obstacle["radius"]
    return shapely.distance(lines, polygon(obstacle))


def floor_gaps(lengths, poses, obstacle):
    """Each pose's least height of a joint beyond the base over a floor (the base stands on it)."""
    return np.array([joints(lengths, q)[1:, 1].min() for q in poses]) - obstacle.get("height", 0.0)


def check_motion(poses, lengths, ring, obstacles):
    """Every pose's capsules clear (a floor: every joint beyond the base more than the link radius above it);
    between poses (the shortest turn of a ring), 40 samples' centre lines clear."""
    poses = np.asarray(poses, float)
    lines = shapely.linestrings([joints(lengths, q) for q in poses])
    for o in obstacles:
        d = floor_gaps(lengths, poses, o) if o["type"] == "floor" else gaps(lines, o)
        assert np.all(d > RADIUS - 1e-9), f"pose {int(np.argmin(d))} touches an obstacle"
    if len(poses) > 1:
        a, b = poses[:-1], poses[1:]
        turn = np.where(ring, np.remainder(b - a + math.pi, 2 * math.pi) - math.pi, b - a)
        t = np.linspace(0, 1, 41)[1:-1]
        mids = (a[:, None, :] + t[None, :, None] * turn[:, None, :]).reshape(-1, poses.shape[1])
        between = shapely.linestrings([joints(lengths, q) for q in mids])
        for o in obstacles:
            d = floor_gaps(lengths, mids, o) if o["type"] == "floor" else gaps(between, o)
            assert np.all(d > 0), f"the motion into pose {int(np.argmin(d)) // len(t) + 1} crosses an obstacle"


@pytest.mark.parametrize("preset", ["paper", "constrained", "ring6"])
def test_reaches_among_random_scenes_never_touch_an_obstacle(preset):
    from cmlarm.scenes.planar import scene_from_dict

    rng = np.random.default_rng({"paper": 1, "constrained": 2, "ring6": 3}[preset])
    ctl = cmlarm.make_controller(preset, seed=5)
    arm = ctl.arm
    ring = np.array([s.ring for s in arm.spec.segments])
    statuses = {}
    for n in (1, 3, 5, 8):
        d = random_scene(rng, arm.reach, n)
        shapes = [polygon(o) for o in d["obstacles"]]
        if not all(LineString(arm.joints(ctl.current)).distance(s) > RADIUS for s in shapes):
            continue  # the arm stands in it: a scene for another test
        ctl.scene = scene_from_dict(d)
        for _ in range(6):
            t = rng.uniform(-arm.reach, arm.reach, 2) * np.array([1.0, 1.0 if preset != "constrained" else 0.5]) + \
                np.array([0.0, 0.0 if preset != "constrained" else 0.5 * arm.reach])
            rec = reach_record(ctl, ctl.reach(t))
            statuses[rec["status"]] = statuses.get(rec["status"], 0) + 1
            check_motion(rec["trajectory_rad"], rec["lengths"], ring, d["obstacles"])
            if rec["status"] == "reached":
                assert rec["displacement"] <= rec["tolerance"]
            assert rec["settings"]["scene"] == cmlarm.scenes.planar.scene_to_dict(ctl.scene)
    assert statuses.get("reached", 0) >= 5, statuses  # the obstacles leave most targets reachable
    print(preset, statuses)


BENCHMARK = Path(__file__).resolve().parents[2] / "docs" / "results" / "obstacles.jsonl"


def test_every_pose_and_motion_of_the_committed_benchmark_is_clear():
    """docs/results/obstacles.jsonl (`cmlarm experiment obstacles`): each record's scene and executed trajectory,
    re-checked here; a reach reported reached ends within its tolerance of its target by this file's kinematics."""
    records = [json.loads(line) for line in BENCHMARK.read_text().splitlines()]
    assert {r["arm"] for r in records} == {"paper", "constrained", "ring6", "track", "3d", "3d-boxes", "3d-track"}
    for a, b in zip(records, records[1:]):  # the ticks follow each other
        if a["arm"] == b["arm"] == "track" and a["scene"] == b["scene"]:
            assert b["trajectory_rad"][0] == a["trajectory_rad"][-1]
    for r in records:
        if r["arm"].startswith("3d"):
            continue  # spheres and boxes: tests/scenes/test_scene3d.py
        ring = np.array([r["arm"] != "constrained"] * len(r["lengths"]))
        check_motion(r["trajectory_rad"], r["lengths"], ring, r["scene_spec"]["obstacles"])
        if r["status"] == "reached":
            end = joints(r["lengths"], np.array(r["trajectory_rad"][-1]))[-1]
            assert np.linalg.norm(end - r["target"]) <= r["tolerance"] + 1e-9
        if r["reachable"] is False:
            assert r["status"] != "reached"


def test_ticks_follow_a_path_past_a_moving_obstacle():
    ctl = cmlarm.make_controller("paper", seed=2)
    ring = np.array([True] * 3)
    lengths = ctl.arm.lengths
    path = paths.circle((0.0, 0.0), 2.0, 0.04, 120)
    ctl.reach(path[0])
    reached = 0
    for k, t in enumerate(path):
        d = {"type": "circle", "center": [-2.0 + 0.02 * k, -1.0], "radius": 0.2}  # drifting right, below the path
        shapes = [polygon(d)]
        ctl.scene = cmlarm.Scene(RADIUS, [cmlarm.Shape("circle", d["center"], radius=0.2)])
        if not all(LineString(ctl.arm.joints(ctl.current)).distance(s) > RADIUS for s in shapes):
            continue  # it moved into the arm: this tick cannot start free
        r = ctl.track(t)
        poses = [list(ctl.arm.angles(c)) for c in r.trajectory]
        check_motion(poses, lengths, ring, [d])
        reached += bool(r.success)
    assert reached > 60


def test_ticks_go_round_obstacles_by_the_cmls():
    """A tick whose candidates have no clear schedule of the plain plans may take one the CMLs, blocked where the
    arm would collide, make round the obstacles: ticks along half circles among random scenes, some going round,
    every pose and motion clear, each a segment at a time."""
    from cmlarm.lab.experiments.obstacles import random_scene as scene_near

    rng = np.random.default_rng(7)
    went_round = 0
    for _ in range(12):
        ctl = cmlarm.make_controller("paper", seed=4)
        rho, a0 = rng.uniform(0.3, 0.9) * ctl.arm.reach, rng.uniform(-math.pi, math.pi)
        path = [[rho * math.cos(a), rho * math.sin(a)] for a in a0 + math.pi * np.arange(30) / 29]
        d = scene_near(rng, ctl.arm.reach, int(rng.integers(2, 9)))
        for o in d["obstacles"][: (len(d["obstacles"]) + 1) // 2]:
            o["center"] = (np.asarray(path[int(rng.integers(0, 30))]) + rng.uniform(-0.4, 0.4, 2)).tolist()
        shapes = [polygon(o) for o in d["obstacles"]]
        if not all(LineString(ctl.arm.joints(ctl.current)).distance(s) > RADIUS for s in shapes) or \
                any(s.distance(Point(0, 0)) <= 0.4 for s in shapes):
            continue
        ctl.scene = cmlarm.scenes.planar.scene_from_dict(d)
        for t in path:
            r = ctl.track(t)
            poses = [list(ctl.arm.angles(c)) for c in r.trajectory]
            check_motion(poses, ctl.arm.lengths, np.array([True] * 3), d["obstacles"])
            if r.schedule.startswith("round the obstacles"):
                went_round += 1
                moved = np.array([np.flatnonzero(np.subtract(b, a)) for a, b in zip(r.trajectory, r.trajectory[1:])])
                assert moved.shape[1] == 1  # one segment a step
                assert r.state_steps == len(r.trajectory) - 1
    assert went_round >= 3, went_round


@pytest.mark.parametrize("preset", ["paper", "ring6"])
def test_a_floor_keeps_every_joint_above_it_in_reaches_and_ticks(preset, tmp_path):
    """A floor in the scene (the constrained arm's floor, for any arm, with the links' thickness): no joint beyond
    the base comes within the link radius of it in any pose or motion of random reaches and of ticks, checked by
    this file's own kinematics; a target below it is not reached; the file round-trips; the picture draws it."""
    from cmlarm.scenes.planar import load_scene, scene_from_dict, scene_to_dict

    d = {"link_radius": RADIUS, "obstacles": [{"type": "floor", "height": -0.3},
                                              {"type": "circle", "center": [0.8, 1.6], "radius": 0.25}]}
    (tmp_path / "floor.json").write_text(json.dumps(d))
    assert scene_to_dict(load_scene(str(tmp_path / "floor.json"))) == d
    ctl = cmlarm.make_controller(preset, seed=3)
    ctl.scene = scene_from_dict(d)
    ring = np.array([s.ring for s in ctl.arm.spec.segments])
    rng = np.random.default_rng(8)
    reached = 0
    for _ in range(12):
        t = rng.uniform([-ctl.arm.reach, -0.25], [ctl.arm.reach, ctl.arm.reach])
        rec = reach_record(ctl, ctl.reach(t))
        check_motion(rec["trajectory_rad"], rec["lengths"], ring, d["obstacles"])
        reached += rec["status"] == "reached"
    assert reached >= 6
    below = ctl.reach([1.0, -1.0])  # under the floor: no joint may go there
    assert str(below.status) != "reached" and np.asarray(ctl.arm.joints(below.indices))[1:, 1].min() > -0.3 + RADIUS
    for t in paths.circle((0.0, 0.6), 1.2, 0.05, 40):  # a circle dipping under the floor
        r = ctl.track(t)
        check_motion([list(ctl.arm.angles(c)) for c in r.trajectory], ctl.arm.lengths, ring, d["obstacles"])
    from cmlarm.plots.arm import plot_reach

    plot_reach(rec, rec["lengths"], str(tmp_path / "r.png"))
    assert (tmp_path / "r.png").stat().st_size > 10_000


def test_a_scene_the_controller_cannot_check_is_refused_and_an_empty_one_is_none():
    ctl = cmlarm.make_controller("paper")
    with pytest.raises(ValueError, match="link radius of 0"):
        ctl.scene = cmlarm.Scene(0.0, [cmlarm.Shape("circle", [2, 2], radius=0.3)])
    ctl.scene = cmlarm.Scene(0.0, [])
    assert ctl.reach([1.5, 1.2]).status == cmlarm.ReachStatus.reached
    assert "scene" not in reach_record(ctl, ctl.reach([1.0, 1.0]))["settings"]


def test_a_target_inside_an_obstacle_is_not_reached_and_says_so():
    ctl = cmlarm.make_controller("paper")
    ctl.scene = cmlarm.Scene(RADIUS, [cmlarm.Shape("circle", [2.0, 2.0], radius=0.2),
                                      cmlarm.Shape("circle", [-1.5, 1.0], radius=0.4)])
    r = ctl.reach([-1.5, 1.0])
    assert str(r.status) != "reached"
    assert r.reason.startswith("the target is inside obstacles[1]"), r.reason
    assert ctl.scene.free(ctl.arm.joints(r.indices))


def test_an_obstacle_on_the_base_is_refused_and_an_arm_in_contact_is_blocked_saying_where():
    ctl = cmlarm.make_controller("paper")
    with pytest.raises(ValueError, match="obstacles\\[1\\] contains the arm's base"):
        ctl.scene = cmlarm.Scene(RADIUS, [cmlarm.Shape("circle", [2, 2], radius=0.2),
                                          cmlarm.Shape("box", [0.1, 0.0], size=[0.1, 0.1])])
    ctl.scene = cmlarm.Scene(RADIUS, [cmlarm.Shape("circle", [2.5, 0.0], radius=0.2)])  # moved into the arm
    start = list(ctl.current)
    r = ctl.reach([0.0, 2.0])
    assert str(r.status) == "blocked" and r.reason.startswith("the arm touches obstacles[0] where it stands"), r.reason
    assert list(r.indices) == start


def paper_in_random_scenes(rng, tries):
    """Up to `tries` paper arms (seed 11), each in a random scene of 1-8 obstacles (the benchmark's) its start is
    clear of: (controller, scene dict)."""
    from cmlarm.lab.experiments.obstacles import random_scene
    from cmlarm.scenes.planar import scene_from_dict

    for _ in range(tries):
        ctl = cmlarm.make_controller("paper", seed=11)
        d = random_scene(rng, 3.0, int(rng.integers(1, 9)))
        ctl.scene = scene_from_dict(d)
        if ctl.scene.free(ctl.arm.joints(ctl.current)):
            yield ctl, d


def test_a_walled_off_configuration_gives_way_to_another_and_the_record_says_so():
    """Where the factorizer's configuration cannot be got to, a detour to another within the tolerance; the
    reason names the distance the arm ended at, not the factorizer's."""
    from cmlarm.lab.experiments.obstacles import free_graph

    rng = np.random.default_rng(12)
    seen = 0
    for ctl, _ in paper_in_random_scenes(rng, 200):
        reachable = free_graph(ctl)
        r = ctl.reach(rng.uniform(-3, 3, 2))
        if "walled off" in r.reason:
            seen += 1
            assert str(r.status) == "reached" and r.displacement <= ctl.config.tolerance
            assert r.reason.startswith(f"reached within {r.displacement:.4g}"), r.reason
            assert tuple(r.factorization.indices) not in reachable  # truly walled off
            assert tuple(r.indices) in reachable
        if seen >= 2:
            break
    assert seen >= 1


def test_the_cmls_go_round_the_obstacles_one_segment_after_another():
    """Where no schedule of the plain plans is clear, each segment's CML, blocked where the arm would collide given
    where the others stand, plans round them: a clear motion, one segment at a time all the way to its goal, within
    1.2x of the fewest steps any motion could take or no longer than the shortest free path."""
    from cmlarm.lab.experiments.obstacles import free_graph
    from cmlarm.scenes.planar import scene_from_dict

    rng = np.random.default_rng(12)
    seen, long_way = 0, 0
    for ctl, d in paper_in_random_scenes(rng, 300):
        rec = reach_record(ctl, ctl.reach(rng.uniform(-3, 3, 2)))
        if not rec["schedule"].startswith("round the obstacles"):
            continue
        seen += 1
        assert not ctl.arm.any_blocked  # the blocks were the motion's own
        check_motion(rec["trajectory_rad"], rec["lengths"], np.array([True] * 3), d["obstacles"])
        sizes = np.array(ctl.arm.sizes)
        states = np.array([[round(a / (2 * math.pi / m)) % m for a, m in zip(q, sizes)] for q in rec["trajectory_rad"]])
        steps = np.abs(np.diff(states, axis=0))
        steps = np.minimum(steps, sizes - steps)
        assert np.all(steps.sum(axis=1) == 1)  # one segment, one state, per step
        mover = np.argmax(steps, axis=1)
        runs = [int(k) for i, k in enumerate(mover) if i == 0 or k != mover[i - 1]]
        assert len(runs) == len(set(runs))  # each segment moves once, all the way, one after another
        order = rec["schedule"].split("another: ")[1].split(";")[0]
        assert runs == [int(k) for k in order.split(", ") if (states[0][int(k)] != states[-1][int(k)])], (runs, order)
        fewest = int(sum(min(abs(a - b), m - abs(a - b)) for a, b, m in zip(states[0], states[-1], sizes)))
        long_way += rec["steps"] > fewest
        again = cmlarm.make_controller("paper", seed=11)
        again.scene = scene_from_dict(d)
        optimum = free_graph(again)[tuple(rec["indices"])]
        assert rec["steps"] >= optimum and (rec["steps"] * 5 <= fewest * 6 or rec["steps"] <= optimum), \
            (rec["steps"], fewest, optimum)
        if seen >= 6 and long_way:
            break
    assert seen >= 6 and long_way >= 1  # and at least one segment went the other way round a block


#: A scene (drawn at random once) in which neither the paper arm's plans in parallel nor one segment after another
#: get from its start to the configuration of TARGET without touching an obstacle, and a detour does.
DETOUR_SCENE = {"link_radius": 0.05, "obstacles": [
    {"type": "circle", "center": [1.392, 0.686], "radius": 0.280},
    {"type": "box", "center": [-2.904, 1.548], "size": [0.565, 0.133], "angle": 2.145},
    {"type": "circle", "center": [-2.600, -0.934], "radius": 0.342},
    {"type": "circle", "center": [0.373, -1.447], "radius": 0.322},
    {"type": "circle", "center": [-1.645, -2.253], "radius": 0.247},
    {"type": "box", "center": [0.325, 1.858], "size": [0.244, 0.306], "angle": 1.999}]}
TARGET = [0.759, 2.754]


def detour_controller(**config):
    from cmlarm.scenes.planar import scene_from_dict

    ctl = cmlarm.make_controller("paper", seed=1, **config)
    ctl.scene = scene_from_dict(DETOUR_SCENE)
    return ctl


def test_a_detour_through_the_product_graph_when_no_schedule_is_free():
    ctl = detour_controller()
    rec = reach_record(ctl, ctl.reach(TARGET))
    assert rec["status"] == "reached" and rec["schedule"].startswith("detour"), (rec["status"], rec["schedule"])
    check_motion(rec["trajectory_rad"], rec["lengths"], np.array([True] * 3), DETOUR_SCENE["obstacles"])
    # one segment, one state, per step: a path along the CMLs' graphs (rings)
    steps = np.abs(np.diff(np.array([[round(a / (2 * math.pi / m)) % m for a, m in zip(q, ctl.arm.sizes)]
                                     for q in rec["trajectory_rad"]]), axis=0))
    steps = np.minimum(steps, np.array(ctl.arm.sizes) - steps)
    assert np.all(steps.sum(axis=1) == 1)
    # a shortest such path: as many steps as the breadth-first search over free configurations and moves needs
    from cmlarm.lab.experiments.obstacles import free_graph

    again = detour_controller()
    assert rec["steps"] == free_graph(again)[tuple(rec["indices"])]


def test_the_detours_budget_is_enforced_and_said():
    for config, words in (({"detour_nodes": 5}, "it holds detour_nodes = 5 configurations"),
                          ({"detour_seconds": 1e-9, "detour_nodes": 10 ** 9}, "it ran for detour_seconds = 1")):
        ctl = cmlarm.Controller(cmlarm.Arm(cmlarm.arm_spec("paper", seed=1)),
                                cmlarm.ReachConfig(factorize=cmlarm.FactorizeConfig(seed=1), **config))
        from cmlarm.scenes.planar import scene_from_dict

        ctl.scene = scene_from_dict(DETOUR_SCENE)
        r = ctl.reach(TARGET)
        assert str(r.status) == "blocked" and "budget" in r.reason and words in r.reason, r.reason
        assert list(r.indices) == list(r.start)  # it stays
        if "detour_seconds" in config and config["detour_seconds"] < 1:  # the CMLs' motion keeps to it too
            assert "nor do the CMLs with the colliding states blocked (it ran for detour_seconds = 1" in r.reason, r.reason
    with pytest.raises(ValueError, match="detour_nodes"):
        cmlarm.ReachConfig(detour_nodes=0)
    rec = cmlarm.ReachConfig(detour_seconds=None).to_dict()  # no limit: JSON's null, not inf
    assert rec["detour_seconds"] is None and json.dumps(rec, allow_nan=False)
    with pytest.raises(ValueError, match="detour_seconds"):
        cmlarm.ReachConfig(detour_seconds=0)


def test_cli_reach_and_track_with_a_scene(tmp_path, capsys):
    from cmlarm.cli import main

    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(DETOUR_SCENE))
    assert main(["reach", *map(str, TARGET), "--seed", "1", "--scene", str(scene), "--json", "--plot",
                 str(tmp_path / "r.png")]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["settings"]["scene"]["obstacles"][0]["radius"] == 0.28 and rec["schedule"].startswith("detour")
    assert main(["track", "--circle", "0,0,2.2", "--ticks", "20", "--scene", str(scene), "--quiet", "--plot",
                 str(tmp_path / "t.png")]) in (0, 1)
    assert (tmp_path / "t.png").stat().st_size > 10_000
    for argv, message in ((["reach", "1", "1", "1", "--scene", str(scene)], "a 3D target (X Y Z) takes spheres"),
                          (["reach", "1", "1", "--scene", str(tmp_path / "none.json")], "cannot read"),
                          (["reach", "0.18", "-0.13", "-0.27", "--robot", "a1-fr", "--scene", str(scene)],
                           "a planar arm's obstacles; a 3D target (X Y Z) takes spheres and boxes")):
        assert main(argv) == 2
        assert message in capsys.readouterr().err
    touching = tmp_path / "touch.json"
    touching.write_text(json.dumps({"link_radius": 0.05, "obstacles": [{"type": "circle", "center": [2.0, 0.0], "radius": 0.2}]}))
    assert main(["reach", "1", "1", "--scene", str(touching)]) == 2
    assert "obstacles[0]" in capsys.readouterr().err
