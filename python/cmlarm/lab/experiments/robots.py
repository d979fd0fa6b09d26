"""Robots read from URDF reaching random targets (issue 20's evidence): per model and states per joint, the
share within the tolerance, the displacement, the time and the codebooks' memory, each reached configuration's
tip recomputed by PyBullet (and by Pinocchio where it is installed) from the record's URDF joint positions, and
the model's own continuous IK beside it where a peer offers one (the A1 leg's closed form; roboticstoolbox's
Panda ``ik_LM``, position only).

Targets: for the UR5 and the Panda, the tip of random joint positions drawn uniformly within the moving joints'
limits (the locks held), so reachable by the continuous arm; for an A1 leg, uniform in a trot's box under its
hip (0.12 m forward, 0.1 m sideways about the leg's plane, 0.1 m of height from 0.22 to 0.32 m below the hip
axis). One draw per (model, target seed), shared by every states count.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, List, Optional, Sequence

import numpy as np

from ...io.progress import progress
from ...legged.quadruped import leg_ik
from ...robots.models import MODELS, model, robot

#: The states per plane joint each model is measured with (the model's own settings last).
STATES = {"ur5-wrist": [48, 64, [96, 96, 64]], "panda-4": [48, 64, [96, 96, 64]],
          **{f"a1-{leg}": [[64, 128], [96, 192], [128, 256]] for leg in ("fr", "fl", "rr", "rl")}}
#: The trot box under a hip: forward, sideways about the leg's plane, height below the hip axis (metres).
BOX = {"forward": (-0.06, 0.06), "side": (-0.05, 0.05), "height": (-0.32, -0.22)}


@dataclasses.dataclass
class RobotEvaluation:
    """One (model, solver, states) row: reaches of `targets` targets, each from where the last one left the arm."""

    model: str
    solver: str
    states: object
    base_states: Optional[int]
    tolerance: float
    targets: int
    seed: int
    target_seed: int
    within: float  #: share of targets with the tip within the tolerance (by the solver's own record)
    displacement_median: float
    displacement_p95: float
    displacement_max: float
    time_median_s: float
    time_p90_s: float
    codebook_bytes: Optional[int]
    fk_error_pybullet_max: Optional[float]  #: max |tip(PyBullet, record's joint positions) - record's end effector|
    fk_error_pinocchio_max: Optional[float]
    within_by_pybullet: Optional[float]  #: the share within the tolerance with PyBullet's tip
    statuses: Dict[str, int]
    settings: Optional[dict] = None  #: the arm's settings (the model's, with the states of the row)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def require_pybullet() -> None:
    """ValueError with the install command when PyBullet, which recomputes every row's tips, is missing."""
    try:
        import pybullet  # noqa: F401
    except ImportError:
        raise ValueError("robots: the experiment recomputes every reach with PyBullet, which is not installed: "
                         "pip install 'cmlarm[robots]'") from None


def draw_targets(name: str, n: int, seed: int) -> np.ndarray:
    """(n, 3) targets of a model, in its URDF's root link's frame (module docstring)."""
    rng = np.random.default_rng(seed)
    if name.startswith("a1-"):
        arm = robot(name)
        g = arm.geometry
        o, axis, ref = np.array(g.origin), np.array(g.axis), np.array(g.reference)
        up = -ref  # the hip's "down" is the base's reference direction; the leg's plane is offset along axis x ref
        side = np.cross(axis, ref) * np.sign(g.offset)
        lo, hi = zip(BOX["forward"], BOX["side"], BOX["height"])
        f, s, h = (rng.uniform(a, b, n) for a, b in zip(lo, hi))
        return o + f[:, None] * axis + (abs(g.offset) + s)[:, None] * side + h[:, None] * up * 1.0
    from ...robots.urdf import read_chain

    m = model(name)
    chain = read_chain(m.path(), m.tip)
    q = {name_: np.full(n, v) for name_, v in m.lock}
    for j in chain.movable:
        if j.name in q:
            continue
        lo, hi = (j.lower, j.upper) if math.isfinite(j.lower) else (-math.pi, math.pi)
        q[j.name] = rng.uniform(lo, hi, n)
    return chain.tip_positions(q)


