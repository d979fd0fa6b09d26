"""Full-pose reaching on the UR5 (cmlarm.robots.pose_arm, pose_solver): the quaternion convention against PyBullet's,
the forward kinematics against PyBullet's and a double-precision one written here from the URDF, poses reached and
their joint positions re-checked by PyBullet, the branches, a tracked path, a pose out of reach, bad input, the
command line."""

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet
import pytest

from cmlarm import cli
from cmlarm.arm.kinematics import matrix_quaternion, quaternion_matrix, rotation_angle, rpy_matrix
from cmlarm.robots.models import model, robot
from cmlarm.robots.pose_arm import PoseArm, orientation_matrix, pose_arm

UR5_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
              "wrist_3_joint"]
#: PyBullet keeps a multibody's frames in single precision: its tool0 agrees with the double-precision forward
#: kinematics below to some 3e-8 (m, and quaternion components), so it is compared to 1e-7; the library's to 1e-12.
BULLET_TOL = 1e-7
#: The pose tolerance of the ur5 model: 1 mm and 0.5 degrees.
POS_TOL, ANGLE_TOL = 1e-3, 0.5


class Bullet:
    """PyBullet's tool0 (position, quaternion x, y, z, w) for the UR5's joint positions (DIRECT, a fixed base)."""

    def __init__(self):
        self.client = pybullet.connect(pybullet.DIRECT)
        self.body = pybullet.loadURDF(model("ur5").path(), useFixedBase=True, physicsClientId=self.client)
        self.index, self.tool = {}, None
        for k in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            info = pybullet.getJointInfo(self.body, k, physicsClientId=self.client)
            self.index[info[1].decode()] = k
            if info[12].decode() == "tool0":
                self.tool = k

    def fk(self, q):
        for name, v in zip(UR5_JOINTS, q):
            pybullet.resetJointState(self.body, self.index[name], float(v), physicsClientId=self.client)
        s = pybullet.getLinkState(self.body, self.tool, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(s[4]), np.array(s[5])


def quat_angle_deg(a, b) -> float:
    """The angle (degrees) between the orientations of two quaternions, by the quaternions alone."""
    a, b = np.asarray(a, float) / np.linalg.norm(a), np.asarray(b, float) / np.linalg.norm(b)
    return math.degrees(2 * math.acos(min(1.0, abs(float(a @ b)))))


def axis_angle(axis, angle) -> np.ndarray:
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * skew + (1 - math.cos(angle)) * skew @ skew


def urdf_fk(q) -> np.ndarray:
    """(4, 4) tool0 in the root link's frame, from the URDF's text: origins (rpy: Rz Ry Rx) and joint axes."""
    joints = {j.find("child").get("link"): j for j in ET.parse(model("ur5").path()).getroot().iter("joint")
              if j.find("child") is not None}
    chain, link = [], "tool0"
    while link in joints:
        chain.append(joints[link])
        link = joints[link].find("parent").get("link")
    angle, t = dict(zip(UR5_JOINTS, q)), np.eye(4)
    for j in reversed(chain):
        o = j.find("origin")
        r, p, y = (float(v) for v in o.get("rpy").split())
        a = np.eye(4)
        a[:3, :3] = axis_angle([0, 0, 1], y) @ axis_angle([0, 1, 0], p) @ axis_angle([1, 0, 0], r)
        a[:3, 3] = [float(v) for v in o.get("xyz").split()]
        t = t @ a
        if j.get("type") != "fixed":
            turn = np.eye(4)
            turn[:3, :3] = axis_angle([float(v) for v in j.find("axis").get("xyz").split()], angle[j.get("name")])
            t = t @ turn
    return t


def random_q(arm, rng) -> np.ndarray:
    return np.array([rng.uniform(j.lower, j.upper) for j in arm.chain.movable])


def same_quat(a, b, tol) -> bool:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return min(np.max(np.abs(a - b)), np.max(np.abs(a + b))) <= tol


@pytest.fixture(scope="module")
def ur5():
    return robot("ur5")


@pytest.fixture(scope="module")
def bullet():
    b = Bullet()
    yield b
    pybullet.disconnect(b.client)


def check_reached(rec, bullet, position, quat):
    """A reached record, its joint positions re-checked by PyBullet's forward kinematics."""
    assert rec.success and rec.status == "reached", rec.reason
    assert rec.position_error <= POS_TOL and rec.orientation_error_deg <= ANGLE_TOL
    assert rec.within_limits and rec.joint_names == UR5_JOINTS
    p, q = bullet.fk(rec.joint_positions)
    assert np.linalg.norm(p - np.asarray(position)) <= POS_TOL + BULLET_TOL
    assert quat_angle_deg(q, quat) <= ANGLE_TOL
    assert np.linalg.norm(p - np.array(rec.position)) <= BULLET_TOL and same_quat(q, rec.orientation, BULLET_TOL)
    json.dumps(rec.to_dict(), allow_nan=False)


# -- the orientation's conventions -------------------------------------------------------------------------------
def test_quaternion_matrix_round_trips_and_is_pybullets(rng):
    for q in rng.normal(size=(200, 4)):
        q /= np.linalg.norm(q)
        r = quaternion_matrix(q)
        assert r.T @ r == pytest.approx(np.eye(3), abs=1e-12) and np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)
        assert r == pytest.approx(np.reshape(pybullet.getMatrixFromQuaternion(q.tolist()), (3, 3)), abs=1e-12)
        assert quaternion_matrix(3.7 * q) == pytest.approx(r, abs=1e-12)  # normalized
        back = matrix_quaternion(r)
        assert back[3] >= 0 and np.array(back) == pytest.approx(q * np.sign(q[3]), abs=1e-12)
    # a quarter turn about z (Hamilton's, active): x goes to y
    assert quaternion_matrix([0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)]) @ [1, 0, 0] == pytest.approx(
        [0, 1, 0], abs=1e-15)


