"""Spheres and boxes about the 3D arm (cmlarm.Scene3D, Arm3D.scene): every pose and motion of its reaches checked
by the capsule oracle of capsules.py (forward kinematics of the paper's base written there, each link's distance to a
sphere by projection and to a box by a golden-section search along the link), an obstacle's trace in a plane
against the 3D distance, the scene file's spheres and boxes, refusals."""

import json
import math
import os
from pathlib import Path

import cmlarm
import numpy as np
import pytest
from capsules import RADIUS, chain, check_record, gap, random_boxes, random_spheres
from cmlarm.scenes.planar import load_scene, scene_from_dict, scene_to_dict


@pytest.mark.parametrize("kind", ["spheres", "boxes"])
def test_reaches_among_random_obstacles_never_touch_one(kind):
    rng = np.random.default_rng(7)
    arm = cmlarm.Arm3D(base_states=360, seed=3)
    orders, statuses = {}, {}
    for n in (1, 3, 6):
        d = (random_spheres if kind == "spheres" else random_boxes)(rng, n)
        scene = scene_from_dict(d)
        arm.reset()
        start = arm.pose(arm.controller.current, arm.base.node_angles[arm.base_index])
        if not scene.free(start):
            continue
        arm.scene = scene
        for _ in range(8):
            t = rng.uniform([-2.5, -2.5, 0.1], [2.5, 2.5, 2.5])
            rec = arm.reach(t).to_dict()
            orders[rec["base_order"]] = orders.get(rec["base_order"], 0) + 1
            statuses[rec["status"]] = statuses.get(rec["status"], 0) + 1
            assert rec["settings"]["scene"] == d
            check_record(rec)
            if rec["status"] == "reached":
                end = chain(rec["lengths"], rec["trajectory_rad"][-1])[-1]
                assert np.linalg.norm(end - t) <= rec["tolerance"] + 1e-9
            if rec["base_order"] == "held":
                assert rec["status"] == "blocked" and rec["steps"] == 0 and rec["indices"] == rec["start"]
    assert statuses.get("reached", 0) >= 8, statuses
    assert orders.get("turn first", 0) >= 4, orders
    print(orders, statuses)


def test_a_turn_that_would_sweep_the_hand_through_a_sphere_moves_the_arm_first():
    arm = cmlarm.Arm3D(base_states=360, seed=3)
    start = arm.pose(arm.controller.current, 0.0)
    # a sphere on the hand's circle, half a radian round: a turn past it with the arm as it stands sweeps the hand
    # through it; the target, low and near the axis at a quarter turn, folds the arm clear of it
    hand = start[-1]
    c = np.array([hand[0] * math.cos(0.5), hand[0] * math.sin(0.5), hand[2]])
    arm.scene = cmlarm.Scene3D(RADIUS, [cmlarm.Sphere(c, 0.2)])
    rec = arm.reach([0.0, 0.8, 0.3]).to_dict()
    check_record(rec)
    assert rec["base_order"] == "move first" and rec["status"] == "reached", (rec["base_order"], rec["reason"])
    poses = np.asarray(rec["trajectory_rad"])
    turning = np.flatnonzero(np.abs(np.diff(poses[:, 0])) > 0)
    moving = np.flatnonzero(np.any(np.abs(np.diff(poses[:, 1:], axis=0)) > 0, axis=1))
    assert poses[0, 0] == 0.0 and moving.size and turning.size and moving.max() < turning.min()  # the arm, then the base


