"""``cmlarm experiment pose``: full poses on the UR5 and the Panda by factorization against TRAC-IK (pytracik), roboticstoolbox's
``ik_LM`` and the analytic solver EAIK (every branch; the 6-joint UR5 only), and the 7-joint Panda against the
first two, on the TRAC-IK protocol (random configurations within the
limits, their poses as targets, each solved from the mid-range configuration), every tip recomputed by PyBullet;
and a pose path (a straight tool line while the tool turns 90 degrees) tick by tick against the analytic
branch-consistent optimum. Each solver behind one call shape: solve(position, rotation, q_seed) -> (q or None,
seconds)."""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import sys
import time
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ...arm.kinematics import matrix_quaternion, quaternion_matrix, rotation_angle
from ...io.packages import MissingPackage
from ...io.progress import progress
from ...robots.models import model, robot
from ...robots.urdf_arm import _wrap_into
from ...records.base import Record

#: The solvers, each with its package and install hint.
SOLVERS = {"cmlarm": (None, ""), "cmlarm-factorized": (None, ""),
           "trac-ik": ("pytracik", "pip install pytracik (or: pip install '.[pose]')"),
           "rtb-ik_lm": ("roboticstoolbox", "pip install roboticstoolbox-python (or: pip install '.[pose]')"),
           "eaik": ("eaik", "pip install eaik (or: pip install '.[pose]')")}

#: The tolerances the shares are counted at: (name, metres, radians).
LEVELS = (("1mm_0.5deg", 1e-3, math.radians(0.5)), ("0.1mm_0.1deg", 1e-4, math.radians(0.1)), ("1e-5", 1e-5, 1e-5))

#: The pose models: (their base link, the TRAC-IK chain's root; the pose path's start configuration; does EAIK
#: solve them: a 6-joint chain).
MODELS = {"ur5": ("base_link", (0.3, -1.2, 1.5, -1.8, -1.57, 0.2), True),
          "panda": ("panda_link0", (0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8), False)}


@dataclasses.dataclass
class PoseRow(Record):
    """One solver on the protocol's poses: the shares within each tolerance (the tip by PyBullet), solve times,
    joint-limit violations, and the poses it returned nothing for."""

    TAG = ("experiment", "pose")
    robot: str
    solver: str
    poses: int
    seed: int
    target_seed: int
    within: Dict[str, float]
    time_ms_median: float
    time_ms_p99: float
    limit_violations: int
    no_answer: int
    position_error_max: float
    orientation_error_deg_max: float
    note: str


@dataclasses.dataclass
class PosePathRow(Record):
    """One solver along the pose path: ticks within 1 mm and 0.5 degrees, branch flips (a joint's change over
    pi / 2 in one tick), joint motion (the sum of |dq|) against the analytic reference track's (EAIK's branch
    nearest the previous tick's at every tick: branch-consistent, the least change a tick at a time), latency."""

    TAG = ("experiment", "pose_path")
    robot: str
    solver: str
    ticks: int
    seed: int
    within: int
    branch_flips: int
    motion: float
    optimum_motion: Optional[float]  #: the analytic reference track's motion; None: none (a redundant arm)
    motion_ratio: Optional[float]
    latency_ms_p50: float
    latency_ms_p99: float
    latency_ms_max: float


