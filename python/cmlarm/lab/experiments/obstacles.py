"""``cmlarm experiment obstacles``: reaches among random scenes against the enumerated answer (3-segment arms),
on the six-segment ring arm (too many configurations to enumerate) beside OMPL, and the 3D arm among spheres
(``3d``) and among boxes (``3d-boxes``), reaching, and tracking a moving target among both (``3d-track``).

For each scene (1-8 circles and boxes, none within 0.4 of the base, the arm's start clear), every configuration
of the arm is enumerated, free or not (its pose clear of every obstacle, the arm's limits kept), and a
breadth-first search from the start over free configurations and free single-state moves (one segment along
its CML's graph, the motion checked as the controller checks it: ``Controller.free_motion``) gives, for every
target, whether some configuration within the tolerance can be got to, and the fewest state steps to one. The
controller then reaches each target from the same start. Targets: uniform in the arm's reach (the constrained
arm's: above the floor), some reachable, some not. Every record carries its scene and the executed trajectory
(absolute angles), so that a collision check of one's own can go over every pose and motion of the benchmark."""

from __future__ import annotations

import dataclasses
import math
import time
from typing import List, Optional, Sequence

import numpy as np

from ... import _core
from ...arm.controller import make_controller, reach_record
from ...io.progress import progress
from ...scenes.planar import scene_from_dict
from .obstacles_ompl import OMPL_SECONDS, ompl_reach, ompl_reach_3d, seed_ompl
from .obstacles_scenes import free_graph, random_boxes, random_scene, random_spheres

#: the arms this experiment runs, and those whose every configuration it enumerates (3 segments)
ARMS = ("paper", "constrained", "ring6", "3d", "3d-boxes", "3d-track", "track")


ENUMERATED = ("paper", "constrained")


OMPL_ARMS = ("paper", "constrained", "ring6", "3d", "3d-boxes")


