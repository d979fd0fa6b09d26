"""Scenes: obstacles in a planar arm's plane (:class:`cmlarm.Scene`, C++), read from and written to plain JSON.

The file's shape, for others to write::

    {"link_radius": 0.05,
     "obstacles": [{"type": "circle", "center": [1.0, 0.5], "radius": 0.2},
                   {"type": "box", "center": [0.0, 1.5], "size": [0.4, 0.2], "angle": 0.3}]}

``link_radius`` is the links' thickness (a capsule of that radius about each segment between joints), a box's
``angle`` its rotation in radians about its centre (default 0). Unknown keys, unknown types, missing fields,
non-numbers, non-positive sizes and NaN are refused with a message naming the element (``obstacles[2].radius``).

A 3D arm's scene (:class:`cmlarm.Scene3D`) has the same shape with spheres,
``{"type": "sphere", "center": [x, y, z], "radius": r}``; planar shapes and spheres do not mix in one scene.
"""

from __future__ import annotations

import json
import math
from typing import Any, Dict, List

from . import _core

#: Each shape's fields: required, then optional with its default.
FIELDS = {"circle": ({"center", "radius"}, {}), "box": ({"center", "size"}, {"angle": 0.0}),
          "sphere": ({"center", "radius"}, {})}
#: The shapes of a 3D arm's scene (cmlarm.Scene3D); the others are a planar arm's.
SHAPES_3D = ("sphere",)


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name}: is {value!r}; must be a number")
    if not math.isfinite(value):
        raise ValueError(f"{name}: is {value!r}; must be finite")
    return float(value)


def _pair(value: Any, name: str) -> List[float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{name}: is {value!r}; must be two numbers [x, y]")
    return [_number(v, f"{name}[{k}]") for k, v in enumerate(value)]


def shape_from_dict(d: Any, name: str = "obstacle"):
    """One obstacle of the file's shape (a cmlarm.Shape, or a cmlarm.Sphere for a 3D scene); ValueError naming
    `name` and the field when it is wrong."""
    if not isinstance(d, dict):
        raise ValueError(f"{name}: is {d!r}; must be an object with a type")
    kind = d.get("type")
    if kind not in FIELDS:
        raise ValueError(f"{name}.type: is {kind!r}; use one of {', '.join(FIELDS)}")
    required, optional = FIELDS[kind]
    unknown = set(d) - required - set(optional) - {"type"}
    if unknown:
        raise ValueError(f"{name}: unknown keys {sorted(unknown)} for a {kind} (its keys: "
                         f"{', '.join(sorted(required | set(optional)))})")
    missing = required - set(d)
    if missing:
        raise ValueError(f"{name}: a {kind} needs {', '.join(sorted(missing))}")
    if kind == "sphere":
        from .scene3d import Sphere

        c = d["center"]
        if not isinstance(c, (list, tuple)) or len(c) != 3:
            raise ValueError(f"{name}.center: is {c!r}; a sphere's centre is three numbers [x, y, z]")
        center3 = [_number(v, f"{name}.center[{k}]") for k, v in enumerate(c)]
        radius = _number(d["radius"], f"{name}.radius")
        if radius <= 0:
            raise ValueError(f"{name}.radius: is {radius:g}; must be > 0")
        return Sphere(center3, radius)
    center = _pair(d["center"], f"{name}.center")
    if kind == "circle":
        radius = _number(d["radius"], f"{name}.radius")
        if radius <= 0:
            raise ValueError(f"{name}.radius: is {radius:g}; must be > 0")
        return _core.Shape("circle", center, radius=radius)
    size = _pair(d["size"], f"{name}.size")
    if min(size) <= 0:
        raise ValueError(f"{name}.size: is {size}; both must be > 0")
    return _core.Shape("box", center, size=size, angle=_number(d.get("angle", 0.0), f"{name}.angle"))


def scene_from_dict(d: Any):
    """A scene from the file's shape (module docstring): a cmlarm.Scene, or a cmlarm.Scene3D when its obstacles
    are spheres; ValueError naming what is wrong."""
    if not isinstance(d, dict):
        raise ValueError(f"scene: is {type(d).__name__}; must be an object with link_radius and obstacles")
    unknown = set(d) - {"link_radius", "obstacles"}
    if unknown:
        raise ValueError(f"scene: unknown keys {sorted(unknown)} (its keys: link_radius, obstacles)")
    if "link_radius" not in d:
        raise ValueError("scene: link_radius is missing (the links' thickness; 0 for lines)")
    radius = _number(d["link_radius"], "link_radius")
    if radius < 0:
        raise ValueError(f"link_radius: is {radius:g}; must be >= 0")
    obstacles = d.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise ValueError(f"obstacles: is {obstacles!r}; must be a list")
    shapes = [shape_from_dict(o, f"obstacles[{k}]") for k, o in enumerate(obstacles)]
    solid = [o.get("type") in SHAPES_3D for o in obstacles]
    if any(solid) and not all(solid):
        first = solid.index(not solid[0])
        raise ValueError(f"obstacles[{first}]: a {obstacles[first]['type']} beside a {obstacles[0]['type']}: a scene "
                         f"is a planar arm's (circle, box) or a 3D arm's ({', '.join(SHAPES_3D)}), not both")
    if any(solid):
        from .scene3d import Scene3D

        if radius <= 0:
            raise ValueError("link_radius: is 0 with obstacles; must be > 0 (the motion check samples by it)")
        return Scene3D(radius, shapes)
    return _core.Scene(radius, shapes)


def load_scene(path: str):
    """A scene from a JSON file; ValueError naming the file and what is wrong in it."""
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except json.JSONDecodeError as err:
        raise ValueError(f"scene: {path} is not JSON: {err}") from None
    except OSError as err:
        raise ValueError(f"scene: cannot read {path}: {err.strerror}") from None
    try:
        return scene_from_dict(data)
    except ValueError as err:
        raise ValueError(f"scene {path}: {err}") from None


def scene_to_dict(scene) -> Dict[str, Any]:
    """The file's shape of a scene, planar or 3D (scene_from_dict(scene_to_dict(s)) is s)."""
    if hasattr(scene, "to_dict"):  # a cmlarm.Scene3D
        return scene.to_dict()
    out = []
    for s in scene.obstacles:
        if s.type == "circle":
            out.append({"type": "circle", "center": [float(v) for v in s.center], "radius": float(s.radius)})
        else:
            out.append({"type": "box", "center": [float(v) for v in s.center], "size": [float(v) for v in s.size],
                        "angle": float(s.angle)})
    return {"link_radius": float(scene.link_radius), "obstacles": out}
