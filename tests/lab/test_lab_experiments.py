"""The lab's experiments (cmlarm.lab.experiments) on the library's CMLs, factorizer and arm: moved here from
test_cml.py, test_factorize.py and test_arm.py, so that the library's tests never import the lab."""

import numpy as np
import pytest

import cmlarm
from cmlarm.arm import kinematics
from cmlarm.lab import experiments


# ---- CMLs (from test_cml.py) ---------------------------------------------------------------------------

@pytest.mark.parametrize("m", [19, 23, 29])
def test_ring_plans_are_shortest(m):
    rec = experiments.ring_plan_optimality([m])[0]
    assert rec["equal_fraction"] == 1.0 and rec["worst_excess"] == 0 and rec["arrived"] == rec["pairs"]


def test_linear_graph_range_and_block():
    rec = experiments.linear_range_check(19, 1.5 * np.pi, 2.5 * np.pi, blocked=[4, 12])
    assert rec["steps_outside_range"] == 0 and rec["steps_into_blocked"] == 0
    assert rec["other_failures"] == 0 and rec["unreachable"] > 0 and rec["arrived"] > 0
    c = cmlarm.linear_cml(cmlarm.Encoder(), 5, 1.0, 0.0, np.pi)
    np.testing.assert_allclose(c.node_angles, np.linspace(0, np.pi, 5))
    assert c.num_edges == 8 and c.plan(0, 4).steps == 4


def test_learned_cml_on_ring_and_graph():
    ring = experiments.learned_cml_quality("ring", 19, pairs=200, d=512, seed=1)
    assert ring["success"] >= 0.99 and ring["length_ratio"] <= 1.1
    graph = experiments.learned_cml_quality("graph", 32, pairs=200, d=512, seed=2)
    assert graph["success"] >= 0.99 and graph["length_ratio"] <= 1.1


# ---- the factorizer on the arm (from test_factorize.py) ---------------------------------------------

def test_arm_factorization_small():
    recs = experiments.factorizer_on_arm(ms=(7, 9), targets=10, d=512,
                                         configs={"resonator": {}, "hopfield": {"method": "hopfield"}})
    names = [r["name"] for r in recs]
    assert names == ["resonator", "hopfield", "exhaustive"]
    for r in recs:
        assert r["targets"] == 10 and 0 <= r["displacement_mean"] < 0.5


# ---- the arm (from test_arm.py) ---------------------------------------------------------------------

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


def test_coverage_plot(tmp_path):
    png = tmp_path / "c.png"
    rec = experiments.coverage("constrained", plot=str(png))
    assert png.stat().st_size > 5000 and rec["covered"] <= rec["grid_points"]


def test_coverage_records():
    c = experiments.coverage("paper")
    assert c["configurations"] == 12673 and c["grid_points"] == 2809 and 0.9 < c["coverage"] <= 1.0
    u = experiments.coverage("uniform29")
    assert u["configurations"] == 24389 and u["coverage"] < c["coverage"]
