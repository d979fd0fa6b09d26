"""Spheres and boxes about the 3D arm (cmlarm.Scene3D, Arm3D.scene): every pose and motion of its reaches checked
by a test of this file's own (forward kinematics of the paper's base written here, each link's distance to a
sphere by projection and to a box by a golden-section search along the link), an obstacle's trace in a plane
against the 3D distance, the scene file's spheres and boxes, refusals."""

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

import cmlarm
from cmlarm.scene import load_scene, scene_from_dict, scene_to_dict

RADIUS = 0.05


def chain(lengths, poses):
    """(..., n + 1, 3): the joints of paper-base poses (..., [azimuth, absolute plane angles...])."""
    poses = np.asarray(poses, float)
    phi, q = poses[..., :1], poses[..., 1:]
    zero = np.zeros(q.shape[:-1] + (1,))
    u = np.concatenate([zero, np.cumsum(np.asarray(lengths) * np.cos(q), axis=-1)], axis=-1)
    v = np.concatenate([zero, np.cumsum(np.asarray(lengths) * np.sin(q), axis=-1)], axis=-1)
    return np.stack([u * np.cos(phi), u * np.sin(phi), v], axis=-1)


def rotation(rpy):
    """Roll, pitch, yaw about the fixed x, y, z axes: the product Rz Ry Rx of the three turns."""
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def box_gap(a, b, box):
    """(...,): the distance of the links a -> b (..., 3) to a box: the distance of a point to the box (clamped in
    the box's frame) is convex along a link, so a golden-section search of 100 steps finds its least."""
    c, half, turn = np.asarray(box["center"], float), 0.5 * np.asarray(box["size"], float), rotation(box.get("rotation", (0, 0, 0)))
    a, b = (np.asarray(a, float) - c) @ turn, (np.asarray(b, float) - c) @ turn  # into the box's frame

    def dist(t):
        return np.linalg.norm(np.maximum(np.abs(a + t[..., None] * (b - a)) - half, 0.0), axis=-1)

    lo, hi = np.zeros(a.shape[:-1]), np.ones(a.shape[:-1])
    g = (math.sqrt(5) - 1) / 2
    for _ in range(100):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        left = dist(m1) <= dist(m2)
        hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
    return np.minimum.reduce([dist(lo), dist(np.zeros_like(lo)), dist(np.ones_like(lo))])


