"""Scenes in 3D: spheres about a 3D arm (:class:`cmlarm.Arm3D`), its links capsules of ``link_radius``.

A 3D arm's plane arm moves in the plane its base turns it to, so each sphere is, for that plane, a circle of the
planar scene (:meth:`Scene3D.plane_scene`): a sphere of radius R whose centre is dp from the plane touches a link
of radius r lying in the plane exactly when the link's centre line comes within sqrt((R + r)^2 - dp^2) of the
centre's foot in the plane, so the circle's radius is that less r (a sphere further than R + r from the plane is
no circle; one whose circle would have no radius left is a circle of radius 1e-9, which refuses a little more
than the sphere does). Every check of the plane arm's configurations and motions then runs in the planar
controller, in C++. What only the 3D arm does, the base's turn with the arm standing in its plane, is checked
here (:meth:`Scene3D.first_contact` of sampled poses).

The file's shape: ``{"link_radius": r, "obstacles": [{"type": "sphere", "center": [x, y, z], "radius": R}]}``
(:func:`cmlarm.scene.load_scene` reads it; planar and 3D shapes do not mix).
"""

from __future__ import annotations

import math
from typing import Dict, Sequence

import numpy as np

from . import _core

#: The radius of a sphere's circle in a plane it only grazes (see the module's text).
GRAZE = 1e-9


class Sphere:
    """A ball: centre (3 finite numbers) and radius (> 0)."""

    __slots__ = ("center", "radius")

    def __init__(self, center: Sequence[float], radius: float):
        c = np.asarray(center, float)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ValueError(f"center: is {center!r}; a sphere's centre is three finite numbers [x, y, z]")
        if isinstance(radius, bool) or not isinstance(radius, (int, float, np.floating)) or not math.isfinite(radius) \
                or radius <= 0:
            raise ValueError(f"radius: is {radius!r}; a sphere's radius must be a finite number > 0")
        self.center, self.radius = c, float(radius)

    def __repr__(self) -> str:
        return f"Sphere({self.center.tolist()}, {self.radius:g})"


class Scene3D:
    """Spheres about a 3D arm whose links are capsules of `link_radius` (> 0 when there are spheres)."""

    def __init__(self, link_radius: float, obstacles: Sequence[Sphere] = ()):
        if isinstance(link_radius, bool) or not isinstance(link_radius, (int, float)) or not math.isfinite(link_radius) \
                or link_radius < 0:
            raise ValueError(f"link_radius: is {link_radius!r}; must be a finite number >= 0")
        obstacles = list(obstacles)
        for k, s in enumerate(obstacles):
            if not isinstance(s, Sphere):
                raise TypeError(f"obstacles[{k}]: is {s!r}; a 3D scene holds cmlarm.Sphere obstacles")
        if obstacles and link_radius <= 0:
            raise ValueError("link_radius: is 0 with obstacles; the motion check samples poses so that no point "
                             "moves more than the link radius between checks, which needs a radius > 0")
        self.link_radius = float(link_radius)
        self.obstacles = tuple(obstacles)  # fixed: a changed scene is a new Scene3D (the checks cache the centres)
        self._c = np.array([s.center for s in obstacles], float).reshape(-1, 3)
        self._r = np.array([s.radius for s in obstacles], float)

    def distances(self, points) -> np.ndarray:
        """(obstacles,): each sphere's least distance to the chain of segments through `points` (k x 3), less its
        radius and the link radius (<= 0: touching)."""
        p = np.asarray(points, float).reshape(-1, 3)
        if not len(self.obstacles):
            return np.zeros(0)
        a, b = p[:-1], p[1:]
        ab = b - a
        ac = self._c[:, None, :] - a[None]
        den = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
        t = np.clip(np.einsum("sij,ij->si", ac, ab) / den, 0.0, 1.0)
        near = a[None] + t[..., None] * ab[None]
        d = np.linalg.norm(near - self._c[:, None, :], axis=2).min(axis=1)
        return d - self._r - self.link_radius

    def first_contact(self, points) -> int:
        """The index of the first sphere the capsules through `points` touch, or -1."""
        d = self.distances(points)
        hit = np.flatnonzero(d <= 0)
        return int(hit[0]) if hit.size else -1

    def free(self, points) -> bool:
        """Whether the capsules through `points` (k x 3) touch no sphere."""
        return self.first_contact(points) < 0

    def plane_scene(self, origin, u_axis, v_axis):
        """(the planar scene, the sphere of each of its circles) of the plane through `origin` spanned by the unit
        vectors `u_axis` and `v_axis` (its points origin + u u_axis + v v_axis): each sphere that comes within the
        link radius of the plane as the circle that touches the plane's links exactly when it does (module text)."""
        o, eu, ev = (np.asarray(v, float) for v in (origin, u_axis, v_axis))
        shapes, which = [], []
        for k, s in enumerate(self.obstacles):
            w = s.center - o
            u, v = float(w @ eu), float(w @ ev)
            dp = float(np.linalg.norm(w - u * eu - v * ev))
            reach = s.radius + self.link_radius
            if dp >= reach:
                continue
            radius = math.sqrt(reach * reach - dp * dp) - self.link_radius
            shapes.append(_core.Shape("circle", [u, v], radius=max(radius, GRAZE)))
            which.append(k)
        return _core.Scene(self.link_radius, shapes), which

    def to_dict(self) -> Dict:
        """The file's shape."""
        return {"link_radius": self.link_radius,
                "obstacles": [{"type": "sphere", "center": s.center.tolist(), "radius": s.radius}
                              for s in self.obstacles]}

    def __repr__(self) -> str:
        return f"Scene3D({self.link_radius:g}, {self.obstacles!r})"


__all__ = ["GRAZE", "Scene3D", "Sphere"]
