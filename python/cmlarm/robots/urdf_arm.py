"""An arm built on a URDF's chain (:func:`from_urdf`): the chain's structure checked (a planar arm on a
rotating base), each joint's range and states, the start, the states told apart, the build."""

from __future__ import annotations

import dataclasses
import math
import re
import reprlib
from types import SimpleNamespace
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from ..arm.spec import MAX_SEGMENTS, MAX_STATES
from .urdf import _TWO_PI, MAX_COORDINATE, MIN_REACH, Chain, Joint, read_chain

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
    from .. import _core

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
    from .. import _core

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
    from ..arm.arm3d import Arm3D
    from ..arm.controller import BASE_STATES

    settings = {k: v for k, v in settings.items() if v is not None}  # None: the default, as if not given
    base_states = _integer("base_states", BASE_STATES if base_states is None else base_states, 2, MAX_STATES)
    spacing = _check_arguments(settings, lock, ranges, states, spacing)
    chain = read_chain(path, tip)
    lock = _locks(chain, tip, lock or {})
    moving = [j for j in chain.movable if j.name not in lock]
    for j in moving:
        if j.upper - j.lower < 1e-9:
            raise ValueError(f"urdf: {chain.path}: joint '{j.name}' has no range (lower {j.lower} = upper {j.upper}): "
                             f"lock it (lock={{'{j.name}': {j.lower}}})")
    _structure(chain, moving, lock)
    plane = moving[1:]
    counts = _counts(plane, 2 if spacing is not None else states)  # with a spacing: a placeholder, set per link
    frame = _plane_frame(chain, moving, lock)
    limits = _ranges(chain, moving, ranges or {})
    segs, reach = _segments(chain, tip, plane, frame, limits, counts, spacing)
    base = _base(moving[0], frame, base_states)
    spec = _arm_spec(chain, tip, segs, settings)
    worst = _distinguishable(chain.path, plane, segs, spec, spacing, reach)
    _starts(chain, plane, moving[0], frame, limits, segs, base, settings)
    try:
        arm3 = Arm3D(spec, base=base, **settings)
    except TypeError as err:  # a setting of the wrong type, named by the bindings
        raise ValueError(" ".join(str(err).split())) from None
    except ValueError as err:
        raise _indistinguishable(err, chain, plane, moving[0], segs, spec, base_states, worst) or err from None
    arm3.urdf = UrdfArm(chain, [j.name for j in moving], frame.signs, base, spec, lock)
    arm3.frame = f"the URDF's root link '{chain.root}' ({chain.path}), metres"
    return arm3


def _check_arguments(settings: dict, lock, ranges, states, spacing) -> Optional[float]:
    """from_urdf's keywords checked before the file is read; the spacing as a float (or None)."""
    _check_settings(settings)
    if lock is not None and not isinstance(lock, dict):
        raise ValueError(f"lock: must be a dict {{joint: position}}, got {lock!r}")
    if ranges is not None and not isinstance(ranges, dict):
        raise ValueError(f"ranges: must be a dict {{joint: (lower, upper)}}, got {ranges!r}")
    if spacing is None:
        return None
    if states is not None:
        raise ValueError("spacing: give either states (counts) or spacing (an angle), not both")
    if not (isinstance(spacing, (int, float, np.integer, np.floating)) and not isinstance(spacing, (bool, np.bool_))
            and math.isfinite(spacing) and 0 < spacing <= math.pi):
        raise ValueError(f"spacing: is {spacing!r}; the angle between neighbouring states must be in (0, pi] radians")
    return float(spacing)


def _locks(chain: Chain, tip: str, lock: Dict[str, float]) -> Dict[str, float]:
    """The locked joints' positions, each a movable joint of the chain within its limits."""
    movable = {j.name: j for j in chain.movable}
    out = {}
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
        out[name] = v
    return out


def _counts(plane: List[Joint], states) -> List[int]:
    """The states of each plane joint: `states` (a count, or one per joint; default STATES), checked."""
    states = STATES if states is None else states
    counts = list(states) if isinstance(states, (list, tuple, np.ndarray)) else [states] * len(plane)
    if len(counts) != len(plane):
        raise ValueError(f"states: has {len(counts)} counts; the chain's plane has {len(plane)} joints")
    for j, m in zip(plane, counts):
        _integer("states", m, 2, MAX_STATES, f" for joint '{j.name}'")
    return counts


class _Frame(NamedTuple):
    """The chain at its zero pose: the base's axis b and origin o, the plane's reference e and normal n, its offset
    d from the axis, each plane joint's point and the tip in the plane's (u, v), each joint's sign about n."""

    b: np.ndarray
    o: np.ndarray
    e: np.ndarray
    d: float
    uv: np.ndarray
    signs: List[int]


