"""Arms from URDF (issue 20, deliverable 2, a first part): cmlarm.from_urdf on a small URDF written for the tests
(tests/data/arm3.urdf), its forward kinematics against yourdfpy's (an independent parser and FK), a reach whose
record's joint positions put yourdfpy's tip at the record's end effector, and refusals that name the joint."""

import math
from pathlib import Path

import numpy as np
import pytest

import urdf_parser_py  # noqa: F401  (the robots extra: scripts/run-tests.sh installs it, as CI does)
import yourdfpy  # the independent check (the test extra)

import cmlarm
from cmlarm.arm.kinematics import joint_positions

DATA = Path(__file__).resolve().parents[1] / "data"
ARM3 = DATA / "arm3.urdf"


def yourdfpy_tip(path, q, tip="tool"):
    robot = yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)
    robot.update_cfg(q)
    return robot.get_transform(tip, robot.base_link)[:3, 3]


def cmlarm_tip(arm3, q):
    phi, a = arm3.urdf.angles(q)
    plane = joint_positions(arm3.controller.arm.lengths, a)
    return arm3.geometry.lift(plane, phi)[-1]


@pytest.fixture(scope="module")
def arm3():
    return cmlarm.from_urdf(ARM3, "tool", states=64, base_states=360, tolerance=0.05)


