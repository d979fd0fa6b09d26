"""Walks (cmlarm.legged.walk, cmlarm walk): kinematic ones, a short simulated trot in PyBullet (the sim extra, which the
project's test install brings), the records, the figures, the errors."""

import gc
import json
import math
import subprocess
import sys

import numpy as np
import pybullet  # noqa: F401 - the simulator is a test dependency: a missing one fails here, never skips
import pytest

from cmlarm.cli import main
from cmlarm.legged.cpg import LEGS, CpgConfig
from cmlarm.legged.quadruped import HipFrames
from cmlarm.robots.models import robot
from cmlarm.legged.simulation import A1World
from cmlarm.legged.walk import FALL, Block, compare, fell, summary, walk

KEYS = {"t", "phases", "foot_targets", "indices", "joint_targets", "foot_error", "body_position", "body_rpy",
        "latency_s"}


@pytest.fixture(scope="module")
def trot():
    """A 2 s trot in PyBullet at 500 Hz, both controllers in the same run (the CI walk)."""
    return {c: list(walk(c, CpgConfig(), seconds=2.0, sim="pybullet", seed=4)) for c in ("cml", "closed-form")}


def test_a_simulated_trot_does_not_fall_and_moves_forward(trot):
    figures = {c: summary(recs) for c, recs in trot.items()}
    for c, s in figures.items():
        recs = trot[c]
        assert len(recs) == 1000 and KEYS <= set(recs[0])
        rpy = np.array([r["body_rpy"] for r in recs])
        height = np.array([r["body_position"][2] for r in recs])
        # no fall, from the simulator's trunk at every tick
        assert np.abs(rpy[:, :2]).max() < FALL["tilt_rad"] and height.min() > FALL["height_m"], c
        assert not s["fell"] and s["max_roll_deg"] == pytest.approx(np.degrees(np.abs(rpy[:, 0]).max()))
        # forward: the trunk's x at the end against the start's
        x = np.array([r["body_position"][0] for r in recs])
        assert s["distance_m"] == pytest.approx(x[-1] - x[0]) and s["distance_m"] > 0.3, c
    # the CMLs against the closed form of the same run (a 2 s walk; the 10 s goal is 0.9)
    assert figures["cml"]["distance_m"] >= 0.8 * figures["closed-form"]["distance_m"]
    assert compare(list(figures.values()))["distance_ratio"] == pytest.approx(
        figures["cml"]["distance_m"] / figures["closed-form"]["distance_m"])
    assert figures["cml"]["foot_error_p95_m"] <= 0.005


def test_the_simulators_feet_follow_the_targets(trot):
    for c, recs in trot.items():
        achieved = np.array([r["foot_positions"] for r in recs])
        targets = np.array([r["foot_targets"] for r in recs])
        swing = np.array([r["swing"] for r in recs])
        gap = np.linalg.norm(achieved - targets, axis=2)
        # the motors' lag and the ground (a stance foot stops on it) leave centimetres, not decimetres
        assert np.percentile(gap[swing], 95) < 0.03 and np.percentile(gap, 50) < 0.01, c


def test_the_cml_joint_targets_put_pybullets_feet_within_the_tolerance(trot):
    """PyBullet's own forward kinematics of the CMLs' joint targets (its toes, the robot's pose reset to them)."""
    hips = HipFrames({leg: robot(f"a1-{leg.lower()}", states=[2, 2], base_states=2) for leg in LEGS})
    world = A1World([f"{leg}_{j}_joint" for leg in LEGS for j in ("hip", "upper", "lower")])
    try:
        for r in trot["cml"][::97]:
            world.reset(r["joint_targets"])
            in_hips = np.array([hips.to_hip(leg, f) for leg, f in zip(LEGS, world.feet())])
            np.testing.assert_allclose(in_hips, np.array(r["foot_commanded"]), atol=1e-6)
            assert np.linalg.norm(in_hips - np.array(r["foot_targets"]), axis=1).max() <= 0.002 + 1e-6
    finally:
        world.close()