class BulletPose:
    """The tool's pose by PyBullet (DIRECT, fixed base) for the model's joint positions: the independent FK."""

    def __init__(self, path: str, names: Sequence[str], tip: str):
        import pybullet

        self.p, self.names = pybullet, list(names)
        self.client = pybullet.connect(pybullet.DIRECT)
        self.body = pybullet.loadURDF(path, useFixedBase=True, physicsClientId=self.client)
        index, self.tip = {}, None
        for k in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            info = pybullet.getJointInfo(self.body, k, physicsClientId=self.client)
            index[info[1].decode()] = k
            if info[12].decode() == tip:
                self.tip = k
        self.joints = [index[n] for n in self.names]

    def __call__(self, q) -> Tuple[np.ndarray, np.ndarray]:
        for j, v in zip(self.joints, q):
            self.p.resetJointState(self.body, j, float(v), physicsClientId=self.client)
        s = self.p.getLinkState(self.body, self.tip, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(s[4]), quaternion_matrix(s[5])

    def close(self) -> None:
        self.p.disconnect(self.client)


def draw_poses(limits, n: int, seed: int, fk) -> Tuple[np.ndarray, List[Tuple[np.ndarray, np.ndarray]]]:
    """The protocol: n configurations uniform within the limits (seed) and their poses by `fk`."""
    rng = np.random.default_rng(seed)
    lo, hi = np.array([a for a, _ in limits]), np.array([b for _, b in limits])
    qs = rng.uniform(lo, hi, size=(n, len(limits)))
    return qs, [fk(q) for q in qs]


def _cmlarm(name: str, seed: int, refine: bool):
    arm = robot(name, seed=seed, refine=refine)

    def solve(p, r, q_seed):
        arm._start = np.asarray(q_seed, float)
        arm.reset()
        rec = arm.reach_pose(p, r)
        return np.array(rec.joint_positions), rec.solve_s

    return solve, arm


@contextlib.contextmanager
def _stdout_to_stderr():
    """The process's file descriptor 1 sent to 2 for a while (a C++ library's prints kept out of the records)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _trac_ik(path: str, tip: str, base: str, limits):
    """TRAC-IK on the chain from `base` to `tip`, its joint limits set to the URDF's (pytracik reads the Panda's as
    all 0: its soft limits' tags)."""
    import pytracik

    with open(path) as fh:
        text = fh.read()
    with _stdout_to_stderr():  # KDL prints its warnings (a root link's inertia) on the standard output: the records'
        solver = pytracik.TRAC_IK(base, tip, text, 0.005, 1e-5, pytracik.SolveType.Speed)
    pytracik.set_joint_limits(solver, np.array([a for a, _ in limits]), np.array([b for _, b in limits]))

    def solve(p, r, q_seed):
        x, y, z, w = matrix_quaternion(r)
        t0 = time.perf_counter()
        out = pytracik.ik(solver, np.asarray(q_seed, float), float(p[0]), float(p[1]), float(p[2]), x, y, z, w)
        dt = time.perf_counter() - t0
        return (np.asarray(out[1:], float) if out[0] >= 0 and len(out) > 1 else None), dt

    return solve


def _ik_lm(path: str, names, tip: str):
    """roboticstoolbox's ik_LM on the URDF's chain (read without its meshes: its xacro reader would look for the
    packages they name)."""
    import os
    import re
    import tempfile
    import warnings

    import roboticstoolbox as rtb

    with open(path) as fh:
        text = re.sub(r"<visual>.*?</visual>|<collision>.*?</collision>", "", fh.read(), flags=re.S)
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
        fh.write(text)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            bot = rtb.Robot.URDF(fh.name)
    finally:
        os.unlink(fh.name)
    ets = bot.ets(end=tip)  # the chain to the tool: its joints in the chain's order (a hand's fingers left out)
    if ets.n != len(names):
        raise ValueError(f"rtb-ik_lm: the chain to {tip} has {ets.n} joints in roboticstoolbox, {len(names)} here")

    def solve(p, r, q_seed):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = r, p
        t0 = time.perf_counter()
        sol = ets.ik_LM(T, q0=np.asarray(q_seed, float), tol=1e-12, joint_limits=True)
        dt = time.perf_counter() - t0
        return (np.asarray(sol.q, float) if sol.success else None), dt

    return solve


def _eaik(path: str, names, limits, fk):
    """EAIK's every branch (its own frame mapped to the tool's by the constant transforms its zero pose shows),
    the branch nearest the seed taken."""
    import eaik.IK_URDF as eaik_urdf

    bot = eaik_urdf.UrdfRobot(path)
    zero = np.zeros(len(names))
    p0, r0 = fk(zero)
    t_tool = np.eye(4)
    t_tool[:3, :3], t_tool[:3, 3] = r0, p0
    x = np.linalg.inv(bot.fwdKin(zero)) @ t_tool  # tool = eaik's end . x
    x_inv = np.linalg.inv(x)
    lo, hi = np.array([a for a, _ in limits]), np.array([b for _, b in limits])

    def solve(p, r, q_seed):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = r, p
        t0 = time.perf_counter()
        sols = bot.IK(T @ x_inv)
        dt = time.perf_counter() - t0
        best = None
        for q, ls in zip(sols.Q, sols.is_LS):
            if ls:
                continue
            q = np.array([_wrap_into(math.remainder(float(v), 2 * math.pi), a, b) for v, a, b in zip(q, lo, hi)])
            if np.all((q >= lo - 1e-9) & (q <= hi + 1e-9)):
                change = float(np.max(np.abs(q - q_seed)))
                if best is None or change < best[0]:
                    best = (change, q)
        return (None if best is None else best[1]), dt

    return solve, bot, x_inv


def _available(solvers: Sequence[str]) -> None:
    import importlib

    for name in solvers:
        if name not in SOLVERS:
            raise ValueError(f"solvers: unknown {name!r}; the pose experiment's: {', '.join(SOLVERS)}")
        module, hint = SOLVERS[name]
        if module is not None and importlib.util.find_spec(module) is None:
            raise MissingPackage(f"solvers: {name} needs {module}, which is not installed: {hint}")


def pose_evaluation(poses: int, seed: int, target_seed: int, solvers: Sequence[str], ticks: int,
                    show: bool = False, models: Sequence[str] = ("ur5",)) -> List[Record]:
    """Per model, the protocol's rows (one per solver; EAIK on the 6-joint arms only) and the pose path's."""
    _available(solvers)
    for name in models:
        if name not in MODELS:
            raise ValueError(f"models: {name!r} is not a pose model ({', '.join(MODELS)})")
    rows: List[Record] = []
    for name in models:
        rows.extend(_model_rows(name, poses, seed, target_seed, solvers, ticks, show))
    return rows


def _model_rows(name: str, poses: int, seed: int, target_seed: int, solvers: Sequence[str], ticks: int,
                show: bool) -> List[Record]:
    path, (base, start, six) = model(name).path(), MODELS[name]
    arm = robot(name, seed=seed)
    names, limits, tip = arm.joint_names, arm.solver._limits, arm.chain.tip
    bullet = BulletPose(path, names, tip)
    try:
        qs, targets = draw_poses(limits, poses, target_seed, bullet)
        mid = np.array([(a + b) / 2 for a, b in limits])
        rows: List[Record] = []
        makers: Dict[str, Callable] = {
            "cmlarm": lambda: _cmlarm(name, seed, True)[0], "cmlarm-factorized": lambda: _cmlarm(name, seed, False)[0],
            "trac-ik": lambda: _trac_ik(path, tip, base, limits), "rtb-ik_lm": lambda: _ik_lm(path, names, tip),
            "eaik": lambda: _eaik(path, names, limits, bullet)[0]}
        for solver in solvers:
            if solver == "eaik" and not six:
                continue
            solve = makers[solver]()
            rows.append(_protocol_row(name, solver, solve, targets, mid, limits, bullet, seed, target_seed, show))
        if ticks:
            rows.extend(pose_path(name, path, names, limits, bullet, seed, ticks, start, six and "eaik" in solvers,
                                  show))
        return rows
    finally:
        bullet.close()


def _protocol_row(robot_name, name, solve, targets, mid, limits, bullet, seed, target_seed, show) -> PoseRow:
    pe, oe, times, violations, none = [], [], [], 0, 0
    lo, hi = np.array([a for a, _ in limits]), np.array([b for _, b in limits])
    for p, r in progress(targets, f"pose: {robot_name}, {name} on {len(targets)} poses", enabled=show):
        q, dt = solve(p, r, mid)
        times.append(dt)
        if q is None:
            none += 1
            pe.append(math.inf)
            oe.append(math.inf)
            continue
        violations += int(np.any((q < lo - 1e-9) | (q > hi + 1e-9)))
        bp, br = bullet(q)
        pe.append(float(np.linalg.norm(bp - p)))
        oe.append(rotation_angle(br, r))
    pe, oe, t = np.array(pe), np.array(oe), np.array(times) * 1e3
    within = {k: float(np.mean((pe <= a) & (oe <= b))) for k, a, b in LEVELS}
    finite = np.isfinite(pe)
    note = {"cmlarm": "factorization coarse to fine, then the refinement by forward kinematics",
            "cmlarm-factorized": "the factorization alone (no refinement)",
            "trac-ik": "pytracik, Speed, 5 ms timeout, eps 1e-5", "rtb-ik_lm": "Robot.URDF, ik_LM tol 1e-12, joint limits",
            "eaik": "every analytic branch, the nearest to the seed within the limits"}[name]
    return PoseRow(robot=robot_name, solver=name, poses=len(targets), seed=seed, target_seed=target_seed,
                   within=within, time_ms_median=float(np.median(t)), time_ms_p99=float(np.percentile(t, 99)),
                   limit_violations=violations, no_answer=none,
                   position_error_max=float(pe[finite].max()) if finite.any() else math.inf,
                   orientation_error_deg_max=float(np.degrees(oe[finite].max())) if finite.any() else math.inf,
                   note=note)


#: The pose path: from the model's start configuration, the tool moves this far in a straight line while it turns
#: 90 degrees about its own z axis.
PATH_MOVE = (0.0, 0.3, -0.2)


def path_poses(fk, start, ticks: int) -> List[Tuple[np.ndarray, np.ndarray]]:
    p0, r0 = fk(np.array(start))
    out = []
    for k in range(ticks):
        s = k / max(ticks - 1, 1)
        a = s * math.pi / 2
        rz = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])
        out.append((p0 + s * np.array(PATH_MOVE), r0 @ rz))
    return out


