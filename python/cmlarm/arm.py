"""The arm from Python: presets and custom specs, the controller, one reach record for 2D and 3D,
and the 3D arm.

The 2D arm, its kinematics, limits, bounds and controller are C++ (``cmlarm._core.Arm``,
``Controller``); this module adds the 3D rotating base (Sec. III.E), which is orchestration: split the
target into an azimuth and a point in the arm's vertical plane, drive the base's circular-coded CML to
the azimuth and the 2D pipeline to the in-plane point.

Frames. 2D: segment k's absolute orientation a_k (radians, counter-clockwise from +x) is what
``angles_rad`` lists, base segment first; joint k+1 = joint k + length_k (cos a_k, sin a_k) from the base
at the origin. ``joint_rad`` lists the relative angles a motor is driven to: a_0, then a_k - a_{k-1}
wrapped to (-pi, pi]. 3D: the base turns the arm's vertical plane to azimuth phi about +z; a point (u, v)
of that plane (u horizontal distance from the z axis, v height) is (u cos phi, u sin phi, v). Records
then list the base first: ``indices[0]`` is the base's state, ``angles_rad[0]`` = phi.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _core
from .kinematics import relative_joint_angles

METHODS = ("resonator", "hopfield")

#: A preset name ("paper", "ring6", ...), an ArmSpec, or a spec record (the JSON of ``cmlarm presets --json``).
ArmLike = Union[str, _core.ArmSpec, Dict[str, Any]]


def spec_from_record(record: Dict[str, Any], d: Optional[int] = None, seed: Optional[int] = None) -> _core.ArmSpec:
    """An ArmSpec from plain data: ``{"segments": [{"length", "states", "graph": "ring" | "linear",
    "start_rad", "span_rad"}, ...], "constrained": bool, "name": str, "d", "seed", "bandwidth"}``
    (the shape ``preset_record`` writes; only ``segments`` with ``states`` is required)."""
    if not isinstance(record, dict) or not isinstance(record.get("segments"), list):
        raise ValueError("spec: must be an object with a list 'segments'")
    segments = []
    for k, s in enumerate(record["segments"]):
        if not isinstance(s, dict) or "states" not in s:
            raise ValueError(f"spec: segments[{k}] must be an object with at least 'states'")
        graph = s.get("graph", "ring")
        if graph not in ("ring", "linear"):
            raise ValueError(f"spec: segments[{k}].graph is {graph!r}; use 'ring' or 'linear'")
        try:
            segments.append(_core.Segment(length=float(s.get("length", 1.0)), states=int(s["states"]),
                                          ring=graph == "ring", start=float(s.get("start_rad", 0.0)),
                                          span=float(s.get("span_rad", 2 * math.pi))))
        except (TypeError, ValueError) as err:
            raise ValueError(f"spec: segments[{k}]: {err}") from None
    return _core.ArmSpec(segments, d=int(d if d is not None else record.get("d", 1024)),
                         seed=int(seed if seed is not None else record.get("seed", 0)),
                         bandwidth=float(record.get("bandwidth", 1.0)),
                         constrained=bool(record.get("constrained", False)), name=str(record.get("name", "custom")))


def arm_spec(arm: ArmLike = "paper", d: int = 1024, seed: int = 0) -> _core.ArmSpec:
    """The ArmSpec of a preset name or a spec record, with the FPE basis (d, seed) given; an ArmSpec as it is."""
    if isinstance(arm, _core.ArmSpec):
        return arm
    if isinstance(arm, dict):
        return spec_from_record(arm, d=d, seed=seed)
    return _core.preset(str(arm), d=d, seed=seed)


def spec_record(spec: _core.ArmSpec) -> dict:
    """An ArmSpec as plain data: lengths, states, graphs, ranges, limits (``spec_from_record`` reads it back)."""
    return {"name": spec.name, "d": spec.d, "seed": spec.seed, "bandwidth": spec.bandwidth,
            "constrained": spec.constrained,
            "segments": [{"length": s.length, "states": s.states, "graph": "ring" if s.ring else "linear",
                          "start_rad": s.start, "span_rad": (2 * math.pi if s.ring else s.span)}
                         for s in spec.segments],
            "lengths": [s.length for s in spec.segments]}


def preset_record(name: str, d: int = 1024, seed: int = 0) -> dict:
    """A preset as plain data."""
    return spec_record(_core.preset(name, d=d, seed=seed))


def make_controller(arm: ArmLike = "paper", method: str = "resonator", seed: int = 0, d: int = 1024,
                    tolerance: Optional[float] = None, start: Optional[Sequence[int]] = None,
                    retries: Optional[int] = None, aim: Optional[float] = None, **factorize) -> _core.Controller:
    """A controller for a preset name, a spec record or an ArmSpec. `seed` seeds both the FPE basis (unless
    an ArmSpec brings its own) and the factorizer's restarts; settings left None keep the C++ defaults."""
    if method not in METHODS:
        raise ValueError(f"method: is '{method}'; use one of {', '.join(METHODS)}")
    reach = {k: v for k, v in (("tolerance", tolerance), ("retries", retries), ("aim", aim)) if v is not None}
    config = _core.ReachConfig(factorize=_core.FactorizeConfig(method=method, seed=seed, **factorize), **reach)
    return _core.Controller(_core.Arm(arm_spec(arm, d=d, seed=seed)), config, start=list(start or []))


