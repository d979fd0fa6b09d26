"""`cmlarm experiment obstacles` (issue 22's evidence): the enumerated answer it compares against (checked here by
a search of its own over the same free configurations), its records, summary, table and bad input."""

import json
import math

import numpy as np
import pytest

import cmlarm
from cmlarm.cli import main
from cmlarm.lab.experiments import obstacles as exp
from cmlarm.lab.experiments import obstacles_ompl
from cmlarm.scenes.planar import scene_from_dict


def test_the_enumeration_is_a_breadth_first_search_over_free_configurations_and_moves():
    rng = np.random.default_rng(4)
    ctl = cmlarm.make_controller("paper", seed=2)
    d = exp.random_scene(rng, ctl.arm.reach, 6)
    while not scene_from_dict(d).free(ctl.arm.joints(ctl.current)):
        d = exp.random_scene(rng, ctl.arm.reach, 6)
    ctl.scene = scene_from_dict(d)
    dist = exp.free_graph(ctl)
    assert dist[tuple(ctl.current)] == 0
    # every configuration it got to is free, and one step from one a step nearer (a breadth-first property)
    sizes = ctl.arm.sizes
    for cfg, n in list(dist.items())[::97]:
        assert ctl.scene.free(ctl.arm.joints(list(cfg)))
        if n:
            assert any(dist.get(cfg[:k] + ((cfg[k] + s) % sizes[k],) + cfg[k + 1:]) == n - 1
                       for k in range(3) for s in (-1, 1))
    # a configuration one step beyond the reached set is not free, or its move is not
    for cfg in list(dist)[::211]:
        for k in range(3):
            for s in (-1, 1):
                nb = cfg[:k] + ((cfg[k] + s) % sizes[k],) + cfg[k + 1:]
                if nb not in dist:
                    assert not (ctl.scene.free(ctl.arm.joints(list(nb))) and ctl.free_motion(list(cfg), list(nb)))


def test_records_summary_and_table(tmp_path, capsys):
    table = tmp_path / "o.md"
    assert main(["experiment", "obstacles", "--arms", "paper", "--scenes", "2", "--targets", "6", "--seed", "3",
                 "--target-seed", "4", "--table", str(table), "--quiet"]) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(recs) == 12 and {r["arm"] for r in recs} == {"paper"}
    for r in recs:
        assert r["reachable"] == (r["optimum_steps"] is not None)
        if not r["reachable"]:
            assert r["status"] != "reached"
        assert isinstance(r["reason"], str) and r["reason"]
        assert r["scene_spec"]["obstacles"] and r["trajectory_rad"][0] == pytest.approx(
            cmlarm.make_controller("paper", seed=3).arm.angles(cmlarm.make_controller("paper", seed=3).current))
    rows = exp.summary(recs)
    assert rows[0]["targets"] == 12 and rows[0]["reachable"] == sum(r["reachable"] for r in recs)
    assert "| paper | 12 |" in table.read_text()


def test_the_ring6_arm_is_not_enumerated_and_ompl_plans_to_the_controllers_configuration(capsys):
    assert main(["experiment", "obstacles", "--arms", "ring6", "--scenes", "1", "--targets", "4", "--seed", "3",
                 "--target-seed", "4", "--quiet"]) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(recs) == 4
    for r in recs:
        assert r["reachable"] is None and r["optimum_steps"] is None and r["free_configurations"] is None
        assert len(r["lengths"]) == 6 and all(len(q) == 6 for q in r["trajectory_rad"])
        assert (r["ompl"] is not None) == (r["status"] == "reached")  # to the configuration the controller reached
        if r["ompl"] and r["ompl"]["solved"] and r["ompl"]["snapped_free"]:
            assert r["ompl"]["steps"] >= 1
    rows = exp.summary(recs)
    assert rows[0]["enumerated"] is False and rows[0]["reachable"] is None
    assert rows[0]["reached_share"] == sum(r["status"] == "reached" for r in recs) / 4
    assert "| ring6 | 4 | not enumerated |" in exp.table(rows)


