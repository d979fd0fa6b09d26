"""Scenes (cmlarm.Scene, cmlarm.scenes.planar): the C++ distances against shapely's (an independent geometry), the capsule
test of a pose, the JSON file's shape and its refusals."""

import json
import math

import numpy as np
import pytest
import shapely
from shapely import affinity
from shapely.geometry import LineString, Point, box as shapely_box

import cmlarm
from cmlarm.scenes.planar import load_scene, scene_from_dict, scene_to_dict


def shapely_shape(s):
    if s.type == "floor":  # everything below its height (far enough for these tests)
        return shapely_box(-1e3, s.height - 1e3, 1e3, s.height)
    if s.type == "circle":
        return Point(*s.center).buffer(s.radius, quad_segs=4096)  # a polygon: within 1e-7 of the circle
    w, h = s.size
    b = shapely_box(s.center[0] - w / 2, s.center[1] - h / 2, s.center[0] + w / 2, s.center[1] + h / 2)
    return affinity.rotate(b, s.angle, origin=tuple(s.center), use_radians=True)


def random_shape(rng, floors=False):
    c = rng.uniform(-2, 2, 2)
    if floors and rng.random() < 0.2:
        return cmlarm.Shape("floor", height=float(rng.uniform(-1.5, -0.1)))
    if rng.random() < 0.5:
        return cmlarm.Shape("circle", c, radius=rng.uniform(0.05, 1.0))
    return cmlarm.Shape("box", c, size=rng.uniform(0.05, 1.5, 2), angle=rng.uniform(-math.pi, math.pi))


def test_segment_distances_agree_with_shapely():
    rng = np.random.default_rng(7)
    touching = 0
    for _ in range(3000):
        s = random_shape(rng, floors=True)
        a, b = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        ours, theirs = s.segment_distance(a, b), LineString([a, b]).distance(shapely_shape(s))
        assert ours == pytest.approx(theirs, abs=2e-6 if s.type == "circle" else 1e-9), (s.type, a, b)
        touching += ours == 0
        p = rng.uniform(-3, 3, 2)
        assert s.distance(p) == pytest.approx(Point(p).distance(shapely_shape(s)), abs=2e-6 if s.type == "circle" else 1e-9)
    assert 300 < touching < 2700  # both cases drawn often


def test_a_pose_is_free_exactly_when_shapely_finds_its_capsules_off_every_obstacle():
    rng = np.random.default_rng(3)
    arm = cmlarm.Arm(cmlarm.preset("paper"))
    seen = {True: 0, False: 0}
    for _ in range(400):
        scene = cmlarm.Scene(0.05, [random_shape(rng, floors=True) for _ in range(rng.integers(1, 6))])
        joints = arm.joints([int(rng.integers(0, m)) for m in arm.sizes])
        links, beyond = LineString(joints), shapely.points(np.asarray(joints)[1:])  # a floor: the joints past the base
        gaps = [(shapely.distance(beyond, shapely_shape(s)).min() if s.type == "floor" else links.distance(shapely_shape(s)))
                - 0.05 for s in scene.obstacles]
        free = scene.free(joints)
        if abs(min(gaps)) > 1e-5:  # away from the boundary, where shapely's polygonal circles decide
            assert free == (min(gaps) > 0)
            assert scene.clearance(joints) == pytest.approx(min(gaps), abs=2e-6)
            seen[free] += 1
        assert (scene.first_contact(joints) < 0) == free
    assert seen[True] > 50 and seen[False] > 50


def test_json_round_trip_and_file(tmp_path):
    d = {"link_radius": 0.05, "obstacles": [{"type": "circle", "center": [1.0, 0.5], "radius": 0.2},
                                            {"type": "box", "center": [0, 1.5], "size": [0.4, 0.2], "angle": 0.3}]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(d))
    scene = load_scene(str(path))
    assert [s.type for s in scene.obstacles] == ["circle", "box"] and scene.link_radius == 0.05
    back = scene_to_dict(scene)
    assert back["obstacles"][1] == {"type": "box", "center": [0.0, 1.5], "size": [0.4, 0.2], "angle": 0.3}
    assert scene_to_dict(scene_from_dict(back)) == back
    assert scene_from_dict({"link_radius": 0.1, "obstacles": [{"type": "box", "center": [0, 0], "size": [1, 1]}]}
                           ).obstacles[0].angle == 0.0


