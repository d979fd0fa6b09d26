"""The capsule oracle of the 3D scene tests, written independently of the library: the joints of a 3D arm's poses
(the paper's base and a general one), each link's distance to spheres and boxes, and the check of a record's
poses and motions against them; random spheres and boxes."""

import math

import numpy as np

RADIUS = 0.05


def chain(lengths, poses):
    """(..., n + 1, 3): the joints of paper-base poses (..., [azimuth, absolute plane angles...])."""
    poses = np.asarray(poses, float)
    phi, q = poses[..., :1], poses[..., 1:]
    zero = np.zeros(q.shape[:-1] + (1,))
    u = np.concatenate([zero, np.cumsum(np.asarray(lengths) * np.cos(q), axis=-1)], axis=-1)
    v = np.concatenate([zero, np.cumsum(np.asarray(lengths) * np.sin(q), axis=-1)], axis=-1)
    return np.stack([u * np.cos(phi), u * np.sin(phi), v], axis=-1)


def rotation(rpy):
    """Roll, pitch, yaw about the fixed x, y, z axes: the product Rz Ry Rx of the three turns."""
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def box_gap(a, b, box):
    """(...,): the distance of the links a -> b (..., 3) to a box: the distance of a point to the box (clamped in
    the box's frame) is convex along a link, so a golden-section search of 100 steps finds its least."""
    c, half, turn = np.asarray(box["center"], float), 0.5 * np.asarray(box["size"], float), rotation(box.get("rotation", (0, 0, 0)))
    a, b = (np.asarray(a, float) - c) @ turn, (np.asarray(b, float) - c) @ turn  # into the box's frame

    def dist(t):
        return np.linalg.norm(np.maximum(np.abs(a + t[..., None] * (b - a)) - half, 0.0), axis=-1)

    lo, hi = np.zeros(a.shape[:-1]), np.ones(a.shape[:-1])
    g = (math.sqrt(5) - 1) / 2
    for _ in range(100):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        left = dist(m1) <= dist(m2)
        hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
    return np.minimum.reduce([dist(lo), dist(np.zeros_like(lo)), dist(np.ones_like(lo))])


def gap(points, obstacles):
    """(...,): the least distance of the chains through `points` (..., k, 3) to an obstacle's surface (a sphere:
    each link's nearest point to its centre by projection, clipped to the link; a box: box_gap)."""
    p = np.asarray(points, float)
    a, b = p[..., :-1, :], p[..., 1:, :]
    out = np.inf
    for s in obstacles:
        if s.get("type") == "box":
            out = np.minimum(out, box_gap(a, b, s).min(axis=-1))
            continue
        c = np.asarray(s["center"], float)
        ab = b - a
        t = np.clip(np.sum((c - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-300), 0, 1)
        d = np.linalg.norm(a + t[..., None] * ab - c, axis=-1).min(axis=-1) - s["radius"]
        out = np.minimum(out, d)
    return out


def check_record(rec, spheres=None, lengths=None):
    """Every pose's capsules clear, every motion's centre lines clear at 40 samples (each angle the shortest way:
    a motion is one state step of each segment that moves). A tick's record has no lengths: give them."""
    spheres = rec["settings"]["scene"]["obstacles"] if spheres is None else spheres
    lengths = rec["lengths"] if lengths is None else lengths
    poses = np.asarray(rec["trajectory_rad"], float)
    at = gap(chain(lengths, poses), spheres)
    assert np.all(at > RADIUS - 1e-9), f"pose {int(np.argmin(at))} touches an obstacle"
    if len(poses) > 1:
        turn = poses[1:] - poses[:-1]  # each angle the short way (a step is one state: a ring's may wrap)
        turn = np.remainder(turn + math.pi, 2 * math.pi) - math.pi
        t = np.linspace(0, 1, 41)[1:-1]
        between = poses[:-1, None, :] + t[None, :, None] * turn[:, None, :]
        mid = gap(chain(lengths, between), spheres)
        assert np.all(mid > 0), f"the motion into pose {int(np.argmin(mid.min(axis=1))) + 1} crosses an obstacle"


def random_spheres(rng, n):
    """n spheres about the arm, none within 0.6 of the base."""
    out = []
    while len(out) < n:
        c = rng.uniform([-2.5, -2.5, 0.2], [2.5, 2.5, 2.5])
        r = float(rng.uniform(0.1, 0.4))
        if np.linalg.norm(c) - r > 0.6:
            out.append({"type": "sphere", "center": c.tolist(), "radius": r})
    return {"link_radius": RADIUS, "obstacles": out}


def random_boxes(rng, n):
    """n boxes about the arm, turned at random, none within 0.6 of the base."""
    out = []
    while len(out) < n:
        box = {"type": "box", "center": rng.uniform([-2.5, -2.5, 0.2], [2.5, 2.5, 2.5]).tolist(),
               "size": rng.uniform(0.1, 0.7, 3).tolist(), "rotation": rng.uniform(-math.pi, math.pi, 3).tolist()}
        if box_gap(np.zeros(3), np.zeros(3), box) > 0.6:
            out.append(box)
    return {"link_radius": RADIUS, "obstacles": out}


def general_chain(base, lengths, poses):
    """(..., n + 1, 3): the joints of poses ([base angle, absolute plane angles...]) on a general base (its
    settings: axis b, origin o, reference e, offset d, shoulder s), written here: at angle phi the reference
    turned about b (Rodrigues) is e_phi, n_phi = b x e_phi, and the chain's point (x, y) is o + (s_x + x) e_phi +
    d n_phi + (s_y + y) b."""
    poses = np.asarray(poses, float)
    b = np.asarray(base["axis"], float)
    b = b / np.linalg.norm(b)
    e = np.asarray(base["reference"], float)
    o, d, (sx, sy) = np.asarray(base["origin"], float), float(base["offset"]), base["shoulder"]
    phi, q = poses[..., :1], poses[..., 1:]
    e_phi = e * np.cos(phi)[..., None] + np.cross(b, e) * np.sin(phi)[..., None]  # e is perpendicular to b
    n_phi = np.cross(b, e_phi)
    zero = np.zeros(q.shape[:-1] + (1,))
    x = sx + np.concatenate([zero, np.cumsum(np.asarray(lengths) * np.cos(q), axis=-1)], axis=-1)
    y = sy + np.concatenate([zero, np.cumsum(np.asarray(lengths) * np.sin(q), axis=-1)], axis=-1)
    return o + x[..., None] * e_phi + d * n_phi + y[..., None] * b


def check_general(rec, lengths=None):
    """check_record for a general base: every pose and 40 samples of every motion clear by general_chain."""
    base, obstacles = rec["settings"]["base"], rec["settings"]["scene"]["obstacles"]
    lengths = rec["lengths"] if lengths is None else lengths
    poses = np.asarray(rec["trajectory_rad"], float)
    at = gap(general_chain(base, lengths, poses), obstacles)
    assert np.all(at > rec["settings"]["scene"]["link_radius"] - 1e-9), f"pose {int(np.argmin(at))} touches an obstacle"
    if len(poses) > 1:
        turn = poses[1:] - poses[:-1]  # each angle the short way (a step is one state: a ring's may wrap)
        turn = np.remainder(turn + math.pi, 2 * math.pi) - math.pi
        t = np.linspace(0, 1, 41)[1:-1]
        between = poses[:-1, None, :] + t[None, :, None] * turn[:, None, :]
        assert np.all(gap(general_chain(base, lengths, between), obstacles) > 0), "a motion crosses an obstacle"