def test_matrix_quaternion_round_trips_random_and_half_turn_rotations(rng):
    mats = []
    for m in rng.normal(size=(200, 3, 3)):  # uniform rotations, by QR, not by quaternions
        qm, rm = np.linalg.qr(m)
        qm = qm @ np.diag(np.sign(np.diag(rm)))
        mats.append(qm if np.linalg.det(qm) > 0 else -qm)
    # half turns (trace -1, w = 0) and near them: Shepperd's other branches
    mats += [axis_angle(a, t) for a in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -2, 3])
             for t in (math.pi, math.pi - 1e-7, 3.0)]
    mats.append(np.eye(3))
    for r in mats:
        q = matrix_quaternion(r)
        assert len(q) == 4 and q[3] >= 0 and np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
        assert quaternion_matrix(q) == pytest.approx(r, abs=1e-12)
    assert matrix_quaternion(np.eye(3)) == pytest.approx([0, 0, 0, 1], abs=1e-15)
    assert matrix_quaternion(axis_angle([1, 0, 0], math.pi)) == pytest.approx([1, 0, 0, 0], abs=1e-15)


def test_rotation_angle_of_known_rotations(rng):
    assert rotation_angle(np.eye(3), axis_angle([0, 0, 1], 0.7)) == pytest.approx(0.7, abs=1e-12)
    assert rotation_angle(np.eye(3), np.eye(3)) == 0.0
    assert rotation_angle(np.eye(3), axis_angle([1, 1, 0], math.pi)) == pytest.approx(math.pi, abs=1e-7)
    for _ in range(20):
        a = quaternion_matrix(rng.normal(size=4))
        axis, t = rng.normal(size=3), rng.uniform(1e-3, math.pi - 1e-3)
        b = a @ axis_angle(axis, t)
        assert rotation_angle(a, b) == pytest.approx(t, abs=1e-9) and rotation_angle(b, a) == pytest.approx(t, abs=1e-9)


