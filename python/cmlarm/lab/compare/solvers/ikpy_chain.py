"""``ikpy``: ikpy's ``inverse_kinematics`` (scipy least squares), position only, joint bounds where the arm has them."""

from __future__ import annotations

import time

import numpy as np

from ..cases import Case
from ..scoring import absolute, motor_joints
from ..solve import Solve
from .limits import joint_limits

def make(case: Case, seed: int, targets):
    import warnings

    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink

    limits = joint_limits(case)
    axis = [0, 0, 1] if case.dims == 2 else [0, -1, 0]
    links = [OriginLink()]
    offsets = [0.0] + [float(v) for v in case.lengths]
    if case.dims == 3:
        links.append(URDFLink(name="base", origin_translation=[0, 0, 0], origin_orientation=[0, 0, 0],
                              rotation=[0, 0, 1], bounds=(-np.pi, np.pi)))
    for k in range(len(case.lengths)):
        b = (-np.inf, np.inf) if limits is None else (limits[0][k + (case.dims == 3)], limits[1][k + (case.dims == 3)])
        links.append(URDFLink(name=f"j{k}", origin_translation=[offsets[k], 0, 0], origin_orientation=[0, 0, 0],
                              rotation=axis, bounds=b))
    links.append(URDFLink(name="tip", origin_translation=[offsets[-1], 0, 0], origin_orientation=[0, 0, 0],
                          joint_type="fixed"))
    n = len(links) - 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chain = Chain(links, active_links_mask=[False] + [True] * n + [False])

    def solve(target, start):
        t = np.zeros(3)
        t[: len(target)] = target
        q0 = np.concatenate([[0.0], motor_joints(case, start), [0.0]])
        if limits is not None:
            q0[1:-1] = np.clip(q0[1:-1], limits[0], limits[1])
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            q = chain.inverse_kinematics(t, initial_position=q0)
        dt = time.perf_counter() - t0
        reached = float(np.linalg.norm(chain.forward_kinematics(q)[:3, 3] - t))
        return Solve(absolute(case, np.asarray(q[1:-1], float)), reached <= 1e-3, dt, None, False,
                     f"its own error {reached:.2g}")

    return solve
