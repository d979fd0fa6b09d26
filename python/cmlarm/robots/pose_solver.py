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
two plane links' sum); the record keeps the error before it. No Jacobian and no closed-form solution is used.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, List, Sequence, Tuple

import numpy as np

from .. import _core
from ..arm.kinematics import rotation_angle
from ..arm.rotating_base import aims
from .urdf import _TWO_PI, Chain
from .urdf_arm import _wrap_into

#: Axes within this (the sine of their angle, or their distance over the arm's reach) are parallel, perpendicular
#: or meeting, in the structure check.
POSE_STRUCTURE_TOL = 1e-6

#: The refinement's trials at most (each a move of every plane angle by +-step).
POLISH_MOVES = 200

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
    branch: Tuple[int, int]
    within_limits: bool
    levels: List[List[float]]
    similarities: List[float]
    iterations: int
    factorized_error: float
    reachable: bool
    deadline_hit: bool = False


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _signed_angle(a: np.ndarray, b: np.ndarray, axis: np.ndarray) -> float:
    """The angle that turns a to b about the unit axis (both taken perpendicular to it)."""
    a = a - (a @ axis) * axis
    b = b - (b @ axis) * axis
    return math.atan2(float(np.cross(a, b) @ axis), float(a @ b))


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

    def __init__(self, chain: Chain, arm, levels: int = 3, window: int = 8, refine: bool = True):
        self.chain, self.arm = chain, arm
        self.levels, self.window, self.refine = int(levels), int(window), bool(refine)
        self.recentre = 3  #: window moves per level, for a decoding at its edge
        self.span = 1.5  #: a window's half width, in the level before's steps
        self.zoom = 2.0  #: a fine level's bandwidth over its window's half width (the longer link's)
        self.accept = 0.25  #: a fine level's threshold: the similarity at this share of its chord
        self.fine_d = 256  #: the fine levels' dimension (their codebooks hold 17 states; None: the arm's)
        #: the coarse and the fine factorizations' initializations per round (the fine start at their window's
        #: middle, the level before's decoding), and their iterations at most
        self.parallel, self.fine_parallel, self.iterations = 16, 4, 20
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
        self._encoder, self._books = plane_arm.encoder, plane_arm.codebooks
        self._node_angles = [np.asarray(plane_arm.cml(k).node_angles) for k in range(len(self.segments) - 1)]
        spec = plane_arm.spec
        self._d, self._seed = spec.d, spec.seed
        self._fconfig = arm.controller.factorize_config
        inner = [s.length for s in self.segments[:-1]]
        self._annulus = (max(0.0, 2 * max(inner) - sum(inner)), sum(inner))
        self._coarse = None
        self._levels: Dict[int, tuple] = {}
        o, u, v = arm._plane_frame(0.0)  # z5 at the zero pose, in the plane's (u, v): the plane joints' sum turns it
        a5 = axes[self.w5.name][0][0]
        self._alpha0 = math.atan2(float(a5 @ v), float(a5 @ u))
        self._limits = [(chain.joint(n).lower, chain.joint(n).upper) for n in self.names]
        self._joints = []  # each joint with its axis's cross-product matrix K and K^2 (Rodrigues), None if fixed
        for j in chain.joints:
            a = j.axis
            k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
            self._joints.append((j, (k, k @ k) if j.movable else None))

    # -- forward kinematics (the chain's own, from its URDF) --------------------------------------------------
    def frames(self, q: Sequence[float]):
        """({movable joint: its frame (4, 4) before its motion}, the tip's frame) at joint positions q (the
        movable joints in order): the chain's forward kinematics for one pose (Chain.transforms' for many)."""
        t, out, k = np.eye(4), {}, 0
        for j, kk in self._joints:
            t = t @ j.origin
            if kk is not None:
                out[j.name] = t
                x = float(q[k])
                k += 1
                m = np.eye(4)
                m[:3, :3] += math.sin(x) * kk[0] + (1.0 - math.cos(x)) * kk[1]
                t = t @ m
        return out, t

    def fk(self, q: Sequence[float]) -> np.ndarray:
        """(4, 4): the tip's pose at joint positions q (the movable joints in order)."""
        return self.frames(q)[1]

    def axis(self, frames: dict, name: str) -> np.ndarray:
        """A joint's axis in the root's frame, from :meth:`frames`."""
        return frames[name][:3, :3] @ self.chain.joint(name).axis

    # -- the factorizations -------------------------------------------------------------------------------------
    def _config(self, encoder, chord: float, coarse: bool) -> _core.FactorizeConfig:
        """A level's settings: the arm's, the threshold the similarity at the level's chord (the largest miss its
        states leave) down to that at twice it, one round of initializations per threshold (two at the coarse)."""
        cfg = _core.FactorizeConfig(**{k: v for k, v in self._fconfig.to_dict().items() if k != "deadline"})
        top = float(encoder.kernel(np.array([chord, 0.0])))
        cfg.threshold_floor = 1e-3
        cfg.threshold = top
        cfg.threshold_floor = max(1e-3, min(top, float(encoder.kernel(np.array([2.0 * chord, 0.0])))))
        cfg.threshold_step = max(1e-9, (top - cfg.threshold_floor) / 2.0)
        cfg.parallel = cfg.max_inits = self.parallel if coarse else self.fine_parallel
        cfg.budget = 2 * cfg.parallel
        cfg.max_iterations = self.iterations
        return cfg

    def _level(self, level: int, bandwidth: float, chord: float):
        """A fine level's encoder and settings (kept: they depend on the arm and the level only)."""
        got = self._levels.get(level)
        if got is None:
            enc = _core.Encoder(self.fine_d or self._d, 2, self._seed, bandwidth)
            got = self._levels[level] = (enc, self._config(enc, chord, False))
        return got

    def factorize_plane(self, point, current: Sequence[int], deadline: float = math.inf, warm=None):
        """The absolute angles of the plane links before the last whose vectors sum to `point` (the chain's 2D
        frame): (angles, their decodings per level, the similarities, the iterations, deadline reached). `warm`
        (a tick's: the angles as they stand) replaces the coarse level when their links end within its chord of
        the point (the fine levels' windows then move from them)."""
        k_f = len(self.segments) - 1
        segs = self.segments[:k_f]
        steps = np.array([(_TWO_PI / s.states) if s.ring else s.span / (s.states - 1) for s in segs])
        lengths = np.array([s.length for s in segs])
        point = np.asarray(point, float)[None, :]
        if self._coarse is None:
            chord = float(np.sum(lengths * steps)) / 2.0
            self._coarse = (_core.Codebooks([self._books.book(k) for k in range(k_f)]),
                            self._config(self._encoder, chord, True))
        books, cfg = self._coarse
        chord = float(np.sum(lengths * steps)) / 2.0
        if warm is not None and math.hypot(float(lengths @ np.cos(warm)) - point[0, 0],
                                           float(lengths @ np.sin(warm)) - point[0, 1]) <= chord:
            angles = np.asarray(warm, float)
            levels, sims, its = [angles.tolist()], [None], 0  # no coarse factorization: no similarity (JSON null)
        else:
            res = _core.factorize(books, self._encoder.encode(point)[0], cfg, list(current[:k_f]))
            angles = np.array([self._node_angles[k][i] for k, i in enumerate(res.indices)])
            levels, sims, its = [angles.tolist()], [float(res.similarity)], int(res.iterations)
        w = self.window
        offsets = np.arange(-w, w + 1) / w
        for level in range(self.levels):
            span = steps * self.span  # the window: +-span steps of the level before, in 2w steps
            enc, cfg = self._level(level, float(np.max(lengths * span)) * self.zoom,
                                   float(np.sum(lengths * span)) / (2.0 * w) * self.accept)
            p = enc.encode(point)[0]
            for _ in range(self.recentre + 1):
                if time.perf_counter() > deadline:
                    return angles, levels, sims, its, True
                cands = [angles[k] + span[k] * offsets for k in range(k_f)]
                cb = _core.Codebooks([enc.encode(lengths[k] * np.stack([np.cos(a), np.sin(a)], 1))
                                      for k, a in enumerate(cands)])
                res = _core.factorize(cb, p, cfg, [w] * k_f)
                angles = np.array([cands[k][i] for k, i in enumerate(res.indices)])
                its += int(res.iterations)
                if all(0 < i < 2 * w for i in res.indices):
                    break
            levels.append(angles.tolist())
            sims.append(float(res.similarity))
            steps = span / w
        return angles, levels, sims, its, False

    def polish(self, point, angles: np.ndarray, step: float) -> np.ndarray:
        """The refinement by forward kinematics alone: a pattern search over the plane links' angles (moves of
        +-step in one angle, or in two at once, the same way or opposite ways: a near-straight elbow's valley
        runs along those; all tried at once, the one that lowers the miss most taken, the step grown by half
        after a move and halved when none helps), for at most POLISH_MOVES trials, until the miss is below 1e-9
        of the reach or the step below 1e-13 rad."""
        lengths = np.array([s.length for s in self.segments[: len(angles)]])
        target = np.asarray(point, float)
        n = len(lengths)
        eye = np.eye(n)
        moves = [eye[k] for k in range(n)] + [eye[k] + sign * eye[l] for k in range(n) for l in range(k + 1, n)
                                              for sign in (1.0, -1.0)]
        moves = np.array([m for v in moves for m in (v, -v)])

        def misses(a):  # forward kinematics of the plane links (rows of angles): the sum of their vectors
            return np.hypot(np.cos(a) @ lengths - target[0], np.sin(a) @ lengths - target[1])

        a = np.array(angles, float)
        best, floor = float(misses(a[None, :])[0]), 1e-9 * float(lengths.sum())
        for _ in range(POLISH_MOVES):
            if step < 1e-13 or best <= floor:
                break
            trial = a + step * moves
            e = misses(trial)
            k = int(np.argmin(e))
            if e[k] < best:
                a, best = trial[k], float(e[k])
                step *= 1.5
            else:
                step /= 2
        return a

    # -- a pose's branches ----------------------------------------------------------------------------------------
    def branches(self, position, rotation, current_q: Sequence[float]) -> List[Tuple[object, float, int]]:
        """The (aim, wrist sign) branches of a pose, the nearest to the current configuration first: the base's
        plane nearest the current base angle, the wrist's sign that keeps z5 nearest where it points now."""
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
        return [(aim, sign * z5, bi) for _, bi, aim, sign, z5 in out]

    def solve_branch(self, position, rotation, aim, z5: np.ndarray, branch: Tuple[int, int],
                     current_nodes: Sequence[int], deadline: float = math.inf, warm=None) -> PoseSolution:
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
        angles, levels, sims, its, late = self.factorize_plane(pt, current_nodes, deadline, warm)
        if reachable:  # the wrist's angles turn the tip exactly: it misses the pose by the wrist centre's miss
            lengths = np.array([s.length for s in self.segments[:-1]])
            factorized = math.hypot(float(lengths @ np.cos(angles)) - pt[0], float(lengths @ np.sin(angles)) - pt[1])
        if self.refine and not late:
            step = (_TWO_PI / self.segments[0].states) / self.window ** self.levels
            angles = self.polish(pt, angles, step)
        q = self._wrist(phi, angles, theta, z6, r)
        tip = self.fk(q)
        if not reachable:
            factorized = float(np.linalg.norm(tip[:3, 3] - p))
        return PoseSolution(q, float(np.linalg.norm(tip[:3, 3] - p)), rotation_angle(tip[:3, :3], r), branch,
                            self.within_limits(q), levels, sims, its, factorized, reachable, late)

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

    def within_limits(self, q: Sequence[float]) -> bool:
        return all(lo - 1e-9 <= float(v) <= hi + 1e-9 for (lo, hi), v in zip(self._limits, q))