def test_structure_read_from_the_model(arm3):
    u = arm3.urdf
    assert u.joint_names == ["yaw", "shoulder", "elbow", "wrist"]
    assert u.signs == [-1, 1, -1]  # y turns the plane's angle down (from x toward -z); the elbow's -y up
    base = arm3.geometry
    np.testing.assert_allclose(base.axis, [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(base.origin, [0.1, 0.2, 0.3], atol=1e-12)
    assert abs(base.offset) == pytest.approx(0.25 + 0.05, abs=1e-12)  # the wrist's origin 0.05 along its axis: the tip's plane
    np.testing.assert_allclose(arm3.controller.arm.lengths, [0.9, 0.8, math.hypot(0.4, 0.1)], atol=1e-12)
    assert base.full_circle


def test_forward_kinematics_agrees_with_yourdfpy(arm3, rng):
    for _ in range(30):
        q = {"yaw": rng.uniform(-math.pi, math.pi), "shoulder": rng.uniform(-2.5, 1.0),
             "elbow": rng.uniform(-2.8, 2.8), "wrist": rng.uniform(-math.pi, math.pi)}
        np.testing.assert_allclose(cmlarm_tip(arm3, q), yourdfpy_tip(ARM3, q), atol=1e-9)


def test_reach_in_the_root_frame_and_the_joint_positions(arm3, rng):
    reached = 0
    for _ in range(6):
        q = {"yaw": rng.uniform(-math.pi, math.pi), "shoulder": rng.uniform(-1.5, 0.5),
             "elbow": rng.uniform(-2.0, 2.0), "wrist": rng.uniform(-1, 1)}
        target = yourdfpy_tip(ARM3, q)
        arm3.reset()
        rec = arm3.reach(target).to_dict()
        joints = rec["joint_positions"]
        assert rec["joint_names"] == ["yaw", "shoulder", "elbow", "wrist"] and "root link 'base_link'" in rec["frame"]
        tip = yourdfpy_tip(ARM3, dict(zip(arm3.urdf.joint_names, joints)))
        np.testing.assert_allclose(tip, rec["end_effector"], atol=1e-9)
        assert -2.5 - 1e-9 <= joints[1] <= 1.0 + 1e-9 and -2.8 - 1e-9 <= joints[2] <= 2.8 + 1e-9
        reached += rec["success"]
        if rec["success"]:
            assert np.linalg.norm(tip - target) <= 0.05
    assert reached >= 4, reached


def test_a_chain_without_the_structure_is_refused_naming_the_joint():
    with pytest.raises(ValueError, match=r"arm3_twisted\.urdf: joint 'elbow' turns about an axis 90 degrees"):
        cmlarm.from_urdf(DATA / "arm3_twisted.urdf", "tool")
    # locking the twisted joint at 0 leaves the structure; at 0.3 rad it tilts the wrist's axis by as much
    arm = cmlarm.from_urdf(DATA / "arm3_twisted.urdf", "tool", lock={"elbow": 0.0}, d=256)
    assert arm.urdf.joint_names == ["yaw", "shoulder", "wrist"]
    with pytest.raises(ValueError, match=r"joint 'wrist' turns about an axis 17.2 degrees from joint 'shoulder'"):
        cmlarm.from_urdf(DATA / "arm3_twisted.urdf", "tool", lock={"elbow": 0.3})


def test_bad_input_names_the_file_and_the_element(tmp_path):
    with pytest.raises(ValueError, match=r"tip 'nose' is not a link"):
        cmlarm.from_urdf(ARM3, "nose")
    with pytest.raises(ValueError, match=r"lock: joint 'knee' is not a joint of the file"):
        cmlarm.from_urdf(ARM3, "tool", lock={"knee": 0.0})
    with pytest.raises(ValueError, match=r"lock: joint 'tool_joint' is fixed"):
        cmlarm.from_urdf(ARM3, "tool", lock={"tool_joint": 0.0})
    with pytest.raises(ValueError, match=r"lock: joint 'shoulder' at 2.0 is outside its limits"):
        cmlarm.from_urdf(ARM3, "tool", lock={"shoulder": 2.0})
    with pytest.raises(ValueError, match=r"states: is 1 for joint 'shoulder'"):
        cmlarm.from_urdf(ARM3, "tool", states=1)
    with pytest.raises(ValueError, match=r"has 1 moving joint"):
        cmlarm.from_urdf(ARM3, "upper", lock={"shoulder": 0.0})
    broken = tmp_path / "broken.urdf"
    broken.write_text(ARM3.read_text()[:400])
    with pytest.raises(ValueError, match=r"broken\.urdf does not parse"):
        cmlarm.from_urdf(broken, "tool")
    with pytest.raises(ValueError, match=r"is not a file"):
        cmlarm.from_urdf(tmp_path / "absent.urdf", "tool")
    with pytest.raises(ValueError, match=r"ranges: 'yaw' is not a joint of the arm's plane \(shoulder, elbow, wrist\)"):
        cmlarm.from_urdf(ARM3, "tool", ranges={"yaw": (0.0, 1.0)})
    with pytest.raises(ValueError, match=r"ranges: joint 'shoulder' at \(-3.0, 0.0\) must be .* within its limits"):
        cmlarm.from_urdf(ARM3, "tool", ranges={"shoulder": (-3.0, 0.0)})
    with pytest.raises(ValueError, match=r"ranges: joint 'elbow' needs \(lower, upper\)"):
        cmlarm.from_urdf(ARM3, "tool", ranges={"elbow": 1.0})
    with pytest.raises(ValueError, match=r"ranges: must be a dict"):
        cmlarm.from_urdf(ARM3, "tool", ranges=[("elbow", (0, 1))])
    with pytest.raises(ValueError, match=r"lock: joint 'shoulder' at '0': a position must be a finite number"):
        cmlarm.from_urdf(ARM3, "tool", lock={"shoulder": "0"})
    with pytest.raises(ValueError, match=r"lock: joint 'shoulder' at True"):
        cmlarm.from_urdf(ARM3, "tool", lock={"shoulder": True})
    for name, bad in (("base_states", "x"), ("d", "x"), ("seed", -1), ("base_states", 16.7)):
        with pytest.raises(ValueError, match=rf"^{name}: is .*; need an integer"):
            cmlarm.from_urdf(ARM3, "tool", **{name: bad})
    with pytest.raises(ValueError, match=r"spacing: 0.001 rad gives joint 'elbow' \d+ states; at most 4096"):
        cmlarm.from_urdf(ARM3, "tool", spacing=0.001)
    assert cmlarm.from_urdf(ARM3, "tool", lock={"shoulder": np.float64(-0.5)}, states=16).urdf.lock == {"shoulder": -0.5}


def test_a_joint_without_range_is_refused(tmp_path):
    stuck = tmp_path / "stuck.urdf"
    stuck.write_text(ARM3.read_text().replace('lower="-2.8" upper="2.8"', 'lower="0.3" upper="0.3"'))
    with pytest.raises(ValueError, match=r"joint 'elbow' has no range \(lower 0.3 = upper 0.3\): lock it"):
        cmlarm.from_urdf(stuck, "tool")
    assert cmlarm.from_urdf(stuck, "tool", lock={"elbow": 0.3}, states=16).urdf.joint_names == ["yaw", "shoulder", "wrist"]


def test_ranges_put_a_links_states_on_a_line_over_them():
    """A narrowed shoulder and elbow: the first link's states on a line over the shoulder's range, the second's
    over the sum of both (less than a turn), the wrist's (continuous) back on a ring; the default start sits
    within the ranges, and reaches keep the joints within them."""
    arm = cmlarm.from_urdf(ARM3, "tool", states=48, base_states=90, tolerance=0.05,
                           ranges={"shoulder": (-1.5, -0.3), "elbow": (0.4, 1.6)})
    s = arm.controller.arm.spec.segments
    assert not s[0].ring and s[0].span == pytest.approx(1.2) and not s[1].ring and s[1].span == pytest.approx(2.4)
    assert s[2].ring
    rng = np.random.default_rng(4)
    for _ in range(4):
        q = {"yaw": np.array([rng.uniform(-3, 3)]), "shoulder": np.array([rng.uniform(-1.4, -0.4)]),
             "elbow": np.array([rng.uniform(0.5, 1.5)]), "wrist": np.array([rng.uniform(-3, 3)])}
        rec = arm.reach(arm.urdf.chain.tip_positions(q)[0])
        pos = dict(zip(rec.joint_names, rec.joint_positions))  # reached or not, the arm stays within the ranges
        assert -1.5 - 1e-9 <= pos["shoulder"] <= -0.3 + 1e-9 and 0.4 - 1e-9 <= pos["elbow"] <= 1.6 + 1e-9
        for pose in rec.trajectory_rad:  # every pose of the move: the joints as the URDF has them
            joints = arm.urdf.joint_positions(pose)
            assert -1.5 - 1e-9 <= joints[1] <= -0.3 + 1e-9 and 0.4 - 1e-9 <= joints[2] <= 1.6 + 1e-9


def test_states_by_spacing():
    """A spacing instead of counts: a ring of ceil(2 pi / spacing) states, a line over its span of
    ceil(span / spacing) + 1."""
    arm = cmlarm.from_urdf(ARM3, "tool", spacing=0.05, base_states=64, ranges={"shoulder": (-1.5, -0.3)})
    s = arm.controller.arm.spec.segments
    assert not s[0].ring and s[0].states == math.ceil(1.2 / 0.05) + 1
    assert s[1].ring and s[1].states == math.ceil(2 * math.pi / 0.05)
    with pytest.raises(ValueError, match="spacing: give either states"):
        cmlarm.from_urdf(ARM3, "tool", states=32, spacing=0.05)
    for bad in (0.0, -0.1, 4.0, float("nan")):
        with pytest.raises(ValueError, match=r"spacing: is .*must be in \(0, pi\]"):
            cmlarm.from_urdf(ARM3, "tool", spacing=bad)