def test_the_turn_is_checked_between_the_base_states():
    """A coarse base (16 states): a small sphere on the hand's circle halfway between two states touches no pose
    at a state, only the motion between them."""
    arm = cmlarm.Arm3D(base_states=16, seed=3)
    start = arm.pose(arm.controller.current, 0.0)
    hand, half = start[-1], math.pi / 16
    c = np.array([hand[0] * math.cos(half), hand[0] * math.sin(half), hand[2]])
    assert gap(chain(arm.controller.arm.lengths, [2 * half] + list(arm.controller.arm.angles(arm.controller.current))),
               [{"center": c, "radius": 0.08}]) > RADIUS  # clear at the next state
    arm.scene = cmlarm.Scene3D(RADIUS, [cmlarm.Sphere(c, 0.08)])
    start_cfg = list(arm.controller.current)
    rec = arm.reach([0.0, 2.0, 1.0]).to_dict()
    check_record(rec)
    assert rec["base_order"] in ("move first", "held"), rec["base_order"]
    if rec["base_order"] == "held":
        assert list(arm.controller.current) == start_cfg and arm.base_index == 0


def test_reasons_name_the_scenes_spheres_not_the_planes_circles():
    arm = cmlarm.Arm3D(base_states=360)
    # obstacles[0] misses the plane at 45 degrees; the target lies inside obstacles[1]
    arm.scene = cmlarm.Scene3D(RADIUS, [cmlarm.Sphere([-2.0, 1.0, 1.0], 0.3), cmlarm.Sphere([1.2, 1.2, 0.4], 0.3)])
    rec = arm.reach([1.2, 1.2, 0.45]).to_dict()
    assert rec["status"] != "reached"
    assert "the target is inside obstacles[1]" in rec["reason"] and "obstacles[0]" not in rec["reason"], rec["reason"]


def test_a_sphere_grazing_the_plane_by_the_shoulder_holds_the_reach_naming_it():
    arm = cmlarm.Arm3D(base_states=360)
    start_cfg = list(arm.controller.current)
    # 0.145 off the x-z plane, 0.0518 clear of the vertical first link: its circle in that plane (cautious, radius
    # 1e-9) lies 0.045 from the base, within the link radius
    arm.scene = cmlarm.Scene3D(RADIUS, [cmlarm.Sphere([2.0, -2.0, 2.0], 0.1), cmlarm.Sphere([0.045, 0.145, 0.0], 0.1)])
    assert arm.scene.free(arm.pose(start_cfg, 0.0))
    rec = arm.reach([1.5, 0.0, 1.0]).to_dict()
    assert rec["status"] == "blocked" and rec["base_order"] == "held" and rec["steps"] == 0
    assert rec["reason"].startswith("obstacles[1]'s trace in the plane at 0 rad comes within the link radius"), rec["reason"]
    assert list(arm.controller.current) == start_cfg and arm.base_index == 0


def test_a_scene_on_the_plane_controller_is_put_back_after_a_reach():
    arm = cmlarm.Arm3D(base_states=360)
    mine = cmlarm.Scene(RADIUS, [cmlarm.Shape("circle", [2.4, 2.4], radius=0.05)])
    arm.controller.scene = mine
    arm.scene = cmlarm.Scene3D(RADIUS, [cmlarm.Sphere([1.0, 1.0, 1.0], 0.3)])
    arm.reach([1.5, 0.5, 1.0])
    assert cmlarm.scenes.planar.scene_to_dict(arm.controller.scene) == cmlarm.scenes.planar.scene_to_dict(mine)
    with pytest.raises(AttributeError):
        arm.scene.obstacles.append(cmlarm.Sphere([0, 0, 3], 0.1))  # a scene is fixed: build another


def test_the_sphere_circle_of_a_plane_touches_exactly_where_the_sphere_does():
    rng = np.random.default_rng(2)
    for _ in range(200):
        c, r = rng.uniform(-1, 1, 3), float(rng.uniform(0.05, 0.5))
        scene = cmlarm.Scene3D(RADIUS, [cmlarm.Sphere(c, r)])
        phi = float(rng.uniform(-math.pi, math.pi))
        origin = np.zeros(3)
        eu, ev = np.array([math.cos(phi), math.sin(phi), 0.0]), np.array([0.0, 0.0, 1.0])
        plane, which = scene.plane_scene(origin, eu, ev)
        seg = rng.uniform(-1.5, 1.5, (2, 2))
        lifted = seg[:, :1] * eu + seg[:, 1:] * ev
        exact = gap(lifted, [{"center": c, "radius": r}]) > RADIUS
        if abs(gap(lifted, [{"center": c, "radius": r}]) - RADIUS) < 1e-9:
            continue  # on the surface: either answer is right to rounding
        assert plane.free(seg) == exact == scene.free(lifted)
        assert which in ([], [0])


