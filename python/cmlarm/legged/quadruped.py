"""The A1's four legs following foot targets (issue 21): twelve CMLs, three per leg, and the closed-form leg IK
beside them, behind one call shape.

A leg is an arm read from the A1's URDF (:func:`cmlarm.robot`, ``a1-fr`` ...): abduction is its rotating base
(a circular-coded CML about the trunk's x axis, its plane offset to the leg's side), hip pitch and knee the two
CMLs in that plane. A foot target is given in its hip's frame, (x forward, y outwards from the plane, z up),
metres; in the trunk's frame it is the abduction joint's origin, plus the plane's offset to the leg's side,
plus (x, y, z).

Both controllers take the four targets of a control tick, ``tick(feet)`` with feet (4, 3), and give a
:class:`LegTick`: each leg's states (the closed form has none), the twelve joint targets in the URDF's order
(FR, FL, RR, RL x abduction, hip, knee), each foot where the joint targets put it by the chain's own forward
kinematics (in the hip's frame) and its distance from the target, each leg's status, and the tick's compute time.
"""

from __future__ import annotations

import math
import time
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .cpg import LEGS, name_in, number

#: The joints of a leg, in the URDF's order.
JOINTS = ("hip", "upper", "lower")
#: The walking tolerance (metres): a tick takes a configuration whose foot is within it, and the nearest it
#: finds near the current one when none is. 2 mm is the leg model's reach tolerance (cmlarm.robots.models).
WALK_TOLERANCE = 0.002
#: The largest walking tolerance (metres): the A1's leg is 0.4 m long, so that a tolerance of a metre takes any
#: configuration (a larger one is no foot placement; near 1e308 the leg model's coarse step overflowed).
MAX_TOLERANCE = 1.0
#: The largest budget of a leg's tick (seconds): a walk's tick is 2 ms at 500 Hz, so that an hour is no budget; a
#: budget of 1e12 s passed every tick as past its deadline (the C++ clock overflows; 1e6 s did not).
MAX_DEADLINE_S = 3600.0
#: The tracking tick of a walk: local only (the global factorizer's 10-40 ms fallback would break a 2 ms tick;
#: at 500 Hz a foot moves at most some 2 mm a tick, a few states), up to 8 steps from the current states.
WALK_TRACK = {"global_search": False, "max_radius": 8}


class LegTick(NamedTuple):
    """One control tick of the four legs."""

    indices: Optional[List[List[int]]]  #: (4, 3) each leg's states (abduction, hip, knee); None: no states
    joint_targets: List[float]  #: 12 radians, the URDF's order
    feet: np.ndarray  #: (4, 3) where the joint targets put each foot, in its hip's frame (forward kinematics)
    foot_error: List[float]  #: (4,) metres from each foot target
    statuses: List[str]  #: each leg's: reached, nearest (none within the tolerance), blocked
    latency_s: float  #: the tick's compute time


class HipFrames:
    """Each leg's hip frame in the trunk's: origin (the abduction joint plus the plane's offset), forward, outwards, up."""

    def __init__(self, arms: Dict[str, object]):
        self.frames = {}
        for leg, arm in arms.items():
            g = arm.geometry
            axis, ref = np.array(g.axis, float), np.array(g.reference, float)  # forward; "down" at abduction 0
            side = np.cross(axis, ref) * math.copysign(1.0, g.offset)  # outwards, towards the leg's plane
            self.frames[leg] = (np.array(g.origin, float) + abs(g.offset) * side, axis, side, -ref)

    def to_trunk(self, leg: str, foot) -> np.ndarray:
        o, x, y, z = self.frames[leg]
        return o + foot[0] * x + foot[1] * y + foot[2] * z

    def to_hip(self, leg: str, point) -> np.ndarray:
        o, x, y, z = self.frames[leg]
        p = np.asarray(point, float) - o
        return np.array([p @ x, p @ y, p @ z])


def check_block(arms, leg: str, link: str, low, high) -> int:
    """The link's index in a leg (1 thigh, 2 shank), or ValueError naming the bad argument; `arms` names the
    legs (a dict of leg arms, or the names)."""
    name_in(leg, "leg", list(arms))
    if not isinstance(link, str) or link not in JOINTS[1:]:
        raise ValueError(f"link: is {link!r}; use upper (the thigh, the hip joint) or lower (the shank, the knee)")
    try:
        ok = number(low, "low", low=-math.inf) < number(high, "high", low=-math.inf)
    except ValueError:
        ok = False
    if not ok:
        raise ValueError(f"range: is ({low!r}, {high!r}); need finite low < high radians")
    return JOINTS.index(link)


