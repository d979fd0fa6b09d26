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


# ---- The arm of a chain: a base joint, then joints whose axes are parallel and perpendicular to it -----------

#: Angles and distances below this count as zero in the structure check (the models' own floats are 1e-15).
STRUCTURE_TOL = 1e-7
#: Random poses the structure is checked at (and the zero pose).
CHECK_POSES = 16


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
            v = math.remainder(v, 2 * math.pi)
            if math.isfinite(j.lower):
                while v < j.lower - 1e-9 and v + 2 * math.pi <= j.upper + 1e-9:
                    v += 2 * math.pi
                while v > j.upper + 1e-9 and v - 2 * math.pi >= j.lower - 1e-9:
                    v -= 2 * math.pi
            out.append(float(v))
        return out


def _poses(chain: Chain, moving: List[Joint], lock: Dict[str, float], n: int, seed: int = 0) -> Dict[str, np.ndarray]:
    """The zero pose and n - 1 random poses within the limits (a continuous joint over (-pi, pi]); locks held."""
    rng = np.random.default_rng(seed)
    q = {}
    for j in chain.movable:
        if j.name in lock:
            q[j.name] = np.full(n, lock[j.name])
            continue
        lo, hi = (j.lower, j.upper) if math.isfinite(j.lower) else (-math.pi, math.pi)
        q[j.name] = np.concatenate([[min(max(0.0, lo), hi)], rng.uniform(lo, hi, n - 1)])
    return q


def _structure(chain: Chain, moving: List[Joint], lock: Dict[str, float]) -> None:
    """Refuses, naming the joint, a chain whose moving joints are not a base joint and then joints whose axes
    are parallel to one another and perpendicular to the base's, at every checked pose."""
    where = f"urdf: {chain.path}"
    if len(moving) < 2:
        raise ValueError(f"{where}: the chain to '{chain.tip}' has {len(moving)} moving joint(s) "
                         f"({', '.join(j.name for j in moving) or 'none'}) after the locks; a base joint and at least one "
                         "joint in its plane are needed")
    for j in moving:
        if j.type == "prismatic":
            raise ValueError(f"{where}: joint '{j.name}' is prismatic; the arm's joints must be revolute or continuous "
                             "(lock it: lock={'" + j.name + "': position})")
    q = _poses(chain, moving, lock, CHECK_POSES)
    axes = chain.axes(q)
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


def _ranges(chain: Chain, moving: List[Joint], ranges: Dict[str, Sequence[float]]) -> Dict[str, Tuple[float, float]]:
    """Each plane joint's range: its URDF limits (a continuous joint: none), or the narrower (lower, upper) that
    `ranges` gives it (checked: a plane joint of the chain, finite, lower < upper, within its limits)."""
    out = {j.name: (j.lower, j.upper) for j in moving[1:]}
    for name, r in ranges.items():
        if name not in out:
            raise ValueError(f"urdf: {chain.path}: ranges: '{name}' is not a joint of the arm's plane "
                             f"({', '.join(out)})")
        try:
            lower, upper = (float(v) for v in r)
        except (TypeError, ValueError):
            raise ValueError(f"urdf: {chain.path}: ranges: joint '{name}' needs (lower, upper), got {r!r}") from None
        j = chain.joint(name)
        if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper
                and j.lower - 1e-12 <= lower and upper <= j.upper + 1e-12):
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


def _start(joints: List[Joint], limits, signs: List[int], segments) -> List[int]:
    """The default start: each plane joint at 0, or at the middle of its range when 0 is outside it, as the
    nearest state of its segment (absolute angles: the bends plus the signed joint positions)."""
    out, frame = [], 0.0
    for j, sign, seg in zip(joints, signs, segments):
        lower, upper = limits[j.name]
        q = 0.0 if lower <= 0.0 <= upper else 0.5 * (lower + upper)
        frame += sign * q
        out.append(nearest_state(seg, frame + seg.bend))
    return out


