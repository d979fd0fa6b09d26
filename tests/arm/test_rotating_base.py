"""The general rotating base (issue 20, deliverable 1): cmlarm.RotatingBase (C++) and Arm3D on it.

Forward kinematics is checked against a chain of homogeneous transforms written here with numpy rotation
matrices (Rodrigues), independent of the library's closed form; the offset-plane split against
atan2(y, x) - asin(d / rho) and sqrt(rho^2 - d^2); reaches by recomputing the end effector from the record.
"""

import math

import numpy as np
import pytest

import cmlarm
from cmlarm import RotatingBase
from cmlarm.arm.arm3d import Arm3D
from cmlarm.arm.kinematics import lift, split


def rotation(axis, angle):
    """3 x 3 rotation by `angle` about the unit `axis` (Rodrigues)."""
    k = np.asarray(axis, float)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def transform(R=np.eye(3), p=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def chain_joints_3d(axis, origin, e, offset, shoulder, base_angle, lengths, angles):
    """(n + 1, 3): the 3D joints of a planar chain on a rotating base, as a chain of transforms: the base turns
    about `axis` at `origin`; the chain's plane, spanned by e and the axis, lies `offset` along n = axis x e; the
    first joint sits at `shoulder` (u along e, v along the axis); each joint turns about the plane's normal
    (e x axis, so that angle a points along cos a e + sin a axis) by its angle relative to the previous link."""
    b, e = np.asarray(axis, float), np.asarray(e, float)
    n = np.cross(b, e)
    T = transform(p=origin) @ transform(rotation(b, base_angle)) @ transform(p=shoulder[0] * e + offset * n + shoulder[1] * b)
    w = np.cross(e, b)
    out, previous = [T[:3, 3].copy()], 0.0
    for length, a in zip(lengths, angles):
        T = T @ transform(rotation(w, a - previous)) @ transform(p=length * e)
        previous = a
        out.append(T[:3, 3].copy())
    return np.array(out)


def random_base(rng, **kw):
    axis = rng.normal(size=3)
    return RotatingBase(axis=tuple(axis / np.linalg.norm(axis)), origin=tuple(rng.uniform(-1, 1, 3)),
                        offset=float(rng.uniform(-0.5, 0.5)), shoulder=tuple(rng.uniform(-0.3, 0.3, 2)), **kw)


def test_named_axes_and_frames():
    assert RotatingBase(axis="x").axis == (1.0, 0.0, 0.0)
    assert RotatingBase(axis="-y").axis == (0.0, -1.0, 0.0)
    np.testing.assert_array_equal(RotatingBase().frame, np.eye(3))  # e = x, n = y, b = z: the paper's
    np.testing.assert_array_equal(RotatingBase(axis="x").frame, [[0, 1, 0], [0, 0, 1], [1, 0, 0]])
    np.testing.assert_array_equal(RotatingBase(axis="y").frame, [[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    b = RotatingBase(axis="x", reference="-z", offset=0.08505)
    np.testing.assert_array_equal(b.frame[0], [0, 0, -1])
    again = RotatingBase(**b.to_dict())
    assert again.to_dict() == b.to_dict()


def test_lift_is_the_transform_chain(rng):
    arm = cmlarm.Arm(cmlarm.preset("paper", d=64))
    for _ in range(40):
        base = random_base(rng)
        idx = [int(rng.integers(m)) for m in arm.sizes]
        phi = float(rng.uniform(-4, 4))
        got = base.lift(arm.joints(idx), phi)
        want = chain_joints_3d(base.axis, base.origin, base.frame[0], base.offset, base.shoulder, phi,
                               arm.lengths, arm.angles(idx))
        np.testing.assert_allclose(got, want, atol=1e-12)
        np.testing.assert_allclose(base.lift(arm.end_effector(idx), phi), want[-1], atol=1e-12)


def test_paper_base_is_axis_z_offset_0(rng):
    base = RotatingBase()
    for t in rng.uniform(-3, 3, (50, 3)):
        az, plane = split(t)
        s = base.split(t)
        assert s.aims[0].angle == az
        np.testing.assert_allclose(s.aims[0].point, plane, rtol=1e-15, atol=0)
        phi = float(rng.uniform(-4, 4))
        np.testing.assert_array_equal(base.lift(np.array(plane), phi), lift(np.array(plane), phi))


def test_offset_split_is_the_closed_form(rng):
    base = RotatingBase(offset=0.3, shoulder=(0.0, 0.2))
    for t in rng.uniform(-1.5, 1.5, (200, 3)):
        rho = math.hypot(t[0], t[1])
        s = base.split(t)
        if rho < 0.3:
            assert not s.reachable and "nearer than the plane's offset" in s.reason
            continue
        a = s.aims[0]
        assert abs(math.remainder(a.angle - (math.atan2(t[1], t[0]) - math.asin(0.3 / rho)), 2 * math.pi)) < 1e-12
        np.testing.assert_allclose(a.point, [math.sqrt(rho ** 2 - 0.09), t[2] - 0.2], atol=1e-12)
        np.testing.assert_allclose(base.lift(a.point, a.angle), t, atol=1e-12)


def test_reach_with_an_offset_plane(rng):
    """Targets an offset arm can reach (drawn from its own configurations) are reached: the record's end
    effector is the transform chain's for the record's angles, within the tolerance of the target, and its base
    asked for atan2(y, x) - asin(d / rho)."""
    base = RotatingBase(offset=0.4, origin=(0.2, -0.1, 0.3), shoulder=(0.1, 0.2), states=360)
    arm3 = Arm3D("paper", base=base, tolerance=0.1, d=1024)
    lengths = arm3.controller.arm.lengths
    reached = 0
    for _ in range(12):
        a = rng.uniform(-math.pi, math.pi, 3)
        phi = float(rng.uniform(-math.pi, math.pi))
        t = chain_joints_3d(base.axis, base.origin, base.frame[0], base.offset, base.shoulder, phi, lengths,
                            np.cumsum(a))[-1]
        rec = arm3.reach(t).to_dict()
        r = t - np.array(base.origin)
        rho = math.hypot(r[0], r[1])
        assert abs(math.remainder(rec["azimuth_target"] - (math.atan2(r[1], r[0]) - math.asin(0.4 / rho)), 2 * math.pi)) < 1e-9 \
            or rec["plane_target"][0] < 0  # the plane over the axis, when only its point is within the bounds
        fk = chain_joints_3d(base.axis, base.origin, base.frame[0], base.offset, base.shoulder, rec["angles_rad"][0],
                             lengths, rec["angles_rad"][1:])[-1]
        np.testing.assert_allclose(fk, rec["end_effector"], atol=1e-9)
        assert rec["displacement"] == pytest.approx(float(np.linalg.norm(fk - t)), abs=1e-9)
        assert rec["settings"]["base"]["offset"] == 0.4
        if rec["success"]:
            reached += 1
            assert rec["displacement"] <= 0.1
    assert reached >= 10, reached


def test_target_nearer_the_axis_than_the_offset_is_out_of_reach():
    arm3 = Arm3D("paper", base=RotatingBase(offset=0.5, states=64), tolerance=0.1, d=512)
    rec = arm3.reach([0.1, 0.2, 1.0]).to_dict()
    assert rec["success"] is False and rec["status"] == "out_of_reach"
    assert "nearer than the plane's offset" in rec["reason"]
    # it aimed at the plane nearest the target: the end effector is at least |d| - rho from it
    assert rec["displacement"] >= 0.5 - math.hypot(0.1, 0.2) - 1e-9


def test_base_range():
    """An A1-like abduction: about x, +-0.8 rad, the leg's plane 0.085 to the side, the leg pointing down at 0."""
    base = RotatingBase(axis="x", reference="-z", offset=0.085, start=-0.8, span=1.6, states=33)
    assert not base.full_circle and base.angles[0] == -0.8 and base.angles[-1] == pytest.approx(0.8)
    arm3 = Arm3D("paper", base=base, tolerance=0.1, d=512)
    rec = arm3.reach([0.3, 0.1, -2.0]).to_dict()  # below the hip: within the range
    assert -0.8 - 1e-9 <= rec["angles_rad"][0] <= 0.8 + 1e-9 and rec["status"] != "out_of_reach"
    # Out to the side (+y, the plane's side): its planes are at +-(pi / 2 - asin(d / rho)), beyond the range
    # (the plane over the axis does not save it, as it does a target above the hip with a chain of full rings).
    rec = arm3.reach([0.3, 2.0, 0.0]).to_dict()
    assert rec["status"] == "out_of_reach" and "range" in rec["reason"] and rec["success"] is False
    assert rec["angles_rad"][0] == pytest.approx(0.8)  # the range's end nearer the first plane


def test_a_base_range_plans_every_turn_by_the_shortest_way():
    """A range's states are half a circle of circular codes on a line: no end is nearer the other round the
    circle, so the base's CML plans every turn in |i - j| steps (full-circle codes on a line cycled at an end)."""
    from cmlarm.arm.rotating_base import base_cml

    base = RotatingBase(axis="x", reference="-z", offset=0.085, start=-0.8, span=1.6, states=256)
    cml = base_cml(base, 1024, 1)
    for start, goal in [(0, 255), (255, 0), (0, 200), (17, 140), (250, 3)]:
        plan = cml.plan(start, goal, cmlarm.PlanConfig(max_steps=512))
        assert plan.arrived and plan.steps == abs(goal - start), (start, goal, plan.reason)


def test_bad_bases_are_named():
    with pytest.raises(ValueError, match=r"^base\.axis: .*unit vector"):
        RotatingBase(axis=(0.0, 0.0, 2.0))
    with pytest.raises(ValueError, match=r"^axis: is 'w'"):
        RotatingBase(axis="w")
    with pytest.raises(ValueError, match=r"^axis: has 2 entries"):
        RotatingBase(axis=(0.0, 1.0))
    with pytest.raises(ValueError, match=r"^base\.reference: .*perpendicular"):
        RotatingBase(reference="z")
    with pytest.raises(ValueError, match=r"^base\.origin: "):
        RotatingBase(origin=(0.0, float("nan"), 0.0))
    with pytest.raises(ValueError, match=r"^base\.offset: "):
        RotatingBase(offset=float("inf"))
    with pytest.raises(ValueError, match=r"^base\.span: "):
        RotatingBase(span=0.0)
    with pytest.raises(ValueError, match=r"^states: "):
        RotatingBase(states=1)
    with pytest.raises(TypeError, match="^base: "):
        Arm3D("paper", base="x")
    with pytest.raises(ValueError, match="^target: "):
        RotatingBase().split([1.0, 2.0])
    b = RotatingBase()
    with pytest.raises(ValueError, match=r"^base\.axis: "):
        b.axis = (1.0, 1.0, 0.0)
    assert b.axis == (0.0, 0.0, 1.0)  # a set that fails the check leaves the value


def test_a_base_that_cannot_get_there_blocks_the_reach():
    """A base whose CML cannot get to the target's state (both ways round blocked) is a blocked reach that says
    so, the base where its plan stopped; not an exception."""
    arm3 = Arm3D("paper", base=RotatingBase(states=36), tolerance=0.1, d=512)
    arm3.base.block_node(9)
    arm3.base.block_node(27)
    rec = arm3.reach([0.0, -2.0, 0.5]).to_dict()  # azimuth -pi/2: state 27, beyond both blocks from state 0
    assert rec["status"] == "blocked" and rec["success"] is False
    assert "the base's CML did not get to state 27" in rec["reason"]
    assert rec["indices"][0] not in (9, 27)
