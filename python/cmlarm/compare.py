"""``cmlarm compare``: cmlarm against the inverse-kinematics solvers roboticists use, on the same arms,
targets and start, with kinematics of its own.

Every solver has one call shape, ``solve(target, start) -> Solve``: the target point (2D, or 3D for the
3D arm) and the start configuration as absolute segment orientations in radians (the 3D arm's base
azimuth first; see :mod:`cmlarm.arm` for the frames), and back the configuration in the same frame,
the solver's own claim of success, the wall time, and, for cmlarm, the trajectory it executes. Scoring is
done here, never by a solver: displacement by :mod:`cmlarm.kinematics`; the arm's limits (joint ranges,
floor, self-crossing) by the same analytic check; continuous solutions are scored as they are and
snapped to the discrete arm's nearest states.

Solvers (an optional one that is not installed is skipped with its install hint, the rest still run):

- ``cmlarm-resonator``, ``cmlarm-hopfield``: the controller (factorize, plan, schedule), one target at a time.
- ``cmlarm-resonator-batched``, ``cmlarm-hopfield-batched``: ``factorize_batch`` over all targets at once,
  the controller's thresholds, no planning (time per target = batch time / targets).
- ``exhaustive``: cmlarm's exhaustive similarity scan (``method="exhaustive"``), arms of at most
  ``EXHAUSTIVE_LIMIT`` configurations.
- ``analytic-3r``: closed-form planar 3R: for each of 720 orientations of the last segment, the two elbow
  branches of the 2R problem of the wrist; among the solutions (valid ones, for the constrained arm) the
  one that moves the joints least from the start. 3-segment arms only.
- ``rtb-lm``: roboticstoolbox-python's ``ik_LM`` (Levenberg-Marquardt, C++), position only (mask), tol 5e-7
  (it bounds half the squared error: a 1e-3 position error), joint limits where the arm has them.
- ``ikpy``: ikpy's ``inverse_kinematics`` (scipy least squares), position only, joint bounds where the arm has them.
- ``trac-ik``: TRAC-IK (pytracik): full poses only, so the last segment's orientation is swept from the start's
  in steps of 15 degrees until a solve succeeds (at most 24 solves).
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import math
import os
import platform
import time
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from . import _core
from ._output import prepare_output, write_folder, write_report
from ._progress import progress
from .kinematics import below_floor, joint_positions, relative_joint_angles, self_crossing

TOLERANCE = 0.1
#: Above this many configurations the exhaustive solver and the geometric optimum are not run.
EXHAUSTIVE_LIMIT = 1_000_000
#: Interpolated poses of a straight joint-space move (the IK solvers' path).
PATH_POSES = 41
D = 1024
DEFAULT_SEGMENTS = (3, 4, 6, 8, 12)


@dataclasses.dataclass
class Solve:
    """One solver's answer: absolute angles (3D: azimuth first) or None, its own success claim, wall
    time in seconds, the executed trajectory (poses of absolute angles) if it plans one."""

    angles: Optional[List[float]]
    claimed: bool
    time_s: float
    trajectory: Optional[List[List[float]]] = None
    discrete: bool = False
    note: str = ""


@dataclasses.dataclass
class Case:
    """An arm of the comparison: the cmlarm preset of its plane arm, and its geometry for scoring."""

    name: str
    preset: str
    dims: int
    arm: _core.Arm
    lengths: np.ndarray
    ring: List[bool]
    ranges: List[Optional[tuple]]  # absolute orientation range (start, stop) of a linear segment
    node_angles: List[np.ndarray]
    constrained: bool
    start: List[float]  # absolute angles (3D: azimuth first)
    start_indices: List[int]
    base_angles: Optional[np.ndarray] = None
    cmls: Optional[list] = None  # the segments' CMLs: their nearest_node snaps angles to states
    base_cml: Optional[object] = None  # the 3D arm's base CML

    @property
    def configurations(self) -> float:
        return float(math.prod(float(len(a)) for a in self.node_angles))


def _wrap(a):
    return (np.asarray(a, float) + np.pi) % (2 * np.pi) - np.pi


def make_case(name: str, seed: int = 0, d: int = D, base_states: int = 360) -> Case:
    """"paper", "constrained", "3d" (the constrained arm on a rotating base) or "ring<N>"."""
    preset = "constrained" if name == "3d" else name
    arm = _core.Arm(_core.preset(preset, d=d, seed=seed))
    segs = arm.spec.segments
    ranges = [None if s.ring else (s.start, s.start + s.span) for s in segs]
    ctl = _core.Controller(arm)
    start_idx = list(ctl.current)
    start = [float(a) for a in arm.angles(start_idx)]
    base, base_cml = None, None
    if name == "3d":
        base_cml = _core.circular_cml(d, base_states, seed=seed + 1)
        base = base_cml.node_angles
        start, start_idx = [float(base[0])] + start, [0] + start_idx
    cmls = [arm.cml(k) for k in range(arm.num_segments)]
    return Case(name, preset, 3 if name == "3d" else 2, arm, np.asarray(arm.lengths, float), [s.ring for s in segs],
                ranges, [np.asarray(c.node_angles, float) for c in cmls], bool(arm.spec.constrained), start,
                start_idx, base, cmls, base_cml)


# ---- Kinematics and scoring (independent of every solver) -------------------------------------------

def plane_of(case: Case, angles: Sequence[float]) -> np.ndarray:
    return np.asarray(angles[1:] if case.dims == 3 else angles, float)


def forward(case: Case, angles: Sequence[float]) -> np.ndarray:
    plane = joint_positions(case.lengths, plane_of(case, angles))[-1]
    if case.dims == 2:
        return plane
    phi = angles[0]
    return np.array([plane[0] * math.cos(phi), plane[0] * math.sin(phi), plane[1]])


def violation(case: Case, angles: Sequence[float]) -> str:
    """"" when the pose respects the arm's limits, else what it breaks (ranges, floor, crossing)."""
    if not case.constrained:
        return ""
    a = plane_of(case, angles)
    for k, r in enumerate(case.ranges):
        if r is not None and (a[k] - r[0]) % (2 * np.pi) > (r[1] - r[0]) + 1e-9:
            return f"segment {k} outside its range"
    j = joint_positions(case.lengths, a)
    if below_floor(j):
        return "floor"
    if self_crossing(j):
        return "self-crossing"
    return ""


