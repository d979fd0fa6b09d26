"""The arm from Python: the controller of a preset, a spec record or an ArmSpec, the thresholds it
factorizes with, and the 3D arm.

The 2D arm, its kinematics, limits, bounds and controller are C++ (``cmlarm._core.Arm``,
``Controller``); this module adds the 3D rotating base (Sec. III.E), which is orchestration: split the
target into an azimuth and a point in the arm's vertical plane (:func:`cmlarm.kinematics.split`), drive
the base's circular-coded CML to the azimuth and the 2D pipeline to the in-plane point.

Frames. 2D: segment k's absolute orientation a_k (radians, counter-clockwise from +x) is what
``angles_rad`` lists, base segment first; joint k+1 = joint k + length_k (cos a_k, sin a_k) from the base
at the origin. ``joint_rad`` lists the relative angles a motor is driven to: a_0, then a_k - a_{k-1}
wrapped to (-pi, pi]. 3D: the base turns the arm's vertical plane to azimuth phi about +z; a point (u, v)
of that plane (u horizontal distance from the z axis, v height) is (u cos phi, u sin phi, v). Records
then list the base first: ``indices[0]`` is the base's state, ``angles_rad[0]`` = phi.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from typing import Callable, Iterable, Iterator, List, NamedTuple, Optional, Sequence

import numpy as np

from . import _core
from .kinematics import lift, split
from .records import Reach, Track
from .rotating_base import Aim3D, RotatingBase, aims, base_cml, is_paper
from .scene3d import Sphere

#: The FactorizeConfig a controller of `arm` with `config` factorizes with (C++: the thresholds from the tolerance).
reach_factorize_config = _core.reach_factorize_config
from .spec import SPEC_DEFAULTS, ArmLike, arm_name, arm_spec

#: Every method FactorizeConfig takes, in the core's order (the enum's name table in the bindings).
FACTORIZE_METHODS = _core.METHODS
#: The factorizers a controller runs: every method but the exhaustive search, a reference.
METHODS = tuple(m for m in FACTORIZE_METHODS if m != "exhaustive")
#: The C++ defaults of a reach (tolerance, aim, retries, and the factorizer's and planner's settings).
REACH_DEFAULTS = _core.ReachConfig()
#: States of the 3D arm's rotating base, unless told.
BASE_STATES = 64


def make_controller(arm: ArmLike = "paper", method: str = "resonator", seed: int = 0, d: int = SPEC_DEFAULTS.d,
                    tolerance: Optional[float] = None, start: Optional[Sequence[int]] = None,
                    retries: Optional[int] = None, aim: Optional[float] = None, coarse: Optional[float] = None,
                    track=None, min_change: Optional[bool] = None, **factorize) -> _core.Controller:
    """A controller for a preset name, a spec record or an ArmSpec. `seed` seeds both the FPE basis (unless
    an ArmSpec brings its own) and the factorizer's restarts; settings left None keep the C++ defaults
    (`coarse`: ReachConfig.coarse, factorize to it and refine locally to the tolerance; `track`: the tracking
    tick's TrackConfig, or a dict of its settings; `min_change`: ReachConfig.min_change, a reach takes the
    accepted configuration that changes the arm least)."""
    if method not in METHODS:
        raise ValueError(f"method: is '{method}'; use one of {', '.join(METHODS)}")
    reach = {k: v for k, v in (("tolerance", tolerance), ("retries", retries), ("aim", aim), ("coarse", coarse),
                               ("track", track), ("min_change", min_change)) if v is not None}
    config = _core.ReachConfig(factorize=_core.FactorizeConfig(method=method, seed=seed, **factorize), **reach)
    return _core.Controller(_core.Arm(arm_spec(arm, d=d, seed=seed)), config, start=list(start or []))


def reach_record(controller: _core.Controller, result: _core.ReachResult, preset: str = "custom",
                 method: Optional[str] = None, seed: Optional[int] = None) -> dict:
    """One 2D reach as a JSON-able record (``Reach.planar(...).to_dict()``)."""
    return Reach.planar(controller, result, preset, method, seed).to_dict()


#: Where a fold puts the hand (:meth:`Arm3D._fold`): over the base's axis at these shares of the arm's reach,
#: tried in turn (higher first: the straighter the arm, the nearer the axis its joints).
FOLD_HEIGHTS = (0.9, 0.6, 0.3)


@dataclasses.dataclass
class BaseTurn:
    """What the 3D arm adds to a plane reach: its 3D target and outcome, judged on the 3D end effector
    (``Arm3D.reach``), and the rotating base's move: start and final state, final azimuth, the azimuth of
    every step of its plan, its steps and number of states."""

    target: List[float]
    success: bool
    status: str
    reason: str
    end_effector: List[float]
    displacement: float
    plane_target: List[float]
    azimuth_target: float
    start: int
    index: int
    azimuth: float
    path: List[float]
    steps: int
    states: int
    tolerance: Optional[float] = None  #: the 3D tolerance the outcome is judged by (the plane may be asked for less)
    #: How the base's turn and the plane's motion were played: "parallel" (step by step together; no scene),
    #: among obstacles (Arm3D.scene) "turn first" or "move first" (one after the other), "fold first" (the arm
    #: folded toward the axis in the plane it stood in, the turn, then the plane's motion), "held" (none: blocked)
    order: str = "parallel"
    #: "fold first": the configurations of the fold, from the start to the folded one, played before the turn
    fold: Optional[List[List[int]]] = None



class Tick3D(NamedTuple):
    """What one tick of :meth:`Arm3D.tick` did: the target, the base's aim, its start and plan, and the
    plane's TrackResult (the base then stands at ``plan.nodes[-1]``, unless the tick was held); among obstacles,
    how the turn and the plane's motion were played (``order``: BaseTurn.order), why a held tick was held (its
    result is then a tick to where the arm stands: nothing moved), the obstacle of each shape of the plane's scene
    (``which``), and a fold's configurations (``fold``: the tick began at ``fold[0]``; the result's ``start`` is
    the folded configuration it moved on from). A tick among obstacles may run the plane controller's tick more
    than once (a held tick's stand-in), so its tick counter may skip numbers."""

    target: np.ndarray
    aim: Aim3D
    base_start: int
    plan: object  # _core.Plan
    result: object  # _core.TrackResult
    order: str = "parallel"
    held: Optional[str] = None
    which: tuple = ()
    fold: Optional[List[List[int]]] = None  #: "fold first": the fold's configurations, played before the turn


class Arm3D:
    """A 2D arm in a plane on a rotating base (Sec. III.E), the base stated generally (:class:`RotatingBase`).

    The base is a circular-coded CML (Eq. 21-24) of ``base_states`` states with its index-to-angle
    dictionary phi_k = 2 pi k / m (a base with a range: the same states on a line over it). Eq. 20 as printed,
    p = x^(rho cos(theta) cos(phi)) y^(rho cos(theta) sin(phi)), puts the same cos(theta) on both axes, which
    cannot be the planar point of a spherical target. We read it as: with rho the distance from the base, phi
    the azimuth and e the elevation, the arm's plane point is (rho cos e, rho sin e) = (sqrt(a^2 + b^2), c):
    the horizontal distance and the height. The FPE target is that point, encoded with the arm's own x, y
    basis; the base turns to the azimuth nearest atan2(b, a). A reach succeeds when the 3D end effector is
    within the tolerance.

    A general base (`base`, a :class:`cmlarm.RotatingBase`: any axis, an origin, a plane at a signed offset from
    the axis, a range) turns to the state nearest the angle at which its plane passes through the target,
    atan2(y, x) - asin(d / rho) in the base's frame (of the two planes, the one with the target on the reference
    side of the axis, u >= 0, unless only the other's point lies within the arm's bounds), and the plane arm
    reaches the target's point in that plane, sqrt(rho^2 - d^2) across the axis. A target nearer the axis than
    |d|, or whose planes the base's range does not hold, is out of reach: the arm aims at the nearest plane
    and the record says why (status out_of_reach). Targets and end effectors are in the frame the base's axis
    and origin are given in. `plane_tolerance` (default: the tolerance) is what the plane arm is asked for.
    """

    def __init__(self, arm: ArmLike = "constrained", base_states: Optional[int] = None, method: str = "resonator",
                 seed: int = 0, d: int = SPEC_DEFAULTS.d, tolerance: Optional[float] = None,
                 base: Optional[RotatingBase] = None, plane_tolerance: Optional[float] = None,
                 start: Optional[Sequence[int]] = None, base_start: int = 0, **settings):
        if base is not None and base_states is not None:
            raise ValueError("base_states: a base (its states among its settings) is given: give the states there")
        if base is None:
            base_states = BASE_STATES if base_states is None else base_states
            if not isinstance(base_states, (int, np.integer)) or isinstance(base_states, bool) or base_states < 2:
                raise ValueError(f"base_states: is {base_states!r}; need an integer >= 2")
            if base_states > 4096:
                raise ValueError(f"base_states: is {base_states}; at most 4096 (a CML's node limit: it keeps n x n tables)")
            base = RotatingBase(states=int(base_states))
        elif isinstance(base, dict):
            base = RotatingBase(**base)
        elif not isinstance(base, _core.RotatingBase):
            raise TypeError(f"base: must be a cmlarm.RotatingBase or a dict of its settings, got {base!r}")
        self.geometry = base
        self.preset = arm_name(arm)
        self.method, self.seed, self.base_states = method, seed, base.states
        self.controller = make_controller(arm, method=method, seed=seed, d=d, start=start,
                                          tolerance=plane_tolerance if plane_tolerance is not None else tolerance, **settings)
        self._tolerance = tolerance if tolerance is not None else self.controller.config.tolerance
        self.base = base_cml(base, d, seed + 1)
        #: A turn is at most half the ring's (a range's: all its) states of single steps; twice the states leave
        #: room for the detours a CML of many circular codes takes (at 1,024 states, up to some 60 steps).
        self._base_plan = _core.PlanConfig(max_steps=max(_core.PlanConfig().max_steps, 2 * base.states))
        if not (isinstance(base_start, (int, np.integer)) and 0 <= base_start < base.states):
            raise ValueError(f"base_start: is {base_start!r}; base states are 0..{base.states - 1}")
        self.base_index = self._base_start = int(base_start)
        #: The frame targets and end effectors are in (a reach record's `frame` on a general base).
        self.frame = "the frame the base's axis and origin are given in"
        #: An arm read from URDF: its cmlarm.urdf.UrdfArm (from_urdf sets it).
        self.urdf = None
        self._start = list(self.controller.current)
        self._scene = None

    @property
    def scene(self):
        """The spheres and boxes about the arm (:class:`cmlarm.Scene3D`), or None. A reach then keeps every pose
        clear: the plane arm's configurations and motions are checked in the plane the base turns to (each
        obstacle a shape of that plane's scene, :meth:`cmlarm.Scene3D.plane_scene`), and the base's turn with the
        arm as it stands, sampled so that no point moves more than sample_step (the link radius, at least 1/1000 of the
        reach) between checks; when that turn
        touches an obstacle, the arm moves first (in its plane as it stands) and turns after, if that is clear; else
        the reach is blocked and nothing moves. Ticks (:meth:`tick`) do not take a scene yet."""
        return self._scene

    @scene.setter
    def scene(self, scene) -> None:
        from .scene3d import Scene3D

        if scene is not None and not isinstance(scene, Scene3D):
            extra = "; a cmlarm.Scene is a planar arm's (circles and boxes)" if isinstance(scene, _core.Scene) else ""
            raise TypeError(f"scene: a 3D arm takes a cmlarm.Scene3D (spheres, boxes) or None, got {type(scene).__name__}{extra}")
        self._scene = scene if scene is not None and scene.obstacles else None

    def _plane_frame(self, phi: float):
        """(origin, u axis, v axis) in 3D of the chain's plane at base angle `phi`."""
        o, u, v = self.geometry.lift(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), float(phi))
        return o, u - o, v - o

    def pose(self, indices, phi: float) -> np.ndarray:
        """(segments + 1, 3): the joints in 3D of the plane arm at `indices` with the base at angle `phi`."""
        return self.geometry.lift(np.asarray(self.controller.arm.joints(list(indices)), float), float(phi))

    def _turn_contact(self, indices, path: Sequence[float]) -> Optional[tuple]:
        """(obstacle, angle) of the first contact of the base's turn along `path` (angles, neighbouring states)
        with the arm standing at `indices`, sampled so that no point moves more than `_core.sample_step` between
        checks (a point at rho from the axis moves rho x the turn); None when clear."""
        axis = np.asarray(self.geometry.axis, float)
        axis = axis / np.linalg.norm(axis)
        origin = np.asarray(self.geometry.origin, float)
        r = _core.sample_step(self._scene.link_radius, float(np.sum(self.controller.arm.lengths)))
        for k, phi in enumerate(path):
            p = self.pose(indices, phi)
            hit = self._scene.first_contact(p)
            if hit >= 0:
                return hit, float(phi)
            if k + 1 == len(path):
                break
            w = p - origin
            rho = float(np.max(np.linalg.norm(w - np.outer(w @ axis, axis), axis=1)))
            turn = path[k + 1] - phi
            if self.geometry.full_circle:  # a ring of states turns the short way; a range the way it can
                turn = math.remainder(turn, 2 * math.pi)
            n = max(1, math.ceil(rho * abs(turn) / r))
            for j in range(1, n):
                a = phi + turn * j / n
                hit = self._scene.first_contact(self.pose(indices, a))
                if hit >= 0:
                    return hit, float(a)
        return None

    def _plane_scene(self, phi: float) -> List[int]:
        """Sets the plane controller's scene to the obstacles' traces at base angle `phi`; returns the obstacle of
        each shape, or raises ValueError naming the obstacle whose trace the planar controller refuses (within the
        link radius of the plane's base: a sphere grazing the plane near the shoulder, whose circle is more
        cautious than the sphere, or a box by the shoulder out of the plane)."""
        scene, which = self._scene.plane_scene(*self._plane_frame(phi))
        try:
            self.controller.scene = scene
        except ValueError as err:
            m = re.search(r"obstacles\[(\d+)\]", str(err))
            k = which[int(m.group(1))] if m else "?"
            sphere = isinstance(self._scene.obstacles[k], Sphere) if isinstance(k, int) else False
            raise ValueError(f"obstacles[{k}]'s trace in the plane at {phi:.4g} rad comes within the link radius "
                             "of the arm's base there" + (" (the plane's check of a sphere near the shoulder is "
                                                          "cautious)" if sphere else "")) from None
        return which

    @staticmethod
    def _named(reason: str, which: List[int]) -> str:
        """A plane controller's reason with its shapes' indices turned into the scene's (obstacles[k])."""
        return re.sub(r"obstacles\[(\d+)\]", lambda m: f"obstacles[{which[int(m.group(1))]}]", reason)

    def _among(self, base_plan, plane: Callable[[], object]):
        """A reach or tick with a scene, the plane's motion planned by `plane()` (its ReachResult or TrackResult)
        in the plane the base turns to: (the plane's result or None, order, the reason of a hold or None, the
        obstacle of each shape of the final plane, the fold's configurations or None)."""
        phis = self.base.node_angles
        path = [float(phis[n]) for n in base_plan.nodes]
        start = list(self.controller.current)
        before = self.controller.scene  # a scene of the user's on the plane controller, put back after
        hit = self._scene.first_contact(self.pose(start, path[0]))
        if hit >= 0:
            return None, "held", f"the arm touches obstacles[{hit}] where it stands", [], None
        try:
            which = self._plane_scene(path[-1])
            result = plane()
            turn = self._turn_contact(start, path)
            if turn is None:
                return result, "turn first", None, which, None
            # the turn with the arm as it stands touches an obstacle: the plane's motion first, in the old plane
            why = f"the base's turn touches obstacles[{turn[0]}] at {turn[1]:.4g} rad with the arm as it stands, and "
            if str(result.status) == "blocked":
                self.controller.set_current(start)
                why += "in the plane it turns to: " + self._named(result.reason, which)
            else:
                goal, trajectory = list(result.indices), [list(c) for c in result.trajectory]
                try:
                    self._plane_scene(path[0])
                    moved = all(self.controller.scene.free(self.controller.arm.joints(c)) for c in trajectory) and \
                        all(self.controller.free_motion(a, b) for a, b in zip(trajectory, trajectory[1:]))
                    after = self._turn_contact(goal, path) if moved else None
                except ValueError as err:  # the plane it stands in refused (see _plane_scene): on to a fold
                    moved, after, refused = False, None, str(err)
                else:
                    refused = None
                if moved and after is None:
                    return result, "move first", None, which, None
                self.controller.set_current(start)
                why += (refused if refused else f"obstacles[{after[0]}] at {after[1]:.4g} rad with the arm at its goal"
                        if moved else "the arm's motion to its goal is not clear in the plane it stands in")
            folded, failures = self._fold(start, path, plane)
            if folded is not None:
                return folded[0], "fold first", None, folded[1], folded[2]
            return result, "held", f"{why}; no fold toward the axis cleared ({'; '.join(failures)})", which, None
        except ValueError as err:  # a trace the planar controller refuses (see _plane_scene)
            self.controller.set_current(start)
            return None, "held", str(err), [], None
        finally:
            self.controller.scene = before

    @property
    def tolerance(self) -> float:
        """The 3D tolerance (the plane arm's controller may be asked for less: ``plane_tolerance``)."""
        return self._tolerance

    def reset(self) -> None:
        """Back to the start configuration (the base's start state, the arm's start)."""
        self.base_index = self._base_start
        self.controller.set_current(self._start)

    @staticmethod
    def split(target) -> tuple:
        """(azimuth, (horizontal distance, height)) of a 3D target for the paper's base (:func:`cmlarm.kinematics.split`)."""
        return split(target)

    @staticmethod
    def lift(plane_points, azimuth: float) -> np.ndarray:
        """Points (..., 2) of the paper base's vertical plane at `azimuth` to 3D (..., 3) (:func:`cmlarm.kinematics.lift`)."""
        return lift(plane_points, azimuth)

    @staticmethod
    def _target(target) -> np.ndarray:
        try:
            t = np.asarray(target, float)
        except (TypeError, ValueError):
            raise ValueError(f"target: must be three finite coordinates, got {target!r}") from None
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"target: must be three finite coordinates, got {target!r}")
        return t

    def _aim(self, t: np.ndarray) -> Aim3D:
        """The base state and plane point of a target: the first plane through it whose point lies within the
        arm's bounds, else the first (u >= 0); for a target in no plane of the base, the nearest plane."""
        candidates = aims(self.geometry, t, self.base.nearest_node, self.base.node_angles)
        inside = [a for a in candidates if a.in_plane and self.controller.arm.bounds.contains(a.point)]
        return (inside or candidates)[0]

    def _turn(self, aim: Aim3D):
        """The base's plan from where it stands to the aim's state (one that did not arrive is played as far as
        it got, and the reach is then blocked: :meth:`_base_turn`)."""
        return self.base.plan(self.base_index, aim.index, self._base_plan)

    def _base_turn(self, t: np.ndarray, aim: Aim3D, base_start: int, base_plan, result) -> BaseTurn:
        """Moves the base along its plan and judges the plane result in 3D."""
        self.base_index = base_plan.nodes[-1]
        phi = self.base.node_angles
        final_phi = float(phi[self.base_index])
        ee = self.geometry.lift(result.end_effector, final_phi)
        displacement = math.hypot(*(ee - t))
        status, reason, success = str(result.status), result.reason, bool(result.success)
        if not base_plan.arrived:
            status, success = "blocked", False
            reason = (f"the base's CML did not get to state {aim.index} ({aim.azimuth:.4g} rad): {base_plan.reason}; it "
                      f"stopped at {final_phi:.4g} rad, leaving the end effector {displacement:.4g} from the target")
        elif not aim.in_plane:
            status, success = "out_of_reach", False
            reason = (f"{aim.reason}; the base turned to the nearest plane ({final_phi:.4g} rad) and the arm "
                      f"aimed at the target's projection on it, leaving the end effector {displacement:.4g} from "
                      f"the target (in the arm's plane: {result.reason})")
        elif (status == "reached" or (status == "beyond_tolerance" and not is_paper(self.geometry))) \
                and displacement <= self.tolerance:  # a general base's plane was asked for less than the 3D tolerance
            status, success = "reached", True
            reason = (f"the end effector is {displacement:.4g} from the target, within the tolerance {self.tolerance:g}; "
                      f"in the arm's plane: {result.reason}")
        elif status == "reached":
            status, success = "beyond_tolerance", False
            reason = (f"the arm reached its plane point within {result.displacement:.4g}, but the base's nearest "
                      f"state ({final_phi:.4g} rad for {aim.azimuth:.4g}) leaves the end effector {displacement:.4g} "
                      f"from the target, beyond the tolerance {self.tolerance:g}; more base states would close it")
        return BaseTurn(target=[float(v) for v in t], success=success, status=status, reason=reason,
                        end_effector=[float(v) for v in ee], displacement=displacement,
                        plane_target=[float(v) for v in aim.point], azimuth_target=aim.azimuth, start=int(base_start),
                        index=int(self.base_index), azimuth=final_phi, path=[float(phi[n]) for n in base_plan.nodes],
                        steps=base_plan.steps, states=self.base_states, tolerance=self.tolerance)

    def reach(self, target) -> Reach:
        t = self._target(target)
        aim = self._aim(t)
        base_start, base_plan = self.base_index, self._turn(aim)
        # a general base (a URDF arm's) asks its plane for the tolerance less the base's chord, as a tick does;
        # the paper's base keeps the plane's own tolerance (its 3D figures are measured so)
        plane_tol = None if is_paper(self.geometry) else min(self._plane_tolerance(aim), self.controller.config.tolerance)
        which: List[int] = []
        if self._scene is None:
            result, order, held, fold = self.controller.reach(aim.point, tolerance=plane_tol), "parallel", None, None
        else:
            result, order, held, which, fold = self._among(
                base_plan, lambda: self.controller.reach(aim.point, tolerance=plane_tol))
            if result is None:  # nothing could be tried: a reach to where the arm stands carries the hold's record
                result = self._stand_in(lambda p: self.controller.reach(p, tolerance=plane_tol))
        base = self._judged(t, aim, base_start, base_plan, result, order, held, which, fold)
        rec = Reach.build(self.controller, result, self.preset, self.method, self.seed, base=base)
        if self._scene is not None:
            rec.settings["scene"] = self._scene.to_dict()
        if not is_paper(self.geometry):  # a general base: its geometry, to recompute the 3D end effector
            rec.settings["base"] = self.geometry.to_dict()
            rec.frame = self.frame
        if self.urdf is not None:
            rec.joint_names = list(self.urdf.joint_names)
            rec.joint_positions = self.urdf.joint_positions(rec.angles_rad)
        return rec

    def _fold(self, start: List[int], path: List[float], plane: Callable[[], object]) -> tuple:
        """The last resort of a turn that touches an obstacle in either order: the arm folds toward the base's axis
        in the plane it stands in (a reach to the chain's point over the axis at each of FOLD_HEIGHTS of its reach,
        in turn), the turn is checked with the arm folded, and the plane's motion planned from there in the plane
        the base turns to. ((the plane's result, the obstacle of each shape of the final plane, the fold's
        configurations) of the first that clears all three, or None with the arm back where it stood; why each
        height failed)."""
        arm = self.controller.arm
        x = -float(self.geometry.shoulder[0])  # the chain's x of the axis (its plane point u = 0)
        failures = []
        for h in FOLD_HEIGHTS:
            self.controller.set_current(start)
            at = f"at {h:g} of the reach"
            try:
                self._plane_scene(path[0])
                folding = self.controller.reach([x, h * arm.reach])
                tucked = list(folding.indices)
                if str(folding.status) == "blocked" or tucked == start:
                    failures.append(f"{at} the fold did not move: {folding.reason}" if tucked == start else
                                    f"{at} the fold was blocked")
                    continue
                turn = self._turn_contact(tucked, path)
                if turn is not None:
                    failures.append(f"{at} the turn touches obstacles[{turn[0]}] at {turn[1]:.4g} rad folded")
                    continue
                which = self._plane_scene(path[-1])
                result = plane()
            except ValueError as err:  # a plane's trace refused (see _plane_scene)
                failures.append(f"{at} {err}")
                continue
            if str(result.status) != "blocked":
                return (result, which, [list(c) for c in folding.trajectory]), failures
            failures.append(f"{at} the motion from the fold was blocked in the plane it turns to")
        self.controller.set_current(start)
        return None, failures or ["no fold heights (FOLD_HEIGHTS) to try"]

    def _stand_in(self, plane: Callable[[np.ndarray], object]):
        """The plane's result of a motion to where the arm stands (`plane(point)`, no obstacles): the record of a
        reach or tick held before anything could be tried. The arm does not move."""
        before = self.controller.scene
        self.controller.scene = _core.Scene(0.0, [])
        try:
            result = plane(self.controller.arm.end_effector(list(self.controller.current)))
            self.controller.set_current(list(result.start))
        finally:
            self.controller.scene = before
        return result

    def _judged(self, t: np.ndarray, aim: Aim3D, base_start: int, base_plan, result, order: str,
                held: Optional[str], which, fold=None) -> BaseTurn:
        """The BaseTurn of a reach or tick (:meth:`_base_turn`), its order (and fold), its reasons naming the
        scene's obstacles; a held one stands where it started (the base too), blocked, saying why."""
        base = self._base_turn(t, aim, base_start, base_plan, result)
        base.order, base.fold = order, fold
        if which:  # the plane's reason names the plane's shapes: name the scene's
            base.reason = self._named(base.reason, list(which))
        if held is not None:
            self.base_index = base_start
            phi = float(self.base.node_angles[base_start])
            ee = self.geometry.lift(self.controller.arm.end_effector(list(result.start)), phi)
            base.status, base.success, base.index, base.azimuth, base.path, base.steps = \
                "blocked", False, base_start, phi, [phi], 0
            base.end_effector = [float(v) for v in ee]
            base.displacement = math.hypot(*(ee - t))
            base.reason = f"{held}; nothing moved"
        return base

    def _plane_tolerance(self, aim: Aim3D) -> float:
        """What a tick asks of the plane so that the 3D end effector is within the tolerance whenever the plane
        is: the tolerance less the chord 2 rho sin(|dphi| / 2) that the base's discrete angle leaves at the
        target's distance rho from the axis (rho = hypot(u, d): for the paper's base the horizontal distance u)."""
        tol = self.tolerance
        rho = math.hypot(aim.point[0] + self.geometry.shoulder[0], self.geometry.offset)
        chord = 2 * rho * abs(math.sin((aim.angle - aim.azimuth) / 2))
        return tol - chord if chord < tol else tol

    def tick(self, target, deadline: Optional[float] = None) -> Tick3D:
        """The tracking tick without its record (a controller of many arms, such as :class:`cmlarm.quadruped.CmlLegs`,
        ticks so): the base turns to the state nearest the target's azimuth, and the plane is tracked within
        what leaves the 3D end effector within the tolerance (:meth:`_plane_tolerance`). Among obstacles
        (:attr:`scene`) the tick keeps every pose clear as a reach does: the plane tracked in the plane the base
        turns to, the turn checked with the arm as it stands, played after the plane's motion when only that
        order is clear, else held (nothing moves)."""
        t = self._target(target)
        aim = self._aim(t)
        base_start, base_plan = self.base_index, self._turn(aim)
        tol = self._plane_tolerance(aim)
        if self._scene is None:
            result = self.controller.track(aim.point, deadline=deadline, tolerance=tol)
            self.base_index = base_plan.nodes[-1]
            return Tick3D(t, aim, base_start, base_plan, result)
        result, order, held, which, fold = self._among(
            base_plan, lambda: self.controller.track(aim.point, deadline=deadline, tolerance=tol))
        if held is not None:  # nothing moved: a tick to where the arm stands is its result (not the plan refused)
            result = self._stand_in(lambda p: self.controller.track(p, tolerance=tol))
        self.base_index = base_start if held is not None else base_plan.nodes[-1]
        return Tick3D(t, aim, base_start, base_plan, result, order, held, tuple(which), fold)

    def track(self, target, deadline: Optional[float] = None) -> Track:
        """One control tick (:meth:`tick`) and its record; the record's latency is the whole tick's."""
        started = time.perf_counter()
        tick = self.tick(target, deadline)
        base = self._judged(tick.target, tick.aim, tick.base_start, tick.plan, tick.result, tick.order, tick.held,
                            tick.which, tick.fold)
        rec = Track.build(self.controller, tick.result, base=base, latency_s=time.perf_counter() - started)
        if self._scene is not None:
            rec.settings = {"scene": self._scene.to_dict()}
        if not is_paper(self.geometry):
            rec.frame = self.frame
        if self.urdf is not None:
            rec.joint_names = list(self.urdf.joint_names)
            rec.joint_positions = self.urdf.joint_positions(rec.angles_rad)
        return rec

    def follow(self, targets: Iterable, deadline: Optional[float] = None) -> Iterator[Track]:
        """One tick per target of an iterable (a generator included), each asked for when its tick runs. A bad
        target raises ValueError naming its tick and ends the path; the arm stays where it was. A bad
        deadline is refused here, before the first tick."""
        if deadline is not None and not (isinstance(deadline, (int, float)) and not isinstance(deadline, bool) and deadline > 0):
            raise ValueError(f"deadline: is {deadline!r}; a tick's budget must be > 0 seconds")

        def ticks():
            for tick, target in enumerate(targets):
                try:
                    t = self._target(target)
                except ValueError as err:
                    raise ValueError(f"tick {tick}: {err}") from None
                yield self.track(t, deadline=deadline)

        return ticks()