def _check_feet(feet) -> np.ndarray:
    try:
        f = np.asarray(feet, float)
    except (TypeError, ValueError):
        raise ValueError(f"feet: must be (4, 3) finite metres, got {feet!r}") from None
    if f.shape != (4, 3) or not np.all(np.isfinite(f)):
        raise ValueError(f"feet: must be (4, 3) finite metres, got shape {f.shape}" if f.shape != (4, 3)
                         else "feet: must be finite")
    return f


class CmlLegs:
    """The twelve CMLs: four leg arms, each with its own current state, one tracking tick per leg per control tick.

    `tolerance` is the walking tolerance (default :data:`WALK_TOLERANCE`), `deadline` each leg's budget per tick
    (seconds, None: none), `track` the tracking tick's settings (default :data:`WALK_TRACK`); other keywords go to
    :func:`cmlarm.robot` (seed, d, states, base_states, ...)."""

    name = "cml"

    def __init__(self, seed: int = 0, tolerance: float = WALK_TOLERANCE, deadline: Optional[float] = None,
                 track: Optional[dict] = None, **settings):
        from ..robots.models import robot

        # a leg's budget per tick (None: none) and the walking tolerance (None: the leg model's, 2 mm)
        self.deadline = None if deadline is None else number(deadline, "deadline", high=MAX_DEADLINE_S, unit=" s")
        if tolerance is not None:
            tolerance = number(tolerance, "tolerance", high=MAX_TOLERANCE, unit=" m")
        self.legs = {leg: robot(f"a1-{leg.lower()}", seed=seed, tolerance=tolerance,
                                track=dict(WALK_TRACK, **(track or {})), **settings) for leg in LEGS}
        self.hips = HipFrames(self.legs)
        self.joint_names = [n for leg in LEGS for n in self.legs[leg].urdf.joint_names]
        # each state's joint value: the base's angle; a plane segment's absolute angle less its bend, turned
        # into the joint's by the difference with the segment before (urdf.UrdfArm.joint_positions, by table)
        self._angles = {}
        for leg, arm in self.legs.items():
            segs = arm.controller.arm.spec.segments
            self._angles[leg] = [np.array(arm.base.node_angles, float)] + [
                np.array(arm.controller.arm.cml(k).node_angles, float) - segs[k].bend for k in range(len(segs))]
        self._signs = {leg: list(arm.urdf.signs) for leg, arm in self.legs.items()}
        if any(s[0] != s[1] for s in self._signs.values()):  # pragma: no cover - the A1's hip and knee turn alike
            raise ValueError("the legs' hip and knee turn about opposite axes: a shank's pitch is not its state's")

    def joint_positions(self, leg: str, indices: Sequence[int]) -> List[float]:
        """A leg's three URDF joint positions (radians) at its states (abduction, hip, knee)."""
        a = self._angles[leg]
        phi, f1, f2 = a[0][indices[0]], a[1][indices[1]], a[2][indices[2]]
        s1, s2 = self._signs[leg]
        return [float(phi), float(s1 * f1), float(s2 * (f2 - f1))]

    def check_link(self, leg: str, link: str, low: float, high: float) -> np.ndarray:
        """The states of the link's CML whose pitch lies outside [low, high] (:meth:`block_link`), blocking none;
        ValueError naming the argument when the range is bad or would leave the link no state."""
        k = check_block(self.legs, leg, link, low, high)
        values = self._angles[leg][k] * self._signs[leg][k - 1]
        keep = (values >= low - 1e-12) & (values <= high + 1e-12)
        if not keep.any():
            raise ValueError(f"range: ({low:g}, {high:g}) leaves the {leg} {link} link no state (its states span "
                             f"{values.min():.3g}..{values.max():.3g} rad)")
        return np.flatnonzero(~keep)

    def block_link(self, leg: str, link: str, low: float, high: float) -> int:
        """Blocks the states of a leg's thigh or shank CML (``upper``, ``lower``) whose pitch lies outside
        [low, high] radians from now on (a damaged joint, a range cut): the tracking tick then takes the nearest
        configuration left, as a CML adapts to states it loses. A link's pitch is its angle to the trunk in the
        URDF's sense: the thigh's is the hip joint's position, the shank's the hip's plus the knee's. Blocks add
        up: a second call narrows the first (:meth:`reset` lifts them). Returns the states this call's range
        leaves out (some may have been blocked already); ValueError, blocking none, when it would leave none."""
        blocked = self.check_link(leg, link, low, high)
        self.legs[leg].controller.arm.cml(JOINTS.index(link) - 1).block_nodes([int(i) for i in blocked])  # one pseudo-inverse
        return int(blocked.size)

    def tick(self, feet) -> LegTick:
        feet = _check_feet(feet)
        started = time.perf_counter()
        indices, joints, statuses, reached = [], [], [], []
        for k, leg in enumerate(LEGS):
            arm = self.legs[leg]
            out = arm.tick(self.hips.to_trunk(leg, feet[k]), deadline=self.deadline)
            idx = [int(arm.base_index)] + [int(i) for i in out.result.indices]
            indices.append(idx)
            joints.extend(self.joint_positions(leg, idx))
            statuses.append("reached" if out.plan.arrived else "blocked")
        latency = time.perf_counter() - started
        achieved = np.array([self._foot(leg, indices[k]) for k, leg in enumerate(LEGS)])
        error = np.linalg.norm(achieved - feet, axis=1)
        statuses = [("reached" if e <= self.legs[leg].tolerance + 1e-12 else "nearest") if s == "reached" else s
                    for s, e, leg in zip(statuses, error, LEGS)]  # judged in 3D (the plane is asked for less)
        return LegTick(indices, joints, achieved, [float(e) for e in error], statuses, latency)

    def stand(self, feet) -> LegTick:
        """Puts each leg at a configuration of its first foot target by a full reach (the factorizer, not a
        tick), before a walk's first tick; the record's latency is the reaches'."""
        feet = _check_feet(feet)
        started = time.perf_counter()
        for k, leg in enumerate(LEGS):
            self.legs[leg].reach(self.hips.to_trunk(leg, feet[k]))
        indices = [[int(self.legs[leg].base_index)] + [int(i) for i in self.legs[leg].controller.current] for leg in LEGS]
        latency = time.perf_counter() - started
        achieved = np.array([self._foot(leg, indices[k]) for k, leg in enumerate(LEGS)])
        error = np.linalg.norm(achieved - feet, axis=1)
        return LegTick(indices, [v for k, leg in enumerate(LEGS) for v in self.joint_positions(leg, indices[k])], achieved,
                       [float(e) for e in error], ["reached" if e <= self.legs[leg].tolerance + 1e-12 else "nearest"
                                                  for e, leg in zip(error, LEGS)], latency)

    def _foot(self, leg: str, idx: Sequence[int]) -> np.ndarray:
        arm = self.legs[leg]
        plane = arm.controller.arm.end_effector(idx[1:])
        return self.hips.to_hip(leg, arm.geometry.lift(plane, float(self._angles[leg][0][idx[0]])))

    def reset(self) -> None:
        for arm in self.legs.values():
            arm.reset()
            for k in range(arm.controller.arm.num_segments):
                arm.controller.arm.cml(k).unblock_all()