class PyBulletTip:
    """The tip's position by PyBullet (DIRECT mode, fixed base) for URDF joint positions by name."""

    def __init__(self, path: str, tip: str):
        import pybullet

        self.p = pybullet
        self.client = pybullet.connect(pybullet.DIRECT)
        self.body = pybullet.loadURDF(path, useFixedBase=True, physicsClientId=self.client)
        self.joints, self.tip = {}, None
        for k in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            info = pybullet.getJointInfo(self.body, k, physicsClientId=self.client)
            self.joints[info[1].decode()] = k
            if info[12].decode() == tip:
                self.tip = k
        if self.tip is None:
            raise ValueError(f"pybullet: no link {tip!r} in {path}")

    def __call__(self, q: Dict[str, float]) -> np.ndarray:
        for name, v in q.items():
            self.p.resetJointState(self.body, self.joints[name], v, physicsClientId=self.client)
        state = self.p.getLinkState(self.body, self.tip, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(state[4])

    def close(self) -> None:
        self.p.disconnect(self.client)


def pinocchio_tip(path: str, tip: str):
    """The tip's position by Pinocchio for joint positions by name, or None when Pinocchio is not installed."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    m = pin.buildModelFromUrdf(path)
    data, frame = m.createData(), m.getFrameId(tip)

    def fk(q: Dict[str, float]) -> np.ndarray:
        v = pin.neutral(m)
        for name, x in q.items():
            j = m.getJointId(name)
            if j < m.njoints:
                idx = m.joints[j].idx_q
                if m.joints[j].nq == 2:  # a continuous joint: (cos, sin)
                    v[idx:idx + 2] = (math.cos(x), math.sin(x))
                else:
                    v[idx] = x
        pin.framesForwardKinematics(m, data, v)
        return np.array(data.oMf[frame].translation)

    return fk


def _row(name: str, solver: str, states, base_states, tolerance, seed, target_seed, targets: np.ndarray,
         tips: List[np.ndarray], positions: List[Dict[str, float]], times: List[float], statuses: Dict[str, int],
         codebook_bytes) -> RobotEvaluation:
    m = model(name)
    path = m.path()
    bullet = PyBulletTip(path, m.tip)
    pin_fk = pinocchio_tip(path, m.tip)
    try:
        fb = np.array([bullet(q) for q in positions])
        fp = np.array([pin_fk(q) for q in positions]) if pin_fk else None
    finally:
        bullet.close()
    tips = np.array(tips)
    disp = np.linalg.norm(tips - targets, axis=1)
    return RobotEvaluation(
        model=name, solver=solver, states=states, base_states=base_states, tolerance=tolerance, targets=len(targets),
        seed=seed, target_seed=target_seed, within=float(np.mean(disp <= tolerance)),
        displacement_median=float(np.median(disp)), displacement_p95=float(np.percentile(disp, 95)),
        displacement_max=float(disp.max()), time_median_s=float(np.median(times)),
        time_p90_s=float(np.percentile(times, 90)), codebook_bytes=codebook_bytes,
        fk_error_pybullet_max=float(np.linalg.norm(fb - tips, axis=1).max()),
        fk_error_pinocchio_max=None if fp is None else float(np.linalg.norm(fp - tips, axis=1).max()),
        within_by_pybullet=float(np.mean(np.linalg.norm(fb - targets, axis=1) <= tolerance)), statuses=statuses)


def evaluate_cml(name: str, states, targets: np.ndarray, seed: int, target_seed: int,
                 show: bool = False) -> RobotEvaluation:
    """The model's arm with `states` per plane joint reaching every target in turn."""
    arm = robot(name, states=states, seed=seed)
    u = arm.urdf
    tips, positions, times, statuses = [], [], [], {}
    for t in progress(targets, label=f"{name} {states}", enabled=show, total=len(targets)):
        started = time.perf_counter()
        rec = arm.reach(t)
        times.append(time.perf_counter() - started)
        tips.append(np.array(rec.end_effector))
        positions.append({**u.lock, **dict(zip(rec.joint_names, rec.joint_positions))})
        statuses[rec.status] = statuses.get(rec.status, 0) + 1
    spec = arm.controller.arm.spec
    books = sum(s.states for s in spec.segments) + arm.geometry.states
    row = _row(name, "cml", states, arm.geometry.states, arm.tolerance, seed, target_seed, targets, tips, positions,
               times, statuses, int(books * spec.d * 8))
    row.settings = json_ready({**dict(model(name).settings), "states": states, "seed": seed, "d": spec.d})
    return row


def json_ready(value):
    """Tuples as lists, all the way down (a model's ranges)."""
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value


def evaluate_leg_ik(name: str, targets: np.ndarray, seed: int, target_seed: int) -> RobotEvaluation:
    arm = robot(name)
    chain = arm.urdf.chain
    tips, positions, times = [], [], []
    for t in targets:
        started = time.perf_counter()
        q = dict(zip(arm.urdf.joint_names, leg_ik(arm, t)))
        times.append(time.perf_counter() - started)
        positions.append(q)
        tips.append(chain.tip_positions({k: np.array([v]) for k, v in q.items()})[0])
    return _row(name, "closed-form", None, None, arm.tolerance, seed, target_seed, targets, tips, positions, times,
                {}, None)


def evaluate_ik_lm(name: str, targets: np.ndarray, seed: int, target_seed: int) -> Optional[RobotEvaluation]:
    """roboticstoolbox's Panda ``ik_LM`` on the position of panda_link8 (its 7 joints free, each solve from the
    last solution), or None when roboticstoolbox is not installed."""
    try:
        import roboticstoolbox as rtb
        from spatialmath import SE3
    except ImportError:
        return None
    arm = robot(name)
    panda = rtb.models.Panda()
    q = panda.qr.copy()
    names = [f"panda_joint{k}" for k in range(1, 8)]
    tips, positions, times = [], [], []
    for t in targets:
        started = time.perf_counter()
        sol = panda.ik_LM(SE3(*t), q0=q, end="panda_link8", mask=[1, 1, 1, 0, 0, 0])
        times.append(time.perf_counter() - started)
        qs, ok = (sol.q, sol.success) if hasattr(sol, "q") else (sol[0], sol[1])
        if ok:
            q = np.array(qs)
        positions.append({n: float(v) for n, v in zip(names, qs)})
        tips.append(np.array(panda.fkine(qs, end="panda_link8").t))
    return _row(name, "rtb-ik_LM", None, None, arm.tolerance, seed, target_seed, targets, tips, positions, times,
                {}, None)


def robots_evaluation(models: Sequence[str], targets: int, seed: int, target_seed: int,
                      show: bool = False) -> List[RobotEvaluation]:
    require_pybullet()
    for name in models:
        if model(name).pose_tip is not None:  # unknown names refused before any work too
            raise ValueError(f"models: '{name}' reaches poses: `cmlarm experiment pose`; this experiment's models reach "
                             f"points ({', '.join(STATES)})")
    rows: List[RobotEvaluation] = []
    for name in models:
        pts = draw_targets(name, targets, target_seed)
        for states in STATES[name]:
            rows.append(evaluate_cml(name, states, pts, seed, target_seed, show))
        if name.startswith("a1-"):
            rows.append(evaluate_leg_ik(name, pts, seed, target_seed))
        elif name == "panda-4":
            peer = evaluate_ik_lm(name, pts, seed, target_seed)
            if peer is not None:
                rows.append(peer)
    return rows


def table(rows: Sequence[dict]) -> str:
    """The rows as a markdown table."""
    out = ["| model | solver | states | d | base states | tolerance (mm) | within | displacement median / p95 / max (mm) | "
           "time median / p90 (ms) | codebooks (MiB) | FK vs PyBullet / Pinocchio (m, max) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mib = "" if r["codebook_bytes"] is None else f"{r['codebook_bytes'] / 2**20:.2f}"
        pin = "n/a" if r["fk_error_pinocchio_max"] is None else f"{r['fk_error_pinocchio_max']:.1e}"
        d = (r.get("settings") or {}).get("d", "")
        out.append(f"| {r['model']} | {r['solver']} | {r['states'] if r['states'] is not None else ''} | {d} | "
                   f"{r['base_states'] or ''} | {r['tolerance'] * 1e3:g} | {100 * r['within']:.1f} % | "
                   f"{r['displacement_median'] * 1e3:.2f} / {r['displacement_p95'] * 1e3:.2f} / "
                   f"{r['displacement_max'] * 1e3:.2f} | {r['time_median_s'] * 1e3:.2f} / {r['time_p90_s'] * 1e3:.2f} | "
                   f"{mib} | {r['fk_error_pybullet_max']:.1e} / {pin} |")
    return "\n".join(out) + "\n"


__all__ = ["MODELS", "RobotEvaluation", "draw_targets", "leg_ik", "robots_evaluation", "table"]