@dataclasses.dataclass
class Reach:
    """One reach, 2D or 3D, as plain data (``to_dict`` gives the JSON record; README: the JSON record).

    It carries what a reader needs to recompute it: the lengths, the angles of every step, the settings."""

    target: List[float]
    preset: str
    method: str
    seed: int
    success: bool
    status: str  #: the string form of ReachStatus
    reason: str
    aim: List[float]  #: the point factorized (in 3D, in the arm's plane)
    used_nearest: bool
    start: List[int]
    indices: List[int]
    angles_rad: List[float]
    joint_rad: List[float]
    end_effector: List[float]
    displacement: float
    similarity: float
    threshold: float
    threshold_start: float
    threshold_floor: float
    inits: int
    iterations: int
    attempts: int
    steps: int
    schedule: str
    trajectory_rad: List[List[float]]
    lengths: List[float]
    tolerance: float
    settings: Dict[str, Any]
    # 3D only (None in 2D and left out of the record)
    plane_target: Optional[List[float]] = None
    azimuth_target: Optional[float] = None
    plane_displacement: Optional[float] = None
    base_steps: Optional[int] = None
    base_states: Optional[int] = None

    @classmethod
    def planar(cls, controller: _core.Controller, result: _core.ReachResult, preset: str = "custom",
               method: Optional[str] = None, seed: Optional[int] = None) -> "Reach":
        """The record of a 2D ``Controller.reach``."""
        arm = controller.arm
        f = result.factorization
        cfg = result.config
        angles = arm.angles(result.indices)
        spec = arm.spec
        return cls(
            target=[float(v) for v in result.target], preset=preset, method=method or cfg.factorize.method,
            seed=int(cfg.factorize.seed if seed is None else seed), success=bool(result.success),
            status=str(result.status), reason=result.reason, aim=[float(v) for v in result.aim],
            used_nearest=bool(result.used_nearest), start=list(result.start), indices=list(result.indices),
            angles_rad=[float(a) for a in angles], joint_rad=[float(a) for a in relative_joint_angles(angles)],
            end_effector=[float(v) for v in result.end_effector], displacement=float(result.displacement),
            similarity=float(f.similarity), threshold=float(f.threshold),
            threshold_start=float(result.threshold_start), threshold_floor=float(result.threshold_floor),
            inits=int(f.inits), iterations=int(f.iterations), attempts=int(result.attempts),
            steps=len(result.trajectory) - 1, schedule=result.schedule,
            trajectory_rad=[[float(a) for a in arm.angles(c)] for c in result.trajectory],
            lengths=[float(v) for v in result.lengths], tolerance=float(cfg.tolerance),
            settings={**cfg.to_dict(), "arm": spec_record(spec)})

    def to_dict(self) -> dict:
        out = dataclasses.asdict(self)
        for key in ("plane_target", "azimuth_target", "plane_displacement", "base_steps", "base_states"):
            if out[key] is None:
                del out[key]
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), allow_nan=False)


def reach_record(controller: _core.Controller, result: _core.ReachResult, preset: str = "custom",
                 method: Optional[str] = None, seed: Optional[int] = None) -> dict:
    """One 2D reach as a JSON-able record (``Reach.planar(...).to_dict()``)."""
    return Reach.planar(controller, result, preset, method, seed).to_dict()


