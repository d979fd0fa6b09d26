"""The kinematic walk (cmlarm.quadruped): four A1 legs following a CPG's trot through tracking ticks."""

import numpy as np
import pytest

from cmlarm.cpg import Cpg, CpgConfig
from cmlarm.quadruped import Quadruped, kinematic_walk


def test_a_kinematic_trot_keeps_every_foot_within_the_tolerance():
    ticks = kinematic_walk("trot", seconds=1.0, control_hz=100.0, seed=3)
    assert len(ticks) == 100
    errors = np.array([t.foot_error for t in ticks])
    assert np.percentile(errors, 95) <= 0.002 + 1e-12, np.percentile(errors, 95)
    assert all(len(t.joint_targets) == 12 for t in ticks)
    # the joint targets put each leg's foot where its tick says (the chain's own forward kinematics)
    quad = Quadruped(seed=3)
    last = ticks[-1]
    for k, (leg, arm) in enumerate(quad.legs.items()):
        q = {n: np.array([v]) for n, v in zip(arm.urdf.joint_names, last.joint_targets[3 * k: 3 * k + 3])}
        foot = arm.urdf.chain.tip_positions(q)[0]
        target = quad.hip_to_trunk(leg, np.array(last.foot_targets[k]))
        assert np.linalg.norm(foot - target) <= 0.002 + 1e-9


def test_hip_frame_to_trunk():
    quad = Quadruped()
    fr, fl = quad.hip_to_trunk("FR", np.array([0.0, 0.0, -0.27])), quad.hip_to_trunk("FL", np.array([0.0, 0.0, -0.27]))
    assert fr[2] == pytest.approx(-0.27) and fl[2] == pytest.approx(-0.27)
    assert fr[1] < 0 < fl[1]  # the right legs to the right (-y), the left to the left
    assert fr[0] == pytest.approx(0.183) and fl[0] == pytest.approx(0.183)


def test_bad_walk_arguments():
    quad = Quadruped()
    for kwargs, message in ((dict(seconds=0), "seconds: is 0"), (dict(seconds=1, control_hz=-1), "control rate"),
                            (dict(seconds=1, control_hz=600, physics_hz=500), "physics rate")):
        with pytest.raises(ValueError, match=message):
            list(quad.walk(Cpg(CpgConfig()), **kwargs))
