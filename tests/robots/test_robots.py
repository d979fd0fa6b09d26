"""Named robot models (cmlarm.robots.models): the UR5, the Panda and the A1's legs read from the URDFs their wheels ship,
checked against the geometry their makers publish, their reaches recomputed by PyBullet (an independent parser
and forward kinematics) from the record's URDF joint positions, the units rule, the command line, bad input."""

import json
import math
import subprocess
import sys

import numpy as np
import pybullet
import pytest

import cmlarm
from cmlarm.robots.models import LEG_RANGES, MODELS, model, robot

#: Small settings: the structure and the joint positions do not depend on the counts.
SMALL = dict(states=32, base_states=256, tolerance=0.03)


class Bullet:
    """PyBullet's tip for URDF joint positions (DIRECT mode, a fixed base at the root link's frame)."""

    def __init__(self, name):
        m = model(name)
        self.client = pybullet.connect(pybullet.DIRECT)
        self.body = pybullet.loadURDF(m.path(), useFixedBase=True, physicsClientId=self.client)
        self.index, self.tip = {}, None
        for k in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            info = pybullet.getJointInfo(self.body, k, physicsClientId=self.client)
            self.index[info[1].decode()] = k
            if info[12].decode() == m.tip:
                self.tip = k

    def tip_at(self, q):
        for name, v in q.items():
            pybullet.resetJointState(self.body, self.index[name], v, physicsClientId=self.client)
        return np.array(pybullet.getLinkState(self.body, self.tip, computeForwardKinematics=True,
                                              physicsClientId=self.client)[4])

    def close(self):
        pybullet.disconnect(self.client)


@pytest.fixture(scope="module")
def ur5():
    return robot("ur5-wrist", **SMALL)


@pytest.fixture(scope="module")
def leg():
    return robot("a1-fr")


def test_ur5_geometry_is_the_published_one(ur5):
    """Universal Robots' UR5 figures: shoulder height 0.089159, upper arm 0.425, forearm 0.39225, the wrist-1 link
    0.09465 at a right angle to the forearm, the arm's plane 0.10915 from the base axis (d4)."""
    spec, g = ur5.controller.arm.spec, ur5.geometry
    assert [round(s.length, 6) for s in spec.segments] == [0.425, 0.39225, 0.09465]
    assert abs(spec.segments[2].bend - spec.segments[1].bend) == pytest.approx(math.pi / 2, abs=1e-9)
    assert abs(g.offset) == pytest.approx(0.10915, abs=1e-9)
    assert np.array(g.origin) + g.shoulder[1] * np.array(g.axis) == pytest.approx([0, 0, 0.089159], abs=1e-9)
    assert ur5.urdf.joint_names == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint"]


def test_a1_leg_geometry_is_the_published_one(leg):
    """Unitree's A1: thigh and calf 0.2 m, the leg's plane 0.08505 m beside the abduction axis (x), abduction
    limits +-0.803 rad; the trot's ranges narrow the hip and knee."""
    spec, g = leg.controller.arm.spec, leg.geometry
    assert [s.length for s in spec.segments] == pytest.approx([0.2, 0.2], abs=1e-12)
    assert abs(g.offset) == pytest.approx(0.08505, abs=1e-12)
    assert np.abs(g.axis) == pytest.approx([1, 0, 0], abs=1e-12)
    assert g.start == pytest.approx(-0.802851455917) and g.span == pytest.approx(2 * 0.802851455917)
    assert not any(s.ring for s in spec.segments)  # limited joints: each link's angle spans less than a turn
    assert spec.segments[0].span == pytest.approx(LEG_RANGES["upper"][1] - LEG_RANGES["upper"][0])


@pytest.mark.parametrize("name", ["ur5-wrist", "panda-4", "a1-fr", "a1-rl"])
def test_reached_joint_positions_put_pybullet_tip_at_the_record(name):
    """The record's joint positions, set in PyBullet, put its tip at the record's end effector (PyBullet's floats:
    1e-7 m), and the reach is judged within the tolerance on that end effector."""
    arm = robot(name) if name.startswith("a1") else robot(name, **SMALL)
    bullet = Bullet(name)
    try:
        rng = np.random.default_rng(3)
        g = arm.geometry
        for _ in range(3):
            if name.startswith("a1"):  # a foot below the hip, in the trot's box
                side = np.cross(g.axis, g.reference) * np.sign(g.offset)
                t = (np.array(g.origin) + rng.uniform(-0.05, 0.05) * np.array(g.axis)
                     + (abs(g.offset) + rng.uniform(-0.04, 0.04)) * side - rng.uniform(0.23, 0.31) * -np.array(g.reference))
            else:  # the tip of random joint positions (locks held)
                q = {j: np.array([rng.uniform(-2, 2)]) for j in arm.urdf.joint_names}
                q.update({j: np.array([v]) for j, v in arm.urdf.lock.items()})
                lim = {j.name: (j.lower, j.upper) for j in arm.urdf.chain.movable}
                q = {j: np.clip(v, *lim[j]) for j, v in q.items()}
                t = arm.urdf.chain.tip_positions(q)[0]
            rec = arm.reach(t)
            tip = bullet.tip_at({**arm.urdf.lock, **dict(zip(rec.joint_names, rec.joint_positions))})
            assert np.linalg.norm(tip - np.array(rec.end_effector)) < 1e-7
            assert rec.success == (rec.displacement <= arm.tolerance)
            # the Panda's joint ranges may block a move (docs/results/robots.md); the others reach
            assert rec.success or (name == "panda-4" and rec.status == "blocked"), rec.reason
    finally:
        bullet.close()


