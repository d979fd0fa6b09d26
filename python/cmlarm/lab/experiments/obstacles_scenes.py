"""The obstacles experiment's scenes (random circles and boxes in the plane, spheres and boxes about a 3D arm)
and its oracle: every collision-free configuration of a planar arm enumerated, with its breadth-first distance."""

from __future__ import annotations

import math
from collections import deque
from typing import Dict, List

import numpy as np

from ... import _core


def random_scene(rng: np.random.Generator, reach: float, n: int, link_radius: float = 0.05) -> dict:
    """n obstacles within the arm's reach, none within 0.4 of the base (the scene file's shape)."""
    out = []
    while len(out) < n:
        c = rng.uniform(-reach, reach, 2)
        if rng.random() < 0.5:
            d = {"type": "circle", "center": c.tolist(), "radius": float(rng.uniform(0.1, 0.35))}
        else:
            d = {"type": "box", "center": c.tolist(), "size": rng.uniform(0.1, 0.6, 2).tolist(),
                 "angle": float(rng.uniform(-math.pi, math.pi))}
        if _core.Shape(d["type"], d["center"], **{k: v for k, v in d.items() if k in ("radius", "size", "angle")}
                       ).distance([0.0, 0.0]) > 0.4:
            out.append(d)
    return {"link_radius": link_radius, "obstacles": out}


def free_graph(ctl: _core.Controller) -> Dict[tuple, int]:
    """The fewest single-state steps from the current configuration to every free configuration it can get to
    (breadth-first over free poses and free moves along each segment's CML graph)."""
    arm = ctl.arm
    scene = ctl.scene
    nxt = []
    for k in range(arm.num_segments):
        c = arm.cml(k)
        out: Dict[int, List[int]] = {}
        for a, b in c.edges:
            out.setdefault(int(a), []).append(int(b))
        nxt.append(out)
    start = tuple(int(i) for i in ctl.current)
    dist = {start: 0}
    queue = deque([start])
    free: Dict[tuple, bool] = {start: True}
    while queue:
        cfg = queue.popleft()
        for k in range(len(cfg)):
            for to in nxt[k].get(cfg[k], ()):
                d = cfg[:k] + (to,) + cfg[k + 1:]
                if d in dist:
                    continue
                if d not in free:
                    free[d] = arm.valid(list(d)) and scene.free(arm.joints(list(d)))
                if free[d] and ctl.free_motion(list(cfg), list(d)):
                    dist[d] = dist[cfg] + 1
                    queue.append(d)
    return dist


def random_spheres(rng: np.random.Generator, reach: float, n: int, link_radius: float = 0.05) -> dict:
    """n spheres (radius 0.1-0.4) above the floor within a 3D arm's reach, none within 0.6 of the base (the scene
    file's shape)."""
    out = []
    while len(out) < n:
        c = rng.uniform([-reach, -reach, 0.1], [reach, reach, reach])
        r = float(rng.uniform(0.1, 0.4))
        if np.linalg.norm(c) - r > 0.6:
            out.append({"type": "sphere", "center": c.tolist(), "radius": r})
    return {"link_radius": link_radius, "obstacles": out}


def random_boxes(rng: np.random.Generator, reach: float, n: int, link_radius: float = 0.05) -> dict:
    """n boxes (sizes 0.1-0.6 along their axes, turned at random) with their centres above the floor within a 3D
    arm's reach, none within 0.6 of the base (the scene file's shape)."""
    from ...scenes.spatial import Box3D

    out = []
    while len(out) < n:
        box = Box3D(rng.uniform([-reach, -reach, 0.1], [reach, reach, reach]), rng.uniform(0.1, 0.6, 3),
                    rng.uniform(-math.pi, math.pi, 3))
        if box.solid().segment_distance(np.zeros(3), np.zeros(3)) > 0.6:
            out.append(box.to_dict())
    return {"link_radius": link_radius, "obstacles": out}