@dataclasses.dataclass
class ObstacleReach:
    """One target of one scene: the enumerated answer and the controller's (JSON-able)."""

    arm: str
    scene: int
    obstacles: int
    target: List[float]
    reachable: Optional[bool]  #: some configuration within the tolerance can be got to, by the enumeration (None: not enumerated)
    optimum_steps: Optional[int]  #: the fewest single-state steps to one
    status: str
    steps: int  #: the controller's state steps (each segment's steps summed; the 3D arm: its record's poses less one)
    schedule: str
    displacement: float
    seconds: float
    free_configurations: Optional[int]  #: of the arm's configurations, those the breadth-first search got to
    ompl: Optional[dict] = None  #: RRTConnect (ompl_reach) to the optimum's configuration, or where not enumerated
    #: to the controller's, where it runs
    scene_spec: Optional[dict] = None  #: the scene (the file's shape)
    lengths: Optional[List[float]] = None
    tolerance: Optional[float] = None
    #: the executed poses, each link's absolute angle (the 3D arm: the base's angle first), to 1e-10 rad
    trajectory_rad: Optional[List[List[float]]] = None
    min_change: bool = False  #: the controller's ReachConfig.min_change
    base_order: Optional[str] = None  #: the 3D arm: how its turn and its plane's motion were played (BaseTurn.order)
    reason: Optional[str] = None  #: the controller's reason (why a reach was blocked, say)
    #: the 3D arm: the target lies within the link radius of an obstacle (no pose puts the hand on it)
    target_inside: Optional[bool] = None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def obstacle_reaches(arms: Sequence[str], scenes: int, targets: int, seed: int, target_seed: int,
                     show: bool = False, with_ompl: bool = True, min_change: bool = False) -> List[ObstacleReach]:
    """`scenes` random scenes per arm, `targets` targets each; the FPE basis seeded `seed`, scenes and targets
    `target_seed`; with_ompl: RRTConnect beside it on the reachable targets of OMPL_ARMS (OMPL seeded
    `target_seed`, seed_ompl); min_change: the
    controllers' ReachConfig.min_change (the accepted configuration that changes the arm least)."""
    with_ompl = with_ompl and any(a in OMPL_ARMS for a in arms)
    if with_ompl:
        seed_ompl(target_seed)
    unknown = [a for a in arms if a not in ARMS]
    if unknown:
        raise ValueError(f"arms: {unknown} are not among this experiment's: {', '.join(ENUMERATED)} (3 segments, "
                         f"enumerated) and {', '.join(a for a in ARMS if a not in ENUMERATED)} (not enumerated)")
    rng = np.random.default_rng(target_seed)
    out = []
    for name in arms:
        for s in progress(range(scenes), f"obstacles {name}", enabled=show, total=scenes):
            if name in ("3d", "3d-boxes"):
                out.extend(_reaches_3d(rng, s, targets, seed, min_change, boxes=name == "3d-boxes", with_ompl=with_ompl))
                continue
            if name == "3d-track":
                out.extend(_ticks_3d(rng, s, targets, seed, min_change))
                continue
            if name == "track":
                out.extend(_ticks_2d(rng, s, targets, seed, min_change))
                continue
            ctl = make_controller(name, seed=seed, min_change=min_change)
            arm, tol = ctl.arm, ctl.config.tolerance
            start = list(ctl.current)
            while True:
                d = random_scene(rng, arm.reach, int(rng.integers(1, 9)))
                if scene_from_dict(d).free(arm.joints(start)):
                    break
            ctl.scene = scene_from_dict(d)
            enumerated = name in ENUMERATED
            dist = free_graph(ctl) if enumerated else {tuple(start): 0}
            configs = list(dist)
            ends = np.array([arm.end_effector(list(c)) for c in configs])
            steps_to = np.array([dist[c] for c in configs])
            for _ in range(targets):
                t = rng.uniform(-arm.reach, arm.reach, 2)
                if name == "constrained":
                    t[1] = abs(t[1])
                near = np.linalg.norm(ends - t, axis=1) <= tol
                ctl.set_current(start)
                began = time.perf_counter()
                r = ctl.reach(t)
                seconds = time.perf_counter() - began
                sizes = arm.sizes
                steps = 0
                for a, b in zip(r.trajectory, r.trajectory[1:]):
                    for k, (i, j) in enumerate(zip(a, b)):
                        diff = abs(i - j)
                        steps += min(diff, sizes[k] - diff) if arm.spec.segments[k].ring else diff
                rec = reach_record(ctl, r)
                planner, goal = None, None
                if enumerated and near.any():  # to the configuration of the optimum
                    goal = configs[int(np.flatnonzero(near)[np.argmin(steps_to[near])])]
                elif not enumerated and r.status == _core.ReachStatus.reached:  # to the controller's
                    goal = r.trajectory[-1]
                if with_ompl and name in OMPL_ARMS and goal is not None:
                    ctl.set_current(start)
                    planner = ompl_reach(ctl, list(goal))
                reachable = bool(near.any()) if enumerated else None
                out.append(ObstacleReach(name, s, len(d["obstacles"]), [float(v) for v in t], reachable,
                                         int(steps_to[near].min()) if enumerated and near.any() else None,
                                         str(r.status), int(steps), r.schedule, float(r.displacement), seconds,
                                         len(configs) if enumerated else None, planner, d, list(rec["lengths"]),
                                         float(rec["tolerance"]), _rounded(rec["trajectory_rad"]),
                                         bool(min_change), None, r.reason))
    return out


def _rounded(poses) -> List[List[float]]:
    """Angles to 1e-10 rad (some 1e-10 of a unit at the hand: far below any check's tolerance), for smaller records."""
    return [[round(float(v), 10) for v in q] for q in poses]


