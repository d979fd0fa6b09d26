"""The four A1 legs (cmlarm.legged.quadruped): the twelve CMLs and the closed-form leg IK behind one tick(feet)."""

import math

import numpy as np
import pytest

from cmlarm.legged.cpg import LEGS, Cpg, CpgConfig
from cmlarm.legged.quadruped import ClosedFormLegs, CmlLegs, HipFrames, leg_ik, legs
from cmlarm.robots.models import robot


@pytest.fixture(scope="module")
def cml():
    return CmlLegs(seed=3)


@pytest.fixture(scope="module")
def closed():
    return ClosedFormLegs()


def trot_feet(n, dt=0.002):
    cpg = Cpg(CpgConfig())
    out = []
    for _ in range(n):
        cpg.step(dt)
        out.append(cpg.foot_targets())
    return out


def chain_feet(ctl, joint_targets):
    """Each foot by the URDF chain's forward kinematics (urdf-parser-py's joints), in its hip's frame."""
    out = []
    for k, leg in enumerate(LEGS):
        arm = ctl.legs[leg]
        q = {n: np.array([v]) for n, v in zip(arm.urdf.joint_names, joint_targets[3 * k: 3 * k + 3])}
        out.append(ctl.hips.to_hip(leg, arm.urdf.chain.tip_positions(q)[0]))
    return np.array(out)


def test_closed_form_puts_every_foot_on_its_target(closed):
    for feet in trot_feet(200)[::10]:
        tick = closed.tick(feet)
        assert tick.indices is None
        np.testing.assert_allclose(chain_feet(closed, tick.joint_targets), feet, atol=1e-12)
        assert max(tick.foot_error) < 1e-12 and tick.statuses == ["reached"] * 4
        assert all(-2.697 <= q <= -0.916 for q in tick.joint_targets[2::3])  # the knees bend the A1's way


def test_leg_ik_of_a_foot_beyond_reach_stretches_the_leg():
    arm = robot("a1-fr")
    q = leg_ik(arm, np.array(arm.geometry.origin) + np.array([0.0, -0.08, -1.0]))
    assert q[2] == pytest.approx(0.0, abs=1e-9)  # straight: the law of cosines clipped


def test_cml_legs_follow_a_trot_within_the_tolerance(cml):
    feet = trot_feet(300)
    cml.reset()
    cml.stand(feet[0])
    ticks = [cml.tick(f) for f in feet]
    errors = np.array([t.foot_error for t in ticks])
    assert np.percentile(errors, 95) <= 0.002 + 1e-12
    for t, f in zip(ticks[::25], feet[::25]):
        # the joint targets put each foot where the tick says, by the chain's own forward kinematics
        np.testing.assert_allclose(chain_feet(cml, t.joint_targets), t.feet, atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(t.feet - f, axis=1), t.foot_error, atol=1e-12)
        assert len(t.indices) == 4 and all(len(i) == 3 for i in t.indices)
    # a tick moves each leg by a few states (the minimum change), never a jump across its range
    steps = [max(abs(a - b) for la, lb in zip(t0.indices, t1.indices) for a, b in zip(la, lb))
             for t0, t1 in zip(ticks, ticks[1:])]
    assert max(steps) <= 8


def test_sideways_feet_turn_the_abduction_as_the_closed_form_does(cml, closed):
    """Feet out and in from the leg's plane (y of the hip frame): the base's CML turns, as the closed form."""
    cml.reset()
    feet = np.array([[0.0, 0.0, -0.27]] * 4)
    cml.stand(feet)
    for y in np.concatenate([np.linspace(0, 0.05, 40), np.linspace(0.05, -0.04, 80)]):
        f = feet + np.array([0.01, y, 0.0])
        a, b = cml.tick(f), closed.tick(f)
    assert max(a.foot_error) <= 0.002 + 1e-12
    abduction_cml, abduction_closed = np.array(a.joint_targets[0::3]), np.array(b.joint_targets[0::3])
    assert np.all(np.abs(abduction_closed) > 0.1)  # a real turn: 4 cm at 0.27 m
    np.testing.assert_allclose(abduction_cml, abduction_closed, atol=0.01)
    np.testing.assert_allclose(chain_feet(cml, a.joint_targets), a.feet, atol=1e-9)


