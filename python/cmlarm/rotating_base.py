"""The 3D arm's rotating base, stated generally: a joint about any axis, and the plane of the planar chain
parallel to that axis at a signed distance from it (the offset-plane rule, written once).

Frame. The base joint turns about the unit ``axis`` b through ``origin`` o. At base angle 0 the chain's
plane is spanned by ``reference`` e (a unit vector perpendicular to b, the plane's first coordinate u) and b
(its second, v), and lies at the signed distance ``offset`` d along n = b x e. At base angle phi (right-handed
about b) e and n turn to e_phi = cos(phi) e + sin(phi) n and n_phi = -sin(phi) e + cos(phi) n, and the plane
point (u, v) is the 3D point o + u e_phi + d n_phi + v b. The planar chain starts at ``shoulder`` (u0, v0) of
the plane: its 2D point (x, y) is the plane point (u0 + x, v0 + y).

Split. A target t, r = t - o, has height v = r.b and, across the axis, X = r.e, Y = r.n at distance
rho = hypot(X, Y). A plane at distance d from the axis passes through it at two base angles: u = +s or
u = -s with s = sqrt(rho^2 - d^2), phi = atan2(Y, X) - atan2(d, u) (for u = +s: atan2(Y, X) - asin(d / rho)).
Targets nearer the axis than |d| lie in no plane: the nearest is the plane at u = 0. The default base (axis
z through the origin, reference x, offset 0, shoulder 0, a full circle) is the paper's (Sec. III.E) and
splits exactly as :func:`cmlarm.kinematics.split`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .kinematics import lift, split

#: The named axes a base may turn about.
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
#: The reference direction (angle 0) of a base about a named axis, unless given: x for z, y for x, z for y.
REFERENCES = {"x": (0.0, 1.0, 0.0), "y": (0.0, 0.0, 1.0), "z": (1.0, 0.0, 0.0)}
TWO_PI = 2 * math.pi
VectorLike = Union[str, Sequence[float], np.ndarray]


def unit_vector(value: VectorLike, name: str) -> np.ndarray:
    """A unit 3-vector from a named axis ("x", "y", "z", optionally "-x") or three finite numbers."""
    if isinstance(value, str):
        sign, key = (-1.0, value[1:]) if value.startswith("-") else (1.0, value)
        if key not in AXES:
            raise ValueError(f"{name}: is {value!r}; name an axis x, y or z (or -x, -y, -z) or give three numbers")
        return sign * np.array(AXES[key])
    v = three(value, name)
    norm = float(np.linalg.norm(v))
    if not norm > 1e-12:
        raise ValueError(f"{name}: is {list(v)}; must not be the zero vector")
    return v / norm


def three(value, name: str) -> np.ndarray:
    """Three finite numbers as a float array, or ValueError naming `name`."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be three finite numbers, got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: must be three finite numbers, got {value!r}")
    return v


@dataclasses.dataclass(frozen=True)
class Aim3D:
    """Where one base state puts a 3D target: the base angle and state, the target's point in the chain's 2D
    frame, its distance from that plane (out of the plane, which no planar reach can close), and the branch."""

    azimuth: float       #: the continuous base angle the branch asks for
    index: int           #: the base state chosen (nearest to azimuth within the base's range)
    angle: float         #: that state's angle
    point: Tuple[float, float]  #: the target in the chain's 2D frame (from the shoulder)
    out_of_plane: float  #: the target's distance from the plane at that state
    u_sign: int          #: +1: the target on the reference side of the axis (u >= 0); -1: over the axis
    in_plane: bool       #: the target is not nearer the axis than the offset