class ClosedFormLegs:
    """The baseline: each leg's continuous closed-form IK (abduction from the offset plane, then the law of
    cosines in it, the knee bent backwards), on the same leg models, so that the difference is the controller.
    A blocked link (:meth:`block_link`) is clamped into its range, as a joint limit would hold it."""

    name = "closed-form"

    def __init__(self, **settings):
        from ..robots.models import robot

        self.legs = {leg: robot(f"a1-{leg.lower()}", states=[2, 2], base_states=2, **settings) for leg in LEGS}
        self.hips = HipFrames(self.legs)
        self.joint_names = [n for leg in LEGS for n in self.legs[leg].urdf.joint_names]
        self.limits: Dict[Tuple[str, int], Tuple[float, float]] = {}

    def check_link(self, leg: str, link: str, low: float, high: float) -> Tuple[float, float]:
        """The range the link's pitch would be clamped into (with any earlier block's), or ValueError naming
        the argument when it is bad or misses the pitches the leg's joint ranges allow."""
        k = check_block(self.legs, leg, link, low, high)
        lo, hi = self.limits.get((leg, k), (-math.inf, math.inf))
        lo, hi = max(lo, low), min(hi, high)
        ranges = [self.legs[leg].urdf.chain.joint(n) for n in self.legs[leg].urdf.joint_names[1:]]
        span = (ranges[0].lower, ranges[0].upper) if k == 1 else (ranges[0].lower + ranges[1].lower,
                                                                   ranges[0].upper + ranges[1].upper)
        if not (lo <= hi and lo <= span[1] and hi >= span[0]):
            raise ValueError(f"range: ({low:g}, {high:g}) leaves the {leg} {link} link no pitch (its joints allow "
                             f"{span[0]:.3g}..{span[1]:.3g} rad)")
        return lo, hi

    def block_link(self, leg: str, link: str, low: float, high: float) -> int:
        """The link's pitch (:meth:`CmlLegs.block_link`) clamped into [low, high] from now on: the hip's
        position, or the knee's such that hip plus knee stays within; a second call narrows the first, as the
        CMLs' blocks do. Returns 0 (no states)."""
        self.limits[(leg, JOINTS.index(link))] = self.check_link(leg, link, low, high)
        return 0

    def stand(self, feet) -> LegTick:
        """The first foot targets' joints (a tick: the closed form has no state to start from)."""
        return self.tick(feet)

    def tick(self, feet) -> LegTick:
        feet = _check_feet(feet)
        started = time.perf_counter()
        joints = []
        for k, leg in enumerate(LEGS):
            q = leg_ik(self.legs[leg], self.hips.to_trunk(leg, feet[k]))
            if (leg, 1) in self.limits:
                q[1] = min(max(q[1], self.limits[(leg, 1)][0]), self.limits[(leg, 1)][1])
            if (leg, 2) in self.limits:  # the shank's pitch, hip plus knee
                q[2] = min(max(q[1] + q[2], self.limits[(leg, 2)][0]), self.limits[(leg, 2)][1]) - q[1]
            joints.extend(q)
        latency = time.perf_counter() - started
        achieved = np.array([self.hips.to_hip(leg, self.legs[leg].urdf.chain.tip_positions(
            {n: np.array([v]) for n, v in zip(self.legs[leg].urdf.joint_names, joints[3 * k: 3 * k + 3])})[0])
            for k, leg in enumerate(LEGS)])
        error = np.linalg.norm(achieved - feet, axis=1)
        statuses = ["reached" if e <= 1e-6 else "nearest" for e in error]
        return LegTick(None, [float(v) for v in joints], achieved, [float(e) for e in error], statuses, latency)

    def reset(self) -> None:
        self.limits.clear()


