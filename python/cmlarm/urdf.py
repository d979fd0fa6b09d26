"""A URDF's serial chain from its root link to a tip link, and its forward kinematics (numpy).

Reading is linear in the file: its text (at most :data:`cmlarm.files.MAX_BYTES`, UTF-8, no entity declarations)
is parsed by the standard library's ElementTree (expat), the tree's links and joints are indexed by name once
(every joint's parent and child defined, one parent per link, one root, every link below it: a tree), and the
chain is walked up from the tip. Only the chain's joints are then read by ``urdf-parser-py`` (the ROS project's
parser, ``pip install cmlarm[robots]``: a 13 kB pure-Python package, where yourdfpy pulls trimesh with its extras
and quietly recovers a truncated file), whose errors name the element (``/robot/joint[@name='j']/origin[@xyz]``);
urdf-parser-py on a whole file is quadratic in its elements (each child it consumes is removed from the front of a
list), and the rest of the file does not bear on the chain. Every error here is a ValueError that names the file
and the element.

Forward kinematics follows the URDF specification: a joint's frame is its parent link's frame times the
joint's origin (xyz, then roll-pitch-yaw about the fixed x, y, z axes), then its motion about (revolute,
continuous) or along (prismatic) its axis, given in the joint's frame (default x). The tip is the origin of
the tip link's frame, in the root link's frame.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import os
import re
import reprlib
import xml.etree.ElementTree as ET
from types import SimpleNamespace
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .files import _read_text
from .spec import MAX_SEGMENTS, MAX_STATES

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


# ---- The arm of a chain: a base joint, then joints whose axes are parallel and perpendicular to it -----------

#: Angles below this count as zero in the structure check (the models' own floats are 1e-15); a link shorter than
#: this share of the arm's reach is of length 0.
STRUCTURE_TOL = 1e-7
#: Random poses the structure is checked at (and the zero pose).
CHECK_POSES = 16
#: cpp/include/cmlarm/cml.hpp's kMaxNodeSimilarity: a CML refuses two of its states more alike than this.
MAX_NODE_SIMILARITY = 0.999


def _wrap_into(v: float, lower: float, upper: float, eps: float = 1e-9) -> float:
    """v moved by whole turns toward [lower, upper] as far as the range allows (arithmetic: a range far from v is
    no loop of turns)."""
    if v < lower - eps:
        k = min(math.ceil((lower - eps - v) / _TWO_PI), math.floor((upper + eps - v) / _TWO_PI))
        return v + k * _TWO_PI if k > 0 else v
    if v > upper + eps:
        k = min(math.ceil((v - upper - eps) / _TWO_PI), math.floor((v - lower + eps) / _TWO_PI))
        return v - k * _TWO_PI if k > 0 else v
    return v


@dataclasses.dataclass
class UrdfArm:
    """What :func:`from_urdf` read: the chain, the moving joints (the base first), each plane joint's sign (+1:
    its axis turns the plane's angle up, from e toward the base axis), the base and the plane arm's spec, and the
    locks held."""

    chain: Chain
    joint_names: List[str]
    signs: List[int]
    base: object  # _core.RotatingBase
    spec: object  # _core.ArmSpec
    lock: Dict[str, float]

    def angles(self, q: Dict[str, float]) -> Tuple[float, np.ndarray]:
        """(base angle, the plane segments' absolute angles) of joint positions q (radians, the URDF's)."""
        bends = np.array([s.bend for s in self.spec.segments])
        turns = np.cumsum([sign * float(q[name]) for sign, name in zip(self.signs, self.joint_names[1:])])
        return float(q[self.joint_names[0]]), bends + turns

    def joint_positions(self, angles_rad: Sequence[float]) -> List[float]:
        """The URDF joint positions (radians, in the order of joint_names) of a 3D record's angles_rad (the base's
        angle first, then the segments' absolute angles), each wrapped into its limits where it can be."""
        phi, a = float(angles_rad[0]), np.asarray(angles_rad[1:], dtype=float)
        frames = a - np.array([s.bend for s in self.spec.segments])
        q = [phi] + [sign * (f - prev) for sign, f, prev in zip(self.signs, frames, np.concatenate([[0.0], frames[:-1]]))]
        out = []
        for name, v in zip(self.joint_names, q):
            j = self.chain.joint(name)
            v = math.remainder(v, _TWO_PI)
            if math.isfinite(j.lower):
                v = _wrap_into(v, j.lower, j.upper)
            out.append(float(v))
        return out