@dataclasses.dataclass(frozen=True)
class RotatingBase:
    """A base joint about `axis` through `origin`, its range [start, start + span] (a full circle when span
    >= 2 pi) in `states` states, and the plane of the chain at `offset` from the axis (module docstring)."""

    axis: Tuple[float, float, float] = (0.0, 0.0, 1.0)
    origin: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    reference: Optional[Tuple[float, float, float]] = None
    offset: float = 0.0
    shoulder: Tuple[float, float] = (0.0, 0.0)
    start: float = 0.0
    span: float = TWO_PI
    states: int = 64

    def __post_init__(self):
        axis_name = self.axis if isinstance(self.axis, str) else None
        b = unit_vector(self.axis, "base.axis")
        ref = self.reference if self.reference is not None else REFERENCES.get((axis_name or "").lstrip("-"))
        if ref is None:  # any direction perpendicular to b: the coordinate axis least parallel to it
            ref = np.eye(3)[int(np.argmin(np.abs(b)))]
        e = unit_vector(ref, "base.reference")
        e = e - np.dot(e, b) * b
        if not np.linalg.norm(e) > 1e-9:
            raise ValueError(f"base.reference: is {list(ref)}, parallel to the axis {list(b)}; it must be perpendicular to it")
        e /= np.linalg.norm(e)
        shoulder = np.asarray(self.shoulder, dtype=float)
        if shoulder.shape != (2,) or not np.all(np.isfinite(shoulder)):
            raise ValueError(f"base.shoulder: must be two finite numbers (u, v), got {self.shoulder!r}")
        for name in ("offset", "start", "span"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"base.{name}: is {getattr(self, name)!r}; must be finite")
        if not self.span > 0:
            raise ValueError(f"base.span: is {self.span!r}; a base's range must be > 0 radians")
        if not isinstance(self.states, (int, np.integer)) or isinstance(self.states, bool) or not 2 <= self.states <= 4096:
            raise ValueError(f"base.states: is {self.states!r}; need an integer in 2..4096 (a CML's node limit)")
        set_ = object.__setattr__
        set_(self, "axis", tuple(float(v) for v in b))
        set_(self, "origin", tuple(float(v) for v in three(self.origin, "base.origin")))
        set_(self, "reference", tuple(float(v) for v in e))
        set_(self, "shoulder", (float(shoulder[0]), float(shoulder[1])))
        set_(self, "offset", float(self.offset))
        set_(self, "states", int(self.states))

    # ---- geometry ----------------------------------------------------------------------------------
    @property
    def full_circle(self) -> bool:
        return self.span >= TWO_PI - 1e-12

    @property
    def paper(self) -> bool:
        """Is this the paper's base (about z through the origin, reference x, no offset, no shoulder, a circle)?"""
        return (self.axis == (0.0, 0.0, 1.0) and self.origin == (0.0, 0.0, 0.0) and self.reference == (1.0, 0.0, 0.0)
                and self.offset == 0.0 and self.shoulder == (0.0, 0.0) and self.full_circle)

    @property
    def frame(self) -> np.ndarray:
        """(3, 3): the rows e, n, b at base angle 0."""
        b, e = np.array(self.axis), np.array(self.reference)
        return np.stack([e, np.cross(b, e), b])

    def angles(self) -> np.ndarray:
        """The base states' angles: start + 2 pi k / m on a circle, m angles from start to start + span else."""
        if self.full_circle:
            return self.start + TWO_PI * np.arange(self.states) / self.states
        return np.linspace(self.start, self.start + self.span, self.states)

    def spacing(self) -> float:
        """Radians between neighbouring base states."""
        return TWO_PI / self.states if self.full_circle else self.span / (self.states - 1)

    def cml(self, d: int, seed: int) -> _core.Cml:
        """The base's CML: circular-coded (Eq. 21-24) on a ring for a full circle; for a range, the same
        circular states on a line of m nodes (no edge from the last state back to the first)."""
        if self.full_circle:
            return _core.circular_cml(d, self.states, seed=seed, offset=self.start)
        states = _core.circular_states(d, self.states, seed=seed)
        return _core.Cml(states, _core.linear_edges(self.states), node_angles=self.angles())

    def lift(self, points, angle: float) -> np.ndarray:
        """Points (..., 2) of the chain's 2D frame at base angle `angle` to 3D (..., 3)."""
        p = np.asarray(points, dtype=float)
        if self.paper:
            return lift(p, angle)
        e, n, b = self.frame
        c, s = math.cos(angle), math.sin(angle)
        e_phi, n_phi = c * e + s * n, -s * e + c * n
        u, v = p[..., :1] + self.shoulder[0], p[..., 1:2] + self.shoulder[1]
        return np.asarray(self.origin) + u * e_phi + self.offset * n_phi + v * b

    def branches(self, target) -> List[Tuple[float, int, bool]]:
        """(base angle, sign of u, in a plane at all) of the planes through a target, u >= 0 first. The paper's
        base gives one (Sec. III.E: the azimuth of the target, u = its horizontal distance)."""
        t = np.asarray(target, dtype=float)
        if self.paper:
            return [(split(t)[0], 1, True)]
        e, n, _ = self.frame
        r = t - np.asarray(self.origin)
        x, y = float(r @ e), float(r @ n)
        rho, d = math.hypot(x, y), self.offset
        psi = math.atan2(y, x)
        if rho <= abs(d):  # nearer the axis than the plane: the plane nearest it, at u = 0
            return [(psi - math.copysign(math.pi / 2, d) if d else psi, 1, rho == abs(d))]
        s = math.sqrt(rho * rho - d * d)
        return [(psi - math.atan2(d, s), 1, True), (psi - math.atan2(d, -s), -1, True)]

    def place(self, target, angle: float) -> Tuple[Tuple[float, float], float]:
        """The target's point in the chain's 2D frame at base angle `angle` (its projection on that plane) and
        its distance from the plane. The paper's base keeps the continuous split's point (horizontal distance,
        height), as Sec. III.E reads."""
        t = np.asarray(target, dtype=float)
        c, s = math.cos(angle), math.sin(angle)
        if self.paper:
            return split(t)[1], abs(-float(t[0]) * s + float(t[1]) * c)
        e, n, b = self.frame
        r = t - np.asarray(self.origin)
        u, w = float(r @ (c * e + s * n)), float(r @ (-s * e + c * n)) - self.offset
        return (u - self.shoulder[0], float(r @ b) - self.shoulder[1]), abs(w)

    def aims(self, target, nearest: Callable[[float], int], node_angles: np.ndarray) -> List[Aim3D]:
        """For each branch (u >= 0 first), the base state `nearest` gives for its angle and where that state
        puts the target."""
        out = []
        for azimuth, sign, in_plane in self.branches(target):
            index = int(nearest(azimuth))
            angle = float(node_angles[index])
            point, w = self.place(target, angle)
            out.append(Aim3D(azimuth, index, angle, point, w, sign, in_plane))
        return out

    def record(self) -> dict:
        """The base as plain data (a record's ``base``)."""
        return {"axis": list(self.axis), "origin": list(self.origin), "reference": list(self.reference),
                "offset": self.offset, "shoulder": list(self.shoulder), "start_rad": self.start,
                "span_rad": min(self.span, TWO_PI), "states": self.states}

