"""."""

from __future__ import annotations

import dataclasses
import heapq
import math
import os
import xml.etree.ElementTree as ET
from typing import Dict, List, Tuple

import numpy as np

from ..arm.kinematics import rpy_matrix
from ..io.files import _read_text

#: Joint types a chain may hold; "floating" and "planar" joints are refused (six and three degrees of freedom).
MOVABLE = ("revolute", "continuous", "prismatic")


#: The largest coordinate, in metres, of a joint's origin and of every joint and the tip in the root link's frame
#: (at the checked poses): a robot's own frame. A double keeps 0.2 nm at 1e6 m; beyond it the links' lengths, the
#: differences of positions, lose their digits (a 1e200 origin made a 0.8 m link "of length 0").
MAX_COORDINATE = 1e6


#: The shortest arm (the plane links' lengths summed), in metres: a URDF is in metres, and an arm below a
#: micrometre is a file in other units (the encoder's bandwidth, the reach over 3, must stay >= 1e-100).
MIN_REACH = 1e-6


#: A revolute joint's range must come within this many radians of 0 (a range that holds 0 may reach further:
#: +-1e16 is some files' way of saying "no limit"): at 1e6 rad a double keeps 1e-10 rad of the turn.
MAX_ANGLE = 1e6


#: The children of a <joint> that urdf-parser-py reads (the rest it ignores).
_JOINT_PARTS = ("parent", "child", "origin", "axis", "limit", "mimic", "calibration", "dynamics", "safety_controller")


_TWO_PI = 2 * math.pi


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
    _index: Dict[str, Joint] = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_index", {j.name: j for j in self.joints})

    @property
    def movable(self) -> List[Joint]:
        return [j for j in self.joints if j.movable]

    def joint(self, name: str) -> Joint:
        return self._index[name]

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

    def frames_at(self, q) -> Tuple[Dict[str, np.ndarray], np.ndarray]:
        """({movable joint: its frame (4, 4) before its motion}, the tip's frame) for one pose, q the movable joints'
        positions in order: what :meth:`transforms` gives for many poses, without its broadcasting (some 50 us)."""
        t, out, k = np.eye(4), {}, 0
        for j in self.joints:
            t = t @ j.origin
            if j.movable:
                out[j.name] = t
                t = t @ motion(j, np.array([float(q[k])]))[0] if j.type == "prismatic" else t @ _turn(j, float(q[k]))
                k += 1
        return out, t

    def tip_positions(self, q: Dict[str, np.ndarray]) -> np.ndarray:
        """(N, 3): the tip's position in the root link's frame for each of N poses."""
        return self.transforms(q)[-1][:, :3, 3]

    def axes(self, q: Dict[str, np.ndarray]) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
        """Per movable joint, (N, 3) its axis and (N, 3) a point of it, in the root link's frame."""
        frames = self.transforms(q)
        return {j.name: (frames[k][:, :3, :3] @ j.axis, frames[k][:, :3, 3])
                for k, j in enumerate(self.joints) if j.movable}


def _turn(joint: Joint, angle: float) -> np.ndarray:
    """(4, 4): a revolute joint's motion by one angle (Rodrigues, its axis's matrices kept on the joint)."""
    kk = joint.__dict__.get("_rodrigues")
    if kk is None:
        a = joint.axis
        k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        kk = (k, k @ k)
        object.__setattr__(joint, "_rodrigues", kk)
    m = np.eye(4)
    m[:3, :3] += math.sin(angle) * kk[0] + (1.0 - math.cos(angle)) * kk[1]
    return m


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