def _poses(chain: Chain, moving: List[Joint], lock: Dict[str, float], n: int, seed: int = 0) -> Dict[str, np.ndarray]:
    """The zero pose and n - 1 random poses within the limits (a continuous joint over (-pi, pi]; a range wider than
    a turn over its first turn: the same rotations); locks held."""
    rng = np.random.default_rng(seed)
    q = {}
    for j in chain.movable:
        if j.name in lock:
            q[j.name] = np.full(n, lock[j.name])
            continue
        lo, hi = (j.lower, j.upper) if math.isfinite(j.lower) else (-math.pi, math.pi)
        q[j.name] = np.concatenate([[min(max(0.0, lo), hi)], lo + rng.uniform(0.0, min(hi - lo, _TWO_PI), n - 1)])
    return q


def _structure(chain: Chain, moving: List[Joint], lock: Dict[str, float]) -> None:
    """Refuses, naming the joint, a chain whose moving joints are not a base joint and then joints whose axes
    are parallel to one another and perpendicular to the base's, at every checked pose, or whose joints or tip
    are farther than MAX_COORDINATE from the root at one of them."""
    where = f"urdf: {chain.path}"
    if len(moving) < 2:
        raise ValueError(f"{where}: the chain to '{chain.tip}' has {len(moving)} moving joint(s) "
                         f"({', '.join(j.name for j in moving) or 'none'}) after the locks; a base joint and at least one "
                         "joint in its plane are needed")
    if len(moving) - 1 > MAX_SEGMENTS:
        raise ValueError(f"{where}: the chain to '{chain.tip}' has {len(moving) - 1} moving joints after the base "
                         f"'{moving[0].name}'; an arm's plane holds at most {MAX_SEGMENTS} (lock some: "
                         "lock={'" + moving[-1].name + "': 0.0}, or choose a tip before them)")
    for j in moving:
        if j.type == "prismatic":
            raise ValueError(f"{where}: joint '{j.name}' is prismatic; the arm's joints must be revolute or continuous "
                             "(lock it: lock={'" + j.name + "': position})")
    q = _poses(chain, moving, lock, CHECK_POSES)
    frames = chain.transforms(q)
    for k, t in enumerate(frames):
        far = np.max(np.abs(t[:, :3, 3]))
        if not far <= MAX_COORDINATE:  # nan too
            what = f"joint '{chain.joints[k].name}'" if k < len(chain.joints) else f"the tip '{chain.tip}'"
            raise ValueError(f"{where}: {what} is {far:.3g} m from the root link '{chain.root}' at a pose within the "
                             f"limits and locks; at most {MAX_COORDINATE:g} m (a URDF is in metres)")
    axes = {j.name: (frames[k][:, :3, :3] @ j.axis, frames[k][:, :3, 3])
            for k, j in enumerate(chain.joints) if j.movable}
    b = axes[moving[0].name][0]
    n = axes[moving[1].name][0]
    cos = np.abs(np.einsum("ij,ij->i", b, n))
    if np.max(cos) > STRUCTURE_TOL:
        raise ValueError(f"{where}: joint '{moving[1].name}' turns about an axis at cosine {np.max(cos):.3g} to the base "
                         f"joint '{moving[0].name}''s; the plane's joints must be perpendicular to the base's axis")
    for j in moving[2:]:
        off = np.linalg.norm(np.cross(axes[j.name][0], n), axis=1)
        if np.max(off) > STRUCTURE_TOL:
            raise ValueError(f"{where}: joint '{j.name}' turns about an axis {math.degrees(math.asin(min(1.0, np.max(off)))):.3g} "
                             f"degrees from joint '{moving[1].name}''s; the plane's joints must be parallel (lock it, or "
                             "choose a tip before it)")


