"""A URDF's serial chain from its root link to a tip link, and its forward kinematics (numpy).

The file is parsed by ``urdf-parser-py`` (the ROS project's parser, ``pip install cmlarm[robots]``): a
13 kB pure-Python package on lxml whose parse errors name the XML element (``/robot/joint[@name='j']/
origin[@xyz]``), where yourdfpy pulls trimesh with its extras (scipy, shapely, rtree, ...) and quietly
recovers a truncated file. Every error here is a ValueError that names the file and the element.

Forward kinematics follows the URDF specification: a joint's frame is its parent link's frame times the
joint's origin (xyz, then roll-pitch-yaw about the fixed x, y, z axes), then its motion about (revolute,
continuous) or along (prismatic) its axis, given in the joint's frame (default x). The tip is the origin of
the tip link's frame, in the root link's frame.
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

#: Joint types a chain may hold; "floating" and "planar" joints are refused (six and three degrees of freedom).
MOVABLE = ("revolute", "continuous", "prismatic")


@dataclasses.dataclass(frozen=True)
class Joint:
    """One joint of the chain: its origin (4 x 4, in the parent link's frame), axis (unit, in its own frame),
    limits (-inf, inf for a continuous joint) and type."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float

    @property
    def movable(self) -> bool:
        return self.type in MOVABLE


@dataclasses.dataclass(frozen=True)
class Chain:
    """The joints from the root link to the tip link of a URDF, root first."""

    path: str
    robot: str
    root: str
    tip: str
    joints: Tuple[Joint, ...]
    all_joints: Tuple[str, ...]  #: every joint the file names (to tell "not in the file" from "not on the chain")

    @property
    def movable(self) -> List[Joint]:
        return [j for j in self.joints if j.movable]

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(name)

    def transforms(self, q: Dict[str, np.ndarray]) -> List[np.ndarray]:
        """Each joint's frame (N, 4, 4) after its origin and before its motion, then the tip's, for the
        positions q[name] (N,) of every movable joint: the frames of N poses at once."""
        n = len(next(iter(q.values()))) if q else 1
        t = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
        out = []
        for j in self.joints:
            t = t @ j.origin
            out.append(t)
            if j.movable:
                t = t @ motion(j, np.asarray(q[j.name], dtype=float))
        out.append(t)
        return out

    def tip_positions(self, q: Dict[str, np.ndarray]) -> np.ndarray:
        """(N, 3): the tip's position in the root link's frame for each of N poses."""
        return self.transforms(q)[-1][:, :3, 3]

    def axes(self, q: Dict[str, np.ndarray]) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
        """Per movable joint, (N, 3) its axis and (N, 3) a point of it, in the root link's frame."""
        frames = self.transforms(q)
        return {j.name: (frames[k][:, :3, :3] @ j.axis, frames[k][:, :3, 3])
                for k, j in enumerate(self.joints) if j.movable}


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll): the URDF's roll, pitch, yaw about the fixed x, y, z axes."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def motion(joint: Joint, q: np.ndarray) -> np.ndarray:
    """(N, 4, 4): a joint's motion by q (N,): a rotation about its axis (Rodrigues) or a translation along it."""
    m = np.broadcast_to(np.eye(4), (len(q), 4, 4)).copy()
    a = joint.axis
    if joint.type == "prismatic":
        m[:, :3, 3] = q[:, None] * a
        return m
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    s, c = np.sin(q)[:, None, None], np.cos(q)[:, None, None]
    m[:, :3, :3] = np.eye(3) + s * k + (1 - c) * (k @ k)
    return m


def _parse(path: str):
    """The urdf_parser_py model of a file; its warnings (unknown tags) are dropped, its errors raised."""
    try:
        from urdf_parser_py import urdf as parser
        from urdf_parser_py.xml_reflection import core
    except ImportError:  # pragma: no cover - the extra is installed wherever the robot tests run
        raise ValueError("urdf: reading a URDF needs urdf-parser-py: pip install 'cmlarm[robots]'") from None
    if not os.path.isfile(path):
        raise ValueError(f"urdf: {path} is not a file")
    try:
        with open(path, "rb") as fh:
            text = fh.read()
    except OSError as err:
        raise ValueError(f"urdf: {path} cannot be read: {err}") from None
    saved = core.on_error
    core.on_error = lambda message: None
    try:
        return parser.URDF.from_xml_string(text)
    except Exception as err:  # lxml's XMLSyntaxError, the parser's ParseError, AssertionError, ...
        text = " ".join(str(err).split())
        raise ValueError(f"urdf: {path} does not parse: {text or type(err).__name__}") from None
    finally:
        core.on_error = saved


