"""A full pose (the tip's position and orientation) split into commutative factorizations, for a URDF chain of
the UR family (docs/guide/pose.md).

The chain: a base joint, then two or more joints whose axes are parallel to one another and perpendicular to the
base's (the plane joints of :func:`cmlarm.from_urdf`'s arm), then a wrist joint whose axis lies in the arm's plane
and a last joint whose axis meets it at a right angle, at the *wrist centre* (the UR3, UR5, UR10 and their
e-series). A pose (p, R) of the tip splits, without the arm's equations, into:

- the wrist centre c = p + R c_tip and the last axis z6 = R a6 (c_tip and a6: constants of the tip's frame);
- the base's turn to a plane through c (the rotating base's rule, as for a point: Sec. III.E);
- the wrist axis, in that plane and perpendicular to z6: z5 = +-(n x z6) (two wrist branches), which gives the
  plane's last link (from the last plane joint to c) its absolute angle: the plane joints' sum;
- the point the other plane links must reach, c less that link, **factorized** by the resonator or Hopfield
  network over the plane segments' codebooks of the arm's own FPE, coarse to fine: the arm's states first, then
  ``levels`` codebooks of finer states about the decoded ones, encoded at a bandwidth that narrows with them
  (FPE encodes any angle); a decoding at a window's edge moves the window there;
- the wrist's two angles from the orientation left: z6's angle about z5, then the tip's about z6.

``refine`` then polishes the plane angles by forward kinematics alone (a pattern search over finer angles of the
two plane links' sum); the record keeps the error before it. What is factorized: the two plane links' angles, the coupled part; the base's angle, the last link's and the
wrist's two are read off the pose's geometry (the rotating base's rule, signed angles between axes), as the 3D
arm's base angle is. No Jacobian is used; the refinement (FK only) brings the 1e-5 figures.
"""

from __future__ import annotations

import dataclasses
import math
from typing import List, Sequence, Tuple

import numpy as np

from .. import _core
from ..arm.kinematics import rotation_angle
from ..arm.rotating_base import aims
from .urdf import _TWO_PI, Chain
from .multiscale import MultiscaleFactorizer
from .urdf_arm import _wrap_into, nearest_state

#: Axes within this (the sine of their angle, or their distance over the arm's reach) are parallel, perpendicular
#: or meeting, in the structure check.
POSE_STRUCTURE_TOL = 1e-6

#: Poses (random, within the limits) the wrist's structure is checked at, besides the zero pose.
CHECK_POSES = 16


