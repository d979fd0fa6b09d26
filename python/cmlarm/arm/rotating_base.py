"""The 3D arm's rotating base from Python: the C++ ``RotatingBase`` (``cmlarm._core``: its frame, states,
forward kinematics ``lift`` and ``split``, the offset-plane rule written once, in
``cpp/include/cmlarm/rotating_base.hpp``), and what the 3D arm's orchestration adds: the base's CML and
the choice of a plane for a target.

Frame (the header's). The base turns about the unit ``axis`` b (a vector, or "x", "y", "z") through
``origin`` o. At base angle 0 the chain's plane is spanned by ``reference`` e (perpendicular to b) and b and
lies at the signed distance ``offset`` d along n = b x e; at angle phi a plane point (u, v) is
o + u e_phi + d n_phi + v b. The chain's 2D point (x, y) is the plane point ``shoulder`` + (x, y). A target
at distance rho from the axis lies in the plane at phi = atan2(Y, X) - asin(d / rho) with
u = sqrt(rho^2 - d^2) (and in the one over the axis, u < 0); a target nearer the axis than |d| lies in none
and is out of reach. The default base is the paper's (Sec. III.E).
"""

from __future__ import annotations

import dataclasses
from typing import Callable, List, Tuple

import numpy as np

from .. import _core

#: The base (C++ struct; keyword settings, ``to_dict``).
RotatingBase = _core.RotatingBase
BaseSplit = _core.BaseSplit


def is_paper(base: _core.RotatingBase) -> bool:
    """Is this the paper's base (axis z through the origin, reference x, no offset, no shoulder, a full circle
    from angle 0)? The number of states may be any."""
    return (tuple(base.axis) == (0.0, 0.0, 1.0) and tuple(base.origin) == (0.0, 0.0, 0.0)
            and tuple(base.reference) in ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0)) and base.offset == 0.0
            and tuple(base.shoulder) == (0.0, 0.0) and base.full_circle and base.start == 0.0)


def base_cml(base: _core.RotatingBase, d: int, seed: int) -> _core.Cml:
    """The base's CML: circular-coded (Eq. 21-24) on a ring for a full circle; for a range, the first m of 2m
    circular states (half the circle: neighbours stay distinguishable, and no state is nearer the other end
    of the line round the circle than along it, which would leave the planner cycling at an end) on a line,
    no edge from the last back to the first, its node angles the range's."""
    if base.full_circle:
        return _core.circular_cml(d, base.states, seed=seed, offset=base.start)
    states = _core.circular_states(d, 2 * base.states, seed=seed)[: base.states]
    return _core.Cml(states, _core.linear_edges(base.states), node_angles=base.angles)


@dataclasses.dataclass(frozen=True)
class Aim3D:
    """Where the base puts a 3D target: the continuous base angle asked for, the base state chosen (nearest to
    it) and its angle, the target's point in the chain's 2D frame, the side of the axis, and whether a plane of
    the base passes through the target at all (else `reason` says why not and `point` is its projection on the
    nearest plane)."""

    azimuth: float
    index: int
    angle: float
    point: Tuple[float, float]
    side: int
    in_plane: bool
    reason: str = ""


def aims(base: _core.RotatingBase, target, nearest: Callable[[float], int], node_angles) -> List[Aim3D]:
    """The planes of the base through `target` (u >= 0 first), each with the base state `nearest` gives for its
    angle; none through it: one Aim3D at the nearest plane, in_plane False."""
    s = base.split(np.asarray(target, dtype=float))
    out = []
    for a in (s.aims if s.aims else [s.nearest]):
        index = int(nearest(a.angle))
        out.append(Aim3D(float(a.angle), index, float(node_angles[index]), (float(a.point[0]), float(a.point[1])),
                         int(a.side), bool(s.aims), s.reason))
    return out