def test_a_kinematic_walk_has_no_body_and_keeps_the_feet_within_the_tolerance():
    recs = list(walk("cml", CpgConfig(gait="walk"), seconds=0.5, sim="kinematic", seed=2))
    assert len(recs) == 250 and KEYS <= set(recs[0])
    assert recs[0]["body_position"] is None and recs[0]["body_rpy"] is None and not fell(recs[0])
    s = summary(recs)
    assert "distance_m" not in s and s["foot_error_p95_m"] <= 0.002 + 1e-12
    json.dumps(recs[-1], allow_nan=False)  # JSON-able
    assert recs[1]["t"] - recs[0]["t"] == pytest.approx(0.002)


def test_the_garbage_collector_is_off_during_a_walk_and_back_after():
    stream = walk("closed-form", CpgConfig(), seconds=0.1, sim="kinematic", gc_off=True)
    next(stream)
    assert not gc.isenabled()  # no collection stalls a tick
    stream.close()  # a walk abandoned part way
    assert gc.isenabled()
    list(walk("closed-form", CpgConfig(), seconds=0.05, sim="kinematic", gc_off=True))
    assert gc.isenabled()
    stream = walk("closed-form", CpgConfig(), seconds=0.1, sim="kinematic")
    next(stream)
    assert gc.isenabled()  # only when asked for


def test_a_block_mid_walk_is_recorded_and_holds():
    recs = list(walk("cml", CpgConfig(), seconds=0.6, sim="kinematic", block=Block("FR", "lower", -1.0, 0.0, 0.3)))
    marked = [r for r in recs if "blocked_states" in r]
    assert len(marked) == 1 and marked[0]["blocked_states"] > 0 and marked[0]["t"] >= 0.3
    after = [r for r in recs if r["t"] >= marked[0]["t"]]
    assert min(r["joint_targets"][1] + r["joint_targets"][2] for r in after) >= -1.0 - 1e-9


def test_the_motors_low_pass():
    raw = list(walk("closed-form", CpgConfig(), seconds=0.1, sim="kinematic", smooth_s=0.0))
    smooth = list(walk("closed-form", CpgConfig(), seconds=0.1, sim="kinematic", smooth_s=0.01))
    assert all(r["joint_commands"] == r["joint_targets"] for r in raw)
    # a first-order lag of 10 ms at 500 Hz: each command moves a sixth of the way to its target
    a, b = np.array(smooth[4]["joint_commands"]), np.array(smooth[5]["joint_commands"])
    np.testing.assert_allclose(b, a + (np.array(smooth[5]["joint_targets"]) - a) / 6.0, atol=1e-12)


@pytest.mark.parametrize("kwargs, message", [
    (dict(seconds=0), "seconds: is 0"), (dict(seconds=-1), "seconds"), (dict(control_hz=0), "control_hz: is 0"),
    (dict(physics_hz=math.inf), "physics_hz: is inf"), (dict(physics_hz=750), "whole multiple"),
    (dict(sim="mujoco"), "sim: is 'mujoco'"), (dict(smooth_s=-1), "smooth_s"), (dict(settle_s=-1), "settle_s"),
    (dict(seconds=1e-4), "shorter than one control tick"),
    (dict(control_hz=10, physics_hz=10), "physics_hz: a step of 0.1 s"),  # the CPG would diverge
    (dict(block=Block("FR", "knee", -1, 0, 0.1)), "link: is 'knee'"),
    (dict(block=Block("FR", "lower", 1.0, 2.0, 0.1)), "no state"), (dict(block=Block("FR", "lower", -1, 0, 5.0)), "block-at"),
    (dict(block=Block("FR", "lower", -1, 0, math.nan)), "block-at"),
])
def test_bad_walk_arguments(kwargs, message):
    # refused when the walk is asked for, before its first tick
    with pytest.raises(ValueError, match=message):
        walk("cml", **{"cpg": CpgConfig(), "sim": "kinematic", "seconds": 1.0, **kwargs})


def test_the_closed_form_refuses_a_range_its_joints_cannot_reach():
    with pytest.raises(ValueError, match="no pitch"):
        walk("closed-form", CpgConfig(), seconds=1.0, sim="kinematic", block=Block("FR", "lower", 3.5, 4.0, 0.5))  # hip + knee at most 3.27