#: States per plane joint unless told.
STATES = 64


def from_urdf(path, tip: str, lock: Optional[Dict[str, float]] = None, states=None, base_states: int = 64,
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
    ceil(span / spacing) + 1; not with `states`), `base_states` the base's;
    other keywords go to Arm3D (tolerance, d, method, seed, start, ...). The encoder's bandwidth and the
    default tolerance follow the units rule (:func:`arm_scale`). Targets are in the frame of the URDF's root
    link, in its units (metres). The arm's ``urdf`` (:class:`UrdfArm`) turns a record's angles into the URDF's
    joint positions."""
    from . import _core
    from .arm import Arm3D

    settings = {k: v for k, v in settings.items() if v is not None}  # None: the default, as if not given
    for name in ("d", "seed", "base_states"):
        v = base_states if name == "base_states" else settings.get(name)
        low = {"d": 1, "seed": 0, "base_states": 2}[name]
        if v is not None and not (isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= low):
            raise ValueError(f"{name}: is {v!r}; need an integer >= {low}")
    if base_states > 4096:
        raise ValueError(f"base_states: is {base_states}; at most 4096 (a CML's node limit)")
    if lock is not None and not isinstance(lock, dict):
        raise ValueError(f"lock: must be a dict {{joint: position}}, got {lock!r}")
    if ranges is not None and not isinstance(ranges, dict):
        raise ValueError(f"ranges: must be a dict {{joint: (lower, upper)}}, got {ranges!r}")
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
        if not (isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) and math.isfinite(v)):
            raise ValueError(f"urdf: {chain.path}: lock: joint '{name}' at {v!r}: a position must be a finite number")
        if not j.lower - 1e-12 <= v <= j.upper + 1e-12:
            raise ValueError(f"urdf: {chain.path}: lock: joint '{name}' at {v!r} is outside its limits [{j.lower}, {j.upper}]")
        lock[name] = float(v)
    moving = [j for j in chain.movable if j.name not in lock]
    for j in moving:
        if j.upper - j.lower < 1e-9:
            raise ValueError(f"urdf: {chain.path}: joint '{j.name}' has no range (lower {j.lower} = upper {j.upper}): "
                             f"lock it (lock={{'{j.name}': {j.lower}}})")
    _structure(chain, moving, lock)
    if spacing is not None:
        if states is not None:
            raise ValueError("spacing: give either states (counts) or spacing (an angle), not both")
        if not (isinstance(spacing, (int, float)) and not isinstance(spacing, bool) and math.isfinite(spacing)
                and 0 < spacing <= math.pi):
            raise ValueError(f"spacing: is {spacing!r}; the angle between neighbouring states must be in (0, pi] radians")
        states = 2  # a placeholder count, replaced per link below
    states = STATES if states is None else states
    counts = list(states) if isinstance(states, (list, tuple)) else [states] * (len(moving) - 1)
    if len(counts) != len(moving) - 1:
        raise ValueError(f"states: has {len(counts)} counts; the chain's plane has {len(moving) - 1} joints")
    for k, m in enumerate(counts):
        if not isinstance(m, (int, np.integer)) or isinstance(m, bool) or m < 2:
            raise ValueError(f"states: is {m!r} for joint '{moving[k + 1].name}'; need an integer >= 2")

    q0 = {name: v[:1] for name, v in _poses(chain, moving, lock, 1).items()}
    q0.update({j.name: np.zeros(1) for j in moving})  # the zero pose of the moving joints
    axes = chain.axes(q0)
    b, o = axes[moving[0].name][0][0], axes[moving[0].name][1][0]
    n = axes[moving[1].name][0][0]
    e = np.cross(n, b)
    tip_p = chain.tip_positions(q0)[0]
    d = float((tip_p - o) @ n)
    # each plane joint's point, moved along its axis into the tip's plane, then the tip: in (u, v) from o
    pts = [axes[j.name][1][0] for j in moving[1:]]
    pts = [p + ((tip_p - p) @ n) * n for p in pts] + [tip_p]
    uv = np.array([[(p - o) @ e, (p - o) @ b] for p in pts])
    w = np.cross(e, b)
    signs = [int(round(float(axes[j.name][0][0] @ w))) for j in moving[1:]]
    limits = _ranges(chain, moving, ranges or {})
    segments, lo_sum, hi_sum = [], 0.0, 0.0
    for k, j in enumerate(moving[1:]):
        du, dv = uv[k + 1] - uv[k]
        length = math.hypot(du, dv)
        if not length > STRUCTURE_TOL:
            nxt = moving[k + 2].name if k + 2 < len(moving) else f"the tip '{tip}'"
            raise ValueError(f"urdf: {chain.path}: joint '{j.name}' and {nxt} are at the same point of the plane: "
                             "a link of length 0 (lock one of them, or choose another tip)")
        bend = math.atan2(dv, du)
        seg = dict(length=length, states=int(counts[k]), ring=True, start=bend, bend=bend)
        lower, upper = limits[j.name]
        lo, hi = (lower, upper) if signs[k] > 0 else (-upper, -lower)
        lo_sum, hi_sum = lo_sum + lo, hi_sum + hi
        if hi - lo < 2 * math.pi:
            seg.update(joint_start=lo, joint_span=max(hi - lo, 1e-9))
        if hi_sum - lo_sum < 2 * math.pi:  # the link's own angle spans less than a turn: its states a line over it
            seg.update(ring=False, start=bend + lo_sum, span=max(hi_sum - lo_sum, 1e-9))
        if spacing is not None:
            seg["states"] = (max(2, math.ceil(2 * math.pi / spacing - 1e-9)) if seg["ring"]
                             else max(2, math.ceil(seg["span"] / spacing - 1e-9) + 1))
            if seg["states"] > 4096:
                raise ValueError(f"spacing: {spacing:g} rad gives joint '{j.name}' {seg['states']} states; at most 4096 "
                                 "(a CML's node limit): a larger spacing")
        segments.append(_core.Segment(**seg))
    bj = moving[0]
    full = not math.isfinite(bj.lower) or bj.upper - bj.lower >= 2 * math.pi
    if not full and base_states > 2048:
        raise ValueError(f"base_states: is {base_states}; a base with a range (joint '{bj.name}') holds at most 2048 (its "
                         "states are half a circle of twice as many circular codes, at most 4096)")
    base = _core.RotatingBase(axis=tuple(b / np.linalg.norm(b)), origin=tuple(o), reference=tuple(e / np.linalg.norm(e)),
                              offset=d, shoulder=tuple(uv[0]), start=0.0 if full else bj.lower,
                              span=2 * math.pi if full else bj.upper - bj.lower, states=int(base_states))
    scale = arm_scale(segments)
    spec = _core.ArmSpec(segments=segments, name=f"{chain.robot}:{tip}", bandwidth=float(settings.pop("bandwidth", scale)))
    if "d" in settings:
        spec.d = int(settings["d"])
    spec.seed = int(settings.get("seed", 0))  # the FPE basis: the arm's seed, as a preset's
    settings.setdefault("tolerance", PAPER_TOLERANCE * scale)
    if "start" not in settings:
        settings["start"] = _start(moving[1:], limits, signs, segments)
    if "base_start" not in settings:  # the base joint at 0 too (a range's middle when 0 is outside it)
        zero = 0.0 if full or bj.lower <= 0.0 <= bj.upper else 0.5 * (bj.lower + bj.upper)
        turns = np.array([math.remainder(a - zero, 2 * math.pi) for a in base.angles])
        settings["base_start"] = int(np.argmin(np.abs(turns)))
    arm3 = Arm3D(spec, base=base, **settings)
    arm3.urdf = UrdfArm(chain, [j.name for j in moving], signs, base, spec, lock)
    arm3.frame = f"the URDF's root link '{chain.root}' ({chain.path}), metres"
    return arm3