def read_tree(path: str) -> ET.Element:
    """The <robot> element of the URDF file at `path` (or a pipe's): at most files.MAX_BYTES of UTF-8 XML without
    entity declarations (a URDF has none; they are how a small file expands to a large one)."""
    if os.path.isdir(path) or not os.path.exists(path):
        raise ValueError(f"urdf: {path} is not a file ({'a folder' if os.path.isdir(path) else 'no such file'})")
    text = _read_text(path, "urdf")  # the size limit and UTF-8, errors that name the file
    if not text.strip():
        raise ValueError(f"urdf: {path} is empty; a URDF is an XML file whose root element is <robot>")
    if "<!ENTITY" in text:
        raise ValueError(f"urdf: {path} declares XML entities (<!ENTITY>); a URDF has none")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise ValueError(f"urdf: {path} does not parse as XML: {err}") from None
    if root.tag != "robot":
        raise ValueError(f"urdf: {path}: the root element is <{root.tag}>, not <robot>: not a URDF")
    return root


def _named(path: str, root: ET.Element, tag: str) -> Dict[str, ET.Element]:
    """The <robot>'s children of a tag by name (one pass; a missing or repeated name refused)."""
    out: Dict[str, ET.Element] = {}
    for k, el in enumerate(e for e in root if e.tag == tag):
        name = el.get("name")
        if not name:
            raise ValueError(f"urdf: {path}: <{tag}> number {k + 1} has no name")
        if name in out:
            raise ValueError(f"urdf: {path}: two <{tag}> elements are named '{name}'; names must be unique")
        out[name] = el
    return out


def chain_names(path: str, root: ET.Element, tip: str) -> Tuple[str, List[str], Dict[str, ET.Element]]:
    """(the root link, the names of the joints from it to `tip`, every joint's element by name): the file's
    links and joints checked to form a tree, in time linear in them (dictionaries, one walk up from the tip)."""
    links, joints = _named(path, root, "link"), _named(path, root, "joint")
    if not links:
        raise ValueError(f"urdf: {path} has no <link>")
    parent_of: Dict[str, Tuple[str, str]] = {}  # child link -> (joint, parent link)
    children: Dict[str, List[str]] = {}
    for name, el in joints.items():
        ends = []
        for end in ("parent", "child"):
            part = el.find(end)
            link = part.get("link") if part is not None else None
            if not link:
                raise ValueError(f"urdf: {path}: joint '{name}' has no <{end} link=\"...\"/>")
            if link not in links:
                raise ValueError(f"urdf: {path}: joint '{name}' names the link '{link}', which the file does not define")
            ends.append(link)
        parent, child = ends
        if child in parent_of:
            raise ValueError(f"urdf: {path}: the link '{child}' is the child of two joints, '{parent_of[child][0]}' "
                             f"and '{name}': not a tree")
        parent_of[child] = (name, parent)
        children.setdefault(parent, []).append(child)
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        shown = ", ".join(roots[:12]) + (", ..." if len(roots) > 12 else "")
        raise ValueError(f"urdf: {path} has {len(roots)} root links ({shown or 'none: the joints form a loop'}); "
                         "a tree has one")
    seen, todo = {roots[0]}, [roots[0]]
    while todo:  # every link below the root: else some joints form a loop beside the tree
        for child in children.get(todo.pop(), ()):
            if child not in seen:
                seen.add(child)
                todo.append(child)
    if len(seen) != len(links):
        lost = [name for name in links if name not in seen]
        raise ValueError(f"urdf: {path}: the links {', '.join(repr(n) for n in lost[:6])}{', ...' if len(lost) > 6 else ''} "
                         f"are not below the root '{roots[0]}': their joints form a loop")
    if not isinstance(tip, str) or tip not in links:
        near = ", ".join(heapq.nsmallest(12, links))
        raise ValueError(f"urdf: {path}: the tip {tip!r} is not a link of the robot '{root.get('name')}' (its links: "
                         f"{near}{', ...' if len(links) > 12 else ''})")
    names, link = [], tip
    while link in parent_of:
        joint, link = parent_of[link]
        names.append(joint)
    return roots[0], names[::-1], joints