@pytest.mark.parametrize("q", [[0, 0, 0, 0], [1e-12, 0, 0, 0], [math.nan, 0, 0, 1], [0, math.inf, 0, 1], [0, 0, 1],
                               [0, 0, 0, 1, 0], [[0, 0, 0, 1]], "abcd", None])
def test_bad_quaternions_are_named(q):
    with pytest.raises(ValueError, match="orientation:"):
        quaternion_matrix(q)


def test_orientation_matrix_takes_rotations_only(rng):
    r = quaternion_matrix(rng.normal(size=4))
    assert orientation_matrix(r) == pytest.approx(r, abs=0)
    q = [0.1, -0.2, 0.3, 0.9]
    assert orientation_matrix(q) == pytest.approx(quaternion_matrix(q), abs=0)
    shear = np.eye(3)
    shear[0, 1] = 0.1
    for bad in (np.diag([1.0, 1.0, -1.0]), -r, 2 * np.eye(3), shear, np.full((3, 3), math.nan)):
        with pytest.raises(ValueError, match="orientation: a 3 x 3 matrix must be a rotation"):
            orientation_matrix(bad)


# -- forward kinematics and reaching ---------------------------------------------------------------------------
def test_fk_is_pybullets_and_the_urdfs(ur5, bullet, rng):
    """PoseArm.fk: position and quaternion (x, y, z, w) of tool0, as PyBullet's (up to its single precision and the
    quaternion's sign) and as the URDF's own chain computed here in double precision."""
    for q in [np.zeros(6)] + [random_q(ur5, rng) for _ in range(10)]:
        assert all(j.lower <= v <= j.upper for j, v in zip(ur5.chain.movable, q))
        pos, quat = ur5.fk(q)
        p, qb = bullet.fk(q)
        assert np.max(np.abs(np.array(pos) - p)) <= BULLET_TOL and same_quat(quat, qb, BULLET_TOL)
        t = urdf_fk(q)
        assert pos == pytest.approx(t[:3, 3], abs=1e-12)
        assert quaternion_matrix(quat) == pytest.approx(t[:3, :3], abs=1e-12) and quat[3] >= 0
    ur5.reset()
    assert ur5.fk() == ur5.fk(np.zeros(6))


def test_reaches_random_poses_rechecked_by_pybullet(ur5, bullet):
    """25 poses of random configurations (PyBullet's tool0 the target), each from the reset start."""
    rng = np.random.default_rng(7)
    for _ in range(25):
        position, quat = bullet.fk(random_q(ur5, rng))
        ur5.reset()
        rec = ur5.reach_pose(position, quat)
        check_reached(rec, bullet, position, quat)
        assert rec.kind == "reach_pose" and rec.robot == "ur5" and rec.tip == "tool0" and rec.refined
        assert rec.start_positions == [0.0] * 6 and np.array_equal(ur5.q, rec.joint_positions)
        assert rec.target_position == pytest.approx(position, abs=1e-15)
        assert same_quat(rec.target_orientation, quat / np.linalg.norm(quat), 1e-12) and rec.target_orientation[3] >= 0
        assert math.isfinite(rec.factorized_position_error) and rec.factorized_position_error >= 0
        assert rec.position_error <= rec.factorized_position_error + 1e-12  # the refinement never loses ground


def test_without_refinement_the_error_is_the_factorizations(bullet):
    arm = robot("ur5", refine=False)
    assert isinstance(arm, PoseArm) and not arm.solver.refine
    rng = np.random.default_rng(5)
    for _ in range(5):
        position, quat = bullet.fk(random_q(arm, rng))
        arm.reset()
        rec = arm.reach_pose(position, quat)
        assert not rec.refined and rec.status in ("reached", "beyond_tolerance"), rec.reason
        assert rec.position_error == pytest.approx(rec.factorized_position_error, rel=1e-9, abs=1e-15)
        p, _ = bullet.fk(rec.joint_positions)
        assert np.linalg.norm(p - position) == pytest.approx(rec.position_error, abs=2 * BULLET_TOL)