#: The paper's arm: three unit links (reach 3), bandwidth 1, tolerance 0.1.
PAPER_REACH, PAPER_TOLERANCE = 3.0, 0.1


def arm_scale(segments) -> float:
    """The units rule: an arm's size relative to the paper's, its reach (the sum of its link lengths) over 3.
    The encoder's bandwidth is this scale and the default tolerance 0.1 times it, so that an arm of any size
    encodes its targets as the paper's arm encodes the same targets scaled by 1 / scale: the same relative
    precision (a 0.9 m arm's default tolerance is 0.03 m)."""
    return sum(float(s.length) for s in segments) / PAPER_REACH


_REPR = reprlib.Repr()
_REPR.maxlong, _REPR.maxstring, _REPR.maxother = 40, 60, 60


def _short(v) -> str:
    """repr(v), a long one cut (an integer of 400 digits)."""
    return _REPR.repr(v)


def _real(name: str, v) -> float:
    """v as a finite float, or ValueError naming `name` (a bool, a string, nan, an int no float holds)."""
    ok = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
    try:
        f = float(v) if ok else math.nan
    except OverflowError:
        f = math.nan
    if not math.isfinite(f):
        raise ValueError(f"{name}: is {_short(v)}; need a finite number")
    return f


def _integer(name: str, v, low: int, high: Optional[int] = None, what: str = "",
             why: str = " (a CML's node limit)") -> int:
    """v as an int in [low, high], or ValueError naming `name` (a bool, a float, a string)."""
    if not (isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) and v >= low):
        raise ValueError(f"{name}: is {_short(v)}{what}; need an integer >= {low}")
    if high is not None and v > high:
        raise ValueError(f"{name}: is {_short(v)}{what}; at most {high}{why}")
    return int(v)


def _ranges(chain: Chain, moving: List[Joint], ranges: Dict[str, Sequence[float]]) -> Dict[str, Tuple[float, float]]:
    """Each plane joint's range: its URDF limits (a continuous joint: none), or the narrower (lower, upper) that
    `ranges` gives it (checked: a plane joint of the chain, finite, lower < upper, within its limits)."""
    out = {j.name: (j.lower, j.upper) for j in moving[1:]}
    for name, r in ranges.items():
        if name not in out:
            raise ValueError(f"urdf: {chain.path}: ranges: '{name}' is not a joint of the arm's plane "
                             f"({', '.join(out)})")
        try:
            lower, upper = (_real("", v) for v in r)
        except (TypeError, ValueError):
            raise ValueError(f"urdf: {chain.path}: ranges: joint '{name}' needs (lower, upper), finite numbers, got "
                             f"{_short(r)}") from None
        j = chain.joint(name)
        if not (lower < upper and j.lower - 1e-12 <= lower and upper <= j.upper + 1e-12):
            raise ValueError(f"urdf: {chain.path}: ranges: joint '{name}' at ({lower}, {upper}) must be finite, lower < "
                             f"upper, within its limits [{j.lower}, {j.upper}]")
        out[name] = (lower, upper)
    return out


def nearest_state(seg, angle: float) -> int:
    """The index of a segment's state nearest an absolute angle (a ring's wraps; a line's is clamped)."""
    if seg.ring:
        return int(round(math.remainder(angle - seg.start, 2 * math.pi) / (2 * math.pi / seg.states))) % seg.states
    step = seg.span / (seg.states - 1)
    return int(min(max(round((angle - seg.start) / step), 0), seg.states - 1))


def node_angles(seg: dict) -> np.ndarray:
    """A segment's state angles, as the core puts them (cpp/src/cml_builders.cpp): a ring's start + 2 pi k / m, a
    line's m angles from start to start + span inclusive."""
    m = seg["states"]
    k = np.arange(m, dtype=float)
    if seg["ring"]:
        return seg["start"] + _TWO_PI * k / m
    return seg["start"] + seg["span"] * k / (m - 1)