def snap(case: Case, angles: Sequence[float]) -> List[float]:
    """The nearest state of each segment (circular distance; a linear segment's states cover only its
    range, so this also clamps), and the base's nearest state on the 3D arm."""
    out = [_nearest_base(case, angles[0])] if case.dims == 3 else []
    return out + [float(nodes[i]) for nodes, i in zip(case.node_angles, snap_indices(case, angles))]


def _joints(case: Case, angles: Sequence[float]) -> np.ndarray:
    """Motor (relative) joint angles: the base azimuth, then a_0, a_k - a_(k-1)."""
    rel = relative_joint_angles(plane_of(case, angles))
    return np.concatenate([[angles[0]], rel]) if case.dims == 3 else rel


def _absolute(case: Case, joints: np.ndarray) -> List[float]:
    """Motor joints (3D: base yaw, then pitches with positive = up; 2D: relative angles) to absolute angles."""
    plane = np.cumsum(joints[1:] if case.dims == 3 else joints)
    return ([float(joints[0])] if case.dims == 3 else []) + [float(v) for v in plane]


def straight_path(case: Case, start: Sequence[float], goal: Sequence[float], poses: int = PATH_POSES) -> List[List[float]]:
    """A straight move in motor-joint space, each joint the short way round."""
    q0 = _joints(case, start)
    dq = _wrap(_joints(case, goal) - q0)
    return [_absolute(case, q0 + s * dq) for s in np.linspace(0.0, 1.0, poses)]


def path_metrics(case: Case, path: List[List[float]]) -> dict:
    """Joint-space length (sum of absolute motor-angle changes), end-effector path length, and the poses
    of the path that break the arm's limits."""
    q = np.array([_joints(case, p) for p in path])
    ee = np.array([forward(case, p) for p in path])
    return {"joint_path": float(np.sum(np.abs(_wrap(np.diff(q, axis=0))))) if len(q) > 1 else 0.0,
            "ee_path": float(np.sum(np.linalg.norm(np.diff(ee, axis=0), axis=1))) if len(ee) > 1 else 0.0,
            "path_violations": int(sum(bool(violation(case, p)) for p in path))}


def score(case: Case, target: np.ndarray, solve: Solve, start: Sequence[float], optimum: Optional[float]) -> dict:
    """The record of one solve: as returned, and snapped to the arm's states (continuous solvers)."""
    rec = {"time_s": solve.time_s, "claimed": bool(solve.claimed), "note": solve.note, "discrete": solve.discrete}
    if solve.angles is None:
        rec.update(angles=None, displacement=None, valid=False, success=False, snapped_angles=None,
                   snapped_displacement=None, snapped_valid=False, snapped_success=False, within_optimum=None,
                   snapped_within_optimum=None, joint_path=None, ee_path=None, path_violations=None)
        return rec
    angles = [float(a) for a in solve.angles]
    disp = float(np.linalg.norm(forward(case, angles) - target))
    valid = not violation(case, angles)
    snapped = angles if solve.discrete else snap(case, angles)
    s_disp = float(np.linalg.norm(forward(case, snapped) - target))
    s_valid = not violation(case, snapped)
    path = solve.trajectory if solve.trajectory is not None else straight_path(case, start, angles)
    rec.update(angles=angles, displacement=disp, valid=valid, success=bool(valid and disp <= TOLERANCE),
               snapped_angles=snapped, snapped_displacement=s_disp, snapped_valid=s_valid,
               snapped_success=bool(s_valid and s_disp <= TOLERANCE),
               within_optimum=None if optimum is None else bool(valid and disp <= optimum + 0.01),
               snapped_within_optimum=None if optimum is None else bool(s_valid and s_disp <= optimum + 0.01),
               **path_metrics(case, path))
    return rec


def geometric_optimum(case: Case, targets: np.ndarray) -> Optional[np.ndarray]:
    """Per target, the smallest displacement over every (valid) discrete configuration, the base at its
    nearest state on the 3D arm; None above EXHAUSTIVE_LIMIT configurations."""
    if case.configurations > EXHAUSTIVE_LIMIT:
        return None
    pts = case.arm.attainable()
    if case.constrained:
        pts = pts[case.arm.valid_mask()]
    out = []
    for t in targets:
        if case.dims == 3:
            phi = _nearest_base(case, math.atan2(t[1], t[0]))
            p3 = np.stack([pts[:, 0] * math.cos(phi), pts[:, 0] * math.sin(phi), pts[:, 1]], axis=1)
            out.append(float(np.min(np.linalg.norm(p3 - t, axis=1))))
        else:
            out.append(float(np.min(np.linalg.norm(pts - t, axis=1))))
    return np.array(out)


# ---- Solvers ---------------------------------------------------------------------------------------------

@dataclasses.dataclass
class SolverSpec:
    name: str
    module: Optional[str]  # the optional package it needs
    hint: str
    applies: Callable[[Case], str]  # "" when it applies to the case, else why not
    make: Callable  # (case, seed, targets) -> solve(target, start) -> Solve
    batched: bool = False


def _always(case: Case) -> str:
    return ""


def _three_segments(case: Case) -> str:
    return "" if len(case.lengths) == 3 else "closed form for 3-segment chains only"


def _small(case: Case) -> str:
    return "" if case.configurations <= EXHAUSTIVE_LIMIT else (
        f"{case.configurations:.3g} configurations, above the limit {EXHAUSTIVE_LIMIT:,}")


def _split(case: Case, target) -> tuple:
    """(azimuth, plane point) of a 3D target; (None, target) in 2D."""
    t = np.asarray(target, float)
    if case.dims == 2:
        return None, t
    return math.atan2(t[1], t[0]), np.array([math.hypot(t[0], t[1]), t[2]])


def _nearest_base(case: Case, azimuth: float) -> float:
    """The base state's azimuth nearest to `azimuth` (the base CML's nearest_node)."""
    return float(case.base_angles[case.base_cml.nearest_node(float(azimuth))])