def test_all_branches_change_the_joints_least(ur5, bullet):
    rng = np.random.default_rng(3)
    strictly = 0
    for _ in range(6):
        position, quat = bullet.fk(random_q(ur5, rng))
        ur5.reset()
        near = ur5.reach_pose(position, quat, branches="nearest")
        ur5.reset()
        every = ur5.reach_pose(position, quat, branches="all")
        check_reached(near, bullet, position, quat)
        check_reached(every, bullet, position, quat)
        assert every.branches_tried == 4 and 1 <= near.branches_tried <= 4
        change = [np.max(np.abs(np.subtract(r.joint_positions, r.start_positions))) for r in (near, every)]
        assert change[1] <= change[0] + 1e-12
        strictly += change[1] < change[0] - 1e-6
    assert strictly > 0  # some pose's nearest branch is not the least change: "all" chose another


def test_track_pose_moves_along_a_line_while_turning(ur5, bullet):
    """60 ticks: the tool 5 cm along x while it turns 20 degrees about its own z; each tick reached (re-checked by
    PyBullet), on the branch it started on, with a small joint change, its record JSON."""
    ur5.reset()
    p0, q0 = bullet.fk([0.3, -1.2, 1.5, -1.0, -1.5, 0.2])
    first = ur5.reach_pose(p0, q0)
    check_reached(first, bullet, p0, q0)
    r0, prev = quaternion_matrix(q0), np.array(first.joint_positions)
    for k in range(1, 61):
        f = k / 60
        position = p0 + f * np.array([0.05, 0.0, 0.0])
        rot = r0 @ axis_angle([0, 0, 1], math.radians(20) * f)
        rec = ur5.track_pose(position, rot)
        check_reached(rec, bullet, position, matrix_quaternion(rot))
        assert rec.kind == "track_pose" and rec.branch == first.branch
        assert rec.start_positions == pytest.approx(prev, abs=0)
        assert np.max(np.abs(np.array(rec.joint_positions) - prev)) < 0.1
        prev = np.array(rec.joint_positions)
    # the tool did turn: 20 degrees about its z from the first pose, 5 cm from it
    assert quat_angle_deg(bullet.fk(prev)[1], q0) == pytest.approx(20.0, abs=2 * ANGLE_TOL)
    assert np.linalg.norm(bullet.fk(prev)[0] - p0) == pytest.approx(0.05, abs=2 * POS_TOL)


def test_a_pose_out_of_reach_gives_the_nearest(ur5, bullet):
    ur5.reset()
    start = np.array(ur5.fk()[0])
    target = np.array([3.0, 0.0, 0.0])
    rec = ur5.reach_pose(target, [0, 0, 0, 1])
    assert rec.status == "out_of_reach" and not rec.success and "beyond the arm's links" in rec.reason
    assert math.isfinite(rec.position_error) and rec.within_limits
    assert rec.position_error < np.linalg.norm(start - target)  # nearer than where it stood
    p, _ = bullet.fk(rec.joint_positions)
    assert np.linalg.norm(p - target) == pytest.approx(rec.position_error, abs=2 * BULLET_TOL)
    json.dumps(rec.to_dict(), allow_nan=False)
    position, quat = bullet.fk([0.3, -1.2, 1.5, -1.0, -1.5, 0.2])  # and it reaches on from there
    check_reached(ur5.reach_pose(position, quat), bullet, position, quat)