@pytest.mark.parametrize("arm,kind", [("3d", "sphere"), ("3d-boxes", "box")])
def test_the_3d_arm_among_random_spheres_and_boxes(capsys, arm, kind):
    assert main(["experiment", "obstacles", "--arms", arm, "--scenes", "2", "--targets", "3", "--seed", "3",
                 "--target-seed", "4", "--quiet"]) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(recs) == 6 and {r["arm"] for r in recs} == {arm}
    for r in recs:
        assert r["reachable"] is None and (r["ompl"] is not None) == (r["status"] == "reached")  # OMPL: to the arm's
        assert {o["type"] for o in r["scene_spec"]["obstacles"]} == {kind}
        assert r["base_order"] in ("turn first", "move first", "fold first", "held") and len(r["trajectory_rad"][0]) == 4
        scene = scene_from_dict(r["scene_spec"])
        assert min(o.solid().segment_distance(np.zeros(3), np.zeros(3)) for o in scene.obstacles) > 0.6
    rows = exp.summary(recs)
    assert sum(rows[0]["base_orders"].values()) == 6
    assert f"{arm}: the base's turn and the plane's motion played" in exp.table(rows)
    assert f"{arm}, OMPL RRTConnect on the same" in exp.table(rows)


def test_ompl_plans_the_3d_arm_among_spheres_and_its_snapped_path_is_rechecked():
    """RRTConnect for the 3D arm to the configuration a reach got to: solved, no fewer single-state steps than the
    states between start and goal, the snapped path re-checked (a bool); the arm did not move."""
    import ompl  # noqa: F401

    from cmlarm.arm.arm3d import Arm3D
    from cmlarm.scenes.spatial import Scene3D, Sphere

    arm = Arm3D(base_states=120, seed=2)
    arm.scene = Scene3D(0.05, [Sphere([0.9, 0.9, 0.8], 0.3), Sphere([-1.0, 0.4, 0.5], 0.25)])
    start = [int(arm.base_index)] + [int(i) for i in arm.controller.current]
    rec = arm.reach([-0.6, 1.2, 0.9]).to_dict()
    assert rec["status"] == "reached"
    arm.reset()
    out = exp.ompl_reach_3d(arm, start, rec["indices"])
    assert out["solved"] and isinstance(out["snapped_free"], bool)
    sizes = [120] + list(arm.controller.arm.sizes)
    gap = [abs(a - b) for a, b in zip(start, rec["indices"])]
    fewest = min(gap[0], sizes[0] - gap[0]) + sum(gap[1:])  # the base a ring, the plane arm's segments lines
    assert out["steps"] >= fewest
    assert [int(arm.base_index)] + [int(i) for i in arm.controller.current] == start


def test_the_3d_arm_tracking_among_spheres_and_boxes(capsys):
    assert main(["experiment", "obstacles", "--arms", "3d-track", "--scenes", "2", "--targets", "6", "--seed", "3",
                 "--target-seed", "4", "--quiet"]) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(recs) == 12 and {r["arm"] for r in recs} == {"3d-track"}
    for a, b in zip(recs, recs[1:]):
        if a["scene"] == b["scene"]:  # tick after tick: each starts where the last left the arm
            assert b["trajectory_rad"][0] == a["trajectory_rad"][-1] and b["scene_spec"] == a["scene_spec"]
            rho = math.hypot(*a["target"][:2])  # a quarter turn about the axis in 6 ticks: chords of pi / 10
            assert np.linalg.norm(np.subtract(b["target"], a["target"])) == pytest.approx(2 * rho * math.sin(math.pi / 20))
    for r in recs:
        assert {o["type"] for o in r["scene_spec"]["obstacles"]} <= {"sphere", "box"}
        assert r["schedule"].startswith("tick (") and r["seconds"] > 0 and isinstance(r["target_inside"], bool)
        hand = scene_from_dict(r["scene_spec"]).first_contact(np.array([r["target"], r["target"]]))
        assert r["target_inside"] == (hand >= 0)
    rows = exp.summary(recs)
    assert rows[0]["targets"] == 12 and sum(rows[0]["base_orders"].values()) == 12
    assert rows[0]["targets_inside"] == sum(r["target_inside"] for r in recs)
    assert "targets within the link radius of an obstacle" in exp.table(rows)


def test_the_paper_arm_tracking_among_circles_and_boxes(capsys):
    assert main(["experiment", "obstacles", "--arms", "track", "--scenes", "2", "--targets", "6", "--seed", "3",
                 "--target-seed", "4", "--quiet"]) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(recs) == 12 and {r["arm"] for r in recs} == {"track"}
    for a, b in zip(recs, recs[1:]):
        if a["scene"] == b["scene"]:  # tick after tick: each starts where the last left the arm
            assert b["trajectory_rad"][0] == a["trajectory_rad"][-1] and b["scene_spec"] == a["scene_spec"]
            rho = math.hypot(*a["target"])  # half a circle about the base in 6 ticks: chords of pi / 5
            assert math.hypot(*b["target"]) == pytest.approx(rho)
            assert np.linalg.norm(np.subtract(b["target"], a["target"])) == pytest.approx(2 * rho * math.sin(math.pi / 10))
    for r in recs:
        assert {o["type"] for o in r["scene_spec"]["obstacles"]} <= {"circle", "box"}
        assert r["schedule"].startswith("tick (") and r["seconds"] > 0 and isinstance(r["target_inside"], bool)
        hand = scene_from_dict(r["scene_spec"]).first_contact(np.array([r["target"], r["target"]]))
        assert r["target_inside"] == (hand >= 0)
    rows = exp.summary(recs)
    assert rows[0]["targets"] == 12 and rows[0]["targets_inside"] == sum(r["target_inside"] for r in recs)
    assert "track: " in exp.table(rows) and "targets within the link radius of an obstacle" in exp.table(rows)


