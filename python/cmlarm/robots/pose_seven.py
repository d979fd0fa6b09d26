"""A full pose on a 7-joint arm of the Franka Panda's family, its redundancy by its last joint
(docs/guide/pose.md): a spherical shoulder (axes 1, 2, 3 meeting at S, axis 2 perpendicular to the others), an
elbow (joint 4), a wrist whose axes 5 and 6 meet at W, perpendicular, and a last joint offset from them.

For each angle of the last joint, tried from the one that leaves the joints before it turned as they are (a roll of
the tool about the last axis is the last joint's alone), then the current one, then outward over ``q7_states``
angles of its range (those that put the wrist point within the elbow's reach; with none, the angle that brings it
nearest the shoulder, between grid angles):

- the wrist point W and the axes z6 and z7 follow from the tool's pose and that angle (the chain's constants);
- the elbow: S, the elbow E and W make a triangle of two fixed sides, a 2-link arm in its plane whose end must be
  at |SW| along SW: **factorized** (:class:`cmlarm.robots.multiscale.MultiscaleFactorizer`: the links' codebooks of
  the triangle's own FPE, coarse to fine), which gives joint 4 and the upper arm's angle to SW;
- (a quick look, the elbow from the coarse level alone, tells which angles admit a configuration; failing at every
  angle, each is looked at again with the fine levels: a near-straight elbow needs them)
- the swivel (the triangle's turn about SW) is where axis 5 is perpendicular to z6: found on a ring of swivel
  angles (FK of the triangle's frame at every angle at once), then by regula falsi;
- the shoulder's three angles, then the wrist's two, follow from the frames as the base's angle follows from a
  target (each the signed angle that turns an axis of the chain at the pose so far to where it must point).

Every candidate is checked within the joints' limits (the Panda's joint 4 in [-3.07, -0.07] and joint 6 in
[-0.02, 3.75] among them), and by the chain's forward kinematics. The first angle of the last joint with an
admissible configuration within the tolerance is taken (the nearest the current one: the least change of the
redundant joint), its configuration that changes the others least.
"""

from __future__ import annotations

import math
import time
from typing import Iterator, List, Optional, Sequence

import numpy as np

from .. import _core
from ..arm.kinematics import rotation_angle
from .multiscale import MultiscaleFactorizer
from .pose_solver import POSE_STRUCTURE_TOL, PoseSolution, _cross, _signed_angle, _unit
from .urdf import _TWO_PI, Chain
from .urdf_arm import _wrap_into

#: Swivel angles the ring of the swivel search holds, and the bracket's steps at most about a sign change.
SWIVEL_STATES, SWIVEL_SEARCH = 72, 30


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def joint_cml(lower: float, upper: float, states: int, d: int, seed: int):
    """A joint's CML over its range: `states` circular codes (the first half of a circle of twice as many, as a
    base with a range has) on a line, its node angles the range's."""
    codes = _core.circular_states(d, 2 * states, seed=seed)[:states]
    return _core.Cml(codes, _core.linear_edges(states), node_angles=np.linspace(lower, upper, states))