def _reaches_3d(rng: np.random.Generator, scene: int, targets: int, seed: int, min_change: bool,
                boxes: bool = False, with_ompl: bool = False) -> List[ObstacleReach]:
    """One scene of 1-8 spheres (boxes: boxes) about the 3D arm (the constrained arm on a 360-state base),
    `targets` targets uniform in the half ball of its reach above the floor, each from the arm's start; with_ompl:
    RRTConnect (ompl_reach_3d) to the configuration the arm reached, on every target it reached."""
    from ...arm.arm3d import Arm3D
    from ...cli.options import CLI_BASE_STATES

    arm = Arm3D(base_states=CLI_BASE_STATES, seed=seed, min_change=min_change)
    reach = arm.controller.arm.reach
    standing = arm.pose(arm.controller.current, arm.base.node_angles[arm.base_index])
    while True:
        d = (random_boxes if boxes else random_spheres)(rng, reach, int(rng.integers(1, 9)))
        if scene_from_dict(d).free(standing):
            break
    arm.scene = scene_from_dict(d)
    out = []
    for _ in range(targets):
        t = rng.uniform([-reach, -reach, 0.0], [reach, reach, reach])
        while np.linalg.norm(t) > reach:
            t = rng.uniform([-reach, -reach, 0.0], [reach, reach, reach])
        arm.reset()
        start = [int(arm.base_index)] + [int(i) for i in arm.controller.current]
        began = time.perf_counter()
        rec = arm.reach(t).to_dict()
        seconds = time.perf_counter() - began
        planner = ompl_reach_3d(arm, start, rec["indices"]) if with_ompl and rec["status"] == "reached" else None
        out.append(ObstacleReach("3d-boxes" if boxes else "3d", scene, len(d["obstacles"]), [float(v) for v in t], None, None, rec["status"],
                                 int(rec["steps"]), rec["schedule"], float(rec["displacement"]), seconds, None, planner, d,
                                 list(rec["lengths"]), float(rec["tolerance"]), _rounded(rec["trajectory_rad"]),
                                 bool(min_change), rec["base_order"], rec["reason"],
                                 arm.scene.first_contact(np.array([t, t])) >= 0))
    return out


