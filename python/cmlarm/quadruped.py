"""Four legs of three CMLs each following a CPG's foot targets through the tracking tick (issue 21, the
kinematic mode): the A1's legs as arms read from its URDF (:func:`cmlarm.robot`), each foot's target placed
from its hip's frame into the trunk's, one tick per leg per control step.

A foot target of the CPG is (x forward, 0, z up) from the hip, in the leg's own plane: the trunk-frame target
is the hip's origin (the abduction joint), plus the plane's offset to the leg's side, plus (x, z).
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, Iterator, List, Optional

import numpy as np

from .cpg import LEGS, Cpg, CpgConfig


@dataclasses.dataclass
class WalkTick:
    """One control tick of the four legs (JSON-able; the issue's keys, the kinematic mode's subset)."""

    t: float
    phases: List[float]
    swing: List[bool]
    foot_targets: List[List[float]]  #: (4, 3) each in its hip's frame, metres
    indices: List[List[int]]  #: (4, 3) each leg's states: abduction, hip, knee
    joint_targets: List[float]  #: 12 radians, the URDF's order FR, FL, RR, RL x abduction, hip, knee
    foot_error: List[float]  #: (4,) commanded target against the configuration's own forward kinematics, metres
    statuses: List[str]
    latency_s: float  #: the four ticks' compute time

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


class Quadruped:
    """The A1's four legs (``cmlarm.robot('a1-fr')`` ...), each an arm with its own current state."""

    def __init__(self, seed: int = 0, **settings):
        from .robots import robot

        self.legs = {leg: robot(f"a1-{leg.lower()}", seed=seed, **settings) for leg in LEGS}

    def hip_to_trunk(self, leg: str, foot: np.ndarray) -> np.ndarray:
        """A foot target (x forward, y, z up) in a leg's hip frame to the trunk's frame."""
        g = self.legs[leg].geometry
        axis, ref = np.array(g.axis), np.array(g.reference)  # forward; the leg's "down" at abduction 0
        side = np.cross(axis, ref) * math.copysign(1.0, g.offset)  # towards the leg's plane
        return np.array(g.origin) + foot[0] * axis + (abs(g.offset) + foot[1]) * side - foot[2] * ref  # z up = -ref

    def tick(self, feet: np.ndarray, deadline: Optional[float] = None) -> dict:
        """One tracking tick per leg towards its foot target (4, 3) in its hip's frame."""
        out: Dict[str, object] = {}
        for k, leg in enumerate(LEGS):
            out[leg] = self.legs[leg].track(self.hip_to_trunk(leg, feet[k]), deadline=deadline)
        return out

    def walk(self, cpg: Cpg, seconds: float, control_hz: float = 100.0, physics_hz: float = 500.0,
             deadline: Optional[float] = None) -> Iterator[WalkTick]:
        """The kinematic walk: the CPG integrated at the physics rate, the legs ticked at the control rate."""
        if not (math.isfinite(seconds) and seconds > 0):
            raise ValueError(f"seconds: is {seconds!r}; must be finite and > 0")
        if not (math.isfinite(control_hz) and control_hz > 0):
            raise ValueError(f"control rate: is {control_hz!r}; must be finite and > 0 Hz")
        if not (math.isfinite(physics_hz) and physics_hz >= control_hz):
            raise ValueError(f"physics rate: is {physics_hz!r}; must be finite and >= the control rate {control_hz:g} Hz")
        substeps = max(1, int(round(physics_hz / control_hz)))
        dt = 1.0 / physics_hz
        for _ in range(int(round(seconds * control_hz))):
            for _ in range(substeps):
                cpg.step(dt)
            feet = cpg.foot_targets()
            started = time.perf_counter()
            recs = self.tick(feet, deadline=deadline)
            latency = time.perf_counter() - started
            yield WalkTick(
                t=cpg.t, phases=[float(v) for v in cpg.theta], swing=[bool(v) for v in cpg.swing],
                foot_targets=[[float(v) for v in f] for f in feet],
                indices=[list(recs[leg].indices) for leg in LEGS],
                joint_targets=[float(v) for leg in LEGS for v in recs[leg].joint_positions],
                foot_error=[float(recs[leg].displacement) for leg in LEGS],
                statuses=[recs[leg].status for leg in LEGS], latency_s=latency)


def kinematic_walk(gait: str = "trot", seconds: float = 2.0, control_hz: float = 100.0, seed: int = 0,
                   **cpg_settings) -> List[WalkTick]:
    """A walk without a simulator: the ticks of :meth:`Quadruped.walk` for a gait."""
    cpg = Cpg(CpgConfig(gait=gait, **cpg_settings))
    return list(Quadruped(seed=seed).walk(cpg, seconds, control_hz))