class Arm3D:
    """A 2D arm in a vertical plane on a rotating base (Sec. III.E).

    The base is a circular-coded CML (Eq. 21-24) of ``base_states`` states with its index-to-angle
    dictionary phi_k = 2 pi k / m. Eq. 20 as printed, p = x^(rho cos(theta) cos(phi)) y^(rho cos(theta)
    sin(phi)), puts the same cos(theta) on both axes, which cannot be the planar point of a spherical
    target. We read it as: with rho the distance from the base, phi the azimuth and e the elevation, the
    arm's plane point is (rho cos e, rho sin e) = (sqrt(a^2 + b^2), c): the horizontal distance and
    the height. The FPE target is that point, encoded with the arm's own x, y basis; the base turns to
    the azimuth nearest atan2(b, a). A reach succeeds when the 3D end effector is within the tolerance.
    """

    def __init__(self, arm: ArmLike = "constrained", base_states: int = 64, method: str = "resonator",
                 seed: int = 0, d: int = 1024, tolerance: Optional[float] = None, **settings):
        if not isinstance(base_states, (int, np.integer)) or isinstance(base_states, bool) or base_states < 2:
            raise ValueError(f"base_states: is {base_states!r}; need an integer >= 2")
        if base_states > 4096:
            raise ValueError(f"base_states: is {base_states}; at most 4096 (a CML's node limit: it keeps n x n tables)")
        self.preset = arm if isinstance(arm, str) else (arm.name if isinstance(arm, _core.ArmSpec)
                                                        else str(arm.get("name", "custom")))
        self.method, self.seed, self.base_states = method, seed, int(base_states)
        self.controller = make_controller(arm, method=method, seed=seed, d=d, tolerance=tolerance, **settings)
        self.base = _core.circular_cml(d, self.base_states, seed=seed + 1)
        self.base_index = 0
        self._start = list(self.controller.current)

    @property
    def tolerance(self) -> float:
        return self.controller.config.tolerance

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

    def reach(self, target) -> Reach:
        try:
            t = np.asarray(target, float)
        except (TypeError, ValueError):
            raise ValueError(f"target: must be three finite coordinates, got {target!r}") from None
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"target: must be three finite coordinates, got {target!r}")
        azimuth, plane = self.split(t)
        base_start = self.base_index
        base_plan = self.base.plan(self.base_index, self.base.nearest_node(azimuth))
        if not base_plan.arrived:
            raise ValueError(f"base: cannot turn to the azimuth {azimuth:.4g} rad: {base_plan.reason}")
        result = self.controller.reach(plane)
        self.base_index = base_plan.nodes[-1]
        phi = self.base.node_angles
        arm = self.controller.arm
        rec = Reach.planar(self.controller, result, self.preset, self.method, self.seed)
        steps = max(len(base_plan.nodes), len(result.trajectory))
        pad = lambda seq, i: seq[min(i, len(seq) - 1)]
        final_phi = float(phi[self.base_index])
        ee = self.lift(result.end_effector, final_phi)
        displacement = float(np.linalg.norm(ee - t))
        status, reason, success = rec.status, rec.reason, rec.success
        if status == "reached" and displacement > self.tolerance:
            status, success = "beyond_tolerance", False
            reason = (f"the arm reached its plane point within {result.displacement:.4g}, but the base's nearest "
                      f"state ({final_phi:.4g} rad for {azimuth:.4g}) leaves the end effector {displacement:.4g} "
                      f"from the target, beyond the tolerance {self.tolerance:g}; more base states would close it")
        return dataclasses.replace(
            rec, target=[float(v) for v in t], status=status, reason=reason, success=success,
            start=[int(base_start)] + rec.start, indices=[int(self.base_index)] + rec.indices,
            angles_rad=[final_phi] + rec.angles_rad, joint_rad=[final_phi] + rec.joint_rad,
            end_effector=[float(v) for v in ee], displacement=displacement, steps=steps - 1,
            trajectory_rad=[[float(phi[pad(base_plan.nodes, i)])] + [float(a) for a in arm.angles(pad(result.trajectory, i))]
                            for i in range(steps)],
            plane_target=[float(v) for v in plane], azimuth_target=azimuth,
            plane_displacement=float(result.displacement), base_steps=base_plan.steps, base_states=self.base_states)


def joints_3d(lengths: Sequence[float], angles_rad: Sequence[float]) -> np.ndarray:
    """Analytic 3D kinematics of a record's angles (base azimuth first): (n + 1, 3) joint positions."""
    phi, seg = angles_rad[0], np.asarray(angles_rad[1:], float)
    steps = np.asarray(lengths, float)[:, None] * np.stack([np.cos(seg), np.sin(seg)], axis=1)
    plane = np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])
    return Arm3D.lift(plane, phi)


def presets() -> List[str]:
    return ["paper", "uniform29", "constrained", "ring<N>"]
