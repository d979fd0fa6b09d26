"""``analytic-3r``: closed-form planar 3R: for each of 720 orientations of the last segment, the two elbow
branches of the 2R problem of the wrist; among the solutions (valid ones, for the constrained arm) the
one that moves the joints least from the start. 3-segment arms only."""

from __future__ import annotations

import math
import time

import numpy as np

from ..cases import Case, wrap
from ..scoring import motor_joints, target_plane, violation
from ..solve import Solve


def three_segments(case: Case) -> str:
    """Applies to 3-segment chains."""
    return "" if len(case.lengths) == 3 else "closed form for 3-segment chains only"


def make(case: Case, seed: int, targets):
    l1, l2, l3 = (float(v) for v in case.lengths)
    phis = np.linspace(-np.pi, np.pi, 720, endpoint=False)

    def solve(target, start):
        t0 = time.perf_counter()
        az, t = target_plane(case, target)
        w = t[None, :] - l3 * np.stack([np.cos(phis), np.sin(phis)], axis=1)
        c2 = (np.sum(w ** 2, axis=1) - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
        ok = np.abs(c2) <= 1.0
        cands = []
        for elbow in (1.0, -1.0):
            s2 = elbow * np.sqrt(np.clip(1.0 - c2[ok] ** 2, 0.0, None))
            q2 = np.arctan2(s2, c2[ok])
            a1 = np.arctan2(w[ok, 1], w[ok, 0]) - np.arctan2(l2 * s2, l1 + l2 * c2[ok])
            cands.append(np.stack([a1, a1 + q2, phis[ok]], axis=1))
        cands = np.concatenate(cands) if cands else np.zeros((0, 3))
        prefix = [] if az is None else [az]
        if case.constrained and len(cands):
            cands = cands[[not violation(case, prefix + list(c)) for c in cands]]
        if not len(cands):  # out of reach (or no valid branch): stretch towards the target, no success
            a = math.atan2(t[1], t[0])
            return Solve(prefix + [a, a, a], False, time.perf_counter() - t0, None, False, "no exact solution")
        q0 = motor_joints(case, start)
        cost = [np.sum(np.abs(wrap(motor_joints(case, prefix + list(c)) - q0))) for c in cands]
        best = cands[int(np.argmin(cost))]
        return Solve(prefix + [float(v) for v in best], True, time.perf_counter() - t0, None, False, "")

    return solve