@dataclasses.dataclass
class PoseSolution:
    """One branch's configuration of a pose: the URDF joint positions, its tip's errors (position in the root's
    units, orientation in radians), the branch (base plane 0 / 1, wrist +1 / -1), whether the joints are within
    their limits, the plane angles decoded at each level (coarse first) with their similarities, the
    factorizations' iterations, the position error before the refinement, and whether the point was within the
    links' reach (else the nearest point of their annulus was factorized)."""

    q: np.ndarray
    position_error: float
    orientation_error: float
    branch: dict
    within_limits: bool
    levels: List[List[float]]
    similarities: List[float]
    iterations: int
    factorized_error: float
    reachable: bool
    deadline_hit: bool = False
    why: str = ""  #: why the pose is out of reach (reachable False)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _cross(a, b) -> np.ndarray:
    """The cross product of two 3-vectors (np.cross's generality costs some 20 us a call)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def nearest_turns(q: np.ndarray, now: np.ndarray, limits) -> np.ndarray:
    """Joint positions q, each moved by whole turns to the one nearest where the joint stands now that its limits
    hold (a wrist at 3.0 rad rolled by 0.3 goes to 3.3, not to -2.98, when its limits reach 3.3)."""
    out = np.array(q, float)
    for i, (lo, hi) in enumerate(limits):
        v = float(now[i]) + math.remainder(float(out[i]) - float(now[i]), _TWO_PI)
        out[i] = _wrap_into(v, lo, hi) if math.isfinite(lo) else v
    return out


def _signed_angle(a: np.ndarray, b: np.ndarray, axis: np.ndarray) -> float:
    """The angle that turns a to b about the unit axis (both taken perpendicular to it)."""
    a = a - (a @ axis) * axis
    b = b - (b @ axis) * axis
    return math.atan2(float(_cross(a, b) @ axis), float(a @ b))


def check_wrist(chain: Chain, names: Sequence[str], plane_axis: str, reach: float) -> None:
    """Refuses, naming the joint, a chain whose last two joints are not a UR wrist: the first's axis perpendicular
    to the plane joints' (`plane_axis`) at every checked pose, the last's meeting it at a right angle at the last
    joint's origin."""
    where = f"urdf: {chain.path}"
    w5, w6 = chain.joint(names[-2]), chain.joint(names[-1])
    for j in (w5, w6):
        if j.type == "prismatic":
            raise ValueError(f"{where}: joint '{j.name}' is prismatic; a pose's wrist turns")
    rng = np.random.default_rng(0)
    q = {}
    for n in names:
        j = chain.joint(n)
        lo, hi = (j.lower, j.upper) if math.isfinite(j.lower) else (-math.pi, math.pi)
        q[n] = np.concatenate([[0.0], lo + rng.uniform(0.0, min(hi - lo, _TWO_PI), CHECK_POSES)])
    axes = chain.axes(q)
    n_, a5, p5, a6, p6 = axes[plane_axis][0], axes[w5.name][0], axes[w5.name][1], axes[w6.name][0], axes[w6.name][1]
    dot = np.max(np.abs(np.einsum("ij,ij->i", n_, a5)))
    if dot > POSE_STRUCTURE_TOL:
        raise ValueError(f"{where}: joint '{w5.name}' turns about an axis at cosine {dot:.3g} to the plane joints' "
                         f"('{plane_axis}'); a pose's wrist needs it in the arm's plane (the UR family's)")
    dot = np.max(np.abs(np.einsum("ij,ij->i", a5, a6)))
    if dot > POSE_STRUCTURE_TOL:
        raise ValueError(f"{where}: joint '{w6.name}' turns about an axis at cosine {dot:.3g} to joint '{w5.name}''s; "
                         "a pose's wrist needs them perpendicular")
    off = np.max(np.abs(np.einsum("ij,ij->i", p6 - p5, np.cross(a5, a6))))  # the common normal's length
    if off > POSE_STRUCTURE_TOL * reach:
        raise ValueError(f"{where}: the axes of joints '{w5.name}' and '{w6.name}' pass {off:.3g} m apart; a pose's "
                         "wrist needs them to meet (at the wrist centre)")
    along = np.max(np.linalg.norm(np.cross(p6 - p5, a5), axis=1))
    if along > POSE_STRUCTURE_TOL * reach:
        raise ValueError(f"{where}: joint '{w6.name}''s origin is {along:.3g} m off joint '{w5.name}''s axis; the wrist "
                         f"centre (where the two axes meet) must be the origin of the link '{w6.child}'")