@pytest.mark.parametrize("position, orientation, kw, message", [
    ([math.nan, 0.1, 0.3], [0, 0, 0, 1], {}, "target:"),
    ([0.4, 0.1, 0.3], [0, 0, 0, 0], {}, "orientation: the quaternion"),
    ([0.4, 0.1, 0.3], np.diag([1.0, -1.0, 1.0]), {}, "orientation: a 3 x 3 matrix"),
    ([0.4, 0.1, 0.3], [0, 0, 0, 1], {"branches": "bogus"}, "branches: is 'bogus'"),
    ([0.4, 0.1, 0.3], [0, 0, 0, 1], {"deadline": -1}, "deadline: is -1"),
])
def test_bad_pose_input_is_named_and_moves_nothing(ur5, position, orientation, kw, message):
    ur5.reset()
    with pytest.raises(ValueError, match=message):
        ur5.reach_pose(position, orientation, **kw)
    assert np.array_equal(ur5.q, np.zeros(6))


def test_chains_that_cannot_turn_the_tool_are_refused():
    with pytest.raises(ValueError, match=r"the chain to 'wrist_1_link' has 4 moving joints.*the wrist's are missing"):
        pose_arm(model("ur5").path(), "wrist_1_link")
    with pytest.raises(ValueError, match="the tip 'no_such_link' is not a link"):
        pose_arm(model("ur5").path(), "no_such_link")


# -- the command line -----------------------------------------------------------------------------------------
def test_cli_position_only_model_refuses_an_orientation(capsys):
    assert cli.main(["reach", "0.4", "0.1", "0.3", "--robot", "ur5-wrist", "--quat", "0", "0", "0", "1"]) == 2
    err = capsys.readouterr().err
    assert "'ur5-wrist' reaches positions only: its wrist (wrist_2_joint, wrist_3_joint) is locked" in err
    assert cli.main(["reach", "0.4", "0.1", "0.3", "--robot", "ur5", "--quat", "0", "0", "0", "1",
                     "--rpy", "0", "0", "0"]) == 2
    assert "give either --quat QX QY QZ QW or --rpy R P Y, not both" in capsys.readouterr().err


def test_cli_reach_pose_by_quaternion_and_by_rpy(capsys, bullet):
    position, quat = bullet.fk([-0.7, -1.9, 2.0, 0.4, 1.1, -2.5])
    r = quaternion_matrix(quat)  # its roll, pitch, yaw (about the fixed x, y, z: Rz Ry Rx), computed here
    rpy = (math.atan2(r[2, 1], r[2, 2]), -math.asin(r[2, 0]), math.atan2(r[1, 0], r[0, 0]))
    assert same_quat(pybullet.getQuaternionFromEuler(rpy), quat / np.linalg.norm(quat), 1e-12)  # PyBullet's too
    point = [repr(float(v)) for v in position]
    recs = []
    for orientation in (["--quat", *map(repr, quat.tolist())], ["--rpy", *map(repr, rpy)]):
        assert cli.main(["reach", *point, "--robot", "ur5", *orientation, "--json"]) == 0
        lines = capsys.readouterr().out.strip().splitlines()
        assert len(lines) == 1
        recs.append(json.loads(lines[0]))
    assert rpy_matrix(rpy) == pytest.approx(r, abs=1e-12)
    for rec in recs:
        assert rec["success"] and rec["kind"] == "reach_pose" and rec["joint_names"] == UR5_JOINTS
        p, q = bullet.fk(rec["joint_positions"])
        assert np.linalg.norm(p - position) <= POS_TOL + BULLET_TOL and quat_angle_deg(q, quat) <= ANGLE_TOL
    assert recs[1]["joint_positions"] == pytest.approx(recs[0]["joint_positions"], abs=1e-9)


def test_cli_tracks_a_pose_path(tmp_path, capsys, bullet):
    rows = ["t,x,y,z,qx,qy,qz,qw"]
    for k in range(10):  # a smooth path: the tool0 of configurations 0.01 rad apart in every joint
        p, q = bullet.fk(np.array([0.3, -1.2, 1.5, -1.0, -1.5, 0.2]) + 0.01 * k)
        rows.append(",".join(repr(float(v)) for v in [0.1 * k, *p, *q]))
    path, out = tmp_path / "poses.csv", tmp_path / "poses.jsonl"
    path.write_text("\n".join(rows) + "\n")
    assert cli.main(["track", "--robot", "ur5", "--path", str(path), "--out", str(out), "--quiet"]) == 0, \
        capsys.readouterr().err
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(recs) == 10
    for row, rec in zip(rows[1:], recs):
        target = np.array([float(v) for v in row.split(",")[1:]])
        assert rec["kind"] == "track_pose" and rec["success"], rec["reason"]
        p, q = bullet.fk(rec["joint_positions"])
        assert np.linalg.norm(p - target[:3]) <= POS_TOL + BULLET_TOL and quat_angle_deg(q, target[3:]) <= ANGLE_TOL


