"""``trac-ik``: TRAC-IK (pytracik): full poses only, so the last segment's orientation is swept from the start's
in steps of 15 degrees until a solve succeeds (at most 24 solves)."""

from __future__ import annotations

import math
import time

import numpy as np

from ....arm.kinematics import split
from ..cases import Case, plane_of
from ..scoring import absolute, motor_joints
from ..solve import Solve
from .limits import joint_limits

def urdf(case: Case, limits) -> str:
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


def make(case: Case, seed: int, targets):
    import pytracik

    limits = joint_limits(case)
    solver = pytracik.TRAC_IK("base", "tip", urdf(case, limits), 0.005, 1e-5, pytracik.SolveType.Speed)

    def quaternion(yaw: float, pitch_up: float) -> tuple:
        # R = Rz(yaw) Ry(-pitch_up): (x, y, z, w)
        cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(-pitch_up / 2), math.sin(-pitch_up / 2)
        return (-sy * sp, cy * sp, sy * cp, cy * cp)

    def solve(target, start):
        t = np.zeros(3)
        t[: len(target)] = target
        q0 = motor_joints(case, start)
        if limits is not None:
            q0 = np.clip(q0, limits[0], limits[1])
        phi0 = plane_of(case, start)[-1]
        yaw = split(t)[0] if case.dims == 3 else 0.0  # the azimuth of the target
        t0 = time.perf_counter()
        for k in range(24):  # the last segment's orientation: phi0, phi0 + 15, phi0 - 15, ... degrees
            phi = phi0 + math.radians(15) * ((k + 1) // 2) * (1 if k % 2 else -1)
            if case.dims == 2:
                quat = (0.0, 0.0, math.sin(phi / 2), math.cos(phi / 2))
            else:
                quat = quaternion(yaw, phi)
            out = pytracik.ik(solver, q0, t[0], t[1], t[2], *quat)
            if out[0] >= 0 and len(out) > 1:
                return Solve(absolute(case, np.asarray(out[1:], float)), True, time.perf_counter() - t0,
                             None, False, f"{k + 1} orientations tried")
        return Solve(None, False, time.perf_counter() - t0, None, False, "no orientation of 24 solved")

    return solve
