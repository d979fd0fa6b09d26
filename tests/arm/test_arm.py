import json
import math
import os
import subprocess

import numpy as np
import pytest

import cmlarm
from cmlarm.arm import kinematics
from cmlarm.arm.arm3d import Arm3D
from cmlarm.arm.controller import make_controller, reach_record
from cmlarm.arm.kinematics import joints_3d
from cmlarm.arm.spec import preset_record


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
    # the relative joint angles add up to the absolute ones (modulo 2 pi: each is reported in (-pi, pi])
    gap = np.cumsum(rec["joint_rad"]) - np.asarray(rec["angles_rad"])
    np.testing.assert_allclose(np.angle(np.exp(1j * gap)), 0.0, atol=1e-9)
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


def test_valid_mask_matches_valid():
    arm = cmlarm.Arm(cmlarm.preset("constrained", d=128))
    mask = arm.valid_mask()
    assert mask.shape == (19 * 23 * 29,) and 0 < mask.sum() < len(mask)
    for i in (0, 1, 500, 7000, len(mask) - 1):
        assert mask[i] == arm.valid(arm.unflatten(i))
    assert cmlarm.Arm(cmlarm.preset("paper", d=128)).valid_mask().all()


def test_out_of_reach_hole_and_below_floor():
    ctl = make_controller("constrained")
    far = ctl.reach([4.0, 1.0])
    assert not far.success and str(far.status) == "out_of_reach" and far.used_nearest
    assert ctl.arm.bounds.contains(far.aim)
    low = ctl.reach([1.0, -0.3])
    assert low.status == cmlarm.ReachStatus.below_floor and not low.success and low.aim[1] >= 0
    # (0, 0.1) is within the bounds but no valid configuration ends within 0.39 of it (the workspace
    # table says so): a hole, found by the factorizer in a bounded number of initializations.
    hole = ctl.reach([0.0, 0.1])
    assert hole.status == cmlarm.ReachStatus.beyond_tolerance and not hole.used_nearest and not hole.success
    assert hole.displacement > 0.35 and "hole" in hole.reason
    assert hole.attempts == 3 and hole.factorization.inits <= 3 * 50 * 4
    ctl2 = make_controller("paper")
    with pytest.raises(ValueError, match="^target: "):
        ctl2.reach([np.nan, 0.0])
    with pytest.raises(ValueError, match="^target: "):
        ctl2.reach([1.0, 2.0, 3.0])


def test_3d_reach_matches_analytic_3d_kinematics():
    arm3 = Arm3D("constrained", base_states=64, d=1024)
    target = [1.0, 0.5, 0.8]
    rec = arm3.reach(target).to_dict()
    joints = joints_3d(rec["lengths"], rec["angles_rad"])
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
    for arm in (None, 3, ["paper"]):  # not a preset's name, a spec record or an ArmSpec: said so, not 'preset: None'
        with pytest.raises(TypeError, match=r"^arm: is .*; an arm is a preset's name, a spec record"):
            make_controller(arm)
        with pytest.raises(TypeError, match=r"^arm: is "):
            cmlarm.Arm3D(arm)
    with pytest.raises(ValueError, match=r"^plane_tolerance: is -1; must be finite and > 0"):
        cmlarm.Arm3D("paper", plane_tolerance=-1)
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
        cmlarm.ReachConfig(retries=-1)
    for bad in (0, -0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="^tolerance: "):
            cmlarm.ReachConfig(tolerance=bad)
    for bad in (0, 1.5, float("nan")):
        with pytest.raises(ValueError, match="^aim: "):
            cmlarm.ReachConfig(aim=bad)
    with pytest.raises(ValueError, match="^max_steps: "):
        cmlarm.PlanConfig(max_steps=-1)
    with pytest.raises(ValueError, match="^tolerance: "):
        make_controller("paper", tolerance=0)
    with pytest.raises(ValueError, match="^arm: "):
        cmlarm.Controller(None)
    with pytest.raises(ValueError, match="^segments: "):
        cmlarm.Arm(cmlarm.ArmSpec([cmlarm.Segment()] * 13))
    with pytest.raises(ValueError, match="^i: "):
        arm.unflatten(-1)
    with pytest.raises(ValueError, match="^i: "):
        arm.unflatten(19 * 23 * 29)
    with pytest.raises(ValueError, match="^node: "):
        arm.cml(0).block_node(19)
    with pytest.raises(ValueError, match="^edge: "):
        arm.cml(2).block_edge(2 * 29)
    with pytest.raises(ValueError, match="^node: "):
        arm.cml(1).unblock_node(-1)
    with pytest.raises(ValueError, match="^base_states: "):
        Arm3D(base_states=1)
    with pytest.raises(ValueError, match="^base_states: is 5000; at most 4096"):
        Arm3D(base_states=5000)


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


# ---- The controller for any arm ----------------------------------------------------------------------


