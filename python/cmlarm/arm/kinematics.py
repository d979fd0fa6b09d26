"""Analytic kinematics, written independently of the C++ arm model to check it, and the 3D arm's
geometry (the split of a 3D target into an azimuth and a point of the arm's plane, and the lift back),
written once for the 3D arm, the comparison and the reproduction alike.

Angles are each segment's absolute orientation in radians (the paper's allocentric frame, Eq. 11):
segment k runs from joint k to joint k+1 along (cos a_k, sin a_k) * length_k, starting at the origin.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np


def joint_positions(lengths, angles) -> np.ndarray:
    """(n + 1, 2) positions: the base at the origin, then each joint, the last row the end effector.

    ``angles`` may be (n,) or (T, n) for a trajectory, giving (T, n + 1, 2)."""
    lengths = np.asarray(lengths, dtype=float)
    angles = np.asarray(angles, dtype=float)
    steps = lengths * np.stack([np.cos(angles), np.sin(angles)], axis=-1).swapaxes(-1, -2)  # (..., 2, n)
    steps = steps.swapaxes(-1, -2)  # (..., n, 2)
    zero = np.zeros(steps.shape[:-2] + (1, 2))
    return np.concatenate([zero, np.cumsum(steps, axis=-2)], axis=-2)


def end_effector(lengths, angles) -> np.ndarray:
    """(2,) end point, or (T, 2) for a (T, n) trajectory."""
    return joint_positions(lengths, angles)[..., -1, :]


def relative_joint_angles(angles) -> np.ndarray:
    """Joint angles a motor is driven to: the first segment's absolute angle, then each segment's
    angle relative to the previous one, wrapped to (-pi, pi]."""
    angles = np.asarray(angles, dtype=float)
    rel = np.diff(angles, axis=-1, prepend=0.0)
    return -((-rel + np.pi) % (2 * np.pi) - np.pi)


def segments_cross(p, q) -> bool:
    """Do the closed segments p0-p1 and q0-q1 (each (2, 2)) intersect?"""
    (a, b), (c, d) = np.asarray(p, float), np.asarray(q, float)

    def orient(u, v, w):
        return np.sign((v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0]))

    def on(u, v, w):  # w on segment u-v, given collinear
        return min(u[0], v[0]) - 1e-12 <= w[0] <= max(u[0], v[0]) + 1e-12 and \
            min(u[1], v[1]) - 1e-12 <= w[1] <= max(u[1], v[1]) + 1e-12

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4 and 0 not in (o1, o2, o3, o4):
        return True
    return any(o == 0 and on(*seg, w) for o, seg, w in
               ((o1, (a, b), c), (o2, (a, b), d), (o3, (c, d), a), (o4, (c, d), b)))


def self_crossing(joints) -> bool:
    """Does any pair of non-adjacent segments of the arm (joints (n + 1, 2)) intersect?"""
    joints = np.asarray(joints, float)
    n = len(joints) - 1
    return any(segments_cross(joints[i:i + 2], joints[j:j + 2]) for i in range(n) for j in range(i + 2, n))


def below_floor(joints, tol: float = 1e-9) -> bool:
    """Is any joint or the end effector below height 0?"""
    return bool(np.any(np.asarray(joints)[..., 1] < -tol))


# ---- The 3D arm: a 2D arm in a vertical plane on a rotating base (Sec. III.E) ---------------------------
#
# The base turns the arm's plane to azimuth phi about +z; a point (u, v) of that plane (u the horizontal
# distance from the z axis, v the height) is (u cos phi, u sin phi, v). Angles of a 3D pose list the base's
# azimuth first, then the plane arm's absolute orientations. The rule of every base (any axis, origin, offset)
# is the C++ RotatingBase's (rotating_base.hpp); split and lift below are its paper's base for arrays of targets,
# as the lab's records were made (tests/test_public.py checks the two agree).

def split(target):
    """(azimuth, (horizontal distance, height)) of a 3D target (3,); (azimuths (N,), plane points (N, 2))
    of targets (N, 3). One target is computed with `math` (atan2, hypot), many with numpy: the two
    hypot differ in the last bit for a few points, and each caller's records were made so."""
    t = np.asarray(target, dtype=float)
    if t.ndim == 1:
        a, b, c = (float(v) for v in t)
        return math.atan2(b, a), (math.hypot(a, b), c)
    return np.arctan2(t[:, 1], t[:, 0]), np.stack([np.hypot(t[:, 0], t[:, 1]), t[:, 2]], axis=1)


