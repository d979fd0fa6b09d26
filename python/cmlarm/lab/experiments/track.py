"""The tracking experiment (issue 19's evidence): arms following paths one tick at a time, by
cmlarm's tracking tick, by a reach per tick (the controller before tracking), by roboticstoolbox's
``ik_LM`` warm-started from the previous tick's joints and snapped to the arm's states, and by the
minimum-change optimum (every configuration enumerated, where the arm has at most 4e5).

Every follower returns one configuration (state indices; the 3D arm's base first) per tick and the
tick's latency; the scoring is this module's own: forward kinematics of the states' angles by
:mod:`cmlarm.arm.kinematics`, state steps counted here, the limits by the comparison's analytic check."""

from __future__ import annotations

import time
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ...io.progress import progress
from ...arm.arm3d import Arm3D
from ...arm.controller import make_controller
from ...arm.kinematics import split
from ..records import TrackEvaluation
from ..compare.cases import Case, make_case
from ..compare.scoring import TOLERANCE, forward, violation
from .track_paths import NAMES, TICKS, arm_paths

#: Arms whose configurations the optimum enumerates.
OPTIMUM_LIMIT = 4e5
SOLVERS = ("track", "reach", "optimum", "rtb-lm")

# Per tick: the configuration's indices, the wall latency in seconds, and (cmlarm's ticks) the CPU time.
Ticks = Tuple[List[List[int]], List[float], Optional[List[float]]]


def _angles(case: Case, indices: Sequence[int]) -> List[float]:
    """Absolute angles (3D: azimuth first) of a configuration's indices."""
    plane = [float(case.node_angles[k][i]) for k, i in enumerate(indices[case.dims == 3:])]
    return ([float(case.base_angles[indices[0]])] if case.dims == 3 else []) + plane


def _sizes_rings(case: Case) -> Tuple[List[int], List[bool]]:
    sizes = [len(a) for a in case.node_angles]
    rings = list(case.ring)
    if case.dims == 3:
        sizes, rings = [len(case.base_angles)] + sizes, [True] + rings
    return sizes, rings


def _steps(a: Sequence[int], b: Sequence[int], sizes: Sequence[int], rings: Sequence[bool]) -> np.ndarray:
    """Per factor, the state steps from a to b (rings the shorter way)."""
    d = np.abs(np.asarray(a) - np.asarray(b))
    return np.where(rings, np.minimum(d, np.asarray(sizes) - d), d)


def follow_track(case: Case, method: str, path: np.ndarray, seed: int) -> Ticks:
    """cmlarm's tracking tick (Controller.track; Arm3D.track for the 3D arm)."""
    if case.dims == 3:
        arm3 = Arm3D(case.preset, base_states=len(case.base_angles), method=method, seed=seed)
        recs = list(arm3.follow(path))
        return [r.indices for r in recs], [r.latency_s for r in recs], None  # the plane tick's CPU time is not the tick's
    ctl = make_controller(case.preset, method=method, seed=seed)
    recs = list(ctl.follow(path))
    return [list(r.indices) for r in recs], [r.latency_s for r in recs], [r.cpu_s for r in recs]


def follow_reach(case: Case, method: str, path: np.ndarray, seed: int) -> Ticks:
    """A point reach per tick, chained (the controller before tracking)."""
    if case.dims == 3:
        arm3 = Arm3D(case.preset, base_states=len(case.base_angles), method=method, seed=seed)
        out, lat = [], []
        for t in path:
            t0 = time.perf_counter()
            out.append(arm3.reach(t).indices)
            lat.append(time.perf_counter() - t0)
        return out, lat, None
    ctl = make_controller(case.preset, method=method, seed=seed)
    out, lat = [], []
    for t in path:
        t0 = time.perf_counter()
        out.append(list(ctl.reach(t).indices))
        lat.append(time.perf_counter() - t0)
    return out, lat, None