def _plane_frame(chain: Chain, moving: List[Joint], lock: Dict[str, float]) -> _Frame:
    """The base and the plane from the model's own forward kinematics at the zero pose of the moving joints."""
    plane = moving[1:]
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
    return _Frame(b, o, e, d, uv, signs)


def _segments(chain: Chain, tip: str, plane: List[Joint], frame: _Frame, limits, counts: List[int],
              spacing: Optional[float]) -> Tuple[List[dict], float]:
    """Each plane link's segment settings (length, bend, its states on a ring or on a line over its span, its
    joint's range) and the arm's reach."""
    uv, signs = frame.uv, frame.signs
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
    return segs, reach


def _base(bj: Joint, frame: _Frame, base_states: int):
    """The rotating base of the chain's first moving joint: its axis, origin, plane and range."""
    from .. import _core

    full = _full_turn(bj)
    if not full and base_states > MAX_STATES // 2:
        raise ValueError(f"base_states: is {base_states}; a base with a range (joint '{bj.name}') holds at most "
                         f"{MAX_STATES // 2} (its states are half a circle of twice as many circular codes, at most "
                         f"{MAX_STATES})")
    b, o, e = frame.b, frame.o, frame.e
    return _core.RotatingBase(axis=tuple(b / np.linalg.norm(b)), origin=tuple(o), reference=tuple(e / np.linalg.norm(e)),
                              offset=frame.d, shoulder=tuple(frame.uv[0]), start=0.0 if full else bj.lower,
                              span=_TWO_PI if full else bj.upper - bj.lower, states=base_states)


def _full_turn(bj: Joint) -> bool:
    return not math.isfinite(bj.lower) or bj.upper - bj.lower >= _TWO_PI


def _arm_spec(chain: Chain, tip: str, segs: List[dict], settings: dict):
    """The plane arm's ArmSpec: its segments, the bandwidth by the units rule (arm_scale), d and the seed of
    `settings` (which keep the Arm3D's own; the default tolerance set there too)."""
    from .. import _core

    segments = [_core.Segment(**seg) for seg in segs]
    scale = arm_scale(segments)
    spec = _core.ArmSpec(segments=segments, name=f"{chain.robot}:{tip}", bandwidth=float(settings.pop("bandwidth", scale)))
    if "d" in settings:
        spec.d = int(settings["d"])
    spec.seed = int(settings.get("seed", 0))  # the FPE basis: the arm's seed, as a preset's
    settings.setdefault("tolerance", PAPER_TOLERANCE * scale)
    return spec


def _starts(chain: Chain, plane: List[Joint], bj: Joint, frame: _Frame, limits, segs: List[dict], base,
            settings: dict) -> None:
    """The plane arm's start (checked, or the default of _start) and the base's (its joint at 0, or its range's
    middle when 0 is outside it), set in `settings`."""
    if "start" in settings:
        start = settings["start"]
        if not (isinstance(start, (list, tuple, np.ndarray)) and len(start) == len(plane)):
            raise ValueError(f"start: is {start!r}; need one state index per plane joint ({len(plane)})")
        settings["start"] = [_integer("start", v, 0, s["states"] - 1, f" for joint '{j.name}'", " (its link's states)")
                             for v, s, j in zip(start, segs, plane)]
    else:
        settings["start"] = _start(chain.path, plane, limits, frame.signs, segs)
    if "base_start" not in settings:
        zero = 0.0 if _full_turn(bj) or bj.lower <= 0.0 <= bj.upper else bj.lower + 0.5 * (bj.upper - bj.lower)
        turns = np.array([math.remainder(a - zero, _TWO_PI) for a in base.angles])
        settings["base_start"] = int(np.argmin(np.abs(turns)))


def _indistinguishable(err: ValueError, chain: Chain, plane: List[Joint], bj: Joint, segs: List[dict], spec,
                       base_states: int, worst) -> Optional[ValueError]:
    """The core's refusal of states it cannot tell apart, said of the joint whose link (or of the base) they are;
    None for another error."""
    found = re.match(r"(?:segments\[(\d+)\]\.)?states: nodes (\d+) and (\d+) are indistinguishable \(similarity "
                     r"([^ )]+)", str(err))
    if not found:
        return None
    link = (int(found.group(1)) if found.group(1) is not None else  # the plane arm's segment, or the base's codes
            _refused_link(segs, spec, int(found.group(2)), int(found.group(3)), float(found.group(4))))
    if link is None:  # no link's states are that pair: the base's circular codes
        return ValueError(f"base_states: the base's {base_states} states (joint '{bj.name}') at d {spec.d}: {err}; "
                          "a larger d or fewer base states")
    return ValueError(f"urdf: {chain.path}: joint '{plane[link].name}': its link's states are at the edge of what the "
                      f"encoder tells apart ({err}; the check before the build found {worst[link]:.6f}): fewer states "
                      "(--states) or a larger --spacing, or a smaller bandwidth")
