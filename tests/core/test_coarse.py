"""Coarse to fine (ReachConfig.coarse): the factorizer's thresholds from a looser tolerance, the tracking tick's
local search refining its configuration to the tolerance; and a reach's own tolerance (Controller.reach(target,
tolerance)), which the 3D arm on a general base uses to ask its plane for less than its own tolerance."""

import numpy as np
import pytest

import cmlarm


def fine_spec():
    return cmlarm.ArmSpec(segments=[cmlarm.Segment(length=1.0, states=64) for _ in range(3)], name="fine")


def test_coarse_to_fine_reaches_a_tight_tolerance_with_fewer_iterations():
    targets = np.random.default_rng(1).uniform(-2.0, 2.0, (8, 2))
    direct = cmlarm.make_controller(fine_spec(), tolerance=0.02)
    refined = cmlarm.make_controller(fine_spec(), tolerance=0.02, coarse=0.1)
    assert refined.config.coarse == 0.1 and refined.config.to_dict()["coarse"] == 0.1
    a = [direct.reach(t) for t in targets]
    b = [refined.reach(t) for t in targets]
    assert sum(r.success for r in b) >= sum(r.success for r in a)
    assert all(r.success == (r.displacement <= 0.02) for r in b)
    assert sum(r.factorization.iterations for r in b) < sum(r.factorization.iterations for r in a)
    assert any("refined to the tolerance by a local search" in r.reason for r in b)


def test_a_reach_of_its_own_tolerance():
    ctl = cmlarm.make_controller("paper")
    r = ctl.reach([1.5, 1.2], tolerance=0.05)
    assert r.config.tolerance == 0.05 and r.success == (r.displacement <= 0.05)
    assert ctl.config.tolerance == 0.1  # the controller's own is untouched
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="tolerance"):
            ctl.reach([1.5, 1.2], tolerance=bad)


@pytest.mark.parametrize("coarse, message", [(0.05, r"coarse: is 0\.05\d*; must be 0 \(off\) or finite and > the tolerance 0\.1"),
                                             (float("inf"), "coarse: is inf")])
def test_bad_coarse_is_named(coarse, message):
    with pytest.raises(ValueError, match=message):
        cmlarm.make_controller("paper", coarse=coarse)


def test_general_base_record_is_judged_by_the_3d_tolerance():
    """The plane is asked for the tolerance less the base's chord; the record's tolerance is the 3D one."""
    base = cmlarm.RotatingBase(axis="x", reference="-z", offset=0.085, start=-0.8, span=1.6, states=33)
    arm3 = cmlarm.Arm3D("paper", base=base, tolerance=0.1, d=512)
    rec = arm3.reach([0.3, 0.1, -2.0]).to_dict()
    assert rec["tolerance"] == 0.1 and rec["settings"]["tolerance"] < 0.1
    assert rec["success"] == (rec["displacement"] <= 0.1)
