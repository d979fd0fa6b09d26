"""`cmlarm experiment pose` (issue 32's evidence): the protocol's poses (PyBullet's forward kinematics), every
solver's row recomputed by PyBullet, the pose path against EAIK's branch-consistent track, the table, bad input."""

import json
import math

import numpy as np
import pytest

from cmlarm.arm.kinematics import rotation_angle
from cmlarm.lab.experiments import pose as exp
from cmlarm.robots.models import model, robot


@pytest.fixture(scope="module")
def rows():
    return [r.to_dict() for r in exp.pose_evaluation(8, seed=5, target_seed=6, solvers=list(exp.SOLVERS), ticks=15)]


def test_every_solver_has_its_row_and_the_shares_are_fractions(rows):
    protocol = [r for r in rows if r["experiment"] == "pose"]
    assert [r["solver"] for r in protocol] == list(exp.SOLVERS)
    for r in protocol:
        assert r["poses"] == 8 and r["seed"] == 5 and r["target_seed"] == 6
        assert set(r["within"]) == {"1mm_0.5deg", "0.1mm_0.1deg", "1e-5"}
        assert all(0.0 <= v <= 1.0 for v in r["within"].values())
        assert r["within"]["1mm_0.5deg"] >= r["within"]["0.1mm_0.1deg"] >= r["within"]["1e-5"]
        assert r["limit_violations"] == 0 and r["time_ms_median"] > 0
    by = {r["solver"]: r for r in protocol}
    assert by["eaik"]["within"]["1e-5"] == 1.0  # every pose is reachable: drawn from configurations
    assert by["cmlarm"]["within"]["1mm_0.5deg"] == 1.0 and by["cmlarm-factorized"]["within"]["1mm_0.5deg"] == 1.0
    assert by["cmlarm-factorized"]["within"]["1e-5"] <= by["cmlarm"]["within"]["1e-5"]
    json.dumps(rows, allow_nan=False)


def test_the_protocol_targets_are_pybullet_poses_of_configurations_within_the_limits():
    arm = robot("ur5")
    bullet = exp.BulletPose(model("ur5").path(), arm.joint_names, "tool0")
    try:
        qs, targets = exp.draw_poses(arm.solver._limits, 20, 3, bullet)
        lo, hi = np.array(arm.solver._limits).T
        assert np.all((qs >= lo) & (qs <= hi)) and qs.std(axis=0).min() > 0.5
        for q, (p, r) in zip(qs, targets):
            mine, quat = arm.fk(q)  # the chain's own forward kinematics against PyBullet's
            assert np.allclose(mine, p, atol=1e-9)
            from cmlarm.arm.kinematics import quaternion_matrix

            assert rotation_angle(quaternion_matrix(quat), r) < 1e-6
    finally:
        bullet.close()


def test_the_pose_path_is_followed_without_a_flip_near_the_optimum(rows):
    path = [r for r in rows if r["experiment"] == "pose_path"]
    assert len(path) == 1
    p = path[0]
    assert p["ticks"] == 15 and p["within"] == 15 and p["branch_flips"] == 0
    assert math.isfinite(p["optimum_motion"]) and p["optimum_motion"] > 0
    assert 0.9 <= p["motion_ratio"] <= 1.1
    assert p["latency_ms_p50"] <= p["latency_ms_p99"] <= p["latency_ms_max"]


def test_table_lists_every_row(rows):
    text = exp.table(rows)
    for name in exp.SOLVERS:
        assert f"| ur5 | {name} | 8 |" in text
    assert "| ur5 | cmlarm track_pose | 15 | 15 | 0 |" in text


def test_the_panda_rows_and_its_path():
    """The 7-joint Panda: cmlarm and the two peers that take 7 joints (EAIK takes 6: no row), every answer within
    the joints' limits, the path followed without a flip (no analytic optimum: its motion only)."""
    rows = [r.to_dict() for r in exp.pose_evaluation(6, seed=7, target_seed=8, solvers=list(exp.SOLVERS), ticks=12,
                                                      models=["panda"])]
    protocol = {r["solver"]: r for r in rows if r["experiment"] == "pose"}
    assert set(protocol) == {"cmlarm", "cmlarm-factorized", "trac-ik", "rtb-ik_lm"}
    assert all(r["robot"] == "panda" and r["limit_violations"] == 0 for r in protocol.values())
    assert protocol["cmlarm"]["within"]["1mm_0.5deg"] == 1.0
    path = [r for r in rows if r["experiment"] == "pose_path"][0]
    assert path["within"] == 12 and path["branch_flips"] == 0 and path["optimum_motion"] is None
    assert path["motion"] > 0.05  # the tool moved 0.36 m and turned 90 degrees
    json.dumps(rows, allow_nan=False)
    assert "| panda | cmlarm track_pose | 12 | 12 | 0 |" in exp.table(rows)


def test_unknown_or_missing_solvers_are_named(monkeypatch):
    with pytest.raises(ValueError, match="solvers: unknown 'kdl'"):
        exp.pose_evaluation(2, 0, 1, ["kdl"], 0)
    with pytest.raises(ValueError, match="models: 'ur5-wrist' is not a pose model"):
        exp.pose_evaluation(2, 0, 1, ["cmlarm"], 0, models=["ur5-wrist"])
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "pytracik" else real(name, *a))
    from cmlarm.io.packages import MissingPackage

    with pytest.raises(MissingPackage, match="trac-ik needs pytracik, which is not installed: pip install pytracik"):
        exp.pose_evaluation(2, 0, 1, ["trac-ik"], 0)