def test_a1_leg_reaches_trot_feet_within_2_mm(leg):
    rng = np.random.default_rng(8)
    g = leg.geometry
    side = np.cross(g.axis, g.reference) * np.sign(g.offset)
    for _ in range(5):
        t = (np.array(g.origin) + rng.uniform(-0.06, 0.06) * np.array(g.axis)
             + (abs(g.offset) + rng.uniform(-0.05, 0.05)) * side + rng.uniform(0.22, 0.32) * np.array(g.reference))
        rec = leg.reach(t)
        assert rec.success and rec.displacement <= 0.002, rec.reason


def test_units_rule_scales_bandwidth_and_tolerance(ur5):
    """The bandwidth is the reach over 3 (the paper arm's), the default tolerance 0.1 of it."""
    spec = ur5.controller.arm.spec
    reach = sum(s.length for s in spec.segments)
    assert spec.bandwidth == pytest.approx(reach / 3)
    default = cmlarm.from_urdf(model("ur5-wrist").path(), "wrist_3_link", lock=dict(model("ur5-wrist").lock), states=32,
                               base_states=64)
    assert default.tolerance == pytest.approx(0.1 * reach / 3)


def test_a_scaled_copy_reaches_the_same_configurations(tmp_path):
    """The same arm at 0.3 of the size (every origin scaled) reaches the scaled targets with the same states:
    the same relative precision, as the units rule promises."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "data" / "arm3.urdf").read_text()

    def scaled(m):
        return 'xyz="' + " ".join(f"{0.3 * float(v):.17g}" for v in m.group(1).split()) + '"'

    small = tmp_path / "arm3_small.urdf"
    small.write_text(re.sub(r'(?<=<origin )xyz="([^"]*)"', scaled, text))
    big = cmlarm.from_urdf(Path(__file__).resolve().parents[1] / "data" / "arm3.urdf", "tool", states=32, base_states=64)
    little = cmlarm.from_urdf(small, "tool", states=32, base_states=64)
    assert little.tolerance == pytest.approx(0.3 * big.tolerance)
    rng = np.random.default_rng(2)
    for _ in range(4):
        q = {"yaw": np.array([rng.uniform(-3, 3)]), "shoulder": np.array([rng.uniform(-2.4, 0.9)]),
             "elbow": np.array([rng.uniform(-2.7, 2.7)]), "wrist": np.array([rng.uniform(-3, 3)])}
        t = big.urdf.chain.tip_positions(q)[0]
        a, b = big.reach(t), little.reach(0.3 * t)
        assert a.indices == b.indices and a.status == b.status
        assert b.displacement == pytest.approx(0.3 * a.displacement, rel=1e-4, abs=1e-9)


def test_unknown_model_and_missing_wheel_are_named(monkeypatch):
    with pytest.raises(ValueError, match="unknown model 'ur10'; models: ur5, ur5-wrist, panda, panda-4, a1-fr"):
        model("ur10")
    assert set(MODELS) == {"ur5", "ur5-wrist", "panda", "panda-4", "a1-fr", "a1-fl", "a1-rr", "a1-rl"}
    import cmlarm.robots.models as robots

    monkeypatch.setattr(robots, "_data_folder", lambda wheel: None)
    with pytest.raises(ValueError, match=r"robot 'ur5': its URDF ships in the wheel example-robot-data, which is not "
                                         r"installed: pip install 'cmlarm\[robots\]'"):
        robot("ur5")


def test_model_settings_and_their_overrides():
    """None keeps the model's setting; a tolerance keeps the model's coarse ratio; the tip and locks are the
    model's own; a base starts with its joint at 0 (a range's middle)."""
    leg = robot("a1-fr", tolerance=None, d=None)
    assert leg.tolerance == 0.002 and leg.controller.config.coarse == pytest.approx(0.006)
    assert leg.controller.arm.spec.d == 512
    wide = robot("a1-fr", tolerance=0.004)
    assert wide.controller.config.coarse == pytest.approx(0.012)
    assert abs(leg.base.node_angles[leg.base_index]) < leg.geometry.span / leg.geometry.states
    with pytest.raises(ValueError, match="has its own tip and locks"):
        robot("ur5-wrist", lock={"wrist_2_joint": 0.1})
    with pytest.raises(ValueError, match=r"base_states: is 3000; a base with a range \(joint 'panda_joint1'\) holds at most 2048"):
        robot("panda-4", base_states=3000)


def test_cli_prints_the_urdf_joints():
    p = run_cli("reach", "0.183", "-0.132", "-0.27", "--robot", "a1-fr")
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines() if line.strip().startswith("FR_")]
    assert [r[0] for r in rows] == ["FR_hip_joint", "FR_upper_joint", "FR_lower_joint"]
    knee = float(rows[2][rows[2].index("joint") + 1])
    assert -2.697 <= np.radians(knee) <= -0.916  # the URDF's own knee angle, within its limits


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "cmlarm", *args], capture_output=True, text=True)


def test_cli_reach_robot_json():
    p = run_cli("reach", "0.183", "-0.132", "-0.27", "--robot", "a1-fr", "--json")
    assert p.returncode == 0, p.stderr
    rec = json.loads(p.stdout.strip().splitlines()[-1])
    assert rec["preset"] == "a1-fr" and rec["joint_names"] == ["FR_hip_joint", "FR_upper_joint", "FR_lower_joint"]
    assert rec["displacement"] <= rec["tolerance"] == 0.002
    assert "trunk" in rec["frame"]


@pytest.mark.parametrize("args, message", [
    (["0.2", "0", "-0.27", "--robot", "ur10"], "unknown model 'ur10'"),
    (["0.2", "0", "-0.27", "--robot", "a1-fr", "--preset", "paper"], "--preset names a planar arm"),
    (["0.2", "0", "-0.27", "--robot", "a1-fr", "--urdf", "x.urdf"], "either --robot NAME or --urdf"),
    (["0.2", "0", "-0.27", "--urdf", "x.urdf"], "--urdf needs --tip LINK"),
    (["0.2", "0", "-0.27", "--tip", "tool"], "give --urdf FILE"),
    (["0.2", "0", "--robot", "a1-fr"], "reaches a point X Y Z"),
    (["0.2", "0", "-0.27", "--robot", "a1-fr", "--tip", "FR_toe"], "has its own tip and locks"),
    (["0.2", "0", "-0.27", "--robot", "a1-fr", "--tolerance", "-1"], "tolerance: is -1"),
    (["0.2", "0", "-0.27", "--robot", "a1-fr", "--states", "1"], "argument --states: must be >= 2, got 1"),
    (["0.2", "0", "-0.27", "--robot", "a1-fr", "--base-states", "3000"], "base_states: is 3000; a base with a range"),
    (["0.2", "0", "-0.27", "--robot", "a1-fr", "--states", "64", "--spacing", "0.01"], "spacing: give either states"),
    (["0.2", "0", "-0.27", "--spacing", "0.01"], "give --urdf FILE"),
    (["0.2", "0", "-0.27", "--preset", "paper", "--states", "48"], "--preset names a planar arm, whose states its spec gives"),
])
def test_cli_robot_bad_input_exits_2(args, message):
    p = run_cli("reach", *args)
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert message in p.stderr


def test_cli_plot_and_animation_of_a_robot(tmp_path):
    """A URDF arm's picture: its plane beside the view along the base's axis; the animation in its plane."""
    png, gif = tmp_path / "leg.png", tmp_path / "leg.gif"
    p = run_cli("reach", "0.183", "-0.132", "-0.27", "--robot", "a1-fr", "--plot", str(png), "--animate", str(gif))
    assert p.returncode == 0, p.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and gif.read_bytes()[:6] == b"GIF89a"


def test_cli_track_with_a_robot(tmp_path):
    path = tmp_path / "feet.csv"
    path.write_text("t,x,y,z\n0,0.183,-0.132,-0.27\n0.1,0.19,-0.132,-0.268\n0.2,0.197,-0.132,-0.266\n")
    out = tmp_path / "feet.jsonl"
    p = run_cli("track", "--path", str(path), "--robot", "a1-fr", "--out", str(out))
    assert p.returncode == 0, p.stderr
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(recs) == 3 and all(r["displacement"] <= 0.002 for r in recs)
    leg = robot("a1-fr")
    for r in recs:  # each tick's URDF joint positions put the chain's tip at its end effector
        assert r["joint_names"] == leg.urdf.joint_names and "trunk" in r["frame"]
        q = {n: np.array([v]) for n, v in zip(r["joint_names"], r["joint_positions"])}
        assert np.linalg.norm(leg.urdf.chain.tip_positions(q)[0] - np.array(r["end_effector"])) < 1e-9


def test_the_seed_seeds_the_fpe_basis():
    a, b = robot("a1-fr", seed=0), robot("a1-fr", seed=11)
    assert a.controller.arm.spec.seed == 0 and b.controller.arm.spec.seed == 11
    assert a.controller.arm.encoder.seed == 0 and b.controller.arm.encoder.seed == 11
    assert not np.allclose(a.controller.arm.encoder.phases, b.controller.arm.encoder.phases)