def _joint_ok(seg: dict, relative: np.ndarray) -> np.ndarray:
    """Which relative joint angles (the link's frame minus the previous one's) the segment's joint range holds, as
    the core checks them (Arm::joint_violation), with a margin of 1e-10 inside its 1e-9."""
    span = seg.get("joint_span", _TWO_PI)
    if span >= _TWO_PI - 1e-12:
        return np.ones(len(relative), dtype=bool)
    mid = seg["joint_start"] + span / 2
    return np.abs(np.remainder(relative - mid + math.pi, _TWO_PI) - math.pi) <= span / 2 + 1e-10


def _start(path: str, plane: List[Joint], limits, signs: List[int], segs: List[dict]) -> List[int]:
    """The default start: each plane joint as near 0 as a state of its link lets it be (the middle of its range when
    0 is outside it), every joint within its range. Link by link, the state nearest the joint's wanted angle among
    those its range holds from the previous link's state; a state that leaves a later joint no state within its
    range is set aside and the next nearest tried (a state set aside is not tried again: no search of combinations)."""
    wanted = []
    for j, sign in zip(plane, signs):
        lower, upper = limits[j.name]
        q = 0.0 if lower <= 0.0 <= upper or upper - lower >= _TWO_PI else lower + 0.5 * (upper - lower)
        wanted.append(sign * q)
    frames = [node_angles(s) - s["bend"] for s in segs]
    # First the rule of earlier versions, kept where it holds (the same start, the same records): each link's
    # state nearest its absolute angle on its own (the bends plus the signed joint positions).
    nearest, frame = [], 0.0
    for q, seg in zip(wanted, segs):
        frame += q
        nearest.append(nearest_state(SimpleNamespace(ring=seg["ring"], start=seg["start"], states=seg["states"],
                                                     span=seg.get("span", 0.0)), frame + seg["bend"]))
    previous = np.concatenate([[0.0], [frames[k][i] for k, i in enumerate(nearest[:-1])]])
    if all(_joint_ok(seg, np.array([frames[k][i] - previous[k]]))[0] for k, (seg, i) in enumerate(zip(segs, nearest))):
        return nearest
    dead = [np.zeros(s["states"], dtype=bool) for s in segs]

    def candidates(k: int, previous: float):
        rel = frames[k] - previous
        ok = _joint_ok(segs[k], rel) & ~dead[k]
        idx = np.flatnonzero(ok)
        return iter(idx[np.argsort(np.abs(np.remainder(rel[idx] - wanted[k] + math.pi, _TWO_PI) - math.pi),
                                   kind="stable")].tolist())

    chosen: List[int] = []
    stack = [candidates(0, 0.0)]
    deepest = 0
    while stack:
        nxt = next(stack[-1], None)
        if nxt is None:
            stack.pop()
            if chosen:
                dead[len(chosen) - 1][chosen.pop()] = True
            continue
        chosen.append(nxt)
        deepest = max(deepest, len(chosen))
        if len(chosen) == len(segs):
            return chosen
        stack.append(candidates(len(chosen), float(frames[len(chosen) - 1][nxt])))
    j = plane[min(deepest, len(plane) - 1)]
    raise ValueError(f"urdf: {path}: no configuration of the states has every joint within its range: joint '{j.name}''s "
                     f"range {list(limits[j.name])} holds no state of its link from any state of the links before it; "
                     "more states (--states, states=), a finer --spacing, or a wider range")