def test_the_scene_file_reads_spheres_and_refuses_what_is_wrong(tmp_path):
    d = {"link_radius": 0.05, "obstacles": [{"type": "sphere", "center": [1, 1, 1], "radius": 0.3}]}
    path = tmp_path / "s.json"
    path.write_text(json.dumps(d))
    scene = load_scene(str(path))
    assert isinstance(scene, cmlarm.Scene3D) and scene_to_dict(scene) == {
        "link_radius": 0.05, "obstacles": [{"type": "sphere", "center": [1.0, 1.0, 1.0], "radius": 0.3}]}
    bad = [
        ({"type": "sphere", "center": [1, 1], "radius": 0.3}, r"obstacles\[0\]\.center: .* three numbers"),
        ({"type": "sphere", "center": [1, 1, float("nan")], "radius": 0.3}, r"obstacles\[0\]\.center\[2\]: .* finite"),
        ({"type": "sphere", "center": [1, 1, 1], "radius": 0}, r"obstacles\[0\]\.radius: is 0; must be finite and > 0"),
        ({"type": "sphere", "center": [1, 1, 1], "radius": 0.2, "size": [1, 1]}, r"unknown keys \['size'\]"),
    ]
    for shape, message in bad:
        with pytest.raises(ValueError, match=message):
            scene_from_dict({"link_radius": 0.05, "obstacles": [shape]})
    with pytest.raises(ValueError, match=r"obstacles\[1\]: a planar circle beside a 3D sphere"):
        scene_from_dict({"link_radius": 0.05, "obstacles": [d["obstacles"][0],
                                                            {"type": "circle", "center": [1, 1], "radius": 0.2}]})
    with pytest.raises(ValueError, match="link_radius: is 0 with obstacles"):
        scene_from_dict({"link_radius": 0, "obstacles": d["obstacles"]})
    with pytest.raises(ValueError, match="center: must be a point"):
        cmlarm.Sphere([0, 0], 1.0)
    with pytest.raises(ValueError, match="radius: is -1"):
        cmlarm.Sphere([0, 0, 0], -1)
    with pytest.raises(TypeError, match="cmlarm.Sphere and cmlarm.Box3D obstacles"):
        cmlarm.Scene3D(0.05, [cmlarm.Shape("circle", [1, 1], radius=0.2)])


def test_a_3d_arm_refuses_a_planar_scene_and_an_empty_scene_is_none():
    arm = cmlarm.Arm3D()
    with pytest.raises(TypeError, match="a cmlarm.Scene is a planar arm's"):
        arm.scene = cmlarm.Scene(RADIUS, [cmlarm.Shape("circle", [1, 1], radius=0.2)])
    arm.scene = cmlarm.Scene3D(RADIUS, [])
    assert arm.scene is None