@pytest.mark.parametrize("n", [1, 2, 6, 12])
def test_ring_arms_reach_without_the_workspace_table(n):
    """ring1..ring12 reach through the factorizer; from 6 segments on the table cannot even be built."""
    ctl = make_controller(f"ring{n}", seed=2)
    rng = np.random.default_rng(n)
    bounds = ctl.arm.bounds
    if n >= 6:
        with pytest.raises(ValueError, match="^segments: .*capped"):
            ctl.arm.attainable()
    for _ in range(3):
        # (a single unit segment reaches only its circle)
        r = 1.0 if n == 1 else np.sqrt(rng.uniform(max(bounds.inner_radius, 0.1 * n) ** 2, (0.9 * n) ** 2))
        t = r * np.array([np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
        res = ctl.reach(t)
        assert res.status == cmlarm.ReachStatus.reached, res.reason
        assert res.displacement <= 0.1
        # independent kinematics: the record's angles and lengths give its end effector
        rec = reach_record(ctl, res)
        np.testing.assert_allclose(kinematics.end_effector(rec["lengths"], rec["angles_rad"]), rec["end_effector"],
                                   atol=1e-9)
        assert np.linalg.norm(np.subtract(rec["end_effector"], t)) == pytest.approx(rec["displacement"])


def test_bounds_of_rings_and_of_the_constrained_arm():
    ring = cmlarm.Arm(cmlarm.preset("paper", d=64)).bounds
    assert ring.outer_radius == 3 and ring.inner_radius == 0 and ring.contains([0, 0]) and not ring.contains([0, 3.01])
    np.testing.assert_allclose(ring.nearest([0, 6]), [0, 3], atol=1e-12)
    uneven = cmlarm.Arm(cmlarm.ArmSpec([cmlarm.Segment(length=2.0), cmlarm.Segment(length=0.5)], d=64)).bounds
    assert uneven.inner_radius == 1.5 and not uneven.contains([0.0, -1.0])
    np.testing.assert_allclose(uneven.nearest([0.0, -1.0]), [0.0, -1.5], atol=1e-12)
    floor = cmlarm.Arm(cmlarm.preset("constrained", d=64)).bounds
    hull = floor.hull
    assert hull.shape[1] == 2 and len(hull) > 100 and hull[:, 1].min() >= 0
    assert floor.contains([1.2, 0.9]) and not floor.contains([1.0, -0.01]) and not floor.contains([-1.5, 0.5])
    # Every valid configuration of the constrained arm ends within the bounds (checked on the table).
    arm = cmlarm.Arm(cmlarm.preset("constrained", d=64))
    pts = arm.attainable()[arm.valid_mask()]
    assert all(floor.contains(p) for p in pts[::37])
    with pytest.raises(ValueError, match="^point: "):
        floor.contains([1.0])
    with pytest.raises(ValueError, match="^point: "):
        floor.nearest([np.nan, 1.0])


def test_controller_shares_the_users_arm():
    arm = cmlarm.Arm(cmlarm.preset("paper"))
    ctl = cmlarm.Controller(arm)
    assert ctl.arm is arm
    arm.cml(1).block_node(4)
    assert ctl.arm.cml(1).node_blocked(4) and ctl.arm.any_blocked
    ctl.arm.cml(1).unblock_all()
    assert not arm.cml(1).node_blocked(4) and not arm.any_blocked


def test_blocked_states_are_never_entered_and_another_configuration_is_chosen():
    arm = cmlarm.Arm(cmlarm.preset("paper", seed=4))
    ctl = cmlarm.Controller(arm, cmlarm.ReachConfig(factorize=cmlarm.FactorizeConfig(seed=4)))
    target = [-1.1, 1.5]
    first = ctl.reach(target)
    assert first.status == cmlarm.ReachStatus.reached
    blocked = {}
    for k, i in enumerate(first.indices):  # block the states it chose (and their neighbours) after the fact
        m = arm.sizes[k]
        if i == first.start[k]:
            continue
        blocked[k] = {(i - 1) % m, i, (i + 1) % m} - {first.start[k]}
        for j in blocked[k]:
            arm.cml(k).block_node(j)
    assert blocked
    ctl.set_current(first.start)
    second = ctl.reach(target)
    assert second.status == cmlarm.ReachStatus.reached, second.reason
    assert second.indices != first.indices and second.displacement <= 0.1
    for cfg in second.trajectory:
        for k, nodes in blocked.items():
            assert cfg[k] not in nodes
    # Blocked edges count too: cut both edges out of segment 0's current state, so it cannot move.
    for k, nodes in blocked.items():
        for j in nodes:
            arm.cml(k).unblock_node(j)
    c0 = arm.cml(0)
    here = ctl.current[0]
    out = [e for e, (a, b) in enumerate(c0.edges) if a == here]
    for e in out:
        c0.block_edge(e)
    third = ctl.reach([0.5, -2.0])
    assert all(cfg[0] == here for cfg in third.trajectory)
    assert third.status in (cmlarm.ReachStatus.reached, cmlarm.ReachStatus.beyond_tolerance,
                            cmlarm.ReachStatus.blocked)
    assert third.indices[0] == here


def test_tolerance_sets_the_acceptance_threshold():
    arm = cmlarm.Arm(cmlarm.preset("ring6"))
    ctl = cmlarm.Controller(arm, cmlarm.ReachConfig(tolerance=0.02))
    r = ctl.reach([2.2, 1.3])
    assert r.threshold_start == pytest.approx(arm.similarity_at(0.02 * r.config.aim))
    assert r.threshold_floor == pytest.approx(arm.similarity_at(0.02))
    assert r.status == cmlarm.ReachStatus.reached and r.displacement <= 0.02, r.reason
    loose = cmlarm.Controller(arm).reach([2.2, 1.3])
    assert loose.threshold_start < r.threshold_start and loose.displacement <= 0.1


def test_reach_factorize_config_is_what_the_controller_uses():
    arm = cmlarm.Arm(cmlarm.preset("paper"))
    config = cmlarm.ReachConfig(tolerance=0.05, factorize=cmlarm.FactorizeConfig(method="hopfield", seed=4))
    ctl = cmlarm.Controller(arm, config)
    derived = cmlarm.reach_factorize_config(arm, config)
    assert derived.to_dict() == ctl.factorize_config.to_dict()
    rest = {k: v for k, v in derived.to_dict().items() if k not in ("threshold", "threshold_floor")}
    assert rest == {k: v for k, v in config.factorize.to_dict().items() if k not in ("threshold", "threshold_floor")}
    r = ctl.reach([1.5, 1.2])
    assert r.threshold_start == derived.threshold  # exactly: the reach used these settings
    assert r.threshold_floor == derived.threshold_floor
    assert derived.threshold_floor == min(derived.threshold, arm.similarity_at(0.05))
    with pytest.raises(ValueError):
        cmlarm.reach_factorize_config(arm, cmlarm.ReachConfig(tolerance=-1.0))


def test_one_reach_record_for_2d_and_3d():
    ctl = make_controller("constrained")
    r2 = reach_record(ctl, ctl.reach([1.2, 0.9]), "constrained")
    r3 = Arm3D("constrained", tolerance=0.3).reach([1.0, 0.5, 0.8]).to_dict()
    extra = {"plane_target", "azimuth_target", "plane_displacement", "base_steps", "base_states"}
    assert set(r3) == set(r2) | extra
    for rec in (r2, r3):
        json.loads(json.dumps(rec, allow_nan=False))
        assert rec["status"] in cmlarm.ReachStatus.__members__
        assert rec["lengths"] == [1.0, 1.0, 0.5] and rec["settings"]["arm"]["constrained"]
    assert r3["tolerance"] == 0.3 and r3["settings"]["tolerance"] == 0.3 and r2["tolerance"] == 0.1
    # 3D success is judged on the 3D end effector
    assert r3["success"] == (r3["displacement"] <= 0.3)


def test_3d_errors_are_value_errors():
    arm3 = Arm3D("paper", base_states=8, d=256)
    for k in range(8):
        if k != 0:
            arm3.base.block_node(k)
    rec = arm3.reach([0.0, 1.5, 0.5])  # a base that cannot turn: a blocked reach that says so
    assert rec.status == "blocked" and not rec.success and "the base's CML did not get to state" in rec.reason
    with pytest.raises(ValueError, match="^target: "):
        arm3.reach(["a", "b", "c"])
    with pytest.raises(ValueError, match="^base_states: "):
        Arm3D(base_states=10**9)


def test_custom_spec_records_round_trip():
    from cmlarm.arm.spec import spec_from_record, spec_record

    rec = spec_record(cmlarm.preset("constrained"))
    spec = spec_from_record(rec)
    assert spec_record(spec) == rec
    ctl = make_controller({"segments": [{"length": 1.5, "states": 31}, {"length": 0.7, "states": 17}]})
    assert ctl.arm.lengths == [1.5, 0.7] and ctl.arm.bounds.inner_radius == pytest.approx(0.8)
    with pytest.raises(ValueError, match="^spec: "):
        spec_from_record({"segments": [{"length": 1}]})
    with pytest.raises(ValueError, match="^spec: "):
        spec_from_record({"segments": [{"states": 5, "graph": "tree"}]})


def test_one_version_number():
    import importlib.metadata
    import re
    from pathlib import Path

    assert cmlarm.__version__ == importlib.metadata.version("cmlarm")
    cmake = Path(__file__).resolve().parents[2] / "CMakeLists.txt"
    if cmake.is_file():
        assert re.search(r"project\(cmlarm VERSION ([0-9.]+)", cmake.read_text()).group(1) == cmlarm.__version__


def test_far_targets_give_finite_records():
    for preset, target in (("paper", [1e200, 0.0]), ("constrained", [1e200, 1e200]), ("constrained", [-1e299, -5.0])):
        ctl = make_controller(preset, d=256)
        r = ctl.reach(target)
        assert r.status in (cmlarm.ReachStatus.out_of_reach, cmlarm.ReachStatus.below_floor)
        assert np.all(np.isfinite(r.aim)) and ctl.arm.bounds.contains(r.aim) and np.isfinite(r.displacement)
        json.dumps(reach_record(ctl, r), allow_nan=False)
    with pytest.raises(ValueError, match="^target: .*farther than 1e300"):  # found by the property tests
        make_controller("paper", d=256).reach([1.2711610061536462e308, 1.2711610061536464e308])
