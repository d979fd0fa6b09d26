"""The arms of the comparison: the cmlarm preset of each plane arm, its geometry for scoring, its start,
and the named hard targets of a 2D arm."""

from __future__ import annotations

import dataclasses
import math
from typing import List, Optional, Sequence

import numpy as np

from ... import _core
from ...arm.kinematics import plane_angles
from ...arm.spec import SPEC_DEFAULTS

#: Above this many configurations the exhaustive solver and the geometric optimum are not run.
EXHAUSTIVE_LIMIT = 1_000_000
D = SPEC_DEFAULTS.d


@dataclasses.dataclass
class Case:
    """An arm of the comparison: the cmlarm preset of its plane arm, and its geometry for scoring."""

    name: str
    preset: str
    dims: int
    arm: _core.Arm
    lengths: np.ndarray
    ring: List[bool]
    ranges: List[Optional[tuple]]  # absolute orientation range (start, stop) of a linear segment
    node_angles: List[np.ndarray]
    constrained: bool
    start: List[float]  # absolute angles (3D: azimuth first)
    start_indices: List[int]
    base_angles: Optional[np.ndarray] = None
    cmls: Optional[list] = None  # the segments' CMLs: their nearest_node snaps angles to states
    base_cml: Optional[object] = None  # the 3D arm's base CML

    @property
    def configurations(self) -> float:
        return float(math.prod(float(len(a)) for a in self.node_angles))


def make_case(name: str, seed: int = 0, d: int = D, base_states: int = 360) -> Case:
    """"paper", "constrained", "3d" (the constrained arm on a rotating base) or "ring<N>"."""
    preset = "constrained" if name == "3d" else name
    arm = _core.Arm(_core.preset(preset, d=d, seed=seed))
    segs = arm.spec.segments
    ranges = [None if s.ring else (s.start, s.start + s.span) for s in segs]
    ctl = _core.Controller(arm)
    start_idx = list(ctl.current)
    start = [float(a) for a in arm.angles(start_idx)]
    base, base_cml = None, None
    if name == "3d":
        base_cml = _core.circular_cml(d, base_states, seed=seed + 1)
        base = base_cml.node_angles
        start, start_idx = [float(base[0])] + start, [0] + start_idx
    cmls = [arm.cml(k) for k in range(arm.num_segments)]
    return Case(name, preset, 3 if name == "3d" else 2, arm, np.asarray(arm.lengths, float), [s.ring for s in segs],
                ranges, [np.asarray(c.node_angles, float) for c in cmls], bool(arm.spec.constrained), start,
                start_idx, base, cmls, base_cml)


def plane_of(case: Case, angles: Sequence[float]) -> np.ndarray:
    """The plane arm's absolute angles of a pose (the base azimuth dropped on the 3D arm)."""
    return plane_angles(angles, case.dims)


def wrap(a):
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(a, float) + np.pi) % (2 * np.pi) - np.pi


def nearest_base(case: Case, azimuth: float) -> float:
    """The base state's azimuth nearest to `azimuth` (the base CML's nearest_node)."""
    return float(case.base_angles[case.base_cml.nearest_node(float(azimuth))])


def snap_indices(case: Case, angles: Sequence[float]) -> List[int]:
    """The plane arm's state indices nearest to absolute angles."""
    return [int(cml.nearest_node(float(a))) for cml, a in zip(case.cmls, plane_of(case, angles))]


def hard_targets(case: Case) -> List[dict]:
    """Named hard targets of a 2D arm, each with the start it is solved from."""
    reach = float(np.sum(case.lengths))
    direction = math.radians(60 if case.constrained else 30)
    u = np.array([math.cos(direction), math.sin(direction)])
    out = [{"name": "stretched (r = reach, singular)", "target": reach * u, "start": case.start},
           {"name": "r = reach - 0.001", "target": (reach - 0.001) * u, "start": case.start},
           {"name": "the origin", "target": np.zeros(2), "start": case.start},
           {"name": "out of reach (r = 1.5 reach)", "target": 1.5 * reach * u, "start": case.start}]
    if not case.constrained:  # from poses at +171 degrees to a target at -171 degrees: a wrap of every joint
        start = [float(n[int(np.argmin(np.abs(wrap(n - 0.95 * np.pi))))]) for n in case.node_angles]
        out.append({"name": "wrap-around (+171 to -171 degrees)",
                    "target": 0.95 * reach * np.array([math.cos(-0.95 * np.pi), math.sin(-0.95 * np.pi)]),
                    "start": start})
    return out