@pytest.mark.parametrize("kind", ["spheres", "boxes"])
def test_ticks_among_random_obstacles_never_touch_one_and_chain(kind):
    """A 3D arm tracking a circle among random obstacles: every tick's poses and motions clear by this file's
    check, each tick starting where the last ended; held ticks move nothing and say so."""
    rng = np.random.default_rng(11)
    arm = cmlarm.Arm3D(base_states=360, seed=3)
    lengths = arm.controller.arm.lengths
    statuses = {}
    for n in (2, 5):
        arm.reset()
        standing = arm.pose(arm.controller.current, arm.base.node_angles[arm.base_index])
        d = (random_spheres if kind == "spheres" else random_boxes)(rng, n)
        while not scene_from_dict(d).free(standing):
            d = (random_spheres if kind == "spheres" else random_boxes)(rng, n)
        arm.scene = scene_from_dict(d)
        last = None
        for k in range(40):
            a = 2 * math.pi * k / 40
            rec = arm.track([1.6 * math.cos(a), 1.6 * math.sin(a), 1.0 + 0.4 * math.sin(2 * a)]).to_dict()
            statuses[rec["status"]] = statuses.get(rec["status"], 0) + 1
            assert rec["settings"]["scene"] == d
            check_record(rec, lengths=lengths)
            if last is not None:
                assert rec["trajectory_rad"][0] == last  # from where the last tick left the arm
            last = rec["trajectory_rad"][-1]
            if rec.get("base_order") == "held":
                assert rec["status"] == "blocked" and rec["state_steps"] == 0 and rec["indices"] == rec["start"]
                assert rec["reason"].endswith("; nothing moved")
            if rec["status"] == "reached":
                end = chain(lengths, rec["trajectory_rad"][-1])[-1]
                assert np.linalg.norm(end - rec["target"]) <= rec["tolerance"] + 1e-9
    assert statuses.get("reached", 0) >= 40, statuses


def test_a_moving_sphere_is_honoured_tick_by_tick():
    """The scene changes between ticks (a sphere coming down onto the arm's path): each tick's poses are clear of
    the sphere where it is at that tick."""
    arm = cmlarm.Arm3D(base_states=360, seed=3)
    lengths = arm.controller.arm.lengths
    reached = 0
    for k in range(30):
        sphere = cmlarm.Sphere([1.2, 0.6, 2.6 - 0.05 * k], 0.3)
        arm.scene = cmlarm.Scene3D(RADIUS, [sphere])
        if not arm.scene.free(arm.pose(arm.controller.current, arm.base.node_angles[arm.base_index])):
            break  # it came down onto the arm: a tick now is held, tested elsewhere
        a = 0.5 + 0.02 * k
        rec = arm.track([1.6 * math.cos(a), 1.6 * math.sin(a), 1.2]).to_dict()
        check_record(rec, [sphere.to_dict()], lengths=lengths)
        reached += rec["status"] == "reached"
    assert k >= 10 and reached >= 10, (k, reached)


def test_an_arm_standing_in_a_sphere_is_held_saying_which():
    arm = cmlarm.Arm3D(base_states=360)
    p = arm.pose(arm.controller.current, 0.0)
    arm.scene = cmlarm.Scene3D(RADIUS, [cmlarm.Sphere([5, 5, 5], 0.1), cmlarm.Sphere(p[2], 0.1)])
    rec = arm.reach([1.0, 1.0, 1.0]).to_dict()
    assert rec["status"] == "blocked" and rec["base_order"] == "held" and rec["steps"] == 0
    assert rec["reason"] == "the arm touches obstacles[1] where it stands; nothing moved"
    assert rec["indices"] == rec["start"] and len(rec["trajectory_rad"]) == 1
    assert list(arm.controller.current) == rec["start"][1:] and arm.base_index == rec["start"][0]


