"""The arm from Python: presets, the controller, JSON records of reaches, and the 3D arm.

The 2D arm, its kinematics, limits and controller are C++ (``cmlarm._core.Arm``, ``Controller``);
this module adds the 3D rotating base (Sec. III.E), which is orchestration: split the target into an
azimuth and a point in the arm's vertical plane, drive the base's circular-coded CML to the azimuth and
the 2D pipeline to the in-plane point.

Frames. 2D: segment k's absolute orientation a_k (radians, counter-clockwise from +x) is what
``angles_rad`` lists, base segment first; joint k+1 = joint k + length_k (cos a_k, sin a_k) from the base
at the origin. ``joint_rad`` lists the relative angles a motor is driven to: a_0, then a_k - a_{k-1}
wrapped to (-pi, pi]. 3D: the base turns the arm's vertical plane to azimuth phi about +z; a point (u, v)
of that plane (u horizontal distance from the z axis, v height) is (u cos phi, u sin phi, v). Records
then list the base first: ``indices[0]`` is the base's state, ``angles_rad[0]`` = phi.
"""

from __future__ import annotations

import math
from typing import List, Optional, Sequence

import numpy as np

from . import _core
from .kinematics import relative_joint_angles

METHODS = ("resonator", "hopfield")


def make_controller(preset: str = "paper", method: str = "resonator", seed: int = 0, d: int = 1024,
                    tolerance: float = 0.1, start: Optional[Sequence[int]] = None, **factorize) -> _core.Controller:
    """A controller for a named preset. `seed` seeds both the FPE basis and the factorizer's restarts."""
    if method not in METHODS:
        raise ValueError(f"method: is '{method}'; use one of {', '.join(METHODS)}")
    arm = _core.Arm(_core.preset(preset, d=d, seed=seed))
    cfg = _core.FactorizeConfig(method=method, seed=seed, **factorize)
    return _core.Controller(arm, cfg, tolerance=tolerance, start=list(start or []))


def preset_record(name: str, d: int = 1024, seed: int = 0) -> dict:
    """A preset as plain data: lengths, states, graphs, ranges, limits."""
    spec = _core.preset(name, d=d, seed=seed)
    return {"name": name, "d": spec.d, "seed": spec.seed, "bandwidth": spec.bandwidth,
            "constrained": spec.constrained,
            "segments": [{"length": s.length, "states": s.states, "graph": "ring" if s.ring else "linear",
                          "start_rad": s.start, "span_rad": (2 * math.pi if s.ring else s.span)}
                         for s in spec.segments],
            "lengths": [s.length for s in spec.segments]}


def reach_record(controller: _core.Controller, result: _core.ReachResult, preset: str, method: str,
                 seed: int) -> dict:
    """One reach as a JSON-able record (the command line's --json object)."""
    arm = controller.arm
    f = result.factorization
    angles = arm.angles(result.indices)
    return {
        "target": [float(v) for v in result.target], "preset": preset, "method": method, "seed": seed,
        "success": bool(result.success), "status": result.status, "reason": result.reason,
        "start": list(result.start), "indices": list(result.indices),
        "angles_rad": [float(a) for a in angles],
        "joint_rad": [float(a) for a in relative_joint_angles(angles)],
        "end_effector": [float(v) for v in result.end_effector],
        "displacement": float(result.displacement), "used_nearest": bool(result.used_nearest),
        "similarity": float(f.similarity), "threshold": float(f.threshold), "inits": int(f.inits),
        "iterations": int(f.iterations), "attempts": int(result.attempts),
        "steps": len(result.trajectory) - 1, "schedule": result.schedule,
        "trajectory_rad": [[float(a) for a in arm.angles(c)] for c in result.trajectory],
    }