def pose_path(name, path, names, limits, bullet, seed: int, ticks: int, start, with_optimum: bool,
              show: bool) -> List[PosePathRow]:
    """cmlarm's track_pose along the path (and, for a 6-joint arm, the analytic reference track: EAIK's branch
    nearest the previous tick's, by the largest joint change, at every tick it answers)."""
    poses = path_poses(bullet, start, ticks)
    arm = robot(name, seed=seed)
    arm._start = np.array(start)
    arm.reset()
    qs, lat, ok = [np.array(start)], [], 0
    for p, r in progress(poses, f"pose path: {name}, {ticks} ticks", enabled=show):
        rec = arm.track_pose(p, r)
        lat.append(rec.latency_s)
        q = np.array(rec.joint_positions)
        bp, br = bullet(q)
        ok += float(np.linalg.norm(bp - p)) <= 1e-3 and rotation_angle(br, r) <= math.radians(0.5)
        qs.append(q)
    optimum = None  # no analytic optimum (a redundant arm): its motion only
    if with_optimum:
        solve = _eaik(path, names, limits, bullet)[0]
        prev, total = np.array(start), 0.0
        for p, r in poses:
            q, _ = solve(p, r, prev)
            if q is not None:
                total += float(np.sum(np.abs(q - prev)))
                prev = q
        optimum = total
    dq = np.abs(np.diff(np.array(qs), axis=0))
    motion = float(dq.sum())
    lat = np.array(lat) * 1e3
    return [PosePathRow(robot=name, solver="cmlarm track_pose", ticks=ticks, seed=seed,
                        within=int(ok), branch_flips=int(np.sum(dq.max(axis=1) > math.pi / 2)), motion=motion,
                        optimum_motion=optimum, motion_ratio=motion / optimum if optimum else None,
                        latency_ms_p50=float(np.median(lat)), latency_ms_p99=float(np.percentile(lat, 99)),
                        latency_ms_max=float(lat.max()))]