def _joint(path: str, j) -> Joint:
    """A parsed joint as a Joint, checked: a known type, a finite origin, a non-zero axis, limits in order."""
    where = f"urdf: {path}: joint '{j.name}'"
    if j.type in ("floating", "planar"):
        raise ValueError(f"{where} on the chain to the tip is {j.type} ({'six' if j.type == 'floating' else 'three'} "
                         "degrees of freedom): a chain of revolute, continuous, prismatic and fixed joints is needed")
    if j.type not in MOVABLE + ("fixed",):
        raise ValueError(f"{where} has the unknown type {j.type!r}")
    xyz = list(j.origin.xyz) if j.origin is not None and j.origin.xyz is not None else [0.0, 0.0, 0.0]
    rpy = list(j.origin.rpy) if j.origin is not None and j.origin.rpy is not None else [0.0, 0.0, 0.0]
    if len(xyz) != 3 or len(rpy) != 3 or not np.all(np.isfinite(xyz + rpy)):
        raise ValueError(f"{where}: <origin> must have three finite xyz and rpy, got xyz={xyz} rpy={rpy}")
    origin = np.eye(4)
    origin[:3, :3], origin[:3, 3] = rpy_matrix(rpy), xyz
    axis = np.asarray(j.axis if j.axis is not None else [1.0, 0.0, 0.0], dtype=float)
    if axis.shape != (3,) or not np.all(np.isfinite(axis)) or not np.linalg.norm(axis) > 1e-12:
        raise ValueError(f"{where}: <axis xyz> must be a non-zero finite vector, got {list(axis)}")
    lower, upper = -math.inf, math.inf
    if j.type in ("revolute", "prismatic"):
        if j.limit is None or j.limit.lower is None or j.limit.upper is None:
            raise ValueError(f"{where} is {j.type} without <limit lower upper>")
        lower, upper = float(j.limit.lower), float(j.limit.upper)
        if not (math.isfinite(lower) and math.isfinite(upper) and lower <= upper):
            raise ValueError(f"{where}: <limit> needs finite lower <= upper, got lower={lower} upper={upper}")
    if getattr(j, "mimic", None) is not None:
        raise ValueError(f"{where} mimics '{j.mimic.joint}': mimic joints are not supported")
    return Joint(j.name, j.type, j.parent, j.child, origin, axis / np.linalg.norm(axis), lower, upper)


def read_chain(path: str, tip: str) -> Chain:
    """The chain of `path` from its root link to the link `tip`, checked (module docstring)."""
    path = os.fspath(path)
    robot = _parse(path)
    links = [link.name for link in robot.links]
    if not links:
        raise ValueError(f"urdf: {path} has no <link>")
    by_child: Dict[str, object] = {}
    for j in robot.joints:
        for end in (j.parent, j.child):
            if end not in links:
                raise ValueError(f"urdf: {path}: joint '{j.name}' names the link '{end}', which the file does not define")
        if j.child in by_child:
            raise ValueError(f"urdf: {path}: the link '{j.child}' is the child of two joints, '{by_child[j.child].name}' "
                             f"and '{j.name}': not a tree")
        by_child[j.child] = j
    roots = [name for name in links if name not in by_child]
    if len(roots) != 1:
        raise ValueError(f"urdf: {path} has {len(roots)} root links ({', '.join(roots) or 'none'}); a tree has one")
    if tip not in links:
        near = ", ".join(sorted(links)[:12])
        raise ValueError(f"urdf: {path}: the tip '{tip}' is not a link of the robot '{robot.name}' (its links: {near}"
                         f"{', ...' if len(links) > 12 else ''})")
    joints: List[object] = []
    link = tip
    while link in by_child:
        joints.append(by_child[link])
        link = by_child[link].parent
        if len(joints) > len(robot.joints):
            raise ValueError(f"urdf: {path}: the joints above '{tip}' form a loop")
    return Chain(path, robot.name, roots[0], tip, tuple(_joint(path, j) for j in reversed(joints)),
                 tuple(j.name for j in robot.joints))