class Arm3D:
    """A 2D arm in a vertical plane on a rotating base (Sec. III.E).

    The base is a circular-coded CML (Eq. 21-24) of ``base_states`` states with its index-to-angle
    dictionary phi_k = 2 pi k / m. Eq. 20 as printed, p = x^(rho cos(theta) cos(phi)) y^(rho cos(theta)
    sin(phi)), puts the same cos(theta) on both axes, which cannot be the planar point of a spherical
    target. We read it as: with rho the distance from the base, phi the azimuth and e the elevation, the
    arm's plane point is (rho cos e, rho sin e) = (sqrt(a^2 + b^2), c): the horizontal distance and
    the height. The FPE target is that point, encoded with the arm's own x, y basis; the base turns to
    the azimuth nearest atan2(b, a).
    """

    def __init__(self, preset: str = "constrained", base_states: int = 64, method: str = "resonator",
                 seed: int = 0, d: int = 1024, tolerance: float = 0.1):
        if base_states < 2:
            raise ValueError(f"base_states: is {base_states}; need >= 2")
        self.preset, self.method, self.seed = preset, method, seed
        self.controller = make_controller(preset, method=method, seed=seed, d=d, tolerance=tolerance)
        self.base = _core.circular_cml(d, base_states, seed=seed + 1)
        self.base_index = 0
        self._start = list(self.controller.current)

    def reset(self) -> None:
        """Back to the start configuration (base state 0, the arm's default start)."""
        self.base_index = 0
        self.controller.set_current(self._start)

    @staticmethod
    def split(target) -> tuple:
        """(azimuth, (horizontal distance, height)) of a 3D target."""
        a, b, c = (float(v) for v in target)
        return math.atan2(b, a), (math.hypot(a, b), c)

    @staticmethod
    def lift(plane_points, azimuth: float) -> np.ndarray:
        """Points (..., 2) of the vertical plane at `azimuth` to 3D (..., 3)."""
        p = np.asarray(plane_points, float)
        return np.stack([p[..., 0] * math.cos(azimuth), p[..., 0] * math.sin(azimuth), p[..., 1]], axis=-1)

    def reach(self, target) -> dict:
        t = np.asarray(target, float)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"target: must be three finite coordinates, got {target!r}")
        azimuth, plane = self.split(t)
        base_start = self.base_index
        goal = self.base.nearest_node(azimuth)
        base_plan = self.base.plan(self.base_index, goal)
        if not base_plan.arrived:
            raise RuntimeError(f"base: {base_plan.reason}")
        result = self.controller.reach(plane)
        self.base_index = base_plan.nodes[-1]
        phi = self.base.node_angles
        arm = self.controller.arm
        rec = reach_record(self.controller, result, self.preset, self.method, self.seed)
        steps = max(len(base_plan.nodes), len(result.trajectory))
        pad = lambda seq, i: seq[min(i, len(seq) - 1)]
        trajectory = [[float(phi[pad(base_plan.nodes, i)])] + [float(a) for a in arm.angles(pad(result.trajectory, i))]
                      for i in range(steps)]
        final_phi = float(phi[self.base_index])
        ee = self.lift(result.end_effector, final_phi)
        rec.update({
            "target": [float(v) for v in t], "plane_target": list(plane), "azimuth_target": azimuth,
            "start": [int(base_start)] + rec["start"],
            "indices": [int(self.base_index)] + rec["indices"],
            "angles_rad": [final_phi] + rec["angles_rad"],
            "joint_rad": [final_phi] + rec["joint_rad"],
            "end_effector": [float(v) for v in ee],
            "displacement": float(np.linalg.norm(ee - t)),
            "plane_displacement": float(result.displacement),
            "base_steps": base_plan.steps, "steps": steps - 1, "trajectory_rad": trajectory,
        })
        return rec


def joints_3d(lengths: Sequence[float], angles_rad: Sequence[float]) -> np.ndarray:
    """Analytic 3D kinematics of a record's angles (base azimuth first): (n + 1, 3) joint positions."""
    phi, seg = angles_rad[0], np.asarray(angles_rad[1:], float)
    steps = np.asarray(lengths, float)[:, None] * np.stack([np.cos(seg), np.sin(seg)], axis=1)
    plane = np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])
    return Arm3D.lift(plane, phi)


def presets() -> List[str]:
    return ["paper", "uniform29", "constrained", "ring<N>"]