def test_cli_track_refuses_a_zero_quaternion_naming_its_line(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("t,x,y,z,qx,qy,qz,qw\n0,0.4,0.1,0.3,0,0,0,1\n0.1,0.4,0.1,0.3,0,0,0,1\n0.2,0.4,0.1,0.3,0,0,0,0\n")
    assert cli.main(["track", "--robot", "ur5", "--path", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"path: {path} line 4: orientation: the quaternion [0.0, 0.0, 0.0, 0.0] has norm 0" in err


def test_a_joint_goes_the_short_way_round_within_its_limits(ur5):
    """A wrist at 3.0 rad, the tool rolled by +0.1 a tick: wrist 3 goes to 3.1, 3.2, 3.3 (its limits are +-2 pi),
    not round to -3.08."""
    q0 = np.array([0.3, -1.2, 1.5, -1.8, -1.57, 3.0])
    ur5._start = q0
    ur5.reset()
    p, quat = ur5.fk(q0)
    for k in (1, 2, 3):
        rec = ur5.track_pose(p, quaternion_matrix(quat) @ axis_angle(ur5.solver.a6_tip, 0.1 * k))
        assert rec.success
        assert abs(rec.joint_positions[5] - (3.0 + 0.1 * k)) < 1e-6 or abs(rec.joint_positions[5] - (3.0 - 0.1 * k)) < 1e-6
        assert np.max(np.abs(np.array(rec.joint_positions) - q0)) < 0.35
    ur5._start = np.zeros(6)
    ur5.reset()


def test_unknown_settings_and_the_robots_experiment_refuse_pose_models():
    from cmlarm.lab.experiments.robots import robots_evaluation

    with pytest.raises(ValueError, match="window: is not a setting of a pose arm"):
        robot("ur5", window=3)
    with pytest.raises(ValueError, match="models: 'ur5' reaches poses: `cmlarm experiment pose`"):
        robots_evaluation(["ur5"], 2, 0, 1)


@pytest.mark.parametrize("text, message", [
    ("t,x,y,z\n0,0.4,0.2,0.3\n", "must start with a header t,x,y,z,qx,qy,qz,qw"),
    ("t,x,y,z,qx,qy,qz,qw\n0,0.4,0.2,0.3,0,0,0,1\n0,0.4,0.2,0.3,0,0,0,1\n", "line 3: t must increase"),
    ("t,x,y,z,qx,qy,qz,qw\n0,0.4,0.2,0.3,0,0,nan,1\n", "line 2"),
])
def test_cli_track_refuses_a_bad_pose_path(tmp_path, capsys, text, message):
    path = tmp_path / "poses.csv"
    path.write_text(text)
    assert cli.main(["track", "--robot", "ur5", "--path", str(path), "--quiet"]) == 2
    assert message in capsys.readouterr().err


def test_cli_track_checks_its_output_before_any_work(tmp_path, capsys):
    path, out = tmp_path / "poses.csv", tmp_path / "ticks.jsonl"
    path.write_text("t,x,y,z,qx,qy,qz,qw\n0,0.4,0.2,0.3,0,0,0,1\n")
    out.write_text("kept\n")
    assert cli.main(["track", "--robot", "ur5", "--path", str(path), "--out", str(out), "--quiet"]) == 2
    assert "out:" in capsys.readouterr().err and out.read_text() == "kept\n"