def test_the_cmls_joint_targets_match_the_closed_forms(cml, closed):
    cml.reset()
    feet = trot_feet(100)
    cml.stand(feet[0])
    for f in feet:
        a, b = cml.tick(f), closed.tick(f)
    # 2 mm at the foot over some 0.2 m links: a few hundredths of a radian
    assert np.max(np.abs(np.array(a.joint_targets) - np.array(b.joint_targets))) < 0.05


def test_hip_frames():
    frames = HipFrames({leg: robot(f"a1-{leg.lower()}", states=[2, 2], base_states=2) for leg in ("FR", "FL")})
    fr, fl = frames.to_trunk("FR", [0, 0, -0.27]), frames.to_trunk("FL", [0, 0, -0.27])
    assert fr[2] == pytest.approx(-0.27) and fl[2] == pytest.approx(-0.27)
    assert fr[1] < -0.1 < 0.1 < fl[1]  # the hip's offset plane to each leg's side
    assert fr[0] == pytest.approx(0.183) and fl[0] == pytest.approx(0.183)
    p = np.array([0.03, 0.01, -0.25])
    np.testing.assert_allclose(frames.to_hip("FL", frames.to_trunk("FL", p)), p, atol=1e-15)


def test_a_blocked_shank_keeps_its_pitch_in_range_and_the_walk_goes_on(cml):
    cml.reset()
    feet = trot_feet(400)
    cml.stand(feet[0])
    for f in feet[:100]:
        cml.tick(f)
    n = cml.block_link("FR", "lower", -1.0, 0.0)
    assert 0 < n < 256
    ticks = [cml.tick(f) for f in feet[100:]]
    pitch = np.array([t.joint_targets[1] + t.joint_targets[2] for t in ticks])  # FR hip + knee
    assert pitch.min() >= -1.0 - 1e-9
    err = np.array([t.foot_error for t in ticks])
    assert np.percentile(err[:, 1:], 95) <= 0.002 + 1e-12  # the other legs as before
    # the blocked leg takes the nearest configuration left: within the tolerance where the cut allows,
    # and at the cut's edge otherwise (then its pitch is at the edge)
    far = err[:, 0] > 0.002 + 1e-12
    assert far.any() and (~far).any()
    assert np.all(pitch[far] < -1.0 + 0.02)
    cml.reset()
    assert not any(cml.legs["FR"].controller.arm.cml(1).node_blocked(i) for i in range(256))


def test_closed_form_clamps_a_blocked_link(closed):
    closed.reset()
    closed.block_link("FR", "lower", -1.0, 0.0)
    ticks = [closed.tick(f) for f in trot_feet(400)]
    pitch = np.array([t.joint_targets[1] + t.joint_targets[2] for t in ticks])
    assert pitch.min() == pytest.approx(-1.0)
    assert max(t.foot_error[0] for t in ticks) > 0.002
    closed.reset()
    assert max(closed.tick(trot_feet(400)[-1]).foot_error) < 1e-12


def test_bad_input(cml, closed):
    for ctl in (cml, closed):
        for args, message in ((("XX", "lower", -1, 0), "leg: is 'XX'"), (("FR", "hip", -1, 0), "link: is 'hip'"),
                              (("FR", "lower", 0, -1), "range"), (("FR", "lower", math.nan, 0), "range")):
            with pytest.raises(ValueError, match=message):
                ctl.block_link(*args)
        for feet, message in ((np.zeros((3, 3)), "shape"), (np.full((4, 3), np.nan), "finite"), ("x", "feet")):
            with pytest.raises(ValueError, match=message):
                ctl.tick(feet)
    with pytest.raises(ValueError, match="no state"):
        cml.block_link("FR", "lower", 1.0, 2.0)
    assert not cml.legs["FR"].controller.arm.any_blocked  # a refused block blocks nothing
    with pytest.raises(ValueError, match="controller: is 'ik'"):
        legs("ik")
    with pytest.raises(ValueError, match="deadline"):
        CmlLegs(deadline=0)