def leg_ik(arm, target) -> List[float]:
    """An A1 leg's closed-form IK (URDF radians: abduction, hip, knee; the knee bent backwards, the URDF's
    convention) of a foot target in the trunk's frame: the base angle of the plane through it, then the two-link
    law of cosines in that plane (a target beyond the leg's reach: the leg stretched towards it)."""
    split = arm.geometry.split(np.asarray(target, float))
    aim = split.aims[0] if split.aims else split.nearest  # the plane with the foot below the hip (u >= 0)
    phi, (u, v) = aim.angle, aim.point
    l1, l2 = (s.length for s in arm.controller.arm.spec.segments)
    # the foot in the leg's plane from the hip: u = l1 cos q1 + l2 cos(q1 + q2) (down), v = -(l1 sin q1 + l2 sin(q1 + q2))
    c2 = float(np.clip((u * u + v * v - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0))
    q2 = -math.acos(c2)
    q1 = math.atan2(-v, u) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return [float(phi), float(q1), float(q2)]


CONTROLLERS = {"cml": CmlLegs, "closed-form": ClosedFormLegs}


def legs(controller: str, seed: int = 0, **settings):
    """The leg controller by name (``cml``, ``closed-form``)."""
    name_in(controller, "controller", CONTROLLERS)
    return CmlLegs(seed=seed, **settings) if controller == "cml" else ClosedFormLegs(seed=seed, **settings)
