"""The 3D arm among boxes and on a general base: each reach, tick and motion checked by the capsule oracle of
capsules.py (its own kinematics, its own distances to boxes)."""

import json
import math

import cmlarm
import numpy as np
import pytest
from capsules import (
    RADIUS,
    box_gap,
    check_general,
    check_record,
    general_chain,
    random_boxes,
    random_spheres,
    rotation,
)
from cmlarm.scenes.planar import load_scene, scene_from_dict, scene_to_dict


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
        (dict(box, size=[0.2, 0, 0.3]), r"obstacles\[0\]\.size: .* all three must be finite and > 0"),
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
    with pytest.raises(ValueError, match=r"size: is \(1, -1, 1\); all three must be finite and > 0"):
        cmlarm.Box3D([0, 0, 0], [1, -1, 1])
    with pytest.raises(ValueError, match=r"rotation: .* three finite angles"):
        cmlarm.Box3D([0, 0, 0], [1, 1, 1], [0, math.nan, 0])
    with pytest.raises(ValueError, match=r"center: must be a point \(x, y, z\)"):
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
    from cmlarm.scenes.sections import plane_scene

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
    import cmlarm.arm.obstacles3d as arm_module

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
    """`cmlarm reach X Y Z --robot ur5-wrist --scene FILE`: the UR5's chain kept clear of a sphere and a box, checked by
    this file's kinematics of the base the record gives; a planar scene with a robot is refused."""
    from cmlarm.cli import main

    path = tmp_path / "ur5.json"
    path.write_text(json.dumps({"link_radius": 0.03, "obstacles": [
        {"type": "sphere", "center": [0.3, -0.3, 0.5], "radius": 0.08},
        {"type": "box", "center": [-0.3, 0.3, 0.2], "size": [0.1, 0.2, 0.15], "rotation": [0, 0, 0.4]}]}))
    for target in (["0.4", "0.2", "0.3"], ["-0.35", "0.35", "0.45"]):
        assert main(["reach", *target, "--robot", "ur5-wrist", "--scene", str(path), "--json"]) == 0, target
        rec = json.loads(capsys.readouterr().out)
        assert rec["settings"]["scene"]["link_radius"] == 0.03 and rec["joint_names"]
        check_general(rec)
    planar = tmp_path / "planar.json"
    planar.write_text(json.dumps({"link_radius": 0.03, "obstacles": [{"type": "circle", "center": [0.3, 0.3], "radius": 0.1}]}))
    assert main(["reach", "0.4", "0.2", "0.3", "--robot", "ur5-wrist", "--scene", str(planar)]) == 2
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