def test_bad_input(capsys):
    assert main(["experiment", "obstacles", "--arms", "ring8", "--quiet"]) == 2
    assert "not among this experiment's: paper, constrained" in capsys.readouterr().err
    assert main(["experiment", "obstacles", "--d", "256", "--quiet"]) == 2
    with pytest.raises(ValueError, match="not among this experiment's"):
        exp.obstacle_reaches(["ring5"], 1, 1, 0, 0)


def test_ompl_plans_to_a_configuration_and_its_snapped_path_is_rechecked():
    import ompl  # noqa: F401 - the planner baseline is a test dependency (the planners extra): missing fails here

    rng = np.random.default_rng(9)
    ctl = cmlarm.make_controller("paper", seed=2)
    d = exp.random_scene(rng, ctl.arm.reach, 4)
    while not scene_from_dict(d).free(ctl.arm.joints(ctl.current)):
        d = exp.random_scene(rng, ctl.arm.reach, 4)
    ctl.scene = scene_from_dict(d)
    dist = exp.free_graph(ctl)
    goal = max(dist, key=dist.get)  # the farthest free configuration the enumeration got to
    out = exp.ompl_reach(ctl, list(goal))
    assert out["solved"] and out["seconds"] > 0
    assert out["steps"] >= dist[goal]  # no path in single-state steps is shorter than the breadth-first one
    assert isinstance(out["snapped_free"], bool)
    assert tuple(ctl.current) == next(c for c, n in dist.items() if n == 0)  # the controller did not move


def test_ompl_on_the_constrained_arm_keeps_its_limits():
    """The constrained arm's limits as OMPL sees them (_limits_ok: the floor and crossings, from cmlarm.arm.kinematics)
    agree with the C++ arm's on its configurations, and OMPL plans to the enumeration's farthest configuration
    with them, in its segments' ranges."""
    import ompl  # noqa: F401

    ctl = cmlarm.make_controller("constrained", seed=2)
    arm = ctl.arm
    rng = np.random.default_rng(5)
    agree = 0
    for _ in range(400):
        cfg = [int(rng.integers(0, m)) for m in arm.sizes]
        q = np.array(arm.angles(cfg))
        assert obstacles_ompl._limits_ok(arm, q, np.asarray(arm.joints(cfg))) == arm.valid(cfg), (cfg, arm.violation(cfg))
        agree += not arm.valid(cfg)
    assert agree > 40  # invalid ones were among them
    d = exp.random_scene(rng, arm.reach, 3)
    while not scene_from_dict(d).free(arm.joints(ctl.current)):
        d = exp.random_scene(rng, arm.reach, 3)
    ctl.scene = scene_from_dict(d)
    dist = exp.free_graph(ctl)
    goal = max(dist, key=dist.get)
    out = exp.ompl_reach(ctl, list(goal))
    assert out["solved"] and out["steps"] >= dist[goal] and isinstance(out["snapped_free"], bool)


def test_ompl_is_seeded_by_the_target_seed_so_two_runs_plan_alike():
    """Two processes running the same small benchmark: OMPL seeded alike, the same snapped paths (the records'
    `ompl.seed` is the target seed); a third with another seed runs too."""
    import subprocess
    import sys

    code = ("import json, sys; from cmlarm.lab.experiments import obstacles as exp; "
            "rs = exp.obstacle_reaches(['paper'], 1, 8, 0, int(sys.argv[1])); "
            "print(json.dumps([[r.ompl['seed'], r.ompl['steps'], r.ompl['snapped_free']] for r in rs if r.ompl]))")

    def run(seed):
        out = subprocess.run([sys.executable, "-c", code, str(seed)], capture_output=True, text=True, check=True)
        return json.loads(out.stdout.strip().splitlines()[-1])

    first, second = run(3), run(3)
    assert first and first == second and all(seed == 3 for seed, _, _ in first)
    other = run(4)
    assert other and all(seed == 4 for seed, _, _ in other)