def lift(plane_points, azimuth) -> np.ndarray:
    """Points (..., 2) of the vertical plane at `azimuth` (a number, or one per point) to 3D (..., 3)."""
    p = np.asarray(plane_points, dtype=float)
    if np.ndim(azimuth) == 0:
        c, s = math.cos(float(azimuth)), math.sin(float(azimuth))
    else:
        c, s = np.cos(azimuth), np.sin(azimuth)
    return np.stack([p[..., 0] * c, p[..., 0] * s, p[..., 1]], axis=-1)


def plane_angles(angles, dims: int) -> np.ndarray:
    """The plane arm's absolute orientations of a pose (..., n) or (..., n + 1): the base azimuth dropped in 3D."""
    a = np.asarray(angles, dtype=float)
    return a[..., 1:] if dims == 3 else a


def joints_3d(lengths, angles_rad) -> np.ndarray:
    """Analytic 3D kinematics of a 3D pose (base azimuth first): (n + 1, 3) joint positions."""
    return lift(joint_positions(lengths, plane_angles(angles_rad, 3)), angles_rad[0])


def end_effector_3d(lengths, angles_rad) -> np.ndarray:
    """(3,) end point of a 3D pose (base azimuth first)."""
    return lift(end_effector(lengths, plane_angles(angles_rad, 3)), angles_rad[0])


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """The rotation of roll, pitch, yaw about the fixed x, y, z axes in that order, Rz(yaw) Ry(pitch) Rx(roll): a
    URDF's ``rpy`` and a 3D box's rotation."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def quaternion_matrix(q: Sequence[float]) -> np.ndarray:
    """The rotation of a quaternion (x, y, z, w): Hamilton's, the order of ROS, TRAC-IK and PyBullet; normalized
    here. ValueError for one that is not four finite numbers or whose norm is 0."""
    try:
        v = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"orientation: must be a quaternion (x, y, z, w) of four finite numbers, got {q!r}") from None
    if v.shape != (4,) or not np.all(np.isfinite(v)):
        raise ValueError(f"orientation: must be a quaternion (x, y, z, w) of four finite numbers, got {q!r}")
    n = float(np.linalg.norm(v))
    if not n > 1e-9:
        raise ValueError(f"orientation: the quaternion {v.tolist()} has norm {n:.3g}; a rotation's is 1")
    x, y, z, w = v / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_quaternion(r) -> list:
    """The quaternion (x, y, z, w) of a rotation matrix, w >= 0 (Shepperd's choice of the largest component)."""
    r = np.asarray(r, dtype=float)
    t = float(np.trace(r))
    if t > 0:
        s = 2.0 * math.sqrt(t + 1.0)
        q = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1], s * s / 4]) / s
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 1e-300))
        q = np.zeros(4)
        q[i], q[j], q[k], q[3] = s / 4, (r[j, i] + r[i, j]) / s, (r[k, i] + r[i, k]) / s, (r[k, j] - r[j, k]) / s
    q = q / np.linalg.norm(q)
    return [float(v) for v in (q if q[3] >= 0 else -q)]


def rotation_angle(a, b) -> float:
    """The angle (radians, in [0, pi]) of the rotation a^T b that takes orientation a to b."""
    c = (float(np.trace(np.asarray(a, float).T @ np.asarray(b, float))) - 1.0) / 2.0
    return math.acos(min(1.0, max(-1.0, c)))
