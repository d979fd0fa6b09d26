"""A record's scene as drawn in the arm's plane: a 3D scene's spheres and boxes cut by the plane the arm moved
in (circles and polygons), and a box's corners and a hull of points (the outlines seen from above)."""

from __future__ import annotations

from typing import List, Optional

import numpy as np

from .. import _core


def plane_scene(record: dict) -> Optional[dict]:
    """The record's scene as drawn in its plane: a planar arm's as it is; a 3D arm's spheres and boxes as their
    sections by the plane the arm moved in (the final one; the start's when it moved before turning), as circles
    and polygons (an obstacle the plane misses is not drawn)."""
    scene = record.get("settings", {}).get("scene")
    if not scene or len(record["target"]) != 3:
        return scene
    # the plane the arm moved in: the final one, or where it stood when it moved before turning
    phi = float(record["trajectory_rad"][0][0] if record.get("base_order") == "move first" else record["angles_rad"][0])
    # the plane's frame by the base's own rule (the paper's base when the record names none)
    o, u, v = _core.RotatingBase(**record["settings"].get("base", {})).lift(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), phi)
    eu, ev = u - o, v - o
    out = []
    for s in scene["obstacles"]:
        if s["type"] == "box":
            section = box_section(s, o, eu, ev)
            if section is not None:
                out.append({"type": "polygon", "points": section.tolist()})
            continue
        w = np.asarray(s["center"], float) - o
        a, b = float(w @ eu), float(w @ ev)
        dp = float(np.linalg.norm(w - a * eu - b * ev))
        if dp < s["radius"]:
            out.append({"type": "circle", "center": [a, b], "radius": float(np.sqrt(s["radius"] ** 2 - dp ** 2))})
    return {"link_radius": scene["link_radius"], "obstacles": out}


def box_corners(o: dict) -> np.ndarray:
    """(8, 3): the corners of a 3D box of the file's shape."""
    from .spatial import Box3D

    return Box3D(o["center"], o["size"], o.get("rotation", (0.0, 0.0, 0.0))).corners()


def box_section(o: dict, origin, eu, ev) -> Optional[np.ndarray]:
    """The polygon (k, 2) in which the plane origin + x eu + y ev cuts a 3D box, or None where it misses it: the
    points where the box's twelve edges cross the plane."""
    corners = box_corners(o) - origin
    n = np.cross(eu, ev)
    h = corners @ n  # each corner's height above the plane
    cut = []
    for i in range(8):
        for j in range(i + 1, 8):
            if bin(i ^ j).count("1") != 1 or (h[i] > 0) == (h[j] > 0):  # an edge (one axis apart) crossing the plane
                continue
            p = corners[i] + (corners[j] - corners[i]) * (h[i] / (h[i] - h[j]))
            cut.append([p @ eu, p @ ev])
    if len(cut) < 3:
        return None
    cut = np.array(cut)
    return cut[hull(cut)]


def hull(points: np.ndarray) -> List[int]:
    """The indices of the convex hull of points (k, 2), in order round it (Andrew's monotone chain)."""
    order = sorted(range(len(points)), key=lambda i: (points[i, 0], points[i, 1]))

    def half(idx):
        out: List[int] = []
        for i in idx:
            while len(out) >= 2:
                (ax, ay), (bx, by) = points[out[-1]] - points[out[-2]], points[i] - points[out[-2]]
                if ax * by - ay * bx > 0:
                    break
                out.pop()
            out.append(i)
        return out

    lower, upper = half(order), half(order[::-1])
    return lower[:-1] + upper[:-1]
