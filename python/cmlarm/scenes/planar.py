"""Scenes: obstacles in a planar arm's plane (:class:`cmlarm.Scene`, C++), read from and written to plain JSON.

The file's shape, for others to write::

    {"link_radius": 0.05,
     "obstacles": [{"type": "circle", "center": [1.0, 0.5], "radius": 0.2},
                   {"type": "box", "center": [0.0, 1.5], "size": [0.4, 0.2], "angle": 0.3}]}

``link_radius`` is the links' thickness (a capsule of that radius about each segment between joints), a box's
``angle`` its rotation in radians about its centre (default 0). A floor, ``{"type": "floor", "height": h}``, is
everything below height h: a pose touches it when a joint other than the base comes within the link radius of it
(the base stands on it; a floor above the base is refused by the controller). A link lying on it has its centre
line r above it, so a ring arm stretched along +x (its start, every joint at height 0) needs h < -r. Unknown keys, unknown types, missing fields,
non-numbers, non-positive sizes and NaN are refused with a message naming the element (``obstacles[2].radius``).

A 3D arm's scene (:class:`cmlarm.Scene3D`) has the same shape with spheres, ``{"type": "sphere", "center":
[x, y, z], "radius": r}``, and boxes of three coordinates, ``{"type": "box", "center": [x, y, z], "size": [a, b,
c], "rotation": [roll, pitch, yaw]}`` (radians about the fixed x, y, z axes, a URDF's ``rpy``; default none). A
box is a 3D arm's when its centre has three coordinates; planar and 3D shapes do not mix in one scene.
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Dict, List

from .. import _core

#: Each shape's fields: required, then optional with its default.
FIELDS = {"circle": ({"center", "radius"}, {}), "box": ({"center", "size"}, {"angle": 0.0}),
          "floor": ({"height"}, {}), "sphere": ({"center", "radius"}, {})}
#: A 3D box's (a box whose centre has three coordinates).
BOX_3D = ({"center", "size"}, {"rotation": [0.0, 0.0, 0.0]})
#: The shapes of a 3D arm's scene (cmlarm.Scene3D); the others are a planar arm's.
SHAPES_3D = ("sphere", "box")


def _is_3d(d: Any) -> bool:
    """Is this obstacle of the file a 3D arm's (a sphere, or a box whose centre has three coordinates)?"""
    if not isinstance(d, dict):
        return False
    c = d.get("center")
    return d.get("type") == "sphere" or (d.get("type") == "box" and isinstance(c, (list, tuple)) and len(c) == 3)


def _triple(value: Any, name: str, what: str) -> List[float]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError(f"{name}: is {value!r}; {what} is three numbers")
    return [_number(v, f"{name}[{k}]") for k, v in enumerate(value)]


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}: is {value!r}; must be a number")
    try:
        v = float(value)
    except OverflowError:
        raise ValueError(f"{name}: is an integer of {len(str(abs(int(value))))} digits; too large for a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: is {value!r}; must be finite")
    return v


def _pair(value: Any, name: str) -> List[float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{name}: is {value!r}; must be two numbers [x, y]")
    return [_number(v, f"{name}[{k}]") for k, v in enumerate(value)]


def _solid(name: str, make, *args):
    """A 3D obstacle of the file made by its class (whose values the C++ check of a solid judges), its error
    named by `name` (obstacles[k].radius: ...)."""
    try:
        return make(*args)
    except ValueError as err:
        raise ValueError(f"{name}.{err}") from None


def shape_from_dict(d: Any, name: str = "obstacle"):
    """One obstacle of the file's shape (a cmlarm.Shape, or a cmlarm.Sphere for a 3D scene); ValueError naming
    `name` and the field when it is wrong."""
    if not isinstance(d, dict):
        raise ValueError(f"{name}: is {d!r}; must be an object with a type")
    kind = d.get("type")
    if not isinstance(kind, str) or kind not in FIELDS:
        raise ValueError(f"{name}.type: is {kind!r}; use one of {', '.join(FIELDS)}")
    required, optional = BOX_3D if _is_3d(d) and kind == "box" else FIELDS[kind]
    unknown = set(d) - required - set(optional) - {"type"}
    if unknown:
        raise ValueError(f"{name}: unknown keys {sorted(unknown)} for a {kind} (its keys: "
                         f"{', '.join(sorted(required | set(optional)))})")
    missing = required - set(d)
    if missing:
        raise ValueError(f"{name}: a {kind} needs {', '.join(sorted(missing))}")
    if kind == "box" and _is_3d(d):
        from .spatial import Box3D

        center3 = _triple(d["center"], f"{name}.center", "a 3D box's centre")
        size = _triple(d["size"], f"{name}.size", "a 3D box's size (along its axes)")
        rotation = _triple(d.get("rotation", [0.0, 0.0, 0.0]), f"{name}.rotation", "a box's rotation [roll, pitch, yaw]")
        return _solid(name, Box3D, center3, size, rotation)
    if kind == "sphere":
        from .spatial import Sphere

        center3 = _triple(d["center"], f"{name}.center", "a sphere's centre [x, y, z]")
        return _solid(name, Sphere, center3, _number(d["radius"], f"{name}.radius"))
    if kind == "floor":
        return _core.Shape("floor", height=_number(d["height"], f"{name}.height"))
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
    solid = [_is_3d(o) for o in obstacles]
    if any(solid) and not all(solid):
        first = solid.index(not solid[0])
        what = ["a planar " + o["type"] if not s3 else "a 3D " + o["type"] for o, s3 in ((obstacles[first], solid[first]),
                                                                                        (obstacles[0], solid[0]))]
        raise ValueError(f"obstacles[{first}]: {what[0]} beside {what[1]}: a scene is a planar arm's (circles, boxes "
                         f"of two coordinates, floors) or a 3D arm's (spheres, boxes of three), not both")
    if any(solid):
        from .spatial import Scene3D

        if radius <= 0:
            raise ValueError("link_radius: is 0 with obstacles; must be > 0 (the motion check samples by it)")
        return Scene3D(radius, shapes)
    return _core.Scene(radius, shapes)


def load_scene(path: str):
    """A scene from a JSON file; ValueError naming the file and what is wrong in it."""
    from ..io.files import read_json

    data = read_json(path, "scene")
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
        if s.type == "cuboid":
            raise ValueError("scene: a 3D box's trace in a plane (a cuboid, Scene3D.plane_scene) is not written to a "
                             "file; write the Scene3D it came from")
        if s.type == "circle":
            out.append({"type": "circle", "center": [float(v) for v in s.center], "radius": float(s.radius)})
        elif s.type == "floor":
            out.append({"type": "floor", "height": float(s.height)})
        else:
            out.append({"type": "box", "center": [float(v) for v in s.center], "size": [float(v) for v in s.size],
                        "angle": float(s.angle)})
    return {"link_radius": float(scene.link_radius), "obstacles": out}