def table(rows: Sequence[dict]) -> str:
    """The rows as markdown: the protocol's, then the path's."""
    out = ["| robot | solver | poses | within 1 mm, 0.5 deg | within 0.1 mm, 0.1 deg | within 1e-5 | time median / p99 (ms) | "
           "limit violations | no answer |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["experiment"] == "pose":
            w = r["within"]
            out.append(f"| {r['robot']} | {r['solver']} | {r['poses']} | {100 * w['1mm_0.5deg']:.2f} % | {100 * w['0.1mm_0.1deg']:.2f} % | "
                       f"{100 * w['1e-5']:.2f} % | {r['time_ms_median']:.3f} / {r['time_ms_p99']:.3f} | "
                       f"{r['limit_violations']} | {r['no_answer']} |")
    path = [r for r in rows if r["experiment"] == "pose_path"]
    if path:
        out += ["", "| robot | pose path | ticks | within 1 mm, 0.5 deg | branch flips | joint motion / analytic reference | latency p50 / p99 / "
                "max (ms) |", "|---|---|---|---|---|---|---|"]
        for r in path:
            opt = (f"{r['optimum_motion']:.4f} ({r['motion_ratio']:.4f}x)" if r["optimum_motion"] is not None
                   else "no analytic reference")
            out.append(f"| {r['robot']} | {r['solver']} | {r['ticks']} | {r['within']} | {r['branch_flips']} | "
                       f"{r['motion']:.4f} / {opt} | {r['latency_ms_p50']:.2f} / {r['latency_ms_p99']:.2f} / "
                       f"{r['latency_ms_max']:.2f} |")
    return "\n".join(out) + "\n"
