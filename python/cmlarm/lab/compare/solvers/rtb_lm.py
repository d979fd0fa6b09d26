"""``rtb-lm``: roboticstoolbox-python's ``ik_LM`` (Levenberg-Marquardt, C++), position only (mask), tol 5e-7
(it bounds half the squared error: a 1e-3 position error), joint limits where the arm has them."""

from __future__ import annotations

import time

import numpy as np

from ..cases import Case
from ..scoring import absolute, motor_joints
from ..solve import Solve
from .limits import joint_limits

def make(case: Case, seed: int, targets):
    from roboticstoolbox import ET

    limits = joint_limits(case)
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
        q0 = motor_joints(case, start)
        t0 = time.perf_counter()
        r = ets.ik_LM(T, q0=q0, mask=mask, tol=5e-7, joint_limits=limits is not None)
        dt = time.perf_counter() - t0
        q = absolute(case, np.asarray(r.q, float))
        return Solve(q, bool(r.success), dt, None, False, f"{int(r.iterations)} iterations, {int(r.searches)} searches")

    return solve