def test_cli_reach_among_spheres(tmp_path, capsys):
    from cmlarm.cli import main

    path = tmp_path / "spheres.json"
    path.write_text(json.dumps({"link_radius": 0.05, "obstacles": [{"type": "sphere", "center": [1.0, 1.0, 1.0],
                                                                     "radius": 0.3}]}))
    plot = tmp_path / "r.png"
    assert main(["reach", "1.5", "0.5", "1.0", "--scene", str(path), "--json", "--plot", str(plot)]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["settings"]["scene"]["obstacles"][0]["type"] == "sphere" and plot.stat().st_size > 0
    check_record(rec)
    assert main(["reach", "1.5", "0.5", "--scene", str(path)]) == 2
    assert "holds spheres or boxes of three coordinates, a 3D arm's obstacles" in capsys.readouterr().err
    track = tmp_path / "t.jsonl"
    # a circle passing 0.3 below the sphere: every tick reached, none touching it
    assert main(["track", "--circle", "0,0,1.5,0.4", "--ticks", "20", "--scene", str(path), "--out", str(track)]) == 0
    capsys.readouterr()
    ticks = [json.loads(line) for line in track.read_text().splitlines()]
    assert len(ticks) == 20 and all(t["settings"]["scene"]["obstacles"][0]["type"] == "sphere" for t in ticks)
    for t in ticks:
        check_record(t, lengths=cmlarm.Arm3D().controller.arm.lengths)  # the CLI's 3D arm: the constrained arm
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({"link_radius": 0.05, "obstacles": []}))
    assert main(["reach", "1.5", "0.5", "1.0", "--scene", str(empty), "--json"]) == 0  # an empty scene is either arm's
    assert main(["reach", "1.5", "0.5", "--scene", str(empty), "--json"]) == 0


#: Which of the committed records the capsule check re-checks: every 5th, or with CMLARM_HYPOTHESIS=thorough all
#: (the check of all 900 took 3 minutes of a CI run; each was re-checked in full when it was committed).
CHECK_EVERY = 1 if os.environ.get("CMLARM_HYPOTHESIS") == "thorough" else 5


def test_every_pose_and_motion_of_the_committed_3d_benchmark_is_clear():
    """docs/results/obstacles.jsonl's 3D arm (`cmlarm experiment obstacles`: its reaches among spheres, among boxes,
    its ticks among both): each record's obstacles and trajectory re-checked here; a reach or tick reported reached
    ends within its tolerance by this file's kinematics."""
    path = Path(__file__).resolve().parents[2] / "docs" / "results" / "obstacles.jsonl"
    records = [r for r in map(json.loads, path.read_text().splitlines()) if r["arm"] in ("3d", "3d-boxes", "3d-track")]
    assert all(sum(r["arm"] == a for r in records) >= 100 for a in ("3d", "3d-boxes", "3d-track"))
    ticks = [r for r in records if r["arm"] == "3d-track"]
    for a, b in zip(ticks, ticks[1:]):  # the tracking arm's ticks follow each other within a scene
        if a["scene"] == b["scene"]:
            assert b["trajectory_rad"][0] == a["trajectory_rad"][-1]
    for k, r in enumerate(records):
        if k % CHECK_EVERY == 0:  # the capsule check in Python is slow: every 5th record (thorough: every one)
            check_record(r, r["scene_spec"]["obstacles"])
        if r["status"] == "reached":
            end = chain(r["lengths"], r["trajectory_rad"][-1])[-1]
            assert np.linalg.norm(end - r["target"]) <= r["tolerance"] + 1e-9


def test_the_guides_example_scene_and_command(capsys):
    """docs/guide/obstacles.md and the README: `cmlarm reach 1.5 0.5 1.0 --scene docs/examples/spheres-small.json`,
    the same among boxes-small.json, and the 3D tick's circle among the spheres."""
    from cmlarm.cli import main

    path = Path(__file__).resolve().parents[2] / "docs" / "examples" / "spheres-small.json"
    assert isinstance(load_scene(str(path)), cmlarm.Scene3D)
    assert main(["reach", "1.5", "0.5", "1.0", "--scene", str(path), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["status"] == "reached" and rec["base_order"] == "turn first"
    check_record(rec)
    boxes = Path(__file__).resolve().parents[2] / "docs" / "examples" / "boxes-small.json"
    assert [type(o).__name__ for o in load_scene(str(boxes)).obstacles] == ["Box3D", "Box3D", "Sphere"]
    assert main(["reach", "1.5", "0.5", "1.0", "--scene", str(boxes), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["status"] == "reached"
    check_record(rec)
    assert main(["track", "--circle", "0,0,1.5,0.4", "--ticks", "60", "--scene", str(path), "--json"]) == 0
