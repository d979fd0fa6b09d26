"""The 7-joint Panda's full pose (cmlarm.robots.pose_seven): reaches re-checked by PyBullet within the joints'
tight ranges, the redundancy taken by the last joint where it can, ticks, structure and settings refused."""

import math

import numpy as np
import pytest

from cmlarm.arm.kinematics import quaternion_matrix, rotation_angle
from cmlarm.lab.experiments.pose import BulletPose
from cmlarm.robots.models import model, robot
from cmlarm.robots.pose_arm import seven_arm


@pytest.fixture(scope="module")
def panda():
    return robot("panda")


@pytest.fixture(scope="module")
def bullet(panda):
    b = BulletPose(model("panda").path(), panda.joint_names, "panda_link8")
    yield b
    b.close()


def test_reaches_random_poses_within_the_ranges_rechecked_by_pybullet(panda, bullet):
    lo, hi = np.array(panda.solver._limits).T
    assert lo[3] == pytest.approx(-3.0718) and hi[5] == pytest.approx(3.7525)  # the tight ranges, the URDF's
    rng = np.random.default_rng(21)
    for _ in range(15):
        p, r = bullet(rng.uniform(lo, hi))
        panda._start = (lo + hi) / 2
        panda.reset()
        rec = panda.reach_pose(p, r)
        assert rec.success and rec.status == "reached", rec.reason
        q = np.array(rec.joint_positions)
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9) and rec.within_limits
        bp, br = bullet(q)
        assert np.linalg.norm(bp - p) <= 1e-3 and math.degrees(rotation_angle(br, r)) <= 0.5
        assert rec.position_error <= rec.factorized_position_error + 1e-12
        assert set(rec.branch) == {"q7", "shoulder", "swivel"} and len(rec.joint_names) == 7


def test_a_roll_about_the_tool_axis_is_the_last_joints(panda):
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    panda._start = q0
    panda.reset()
    p, quat = panda.fk(q0)
    roll = np.array([[math.cos(0.3), -math.sin(0.3), 0], [math.sin(0.3), math.cos(0.3), 0], [0, 0, 1]])
    rec = panda.track_pose(p, quaternion_matrix(quat) @ roll)
    assert rec.success and rec.kind == "track_pose"
    dq = np.array(rec.joint_positions) - q0
    assert abs(abs(dq[6]) - 0.3) < 1e-6 and np.max(np.abs(dq[:6])) < 1e-6


def test_a_short_path_moves_little_each_tick(panda):
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    panda._start = q0
    panda.reset()
    p0, quat = panda.fk(q0)
    prev = q0
    for k in range(20):
        rec = panda.track_pose(np.array(p0) + [0.0, 0.002 * k, -0.001 * k], quat)
        q = np.array(rec.joint_positions)
        assert rec.success and np.max(np.abs(q - prev)) < 0.05
        prev = q


def test_out_of_reach_and_bad_input(panda):
    panda.reset()
    rec = panda.reach_pose([2.0, 0.0, 0.5], [0, 0, 0, 1])
    assert rec.status == "out_of_reach" and not rec.success and "elbow's reach" in rec.reason
    assert np.allclose(rec.joint_positions, rec.start_positions)  # nothing moved: the arm as it stands is the nearest
    with pytest.raises(ValueError, match="orientation"):
        panda.reach_pose([0.4, 0.0, 0.5], [0, 0, 0, 0])


def test_a_chain_not_of_the_family_and_unknown_settings_are_refused():
    with pytest.raises(ValueError, match="has 6 moving joints; the Panda's family has seven"):
        seven_arm(model("ur5").path(), "tool0")
    with pytest.raises(ValueError, match="wrist_states: is not a setting of a 7-joint pose arm"):
        seven_arm(model("panda").path(), "panda_link8", wrist_states=3)


def test_cli_reaches_a_panda_pose_and_prints_it(capsys):
    from cmlarm.cli import main

    assert main(["reach", "0.5", "0.1", "0.4", "--robot", "panda", "--quat", "1", "0", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert "status       reached" in out and "panda_joint7" in out and "branch q7 " in out


def test_a_spent_deadline_leaves_the_arm_where_it_stands_and_says_so(panda):
    panda._start = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    panda.reset()
    rec = panda.track_pose([0.3, 0.3, 0.5], [1, 0, 0, 0], deadline=1e-9)
    assert not rec.success and "deadline" in rec.reason
    assert np.allclose(rec.joint_positions, rec.start_positions)