class PoseSolver:
    """The split and the factorizations of a pose (module docstring), for `chain` (root to the tip, its movable
    joints the base, the plane joints and the two wrist joints) and `arm`, the :class:`cmlarm.Arm3D` that
    :func:`cmlarm.from_urdf` built of the same chain to the wrist centre (the wrist joints locked)."""

    def __init__(self, chain: Chain, arm, levels: int = 3, window: int = 8, refine: bool = True,
                 wrist_states: int = 256):
        self.chain, self.arm = chain, arm
        self.method, self.seed = arm.method, int(arm.seed)
        self.refine = bool(refine)
        self.names = [j.name for j in chain.movable]
        self.w5, self.w6 = chain.joint(self.names[-2]), chain.joint(self.names[-1])
        zero = {n: np.zeros(1) for n in self.names}
        tip0 = chain.transforms(zero)[-1][0]
        axes = chain.axes(zero)
        a6, c0 = axes[self.w6.name][0][0], axes[self.w6.name][1][0]
        self.c_tip = tip0[:3, :3].T @ (c0 - tip0[:3, 3])  # the wrist centre and the last axis in the tip's frame
        self.a6_tip = tip0[:3, :3].T @ a6
        ref = np.array([1.0, 0.0, 0.0]) if abs(self.a6_tip[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        self._ref = _unit(ref - (ref @ self.a6_tip) * self.a6_tip)
        plane_arm = arm.controller.arm
        self.segments = list(plane_arm.spec.segments)
        inner = self.segments[:-1]
        self.plane = MultiscaleFactorizer(
            [s.length for s in inner], [(_TWO_PI / s.states) if s.ring else s.span / (s.states - 1) for s in inner],
            _core.Codebooks([plane_arm.codebooks.book(k) for k in range(len(inner))]), plane_arm.encoder,
            [np.asarray(plane_arm.cml(k).node_angles) for k in range(len(inner))], arm.controller.factorize_config,
            plane_arm.spec.seed, levels=levels, window=window)
        self._annulus = (max(0.0, 2 * max(s.length for s in inner) - sum(s.length for s in inner)),
                         sum(s.length for s in inner))
        o, u, v = arm._plane_frame(0.0)  # z5 at the zero pose, in the plane's (u, v): the plane joints' sum turns it
        a5 = axes[self.w5.name][0][0]
        self._alpha0 = math.atan2(float(a5 @ v), float(a5 @ u))
        self._limits = [(chain.joint(n).lower, chain.joint(n).upper) for n in self.names]
        spec = plane_arm.spec
        #: each joint's CML: the base's, the plane links' (their absolute angles), a circular-coded ring per wrist joint
        self.wrist = [_core.circular_cml(spec.d, int(wrist_states), seed=spec.seed + 2 + k) for k in range(2)]
        self.cmls = [arm.base] + [plane_arm.cml(k) for k in range(len(self.segments))] + self.wrist

    # -- forward kinematics (the chain's own, from its URDF) --------------------------------------------------
    def frames(self, q: Sequence[float]):
        """({movable joint: its frame before its motion}, the tip's frame) at joint positions q (Chain.frames_at)."""
        return self.chain.frames_at(q)

    def fk(self, q: Sequence[float]) -> np.ndarray:
        """(4, 4): the tip's pose at joint positions q (the movable joints in order)."""
        return self.frames(q)[1]

    def axis(self, frames: dict, name: str) -> np.ndarray:
        """A joint's axis in the root's frame, from :meth:`frames`."""
        return frames[name][:3, :3] @ self.chain.joint(name).axis

    # -- the factorizations -------------------------------------------------------------------------------------
    # -- a pose's branches ----------------------------------------------------------------------------------------
    def branches(self, position, rotation, current_q: Sequence[float]) -> List[Tuple[object, float, int]]:
        """The (aim, z5, base plane, wrist sign) branches of a pose, the nearest to the current configuration first:
        the base's plane nearest the current base angle, the wrist's sign that keeps z5 nearest where it points now.
        The sign is z5's along n x z6 (n the plane's normal): +1 or -1, the same wrist from any start."""
        p, r = np.asarray(position, float), np.asarray(rotation, float)
        c = p + r @ self.c_tip
        arm = self.arm
        found = aims(arm.geometry, c, arm.base.nearest_node, arm.base.node_angles)
        q0 = np.asarray(current_q, float)
        z5_now = self.axis(self.frames(q0)[0], self.w5.name)
        out = []
        for bi, aim in enumerate(found):
            turn = abs(math.remainder(float(aim.azimuth) - float(q0[0]), _TWO_PI))
            _, u, v = arm._plane_frame(float(aim.azimuth))
            z5 = np.cross(np.cross(u, v), r @ self.a6_tip)
            z5 = _unit(z5) if np.linalg.norm(z5) > 1e-9 else z5_now  # the wrist's singularity: z5 kept
            for sign in (1.0, -1.0):
                out.append((turn + (0.0 if sign * float(z5 @ z5_now) >= 0 else 1.0), bi, aim, sign, z5))
        out.sort(key=lambda t: t[0])
        return [(aim, sign * z5, bi, int(sign)) for _, bi, aim, sign, z5 in out]

    def solve_branch(self, position, rotation, aim, z5: np.ndarray, branch: Tuple[int, int],
                     current_nodes: Sequence[int], deadline: float = math.inf, warm=None, now=None) -> PoseSolution:
        """The configuration of one branch (module docstring); `current_nodes` the plane links' states (the
        coarse level's start), `warm` their angles for a tick (:meth:`factorize_plane`)."""
        p, r = np.asarray(position, float), np.asarray(rotation, float)
        z6 = r @ self.a6_tip
        phi = float(aim.azimuth)
        _, u, v = self.arm._plane_frame(phi)
        last = self.segments[-1]
        theta = last.bend + math.atan2(float(z5 @ v), float(z5 @ u)) - self._alpha0
        pt = np.array(aim.point) - last.length * np.array([math.cos(theta), math.sin(theta)])
        radius = math.hypot(*pt)
        reachable = bool(aim.in_plane) and self._annulus[0] - 1e-12 <= radius <= self._annulus[1] + 1e-12
        if not reachable and radius > 0:  # the nearest point the links reach: its pose is the nearest found
            pt = pt * min(max(radius, self._annulus[0]), self._annulus[1]) / radius
        angles, levels, sims, its, late = self.plane.factorize(pt, current_nodes, deadline, warm)
        if reachable:  # the wrist's angles turn the tip exactly: it misses the pose by the wrist centre's miss
            factorized = self.plane.miss(pt, angles)
        if self.refine and not late:
            angles = self.plane.polish(pt, angles)
        q = self._wrist(phi, angles, theta, z6, r)
        if now is not None:
            q = nearest_turns(q, now, self._limits)
        tip = self.fk(q)
        if not reachable:
            factorized = float(np.linalg.norm(tip[:3, 3] - p))
        return PoseSolution(q, float(np.linalg.norm(tip[:3, 3] - p)), rotation_angle(tip[:3, :3], r),
                            {"base": int(branch[0]), "wrist": int(branch[1])}, self.within_limits(q), levels, sims, its,
                            factorized, reachable, late, "" if reachable else
                            (aim.reason if not aim.in_plane else "the wrist centre is beyond the arm's links"))

    def _wrist(self, phi: float, angles, theta: float, z6: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The joint positions of a branch's base and plane angles, its wrist's from the orientation left: z6's
        angle about z5, then the tip's about z6 (each wrapped into its joint's limits where it can be)."""
        q = np.array(self.arm.urdf.joint_positions([phi] + list(angles) + [theta]) + [0.0, 0.0])
        frames, _ = self.frames(q)
        a5, a6 = self.axis(frames, self.w5.name), self.axis(frames, self.w6.name)
        q[-2] = _signed_angle(a6, z6, a5)
        left = self.fk(q)[:3, :3].T @ r  # a turn about the last axis, in the tip's frame
        q[-1] = _signed_angle(self._ref, left @ self._ref, self.a6_tip)
        for i in (-2, -1):
            lo, hi = self._limits[i]
            q[i] = _wrap_into(math.remainder(float(q[i]), _TWO_PI), lo, hi) if math.isfinite(lo) else q[i]
        return q

    def nodes_of(self, q: Sequence[float]) -> List[int]:
        """Each joint's CML state nearest joint positions q (the plane links' by their absolute angles)."""
        arm = self.arm
        phi, absolute = arm.urdf.angles(dict(zip(self.names, q)))
        return ([int(arm.base.nearest_node(math.remainder(phi, _TWO_PI)))]
                + [nearest_state(s, a) for s, a in zip(self.segments, absolute)]
                + [int(c.nearest_node(math.remainder(float(v), _TWO_PI))) for c, v in zip(self.wrist, q[-2:])])

    def candidates(self, position, rotation, q, nodes, deadline: float = math.inf, warm: bool = False):
        """The branches' solutions, nearest the current configuration q (states `nodes`) first, each solved when
        asked for; `warm` (a tick): the first from the plane links' angles as they stand."""
        cands = self.branches(position, rotation, q)
        start = self.arm.urdf.angles(dict(zip(self.names, q)))[1][:-1] if warm else None
        for k, (aim, z5, bi, sign) in enumerate(cands):
            yield self.solve_branch(position, rotation, aim, z5, (bi, sign), nodes[1:], deadline,
                                    warm=start if k == 0 else None, now=q)

    def settings(self) -> dict:
        """The record's settings: the FPE's d, the levels, the states of each joint's CML."""
        return {"d": int(self.arm.controller.arm.spec.d), "levels": self.levels, "window": self.window,
                "states": [len(c.node_angles) for c in self.cmls]}

    @property
    def levels(self) -> int:
        return self.plane.levels

    @property
    def window(self) -> int:
        return self.plane.window

    def within_limits(self, q: Sequence[float]) -> bool:
        return all(lo - 1e-9 <= float(v) <= hi + 1e-9 for (lo, hi), v in zip(self._limits, q))