def _distinguishable(path: str, plane: List[Joint], segs: List[dict], spec, spacing: Optional[float],
                     reach: float) -> List[float]:
    """Refuses, naming the joint and what to change, a link whose neighbouring states (or a line's two ends) the
    core's CML would refuse as indistinguishable (similarity > MAX_NODE_SIMILARITY), from the encoder's own states;
    returns each link's largest such similarity."""
    from . import _core

    encoder = _core.Encoder(spec.d, 2, spec.seed, spec.bandwidth)
    found = []  # per link: (its largest similarity, the pair's first state, the step, the step it needs)
    for seg in segs:
        a = node_angles(seg)
        m = len(a)
        points = seg["length"] * np.stack([np.cos(a), np.sin(a)], axis=1)
        sims = np.empty(m)
        rows = max(1, 2 ** 21 // spec.d)  # some 32 MB of states at a time, at any d
        for lo in range(0, m, rows):  # neighbours k, k + 1 (and m - 1, 0: a ring's last edge, a line's two ends)
            k = np.arange(lo, min(lo + rows, m))
            here = encoder.encode(points[k]).astype(np.complex128)
            sims[k] = np.real(np.sum(np.conj(here) * encoder.encode(points[(k + 1) % m]), axis=1)) / spec.d
        k = int(np.argmax(sims[:m - 1])) if not seg["ring"] and m > 2 and sims[m - 1] <= MAX_NODE_SIMILARITY \
            else int(np.argmax(sims))
        step = _TWO_PI / m if seg["ring"] else seg["span"] / (m - 1)
        gap = 1.0 - sims[k]  # 1 - similarity grows as the square of the step (and falls as that of the bandwidth)
        grow = math.sqrt((1.0 - MAX_NODE_SIMILARITY) / gap) * 1.1 if gap > 0 else math.inf
        found.append((float(sims[k]), k, step, step * grow, grow))
    bad = [i for i, f in enumerate(found) if f[0] > MAX_NODE_SIMILARITY]
    if not bad:
        return [f[0] for f in found]
    i = bad[0]
    j, seg, (sim, k, step, need, grow) = plane[i], segs[i], found[i]
    m = seg["states"]
    others = f" (and {', '.join(repr(plane[x].name) for x in bad[1:])})" if len(bad) > 1 else ""
    where = (f"urdf: {path}: joint '{j.name}'{others}: its link of {seg['length']:.3g} m ({seg['length'] / reach:.3g} of "
             "the arm's reach)")
    told = f"similarity {sim:.6f} > {MAX_NODE_SIMILARITY} at bandwidth {spec.bandwidth:.3g} m"
    smaller = (f"a smaller bandwidth (bandwidth=, at most {spec.bandwidth / max(found[x][4] for x in bad):.3g} m)"
               if math.isfinite(grow) else f"a far smaller bandwidth (bandwidth=; it is {spec.bandwidth:.3g} m)")
    if not seg["ring"] and k == m - 1 and m > 2:
        raise ValueError(f"{where} has its states on a line over {seg['span']:.6g} rad, so near a turn that its two ends "
                         f"are indistinguishable ({told}): narrow a range of the joints up to it (ranges=)")
    if need > (math.pi if seg["ring"] else seg["span"]):
        raise ValueError(f"{where}: even 2 states of it are indistinguishable to the encoder ({told}): lock the joint "
                         f"(lock={{'{j.name}': 0.0}}), choose another tip, or {smaller}")
    if spacing is not None:
        fix = f"a spacing of at least {max(found[x][3] for x in bad):.3g} rad (--spacing, spacing=)"
        given = f"states {step:.3g} rad apart (--spacing {spacing:g})"
    else:
        most = math.floor(_TWO_PI / need) if seg["ring"] else math.floor(seg["span"] / need) + 1
        fix = f"at most {max(most, 2)} states for it (--states, states=)"
        given = f"{m} states (--states), {step:.3g} rad apart,"
    raise ValueError(f"{where}: its {given} move its end {2 * seg['length'] * math.sin(step / 2):.3g} m a step, which the "
                     f"encoder cannot tell apart (states {k} and {(k + 1) % m}: {told}): {fix}, or {smaller}")


def _refused_link(segs: List[dict], spec, i: int, j: int, similarity: float) -> Optional[int]:
    """The link whose states i and j have the similarity the core reported (its float sums: to 1e-5), or None."""
    from . import _core

    encoder = _core.Encoder(spec.d, 2, spec.seed, spec.bandwidth)
    for k, seg in enumerate(segs):
        if j < seg["states"]:
            a = node_angles(seg)[[i, j]]
            s = encoder.encode(seg["length"] * np.stack([np.cos(a), np.sin(a)], axis=1)).astype(np.complex128)
            if abs(float(np.real(np.vdot(s[0], s[1]))) / spec.d - similarity) < 1e-5:
                return k
    return None


#: States per plane joint unless told.
STATES = 64


def _check_settings(settings: dict) -> None:
    """The Arm3D settings from_urdf passes on, checked for their type (their values the core checks, naming them)."""
    for name, low in (("d", 1), ("seed", 0), ("retries", 0), ("base_start", 0)):
        if name in settings:
            _integer(name, settings[name], low)
    for name in ("tolerance", "plane_tolerance", "coarse", "aim", "bandwidth"):
        if name in settings:
            _real(name, settings[name])
    if "method" in settings and not isinstance(settings["method"], str):
        raise ValueError(f"method: is {settings['method']!r}; a name (resonator, hopfield)")


def from_urdf(path, tip: str, lock: Optional[Dict[str, float]] = None, states=None, base_states: Optional[int] = None,
              ranges: Optional[Dict[str, Sequence[float]]] = None, spacing: Optional[float] = None, **settings):
    """A 3D arm (:class:`cmlarm.Arm3D`) from the serial chain of a URDF from its root link to the link `tip`.

    After the `lock`ed joints are held at their positions (radians or metres), the chain's first moving joint is
    the base, and every later one must turn about an axis parallel to the others' and perpendicular to the
    base's (checked at the zero pose and at random poses within the limits); otherwise ValueError names the
    joint that breaks it. From the model's own forward kinematics at the zero pose come the base's axis and
    origin, the plane's offset from the axis and the shoulder, each link's length and bend, and each joint's
    range (relative, as a motor's; `ranges` {joint: (lower, upper)} narrows a plane joint's, as a task that
    needs only part of it does). A link whose own angle spans less than a turn over the ranges of the joints up
    to it has its states on a line over that span, so that a count buys resolution where the link can go.
    `states` is the states per plane joint (a count >= 2, or one per joint; default 64), or `spacing` the
    angle between neighbouring states (radians: a ring gets ceil(2 pi / spacing) states, a line over a span
    ceil(span / spacing) + 1; not with `states`), `base_states` the base's (default 64);
    other keywords go to Arm3D (tolerance, d, method, seed, start, ...); None for any keyword is its default.
    The encoder's bandwidth and the default tolerance follow the units rule (:func:`arm_scale`). Targets are in
    the frame of the URDF's root link, in its units (metres). The arm's ``urdf`` (:class:`UrdfArm`) turns a
    record's angles into the URDF's joint positions. Every refusal is a ValueError naming the keyword, or the
    file and its joint or link."""
    from . import _core
    from .arm import BASE_STATES, Arm3D

    settings = {k: v for k, v in settings.items() if v is not None}  # None: the default, as if not given
    base_states = _integer("base_states", BASE_STATES if base_states is None else base_states, 2, MAX_STATES)
    _check_settings(settings)
    if lock is not None and not isinstance(lock, dict):
        raise ValueError(f"lock: must be a dict {{joint: position}}, got {lock!r}")
    if ranges is not None and not isinstance(ranges, dict):
        raise ValueError(f"ranges: must be a dict {{joint: (lower, upper)}}, got {ranges!r}")
    if spacing is not None:
        if states is not None:
            raise ValueError("spacing: give either states (counts) or spacing (an angle), not both")
        if not (isinstance(spacing, (int, float, np.integer, np.floating)) and not isinstance(spacing, (bool, np.bool_))
                and math.isfinite(spacing) and 0 < spacing <= math.pi):
            raise ValueError(f"spacing: is {spacing!r}; the angle between neighbouring states must be in (0, pi] radians")
        spacing = float(spacing)
    chain = read_chain(path, tip)
    lock = dict(lock or {})
    movable = {j.name: j for j in chain.movable}
    for name, v in lock.items():
        if name not in movable:
            what = "is not on the chain to '" + tip + "'" if name in chain.all_joints else "is not a joint of the file"
            if name in chain.all_joints and any(j.name == name for j in chain.joints):
                what = "is fixed"
            raise ValueError(f"urdf: {chain.path}: lock: joint '{name}' {what}")
        j = movable[name]
        try:
            v = _real("lock", v)
        except ValueError:
            raise ValueError(f"urdf: {chain.path}: lock: joint '{name}' at {_short(v)}: a position must be a finite number") from None
        if not j.lower - 1e-12 <= v <= j.upper + 1e-12:
            raise ValueError(f"urdf: {chain.path}: lock: joint '{name}' at {v!r} is outside its limits [{j.lower}, {j.upper}]")
        lock[name] = v
    moving = [j for j in chain.movable if j.name not in lock]
    for j in moving:
        if j.upper - j.lower < 1e-9:
            raise ValueError(f"urdf: {chain.path}: joint '{j.name}' has no range (lower {j.lower} = upper {j.upper}): "
                             f"lock it (lock={{'{j.name}': {j.lower}}})")
    _structure(chain, moving, lock)
    plane = moving[1:]
    if spacing is not None:
        states = 2  # a placeholder count, replaced per link below
    states = STATES if states is None else states
    counts = list(states) if isinstance(states, (list, tuple, np.ndarray)) else [states] * len(plane)
    if len(counts) != len(plane):
        raise ValueError(f"states: has {len(counts)} counts; the chain's plane has {len(plane)} joints")
    for j, m in zip(plane, counts):
        _integer("states", m, 2, MAX_STATES, f" for joint '{j.name}'")

    q0 = {name: v[:1] for name, v in _poses(chain, moving, lock, 1).items()}
    q0.update({j.name: np.zeros(1) for j in moving})  # the zero pose of the moving joints
    axes = chain.axes(q0)
    b, o = axes[moving[0].name][0][0], axes[moving[0].name][1][0]
    n = axes[plane[0].name][0][0]
    e = np.cross(n, b)
    tip_p = chain.tip_positions(q0)[0]
    d = float((tip_p - o) @ n)
    # each plane joint's point, moved along its axis into the tip's plane, then the tip: in (u, v) from o
    pts = [axes[j.name][1][0] for j in plane]
    pts = [p + ((tip_p - p) @ n) * n for p in pts] + [tip_p]
    uv = np.array([[(p - o) @ e, (p - o) @ b] for p in pts])
    w = np.cross(e, b)
    signs = [int(round(float(axes[j.name][0][0] @ w))) for j in plane]
    limits = _ranges(chain, moving, ranges or {})
    lengths = [math.hypot(*(uv[k + 1] - uv[k])) for k in range(len(plane))]
    reach = sum(lengths)
    if not reach >= MIN_REACH:
        raise ValueError(f"urdf: {chain.path}: the arm's links to '{tip}' sum to {reach:.3g} m; at least {MIN_REACH:g} m "
                         "(a URDF is in metres)")
    segs, width, lo_sum = [], 0.0, 0.0
    for k, j in enumerate(plane):
        if not lengths[k] > STRUCTURE_TOL * reach:
            nxt = f"joint '{plane[k + 1].name}'" if k + 1 < len(plane) else f"the tip '{tip}'"
            raise ValueError(f"urdf: {chain.path}: joint '{j.name}' and {nxt} are at the same point of the plane: a link "
                             f"of length {lengths[k]:.3g} m, of the arm's {reach:.3g} m (lock one of them, or choose "
                             "another tip)")
        du, dv = uv[k + 1] - uv[k]
        bend = math.atan2(dv, du)
        seg = dict(length=lengths[k], states=int(counts[k]), ring=True, start=bend, bend=bend)
        lower, upper = limits[j.name]
        lo, hi = (lower, upper) if signs[k] > 0 else (-upper, -lower)
        if hi - lo < _TWO_PI:
            seg.update(joint_start=lo, joint_span=max(hi - lo, 1e-9))
        width += hi - lo  # the link's own angle's span over the ranges of the joints up to it (inf: none)
        if width < _TWO_PI:  # less than a turn: its states a line over it
            lo_sum += lo
            seg.update(ring=False, start=bend + math.remainder(lo_sum, _TWO_PI), span=max(width, 1e-9))
        if spacing is not None:
            seg["states"] = (max(2, math.ceil(_TWO_PI / spacing - 1e-9)) if seg["ring"]
                             else max(2, math.ceil(seg["span"] / spacing - 1e-9) + 1))
            if seg["states"] > MAX_STATES:
                raise ValueError(f"spacing: {spacing:g} rad gives joint '{j.name}' {seg['states']} states; at most "
                                 f"{MAX_STATES} (a CML's node limit): a larger spacing")
        segs.append(seg)
    segments = [_core.Segment(**seg) for seg in segs]
    bj = moving[0]
    full = not math.isfinite(bj.lower) or bj.upper - bj.lower >= _TWO_PI
    if not full and base_states > MAX_STATES // 2:
        raise ValueError(f"base_states: is {base_states}; a base with a range (joint '{bj.name}') holds at most "
                         f"{MAX_STATES // 2} (its states are half a circle of twice as many circular codes, at most "
                         f"{MAX_STATES})")
    base = _core.RotatingBase(axis=tuple(b / np.linalg.norm(b)), origin=tuple(o), reference=tuple(e / np.linalg.norm(e)),
                              offset=d, shoulder=tuple(uv[0]), start=0.0 if full else bj.lower,
                              span=_TWO_PI if full else bj.upper - bj.lower, states=base_states)
    scale = arm_scale(segments)
    spec = _core.ArmSpec(segments=segments, name=f"{chain.robot}:{tip}", bandwidth=float(settings.pop("bandwidth", scale)))
    if "d" in settings:
        spec.d = int(settings["d"])
    spec.seed = int(settings.get("seed", 0))  # the FPE basis: the arm's seed, as a preset's
    worst = _distinguishable(chain.path, plane, segs, spec, spacing, reach)
    settings.setdefault("tolerance", PAPER_TOLERANCE * scale)
    if "start" in settings:
        start = settings["start"]
        if not (isinstance(start, (list, tuple, np.ndarray)) and len(start) == len(plane)):
            raise ValueError(f"start: is {start!r}; need one state index per plane joint ({len(plane)})")
        settings["start"] = [_integer("start", v, 0, s["states"] - 1, f" for joint '{j.name}'", " (its link's states)")
                             for v, s, j in zip(start, segs, plane)]
    else:
        settings["start"] = _start(chain.path, plane, limits, signs, segs)
    if "base_start" not in settings:  # the base joint at 0 too (a range's middle when 0 is outside it)
        zero = 0.0 if full or bj.lower <= 0.0 <= bj.upper else bj.lower + 0.5 * (bj.upper - bj.lower)
        turns = np.array([math.remainder(a - zero, _TWO_PI) for a in base.angles])
        settings["base_start"] = int(np.argmin(np.abs(turns)))
    try:
        arm3 = Arm3D(spec, base=base, **settings)
    except TypeError as err:  # a setting of the wrong type, named by the bindings
        raise ValueError(" ".join(str(err).split())) from None
    except ValueError as err:
        found = re.match(r"(?:segments\[(\d+)\]\.)?states: nodes (\d+) and (\d+) are indistinguishable \(similarity "
                         r"([^ )]+)", str(err))
        if not found:
            raise
        link = (int(found.group(1)) if found.group(1) is not None else  # the plane arm's segment, or the base's codes
                _refused_link(segs, spec, int(found.group(2)), int(found.group(3)), float(found.group(4))))
        if link is None:  # no link's states are that pair: the base's circular codes
            raise ValueError(f"base_states: the base's {base_states} states (joint '{bj.name}') at d {spec.d}: {err}; "
                             "a larger d or fewer base states") from None
        raise ValueError(f"urdf: {chain.path}: joint '{plane[link].name}': its link's states are at the edge of what the "
                         f"encoder tells apart ({err}; the check before the build found {worst[link]:.6f}): fewer states "
                         "(--states) or a larger --spacing, or a smaller bandwidth") from None
    arm3.urdf = UrdfArm(chain, [j.name for j in moving], signs, base, spec, lock)
    arm3.frame = f"the URDF's root link '{chain.root}' ({chain.path}), metres"
    return arm3