def test_bad_block_text():
    for text, message in (("FR:lower:-1", "LEG:LINK:LOW:HIGH"), ("FR:lower:a:0", "numbers")):
        with pytest.raises(ValueError, match=message):
            Block.parse(text, 1.0)
    with pytest.raises(ValueError, match="block-at"):
        Block.parse("FR:lower:-1:0", -1.0)


def test_cli_kinematic_walk(tmp_path, capsys):
    out, plot = tmp_path / "w.jsonl", tmp_path / "w.png"
    code = main(["walk", "--sim", "kinematic", "--seconds", "0.2", "--out", str(out), "--plot", str(plot), "--json",
                 "--quiet", "--gait", "walk"])
    assert code == 0
    figures = json.loads(capsys.readouterr().out)
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(lines) == 200 and {r["controller"] for r in lines} == {"cml", "closed-form"}
    assert [w["controller"] for w in figures["walks"]] == ["cml", "closed-form"]
    assert figures["walks"][0]["foot_error_p95_m"] == pytest.approx(
        float(np.percentile([r["foot_error"] for r in lines if r["controller"] == "cml"], 95)))
    assert plot.stat().st_size > 10_000
    assert main(["walk", "--sim", "kinematic", "--seconds", "0.2", "--out", str(out), "--quiet"]) == 2  # exists
    # a walk refused, or failing part way, leaves no file behind
    other = tmp_path / "x.jsonl"
    assert main(["walk", "--sim", "kinematic", "--seconds", "0.2", "--out", str(other), "--quiet",
                 "--block", "FR:lower:1:2"]) == 2
    assert not other.exists() and not (tmp_path / "x.jsonl.part").exists()


def test_cli_simulated_walk_writes_a_video(tmp_path, capsys):
    video = tmp_path / "w.gif"
    code = main(["walk", "--seconds", "0.4", "--controller", "closed-form", "--video", str(video), "--quiet"])
    assert code == 0
    text = capsys.readouterr().out
    assert "closed-form" in text and "no fall" in text and "physics 500 Hz" in text  # a simulated walk's rate
    from PIL import Image

    im = Image.open(video)
    assert im.n_frames == 10 and im.size == (320, 240)  # 25 frames a second


@pytest.mark.parametrize("argv, message", [
    (["--gait", "gallop"], "invalid choice"), (["--seconds", "0"], "seconds: is 0"),
    (["--seconds", "nan"], "finite"), (["--control-hz", "-5"], "control_hz: is -5"),
    (["--duty", "1.2", "--stride-hz", "2"], "duty_factor: is 1.2"), (["--duty", "0.6"], "--stride-hz"),
    (["--duty", "0.6", "--stride-hz", "2", "--f-swing", "3"], "not both"), (["--f-stance", "0"], "f_stance: is 0"),
    (["--step", "-0.1"], "d_step"), (["--block", "FR:lower"], "LEG:LINK:LOW:HIGH"), (["--block-at", "1"], "--block"),
    (["--video", "x.gif"], "needs --sim pybullet"), (["--block", "XX:lower:-1:0"], "leg: is 'XX'"),
    (["--block", "FR:lower:-1:0", "--block-at", "5"], "block-at: is 5"),
    (["--controller", "closed-form", "--tolerance", "0.003"], "tolerance: is the CMLs' setting"),
])
def test_cli_bad_input(argv, message, capsys):
    try:
        code = main(["walk", "--sim", "kinematic", "--seconds", "0.1", "--quiet"] + argv)
    except SystemExit as exit:  # argparse's own refusals
        code = exit.code
    assert code == 2
    assert message in capsys.readouterr().err


def test_the_simulator_missing_is_named(tmp_path):
    code = ("import sys; sys.modules['pybullet'] = None\n"
            "from cmlarm.cli import main\n"
            "raise SystemExit(main(['walk', '--seconds', '0.1', '--quiet']))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "pip install 'cmlarm[sim]'" in r.stderr, r.stderr