def _plane_table(case: Case) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every configuration of the plane arm: indices, end effector (this module's kinematics), validity."""
    grids = np.meshgrid(*[np.arange(len(a)) for a in case.node_angles], indexing="ij")
    idx = np.stack([g.ravel() for g in grids], axis=1)
    angles = np.stack([case.node_angles[k][idx[:, k]] for k in range(idx.shape[1])], axis=1)
    ends = np.stack([np.sum(case.lengths * np.cos(angles), axis=1), np.sum(case.lengths * np.sin(angles), axis=1)], 1)
    base = [0.0] * (case.dims == 3)  # violation() takes a whole pose: the 3D arm's azimuth first
    valid = np.array([violation(case, base + list(a)) == "" for a in angles]) if case.constrained else np.ones(len(idx), bool)
    return idx, ends, valid


def follow_optimum(case: Case, path: np.ndarray) -> Tuple[List[List[int]], List[float], List[bool]]:
    """The minimum-change rule by enumeration, chained from the arm's start: among every valid configuration
    within the tolerance of the target, the fewest state steps from the last (ties: the nearest); when none is,
    the same among those within the tolerance of the nearest point within the arm's bounds (a target beyond
    the reach), else the nearest. The 3D arm's base takes the state nearest the azimuth (as cmlarm's does) and
    its plane the tolerance less the chord that leaves. Also returns, per tick, whether any configuration is
    within the tolerance of the target."""
    idx, ends, valid = _plane_table(case)
    plane_sizes = np.array([len(a) for a in case.node_angles])
    rings = np.array(case.ring)
    cur = np.array(case.start_indices[case.dims == 3:])
    out, reachable = [], []
    for t in path:
        tol, prefix, goal = TOLERANCE, [], np.asarray(t, float)
        if case.dims == 3:
            azimuth, plane = split(goal)
            base = int(case.base_cml.nearest_node(azimuth))
            chord = 2 * plane[0] * abs(np.sin((case.base_angles[base] - azimuth) / 2))
            tol, prefix, goal = TOLERANCE - chord, [base], np.array(plane)
        dist = np.linalg.norm(ends - goal, axis=1)
        ok = valid & (dist <= tol)
        reachable.append(bool(ok.any()))
        if not ok.any():
            ok = valid & (np.linalg.norm(ends - np.asarray(case.arm.bounds.nearest(goal)), axis=1) <= tol)
        d = np.abs(idx - cur)
        steps = np.where(rings, np.minimum(d, plane_sizes - d), d).sum(axis=1)
        if ok.any():
            order = np.lexsort((dist[ok], steps[ok]))
            cur = idx[ok][order[0]]
        else:
            cur = idx[valid][int(np.argmin(dist[valid]))]
        out.append(prefix + [int(v) for v in cur])
    return out, [0.0] * len(out), reachable


def follow_rtb(case: Case, path: np.ndarray, seed: int) -> Ticks:
    """roboticstoolbox's ik_LM from the previous tick's (continuous) joints, each answer snapped to the
    nearest states (the comparison's rtb-lm solver)."""
    from ..compare.solvers import rtb_lm

    solve = rtb_lm.make(case, seed, path)
    q = list(case.start)
    out, lat = [], []
    for t in path:
        s = solve(t, q)
        if s.angles is not None:
            q = list(s.angles)
        t0 = time.perf_counter()
        plane = [int(c.nearest_node(float(a))) for c, a in zip(case.cmls, q[case.dims == 3:])]
        base = [int(case.base_cml.nearest_node(float(q[0])))] if case.dims == 3 else []
        lat.append(s.time_s + time.perf_counter() - t0)
        out.append(base + plane)
    return out, lat, None


def score(case: Case, path: np.ndarray, configs: List[List[int]], latency: List[float],
          reachable: Sequence[bool], cpu: Optional[List[float]] = None) -> Dict[str, Optional[float]]:
    """The figures of one follower on one path."""
    sizes, rings = _sizes_rings(case)
    prev = list(case.start_indices)
    disp, steps, jumps, base_steps, bad = [], [], [], [], 0
    for t, c in zip(path, configs):
        angles = _angles(case, c)
        disp.append(float(np.linalg.norm(forward(case, angles) - np.asarray(t, float))))
        per = _steps(prev, c, sizes, rings)
        steps.append(int(per.sum()))
        jumps.append(int(per[case.dims == 3:].max()) > 2)
        base_steps.append(int(per[0]) if case.dims == 3 else 0)
        bad += violation(case, angles) != ""
        prev = list(c)
    disp_a, lat = np.array(disp), np.array(latency) * 1e3
    reach = np.asarray(reachable, bool)
    return {"ticks": len(configs), "reachable_ticks": int(reach.sum()),
            "within_reachable": float(np.mean(disp_a[reach] <= TOLERANCE)) if reach.any() else float("nan"),
            "displacement_mean": float(disp_a.mean()), "state_steps_per_tick": float(np.mean(steps)),
            "jump_ticks": int(np.sum(jumps)), "base_steps_per_tick": float(np.mean(base_steps)),
            "violations": int(bad), "latency_ms_p50": float(np.median(lat)), "latency_ms_p99": float(np.percentile(lat, 99)),
            "latency_ms_max": float(lat.max()),
            "cpu_ms_p50": None if cpu is None else float(np.median(cpu) * 1e3),
            "cpu_ms_p99": None if cpu is None else float(np.percentile(cpu, 99) * 1e3)}


def _reachable_by_bounds(case: Case, path: np.ndarray) -> List[bool]:
    """Where the arm's configurations are not enumerated: the target within the plane arm's bounds."""
    bounds = case.arm.bounds
    return [bool(bounds.contains(split(t)[1] if case.dims == 3 else t)) for t in path]


def tracking(arms: Sequence[str], methods: Sequence[str], solvers: Sequence[str] = SOLVERS, seed: int = 0,
             path_seed: int = 1, ticks: int = TICKS, show_progress: bool = False,
             paths: Optional[Sequence[str]] = None) -> List[TrackEvaluation]:
    """One record per arm, path (of `paths`; None: all five) and follower (cmlarm's followers once per method)."""
    records: List[TrackEvaluation] = []
    for arm in arms:
        case = make_case(arm, seed=seed)
        drawn = arm_paths(arm, float(np.sum(case.lengths)), path_seed, ticks)
        for name in progress([n for n in drawn if paths is None or n in paths], f"track {arm}", enabled=show_progress):
            path = drawn[name]
            enumerable = case.configurations <= OPTIMUM_LIMIT
            optimum = follow_optimum(case, path) if enumerable else None
            reachable = optimum[2] if optimum else _reachable_by_bounds(case, path)
            runs: List[Tuple[str, str, Callable[[], Ticks]]] = []
            for method in methods:
                if "track" in solvers:
                    runs.append(("track", method, lambda m=method: follow_track(case, m, path, seed)))
                if "reach" in solvers:
                    runs.append(("reach", method, lambda m=method: follow_reach(case, m, path, seed)))
            if "optimum" in solvers and optimum:
                runs.append(("optimum", "", lambda: (optimum[0], optimum[1], None)))
            if "rtb-lm" in solvers:
                runs.append(("rtb-lm", "", lambda: follow_rtb(case, path, seed)))
            for solver, method, run in runs:
                configs, latency, cpu = run()
                records.append(TrackEvaluation(arm=arm, path=name, solver=solver, method=method, seed=seed,
                                               path_seed=path_seed, configurations=case.configurations,
                                               **score(case, path, configs, latency, reachable, cpu)))
    return records


__all__ = ["NAMES", "OPTIMUM_LIMIT", "SOLVERS", "follow_optimum", "follow_reach", "follow_rtb", "follow_track",
           "score", "tracking"]


def _name(r: dict) -> str:
    return r["solver"] + (f" ({r['method']})" if r["method"] else "")


def table(records: Sequence[dict]) -> str:
    """The tracking experiment's records as markdown: per arm, per path, one row per follower, with its state
    steps per tick against the optimum's where there is one."""
    lines = []
    for arm in dict.fromkeys(r["arm"] for r in records):
        rows = [r for r in records if r["arm"] == arm]
        lines += [f"### {arm} ({rows[0]['configurations']:.3g} configurations)", "",
                  "| path | follower | within the tolerance (reachable ticks) | mean displacement | state steps per tick "
                  "(x optimum) | ticks with a jump > 2 states | latency p50 / p99 / max (ms) | CPU p50 / p99 (ms) |",
                  "|---|---|---|---|---|---|---|---|"]
        for path in dict.fromkeys(r["path"] for r in rows):
            here = [r for r in rows if r["path"] == path]
            best = next((r for r in here if r["solver"] == "optimum"), None)
            for r in here:
                ratio = f" ({r['state_steps_per_tick'] / best['state_steps_per_tick']:.2f}x)" if best and best[
                    "state_steps_per_tick"] > 0 else ""
                within = "n/a" if r["within_reachable"] is None or r["within_reachable"] != r["within_reachable"] else \
                    f"{100 * r['within_reachable']:.1f} % ({r['reachable_ticks']})"
                latency = "-" if r["solver"] == "optimum" else \
                    f"{r['latency_ms_p50']:.3f} / {r['latency_ms_p99']:.2f} / {r['latency_ms_max']:.1f}"
                cpu = "-" if r.get("cpu_ms_p50") is None else f"{r['cpu_ms_p50']:.3f} / {r['cpu_ms_p99']:.2f}"
                lines.append(f"| {path} | {_name(r)} | {within} | {r['displacement_mean']:.4f} | "
                             f"{r['state_steps_per_tick']:.3f}{ratio} | {r['jump_ticks']} | {latency} | {cpu} |")
        lines.append("")
    return "\n".join(lines)