@pytest.mark.parametrize("d, message", [
    ([], "scene: is list"), ({"obstacles": []}, "link_radius is missing"), ({"link_radius": -1}, "link_radius: is -1"),
    ({"link_radius": float("nan")}, "link_radius: is nan"), ({"link_radius": 0.1, "walls": []}, "unknown keys \\['walls'\\]"),
    ({"link_radius": 0.1, "obstacles": {}}, "obstacles: is"),
    ({"link_radius": 0.1, "obstacles": [{"type": "cone"}]}, "obstacles\\[0\\].type: is 'cone'; use one of circle, box, floor, sphere"),
    ({"link_radius": 0.1, "obstacles": [{"type": "floor", "height": float("nan")}]}, "obstacles\\[0\\].height: is nan"),
    ({"link_radius": 0.1, "obstacles": [{"type": "floor", "height": [0]}]}, "obstacles\\[0\\].height: is \\[0\\]; must be a number"),
    ({"link_radius": 0.1, "obstacles": [{"type": "floor", "center": [0, 0]}]}, "unknown keys \\['center'\\] for a floor"),
    ({"link_radius": 0.1, "obstacles": [{"type": "floor"}]}, "obstacles\\[0\\]: a floor needs height"),
    ({"link_radius": 0.1, "obstacles": [{"type": "floor", "height": 0}, {"type": "sphere", "center": [1, 1, 1], "radius": 0.2}]},
     "obstacles\\[1\\]: a 3D sphere beside a planar floor"),
    ({"link_radius": 0.1, "obstacles": [{"type": "circle", "center": [0, 0]}]}, "obstacles\\[0\\]: a circle needs radius"),
    ({"link_radius": 0.1, "obstacles": [{"type": "circle", "center": [0, 0], "radius": 0}]}, "obstacles\\[0\\].radius: is 0"),
    ({"link_radius": 0.1, "obstacles": [{"type": "circle", "center": [0, 0], "radius": 1, "size": 2}]}, "unknown keys"),
    ({"link_radius": 0.1, "obstacles": [{"type": "box", "center": [0, 0], "size": [1, -1]}]}, "obstacles\\[0\\].size"),
    ({"link_radius": 0.1, "obstacles": [{"type": "box", "center": [0, "a"], "size": [1, 1]}]}, "obstacles\\[0\\].center\\[1\\]"),
    ({"link_radius": 0.1, "obstacles": [{"type": "box", "center": [0, 0], "size": [1, 1], "angle": float("inf")}]}, "angle: is inf"),
    ({"link_radius": 0.1, "obstacles": [{"type": "circle", "center": [0, 0, 0], "radius": 1}]}, "center: is"),
    ({"link_radius": 0.1, "obstacles": [7]}, "obstacles\\[0\\]: is 7"),
])
def test_bad_scenes_are_named(d, message):
    with pytest.raises(ValueError, match=message):
        scene_from_dict(d)


