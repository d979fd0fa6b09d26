"""Motor-joint bounds of a case, for the IK solvers that take joint limits."""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..cases import Case

def joint_limits(case: Case) -> Optional[tuple]:
    """Motor-joint bounds implied by the absolute ranges: q_0 = a_0 in its range, q_k = a_k - a_(k-1) in
    [lo_k - hi_(k-1), hi_k - lo_(k-1)] (looser than the arm's own limits, which are checked after); the
    3D base is free. None for ring arms."""
    if not case.constrained:
        return None
    lo = [r[0] for r in case.ranges]
    hi = [r[1] for r in case.ranges]
    qlo, qhi = [lo[0]], [hi[0]]
    for k in range(1, len(lo)):
        lo_k, hi_k = lo[k] - hi[k - 1], hi[k] - lo[k - 1]
        shift = 2 * np.pi * np.round((lo_k + hi_k) / 2 / (2 * np.pi))  # centre the interval near 0
        qlo.append(lo_k - shift)
        qhi.append(hi_k - shift)
    if case.dims == 3:
        qlo, qhi = [-np.pi] + qlo, [np.pi] + qhi
    return np.array(qlo), np.array(qhi)
