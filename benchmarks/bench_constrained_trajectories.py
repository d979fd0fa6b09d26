"""10,000 chained reaches of the constrained arm (and the 3D arm) to random targets, reachable and not:
every pose of every trajectory checked for floor contact and self-crossing by an analytic check written
here (not the library's), and every step for moving each segment at most one state along its graph.

    python benchmarks/bench_constrained_trajectories.py [--reaches 10000] [--seed 11] [--out FILE.json]

Targets (seeds explicit): 90 % random accessible grid points of the arm's quadrant, 5 % beyond its reach
(r in [2.6, 3.5] above the floor), 5 % below the floor (y in [-1, 0)); in a shuffled order.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

import cmlarm
from cmlarm.io.progress import progress
from cmlarm.lab.targets import arm_grid


def joints(lengths, angles):
    pts = [(0.0, 0.0)]
    for l, a in zip(lengths, angles):
        x, y = pts[-1]
        pts.append((x + l * math.cos(a), y + l * math.sin(a)))
    return pts


def cross(p, q, r, s):
    """Proper or touching intersection of segments pq and rs."""
    def orient(a, b, c):
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return 0 if abs(v) < 1e-12 else (1 if v > 0 else -1)

    def on(a, b, c):
        return min(a[0], b[0]) - 1e-12 <= c[0] <= max(a[0], b[0]) + 1e-12 and \
            min(a[1], b[1]) - 1e-12 <= c[1] <= max(a[1], b[1]) + 1e-12

    o1, o2, o3, o4 = orient(p, q, r), orient(p, q, s), orient(r, s, p), orient(r, s, q)
    if o1 != o2 and o3 != o4:
        return True
    return (o1 == 0 and on(p, q, r)) or (o2 == 0 and on(p, q, s)) or (o3 == 0 and on(r, s, p)) or (o4 == 0 and on(r, s, q))


def pose_faults(lengths, angles):
    pts = joints(lengths, angles)
    floor = any(y < -1e-9 for _, y in pts[1:])
    links = list(zip(pts, pts[1:]))
    crossing = any(cross(*links[i], *links[j]) for i in range(len(links)) for j in range(i + 2, len(links)))
    for i in range(len(links) - 1):  # adjacent links folded back onto each other
        a, b = angles[i], angles[i + 1]
        if abs(abs((b - a + math.pi) % (2 * math.pi) - math.pi) - math.pi) < 1e-9:
            crossing = True
    return floor, crossing


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reaches", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=11, help="FPE basis and restarts; targets with seed + 1")
    ap.add_argument("--out", help="write the summary as JSON")
    args = ap.parse_args()
    ctl = cmlarm.make_controller("constrained", seed=args.seed)
    arm = ctl.arm
    lengths = arm.lengths
    sizes = arm.sizes
    rng = np.random.default_rng(args.seed + 1)
    _, acc = arm_grid(arm)  # the accessible grid points of the arm's quadrant
    n_far = n_low = args.reaches // 20
    inside = acc[rng.choice(len(acc), size=args.reaches - n_far - n_low)]
    r, a = rng.uniform(2.6, 3.5, n_far), rng.uniform(0, math.pi, n_far)
    far = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    low = np.stack([rng.uniform(-2.5, 2.5, n_low), rng.uniform(-1.0, 0.0, n_low)], axis=1)
    targets = np.concatenate([inside, far, low])[rng.permutation(args.reaches)]
    floor = crossing = jumps = poses = 0
    statuses: dict = {}
    t0 = time.perf_counter()
    for t in progress(list(targets), f"{args.reaches} chained constrained reaches"):
        r = ctl.reach(t)
        statuses[str(r.status)] = statuses.get(str(r.status), 0) + 1
        traj = [list(x) for x in r.trajectory]
        for k, idx in enumerate(traj):
            f, c = pose_faults(lengths, arm.angles(idx))
            floor += f
            crossing += c
            poses += 1
            if k and any(abs(a - b) > 1 for a, b in zip(idx, traj[k - 1])):  # linear graphs: one state per step
                jumps += 1
        if traj and traj[0] != list(r.start):
            jumps += 1
    out = {"benchmark": "constrained_trajectories", "reaches": args.reaches, "seed": args.seed,
           "target_seed": args.seed + 1, "poses_checked": poses, "floor_violations": floor,
           "crossing_violations": crossing, "steps_not_along_the_graphs": jumps, "statuses": statuses,
           "sizes": sizes, "seconds": round(time.perf_counter() - t0, 1), "cmlarm": cmlarm.__version__}
    print(json.dumps(out))
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0 if floor == crossing == jumps == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
