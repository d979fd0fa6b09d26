import json
import math
import os
import subprocess

import numpy as np
import pytest

import cmlarm
from cmlarm import experiments, kinematics
from cmlarm.arm import Arm3D, joints_3d, make_controller, preset_record, reach_record


def test_presets_match_the_paper():
    paper = preset_record("paper")
    assert [s["states"] for s in paper["segments"]] == [19, 23, 29] and paper["lengths"] == [1.0, 1.0, 1.0]
    assert all(s["graph"] == "ring" for s in paper["segments"]) and not paper["constrained"]
    assert [s["states"] for s in preset_record("uniform29")["segments"]] == [29, 29, 29]
    c = preset_record("constrained")
    assert c["lengths"] == [1.0, 1.0, 0.5] and c["constrained"]
    starts = [s["start_rad"] for s in c["segments"]]
    spans = [s["span_rad"] for s in c["segments"]]
    np.testing.assert_allclose(starts, [0, 3 * np.pi / 2, 15 * np.pi / 8])  # Eq. 25
    np.testing.assert_allclose(spans, [np.pi, np.pi, np.pi / 2])
    assert cmlarm.Arm(cmlarm.preset("ring4")).num_segments == 4


def test_cpp_kinematics_match_analytic():
    arm = cmlarm.Arm(cmlarm.preset("constrained", d=256))
    rng = np.random.default_rng(0)
    for _ in range(20):
        idx = [int(rng.integers(m)) for m in arm.sizes]
        a = arm.angles(idx)
        np.testing.assert_allclose(arm.joints(idx), kinematics.joint_positions([1, 1, 0.5], a), atol=1e-12)
        j = kinematics.joint_positions([1, 1, 0.5], a)
        analytic_ok = not kinematics.below_floor(j) and not kinematics.self_crossing(j)
        assert arm.valid(idx) == analytic_ok, (idx, arm.violation(idx))


def test_reach_record_fields_and_frame():
    ctl = make_controller("paper")
    rec = reach_record(ctl, ctl.reach([1.5, 1.2]), "paper", "resonator", 0)
    for key in ("target", "preset", "method", "seed", "success", "reason", "indices", "angles_rad", "joint_rad",
                "end_effector", "displacement", "similarity", "threshold", "inits", "iterations", "trajectory_rad"):
        assert key in rec
    json.dumps(rec)
    lengths = preset_record("paper")["lengths"]
    # Anyone can recompute the end effector from angles_rad and the preset's lengths.
    np.testing.assert_allclose(kinematics.end_effector(lengths, rec["angles_rad"]), rec["end_effector"], atol=1e-9)
    np.testing.assert_allclose(np.cumsum(rec["joint_rad"]), rec["angles_rad"], atol=1e-9)
    assert rec["trajectory_rad"][-1] == rec["angles_rad"]
    assert rec["attempts"] >= 1
    assert rec["displacement"] == pytest.approx(np.linalg.norm(np.subtract(rec["end_effector"], [1.5, 1.2])))


def test_each_step_moves_each_segment_one_state_at_most():
    ctl = make_controller("paper")
    r = ctl.reach([-1.2, -0.4])
    traj = np.array(r.trajectory)
    sizes = np.array(ctl.arm.sizes)
    diff = np.abs(np.diff(traj, axis=0))
    assert np.all(np.minimum(diff, sizes - diff) <= 1)
    for k, path in enumerate(r.segment_paths):
        assert path[0] == r.start[k] and path[-1] == r.indices[k]


@pytest.mark.parametrize("preset", ["paper", "uniform29", "constrained"])
def test_reach_many_targets_no_violations(preset):
    rec = experiments.reach_evaluation(preset, targets=40, d=1024)
    assert rec["within_0.1"] >= 0.95
    if preset == "constrained":
        assert rec["floor_violations"] == 0 and rec["crossing_violations"] == 0


def test_violation_check_detects_floor_and_crossing():
    """The independent check used on trajectories flags real violations."""
    low = {"target": [0, 0], "trajectory_rad": [[0.0, -np.pi / 2, 0.0]]}
    assert experiments.trajectory_violations(low, [1, 1, 0.5])["floor"] == 1
    cross = {"target": [0, 0], "trajectory_rad": [[0.0, np.pi * 0.6, -np.pi * 0.45, 0.1]]}
    j = kinematics.joint_positions([1, 1, 1, 1], cross["trajectory_rad"][0])
    assert kinematics.self_crossing(j) == bool(experiments.trajectory_violations(cross, [1, 1, 1, 1])["crossing"])
    folded = {"target": [0, 0], "trajectory_rad": [[0.3, 0.3 + np.pi, 0.0]]}
    assert experiments.trajectory_violations(folded, [1, 1, 0.5])["crossing"] == 1


def test_valid_mask_matches_valid():
    arm = cmlarm.Arm(cmlarm.preset("constrained", d=128))
    mask = arm.valid_mask()
    assert mask.shape == (19 * 23 * 29,) and 0 < mask.sum() < len(mask)
    for i in (0, 1, 500, 7000, len(mask) - 1):
        assert mask[i] == arm.valid(arm.unflatten(i))
    assert cmlarm.Arm(cmlarm.preset("paper", d=128)).valid_mask().all()


def test_coverage_plot(tmp_path):
    png = tmp_path / "c.png"
    rec = experiments.coverage("constrained", plot=str(png))
    assert png.stat().st_size > 5000 and rec["covered"] <= rec["grid_points"]