def _make_cmlarm(method: str):
    def make(case: Case, seed: int, targets):
        from .arm import Arm3D, make_controller

        if case.dims == 3:
            arm3 = Arm3D("constrained", base_states=len(case.base_angles), method=method, seed=seed, d=case.arm.spec.d)

            def solve3(target, start):
                arm3.reset()
                t0 = time.perf_counter()
                rec = arm3.reach(target)
                dt = time.perf_counter() - t0
                return Solve(rec.angles_rad, rec.success, dt, rec.trajectory_rad, True, rec.status)

            return solve3
        ctl = make_controller(case.preset, method=method, seed=seed, d=case.arm.spec.d)
        arm = ctl.arm

        def solve(target, start):
            ctl.set_current(snap_indices(case, start))
            t0 = time.perf_counter()
            r = ctl.reach(np.asarray(target, float))
            dt = time.perf_counter() - t0
            return Solve([float(a) for a in arm.angles(r.indices)], r.success, dt,
                         [[float(a) for a in arm.angles(i)] for i in r.trajectory], True, str(r.status))

        return solve

    return make


def snap_indices(case: Case, angles: Sequence[float]) -> List[int]:
    """The plane arm's state indices nearest to absolute angles."""
    return [int(cml.nearest_node(float(a))) for cml, a in zip(case.cmls, plane_of(case, angles))]


def _make_batched(method: str):
    def make(case: Case, seed: int, targets):
        """Factorizes every target in one factorize_batch call when first asked; then hands them out."""
        arm = case.arm
        cfg = _core.FactorizeConfig(method=method, seed=seed, threshold=arm.similarity_at(0.75 * TOLERANCE),
                                    threshold_floor=arm.similarity_at(TOLERANCE))
        splits = [_split(case, t) for t in targets]
        P = arm.encoder.encode(np.array([p for _, p in splits]))
        t0 = time.perf_counter()
        results = _core.factorize_batch(arm.codebooks, P, cfg)
        per_target = (time.perf_counter() - t0) / len(targets)
        answers = {}
        for (az, _), t, r in zip(splits, targets, results):
            angles = [float(a) for a in arm.angles(r.indices)] if r.indices else None
            if angles is not None and case.dims == 3:
                angles = [_nearest_base(case, az)] + angles
            answers[tuple(np.round(t, 12))] = Solve(angles, bool(r.converged), per_target, None, True, r.reason[:80])

        def solve(target, start):
            return answers[tuple(np.round(np.asarray(target, float), 12))]

        return solve

    return make


def _make_exhaustive(case: Case, seed: int, targets):
    arm = case.arm
    cfg = _core.FactorizeConfig(method="exhaustive", exhaustive_limit=float(EXHAUSTIVE_LIMIT))
    admissible = arm.valid if case.constrained else None
    floor = arm.similarity_at(TOLERANCE)  # its claim: the best configuration is as similar as one at the tolerance

    def solve(target, start):
        t0 = time.perf_counter()
        az, plane = _split(case, target)
        r = _core.factorize(arm.codebooks, arm.encoder.encode(plane), cfg, admissible=admissible)
        angles = [float(a) for a in arm.angles(r.indices)] if r.indices else None
        if angles is not None and case.dims == 3:
            angles = [_nearest_base(case, az)] + angles
        return Solve(angles, bool(r.indices) and r.similarity >= floor, time.perf_counter() - t0, None, True,
                     f"similarity {r.similarity:.4f}")

    return solve