def gap(points, obstacles):
    """(...,): the least distance of the chains through `points` (..., k, 3) to an obstacle's surface (a sphere:
    each link's nearest point to its centre by projection, clipped to the link; a box: box_gap)."""
    p = np.asarray(points, float)
    a, b = p[..., :-1, :], p[..., 1:, :]
    out = np.inf
    for s in obstacles:
        if s.get("type") == "box":
            out = np.minimum(out, box_gap(a, b, s).min(axis=-1))
            continue
        c = np.asarray(s["center"], float)
        ab = b - a
        t = np.clip(np.sum((c - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-300), 0, 1)
        d = np.linalg.norm(a + t[..., None] * ab - c, axis=-1).min(axis=-1) - s["radius"]
        out = np.minimum(out, d)
    return out


def check_record(rec, spheres=None, lengths=None):
    """Every pose's capsules clear, every motion's centre lines clear at 40 samples (each angle the shortest way:
    a motion is one state step of each segment that moves). A tick's record has no lengths: give them."""
    spheres = rec["settings"]["scene"]["obstacles"] if spheres is None else spheres
    lengths = rec["lengths"] if lengths is None else lengths
    poses = np.asarray(rec["trajectory_rad"], float)
    at = gap(chain(lengths, poses), spheres)
    assert np.all(at > RADIUS - 1e-9), f"pose {int(np.argmin(at))} touches an obstacle"
    if len(poses) > 1:
        turn = poses[1:] - poses[:-1]  # each angle the short way (a step is one state: a ring's may wrap)
        turn = np.remainder(turn + math.pi, 2 * math.pi) - math.pi
        t = np.linspace(0, 1, 41)[1:-1]
        between = poses[:-1, None, :] + t[None, :, None] * turn[:, None, :]
        mid = gap(chain(lengths, between), spheres)
        assert np.all(mid > 0), f"the motion into pose {int(np.argmin(mid.min(axis=1))) + 1} crosses an obstacle"


def random_spheres(rng, n):
    """n spheres about the arm, none within 0.6 of the base."""
    out = []
    while len(out) < n:
        c = rng.uniform([-2.5, -2.5, 0.2], [2.5, 2.5, 2.5])
        r = float(rng.uniform(0.1, 0.4))
        if np.linalg.norm(c) - r > 0.6:
            out.append({"type": "sphere", "center": c.tolist(), "radius": r})
    return {"link_radius": RADIUS, "obstacles": out}


def random_boxes(rng, n):
    """n boxes about the arm, turned at random, none within 0.6 of the base."""
    out = []
    while len(out) < n:
        box = {"type": "box", "center": rng.uniform([-2.5, -2.5, 0.2], [2.5, 2.5, 2.5]).tolist(),
               "size": rng.uniform(0.1, 0.7, 3).tolist(), "rotation": rng.uniform(-math.pi, math.pi, 3).tolist()}
        if box_gap(np.zeros(3), np.zeros(3), box) > 0.6:
            out.append(box)
    return {"link_radius": RADIUS, "obstacles": out}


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
    assert cmlarm.scene.scene_to_dict(arm.controller.scene) == cmlarm.scene.scene_to_dict(mine)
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
        ({"type": "sphere", "center": [1, 1, 1], "radius": 0}, r"obstacles\[0\]\.radius: is 0; must be > 0"),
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
    with pytest.raises(ValueError, match="center: is"):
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
    path = Path(__file__).resolve().parents[1] / "docs" / "results" / "obstacles.jsonl"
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

    path = Path(__file__).resolve().parents[1] / "docs" / "examples" / "spheres-small.json"
    assert isinstance(load_scene(str(path)), cmlarm.Scene3D)
    assert main(["reach", "1.5", "0.5", "1.0", "--scene", str(path), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["status"] == "reached" and rec["base_order"] == "turn first"
    check_record(rec)
    boxes = Path(__file__).resolve().parents[1] / "docs" / "examples" / "boxes-small.json"
    assert [type(o).__name__ for o in load_scene(str(boxes)).obstacles] == ["Box3D", "Box3D", "Sphere"]
    assert main(["reach", "1.5", "0.5", "1.0", "--scene", str(boxes), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["status"] == "reached"
    check_record(rec)
    assert main(["track", "--circle", "0,0,1.5,0.4", "--ticks", "60", "--scene", str(path), "--json"]) == 0


def test_the_box_trace_of_a_plane_touches_exactly_where_the_box_does():
    """A box's cuboid in a plane's scene against this file's 3D distance, for random boxes, planes and links; and
    the 3D scene's own test of the lifted link."""
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(400):
        box = {"type": "box", "center": rng.uniform(-1, 1, 3).tolist(), "size": rng.uniform(0.05, 0.8, 3).tolist(),
               "rotation": rng.uniform(-math.pi, math.pi, 3).tolist()}
        scene = scene_from_dict({"link_radius": RADIUS, "obstacles": [box]})
        phi = float(rng.uniform(-math.pi, math.pi))
        origin = rng.uniform(-0.3, 0.3, 3)
        eu, ev = np.array([math.cos(phi), math.sin(phi), 0.0]), np.array([0.0, 0.0, 1.0])
        plane, which = scene.plane_scene(origin, eu, ev)
        seg = rng.uniform(-1.5, 1.5, (2, 2))
        lifted = origin + seg[:, :1] * eu + seg[:, 1:] * ev
        g = float(box_gap(lifted[0], lifted[1], box))
        if abs(g - RADIUS) < 1e-9:
            continue
        assert plane.free(seg) == (g > RADIUS) == scene.free(lifted), (box, phi, seg, g)
        assert abs(scene.distances(lifted)[0] - (g - RADIUS)) < 1e-9
        if which:
            assert which == [0] and plane.obstacles[0].type == "cuboid"
            assert abs(plane.obstacles[0].segment_distance(seg[0], seg[1]) - g) < 1e-9
        checked += 1 if which else 0
    assert checked > 100  # most boxes cut or come near the plane: the trace is tested, not just its absence


def test_the_scene_file_reads_boxes_and_refuses_what_is_wrong(tmp_path):
    d = {"link_radius": 0.05, "obstacles": [{"type": "box", "center": [1, 1, 1], "size": [0.2, 0.3, 0.4],
                                             "rotation": [0.1, 0.2, 0.3]},
                                            {"type": "box", "center": [-1, 1, 1], "size": [0.2, 0.3, 0.4]},
                                            {"type": "sphere", "center": [1, -1, 1], "radius": 0.2}]}
    path = tmp_path / "b.json"
    path.write_text(json.dumps(d))
    scene = load_scene(str(path))
    assert isinstance(scene, cmlarm.Scene3D) and [type(o).__name__ for o in scene.obstacles] == ["Box3D", "Box3D", "Sphere"]
    back = scene_to_dict(scene)
    assert back["obstacles"][1]["rotation"] == [0.0, 0.0, 0.0] and scene_to_dict(scene_from_dict(back)) == back
    assert np.allclose(scene.obstacles[0].matrix(), rotation([0.1, 0.2, 0.3]))
    box = {"type": "box", "center": [1, 1, 1], "size": [0.2, 0.3, 0.4]}
    bad = [
        (dict(box, size=[0.2, 0.3]), r"obstacles\[0\]\.size: .* three numbers"),
        (dict(box, size=[0.2, 0, 0.3]), r"obstacles\[0\]\.size: .* all three must be > 0"),
        (dict(box, center=[1, 1, float("inf")]), r"obstacles\[0\]\.center\[2\]: .* finite"),
        (dict(box, rotation=[0, 0]), r"obstacles\[0\]\.rotation: .* three numbers"),
        (dict(box, rotation=[0, "a", 0]), r"obstacles\[0\]\.rotation\[1\]: .* must be a number"),
        (dict(box, angle=0.3), r"unknown keys \['angle'\] for a box"),
    ]
    for shape, message in bad:
        with pytest.raises(ValueError, match=message):
            scene_from_dict({"link_radius": 0.05, "obstacles": [shape]})
    with pytest.raises(ValueError, match=r"obstacles\[1\]: a planar box beside a 3D box"):
        scene_from_dict({"link_radius": 0.05, "obstacles": [box, {"type": "box", "center": [1, 1], "size": [1, 1]}]})
    with pytest.raises(ValueError, match=r"size: .* three finite numbers > 0"):
        cmlarm.Box3D([0, 0, 0], [1, -1, 1])
    with pytest.raises(ValueError, match=r"rotation: .* three finite angles"):
        cmlarm.Box3D([0, 0, 0], [1, 1, 1], [0, math.nan, 0])
    with pytest.raises(ValueError, match=r"center: .* three finite numbers"):
        cmlarm.Box3D([0, 0], [1, 1, 1])
    plane, _ = scene.plane_scene(np.array([0, 1.0, 0]), np.array([1.0, 0, 0]), np.array([0, 0, 1.0]))  # through two boxes
    with pytest.raises(ValueError, match="a 3D box's trace in a plane"):
        scene_to_dict(plane)
    with pytest.raises(ValueError, match="two orthogonal unit vectors"):
        scene.plane_scene(np.zeros(3), np.array([1.0, 0, 0]), np.array([1.0, 0, 0]))
    import pickle

    assert scene_to_dict(pickle.loads(pickle.dumps(scene))) == back


def test_a_box_across_the_hands_turn_moves_the_arm_first_and_one_at_the_shoulder_holds():
    arm = cmlarm.Arm3D(base_states=360, seed=3)
    start_cfg = list(arm.controller.current)
    hand = arm.pose(start_cfg, 0.0)[-1]
    # a thin upright slab across the hand's circle, half a radian round: the turn with the arm as it stands
    # sweeps the hand through it; the low target near the axis at a quarter turn folds the arm under it
    c = [hand[0] * math.cos(0.5), hand[0] * math.sin(0.5), hand[2]]
    slab = {"type": "box", "center": c, "size": [0.6, 0.05, 0.4], "rotation": [0.0, 0.0, 0.5]}
    arm.scene = scene_from_dict({"link_radius": RADIUS, "obstacles": [slab]})
    rec = arm.reach([0.0, 0.8, 0.3]).to_dict()
    check_record(rec)
    assert rec["base_order"] == "move first" and rec["status"] == "reached", (rec["base_order"], rec["reason"])
    # a box touching the arm where it stands holds the reach, naming it
    arm.reset()
    p = arm.pose(start_cfg, 0.0)
    arm.scene = cmlarm.Scene3D(RADIUS, [cmlarm.Box3D([5, 5, 5], [0.1, 0.1, 0.1]), cmlarm.Box3D(p[2], [0.1, 0.2, 0.3])])
    rec = arm.reach([1.0, 1.0, 1.0]).to_dict()
    assert rec["status"] == "blocked" and rec["reason"] == "the arm touches obstacles[1] where it stands; nothing moved"
    assert list(arm.controller.current) == start_cfg and arm.base_index == 0


def test_cli_reach_among_boxes_and_its_plot(tmp_path, capsys):
    from cmlarm.cli import main

    path = tmp_path / "boxes.json"
    path.write_text(json.dumps({"link_radius": 0.05, "obstacles": [
        {"type": "box", "center": [1.0, 1.0, 1.0], "size": [0.4, 0.3, 0.5], "rotation": [0.3, 0.0, 0.7]}]}))
    plot = tmp_path / "r.png"
    assert main(["reach", "1.5", "0.5", "1.0", "--scene", str(path), "--json", "--plot", str(plot)]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["settings"]["scene"]["obstacles"][0]["type"] == "box" and plot.stat().st_size > 0
    check_record(rec)
    from cmlarm.plots import plane_scene

    # the section the picture draws: the box cut by the plane at 45 degrees through its centre, a polygon whose
    # corners lie on the box's surface
    fake = {"target": [0, 0, 0], "angles_rad": [math.pi / 4], "trajectory_rad": [[math.pi / 4]],
            "settings": {"scene": rec["settings"]["scene"]}}
    section = plane_scene(fake)["obstacles"]
    assert len(section) == 1 and section[0]["type"] == "polygon" and len(section[0]["points"]) >= 3
    eu, ev = np.array([math.cos(math.pi / 4), math.sin(math.pi / 4), 0]), np.array([0, 0, 1.0])
    for x, y in section[0]["points"]:
        q = (x * eu + y * ev - np.array([1.0, 1.0, 1.0])) @ rotation([0.3, 0.0, 0.7])
        assert np.max(np.abs(q) / np.array([0.2, 0.15, 0.25])) == pytest.approx(1.0)


def test_a_turn_blocked_both_ways_folds_the_arm_toward_the_axis(monkeypatch):
    """A sphere on the hand's circle and a target a quarter turn round at the hand's own distance: the turn
    touches with the arm as it stands and at its goal, so the arm folds over the axis, turns, and unfolds; the
    reach and the tick's records play it in that order, and count its steps. Without a fold to try it is held."""
    arm = cmlarm.Arm3D(base_states=360, seed=3)
    lengths = arm.controller.arm.lengths
    hand = arm.pose(arm.controller.current, 0.0)[-1]
    c = np.array([hand[0] * math.cos(0.5), hand[0] * math.sin(0.5), hand[2]])
    arm.scene = cmlarm.Scene3D(RADIUS, [cmlarm.Sphere(c, 0.2)])
    target = [0.0, hand[0], hand[2]]
    rec = arm.reach(target).to_dict()
    check_record(rec)
    assert rec["base_order"] == "fold first" and rec["status"] == "reached", (rec["base_order"], rec["reason"])
    poses = np.asarray(rec["trajectory_rad"])
    turning = np.flatnonzero(np.abs(np.diff(poses[:, 0])) > 0)
    moving = np.flatnonzero(np.any(np.abs(np.diff(poses[:, 1:], axis=0)) > 0, axis=1))
    assert moving.min() < turning.min() and turning.max() < moving.max()  # fold, turn, unfold
    assert not np.any(np.isin(turning, moving))  # never both at once
    assert rec["start"] == [0] + list(arm._start)
    # the tick does the same, and its state steps are the trajectory's
    arm.reset()
    tick = arm.track(target).to_dict()
    check_record(tick, lengths=lengths)
    assert tick["base_order"] == "fold first" and tick["trajectory_rad"][0] == rec["trajectory_rad"][0]
    t = np.asarray(tick["trajectory_rad"])
    assert tick["state_steps"] == int(np.sum(np.abs(np.diff(t[:, 1:], axis=0)) > 1e-12)) + tick["base_steps"]
    # the user's scene on the plane controller is put back after a fold
    mine = cmlarm.Scene(RADIUS, [cmlarm.Shape("circle", [2.4, 2.4], radius=0.05)])
    arm.reset()
    arm.controller.scene = mine
    assert arm.reach(target).to_dict()["base_order"] == "fold first"
    assert scene_to_dict(arm.controller.scene) == scene_to_dict(mine)
    # nothing to fold to: held, saying so; a held tick's result is where the arm stands, not the plan refused
    import cmlarm.arm as arm_module

    monkeypatch.setattr(arm_module, "FOLD_HEIGHTS", ())
    arm.reset()
    held = arm.reach(target).to_dict()
    assert held["base_order"] == "held" and "no fold toward the axis cleared (no fold heights" in held["reason"]
    assert held["indices"] == held["start"]
    assert scene_to_dict(arm.controller.scene) == scene_to_dict(mine)
    arm.reset()
    out = arm.tick(target)
    assert out.order == "held" and out.held and arm.base_index == 0
    assert list(out.result.indices) == list(arm._start) and [list(c) for c in out.result.trajectory] == [list(arm._start)]
    assert list(arm.controller.current) == list(arm._start)
    # folds that fail say why, height by height (here every turn is taken to touch obstacles[0])
    monkeypatch.setattr(arm_module, "FOLD_HEIGHTS", (0.9, 0.6))
    monkeypatch.setattr(arm, "_turn_contact", lambda indices, path: (0, 0.25))
    arm.reset()
    why = arm.reach(target).to_dict()
    assert why["base_order"] == "held", why["base_order"]
    for h in ("0.9", "0.6"):
        assert f"at {h} of the reach the turn touches obstacles[0] at 0.25 rad folded" in why["reason"], why["reason"]
    assert list(arm.controller.current) == list(arm._start)


def general_chain(base, lengths, poses):
    """(..., n + 1, 3): the joints of poses ([base angle, absolute plane angles...]) on a general base (its
    settings: axis b, origin o, reference e, offset d, shoulder s), written here: at angle phi the reference
    turned about b (Rodrigues) is e_phi, n_phi = b x e_phi, and the chain's point (x, y) is o + (s_x + x) e_phi +
    d n_phi + (s_y + y) b."""
    poses = np.asarray(poses, float)
    b = np.asarray(base["axis"], float)
    b = b / np.linalg.norm(b)
    e = np.asarray(base["reference"], float)
    o, d, (sx, sy) = np.asarray(base["origin"], float), float(base["offset"]), base["shoulder"]
    phi, q = poses[..., :1], poses[..., 1:]
    e_phi = e * np.cos(phi)[..., None] + np.cross(b, e) * np.sin(phi)[..., None]  # e is perpendicular to b
    n_phi = np.cross(b, e_phi)
    zero = np.zeros(q.shape[:-1] + (1,))
    x = sx + np.concatenate([zero, np.cumsum(np.asarray(lengths) * np.cos(q), axis=-1)], axis=-1)
    y = sy + np.concatenate([zero, np.cumsum(np.asarray(lengths) * np.sin(q), axis=-1)], axis=-1)
    return o + x[..., None] * e_phi + d * n_phi + y[..., None] * b


def check_general(rec, lengths=None):
    """check_record for a general base: every pose and 40 samples of every motion clear by general_chain."""
    base, obstacles = rec["settings"]["base"], rec["settings"]["scene"]["obstacles"]
    lengths = rec["lengths"] if lengths is None else lengths
    poses = np.asarray(rec["trajectory_rad"], float)
    at = gap(general_chain(base, lengths, poses), obstacles)
    assert np.all(at > rec["settings"]["scene"]["link_radius"] - 1e-9), f"pose {int(np.argmin(at))} touches an obstacle"
    if len(poses) > 1:
        turn = poses[1:] - poses[:-1]  # each angle the short way (a step is one state: a ring's may wrap)
        turn = np.remainder(turn + math.pi, 2 * math.pi) - math.pi
        t = np.linspace(0, 1, 41)[1:-1]
        between = poses[:-1, None, :] + t[None, :, None] * turn[:, None, :]
        assert np.all(gap(general_chain(base, lengths, between), obstacles) > 0), "a motion crosses an obstacle"


def test_a_general_base_among_random_obstacles_never_touches_one():
    """A base about x, its origin off zero, its plane offset from the axis and a shoulder: reaches and ticks among
    random spheres and boxes, every pose and motion checked by this file's own kinematics of that base."""
    base = cmlarm.RotatingBase(axis=[1, 0, 0], origin=[0.1, 0.2, 0.3], reference=[0, 1, 0], offset=0.15,
                               shoulder=[0.05, 0.1], states=360)
    arm = cmlarm.Arm3D(base=base, seed=3)
    lengths = arm.controller.arm.lengths
    here = general_chain(base.to_dict(), lengths, [0.0] + list(arm.controller.arm.angles(arm.controller.current)))
    assert np.allclose(here, arm.pose(arm.controller.current, 0.0), atol=1e-12)  # this file reads the frame as it is
    rng = np.random.default_rng(13)
    statuses, orders = {}, {}
    for n, kind in ((3, "spheres"), (3, "boxes"), (6, "boxes")):
        d = (random_spheres if kind == "spheres" else random_boxes)(rng, n)
        for o in d["obstacles"]:
            o["center"] = (np.asarray(o["center"]) + [0.1, 0.2, 0.3]).tolist()
        arm.reset()
        scene = scene_from_dict(d)
        if not scene.free(arm.pose(arm.controller.current, arm.base.node_angles[arm.base_index])):
            continue
        arm.scene = scene
        for _ in range(6):
            t = np.array([0.1, 0.2, 0.3]) + rng.uniform(-2.2, 2.2, 3)
            arm.reset()
            rec = arm.reach(t).to_dict()
            check_general(rec)
            statuses[rec["status"]] = statuses.get(rec["status"], 0) + 1
            orders[rec["base_order"]] = orders.get(rec["base_order"], 0) + 1
            if rec["status"] == "reached":
                end = general_chain(rec["settings"]["base"], lengths, rec["trajectory_rad"][-1])[-1]
                assert np.linalg.norm(end - t) <= rec["tolerance"] + 1e-9
        arm.reset()
        for k in range(12):
            a = 2 * math.pi * k / 12
            tick = arm.track([0.1 + 0.5 * math.sin(a), 0.2 + 1.5 * math.cos(a), 0.3 + 1.5 * math.sin(a)]).to_dict()
            tick["settings"]["base"] = base.to_dict()
            check_general(tick, lengths)
    assert statuses.get("reached", 0) >= 6, statuses
    print(statuses, orders)


def test_cli_a_robot_among_obstacles(tmp_path, capsys):
    """`cmlarm reach X Y Z --robot ur5 --scene FILE`: the UR5's chain kept clear of a sphere and a box, checked by
    this file's kinematics of the base the record gives; a planar scene with a robot is refused."""
    from cmlarm.cli import main

    path = tmp_path / "ur5.json"
    path.write_text(json.dumps({"link_radius": 0.03, "obstacles": [
        {"type": "sphere", "center": [0.3, -0.3, 0.5], "radius": 0.08},
        {"type": "box", "center": [-0.3, 0.3, 0.2], "size": [0.1, 0.2, 0.15], "rotation": [0, 0, 0.4]}]}))
    for target in (["0.4", "0.2", "0.3"], ["-0.35", "0.35", "0.45"]):
        assert main(["reach", *target, "--robot", "ur5", "--scene", str(path), "--json"]) == 0, target
        rec = json.loads(capsys.readouterr().out)
        assert rec["settings"]["scene"]["link_radius"] == 0.03 and rec["joint_names"]
        check_general(rec)
    planar = tmp_path / "planar.json"
    planar.write_text(json.dumps({"link_radius": 0.03, "obstacles": [{"type": "circle", "center": [0.3, 0.3], "radius": 0.1}]}))
    assert main(["reach", "0.4", "0.2", "0.3", "--robot", "ur5", "--scene", str(planar)]) == 2
    assert "a planar arm's obstacles" in capsys.readouterr().err


def test_numpy_numbers_and_named_shapes_of_points():
    assert cmlarm.Sphere([0, 0, 1], np.int64(1)).radius == 1.0
    with pytest.raises(ValueError, match="^radius: is True"):
        cmlarm.Sphere([0, 0, 1], True)
    scene = cmlarm.Scene3D(0.05, [cmlarm.Sphere([0, 0, 2], 0.3)])
    with pytest.raises(ValueError, match=r"^points: must be \(k, 3\) points"):
        scene.distances([[0, 0], [1, 1]])
    with pytest.raises(ValueError, match=r"^points: must be \(k, 3\) points"):
        scene.first_contact([[True, False, True]])