def _parse_joints(path: str, root: ET.Element, names: List[str], joints: Dict[str, ET.Element]) -> list:
    """urdf-parser-py's joints of the chain: a <robot> of only those joints (their parts, without the parts'
    children) is what it reads; its warnings (unknown tags) are dropped, its errors raised naming the element."""
    try:
        from urdf_parser_py import urdf as parser
        from urdf_parser_py.xml_reflection import core
    except ImportError:  # pragma: no cover - the extra is installed wherever the robot tests run
        raise ValueError("urdf: reading a URDF needs urdf-parser-py: pip install 'cmlarm[robots]'") from None
    robot = ET.Element("robot", {k: v for k, v in root.attrib.items() if k in ("name", "version")})
    for name in names:
        el = ET.SubElement(robot, "joint", dict(joints[name].attrib))
        for part in joints[name]:
            if part.tag in _JOINT_PARTS:
                ET.SubElement(el, part.tag, dict(part.attrib))
    saved = core.on_error
    core.on_error = lambda message: None
    try:
        return list(parser.URDF.from_xml_string(ET.tostring(robot)).joints)
    except Exception as err:  # the parser's ParseError, ValueError, AssertionError, ...
        text = " ".join(str(err).split())
        raise ValueError(f"urdf: {path} does not parse: {text or type(err).__name__}") from None
    finally:
        core.on_error = saved


def _joint(path: str, j) -> Joint:
    """A parsed joint as a Joint, checked: a known type, a finite origin within MAX_COORDINATE, a non-zero axis,
    limits in order (a revolute joint's within MAX_ANGLE of 0)."""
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
    if max(abs(v) for v in xyz) > MAX_COORDINATE:
        raise ValueError(f"{where}: <origin xyz> {xyz} is more than {MAX_COORDINATE:g} m from its parent link (a URDF "
                         "is in metres; a robot's joints are within 1,000 km of one another)")
    origin = np.eye(4)
    origin[:3, :3], origin[:3, 3] = rpy_matrix(rpy), xyz
    axis = np.asarray(j.axis if j.axis is not None else [1.0, 0.0, 0.0], dtype=float)
    if axis.shape != (3,) or not np.all(np.isfinite(axis)) or not np.any(axis != 0):
        raise ValueError(f"{where}: <axis xyz> must be a non-zero finite vector, got {[float(v) for v in axis.ravel()]}")
    axis = axis / np.max(np.abs(axis))  # no overflow or underflow in the norm
    lower, upper = -math.inf, math.inf
    if j.type in ("revolute", "prismatic"):
        if j.limit is None or j.limit.lower is None or j.limit.upper is None:
            raise ValueError(f"{where} is {j.type} without <limit lower upper>")
        lower, upper = float(j.limit.lower), float(j.limit.upper)
        if not (math.isfinite(lower) and math.isfinite(upper) and lower <= upper):
            raise ValueError(f"{where}: <limit> needs finite lower <= upper, got lower={lower} upper={upper}")
        if j.type == "revolute" and not lower <= 0.0 <= upper and min(abs(lower), abs(upper)) > MAX_ANGLE:
            raise ValueError(f"{where}: <limit> [{lower!r}, {upper!r}] rad is more than {MAX_ANGLE:g} rad from 0, where "
                             "a double keeps no fine part of a turn")
    if getattr(j, "mimic", None) is not None:
        raise ValueError(f"{where} mimics '{j.mimic.joint}': mimic joints are not supported")
    return Joint(j.name, j.type, j.parent, j.child, origin, axis / np.linalg.norm(axis), lower, upper)


def read_chain(path, tip: str) -> Chain:
    """The chain of `path` from its root link to the link `tip`, checked (module docstring)."""
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise ValueError(f"urdf: the path must be a file's path, got {path!r}")
    path = os.fsdecode(os.fspath(path))
    tree = read_tree(path)
    root, names, joints = chain_names(path, tree, tip)
    parsed = _parse_joints(path, tree, names, joints)
    return Chain(path, tree.get("name"), root, tip, tuple(_joint(path, j) for j in parsed), tuple(joints))