def _make_analytic(case: Case, seed: int, targets):
    l1, l2, l3 = (float(v) for v in case.lengths)
    phis = np.linspace(-np.pi, np.pi, 720, endpoint=False)

    def solve(target, start):
        t0 = time.perf_counter()
        az, t = _split(case, target)
        w = t[None, :] - l3 * np.stack([np.cos(phis), np.sin(phis)], axis=1)
        c2 = (np.sum(w ** 2, axis=1) - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
        ok = np.abs(c2) <= 1.0
        cands = []
        for elbow in (1.0, -1.0):
            s2 = elbow * np.sqrt(np.clip(1.0 - c2[ok] ** 2, 0.0, None))
            q2 = np.arctan2(s2, c2[ok])
            a1 = np.arctan2(w[ok, 1], w[ok, 0]) - np.arctan2(l2 * s2, l1 + l2 * c2[ok])
            cands.append(np.stack([a1, a1 + q2, phis[ok]], axis=1))
        cands = np.concatenate(cands) if cands else np.zeros((0, 3))
        prefix = [] if az is None else [az]
        if case.constrained and len(cands):
            cands = cands[[not violation(case, prefix + list(c)) for c in cands]]
        if not len(cands):  # out of reach (or no valid branch): stretch towards the target, no success
            a = math.atan2(t[1], t[0])
            return Solve(prefix + [a, a, a], False, time.perf_counter() - t0, None, False, "no exact solution")
        q0 = _joints(case, start)
        cost = [np.sum(np.abs(_wrap(_joints(case, prefix + list(c)) - q0))) for c in cands]
        best = cands[int(np.argmin(cost))]
        return Solve(prefix + [float(v) for v in best], True, time.perf_counter() - t0, None, False, "")

    return solve


def _joint_limits(case: Case) -> Optional[tuple]:
    """Motor-joint bounds implied by the absolute ranges: q_0 = a_0 in its range, q_k = a_k - a_(k-1) in
    [lo_k - hi_(k-1), hi_k - lo_(k-1)] (looser than the arm's own limits, which are checked after); the
    3D base is free. None for ring arms."""
    if not case.constrained:
        return None
    lo = [r[0] for r in case.ranges]
    hi = [r[1] for r in case.ranges]
    qlo, qhi = [lo[0]], [hi[0]]
    for k in range(1, len(lo)):
        lo_k, hi_k = lo[k] - hi[k - 1], hi[k] - lo[k - 1]
        shift = 2 * np.pi * np.round((lo_k + hi_k) / 2 / (2 * np.pi))  # centre the interval near 0
        qlo.append(lo_k - shift)
        qhi.append(hi_k - shift)
    if case.dims == 3:
        qlo, qhi = [-np.pi] + qlo, [np.pi] + qhi
    return np.array(qlo), np.array(qhi)


def _make_rtb(case: Case, seed: int, targets):
    from roboticstoolbox import ET

    limits = _joint_limits(case)
    lim = (lambda j: None) if limits is None else (lambda j: [float(limits[0][j]), float(limits[1][j])])
    base = case.dims == 3
    ets = ET.Rz(jindex=0, qlim=lim(0)) if base else None
    for k, l in enumerate(case.lengths):
        j = k + base
        joint = ET.Rz(jindex=j, qlim=lim(j)) if not base else ET.Ry(flip=True, jindex=j, qlim=lim(j))
        ets = joint * ET.tx(float(l)) if ets is None else ets * joint * ET.tx(float(l))
    mask = np.array([1, 1, 0, 0, 0, 0], float) if case.dims == 2 else np.array([1, 1, 1, 0, 0, 0], float)

    def solve(target, start):
        t = np.asarray(target, float)
        T = np.eye(4)
        T[: len(t), 3] = t
        q0 = _joints(case, start)
        t0 = time.perf_counter()
        r = ets.ik_LM(T, q0=q0, mask=mask, tol=5e-7, joint_limits=limits is not None)
        dt = time.perf_counter() - t0
        q = _absolute(case, np.asarray(r.q, float))
        return Solve(q, bool(r.success), dt, None, False, f"{int(r.iterations)} iterations, {int(r.searches)} searches")

    return solve


def _make_ikpy(case: Case, seed: int, targets):
    import warnings

    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink

    limits = _joint_limits(case)
    axis = [0, 0, 1] if case.dims == 2 else [0, -1, 0]
    links = [OriginLink()]
    offsets = [0.0] + [float(v) for v in case.lengths]
    if case.dims == 3:
        links.append(URDFLink(name="base", origin_translation=[0, 0, 0], origin_orientation=[0, 0, 0],
                              rotation=[0, 0, 1], bounds=(-np.pi, np.pi)))
    for k in range(len(case.lengths)):
        b = (-np.inf, np.inf) if limits is None else (limits[0][k + (case.dims == 3)], limits[1][k + (case.dims == 3)])
        links.append(URDFLink(name=f"j{k}", origin_translation=[offsets[k], 0, 0], origin_orientation=[0, 0, 0],
                              rotation=axis, bounds=b))
    links.append(URDFLink(name="tip", origin_translation=[offsets[-1], 0, 0], origin_orientation=[0, 0, 0],
                          joint_type="fixed"))
    n = len(links) - 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chain = Chain(links, active_links_mask=[False] + [True] * n + [False])

    def solve(target, start):
        t = np.zeros(3)
        t[: len(target)] = target
        q0 = np.concatenate([[0.0], _joints(case, start), [0.0]])
        if limits is not None:
            q0[1:-1] = np.clip(q0[1:-1], limits[0], limits[1])
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            q = chain.inverse_kinematics(t, initial_position=q0)
        dt = time.perf_counter() - t0
        reached = float(np.linalg.norm(chain.forward_kinematics(q)[:3, 3] - t))
        return Solve(_absolute(case, np.asarray(q[1:-1], float)), reached <= 1e-3, dt, None, False,
                     f"its own error {reached:.2g}")

    return solve


def _urdf(case: Case, limits) -> str:
    """A URDF of the chain: revolute joints about z (2D) or -y after a base yaw (3D), links along x."""
    axis = "0 0 1" if case.dims == 2 else "0 -1 0"
    parts, prev, off = ['<robot name="cmlarm"><link name="base"/>'], "base", 0.0
    joints = ([("base_yaw", "0 0 1", 0.0)] if case.dims == 3 else []) + [
        (f"j{k}", axis, float(l)) for k, l in enumerate(case.lengths)]
    for k, (name, ax, length) in enumerate(joints):
        lo, hi = (-1e3, 1e3) if limits is None else (limits[0][k], limits[1][k])
        parts.append(f'<link name="{name}_link"/><joint name="{name}" type="revolute"><parent link="{prev}"/>'
                     f'<child link="{name}_link"/><origin xyz="{off} 0 0" rpy="0 0 0"/><axis xyz="{ax}"/>'
                     f'<limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>')
        prev, off = f"{name}_link", length
    parts.append(f'<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="{prev}"/>'
                 f'<child link="tip"/><origin xyz="{off} 0 0" rpy="0 0 0"/></joint></robot>')
    return "".join(parts)


def _make_tracik(case: Case, seed: int, targets):
    import pytracik

    limits = _joint_limits(case)
    solver = pytracik.TRAC_IK("base", "tip", _urdf(case, limits), 0.005, 1e-5, pytracik.SolveType.Speed)

    def quaternion(yaw: float, pitch_up: float) -> tuple:
        # R = Rz(yaw) Ry(-pitch_up): (x, y, z, w)
        cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(-pitch_up / 2), math.sin(-pitch_up / 2)
        return (-sy * sp, cy * sp, sy * cp, cy * cp)

    def solve(target, start):
        t = np.zeros(3)
        t[: len(target)] = target
        q0 = _joints(case, start)
        if limits is not None:
            q0 = np.clip(q0, limits[0], limits[1])
        phi0 = plane_of(case, start)[-1]
        yaw = math.atan2(t[1], t[0]) if case.dims == 3 else 0.0
        t0 = time.perf_counter()
        for k in range(24):  # the last segment's orientation: phi0, phi0 + 15, phi0 - 15, ... degrees
            phi = phi0 + math.radians(15) * ((k + 1) // 2) * (1 if k % 2 else -1)
            if case.dims == 2:
                quat = (0.0, 0.0, math.sin(phi / 2), math.cos(phi / 2))
            else:
                quat = quaternion(yaw, phi)
            out = pytracik.ik(solver, q0, t[0], t[1], t[2], *quat)
            if out[0] >= 0 and len(out) > 1:
                return Solve(_absolute(case, np.asarray(out[1:], float)), True, time.perf_counter() - t0,
                             None, False, f"{k + 1} orientations tried")
        return Solve(None, False, time.perf_counter() - t0, None, False, "no orientation of 24 solved")

    return solve


SOLVERS: Dict[str, SolverSpec] = {s.name: s for s in [
    SolverSpec("cmlarm-resonator", None, "", _always, _make_cmlarm("resonator")),
    SolverSpec("cmlarm-hopfield", None, "", _always, _make_cmlarm("hopfield")),
    SolverSpec("cmlarm-resonator-batched", None, "", _always, _make_batched("resonator"), batched=True),
    SolverSpec("cmlarm-hopfield-batched", None, "", _always, _make_batched("hopfield"), batched=True),
    SolverSpec("exhaustive", None, "", _small, _make_exhaustive),
    SolverSpec("analytic-3r", None, "", _three_segments, _make_analytic),
    SolverSpec("rtb-lm", "roboticstoolbox", "pip install roboticstoolbox-python (or: pip install .[compare])",
               _always, _make_rtb),
    SolverSpec("ikpy", "ikpy", "pip install ikpy (or: pip install .[compare])", _always, _make_ikpy),
    SolverSpec("trac-ik", "pytracik", "pip install pytracik (or: pip install .[compare])", _always, _make_tracik),
]}

#: Not a solver: the timing of a torchhd resonator loop against cmlarm's (`torchhd_timing`).
TORCHHD = "torchhd"
TORCHHD_HINT = "pip install torch-hd (CPU torch: pip install torch --index-url <the PyTorch CPU index> first)"

#: Solvers asked about that have no package on PyPI for this interpreter, with the reason.
UNAVAILABLE = {"kdl": "KDL's Python bindings (PyKDL) come with ROS or Debian's python3-pykdl, built for the "
                      "system interpreter, not from PyPI; TRAC-IK (trac-ik) runs KDL's Newton-Raphson solver as one "
                      "of its two threads"}


def installed(name: str) -> str:
    """"" when the solver can run here, else the message with its install hint."""
    if name in UNAVAILABLE:
        return f"{name}: not installable from the package registries: {UNAVAILABLE[name]}"
    module, hint = (TORCHHD, TORCHHD_HINT) if name == TORCHHD else (SOLVERS[name].module, SOLVERS[name].hint)
    if module is None:
        return ""
    try:
        importlib.import_module(module)
    except Exception as err:  # an import error of any kind: not usable here
        return f"{name}: not installed ({type(err).__name__}: {err}); {hint}"
    return ""


def check_solvers(names: Sequence[str]) -> List[str]:
    known = list(SOLVERS) + [TORCHHD] + list(UNAVAILABLE)
    for n in names:
        if n not in known:
            raise ValueError(f"solvers: unknown solver {n!r}; known: {', '.join(known)}")
    return list(dict.fromkeys(names))


def check_segments(values: Sequence[int]) -> List[int]:
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 1 <= int(v) <= 12:
            raise ValueError(f"segments: {v!r} is outside 1..12")
    return sorted(set(int(v) for v in values))


# ---- Targets ----------------------------------------------------------------------------------------------

def random_targets(case: Case, count: int, seed: int) -> np.ndarray:
    """Random reachable targets: in the annulus up to 0.9 of the reach (ring arms); accessible grid points
    of the first quadrant (the constrained arm), turned to a random azimuth on the 3D arm."""
    from .experiments import accessible_grid_points, random_targets_in_reach

    rng = np.random.default_rng(seed)
    if not case.constrained:
        return random_targets_in_reach(case.arm, count, seed)
    pts = case.arm.attainable()[case.arm.valid_mask()]
    _, acc = accessible_grid_points(pts, reach=case.arm.reach, quadrant=True)
    plane = acc[rng.choice(len(acc), size=count, replace=count > len(acc))]
    if case.dims == 2:
        return plane
    az = rng.uniform(-np.pi, np.pi, count)
    return np.stack([plane[:, 0] * np.cos(az), plane[:, 0] * np.sin(az), plane[:, 1]], axis=1)


def hard_targets(case: Case) -> List[dict]:
    """Named hard targets of a 2D arm, each with the start it is solved from."""
    reach = float(np.sum(case.lengths))
    direction = math.radians(60 if case.constrained else 30)
    u = np.array([math.cos(direction), math.sin(direction)])
    out = [{"name": "stretched (r = reach, singular)", "target": reach * u, "start": case.start},
           {"name": "r = reach - 0.001", "target": (reach - 0.001) * u, "start": case.start},
           {"name": "the origin", "target": np.zeros(2), "start": case.start},
           {"name": "out of reach (r = 1.5 reach)", "target": 1.5 * reach * u, "start": case.start}]
    if not case.constrained:  # from poses at +171 degrees to a target at -171 degrees: a wrap of every joint
        start = [float(n[int(np.argmin(np.abs(_wrap(n - 0.95 * np.pi))))]) for n in case.node_angles]
        out.append({"name": "wrap-around (+171 to -171 degrees)",
                    "target": 0.95 * reach * np.array([math.cos(-0.95 * np.pi), math.sin(-0.95 * np.pi)]),
                    "start": start})
    return out


# ---- Running ----------------------------------------------------------------------------------------------

def versions() -> dict:
    out = {"cmlarm": _core.__version__, "python": platform.python_version(), "numpy": np.__version__,
           "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"}
    for mod, dist in (("roboticstoolbox", "roboticstoolbox-python"), ("ikpy", "ikpy"), ("pytracik", "pytracik"),
                      ("torchhd", "torch-hd"), ("torch", "torch")):
        try:
            from importlib.metadata import version

            out[dist] = version(dist)
        except Exception:
            pass
    return out


def run_case(case: Case, solvers: Sequence[str], targets: np.ndarray, seed: int, hard: bool,
             show_progress: bool = False) -> List[dict]:
    """Records of every applicable solver on the targets (and the hard targets) of one arm."""
    optimum = geometric_optimum(case, targets)
    records = []
    for name in solvers:
        spec = SOLVERS[name]
        why = spec.applies(case)
        if why:
            records.append({"kind": "skipped", "arm": case.name, "solver": name, "reason": why})
            continue
        solve = spec.make(case, seed, targets)
        for i in progress(range(len(targets)), f"{case.name}: {name}", enabled=show_progress, total=len(targets)):
            s = solve(targets[i], case.start)
            records.append({"kind": "solve", "arm": case.name, "solver": name, "target_index": i,
                            "target": [float(v) for v in targets[i]], "start": list(case.start),
                            "lengths": [float(v) for v in case.lengths],
                            "optimum": None if optimum is None else float(optimum[i]),
                            **score(case, targets[i], s, case.start, None if optimum is None else optimum[i])})
        if hard and case.dims == 2 and not spec.batched:
            hsolve = spec.make(case, seed, [h["target"] for h in hard_targets(case)])
            for h in hard_targets(case):
                s = hsolve(h["target"], h["start"])
                records.append({"kind": "hard", "arm": case.name, "solver": name, "name": h["name"],
                                "target": [float(v) for v in h["target"]], "start": [float(v) for v in h["start"]],
                                "lengths": [float(v) for v in case.lengths],
                                **score(case, np.asarray(h["target"]), s, h["start"], None)})
    return records


def _stat(values, fn) -> Optional[float]:
    v = [x for x in values if x is not None]
    return float(fn(np.array(v, float))) if v else None


def rows_from_records(records: List[dict]) -> List[dict]:
    """One row per (arm, solver, variant "as returned" / "snapped"): the table's figures, from the records alone."""
    rows = []
    keys = list(dict.fromkeys((r["arm"], r["solver"]) for r in records if r["kind"] == "solve"))
    for arm, solver in keys:
        recs = [r for r in records if r["kind"] == "solve" and r["arm"] == arm and r["solver"] == solver]
        discrete = all(r["discrete"] for r in recs)
        for variant in (("as returned",) if discrete else ("as returned", "snapped")):
            p = "" if variant == "as returned" else "snapped_"
            disp = [r[f"{p}displacement"] for r in recs]
            within = [r[f"{p}within_optimum"] for r in recs]
            rows.append({
                "arm": arm, "solver": solver, "variant": variant, "targets": len(recs),
                "success": float(np.mean([r[f"{p}success"] for r in recs])),
                "valid": float(np.mean([r[f"{p}valid"] for r in recs])),
                "within_optimum": None if any(w is None for w in within) else float(np.mean(within)),
                "displacement_mean": _stat(disp, np.mean),
                "displacement_p95": _stat(disp, lambda a: np.percentile(a, 95)),
                "time_median_s": float(np.median([r["time_s"] for r in recs])),
                "time_p95_s": float(np.percentile([r["time_s"] for r in recs], 95)),
                "joint_path_mean": _stat([r["joint_path"] for r in recs], np.mean),
                "ee_path_mean": _stat([r["ee_path"] for r in recs], np.mean),
                "path_violations": float(np.mean([bool(r["path_violations"]) for r in recs])),
                "optimum_mean": _stat([r["optimum"] for r in recs], np.mean),
            })
    return rows


# ---- The report -------------------------------------------------------------------------------------------

def _f(v, kind: str = "") -> str:
    if v is None:
        return ""
    if kind == "%":
        return f"{100 * v:.0f} %"
    if kind == "ms":
        return f"{1e3 * v:.3g}"
    return f"{v:.3f}"


_PEERS = ("analytic-3r", "rtb-lm", "ikpy", "trac-ik")


def summary_rows(rows: List[dict]) -> List[dict]:
    """Per arm: cmlarm's faster controller (resonator or Hopfield, one target at a time, planning included)
    against the peers (IK solvers), from the table's rows."""
    out = []
    for arm in dict.fromkeys(r["arm"] for r in rows):
        mine = [r for r in rows if r["arm"] == arm and r["solver"] in ("cmlarm-resonator", "cmlarm-hopfield")]
        peers = [r for r in rows if r["arm"] == arm and r["solver"] in _PEERS]
        if not mine:
            continue
        best = min(mine, key=lambda r: r["time_median_s"])
        rec = {"arm": arm, "cmlarm": best["solver"], "cmlarm_success": best["success"],
               "cmlarm_displacement": best["displacement_mean"], "cmlarm_ms": 1e3 * best["time_median_s"],
               "cmlarm_path_violations": best["path_violations"]}
        as_is = [r for r in peers if r["variant"] == "as returned"]
        snapped = [r for r in peers if r["variant"] == "snapped"]
        if as_is:
            fast = min(as_is, key=lambda r: r["time_median_s"])
            rec.update(fastest_peer=fast["solver"], fastest_peer_ms=1e3 * fast["time_median_s"],
                       speed_ratio=best["time_median_s"] / fast["time_median_s"],
                       peer_success=[min(r["success"] for r in as_is), max(r["success"] for r in as_is)],
                       peer_path_violations=[min(r["path_violations"] for r in as_is),
                                             max(r["path_violations"] for r in as_is)])
        if snapped:
            rec.update(snapped_success=[min(r["success"] for r in snapped), max(r["success"] for r in snapped)],
                       snapped_displacement=[min(r["displacement_mean"] for r in snapped),
                                             max(r["displacement_mean"] for r in snapped)])
        out.append(rec)
    return out


def _summary_table(summary: List[dict]) -> List[str]:
    rng = lambda v, kind="": "" if v is None else (f"{_f(v[0], kind)} - {_f(v[1], kind)}" if v[0] != v[1] else _f(v[0], kind))
    L = ["## Summary", "",
         "cmlarm's faster controller on each arm (one target at a time, the plan included) against the IK "
         "solvers (peers): their success as they return it "
         "(continuous joints) and snapped to the arm's discrete states (the same discrete arm as cmlarm's), and "
         "the share of targets whose path breaks the arm's limits.", "",
         "| arm | cmlarm: solver, success, displacement, median ms | fastest peer, median ms | cmlarm / fastest peer, "
         "time | peers' success as returned | peers' success, displacement snapped | path violations, cmlarm / "
         "peers |", "|---|---|---|---|---|---|---|"]
    for s in summary:
        L.append(f"| {s['arm']} | {s['cmlarm']}, {_f(s['cmlarm_success'], '%')}, {_f(s['cmlarm_displacement'])}, "
                 f"{s['cmlarm_ms']:.3g} | {s.get('fastest_peer', '')}, {s.get('fastest_peer_ms', float('nan')):.3g} | "
                 f"{s.get('speed_ratio', float('nan')):.0f}x slower | {rng(s.get('peer_success'), '%')} | "
                 f"{rng(s.get('snapped_success'), '%')}, {rng(s.get('snapped_displacement'))} | "
                 + (f"{_f(s['cmlarm_path_violations'], '%')} / {rng(s.get('peer_path_violations'), '%')} |"
                    if s["arm"] in ("constrained", "3d") else "(no limits) |"))
    return L + [""]


def render_markdown(report: dict) -> str:
    rows, recs_hard = report["rows"], report["hard"]
    L = ["# cmlarm against inverse-kinematics solvers", "",
         f"Command: `{report['command']}`. Seed {report['seed']} (FPE basis and restarts; targets drawn with "
         f"seed + 1). {report['targets']} targets per arm, every solver from the same start (the controller's "
         f"default pose), tolerance {TOLERANCE}. Versions and machine: "
         + ", ".join(f"{k} {v}" for k, v in report["versions"].items()) + ". Times are wall clock in one run "
         "on a shared machine: compare them within a table, not across runs.", "",
         "Columns: success = within the tolerance and (constrained arms) a valid pose; within optimum = within "
         "0.01 of the best discrete configuration's displacement (arms of at most "
         f"{EXHAUSTIVE_LIMIT:,} configurations); joint path = sum of absolute motor-angle changes along the "
         "executed trajectory (IK solvers: the straight joint-space move); EE path = end-effector path length "
         "along it; path violations = share of targets whose path has a pose that touches the floor, crosses "
         "itself or leaves a joint range (constrained arms). `snapped`: a continuous solution moved to the "
         "arm's nearest discrete states, the comparison on the same discrete arm.", ""]
    if report["skipped"]:
        L += ["Not run: " + "; ".join(report["skipped"]), ""]
    L += _summary_table(report["summary"])
    for arm in dict.fromkeys(r["arm"] for r in rows):
        L += [f"## {arm}", "",
              "| solver | variant | success | within optimum | displacement mean | p95 | time median, ms | p95, ms "
              "| joint path | EE path | path violations |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in (r for r in rows if r["arm"] == arm):
            L.append(f"| {r['solver']} | {r['variant']} | {_f(r['success'], '%')} | {_f(r['within_optimum'], '%')} | "
                     f"{_f(r['displacement_mean'])} | {_f(r['displacement_p95'])} | {_f(r['time_median_s'], 'ms')} | "
                     f"{_f(r['time_p95_s'], 'ms')} | {_f(r['joint_path_mean'])} | {_f(r['ee_path_mean'])} | "
                     f"{_f(r['path_violations'], '%') if arm in ('constrained', '3d') else ''} |")
        opt = next((r["optimum_mean"] for r in rows if r["arm"] == arm and r["optimum_mean"] is not None), None)
        if opt is not None:
            L += ["", f"Best discrete configuration (geometric optimum over every configuration): mean displacement {opt:.3f}."]
        skipped = [s for s in report["skipped_cases"] if s["arm"] == arm]
        if skipped:
            L += ["", "Not applicable: " + "; ".join(f"{s['solver']} ({s['reason']})" for s in skipped) + "."]
        hard = [h for h in recs_hard if h["arm"] == arm]
        if hard:
            names = list(dict.fromkeys(h["name"] for h in hard))
            solvers = list(dict.fromkeys(h["solver"] for h in hard))
            L += ["", "Hard targets: displacement (as returned) / the solver's own success claim / valid pose "
                  "(constrained) / time in ms.", "", "| target | " + " | ".join(solvers) + " |",
                  "|---|" + "---|" * len(solvers)]
            for n in names:
                cells = []
                for s in solvers:
                    h = next((h for h in hard if h["name"] == n and h["solver"] == s), None)
                    if h is None or h["displacement"] is None:
                        cells.append("none" if h is not None else "")
                        continue
                    valid = "" if arm != "constrained" else (" / valid" if h["valid"] else " / **invalid**")
                    cells.append(f"{h['displacement']:.3f} / {'ok' if h['claimed'] else 'fail'}{valid} / "
                                 f"{1e3 * h['time_s']:.2g}")
                L.append(f"| {n} | " + " | ".join(cells) + " |")
        L.append("")
    if report.get("torchhd"):
        t = report["torchhd"]
        L += ["## torchhd: the resonator loop a torchhd user writes, against cmlarm's", "",
              t["description"], "", "| batch | us per iteration and target, torchhd / cmlarm | ratio | ms per target, "
              "torchhd / cmlarm (its stopping rule) | cmlarm iterations per target | recovered exactly, torchhd / "
              "cmlarm |", "|---|---|---|---|---|---|"]
        for r in t["rows"]:
            L.append(f"| {r['batch']} | {r['torchhd_us']:.1f} / {r['cmlarm_us']:.1f} | {r['ratio']:.2f} | "
                     f"{r['torchhd_ms_per_target']:.2f} / {r['cmlarm_ms_per_target']:.2f} | "
                     f"{r['cmlarm_iterations_mean']:.1f} | {100 * r['torchhd_exact']:.0f} % / "
                     f"{100 * r['cmlarm_exact']:.0f} % |")
        L.append("")
    for name in report["figures"]:
        L += [f"![{name}]({name})", ""]
    return "\n".join(L) + "\n"


def torchhd_timing(targets: int = 100, iterations: int = 50, d: int = D, seed: int = 0) -> Optional[dict]:
    """Random phasor codebooks of 19, 23 and 29 entries and exact products of random entries; Eq. 16 as
    printed (coefficients B^H u, estimate B (B^H u), phasor normalization; synchronous) for `iterations`
    iterations from the superposition, written with torchhd's FHRR tensors (bind, inverse) and torch
    matrix products, against cmlarm's engine with the same settings; one thread each."""
    try:
        import torch
        import torchhd
    except Exception:
        return None

    sizes = (19, 23, 29)
    books = [np.asarray(_core.random_phasors(d, m, seed=seed * 100 + k), np.complex64) for k, m in enumerate(sizes)]
    cb = _core.Codebooks(books)
    rng = np.random.default_rng(seed + 1)
    truth = np.stack([rng.integers(0, m, targets) for m in sizes], axis=1)
    P = np.stack([cb.product([int(v) for v in t]) for t in truth]).astype(np.complex64)
    settings = dict(projection="adjoint", order="synchronous", max_iterations=iterations, max_inits=1, parallel=1,
                    threshold=0.99, threshold_floor=0.99, polish=False)
    # every iteration run (no read-out, no check before the last) for the time per iteration; and the
    # default stopping rule (stable decoding) for the time per target
    fixed = _core.FactorizeConfig(readout_every_iteration=False, check_every=iterations + 1, **settings)
    stopping = _core.FactorizeConfig(**settings)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    B = [torchhd.FHRRTensor(torch.from_numpy(b)) for b in books]
    Bh = [torch.conj(torch.as_tensor(b)).T.contiguous() for b in B]

    def torch_loop(p: np.ndarray) -> List[List[int]]:
        x = torchhd.FHRRTensor(torch.from_numpy(p))  # (N, d)
        est = []
        for b in B:
            s = torch.sum(torch.as_tensor(b), dim=0)
            est.append(torchhd.FHRRTensor((s / torch.abs(s)).expand(x.shape[0], -1).clone()))
        for _ in range(iterations):
            new = []
            for k, b in enumerate(B):
                others = est[(k + 1) % 3].bind(est[(k + 2) % 3])
                u = torch.as_tensor(x.bind(others.inverse()))
                v = (u @ Bh[k]) @ torch.as_tensor(b)  # B (B^H u), rows
                new.append(torchhd.FHRRTensor(v / torch.abs(v).clamp_min(1e-30)))
            est = new
        sims = [torch.abs(torch.as_tensor(e) @ Bh[k]) for k, e in enumerate(est)]
        return [[int(torch.argmax(s[i]).item()) for s in sims] for i in range(x.shape[0])]

    rows = []
    try:
        for batch in (1, targets):
            t0 = time.perf_counter()
            if batch == 1:
                torch_idx = [torch_loop(P[i:i + 1])[0] for i in range(targets)]
            else:
                torch_idx = torch_loop(P)
            t_torch = time.perf_counter() - t0
            runs = {}
            for name, cfg in (("fixed", fixed), ("stopping", stopping)):
                t0 = time.perf_counter()
                if batch == 1:
                    res = [_core.factorize(cb, P[i], cfg) for i in range(targets)]
                else:
                    res = _core.factorize_batch(cb, P, cfg, threads=1)
                runs[name] = (time.perf_counter() - t0, res)
            t_fixed, res_fixed = runs["fixed"]
            t_stop, res_stop = runs["stopping"]
            its = sum(r.iterations for r in res_fixed)
            exact = lambda idx: float(np.mean([list(i) == list(t) for i, t in zip(idx, truth.tolist())]))
            rows.append({"batch": batch, "torchhd_us": 1e6 * t_torch / (targets * iterations),
                         "cmlarm_us": 1e6 * t_fixed / its, "ratio": (t_torch / (targets * iterations)) / (t_fixed / its),
                         "cmlarm_fixed_iterations": its / targets,
                         "torchhd_ms_per_target": 1e3 * t_torch / targets,
                         "cmlarm_ms_per_target": 1e3 * t_stop / targets,
                         "cmlarm_iterations_mean": sum(r.iterations for r in res_stop) / targets,
                         "torchhd_exact": exact(torch_idx), "cmlarm_exact": exact([r.indices for r in res_stop])})
    finally:
        torch.set_num_threads(threads)
    return {"description": f"{targets} exact products of random phasor codebooks of 19, 23 and 29 entries (d = {d}); "
                           f"the resonator of Eq. 16 as printed (B (B^H u), synchronous) from the superposition; "
                           f"torchhd FHRRTensor bind / inverse with torch matrix products in a Python loop of "
                           f"{iterations} iterations (batch 1: one target at a time; batch N: the targets as one "
                           "(N, d) tensor) against cmlarm's `factorize` / `factorize_batch(threads=1)` with the same "
                           "settings; torch limited to one thread. Per iteration: cmlarm runs every iteration too "
                           "(no read-out, no convergence check before the last). Per target: torchhd's loop runs its "
                           f"{iterations} iterations, cmlarm stops a target once its decoding is stable (its "
                           "default).", "rows": rows}


def compare(out: str = "cmlarm-compare", solvers: Optional[Sequence[str]] = None,
            segments: Sequence[int] = DEFAULT_SEGMENTS, targets: Optional[int] = None, quick: bool = False,
            seed: int = 0, force: bool = False, show_progress: bool = False, command: str = "cmlarm compare") -> dict:
    """Runs every solver on every arm (paper, constrained, 3d, ring<N> for N in segments) and writes
    compare.md, compare.json, records.jsonl and the plots into `out`; returns compare.json's content."""
    from .reproduce import check_seed

    seed = check_seed(seed)
    names = check_solvers(solvers if solvers else list(SOLVERS) + [TORCHHD])
    segments = check_segments(segments)
    if targets is not None and (isinstance(targets, bool) or not isinstance(targets, (int, np.integer)) or targets < 1):
        raise ValueError(f"targets: is {targets!r}; must be an integer >= 1")
    n = int(targets) if targets is not None else (20 if quick else 100)
    out = prepare_output(out, force)
    skipped = [msg for msg in (installed(s) for s in names) if msg]
    runnable = [s for s in names if s in SOLVERS and not installed(s)]
    # ring3 is the paper's arm (m = 19, 23, 29, unit segments): its rows are the paper arm's
    arms = ["paper", "constrained", "3d"] + [f"ring{k}" for k in segments if k != 3]
    hard_arms = {"paper", "constrained", f"ring{max(segments)}"}

    def fill(stage: str) -> dict:
        records = []
        for arm in arms:
            case = make_case(arm, seed)
            pts = random_targets(case, n, seed + 1)
            records += run_case(case, runnable, pts, seed, hard=arm in hard_arms, show_progress=show_progress)
        with open(os.path.join(stage, "records.jsonl"), "w") as fh:
            for r in records:
                fh.write(json.dumps(r, allow_nan=False) + "\n")
        rows = rows_from_records(records)
        timing = torchhd_timing(seed=seed, targets=10 if quick else 100) if TORCHHD in names and not installed(TORCHHD) else None
        from .plots import plot_compare_segments, plot_compare_time_displacement

        figures = []
        plot_compare_time_displacement(rows, os.path.join(stage, "time_displacement.png"))
        figures.append("time_displacement.png")
        plot_compare_segments(rows, os.path.join(stage, "time_segments.png"))
        figures.append("time_segments.png")
        report = {"seed": seed, "quick": bool(quick), "command": command, "targets": n, "segments": segments,
                  "solvers": runnable, "skipped": skipped, "versions": versions(), "rows": rows,
                  "skipped_cases": [{"arm": r["arm"], "solver": r["solver"], "reason": r["reason"]}
                                    for r in records if r["kind"] == "skipped"],
                  "hard": [{k: r[k] for k in ("arm", "solver", "name", "target", "displacement", "claimed", "valid",
                                              "time_s", "note")} for r in records if r["kind"] == "hard"],
                  "torchhd": timing, "figures": figures, "summary": summary_rows(rows)}
        return write_report(stage, "compare", report, render_markdown(report))

    return write_folder(out, fill, last=("compare.md", "compare.json"))
