"""Scenes in 3D: spheres and boxes about a 3D arm (:class:`cmlarm.Arm3D`), its links capsules of ``link_radius``.

A 3D arm's plane arm moves in the plane its base turns it to, so each obstacle is, for that plane, a shape of the
planar scene (:meth:`Scene3D.plane_scene`, C++): a sphere of radius R whose centre is dp from the plane touches a
link of radius r lying in the plane exactly when the link's centre line comes within sqrt((R + r)^2 - dp^2) of the
centre's foot in the plane, so it is the circle of that radius less r (a sphere further than R + r from the plane
is no circle; one whose circle would have no radius left is a circle of radius :data:`GRAZE`, which refuses a
little more than the sphere does); a box within r of the plane is a ``cuboid`` of the planar scene, tested by the
exact 3D distance from each link's segment to the box. Every check of the plane arm's configurations and motions
then runs in the planar controller. What only the 3D arm does, the base's turn with the arm standing in its plane,
is checked by :meth:`Scene3D.first_contact` of sampled poses (also C++).

The file's shape: ``{"link_radius": r, "obstacles": [{"type": "sphere", "center": [x, y, z], "radius": R},
{"type": "box", "center": [x, y, z], "size": [a, b, c], "rotation": [roll, pitch, yaw]}]}`` (a box's sizes along
its own axes, its rotation in radians about the fixed x, y, z axes in that order, as a URDF's ``rpy``: default no
rotation; :func:`cmlarm.scenes.planar.load_scene` reads it; planar and 3D shapes do not mix).
"""

from __future__ import annotations

import math
import numbers
from typing import Dict, Sequence

import numpy as np

from .. import _core
from ..arm.kinematics import rpy_matrix

#: The radius of a sphere's circle in a plane it only grazes (see the module's text).
GRAZE = _core._GRAZE


class Sphere:
    """A ball: centre (3 finite numbers) and radius (> 0), checked by the C++ solid it holds (check_solid)."""

    __slots__ = ("center", "radius", "_solid")

    def __init__(self, center: Sequence[float], radius: float):
        self._solid = _core._Solid("sphere", center, radius=radius)
        self.center, self.radius = np.asarray(self._solid.center, float), float(self._solid.radius)

    def __reduce__(self):
        return Sphere, (self.center.tolist(), self.radius)

    def solid(self):
        """The C++ obstacle (cmlarm._core._Solid)."""
        return self._solid

    def to_dict(self) -> Dict:
        return {"type": "sphere", "center": self.center.tolist(), "radius": self.radius}

    def __repr__(self) -> str:
        return f"Sphere({self.center.tolist()}, {self.radius:g})"


class Box3D:
    """A box: centre (3 finite numbers), sizes along its own axes (3 numbers > 0), rotation (roll, pitch, yaw in
    radians about the fixed x, y, z axes, :func:`cmlarm.arm.kinematics.rpy_matrix`; default none). The centre and
    sizes are checked by the C++ solid it holds (check_solid); the angles, its own form, here."""

    __slots__ = ("center", "size", "rotation", "_solid")

    def __init__(self, center: Sequence[float], size: Sequence[float], rotation: Sequence[float] = (0.0, 0.0, 0.0)):
        try:
            angles = np.asarray(rotation, float)
        except (TypeError, ValueError):
            angles = None
        if angles is None or angles.shape != (3,) or not np.all(np.isfinite(angles)):
            raise ValueError(f"rotation: is {rotation!r}; a box's rotation is three finite angles [roll, pitch, yaw] "
                             "in radians")
        self._solid = _core._Solid("box", center, size=size, rotation=rpy_matrix(angles))
        self.center, self.size, self.rotation = (np.asarray(self._solid.center, float),
                                                 np.asarray(self._solid.size, float), angles)

    def __reduce__(self):
        return Box3D, (self.center.tolist(), self.size.tolist(), self.rotation.tolist())

    def matrix(self) -> np.ndarray:
        """Its axes as the columns of a rotation."""
        return rpy_matrix(self.rotation)

    def corners(self) -> np.ndarray:
        """(8, 3): its corners."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
        return self.center + (signs * (0.5 * self.size)) @ self.matrix().T

    def solid(self):
        """The C++ obstacle (cmlarm._core._Solid)."""
        return self._solid

    def to_dict(self) -> Dict:
        return {"type": "box", "center": self.center.tolist(), "size": self.size.tolist(),
                "rotation": self.rotation.tolist()}

    def __repr__(self) -> str:
        return f"Box3D({self.center.tolist()}, {self.size.tolist()}, {self.rotation.tolist()})"


class Scene3D:
    """Spheres and boxes about a 3D arm whose links are capsules of `link_radius` (> 0 when there are obstacles).
    Its checks run in C++ (cmlarm._core._Scene3D)."""

    def __init__(self, link_radius: float, obstacles: Sequence = ()):
        if isinstance(link_radius, (bool, np.bool_)) or not isinstance(link_radius, numbers.Real) \
                or not math.isfinite(link_radius) or link_radius < 0:
            raise ValueError(f"link_radius: is {link_radius!r}; must be a finite number >= 0")
        obstacles = list(obstacles)
        for k, s in enumerate(obstacles):
            if not isinstance(s, (Sphere, Box3D)):
                raise TypeError(f"obstacles[{k}]: is {s!r}; a 3D scene holds cmlarm.Sphere and cmlarm.Box3D obstacles")
        if obstacles and link_radius <= 0:
            raise ValueError("link_radius: is 0 with obstacles; the links' thickness must be > 0 for the motion check "
                             "between sampled poses (cmlarm.sample_step)")
        self.link_radius = float(link_radius)
        self.obstacles = tuple(obstacles)  # fixed: a changed scene is a new Scene3D (the C++ scene is built once)
        self._core = _core._Scene3D(self.link_radius, [s.solid() for s in obstacles])

    def __reduce__(self):
        return Scene3D, (self.link_radius, self.obstacles)

    def distances(self, points) -> np.ndarray:
        """(obstacles,): each obstacle's least distance to the chain of segments through `points` (k x 3), less the
        link radius (<= 0: touching; a sphere's goes below 0 inside it)."""
        return np.asarray(self._core.distances(points), float)

    def first_contact(self, points) -> int:
        """The index of the first obstacle the capsules through `points` touch, or -1."""
        return int(self._core.first_contact(points))

    def free(self, points) -> bool:
        """Whether the capsules through `points` (k x 3) touch no obstacle."""
        return self.first_contact(points) < 0

    def plane_scene(self, origin, u_axis, v_axis):
        """(the planar scene, the obstacle of each of its shapes) of the plane through `origin` spanned by the
        unit vectors `u_axis` and `v_axis` (its points origin + u u_axis + v v_axis): each obstacle that comes
        within the link radius of the plane as the shape that touches the plane's links exactly when it does
        (module text)."""
        scene, which = self._core.plane_scene(*(np.asarray(v, float) for v in (origin, u_axis, v_axis)))
        return scene, [int(k) for k in which]

    def to_dict(self) -> Dict:
        """The file's shape."""
        return {"link_radius": self.link_radius, "obstacles": [s.to_dict() for s in self.obstacles]}

    def __repr__(self) -> str:
        return f"Scene3D({self.link_radius:g}, {self.obstacles!r})"


__all__ = ["GRAZE", "Box3D", "Scene3D", "Sphere", "rpy_matrix"]