def _ticks_2d(rng: np.random.Generator, scene: int, ticks: int, seed: int, min_change: bool) -> List[ObstacleReach]:
    """One scene of 1-8 circles and boxes (random_scene's) about the paper arm, the arm tracking `ticks` targets
    along half a circle about its base (radius 0.3-0.9 of its reach), from its start, tick after tick; half the
    obstacles (rounded up) moved to lie by the path (their centres within 0.4 of a point of it along each axis,
    none within 0.4 of the base), so that the ticks go round them. One record per tick: its latency as
    `seconds`, its search as `schedule`."""
    from ...records.track import Track

    ctl = make_controller("paper", seed=seed, min_change=min_change)
    reach = ctl.arm.reach
    start = list(ctl.current)
    rho, a0 = rng.uniform(0.3, 0.9) * reach, rng.uniform(-math.pi, math.pi)
    path = [[rho * math.cos(a), rho * math.sin(a)] for a in a0 + math.pi * np.arange(ticks) / max(1, ticks - 1)]
    while True:
        d = random_scene(rng, reach, int(rng.integers(1, 9)))
        for o in d["obstacles"][: (len(d["obstacles"]) + 1) // 2]:  # by the path
            o["center"] = (np.asarray(path[int(rng.integers(0, ticks))]) + rng.uniform(-0.4, 0.4, 2)).tolist()
        among = scene_from_dict(d)
        if among.free(ctl.arm.joints(start)) and all(o.distance([0.0, 0.0]) > 0.4 for o in among.obstacles):
            break
    ctl.scene = among
    out = []
    for t in path:
        rec = Track.build(ctl, ctl.track(t)).to_dict()
        out.append(ObstacleReach("track", scene, len(d["obstacles"]), [float(v) for v in t], None, None,
                                 rec["status"], int(rec["steps"]), f"tick ({rec['search']}): {rec['schedule']}", float(rec["displacement"]),
                                 float(rec["latency_s"]), None, None, d, list(ctl.arm.lengths), float(rec["tolerance"]),
                                 _rounded(rec["trajectory_rad"]), bool(min_change), None, rec["reason"],
                                 among.first_contact(np.array([t, t])) >= 0))
    return out


def _ticks_3d(rng: np.random.Generator, scene: int, ticks: int, seed: int, min_change: bool) -> List[ObstacleReach]:
    """One scene of 1-8 obstacles about the 3D arm (as _reaches_3d's; each a sphere or a box, the number of
    spheres drawn uniformly), the arm tracking `ticks` targets along a quarter turn about its axis (at 0.3-0.75
    of its reach from the axis, 0.1-0.6 of it high), from its start, tick after tick; half the obstacles (rounded
    up) moved to lie by the path (their centres within 0.4 of a point of it along each axis), so that the ticks
    go round them. One record per tick: its latency as `seconds`, its search as `schedule`."""
    from ...arm.arm3d import Arm3D
    from ...cli.options import CLI_BASE_STATES

    arm = Arm3D(base_states=CLI_BASE_STATES, seed=seed, min_change=min_change)
    reach = arm.controller.arm.reach
    standing = arm.pose(arm.controller.current, arm.base.node_angles[arm.base_index])
    rho, height, a0 = rng.uniform(0.3, 0.75) * reach, rng.uniform(0.1, 0.6) * reach, rng.uniform(-math.pi, math.pi)
    path = [[rho * math.cos(a), rho * math.sin(a), height]
            for a in a0 + 0.5 * math.pi * np.arange(ticks) / max(1, ticks - 1)]
    while True:
        n = int(rng.integers(1, 9))
        k = int(rng.integers(0, n + 1))
        obstacles = random_spheres(rng, reach, k)["obstacles"] + random_boxes(rng, reach, n - k)["obstacles"]
        for o in obstacles[: (n + 1) // 2]:  # by the path
            o["center"] = (np.asarray(path[int(rng.integers(0, ticks))]) + rng.uniform(-0.4, 0.4, 3)).tolist()
        d = {"link_radius": 0.05, "obstacles": obstacles}
        among = scene_from_dict(d)
        if among.free(standing) and all(o.solid().segment_distance(np.zeros(3), np.zeros(3)) > 0.6
                                        for o in among.obstacles):
            break
    arm.scene = among
    out = []
    for t in path:
        rec = arm.track(t).to_dict()
        out.append(ObstacleReach("3d-track", scene, len(d["obstacles"]), [float(v) for v in t], None, None,
                                 rec["status"], int(rec["steps"]), f"tick ({rec['search']}): {rec['schedule']}", float(rec["displacement"]),
                                 float(rec["latency_s"]), None, None, d, list(arm.controller.arm.lengths),
                                 float(rec["tolerance"]), _rounded(rec["trajectory_rad"]), bool(min_change),
                                 rec.get("base_order"), rec["reason"], among.first_contact(np.array([t, t])) >= 0))
    return out


def summary(records: Sequence[dict]) -> List[dict]:
    """Per arm: the reachable targets reached (every target, where not enumerated), what became of the others,
    steps against the optimum, time; OMPL's beside it where it ran."""
    rows = []
    for name, change in sorted({(r["arm"], bool(r.get("min_change"))) for r in records}):
        rs = [r for r in records if r["arm"] == name and bool(r.get("min_change")) == change]
        enumerated = all(r["reachable"] is not None for r in rs)
        yes = [r for r in rs if r["reachable"]] if enumerated else rs
        no = [r for r in rs if not r["reachable"]] if enumerated else [r for r in rs if r["status"] != "reached"]
        reached = [r for r in yes if r["status"] == "reached"]
        ratio = [r["steps"] / r["optimum_steps"] for r in reached if r["optimum_steps"]]
        rows.append({
            "arm": name, "min_change": change, "targets": len(rs), "enumerated": enumerated,
            "reachable": len(yes) if enumerated else None,
            "reached_share": len(reached) / len(yes) if yes else None,
            "unreachable_statuses": {s: sum(r["status"] == s for r in no) for s in sorted({r["status"] for r in no})},
            "unreachable_reached": sum(r["status"] == "reached" for r in no) if enumerated else None,
            "steps_ratio_median": float(np.median(ratio)) if ratio else None,
            "steps_ratio_p90": float(np.percentile(ratio, 90)) if ratio else None,
            "steps_ratio_within_1_2": float(np.mean(np.array(ratio) <= 1.2)) if ratio else None,
            # motions round the obstacles: the CMLs blocked where the arm would collide, or the A* search
            "rounds": sum("round the obstacles (" in r["schedule"] for r in rs),
            "detours": sum("detour (" in r["schedule"] for r in rs),
            "seconds_median": float(np.median([r["seconds"] for r in rs])),
            "seconds_p90": float(np.percentile([r["seconds"] for r in rs], 90)),
        })
        orders = [r.get("base_order") for r in rs if r.get("base_order")]
        if orders:
            rows[-1]["base_orders"] = {o: orders.count(o) for o in sorted(set(orders))}
        inside = [r for r in rs if r.get("target_inside")]
        if any(r.get("target_inside") is not None for r in rs):
            rows[-1]["targets_inside"] = len(inside)
            rows[-1]["targets_inside_reached"] = sum(r["status"] == "reached" for r in inside)
        planned = [r for r in rs if r.get("ompl")]
        if planned:
            solved = [r for r in planned if r["ompl"]["solved"]]
            clear = [r for r in solved if r["ompl"]["snapped_free"]]
            to = [r["optimum_steps"] if enumerated else r["steps"] for r in clear]
            rows[-1].update({
                "ompl_targets": len(planned), "ompl_goal": "optimum" if enumerated else "controller",
                "ompl_solved_share": len(solved) / len(planned),
                "ompl_snapped_free_share": len(clear) / max(1, len(solved)),
                "ompl_seconds_median": float(np.median([r["ompl"]["seconds"] for r in planned])),
                "cml_seconds_median_same_targets": float(np.median([r["seconds"] for r in planned])),
                # its clear snapped paths' steps over the optimum's (enumerated) or the controller's
                "ompl_steps_ratio_median": float(np.median([r["ompl"]["steps"] / n for r, n in zip(clear, to) if n]))
                if any(to) else None,
            })
    return rows


def table(rows: Sequence[dict]) -> str:
    """The summary rows as a markdown table."""
    lines = ["| arm | targets | reachable (enumerated) | reached of those | unreachable: statuses | steps / optimum "
             "median, p90; share within 1.2x | round the obstacles: CMLs, A* | time median, p90 (ms) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        share = "-" if r["reached_share"] is None else f"{100 * r['reached_share']:.1f} %"
        if not r["enumerated"]:
            share += " of all"
        ratio = "-" if r["steps_ratio_median"] is None else (f"{r['steps_ratio_median']:.2f}, {r['steps_ratio_p90']:.2f}; "
                                                             f"{100 * r['steps_ratio_within_1_2']:.1f} %")
        statuses = ", ".join(f"{k} {v}" for k, v in r["unreachable_statuses"].items()) or "-"
        reachable = r["reachable"] if r["enumerated"] else "not enumerated"
        arm = r["arm"] + (" (min_change)" if r.get("min_change") else "")
        lines.append(f"| {arm} | {r['targets']} | {reachable} | {share} | {statuses} | {ratio} | "
                     f"{r['rounds']}, {r['detours']} | {1e3 * r['seconds_median']:.1f}, {1e3 * r['seconds_p90']:.1f} |")
    for r in rows:
        said = []
        if "base_orders" in r:
            said.append("the base's turn and the plane's motion played "
                        + ", ".join(f"{o} {n}" for o, n in r["base_orders"].items()) + " times")
        if "targets_inside" in r:
            said.append(f"{r['targets_inside']} targets within the link radius of an obstacle (no pose puts the hand on "
                        f"them; {r['targets_inside_reached']} reached within the tolerance)")
        if said:
            lines += ["", f"{r['arm']}: " + "; ".join(said) + "."]
        if "ompl_targets" in r:
            goal, kind = (("the optimum's", "reachable targets") if r["ompl_goal"] == "optimum"
                          else ("the controller's", "targets the controller reached"))
            ratio = "-" if r["ompl_steps_ratio_median"] is None else f"{r['ompl_steps_ratio_median']:.2f}"
            lines.append("")
            arm = r["arm"] + (" (min_change)" if r.get("min_change") else "")
            lines.append(f"{arm}, OMPL RRTConnect on the same {r['ompl_targets']} {kind} (to {goal} "
                         f"configuration, {OMPL_SECONDS:g} s each): solved {100 * r['ompl_solved_share']:.1f} %, its "
                         f"snapped paths clear {100 * r['ompl_snapped_free_share']:.1f} %, their steps over "
                         f"{goal.replace(' configuration', '')} median {ratio}; time median "
                         f"{1e3 * r['ompl_seconds_median']:.1f} ms against the controller's "
                         f"{1e3 * r['cml_seconds_median_same_targets']:.1f} ms on those targets.")
    return "\n".join(lines) + "\n"