class SevenSolver:
    """The pose's split and factorization for a 7-joint chain of the Panda's family (module docstring)."""

    def __init__(self, chain: Chain, states: int = 96, d: int = 512, seed: int = 0, method: str = "resonator",
                 q7_states: int = 97, joint_states: int = 128, levels: int = 3, refine: bool = True):
        self.chain, self.method, self.seed, self.refine = chain, str(method), int(seed), bool(refine)
        moving = chain.movable
        self.names = [j.name for j in moving]
        where = f"urdf: {chain.path}"
        if len(moving) != 7:
            raise ValueError(f"{where}: the chain to '{chain.tip}' has {len(moving)} moving joints; the Panda's family "
                             "has seven")
        for j in moving:
            if j.type == "prismatic":
                raise ValueError(f"{where}: joint '{j.name}' is prismatic; a pose's joints turn")
        self.j = moving
        self._limits = [(j.lower, j.upper) if math.isfinite(j.lower) else (-math.pi, math.pi) for j in moving]
        self._ax = [j.axis for j in moving]
        self._check()
        f0, tip0 = self.frames(np.zeros(7))
        n = self.names
        self.S = f0[n[1]][:3, 3].copy()
        e0, w0 = f0[n[3]][:3, 3], f0[n[5]][:3, 3]
        self.a, self.b = float(np.linalg.norm(e0 - self.S)), float(np.linalg.norm(w0 - e0))
        r3 = f0[n[2]][:3, :3]
        n4 = f0[n[3]][:3, :3] @ self._ax[3]
        e_l = r3.T @ (e0 - self.S) / self.a
        n_l = r3.T @ n4
        self._p_local = np.stack([e_l, n_l, np.cross(e_l, n_l)], axis=1)
        self._c34 = r3.T @ f0[n[3]][:3, :3]  # joint 4's frame in link 3's
        self._a5_l4 = f0[n[3]][:3, :3].T @ (f0[n[4]][:3, :3] @ self._ax[4])  # axis 5 in link 4's frame (q4 = 0)
        self._delta0 = _signed_angle(e0 - self.S, w0 - e0, n4)
        lo4, hi4 = self._limits[3]
        qm = np.zeros(7)
        qm[3] = 0.5 * (lo4 + hi4)
        fm, _ = self.frames(qm)
        em, wm = fm[n[3]][:3, 3], fm[n[5]][:3, 3]
        dm = _signed_angle(em - self.S, wm - em, fm[n[3]][:3, :3] @ self._ax[3])
        self._s4 = 1.0 if math.remainder(dm - self._delta0 - qm[3], _TWO_PI) ** 2 < 1e-12 else -1.0
        self._x7 = np.linalg.inv(f0[n[6]]) @ tip0  # the tool in link 7's frame
        self._o7_inv = np.linalg.inv(self.j[6].origin)
        config = _core.FactorizeConfig()
        config.method = self.method
        self.plane = MultiscaleFactorizer.rings([self.a, self.b], [states, states], d, seed, (self.a + self.b) / 3,
                                                config, levels=levels)
        lo7, hi7 = self._limits[6]
        self._q7_grid = np.linspace(lo7, hi7, int(q7_states))
        self.cmls = [joint_cml(lo, hi, int(joint_states), d, seed + 1 + k) for k, (lo, hi) in enumerate(self._limits)]
        self._d, self._states, self._q7_states = int(d), int(states), int(q7_states)
        self.levels, self.window = self.plane.levels, self.plane.window
        self._a1, self._d2_0 = self._axis(f0, 0), self._axis(f0, 1)  # axes 1 and 2 at the zero pose

    # -- the chain ---------------------------------------------------------------------------------------------
    def frames(self, q: Sequence[float]):
        """({movable joint: its frame before its motion}, the tip's frame) at joint positions q (Chain.frames_at)."""
        return self.chain.frames_at(q)

    def fk(self, q: Sequence[float]) -> np.ndarray:
        return self.frames(q)[1]

    def _axis(self, f: dict, k: int) -> np.ndarray:
        return f[self.names[k]][:3, :3] @ self._ax[k]

    def _check(self) -> None:
        """Refuses, naming the joint, a chain not of the family at the zero pose and at random poses."""
        where = f"urdf: {self.chain.path}"
        rng = np.random.default_rng(0)
        for trial in range(8):
            q = np.zeros(7) if trial == 0 else np.array([rng.uniform(lo, hi) for lo, hi in self._limits])
            f, _ = self.frames(q)
            pts = [f[n][:3, 3] for n in self.names]
            axes = [self._axis(f, k) for k in range(7)]
            s, w = pts[1], pts[5]
            for k, centre, what in ((0, s, "the shoulder"), (2, s, "the shoulder"), (4, w, "the wrist")):
                off = float(np.linalg.norm(np.cross(centre - pts[k], axes[k])))
                if off > 1e-6:
                    raise ValueError(f"{where}: joint '{self.names[k]}''s axis passes {off:.3g} m from {what}'s point "
                                     f"(joint '{self.names[1 if k < 4 else 5]}''s origin); the Panda's family has its axes "
                                     "meet there")
            for k, l in ((0, 1), (1, 2), (4, 5)):
                c = abs(float(axes[k] @ axes[l]))
                if c > POSE_STRUCTURE_TOL:
                    raise ValueError(f"{where}: joints '{self.names[k]}' and '{self.names[l]}' turn about axes at cosine "
                                     f"{c:.3g}; the Panda's family has them perpendicular")

    # -- states ------------------------------------------------------------------------------------------------
    def nodes_of(self, q: Sequence[float]) -> List[int]:
        out = []
        for (lo, hi), c, v in zip(self._limits, self.cmls, q):
            m = len(c.node_angles)
            out.append(int(min(max(round((float(v) - lo) / (hi - lo) * (m - 1)), 0), m - 1)))
        return out

    def within_limits(self, q: Sequence[float]) -> bool:
        return all(lo - 1e-9 <= float(v) <= hi + 1e-9 for (lo, hi), v in zip(self._limits, q))

    def settings(self) -> dict:
        return {"d": self._d, "levels": self.levels, "window": self.window, "elbow_states": self._states,
                "q7_states": self._q7_states, "states": [len(c.node_angles) for c in self.cmls]}

    # -- solving ---------------------------------------------------------------------------------------------
    def candidates(self, position, rotation, q, nodes, deadline: float = math.inf,
                   warm: bool = False) -> Iterator[PoseSolution]:
        """For each angle of the last joint, from the current one outward: the configuration that changes the
        others least among those within the limits (or, with none, the nearest pose found)."""
        p, r = np.asarray(position, float), np.asarray(rotation, float)
        q = np.asarray(q, float)
        t = np.eye(4)
        t[:3, :3], t[:3, 3] = r, p
        t7 = t @ np.linalg.inv(self._x7)  # link 7's frame
        keep = self._q7_keep(t7, q)
        order = self._q7_order(t7, keep, float(q[6]))
        found = False
        for quick in (True, False):  # a quick look at each angle first; failing everywhere, a fine one
            cur = self._elbow_now(q)
            for q7 in order:
                if time.perf_counter() > deadline:  # the budget spent: the arm as it stands, the deadline said
                    yield self._nearest(p, r, q, "the deadline came before an angle of the last joint gave an "
                                                 "admissible configuration", late=True)
                    return
                m7 = np.eye(4)
                m7[:3, :3] = _rot(self._ax[6], -q7)
                tb7 = t7 @ m7  # joint 7's frame before its motion
                t6 = tb7 @ self._o7_inv  # link 6's: its origin the wrist point
                w, z6, z7 = t6[:3, 3], t6[:3, :3] @ self._ax[5], tb7[:3, :3] @ self._ax[6]
                best = self._best(self._at(p, r, q, q7, w, z6, z7, cur, deadline, quick=quick), q)
                if best is not None:
                    cur = best.elbow  # the next angle's elbow starts from this one's
                if best is not None and best.within_limits and quick:  # an admissible shape: solved finely
                    best = self._best(self._at(p, r, q, q7, w, z6, z7, best.elbow, deadline), q) or best
                if best is not None and best.within_limits:
                    found = True
                    yield best
            if found:
                return
        yield self._nearest(p, r, q, "for no angle of the last joint is the wrist point within the elbow's reach"
                            if not order else "every configuration found puts a joint outside its limits")

    def _q7_order(self, t7: np.ndarray, keep: float, now: float) -> List[float]:
        """The last joint's angles to try: `keep`, `now`, then the grid's outward from `keep`, each only if it puts
        the wrist point within the elbow's reach (the distance |SW| over the grid, at every angle at once); a reach
        that only a sliver of angles between two grid angles gives (a near-straight elbow) adds the angle nearest
        the shoulder, closed in on by a golden-section search."""
        lo, hi = self._limits[6]
        grid = np.concatenate([[keep, now], self._q7_grid])
        dist = self._wrist_distance(t7, grid)
        ok = (dist >= abs(self.a - self.b)) & (dist <= self.a + self.b)
        order = [float(grid[0])] if ok[0] else []
        order += [float(grid[1])] if ok[1] and grid[1] != grid[0] else []
        rest = np.flatnonzero(ok[2:]) + 2
        order += [float(grid[k]) for k in sorted(rest, key=lambda k: abs(grid[k] - keep))]
        if not rest.size:  # the nearest the wrist point comes to the shoulder, between grid angles
            k = int(np.argmin(dist[2:])) + 2
            step = float(self._q7_grid[1] - self._q7_grid[0])
            a, b = max(lo, grid[k] - step), min(hi, grid[k] + step)
            g = (math.sqrt(5) - 1) / 2
            for _ in range(60):
                c, d = b - g * (b - a), a + g * (b - a)
                if self._wrist_distance(t7, np.array([c]))[0] < self._wrist_distance(t7, np.array([d]))[0]:
                    b = d
                else:
                    a = c
            best = 0.5 * (a + b)
            if self._wrist_distance(t7, np.array([best]))[0] <= self.a + self.b + 1e-12:
                order.append(best)
        return order

    def _wrist_distance(self, t7: np.ndarray, q7s: np.ndarray) -> np.ndarray:
        """|SW| for each angle of the last joint (the wrist point W of the tool's link-7 frame t7)."""
        out = np.empty(len(q7s))
        for k, q7 in enumerate(q7s):
            m = _rot(self._ax[6], -float(q7))
            tb7_r, tb7_p = t7[:3, :3] @ m, t7[:3, 3]
            out[k] = np.linalg.norm(tb7_p + tb7_r @ self._o7_inv[:3, 3] - self.S)
        return out

    def _q7_keep(self, t7: np.ndarray, q: np.ndarray) -> float:
        """The last joint's angle that leaves the joints before it turned as they are, as near as it can: the tool's
        turn about the last axis taken by the last joint (a tick's roll of the tool moves it alone)."""
        lo, hi = self._limits[6]
        before = self.frames(q)[0][self.names[6]][:3, :3]  # joint 7's frame before its motion, where the arm stands
        m = t7[:3, :3].T @ before  # = Rot(a7, -q7) for the angle that keeps it
        a = self._ax[6]
        x = _unit(_cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0]))
        return _wrap_into(math.remainder(-_signed_angle(x, m @ x, a), _TWO_PI), lo, hi)

    @staticmethod
    def _best(sols, q) -> Optional[PoseSolution]:
        best = None
        for s in sols:
            if best is None or _less(s, best, q):
                best = s
        return best

    def _elbow_now(self, q: np.ndarray):
        """The elbow triangle's link angles (SE, EW) to SW at q: the factorization's warm start."""
        f, _ = self.frames(q)
        e, w = f[self.names[3]][:3, 3], f[self.names[5]][:3, 3]
        sw = w - self.S
        n4 = self._axis(f, 3)
        return np.array([_signed_angle(sw, e - self.S, n4), _signed_angle(sw, w - e, n4)])

    def _at(self, p, r, q, q7: float, w, z6, z7, warm, deadline, quick: bool = False) -> List[PoseSolution]:
        """Every configuration with the last joint at q7 (the swivel's roots, both shoulder branches, the elbow and
        its mirror), each checked by forward kinematics; `quick`: the elbow from the coarse level alone (or the
        warm angles), no refinement: a look at which shapes the limits admit."""
        sw = w - self.S
        dist = float(np.linalg.norm(sw))
        if not abs(self.a - self.b) - 1e-12 <= dist <= self.a + self.b + 1e-12 or dist < 1e-9:
            return []
        dist = min(max(dist, abs(self.a - self.b)), self.a + self.b)
        angles, levels, sims, its, late = self.plane.factorize([dist, 0.0], [0, 0], deadline, warm,
                                                               fine=0 if quick else None)
        factorized = self.plane.miss([dist, 0.0], angles)
        if self.refine and not late and not quick:
            angles = self.plane.polish([dist, 0.0], angles)
        out = []
        lo4, hi4 = self._limits[3]
        for sign in (1.0, -1.0):  # the triangle and its mirror image across SW
            b1, b2 = sign * angles[0], sign * angles[1]
            q4 = math.remainder((math.remainder(b2 - b1, _TWO_PI) - self._delta0) / self._s4, _TWO_PI)
            q4 = _wrap_into(q4, lo4, hi4)
            if not lo4 - 1e-9 <= q4 <= hi4 + 1e-9:
                continue
            for psi in self._swivels(sw / dist, b1, q4, z6):
                for sol in self._shoulder_and_wrist(p, r, q, q4, q7, sw / dist, b1, psi, z6, z7):
                    sol.levels, sol.similarities, sol.iterations = levels, sims, its
                    sol.factorized_error, sol.deadline_hit = factorized, late
                    sol.elbow = np.array([b1, b2]) * sign
                    out.append(sol)
        return out

    def _frame3(self, w_hat: np.ndarray, b1: float, psi: np.ndarray) -> np.ndarray:
        """(K, 3, 3): link 3's rotation at swivel angles psi (the triangle turned about SW)."""
        p1 = _unit(_cross(w_hat, [1.0, 0.0, 0.0] if abs(w_hat[0]) < 0.9 else [0.0, 1.0, 0.0]))
        p2 = _cross(w_hat, p1)
        c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
        n = c * p1 + s * p2
        n_w = c * _cross(p1, w_hat) + s * _cross(p2, w_hat)  # n x w
        e = math.cos(b1) * w_hat + math.sin(b1) * n_w
        e_n = math.cos(b1) * -n_w + math.sin(b1) * w_hat  # e x n = cos b1 (w x n) + sin b1 ((n x w) x n)
        pw = np.stack([e, n, e_n], axis=2)
        return pw @ self._p_local.T

    def _swivels(self, w_hat, b1: float, q4: float, z6) -> List[float]:
        """The swivel angles where axis 5 is perpendicular to z6: sign changes on the ring, each then closed in on
        by regula falsi (forward kinematics of the triangle's frame only)."""
        c = self._c34 @ _rot(self._ax[3], q4) @ self._a5_l4

        def g(psi):
            return (self._frame3(w_hat, b1, np.atleast_1d(psi)) @ c) @ z6

        grid = np.linspace(0.0, _TWO_PI, SWIVEL_STATES, endpoint=False)
        v = g(grid)
        roots = []
        for k in np.flatnonzero(np.sign(v) != np.sign(np.roll(v, -1))):
            lo, hi = float(grid[k]), float(grid[k]) + _TWO_PI / SWIVEL_STATES
            glo, ghi = float(v[k]), float(v[(k + 1) % len(v)])
            side = 0
            for _ in range(SWIVEL_SEARCH):  # regula falsi (the Illinois rule): the bracket shrinks to the root
                mid = (lo * ghi - hi * glo) / (ghi - glo) if ghi != glo else 0.5 * (lo + hi)
                gm = float(g(mid)[0])
                if abs(gm) < 1e-14 or hi - lo < 1e-13:
                    break
                if (gm > 0) == (glo > 0):
                    lo, glo = mid, gm
                    if side == -1:
                        ghi /= 2
                    side = -1
                else:
                    hi, ghi = mid, gm
                    if side == 1:
                        glo /= 2
                    side = 1
            roots.append(mid)
        return roots

    def _shoulder_and_wrist(self, p, r, q_now, q4, q7, w_hat, b1, psi, z6, z7) -> List[PoseSolution]:
        """The shoulder's three angles (both branches) and the wrist's two at one swivel angle."""
        r3 = self._frame3(w_hat, b1, np.array([psi]))[0]
        u = r3 @ self._ax[2]  # axis 3
        n4 = r3 @ self._c34 @ self._ax[3]
        a1, d2_0 = self._a1, self._d2_0
        d2 = _cross(a1, u)
        if np.linalg.norm(d2) < 1e-9:  # the shoulder's singularity: axis 2 kept where it points now
            d2 = self._axis(self.frames(q_now)[0], 1)
        d2 = _unit(d2)
        out = []
        for side in (1.0, -1.0):
            q = np.zeros(7)
            q[3], q[6] = q4, q7
            q[0] = _signed_angle(d2_0, side * d2, a1)
            f, _ = self.frames(q)
            q[1] = _signed_angle(self._axis(f, 2), u, side * d2)
            f, _ = self.frames(q)
            q[2] = _signed_angle(self._axis(f, 3), n4, u)
            f, _ = self.frames(q)
            a5 = self._axis(f, 4)
            q[4] = _signed_angle(self._axis(f, 5), z6, a5)
            f, _ = self.frames(q)
            q[5] = _signed_angle(self._axis(f, 6), z7, z6)
            for i, (lo, hi) in enumerate(self._limits):
                q[i] = _wrap_into(math.remainder(float(q[i]), _TWO_PI), lo, hi)
            tip = self.fk(q)
            out.append(PoseSolution(q, float(np.linalg.norm(tip[:3, 3] - p)), rotation_angle(tip[:3, :3], r),
                                    {"q7": round(float(q7), 6), "shoulder": int(side), "swivel": round(float(psi), 6)},
                                    self.within_limits(q), [], [], 0, math.nan, True))
        return out

    def _nearest(self, p, r, q, why: str, late: bool = False) -> PoseSolution:
        """No admissible configuration found: the arm as it stands, the pose out of reach, saying why."""
        tip = self.fk(q)
        err = float(np.linalg.norm(tip[:3, 3] - p))
        return PoseSolution(np.array(q, float), err, rotation_angle(tip[:3, :3], r),
                            {"q7": float(q[6]), "shoulder": 0, "swivel": 0.0}, self.within_limits(q), [], [], 0, err,
                            late, late, why=why)


def _less(a: PoseSolution, b: PoseSolution, q: np.ndarray) -> bool:
    """Within the limits first, then the pose nearer (to 1e-6 of its errors), then the least change."""
    if a.within_limits != b.within_limits:
        return a.within_limits
    ea, eb = a.position_error + a.orientation_error, b.position_error + b.orientation_error
    if abs(ea - eb) > 1e-6:
        return ea < eb
    return float(np.max(np.abs(a.q - q))) < float(np.max(np.abs(b.q - q)))