def test_bad_files_and_shapes(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(ValueError, match="is not JSON"):
        load_scene(str(bad))
    with pytest.raises(ValueError, match="cannot read"):
        load_scene(str(tmp_path / "missing.json"))
    bad.write_text(json.dumps({"link_radius": 0.1, "obstacles": [{"type": "box"}]}))
    with pytest.raises(ValueError, match=f"scene {bad}: obstacles\\[0\\]: a box needs center, size"):
        load_scene(str(bad))
    with pytest.raises(ValueError, match="type: is 'cone'"):
        cmlarm.Shape("cone", [0, 0])
    with pytest.raises(ValueError, match="radius"):
        cmlarm.Shape("circle", [0, 0], radius=-1)
    for kwargs, message in ((dict(type="box", center=[0, 0]), "size: is needed for a box"),
                            (dict(type="box", center=[0, 0], size=[1, 1], radius=2), "radius: is a circle's"),
                            (dict(type="circle", center=[0, 0]), "radius: is needed for a circle"),
                            (dict(type="circle", center=[0, 0], radius=1, size=[1, 1]), "size: is a box's"),
                            (dict(type="circle", center=[0, 0], radius=1, angle=0.3), "angle: is a box's"),
                            (dict(type="circle", radius=1), "center: is needed for a circle"),
                            (dict(type="box", center=[0, 0], size=[1, 1], height=1), "height: is a floor's"),
                            (dict(type="floor", center=[0, 0]), "center: is a circle's or a box's"),
                            (dict(type="floor", size=[1, 1]), "floor: takes a height only"),
                            (dict(type="floor", height=float("inf")), "shape.height: is inf"),
                            (dict(type="floor"), "height: is needed for a floor"),
                            (dict(type="floor", height="low"), "height: is 'low'; must be a number"),
                            (dict(type="floor", height=True), "height: is True; must be a number"),
                            (dict(type="floor", height=0.0, radius=1.0), "floor: takes a height only"),
                            (dict(type="floor", height=0.0, angle=0.2), "floor: takes a height only")):
        with pytest.raises(ValueError, match=message):
            cmlarm.Shape(**kwargs)
    with pytest.raises(ValueError, match="joints"):
        cmlarm.Scene(0.1, []).free(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="height: is a floor's"):
        cmlarm.Shape("circle", [0, 0], radius=1).height
    floor = cmlarm.Shape("floor", height=-0.5)
    assert floor.type == "floor" and floor.height == -0.5
    assert floor.distance([2.0, 1.0]) == 1.5 and floor.distance([2.0, -1.0]) == 0.0
    ctl = cmlarm.make_controller("paper")
    with pytest.raises(ValueError, match="obstacles\\[0\\] contains the arm's base \\(a floor above it\\)"):
        ctl.scene = cmlarm.Scene(0.05, [cmlarm.Shape("floor", height=0.01)])
    ctl.scene = cmlarm.Scene(0.05, [cmlarm.Shape("floor", height=0.0)])  # the base stands on it, but the arm lies
    r = ctl.reach([0.0, 2.0])                                            # on it: every joint at 0, within r
    assert str(r.status) == "blocked" and "touches obstacles[0] where it stands" in r.reason, r.reason
    ctl.scene = cmlarm.Scene(0.05, [cmlarm.Shape("floor", height=-0.06)])  # more than r below: it moves
    assert str(ctl.reach([0.0, 2.0]).status) == "reached"


@pytest.mark.parametrize("call, match", [
    (lambda: cmlarm.Shape("circle", [0, 1], radius="a"), "^radius: is 'a'; must be a number"),
    (lambda: cmlarm.Shape("circle", [0, 1], radius=True), "^radius: is True; must be a number"),
    (lambda: cmlarm.Shape("circle", [True, False], radius=0.5), r"^center: must be a point \(x, y\)"),
    (lambda: cmlarm.Shape("box", [0, 1], size=[1, 1], angle="x"), "^angle: is 'x'; must be a number"),
    (lambda: cmlarm.Shape("floor", height=10 ** 400), "^height: .*must be a real number a float holds"),
    (lambda: cmlarm.Scene(True, []), "^link_radius: is True; must be a number"),
    (lambda: cmlarm.Scene("0.1", []), "^link_radius: is '0.1'; must be a number"),
])
def test_the_python_api_refuses_what_is_no_number(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_numpy_numbers_are_numbers():
    assert cmlarm.Shape("circle", np.array([0.0, 1.0]), radius=np.float32(0.5)).radius == 0.5
    assert cmlarm.Scene(np.int64(0), []).link_radius == 0.0


def test_a_controllers_scene_is_cleared_by_none_and_a_bad_one_named():
    c = cmlarm.make_controller("paper")
    c.scene = cmlarm.Scene(0.05, [cmlarm.Shape("circle", [0, 2.5], radius=0.2)])
    c.scene = None
    assert c.scene.obstacles == []
    with pytest.raises(TypeError, match="^scene: must be a cmlarm.Scene or None"):
        c.scene = [cmlarm.Shape("circle", [0, 2.5], radius=0.2)]
    with pytest.raises(ValueError, match=r"^target: must be a point \(x, y\)"):
        c.reach([True, False])


def test_a_motion_is_sampled_at_least_every_thousandth_of_the_reach():
    assert cmlarm.sample_step(0.05, 3.0) == 0.05
    assert cmlarm.sample_step(1e-12, 3.0) == pytest.approx(3e-3)
    c = cmlarm.make_controller("paper")
    c.scene = cmlarm.Scene(1e-12, [cmlarm.Shape("circle", [0, 2.5], radius=0.2)])
    far = [(i + c.arm.spec.segments[k].states // 2) % c.arm.spec.segments[k].states for k, i in enumerate(c.current)]
    assert c.free_motion(c.current, far) in (True, False)  # some 3,000 checks, not 10^12