def test_coverage_records():
    c = experiments.coverage("paper")
    assert c["configurations"] == 12673 and c["grid_points"] == 2809 and 0.9 < c["coverage"] <= 1.0
    u = experiments.coverage("uniform29")
    assert u["configurations"] == 24389 and u["coverage"] < c["coverage"]


def test_out_of_reach_hole_and_below_floor():
    ctl = make_controller("constrained")
    far = ctl.reach([4.0, 1.0])
    assert not far.success and far.status == "out_of_reach" and far.used_nearest
    low = ctl.reach([1.0, -0.3])
    assert low.status == "below_floor" and not low.success
    # (0, 0.1) is inside the reach but no valid configuration ends within 0.39 of it: a hole.
    hole = ctl.reach([0.0, 0.1])
    assert hole.status == "nearest" and hole.used_nearest and not hole.success
    assert 0.35 < hole.displacement < 0.45 and "no configuration reaches" in hole.reason
    ctl2 = make_controller("paper")
    with pytest.raises(ValueError, match="^target: "):
        ctl2.reach([np.nan, 0.0])
    with pytest.raises(ValueError, match="^target: "):
        ctl2.reach([1.0, 2.0, 3.0])


def test_3d_reach_matches_analytic_3d_kinematics():
    arm3 = Arm3D("constrained", base_states=64, d=1024)
    target = [1.0, 0.5, 0.8]
    rec = arm3.reach(target)
    joints = joints_3d([1, 1, 0.5], rec["angles_rad"])
    np.testing.assert_allclose(joints[-1], rec["end_effector"], atol=1e-9)
    az = math.atan2(0.5, 1.0)
    assert abs(rec["angles_rad"][0] - az) <= math.pi / 64 + 1e-9  # the nearest of 64 base states
    assert rec["plane_displacement"] <= 0.1
    # base-first order; the trajectory starts at the start configuration and ends at the final one
    assert len(rec["indices"]) == 4 and rec["trajectory_rad"][-1] == rec["angles_rad"]
    assert np.all(joints[:, 2] >= -1e-9)
    with pytest.raises(ValueError, match="^target: "):
        arm3.reach([1.0, np.inf, 0.0])


def test_3d_split_and_lift_are_inverse():
    for t in ([1.0, 0.5, 0.8], [-0.3, 1.2, 0.1], [0.0, -1.0, 1.0]):
        az, plane = Arm3D.split(t)
        np.testing.assert_allclose(Arm3D.lift(np.array(plane), az), t, atol=1e-12)


def test_bad_arm_specifications():
    with pytest.raises(ValueError, match="^segments: "):
        cmlarm.Arm(cmlarm.ArmSpec([]))
    with pytest.raises(ValueError, match=r"^segments\[0\]\.states: "):
        cmlarm.Arm(cmlarm.ArmSpec([cmlarm.Segment(states=1)]))
    with pytest.raises(ValueError, match=r"^segments\[1\]\.length: "):
        cmlarm.Arm(cmlarm.ArmSpec([cmlarm.Segment(), cmlarm.Segment(length=0)]))
    with pytest.raises(ValueError, match=r"^segments\[0\]\.length: "):
        cmlarm.Arm(cmlarm.ArmSpec([cmlarm.Segment(length=-1)]))
    with pytest.raises(ValueError, match=r"^segments\[0\]\.span: "):
        cmlarm.Arm(cmlarm.ArmSpec([cmlarm.Segment(ring=False, span=0)]))
    with pytest.raises(ValueError, match="^preset: "):
        cmlarm.preset("octopus")
    with pytest.raises(ValueError, match="^method: "):
        make_controller("paper", method="newton")
    with pytest.raises(ValueError, match="^start: "):
        make_controller("constrained", start=[0, 0, 14])
    arm = cmlarm.Arm(cmlarm.preset("paper", d=256))
    with pytest.raises(ValueError, match="^k: "):
        arm.cml(3)
    with pytest.raises(ValueError, match="^indices: "):
        arm.end_effector([0, 0])
    with pytest.raises(ValueError, match="^indices: "):
        arm.angles([0, 0, 99])
    with pytest.raises(ValueError, match="^target: "):
        arm.nearest_configuration([np.nan, 0.0])
    with pytest.raises(ValueError, match="^retries: "):
        cmlarm.Controller(arm, retries=-1)
    with pytest.raises(ValueError, match="^tolerance: "):
        cmlarm.Controller(arm, tolerance=0)
    with pytest.raises(ValueError, match="^base_states: "):
        Arm3D(base_states=1)


def test_python_and_cpp_example_agree():
    """The same reach from Python and from the C++ example program gives the same configuration."""
    exe = os.environ.get("CMLARM_EXAMPLE")
    if not exe:
        pytest.skip("CMLARM_EXAMPLE is not set (scripts/run-tests.sh sets it to the built example)")
    for x, y, seed in ((1.5, 1.2, 0), (-0.7, 2.1, 3), (0.4, -1.9, 7)):
        out = subprocess.run([exe, str(x), str(y), str(seed)], capture_output=True, text=True).stdout
        cpp = [int(v) for v in out.splitlines()[0].split()[1:]]
        ctl = make_controller("paper", seed=seed)
        assert ctl.reach([x, y]).indices == cpp
